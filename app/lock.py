"""Write the pinned run-time requirements of the explorer image (``requirements-app.lock``).

Run in the environment the image should reproduce::

    python -m app.lock > requirements-app.lock

It walks the installed dependency closure of the explorer's direct imports (numpy, scipy,
panel, bokeh, param, contourpy), skipping optional extras, and pins every distribution to
its installed version.
"""

from __future__ import annotations

import importlib.metadata as md
import re
import sys

from packaging.requirements import Requirement

ROOTS = ("numpy", "scipy", "panel", "bokeh", "param", "contourpy", "numba")


def closure(roots: tuple[str, ...] = ROOTS) -> dict[str, str]:
    """Normalised name → installed version for ``roots`` and their run-time requirements."""
    seen: dict[str, str] = {}
    stack = list(roots)
    while stack:
        name = stack.pop()
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key in seen:
            continue
        try:
            dist = md.distribution(name)
        except md.PackageNotFoundError:
            continue
        seen[key] = dist.version
        for text in dist.requires or []:
            req = Requirement(text)
            if req.marker is not None and not req.marker.evaluate({"extra": ""}):
                continue
            stack.append(req.name)
    return dict(sorted(seen.items()))


def main() -> None:
    print("# Pinned run-time dependencies of the explorer image: numpy, scipy, panel, bokeh,")
    print(f"# param, contourpy and their requirements (Python {sys.version.split()[0]}).")
    print("# Regenerate with: python -m app.lock > requirements-app.lock")
    for name, version in closure().items():
        print(f"{name}=={version}")


if __name__ == "__main__":
    main()

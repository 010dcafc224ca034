"""Write the API reference pages (docs/api/*.md): one page per part of segcore.

Run ``python docs/gen_api.py`` after adding a module; tests/test_examples.py checks that every
module of segcore is listed.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TITLES = {
    "core": "Core: fluxes, profiles, solutions, parameters, budget",
    "inflow": "Inflow problems (part 2)",
    "waves": "Breaking waves and particle paths (part 4)",
    "numerics": "Finite volumes",
    "cone": "Cone spreading (part 5)",
    "fit": "Fitting the theory to measurements",
    "cli": "Command line",
}


def modules() -> list[str]:
    out = []
    for f in sorted((ROOT / "segcore").rglob("*.py")):
        parts = f.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__main__":
            continue
        out.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return sorted(set(out))


def group(module: str) -> str:
    parts = module.split(".")
    if len(parts) > 1 and (ROOT / "segcore" / parts[1]).is_dir():
        return parts[1]
    return "core"


def main() -> None:
    groups: dict[str, list[str]] = {}
    for m in modules():
        groups.setdefault(group(m), []).append(m)
    api = ROOT / "docs" / "api"
    api.mkdir(exist_ok=True)
    order = [g for g in TITLES if g in groups] + sorted(set(groups) - set(TITLES))
    for g in order:
        body = [f"# {TITLES.get(g, g)}", ""]
        for m in groups[g]:
            body += ["```{eval-rst}", f".. automodule:: {m}", "```", ""]
        (api / f"{g}.md").write_text("\n".join(body))
    index = ["# API reference", "", "Generated from the docstrings (numpydoc).", ""]
    index += ["```{toctree}", ":maxdepth: 1", "", *order, "```", ""]
    (api / "index.md").write_text("\n".join(index))


if __name__ == "__main__":
    main()

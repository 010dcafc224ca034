"""Server setup of ``panel serve app --setup app/security.py``: security headers, off-loop sessions.

Sessions are built on a worker thread, not on the event loop (:mod:`app.serving`,
installed at the end of this script; docs/hosting.md, "Serving a classroom").

Bokeh and Panel have no option for response headers, so this setup script (Panel's
``--setup``, run in the server process before the server starts) adds a Tornado
``OutputTransform`` to every Bokeh Tornado application: each response (the page, static
files, ``/liveness``) carries the headers of :data:`HEADERS` unless its handler set them.

The Content-Security-Policy keeps every resource on the server's own origin (no third-party
scripts, styles, images, frames or connections), forbids plug-ins, ``<base>`` rewriting and
framing by other sites.  Bokeh and Panel render the page with inline scripts and build
functions at run time, so ``script-src`` needs ``'unsafe-inline' 'unsafe-eval'``; the
explorer's own defence against injected markup is that nothing a visitor sends is rendered
unescaped (``app/safe.py``).  Documented in ``docs/hosting.md``, section "Security headers".
"""

from __future__ import annotations

from typing import Any

from tornado.web import OutputTransform

#: The headers added to every response.
HEADERS: dict[str, str] = {
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "strict-origin-when-cross-origin",
    "X-Frame-Options": "SAMEORIGIN",
    "Content-Security-Policy": (
        "default-src 'self'; "
        "script-src 'self' 'unsafe-inline' 'unsafe-eval' blob:; "
        "style-src 'self' 'unsafe-inline'; "
        "img-src 'self' data: blob:; "
        "font-src 'self' data:; "
        "connect-src 'self' blob:; "
        "worker-src 'self' blob:; "
        "object-src 'none'; "
        "base-uri 'self'; "
        "form-action 'self'; "
        "frame-ancestors 'self'"
    ),
}


class SecurityHeaders(OutputTransform):
    """Adds :data:`HEADERS` to the first chunk of every response."""

    def transform_first_chunk(
        self, status_code: int, headers: Any, chunk: bytes, finishing: bool
    ) -> tuple[int, Any, bytes]:
        for name, value in HEADERS.items():
            if name not in headers:
                headers[name] = value
        return status_code, headers, chunk


def _ensure(tornado: Any) -> None:
    transforms = getattr(tornado, "transforms", None)
    if transforms is not None and SecurityHeaders not in transforms:
        transforms.append(SecurityHeaders)


def install() -> None:
    """Add :class:`SecurityHeaders` to every Bokeh Tornado application (idempotent).

    The transform is added when a server takes its first request (``start_request``), so it
    reaches servers created before this script ran too: with ``--num-procs`` > 1, Panel runs
    the setup script in each forked process after its server exists.
    """
    from bokeh.server.tornado import BokehTornado

    if not getattr(BokehTornado, "_security_headers", False):
        original = BokehTornado.start_request

        def start_request(self: BokehTornado, *args: Any, **kwargs: Any) -> Any:
            _ensure(self)
            return original(self, *args, **kwargs)

        BokehTornado.start_request = start_request  # type: ignore[method-assign]
        BokehTornado._security_headers = True  # type: ignore[attr-defined]


def _install_serving() -> None:
    """Build sessions off the event loop (:mod:`app.serving`, loaded from beside this file).

    Panel runs this script as a plain module (not as part of the ``app`` package), so the
    sibling module is loaded by its path; imported as ``app.security`` (tests), it is the
    package's own ``app.serving``, so that one :func:`app.serving.uninstall` undoes it.
    """
    import importlib
    import importlib.util
    import sys
    from pathlib import Path

    name = f"{__package__}.serving" if __package__ else "segcore_explorer_serving"
    module = importlib.import_module(name) if __package__ else sys.modules.get(name)
    if module is None:
        path = Path(__file__).resolve().with_name("serving.py")
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    module.install()


install()
_install_serving()

"""Security headers on every HTTP response of ``panel serve app --setup app/security.py``.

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


def install() -> None:
    """Add :class:`SecurityHeaders` to every Bokeh Tornado application (idempotent)."""
    from bokeh.server.tornado import BokehTornado

    if not getattr(BokehTornado, "_security_headers", False):
        original = BokehTornado.__init__

        def __init__(self: BokehTornado, *args: Any, **kwargs: Any) -> None:
            original(self, *args, **kwargs)
            if SecurityHeaders not in self.transforms:
                self.transforms.append(SecurityHeaders)

        BokehTornado.__init__ = __init__  # type: ignore[method-assign]
        BokehTornado._security_headers = True  # type: ignore[attr-defined]
    # with --num-procs > 1 the setup runs after the applications exist
    from panel.io.state import state

    for app in list(getattr(state, "_server_config", {})):
        transforms = getattr(app, "transforms", None)
        if transforms is not None and SecurityHeaders not in transforms:
            transforms.append(SecurityHeaders)


install()

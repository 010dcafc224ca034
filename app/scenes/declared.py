"""A scene's own parameters, declared once in :mod:`segcore.params` (``explorer/<slug>``).

:func:`own_parameters` turns the declarations of a scene into a ``param`` mixin: one
widget parameter per declaration (:func:`app.params.widget_param`: its default, slider
range, step and label), named as declared, mirrored in the URL (``url_parameters``),
checked against the declared ranges before an update (``own_params``) and, unless the
scene says otherwise, each one triggering the scene's update (``local_watch``).
"""

from __future__ import annotations

import param

from ..params import scene_problem, widget_param

__all__ = ["own_parameters"]


def own_parameters(slug: str) -> type[param.Parameterized]:
    """The mixin declaring the parameters of ``explorer/<slug>`` (put it before ``Scene``)."""
    problem = scene_problem(slug)
    body: dict[str, object] = {name: widget_param(problem[name]) for name in problem.names}
    body.update(url_parameters=problem.names, own_params=problem, local_watch=problem.names)
    name = "".join(part.title() for part in slug.split("-")) + "Parameters"
    return type(name, (param.Parameterized,), body)

"""The drawn lines: a subset of each curve's exact nodes within a fraction of a pixel.

:func:`app.plots.simplify_mask` is a vectorised Ramer–Douglas–Peucker.  It is checked
against a plain one-line-at-a-time recursive implementation written here, and against its
defining invariant (every dropped node lies within the tolerance of the chord drawn past
it), over random polylines; then on the explorer's own lines: the curves of both inflow
problems keep their end points and the named points, and straight (ξ, ψ) characteristics
keep only their two ends.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.plots import simplify_lines, simplify_mask


def _rdp_reference(x: np.ndarray, y: np.ndarray, tx: float, ty: float) -> np.ndarray:
    """Textbook RDP on one polyline (explicit stack), distances in tolerance units."""
    X, Y = x / tx, y / ty
    keep = np.zeros(x.size, dtype=bool)
    if x.size == 0:
        return keep
    keep[0] = keep[-1] = True
    stack = [(0, x.size - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        i = np.arange(a + 1, b)
        dx, dy = X[b] - X[a], Y[b] - Y[a]
        L = float(np.hypot(dx, dy))
        if L > 0:
            d = np.abs((X[i] - X[a]) * dy - (Y[i] - Y[a]) * dx) / L
        else:
            d = np.hypot(X[i] - X[a], Y[i] - Y[a])
        j = int(np.argmax(d))  # the first farthest node
        if d[j] > 1.0:
            m = a + 1 + j
            keep[m] = True
            stack += [(a, m), (m, b)]
    return keep


def _chord_distance(x, y, keep, tx, ty):
    """Largest distance (tolerance units) of a dropped node from the chord drawn past it."""
    X, Y = x / tx, y / ty
    kept = np.flatnonzero(keep)
    worst = 0.0
    for a, b in zip(kept[:-1], kept[1:], strict=True):
        for i in range(a + 1, b):
            dx, dy = X[b] - X[a], Y[b] - Y[a]
            L = np.hypot(dx, dy)
            d = (
                abs((X[i] - X[a]) * dy - (Y[i] - Y[a]) * dx) / L
                if L > 0
                else np.hypot(X[i] - X[a], Y[i] - Y[a])
            )
            worst = max(worst, float(d))
    return worst


polylines = st.lists(
    st.tuples(
        st.integers(0, 60),  # nodes
        st.floats(0.1, 10.0),  # length along x
        st.floats(0.0, 30.0),  # wiggle frequency
        st.floats(0.0, 1.0),  # amplitude
        st.integers(0, 2**31 - 1),  # noise seed
    ),
    min_size=1,
    max_size=12,
)


def _make(spec):
    xs, ys = [], []
    for n, length, freq, amp, seed in spec:
        t = np.linspace(0.0, 1.0, n)
        noise = np.random.default_rng(seed).normal(0.0, 1e-3, n)
        xs.append(length * t)
        ys.append(amp * np.sin(freq * t) + noise)
    return xs, ys


@settings(max_examples=60, deadline=None)
@given(polylines, st.floats(1e-4, 1e-1), st.floats(1e-4, 1e-1))
def test_matches_one_line_at_a_time_rdp(spec, tx, ty):
    xs, ys = _make(spec)
    masks = simplify_mask(xs, ys, tx, ty)
    assert len(masks) == len(xs)
    for m, x, y in zip(masks, xs, ys, strict=True):
        np.testing.assert_array_equal(m, _rdp_reference(x, y, tx, ty))


@settings(max_examples=60, deadline=None)
@given(polylines, st.floats(1e-4, 1e-1))
def test_every_dropped_node_is_within_the_tolerance_of_its_chord(spec, tol):
    xs, ys = _make(spec)
    for m, x, y in zip(simplify_mask(xs, ys, tol, tol), xs, ys, strict=True):
        if x.size:
            assert m[0] and m[-1]
        assert _chord_distance(x, y, m, tol, tol) <= 1.0 + 1e-9


def test_straight_lines_keep_their_ends_and_breaks_are_kept():
    t = np.linspace(0.0, 1.0, 50)
    line = simplify_mask([3.0 * t], [1.0 - 0.4 * t], 1e-6, 1e-6)[0]
    assert np.flatnonzero(line).tolist() == [0, 49]
    x = np.r_[t, np.nan, t]
    y = np.r_[t, np.nan, 2 * t]
    kept = np.flatnonzero(simplify_mask([x], [y], 1e-6, 1e-6)[0])
    assert 50 in kept and {0, 49, 51, 100} <= set(kept.tolist())


@pytest.mark.parametrize(
    ("problem", "x", "gamma"),
    [
        ("homogeneous", 0.5, 0.9),
        ("homogeneous", 0.3, 0.3),
        ("graded", 0.5, 0.9),
        ("graded", 0.5, 0.3),
    ],
)
def test_drawn_curves_keep_ends_and_named_points(problem, x, gamma):
    from app.scenes.inflow_common import LINE_TOLERANCE, cached_solution, cached_xi_plot

    key = (problem, x, 0.5, "cubic", gamma, None)
    sol = cached_solution(*key)
    lines = cached_xi_plot(*key, 24)["lines"]
    by_name = {f.name: f for f in sol.features}
    for kind, d in lines.items():
        if kind == "characteristic":
            for cx, cy in zip(d["xs"], d["ys"], strict=True):
                assert len(cx) == 2 == len(cy)  # straight in (ξ, ψ): the ends only
            continue
        for name, cx, cy in zip(d["name"], d["xs"], d["ys"], strict=True):
            f = by_name[name]
            assert (cx[0], cy[0], cx[-1], cy[-1]) == (f.xi[0], f.psi[0], f.xi[-1], f.psi[-1])
    span = sol.domain[1] - sol.domain[0]
    nodes = np.array(
        [
            (xi, psi)
            for d in lines.values()
            for a, b in zip(d["xs"], d["ys"], strict=True)
            for xi, psi in zip(a, b, strict=True)
        ]
    )
    for label, (pxi, ppsi) in sol.points.items():
        # every named point is a drawn node (to the tolerance) of some curve
        assert min(np.hypot((pxi - a) / span, ppsi - b) for a, b in nodes) <= LINE_TOLERANCE, label


def test_simplify_lines_keeps_other_columns():
    d = {"a": {"xs": [np.linspace(0, 1, 9)], "ys": [np.zeros(9)], "name": ["AB"]}, "b": {}}
    out = simplify_lines(d, 1e-3, 1e-3)
    assert out["a"]["name"] == ["AB"] and out["b"] == {}
    np.testing.assert_array_equal(out["a"]["xs"][0], [0.0, 1.0])

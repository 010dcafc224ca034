"""Exact checks of the declarations in :mod:`segcore.params`, over every parameter and problem."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from segcore.flux import FLUXES
from segcore.params import PARAMETERS, PROBLEMS, ParamSet, check_integer, check_number

NUMBERS = [p for p in PARAMETERS.values() if p.kind == "number"]
INTEGERS = [p for p in PARAMETERS.values() if p.kind == "integer"]


@pytest.mark.parametrize("p", PARAMETERS.values(), ids=lambda p: p.name)
def test_declaration_is_consistent(p):
    assert p.name and p.label, "every parameter has a name and a UI label"
    if p.default is not None:
        assert p.check(p.default) == p.default
    lo, hi = p.soft_bounds
    if p.kind in ("number", "integer") and p.soft is not None:
        blo, bhi = p.bounds
        assert blo is None or lo >= blo
        assert bhi is None or hi <= bhi


@pytest.mark.parametrize("p", NUMBERS + INTEGERS, ids=lambda p: p.name)
@pytest.mark.parametrize("bad", [True, False, None, "0.5", math.nan, math.inf, -math.inf, [0.5]])
def test_numbers_refuse_non_numbers(p, bad):
    with pytest.raises(ValueError, match=p.name):
        p.check(bad)


@pytest.mark.parametrize("p", NUMBERS, ids=lambda p: p.name)
def test_number_bounds_are_exact(p):
    lo, hi = p.bounds
    if lo is not None:
        below = float(np.nextafter(lo, -np.inf))
        with pytest.raises(ValueError, match=p.name):
            p.check(below)
        if p.open_lo:
            with pytest.raises(ValueError, match=p.name):
                p.check(lo)
        else:
            assert p.check(lo) == lo
        above = float(np.nextafter(lo, np.inf))
        assert p.check(above) == above
    if hi is not None:
        with pytest.raises(ValueError, match=p.name):
            p.check(float(np.nextafter(hi, np.inf)))
        if p.open_hi:
            with pytest.raises(ValueError, match=p.name):
                p.check(hi)
        else:
            assert p.check(hi) == hi
    # every number declared is bounded: no 1e308 reaches a computation
    assert lo is not None and hi is not None, f"{p.name} must have finite bounds"


@pytest.mark.parametrize("p", NUMBERS + INTEGERS, ids=lambda p: p.name)
def test_parse_round_trips_and_refuses_text(p):
    lo, hi = p.bounds
    v = p.default if p.default is not None else (lo + hi) / 2
    v = p.check(v if p.kind == "number" else int(v))
    assert p.parse(repr(v)) == v
    assert p.parse(f"  {v!r} ") == v
    for text in ["", "nan", "inf", "-inf", "1e400", "true", "0x10", "abc", "1" * 250]:
        with pytest.raises(ValueError, match=p.name):
            p.parse(text)


@pytest.mark.parametrize("p", INTEGERS, ids=lambda p: p.name)
def test_integers_accept_integral_values_only(p):
    lo, hi = p.bounds
    assert p.parse(str(int(lo))) == int(lo)
    assert p.parse(f"{float(lo):e}") == int(lo)  # "2.000000e+00"
    with pytest.raises(ValueError, match=p.name):
        p.parse(str(int(lo) + 0.5))
    with pytest.raises(ValueError, match=p.name):
        p.parse(str(int(hi) + 1))
    with pytest.raises(ValueError, match=p.name):
        p.parse("9" * 40)


def test_check_helpers():
    assert check_number("x", 1, 0, 1) == 1.0
    with pytest.raises(ValueError, match=r"x must be a finite number in \(0, 1\]"):
        check_number("x", 0.0, 0, 1, open_lo=True)
    assert check_integer("k", 3.0, 1, 5) == 3
    with pytest.raises(ValueError, match=r"k must be an integer in \[1, 5\]"):
        check_integer("k", 6, 1, 5)
    with pytest.raises(ValueError, match="k"):
        check_integer("k", True, 0, 5)


def test_family_choices_are_the_registered_fluxes():
    assert set(PARAMETERS["family"].choices) == set(FLUXES)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_problem_defaults_give_a_frozen_hashable_paramset(name):
    prob = PROBLEMS[name]
    assert prob.name == name and prob.title
    assert len(set(prob.names)) == len(prob.names), "a parameter declared twice"
    ps = prob.values()
    assert isinstance(ps, ParamSet) and ps.problem == name
    assert dict(ps) == prob.defaults()
    again = prob.values(**prob.defaults())
    assert ps == again and hash(ps) == hash(again)
    assert {ps: 1}[again] == 1  # usable as a cache key
    assert pickle.loads(pickle.dumps(dict(ps))) == dict(ps)
    with pytest.raises(TypeError):
        ps["x"] = 1  # type: ignore[index]
    with pytest.raises(ValueError, match="unknown: zz"):
        prob.values(zz=1)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_problem_values_validate_every_parameter(name):
    prob = PROBLEMS[name]
    for p in prob.params:
        if p.kind in ("number", "integer"):
            with pytest.raises(ValueError, match=p.name):
                prob.values(**{p.name: math.nan})
        elif p.kind == "choice":
            with pytest.raises(ValueError, match=p.name):
                prob.values(**{p.name: "no-such-choice"})


def test_paramset_replace_revalidates():
    ps = PROBLEMS["homogeneous"].values(phi0=0.3)
    assert ps.replace(phi0=0.4)["phi0"] == 0.4
    assert ps["phi0"] == 0.3
    with pytest.raises(ValueError, match="phi0"):
        ps.replace(phi0=1.5)


def test_problem_specific_defaults():
    # the shear box of part 3 fig. 5(c) runs at S_r = 0.03 with a slider up to 0.2
    sb = PROBLEMS["shearbox"]["Sr"]
    assert (sb.default, sb.soft_bounds[1]) == (0.03, 0.2)
    assert sb.bounds == PARAMETERS["Sr"].bounds  # the hard range is the catalogue's
    assert PROBLEMS["homogeneous"]["Sr"] is PARAMETERS["Sr"]


def test_max_work_declaration_is_the_budget_default():
    from segcore.budget import DEFAULT_MAX_WORK, MAX_WORK_LIMIT

    assert PARAMETERS["max_work"].default == DEFAULT_MAX_WORK
    assert PARAMETERS["max_work"].bounds == (1.0, MAX_WORK_LIMIT)

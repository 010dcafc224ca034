"""The exploratory (r, θ) cone solver: axisymmetric limit, mass, seeded perturbations."""

from __future__ import annotations

import numpy as np
import pytest

from segcore.cone.sim2d import ConeSimulation2D, front_modulation
from segcore.cone.simulation import ConeSimConfig, ConeSimulation

CFG = ConeSimConfig(Q=20e-6, t_end=2.0, n=60, R=0.2)


def test_axisymmetric_limit_matches_1d_solver():
    r2 = ConeSimulation2D(CFG, n_theta=4).run(2.0, dt_out=0.5)
    r1 = ConeSimulation(CFG).run()
    assert np.abs(r2.ut).max() == 0.0  # no azimuthal motion without a seed
    assert np.ptp(r2.h[-1], axis=0).max() == 0.0  # identical in every θ-cell
    # same equations, different time steps (the 2D step also obeys the azimuthal CFL)
    np.testing.assert_allclose(r2.h[-1][0], r1.h[-1], atol=0.03 * r1.h[-1].max())
    mean, rel = front_modulation(r2)
    dr = CFG.R / CFG.n
    assert abs(mean[-1] - r1.r_front[-1]) < 1.5 * dr
    assert rel[-1] == 0.0


def test_seeded_run_conserves_mass_and_total_flux():
    wedge = np.pi / 8
    sim = ConeSimulation2D(CFG, n_theta=8, wedge=wedge, seed=0.1, rng_seed=3)
    assert sim.q_in.mean() == pytest.approx(CFG.Q / (2 * np.pi * CFG.r0), rel=1e-12)
    res = sim.run(1.5, dt_out=0.5)
    assert res.mass_error < 1e-12
    expect = CFG.Q * 1.5 * np.cos(CFG.material.zeta) * wedge / (2 * np.pi)
    assert sim.mass_in == pytest.approx(expect, rel=1e-12)
    assert res.h.min() >= 0.0
    assert np.abs(res.ut).max() > 0  # the modulation drives azimuthal flow
    _, rel = front_modulation(res)
    assert rel[-1] > 0


@pytest.mark.parametrize(
    ("kw", "name"),
    [({"n_theta": 2}, "n_theta"), ({"wedge": 0.0}, "wedge"), ({"seed": 1.5}, "seed")],
)
def test_bad_2d_options(kw, name):
    with pytest.raises(ValueError, match=name):
        ConeSimulation2D(CFG, **kw)


def test_restarted_runs_keep_mass_accounting():
    sim = ConeSimulation2D(CFG, n_theta=4, seed=0.05)
    a = sim.run(0.5, dt_out=0.5)
    b = sim.run(1.0, dt_out=0.5)
    assert a.mass_error < 1e-12 and b.mass_error < 1e-12


def test_heterogeneous_bed_conserves_mass_and_breaks_symmetry():
    sim = ConeSimulation2D(CFG, n_theta=8, bed_noise=0.02, rng_seed=5)
    assert np.ptp(sim.fric) > 0 and np.abs(sim.fric - 1).max() <= 0.02
    res = sim.run(1.0, dt_out=0.5)
    assert res.mass_error < 1e-12
    assert np.abs(res.ut).max() > 0
    with pytest.raises(ValueError, match="bed_noise"):
        ConeSimulation2D(CFG, bed_noise=0.7)

"""Granular spreading on a cone: part 5 of Gajjar's thesis (*Radial monodisperse fingering*).

* :mod:`~segcore.cone.data` — Tables A–C as package data;
* :mod:`~segcore.cone.material` — μ(I) (1.5), I₀ (1.6b), I_ζ (5.50), h_stop, h_start and the
  Pouliquen–Forterre basal friction;
* :mod:`~segcore.cone.steady` — the steady axisymmetric theory of §5.3, (5.53)–(5.64);
* :mod:`~segcore.cone.fits` — least-squares fits of Tables B and C;
* :mod:`~segcore.cone.simulation` — the time-dependent axisymmetric depth-averaged model of §5.4;
* :mod:`~segcore.cone.sim2d` — an exploratory (r, θ) version on a periodic wedge;
* :mod:`~segcore.cone.bidisperse` — bidisperse spreading, (5.84)–(5.85) (§5.5);
* :mod:`~segcore.cone.fingering` — seeded azimuthal modes: the fingering-onset test of §5.3.3.
"""

from __future__ import annotations

from .data import load_channel_widths, load_fingering_runs, load_parameters, table_a_si
from .fits import ConeFit, LinearFit, cone_fit, linear_fit, width_stats
from .material import Material, table_a_material
from .sim2d import ConeSimulation2D, front_modulation
from .simulation import ConeSimConfig, ConeSimResult, ConeSimulation, simulate
from .steady import METRICS, SteadyCone, bagnold_velocity, h_crit_from_slope, theory_slope

__all__ = [
    "ConeFit",
    "ConeSimConfig",
    "ConeSimResult",
    "ConeSimulation",
    "ConeSimulation2D",
    "METRICS",
    "LinearFit",
    "Material",
    "SteadyCone",
    "bagnold_velocity",
    "cone_fit",
    "front_modulation",
    "h_crit_from_slope",
    "linear_fit",
    "load_channel_widths",
    "load_fingering_runs",
    "load_parameters",
    "simulate",
    "table_a_material",
    "table_a_si",
    "theory_slope",
    "width_stats",
]

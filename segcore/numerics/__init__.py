"""Finite-volume solvers for the segregation–remixing equation (parts 2–4 of the reference).

- :func:`march_xi` — the steady inflow problems, marched in ξ (part 2, (4.3));
- :func:`solve_shearbox` — the time-dependent shear box with diffusion (part 3, (3.2)–(3.3));
- :func:`solve_2d` — (x, z, t) segregation in a shear flow, breaking-wave formation
  (part 4, (1.1));
- :func:`diffusive_wave` — the steady breaking wave with remixing D_r > 0, relaxed from the
  exact D_r = 0 wave (part 4 (1.1));
- :func:`run_problem` — the named problems with their exact references (CLI, sweeps).

The flux is the exact Godunov flux (:func:`godunov_flux`, :class:`GodunovKernel`), the
reconstruction MUSCL with TVD limiters, the time step SSP Runge–Kutta with implicit
diffusion; the schemes are conservative to round-off and keep 0 ≤ φ ≤ 1.
"""

from .godunov import GodunovKernel, cell_averages, godunov_flux, march_xi_first_order
from .loop import Evolution, evolve
from .march import inflow_cells, march_xi
from .problems import PROBLEMS, run_problem
from .schemes import DEFAULT_SCHEME, SCHEME_NAMES, parse_scheme
from .shearbox import box_height, solve_shearbox
from .solver2d import solve_2d, wave_speed
from .wave_diffusion import DiffusiveWave, diffusive_wave

__all__ = [
    "GodunovKernel",
    "godunov_flux",
    "march_xi_first_order",
    "cell_averages",
    "Evolution",
    "evolve",
    "march_xi",
    "inflow_cells",
    "solve_shearbox",
    "box_height",
    "solve_2d",
    "wave_speed",
    "diffusive_wave",
    "DiffusiveWave",
    "run_problem",
    "PROBLEMS",
    "SCHEME_NAMES",
    "DEFAULT_SCHEME",
    "parse_scheme",
]

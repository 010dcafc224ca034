# %% [markdown]
# # Finite volumes against the exact solution
#
# The ξ-march of the finite-volume lab solves the same conservation law independently; its L1
# distance from the exact solution falls as the grid is refined.

# %%
from segcore.numerics import run_problem

for n in (100, 200, 400):
    out = run_problem("homogeneous", n=n, scheme="godunov", gamma=0.9, phi0=0.5, Sr=0.5, xi=2.0)
    print(f"n = {n:4d}: L1 = {out['l1_error']:.3e}, mass drift = {out['mass_drift']:.1e}")

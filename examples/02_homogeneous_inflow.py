# %% [markdown]
# # Homogeneous inflow (part 2 §5, figs 7–9)
#
# A homogeneous mixture φ₀ enters at ξ = 0. Depending on γ and φ₀ the solution is a
# three-shock, a semi-shock–fan or a fan structure; point F, at ξ_F of (5.14), is where the
# mixture is completely segregated.

# %%
from segcore.inflow.homogeneous import homogeneous

for gamma in (0.0, 0.5, 0.9):
    sol = homogeneous(0.5, Sr=1.0, gamma=gamma)
    print(f"gamma = {gamma}: {sol.structure:>15}, xi_F = {sol.values['xi_F']:.4f}")

# %% [markdown]
# The solution is a vectorised function of (ξ, ψ), and of (x, z) once a velocity profile is
# chosen (here Bagnold, (6.34)):

# %%
import numpy as np

from segcore.profiles import parse_profile

sol = homogeneous(0.5, Sr=1.0, gamma=0.9)
psi = np.linspace(0.0, 1.0, 5)
print("phi(xi=1, psi) =", np.round(sol.phi(np.ones_like(psi), psi), 4))
print("phi(x=1, z)    =", np.round(sol.phi_xz(np.ones_like(psi), psi, parse_profile("bagnold")), 4))

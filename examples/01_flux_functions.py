# %% [markdown]
# # Segregation flux functions (part 2 §2–3)
#
# The cubic flux F(φ) = A_γ φ(1 − φ)(1 − γφ) of (3.4), with A_γ from (3.5), is asymmetric
# for γ > 0 and −F is non-convex for γ > 1/2. This script prints the special points of fig. 3.

# %%
from segcore.flux import FLUXES, CubicFlux, make_flux

flux = CubicFlux(0.9)
print(f"gamma = 0.9: phi_max = {flux.phi_max:.4f}, phi_inf = {flux.phi_inf:.4f}")
assert round(flux.phi_inf, 3) == 0.704  # part 2 §3, fig. 3

# %% [markdown]
# Every registered family (the registry is `segcore.flux.FLUXES`) with its defaults:

# %%
for name, (_, defaults) in FLUXES.items():
    f = make_flux(name, **defaults)
    print(f"{name:>11}: F(0.5) = {float(f.F(0.5)):.4f}, max at phi = {f.phi_max:.4f}")

# %% [markdown]
# # Shear box (part 3 §3.2)
#
# The segregation time t̂_s of an initially mixed box (3.7)–(3.10), and the steady balance of
# segregation and diffusive remixing (3.12)–(3.18).

# %%
import numpy as np

from segcore.shearbox import segregation_time, steady_profile

for Phi in (0.25, 0.5, 0.75):
    print(f"Phi = {Phi}: t_s = {float(segregation_time(Phi, Sr=1.0, kappa=0.89)):.4f}")

# fig. 5(c): S_r = 0.03, S_r/D_r = 29.6
z, phi, _ = steady_profile(0.5, Sr=0.03, Dr=0.03 / 29.6, kappa=0.89, n=401)
print("steady phi(z) =", np.round(phi[::100], 4), "at z =", z[::100])
mean = np.trapezoid(phi, z)
print(f"mean concentration = {mean:.4f} (the box holds Phi = 0.5)")
assert abs(mean - 0.5) < 1e-3  # mass of small particles is conserved

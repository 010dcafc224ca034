# %% [markdown]
# # Normally graded inflow (part 2 §6, figs 10–13)
#
# Large particles below ψ_A, small above. For γ > 1/2 a non-centred fan and a semi-shock can
# appear. The ratio ξ_C/ξ_B of the positions of C and B depends on γ only and so measures it.

# %%
from segcore.inflow.graded import graded

sol = graded(0.5, Sr=1.0, gamma=0.9)
v = sol.values
print(sol.structure, f"xi_B = {v['xi_B']:.4f}, xi_C = {v['xi_C']:.4f}, xi_F = {v['xi_F']:.4f}")
print("named points:", {k: tuple(round(c, 4) for c in p) for k, p in sol.points.items()})

# %% [markdown]
# With the Bagnold profile, ψ_A = 0.5 maps to z_A = 0.676 (fig. 13 caption):

# %%
from segcore.profiles import parse_profile

phys = sol.to_physical(parse_profile("bagnold"))
print(f"z_A = {phys.points['A'][1]:.3f}")
assert round(phys.points["A"][1], 3) == 0.676

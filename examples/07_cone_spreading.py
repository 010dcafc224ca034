# %% [markdown]
# # Spreading on a cone (part 5)
#
# The steady depth-averaged theory of a flow fed at the apex of a cone, with the friction
# law and the measured material parameters of Table A.

# %%
import numpy as np

from segcore.cone.steady import SteadyCone

cone = SteadyCone(Q=15e-6)
r = np.array([0.05, 0.1, 0.2])
print("thickness h(r) [mm] =", np.round(1e3 * cone.h(r), 3))

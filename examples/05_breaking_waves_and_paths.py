# %% [markdown]
# # Breaking size-segregation waves and particle paths (part 4)
#
# In a frame moving with the wave, large particles rise, are carried forward, are overrun and
# sink again: the recirculation of a breaking wave (lens or lens-tail structure).

# %%
from segcore.waves.breaking import breaking_wave
from segcore.waves.paths import recirculation_times

wave = breaking_wave(gamma=0.9, alpha=0.5, Hup=0.9, Hdown=0.1, Sr=1.0)
print(wave.structure, sorted(wave.points))

# %%
z_R = wave.values["z_R"]  # large particles below z_R recirculate (part 4 §3)
print(f"z_R = {z_R:.3f}, lens length = {wave.values['lens_length']:.4f}")
times = recirculation_times(wave, "large", [0.2, 0.3, 0.4])
print("large-particle recirculation times:", times)

"""Skalak law: W = G_s/4 (I1^2 + 2 I1 - 2 I2 + C I2^2); C = 1 gives nu_s = 1/2."""
# Skalak, Tozeren, Zarda & Chien (1973). Area-dilation modulus K_s = G_s (1 + 2 C).
from membrane_kinematics import *

C = Constant(cell)  # area-dilation parameter

# Default values of this law's constants (read by the build into `capsule laws`
# and the scene key capsule.law_parameters).
parameters = {"C": 1.0}
# Positive area-dilation modulus K_s = G_s (1 + 2 C): C > -1/2. Red blood cell models use
# C of order 10 to 1000; beyond 1e5 the wall is area-incompressible for any dt.
parameter_ranges = {"C": (-0.5, 1e5)}

W = G_s / 4 * (I1 ** 2 + 2 * I1 - 2 * I2 + C * I2 ** 2)

R_s, M, tensions = membrane_forms(W)
forms = [R_s, M]
expressions = [(tensions, tension_points)]

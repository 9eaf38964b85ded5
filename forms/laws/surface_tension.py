"""Liquid interface (a drop): W = G_s Js, an isotropic tension G_s at any stretch, no shear resistance."""
from membrane_kinematics import *

# A constant interfacial tension gamma = G_s: the energy is gamma times the current area,
# per unit reference area gamma * Js; its tension is gamma in every direction (also at the
# reference: the wall is loaded at rest, 2 gamma H n, the Laplace pressure). Its small-
# strain shear modulus is 0, so Ca_s here is mu gamma_dot ell / gamma, a drop's capillary
# number. A check of volume conservation under a large isotropic tension (issue 36).
W = G_s * Js

R_s, M, tensions = membrane_forms(W)
forms = [R_s, M]
expressions = [(tensions, tension_points)]

"""Generalized Hooke law (Eq. 7, nu = 1/2, integrated through the thickness): nu_s = 1/2."""
# Surface form of Eq. 7 with nu_s = nu = 1/2: S = 2 G_s (E + nu_s/(1-nu_s) tr(E) P),
# i.e. W = G_s (E:E + nu_s/(1-nu_s) tr(E)^2). Area-dilation modulus K_s = 3 G_s.
from membrane_kinematics import *

nu_s = 0.5
W = G_s * (inner(E, E) + nu_s / (1 - nu_s) * tr(E) ** 2)

R_s, M, tensions = membrane_forms(W)
forms = [R_s, M]
expressions = [(tensions, tension_points)]

"""Neo-Hookean membrane (incompressible 3D rubber): W = G_s/2 (l1^2 + l2^2 + 1/(l1^2 l2^2) - 3)."""
from membrane_kinematics import *

W = G_s / 2 * (tr(Cs) + 1 / Js2 - 3)

R_s, M, tensions = membrane_forms(W)
forms = [R_s, M]
expressions = [(tensions, tension_points)]

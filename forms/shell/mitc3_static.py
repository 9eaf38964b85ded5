"""Static shell problem with MITC3 tying: unknown w = (u, d, gamma_s, p) (d: director)."""
from shell_kinematics import *

element = MixedElement([P1v3, P1v3, N1, N1])
w = Coefficient(element)
dw = TrialFunction(element)
w_ = TestFunction(element)
u, d, gamma_s, p = split(w)

f_area = Constant(cell, shape=(3,))  # force per unit reference area (e.g. gravity)
pressure = Constant(cell)            # pressure along the cell normal CellNormal

Pi = shell_energy(u, d, gamma_s, p) - (inner(f_area, u) + pressure * inner(N, u)) * dx_s
F_res = derivative(Pi, w, w_)
J = derivative(F_res, w, dw)
forms = [F_res, J]

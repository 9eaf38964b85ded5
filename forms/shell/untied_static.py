"""Static shell problem without tying (shear strain taken from zeta): w = (u, d).
Kept as the named variant that shows shear locking."""
from shell_kinematics import *

element = MixedElement([P1v3, P1v3])
w = Coefficient(element)
dw = TrialFunction(element)
w_ = TestFunction(element)
u, d = split(w)

f_area = Constant(cell, shape=(3,))
pressure = Constant(cell)

Pi = shell_energy(u, d) - (inner(f_area, u) + pressure * inner(N, u)) * dx_s
F_res = derivative(Pi, w, w_)
J = derivative(F_res, w, dw)
forms = [F_res, J]

"""Static shell problem, Duran-Liberman variant: rotations in P2 (P1 plus edge bubbles),
shear strain and multiplier in N1curl tied by edge moments. Locking free for plates
(Duran & Liberman 1992, Math. Comp. 58); same kinematics and material as MITC3."""
from shell_kinematics import *

element = MixedElement([P1v3, P2v3, N1, N1])
w = Coefficient(element)
dw = TrialFunction(element)
w_ = TestFunction(element)
u, d, gamma_s, p = split(w)

f_area = Constant(cell, shape=(3,))
pressure = Constant(cell)

Pi = shell_energy(u, d, gamma_s, p, edge_moment=True) \
    - (inner(f_area, u) + pressure * inner(N, u)) * dx_s
F_res = derivative(Pi, w, w_)
J = derivative(F_res, w, dw)
forms = [F_res, J]

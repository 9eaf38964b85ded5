"""Shell wall of the capsule (Eq. 24): the flow gives the mid-surface displacement u;
Newton solves R_theta(u, w) = 0 (Eq. 24b) for w = (d, gamma_s, p) (director
and MITC3 tying fields), then M q = R_s (Eq. 24a) gives the load."""
from shell_kinematics import *

element = MixedElement([P1v3, N1, N1])
w = Coefficient(element)
dw = TrialFunction(element)
w_ = TestFunction(element)
d, gamma_s, p = split(w)

u = Coefficient(P1v3)        # mid-surface displacement u_s (from Eq. 15)
v = TestFunction(P1v3)       # virtual mid-surface displacement
q_trial = TrialFunction(P1v3)

Pi = shell_energy(u, d, gamma_s, p)
R_w = derivative(Pi, w, w_)   # Eq. 24b and the tying equations
J_w = derivative(R_w, w, dw)
R_s = derivative(Pi, u, v)    # Eq. 24a right side {R}_s
F_u = P + grad(u)
Js = sqrt(0.5 * (tr(F_u.T * F_u) ** 2 - tr((F_u.T * F_u) * (F_u.T * F_u))))
M = inner(q_trial, v) * Js * dx(metadata={"quadrature_degree": 2})  # [M]_s, deformed surface
tensions = membrane_tensions(u, d, gamma_s)

forms = [R_w, J_w, R_s, M]
expressions = [(tensions, [[1.0 / 3.0, 1.0 / 3.0]])]

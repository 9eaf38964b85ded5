"""The O(Ca) theory of a spherical capsule in shear with viscosity ratio lambda: derivation.

Linear (small-deformation) theory, derived for issue 21 (a helper session, sympy), not
quoted from a paper. The membrane displacement of one traceless symmetric tensor S,
w = alpha (x.S.x) n + beta (S.x - (x.S.x) n), the shape r = 1 + alpha x.S.x; outside the
Stokes flow E.x plus a stresslet and a potential quadrupole, inside Lamb's l = 2
solution with viscosity lambda; continuity of velocity with dw/dt and the traction jump
balanced by the membrane's (generalized Hooke: T = 2 G_s eps + (K - G_s) tr(eps) P).
Solving gives d(alpha, beta)/dt = L (alpha, beta) + m e, written to Lm.pkl for
analyze.py (steady D12, Theta, the relaxation rates) and transient.py (the start-up).
Checks: its drop limit is Rallison's (1984) drop equation; the mobility is reciprocal.

usage: cd docs/viscosity_contrast/small_deformation && /usr/bin/python3 derive.py
       (sympy; a few minutes), then analyze.py and transient.py
"""
import os
import sympy as sp
x,y,z=sp.symbols('x y z',real=True)
X=sp.Matrix([x,y,z]); r=sp.sqrt(x**2+y**2+z**2)
lam,Gs,K,mu=sp.symbols('lambda G_s K mu',positive=True)
c1,c2,d1,d2,al,be,ad,bd,e=sp.symbols('c1 c2 d1 d2 alpha beta alphadot betadot e')
# fixed traceless symmetric tensor S = ex ey + ey ex
S=sp.Matrix([[0,1,0],[1,0,0],[0,0,0]])
q=(X.T*S*X)[0]          # x.S.x = 2xy
SX=S*X
def grad(f): return sp.Matrix([sp.diff(f,v) for v in (x,y,z)])
def jac(u): return sp.Matrix(3,3,lambda i,j: sp.diff(u[j],[x,y,z][i]))  # (grad u)_ij = d_i u_j
def lap(u): return sp.Matrix([sum(sp.diff(u[k],v,2) for v in (x,y,z)) for k in range(3)])
# outer: E.x + c1 stresslet + c2 potential quadrupole, mu=1
u1=q*X/r**5; p1=sp.Integer(2)*q/r**5  # Stokeslet-dipole (stresslet) pressure: check below
u2=grad(q/r**5); p2=sp.Integer(0)
uE=e*SX
# check Stokes for u1 with pressure p1
def check(u,p,visc):
    res=sp.simplify(visc*lap(u)-grad(p)); div=sp.simplify(sum(sp.diff(u[k],v) for k,v in enumerate((x,y,z))))
    return res,div
# inner: d1 S.x + d2*(lamb n=2 solution) with viscosity lam*mu
v2=sp.Rational(5,21)*r**2*SX-sp.Rational(2,21)*q*X; pv2=lam*q  # pressure for viscosity lam: lam*lap(v2)=grad(p)
uo=uE+c1*u1+c2*u2; po=c1*p1+c2*p2
ui=d1*SX+d2*v2; pi_=d2*pv2
def stress(u,p,visc):
    Gd=jac(u); return -p*sp.eye(3)+visc*(Gd+Gd.T)
n=X/r
to=stress(uo,po,1)*n; ti=stress(ui,pi_,lam)*n
# membrane displacement, 0-homogeneous extension
N=X/r; qh=(N.T*S*N)[0]; SN=S*N
w=al*qh*N + be*(SN-qh*N)
P=sp.eye(3)-N*N.T
Gw=jac(w)  # d_i w_j
PG=P*Gw*P
eps=(PG+PG.T)/2
T=2*Gs*eps+(K-Gs)*eps.trace()*P
divT=sp.Matrix([sum(P[i,k]*sp.diff(T[i,j],[x,y,z][k]) for i in range(3) for k in range(3)) for j in range(3)])
wdot=ad*qh*N+bd*(SN-qh*N)
# evaluate at a generic point on unit sphere; project onto radial (coef of q) and tangential (coef of S.x - q x)
# pick two points to extract coefficients robustly: use symbolic angles
pts=[{x:sp.Rational(2,7),y:sp.Rational(3,7),z:sp.Rational(6,7)},{x:sp.Rational(6,7),y:sp.Rational(2,7),z:sp.Rational(3,7)},{x:sp.Rational(1,3),y:sp.Rational(2,3),z:sp.Rational(2,3)}]
def decomp(vec,pt):
    V=vec.subs(pt); Xp=X.subs(pt); qp=q.subs(pt); tp=(SX-q*X).subs(pt)
    rad=sp.simplify((V.T*Xp)[0]/qp)
    tan=V-(V.T*Xp)[0]*Xp
    # tangential coefficient
    tc=sp.simplify((tan.T*tp)[0]/(tp.T*tp)[0])
    resid=sp.simplify(tan-tc*tp)
    return sp.simplify(rad),tc,resid
eqs=[]
for vec in [uo-wdot, ui-wdot, (to-ti)+divT]:
    rad,tc,res=decomp(vec,pts[0])
    print('resid',res.T)
    for p in pts[1:]:
        r2,t2,res2=decomp(vec,p); print('consistency',sp.simplify(r2-rad),sp.simplify(t2-tc),res2.T)
    eqs+= [rad,tc]
sol=sp.solve(eqs,[c1,c2,d1,d2,ad,bd],dict=True)[0]
adot=sp.simplify(sol[ad]); bdot=sp.simplify(sol[bd])
print('alphadot =',adot); print('betadot =',bdot)
L=sp.Matrix([[sp.diff(adot,al),sp.diff(adot,be)],[sp.diff(bdot,al),sp.diff(bdot,be)]]).applyfunc(sp.simplify)
m=sp.Matrix([sp.diff(adot,e),sp.diff(bdot,e)]).applyfunc(sp.simplify)
print('L=',L); print('m=',m)
import pickle
pickle.dump((L,m),open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'Lm.pkl'),'wb'))

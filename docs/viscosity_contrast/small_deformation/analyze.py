"""The O(Ca) results from derive.py's L and m: D12 (independent of lambda), Theta - pi/4
(nu_s = 1/2: -(209 lambda + 276) Ca / 240), the two relaxation rates of the l = 2 mode.

usage: /usr/bin/python3 analyze.py   (after derive.py)
"""
import os
import sympy as sp, pickle
L,m=pickle.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'Lm.pkl'),'rb'))
lam,Gs,K=sp.symbols('lambda G_s K',positive=True)
Ca,nu=sp.symbols('Ca nu_s',positive=True)
print('det(-L)=',sp.factor((-L).det()))
Minv=(-L).inv().applyfunc(sp.factor)
v=(Minv*m).applyfunc(sp.factor)
print('(-L)^-1 m =',v.T)
# gamma=Ca*Gs (mu=a=1), e=gamma/2
D=sp.factor(v[0]*Ca*Gs/2)
print('D12 =',D)
Dnu=sp.factor(D.subs(K,Gs*(1+nu)/(1-nu)))
print('D12(nu_s) =',Dnu)
w=(Minv*v).applyfunc(sp.factor)
dth=sp.factor(-(Ca*Gs/2)*w[0]/v[0])
print('Theta - pi/4 =',dth)
print('Theta - pi/4 (nu_s)=',sp.factor(dth.subs(K,Gs*(1+nu)/(1-nu))))
dth3=sp.factor(dth.subs(K,3*Gs)); print('nu_s=1/2 (K=3Gs): Theta-pi/4 =',dth3)
print('  /pi:',sp.factor(dth3/sp.pi))
for l in [0,sp.Rational(1,5),1,5,10]:
    print(' lambda=',l,' dTheta/Ca=',sp.nsimplify(dth3.subs(lam,l)/Ca), float(dth3.subs(lam,l)/Ca), ' dTheta/pi /Ca=',float(dth3.subs(lam,l)/Ca/sp.pi))
print('ratio beta/alpha static:',sp.factor(v[1]/v[0]))
# eigenvalues of -L  (rates in units of Gs/(mu a))
ev=(-L).subs(K,3*Gs).eigenvals()
for k in ev: print('rate:',sp.simplify(k/Gs))
trL=sp.factor((-L).trace()); print('tr(-L)=',trL)

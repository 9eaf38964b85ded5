"""The start-up of D12 from rest in the O(Ca) theory (derive.py's L and m): the weights
and times of the two decaying modes, and the exact linear steady state with rotation.

usage: /usr/bin/python3 transient.py   (after derive.py)
"""
import os
import sympy as sp, pickle, mpmath as mp
L,m=pickle.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'Lm.pkl'),'rb'))
lam,Gs,K=sp.symbols('lambda G_s K',positive=True)
def mats(lv,Kv=3):
    Ln=mp.matrix([[float(L[i,j].subs({lam:lv,Gs:1,K:Kv})) for j in range(2)] for i in range(2)])
    mn=mp.matrix([float(m[i].subs({lam:lv})) for i in range(2)])
    return Ln,mn
print("nu_s=1/2 (K=3Gs). Units: mu=a=1, Gs=1 so gamma=Ca. Times reported as gamma*t / Ca")
for lv in [0,0.2,1,5,10]:
    Ln,mn=mats(lv)
    E,V=mp.eig(-Ln)
    # weights of modes for step response (no rotation) in alpha: v(t)=vinf - sum_i c_i V_i exp(-r_i t)
    vinf=mp.lu_solve(-Ln,mn)
    c=mp.lu_solve(V,vinf)
    w=[ (c[i]*V[0,i])/vinf[0] for i in range(2)]
    taus=[1/E[i] for i in range(2)]
    # effective mean time (first moment) = sum w_i tau_i
    print(f"lambda={lv}: rates(-L)= {[float(e) for e in E]}, gamma*tau_i/Ca={[float(t) for t in taus]}, alpha-weights={[float(x) for x in w]}, sum w*tau={float(sum(w[i]*taus[i] for i in range(2))):.4f}")
# exact linear steady state in lab frame (with rotation), complex solve
print()
def steady(lv,Ca,Kv=3):
    Ln,mn=mats(lv,Kv)
    g=Ca  # Gs=1
    A=mp.matrix(2,2)
    for i in range(2):
        for j in range(2):
            A[i,j]=-Ln[i,j]-(1j*g if i==j else 0)
    z=mp.lu_solve(A,mn*(g/2))
    za=z[0]
    D=abs(za); th=0.5*mp.atan2(za.real,za.imag)
    return D,th
for lv in [0.2,1,5,10]:
    for Ca in [0.01,0.05,0.1,0.2,0.4,0.6]:
        D,th=steady(lv,Ca)
        print(f"lambda={lv} Ca={Ca}: linear-model D={float(D):.4f} (25/12 Ca={25/12*Ca:.4f}), Theta/pi={float(th/mp.pi):.4f}, first-order Theta/pi={0.25-(209*lv+276)/240*Ca/float(mp.pi):.4f}")
# transient from rest in lab frame, with rotation: integrate ODE for 4-vector
def transient(lv,Ca,T=6.0,n=6000,Kv=3):
    Ln,mn=mats(lv,Kv); g=Ca
    # state: v1 (S1 comps alpha,beta), v2 (S2 comps)
    import math
    v1=[0.0,0.0]; v2=[0.0,0.0]
    dt=T/n/g  # T in strain units
    out=[]
    def f(v1,v2):
        d1=[sum(Ln[i,j]*v1[j] for j in range(2)) - g*v2[i] + mn[i]*g/2 for i in range(2)]
        d2=[sum(Ln[i,j]*v2[j] for j in range(2)) + g*v1[i] for i in range(2)]
        return d1,d2
    for k in range(n):
        # RK4
        a1,a2=f(v1,v2)
        b1,b2=f([v1[i]+dt/2*a1[i] for i in range(2)],[v2[i]+dt/2*a2[i] for i in range(2)])
        c1,c2=f([v1[i]+dt/2*b1[i] for i in range(2)],[v2[i]+dt/2*b2[i] for i in range(2)])
        d1,d2=f([v1[i]+dt*c1[i] for i in range(2)],[v2[i]+dt*c2[i] for i in range(2)])
        v1=[v1[i]+dt/6*(a1[i]+2*b1[i]+2*c1[i]+d1[i]) for i in range(2)]
        v2=[v2[i]+dt/6*(a2[i]+2*b2[i]+2*c2[i]+d2[i]) for i in range(2)]
        out.append(((k+1)*dt*g, float(mp.sqrt(v1[0]**2+v2[0]**2))))
    return out
print()
for lv in [1,5]:
    for Ca in [0.05,0.1]:
        o=transient(lv,Ca,T=max(6,40*Ca*lv))
        Dinf=o[-1][1]
        t63=next(t for t,D in o if D>=(1-math_e_inv)*Dinf) if False else None
        import math
        t63=next(t for t,D in o if D>=(1-math.exp(-1))*Dinf)
        t90=next(t for t,D in o if D>=0.9*Dinf)
        t99=next(t for t,D in o if D>=0.99*Dinf)
        Dmax=max(D for t,D in o)
        print(f"transient lambda={lv} Ca={Ca}: D_end={Dinf:.4f}, gamma*t(63%)={t63:.3f}, gamma*t(90%)={t90:.3f}, gamma*t(99%)={t99:.3f}, max D/D_end={Dmax/Dinf:.4f}")

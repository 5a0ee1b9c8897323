#!/usr/bin/env python
"""Why each force-axis boundary-value problem linearised about the helix gives its family.

Standalone (sympy + mpmath only, no rodbvp import; about a minute on one core).  Run:

    python docs/derivations/families.py

Every check prints ``OK <label>``; a failed check prints ``FAIL <label>`` and the script
exits with status 1.  docs/FAMILIES.md states the results; this script is their evidence.
Equation labels (``eq:EL12``, ``ckappa0``, ...) are the paper's.

Equations (SPEC section 2): isotropic Kirchhoff rod, chi3 = k3/k, c0 = c3 = 0, S_I = kappa_I,
S3 = s3 = chi3 kappa3, H = -F; E1 = E2 = 0 of ``eq:EL12``; S3' = kappa2 S1 - kappa1 S2;
F1 = -S2' - kappa3 S1 + kappa1 S3, F2 = S1' - kappa3 S2 + kappa2 S3, F3 = -(kappa_i S_i + H - nu);
|F| rho = sqrt(S^2 - J^2), phi' = (|F| S3 - J F3)/(S^2 - J^2), z' = F3/|F|, F J = F.S.

Reduced formulation: states kappa1, kappa1', kappa2, kappa2', nu (constant), phi, z; kappa3
held.  Conditions: three gauges (kappa1(-L/2) = 0 with the helix phased so that theta(-L/2) = 0,
phi(-L/2), z(-L/2)) and four physical ones per problem.

Method.  The helix of tilt alpha, curvature kappa0, torsion tau0 and twist s3 is written with
rational parameters (Q, m, p):

    kappa0 = 2 Q m/(1 + m^2),   2 tau0 - s3 = Q (1 - m^2)/(1 + m^2),   p = tan(alpha/2),

so that Q^2 = kappa0^2 + (2 tau0 - s3)^2 holds identically and every coefficient is a rational
function (m > 1: the '+' root, m < 1: the '-' root, m = 1: the double root; 1/ell, rho0 follow
from kappa0 and p).  The end values cos(QL/2), sin(QL/2) enter the boundary conditions as
symbols c, sn, so a determinant is a polynomial in (c, sn, L) whose factors can be read off.
Checks labelled "numeric" evaluate closed forms at 30 digits (mpmath) at several points.
"""

from __future__ import annotations

import random
import sys

import mpmath
import sympy as sp
from sympy.polys.matrices import DomainMatrix

FAILURES: list[str] = []


def ok(label: str, condition: bool) -> None:
    """Print OK/FAIL for one check and remember failures."""
    condition = bool(condition)
    print(("OK   " if condition else "FAIL ") + label)
    if not condition:
        FAILURES.append(label)


def zero(expr) -> bool:
    """True when a rational function vanishes identically (numerator expands to 0)."""
    return sp.expand(sp.numer(sp.together(sp.sympify(expr)))) == 0


def det(M: sp.Matrix):
    """Exact determinant over the field of rational functions (sympy's polys domains)."""
    dM = DomainMatrix.from_Matrix(M).to_field()
    return dM.domain.to_sympy(dM.det())


def nullspace(M: sp.Matrix) -> list[sp.Matrix]:
    """Exact null space over the field of rational functions."""
    dM = DomainMatrix.from_Matrix(M).to_field()
    basis = dM.nullspace()
    return [sp.Matrix([dM.domain.to_sympy(e) for e in row]) for row in basis.to_Matrix().tolist()] \
        if basis.shape[0] else []


_uh = sp.Symbol("u_half")


def zero_theta(expr, theta) -> bool:
    """True when expr, rational in sin(theta), cos(theta), vanishes identically (half-angle
    substitution sin = 2u/(1+u^2), cos = (1-u^2)/(1+u^2) makes it a rational function)."""
    e = sp.expand_trig(sp.sympify(expr))
    e = e.xreplace({sp.sin(theta): 2 * _uh / (1 + _uh ** 2), sp.cos(theta): (1 - _uh ** 2) / (1 + _uh ** 2)})
    return zero(e)


# ======================================================================================
# 1. The material-frame equations in a frame turning about the tangent at a fixed rate
# ======================================================================================
chi3 = sp.Symbol("chi3", positive=True)
k3, nu, om, th, s, eps = sp.symbols("kappa3 nu omega theta s epsilon", real=True)
u1, u2 = sp.Function("u1")(s), sp.Function("u2")(s)


def d(f, n=1):
    return sp.diff(f, s, n)


def rotate(a, b, angle):
    """Material components from components (a, b) in a frame turned back by ``angle``."""
    return sp.cos(angle) * a + sp.sin(angle) * b, -sp.sin(angle) * a + sp.cos(angle) * b


# kappa = R(theta) u with theta = omega s: u are the bending components in a frame that turns
# about the tangent at the rate omega relative to the material frame; omega = kappa3 - tau0 is
# the Frenet frame (it turns at tau0 relative to the twist-free frame), where the helix is
# u = (0, kappa0).
K1, K2 = rotate(u1, u2, om * s)


def el12(S1, S2, S3, kap3, H):
    """E1, E2 of eq:EL12 for given intrinsic torques (functions of s)."""
    W = K1 * S1 + K2 * S2 + 2 * kap3 * S3 + H - nu
    E1 = -d(S2, 2) - S1 * d(kap3) - 2 * kap3 * d(S1) + d(K1 * S3) - K2 * W + kap3 ** 2 * S2
    E2 = d(S1, 2) - S2 * d(kap3) - 2 * kap3 * d(S2) + d(K2 * S3) + K1 * W - kap3 ** 2 * S1
    return E1, E2


S3_iso = chi3 * k3
H_iso = -((K1 ** 2 + K2 ** 2) / 2 + chi3 * k3 ** 2 / 2)
ok("F1 eq:sym12 for S_I = kappa_I: S3' = kappa2 S1 - kappa1 S2 == 0, so s3 (kappa3) is exactly constant",
   sp.simplify(K2 * K1 - K1 * K2) == 0)
E1, E2 = el12(K1, K2, S3_iso, k3, H_iso)

U1, P1, U2, P2, A1, A2 = sp.symbols("U1 P1 U2 P2 A1 A2", real=True)   # u, u', u''


def to_symbols(e):
    e = e.subs({d(u1, 2): A1, d(u2, 2): A2}).subs({d(u1): P1, d(u2): P2}).subs({u1: U1, u2: U2})
    return e.subs(om * s, th)


Mx, bx = sp.linear_eq_to_matrix([to_symbols(E1), to_symbols(E2)], [A1, A2])
ok("F2 the u'' coefficients of (E1, E2) form a rotation (det = 1): u'' is solvable for every theta",
   zero_theta(Mx.det() - 1, th))
G_theta = [sp.expand(x) for x in Mx.adjugate() * bx]
G1, G2 = [sp.expand(g.subs(th, 0)) for g in G_theta]
ok("F2 the equations for u'' do not depend on theta: autonomous in any frame turning at a constant "
   "rate (isotropy), for every kappa3, nu, omega",
   all(zero_theta(g - g.subs(th, 0), th) for g in G_theta))

# Material-frame kappa, kappa' at the instant theta = 0 (the frames coincide there)
dK1, dK2 = (to_symbols(d(K)).subs(th, 0) for K in (K1, K2))
F1m = -to_symbols(d(K2)) - k3 * to_symbols(K1) + to_symbols(K1) * S3_iso
F2m = to_symbols(d(K1)) - k3 * to_symbols(K2) + to_symbols(K2) * S3_iso
k1m, k2m = to_symbols(K1), to_symbols(K2)
F3m = -(k1m ** 2 + k2m ** 2 + k3 * S3_iso - (k1m ** 2 + k2m ** 2) / 2 - chi3 * k3 ** 2 / 2 - nu)
invariants = {"F^2": F1m ** 2 + F2m ** 2 + F3m ** 2, "F.S": F1m * k1m + F2m * k2m + F3m * S3_iso,
              "S^2": k1m ** 2 + k2m ** 2 + S3_iso ** 2, "F3": F3m}
ok("F2 F^2, F.S, S^2, F3 are theta-independent, hence so are rho, phi', z', |F|, J (eq:rhocyl, eq:phipzp)",
   all(zero_theta(v - v.subs(th, 0), th) for v in invariants.values()))
F2s, FS, S2s, F3s = (sp.expand(v.subs(th, 0)) for v in invariants.values())

# ======================================================================================
# 2. The helix in the Frenet frame
# ======================================================================================
Q, m, p = sp.symbols("Q m p", positive=True)
kap0 = 2 * Q * m / (1 + m ** 2)
beta = Q * (1 - m ** 2) / (1 + m ** 2)           # 2 tau0 - s3
tau0 = kap0 * (1 - p ** 2) / (2 * p)             # tau0 / kappa0 = cot(alpha)
rinv = kap0 * (1 + p ** 2) / (2 * p)             # 1/ell = sqrt(kappa0^2 + tau0^2)
sin_a, cos_a = kap0 / rinv, tau0 / rinv
rho0 = kap0 / rinv ** 2
s3 = 2 * tau0 - beta
kap3 = s3 / chi3
f0 = (s3 - tau0) * rinv                          # eq:f0j0zeta0, f0 = (s3 - tau0)/ell
j0 = (kap0 ** 2 + s3 * tau0) / rinv              # j0 = ell (kappa0^2 + s3 tau0)
zeta0 = kap0 ** 2 / 2 + tau0 * (s3 - tau0)
nu_sym = sp.Symbol("nu0")
helix = {U1: 0, P1: 0, U2: kap0, P2: 0, om: kap3 - tau0, k3: kap3}
ok("parametrisation: p = tan(alpha/2) gives sin alpha, cos alpha; rho0 = sin^2(alpha)/kappa0; "
   "Q^2 = kappa0^2 + (2 tau0 - s3)^2 identically",
   zero(sin_a - 2 * p / (1 + p ** 2)) and zero(cos_a - (1 - p ** 2) / (1 + p ** 2))
   and zero(kap0 - sin_a ** 2 / rho0) and zero(tau0 - sin_a * cos_a / rho0)
   and zero(Q ** 2 - kap0 ** 2 - beta ** 2))
nu_solved = sp.solve(G2.subs(helix).subs(nu, nu_sym), nu_sym)
ok("the helix u = (0, kappa0), u' = 0 in the Frenet frame (omega = kappa3 - tau0) is an equilibrium "
   "iff nu = zeta0 + s3^2/(2 chi3) (any s3)",
   zero(G1.subs(helix)) and len(nu_solved) == 1 and zero(nu_solved[0] - zeta0 - s3 ** 2 / (2 * chi3)))
nu0 = zeta0 + s3 ** 2 / (2 * chi3)
helix[nu] = nu0


def at(e):
    """Value at the helix."""
    return sp.cancel(sp.sympify(e).subs(helix))


ok("loads at the helix: F^2 = f0^2, F.S = f0 j0, F3 = f0 cos(alpha) (F = f0 z_hat, eq:f0j0zeta0)",
   zero(at(F2s) - f0 ** 2) and zero(at(FS) - f0 * j0) and zero(at(F3s) - f0 * cos_a))

# ======================================================================================
# 3. Linearisation: constant coefficients, exponents, first integrals, eq:L1const
# ======================================================================================
X = [U1, P1, U2, P2, nu]                      # + phi, z: the 7 states of the reduced system
NAMES = ["u1", "u1'", "u2", "u2'", "nu", "phi", "z"]


def grad(e):
    return [sp.diff(e, x) for x in X]


Fm_s, J_s = sp.symbols("Fabs J")


def linear_forms(sigma):
    """Gradients (on u1, u1', u2, u2', nu) at the helix of |F|, J, rho, phi', z' for the force
    axis F/|F| = sigma z_hat (sigma = sign f0)."""
    Fm0, J0 = sigma * f0, sigma * j0
    g_F = [at(g) / (2 * Fm0) for g in grad(F2s)]                     # d|F| = dF^2 / (2|F|)
    g_J = [sp.cancel(at(a) / Fm0 - at(FS) * b / Fm0 ** 2) for a, b in zip(grad(FS), g_F)]
    # rho^2 |F|^2 = S^2 - J^2 (eq:rhocyl), differentiated
    g_rho = [sp.cancel((at(a) - 2 * J0 * b - 2 * rho0 ** 2 * Fm0 * c) / (2 * rho0 * Fm0 ** 2))
             for a, b, c in zip(grad(S2s), g_J, g_F)]

    def chain(E):
        base = {Fm_s: Fm0, J_s: J0}
        dF, dJ = sp.diff(E, Fm_s).subs(base), sp.diff(E, J_s).subs(base)
        return ([sp.cancel(at(sp.diff(E, x).subs(base)) + at(dF) * g_F[i] + at(dJ) * g_J[i])
                 for i, x in enumerate(X)], at(E.subs(base)))

    g_phi, phi0 = chain((Fm_s * S3_iso - J_s * F3s) / (S2s - J_s ** 2))      # eq:phipzp
    g_z, z0 = chain(F3s / Fm_s)
    values = dict(rho=at(S2s - J0 ** 2) - rho0 ** 2 * Fm0 ** 2, phi=phi0 - sigma * sin_a / rho0,
                  z=z0 - sigma * cos_a)
    return dict(F=g_F, J=g_J, rho=g_rho, phi=g_phi, z=g_z, nu=[0, 0, 0, 0, 1]), values


SIGMAS = (1, -1)
FORMS, SYSTEMS = {}, {}
for sigma in SIGMAS:
    forms, values = linear_forms(sigma)
    ok(f"[sigma={sigma:+d}] helix about its force axis: rho = rho0, phi' = sigma sin(alpha)/rho0, "
       "z' = sigma cos(alpha)", all(zero(v) for v in values.values()))
    A = sp.zeros(7, 7)
    for i, e in enumerate([P1, G1, P2, G2, 0]):
        for j, x in enumerate(X):
            A[i, j] = at(sp.diff(e, x))
    for j in range(5):
        A[5, j], A[6, j] = forms["phi"][j], forms["z"][j]
    FORMS[sigma], SYSTEMS[sigma] = forms, A

A = SYSTEMS[1]
mu = sp.Symbol("mu")
ok("F3 constant coefficients: the linearised system in the Frenet frame is X' = A X with A free of s "
   "and of chi3 (the critical twists do not depend on chi3)",
   all(not (e.free_symbols & {s, th, chi3}) for sg in SIGMAS for e in SYSTEMS[sg]))
ok("F3 exponents of (u1, u1', u2, u2', nu, phi, z): det(mu - A) = mu^5 (mu^2 + Q^2), "
   "Q^2 = kappa0^2 + (2 tau0 - s3)^2 (ckappa0), both force-axis orientations",
   all(zero((mu * sp.eye(7) - SYSTEMS[sg]).det() - mu ** 5 * (mu ** 2 + Q ** 2)) for sg in SIGMAS))
ok("F3 the bending block alone (u1, u1', u2, u2') has exponents {0, 0, +-iQ}: mu^2 (mu^2 + Q^2)",
   zero((mu * sp.eye(4) - A[:4, :4]).det() - mu ** 2 * (mu ** 2 + Q ** 2)))
# Jordan structure of the zero exponent, at an exact rational point (generic ranks)
point = {Q: sp.Rational(7, 5), m: sp.Rational(3, 2), p: sp.Rational(2, 5), chi3: sp.Rational(2, 3)}
An = A.subs(point)
ranks = [(An ** n).rank() for n in (1, 2, 3, 4)]
ok(f"F3 zero exponent: ranks of A, A^2, A^3, A^4 = {ranks} -> null space of A of dimension 3 "
   "(rotation about the tangent, phi, z) and Jordan blocks of sizes 2, 2, 1: two load modes (nu and "
   "the twist-rate of the phase) that grow linearly in s in the phase, phi and z",
   ranks == [4, 2, 2, 2])

# kappa3 as an eighth state (kappa3' = S3'/chi3 = 0): one more zero exponent
A8 = sp.zeros(8, 8)
A8[:7, :7] = A
rows_k3 = [0, G1, 0, G2, 0]
for i, e in enumerate(rows_k3):
    A8[i, 7] = at(sp.diff(e, k3) + sp.diff(e, om))        # the frame rate kappa3 - tau0 moves with kappa3
ok("F3 with kappa3 as a state (kappa3' = 0): det(mu - A8) = mu^6 (mu^2 + Q^2)",
   zero((mu * sp.eye(8) - A8).det() - mu ** 6 * (mu ** 2 + Q ** 2)))

# The same linearisation in the material frame (periodic coefficients), checked at random s
# (numeric): the rotating-frame solutions, turned by theta = q s, solve the material-frame
# variational equations obtained directly from eq:EL12 in the variables kappa_I.
kk1, dk1, kk2, dk2 = U1, P1, U2, P2          # in the material frame (omega = 0) u = kappa
Gm = [G1.subs(om, 0), G2.subs(om, 0)]
Ym = [kk1, dk1, kk2, dk2, nu]
rhs_m = [dk1, Gm[0], dk2, Gm[1], 0]
q_rate = kap3 - tau0
th_s = q_rate * s
hel_m = {kk1: kap0 * sp.sin(th_s), kk2: kap0 * sp.cos(th_s), dk1: q_rate * kap0 * sp.cos(th_s),
         dk2: -q_rate * kap0 * sp.sin(th_s), nu: nu0, k3: kap3}
Jm = sp.Matrix([[sp.diff(e, y).subs(hel_m) for y in Ym] for e in rhs_m])


def material_from_frenet(Xr):
    """(d kappa1, d kappa1', d kappa2, d kappa2', d nu) from a rotating-frame perturbation."""
    a1, b1, a2, b2, n_ = Xr[:5]
    dk_1, dk_2 = rotate(a1, a2, th_s)
    return [dk_1, d(dk_1), dk_2, d(dk_2), n_]


# ======================================================================================
# 4. The general linear solution and the boundary conditions of each problem
# ======================================================================================
c, sn, L = sp.symbols("c sn L", real=True)        # c = cos(QL/2), sn = sin(QL/2)
Cs, Ss = sp.symbols("Cs Ss", real=True)            # cos(Qs), sin(Qs) at a general s


def general_solution(A):
    """Basis of solutions of X' = A X: gauge modes e_u1, e_phi, e_z; load modes from ker A^3
    (polynomial in s); oscillatory modes from ker(A^2 + Q^2) (cos Qs, sin Qs)."""
    ker0 = (A ** 3).nullspace()
    kerQ = (A ** 2 + Q ** 2 * sp.eye(7)).nullspace()
    unit = lambda i: sp.Matrix([1 if j == i else 0 for j in range(7)])  # noqa: E731
    gauges = [unit(0), unit(5), unit(6)]
    assert all(A * g == sp.zeros(7, 1) for g in gauges)
    # load modes: ker A^3 with the gauge coordinates removed
    loads = []
    for v in ker0:
        w = sp.Matrix(v)
        w[0] = w[5] = w[6] = 0
        if any(sp.cancel(e) != 0 for e in w) and sp.Matrix.hstack(*(loads + [w])).rank() > len(loads):
            loads.append(w)
    poly = [[sp.cancel(e) for e in (v + s * A * v + s ** 2 / 2 * A * A * v)] for v in gauges + loads]
    osc = [[sp.cancel(e) for e in (Cs * v + Ss * (A * v) / Q)] for v in kerQ]
    return poly + osc, len(ker0), len(kerQ), len(loads), ker0, kerQ


def evaluate(e, where):
    """e at s = -L/2 or +L/2 (cos, sin of QL/2 as c, sn)."""
    sign = -1 if where == "-" else 1
    return sp.cancel(e.subs({s: sign * L / 2, Cs: c, Ss: sign * sn}))


def d_ds(e):
    """d/ds of an expression in s, Cs = cos Qs, Ss = sin Qs."""
    return sp.diff(e, s) + sp.diff(e, Cs) * (-Q * Ss) + sp.diff(e, Ss) * (Q * Cs)


def functionals(sigma, mode):
    """Every end condition used below, evaluated on one basis solution."""
    forms = FORMS[sigma]
    lin = lambda g: sum(gi * xi for gi, xi in zip(g, mode[:5]))  # noqa: E731
    rho = lin(forms["rho"])
    out = {
        "kappa1(-L/2)": evaluate(mode[0], "-"),      # theta(-L/2) = 0: delta kappa1 = delta u1 there
        "phi(-L/2)": evaluate(mode[5], "-"), "z(-L/2)": evaluate(mode[6], "-"),
        "rho(-L/2)": evaluate(rho, "-"), "rho(L/2)": evaluate(rho, "+"),
        "rho'(-L/2)": evaluate(d_ds(rho), "-"), "rho'(L/2)": evaluate(d_ds(rho), "+"),
        "Dphi": sp.cancel(evaluate(mode[5], "+") - evaluate(mode[5], "-")),
        "Dz": sp.cancel(evaluate(mode[6], "+") - evaluate(mode[6], "-")),
        "|F|": evaluate(lin(forms["F"]), "-"), "J": evaluate(lin(forms["J"]), "-"),
        "nu": evaluate(mode[4], "-"),
    }
    return out, rho


GAUGE_ROWS = ["kappa1(-L/2)", "phi(-L/2)", "z(-L/2)"]
PROBLEMS = {
    "a": ["rho(-L/2)", "rho(L/2)", "Dphi", "Dz"],
    "b": ["rho(-L/2)", "rho(L/2)", "|F|", "J"],
    "b with |F|, nu": ["rho(-L/2)", "rho(L/2)", "|F|", "nu"],
    "b with J, nu": ["rho(-L/2)", "rho(L/2)", "J", "nu"],
    "c": ["Dphi", "Dz", "rho'(-L/2)", "rho'(L/2)"],
    "II with |F|, J": ["Dphi", "Dz", "|F|", "J"],
    "II with |F|, nu": ["Dphi", "Dz", "|F|", "nu"],
    "II with J, nu": ["Dphi", "Dz", "J", "nu"],
}
FAMILY_FACTOR = {"a": sn * (2 * sn - Q * L * c), "b": sn * c, "b with |F|, nu": sn * c,
                 "b with J, nu": sn * c, "c": sn * c}

SOLUTIONS, DETERMINANTS, PRE = {}, {}, {}
for sigma in SIGMAS:
    A = SYSTEMS[sigma]
    basis, n0, nQ, nload, ker0, kerQ = general_solution(A)
    residual_free = (all(zero(e) for v in ker0 for e in A ** 3 * v)
                     and all(zero(e) for v in kerQ for e in (A ** 2 + Q ** 2 * sp.eye(7)) * v))
    W = sp.factor(det(sp.Matrix([[b[i].subs({s: 0, Cs: 1, Ss: 0}) for b in basis] for i in range(7)])))
    ok(f"[sigma={sigma:+d}] F4 general solution: dim ker A^3 = {n0}, dim ker(A^2 + Q^2) = {nQ}; "
       f"3 gauge + {nload} load + 2 oscillatory modes, Wronskian {W} != 0",
       residual_free and (n0, nQ, nload) == (5, 2, 2) and not zero(W))
    # the material-frame check (numeric, at random s and parameters)
    rnd = random.Random(7 + sigma)
    good = True
    for _ in range(3):
        pt = {Q: sp.Float(rnd.uniform(0.5, 2.5), 30), m: sp.Float(rnd.uniform(0.3, 3.0), 30),
              p: sp.Float(rnd.uniform(0.1, 0.95), 30), chi3: sp.Float(rnd.uniform(0.5, 1.5), 30)}
        sv = sp.Float(rnd.uniform(-3, 3), 30)
        for mode in basis[3:]:
            trig = {Cs: sp.cos(Q * s), Ss: sp.sin(Q * s)}
            Ym_mode = material_from_frenet([e.subs(trig) for e in mode])
            lhs = [d(e) for e in Ym_mode]
            rhs = list(Jm * sp.Matrix(Ym_mode))
            for a_, b_ in zip(lhs, rhs):
                val = sp.N((a_ - b_).subs(pt).subs(s, sv), 30)
                good &= abs(val) < 1e-20
    ok(f"[sigma={sigma:+d}] F4 turned into the material frame (kappa = R(qs) u) the modes solve the "
       "material-frame linearisation of eq:EL12 (periodic coefficients) (numeric)", good)
    cols = [functionals(sigma, mode) for mode in basis]
    SOLUTIONS[sigma] = (basis, cols)
    conserved = all(zero(sum(g * a for g, a in zip(FORMS[sigma][name], A[:5, j]))) for name in ("F", "J")
                    for j in range(7))
    ok(f"[sigma={sigma:+d}] F5 linearised first integrals: d|F| and dJ are constant along every solution "
       "(their forms annihilate A)", conserved)
    osc = basis[5:]
    lin5 = lambda g, mode: sum(gi * xi for gi, xi in zip(g, mode[:5]))  # noqa: E731
    c_rho0, c_z0 = kap0 / (f0 ** 2 * rho0), -kap0 / f0          # the paper's crhophiz coefficients
    ok(f"[sigma={sigma:+d}] F5 on the oscillatory modes the loads do not change (d|F| = dJ = d nu = 0) and "
       "d rho = c_rho(0) d kappa, d z' = sigma c_z(0) d kappa with the paper's c_rho(0) = kappa0/(f0^2 rho0), "
       "c_z(0) = -kappa0/f0 (crhophiz), d kappa = d u2",
       all(zero(lin5(FORMS[sigma][name], mode)) for name in ("F", "J", "nu") for mode in osc)
       and all(zero(lin5(FORMS[sigma]["rho"], mode) - c_rho0 * mode[2]) for mode in osc)
       and all(zero(lin5(FORMS[sigma]["z"], mode) - sigma * c_z0 * mode[2]) for mode in osc))
    l1 = [sp.cancel(sin_a ** 2 / rho0 * FORMS[sigma]["rho"][j]
                    + sigma * (rho0 * sin_a * FORMS[sigma]["phi"][j] + cos_a * FORMS[sigma]["z"][j]))
          for j in range(5)]
    ok(f"[sigma={sigma:+d}] F5 eq:L1const is an identity: sin^2(a)/rho0 d rho + sigma (rho0 sin(a) d phi' "
       "+ cos(a) d z') = e3(0).e3(1) = 0 on the whole state space, so L_(1) = 0 for every linear "
       "solution; it selects nothing", all(v == 0 for v in l1))
    gauge_block = sp.Matrix([[col[0][row] for col in cols[:3]] for row in GAUGE_ROWS])
    phys_on_gauge = all(zero(col[0][row]) for col in cols[:3] for rows in PROBLEMS.values() for row in rows)
    ok(f"[sigma={sigma:+d}] F6 gauges: the gauge rows are the identity on the gauge modes and every "
       "physical condition vanishes on them, so det(7x7) = det(4x4 on load + oscillatory modes)",
       gauge_block == sp.eye(3) and phys_on_gauge)
    # Basis-independent form: the shooting determinant (what a shooting or collocation code sees,
    # conditions applied to the fundamental matrix normalised at -L/2) is det(M7)/det(basis at -L/2)
    # and det(basis at s) is the Wronskian W, constant since trace A = 0.
    ok(f"[sigma={sigma:+d}] F6 trace A = 0: the Wronskian is constant, det(basis at -L/2) = W",
       zero(SYSTEMS[sigma].trace()))
    for name, rows in PROBLEMS.items():
        M4 = sp.Matrix([[col[0][row] for col in cols[3:]] for row in rows])
        DETERMINANTS[(sigma, name)] = (M4, sp.factor(det(M4) / W))

def factors(e):
    """Irreducible factors of the numerator and of the denominator of e."""
    e = sp.together(e)
    return ([f for f, _ in sp.factor_list(sp.numer(e))[1]], [f for f, _ in sp.factor_list(sp.denom(e))[1]])


ok("F7 (dictionary) m = p <=> s3 = tau0 <=> f0 = 0; p = 1 <=> tau0 = 0 (alpha = pi/2); p -> 0 is the line; "
   "m p + 1, m^2 + 1, p^2 + 1, m, p, Q > 0 on the whole range (alpha in (0, pi/2], any twist)",
   zero((s3 - tau0).subs(m, p)) and zero(tau0.subs(p, 1)))
# The load modes are the neighbouring helices of the same twist: what each problem's conditions
# see of them is a Jacobian with respect to (kappa0, tau0) at fixed s3.
kk, tt, ss3 = sp.symbols("k t s3_", positive=True)
rr = sp.sqrt(kk ** 2 + tt ** 2)
QQ2 = kk ** 2 + (2 * tt - ss3) ** 2
geometry_maps = {
    "(a): (rho0, cos alpha)": (kk / rr ** 2, tt / rr),
    "(c): (phi0' = sin(alpha)/rho0, z0' = cos alpha)": (rr, tt / rr),
    "(b): (f0, j0)": ((ss3 - tt) * rr, (kk ** 2 + ss3 * tt) / rr),
    "(b): (f0, nu0)": ((ss3 - tt) * rr, kk ** 2 / 2 + tt * (ss3 - tt) + ss3 ** 2 / (2 * chi3)),
    "(b): (j0, nu0)": ((kk ** 2 + ss3 * tt) / rr, kk ** 2 / 2 + tt * (ss3 - tt) + ss3 ** 2 / (2 * chi3)),
}
expected_jacobians = [-kk ** 2 / rr ** 5, kk / rr ** 2, kk * QQ2 / rr ** 2, kk * QQ2 / rr, -kk * tt * QQ2 / rr ** 3]
jac_ok = all(sp.simplify(sp.Matrix([[sp.diff(g, v) for v in (kk, tt)] for g in maps]).det() - e_) == 0
             for maps, e_ in zip(geometry_maps.values(), expected_jacobians))
ok("F7 load-mode Jacobians d(.,.)/d(kappa0, tau0) at fixed s3: (rho0, cos a) -kappa0^2 ell^5, "
   "(phi0', z0') kappa0 ell^2, (f0, j0) kappa0 Q^2 ell^2, (f0, nu0) kappa0 Q^2 ell, "
   "(j0, nu0) -kappa0 tau0 Q^2 ell^3 (zero at the circle)", jac_ok)


FAMILY_LABEL = {"a": "L sin(QL/2) (sin(QL/2) - (QL/2) cos(QL/2)): families I (first factor) and III",
                "c": "L^2 sin(QL/2) cos(QL/2) = L^2 sin(QL)/2: family II"}
NEVER_ZERO = {L, Q, m, p, m * p + 1, m ** 2 + 1, p ** 2 + 1, p + 1}
POLES_OK = NEVER_ZERO | {m - p, p - m}
for sigma in SIGMAS:
    for name in ("a", "b", "b with |F|, nu", "b with J, nu", "c"):
        M4, D = DETERMINANTS[(sigma, name)]
        K = sp.factor(sp.cancel(D / FAMILY_FACTOR[name]))
        K = sp.factor(K / L ** sp.degree(sp.numer(sp.together(K)), L)) if K.has(L) else K
        PRE[(sigma, name)] = K
        num, den = factors(K)
        free = not (K.free_symbols & {c, sn, L})
        if name == "b with J, nu":
            verdict = (free and set(num) - NEVER_ZERO == {p - 1} and set(den) <= POLES_OK)
            ok(f"[sigma={sigma:+d}] F7 problem (b) with J and nu held: shooting det = K x sin(QL)/2, "
               f"K = {K}: (p - 1) makes it singular for every twist and L at the circle (tau0 = 0), "
               "where dJ and d nu are proportional; elsewhere family II", verdict)
            continue
        verdict = free and set(num) <= NEVER_ZERO and set(den) <= POLES_OK
        ok(f"[sigma={sigma:+d}] F7 problem ({name}): shooting det = K x "
           f"{FAMILY_LABEL.get(name, 'sin(QL)/2: family II')}, K = {K}; K has no zero for 0 < alpha <= pi/2 "
           "and any twist, and a pole only at f0 = 0 (m = p)", verdict)
    for name in ("II with |F|, J", "II with |F|, nu", "II with J, nu"):
        ok(f"[sigma={sigma:+d}] F7 {name} held (the paper's family II completed by two loads): det == 0 for "
           "every twist and L", zero(DETERMINANTS[(sigma, name)][1]))


# ======================================================================================
# 5. Parity of the null modes
# ======================================================================================
w = sp.Symbol("w", positive=True)
SECTORS = {
    # name: substitution for (c, sn, L) on the family's condition, and the expected parity of
    # d rho and d kappa (+1 even, -1 odd)
    ("a", "I, n even"): ({c: 1, sn: 0}, -1),
    ("a", "I, n odd"): ({c: -1, sn: 0}, -1),
    # tan(QL/2) = QL/2 with sin, cos of QL/2 rational in w and L from QL/2 = tan(QL/2)
    ("a", "III"): ({c: (1 - w ** 2) / (1 + w ** 2), sn: 2 * w / (1 + w ** 2), L: 4 * w / (Q * (1 - w ** 2))}, +1),
    ("b", "II, n odd"): ({c: 0, sn: 1}, +1),
    ("b", "II, n even"): ({c: 1, sn: 0}, -1),
    ("c", "II, n odd"): ({c: 0, sn: 1}, -1),
    ("c", "II, n even"): ({c: -1, sn: 0}, +1),
}


def parity(e):
    """+1 if e(-s) = e(s), -1 if e(-s) = -e(s), 0 otherwise (Cs = cos Qs even, Ss odd)."""
    flipped = e.subs({s: -s, Ss: -Ss}, simultaneous=True)
    even, odd = sp.Poly(sp.expand(flipped - e), s, Cs, Ss), sp.Poly(sp.expand(flipped + e), s, Cs, Ss)
    if all(zero(cf) for cf in even.coeffs()):
        return 1
    if all(zero(cf) for cf in odd.coeffs()):
        return -1
    return 0


for sigma in SIGMAS:
    basis, cols = SOLUTIONS[sigma]
    for (problem, sector), (subs, expected) in SECTORS.items():
        M4 = DETERMINANTS[(sigma, problem)][0].subs(subs).applyfunc(sp.cancel)
        null = nullspace(M4)
        if len(null) == 1:       # normalise: the oscillatory amplitude (cos or sin mode) = 1
            v = null[0]
            v = (v / (v[2] if v[2] != 0 else v[3])).applyfunc(sp.factor)

            def combine(component):
                return sp.expand(sum(sp.factor(vi * comp) for vi, comp in zip(v, component)))

            rho_null = combine([col[1] for col in cols[3:]])
            kappa_null = combine([b[2] for b in basis[3:]])
            k1_null = combine([b[0] for b in basis[3:]])
        else:
            rho_null = kappa_null = k1_null = sp.Integer(0)
        ok(f"[sigma={sigma:+d}] F8 problem ({problem}), {sector}: one null mode; d rho and d kappa (= d u2, "
           f"the change of |kappa|) are {'even' if expected > 0 else 'odd'} in s",
           len(null) == 1 and parity(rho_null) == expected and parity(kappa_null) == expected
           and not zero(rho_null))
        if problem == "a" and sigma == 1:
            # The raw material-frame component d kappa1 of the same null mode, with the gauge
            # d kappa1(-L/2) = 0 applied: d kappa1 = cos(theta) d u1 + sin(theta) d u2 with
            # theta = q (s + L/2).  Evaluated at one helix (30 digits) at s = +-0.3 L.
            pt = {Q: sp.Rational(13, 10), m: sp.Rational(17, 10), p: sp.Rational(3, 7), chi3: sp.Rational(2, 3)}
            if sector == "III":
                x1 = mpmath.findroot(lambda x: mpmath.tan(x) - x, 4.49)
                extra, Lval = {w: sp.Float(str(mpmath.tan(x1 / 2)), 30)}, 2 * sp.Float(str(x1), 30) / Q
            else:
                extra, Lval = {}, (4 if sector == "I, n even" else 2) * sp.pi / Q
            Lnum = sp.N(Lval.subs(pt), 30)
            numeric = {**{k_: sp.N(v_, 30) for k_, v_ in extra.items()}, **pt}
            du1n, du2n = (sp.cancel(e.subs(numeric)) for e in (k1_null, kappa_null))
            trig = {Cs: sp.cos(pt[Q] * s), Ss: sp.sin(pt[Q] * s)}
            theta = ((kap3 - tau0) * (s + L / 2)).subs(pt).subs(L, Lnum)
            du1n = du1n.subs(trig).subs(L, Lnum)
            du1n = du1n - du1n.subs(s, -Lnum / 2)
            dk1 = sp.cos(theta) * du1n + sp.sin(theta) * du2n.subs(trig).subs(L, Lnum)
            a_, b_ = (sp.N(dk1.subs(s, f * Lnum), 30) for f in (sp.Rational(3, 10), -sp.Rational(3, 10)))
            ok(f"[sigma=+1] F8 ... but the raw state d kappa1 of that null mode (gauge applied) has no parity: "
               f"d kappa1(0.3 L) = {sp.N(a_, 6)}, d kappa1(-0.3 L) = {sp.N(b_, 6)} (numeric): classify by "
               "d rho or d kappa, not by the state components", abs(a_ - b_) > 1e-6 and abs(a_ + b_) > 1e-6)


# ======================================================================================
# 6. Numeric scans: the zeros of each determinant in s3 are exactly the predicted twists
# ======================================================================================
mpmath.mp.dps = 30


def tan_root(n):
    return mpmath.findroot(lambda x: mpmath.sin(x) - x * mpmath.cos(x), n * mpmath.pi + 1.4)


def predicted(problem, alpha, rho, L_):
    """Critical s3 in the scanned window from the wavenumber conditions and ckappa0."""
    k_, t_ = mpmath.sin(alpha) ** 2 / rho, mpmath.sin(2 * alpha) / (2 * rho)
    Qs_ = []
    for n in range(1, 12):
        if problem == "a":
            Qs_ += [2 * mpmath.pi * n / L_, 2 * tan_root(n) / L_]
        else:
            Qs_ += [mpmath.pi * n / L_]
    out = []
    for Q_ in Qs_:
        if Q_ ** 2 > k_ ** 2:
            out += [2 * t_ + sg * mpmath.sqrt(Q_ ** 2 - k_ ** 2) for sg in (1, -1)]
    return sorted(out)


def det_value(problem, alpha, rho, L_, s3_):
    """The 4x4 determinant at a helix, divided by nothing (sign changes are what we count)."""
    k_, t_ = mpmath.sin(alpha) ** 2 / rho, mpmath.sin(2 * alpha) / (2 * rho)
    b_ = 2 * t_ - s3_
    Q_ = mpmath.sqrt(k_ ** 2 + b_ ** 2)
    m_ = k_ / (Q_ + b_)
    sigma = 1 if s3_ > t_ else -1
    return DET_FUNCTIONS[(sigma, problem)](Q_, m_, mpmath.tan(alpha / 2), L_, mpmath.cos(Q_ * L_ / 2),
                                           mpmath.sin(Q_ * L_ / 2))


DET_FUNCTIONS = {key: sp.lambdify((Q, m, p, L, c, sn), D, "mpmath") for key, (_, D) in DETERMINANTS.items()}


def zeros_in(problem, alpha, rho, L_, lo, hi, samples=120):
    """Roots of the shooting determinant in s3 in (lo, hi), from sign changes on a grid.

    The grid is split at s3 = tau0, where f0 = 0 and the force axis flips: the determinant
    has a (double) pole there, and the two sides use the two orientations sigma."""
    t_ = mpmath.sin(2 * alpha) / (2 * rho)
    gap = mpmath.mpf(10) ** -12
    pieces = [(lo, t_ - gap), (t_ + gap, hi)] if lo < t_ < hi else [(lo, hi)]

    def regular(x):          # (s3 - tau0)^4 removes the pole, adds no zero off s3 = tau0
        return det_value(problem, alpha, rho, L_, x) * (x - t_) ** 4

    roots = []
    for a_, b_ in pieces:
        grid = [a_ + (b_ - a_) * mpmath.mpf(i) / samples for i in range(samples + 1)]
        vals = [regular(g) for g in grid]
        for (g0, v0), (g1, v1) in zip(zip(grid, vals), zip(grid[1:], vals[1:])):
            if v0 * v1 < 0:
                roots.append(mpmath.findroot(regular, (g0, g1), solver="illinois"))
    return roots


NUMERIC_CASES = [  # (alpha, rho0, L, s3 window)
    (0.6, 1.0, 2 * mpmath.pi, (-2.5, 3.5)),
    (1.1, 1.7, 2 * mpmath.pi * 1.7, (-1.5, 2.0)),
    (0.35, 0.8, 7.3, (-3.0, 3.5)),
]
for problem in ("a", "b", "c"):
    agree = True
    report = []
    for alpha, rho, L_, (lo, hi) in NUMERIC_CASES:
        alpha, rho, L_ = mpmath.mpf(alpha), mpmath.mpf(rho), mpmath.mpf(L_)
        found = zeros_in(problem, alpha, rho, L_, lo, hi)
        expect = [x for x in predicted(problem, alpha, rho, L_) if lo < x < hi]
        agree &= len(found) == len(expect) and all(abs(a_ - b_) < 1e-15 for a_, b_ in zip(found, expect))
        report.append(f"{len(found)}/{len(expect)}")
    ok(f"F9 problem ({problem}): the zeros in s3 of its determinant at (alpha, rho0, L) = "
       f"(0.6, 1, 2pi), (1.1, 1.7, 2pi 1.7), (0.35, 0.8, 7.3) are exactly the predicted critical twists "
       f"of its families, both roots (found/predicted: {', '.join(report)}; |diff| < 1e-15) (numeric)", agree)

# A double root (the family's Q equals kappa0, so s3 = 2 tau0 is a minimum of Q(s3)): the
# determinant touches zero there without changing sign -- a sign-based test function misses it.
# Family II n = 1 at alpha = pi/4, rho0 = 1, L = 2 pi: s3 = 2 tau0 = 1, problem (b).
alpha_d, L_d = mpmath.pi / 4, 2 * mpmath.pi
touch = [det_value("b", alpha_d, mpmath.mpf(1), L_d, mpmath.mpf(1) + h) for h in (-1e-3, 0, 1e-3)]
ok(f"F9 double root (II n = 1 at alpha = pi/4, s3 = 2 tau0 = 1, problem (b)): det(1 -+ 1e-3) = "
   f"{mpmath.nstr(touch[0], 4)}, {mpmath.nstr(touch[2], 4)} (same sign), det(1) = {mpmath.nstr(touch[1], 4)} (numeric)",
   touch[0] * touch[2] > 0 and abs(touch[1]) < 1e-20 * abs(touch[0]))

# ======================================================================================
# 7. Anisotropic rods: the first-order response resonates at 2|q| = Q
# ======================================================================================
# chi2 = 1 + eps: S2 = (1 + eps) kappa2, and eq:sym12 no longer keeps s3 constant.
s3_rate = K2 * K1 - K1 * (1 + eps) * K2
K31 = kap0 ** 2 * sp.cos(2 * om * s) / (4 * om * chi3)        # kappa3_(1)/eps on the helix (om = q)
ok("F10 anisotropic (chi2 = 1 + eps): s3' = kappa2 S1 - kappa1 S2 = -eps kappa1 kappa2 = -eps kappa0^2 "
   "sin(2 theta)/2 on the helix, so s3_(1) = eps kappa0^2 cos(2 q s)/(4 q): frequency 2q (the paper's s3_(1))",
   zero_theta(sp.expand(s3_rate.subs({u1: 0, u2: kap0}).subs(om * s, th) + eps * kap0 ** 2 * sp.sin(2 * th) / 2), th)
   and zero_theta(sp.expand((chi3 * d(K31)).subs(om * s, th) + kap0 ** 2 * sp.sin(2 * th) / 2), th))
kf3 = k3 + eps * K31
E1a, E2a = el12(K1, (1 + eps) * K2, chi3 * kf3, kf3, -((K1 ** 2 + (1 + eps) * K2 ** 2) / 2 + chi3 * kf3 ** 2 / 2))
# first order in eps at the helix: with M(eps) u'' = b(eps), u''_(1) = M0^-1 (b1 - M1 u''_(0))
Mxa, bxa = sp.linear_eq_to_matrix([to_symbols(e) for e in (E1a, E2a)], [A1, A2])
Mxa, bxa = Mxa.subs(helix), bxa.subs(helix)
M0, b0 = Mxa.subs(eps, 0), bxa.subs(eps, 0)
a0 = M0.adjugate() * b0                          # det M0 = 1 (F2)
forcing = list(M0.adjugate() * (sp.diff(bxa, eps).subs(eps, 0) - sp.diff(Mxa, eps).subs(eps, 0) * a0))
ok("F10 (check) at eps = 0 the helix has u'' = 0", all(zero_theta(e, th) for e in a0))
_z = sp.Symbol("z")


def frequencies(e):
    """The set of k with exp(i k theta) present in a trigonometric polynomial e(theta)."""
    e = sp.together(sp.expand_trig(e).xreplace({sp.sin(th): (_z - 1 / _z) / (2 * sp.I),
                                                  sp.cos(th): (_z + 1 / _z) / 2}))
    num, den = sp.Poly(sp.expand(sp.numer(e)), _z), sp.Poly(sp.expand(sp.denom(e)), _z)
    assert len(den.monoms()) == 1        # denominator z^k times a factor free of z
    shift = den.monoms()[0][0]
    return {mono[0] - shift for mono, coeff in zip(num.monoms(), num.coeffs()) if sp.cancel(coeff) != 0}


found_freqs = [frequencies(f) for f in forcing]
ok(f"F10 the O(eps) forcing of the u'' equations on the helix (anisotropic bending and the s3_(1) it drives) "
   f"has the frequencies {[sorted(f_) for f_ in found_freqs]} in theta = q s: only 0 and 2q",
   set().union(*found_freqs) == {-2, 0, 2})
qs = sp.Symbol("q", real=True)
ok("F10 a forced response ~ exp(2iq s) exists iff det(2iq - A8) != 0, and det(2iq - A8) = (2iq)^6 (Q^2 - 4q^2): "
   "the paper's denominators 4q (kappa0^2 - 4q^2 + (s3 - 2tau0)^2) are q and this resonance factor",
   zero((2 * sp.I * qs * sp.eye(8) - A8).det() - (2 * sp.I * qs) ** 6 * (Q ** 2 - 4 * qs ** 2)))

print()
if FAILURES:
    print(f"{len(FAILURES)} check(s) FAILED")
    sys.exit(1)
print("all checks OK")

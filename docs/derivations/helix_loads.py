#!/usr/bin/env python
"""Re-derivation of the helix loads and of the paper's slips listed in docs/ERRATA.md.

Standalone (sympy + mpmath only, no rodbvp import).  Run:

    python docs/derivations/helix_loads.py

Every check prints ``OK <label>``; a failed check prints ``FAIL <label>`` and the script
exits with status 1.  Labels E1..E12 refer to the entries of docs/ERRATA.md.  Equation
labels (``eq:F3``, ``fjzetaisohlx``, ...) are the paper's.

Checks are symbolic (sympy simplification to 0) except where marked "numeric": there an
identity between two closed forms is checked at several random points with 30 significant
digits (mpmath), which is conclusive for rational functions of sin, cos but much faster
than simplifying the long perturbation coefficients symbolically.
"""

from __future__ import annotations

import random
import sys

import mpmath
import sympy as sp

FAILURES: list[str] = []
THETA = None   # the twist angle q s of the helix, set below


def ok(label: str, condition: bool) -> None:
    """Print OK/FAIL for one check and remember failures."""
    condition = bool(condition)
    print(("OK   " if condition else "FAIL ") + label)
    if not condition:
        FAILURES.append(label)


_t, _u = sp.symbols("t_half u_half", real=True)


def zero(expr) -> bool:
    """True when expr vanishes identically.

    Exact and fast: sin/cos of the twist angle theta and of alpha are replaced by their
    rational (half-angle tangent) parametrisations, so expr becomes a rational function
    whose numerator must expand to 0.
    """
    e = sp.sympify(expr).doit()
    if THETA is not None:
        e = e.xreplace({sp.sin(THETA): 2 * _u / (1 + _u ** 2), sp.cos(THETA): (1 - _u ** 2) / (1 + _u ** 2)})
    e = sp.expand_trig(e)
    e = e.xreplace({sp.sin(a): 2 * _t / (1 + _t ** 2), sp.cos(a): (1 - _t ** 2) / (1 + _t ** 2),
                    sp.tan(a): 2 * _t / (1 - _t ** 2), sp.cot(a): (1 - _t ** 2) / (2 * _t)})
    return sp.expand(sp.numer(sp.together(e))) == 0


def zero_numeric(expr, symbols, samples=4, seed=1) -> bool:
    """expr vanishes at random points (each symbol a (name, lo, hi) range), 30 digits."""
    rnd = random.Random(seed)
    mpmath.mp.dps = 30
    for _ in range(samples):
        point = {sym: sp.Float(rnd.uniform(lo, hi), 30) for sym, lo, hi in symbols}
        value = sp.N(expr.subs(point), 30)
        scale = 1 + max(abs(sp.N(a.subs(point), 30)) for a in sp.Add.make_args(sp.expand(expr))) \
            if isinstance(expr, sp.Add) else 1
        if abs(value) > 1e-20 * scale:
            return False
    return True


# --------------------------------------------------------------------------------------
# Symbols.  alpha: tilt, rho: radius rho_(0), chi3 = k3/k, c0, c3 spontaneous curvature
# and twist, s3 = chi3 (kappa3 - c3), s: arclength.
# --------------------------------------------------------------------------------------
a, rho, chi3, chi2 = sp.symbols("alpha rho chi3 chi2", positive=True)
s3, c0, c1, c2, c3, s, mu = sp.symbols("s3 c0 c1 c2 c3 s mu", real=True)

kap0 = sp.sin(a) ** 2 / rho                      # ktISOhlx
tau0 = sp.sin(2 * a) / (2 * rho)                 # ktISOhlx
ell = rho / sp.sin(a)                            # ell = (kappa^2 + tau^2)^(-1/2)
pitch = rho * sp.cos(a) / sp.sin(a)              # p = rho cot(alpha)
ok("self-test of zero(): sin^2 + cos^2 - 1 == 0, sin(alpha) != 0, sin(2a) - 2 sin cos == 0",
   zero(sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1) and not zero(sp.sin(a)) and zero(sp.sin(2 * a) - 2 * sp.sin(a) * sp.cos(a)))
ok("ell^2 = 1/(kappa0^2 + tau0^2)", zero(ell ** 2 * (kap0 ** 2 + tau0 ** 2) - 1))

# --------------------------------------------------------------------------------------
# E3  H = -F and eq:F123aniso, ELeqsaniso
# --------------------------------------------------------------------------------------
k1, k2, k3 = (sp.Function(n)(s) for n in ("kappa1", "kappa2", "kappa3"))
Faniso = (k1 - c1) ** 2 / 2 + chi2 * (k2 - c2) ** 2 / 2 + chi3 * (k3 - c3) ** 2 / 2   # eq:ABendEnDens
S = [sp.diff(Faniso, k) for k in (k1, k2, k3)]                                        # def:Si
kS = k1 * S[0] + k2 * S[1] + k3 * S[2]
H = -Faniso                        # def:piHam with p_i = dF/dkappa_i' = 0
F1 = -sp.diff(S[1], s) - k3 * S[0] + k1 * S[2]                                        # eq:vecF
F2 = sp.diff(S[0], s) - k3 * S[1] + k2 * S[2]
F3 = -(kS + H - mu)                                                                   # eq:F3
paper_f1 = -chi2 * sp.diff(k2, s) + (chi3 - 1) * k1 * k3 + c1 * k3 - chi3 * c3 * k1     # eq:F123aniso
paper_f2 = sp.diff(k1, s) + (chi3 - chi2) * k2 * k3 + chi2 * c2 * k3 - chi3 * c3 * k2
paper_f3 = (-(k1 ** 2 - c1 ** 2) / 2 - chi2 * (k2 ** 2 - c2 ** 2) / 2
            - chi3 * (k3 ** 2 - c3 ** 2) / 2 + mu)
ok("E3 eq:F123aniso f1, f2 follow from eq:vecF", zero(F1 - paper_f1) and zero(F2 - paper_f2))
ok("E3 eq:F123aniso f3 follows from eq:F3 with H = -F", zero(F3 - paper_f3))
ok("E3 ... and would NOT with H = 0 (differs by F)", zero((-(kS - mu) - paper_f3) + Faniso)
   and not zero(-(kS - mu) - paper_f3))
# eq:sifichiral: the chiral terms chi13 k1 k3 + chi23 k2 k3 (Fchiral)
x13, x23 = sp.symbols("chi13 chi23", real=True)
Fch = Faniso + x13 * k1 * k3 + x23 * k2 * k3
Sc = [sp.diff(Fch, k) for k in (k1, k2, k3)]
F1c = -sp.diff(Sc[1], s) - k3 * Sc[0] + k1 * Sc[2]
F2c = sp.diff(Sc[0], s) - k3 * Sc[1] + k2 * Sc[2]
F3c = -(k1 * Sc[0] + k2 * Sc[1] + k3 * Sc[2] - Fch - mu)
ok("eq:sifichiral: extra s_i and f_i of the bend-twist coupling",
   zero(Sc[0] - S[0] - x13 * k3) and zero(Sc[1] - S[1] - x23 * k3) and zero(Sc[2] - S[2] - x13 * k1 - x23 * k2)
   and zero(F1c - F1 - x13 * (k1 ** 2 - k3 ** 2) + x23 * (sp.diff(k3, s) - k1 * k2))
   and zero(F2c - F2 - x13 * (sp.diff(k3, s) + k1 * k2) - x23 * (k2 ** 2 - k3 ** 2))
   and zero(F3c - F3 + (x13 * k1 + x23 * k2) * k3))
T = sp.diff(S[2], s)
E1 = (-sp.diff(S[1], s, 2) - S[0] * sp.diff(k3, s) - 2 * k3 * sp.diff(S[0], s) + sp.diff(k1 * S[2], s)
      - k2 * (k1 * S[0] + k2 * S[1] + 2 * k3 * S[2] + H - mu) + k3 ** 2 * S[1])        # eq:EL12
E2 = (sp.diff(S[0], s, 2) - S[1] * sp.diff(k3, s) - 2 * k3 * sp.diff(S[1], s) + sp.diff(k2 * S[2], s)
      + k1 * (k1 * S[0] + k2 * S[1] + 2 * k3 * S[2] + H - mu) - k3 ** 2 * S[0])
d = lambda f, n=1: sp.diff(f, s, n)  # noqa: E731
paper_E1 = (-chi2 * d(k2, 2) + ((chi3 - 2) * k3 - chi3 * c3) * d(k1) + ((chi3 - 1) * k1 + c1) * d(k3)
            - k2 * ((k1 ** 2 - c1 ** 2) / 2 + chi2 * (k2 ** 2 - c2 ** 2) / 2
                    + chi3 * (3 * k3 ** 2 - 2 * c3 * k3 - c3 ** 2) / 2 - mu) + chi2 * k3 ** 2 * (k2 - c2))
paper_E2 = (d(k1, 2) + ((chi3 - 2 * chi2) * k3 - chi3 * c3) * d(k2) + ((chi3 - chi2) * k2 + chi2 * c2) * d(k3)
            + k1 * ((k1 ** 2 - c1 ** 2) / 2 + chi2 * (k2 ** 2 - c2 ** 2) / 2
                    + chi3 * (3 * k3 ** 2 - 2 * c3 * k3 - c3 ** 2) / 2 - mu) - k3 ** 2 * (k1 - c1))
ok("E3 ELeqsaniso is eq:EL12 with S = K(kappa - c), H = -F", zero(E1 - paper_E1) and zero(E2 - paper_E2))

# --------------------------------------------------------------------------------------
# The helix with spontaneous curvature c0 (isotropic, eq:BendEnDens), from the force
# vector itself (not from the paper's fjzetaisohlx): kappa_I = kappa sin/cos(theta),
# theta = q s, S_I = (1 - c0/kappa) kappa_I, S_3 = s3 constant.
# --------------------------------------------------------------------------------------
kap3 = s3 / chi3 + c3
q = kap3 - tau0
th = q * s
THETA = th
K1, K2 = kap0 * sp.sin(th), kap0 * sp.cos(th)
fac = 1 - c0 / kap0
SS = [fac * K1, fac * K2, s3]
Fiso = (kap0 - c0) ** 2 / 2 + chi3 * (kap3 - c3) ** 2 / 2
G1 = -sp.diff(SS[1], s) - kap3 * SS[0] + K1 * SS[2]
G2 = sp.diff(SS[0], s) - kap3 * SS[1] + K2 * SS[2]
nu = sp.Symbol("nu", real=True)
G3 = -(K1 * SS[0] + K2 * SS[1] + kap3 * SS[2] - Fiso - nu)          # eq:F3, H = -F
# Frenet components: N = cos(th) e1 - sin(th) e2, B = sin(th) e1 + cos(th) e2 (e3' = kappa N)
FN = sp.simplify((K2 * G1 - K1 * G2) / kap0)
FB = sp.simplify((K1 * G1 + K2 * G2) / kap0)
ok("helix: F_N = 0 (no azimuthal force, force along the axis)", zero(FN))
# The axis: z_hat = cos(alpha) T + sin(alpha) B.  F = f z_hat  <=>  F_B = f sin(alpha), F3 = f cos(alpha).
f_c0 = sp.simplify(FB / sp.sin(a))
nu_c0 = sp.solve(sp.Eq(G3, f_c0 * sp.cos(a)), nu)[0]
zeta_def = lambda nu_: -chi3 / 2 * (kap3 ** 2 - c3 ** 2) + nu_          # the paper's zeta (after eq:FMquaden)
paper_f = (-(kap0 - c0) * sp.cos(a) + s3 * sp.sin(a)) / rho             # fjzetaisohlx
paper_j = (kap0 - c0) * sp.sin(a) + s3 * sp.cos(a)
paper_zeta = (kap0 ** 2 - c0 ** 2) / 2 - (kap0 - c0) * sp.cos(a) ** 2 / rho + tau0 * s3
J = sp.simplify((G1 * SS[0] + G2 * SS[1] + G3.subs(nu, nu_c0) * SS[2]) / f_c0)
ok("fjzetaisohlx: f from F = f z_hat", zero(f_c0 - paper_f))
ok("fjzetaisohlx: j = S.F/f", zero(J - paper_j))
ok("fjzetaisohlx: zeta", zero(zeta_def(nu_c0) - paper_zeta))
# Equilibrium: eq:EL12 (isotropic) on the helix with this nu, any s3, c0, c3.
Hh = -Fiso
W = K1 * SS[0] + K2 * SS[1] + 2 * kap3 * SS[2] + Hh - nu_c0
EL1 = -d(SS[1], 2) - 2 * kap3 * d(SS[0]) + d(K1 * SS[2]) - K2 * W + kap3 ** 2 * SS[1]
EL2 = d(SS[0], 2) - 2 * kap3 * d(SS[1]) + d(K2 * SS[2]) + K1 * W - kap3 ** 2 * SS[0]
ok("helix (any s3, c0, c3) is an equilibrium of eq:EL12 with that nu", zero(EL1) and zero(EL2))
# Cylindrical reconstruction (eq:rhocyl, eq:phipzp) about F = f z_hat.
s3_f0 = sp.solve(sp.Eq(paper_f, 0), s3)[0]
s3_j0 = sp.solve(sp.Eq(paper_j, 0), s3)[0]
ok("text after kIsolsISOKR: f = 0 needs s3 = tau(1 - c0/kappa), then j = (kappa - c0) csc(a)",
   zero(s3_f0 - tau0 * (1 - c0 / kap0)) and zero(paper_j.subs(s3, s3_f0) - (kap0 - c0) / sp.sin(a)))
ok("text after kIsolsISOKR: j = 0 needs s3 = -(kappa - c0) tan(a), then f = -(kappa - c0)/(rho cos a)",
   zero(s3_j0 + (kap0 - c0) * sp.tan(a)) and zero(paper_f.subs(s3, s3_j0) + (kap0 - c0) / (rho * sp.cos(a))))
ok("eq:rhocyl: f^2 rho^2 = (kappa-c0)^2 + s3^2 - j^2",
   zero(paper_f ** 2 * rho ** 2 - ((kap0 - c0) ** 2 + s3 ** 2 - paper_j ** 2)))
ok("eq:phipzp: (f s3 - j f3)/(f^2 rho^2) = sin(alpha)/rho",
   zero((paper_f * s3 - paper_j * paper_f * sp.cos(a)) - sp.sin(a) / rho * paper_f ** 2 * rho ** 2))

# --------------------------------------------------------------------------------------
# E1  nu_(0)
# --------------------------------------------------------------------------------------
nu_corr = paper_zeta + chi3 / 2 * (kap3 ** 2 - c3 ** 2)
ok("E1 nu = zeta + chi3 (kappa3^2 - c3^2)/2 (from eq:F3 with H = -F)", zero(nu_c0 - nu_corr))
ok("E1 ... = zeta + s3^2/(2 chi3) + c3 s3", zero(nu_c0 - (paper_zeta + s3 ** 2 / (2 * chi3) + c3 * s3)))
zeta0 = kap0 ** 2 / 2 + tau0 * (s3 - tau0)                                # eq:f0j0zeta0
ok("eq:f0j0zeta0: zeta0 is fjzetaisohlx at c0 = 0", zero(paper_zeta.subs(c0, 0) - zeta0))
ok("eq:f0j0zeta0: f0 = (s3 - tau0)/ell, j0 = ell (kappa0^2 + s3 tau0)",
   zero(paper_f.subs(c0, 0) - (s3 - tau0) / ell) and zero(paper_j.subs(c0, 0) - ell * (kap0 ** 2 + s3 * tau0)))
paper_nu = zeta0 + s3 / (2 * chi3)                                        # the slip (text after fig:6)
diff_nu = sp.factor(sp.simplify(nu_c0.subs(c0, 0) - paper_nu))
ok("E1 paper's zeta0 + s3/(2 chi3) differs by s3 (s3 - 1 + 2 chi3 c3)/(2 chi3)",
   zero(diff_nu - s3 * (s3 - 1 + 2 * chi3 * c3) / (2 * chi3)))
ok("E1 anisotropic section's zeta0 + s3^2/(2 chi3) is right for c3 = 0",
   zero((nu_c0 - (paper_zeta + s3 ** 2 / (2 * chi3))).subs(c3, 0)))
energy_density = sp.simplify(Fiso.subs(c0, 0))
ok("eq:istoten: energy of L = 2 pi rho is pi rho (kappa0^2 + s3^2/chi3)",
   zero(2 * sp.pi * rho * energy_density - sp.pi * rho * (kap0 ** 2 + s3 ** 2 / chi3)))

# --------------------------------------------------------------------------------------
# E2  sign of f
# --------------------------------------------------------------------------------------
ok("E2 F3 = f cos(alpha) (F = f z_hat, z' = cos alpha), so z' = F3/f", zero(G3.subs(nu, nu_c0) - paper_f * sp.cos(a)))
f_bend = paper_f.subs(s3, 0)
ok("E2 pure bending (s3 = 0): f = (c0 - kappa) cos(alpha)/rho, so f > 0 <=> kappa < c0",
   zero(f_bend - (c0 - kap0) * sp.cos(a) / rho))
# Straight rod (kappa_I small, kappa3 = 0, c = 0): linearised eq:EL12 is kappa_I'' = F3 kappa_I
# with F3 = mu: oscillatory (Euler buckling) only for F3 < 0, i.e. F3 < 0 is compression.
eps = sp.Symbol("epsilon")
u1 = sp.Function("u1")(s)
lin = sp.diff(E2.subs({k1: eps * u1, k2: 0, k3: 0, c1: 0, c2: 0, c3: 0}).doit(), eps).subs(eps, 0)
ok("E2 straight rod: linearised E2 is u1'' - mu u1 = 0 with F3 = mu (buckles iff F3 < 0)",
   zero(lin - (sp.diff(u1, s, 2) - mu * u1)) and zero(F3.subs({k1: 0, k2: 0, k3: 0, c1: 0, c2: 0, c3: 0}).doit() - mu))

# --------------------------------------------------------------------------------------
# E4  eq:tauIsoKR: tau = -a_I
# --------------------------------------------------------------------------------------
kap, ff, jj, ze, S3 = sp.symbols("kappa f j zeta S3", real=True)
ups = ff * jj - S3 * ze                                                   # upsilon, def:alphabetaisoKR
a_I = ups / (kap - c0) ** 2 - S3 / 2
hel = {kap: kap0, ff: paper_f, jj: paper_j, ze: paper_zeta, S3: s3}
ok("E4 on the helix a_I = -tau (so eq:tauIsoKR 'tau = a_I' must read tau = -a_I)", zero(a_I.subs(hel) + tau0))
ok("E4 ... and a_I != +tau", not zero(a_I.subs(hel) - tau0))
A_expr = ff * jj - S3 * (-(kap ** 2 - c0 ** 2) / 2 + ze)                 # A = F J - F3 S3
ok("def:alphabetaisoKR: a_I = A/(kappa-c0)^2 - s3 kappa/(kappa-c0)",
   zero(A_expr / (kap - c0) ** 2 - S3 * kap / (kap - c0) - a_I))

# --------------------------------------------------------------------------------------
# Quadrature eq:Fstintkappaisorod (c0 = 0): kappa'^2 = G(kappa; f, j, zeta, s3) = E - V
# --------------------------------------------------------------------------------------
V = kap ** 4 / 4 - (ze - S3 ** 2 / 4) * kap ** 2 + ups ** 2 / kap ** 2
Eq_ = ff ** 2 - ze ** 2 - S3 * ups
Gq = Eq_ - V
b2 = ff ** 2 - (kap ** 2 / 2 - ze) ** 2 - (ups / kap + S3 * kap / 2) ** 2  # betaisoKR, c0 = 0
ok("eq:Fstintkappaisorod: b_I^2 = E - V (c0 = 0)", zero(b2 - Gq))
h0 = {kap: kap0, ff: (s3 - tau0) / ell, jj: ell * (kap0 ** 2 + s3 * tau0), ze: zeta0, S3: s3}
ok("helix: G = 0 and dG/dkappa = 0 (kappa = kappa0 is a double root)",
   zero(Gq.subs(h0)) and zero(sp.diff(Gq, kap).subs(h0)))
Q2 = sp.diff(V, kap, 2).subs(h0) / 2
ok("ckappa0: Q^2 = V''(kappa0)/2 = kappa0^2 + (2 tau0 - s3)^2", zero(Q2 - (kap0 ** 2 + (2 * tau0 - s3) ** 2)))

# E5 the two roots
R = sp.Symbol("R", positive=True)      # R = rho Q
root = sp.sqrt(R ** 2 - sp.sin(a) ** 4)
s3p, s3m = (2 * rho * tau0 + root) / rho, (2 * rho * tau0 - root) / rho
ok("E5 both roots rho s3 = 2 rho tau0 +- sqrt((rho Q)^2 - sin^4 a) give the same Q",
   zero(Q2.subs(s3, s3p) * rho ** 2 - R ** 2) and zero(Q2.subs(s3, s3m) * rho ** 2 - R ** 2))
ok("E5 |s3-| < s3+ for 0 < alpha < pi/2: s3+ - |s3-| = min(4 tau0, 2 sqrt(.)/rho) > 0",
   zero((s3p + s3m) - 4 * tau0) and zero((s3p - s3m) - 2 * root / rho))
ok("E5 s3- > 0 <=> (rho Q)^2 < sin^4 a + sin^2 2a (then the - root is met first twisting up)",
   zero((2 * rho * tau0) ** 2 - (sp.sin(a) ** 4 + sp.sin(2 * a) ** 2 - sp.sin(a) ** 4)))

# First-order relation (subsec:persoliso): G_p . p1 = 0
f1, j1, z1, s31, f2, j2, z2, s32 = sp.symbols("f1 j1 zeta1 s31 f2 j2 zeta2 s32", real=True)
P, P1, P2 = (ff, jj, ze, S3), (f1, j1, z1, s31), (f2, j2, z2, s32)
Gp = [sp.diff(Gq, v).subs(h0) for v in P]
lam = -2 * (s3 - tau0) ** 2
ok("first-order eq.: G_p.p1 = -2 (s3-tau0)^2 (ell tau0 f1 + j1/ell - tau0 s31 - zeta1) (paper's relation)",
   all(zero(g - lam * c) for g, c in zip(Gp, (ell * tau0, 1 / ell, -1, -tau0))))
zeta1_elim = ell * tau0 * f1 + j1 / ell - tau0 * s31

# E6 c_kappa(1): V_kappa,p . p1 with zeta1 eliminated
ck1 = sp.expand(sum(sp.diff(V, kap, v).subs(h0) * dv for v, dv in zip(P, P1)).subs(z1, zeta1_elim))
paper_ck1 = {f1: 2 * rho * (tau0 - s3), j1: -2 * (kap0 ** 2 + tau0 * (2 * tau0 - s3)) / rho,
             s31: (2 * s3 * (kap0 ** 2 - tau0 ** 2) + 4 * tau0 ** 3) / kap0}
corr_ck1 = {f1: 2 * sp.sin(a) * (tau0 - s3), j1: -2 * ell * (kap0 ** 2 + tau0 * (2 * tau0 - s3)) / rho,
            s31: paper_ck1[s31]}
ok("E6 c_kappa(1) corrected: f1 coef 2 sin(a)(tau0 - s3), j1 coef -2 ell (kappa0^2 + tau0(2tau0-s3))/rho",
   all(zero(ck1.coeff(v) - c) for v, c in corr_ck1.items()))
ok("E6 paper's printed f1, j1 coefficients are wrong in general (dimensionally inconsistent)",
   not zero(ck1.coeff(f1) - paper_ck1[f1]) and not zero(ck1.coeff(j1) - paper_ck1[j1]))
ok("E6 ... and right in units ell = 1 (rho -> sin a): the paper set ell = 1 there",
   all(zero((ck1.coeff(v) - c).subs(rho, sp.sin(a))) for v, c in paper_ck1.items()))

# E6 c_kappa(2) = G_p.p2 + (1/2) p1.G_pp.p1  (zeta1 eliminated; zeta2 kept, as printed)
ck2 = sum(sp.diff(Gq, v).subs(h0) * dv for v, dv in zip(P, P2))
ck2 += sp.Rational(1, 2) * sum(sp.diff(Gq, u, v).subs(h0) * du * dv for u, du in zip(P, P1) for v, dv in zip(P, P1))
ck2 = sp.expand(ck2.subs(z1, zeta1_elim))


def paper_ck2(rho_, p_, ell_, lin_factor=1):
    return (lin_factor * (tau0 - s3) ** 2 * (-p_ * f2 + z2 - j2 / ell_ + tau0 * s32)
            + 2 * (tau0 - s3) * (j1 - ell_ * tau0 * s31) * f1 - (kap0 ** 2 + tau0 ** 2) / rho_ ** 2 * j1 ** 2
            + 2 * (kap0 ** 2 * s3 + tau0 ** 3) / (kap0 * rho_) * s31 * j1
            - tau0 * (tau0 ** 3 / kap0 ** 2 - tau0 + 2 * s3) * s31 ** 2)


rng_syms = [(a, 0.2, 1.4), (rho, 0.5, 2.0), (s3, -2.0, 3.0)] + [(v, -1.0, 1.0) for v in P1 + P2]
sin_rho = lambda e: e.subs(rho, sp.sin(a))  # noqa: E731   units ell = 1
ok("E6 c_kappa(2) as printed is wrong (numeric)", not zero_numeric(ck2 - paper_ck2(rho, pitch, ell), rng_syms))
ok("E6 c_kappa(2) = printed with ell = 1 (rho -> sin a, p -> cos a) and its first term doubled (numeric)",
   zero_numeric(sin_rho(ck2 - paper_ck2(rho, pitch, ell, lin_factor=2)), rng_syms))
ok("E6 ... the first term NOT doubled fails even with ell = 1 (numeric)",
   not zero_numeric(sin_rho(ck2 - paper_ck2(rho, pitch, ell)), rng_syms))
corr_ck2 = (2 * (tau0 - s3) ** 2 * (-ell * tau0 * f2 + z2 - j2 / ell + tau0 * s32)
            + 2 * (tau0 - s3) * (j1 - ell * tau0 * s31) * f1 - j1 ** 2 / rho ** 2
            + 2 * (kap0 ** 2 * s3 + tau0 ** 3) / (kap0 * sp.sin(a)) * s31 * j1
            - tau0 * (tau0 ** 3 / kap0 ** 2 - tau0 + 2 * s3) * s31 ** 2)
ok("E6 c_kappa(2) in general units (ERRATA form) (numeric)", zero_numeric(ck2 - corr_ck2, rng_syms))

# E7 solution of kappa1'^2 + c0 kappa1^2 + c1 kappa1 = c2
kM, Qs, A1, A2 = sp.symbols("kappaM Q c_k1 c_k2", real=True)
Sq = sp.Symbol("Sq")        # sin Q(s - s0); cos^2 = 1 - Sq^2


def residual(kc_, kM2_):
    k1_ = kM * Sq + kc_          # kappa_(1);  kappa_(1)'^2 = kM^2 Q^2 (1 - Sq^2)
    e = sp.expand(kM ** 2 * Qs ** 2 * (1 - Sq ** 2) + Qs ** 2 * k1_ ** 2 + A1 * k1_ - A2)
    return sp.expand(e.subs(kM ** 2, kM2_).subs(kM, sp.sqrt(kM2_)))


ok("E7 kappa_c(1) = -c_k1/(2 c_k0), kappa_M(1)^2 = c_k2/c_k0 + c_k1^2/(4 c_k0^2) solve it (c_k0 = Q^2)",
   residual(-A1 / (2 * Qs ** 2), A2 / Qs ** 2 + A1 ** 2 / (4 * Qs ** 4)) == 0)
ok("E7 the paper's kappa_c(1) = +c_k1/(2 c_k0), kappa_M(1)^2 = c_k2/c_k0 - c_k1^2/(4 c_k0^2) do not",
   residual(A1 / (2 * Qs ** 2), A2 / Qs ** 2 - A1 ** 2 / (4 * Qs ** 4)) != 0)

# E8 crhophiz coefficients: rho, phi', z' from eq:rhocyl, eq:phipzp (f > 0: s3 = tau0 + w, w > 0)
# rho from eq:rhocyl, f^2 rho^2 = kappa^2 + s3^2 - j^2 =: N, so (implicitly, no sqrt)
# d rho = (dN - 2 rho^2 f df)/(2 rho f^2) at rho = rho_(0).
Nrho = kap ** 2 + S3 ** 2 - jj ** 2
f0, j0 = (s3 - tau0) / ell, ell * (kap0 ** 2 + s3 * tau0)
ok("rho_(0) from eq:rhocyl is rho", zero(Nrho.subs(h0) - f0 ** 2 * rho ** 2))
dR = {v: ((sp.diff(Nrho, v) - (2 * rho ** 2 * ff if v == ff else 0)) / (2 * rho * ff ** 2)).subs(h0)
      for v in (kap,) + P}
ok("c_rho(0) = kappa0/(f0^2 rho0)", zero(dR[kap] - kap0 / (f0 ** 2 * rho)))
ok("c_rho(1): f1, j1 coefficients -rho0/f0, -j0/(f0^2 rho0) as printed",
   zero(dR[ff] + rho / f0) and zero(dR[jj] + j0 / (f0 ** 2 * rho)))
ok("E8 c_rho(1): s31 coefficient is +s3/(f0^2 rho0) (paper: -s3/(f0^2 rho0))",
   zero(dR[S3] - s3 / (f0 ** 2 * rho)) and not zero(dR[S3] + s3 / (f0 ** 2 * rho)))
Phi = (ff * S3 - jj * (-kap ** 2 / 2 + ze)) / (kap ** 2 + S3 ** 2 - jj ** 2)
Zp = (-kap ** 2 / 2 + ze) / ff
z0_, s30 = zeta0, s3
c_phi0 = kap0 / (f0 ** 3 * rho ** 3) * (((2 * z0_ - kap0 ** 2) / (f0 * rho) + f0 * rho) * j0 - 2 * s30 / rho)
c_phi1 = {ff: s30 / (f0 ** 2 * rho ** 2),
          jj: ((j0 * (kap0 ** 2 - 2 * z0_) / f0 + 2 * s30) * j0 / (f0 * rho ** 2) + kap0 ** 2 / 2 - z0_) / (f0 ** 2 * rho ** 2),
          S3: ((j0 * (2 * z0_ - kap0 ** 2) / f0 - 2 * s30) * s30 / (f0 ** 2 * rho ** 2) + 1) / (f0 * rho ** 2),
          ze: -j0 / (f0 ** 2 * rho ** 2)}
num = [(a, 0.2, 1.4), (rho, 0.5, 2.0), (s3, 1.2, 3.0)]
ok("c_phi(0), c_phi(1) as printed (numeric)",
   zero_numeric(sp.diff(Phi, kap).subs(h0) - c_phi0, num)
   and all(zero_numeric(sp.diff(Phi, v).subs(h0) - c, num) for v, c in c_phi1.items()))
dZ = {v: sp.diff(Zp, v).subs(h0) for v in (kap,) + P}
cz1 = {ff: dZ[ff] + dZ[ze] * ell * tau0, jj: dZ[jj] + dZ[ze] / ell, S3: dZ[S3] - dZ[ze] * tau0}  # zeta1 eliminated
ok("c_z(0) = -kappa0/f0", zero(dZ[kap] + kap0 / f0))
ok("E8 c_z(1) (zeta1 eliminated): f1 coefficient is 0, j1: 1/(ell f0), s31: -tau0/f0",
   zero(cz1[ff]) and zero(cz1[jj] - 1 / (ell * f0)) and zero(cz1[S3] + tau0 / f0))
paper_cz1_f = lambda p_: -((kap0 ** 2 - 2 * zeta0) / (2 * f0) + p_) / f0  # noqa: E731
ok("E8 c_z(1) printed f1 coefficient -((k0^2-2 zeta0)/(2 f0) + p)/f0 is wrong for p = rho cot a",
   not zero(paper_cz1_f(pitch)))
ok("E8 ... and vanishes for p -> p/ell = cos a (units ell = 1)", zero(paper_cz1_f(pitch / ell)))

# Amplitude relations (families I-III) follow from c_rho(0), c_z(0) as printed.
n = sp.Symbol("n", positive=True, integer=True)
zb = (-sp.Rational(1, 1)) ** n * kap0 / (f0 * n / rho)         # z1(L/2)/kappa_M for family I: -c_z0/Q cos(pi n)
ok("family I: kappa_M = (-1)^n n csc^2(a) f0 z_b", zero(sp.simplify(1 / zb - (-1) ** n * n / sp.sin(a) ** 2 * f0)))
ok("family II/III: 1/c_rho(0) = csc^2(a) rho0^2 f0^2", zero(f0 ** 2 * rho / kap0 - rho ** 2 * f0 ** 2 / sp.sin(a) ** 2))

# --------------------------------------------------------------------------------------
# E9  Fig. 7 limits (isotropic, + root, any chi3), scaled as in the text
# --------------------------------------------------------------------------------------
def loads(alpha, s3_):
    k_, t_ = sp.sin(alpha) ** 2 / rho, sp.sin(2 * alpha) / (2 * rho)
    f_ = (s3_ * sp.sin(alpha) - k_ * sp.cos(alpha)) / rho
    j_ = k_ * sp.sin(alpha) + s3_ * sp.cos(alpha)
    z_ = k_ ** 2 / 2 + t_ * (s3_ - t_)
    return dict(f=rho ** 2 * f_, j=rho * j_, nu=rho ** 2 * (z_ + s3_ ** 2 / (2 * chi3)),
                nu_paper=rho ** 2 * (z_ + s3_ / (2 * chi3)), h=rho ** 2 * (k_ ** 2 + s3_ ** 2 / chi3))


def plus_root(alpha):
    return (sp.sin(2 * alpha) + sp.sqrt(R ** 2 - sp.sin(alpha) ** 4)) / rho


line, circle = loads(0, plus_root(0)), loads(sp.pi / 2, plus_root(sp.pi / 2))
bline, bcircle = loads(0, 0), loads(sp.pi / 2, 0)
ok("E9 Fig7(a) rho^2 f0 = 0 for the line", zero(line["f"]))
ok("E9 Fig7(a) rho^2 f0 -> sqrt((rho Q)^2 - 1) for the circle", zero(circle["f"] - sp.sqrt(R ** 2 - 1)))
ok("E9 Fig7(a) f0 > 0 (+ root, 0<a<pi/2): rho(s3 - tau0) = rho tau0 + sqrt(.) > 0",
   zero(rho * (plus_root(a) - tau0) - (rho * tau0 + root)))
ok("E9 Fig7(a) pure bending f0 = -kappa0 cos(a)/rho < 0", zero(loads(a, 0)["f"] + sp.sin(a) ** 2 * sp.cos(a)))
cmax = (-R + sp.sqrt(R ** 2 + 4)) / 2          # cos(alpha) with sin^2(alpha) = R cos(alpha)
g = (1 - cmax ** 2) * cmax + sp.sqrt(1 - cmax ** 2) * sp.sqrt(R ** 2 - (1 - cmax ** 2) ** 2)
ok("E9 remark: max over alpha of rho^2 f0 is exactly rho Q (Cauchy-Schwarz; at sin^2 a = rho Q cos a)",
   zero_numeric(g - R, [(R, 0.3, 3.0)]))
ok("E9 Fig7(b) rho j0 = rho Q for the line; 0 in pure bending", zero(line["j"] - R) and zero(bline["j"]))
ok("E9 Fig7(b) rho j0 = 1 for the circle (all cases)", zero(circle["j"] - 1) and zero(bcircle["j"] - 1))
ok("E9 Fig7(b) pure bending rho j0 = sin^3(a): monotone, no interior maximum ('in all cases' is wrong there)",
   zero(loads(a, 0)["j"] - sp.sin(a) ** 3))
ok("E9 Fig7(c) rho^2 nu0 = (rho Q)^2/(2 chi3) for the line", zero(line["nu"] - R ** 2 / (2 * chi3)))
ok("E9 Fig7(c) ... which the paper's own 'zeta + s3/(2chi3)' would not give (rho (rho Q)/(2 chi3))",
   zero(line["nu_paper"] - rho * R / (2 * chi3)))
ok("E9 Fig7(c) circle: 1/2 (1 - 1/chi3 + (rho Q)^2/chi3)", zero(circle["nu"] - (1 - 1 / chi3 + R ** 2 / chi3) / 2))
ok("E9 Fig7(c) pure bending: 0 (line), sin^2 a (sin^2 a/2 - cos^2 a) (<0 first), 1/2 (circle)",
   zero(bline["nu"]) and zero(bcircle["nu"] - sp.Rational(1, 2))
   and zero(loads(a, 0)["nu"] - sp.sin(a) ** 2 * (sp.sin(a) ** 2 / 2 - sp.cos(a) ** 2)))
ok("E9 Fig7(d) rho h0/pi = (rho Q)^2/chi3 (line), 1 - 1/chi3 + (rho Q)^2/chi3 (circle)",
   zero(line["h"] - R ** 2 / chi3) and zero(circle["h"] - (1 - 1 / chi3 + R ** 2 / chi3)))
ok("E9 Fig7(d) pure bending: 0 (line) -> 1 (circle)", zero(bline["h"]) and zero(bcircle["h"] - 1))

# Family values: Q rho for the three families, L = 2 pi rho
x1, x2, x3 = (sp.nsolve(sp.tan(sp.Symbol("x")) - sp.Symbol("x"), sp.Symbol("x"), g) for g in (4.49, 7.72, 10.90))
ok("family III: QL/2 = 4.493409, 7.725252, 10.904122 -> Q rho = 1.4303, 2.4590, 3.4709 (paper 1.43, 2.459, 3.471)",
   abs(x1 / sp.pi - 1.43030) < 1e-4 and abs(x2 / sp.pi - 2.45902) < 1e-4 and abs(x3 / sp.pi - 3.47089) < 1e-4)
ok("family III: (Q rho)^2 = 2.046 (paper's sqrt(2.046 - ...))", abs((x1 / sp.pi) ** 2 - 2.046) < 5e-4)
ok("family II n = 1 exists iff sin^4 a <= 1/4, i.e. a <= pi/4 (inclusive; double root s3 = 2 tau0 at pi/4)",
   zero(root.subs({R: sp.Rational(1, 2), a: sp.pi / 4})))

# --------------------------------------------------------------------------------------
# E10  Fig. 11 limits (anisotropic zeroth order: s3 = chi3 kappa3, rho kappa3 = rho q + rho tau0, c = 0)
# --------------------------------------------------------------------------------------
r = sp.Symbol("r", positive=True)   # r = q rho
aniso = lambda alpha: loads(alpha, chi3 * (r + sp.sin(2 * alpha) / 2) / rho)  # noqa: E731
al, ac = aniso(0), aniso(sp.pi / 2)
ok("E10 Fig11(a) f0 = 0 (line), rho^2 f0 = chi3 q rho (circle)", zero(al["f"]) and zero(ac["f"] - chi3 * r))
ok("E10 Fig11(a) rho^2 f0 = sin a (chi3 r - (1 - chi3) sin(2a)/2): > 0 for chi3 = 2/3, r >= 1/4 (0 only at r=1/4, a=pi/4)",
   zero(aniso(a)["f"] - sp.sin(a) * (chi3 * r - (1 - chi3) * sp.sin(2 * a) / 2))
   and zero((aniso(a)["f"] / sp.sin(a)).subs({chi3: sp.Rational(2, 3), r: sp.Rational(1, 4), a: sp.pi / 4})))
ok("E10 Fig11(b) rho j0 = chi3 rho q for the line (paper writes chi3 q: rho0 missing), 1 for the circle",
   zero(al["j"] - chi3 * r) and zero(ac["j"] - 1))
ok("E10 Fig11(c) rho^2 nu0 = chi3 (rho q)^2/2 (line), (1 + chi3 (rho q)^2)/2 (circle)",
   zero(al["nu"] - chi3 * r ** 2 / 2) and zero(ac["nu"] - (1 + chi3 * r ** 2) / 2))
ok("E10 Fig11(d) rho h0/pi = chi3 (rho q)^2 (line), 1 + chi3 (rho q)^2 (circle)",
   zero(al["h"] - chi3 * r ** 2) and zero(ac["h"] - 1 - chi3 * r ** 2))
ok("E10 family III (anisotropic): q rho = 4.493409/(2 pi) = 0.7151 (text near Fig. 11 says 0.714)",
   abs(x1 / (2 * sp.pi) - 0.71515) < 1e-4 and round(float(x1 / (2 * sp.pi)), 3) == 0.715)

print()
if FAILURES:
    print(f"{len(FAILURES)} check(s) FAILED")
    sys.exit(1)
print("all checks OK")

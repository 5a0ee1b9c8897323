"""Compiled right-hand side, Jacobians and observables of the equilibrium equations.

Core equations (all quantities scaled by k; S = dF/dkappa, G = dS/dkappa, H = -F):

    T        = kappa_2 S_1 - kappa_1 S_2                          (S_3' by eq:sym12)
    kappa'   = G^{-1} (S_1', S_2', T)
    W        = kappa_i S_i + H - nu = kappa.S - F - nu           (F_3 = -W, eq:F3)
    S_1''    =  S_2 kappa_3' + 2 kappa_3 S_2' - kappa_2' S_3 - kappa_2 T
                - kappa_1 (W + kappa_3 S_3) + kappa_3^2 S_1      (E_2 = 0, eq:EL12)
    S_2''    = -S_1 kappa_3' - 2 kappa_3 S_1' + kappa_1' S_3 + kappa_1 T
                - kappa_2 (W + kappa_3 S_3) + kappa_3^2 S_2      (E_1 = 0, eq:EL12)

with the force in the material frame (``eq:vecF``)
F_1 = -S_2' - kappa_3 S_1 + kappa_1 S_3, F_2 = S_1' - kappa_3 S_2 + kappa_2 S_3, F_3 = -W.

Every derivative is propagated forward through the same intermediate quantities
(a hand-written forward mode over the six inputs kappa_1..3, S_1', S_2', nu), so the
Jacobian is exact; each input's column is carried in scalars, and only what other kernels
read is stored.  Measured at 2001 points (``evaluate_system`` with and without ``want_jac``,
best of 7, two alternations with the columns in arrays): the planar elastica's Jacobian (three
carried inputs) 180-310 ns a point against 390-400 ns in arrays and its right-hand side's
60-90 ns; Greenhill's rod in the material frame (12 states, the writes of a 12 x 12 Jacobian a
point) 480-560 ns against 550-660, ranges that overlap.

Energy parameters p_k that enter the density linearly, F = F_fixed + sum_k p_k T_k(kappa)
(:class:`rodbvp.energy.models.LinearParameter`, e.g. chi2 of ``eq:ABendEnDens``), are further
forward-mode inputs: their columns start from dkappa = dS' = 0 with dS = dT_k/dkappa (the
torque of the term set), dG = the term set's Hessian in place of (dG/dkappa) dkappa, and
d(energy) = T_k(kappa) in place of S . dkappa; everything downstream (kappa', S'', the force,
the cylindrical rates) is propagated by the same lines as the other inputs.  The kernels take
the coefficients of the density at the current values (the caller adds p_k T_k) and, per
parameter whose column is wanted, the term set's coefficients and quadratic data.  The
independent variable is t = s / L on an interval of unit length; every derivative is
scaled by the length L, so L can be a continuation or unknown parameter.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rodbvp.energy.kernels import MAX_EXPONENT, evaluate_energy_into

#: Number of core states and of forward-mode inputs (core states plus nu); energy-parameter
#: columns follow these, one per linear parameter whose derivative is wanted.
N_CORE = 5
N_INPUT = 6
#: Index of nu among the forward-mode inputs.
NU = 5
#: Every core input carried (the end-condition, observable and residual kernels, which work
#: with all of them).
ALL_CARRIED = np.ones(N_CORE, dtype=np.bool_)
#: Rows of the observables array returned by :func:`observables`.
OBSERVABLES = (
    "F1", "F2", "F3", "F_squared", "F_dot_S", "S1", "S2", "S3",
    "energy_density", "kappa_dot_S",
)


@njit(cache=True, error_model="numpy", inline="always")
def _inverse3(G):
    """G^{-1} of a 3x3 G by its adjugate, row by row as a 9-tuple (G is checked invertible
    upstream): computed once per point, for u and for every forward-mode column of du."""
    a, b, c = G[0, 0], G[0, 1], G[0, 2]
    d, e, f = G[1, 0], G[1, 1], G[1, 2]
    g, h, i = G[2, 0], G[2, 1], G[2, 2]
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    r = 1.0 / (a * A + b * B + c * C)
    return (A * r, (c * h - b * i) * r, (b * f - c * e) * r,
            B * r, (a * i - c * g) * r, (c * d - a * f) * r,
            C * r, (b * g - a * h) * r, (a * e - b * d) * r)


@njit(cache=True, error_model="numpy", inline="always")
def _apply3(inverse, v, out):
    """out = inverse v, the inverse as :func:`_inverse3` gives it."""
    for row in range(3):
        out[row] = inverse[3 * row] * v[0] + inverse[3 * row + 1] * v[1] + inverse[3 * row + 2] * v[2]


@njit(cache=True, error_model="numpy", inline="always")
def _quadratic_energy(k1, k2, k3, quad, S, G, dG, third) -> float:
    """Fast path for quadratic energies F = kappa.G0 kappa / 2 + b.kappa + c, packed in
    ``quad`` = (1, G0 row by row, b, c): S = G0 kappa + b, G = G0, dG = 0."""
    kappa = (k1, k2, k3)
    F = quad[13]
    for i in range(3):
        S[i] = quad[10 + i]
        for j in range(3):
            G[i, j] = quad[1 + 3 * i + j]
            S[i] += G[i, j] * kappa[j]
        F += (0.5 * (S[i] - quad[10 + i]) + quad[10 + i]) * kappa[i]
    if third:
        dG[:, :, :] = 0.0
    return F


@njit(cache=True, error_model="numpy", inline="always")
def _core_point(core, nu, exps, coefs, ccoef, quad, want_jac, work, f, J, pcoefs, pquad, carried):
    """Core right-hand side f (5,) at one point; with want_jac (True, or None: see
    :func:`evaluate_system`) also J (5, 6 + k) =
    df/d(core, nu, p_1..p_k), the last k columns those of the linear energy parameters whose
    term sets are the rows of ``pcoefs`` (k, n) / ``pquad`` (k, 14).

    ``work`` is a scratch tuple of arrays created by :func:`_workspace` (with 6 + k columns).
    ``carried`` (N_CORE booleans) says which core inputs the layout has states for: the
    forward-mode columns of the others (a planar rod's kappa_1, kappa_3 and P_1) are never read,
    and are zeroed instead of computed (a third of the planar Jacobian's cost).
    Returns (energy, T, W); the forward-mode arrays (S, dS, Fvec, dF, ...) stay in ``work`` for
    reuse by the reconstruction and the end conditions.
    """
    S, G, dG, u, v, tmp, dS, Fvec, dF, powers, order, Sp, Gp, dGp, Ep = work
    k1, k2, k3 = core[0], core[1], core[2]
    P1, P2 = core[3], core[4]
    quadratic = exps is None or quad[0] != 0.0  # exps is None: a quadratic energy, the else pruned
    if quadratic:
        energy = _quadratic_energy(k1, k2, k3, quad, S, G, dG, want_jac is not None)
    else:
        energy = evaluate_energy_into(k1, k2, k3, exps, coefs, ccoef, S, G, dG, want_jac is not None, powers,
                                      order)
    T = k2 * S[0] - k1 * S[1]
    v[0], v[1], v[2] = P1, P2, T
    inverse = _inverse3(G)
    _apply3(inverse, v, u)
    W = k1 * S[0] + k2 * S[1] + k3 * S[2] - energy - nu
    A = W + k3 * S[2]
    f[0], f[1], f[2] = u[0], u[1], u[2]
    f[3] = S[1] * u[2] + 2.0 * k3 * P2 - u[1] * S[2] - k2 * T - k1 * A + k3 * k3 * S[0]
    f[4] = -S[0] * u[2] - 2.0 * k3 * P1 + u[0] * S[2] + k1 * T - k2 * A + k3 * k3 * S[1]
    Fvec[0] = -P2 - k3 * S[0] + k1 * S[2]
    Fvec[1] = P1 - k3 * S[1] + k2 * S[2]
    Fvec[2] = -W
    if want_jac is None:
        return energy, T, W
    n_linear = pcoefs.shape[0]
    for x in range(N_INPUT + n_linear):
        if x < N_CORE and not carried[x]:
            for i in range(N_CORE):
                J[i, x] = 0.0
            for i in range(3):
                dS[i, x] = 0.0
                dF[i, x] = 0.0
            continue
        # the input's own direction as scalars (the unit vector of a core input, zero for nu and
        # the energy parameters): every column is computed in registers by the same arithmetic
        # as with arrays, and only what other kernels read (dS, dF) and J are stored
        dk0 = 1.0 if x == 0 else 0.0
        dk1 = 1.0 if x == 1 else 0.0
        dk2 = 1.0 if x == 2 else 0.0
        dP0 = 1.0 if x == 3 else 0.0
        dP1 = 1.0 if x == 4 else 0.0
        if x < N_INPUT:
            dS0 = G[0, 0] * dk0 + G[0, 1] * dk1 + G[0, 2] * dk2
            dS1 = G[1, 0] * dk0 + G[1, 1] * dk1 + G[1, 2] * dk2
            dS2 = G[2, 0] * dk0 + G[2, 1] * dk1 + G[2, 2] * dk2
            # -(dG . dk) u (dG = 0 for a quadratic energy), and d(energy) = S . dk
            for i in range(3):
                acc = 0.0
                if not quadratic:
                    for j in range(3):
                        acc += dG[i, j, 0] * dk0 * u[j]
                        acc += dG[i, j, 1] * dk1 * u[j]
                        acc += dG[i, j, 2] * dk2 * u[j]
                tmp[i] = -acc
            denergy = S[0] * dk0 + S[1] * dk1 + S[2] * dk2
        else:
            # a linear energy parameter: dS = grad T_p, dG = Hessian of T_p, d(energy) = T_p
            row = x - N_INPUT
            if exps is None or pquad[row, 0] != 0.0:
                Ep[0] = _quadratic_energy(k1, k2, k3, pquad[row], Sp, Gp, dGp, False)
            else:
                Ep[0] = evaluate_energy_into(k1, k2, k3, exps, pcoefs[row], 0.0, Sp, Gp, dGp, False,
                                             powers, order)
            dS0, dS1, dS2 = Sp[0], Sp[1], Sp[2]
            for i in range(3):
                tmp[i] = -(Gp[i, 0] * u[0] + Gp[i, 1] * u[1] + Gp[i, 2] * u[2])
            denergy = Ep[0]
        dS[0, x], dS[1, x], dS[2, x] = dS0, dS1, dS2
        dT = dk1 * S[0] + k2 * dS0 - dk0 * S[1] - k1 * dS1
        # du = G^{-1} (dv - dG u)
        tmp[0] += dP0
        tmp[1] += dP1
        tmp[2] += dT
        _apply3(inverse, tmp, v)
        du0, du1, du2 = v[0], v[1], v[2]
        # dW = d(kappa.S - F) - dnu
        dW = (dk0 * S[0] + dk1 * S[1] + dk2 * S[2]
              + k1 * dS0 + k2 * dS1 + k3 * dS2 - denergy - (1.0 if x == NU else 0.0))
        dA = dW + dk2 * S[2] + k3 * dS2
        J[0, x], J[1, x], J[2, x] = du0, du1, du2
        J[3, x] = (dS1 * u[2] + S[1] * du2 + 2.0 * (dk2 * P2 + k3 * dP1)
                   - du1 * S[2] - u[1] * dS2 - dk1 * T - k2 * dT
                   - dk0 * A - k1 * dA
                   + 2.0 * k3 * dk2 * S[0] + k3 * k3 * dS0)
        J[4, x] = (-dS0 * u[2] - S[0] * du2 - 2.0 * (dk2 * P1 + k3 * dP0)
                   + du0 * S[2] + u[0] * dS2 + dk0 * T + k1 * dT
                   - dk1 * A - k2 * dA
                   + 2.0 * k3 * dk2 * S[1] + k3 * k3 * dS1)
        dF[0, x] = -dP1 - dk2 * S[0] - k3 * dS0 + dk0 * S[2] + k1 * dS2
        dF[1, x] = dP0 - dk2 * S[1] - k3 * dS1 + dk1 * S[2] + k2 * dS2
        dF[2, x] = -dW
    return energy, T, W


@njit(cache=True, error_model="numpy")
def core_point_with_jacobian(core, nu, exps, coefs, ccoef, quad, work, f, J, pcoefs, pquad):
    """:func:`_core_point` with its Jacobian as a compiled function of its own.  Kernels that
    evaluate a few points (the end conditions) call it: inlined, it would be compiled again
    into each of them, seconds of a cold start.  The mesh kernels inline :func:`_core_point`,
    where a call per node would cost time."""
    return _core_point(core, nu, exps, coefs, ccoef, quad, True, work, f, J, pcoefs, pquad, ALL_CARRIED)


@njit(cache=True, error_model="numpy")
def core_point_values(core, nu, exps, coefs, ccoef, quad, work, f, J, pcoefs, pquad):
    """:func:`_core_point` without its Jacobian as a compiled function of its own (for the
    kernels of observables and residuals, as :func:`core_point_with_jacobian`)."""
    return _core_point(core, nu, exps, coefs, ccoef, quad, None, work, f, J, pcoefs, pquad, ALL_CARRIED)


@njit(cache=True, error_model="numpy")
def _workspace(n_inputs):
    """Scratch of :func:`_core_point` for ``n_inputs`` forward-mode columns (N_INPUT plus one per
    linear energy parameter whose column is wanted)."""
    return (
        np.empty(3), np.empty((3, 3)), np.empty((3, 3, 3)),  # S, G, dG
        np.empty(3), np.empty(3), np.empty(3),  # u, v, tmp
        np.empty((3, n_inputs)), np.empty(3), np.empty((3, n_inputs)),  # dS, Fvec, dF
        np.empty((3, MAX_EXPONENT + 1)), np.zeros(3, dtype=np.int64),  # energy scratch
        np.empty(3), np.empty((3, 3)), np.empty((3, 3, 3)), np.empty(1),  # a term set's S, G, dG, value
    )


@njit(cache=True, error_model="numpy")
def no_linear_parameters(n_terms):
    """Empty term-set arrays, (0, n_terms) and (0, 14): no energy-parameter columns."""
    return np.zeros((0, n_terms)), np.zeros((0, 14))


@njit(cache=True, error_model="numpy", inline="always")
def _cylindrical(S, Fvec, dS, dF, want_jac, out, dout):
    """phi', z' about the force axis (eq:phipzp) and their derivatives d/d(core, nu, p)."""
    F2 = Fvec[0] ** 2 + Fvec[1] ** 2 + Fvec[2] ** 2
    Fm = np.sqrt(F2)
    FS = Fvec[0] * S[0] + Fvec[1] * S[1] + Fvec[2] * S[2]
    Jt = FS / Fm
    S2 = S[0] ** 2 + S[1] ** 2 + S[2] ** 2
    D = S2 - Jt * Jt
    N = Fm * S[2] - Jt * Fvec[2]
    out[0] = N / D
    out[1] = Fvec[2] / Fm
    if want_jac is None:
        return
    for x in range(dout.shape[1]):
        dFm = (Fvec[0] * dF[0, x] + Fvec[1] * dF[1, x] + Fvec[2] * dF[2, x]) / Fm
        dFS = (dF[0, x] * S[0] + dF[1, x] * S[1] + dF[2, x] * S[2]
               + Fvec[0] * dS[0, x] + Fvec[1] * dS[1, x] + Fvec[2] * dS[2, x])
        dJ = dFS / Fm - FS * dFm / F2
        dD = 2.0 * (S[0] * dS[0, x] + S[1] * dS[1, x] + S[2] * dS[2, x]) - 2.0 * Jt * dJ
        dN = dFm * S[2] + Fm * dS[2, x] - dJ * Fvec[2] - Jt * dF[2, x]
        dout[0, x] = dN / D - N * dD / (D * D)
        dout[1, x] = dF[2, x] / Fm - Fvec[2] * dFm / F2


@njit(cache=True, error_model="numpy", inline="always")
def _frame(q, kappa, out):
    """Quaternion q' = q (0, kappa) / 2 and position Y' = e3(q) (def:Streqs)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    k1, k2, k3 = kappa[0], kappa[1], kappa[2]
    out[0] = -0.5 * (x * k1 + y * k2 + z * k3)
    out[1] = 0.5 * (w * k1 + y * k3 - z * k2)
    out[2] = 0.5 * (w * k2 + z * k1 - x * k3)
    out[3] = 0.5 * (w * k3 + x * k2 - y * k1)
    out[4] = 2.0 * (x * z + w * y)
    out[5] = 2.0 * (y * z - w * x)
    out[6] = w * w - x * x - y * y + z * z


@njit(cache=True, error_model="numpy", inline="always")
def _frame_jac(q, kappa, dq, dkappa):
    """d(frame rhs)/dq (7, 4) and d/dkappa (7, 3)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    k1, k2, k3 = kappa[0], kappa[1], kappa[2]
    dq[:, :] = 0.0
    dkappa[:, :] = 0.0
    dq[0, 1], dq[0, 2], dq[0, 3] = -0.5 * k1, -0.5 * k2, -0.5 * k3
    dq[1, 0], dq[1, 2], dq[1, 3] = 0.5 * k1, 0.5 * k3, -0.5 * k2
    dq[2, 0], dq[2, 1], dq[2, 3] = 0.5 * k2, -0.5 * k3, 0.5 * k1
    dq[3, 0], dq[3, 1], dq[3, 2] = 0.5 * k3, 0.5 * k2, -0.5 * k1
    dkappa[0, 0], dkappa[0, 1], dkappa[0, 2] = -0.5 * x, -0.5 * y, -0.5 * z
    dkappa[1, 0], dkappa[1, 1], dkappa[1, 2] = 0.5 * w, -0.5 * z, 0.5 * y
    dkappa[2, 0], dkappa[2, 1], dkappa[2, 2] = 0.5 * z, 0.5 * w, -0.5 * x
    dkappa[3, 0], dkappa[3, 1], dkappa[3, 2] = -0.5 * y, 0.5 * x, 0.5 * w
    dq[4, 0], dq[4, 1], dq[4, 2], dq[4, 3] = 2.0 * y, 2.0 * z, 2.0 * w, 2.0 * x
    dq[5, 0], dq[5, 1], dq[5, 2], dq[5, 3] = -2.0 * x, -2.0 * w, 2.0 * z, 2.0 * y
    dq[6, 0], dq[6, 1], dq[6, 2], dq[6, 3] = 2.0 * w, -2.0 * x, -2.0 * y, 2.0 * z


@njit(cache=True, error_model="numpy", inline="always")
def _helical_terms(q, y, frame_row, col, rate, out):
    """Add the terms of a helical layout (rows turned back about z at the rate Omega):
    -(Omega/2) z (x) q to q' and -Omega z x Y to Y', with z (x) (w, x, y, z) = (-z, -y, x, w)."""
    half = 0.5 * rate
    out[0] += half * q[3]
    out[1] += half * q[2]
    out[2] -= half * q[1]
    out[3] -= half * q[0]
    out[4] += rate * y[frame_row + 5, col]
    out[5] -= rate * y[frame_row + 4, col]


@njit(cache=True, error_model="numpy", inline="always")
def _twist_free_terms(core, omega, f, J, want_jac):
    """Add the frame-rotation terms of a twist-free layout whose reference frame turns at the
    rate omega: +theta' J u to u' (rows 0, 1) and +theta' J Pi to Pi' (rows 3, 4), with
    theta' = kappa_3 - omega and J (u_1, u_2) = (-u_2, u_1); and their derivatives."""
    k1, k2, k3, P1, P2 = core[0], core[1], core[2], core[3], core[4]
    rate = k3 - omega
    f[0] -= rate * k2
    f[1] += rate * k1
    f[3] -= rate * P2
    f[4] += rate * P1
    if want_jac is not None:
        J[0, 1] -= rate
        J[0, 2] -= k2
        J[1, 0] += rate
        J[1, 2] += k1
        J[3, 4] -= rate
        J[3, 2] -= P2
        J[4, 3] += rate
        J[4, 2] += P1


@njit(cache=True, error_model="numpy", inline="always")
def _gather_core(y, col, codes, core):
    for i in range(N_CORE):
        core[i] = y[codes[i], col] if codes[i] >= 0 else 0.0


@njit(cache=True, error_model="numpy")
def evaluate_system(y, nu, length, frame_rate, helical_rate, codes, exps, coefs, ccoef, quad,
                    pcoefs, pquad, want_jac):
    """dy/dt (n, m), and with want_jac df/dy (n, n, m) and df/d(nu, L, p_1..p_k) (n, 2 + k, m).

    ``want_jac`` is True or None (not False): Numba compiles a kernel for each and prunes the
    ``want_jac is None`` branches, so the right-hand side alone carries no Jacobian code.  As a
    runtime flag, the Jacobian code that was never executed made the right-hand side of the
    planar elastica 10 times slower (325 against 31 ns per node).

    ``codes`` is :attr:`rodbvp.equations.layout.StateLayout.codes`; ``frame_rate`` the
    turning rate omega of a twist-free layout's reference frame (ignored otherwise),
    ``helical_rate`` the rate Omega at which a frame layout's rows are turned back about z;
    ``coefs``/``quad`` the density at the current energy-parameter values, ``pcoefs`` (k, n) and
    ``pquad`` (k, 14) the term sets dF/dp of the k energy parameters whose columns are wanted.
    """
    n, m = y.shape
    n_linear = pcoefs.shape[0]
    n_inputs = N_INPUT + n_linear
    dydt = np.zeros((n, m))
    jac_y = np.zeros((n, n, m)) if want_jac is not None else np.zeros((n, n, 0))
    jac_p = np.zeros((n, 2 + n_linear, m)) if want_jac is not None else np.zeros((n, 2 + n_linear, 0))
    work = _workspace(n_inputs)
    S, dS, Fvec, dF = work[0], work[6], work[7], work[8]
    core = np.empty(N_CORE)
    carried = np.empty(N_CORE, dtype=np.bool_)
    for i in range(N_CORE):
        carried[i] = codes[i] >= 0
    f = np.empty(N_CORE)
    J = np.zeros((N_CORE, n_inputs))
    cyl = np.empty(2)
    dcyl = np.zeros((2, n_inputs))
    fr = np.empty(7)
    dfr_q = np.zeros((7, 4))
    dfr_k = np.zeros((7, 3))
    kappa = np.empty(3)
    q = np.empty(4)
    cyl_row, frame_row, plane_row, twist_row = codes[5], codes[6], codes[7], codes[8]
    twist_free = twist_row >= 0
    # the frame's angular velocity: kappa (material frame) or (u_1, u_2, omega) (twist-free)
    spin_components = 2 if twist_free else 3
    for col in range(m):
        _gather_core(y, col, codes, core)
        _core_point(core, nu, exps, coefs, ccoef, quad, want_jac, work, f, J, pcoefs, pquad, carried)
        if twist_free:
            _twist_free_terms(core, frame_rate, f, J, want_jac)
            dydt[twist_row, col] = length * (core[2] - frame_rate)
            if want_jac is not None:
                jac_y[twist_row, codes[2], col] = length
                jac_p[twist_row, 1, col] = core[2] - frame_rate
        for i in range(N_CORE):
            r = codes[i]
            if r < 0:
                continue
            dydt[r, col] = length * f[i]
            if want_jac is not None:
                jac_p[r, 0, col] = length * J[i, NU]
                jac_p[r, 1, col] = f[i]
                for kk in range(n_linear):
                    jac_p[r, 2 + kk, col] = length * J[i, N_INPUT + kk]
                for jj in range(N_CORE):
                    c = codes[jj]
                    if c >= 0:
                        jac_y[r, c, col] = length * J[i, jj]
        if cyl_row >= 0:
            _cylindrical(S, Fvec, dS, dF, want_jac, cyl, dcyl)
            for i in range(2):
                dydt[cyl_row + i, col] = length * cyl[i]
                if want_jac is not None:
                    jac_p[cyl_row + i, 0, col] = length * dcyl[i, NU]
                    jac_p[cyl_row + i, 1, col] = cyl[i]
                    for kk in range(n_linear):
                        jac_p[cyl_row + i, 2 + kk, col] = length * dcyl[i, N_INPUT + kk]
                    for jj in range(N_CORE):
                        c = codes[jj]
                        if c >= 0:
                            jac_y[cyl_row + i, c, col] = length * dcyl[i, jj]
        if frame_row >= 0:
            for i in range(4):
                q[i] = y[frame_row + i, col]
            kappa[0], kappa[1] = core[0], core[1]
            kappa[2] = frame_rate if twist_free else core[2]
            _frame(q, kappa, fr)
            if helical_rate != 0.0:
                _helical_terms(q, y, frame_row, col, helical_rate, fr)
            for i in range(7):
                dydt[frame_row + i, col] = length * fr[i]
                if want_jac is not None:
                    jac_p[frame_row + i, 1, col] = fr[i]
            if want_jac is not None:
                _frame_jac(q, kappa, dfr_q, dfr_k)
                for i in range(7):
                    for jj in range(4):
                        jac_y[frame_row + i, frame_row + jj, col] = length * dfr_q[i, jj]
                    for jj in range(spin_components):
                        c = codes[jj]
                        if c >= 0:
                            jac_y[frame_row + i, c, col] = length * dfr_k[i, jj]
                if helical_rate != 0.0:
                    half = 0.5 * length * helical_rate
                    jac_y[frame_row + 0, frame_row + 3, col] += half
                    jac_y[frame_row + 1, frame_row + 2, col] += half
                    jac_y[frame_row + 2, frame_row + 1, col] -= half
                    jac_y[frame_row + 3, frame_row + 0, col] -= half
                    jac_y[frame_row + 4, frame_row + 5, col] += length * helical_rate
                    jac_y[frame_row + 5, frame_row + 4, col] -= length * helical_rate
        if plane_row >= 0:
            psi = y[plane_row, col]
            dydt[plane_row, col] = length * core[1]
            dydt[plane_row + 1, col] = length * np.sin(psi)
            dydt[plane_row + 2, col] = length * np.cos(psi)
            if want_jac is not None:
                jac_y[plane_row, codes[1], col] = length
                jac_y[plane_row + 1, plane_row, col] = length * np.cos(psi)
                jac_y[plane_row + 2, plane_row, col] = -length * np.sin(psi)
                jac_p[plane_row, 1, col] = core[1]
                jac_p[plane_row + 1, 1, col] = np.sin(psi)
                jac_p[plane_row + 2, 1, col] = np.cos(psi)
    return dydt, jac_y, jac_p


@njit(cache=True, error_model="numpy")
def observables(y, nu, codes, exps, coefs, ccoef, quad):
    """Rows of :data:`OBSERVABLES` at every mesh point: the material force (eq:vecF), its
    square and F.S = F J (eq:H1pH2p), the intrinsic torques, F and kappa.S.  In a
    twist-free layout the 1, 2 components are those of the twist-free frame (the scalars
    F^2, F.S, F_3, S_3, F, kappa.S do not depend on the frame)."""
    m = y.shape[1]
    out = np.empty((len(OBSERVABLES), m))
    pcoefs, pquad = no_linear_parameters(coefs.shape[0])
    # an int64 like evaluate_system's n_inputs: the literal N_INPUT alone compiled _workspace a
    # second time, 0.3 s of a cold start
    work = _workspace(N_INPUT + pcoefs.shape[0])
    S, Fvec = work[0], work[7]
    core = np.empty(N_CORE)
    f = np.empty(N_CORE)
    J = np.zeros((N_CORE, N_INPUT))
    for col in range(m):
        _gather_core(y, col, codes, core)
        energy = core_point_values(core, nu, exps, coefs, ccoef, quad, work, f, J, pcoefs, pquad)[0]
        out[0, col], out[1, col], out[2, col] = Fvec[0], Fvec[1], Fvec[2]
        out[3, col] = Fvec[0] ** 2 + Fvec[1] ** 2 + Fvec[2] ** 2
        out[4, col] = Fvec[0] * S[0] + Fvec[1] * S[1] + Fvec[2] * S[2]
        out[5, col], out[6, col], out[7, col] = S[0], S[1], S[2]
        out[8, col] = energy
        out[9, col] = core[0] * S[0] + core[1] * S[1] + core[2] * S[2]
    return out


@njit(cache=True, error_model="numpy")
def equilibrium_residuals(y, dyds, nu, frame_rate, codes, exps, coefs, ccoef, quad):
    """Residuals of the equilibrium equations for a state y(s) with derivative dyds (per unit s).

    Rows: E_1, E_2 (eq:EL12), S_3' - kappa_2 S_1 + kappa_1 S_2 (eq:sym12), and
    S_1' - y[dS1], S_2' - y[dS2] (consistency of the S_I' states), with
    S_i' = G_ij kappa_j'.  All vanish on a solution.
    """
    m = y.shape[1]
    out = np.zeros((5, m))
    pcoefs, pquad = no_linear_parameters(coefs.shape[0])
    work = _workspace(N_INPUT + pcoefs.shape[0])  # an int64, as in observables
    G = work[1]
    core = np.empty(N_CORE)
    dcore = np.empty(N_CORE)
    f = np.empty(N_CORE)
    J = np.zeros((N_CORE, N_INPUT))
    for col in range(m):
        _gather_core(y, col, codes, core)
        _gather_core(dyds, col, codes, dcore)
        if codes[8] >= 0:
            # twist-free rows: the material derivatives in reference components are
            # u' - theta' J u and Pi' - theta' J Pi, theta' = kappa_3 - omega
            rate = core[2] - frame_rate
            dcore[0] += rate * core[1]
            dcore[1] -= rate * core[0]
            dcore[3] += rate * core[4]
            dcore[4] -= rate * core[3]
        T = core_point_values(core, nu, exps, coefs, ccoef, quad, work, f, J, pcoefs, pquad)[1]
        dS3 = G[2, 0] * dcore[0] + G[2, 1] * dcore[1] + G[2, 2] * dcore[2]
        dS1 = G[0, 0] * dcore[0] + G[0, 1] * dcore[1] + G[0, 2] * dcore[2]
        dS2 = G[1, 0] * dcore[0] + G[1, 1] * dcore[1] + G[1, 2] * dcore[2]
        out[0, col] = -(dcore[4] - f[4])
        out[1, col] = dcore[3] - f[3]
        out[2, col] = dS3 - T
        out[3, col] = dS1 - core[3]
        out[4, col] = dS2 - core[4]
    return out

"""Compiled evaluation of a table of end conditions and its Jacobians.

A problem's conditions are rows of a table (built by :mod:`rodbvp.bc.conditions`):
``kinds[r]`` says what row r measures, ``ends[r]`` where (0: s = -L/2, 1: s = +L/2),
``index[r]`` which component, ``target_param[r]`` the parameter that holds the target
(-1: the constant ``target_value[r]``), ``target_sign[r]`` its sign, ``extra[r]`` a quaternion for orientation
conditions.  One compiled call evaluates the residuals and their derivatives with
respect to both end states and every system parameter, in solve_bvp's bc/bc_jac shapes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rodbvp.equations.kernels import N_CORE, N_INPUT, NU, _core_point, _workspace

VALUE, DIFFERENCE, TORQUE, FORCE_MATERIAL, FORCE_MAGNITUDE, AXIAL_TORQUE = 0, 1, 2, 3, 4, 5
RADIUS, RADIAL_RATE, QUATERNION_NORM, ORIENTATION, SPATIAL_FORCE, SPATIAL_TORQUE = 6, 7, 8, 9, 10, 11
PLANAR_FORCE, PARAMETER, ROTATION_Z = 12, 13, 14

@njit(cache=True, error_model="numpy")
def _rotation_and_derivative(q, R, dR):
    """R(q) (columns e1, e2, e3) for a unit quaternion and dR/dq_k (3, 3, 4)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0], R[0, 1], R[0, 2] = w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z
    # d/dw, d/dx, d/dy, d/dz
    dR[0, 0, 0], dR[0, 0, 1], dR[0, 0, 2], dR[0, 0, 3] = 2 * w, 2 * x, -2 * y, -2 * z
    dR[0, 1, 0], dR[0, 1, 1], dR[0, 1, 2], dR[0, 1, 3] = -2 * z, 2 * y, 2 * x, -2 * w
    dR[0, 2, 0], dR[0, 2, 1], dR[0, 2, 2], dR[0, 2, 3] = 2 * y, 2 * z, 2 * w, 2 * x
    dR[1, 0, 0], dR[1, 0, 1], dR[1, 0, 2], dR[1, 0, 3] = 2 * z, 2 * y, 2 * x, 2 * w
    dR[1, 1, 0], dR[1, 1, 1], dR[1, 1, 2], dR[1, 1, 3] = 2 * w, -2 * x, 2 * y, -2 * z
    dR[1, 2, 0], dR[1, 2, 1], dR[1, 2, 2], dR[1, 2, 3] = -2 * x, -2 * w, 2 * z, 2 * y
    dR[2, 0, 0], dR[2, 0, 1], dR[2, 0, 2], dR[2, 0, 3] = -2 * y, 2 * z, -2 * w, 2 * x
    dR[2, 1, 0], dR[2, 1, 1], dR[2, 1, 2], dR[2, 1, 3] = 2 * x, 2 * w, 2 * z, 2 * y
    dR[2, 2, 0], dR[2, 2, 1], dR[2, 2, 2], dR[2, 2, 3] = 2 * w, -2 * x, -2 * y, 2 * z


@njit(cache=True, error_model="numpy", inline="always")
def _material_quaternion(y, frame_row, twist_row, qm, dqm):
    """The material frame's quaternion at end state y and its derivative (4, 5) with respect
    to the quaternion rows and (column 4) the twist angle: q itself in a material layout,
    q (x) (cos theta/2, 0, 0, sin theta/2) in a twist-free one."""
    w, x, yy, z = y[frame_row], y[frame_row + 1], y[frame_row + 2], y[frame_row + 3]
    dqm[:, :] = 0.0
    if twist_row < 0:
        qm[0], qm[1], qm[2], qm[3] = w, x, yy, z
        for c in range(4):
            dqm[c, c] = 1.0
        return
    c_, s_ = np.cos(0.5 * y[twist_row]), np.sin(0.5 * y[twist_row])
    qm[0], qm[1], qm[2], qm[3] = w * c_ - z * s_, x * c_ + yy * s_, yy * c_ - x * s_, z * c_ + w * s_
    dqm[0, 0], dqm[0, 3] = c_, -s_
    dqm[1, 1], dqm[1, 2] = c_, s_
    dqm[2, 2], dqm[2, 1] = c_, -s_
    dqm[3, 3], dqm[3, 0] = c_, s_
    dqm[0, 4] = -0.5 * (w * s_ + z * c_)
    dqm[1, 4] = 0.5 * (-x * s_ + yy * c_)
    dqm[2, 4] = -0.5 * (yy * s_ + x * c_)
    dqm[3, 4] = 0.5 * (-z * s_ + w * c_)


@njit(cache=True, error_model="numpy", inline="always")
def _linear_in_material_quaternion(coef, qm, dqm, frame_row, twist_row, jac, r):
    """sum_c coef[c] qm[c], with its derivatives added to row r of ``jac``."""
    value = 0.0
    for c in range(4):
        value += coef[c] * qm[c]
        for j in range(4):
            jac[r, frame_row + j] += coef[c] * dqm[c, j]
        if twist_row >= 0:
            jac[r, twist_row] += coef[c] * dqm[c, 4]
    return value


@njit(cache=True, error_model="numpy")
def evaluate_conditions(ya, yb, p, codes, exps, coefs, ccoef, quad,
                        kinds, ends, index, target_param, target_value, target_sign, extra):
    """Residuals (k,), d/dya (k, n), d/dyb (k, n), d/dp (k, len(p)).

    ``p`` is the full parameter vector (nu, L, user parameters...).
    """
    k = kinds.shape[0]
    n = ya.shape[0]
    res = np.zeros(k)
    ja = np.zeros((k, n))
    jb = np.zeros((k, n))
    jp = np.zeros((k, p.shape[0]))
    work = _workspace()
    S, dS, Fvec, dF = work[0], work[8], work[13], work[14]
    core = np.empty(N_CORE)
    f = np.empty(N_CORE)
    J = np.zeros((N_CORE, N_INPUT))
    grad = np.zeros(N_INPUT)  # d(measure)/d(core, nu)
    R = np.empty((3, 3))
    dR = np.empty((3, 3, 4))
    q = np.empty(4)
    qm = np.empty(4)
    dqm = np.empty((4, 5))
    frame_row, plane_row, twist_row = codes[6], codes[7], codes[8]
    for r in range(k):
        kind = kinds[r]
        y = ya if ends[r] == 0 else yb
        jac = ja if ends[r] == 0 else jb
        i = index[r]
        value = 0.0
        grad[:] = 0.0
        uses_core = False
        subtract_target = True
        if kind == ROTATION_Z or kind == ORIENTATION:
            _material_quaternion(y, frame_row, twist_row, qm, dqm)
        if kind == ROTATION_Z:
            # component i of conj(t) (x) q with t = (cos a/2, 0, 0, sin a/2): the end frame
            # equals the frame turned by a about z; a is the target (a parameter or a number)
            subtract_target = False
            tp = target_param[r]
            angle = p[tp] if tp >= 0 else target_value[r]
            c_, s_ = np.cos(0.5 * angle), np.sin(0.5 * angle)
            if i == 1:
                coef = (0.0, c_, s_, 0.0)
                dcoef = (0.0, -0.5 * s_, 0.5 * c_, 0.0)
            elif i == 2:
                coef = (0.0, -s_, c_, 0.0)
                dcoef = (0.0, -0.5 * c_, -0.5 * s_, 0.0)
            else:
                coef = (-s_, 0.0, 0.0, c_)
                dcoef = (-0.5 * c_, 0.0, 0.0, -0.5 * s_)
            value = _linear_in_material_quaternion(coef, qm, dqm, frame_row, twist_row, jac, r)
            dvalue = 0.0
            for c in range(4):
                dvalue += dcoef[c] * qm[c]
            if tp >= 0:
                jp[r, tp] += dvalue
        elif kind == VALUE:
            value = y[i]
            jac[r, i] = 1.0
        elif kind == DIFFERENCE:
            value = yb[i] - ya[i]
            jb[r, i] += 1.0
            ja[r, i] -= 1.0
        elif kind == PARAMETER:
            value = p[i]
            jp[r, i] += 1.0
        elif kind == QUATERNION_NORM:
            for c in range(4):
                value += y[frame_row + c] ** 2
                jac[r, frame_row + c] = 2.0 * y[frame_row + c]
            value -= 1.0
        elif kind == ORIENTATION:
            # component i (1..3) of conj(t) (x) q: the rotation from the target frame
            t0, t1, t2, t3 = extra[r, 0], extra[r, 1], extra[r, 2], extra[r, 3]
            # conj(t) = (t0, -t1, -t2, -t3); product rows (linear in q)
            rows = np.array([
                [t0, t1, t2, t3],
                [-t1, t0, t3, -t2],
                [-t2, -t3, t0, t1],
                [-t3, t2, -t1, t0],
            ])
            value = _linear_in_material_quaternion(rows[i], qm, dqm, frame_row, twist_row, jac, r)
        else:
            uses_core = True
            for c in range(N_CORE):
                core[c] = y[codes[c]] if codes[c] >= 0 else 0.0
            _core_point(core, p[0], exps, coefs, ccoef, quad, True, work, f, J)
            F2 = Fvec[0] ** 2 + Fvec[1] ** 2 + Fvec[2] ** 2
            Fm = np.sqrt(F2)
            if kind == TORQUE:
                value = S[i]
                for x in range(N_INPUT):
                    grad[x] = dS[i, x]
            elif kind == FORCE_MATERIAL:
                value = Fvec[i]
                for x in range(N_INPUT):
                    grad[x] = dF[i, x]
            elif kind == FORCE_MAGNITUDE:
                value = Fm
                for x in range(N_INPUT):
                    grad[x] = (Fvec[0] * dF[0, x] + Fvec[1] * dF[1, x] + Fvec[2] * dF[2, x]) / Fm
            elif kind == AXIAL_TORQUE or kind == RADIUS:
                FS = Fvec[0] * S[0] + Fvec[1] * S[1] + Fvec[2] * S[2]
                Jt = FS / Fm
                S2 = S[0] ** 2 + S[1] ** 2 + S[2] ** 2
                D = S2 - Jt * Jt
                rho = np.sqrt(D) / Fm
                value = Jt if kind == AXIAL_TORQUE else rho
                for x in range(N_INPUT):
                    dFm = (Fvec[0] * dF[0, x] + Fvec[1] * dF[1, x] + Fvec[2] * dF[2, x]) / Fm
                    dFS = (dF[0, x] * S[0] + dF[1, x] * S[1] + dF[2, x] * S[2]
                           + Fvec[0] * dS[0, x] + Fvec[1] * dS[1, x] + Fvec[2] * dS[2, x])
                    dJ = dFS / Fm - FS * dFm / F2
                    if kind == AXIAL_TORQUE:
                        grad[x] = dJ
                    else:
                        dD = 2.0 * (S[0] * dS[0, x] + S[1] * dS[1, x] + S[2] * dS[2, x]) - 2.0 * Jt * dJ
                        grad[x] = 0.5 * dD / (np.sqrt(D) * Fm) - rho * dFm / Fm
            elif kind == RADIAL_RATE:
                # B = S . (F x e3) = S1 F2 - S2 F1 = (S^2)'/2, proportional to rho' (eq:rhocyl)
                value = S[0] * Fvec[1] - S[1] * Fvec[0]
                for x in range(N_INPUT):
                    grad[x] = dS[0, x] * Fvec[1] + S[0] * dF[1, x] - dS[1, x] * Fvec[0] - S[1] * dF[0, x]
            elif kind == SPATIAL_FORCE or kind == SPATIAL_TORQUE:
                vec = Fvec if kind == SPATIAL_FORCE else S
                dvec = dF if kind == SPATIAL_FORCE else dS
                for c in range(4):
                    q[c] = y[frame_row + c]
                _rotation_and_derivative(q, R, dR)
                for c in range(3):
                    value += R[i, c] * vec[c]
                for x in range(N_INPUT):
                    grad[x] = R[i, 0] * dvec[0, x] + R[i, 1] * dvec[1, x] + R[i, 2] * dvec[2, x]
                for c in range(4):
                    jac[r, frame_row + c] += dR[i, 0, c] * vec[0] + dR[i, 1, c] * vec[1] + dR[i, 2, c] * vec[2]
            elif kind == PLANAR_FORCE:
                # e1 = (cos psi, 0, -sin psi), e3 = (sin psi, 0, cos psi); F = F1 e1 + F3 e3
                psi = y[plane_row]
                c_, s_ = np.cos(psi), np.sin(psi)
                if i == 0:
                    value = Fvec[0] * c_ + Fvec[2] * s_
                    jac[r, plane_row] += -Fvec[0] * s_ + Fvec[2] * c_
                    for x in range(N_INPUT):
                        grad[x] = dF[0, x] * c_ + dF[2, x] * s_
                else:
                    value = -Fvec[0] * s_ + Fvec[2] * c_
                    jac[r, plane_row] += -Fvec[0] * c_ - Fvec[2] * s_
                    for x in range(N_INPUT):
                        grad[x] = -dF[0, x] * s_ + dF[2, x] * c_
        if uses_core:
            for c in range(N_CORE):
                if codes[c] >= 0:
                    jac[r, codes[c]] += grad[c]
            jp[r, 0] += grad[NU]
        if subtract_target:
            if target_param[r] >= 0:
                value -= target_sign[r] * p[target_param[r]]
                jp[r, target_param[r]] -= target_sign[r]
            else:
                value -= target_sign[r] * target_value[r]
        res[r] = value
    return res, ja, jb, jp

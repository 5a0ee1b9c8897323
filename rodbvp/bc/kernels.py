"""Compiled evaluation of a table of end conditions and its Jacobians.

A problem's conditions are rows of a table (built by :mod:`rodbvp.bc.conditions`):
``kinds[r]`` says what row r measures (a :class:`Kind`), ``ends[r]`` where (0: s = -L/2,
1: s = +L/2), ``index[r]`` which component, and the target is affine in at most one
parameter: target = ``target_offset[r]`` + ``target_scale[r]`` x p[``target_param[r]``]
(``target_param[r]`` = -1: the constant ``target_offset[r]``).  ``frames[r]`` holds two
quaternions (A, B) of a :data:`Kind.FRAME` row, whose target is an angle.  One compiled
call evaluates the residuals and their derivatives with respect to both end states and
every system parameter, in solve_bvp's bc/bc_jac shapes.  Measures of the loads (torques,
forces, rho, J, ...) depend on linear energy parameters too (e.g. S_2 = chi2 kappa_2): their
columns come from the same forward mode as the rhs' (:mod:`rodbvp.equations.kernels`), one per
row of ``pcoefs``, added to the parameter column ``pindex[k]`` (-1: not a parameter).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numba import njit

from rodbvp.equations.kernels import N_CORE, N_INPUT, NU, _workspace, core_point_with_jacobian


class Kind(IntEnum):
    """What a condition row measures (its code in the compiled table)."""

    VALUE = 0
    DIFFERENCE = 1
    TORQUE = 2
    FORCE_MATERIAL = 3
    FORCE_MAGNITUDE = 4
    AXIAL_TORQUE = 5
    RADIUS = 6
    RADIAL_RATE = 7
    QUATERNION_NORM = 8
    #: component i of conj(A) (x) q (x) q_z(-angle) (x) conj(B), q the material frame
    FRAME = 9
    SPATIAL_FORCE = 10
    SPATIAL_TORQUE = 11
    PLANAR_FORCE = 12
    PARAMETER = 13


# the codes as plain integers for the compiled kernel (numba folds module globals)
VALUE, DIFFERENCE, TORQUE, FORCE_MATERIAL = int(Kind.VALUE), int(Kind.DIFFERENCE), int(Kind.TORQUE), int(
    Kind.FORCE_MATERIAL)
FORCE_MAGNITUDE, AXIAL_TORQUE, RADIUS, RADIAL_RATE = int(Kind.FORCE_MAGNITUDE), int(Kind.AXIAL_TORQUE), int(
    Kind.RADIUS), int(Kind.RADIAL_RATE)
QUATERNION_NORM, FRAME, SPATIAL_FORCE, SPATIAL_TORQUE = int(Kind.QUATERNION_NORM), int(Kind.FRAME), int(
    Kind.SPATIAL_FORCE), int(Kind.SPATIAL_TORQUE)
PLANAR_FORCE, PARAMETER = int(Kind.PLANAR_FORCE), int(Kind.PARAMETER)


@njit(cache=True, error_model="numpy", inline="always")
def _product_matrices(p, left, right):
    """left, right (4, 4) with p (x) x = left x and x (x) p = right x (Hamilton product)."""
    w, x, y, z = p[0], p[1], p[2], p[3]
    left[0, 0], left[0, 1], left[0, 2], left[0, 3] = w, -x, -y, -z
    left[1, 0], left[1, 1], left[1, 2], left[1, 3] = x, w, -z, y
    left[2, 0], left[2, 1], left[2, 2], left[2, 3] = y, z, w, -x
    left[3, 0], left[3, 1], left[3, 2], left[3, 3] = z, -y, x, w
    right[0, 0], right[0, 1], right[0, 2], right[0, 3] = w, -x, -y, -z
    right[1, 0], right[1, 1], right[1, 2], right[1, 3] = x, w, z, -y
    right[2, 0], right[2, 1], right[2, 2], right[2, 3] = y, -z, w, x
    right[3, 0], right[3, 1], right[3, 2], right[3, 3] = z, y, -x, w


@njit(cache=True, error_model="numpy", inline="always")
def _matrix_vector(a, v, out):
    """out = a v for a (4, 4) (written out: numba's general matrix product costs its compile)."""
    for r in range(4):
        out[r] = a[r, 0] * v[0] + a[r, 1] * v[1] + a[r, 2] * v[2] + a[r, 3] * v[3]


@njit(cache=True, error_model="numpy", inline="always")
def _row_of_product(a, b, i, out):
    """out = row i of a b, for (4, 4) a and b."""
    for c in range(4):
        out[c] = a[i, 0] * b[0, c] + a[i, 1] * b[1, c] + a[i, 2] * b[2, c] + a[i, 3] * b[3, c]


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
                        kinds, ends, index, target_param, target_scale, target_offset, frames,
                        pcoefs, pquad, pindex):
    """Residuals (k,), d/dya (k, n), d/dyb (k, n), d/dp (k, len(p)).

    ``p`` is the full parameter vector (nu, L, user parameters...); ``pcoefs`` (l, n_terms),
    ``pquad`` (l, 14) the term sets dF/dp of the linear energy parameters at the positions
    ``pindex`` (l,) of ``p``.
    """
    k = kinds.shape[0]
    n = ya.shape[0]
    res = np.zeros(k)
    ja = np.zeros((k, n))
    jb = np.zeros((k, n))
    jp = np.zeros((k, p.shape[0]))
    n_inputs = N_INPUT + pcoefs.shape[0]
    work = _workspace(n_inputs)
    S, dS, Fvec, dF = work[0], work[6], work[7], work[8]
    core = np.empty(N_CORE)
    f = np.empty(N_CORE)
    J = np.zeros((N_CORE, n_inputs))
    grad = np.zeros(n_inputs)  # d(measure)/d(core, nu, energy parameters)
    R = np.empty((3, 3))
    dR = np.empty((3, 3, 4))
    q = np.empty(4)
    qm = np.empty(4)
    dqm = np.empty((4, 5))
    conj_a, conj_b = np.empty(4), np.empty(4)
    post, dpost, coef, dcoef = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    turn, dturn = np.empty(4), np.empty(4)
    left, right, scratch = np.empty((4, 4)), np.empty((4, 4)), np.empty((4, 4))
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
        if kind == FRAME:
            # component i of conj(A) (x) q_m (x) P, P = q_z(-angle) (x) conj(B): zero for
            # i = 1..3 when q_m = A (x) q_z(angle) (x) B; the angle is the row's target
            subtract_target = False
            tp = target_param[r]
            angle = target_offset[r] + (target_scale[r] * p[tp] if tp >= 0 else 0.0)
            c_, s_ = np.cos(0.5 * angle), np.sin(0.5 * angle)
            for c in range(4):
                conj_a[c] = frames[r, c] if c == 0 else -frames[r, c]
                conj_b[c] = frames[r, 4 + c] if c == 0 else -frames[r, 4 + c]
            turn[0], turn[1], turn[2], turn[3] = c_, 0.0, 0.0, -s_
            dturn[0], dturn[1], dturn[2], dturn[3] = -0.5 * s_, 0.0, 0.0, -0.5 * c_
            _product_matrices(conj_b, left, right)
            _matrix_vector(right, turn, post)  # turn (x) conj(B)
            _matrix_vector(right, dturn, dpost)
            _product_matrices(conj_a, left, right)
            _product_matrices(post, scratch, right)
            _row_of_product(left, right, i, coef)
            _product_matrices(dpost, scratch, right)
            _row_of_product(left, right, i, dcoef)
            _material_quaternion(y, frame_row, twist_row, qm, dqm)
            value = _linear_in_material_quaternion(coef, qm, dqm, frame_row, twist_row, jac, r)
            if tp >= 0:
                dvalue = 0.0
                for c in range(4):
                    dvalue += dcoef[c] * qm[c]
                jp[r, tp] += target_scale[r] * dvalue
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
        else:
            uses_core = True
            for c in range(N_CORE):
                core[c] = y[codes[c]] if codes[c] >= 0 else 0.0
            core_point_with_jacobian(core, p[0], exps, coefs, ccoef, quad, work, f, J, pcoefs, pquad)
            F2 = Fvec[0] ** 2 + Fvec[1] ** 2 + Fvec[2] ** 2
            Fm = np.sqrt(F2)
            if kind == TORQUE:
                value = S[i]
                for x in range(n_inputs):
                    grad[x] = dS[i, x]
            elif kind == FORCE_MATERIAL:
                value = Fvec[i]
                for x in range(n_inputs):
                    grad[x] = dF[i, x]
            elif kind == FORCE_MAGNITUDE:
                value = Fm
                for x in range(n_inputs):
                    grad[x] = (Fvec[0] * dF[0, x] + Fvec[1] * dF[1, x] + Fvec[2] * dF[2, x]) / Fm
            elif kind == AXIAL_TORQUE or kind == RADIUS:
                FS = Fvec[0] * S[0] + Fvec[1] * S[1] + Fvec[2] * S[2]
                Jt = FS / Fm
                S2 = S[0] ** 2 + S[1] ** 2 + S[2] ** 2
                D = S2 - Jt * Jt
                rho = np.sqrt(D) / Fm
                value = Jt if kind == AXIAL_TORQUE else rho
                for x in range(n_inputs):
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
                for x in range(n_inputs):
                    grad[x] = dS[0, x] * Fvec[1] + S[0] * dF[1, x] - dS[1, x] * Fvec[0] - S[1] * dF[0, x]
            elif kind == SPATIAL_FORCE or kind == SPATIAL_TORQUE:
                vec = Fvec if kind == SPATIAL_FORCE else S
                dvec = dF if kind == SPATIAL_FORCE else dS
                for c in range(4):
                    q[c] = y[frame_row + c]
                _rotation_and_derivative(q, R, dR)
                for c in range(3):
                    value += R[i, c] * vec[c]
                for x in range(n_inputs):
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
                    for x in range(n_inputs):
                        grad[x] = dF[0, x] * c_ + dF[2, x] * s_
                else:
                    value = -Fvec[0] * s_ + Fvec[2] * c_
                    jac[r, plane_row] += -Fvec[0] * c_ - Fvec[2] * s_
                    for x in range(n_inputs):
                        grad[x] = -dF[0, x] * s_ + dF[2, x] * c_
        if uses_core:
            for c in range(N_CORE):
                if codes[c] >= 0:
                    jac[r, codes[c]] += grad[c]
            jp[r, 0] += grad[NU]
            for c in range(pcoefs.shape[0]):
                if pindex[c] >= 0:
                    jp[r, pindex[c]] += grad[N_INPUT + c]
        if subtract_target:
            value -= target_offset[r]
            if target_param[r] >= 0:
                value -= target_scale[r] * p[target_param[r]]
                jp[r, target_param[r]] -= target_scale[r]
        res[r] = value
    return res, ja, jb, jp

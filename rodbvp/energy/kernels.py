"""Compiled evaluation of an energy density and its derivatives at one point.

Every energy model of :mod:`rodbvp.energy.models` is lowered to the same data,

    F(kappa) = sum_t coef[t] * kappa1**a_t * kappa2**b_t * kappa3**c_t
             + curvature_coef * sqrt(kappa1**2 + kappa2**2),

a polynomial in the material curvatures plus a multiple of the Frenet curvature
kappa (the cross term -c0*kappa of the isotropic energy with spontaneous curvature,
``eq:BendEnDens``).  The kernel returns F, the intrinsic torques S_i = dF/dkappa_i
(``def:Si`` for energies without kappa' dependence), their Jacobian
G_ij = dS_i/dkappa_j and the third derivatives dG_ij/dkappa_k, which the analytic
Jacobian of the equilibrium equations needs.  The solver only ever sees these
arrays, so a new energy needs no change below this module.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rodbvp.kernel_cache import ensure_coherent

# before any kernel here or in a module that calls these is loaded from Numba's cache: every
# kernel that calls across files imports this module first (rodbvp.kernel_cache)
ensure_coherent()

#: Highest exponent of one curvature that the power table holds.
MAX_EXPONENT = 8


@njit(cache=True, error_model="numpy")
def _falling_factorial(n: int, d: int) -> float:
    """n (n-1) ... (n-d+1); zero when the derivative order exceeds the exponent."""
    if d > n:
        return 0.0
    value = 1.0
    for i in range(d):
        value *= n - i
    return value


@njit(cache=True, error_model="numpy")
def _monomial_derivative(powers, a, b, c, d1, d2, d3) -> float:
    """d^(d1+d2+d3) / dk1^d1 dk2^d2 dk3^d3 of k1^a k2^b k3^c, from a power table."""
    if d1 > a or d2 > b or d3 > c:
        return 0.0
    return (
        _falling_factorial(a, d1) * powers[0, a - d1]
        * _falling_factorial(b, d2) * powers[1, b - d2]
        * _falling_factorial(c, d3) * powers[2, c - d3]
    )


@njit(cache=True, error_model="numpy")
def _frenet_curvature_derivatives(k1, k2, S, G, dG, coef) -> float:
    """Add coef * kappa (kappa = |(k1, k2)|) and its derivatives; return coef * kappa.

    The term is not differentiable at kappa = 0: callers keep away from straight
    configurations when they use a spontaneous curvature c0 != 0.
    """
    r = np.sqrt(k1 * k1 + k2 * k2)
    x = (k1, k2)
    for i in range(2):
        S[i] += coef * x[i] / r
        for j in range(2):
            delta_ij = 1.0 if i == j else 0.0
            G[i, j] += coef * (delta_ij / r - x[i] * x[j] / r**3)
            for k in range(2):
                delta_ik = 1.0 if i == k else 0.0
                delta_jk = 1.0 if j == k else 0.0
                dG[i, j, k] += coef * (
                    -(delta_ij * x[k] + delta_ik * x[j] + delta_jk * x[i]) / r**3
                    + 3.0 * x[i] * x[j] * x[k] / r**5
                )
    return coef * r


@njit(cache=True, error_model="numpy")
def evaluate_energy(k1, k2, k3, exponents, coefficients, curvature_coef, S, G, dG) -> float:
    """Energy density F at (k1, k2, k3); fills S (3,), G (3, 3) and dG (3, 3, 3).

    S, G and dG are overwritten.  ``exponents`` is an (n, 3) integer array and
    ``coefficients`` an (n,) float array describing the polynomial part.
    """
    powers = np.empty((3, MAX_EXPONENT + 1))
    order = np.zeros(3, dtype=np.int64)
    return evaluate_energy_into(k1, k2, k3, exponents, coefficients, curvature_coef, S, G, dG,
                                True, powers, order)


@njit(cache=True, error_model="numpy")
def evaluate_energy_into(k1, k2, k3, exponents, coefficients, curvature_coef, S, G, dG,
                         third, powers, order) -> float:
    """:func:`evaluate_energy` with caller-owned scratch (``powers`` (3, MAX_EXPONENT + 1),
    ``order`` (3,) int64) and the third derivatives only when ``third``: the hot loops
    of the right-hand side call this once per mesh point without allocating."""
    kappa = (k1, k2, k3)
    for i in range(3):
        powers[i, 0] = 1.0
        for p in range(1, MAX_EXPONENT + 1):
            powers[i, p] = powers[i, p - 1] * kappa[i]
    S[:] = 0.0
    G[:, :] = 0.0
    dG[:, :, :] = 0.0
    F = 0.0
    order[:] = 0
    for t in range(exponents.shape[0]):
        a, b, c = exponents[t, 0], exponents[t, 1], exponents[t, 2]
        C = coefficients[t]
        F += C * _monomial_derivative(powers, a, b, c, 0, 0, 0)
        for i in range(3):
            order[i] += 1
            S[i] += C * _monomial_derivative(powers, a, b, c, order[0], order[1], order[2])
            for j in range(3):
                order[j] += 1
                G[i, j] += C * _monomial_derivative(powers, a, b, c, order[0], order[1], order[2])
                for k in range(3 if third else 0):
                    order[k] += 1
                    dG[i, j, k] += C * _monomial_derivative(
                        powers, a, b, c, order[0], order[1], order[2]
                    )
                    order[k] -= 1
                order[j] -= 1
            order[i] -= 1
    if curvature_coef != 0.0:
        F += _frenet_curvature_derivatives(k1, k2, S, G, dG, curvature_coef)
    return F

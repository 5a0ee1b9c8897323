"""Critical parameter values where the linearised BVP becomes singular.

For a family of solutions u(lambda) (e.g. the helix branch in the twist), the smallest
singular value of the shooting matrix vanishes at branch points and folds.  A simple
zero changes the sign of sign(det M) sigma_min and is found by Brent's root finder; a
symmetry-induced double kernel (the isotropic straight rod, the ring) leaves the sign
unchanged, and is found as the minimum of sigma_min (which is V-shaped there, so the
minimum is located to the precision of the parameter, not its square root).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from rodbvp.bvp.linearized import Linearization

#: Relative tolerance in the parameter of the critical-point location.
LOCATION_RTOL = 1e-12
#: A located minimum of sigma_min counts as singular below this multiple of sigma_max.
SINGULAR_RATIO = 1e-6
#: Samples of sigma_min that bracket a minimum before Brent's minimiser refines it.
BRACKET_SAMPLES = 9


@dataclass(frozen=True)
class CriticalPoint:
    value: float
    smallest: float
    kernel_dimension: int
    kind: str  # "simple" (sign change) or "double" (minimum of sigma_min)


def locate_critical(linearization_at: Callable[[float], Linearization], lower: float, upper: float,
                    kernel_dimension: int | None = None) -> CriticalPoint:
    """Locate the singular point of ``linearization_at`` inside [lower, upper].

    With a sign change of sign(det) sigma_min over the bracket a simple root is found;
    otherwise the minimum of sigma_min (double kernels).  Raises ValueError when the
    minimum found is not singular (no critical point in the bracket).
    """
    lo, hi = linearization_at(lower), linearization_at(upper)
    scale = max(abs(lower), abs(upper), 1.0)
    if lo.signed_smallest * hi.signed_smallest < 0 and kernel_dimension in (None, 1):
        value = brentq(lambda x: linearization_at(x).signed_smallest, lower, upper,
                       xtol=LOCATION_RTOL * scale, rtol=4 * np.finfo(float).eps)
        kind = "simple"
    else:
        grid = np.linspace(lower, upper, BRACKET_SAMPLES)
        sigma = [linearization_at(x).smallest for x in grid]
        best = int(np.clip(np.argmin(sigma), 1, BRACKET_SAMPLES - 2))
        result = minimize_scalar(lambda x: linearization_at(x).smallest, method="brent",
                                 bracket=(grid[best - 1], grid[best], grid[best + 1]),
                                 tol=LOCATION_RTOL)
        value = float(result.x)
        kind = "double"
    lin = linearization_at(value)
    if lin.smallest > SINGULAR_RATIO * lin.singular_values[0]:
        raise ValueError(
            f"no singular point in [{lower}, {upper}]: smallest singular value {lin.smallest:.3e} "
            f"at {value:.12g}; widen or move the bracket"
        )
    dimension = int(np.sum(lin.singular_values < SINGULAR_RATIO * lin.singular_values[0]))
    return CriticalPoint(value, lin.smallest, dimension, kind)

"""The structured elimination of the collocation Jacobian against dense LAPACK solves of the
same matrix (numpy.linalg.solve on the assembled array)."""

import numpy as np
import pytest

from rodbvp.bvp.block_elimination import SingularJacobianError, block_lu
from rodbvp.bvp.schemes import CollocationJacobian


def _random_jacobian(rng, m, n, k, separated=False, zero_diagonal=False):
    blocks = CollocationJacobian(rng.standard_normal((m - 1, n, n)), rng.standard_normal((m - 1, n, n)),
                                 rng.standard_normal((m - 1, n, k)), rng.standard_normal((n + k, n)),
                                 rng.standard_normal((n + k, n)), rng.standard_normal((n + k, k)))
    if separated:  # the first rows at the first end, the others at the second (clamped, pinned ends)
        left = n // 2
        blocks.Ba[left:] = 0.0
        blocks.Bb[:left] = 0.0
    if zero_diagonal:  # no pivot on the diagonal: the elimination must swap rows, also across blocks
        blocks.D0[:, np.arange(n), np.arange(n)] = 0.0
        blocks.D0[:, 0, :] = 0.0
    return blocks


@pytest.mark.parametrize("m, n, k, separated, zero_diagonal", [
    (30, 5, 1, False, False),
    (30, 13, 2, True, False),
    (17, 4, 0, False, False),
    (2, 3, 1, False, False),
    (3, 6, 1, True, True),
    (25, 5, 3, False, True),
    (12, 1, 1, False, False),
    (2, 4, 2, True, False),
])
def test_block_elimination_solves_the_assembled_matrix(m, n, k, separated, zero_diagonal, rng):
    jac = _random_jacobian(rng, m, n, k, separated, zero_diagonal)
    dense = jac.tocsc().toarray()
    b = rng.standard_normal(dense.shape[0])
    x = block_lu(*jac.blocks).solve(b)
    reference = np.linalg.solve(dense, b)
    scale = np.linalg.cond(dense) * np.finfo(float).eps
    assert np.max(np.abs(x - reference)) <= 1e3 * scale * np.max(np.abs(reference))
    backward = np.linalg.norm(dense @ x - b) / (np.linalg.norm(dense, np.inf) * np.linalg.norm(x))
    assert backward <= 1e3 * np.finfo(float).eps


def test_block_elimination_pivots_like_partial_pivoting(rng):
    """A matrix that elimination without pivoting cannot factor stably (tiny diagonals): the
    result is as accurate as LAPACK's."""
    jac = _random_jacobian(rng, 20, 6, 1)
    jac.D0[:, np.arange(6), np.arange(6)] = 1e-14
    dense = jac.tocsc().toarray()
    b = dense @ rng.standard_normal(dense.shape[0])
    x = block_lu(*jac.blocks).solve(b)
    lapack = np.linalg.solve(dense, b)
    assert np.linalg.norm(dense @ x - b) <= 10 * max(np.linalg.norm(dense @ lapack - b), 1e-14 * np.linalg.norm(b))


def test_exactly_singular_jacobian_is_refused(rng):
    jac = _random_jacobian(rng, 10, 4, 1)
    jac.D0[3] = 0.0  # with these two blocks zero, the columns of y_3 are all zero
    jac.D1[2] = 0.0
    with pytest.raises(SingularJacobianError):
        block_lu(*jac.blocks)


def test_singular_last_block_is_refused(rng):
    """A singular matrix whose elimination only fails in the dense block in (y_m-1, p): the
    parameter column is zero everywhere."""
    jac = _random_jacobian(rng, 8, 3, 1)
    jac.P[:] = 0.0
    jac.Bp[:] = 0.0
    with pytest.raises(SingularJacobianError):
        block_lu(*jac.blocks)


def test_wrong_shapes_are_refused(rng):
    jac = _random_jacobian(rng, 6, 3, 2)
    with pytest.raises(ValueError, match="block Ba"):
        block_lu(jac.D0, jac.D1, jac.P, jac.Ba[:3], jac.Bb, jac.Bp)
    with pytest.raises(ValueError, match="right-hand side"):
        block_lu(*jac.blocks).solve(np.ones(5))

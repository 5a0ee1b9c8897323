"""Shared fixtures: random generators seeded per test for reproducible draws; on a cold kernel
cache (a fresh clone), the kernels compiled on two cores before the first test."""

import numpy as np
import pytest


def pytest_sessionstart(session) -> None:
    from rodbvp.runs.precompile import precompile_kernels

    precompile_kernels()


@pytest.fixture
def rng(request):
    """A generator seeded from the test's name, so each test draws its own fixed sample."""
    seed = sum(ord(c) for c in request.node.name)
    return np.random.default_rng(seed)

"""Shared fixtures: random generators seeded per test for reproducible draws."""

import numpy as np
import pytest


@pytest.fixture
def rng(request):
    """A generator seeded from the test's name, so each test draws its own fixed sample."""
    seed = sum(ord(c) for c in request.node.name)
    return np.random.default_rng(seed)

"""Self-contact as a located event that ends a branch, against the pinned elastica whose ends
meet (a closed form in elliptic integrals, independent of the toolkit)."""

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar
from scipy.special import ellipe, ellipk

from rodbvp.continuation import Continuation, ContinuationSettings, SettingsError, Stop
from rodbvp.bvp.shape import centreline
from rodbvp.continuation.contact import SelfContact
from rodbvp.bvp.solve import solve
from rodbvp.exact.helix import Helix
from rodbvp.problems.helix_problems import clamped_helix
from rodbvp.problems.straight_rod import elastica_pinned


def _elastica_end_gap_load(gap: float, length: float = 1.0) -> float:
    """P at which the ends of the first buckled pinned elastica are ``gap`` apart: the end
    distance is L (2 E(m) / K(m) - 1) and sqrt(P) L = 2 K(m), m = k^2 (Love; the ends touch at
    P L^2 = 21.549)."""
    m = brentq(lambda m: 2 * ellipe(m) / ellipk(m) - 1 - gap / length, 1e-6, 1 - 1e-12)
    return (2 * ellipk(m) / length) ** 2


@pytest.mark.parametrize("thickness", [0.01, 0.002])
def test_contact_of_the_elastica_ends_is_located_and_ends_the_branch(thickness):
    problem, guess = elastica_pinned(12.0, amplitude=1.0, nodes=101)
    contact = SelfContact(thickness)
    settings = ContinuationSettings(ds=0.5, ds_max=2.0, max_steps=60, bounds=(10.0, 40.0),
                                    events={"contact": contact}, terminal_events=("contact",))
    engine = Continuation(problem, "P", settings)
    branch = engine.run(engine.start_point(guess))
    assert branch.stop is Stop.EVENT and "contact" in branch.stop_reason
    events = branch.of_type("UZ")
    assert len(events) == 1 and branch.points[-1] is events[0]
    assert events[0].parameter == pytest.approx(_elastica_end_gap_load(thickness), rel=1e-9)
    assert _elastica_end_gap_load(0.0) == pytest.approx(21.549, abs=1e-3)


def test_gap_is_the_distance_of_non_neighbours():
    """On a helix of several turns, with points less than half a turn apart along the rod
    counted as neighbours, the closest pair is about a turn apart: at a separation ds along
    the rod two points of the helix are sqrt(4 rho0^2 sin^2(ds / 2 ell) + ds^2 cos^2 alpha)
    apart, whose minimum lies just short of a turn (a little closer than the pitch)."""
    helix = Helix(alpha=1.3, s3=0.2)
    problem, guess = clamped_helix(helix, length=3 * helix.default_length / np.sin(1.3))
    solution = solve(problem, guess)
    pitch = 2 * np.pi * helix.radius / np.tan(helix.alpha)
    turn = 2 * np.pi * helix.pitch_length
    distance, s, s_other = SelfContact(0.05, exclusion=turn / 2).closest(solution)
    apart = lambda ds: np.sqrt(4 * helix.radius ** 2 * np.sin(ds / (2 * helix.pitch_length)) ** 2  # noqa: E731
                               + (ds * np.cos(helix.alpha)) ** 2)
    nearest = minimize_scalar(apart, bounds=(turn / 2, 1.5 * turn), method="bounded", options={"xatol": 1e-12})
    assert distance == pytest.approx(nearest.fun, rel=1e-8)
    assert abs(s_other - s) == pytest.approx(nearest.x, rel=1e-5)
    assert nearest.fun < pitch
    assert SelfContact(0.05)(solution) == pytest.approx(SelfContact(0.05).closest(solution)[0] - 0.05)
    points = centreline(solution, np.array([-0.5, 0.5]))
    np.testing.assert_allclose(points, helix.position(np.array([-0.5, 0.5]) * solution.length), atol=1e-9)


def test_contact_settings_are_checked():
    with pytest.raises(ValueError, match="thickness"):
        SelfContact(0.0)
    with pytest.raises(SettingsError, match="terminal_events"):
        ContinuationSettings(terminal_events=("contact",))

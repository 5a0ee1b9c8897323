"""Energy models: torques are gradients, Jacobians are Hessians, bad parameters are refused."""

import numpy as np
import pytest
from model_zoo import MODELS

from rodbvp.energy.models import (
    EnergyModelError,
    anisotropic_cubic,
    anisotropic_kirchhoff,
    isotropic_kirchhoff,
    model_from_config,
)

FD_STEP = 1e-6
FD_RTOL = 1e-6


def _random_kappa(rng, m=8):
    kappa = rng.normal(scale=0.8, size=(3, m))
    kappa[:2] += np.sign(kappa[:2]) * 0.3  # keep |(k1, k2)| away from 0 (c0 term)
    return kappa


@pytest.mark.parametrize("name", MODELS)
def test_torques_are_gradient_of_density(name, rng):
    model = MODELS[name]
    kappa = _random_kappa(rng)
    S = model.intrinsic_torque(kappa)
    for i in range(3):
        step = np.zeros((3, 1))
        step[i] = FD_STEP
        fd = (model.density(kappa + step) - model.density(kappa - step)) / (2 * FD_STEP)
        np.testing.assert_allclose(S[i], fd, rtol=FD_RTOL, atol=FD_RTOL * np.abs(S).max())


@pytest.mark.parametrize("name", MODELS)
def test_torque_jacobian_and_third_derivatives(name, rng):
    model = MODELS[name]
    kappa = _random_kappa(rng)
    _, S, G, dG = model._evaluate(kappa)
    for j in range(3):
        step = np.zeros((3, 1))
        step[j] = FD_STEP
        _, Sp, Gp, _ = model._evaluate(kappa + step)
        _, Sm, Gm, _ = model._evaluate(kappa - step)
        np.testing.assert_allclose(G[:, j], (Sp - Sm) / (2 * FD_STEP), rtol=FD_RTOL,
                                   atol=FD_RTOL * np.abs(G).max())
        np.testing.assert_allclose(dG[:, :, j], (Gp - Gm) / (2 * FD_STEP), rtol=FD_RTOL,
                                   atol=FD_RTOL * max(np.abs(dG).max(), 1.0))
    np.testing.assert_allclose(G, np.swapaxes(G, 0, 1), atol=1e-14)


def test_quadratic_models_match_paper_torques(rng):
    """s_1 = k1 - c1, s_2 = chi2 (k2 - c2), s_3 = chi3 (k3 - c3) + couplings (eq:sifichiral)."""
    chi2, chi3, c1, c2, c3, chi13, chi23 = 1.3, 0.7, 0.1, -0.2, 0.4, 0.15, -0.05
    model = anisotropic_kirchhoff(chi2, chi3, c1, c2, c3, chi13, chi23)
    k = _random_kappa(rng)
    expected = np.array([
        k[0] - c1 + chi13 * k[2],
        chi2 * (k[1] - c2) + chi23 * k[2],
        chi3 * (k[2] - c3) + chi13 * k[0] + chi23 * k[1],
    ])
    np.testing.assert_allclose(model.intrinsic_torque(k), expected, rtol=1e-13, atol=1e-14)
    density = (0.5 * (k[0] - c1) ** 2 + 0.5 * chi2 * (k[1] - c2) ** 2 + 0.5 * chi3 * (k[2] - c3) ** 2
               + chi13 * k[0] * k[2] + chi23 * k[1] * k[2])
    np.testing.assert_allclose(model.density(k), density, rtol=1e-13, atol=1e-14)


def test_isotropic_with_spontaneous_curvature(rng):
    """s_I = (1 - c0/kappa) kappa_I (Sec. VI) and F = (kappa - c0)^2/2 + chi3 (k3 - c3)^2 / 2."""
    chi3, c0, c3 = 0.8, 0.5, 0.2
    model = isotropic_kirchhoff(chi3, c0, c3)
    k = _random_kappa(rng)
    curvature = np.hypot(k[0], k[1])
    np.testing.assert_allclose(model.density(k), 0.5 * (curvature - c0) ** 2 + 0.5 * chi3 * (k[2] - c3) ** 2,
                               rtol=1e-13)
    S = model.intrinsic_torque(k)
    np.testing.assert_allclose(S[:2], (1 - c0 / curvature) * k[:2], rtol=1e-12)


def test_hamiltonian_is_minus_density(rng):
    model = MODELS["anharmonic"]
    k = _random_kappa(rng)
    np.testing.assert_array_equal(model.hamiltonian(k), -model.density(k))


def test_rotational_symmetry_is_detected():
    assert MODELS["isotropic"].rotationally_symmetric
    assert MODELS["isotropic_c0"].rotationally_symmetric
    assert MODELS["isotropic_anharmonic"].rotationally_symmetric
    assert not MODELS["anisotropic"].rotationally_symmetric
    assert not MODELS["coupled"].rotationally_symmetric


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: isotropic_kirchhoff(chi3=0.0), "chi3"),
        (lambda: isotropic_kirchhoff(chi3=-1.0), "chi3"),
        (lambda: anisotropic_kirchhoff(chi2=-0.5), "chi2"),
        (lambda: anisotropic_kirchhoff(chi3=float("nan")), "chi3"),
        (lambda: anisotropic_kirchhoff(chi2=1.0, chi3=0.5, chi13=0.9), "chi13"),
        (lambda: isotropic_kirchhoff(c0=float("inf")), "c0"),
    ],
)
def test_invalid_parameters_are_refused_by_name(build, name):
    with pytest.raises(EnergyModelError, match=name):
        build()


def test_singular_sum_is_refused():
    """A quartic term that cancels the bending stiffness makes dS/dkappa singular."""
    base = anisotropic_kirchhoff(chi2=1.0, chi3=1.0, c1=1.0)
    # d^2/dk1^2 of (k1 - 1)^2 / 2 + a k1^3 is 1 + 6 a k1 = 0 at k1 = 1 for a = -1/6
    with pytest.raises(EnergyModelError, match="singular"):
        base + anisotropic_cubic(kC1=-1.0 / 6.0)


def test_model_from_config():
    model = model_from_config({"model": "anisotropic", "chi2": 1.2, "chi3": 0.7,
                               "quartic": {"kQ1": 0.1}})
    assert model.parameters["anisotropic.chi2"] == 1.2
    assert model.terms[(4, 0, 0)] == 0.1
    with pytest.raises(EnergyModelError, match="unknown energy model"):
        model_from_config({"model": "plastic"})
    with pytest.raises(EnergyModelError, match="chi9"):
        model_from_config({"model": "isotropic", "chi9": 1.0})


@pytest.mark.parametrize("name", [n for n, m in MODELS.items() if m.is_quadratic])
def test_closed_form_of_quadratic_models_is_the_compiled_polynomial(name, rng):
    """A quadratic model evaluates itself in closed form (no compiled kernel); the compiled
    general polynomial evaluator, another implementation, gives the same F, S, G and dG = 0."""
    from rodbvp.energy.kernels import evaluate_energy

    model = MODELS[name]
    kappa = _random_kappa(rng)
    F, S, G, dG = model._evaluate(kappa)
    exps, coefs, ccoef, _ = model.kernel_data()
    s, g, dg = np.empty(3), np.empty((3, 3)), np.empty((3, 3, 3))
    for col in range(kappa.shape[1]):
        value = evaluate_energy(*kappa[:, col], exps, coefs, ccoef, s, g, dg)
        assert F[col] == pytest.approx(value, rel=1e-14, abs=1e-14)
        np.testing.assert_allclose(S[:, col], s, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(G[:, :, col], g, rtol=1e-14, atol=1e-14)
        np.testing.assert_array_equal(dG[:, :, :, col], dg)

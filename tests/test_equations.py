"""Compiled equilibrium equations: helices solve them, Jacobians are exact, first integrals
are conserved, and the two reconstructions agree."""

import numpy as np
import pytest
from model_zoo import MODELS, PLANAR_MODELS
from scipy.integrate import solve_ivp

from rodbvp.equations.layout import LayoutError, StateLayout
from rodbvp.equations.system import RodEquations
from rodbvp.exact.helix import (
    Helix,
    matrix_from_quaternion,
    quaternion_about_z,
    quaternion_product,
)

LAYOUTS = {
    "core": StateLayout(),
    "cylindrical": StateLayout(cylindrical=True),
    "frame": StateLayout(frame=True),
    "both": StateLayout(cylindrical=True, frame=True),
    "planar": StateLayout(planar=True),
    "twist_free": StateLayout(cylindrical=True, frame=True, twist_free=True),
    "rotating": StateLayout(cylindrical=True, frame=True, twist_free=True, frame_rate=0.37),
    "helical": StateLayout(frame=True, helical_rate=0.61),
    "helical_rotating": StateLayout(cylindrical=True, frame=True, twist_free=True, frame_rate=0.37, helical_rate=0.61),
}
#: Layouts that need a rotationally symmetric energy.
REFERENCE_FRAME_LAYOUTS = {"twist_free", "rotating", "helical_rotating"}
#: Twist-free layouts need energies invariant under rotations of the cross section.
ROTATIONALLY_SYMMETRIC = {name for name, m in MODELS.items() if m.rotationally_symmetric}
FD_STEP = 1e-6
JAC_RTOL = 1e-6
#: Tolerance of the tight reference integrator and of the conservation checks.
IVP_TOL = 1e-12
CONSERVATION_TOL = 1e-9


def _random_helix(rng) -> Helix:
    return Helix(alpha=rng.uniform(0.0, np.pi / 2), radius=rng.uniform(0.3, 3.0),
                 chi3=rng.uniform(0.3, 1.5), s3=rng.normal(scale=2.0), c3=rng.normal(scale=0.5),
                 s0=rng.normal())


def test_helix_solves_the_compiled_equations(rng):
    """Residual of eq:EL12 and eq:sym12 on exact helices <= 1e-12 of the curvature scale."""
    for _ in range(50):
        helix = _random_helix(rng)
        s = np.linspace(-helix.default_length / 2, helix.default_length / 2, 401)
        equations = RodEquations(helix.energy_model())
        res = equations.residuals(helix.state(s), helix.state_derivative(s), helix.tension)
        scale = max(helix.curvature, abs(helix.kappa3), abs(helix.q), 1 / helix.radius) ** 3
        worst = max(np.abs(r).max() for r in res.values())
        assert worst <= 1e-12 * scale, (helix, worst / scale)


@pytest.mark.parametrize("rotating, helical", [(False, False), (True, False), (True, True)])
def test_helix_in_the_twist_free_frame(rotating, helical, rng):
    """Exact helices in a twist-free layout (reference frame turning at 0, or at the helix's
    own torsion; frame rows as they are, or turned back about the axis): the equations hold
    (the rhs against the exact derivative by a fourth-order difference) and the frame turned
    by theta (and about the axis) is the material frame."""
    for _ in range(10):
        helix = _random_helix(rng)
        layout = StateLayout(frame=True, twist_free=True, frame_rate=helix.torsion if rotating else 0.0,
                             helical_rate=np.sin(helix.alpha) / helix.radius if helical else 0.0)
        equations = RodEquations(helix.energy_model(), layout)
        s = np.linspace(-2.0, 2.0, 4001)
        h = s[1] - s[0]
        y = helix.state(s, layout)
        dy = (y[:, :-4] - 8 * y[:, 1:-3] + 8 * y[:, 3:-1] - y[:, 4:]) / (12 * h)
        f = equations.rhs(y, helix.tension)[:, 2:-2]
        scale = max(helix.curvature, abs(helix.kappa3), abs(helix.q), 1 / helix.radius) ** 5
        assert np.abs(dy - f).max() <= 1e-7 * max(1.0, scale), helix
        theta = y[layout.row("theta")]
        q = quaternion_product(quaternion_about_z(layout.helical_rate * s),
                               quaternion_product(y[layout.rows("q0", "q1", "q2", "q3")], quaternion_about_z(theta)))
        np.testing.assert_allclose(q, helix.frame_quaternion(s), atol=1e-12)
        material, states = layout.material_states(y, s)
        np.testing.assert_allclose(states[material.rows("X", "Y", "Z")], helix.position(s), atol=1e-12)
        if helical:
            # every row a polynomial of degree <= 1: constant frame, position (rho0, 0, s cos a)
            second = np.diff(y, 2, axis=1)
            assert np.abs(second).max() <= 1e-11 * max(1.0, np.abs(y).max()), helix
        res = equations.residuals(y[:, 2:-2], dy, helix.tension)
        assert max(np.abs(r).max() for r in res.values()) <= 1e-7 * max(1.0, scale), helix


def test_helix_is_constant_in_its_frenet_frame(rng):
    """With the reference frame turning at tau0 (SPEC section 4), every helix of that geometry,
    whatever its twist, has constant bending rows u = (0, kappa0), Pi = (kappa0 q, 0) and
    kappa_3, and theta' = q: collocation represents it exactly."""
    for _ in range(10):
        helix = _random_helix(rng)
        layout = StateLayout(cylindrical=True, twist_free=True, frame_rate=helix.torsion)
        s = np.linspace(-2.0, 2.0, 41)
        y = helix.state(s, layout)
        # the reference frame coincides with the material frame at s0, where the material
        # frame is the Frenet frame (theta(s0) = 0): the reference frame is the Frenet frame
        k0, q = helix.curvature, helix.q
        for a, b, expected in (("kappa1", "kappa2", (0.0, k0)), ("dS1", "dS2", (k0 * q, 0.0))):
            pair = y[layout.rows(a, b)]
            np.testing.assert_allclose(pair, np.array(expected)[:, None] + 0 * pair, atol=1e-12)
        np.testing.assert_allclose(y[layout.row("kappa3")], helix.kappa3, atol=1e-14)
        np.testing.assert_allclose(np.diff(y[layout.row("theta")]) / np.diff(s), q, atol=1e-12)
        rhs = RodEquations(helix.energy_model(), layout).rhs(y, helix.tension)
        for name in ("kappa1", "kappa2", "kappa3", "dS1", "dS2"):
            np.testing.assert_allclose(rhs[layout.row(name)], 0.0, atol=1e-12 * max(1.0, k0 * q * q))


@pytest.mark.parametrize("blocks", [{"cylindrical": True}, {"frame": True}, {"cylindrical": True, "frame": True}])
def test_helix_closed_form_in_its_frenet_frame_is_its_material_state_turned(rng, blocks):
    """In its Frenet layout Helix.state writes the rows in closed form; they are the
    material-frame states (kIsolsISOKR, the frame by rotations about z and the tangent) turned
    into that layout, to round-off, and exactly constant where they are constant.  Any other
    layout (its reference frame at rest, or a frame not turned about the axis) takes the turn."""
    for _ in range(20):
        helix = _random_helix(rng)
        layout = helix.frenet_layout(**blocks)
        assert helix.in_frenet_frame(layout)
        s = np.linspace(-helix.default_length / 2, helix.default_length / 2, 23)
        closed = helix.state(s, layout)
        turned = layout.from_material(helix.state(s, layout.material), helix.reference_angle(s, layout.frame_rate), s)
        scale = max(1.0, np.abs(turned).max())
        np.testing.assert_allclose(closed, turned, rtol=0, atol=64 * np.finfo(float).eps * scale)
        constant = ["kappa1", "kappa2", "kappa3", "dS1", "dS2"]
        if layout.frame:
            constant += ["q0", "q1", "q2", "q3", "X", "Y"]
        assert np.all(closed[layout.rows(*constant)] == closed[layout.rows(*constant), :1])
        others = [StateLayout(twist_free=True, **blocks)]
        if layout.frame:
            others.append(StateLayout(twist_free=True, frame_rate=helix.torsion, **blocks))
        for other in others:
            assert not helix.in_frenet_frame(other)


def test_frame_rate_needs_a_twist_free_layout():
    with pytest.raises(LayoutError, match="twist_free=True"):
        StateLayout(frame=True, frame_rate=0.5)


def test_helix_residual_detects_a_wrong_tension(rng):
    helix = Helix(alpha=0.8, radius=1.0, chi3=0.7, s3=1.1)
    s = np.linspace(-3, 3, 101)
    equations = RodEquations(helix.energy_model())
    res = equations.residuals(helix.state(s), helix.state_derivative(s), helix.tension + 1e-3)
    assert np.abs(res["E1"]).max() > 1e-4


def _regular_states(rng, equations, nu, m=9):
    """Random states away from the reconstruction's singular set (|F| = 0, S^2 = J^2)
    and from kappa = 0 (where the c0 term is not differentiable)."""
    columns = []
    while len(columns) < m:
        y = rng.normal(scale=0.6, size=(equations.layout.n, 1))
        if "kappa1" in equations.layout.names:
            y[:2] += np.sign(y[:2]) * 0.3
        obs = equations.observables(y, nu)
        S2 = obs["S1"] ** 2 + obs["S2"] ** 2 + obs["S3"] ** 2
        if obs["F_squared"][0] > 0.1 and (S2 - obs["F_dot_S"] ** 2 / obs["F_squared"])[0] > 0.1 * S2[0]:
            columns.append(y[:, 0])
    return np.array(columns).T


JACOBIAN_CASES = [(m, lay) for m in MODELS for lay in LAYOUTS
                  if (lay != "planar" or m in PLANAR_MODELS)
                  and (lay not in REFERENCE_FRAME_LAYOUTS or m in ROTATIONALLY_SYMMETRIC)]


@pytest.mark.parametrize("model, layout", JACOBIAN_CASES)
def test_jacobians_match_central_differences(model, layout, rng):
    equations = RodEquations(MODELS[model], LAYOUTS[layout])
    n = equations.layout.n
    nu, length = rng.normal(), rng.uniform(0.5, 3.0)
    y = _regular_states(rng, equations, nu)
    f, jac_y, jac_p = equations.rhs_and_jacobian(y, nu, length)
    np.testing.assert_array_equal(f, equations.rhs(y, nu, length))
    scale = np.abs(jac_y).max()
    for j in range(n):
        step = np.zeros((n, 1))
        step[j] = FD_STEP
        fd = (equations.rhs(y + step, nu, length) - equations.rhs(y - step, nu, length)) / (2 * FD_STEP)
        np.testing.assert_allclose(jac_y[:, j], fd, rtol=JAC_RTOL, atol=JAC_RTOL * scale)
    for k, (dnu, dlen) in enumerate(((FD_STEP, 0.0), (0.0, FD_STEP))):
        fd = (equations.rhs(y, nu + dnu, length + dlen) - equations.rhs(y, nu - dnu, length - dlen)) / (2 * FD_STEP)
        np.testing.assert_allclose(jac_p[:, k], fd, rtol=JAC_RTOL, atol=JAC_RTOL * np.abs(jac_p).max())


@pytest.mark.parametrize("model, layout", JACOBIAN_CASES)
def test_energy_parameter_jacobian_columns(model, layout, rng):
    """The exact columns df/dp of the continuable energy parameters (chi2, chi3, chi13, chi23:
    LinearParameter), at values other than the model's own, against central differences of the
    rhs in p; the state Jacobian at those values too, and a subset of columns in its order."""
    equations = RodEquations(MODELS[model], LAYOUTS[layout])
    names = equations.energy_parameter_names
    assert names, "every Kirchhoff model declares continuable parameters"
    assert equations.parameter_names == ("nu", "L") + names
    nu, length = rng.normal(), rng.uniform(0.5, 3.0)
    y = _regular_states(rng, equations, nu)
    # move every parameter a little (the model stays an energy); a planar rod keeps chi23 = 0,
    # without which planar motion is no equilibrium
    moved = np.array([not (equations.layout.planar and name == "chi23") for name in names])
    values = equations.energy_values() + moved * rng.uniform(0.05, 0.2, size=len(names))
    f, jac_y, jac_p = equations.rhs_and_jacobian(y, nu, length, values)
    assert jac_p.shape == (equations.layout.n, 2 + len(names), y.shape[1])
    np.testing.assert_array_equal(f, equations.rhs(y, nu, length, dict(zip(names, values))))
    for k, name in enumerate(names):
        step = np.zeros(len(names))
        step[k] = FD_STEP
        fd = (equations.rhs(y, nu, length, values + step) - equations.rhs(y, nu, length, values - step)) / (2 * FD_STEP)
        np.testing.assert_allclose(jac_p[:, 2 + k], fd, rtol=JAC_RTOL,
                                   atol=JAC_RTOL * max(np.abs(jac_p).max(), 1.0), err_msg=name)
    for j in range(equations.layout.n):
        step = np.zeros((equations.layout.n, 1))
        step[j] = FD_STEP
        fd = (equations.rhs(y + step, nu, length, values) - equations.rhs(y - step, nu, length, values)) / (2 * FD_STEP)
        np.testing.assert_allclose(jac_y[:, j], fd, rtol=JAC_RTOL, atol=JAC_RTOL * np.abs(jac_y).max())
    subset = names[::-1][:2]
    _, jac_sub = equations.jacobian(y, nu, length, values, subset)
    for k, name in enumerate(subset):
        np.testing.assert_array_equal(jac_sub[:, 2 + k], jac_p[:, 2 + names.index(name)])
    # the model rebuilt at those values is the same system
    rebuilt = RodEquations(MODELS[model].with_values(**dict(zip(names, values))), LAYOUTS[layout])
    np.testing.assert_allclose(rebuilt.rhs(y, nu, length), f, rtol=1e-13, atol=1e-13 * np.abs(f).max())


def _random_trajectory(rng, model, layout, span=3.0, points=4001):
    """Integrate the system as an IVP from random data with a tight DOP853."""
    equations = RodEquations(model, layout)
    y0 = np.zeros(layout.n)
    y0[:5] = rng.normal(scale=0.7, size=5)
    if layout.frame:
        q = rng.normal(size=4)
        y0[layout.rows("q0", "q1", "q2", "q3")] = q / np.linalg.norm(q)
    nu = rng.normal()
    s = np.linspace(0.0, span, points)
    sol = solve_ivp(lambda _, y: equations.rhs(y[:, None], nu)[:, 0], (0.0, span), y0,
                    method="DOP853", rtol=IVP_TOL, atol=IVP_TOL, t_eval=s)
    assert sol.success
    return equations, sol.y, s, nu


@pytest.mark.parametrize("model", ["anisotropic", "coupled", "anharmonic"])
def test_first_integrals_are_conserved(model, rng):
    """F^2, F.S (eq:H1pH2p), the spatial force vector and nu stay constant along solutions."""
    layout = StateLayout(frame=True)
    equations, y, s, nu = _random_trajectory(rng, MODELS[model], layout)
    obs = equations.observables(y, nu)
    for key in ("F_squared", "F_dot_S"):
        drift = np.abs(obs[key] - obs[key][0]).max()
        assert drift <= CONSERVATION_TOL * max(1.0, abs(obs[key][0])), (key, drift)
    frame = matrix_from_quaternion(y[layout.rows("q0", "q1", "q2", "q3")])
    F_material = equations.force_material(y, nu)
    F_space = np.einsum("ijm,jm->im", frame, F_material)
    assert np.abs(F_space - F_space[:, :1]).max() <= CONSERVATION_TOL * np.linalg.norm(F_space[:, 0])
    # nu is a parameter of the system; recover it from the conserved spatial force:
    # F_3 = F . e3 = -(kappa.S - F + ... - nu)  =>  nu = kappa.S - F + F . e3
    e3 = frame[:, 2]
    nu_recovered = obs["kappa_dot_S"] - obs["energy_density"] + np.einsum("im,i->m", e3, F_space[:, 0])
    assert np.abs(nu_recovered - nu).max() <= CONSERVATION_TOL * max(1.0, abs(nu))
    # total torque M = Y x F + S is conserved too (def:MvecMF)
    Y = y[layout.rows("X", "Y", "Z")]
    S_space = np.einsum("ijm,jm->im", frame, equations.intrinsic_torque(y, nu))
    M = np.cross(Y.T, F_space[:, 0]).T + S_space
    assert np.abs(M - M[:, :1]).max() <= CONSERVATION_TOL * max(1.0, np.abs(M).max())


def test_tangential_identity(rng):
    """eq:Fpdote1: the tangential projection of F' vanishes: F_3' = kappa_2 F_1 - kappa_1 F_2."""
    layout = StateLayout()
    equations, y, s, nu = _random_trajectory(rng, MODELS["coupled"], layout, span=2.0, points=4001)
    F = equations.force_material(y, nu)
    h = s[1] - s[0]
    # fourth-order central difference of F_3 on the interior
    dF3 = (F[2, :-4] - 8 * F[2, 1:-3] + 8 * F[2, 3:-1] - F[2, 4:]) / (12 * h)
    k1, k2 = y[0, 2:-2], y[1, 2:-2]
    expected = k2 * F[0, 2:-2] - k1 * F[1, 2:-2]
    assert np.abs(dF3 - expected).max() <= 1e-7 * max(1.0, np.abs(expected).max())


def test_frame_stays_orthonormal_and_matches_cylindrical(rng):
    layout = StateLayout(cylindrical=True, frame=True)
    equations, y, s, nu = _random_trajectory(rng, MODELS["anisotropic"], layout)
    quat = y[layout.rows("q0", "q1", "q2", "q3")]
    R = matrix_from_quaternion(quat)
    gram = np.einsum("kim,kjm->ijm", R, R)
    assert np.abs(gram - np.eye(3)[:, :, None]).max() <= 1e-10
    # spatial force and torque; the force axis passes through c = F x M / |F|^2
    F_space = np.einsum("ijm,jm->im", R, equations.force_material(y, nu))[:, 0]
    S_space = np.einsum("ijm,jm->im", R, equations.intrinsic_torque(y, nu))
    Y = y[layout.rows("X", "Y", "Z")]
    M = np.cross(Y[:, 0], F_space) + S_space[:, 0]
    axis = F_space / np.linalg.norm(F_space)
    centre = np.cross(F_space, M) / F_space.dot(F_space)
    rel = Y - centre[:, None]
    height = axis @ rel
    radial = rel - np.outer(axis, height)
    rho_frame = np.linalg.norm(radial, axis=0)
    np.testing.assert_allclose(rho_frame, equations.cylindrical_radius(y, nu), rtol=1e-9, atol=1e-10)
    z = y[layout.row("z")]
    np.testing.assert_allclose(height - height[0], z - z[0], atol=1e-9)
    # azimuth about the axis, unwrapped, against the integrated phi
    ref = radial[:, 0] / rho_frame[0]
    other = np.cross(axis, ref)
    angle = np.unwrap(np.arctan2(other @ radial, ref @ radial))
    phi = y[layout.row("phi")]
    np.testing.assert_allclose(angle - angle[0], phi - phi[0], atol=1e-8)


def test_helix_reconstructs_radius_and_pitch(rng):
    for _ in range(5):
        helix = Helix(alpha=rng.uniform(0.2, 1.4), radius=rng.uniform(0.5, 2.0),
                      chi3=rng.uniform(0.5, 1.2), s3=rng.normal())
        layout = StateLayout(cylindrical=True, frame=True)
        equations = RodEquations(helix.energy_model(), layout)
        L = helix.default_length
        s = np.linspace(-L / 2, L / 2, 200)
        y0 = helix.state(s[:1], layout)[:, 0]
        sol = solve_ivp(lambda _, y: equations.rhs(y[:, None], helix.tension)[:, 0], (s[0], s[-1]),
                        y0, method="DOP853", rtol=IVP_TOL, atol=IVP_TOL, t_eval=s)
        Y = sol.y[layout.rows("X", "Y", "Z")]
        np.testing.assert_allclose(np.hypot(Y[0], Y[1]), helix.radius, rtol=1e-9)
        e3 = matrix_from_quaternion(sol.y[layout.rows("q0", "q1", "q2", "q3")])[:, 2]
        np.testing.assert_allclose(e3[2], np.cos(helix.alpha), atol=1e-9)
        np.testing.assert_allclose(sol.y, helix.state(s, layout), atol=1e-8)
        np.testing.assert_allclose(equations.cylindrical_radius(sol.y, helix.tension), helix.radius,
                                   rtol=1e-9)


def test_planar_layout_refuses_3d_reconstruction():
    with pytest.raises(LayoutError, match="planar"):
        StateLayout(planar=True, frame=True)


def test_twist_free_states_invert_material_states(rng):
    layout = StateLayout(cylindrical=True, frame=True, twist_free=True)
    y = rng.normal(size=(layout.n, 7))
    material, states = layout.material_states(y)
    np.testing.assert_allclose(layout.from_material(states, y[layout.row("theta")]), y, atol=1e-14)
    assert material == StateLayout(cylindrical=True, frame=True)


@pytest.mark.parametrize("model, layout", [(m, lay) for m, lay in JACOBIAN_CASES if MODELS[m].is_quadratic])
def test_quadratic_fast_path_is_the_general_polynomial(model, layout, rng):
    """Quadratic energies run the kernels with exps = None (the general-polynomial path pruned);
    the same states through the general path (its exponents, the quadratic flag cleared) give
    the same right-hand side and Jacobians."""
    from rodbvp.equations import kernels

    equations = RodEquations(MODELS[model], LAYOUTS[layout])
    nu, length = rng.normal(), rng.uniform(0.5, 3.0)
    y = _regular_states(rng, equations, nu)
    fast = equations.kernel_arguments()
    assert fast.exponents is None
    exponents, coefficients, curvature, quadratic = MODELS[model].kernel_data()
    general = fast._replace(exponents=exponents, quadratic=np.zeros_like(quadratic))
    pcoefs, pquad = equations.linear_columns()
    layout_args = (float(nu), float(length), equations.layout.frame_rate, equations.layout.helical_rate)
    for want_jac in (None, True):
        expected = kernels.evaluate_system(y, *layout_args, *general, pcoefs, np.zeros_like(pquad), want_jac)
        computed = kernels.evaluate_system(y, *layout_args, *fast, pcoefs, pquad, want_jac)
        for a, b in zip(computed, expected):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13 * max(1.0, np.abs(b).max(initial=0.0)))

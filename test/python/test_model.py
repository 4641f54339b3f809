"""Model and the kernels: attributes, vectorised calls equal to single ones, physical identities."""
import numpy as np
import pytest

import cpmsim

RNG = np.random.default_rng(20260)


def workspace_states(n):
    """n states around the paper's circle (reachable in every posture)."""
    phi = RNG.uniform(0, 2 * np.pi, n)
    r = RNG.uniform(0, 0.175, n)
    q = np.stack([0.425 + r * np.cos(phi), 0.425 + r * np.sin(phi), RNG.uniform(0.25, 0.35, n)], axis=1)
    return q, RNG.normal(0, 0.3, (n, 3)), RNG.normal(0, 2.0, (n, 3))


def test_model_defaults_are_the_papers_tables():
    m = cpmsim.Model()
    assert (m.L, m.L1, m.L2, m.D) == (0.105, 0.5, 0.373, 0.9144)
    assert (m.m1, m.m2, m.m3, m.m4) == (1.892994, 0.695528, 0.2, 0.3)
    assert m.posture == (1, -1, -1)
    np.testing.assert_array_equal(m.gravity, [0, 0, 9.81])
    # eq. 20
    assert m.A == pytest.approx((1.892994 + 2 * 0.695528 + 0.2 + 0.3) / 2, rel=1e-15)
    assert m.B == pytest.approx((1.892994 / 6 + 0.695528 / 4) * 0.25, rel=1e-15)


def test_model_keywords_are_the_robot_keys():
    m = cpmsim.Model(m4=1.3, posture=[1, 1, -1], gravity=[0, 0, -9.81])
    assert m.m4 == 1.3 and m.posture == (1, 1, -1)
    np.testing.assert_array_equal(m.gravity, [0, 0, -9.81])
    assert cpmsim.Model(g=9.81) == cpmsim.Model()
    assert cpmsim.Model(m4=1.3) != cpmsim.Model()


def test_model_takes_every_key_of_a_robot_table():
    # The base parameters instead of the masses (as `identify --scenario-out` writes them) and
    # the model's friction: the same model as the scenario file with that [robot] table.
    m = cpmsim.Model(A=2.5, B=0.06, C=6.0, E=49.0, viscous=[1, 2, 3], coulomb=0.5, L1=0.45)
    text = ("[robot]\nA = 2.5\nB = 0.06\nC = 6.0\nE = 49.0\nviscous = [1.0, 2.0, 3.0]\n"
            "coulomb = 0.5\nL1 = 0.45\n[trajectory]\nradius = 0.05\n")
    assert m == cpmsim.parse_scenario(text).model
    assert m.from_base_parameters and not cpmsim.Model().from_base_parameters
    assert (m.A, m.B, m.C, m.E, m.L1) == (2.5, 0.06, 6.0, 49.0, 0.45)
    np.testing.assert_array_equal(m.viscous, [1, 2, 3])
    np.testing.assert_array_equal(m.coulomb, [0.5, 0.5, 0.5])
    # From the masses: eq. 20 with |g|.
    p = cpmsim.Model()
    assert p.C == pytest.approx((1.892994 + 0.695528) * 9.81 * 0.5 / 2, rel=1e-15)
    assert p.E == pytest.approx((1.892994 + 2 * 0.695528 + 0.2 + 0.3) * 9.81, rel=1e-15)
    assert "A=2.5" in repr(m) and "viscous=[1, 2, 3]" in repr(m)


@pytest.mark.parametrize("kwargs, key, text", [
    # The scenario reader's messages, behind the call that gave the value.
    ({"m4": -1.0}, "robot.m4", "Model(m4=-1.0): robot.m4 = -1.0: must be a finite number > 0 [kg]"),
    ({"L1": float("nan")}, "robot.L1", "robot.L1 = nan"),
    ({"mass": 1.0}, "robot.mass", "unknown key 'robot.mass'"),
    ({"posture": [1, 0, 1]}, "robot.posture[1]", "must be +1 or -1"),
    ({"gravity": [0, 0]}, "robot.gravity", "expected an array of 3 numbers"),
    ({"coulomb": -1}, "robot.coulomb", "robot.coulomb = -1: must be a finite number >= 0 [N]"),
    ({"m1": 1.0, "A": 2.0}, "robot.m1", "the masses m1-m4 or the base parameters A, B, C, E, not both"),
    ({"m2": "heavy"}, "robot.m2", "expected a number"),
    ({"g": 9.81, "gravity": [0, 0, 9.81]}, "robot.gravity", "not both"),
])
def test_model_rejects_bad_keys(kwargs, key, text):
    with pytest.raises(cpmsim.InputError, match=None) as err:
        cpmsim.Model(**kwargs)
    assert isinstance(err.value, ValueError)
    assert err.value.key == key
    assert text in str(err.value)


def test_vectorised_calls_equal_single_calls():
    m = cpmsim.Model()
    q, qd, qdd = workspace_states(50)
    F = cpmsim.inverse_dynamics(m, q, qd, qdd)
    A = cpmsim.forward_dynamics(m, q, qd, F)
    M, Gqd, K = cpmsim.dynamics_terms(m, q, qd)
    kin = cpmsim.inverse_kinematics(m, q)
    assert F.shape == (50, 3) and M.shape == (50, 3, 3) and kin["Gamma"].shape == (50, 3, 3)
    for k in range(50):
        np.testing.assert_array_equal(F[k], cpmsim.inverse_dynamics(m, q[k], qd[k], qdd[k]))
        np.testing.assert_array_equal(A[k], cpmsim.forward_dynamics(m, q[k], qd[k], F[k]))
        Mk, Gk, Kk = cpmsim.dynamics_terms(m, q[k], qd[k])
        np.testing.assert_array_equal(M[k], Mk)
        np.testing.assert_array_equal(Gqd[k], Gk)
        np.testing.assert_array_equal(K[k], Kk)
        single = cpmsim.inverse_kinematics(m, q[k])
        for name, value in kin.items():
            np.testing.assert_array_equal(value[k], single[name])


def test_dynamics_identities():
    m = cpmsim.Model()
    q, qd, qdd = workspace_states(200)
    M, Gqd, K = cpmsim.dynamics_terms(m, q, qd)
    F = cpmsim.inverse_dynamics(m, q, qd, qdd)
    # eq. 39 assembled in numpy from the terms; forward dynamics inverts it.
    np.testing.assert_allclose(F, np.einsum("nij,nj->ni", M, qdd) + Gqd + K, rtol=0, atol=1e-11)
    np.testing.assert_allclose(cpmsim.forward_dynamics(m, q, qd, F), qdd, rtol=0, atol=1e-9)
    # M symmetric positive definite, M = 2A I + 2B Gamma^T Gamma (eq. 20, 39).
    np.testing.assert_allclose(M, np.transpose(M, (0, 2, 1)), rtol=0, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    G = cpmsim.inverse_kinematics(m, q)["Gamma"]
    np.testing.assert_allclose(M, 2 * m.A * np.eye(3) + 2 * m.B * np.einsum("nki,nkj->nij", G, G),
                               rtol=1e-13, atol=1e-12)
    # At rest, off the nominal posture's symmetry: K alone.
    np.testing.assert_array_equal(cpmsim.inverse_dynamics(m, q, 0 * qd, 0 * qdd), K)


def test_inverse_kinematics_closes_the_chains():
    m = cpmsim.Model()
    q, _, _ = workspace_states(20)
    kin = cpmsim.inverse_kinematics(m, q)
    # |A_i M_i| = L1, |M_i B_i| = L2 for every limb.
    np.testing.assert_allclose(np.linalg.norm(kin["elbows"] - kin["A"], axis=2), m.L1, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(kin["B"] - kin["elbows"], axis=2), m.L2, rtol=1e-13)
    assert np.all((kin["singularity_measure"] > 0) & (kin["singularity_measure"] <= 1))


def test_kinematics_equals_the_cli(cli_json):
    j = cli_json("kinematics", "0.6", "0.425", "0.3")
    kin = cpmsim.inverse_kinematics(cpmsim.Model(), np.array(j["position"]))
    for i, limb in enumerate(j["limbs"]):
        assert kin["theta1"][i] == limb["theta1"] and kin["theta2"][i] == limb["theta2"]
        assert kin["singularity_measure"][i] == limb["singularity_measure"]
        for name in ("A", "M", "B"):
            assert kin[name][i].tolist() == limb[name]
    assert kin["Gamma"].tolist() == j["Gamma"]


def test_bad_states_raise_input_error():
    m = cpmsim.Model()
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.inverse_dynamics(m, [[0.6, 0.425, 0.3], [5.0, 5.0, 5.0]], np.zeros((2, 3)), np.zeros((2, 3)))
    assert err.value.key == "q" and "q[1]" in str(err.value) and "outside the workspace" in str(err.value)
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.inverse_dynamics(m, np.zeros((4, 2)), np.zeros((4, 2)), np.zeros((4, 2)))
    assert err.value.key == "q" and "(4, 2)" in str(err.value)
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.inverse_dynamics(m, np.tile([0.6, 0.425, 0.3], (2, 1)), np.zeros((4, 3)), [0, 0, 0])
    assert err.value.key == "qd"
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.forward_dynamics(m, [0.6, 0.425, 0.3], [0, float("nan"), 0], [0, 0, 0])
    assert err.value.key == "qd" and "must be finite" in str(err.value)


def test_other_dtypes_and_layouts_are_converted():
    m = cpmsim.Model()
    q, qd, qdd = workspace_states(10)
    F = cpmsim.inverse_dynamics(m, q, qd, qdd)
    np.testing.assert_array_equal(cpmsim.inverse_dynamics(m, np.asfortranarray(q), qd.tolist(), qdd), F)
    q32 = q.astype(np.float32)
    np.testing.assert_array_equal(cpmsim.inverse_dynamics(m, q32, qd, qdd),
                                  cpmsim.inverse_dynamics(m, q32.astype(np.float64), qd, qdd))


def test_regressor_times_theta_is_the_inverse_dynamics_with_friction():
    """Y(q, qd, qdd) theta = M qdd + G qd + K + f_v qd + F_C sign(qd), one state and many."""
    rng = np.random.default_rng(3)
    m = cpmsim.Model(m4=1.1, viscous=[9.0, 10.0, 11.0], coulomb=[3.0, 3.5, 4.0])
    q = np.array([0.6, 0.425, 0.3]) + rng.uniform(-0.05, 0.05, (50, 3))
    qd = rng.uniform(-0.3, 0.3, (50, 3))
    qdd = rng.uniform(-2.0, 2.0, (50, 3))
    Y = cpmsim.regressor(m, q, qd, qdd)
    theta = cpmsim.base_parameters(m)
    assert Y.shape == (50, 3, 10) and theta.shape == (10,)
    expected = (cpmsim.inverse_dynamics(m, q, qd, qdd) + np.array(m.viscous) * qd
                + np.array(m.coulomb) * np.sign(qd))
    np.testing.assert_allclose(Y @ theta, expected, rtol=1e-12, atol=1e-10)
    np.testing.assert_array_equal(cpmsim.regressor(m, q[7], qd[7], qdd[7]), Y[7])
    assert theta[0] == m.A and theta[3] == m.E


def test_a_single_state_is_broadcast_against_a_batch():
    m = cpmsim.Model()
    rng = np.random.default_rng(5)
    q = np.array([0.6, 0.425, 0.3]) + rng.uniform(-0.05, 0.05, (20, 3))
    qd, qdd = np.array([0.1, -0.2, 0.05]), np.zeros(3)
    batch = cpmsim.inverse_dynamics(m, q, qd, qdd)
    one_by_one = np.array([cpmsim.inverse_dynamics(m, qk, qd, qdd) for qk in q])
    np.testing.assert_array_equal(batch, one_by_one)
    np.testing.assert_array_equal(cpmsim.forward_dynamics(m, q[3], qd, batch)[3],
                                  cpmsim.forward_dynamics(m, q[3], qd, batch[3]))
    M, Gqd, K = cpmsim.dynamics_terms(m, q, qd)
    assert M.shape == (20, 3, 3) and Gqd.shape == K.shape == (20, 3)
    np.testing.assert_array_equal(cpmsim.regressor(m, q, qd, qdd)[4], cpmsim.regressor(m, q[4], qd, qdd))
    with pytest.raises(cpmsim.InputError, match="expected \\(3,\\) or the 20 states of q"):
        cpmsim.inverse_dynamics(m, q, np.zeros((7, 3)), qdd)


def test_rows_outside_the_workspace_are_nan_on_request_and_reachable_says_which():
    m = cpmsim.Model()
    q = np.array([[0.6, 0.425, 0.3], [5.0, 5.0, 5.0], [0.55, 0.4, 0.35]])
    inside = cpmsim.reachable(m, q)
    assert inside.dtype == bool and inside.tolist() == [True, False, True]
    assert cpmsim.reachable(m, q[0]) is True and cpmsim.reachable(m, q[1]) is False
    with pytest.raises(cpmsim.InputError) as err:
        cpmsim.inverse_dynamics(m, q, np.zeros(3), np.zeros(3))
    assert err.value.key == "q" and "q[1]" in str(err.value)
    F = cpmsim.inverse_dynamics(m, q, np.zeros(3), np.zeros(3), on_error="nan")
    assert np.isnan(F[1]).all() and np.isfinite(F[[0, 2]]).all()
    np.testing.assert_array_equal(F[2], cpmsim.inverse_dynamics(m, q[2], np.zeros(3), np.zeros(3)))
    kin = cpmsim.inverse_kinematics(m, q, on_error="nan")
    assert np.isnan(kin["Gamma"][1]).all() and np.isfinite(kin["theta1"][0]).all()
    for f, args in ((cpmsim.forward_dynamics, (np.zeros(3), np.zeros(3))),
                    (cpmsim.regressor, (np.zeros(3), np.zeros(3)))):
        out = f(m, q, *args, on_error="nan")
        assert np.isnan(out[1]).all() and np.isfinite(out[0]).all()
    M, Gqd, K = cpmsim.dynamics_terms(m, q, np.zeros(3), on_error="nan")
    assert np.isnan(M[1]).all() and np.isnan(K[1]).all() and np.isfinite(M[2]).all()
    with pytest.raises(cpmsim.InputError, match="on_error"):
        cpmsim.inverse_dynamics(m, q, np.zeros(3), np.zeros(3), on_error="ignore")


def test_the_elbows_key_and_the_deprecated_M():
    kin = cpmsim.inverse_kinematics(cpmsim.Model(), [0.6, 0.425, 0.3])
    with pytest.warns(DeprecationWarning, match="elbows"):
        elbows = kin["M"]
    np.testing.assert_array_equal(elbows, kin["elbows"])


def test_joint_forces_balance_the_platform_and_link_2():
    """docs/joint-forces.md: the platform's Newton equation and link 2's moment balance about
    M_i, assembled here in numpy from the kinematics' joint positions."""
    m = cpmsim.Model(m4=0.9, gravity=[1.0, -2.0, 9.5])
    q, qd, qdd = workspace_states(40)
    jf = cpmsim.joint_forces(m, q, qd, qdd)
    assert set(jf) == {"A", "M", "B"} and jf["B"].shape == (40, 3, 3)
    g = m.gravity
    # sum_i F_Bi + m4 g = m4 q'' (row i: limb i + 1's joint).
    res = jf["B"].sum(axis=1) + m.m4 * g - m.m4 * qdd
    np.testing.assert_allclose(res, 0, atol=1e-9 * np.abs(jf["B"]).max())
    # Link 2 (m2/2 at M_i and at B_i) about M_i along limb i's axis (axis i): the pin carries no
    # moment about it, (B - M) x (-F_B + m2/2 (g - q'')) . e_i = 0.
    kin = cpmsim.inverse_kinematics(m, q)
    for i in range(3):
        lever = kin["B"][:, i] - kin["elbows"][:, i]
        moment = np.cross(lever, -jf["B"][:, i] + 0.5 * m.m2 * (g - qdd))[:, i]
        np.testing.assert_allclose(moment, 0, atol=1e-9 * m.L2 * np.abs(jf["B"]).max())
    # The default F is the model's inverse dynamics; F given is used as the sliders' force.
    F = cpmsim.inverse_dynamics(m, q, qd, qdd)
    given = cpmsim.joint_forces(m, q, qd, qdd, F)
    for name in ("A", "M", "B"):
        np.testing.assert_array_equal(given[name], jf[name])
    single = cpmsim.joint_forces(m, q[3], qd[3], qdd[3])
    np.testing.assert_array_equal(single["A"], jf["A"][3])
    # One more newton on slider 1 passes along limb 1's axis to its three joints (x component).
    more = cpmsim.joint_forces(m, q, qd, qdd, F + np.array([1.0, 0.0, 0.0]))
    for name in ("A", "M", "B"):
        np.testing.assert_allclose(more[name][:, 0, 0] - jf[name][:, 0, 0], 1.0, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(more[name][:, 1:], jf[name][:, 1:])


def test_joint_forces_need_masses():
    with pytest.raises(cpmsim.InputError, match="base parameters"):
        cpmsim.joint_forces(cpmsim.Model(A=2.5, B=0.06, C=6.0, E=49.0), [0.6, 0.425, 0.3], [0, 0, 0],
                            [0, 0, 0])


def test_slotine_li_regressor_is_the_reference_form_and_its_g_passes_the_skew_test():
    """regressor(..., qr_d=v) with qdd = a: Y theta = M a + G(q, qd) v + K + the friction at qd.
    Oracles: v = qd gives the plain regressor; G v is affine in v with G qd = dynamics_terms' G qd;
    and x^T (dM/dt - 2 G) x = 0 (the property Slotine and Li's adaptive law rests on), dM/dt by
    central differences of M along qd."""
    rng = np.random.default_rng(11)
    m = cpmsim.Model(m4=0.9, viscous=[5.0, 6.0, 7.0], coulomb=[1.0, 2.0, 3.0])
    theta = cpmsim.base_parameters(m)
    q = np.array([0.6, 0.425, 0.3]) + rng.uniform(-0.05, 0.05, (30, 3))
    qd = rng.uniform(-0.3, 0.3, (30, 3))
    a = rng.uniform(-2.0, 2.0, (30, 3))
    v = rng.uniform(-0.3, 0.3, (30, 3))
    np.testing.assert_allclose(cpmsim.regressor(m, q, qd, a, qr_d=qd), cpmsim.regressor(m, q, qd, a),
                               rtol=0, atol=1e-12)
    f = lambda vr, ar: cpmsim.regressor(m, q, qd, ar, qr_d=vr) @ theta  # noqa: E731
    rest = f(np.zeros(3), np.zeros(3))  # K + the friction at qd
    M, Gqd, K = cpmsim.dynamics_terms(m, q, qd)
    np.testing.assert_allclose(rest, K + np.array(m.viscous) * qd + np.array(m.coulomb) * np.sign(qd),
                               rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(f(np.zeros(3), a) - rest, np.einsum("nij,nj->ni", M, a), rtol=1e-12, atol=1e-10)
    Gv = f(v, np.zeros(3)) - rest
    np.testing.assert_allclose(f(2 * v, np.zeros(3)) - rest, 2 * Gv, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(f(qd, np.zeros(3)) - rest, Gqd, rtol=1e-9, atol=1e-12)
    h = 1e-6
    Mp, _, _ = cpmsim.dynamics_terms(m, q + h * qd, qd)
    Mm, _, _ = cpmsim.dynamics_terms(m, q - h * qd, qd)
    dM = (Mp - Mm) / (2 * h)
    x = rng.uniform(-1.0, 1.0, (30, 3))
    Gx = f(x, np.zeros(3)) - rest
    lhs = np.einsum("ni,nij,nj->n", x, dM, x)
    np.testing.assert_allclose(lhs, 2 * np.einsum("ni,ni->n", x, Gx), rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(cpmsim.regressor(m, q[3], qd[3], a[3], qr_d=v[3]),
                                  cpmsim.regressor(m, q, qd, a, qr_d=v)[3])

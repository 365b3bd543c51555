"""Model objects: defaults from the dissertation, broadcasting, consistency."""

import math

import numpy as np
import pytest

import pmctl

NOMINAL = [179.2, 1.39, 5.71, 0.0307, 1.01, 0.00691, 0.6, -0.000803]


def test_muscle():
    m = pmctl.Muscle()
    np.testing.assert_array_equal(m.coefficients, NOMINAL)
    assert pmctl.Muscle.names()[0] == "f0" and len(pmctl.Muscle.names()) == 8
    phi = m.force(300.0, 0.01, 0.1)
    assert isinstance(phi, float)
    assert phi == pytest.approx(596.2 - 14.92 * 0.01 - (1.01 + 2.073) * 0.1, rel=1e-12)
    assert m.force(300.0, 0.0, 0.1, inflating=False) == pytest.approx(596.2 - (0.6 - 0.2409) * 0.1, rel=1e-12)
    p = np.linspace(200, 600, 5)
    x = np.array([[0.0], [0.01]])
    out = m.force(p, x, 0.0)
    assert out.shape == (2, 5)
    np.testing.assert_allclose(out[1], [m.force(pi, 0.01, 0.0) for pi in p], rtol=1e-15)
    h = 1e-3
    fd = (m.force(300 + h, 0.02, -0.3) - m.force(300 - h, 0.02, -0.3)) / (2 * h)
    assert fd == pytest.approx(m.force_per_kpa(0.02, -0.3), rel=1e-9)
    e = pmctl.Muscle("table3-elbow").coefficients
    assert e[0] == 258.0
    assert np.array_equal(pmctl.Muscle(list(e)).coefficients, e)
    assert np.array_equal(pmctl.Muscle(pmctl.Muscle("table3-shoulder")).coefficients[:1], [153.0])


def test_hanging_mass():
    h = pmctl.HangingMass()
    assert (h.mass, h.gravity) == (91.6, 9.8)
    assert h.equilibrium_offset == pytest.approx((179.2 - 91.6 * 9.8) / 5.71)
    a, b = h.linearize()
    assert a.shape == (2, 2) and b.shape == (2,)
    assert a[0, 1] == 1.0 and a[1, 0] == pytest.approx(-5.71 / 91.6)
    ev = h.closed_loop_eigenvalues()
    assert ev.dtype == np.complex128 and ev.shape == (2,)
    assert ev[0].real == pytest.approx(-0.0004, abs=5e-5)
    assert abs(ev[1].imag) == pytest.approx(0.0706, abs=5e-4)
    bound = h.max_stable_mass()
    assert bound == pytest.approx(100.2, abs=0.1)
    lighter = pmctl.HangingMass(mass=bound - 0.05).closed_loop_eigenvalues()
    heavier = pmctl.HangingMass(mass=bound + 0.05).closed_loop_eigenvalues()
    assert np.all(lighter.real < 0) and not np.all(heavier.real < 0)
    x0 = h.equilibrium_offset
    assert abs(h.acceleration(x0, 0.0, 0.0)) < 1e-9
    assert h.acceleration(np.full(3, x0), 0.0, 0.0).shape == (3,)


def test_one_joint_limb():
    limb = pmctl.OneJointLimb()
    assert limb.mass == 14.6 and limb.pressure_limits == (206.8, 620.5) and limb.nominal_pressure == 344.7
    assert limb.inertia == pytest.approx(14.6 * 0.46**2)
    theta = np.linspace(0.3, 2.8, 7)
    f, b = limb.affine(theta, 0.1)
    assert f.shape == b.shape == (7,)
    dp = 20.0
    np.testing.assert_allclose(limb.qdd(theta, 0.1, dp), f + b * dp, rtol=1e-10, atol=1e-12)
    fs, bs = limb.affine(1.0, 0.0)
    assert isinstance(fs, float) and isinstance(bs, float)
    fd, _ = limb.affine(1.0, 0.3, status=["inflating", "deflating"])
    fi, _ = limb.affine(1.0, 0.3, status=[True, True])
    assert fd != fi
    # Clamping: a huge Δp saturates both muscles.
    assert limb.qdd(1.0, 0.0, 1e4) == limb.qdd(1.0, 0.0, 1e5)
    inf = pmctl.OneJointLimb(pressure_limits=(0.0, math.inf))
    assert inf.pressure_limits == (0.0, math.inf)


def test_arm2():
    arm = pmctl.Arm2()
    np.testing.assert_array_equal(arm.nominal_pressures, [310.3, 449.6, 310.5, 310.3])
    np.testing.assert_array_equal(arm.pressure_limits, [206.8, 620.5])
    np.testing.assert_array_equal(arm.link_lengths, [0.46, 0.46])
    assert arm.coefficients.shape == (4, 8)
    t3 = pmctl.Arm2.table3()
    assert t3.coefficients[0, 0] == 153.0 and t3.coefficients[3, 0] == 258.0
    assert np.array_equal(pmctl.Arm2(shoulder="table3-shoulder", elbow="table3-elbow").coefficients, t3.coefficients)
    assert np.array_equal(pmctl.Arm2.nominal().coefficients, arm.coefficients)
    q, qd = np.array([-0.5, 1.4]), np.array([0.3, -0.6])
    st = [True, False, False, True]
    a, g = t3.affine(q, qd, status=st)
    assert a.shape == (2,) and g.shape == (2, 2)
    dp = np.array([40.0, -25.0])
    np.testing.assert_allclose(a + g @ dp, t3.qdd(q, qd, dp, status=st), rtol=1e-9)
    assert t3.forward_dynamics(q, qd, [0.0, 0.0]).shape == (2,)
    p = arm.forward_kinematics(q)
    np.testing.assert_allclose(arm.inverse_kinematics(p), q, atol=1e-12)
    j = arm.jacobian(q)
    eps = 1e-6
    col = (arm.forward_kinematics(q + [eps, 0]) - arm.forward_kinematics(q - [eps, 0])) / (2 * eps)
    np.testing.assert_allclose(j[:, 0], col, rtol=1e-7)
    rest = t3.rest_pose()
    assert set(rest) == {"position", "on_stop", "residual_torque"}
    assert rest["on_stop"] == (True, True)
    eq = t3.equilibrium()
    assert eq is not None and abs(eq[0] + eq[1] - math.pi / 2) < 0.05
    assert pmctl.Arm2().equilibrium() is None


def test_fuzzy_bandwidth():
    e = np.array([-0.02, -0.0075, 0.0, 0.0075, 0.02])
    lam, mu = pmctl.fuzzy_bandwidth(e)
    assert lam.shape == (5,) and mu.shape == (5, 3)
    np.testing.assert_allclose(lam, [25.0, 15.0, 5.0, 15.0, 25.0])
    np.testing.assert_allclose(mu[1], [0.5, 0.5, 0.0])
    np.testing.assert_allclose(mu[2], [0.0, 1.0, 0.0])
    lam2, _ = pmctl.fuzzy_bandwidth(0.0075, breakpoints=(-0.02, -0.01, 0.005, 0.01), bandwidths=(30, 10, 20))
    assert lam2.shape == (1,)
    np.testing.assert_allclose(lam2, [15.0])
    lam3, mu3 = pmctl.fuzzy_bandwidth([math.nan])
    assert lam3[0] == 25.0 and np.all(mu3 == 0)

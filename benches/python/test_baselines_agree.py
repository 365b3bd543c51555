"""The NumPy and Numba baselines compute the same closed loop (1 s = 100 periods)."""

import os
import sys

import pytest

np = pytest.importorskip("numpy")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import closed_loop_numpy  # noqa: E402

N_PERIODS = 100  # 1 s


@pytest.mark.parametrize("initial_prev_nominal", [False, True])
def test_numpy_and_numba_trajectories_agree(initial_prev_nominal):
    pytest.importorskip("numba")
    import closed_loop_numba

    a = closed_loop_numpy.simulate(n_periods=N_PERIODS, initial_prev_nominal=initial_prev_nominal)
    b = closed_loop_numba.simulate(n_periods=N_PERIODS, initial_prev_nominal=initial_prev_nominal)
    np.testing.assert_array_equal(a["t"], b["t"])
    np.testing.assert_allclose(a["theta"], b["theta"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a["theta_ref"], b["theta_ref"], rtol=0, atol=1e-9)
    # dP is in kPa (values up to ~1e2): same relative accuracy
    np.testing.assert_allclose(a["dP"], b["dP"], rtol=0, atol=1e-7)


def test_first_rows_are_stable():
    """Pins the first recorded rows so other implementations can be checked against them."""
    r = closed_loop_numpy.simulate(n_periods=3)
    expected = np.array(
        [
            [0.00, -0.7853981633974483, 1.5707963267948966, 108.3464875075216, 60.36412658369289],
            [0.01, -0.7870379516843652, 1.57313340386384, 60.30211852695494, 92.22303621331915],
            [0.02, -0.7916811635442544, 1.5806179319624136, 19.956848663343244, 117.87288145142423],
        ]
    )
    got = np.column_stack([r["t"], r["theta"], r["dP"]])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_errors_bounded_and_joints_inside_limits():
    r = closed_loop_numpy.simulate(n_periods=500)
    err = closed_loop_numpy.max_errors(r)
    assert np.all(np.isfinite(r["theta"]))
    assert np.all(err < 0.2)  # [LQ04]: within Phi/lambda = 0.2 rad after transients
    assert np.all(r["theta"][:, 0] >= -np.pi / 2) and np.all(r["theta"][:, 0] <= np.pi / 2)
    assert np.all(r["theta"][:, 1] >= 0.0) and np.all(r["theta"][:, 1] <= np.pi)

"""Bad input raises `pmctl.PmctlError` naming the parameter, and never crashes."""

import math

import numpy as np
import pytest

import pmctl
from pmctl import PmctlError

from conftest import toml_loads


def raises(match):
    return pytest.raises(PmctlError, match=match)


def test_unknown_scenario_lists_the_builtins():
    with raises("unknown scenario `ch9`.*ch7-circle"):
        pmctl.simulate("ch9")
    with raises("unknown scenario"):
        pmctl.scenario_toml("nope")


def test_messages_quoting_control_characters_stay_one_line():
    # What the user wrote is quoted with its control characters escaped.
    for call in [
        lambda: pmctl.simulate("ch7\ncircle"),
        lambda: pmctl.simulate("ch7-circle", controller="sm\nc"),
        lambda: pmctl.simulate("ch7-circle", **{"bo\ngus": 1}),
        lambda: pmctl.simulate("ch7-circle", faults=[{"kind": "s\nsor-dropout", "start": 0.5, "end": 0.8}]),
    ]:
        with pytest.raises(PmctlError) as info:
            call()
        message = str(info.value)
        assert "\n" not in message and "\\n" in message, message


def test_unknown_and_ambiguous_keys():
    with raises("unknown parameter `bogus`"):
        pmctl.simulate("ch7-circle", bogus=1)
    # The fuzzy rule bases are an array of tables: not addressable by name.
    with raises("unknown parameter `breakpoints`"):
        pmctl.simulate("ch7-circle", breakpoints=[-1, 0, 0, 1])


@pytest.mark.parametrize(
    "name,key,value,named",
    [
        ("ch8-circle", "k", -1.0, "k"),
        ("ch7-circle", "boundary_layer", -0.5, "boundary_layer"),
        ("ch7-circle", "dt", 0.0, "dt"),
        ("ch6-sines", "lambda_", -10.0, "lambda"),
        ("ch6-sines", "mass", float("nan"), "mass"),
        ("ch8-circle", "lambda1", [1.0, -1.0], "lambda1"),
        ("ch7-circle", "duration", -1.0, "duration"),
        ("ch7-circle", "substeps", 0, "substeps"),
        ("ch7-circle", "duration", "long", "duration"),
        ("ch8-circle", "lambda1", [1.0, 2.0, 3.0], "lambda1"),
    ],
)
def test_bad_values_name_the_key(name, key, value, named):
    with pytest.raises(PmctlError) as e:
        pmctl.simulate(name, **{key: value})
    assert named in str(e.value)
    assert isinstance(e.value, ValueError)


def test_bad_arguments():
    with raises("precision"):
        pmctl.simulate("ch7-circle", precision="f16")
    with raises("unknown controller `lqr`"):
        pmctl.simulate("ch7-circle", controller="lqr")
    with raises("controller `state-feedback` does not drive the one-joint limb; it accepts: smc, pid"):
        pmctl.simulate("ch6-sines", controller="state-feedback")
    with raises("noise_dbw"):
        pmctl.simulate("ch8-circle", noise_dbw=float("nan"))
    with raises("seed"):
        pmctl.simulate("ch8-circle", seed=-1)
    with raises("scenario must be"):
        pmctl.simulate(42)
    with raises("cannot read scenario file"):
        pmctl.simulate("/nonexistent/file.toml")


def test_bad_dict_scenarios():
    with raises("bad scenario"):
        pmctl.simulate({"plant": {"arm3": {}}})
    import copy

    d = toml_loads(pmctl.scenario_toml("ch7-circle"))
    bad = copy.deepcopy(d)
    bad["sim"]["bogus_key"] = 1
    with raises("bogus_key"):
        pmctl.simulate(bad)
    bad = copy.deepcopy(d)
    bad["sim"]["dt"] = -0.01
    with raises("dt"):
        pmctl.simulate(bad)
    bad = copy.deepcopy(d)
    bad["sim"]["dt"] = object()
    with raises("sim.dt"):
        pmctl.simulate(bad)
    bad = copy.deepcopy(d)
    bad["name"] = "x" * 100
    with raises("bad scenario"):
        pmctl.simulate(bad)


def test_bad_toml_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(pmctl.scenario_toml("ch7-circle").replace("dt = 0.01", "dt = -0.01"))
    with raises("dt"):
        pmctl.simulate(p)
    p.write_text("this is [not toml")
    with raises("bad.toml"):
        pmctl.simulate(p)


def test_sweep_arguments():
    with raises("spread"):
        pmctl.sweep("ch7-circle", 3, spread=1.5)
    with raises("spread"):
        pmctl.sweep("ch7-circle", 3, spread=float("nan"))
    with raises("`n`"):
        pmctl.sweep("ch7-circle", 0)
    with raises("unknown parameter"):
        pmctl.sweep("ch7-circle", 3, bogus=2)


def test_model_shapes_and_nan():
    arm = pmctl.Arm2()
    with raises(r"theta must have shape \(2,\), got \(3,\)"):
        arm.forward_kinematics([0.1, 0.2, 0.3])
    with raises(r"dtheta must have shape \(2,\)"):
        arm.qdd([0.1, 0.2], [[0.0, 0.0]], [0.0, 0.0])
    with raises("theta must be finite"):
        arm.affine([math.nan, 0.2], [0.0, 0.0])
    with raises("must be numeric"):
        arm.jacobian("ab")
    with raises("must be numeric"):
        arm.jacobian([object(), 1])
    with raises("status"):
        arm.qdd([0.1, 0.2], [0.0, 0.0], [0.0, 0.0], status=[True, False])
    with raises("outside the reachable workspace"):
        arm.inverse_kinematics([1.0, 0.0])
    muscle = pmctl.Muscle()
    with raises("pressure must be finite"):
        muscle.force(np.array([300.0, np.nan]), 0.0, 0.0)
    with raises("cannot be broadcast"):
        muscle.force(np.ones(3), np.ones(2), 0.0)
    with raises("x must be finite"):
        pmctl.HangingMass().acceleration(math.inf, 0.0, 300.0)
    with raises("dp must be finite"):
        pmctl.OneJointLimb().qdd(0.5, 0.0, [0.0, math.nan])


def test_model_parameters():
    with raises("f1"):
        pmctl.Muscle([179.2, -1.0, 5.71, 0.0307, 1.01, 0.00691, 0.6, -0.000803])
    with raises("k1"):
        pmctl.Muscle([179.2, 1.39, 5.71, math.nan, 1.01, 0.00691, 0.6, -0.000803])
    with raises(r"coefficients must have shape \(8,\)"):
        pmctl.Muscle([1.0, 2.0])
    with raises("unknown coefficient set"):
        pmctl.Muscle("table4")
    with raises("mass"):
        pmctl.HangingMass(mass=-1.0)
    with raises("pressure_limits"):
        pmctl.OneJointLimb(pressure_limits=(600.0, 200.0))
    with raises("pressure_limits"):
        pmctl.Arm2(pressure_limits=[1.0, 2.0, 3.0])
    with raises("nominal_agonist"):
        pmctl.Arm2(nominal_pressures=[-1, 300, 300, 300])
    with raises("c"):
        pmctl.HangingMass().closed_loop_eigenvalues(c=math.nan)


def test_controller_parameters():
    with raises(r"k\[0\]"):
        pmctl.SmcController(k=-1.0)
    with raises(r"lambda\[1\]"):
        pmctl.SmcController(lambda_=(5.0, 0.0))
    with raises("lambda1"):
        pmctl.IsmcController(lambda1=-3.0)
    with raises("anti_windup"):
        pmctl.IsmcController(anti_windup="sometimes")
    with raises(r"k2\[1\]"):
        pmctl.StaController(k2=(5.0, -1.0))
    with raises("allocation"):
        pmctl.StaController(allocation="clever")
    with raises("bandwidths"):
        pmctl.FsmcController(bandwidths=(25.0, -5.0, 25.0))
    with raises("membership"):
        pmctl.FsmcController(breakpoints=(0.01, 0.005, -0.005, -0.01))
    with raises("boundary_layer"):
        pmctl.Smc1Controller(boundary_layer=0.0)
    with raises("kp"):
        pmctl.PidController(kp=-1.0)
    with raises("dt"):
        pmctl.StateFeedbackController(dt=0.0)
    with raises("bad params"):
        pmctl.SmcController(params={"bandwidth": {"constant": {"lambda": [5, 5]}}})
    with raises("bad params"):
        pmctl.IsmcController(params={"nonsense": 1})
    with raises("params"):
        pmctl.IsmcController(params=[1, 2])
    c = pmctl.SmcController()
    with raises(r"theta_ref must have shape \(2,\)"):
        c.step([0.0, 1.0], [0.0, 0.0], [0.0], [0.0, 0.0], [0.0, 0.0])
    with raises("bandwidths"):
        pmctl.fuzzy_bandwidth([0.0], bandwidths=(0, 5, 25))
    with raises("1-D"):
        pmctl.fuzzy_bandwidth(np.zeros((2, 2)))


def test_error_messages_are_not_crashes():
    # Huge, odd and hostile inputs: errors, never an interpreter crash.
    for bad in [10**30, -(10**30), math.inf, "x", None, [None], {"a": 1}]:
        with pytest.raises(PmctlError):
            pmctl.simulate("ch7-circle", duration=bad)
    with raises("integer out of range"):
        pmctl.simulate("ch7-circle", substeps=2**70)
    # Runs that cannot finish, and records that cannot fit, are refused, not attempted.
    with raises("1.000e14 control periods; at most 1e9"):
        pmctl.simulate("ch7-circle", duration=1e12)
    with raises("control periods; at most 1e9"):
        pmctl.simulate("ch5-hanging-mass", dt=1e-300)
    with raises("periods would need"):
        pmctl.simulate("ch7-circle", duration=5e6)

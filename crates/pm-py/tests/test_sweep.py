"""`pmctl.sweep`: determinism, independence of chunking, the worst case."""

import numpy as np
import pytest

import pmctl
import pmctl._api as api

from conftest import toml_loads


def same_metrics(a, b):
    assert set(a.metrics) == set(b.metrics)
    for k in a.metrics:
        assert np.array_equal(a.metrics[k], b.metrics[k], equal_nan=a.metrics[k].dtype.kind == "f"), k
    assert np.array_equal(a.coefficients, b.coefficients)


def test_shapes():
    s = pmctl.sweep("ch7-circle", 12, spread=0.3, seed=5, duration=0.5, transient=0.2)
    assert (s.n, s.spread, s.seed, s.scenario, s.controller) == (12, 0.3, 5, "ch7-circle", "fsmc")
    assert s.metrics["max_error"].shape == (12, 2)
    assert s.metrics["time_at_pressure_limit"].shape == (12,)
    assert s.metrics["periods"].dtype == np.int64 and np.all(s.metrics["periods"] == 50)
    assert s.metrics["diverged"].dtype == np.bool_
    assert s.coefficients.shape == (12, 2, 8)
    assert s.worst_coefficients.shape == (2, 8)
    nominal = pmctl.Muscle().coefficients
    ratio = s.coefficients / nominal
    assert np.all(ratio >= 0.7 - 1e-12) and np.all(ratio <= 1.3 + 1e-12)
    assert not s.metrics["diverged"].any() and np.isfinite(s.metrics["max_error"]).all()
    assert s.worst_index == int(np.argmax(s.metrics["max_error"].sum(axis=1)))
    assert s.metrics["window_periods"].tolist() == [30] * 12
    assert s.worst_metrics["max_error"] == s.metrics["max_error"][s.worst_index].tolist()
    assert isinstance(s.worst_metrics["periods"], int)
    assert "worst run" in repr(s)
    one = pmctl.sweep("ch6-sines", 3, duration=0.5, transient=0.2)
    assert one.coefficients.shape == (3, 1, 8) and one.metrics["max_error"].shape == (3, 1)


def test_same_seed_same_metrics_and_seed_matters():
    a = pmctl.sweep("ch7-circle", 16, seed=3, duration=0.5, transient=0.2)
    b = pmctl.sweep("ch7-circle", 16, seed=3, duration=0.5, transient=0.2)
    same_metrics(a, b)
    c = pmctl.sweep("ch7-circle", 16, seed=4, duration=0.5)
    assert not np.array_equal(a.coefficients, c.coefficients)


def test_independent_of_chunking(monkeypatch):
    whole = pmctl.sweep("ch8-circle", 40, seed=9, duration=0.3, transient=0.1, progress=False)
    monkeypatch.setattr(api, "CHUNK", 7)
    chunked = pmctl.sweep("ch8-circle", 40, seed=9, duration=0.3, transient=0.1, progress=True)
    same_metrics(whole, chunked)
    assert whole.worst_index == chunked.worst_index
    # A prefix of a longer sweep is the shorter sweep.
    prefix = pmctl.sweep("ch8-circle", 25, seed=9, duration=0.3, transient=0.1)
    for k in prefix.metrics:
        assert np.array_equal(prefix.metrics[k], whole.metrics[k][:25]), k


def test_progress_goes_to_stderr(capsys, monkeypatch):
    monkeypatch.setattr(api, "CHUNK", 4)
    pmctl.sweep("ch7-circle", 10, duration=0.1, progress=True)
    err = capsys.readouterr().err
    assert "10/10 runs" in err
    pmctl.sweep("ch7-circle", 10, duration=0.1, progress=False)
    assert capsys.readouterr().err == ""
    pmctl.sweep("ch7-circle", 10, duration=0.1)  # small n: no bar by default
    assert capsys.readouterr().err == ""


def test_worst_scenario_reproduces_the_worst_run(tmp_path):
    s = pmctl.sweep("ch7-circle", 20, spread=0.5, seed=1, duration=1.5)
    d = toml_loads(s.worst_scenario_toml)
    r = pmctl.simulate(d)
    assert r.metrics["max_error"] == s.worst_metrics["max_error"]
    p = tmp_path / "worst.toml"
    p.write_text(s.worst_scenario_toml)
    assert pmctl.simulate(p).metrics == r.metrics
    # With noise and a non-default scenario seed, seed=None keeps the file's sim.seed.
    noisy = pmctl.sweep("ch8-circle", 6, seed=2, duration=1.5, **{"sim.seed": 11})
    w = pmctl.simulate(toml_loads(noisy.worst_scenario_toml), seed=None)
    assert w.metrics["max_error"] == noisy.worst_metrics["max_error"]
    assert d["plant"]["arm2"]["shoulder"]["custom"]["coefficients"] == s.worst_coefficients[0].tolist()


def test_noise_seeds_run_every_draw_under_several_perturbations(tmp_path):
    s = pmctl.sweep("ch8-circle", 3, noise_seeds=2, seed=5, controller="sta", duration=1.5)
    assert s.n == 3 and s.noise_seeds == 2
    assert s.metrics["max_error"].shape == (6, 2)
    assert s.draws.tolist() == [0, 0, 1, 1, 2, 2] and s.noise_seed.tolist() == [0, 1, 0, 1, 0, 1]
    # Run 3 is draw 1 under sim.seed 1: its scenario reproduces it, and the seed matters.
    one = pmctl.sweep("ch8-circle", 3, seed=5, controller="sta", duration=1.5)
    assert np.array_equal(one.metrics["max_error"], s.metrics["max_error"][0::2])
    assert not np.array_equal(s.metrics["max_error"][0::2], s.metrics["max_error"][1::2])
    w = pmctl.simulate(toml_loads(s.worst_scenario_toml), seed=None)
    assert w.metrics["max_error"] == s.metrics["max_error"][s.worst_index].tolist()
    with pytest.raises(pmctl.PmctlError, match="noise_seeds"):
        pmctl.sweep("ch8-circle", 3, noise_seeds=0)


def test_controller_and_noise_options():
    s = pmctl.sweep("ch7-circle", 4, controller="ismc", noise_dbw=10.0, duration=0.3)
    assert s.controller == "ismc"
    t = pmctl.sweep("ch7-circle", 4, controller="ismc", duration=0.3)
    assert not np.array_equal(s.metrics["max_error_total"], t.metrics["max_error_total"])


def test_smc_sweep_in_lanes_reproduces_every_run_one_at_a_time():
    # ch7-circle with the SMC runs in SIMD lanes (pm_sim::lanes): each run's metrics are the
    # ones `simulate` gives for that run's scenario alone, to the bit, in f64 and in f32.
    for precision in ("f64", "f32"):
        s = pmctl.sweep("ch7-circle", 9, spread=0.6, seed=4, controller="smc", duration=2.0,
                        precision=precision)
        assert s.precision == precision
        sc = pmctl._pmctl.LoadedScenario.load("ch7-circle", "smc", None, None, {"duration": 2.0})
        for i in (0, 4, 8):
            alone = pmctl.simulate(toml_loads(sc.drawn(0.6, 4, i, 1).to_toml()), seed=None, precision=precision)
            for k, v in alone.metrics.items():
                assert np.array_equal(np.asarray(v), s.metrics[k][i], equal_nan=True), (precision, i, k)


def test_f32_sweeps_are_close_to_f64_and_not_the_same():
    kw = dict(spread=0.5, seed=2, controller="smc", duration=3.0)
    a, b = pmctl.sweep("ch7-circle", 32, **kw), pmctl.sweep("ch7-circle", 32, precision="f32", **kw)
    assert np.array_equal(a.coefficients, b.coefficients)
    ea, eb = a.metrics["max_error"], b.metrics["max_error"]
    assert not np.array_equal(ea, eb), "an f32 sweep must run in f32"
    # Single precision moves the tracking errors (~0.05 rad) by far less than a percent.
    assert np.max(np.abs(ea - eb) / ea) < 1e-2
    with pytest.raises(pmctl.PmctlError, match="precision"):
        pmctl.sweep("ch7-circle", 4, precision="f16")
    with pytest.raises(pmctl.PmctlError, match="precision"):
        pmctl.sweep("ch8-circle", 4, params={"k": [10.0, 20.0]}, precision="f32")

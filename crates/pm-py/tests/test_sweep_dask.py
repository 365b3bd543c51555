"""Sweeps on a Dask LocalCluster of two worker processes on the loopback interface: the same
bits as the local sweep, also when a worker is killed mid-sweep; pickled scenarios."""

import os
import pickle
import signal
import threading
import time

import numpy as np
import pytest

import pmctl

if os.environ.get("CI") == "true":  # CI installs the dask extra: run, never skip
    import dask.distributed as dd
else:
    dd = pytest.importorskip("dask.distributed")

SHORT = dict(duration=0.5, transient=0.2)


def same(a, b):
    assert a.n == b.n and set(a.metrics) == set(b.metrics)
    for k in a.metrics:
        assert a.metrics[k].dtype == b.metrics[k].dtype, k
        assert np.array_equal(a.metrics[k], b.metrics[k], equal_nan=a.metrics[k].dtype.kind == "f"), k
    assert np.array_equal(a.coefficients, b.coefficients)
    assert np.array_equal(a.ranking, b.ranking)
    assert a.worst_index == b.worst_index and a.worst_scenario_toml == b.worst_scenario_toml
    for k in a.params:
        assert np.array_equal(a.params[k], b.params[k]), k
    assert np.array_equal(a.draws, b.draws) and np.array_equal(a.noise_seed, b.noise_seed)


@pytest.fixture(scope="module")
def cluster():
    with dd.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                         dashboard_address=None) as cl, dd.Client(cl) as client:
        yield cl, client


def test_loaded_scenario_pickles_as_its_toml():
    sc = pmctl._pmctl.LoadedScenario.load("ch8-circle", "smc", 10.0, 3, {"duration": 1.5})
    back = pickle.loads(pickle.dumps(sc))
    assert back.to_toml() == sc.to_toml() and back.controller == "smc"
    m = back.run()["metrics"]
    assert np.isfinite(m["max_error"]).all() and m == sc.run()["metrics"]


def test_dask_sweep_equals_the_local_sweep(cluster):
    _, client = cluster
    local = pmctl.sweep("ch7-circle", 45, spread=0.4, seed=3, **SHORT)
    remote = pmctl.sweep("ch7-circle", 45, spread=0.4, seed=3, client=client, chunk=8, **SHORT)
    same(local, remote)
    params = {"k": pmctl.Uniform(20, 80), "noise_dbw": [0.0, 10.0, 20.0]}
    local = pmctl.sweep("ch8-circle", 20, params=params, design="lhs", seed=5, **SHORT)
    remote = pmctl.sweep("ch8-circle", 20, params=params, design="lhs", seed=5, client=client, chunk=3, **SHORT)
    same(local, remote)


def test_dask_sweep_under_several_noise_seeds_equals_the_local_one(cluster):
    _, client = cluster
    kw = dict(spread=0.3, seed=2, noise_seeds=3, noise_dbw=10.0, **SHORT)
    local = pmctl.sweep("ch7-circle", 7, **kw)
    remote = pmctl.sweep("ch7-circle", 7, client=client, chunk=4, **kw)  # chunks cut across draws
    same(local, remote)
    assert local.n == 7 and len(local.ranking) == 21
    assert local.draws.tolist() == [i // 3 for i in range(21)]
    assert local.noise_seed.tolist() == [i % 3 for i in range(21)]


def test_dask_progress_is_dasks_own_bar(cluster, capsys):
    _, client = cluster
    pmctl.sweep("ch7-circle", 8, client=client, chunk=2, progress=True, duration=0.2, transient=0.1)
    out = capsys.readouterr().out
    assert "% Completed" in out  # distributed's TextProgressBar


def test_a_chunk_error_reaches_the_client(cluster):
    _, client = cluster
    sc = pmctl._pmctl.LoadedScenario.load("ch7-circle", None, None, None, {"duration": 0.2})
    f = client.submit(pmctl._sweeps.run_chunk, sc, None, 0, 0, 2, ["transient"], np.array([[0.0], [-1.0]]), 1)
    with pytest.raises(pmctl.PmctlError, match="run 1"):
        f.result()


def test_a_worker_killed_mid_sweep_gives_the_same_result(cluster):
    cl, client = cluster
    kw = dict(spread=0.5, seed=11, duration=5.0, transient=1.0)
    n = 600
    local = pmctl.sweep("ch8-circle", n, **kw)
    out = {}

    def run():
        out["remote"] = pmctl.sweep("ch8-circle", n, client=client, chunk=30, **kw)

    t = threading.Thread(target=run)
    t.start()
    victim = None
    deadline = time.monotonic() + 120
    while victim is None and time.monotonic() < deadline and t.is_alive():
        busy = [w for w, keys in client.processing().items() if any("pmctl-sweep" in str(k) for k in keys)]
        if busy:
            victim = busy[0]
        else:
            time.sleep(0.02)
    assert victim is not None, "no worker ever ran a chunk"
    nanny = next(n for n in cl.workers.values() if n.worker_address == victim)
    assert t.is_alive()  # mid-sweep, with chunks assigned to the victim
    os.kill(nanny.process.process.pid, signal.SIGKILL)
    t.join(timeout=300)
    assert not t.is_alive()
    same(local, out["remote"])
    assert victim not in client.scheduler_info()["workers"]  # it did die; its chunks ran elsewhere
    client.wait_for_workers(2, timeout=120)


def test_dask_f32_sweep_equals_the_local_one(cluster):
    _, client = cluster
    kw = dict(spread=0.4, seed=6, controller="smc", precision="f32", **SHORT)
    local = pmctl.sweep("ch7-circle", 19, **kw)
    remote = pmctl.sweep("ch7-circle", 19, client=client, chunk=5, **kw)
    same(local, remote)
    assert local.precision == remote.precision == "f32"

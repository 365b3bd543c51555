"""``pmctl sweep`` with parameter designs, Parquet output and a Dask scheduler."""

import json
import os

import pytest

from test_cli import assert_user_error, backend, run  # noqa: F401 - the fixture

pq = pytest.importorskip("pyarrow.parquet") if os.environ.get("CI") != "true" else __import__("pyarrow.parquet").parquet


def test_parameter_sweep(backend, tmp_path):  # noqa: F811
    js, par = tmp_path / "s.json", tmp_path / "s.parquet"
    proc = run(backend, "sweep", "ch6-sines", "--n", "6", "--param", "mass=10:20", "--param", "noise_dbw=0,20",
               "--design", "lhs", "--set", "duration=2", "--json", js, "--parquet", par)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "design lhs over mass, noise_dbw" in out and "influence on the ranking" in out
    assert "worst run's parameters: mass = " in out
    payload = json.loads(js.read_text())
    assert payload["design"] == "lhs" and len(payload["params"]["mass"]) == 6
    assert set(payload["influence"]) == {"mass", "noise_dbw"}
    t = pq.read_table(par)
    assert t.num_rows == 6 and t.column("mass").to_pylist() == payload["params"]["mass"]


def test_grid_needs_no_n(backend):  # noqa: F811
    proc = run(backend, "sweep", "ch7-circle", "--param", "k=30:60:3", "--design", "grid", "--set", "duration=0.5")
    assert proc.returncode == 0, proc.stderr
    assert "n 3" in proc.stdout


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["--n", "2", "--param", "k"], "KEY=LOW:HIGH"),
        (["--n", "2", "--param", "k=a:b"], "numbers"),
        (["--n", "2", "--design", "lhs"], "--param"),
        (["--param", "k=1:2"], "--n"),
        (["--n", "2", "--param", "bogus=1:2"], "bogus"),
        (["--n", "2", "--scheduler", "local:x"], "local:N"),
        (["--n", "2", "--chunk", "0"], "--chunk"),
        (["--n", "2", "--param", "k=1:2", "--precision", "f32"], "--precision"),
    ],
)
def test_sweep_user_errors(backend, args, fragment):  # noqa: F811
    assert_user_error(run(backend, "sweep", "ch7-circle", *args), fragment)


def test_single_precision_sweep(backend):  # noqa: F811
    base = ["sweep", "ch7-circle", "--controller", "smc", "--n", "4", "--seed", "3", "--set", "duration=0.5"]
    single, double = run(backend, *base, "--precision", "f32"), run(backend, *base)
    assert single.returncode == 0 and double.returncode == 0, single.stderr
    assert ", in f32" in single.stdout and ", in f32" not in double.stdout


def test_local_scheduler(backend):  # noqa: F811
    pytest.importorskip("dask.distributed") if os.environ.get("CI") != "true" else None
    base = ["sweep", "ch7-circle", "--n", "6", "--seed", "2", "--set", "duration=0.5"]
    local = run(backend, *base)
    remote = run(backend, *base, "--scheduler", "local:2", "--chunk", "2", timeout=300)
    assert local.returncode == 0 and remote.returncode == 0, remote.stderr
    assert local.stdout == remote.stdout  # the same numbers, printed the same

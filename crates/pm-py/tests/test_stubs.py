"""The `_pmctl.pyi` stub matches the extension module (mypy's stubtest)."""

import os
import subprocess
import sys

import pytest

pytest.importorskip("mypy")


def test_stubtest(tmp_path):
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "pmctl._pmctl"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    assert out.returncode == 0, out.stdout + out.stderr

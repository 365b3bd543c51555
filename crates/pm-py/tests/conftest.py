"""Shared fixtures; plots (when matplotlib is installed) render off-screen."""

import pathlib

import pytest

try:
    import matplotlib

    matplotlib.use("Agg")
except ImportError:  # matplotlib is the optional `plot` extra
    pass

import pmctl

#: Short runs keep the suite fast; long enough for a few hundred periods.
SHORT = {
    "ch5-hanging-mass": 2.0,
    "ch6-sines": 1.0,
    "ch6-sines-heavy": 1.0,
    "ch6-square": 1.0,
    "ch7-vertical-line": 0.5,
    "ch7-spline": 0.5,
    "ch7-circle": 0.5,
    "ch8-spline": 0.5,
    "ch8-sloping-line": 0.5,
    "ch8-circle": 0.5,
}

ARMS = [n for n in SHORT if n.startswith(("ch7", "ch8"))]

CRATE = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(params=list(SHORT))
def builtin(request):
    return request.param


def toml_loads(text):
    """Parses TOML with tomllib (3.11+) or tomli; skips the test without either."""
    try:
        import tomllib
    except ImportError:
        tomllib = pytest.importorskip("tomli")
    return tomllib.loads(text)


def short(name, **kw):
    return pmctl.simulate(name, duration=SHORT[name], **kw)

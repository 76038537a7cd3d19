"""Shared helpers: parameter vectors built by name, independent of the scenario module."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

from cableswing.core.model import load_model

# property tests: a few hundred examples in `make test`; `make fuzz` passes --hypothesis-profile=fuzz
_QUIET = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture]
settings.register_profile("ci", max_examples=200, deadline=None, suppress_health_check=_QUIET)
settings.register_profile("fuzz", max_examples=3000, deadline=None, suppress_health_check=_QUIET)
settings.load_profile("ci")


@pytest.fixture(scope="session", autouse=True)
def measured_references(tmp_path_factory):
    """The converged references the tests measure, kept for the session (shared between tests, and with the
    command lines they start) and never the user's cache, which a test must not read stale or fill."""
    folder = tmp_path_factory.mktemp("references")
    old = os.environ.get("CABLESWING_REFERENCES")
    os.environ["CABLESWING_REFERENCES"] = str(folder)
    yield folder
    if old is None:
        os.environ.pop("CABLESWING_REFERENCES", None)
    else:
        os.environ["CABLESWING_REFERENCES"] = old


PAPER = {
    "g": 10.0,
    "m_c": 1.2e4,
    "I_xx": 1.48e5,
    "I_yy": 1.48e5,
    "I_zz": 0.08e5,
    "I_xy": 0.0,
    "I_xz": 0.0,
    "I_yz": 0.0,
    "rho": 0.9753,
    "L": 7.19,
    "E": 1.2e11,
    "A": 2.01e-4,
    "eta": 0.0,
}
PAPER_SHEAVES = ([2.0, 4.8, 5.42], [10.0, 10.0, 10.0])


def joints(m: int, radius: float = 2.07) -> np.ndarray:
    """Joints evenly on a circle starting at 45 degrees (the paper's layout for m = 4)."""
    ang = np.pi / 4 + 2 * np.pi * np.arange(m) / m
    return np.column_stack([radius * np.cos(ang), radius * np.sin(ang), np.zeros(m)])


def parameters(model, rng: np.random.Generator | None = None, spread: float = 0.2, **over) -> np.ndarray:
    """The paper's parameters by name for any topology; with rng, each value scaled by U(1 - spread, 1 + spread).

    A cable with fewer than three sheaves keeps the paper's last ones (the exit sheave at 5.42 m).
    """
    vals = dict(PAPER, **over)
    b = joints(model.m)
    out = []
    for name in model.p_names:
        if name in vals:
            out.append(vals[name])
            continue
        stem, i, j = re.fullmatch(r"(.*?)_(\d+)(?:_(\d+))?", name).groups()
        i = int(i) - 1
        if stem.startswith("joint_"):
            out.append(b[i, "xyz".index(stem[-1])])
        elif stem.startswith("sheave_"):
            ns = model.manifest["sheaves"][i]
            table = PAPER_SHEAVES[0 if stem == "sheave_s" else 1][-ns:]
            out.append(table[int(j) - 1])
        else:
            out.append(vals[stem])
    p = np.array(out, float)
    if rng is not None:
        scale = rng.uniform(1 - spread, 1 + spread, p.size)
        # sheave positions scale with their cable's length: they stay ordered and inside it
        names = model.p_names
        for k, nme in enumerate(names):
            if nme.startswith("sheave_s_"):
                scale[k] = scale[names.index("L_" + nme.split("_")[2])]
        p = p * scale
    return p


@pytest.fixture(scope="session")
def models():
    cache = {}

    def get(n=2, basis="paper", constraint="linear", sheaves=(3, 3, 3, 3)):
        key = (n, basis, constraint, tuple(sheaves))
        if key not in cache:
            cache[key] = load_model(n, basis, constraint, tuple(sheaves))
        return cache[key]

    return get


@pytest.fixture(scope="session")
def large_models(request, models):
    """Models beyond the committed n <= 12 (the convergence references need n = 16): from CABLESWING_MODEL_PATH, or
    generated once into pytest's cache folder (about 15 s for n = 16, both bases) and reused after."""
    import os
    import subprocess
    import sys

    from cableswing import CorruptModelError, ModelNotFoundError

    folder = request.config.cache.mkdir("cableswing-models")

    def get(n, basis="paper", constraint="linear"):
        try:
            return models(n, basis, constraint)
        except ModelNotFoundError:
            pass
        try:
            return load_model(n, basis, constraint, root=folder)
        except (ModelNotFoundError, CorruptModelError):  # not there yet, or written by an older generator
            cmd = [
                sys.executable,
                "-m",
                "cableswing.modeling.generate",
                "--n",
                str(n),
                "--basis",
                basis,
                "--constraint",
                constraint,
                "--jobs",
                "1",
                "--out",
                str(folder),
            ]
            subprocess.run(cmd, check=True, capture_output=True, env=dict(os.environ, PYTHONHASHSEED="0"))
            return load_model(n, basis, constraint, root=folder)

    return get


def stop_after(k):
    """A study callback that interrupts (as Ctrl-C) once k runs are done."""

    def callback(counts):
        if counts["done"] >= k:
            raise KeyboardInterrupt

    return callback

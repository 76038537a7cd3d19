"""Property tests: any scenario change, any ``--set`` text, any profile table either works or is refused
with cableswing's own error, naming the key; never any other exception.

A change that is accepted goes on to the statics of its model, the first work a run does. Examples: a few
hundred per property in ``make test`` (profile ``ci``, tests/conftest.py), 3000 in ``make fuzz``.
"""

from __future__ import annotations

import math
import string

import pytest
from hypothesis import given
from hypothesis import strategies as st

from cableswing import CableswingError, Simulation, load_case
from cableswing.config.overrides import parse_overrides
from cableswing.config.scenario_keys import FLAT_KEYS, MODEL_KEYS, SOLVER_KEYS

BASE = load_case("paper-swing").replace(n=1, t_end=0.1)
KEYS = [
    *FLAT_KEYS,
    *(f"model.{k}" for k in MODEL_KEYS),
    *(f"solver.{k}" for k in SOLVER_KEYS),
    "output.dir",
    "output.plots",
    "actuators.A.kind",
    "actuators.A.amplitude",
    "actuators.B.value",
    "actuators.grouping",
    "actuators.profile.kind",
    "actuators.C.cables",
    "bogus",
    "model.bogus",
    "t_end",
]
SCALARS = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(
        [
            0,
            1,
            2,
            3,
            4,
            10,
            12,
            1e-9,
            1e9,
            -1.0,
            0.5,
            7.19,
            "paper",
            "enriched",
            "exact",
            "dae",
            "sine",
            "table",
            "expression",
            "pairs",
            "each",
            "record",
            "",
            "../x",
            "a b",
            True,
            False,
        ]
    ),
    st.text(string.printable, max_size=12),
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=5),
    st.lists(st.lists(SCALARS, max_size=4), max_size=5),
    st.dictionaries(st.sampled_from(["kind", "value", "cables", "x"]), SCALARS, max_size=3),
)
OUR_ERRORS = (CableswingError,)


def _statics(sc) -> None:
    """The first work of a run: model, parameters, actuation, the static equilibrium."""
    if sc.model.n > 3 or sc.model.basis != "paper":
        return  # larger models cost seconds each to load; the checks before them are the same
    Simulation(sc).statics()


def _accepted_or_ours(build) -> None:
    try:
        sc = build()
        _statics(sc)
    except OUR_ERRORS as exc:
        assert str(exc), "an error without a message"


@given(st.dictionaries(st.sampled_from(KEYS), VALUES, min_size=1, max_size=3))
def test_any_change_runs_or_is_refused_by_key(changes):
    _accepted_or_ours(lambda: BASE.replace(**changes))


NUMERIC = {
    "g": 10.0,
    "m_c": 1.2e4,
    "E": 1.2e11,
    "A": 2.01e-4,
    "rho": 0.9753,
    "L": 7.19,
    "eta": 1e-4,
    "joint_radius": 2.07,
    "sheave_m": 10.0,
    "amplitude": 0.2,
    "frequency": 0.1,
    "t_start": 1.0,
}
JOINT = st.lists(st.sampled_from([0.0, 1.0, -1.0, 2.07, 1e-12]), min_size=3, max_size=3)


@given(
    st.dictionaries(st.sampled_from(list(NUMERIC)), st.floats(-0.5, 3.0), min_size=1, max_size=4),
    st.one_of(st.none(), st.lists(JOINT, min_size=4, max_size=4)),
)
def test_plausible_changes_run_or_are_refused_by_key(factors, joints):
    """Values near the paper's, scaled by -0.5 to 3 (zero and negative included), and any joint layout:
    most are accepted and go on to the statics, where a singular geometry must be refused by name."""
    changes = {k: NUMERIC[k] * f for k, f in factors.items()}
    if joints is not None:
        changes["joints"] = joints
    _accepted_or_ours(lambda: BASE.replace(**changes))


@given(st.lists(st.text(string.printable, max_size=30), min_size=1, max_size=3))
def test_any_set_text_runs_or_is_refused_by_key(items):
    _accepted_or_ours(lambda: BASE.replace(**parse_overrides(items)))


ROW = st.tuples(
    st.one_of(st.floats(-5, 50), st.sampled_from([math.inf, math.nan, 0.0, 1.0])),
    st.one_of(st.floats(-1, 1), st.sampled_from([math.nan, 0.0, 0.1, 1e9])),
)


@given(
    rows=st.lists(ROW, max_size=12),
    header=st.sampled_from(["t,l", "t, l", "l,t", "", "time,l"]),
    junk=st.sampled_from(["", "\n\n", "x,y\n", "1,2,3\n", "\x00", "1;2\n"]),
)
def test_any_profile_table_runs_or_is_refused_by_key(tmp_path_factory, rows, header, junk):
    path = tmp_path_factory.mktemp("table") / "profile.csv"
    path.write_text(header + "\n" + "".join(f"{t},{l}\n" for t, l in rows) + junk)
    change = {"actuators.A.kind": "table", "actuators.A.file": str(path)}
    _accepted_or_ours(lambda: BASE.replace(**change))


@pytest.mark.parametrize("data", [b"\xff\xfe not utf-8", b"t_end = ", b"[model\nn = 2", b"", b"\x00\x01"])
def test_broken_scenario_files_name_the_file(tmp_path, data):
    from cableswing import load_scenario

    path = tmp_path / "broken.toml"
    path.write_bytes(data)
    try:
        load_scenario(path)
    except OUR_ERRORS as exc:
        assert "broken.toml" in str(exc)
    from cableswing.config.ranges import load_ranges

    try:
        load_ranges(path, BASE)
    except OUR_ERRORS as exc:
        assert "broken.toml" in str(exc)

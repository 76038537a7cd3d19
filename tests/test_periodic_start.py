"""A run that starts on the steady swing of its actuation (solver.start = "periodic"), and a stop replayed from it."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

import cableswing as cs
from cableswing.config.goals import goal_from_dict
from cableswing.core.pipeline import simulate
from tests.test_optimize import start_goal

PERIOD = 2.0  # s: a 0.5 Hz swing, off every multiple of the 2.2 Hz tilt and 5.3 Hz bounce
SWING = {"actuators.A.kind": "sine", "actuators.A.amplitude": 0.02, "actuators.A.frequency": 1 / PERIOD}


def swing(start: str, **changes) -> cs.Scenario:
    period = {"solver.start_period": PERIOD} if start == "periodic" else {}
    return cs.load_case("paper-swing").replace(t_end=2 * PERIOD, eta=0.0, **SWING, start=start, **period, **changes)


def period_gap(ds) -> tuple[float, float]:
    """The largest change of the roll alpha over one period, and the roll's amplitude (rad)."""
    t, alpha = ds.time.values, ds["alpha"].values
    k = int(np.argmin(np.abs(t - PERIOD)))
    return float(np.abs(alpha[k : 2 * k + 1] - alpha[: k + 1]).max()), float(np.abs(alpha).max())


@pytest.mark.parametrize("changes", [{"reduction": "condensed"}, {"n": 2, "reduction": "none"}])
def test_periodic_start_repeats_itself_where_a_start_at_rest_does_not(changes, models):
    # the swing is found on the condensed model (CVODES, uncompiled) and replayed by the run's own integrator;
    # on the full model its cable coordinates come from the static response, their free vibration left out
    model = models(**swing("periodic", **changes).model_spec())  # both runs: one build of its functions
    gap, amplitude = period_gap(simulate(swing("periodic", **changes), model))
    rest_gap, _ = period_gap(simulate(swing("impulsive", **changes), model))
    assert amplitude > 1e-3
    assert rest_gap > 0.1 * amplitude  # from rest the free tilt rings on: the comparison can fail
    assert gap < 1e-4 * amplitude


def test_stop_replays_the_swing_then_the_stop(tmp_path, models):
    goal = start_goal(
        t_s=2.0,
        start={"A": {"kind": "sine", "amplitude": 0.2, "frequency": 0.1}},
        target={"A": {"kind": "constant"}, "B": {"kind": "constant"}},
        limits={"jerk": 2.0, "stroke": [-0.3, 0.3]},
    )
    opt = cs.Optimization(cs.load_case("paper-swing").replace(t_end=6.0), goal=goal_from_dict(goal))
    res = opt.run()
    report = res.save(tmp_path / "stop", plots=False)
    sc = cs.load_scenario(tmp_path / "stop" / "optimized.toml")
    raw = tomllib.loads((tmp_path / "stop" / "optimized.toml").read_text())
    assert (sc.solver.start, sc.solver.start_period, sc.t_end) == ("periodic", 10.0, 16.0)
    assert raw["actuators"]["A"]["before"]["kind"] == "sine"
    assert report["replay"]["t_pre"] == 10.0
    ds = simulate(sc, models(**sc.model_spec()))  # the replay below shares its functions
    t, alpha = ds.time.values, np.degrees(ds["alpha"].values)
    swinging, after = np.abs(alpha[t <= 10.0]).max(), np.abs(alpha[t >= 12.0]).max()
    # the steady swing before the stop: that of the start's sine itself, run on its own
    sine = {"actuators.A.kind": "sine", "actuators.A.amplitude": 0.2, "actuators.A.frequency": 0.1}
    alone = opt.inner_scenario().replace(t_end=10.0, **sine, start="periodic", start_period=10.0)
    steady = np.degrees(np.abs(simulate(alone, models(**alone.model_spec())).alpha.values).max())
    assert swinging == pytest.approx(steady, rel=1e-6) and swinging > 3.0
    assert after < 1e-3 * swinging  # what the optimiser left: residual energy below 1e-6 of the start's

"""The motion-design driver: a scenario and a goal in, the optimal start-up motion and its replay out.

:class:`Optimization` checks the goal against the scenario and the actuators'
own limits before any model is built (:mod:`cableswing.analysis.actuator_chain`),
builds the inner model (the condensed model, :mod:`cableswing.core.motion_plant`),
finds the target's steady periodic swing, and solves the optimal control
problem (:mod:`cableswing.analysis.motion_ocp`). The result writes the motion
as ``spliced`` profiles (CSV of t, l, v, a per free actuator), ``optimized.toml``
(a scenario that ``cableswing simulate`` replays), the comparison plots and
``optimize.json``.
"""

from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .analysis.actuator_chain import binding_limits, first_feasible_time, shortest_time, solve_chain
from .analysis.dense_replay import POINTS, solve_within_limits
from .analysis.motion_ocp import Problem, Sample, Solution, interval_function, simulate_intervals
from .analysis.rig_design import choose_design, designed_goal, designed_scenario, rig_facts
from .config.cases import as_scenario, load_scenario
from .config.checks import ScenarioError
from .config.goal_design import check_design
from .config.goals import Goal, load_goal
from .config.scenario import Scenario
from .core.motion_plant import (
    actuator_map,
    condensed_plant,
    motion_function,
    periodic_orbit,
    rest_state,
    rest_statics,
)
from .core.resolve import resolve
from .core.shaper_tuning import untuned_actuators
from .core.statics import StaticsError
from .io.atomic import atomic_path
from .io.optimization_figures import plot_versus_all
from .io.result_folder import result_folder
from .simulation import Simulation

SCENARIO_FILE, REPORT_FILE = "optimized.toml", "optimize.json"
#: s: the start-up times searched, by decades, when a goal's t_s is too short, for the shortest that is not
SEARCHED_STARTS = (1e-6, 1e3)
#: the most statics solved over the free actuators' stroke (3 points each) to check the start's tensions
MAX_START_GRID = 81
#: IPOPT's default constraint tolerance (constr_viol_tol), on the tensions divided by the static one
TENSION_SLACK = 1e-4
#: s: a stop's replay swings at least this long under its start motion before the stop (whole periods), so that
#: a full model shows the steady swing it starts from
PRE_SWING = 10.0


def steady_period(profiles: list, where: str) -> float:
    """The common period of sine and constant motions (0: all constant); ScenarioError if they have none."""
    freqs = {p.frequency for p in profiles if p.kind == "sine" and p.amplitude != 0}
    if len(freqs) > 1:
        raise ScenarioError(f"{where}: the sines have frequencies {sorted(freqs)} Hz; a steady swing needs one")
    return 1.0 / freqs.pop() if freqs else 0.0


def completed_scenario(scenario: Scenario) -> Scenario:
    """The scenario as the inner model's runs see it: shaped profiles with frequencies = "modes" tuned to the
    model's own modes, as cs.Simulation fills them in (the only step here that loads a model)."""
    if untuned_actuators(scenario):  # frequencies = "modes" filled in, as every driver's resolve does
        return resolve(scenario).scenario
    return scenario


def motion_extremes(p) -> dict:
    """Largest |v|, |a|, |j| and the (low, high) of l of a sine or constant profile."""
    if p.kind == "constant":
        return {"stroke": (p.value, p.value), "velocity": 0.0, "acceleration": 0.0, "jerk": 0.0}
    A, w = abs(p.amplitude), 2 * math.pi * p.frequency
    return {"stroke": (p.offset - A, p.offset + A), "velocity": A * w, "acceleration": A * w**2, "jerk": A * w**3}


@dataclass(frozen=True)
class Actuators:
    """The goal's motions of the scenario's actuators, in the scenario's order; (l, v, a) rows per actuator."""

    names: list
    free: list
    targets: list  # the steady motion after t_s (held: a constant at its start position)
    starts: list  # the steady motion swinging the platform at t = 0; None: at rest at the scenario's l(0)
    s_start: np.ndarray  # (n_act, 3): at t = 0
    s_join: np.ndarray  # (n_act, 3): at t_s, where the target's motion takes over
    period: float  # s, of the target motion (0: constant)
    start_period: float  # s, of the start motion (0: at rest)


class Optimization:
    """The motion-design problem of ``goal`` (a Goal, a goal file or a shipped goal's name) on ``scenario``.

    Built, it has checked the goal against the scenario, and the target and start motions against the
    limits (closed forms, no model); :meth:`check` adds the checks that solve linear programmes and statics
    (the actuators reach their targets within the limits by t_s, the start's tensions meet the band), and
    :meth:`run` calls it before it builds the inner model and calls IPOPT.

    Examples
    --------
    >>> import cableswing as cs
    >>> opt = cs.Optimization(cs.load_case("paper-swing"), goal="paper-swing-start")
    >>> opt.goal.t_s, opt.actuators.free
    (2.0, ['A'])
    """

    def __init__(self, scenario: Scenario | str | Path | dict, goal: Goal | str | Path):
        scenario = as_scenario(scenario)
        self.goal = goal if isinstance(goal, Goal) else load_goal(goal)
        if scenario.t_end <= self.goal.t_s:
            raise ScenarioError(
                f"t_end = {scenario.t_end:g} s: the optimum's replay runs past the start-up into the target's "
                f"swing; allowed: t_end > the goal's t_s = {self.goal.t_s:g} s"
            )
        self.scenario = completed_scenario(scenario)
        self._check_names(actuator_map(self.scenario)[0])
        self.inner_scenario()  # the goal's [inner] model must suit the scenario (condensed: linear constraint)
        self.actuators = self._actuators()
        self._check_motions()
        a = self.actuators
        self.design_parameters = (
            check_design(self.goal.design, self.scenario, dict(zip(a.names, a.targets)), self.goal.limits.stroke)
            if self.goal.design
            else []
        )
        self._check_start_in_stroke()
        self._check_something_to_do()
        self._t_min: float | None = None

    def _actuators(self) -> Actuators:
        names = actuator_map(self.scenario)[0]
        g = self.goal
        targets = [g.target.get(n) or self._hold(n) for n in names]
        starts = [g.start.get(n) for n in names]
        s_start = np.array([self._state_at_0(n, p) for n, p in zip(names, starts)])
        s_join = np.array([[float(x) for x in p.function()(0.0)] for p in targets])
        return Actuators(
            names=names,
            free=list(g.free) if g.free is not None else list(names),
            targets=targets,
            starts=starts,
            s_start=s_start,
            s_join=s_join,
            period=steady_period(targets, "target"),
            start_period=steady_period([p for p in starts if p is not None], "start"),
        )

    def _state_at_0(self, name: str, start) -> list[float]:
        if start is None:
            return [float(self.scenario.actuation().profiles[name].position(0.0)), 0.0, 0.0]
        return [float(x) for x in start.function()(0.0)]

    def _check_names(self, actuators: list[str]) -> None:
        g = self.goal
        for section, names in (("target", g.target), ("start", g.start), ("free", g.free or ())):
            for n in names:
                if n not in actuators:
                    raise ScenarioError(
                        f"{section}.{n}: the scenario has no actuator {n!r} (actuators: {', '.join(actuators)})"
                    )

    def _hold(self, name: str):
        from .config.profiles import Constant

        start = self.goal.start.get(name)
        value = start.position(0.0) if start is not None else self.scenario.actuation().profiles[name].position(0.0)
        return Constant(float(value))

    def _check_motions(self) -> None:
        """The target and start motions themselves must keep the limits; a held actuator must stay held."""
        lim = self.goal.limits
        for section, motions in (("target", self.actuators.targets), ("start", self.actuators.starts)):
            for name, p in zip(self.actuators.names, motions):
                if p is None:
                    continue
                ext = motion_extremes(p)
                lo, hi = ext["stroke"]
                if lo < lim.stroke[0] or hi > lim.stroke[1]:
                    key = "amplitude" if p.kind == "sine" else "value"
                    raise ScenarioError(
                        f"{section}.{name}.{key}: the motion spans l in [{lo:g}, {hi:g}] m, beyond limits.stroke = "
                        f"[{lim.stroke[0]:g}, {lim.stroke[1]:g}] m"
                    )
                for key in ("velocity", "acceleration", "jerk"):
                    if ext[key] > getattr(lim, key) * (1 + 1e-12):
                        raise ScenarioError(
                            f"{section}.{name}: its steady motion needs {key} {ext[key]:.4g}, beyond "
                            f"limits.{key} = {getattr(lim, key):g}"
                        )
        a = self.actuators
        for i, (name, tgt) in enumerate(zip(a.names, a.targets)):
            if name not in a.free and motion_extremes(tgt)["velocity"] > 0:
                raise ScenarioError(f"free: actuator {name!r} is not free but its target moves; add it to free")
            if name not in a.free and not np.allclose(a.s_start[i], a.s_join[i]):
                raise ScenarioError(
                    f"free: actuator {name!r} is held but must move from {a.s_start[i, 0]} to {a.s_join[i, 0]} m"
                )

    def _check_start_in_stroke(self) -> None:
        """An actuator that starts from rest at the scenario's l(0) must start within the stroke (node 0's limit)."""
        lo, hi = self.goal.limits.stroke
        a = self.actuators
        for i, (name, start) in enumerate(zip(a.names, a.starts)):
            fixed = start is None and not (self.goal.free_start and name in a.free)
            if fixed and not lo <= a.s_start[i, 0] <= hi:
                raise ScenarioError(
                    f"actuators.{name}: it starts at l(0) = {a.s_start[i, 0]:g} m, outside limits.stroke = "
                    f"[{lo:g}, {hi:g}] m; allowed: a start within the stroke, or free_start = true"
                )

    def _check_something_to_do(self) -> None:
        """Refuse a goal whose optimum is to stay still: every actuator starts at rest where its target holds it."""
        a = self.actuators
        for i, (name, start, tgt) in enumerate(zip(a.names, a.starts, a.targets)):
            if start is not None:
                if start.config() != tgt.config():
                    return
            elif motion_extremes(tgt)["velocity"] > 0:
                return
            elif not (self.goal.free_start and name in a.free) and float(tgt.position(0.0)) != a.s_start[i, 0]:
                return
        raise ScenarioError(
            "the goal asks for nothing: every actuator starts at rest where its target holds it, so the optimum "
            "is to stay still; give a [target.NAME] sine to start a swing, a [start.NAME] swing to stop, or a "
            f"[target.NAME] constant elsewhere to move to (actuators: {', '.join(self.actuators.names)})"
        )

    def _start_positions(self) -> list | None:
        """Where the actuators may start at rest: l(0), or with free_start a grid over the free ones' stroke."""
        lo, hi = self.goal.limits.stroke
        a = self.actuators
        free = [a.names.index(n) for n in a.free]
        if not self.goal.free_start or not free:
            return [a.s_start[:, 0]]
        if not (np.isfinite(lo) and np.isfinite(hi)) or 3 ** len(free) > MAX_START_GRID:
            return None
        points = []
        for corner in itertools.product((lo, 0.5 * (lo + hi), hi), repeat=len(free)):
            l0 = a.s_start[:, 0].copy()
            l0[free] = corner
            points.append(l0)
        return points

    def _check_static_tension(self) -> None:
        """Starting from rest, the start's static tensions must lie in limits.tension (IPOPT's node 0)."""
        lo, hi = self.goal.limits.tension
        points = self._start_positions()
        if any(p is not None for p in self.actuators.starts) or points is None or (lo <= 0 and hi == math.inf):
            return
        sc = self.inner_scenario()
        try:
            model = resolve(sc).model
            ten = np.array([rest_statics(sc, model, l0).tension for l0 in points])
        except StaticsError:
            return  # no equilibrium somewhere in the stroke: the start's tensions are not known, so not refused
        free = f" anywhere in the stroke of {', '.join(self.actuators.free)} (free_start)" if len(points) > 1 else ""
        self._check_start_tension(ten, f"the platform is at rest in static equilibrium{free}")

    def _check_start_tension(self, ten: np.ndarray, state: str) -> None:
        """Refuse limits.tension if it misses the tensions ``ten`` (points, cables) one of which holds at t = 0."""
        lo, hi = self.goal.limits.tension
        t_lo, t_hi = ten.min(0), ten.max(0)
        # widened by the spread over the points, so that a tension varying between them is not refused, and
        # by IPOPT's constraint tolerance on the tensions scaled by the static one
        widen = (t_hi - t_lo) + TENSION_SLACK * np.abs(ten).max()
        for c in range(ten.shape[1]):
            if t_hi[c] + widen[c] < lo or t_lo[c] - widen[c] > hi:
                spans = ", ".join(" to ".join(dict.fromkeys((f"{a:.6g}", f"{b:.6g}"))) for a, b in zip(t_lo, t_hi))
                raise ScenarioError(
                    f"limits.tension = [{lo:g}, {hi:g}] N: no motion meets it, for at t = 0 {state}, where the "
                    f"tensions per cable are {spans} N; allowed: a band that reaches cable {c + 1}'s, "
                    f"T_min <= {t_hi[c] + widen[c]:.6g} N and T_max >= {t_lo[c] - widen[c]:.6g} N"
                )

    def _check_chain(self) -> float:
        """Each free actuator must reach its target within the limits by t_s; the shortest such t_s."""
        g, a, t_min = self.goal, self.actuators, 0.0
        N, lim = g.intervals, g.limits
        for i, name in enumerate(a.names):
            s0, s1 = a.s_start[i], a.s_join[i]
            if name not in a.free:  # held: checked to stay where it is when built
                continue
            free_l0 = g.free_start
            if solve_chain(s0, s1, g.t_s, N, lim, free_l0) is None:
                binding = binding_limits(s0, s1, g.t_s, N, lim, free_l0)
                low = max(10.0 * g.t_s, SEARCHED_STARTS[0])
                t_need = first_feasible_time(s0, s1, N, lim, low, SEARCHED_STARTS[1], free_l0)
                if t_need is not None:
                    which = f" ({', '.join(f'limits.{b}' for b in binding)} binding)" if binding else ""
                    raise ScenarioError(
                        f"t_s = {g.t_s:g} s is too short for the limits{which}: actuator {name} needs at least "
                        f"{t_need:.4g} s to reach its target"
                    )
                raise ScenarioError(
                    f"limits: no motion of actuator {name} within them reaches its target; the binding limit: "
                    f"{', '.join(f'limits.{b}' for b in binding) or 'several together'}"
                )
            t_min = max(t_min, shortest_time(s0, s1, N, lim, g.t_s, free_l0))
        return t_min

    def inner_scenario(self) -> Scenario:
        """The scenario on the inner model (condensed, the goal's basis and n)."""
        return self.scenario.replace(reduction="condensed", **self.goal.inner)

    def check(self) -> float:
        """The checks that solve linear programmes and statics: each free actuator reaches its target within
        the limits by t_s, and the start's static tensions meet limits.tension; the shortest t_s the
        actuators' limits allow (checked once; :meth:`run` calls it first)."""
        if self._t_min is None:
            self._check_static_tension()
            self._t_min = self._check_chain()
        return self._t_min

    def run(self) -> OptimizationResult:
        """Check (:meth:`check`), build the inner model, find the steady swing, solve; the result replays and
        saves itself."""
        if self.goal.design is not None:
            return self._run_design()
        wall0 = time.perf_counter()
        t_min = self.check()
        sc = self.inner_scenario()
        model = resolve(sc).model
        a, g = self.actuators, self.goal
        plant = condensed_plant(sc, model, a.s_join[:, 0])
        states = {"x_start": self._start_state(sc, model, plant), "s_start": a.s_start, "s_join": a.s_join}
        states["x_join"] = self._orbit(sc, model, plant, a.targets, a.period, a.s_join)
        free = [a.names.index(n) for n in a.free]
        others = [self._sample(sc, model, k) for k in self.frequency_factors()]
        pb = Problem.for_goal(g, plant, states, free, t_min, others)
        chain = [solve_chain(a.s_start[i], a.s_join[i], g.t_s, g.intervals, g.limits) for i in free]
        guess = np.zeros((len(a.names), g.intervals))
        guess[free] = chain
        pb, sol, rounds = solve_within_limits(pb, guess, a.names, g.solver.refinements)
        return OptimizationResult(self, sc, pb, sol, time.perf_counter() - wall0, rounds)

    def _start_state(self, sc: Scenario, model, plant) -> np.ndarray:
        """The plant's state at t = 0: the start's steady swing (its tensions checked against the band), or rest."""
        a = self.actuators
        if all(p is None for p in a.starts):
            return rest_state(sc, model, a.s_start[:, 0])
        starts = [p or t for p, t in zip(a.starts, a.targets)]
        x_start = self._orbit(sc, model, plant, starts, a.start_period, a.s_start)
        ten = np.asarray(plant.tension(x_start, *a.s_start.T)).reshape(1, -1)
        self._check_start_tension(ten, f"the platform swings under [start.{next(iter(self.goal.start))}]")
        return x_start

    def _run_design(self) -> OptimizationResult:
        """The rig co-designed with the motion (analysis/rig_design.py), then the motion designed on that rig,
        whose dense replay checks every limit; the result carries the chosen rig."""
        wall0 = time.perf_counter()
        self.check()
        sc = self.inner_scenario()
        model = resolve(sc).model
        a = self.actuators
        free = [a.names.index(n) for n in a.free]
        choice, _ = choose_design(
            sc, model, self.goal, self.design_parameters, a.names, a.targets, a.s_start, free, a.period
        )
        rig = Optimization(
            designed_scenario(self.scenario, self.design_parameters, choice), designed_goal(self.goal, choice)
        )
        result = rig.run()
        result.design = {"co_design": choice.as_dict(), **rig_facts(result.problem.plant)}
        result.wall_s = time.perf_counter() - wall0
        return result

    def frequency_factors(self) -> list[float]:
        """The factors on every natural frequency of the models beside the inner one ([robust] frequency)."""
        d = self.goal.robust["frequency"]
        return [1 - d, 1 + d] if d > 0 else []

    def _sample(self, sc: Scenario, model, factor: float) -> Sample:
        """The inner model with every natural frequency times ``factor``: every mass divided by factor^2 and g
        multiplied by it, so that the weights, the static states and the stiffnesses stay the inner model's."""
        m = sc.model
        k = factor**2
        scaled = sc.replace(
            m_c=m.m_c / k,
            I_c=(np.asarray(m.I_c, float) / k).tolist(),
            sheave_m=(np.asarray(m.sheave_m, float) / k).tolist(),
            rho=(np.asarray(m.rho, float) / k).tolist(),
            g=m.g * k,
        )
        a = self.actuators
        plant = condensed_plant(scaled, model, a.s_join[:, 0])
        return Sample(plant, self._orbit(scaled, model, plant, a.targets, a.period, a.s_join))

    @staticmethod
    def _orbit(sc, model, plant, profiles, period, s_at0) -> np.ndarray:
        """The state at phase 0 of the steady motion of ``profiles``: the rest state if they are all constant."""
        if period == 0:
            return rest_state(sc, model, s_at0[:, 0])
        return periodic_orbit(plant, motion_function(profiles), period, plant.x_static)


class OptimizationResult:
    """The optimum (``solution``), its problem, and the replays: :meth:`report`, :meth:`save`, :meth:`plot`."""

    def __init__(self, opt, inner: Scenario, problem: Problem, solution: Solution, wall: float, rounds=()):
        self.optimization, self.inner, self.problem, self.solution, self.wall_s = opt, inner, problem, solution, wall
        #: the solves of the refinement, the last one the optimum's (see Optimization._refined)
        self.rounds = list(rounds)
        #: a rig design's choice (analysis/rig_design.py), empty without one
        self.design: dict = {}

    @property
    def t_pre(self) -> float:
        """s: how long the replay swings under the start motion before the optimum's start-up (0: from rest)."""
        period = self.optimization.actuators.start_period
        return period * math.ceil(PRE_SWING / period - 1e-9) if period > 0 else 0.0

    def scenario_table(self, files: dict[str, str]) -> dict:
        """The optimized scenario as a table; ``files`` maps each free actuator to its CSV (relative names).

        A stop goal's scenario starts on the start's steady swing (``solver.start = "periodic"``), swings
        :attr:`t_pre` under it (each spliced profile's ``before``), then stops: t_end is the scenario's plus t_pre.
        """
        opt = self.optimization
        raw = self.inner.to_dict()
        raw["name"] = f"{opt.scenario.name}-{opt.goal.name}"
        raw["description"] = f"the optimum of goal {opt.goal.name!r} on {opt.scenario.name}"
        raw["output"]["dir"] = f"results/{raw['name']}"
        if self.t_pre > 0:
            raw["t_end"] = opt.scenario.t_end + self.t_pre
            raw["solver"].update(start="periodic", start_period=opt.actuators.start_period)
        elif raw["solver"]["start"] == "periodic":  # the optimum starts at rest, v(0) = 0, as it was designed
            raw["solver"].update(start="impulsive", start_period=0.0)
        for name, tgt, start in zip(opt.actuators.names, opt.actuators.targets, opt.actuators.starts):
            cables = raw["actuators"][name]["cables"]
            if name in files:
                before = {"before": start.config()} if start is not None and self.t_pre > 0 else {}
                raw["actuators"][name] = {
                    "cables": cables,
                    "kind": "spliced",
                    "file": files[name],
                    "after": tgt.config(),
                    **before,
                }
            else:
                raw["actuators"][name] = {"cables": cables, **tgt.config()}
        return raw

    def write_motion(self, folder: Path) -> Scenario:
        """The CSV files and optimized.toml into ``folder``; the scenario loaded back from them."""
        import tomli_w

        sol, files = self.solution, {}
        for name in self.optimization.actuators.free:
            i = self.optimization.actuators.names.index(name)
            files[name] = f"motion_{name}.csv"
            with atomic_path(folder / files[name]) as tmp:
                rows = ["t,l,v,a"] + [
                    ",".join(repr(float(x)) for x in (t + self.t_pre, *sol.s[k, i])) for k, t in enumerate(sol.times)
                ]
                tmp.write_text("\n".join(rows) + "\n")
        with atomic_path(folder / SCENARIO_FILE) as tmp:
            tmp.write_text(tomli_w.dumps(self.scenario_table(files)))
        return load_scenario(folder / SCENARIO_FILE)

    def report(self, replay, reference) -> dict:
        """optimize.json: objective, terms, solver facts, margins and the replays' tension bands."""
        sol, pb, opt = self.solution, self.problem, self.optimization
        lim = opt.goal.limits
        t = replay.time.values
        after = t >= sol.t_s + self.t_pre
        ten = replay.tension.values
        node = np.array([np.interp(sol.times + self.t_pre, t, ten[:, c]) for c in range(ten.shape[1])]).T
        return {
            "goal": opt.goal.name,
            "scenario": opt.scenario.name,
            "inner_model": self.inner.model_spec(),
            "t_s": sol.t_s,
            "objective": sol.objective,
            "terms": sol.terms,
            "weights": pb.weights,
            "residual_energy_J": sol.residual_J,
            "design": self.design,
            "robust": {"frequency_factors": opt.frequency_factors(), "residual_J": self.sample_residuals()},
            "start_gap_energy_J": pb.energy_scale(),
            "solver": {
                "status": sol.status,
                "success": sol.success,
                "iterations": sol.iterations,
                "refinements": len(self.rounds) - 1,
            },
            "ipopt_wall_s": sol.wall_s,
            "wall_s": self.wall_s,
            "margins": {
                "jerk_m_s3": lim.jerk - float(np.abs(sol.jerk[:, pb.free]).max()),
                "acceleration_m_s2": lim.acceleration - float(np.abs(replay.v.differentiate("time").values).max()),
                "velocity_m_s": lim.velocity - float(np.abs(replay.v.values).max()),
                "stroke_low_m": float(replay.l.values.min()) - lim.stroke[0],
                "stroke_high_m": lim.stroke[1] - float(replay.l.values.max()),
                "tension_low_N": float(ten.min()) - lim.tension[0],
                "tension_high_N": lim.tension[1] - float(ten.max()),
            },
            "dense_replay": {
                "note": f"the inner model by CVODES, {POINTS} samples per interval of the start-up [0, t_s]",
                "worst_margin": self.rounds[-1]["worst_margin"] if self.rounds else None,
                "rounds": self.rounds,
            },
            "replay": {
                "note": replay.attrs["start"]
                + (f"; {self.t_pre:g} s of the start's swing, then the stop" if self.t_pre else ""),
                "t_pre": self.t_pre,
                "t_end": float(t[-1]),
                "tension_min_N": ten.min(0).tolist(),
                "tension_max_N": ten.max(0).tolist(),
                "tension_min_after_t_s_N": ten[after].min(0).tolist(),
                "tension_max_after_t_s_N": ten[after].max(0).tolist(),
                "node_tension_difference_N": float(np.abs(node - sol.tension).max()),
            },
            "reference": {
                "tension_min_N": reference.tension.values.min(0).tolist(),
                "tension_max_N": reference.tension.values.max(0).tolist(),
            },
        }

    def sample_residuals(self) -> list[float]:
        """J: the optimum's residual energy on each of the robust models (the inner model's own RK4)."""
        pb, sol = self.problem, self.solution
        out = []
        for o in pb.others:
            F = interval_function(o.plant, o.plant.n_act, pb.substeps)
            S = sol.s.reshape(len(sol.times), -1).T
            X = simulate_intervals(F, sol.x[0], S, sol.jerk.T, sol.t_s / pb.intervals)
            out.append(o.plant.energy(X[:, -1] - o.x_join))
        return out

    def save(self, folder: str | Path, plots: bool = True) -> dict:
        """The motion, optimized.toml, the plots and optimize.json as one folder; returns the report."""
        with result_folder(Path(folder)) as tmp:
            report = self.write(tmp, plots)
        return report

    def write(self, folder: Path, plots: bool = True) -> dict:
        """The motion, optimized.toml, the plots (``plots``) and optimize.json into an existing ``folder``;
        :meth:`save` wraps it in a results folder that appears whole. Returns the report."""
        replays = self.replays(self.write_motion(folder))
        if plots:
            plot_versus_all(replays, folder)
        report = self.report(*replays.values())
        with atomic_path(folder / REPORT_FILE) as tmp:
            tmp.write_text(json.dumps(report, indent=1))
        return report

    def replays(self, optimized: Scenario) -> dict:
        """Legend -> result Dataset: the optimized scenario (as :meth:`write_motion` wrote it) and the original
        profile on the inner model, both by :class:`~cableswing.simulation.Simulation`, the path
        ``cableswing simulate optimized.toml`` takes."""
        return {
            "optimum": Simulation(optimized).run().ds,
            f"{self.optimization.scenario.name} profile": Simulation(self.inner).run().ds,
        }

    def plot(self, folder: str | Path) -> list[Path]:
        """The optimum's replay beside the original profile's (tensions, pose, motion) in ``folder``, with the
        motion files the replay reads (:meth:`write_motion`)."""
        return plot_versus_all(self.replays(self.write_motion(Path(folder))), folder)

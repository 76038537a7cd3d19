"""The converged model of a scenario, measured: refine n and tighten rtol until the tensions stop moving.

No fixed model is converged on every rig. The enriched basis at n = 4 is 0.2 N from n = 12 on the paper's
7 m rig, and 6.4 N on a 400 m shaft rope (the deep-shaft-stage case), where the joint tensions converge
slowly in n. So the converged reference is measured: the scenario runs on the enriched basis and the
full model up the ladder :data:`LADDER` of (n, rtol), and stops at the first level whose joint-tension
history is within ``tolerance_N`` (default :data:`TOLERANCE_N`) of the level below, over all time and
cables. The result says which n and rtol it reached, how far it moved in its last step, and whether it
converged at all: a ladder that runs out of generated models before the tolerance is met is reported as
not converged, never passed off as converged.

A measured reference is kept in :func:`cableswing.settings.reference_dir`, keyed by a hash of the
scenario's physics, the ladder, the tolerance and the digests of the models it ran, so the same
comparison runs nothing the second time; the package ships the demo's (:data:`SHIPPED`, written by
``make references``), which are found under the same key and so are never used for other physics or models.

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = load_case("paper-swing").replace(t_end=0.5, eta=1e-4)
>>> [(lv.n, lv.rtol) for lv in ladder(sc)][:3]
[(4, 1e-08), (8, 1e-09), (12, 1e-10)]
>>> reference_scenario(sc, 8, 1e-9).model_description()["model"]
'm4s3-enriched-n8-linear'
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .. import settings
from ..config.checks import ScenarioError
from ..config.scenario import Scenario
from ..core.model import model_digest
from ..core.pipeline import simulate
from ..io.results import write_netcdf

#: N: how little the tension history must move in the last refinement. 1 N is 3e-5 of paper-swing's
#: static tension and 1e-5 of the deep-shaft stage's, below what either rig's instruments resolve.
TOLERANCE_N = 1.0
#: (n, rtol) up the ladder, atol = 1e-3 rtol (the integrators' state scale). Each step halves the modal
#: truncation at least and tightens rtol tenfold, down to 1e-10, so that rtol is not what stops convergence:
#: the integrator's own error at each rtol (against the same model at rtol 1e-10) is the right panel of
#: benchmarks/time_to_accuracy.png (`.venv/bin/python benchmarks/time_to_accuracy.py`).
#: Levels whose model is not generated are skipped: n = 16 and 24 ship for the paper rig's linear constraints, and
#: n = 32 (its generator prints how long it took) is used where `--n 32 --out DIR` put it on CABLESWING_MODEL_PATH.
LADDER = ((4, 1e-8), (8, 1e-9), (12, 1e-10), (16, 1e-10), (24, 1e-10), (32, 1e-10))
ATOL_PER_RTOL = 1e-3
#: s: the ladder does not start a level that it predicts would take its wall time past this. Undamped, the
#: cables' ringing keeps the pointwise tensions moving while each level costs more, so the ladder stops early;
#: damped, it gets further. What each shipped rig's reference reached, with every level's change and wall time,
#: is kept in benchmarks/error_estimate_table.json (`reference`, `levels`; `.venv/bin/python
#: benchmarks/error_estimate_table.py`): there paper-swing converged at n = 8 damped (0.17 N), and undamped
#: moved 4.6 N from n = 4 to 8, levels of 145 s and 707 s, before the budget stopped it. `make references`
#: gives the demo's 900 s.
BUDGET_S = 300.0
#: a level's wall time per doubling of n (with rtol tightened as the ladder does), to predict the next, so that a
#: level is started only when it is likely to end in the budget; the levels' wall times it is judged against are
#: those of benchmarks/error_estimate_table.json (`levels`, per rig and damping)
COST_GROWTH = 6.0
POSE = ("x", "y", "z", "alpha", "beta", "gamma")
#: the references shipped with the package (`make references` measures them): the demo's, which takes minutes
SHIPPED = Path(__file__).resolve().parents[1] / "references"
#: bump when a change in the runtime changes what a reference holds, so old cached references are not used
REFERENCE_FORMAT = 1


@dataclass(frozen=True)
class Level:
    """One rung of the ladder: the model's n, the tolerance, and what it measured."""

    n: int
    rtol: float
    change_N: float | None = None  # max |T - T_below| over time and cables; None on the first rung
    wall_s: float | None = None


@dataclass(frozen=True)
class ConvergedReference:
    """A measured converged reference: the result Dataset of the level it stopped at, and every level run."""

    ds: xr.Dataset
    scenario: Scenario  # the scenario of the level it stopped at
    levels: tuple[Level, ...]
    tolerance_N: float
    cached: bool = False
    budget_s: float | None = None  # set when the budget, not the ladder's end, stopped it short of the tolerance

    @property
    def converged(self) -> bool:
        change = self.levels[-1].change_N
        return change is not None and change < self.tolerance_N

    @property
    def n(self) -> int:
        return self.levels[-1].n

    @property
    def rtol(self) -> float:
        return self.levels[-1].rtol

    def record(self) -> dict:
        """What the reference is, as plain data (a result attribute, the CLI's JSON)."""
        return {
            "n": self.n,
            "rtol": self.rtol,
            "converged": self.converged,
            "tolerance_N": self.tolerance_N,
            "change_N": self.levels[-1].change_N,
            "stopped_by_budget_s": self.budget_s,
            "levels": [dataclasses.asdict(lv) for lv in self.levels],
        }

    def describe(self) -> str:
        """One line: which n and rtol it reached, and how far its last refinement moved the tensions."""
        return converged_description(self.record())


def converged_description(record: dict) -> str:
    """:meth:`ConvergedReference.describe` of its :meth:`~ConvergedReference.record` (a result attribute)."""
    levels, tol = record["levels"], record["tolerance_N"]
    last = levels[-1]
    head = f"enriched n = {last['n']}, rtol {last['rtol']:g}"
    if len(levels) == 1:
        return f"{head} (one level run: not measured against another)"
    below = levels[-2]
    moved = f"moved the tensions {last['change_N']:.3g} N from n = {below['n']}, rtol {below['rtol']:g}"
    if record["converged"]:
        return f"{head}: converged, its last refinement {moved} (tolerance {tol:g} N)"
    if record.get("stopped_by_budget_s"):
        why = f"the next level would pass the budget of {record['stopped_by_budget_s']:g} s"
    else:
        why = (
            "generate n = " + (", ".join(str(n) for n, _ in LADDER if n > last["n"]) or "beyond 32") + " to go further"
        )
    return f"{head}: NOT converged to {tol:g} N, its last refinement {moved}; {why}"


def reference_scenario(sc: Scenario, n: int, rtol: float) -> Scenario:
    """``sc`` on the enriched basis at ``n``, the full model, at ``rtol`` (the integrator "auto" picks)."""
    changes = {"basis": "enriched", "n": n, "reduction": "none", "rtol": rtol, "atol": rtol * ATOL_PER_RTOL}
    if sc.solver.method == "ode":
        changes["integrator"] = "auto"
    return sc.replace(**changes)


def ladder(sc: Scenario) -> list[Level]:
    """The ladder's levels whose model is generated for ``sc``'s rig and constraints; ScenarioError (before any
    run) when fewer than two are, for then nothing can be measured."""
    m = sc.model
    levels = [Level(n, r) for n, r in LADDER if model_digest(n, "enriched", m.constraint, m.sheaves)]
    if len(levels) < 2:
        raise ScenarioError(
            f"model.sheaves = {list(m.sheaves)}, constraint = {m.constraint!r}: the converged reference refines the "
            f"enriched basis over n = {', '.join(str(n) for n, _ in LADDER)}, and fewer than two of these models "
            "are generated; generate them (python -m cableswing.modeling.generate --basis enriched "
            f"--constraint {m.constraint} --n 4,8,12 --sheaves {','.join(map(str, m.sheaves))} --out DIR) and "
            "list DIR in CABLESWING_MODEL_PATH"
        )
    return levels


def reference_key(sc: Scenario, tolerance_N: float) -> str:
    """A hash of what a reference of ``sc`` depends on: its physics and output grid, the ladder, the tolerance
    and the generated models' digests; not its own basis, n, reduction, tolerances or outputs."""
    raw = sc.to_dict()
    model = {k: v for k, v in raw["model"].items() if k not in ("basis", "n", "reduction", "breaking_load")}
    solver = {k: raw["solver"][k] for k in ("method", "dt", "start") if k in raw["solver"]}
    m = sc.model
    digests = [model_digest(lv.n, "enriched", m.constraint, m.sheaves) for lv in ladder(sc)]
    key = {
        "format": REFERENCE_FORMAT,
        "t_end": raw["t_end"],
        "model": model,
        "actuators": raw["actuators"],
        "solver": solver,
        "ladder": LADDER,
        "tolerance_N": tolerance_N,
        "models": digests,
    }
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:20]


def converged_reference(
    sc: Scenario,
    tolerance_N: float = TOLERANCE_N,
    say: Callable[[str], None] | None = None,
    cache: bool = True,
    budget_s: float = BUDGET_S,
) -> ConvergedReference:
    """Refine ``sc`` up :func:`ladder` until its tensions move less than ``tolerance_N`` [N], or until the next
    level would take the wall time past ``budget_s`` [s]; ``say`` is told each level as it ends. A reference
    measured before (same key) is read back instead (``cache=False``: always run)."""
    for key, value in (("tolerance", tolerance_N), ("budget", budget_s)):
        if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
            unit = "a tension difference in N" if key == "tolerance" else "a wall time in s"
            raise ScenarioError(f"{key} = {value!r}: expected {unit}, > 0")
    levels = ladder(sc)
    found = measured_reference(sc, tolerance_N) if cache else None
    if found is not None:
        return found
    ref = _climb(sc, levels, tolerance_N, budget_s, say)
    ref.ds.attrs["converged_reference"] = json.dumps(ref.record())
    if cache:
        path = settings.reference_dir() / reference_name(sc, tolerance_N)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_netcdf(ref.ds, path)
    return ref


def measured_reference(sc: Scenario, tolerance_N: float = TOLERANCE_N) -> ConvergedReference | None:
    """The converged reference of ``sc`` measured before (this machine's, else the one the package ships), read
    back; None if there is none (:func:`converged_reference` then measures it)."""
    name = reference_name(sc, tolerance_N)
    for found in (settings.reference_dir() / name, SHIPPED / name):
        if found.exists():
            return _read(found, sc, tolerance_N)
    return None


def reference_name(sc: Scenario, tolerance_N: float = TOLERANCE_N) -> str:
    """The file name a reference of ``sc`` is kept under: the case's name and :func:`reference_key`. The budget
    is not in it: a reference measured with more time is as good for a run that allows less."""
    return f"{sc.name}-{reference_key(sc, tolerance_N)}.nc"


def ship_reference(ref: ConvergedReference, sc: Scenario, folder: Path) -> Path:
    """Write ``ref`` (of ``sc``) compressed into ``folder`` under its key: what ``make references`` does."""
    return write_netcdf(ref.ds, Path(folder) / reference_name(sc, ref.tolerance_N), compress=True)


def _climb(sc, levels, tolerance_N, budget_s, say) -> ConvergedReference:
    done: list[Level] = []
    below, start = None, time.perf_counter()
    for k, lv in enumerate(levels):
        s = reference_scenario(sc, lv.n, lv.rtol)
        t0 = time.perf_counter()
        ds = simulate(s)
        wall = time.perf_counter() - t0
        change = None if below is None else float(np.abs(ds.tension.values - below).max())
        done.append(Level(lv.n, lv.rtol, change, wall))
        if say:
            say(
                f"converged reference: n = {lv.n}, rtol {lv.rtol:g}, {wall:.1f} s"
                + (f": moved {change:.3g} N" if change else "")
            )
        if change is not None and change < tolerance_N:
            break
        nxt = levels[k + 1] if k + 1 < len(levels) else None
        if nxt and time.perf_counter() - start + wall * COST_GROWTH ** np.log2(nxt.n / lv.n) > budget_s:
            if say:
                say(f"converged reference: stopped at n = {lv.n}: n = {nxt.n} would pass the budget, {budget_s:g} s")
            return ConvergedReference(ds, s, tuple(done), tolerance_N, budget_s=budget_s)
        below = ds.tension.values
    return ConvergedReference(ds, s, tuple(done), tolerance_N)


def _read(path, sc: Scenario, tolerance_N: float) -> ConvergedReference:
    ds = xr.load_dataset(path, engine="h5netcdf")
    record = json.loads(ds.attrs["converged_reference"])
    levels = tuple(Level(**lv) for lv in record["levels"])
    s = reference_scenario(sc, levels[-1].n, levels[-1].rtol)
    return ConvergedReference(ds, s, levels, tolerance_N, True, record.get("stopped_by_budget_s"))


def tension_difference(ds, ref) -> dict:
    """Largest |T - T_ref| over time and cables [N], where it occurs, and its share of ref's peak tension."""
    d = ds.tension.values - ref.tension.values
    k, i = np.unravel_index(np.abs(d).argmax(), d.shape)
    peak = float(np.abs(ref.tension.values).max())
    return {
        "max_N": float(abs(d[k, i])),
        "time_s": float(ds.time.values[k]),
        "cable": int(ds.cable.values[i]),
        "relative_to_peak": float(abs(d[k, i]) / peak),
    }


def pose_difference(ds, ref) -> dict:
    """Largest |pose - pose_ref| over time per coordinate (x, y, z in m; alpha, beta, gamma in rad)."""
    return {k: float(np.abs(ds[k].values - ref[k].values).max()) for k in POSE}

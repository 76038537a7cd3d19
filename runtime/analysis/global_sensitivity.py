"""Global sensitivity studies: SALib sampling, batched runs (local processes or Dask), SALib analysis.

A study is fixed by its :class:`StudyDefinition`: the method (Sobol' with
Saltelli's scheme, Morris screening, or a Latin hypercube: a sample of the
ranges with no indices, for a design search), the parameters and their uniform
ranges (:mod:`cableswing.config.ranges`), the sample size, the outputs
(:mod:`cableswing.analysis.outputs`), the seed and what is evaluated (the
resolved scenario). Its SHA-256 digest identifies the study in its result
file, so a resumed study is refused if it is not the same study.

Runs
    Each parameter set is one simulation; runs are sent in batches to a
    local process pool (``workers``), to a Dask cluster (``scheduler``:
    ``"tcp://host:port"``, or ``"local"`` for a ``LocalCluster`` started on
    demand), or run in this process (``workers=1``, no scheduler). Every
    worker process loads the generated model once and reuses it. A run's
    outputs depend only on its parameter set, so every backend gives the
    same bytes.

Failures
    A run that raises (solver failure, slack cable, a value the scenario
    refuses, anything else) is recorded as failed with its reason; the study
    goes on. Sobol' and Morris estimators need complete groups of runs (a
    Saltelli block of k + 2 runs per base sample, a Morris trajectory of
    k + 1 runs), so the analysis uses the complete groups only, and says how
    many it dropped. The indices are then those of the output restricted to
    where the model runs, which is a different question; if more than
    ``max_failed_fraction`` of the groups are incomplete no indices are
    computed: narrow the ranges instead.

Checkpoints and resume
    The result file ``OUT/study.nc`` is rewritten atomically at most every
    ``checkpoint_s`` seconds, at the end, and on an interruption (Ctrl-C).
    ``resume=True`` continues from it: finished runs (ok or failed) are kept,
    the rest run. Without ``resume`` an existing file is never overwritten.

Examples
--------
>>> import numpy as np
>>> from cableswing.config.ranges import StudyParameter
>>> def linear(x):  # y = x_1 + 3 x_2: Morris' mu* is known in closed form
...     return np.array([x[0] + 3.0 * x[1]])
>>> ps = [StudyParameter("a", 0.0, 1.0, 0.5), StudyParameter("b", 0.0, 2.0, 1.0)]
>>> ds = run_function(linear, ps, ["y"], method="morris", samples=4, progress=False)
>>> np.round(ds.mu_star.sel(output="y").values, 12).tolist()   # |c_i| (high_i - low_i), c = (1, 3)
[1.0, 6.0]
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import xarray as xr

from .. import interrupts
from ..config.ranges import RangesError, StudyParameter, apply_sample, load_ranges, parse_ranges
from ..config.scenario import Scenario
from ..core.condensed_runs import CondensedRuns, structure_key
from ..core.model import Model, load_model
from ..core.pipeline import simulate
from ..core.resolve import resolve
from ..io.analysis_figures import plot_study_indices
from ..io.result_folder import check_writable, writer_lock
from ..io.results import write_netcdf
from .outputs import evaluate_outputs, expand_outputs, output_unit
from .study_backends import (
    FAILED,
    OK,
    PENDING,
    StudyError,
    backend_name,
    check_backend,
    evaluate_rows,
    require_package,
)

METHODS = ("sobol", "morris", "latin")
RESULT_FILE = "study.nc"
PLOT_FILE = "indices.png"
STATUS_MEANINGS = "pending ok failed"
#: the indices each method's analysis adds; a Latin hypercube has none (its result is the outputs at the points)
INDICES = {
    "sobol": ("S1", "S1_conf", "ST", "ST_conf"),
    "morris": ("mu_star", "mu_star_conf", "sigma", "mu"),
    "latin": (),
}


# ---------------------------------------------------------------------------
# the definition
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyDefinition:
    """Everything that fixes a study's runs and indices (and nothing that does not, such as the backend).

    Parameters
    ----------
    method : {"sobol", "morris", "latin"}
        Sobol' indices (Saltelli's sampling, first-order and total, no
        second order: N (k + 2) runs), Morris screening (N trajectories of
        k + 1 runs), or a Latin hypercube of N runs (no indices).
    parameters : tuple of StudyParameter
        The k sampled parameters, uniform on [low, high].
    samples : int
        N: Sobol' base samples (a power of 2 keeps the Sobol' sequence
        balanced), Morris trajectories, or the Latin hypercube's points (each
        of N equal bins of every range holds one).
    outputs : tuple of str
        Output names, expanded (see :func:`outputs.expand_outputs`).
    subject : dict
        What is evaluated: ``{"scenario": ..., "model": ...}`` (resolved scenario, and
        :meth:`Scenario.model_description`) or ``{"function": "module.name"}``.
    seed : int
        Seed of the sampling and of the bootstrap confidence intervals.
    levels : int
        Morris grid levels.
    """

    method: str
    parameters: tuple[StudyParameter, ...]
    samples: int
    outputs: tuple[str, ...]
    subject: dict
    seed: int = 0
    levels: int = 4

    def __post_init__(self):
        if self.method not in METHODS:
            raise StudyError(f"method = {self.method!r}: allowed values are {', '.join(map(repr, METHODS))}")
        if not isinstance(self.samples, int) or isinstance(self.samples, bool) or self.samples < 2:
            raise StudyError(
                f"samples = {self.samples!r}: expected an integer >= 2 (Sobol' base samples, Morris trajectories "
                "or Latin-hypercube points)"
            )
        if not isinstance(self.levels, int) or self.levels < 2 or self.levels % 2:
            raise StudyError(f"levels = {self.levels!r}: Morris needs an even number of grid levels >= 2")
        if not self.parameters:
            raise StudyError("parameters: a study needs at least one parameter")

    @property
    def group_size(self) -> int:
        """Runs per Saltelli block (k + 2) or Morris trajectory (k + 1): the units the estimators need whole;
        1 for a Latin hypercube, whose points stand alone."""
        if self.method == "latin":
            return 1
        return len(self.parameters) + (2 if self.method == "sobol" else 1)

    def problem(self) -> dict:
        """The SALib problem dictionary."""
        return {
            "num_vars": len(self.parameters),
            "names": [p.name for p in self.parameters],
            "bounds": [[p.low, p.high] for p in self.parameters],
        }

    def sample(self) -> np.ndarray:
        """The parameter sets, one row per run, from SALib's samplers (deterministic given the seed)."""
        if self.method == "latin":
            from scipy.stats import qmc

            # scipy's (not SALib's, which draws from numpy's global generator): a seeded Generator of its own,
            # and the sample benchmarks/rig_design.py drew before it ran through a study
            unit = qmc.LatinHypercube(d=len(self.parameters), seed=self.seed).random(self.samples)
            return qmc.scale(unit, [p.low for p in self.parameters], [p.high for p in self.parameters])
        require_package("SALib", f"a {self.method} study")
        if self.method == "sobol":
            from SALib.sample import sobol

            return sobol.sample(self.problem(), self.samples, calc_second_order=False, seed=self.seed)
        from SALib.sample import morris

        return morris.sample(self.problem(), self.samples, num_levels=self.levels, seed=self.seed)

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    def digest(self) -> str:
        return hashlib.sha256(self.to_json().encode()).hexdigest()


# ---------------------------------------------------------------------------
# evaluation (runs in the workers)
# ---------------------------------------------------------------------------


@lru_cache(maxsize=4)
def _model(n: int, basis: str, constraint: str, sheaves: tuple[int, ...]) -> Model:
    # one load per worker process; the study's parameters never change the model's structure
    return load_model(n, basis, constraint, sheaves)


#: the condensed runners of this process, by structure: a study's runs share one (see core.condensed_runs)
RUNNERS: dict[tuple, CondensedRuns] = {}


def _runner(model: Model, sc: Scenario) -> CondensedRuns:
    key = structure_key(sc)
    if key not in RUNNERS:
        if len(RUNNERS) >= 4:
            RUNNERS.pop(next(iter(RUNNERS)))
        RUNNERS[key] = CondensedRuns(model, sc)
    return RUNNERS[key]


@dataclass(frozen=True)
class SimulationEvaluator:
    """Parameter set -> output values by one simulation of the scenario (picklable, for the workers).

    ``reuse``: a condensed scenario's runs share their integrators and output maps (:class:`CondensedRuns`),
    built once per worker process; False runs every sample through :func:`simulate`, as one run would.
    """

    scenario: Scenario
    parameters: tuple[StudyParameter, ...]
    outputs: tuple[str, ...]
    reuse: bool = True

    def __call__(self, x: np.ndarray) -> np.ndarray:
        sc = apply_sample(self.scenario, self.parameters, x)
        spec = sc.model_spec()
        model = _model(spec["n"], spec["basis"], spec["constraint"], spec["sheaves"])
        # the runner is CVODES's: a Radau library is linked per actuation, which a study's samples change
        if self.reuse and sc.model.reduction == "condensed" and sc.solver.integrator == "cvodes":
            return evaluate_outputs(_runner(model, sc).run(sc), self.outputs)
        return evaluate_outputs(simulate(sc, model=model), self.outputs)


# ---------------------------------------------------------------------------
# the result Dataset
# ---------------------------------------------------------------------------


def _new_dataset(d: StudyDefinition, X: np.ndarray) -> xr.Dataset:
    n, k = X.shape
    ps = d.parameters
    ds = xr.Dataset(
        {
            "X": (("run", "parameter"), X),
            "Y": (("run", "output"), np.full((n, len(d.outputs)), np.nan)),
            "status": ("run", np.zeros(n, np.int8)),
            "reason": ("run", np.full(n, "", object)),
            "wall_s": ("run", np.full(n, np.nan)),
            "low": ("parameter", [p.low for p in ps]),
            "high": ("parameter", [p.high for p in ps]),
            "nominal": ("parameter", [p.nominal for p in ps]),
            "unit": ("output", [_unit(o, d) for o in d.outputs]),
        },
        coords={"run": np.arange(n), "parameter": [p.name for p in ps], "output": list(d.outputs)},
    )
    ds.X.attrs["long_name"] = "sampled parameter values (SI units, as the scenario)"
    ds.Y.attrs["long_name"] = "output values (NaN: not run or failed); units in `unit`"
    ds.status.attrs.update({"flag_values": np.array([PENDING, OK, FAILED], np.int8), "flag_meanings": STATUS_MEANINGS})
    ds.reason.attrs["long_name"] = "why the run failed ('' if it did not)"
    ds.wall_s.attrs.update({"units": "s", "long_name": "wall time of the run in its worker"})
    ds.attrs.update(
        {"title": "cableswing sensitivity study", "method": d.method, "definition": d.to_json(), "digest": d.digest()}
    )
    if "model" in d.subject:  # which model the runs use, beside the indices (also in the definition)
        ds.attrs["model"] = json.dumps(d.subject["model"])
    return ds


def _unit(name: str, d: StudyDefinition) -> str:
    return output_unit(name) if "scenario" in d.subject else ""


def _record(ds: xr.Dataset, batch: list[tuple]) -> int:
    """Store a batch's results; returns how many of its runs failed."""
    failed = 0
    for row, y, status, reason, wall in batch:
        if y is not None:
            ds.Y.values[row] = y
        ds.status.values[row] = status
        ds.reason.values[row] = reason
        ds.wall_s.values[row] = wall
        failed += status == FAILED
    return failed


def run_counts(ds: xr.Dataset) -> dict:
    """A study Dataset's runs in all, done (ok or failed) and failed."""
    s = ds.status.values
    return {"runs": int(s.size), "done": int((s != PENDING).sum()), "failed": int((s == FAILED).sum())}


def _checkpoint(ds: xr.Dataset, path: Path | None) -> None:
    if path is not None:
        ds.attrs.update({f"n_{k}": v for k, v in run_counts(ds).items()})
        write_netcdf(ds, path)


def _mismatch(stored: dict, wanted: dict) -> str:
    keys = sorted(k for k in {*stored, *wanted} if stored.get(k) != wanted.get(k))
    return ", ".join(keys) or "digest"


def _start(d: StudyDefinition, path: Path | None, resume: bool) -> xr.Dataset:
    """A fresh result Dataset, or the one in ``path`` when resuming the same study."""
    if path is None or not path.exists():
        return _new_dataset(d, d.sample())
    try:
        old = xr.load_dataset(path, engine="h5netcdf")
    except (OSError, ValueError) as exc:
        raise StudyError(f"{path}: exists but cannot be read as a study result ({exc}); move it away") from None
    counts = {k: int(old.attrs.get(f"n_{k}", -1)) for k in ("runs", "done", "failed")}
    if not resume:
        raise StudyError(
            f"{path} exists ({counts['done']} of {counts['runs']} runs done): pass resume=True "
            "(--resume) to continue it, or choose another output folder"
        )
    if old.attrs.get("digest") != d.digest():
        stored = json.loads(old.attrs.get("definition", "{}"))
        raise StudyError(
            f"{path} holds a different study (differs in: {_mismatch(stored, json.loads(d.to_json()))}); "
            "resume needs the same scenario, method, ranges, samples, outputs and seed, "
            "or choose another output folder"
        )
    old["reason"] = old.reason.astype(object)  # NetCDF strings come back fixed-width; runs write longer ones
    return old.drop_vars([v for v in old.data_vars if old[v].dims == ("output", "parameter")])


# ---------------------------------------------------------------------------
# analysis
# ---------------------------------------------------------------------------


def complete_rows(d: StudyDefinition, status: np.ndarray) -> tuple[np.ndarray, int]:
    """Rows of the groups (Saltelli blocks, Morris trajectories) whose runs all succeeded; how many groups failed."""
    ok = (status == OK).reshape(-1, d.group_size).all(axis=1)
    return np.repeat(ok, d.group_size), int((~ok).sum())


def _indices(d: StudyDefinition, X: np.ndarray, y: np.ndarray) -> dict:
    if d.method == "sobol":
        from SALib.analyze import sobol

        # SALib's Sobol' analysis ignores a seed of 0 (it tests `if seed:`) and then bootstraps unseeded, so the
        # confidence intervals would differ from run to run: offset it
        r = sobol.analyze(d.problem(), y, calc_second_order=False, seed=d.seed + 1)
    else:
        from SALib.analyze import morris

        r = morris.analyze(d.problem(), X, y, num_levels=d.levels, seed=d.seed)
    return {k: np.asarray(r[k], float) for k in INDICES[d.method]}


def analyse(ds: xr.Dataset, d: StudyDefinition, max_failed_fraction: float = 0.1) -> xr.Dataset:
    """Add the SALib indices (dims output, parameter) to a finished study; records what was used in ``analysis``."""
    rows, bad = complete_rows(d, ds.status.values)
    groups = ds.sizes["run"] // d.group_size
    if not INDICES[d.method]:
        ds.attrs["analysis"] = json.dumps(
            {
                "points": groups,
                "failed": bad,
                "note": f"no indices: a {d.method} study samples the ranges only; its outputs are Y per run",
            }
        )
        return ds
    info = {
        "groups": groups,
        "groups_used": groups - bad,
        "groups_dropped": bad,
        "group": "Saltelli block" if d.method == "sobol" else "Morris trajectory",
    }
    if bad > max_failed_fraction * groups or groups - bad < 2:
        info["note"] = (
            f"no indices: {bad} of {groups} groups have a failed run (more than "
            f"{max_failed_fraction:.0%}); narrow the ranges to where the model runs"
        )
        ds.attrs["analysis"] = json.dumps(info)
        return ds
    if bad:
        info["note"] = f"indices from the {groups - bad} complete groups only: conditional on the model running"
    X, Y = ds.X.values[rows], ds.Y.values[rows]
    per_output = [_indices(d, X, Y[:, j]) for j in range(len(d.outputs))]
    for name in INDICES[d.method]:
        ds[name] = (("output", "parameter"), np.array([r[name] for r in per_output]))
    ds.attrs["analysis"] = json.dumps(info)
    return ds


def has_indices(ds: xr.Dataset) -> bool:
    """Whether a study's result holds indices: not for a method without them, nor where too many runs failed."""
    names = INDICES[ds.attrs["method"]]
    return bool(names) and names[0] in ds


def plot_indices(ds: xr.Dataset, path: Path) -> Path:
    """Bar chart per output of the study's indices, with their confidence intervals."""
    counts = run_counts(ds)
    return plot_study_indices(ds, path, counts["runs"], counts["failed"])


# ---------------------------------------------------------------------------
# running a study
# ---------------------------------------------------------------------------


def _progress_bar(counts: dict, enabled: bool):
    from tqdm import tqdm

    bar = tqdm(
        total=counts["runs"],
        initial=counts["done"],
        unit="run",
        disable=None if enabled else True,  # none in a log (not a terminal)
        mininterval=0.5,
        bar_format="{l_bar}{bar}| {n}/{total} runs{postfix} [{elapsed}<{remaining}, {rate_fmt}]",
    )
    bar.set_postfix_str(f"{counts['failed']} failed", refresh=False)
    return bar


def run_definition(
    d: StudyDefinition,
    evaluate: Callable[[np.ndarray], np.ndarray],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    out: str | Path | None = None,
    progress: bool = True,
    resume: bool = False,
    checkpoint_s: float = 30.0,
    callback: Callable[[dict], None] | None = None,
    max_failed_fraction: float = 0.1,
) -> xr.Dataset:
    """Run (or resume) a study and analyse it.

    ``evaluate`` maps one parameter row to the output values; it must be
    picklable (a module-level function or :class:`SimulationEvaluator`)
    for the process and Dask backends.

    Parameters
    ----------
    workers : int
        Local worker processes, or the number of workers of ``scheduler="local"``.
    scheduler : str, optional
        ``"tcp://host:port"``: run on that Dask cluster; ``"local"``: start a
        Dask ``LocalCluster`` of ``workers`` single-threaded processes.
    out : path, optional
        Folder for ``study.nc`` (checkpointed) and ``indices.png``; None: keep nothing on disk.
    progress : bool
        Show a tqdm bar: runs done, failed, time left.
    resume : bool
        Continue the study in ``out`` (refused if it is another study); without
        it an existing result is never overwritten.
    checkpoint_s : float
        Longest time between two checkpoints of the result file, s.
    callback : callable, optional
        Called with ``{"runs", "done", "failed"}`` after each batch.
    max_failed_fraction : float
        Largest fraction of incomplete groups for which indices are still computed.

    Returns
    -------
    xarray.Dataset
        ``X`` (run, parameter), ``Y`` (run, output), ``status``, ``reason``,
        ``wall_s`` (run), the ranges, and the indices (output, parameter).
    """
    check_backend(workers, scheduler)
    folder = Path(out) if out is not None else None
    if folder is None:
        return _run(
            d, evaluate, None, workers, scheduler, progress, resume, checkpoint_s, callback, max_failed_fraction
        )
    check_writable(folder)
    with writer_lock(folder):  # a second study into the same folder is refused while this one runs
        return _run(
            d,
            evaluate,
            folder / RESULT_FILE,
            workers,
            scheduler,
            progress,
            resume,
            checkpoint_s,
            callback,
            max_failed_fraction,
        )


def _run(d, evaluate, path, workers, scheduler, progress, resume, checkpoint_s, callback, max_failed_fraction):
    from contextlib import closing

    ds = _start(d, path, resume)
    rows = np.flatnonzero(ds.status.values == PENDING)
    done_before = run_counts(ds)["done"]  # nothing new to keep: a refused backend leaves no file behind
    t0, last = time.perf_counter(), time.monotonic()
    with _progress_bar(run_counts(ds), progress) as bar:
        try:
            if rows.size:
                with closing(evaluate_rows(evaluate, ds.X.values, rows, workers, scheduler)) as batches:
                    for batch in batches:
                        _record(ds, batch)
                        interrupts.check()
                        bar.set_postfix_str(f"{run_counts(ds)['failed']} failed", refresh=False)
                        bar.update(len(batch))
                        if callback is not None:
                            callback(run_counts(ds))
                        if time.monotonic() - last >= checkpoint_s:
                            _checkpoint(ds, path)
                            last = time.monotonic()
        except BaseException:
            if run_counts(ds)["done"] > done_before:
                _checkpoint(ds, path)  # an interruption keeps every finished run
            raise
    wall = time.perf_counter() - t0
    from importlib.metadata import version

    ds.attrs.update(
        {
            "backend": backend_name(workers, scheduler),
            "wall_s": wall,
            "runs_per_s": rows.size / wall if wall > 0 else float("nan"),
            "salib_version": version("SALib"),
        }
    )
    ds = analyse(ds, d, max_failed_fraction)
    _checkpoint(ds, path)
    if path is not None and has_indices(ds):
        plot_indices(ds, path.parent / PLOT_FILE)
    return ds


def _parameters(ranges, sc: Scenario) -> tuple[StudyParameter, ...]:
    if isinstance(ranges, (str, Path)):
        return tuple(load_ranges(ranges, sc))
    if isinstance(ranges, Mapping):
        return tuple(parse_ranges(ranges, sc))
    if ranges and all(isinstance(p, StudyParameter) for p in ranges):
        parse_ranges({p.name: {"low": p.low, "high": p.high} for p in ranges}, sc)  # same checks
        return tuple(ranges)
    raise RangesError(
        f"ranges = {ranges!r}: expected a ranges file, a table {{name: {{low, high}} or "
        "{relative}}} or a list of StudyParameter"
    )


def scenario_study(
    scenario: Scenario,
    method: str = "sobol",
    ranges=None,
    samples: int = 64,
    outputs: Sequence[str] = ("peak_tension",),
    seed: int = 0,
    levels: int = 4,
) -> tuple[StudyDefinition, SimulationEvaluator]:
    """The definition of a study of a scenario's outputs, and the function that evaluates one sample.

    Checked here, before any run: the method, the ranges (names and values),
    the outputs, the sample size and the seed. ``ranges`` is a ranges name or
    TOML file, its table, or a list of :class:`StudyParameter`
    (:mod:`cableswing.config.ranges`); :func:`run_definition` runs it.
    """
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise StudyError(f"seed = {seed!r}: expected an integer >= 0")
    if INDICES.get(method):  # SALib samples and analyses; a Latin hypercube needs neither (scipy's sampler)
        require_package("SALib", f"a {method} study")
    # a shaper is part of the rig's design: tuned once, to the nominal rig's modes, and held while the study
    # varies the rig under it; the integrator is the one "auto" names for a study
    problem = resolve(scenario, purpose="study")
    scenario = problem.scenario
    params = _parameters(ranges, scenario)
    names = tuple(expand_outputs(outputs, scenario.model.m, scenario.t_end))
    subject = {"scenario": scenario.to_dict(), "model": scenario.model_description("study")}
    d = StudyDefinition(method, params, samples, names, subject, seed, levels)
    if scenario.solver.method == "ode":  # the runs on what the record says: "auto" resolved for a study
        scenario = scenario.replace(integrator=problem.path.integrator)
    return d, SimulationEvaluator(scenario, params, names)


def run_function(
    evaluate: Callable[[np.ndarray], np.ndarray],
    parameters: Sequence[StudyParameter],
    outputs: Sequence[str],
    method: str = "sobol",
    samples: int = 64,
    *,
    seed: int = 0,
    levels: int = 4,
    **options,
) -> xr.Dataset:
    """The same study machinery for any function of the parameters (test functions, surrogates).

    ``evaluate`` maps one row of parameter values to ``len(outputs)`` values;
    ``options`` are those of :func:`run_definition`.
    """
    subject = {"function": f"{evaluate.__module__}.{evaluate.__qualname__}"}
    d = StudyDefinition(method, tuple(parameters), samples, tuple(outputs), subject, seed, levels)
    return run_definition(d, evaluate, **options)

"""The global sensitivity study as one object: a scenario, parameter ranges, a method; run on any backend.

Like the other drivers, :class:`Study` is built cheaply (no model is loaded, nothing runs); :meth:`Study.run`
does the runs and returns a :class:`StudyResult`, which saves (one folder, whole or not at all) and plots itself.

Examples
--------
>>> import cableswing as cs
>>> st = cs.Study(cs.load_case("paper-swing").replace(n=2, t_end=0.5, eta=1e-4),
...               ranges={"m_c": {"relative": 0.1}, "E": {"relative": 0.1}}, method="morris", samples=2)
>>> res = st.run(progress=False)
>>> res.ds.parameter.values.tolist(), res.ds.sizes["run"], res.summary()["failed"]
(['m_c', 'E'], 6, 0)
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import xarray as xr

from .analysis.global_sensitivity import (
    PLOT_FILE,
    RESULT_FILE,
    has_indices,
    plot_indices,
    run_counts,
    run_definition,
    scenario_study,
)
from .analysis.study_backends import FAILED, check_backend
from .config.cases import as_scenario
from .config.scenario import Scenario
from .io.result_folder import check_writable, result_folder
from .io.results import write_netcdf

#: the indices a summary shows per method: the main one and its spread (none for a Latin hypercube)
SHOWN = {"sobol": ("S1", "ST"), "morris": ("mu_star", "sigma"), "latin": ()}


class StudyResult:
    """A study's result: ``ds`` (xarray: runs, ranges, indices), :meth:`summary`, :meth:`save` and :meth:`plot`.

    ``folder``: where the run kept its checkpointed result (``Study.run(out=...)``), None if nowhere.
    """

    def __init__(self, ds: xr.Dataset, folder: Path | None = None):
        self.ds, self.folder = ds, folder

    @property
    def method(self) -> str:
        return self.ds.attrs["method"]

    def has_indices(self) -> bool:
        """False for a Latin hypercube, and where too many runs failed for an analysis
        (``summary()["analysis"]["note"]`` says why)."""
        return has_indices(self.ds)

    def counts(self) -> dict:
        """Runs in all, done (ok or failed) and failed."""
        return run_counts(self.ds)

    def summary(self) -> dict:
        """Runs, failures (up to 5, with their reasons), time and backend, the analysis note, the indices per
        output and parameter (``SHOWN`` and their confidence intervals) and the model: what the CLI prints."""
        ds = self.ds
        failed = [int(r) for r in (ds.status.values == FAILED).nonzero()[0]]
        names = [n for name in SHOWN[self.method] for n in (name, f"{name}_conf") if n in ds]
        indices = {
            str(out): {
                "unit": str(ds.unit.sel(output=out).values),
                "parameters": {
                    str(par): {n: float(ds[n].sel(output=out, parameter=par)) for n in names}
                    for par in ds.parameter.values
                },
            }
            for out in ds.output.values
        }
        return {
            "method": self.method,
            "runs": ds.sizes["run"],
            "failed": len(failed),
            "failures": [{"run": r, "reason": str(ds.reason.values[r])} for r in failed[:5]],
            "wall_s": float(ds.attrs["wall_s"]),
            "backend": ds.attrs["backend"],
            "runs_per_s": float(ds.attrs["runs_per_s"]),
            "analysis": json.loads(ds.attrs["analysis"]),
            "indices": indices if self.has_indices() else {},
            "model": json.loads(ds.attrs["model"]) if "model" in ds.attrs else None,
        }

    def files(self) -> list[Path]:
        """What the run kept in its ``folder``: study.nc, and indices.png if there are indices."""
        if self.folder is None:
            return []
        return [self.folder / name for name in ([RESULT_FILE, PLOT_FILE] if self.has_indices() else [RESULT_FILE])]

    def plot(self, folder: str | Path) -> list[Path]:
        """indices.png in ``folder``: the indices per output with their confidence intervals (none without
        indices)."""
        return [plot_indices(self.ds, Path(folder) / PLOT_FILE)] if self.has_indices() else []

    def write(self, folder: Path) -> list[Path]:
        """study.nc and the plot into an existing ``folder``; :meth:`save` wraps it in a results folder."""
        ds = self.ds.copy()
        ds.attrs.update({f"n_{k}": v for k, v in self.counts().items()})  # as a checkpoint records them
        return [write_netcdf(ds, Path(folder) / RESULT_FILE), *self.plot(folder)]

    def save(self, folder: str | Path) -> list[Path]:
        """study.nc and indices.png (the files of ``cableswing study``) as one folder: it appears whole or not
        at all, replacing the old one; ``Study.run(out=folder, resume=True)`` continues from it."""
        with result_folder(Path(folder)) as tmp:
            names = [p.name for p in self.write(tmp)]
        return [Path(folder) / name for name in names]


class Study:
    """Sobol' or Morris indices of a scenario's outputs over parameter ranges, or the outputs at a Latin
    hypercube's points (``method="latin"``: a design search; no indices, ``res.ds.Y`` per point ``res.ds.X``).

    Parameters
    ----------
    scenario : Scenario, str or dict
        The scenario every run starts from (a case name, scenario file or scenario table is loaded).
    ranges : str, path, mapping or list of StudyParameter
        A shipped ranges name (``"paper-swing"``), a ranges TOML file, its table, or the parameters.
    method : {"sobol", "morris", "latin"}
    samples : int
        Sobol' base samples N (N (k + 2) runs), Morris trajectories (N (k + 1) runs) or Latin-hypercube
        points (N runs: each of N equal bins of every range holds one point); at least 2.
    outputs : sequence of str
        Output names (``peak_tension``, ``tension_range_2``, ``peak_roll``, ``tension_range_after:2``, ...).
    seed : int
        Sampling and bootstrap seed (a Latin hypercube's sample is the same for the same seed).
    """

    result_file = RESULT_FILE

    def __init__(
        self,
        scenario: Scenario,
        ranges,
        method: str = "sobol",
        samples: int = 64,
        outputs: Sequence[str] = ("peak_tension",),
        seed: int = 0,
        levels: int = 4,
    ):
        self.scenario, self.ranges, self.method = as_scenario(scenario), ranges, method
        self.samples, self.outputs, self.seed, self.levels = samples, tuple(outputs), seed, levels

    def run(self, **options) -> StudyResult:
        """Run every sample; ``options`` as :func:`~cableswing.analysis.global_sensitivity.run_definition`'s.

        ``workers=K`` local processes, or a Dask ``scheduler`` (``"tcp://host:8786"``, ``"local"``);
        ``out`` keeps study.nc (checkpointed) and indices.png; ``resume=True`` continues a study there.
        Scripts with ``workers > 1`` need the usual ``if __name__ == "__main__":`` guard: workers are spawned.
        """
        # the backend and the folder are refused before the definition, which may tune a shaper on the model
        check_backend(options.get("workers", 1), options.get("scheduler"))
        folder = Path(options["out"]) if options.get("out") is not None else None
        if folder is not None:
            check_writable(folder)
        d, evaluate = scenario_study(
            self.scenario, self.method, self.ranges, self.samples, self.outputs, self.seed, self.levels
        )
        return StudyResult(run_definition(d, evaluate, **options), folder)

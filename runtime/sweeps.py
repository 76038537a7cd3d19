"""The sweep drivers: linear against exact constraints over the amplitude, and convergence in the number of modes.

Like :class:`~cableswing.simulation.Simulation`, each is built from a scenario
and its options, which are checked there (no run); :meth:`run` does the runs
and returns a result that saves (``save``: one folder, whole or not at all)
and plots itself.

Examples
--------
>>> import cableswing as cs
>>> st = cs.ConvergenceStudy(cs.load_case("paper-swing"), modes=[1, 2], bases=["paper"], simulate=False)
>>> res = st.run(progress=None)
>>> [p["n"] for p in res.points], res.points[1]["relative_error"]["bounce"] < res.points[0]["relative_error"]["bounce"]
([1, 2], True)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from .analysis.amplitude_sweep import AMPLITUDES, amplitude_study, check_amplitude_study, first_departures
from .analysis.convergence_sweep import MODES, check_convergence_study, convergence_study
from .analysis.sweep_runs import to_json
from .config.cases import as_scenario
from .config.model_section import BASES
from .config.scenario import Scenario
from .io.analysis_figures import plot_amplitude_study, plot_convergence_errors, plot_convergence_histories
from .io.atomic import atomic_path
from .io.result_folder import result_folder

AMPLITUDE_FILE, AMPLITUDE_FIGURE = "amplitude_study.json", "amplitude_study.png"
CONVERGENCE_FILE = "convergence.json"
CONVERGENCE_FIGURES = ("convergence_errors.png", "convergence_histories.png")


class SweepResult:
    """What the sweep results share: the record (:meth:`to_dict`, :meth:`to_json`) and :meth:`save`."""

    record_file = ""

    def __init__(self, scenario: Scenario, overrides: Sequence[str]):
        self.scenario, self.overrides = scenario, list(overrides)

    def to_dict(self) -> dict:
        raise NotImplementedError

    def to_json(self) -> str:
        """The record as JSON, non-finite numbers as null (what :meth:`save` writes)."""
        return to_json(self.to_dict())

    def plot(self, folder: str | Path) -> list[Path]:
        raise NotImplementedError

    def write(self, folder: Path) -> list[Path]:
        """The plots and the record into an existing ``folder``; :meth:`save` wraps it in a results folder."""
        files = self.plot(folder)
        with atomic_path(Path(folder) / self.record_file) as tmp:
            tmp.write_text(self.to_json())
        return [*files, Path(folder) / self.record_file]

    def save(self, folder: str | Path) -> list[Path]:
        """The plots and the record as one folder: it appears whole or not at all, replacing the old one."""
        with result_folder(Path(folder)) as tmp:
            names = [p.name for p in self.write(tmp)]
        return [Path(folder) / name for name in names]


class AmplitudeStudyResult(SweepResult):
    """Per amplitude (``rows``): the linear and exact runs' measures and relative differences, or their errors."""

    record_file = AMPLITUDE_FILE

    def __init__(self, scenario: Scenario, rows: list[dict], overrides: Sequence[str] = ()):
        super().__init__(scenario, overrides)
        self.rows = rows

    def first_departures(self) -> dict[str, float | None]:
        """m: per measure, the smallest amplitude at which linear and exact differ by more than 1 % (None: none)."""
        return first_departures(self.rows)

    def to_dict(self) -> dict:
        return {
            "rows": self.rows,
            "first_amplitude_over_1_percent": self.first_departures(),
            "overrides": self.overrides,
        }

    def plot(self, folder: str | Path) -> list[Path]:
        """amplitude_study.png in ``folder``: the relative differences against the amplitude."""
        return [plot_amplitude_study(self.rows, Path(folder) / AMPLITUDE_FIGURE)]


class ConvergenceStudyResult(SweepResult):
    """Per (basis, n) (``points``): the errors against the exact values, and the runs (``runs``) if simulated."""

    record_file = CONVERGENCE_FILE

    def __init__(self, scenario: Scenario, study: dict, overrides: Sequence[str] = ()):
        super().__init__(scenario, overrides)
        self.points, self.runs, self.tension_reference = study["points"], study["runs"], study["tension_reference"]

    def to_dict(self) -> dict:
        """The record; the runs' Datasets are left out of its JSON."""
        keys = ("points", "runs", "tension_reference")
        return {k: getattr(self, k) for k in keys} | {"overrides": self.overrides}

    def plot(self, folder: str | Path) -> list[Path]:
        """convergence_errors.png, and convergence_histories.png if the points were simulated, in ``folder``."""
        errors, histories = (Path(folder) / name for name in CONVERGENCE_FIGURES)
        files = [plot_convergence_errors(self.to_dict(), errors)]
        if self.runs:
            files.append(plot_convergence_histories(self.to_dict(), histories))
        return files


class AmplitudeStudy:
    """Linear against exact constraints on the DAE path, at each actuator amplitude (m) of ``amplitudes``.

    ``key`` names the amplitudes in messages (the command line's ``--amplitudes``); ``overrides``: the
    ``--set`` texts the scenario was made with, kept in the record. The amplitudes and the scenario are
    checked here, before any run.
    """

    def __init__(
        self,
        scenario: Scenario | str | Path | dict,
        amplitudes: Sequence[float] = AMPLITUDES,
        key: str = "amplitudes",
        overrides: Sequence[str] = (),
    ):
        self.scenario = as_scenario(scenario)
        self.amplitudes = check_amplitude_study(self.scenario, amplitudes, key)
        self.overrides = list(overrides)

    @property
    def folder(self) -> Path:
        """The default results folder: results/<scenario>-amplitude."""
        return Path(f"results/{self.scenario.name}-amplitude")

    def run(self, progress: Callable[[str], None] | None = print) -> AmplitudeStudyResult:
        """Both runs at every amplitude; ``progress`` gets a line per amplitude (None: quiet)."""
        rows = amplitude_study(self.scenario, self.amplitudes, progress=progress)
        return AmplitudeStudyResult(self.scenario, rows, self.overrides)


class ConvergenceStudy:
    """For every basis of ``bases`` and n of ``modes``: the modal and static errors against the exact values,
    and (``simulate``) a run, whose tension range is compared with that of the finest model.

    ``keys`` name the modes and the bases in messages; ``overrides`` as for :class:`AmplitudeStudy`. The
    values, the scenario and the models' presence are checked here, before any run.
    """

    def __init__(
        self,
        scenario: Scenario | str | Path | dict,
        modes: Sequence[int] = MODES,
        bases: Sequence[str] = BASES,
        simulate: bool = True,
        keys: tuple[str, str] = ("modes", "bases"),
        overrides: Sequence[str] = (),
    ):
        self.scenario = as_scenario(scenario)
        self.modes, self.bases = check_convergence_study(self.scenario, modes, bases, keys)
        self.simulate, self.overrides = simulate, list(overrides)

    @property
    def folder(self) -> Path:
        """The default results folder: results/<scenario>-converge."""
        return Path(f"results/{self.scenario.name}-converge")

    def run(self, progress: Callable[[str], None] | None = print) -> ConvergenceStudyResult:
        """Every point (and its run); ``progress`` gets a line per point (None: quiet)."""
        study = convergence_study(self.scenario, self.modes, self.bases, self.simulate, progress)
        return ConvergenceStudyResult(self.scenario, study, self.overrides)

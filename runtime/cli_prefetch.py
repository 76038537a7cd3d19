"""What ``cableswing simulate`` loads beside its run: the plotting and NetCDF modules, and a converged reference
measured before.

A run spends most of its wall time outside the interpreter: the C compiler is a process of its own, and the
integration is one C call per segment, which releases the GIL. A thread started before the run does this other
work in that time, on the second core, instead of after it (``make demo``: the figure modules' imports and the
shipped reference's read, ``benchmarks/demo_phases.py``).
"""

from __future__ import annotations

import threading

from .analysis.converged import ConvergedReference, measured_reference
from .config.scenario import Scenario


class Prefetch:
    """Started at once; :meth:`converged` waits for it.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario, whose converged reference is read if it was measured before.
    plots : bool
        Import the figure modules (matplotlib).
    converged : bool
        Read the converged reference.
    """

    def __init__(self, scenario: Scenario, plots: bool, converged: bool):
        self._reference: ConvergedReference | None = None
        # a daemon: an interrupted run exits without waiting for a read it no longer needs
        self._thread = threading.Thread(
            target=self._work, args=(scenario, plots, converged), name="cableswing-prefetch", daemon=True
        )
        self._thread.start()

    def _work(self, scenario: Scenario, plots: bool, converged: bool) -> None:
        try:
            import h5netcdf  # noqa: F401  (what write_netcdf opens)

            if plots:
                import matplotlib.backends.backend_agg  # noqa: F401

                from .io import comparison_figures, result_figures  # noqa: F401
            if converged:
                self._reference = measured_reference(scenario)
        except Exception:  # noqa: BLE001  (the run's own path meets the same failure, and reports it there)
            self._reference = None

    def converged(self) -> ConvergedReference | None:
        """The converged reference read beside the run, or None (not asked for, not measured before, or failed)."""
        self._thread.join()
        return self._reference

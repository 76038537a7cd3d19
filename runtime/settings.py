"""The environment variables cableswing reads, in one place.

=========================  ==========================================================================
``CABLESWING_GENERATED``   folder of generated models (default: the installed ``cableswing.generated``)
``CABLESWING_MODEL_PATH``  more folders of models, separated like ``PATH`` (models generated with
                           ``python -m cableswing.modeling.generate --out DIR``, e.g. n = 16)
``CABLESWING_CACHE``       folder of compiled libraries (default ``$XDG_CACHE_HOME/cableswing/compiled``,
                           else ``~/.cache/cableswing/compiled``)
``CABLESWING_REFERENCES``  folder of measured converged references (default
                           ``$XDG_CACHE_HOME/cableswing/references``, else ``~/.cache/cableswing/references``)
``CABLESWING_NO_COMPILE``  any non-empty value: never compile; CasADi's virtual machine evaluates
``CC``                     the C compiler (default ``cc``, then ``gcc`` on ``PATH``)
``OPENBLAS_NUM_THREADS``   set to 1 unless the user set it (see below)
=========================  ==========================================================================

Each is read when it is used, not at import, so a test or a script can set it first.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

# CVODES factorises its Newton matrices (about 100 x 100) with the OpenBLAS that CasADi bundles and loads with its
# LAPACK plugin, on first use; at that size OpenBLAS's threads cost more than they save: compare the integration
# time that `OPENBLAS_NUM_THREADS=2 .venv/bin/cableswing simulate --case paper-swing --set n=12 --set eta=1e-4
# --set t_end=2 --set integrator=cvodes --no-plots --out DIR` prints with the same at 1. Set when cableswing is
# imported, before the plugin loads; a value the user has set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def generated_dir(default: Path) -> Path:
    """``CABLESWING_GENERATED``, else ``default``."""
    return Path(os.environ.get("CABLESWING_GENERATED", default))


def model_path() -> list[Path]:
    """The folders of ``CABLESWING_MODEL_PATH``, in order."""
    return [Path(d) for d in os.environ.get("CABLESWING_MODEL_PATH", "").split(os.pathsep) if d]


def cache_dir() -> Path:
    """Folder of compiled libraries."""
    root = os.environ.get("CABLESWING_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "cableswing" / "compiled"


def reference_dir() -> Path:
    """Folder of measured converged references (``CABLESWING_REFERENCES``, default beside the compiled
    libraries): results keyed by a hash of what produced them, so a repeated comparison runs nothing."""
    root = os.environ.get("CABLESWING_REFERENCES")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "cableswing" / "references"


def compile_disabled() -> bool:
    return bool(os.environ.get("CABLESWING_NO_COMPILE"))


def c_compiler() -> str | None:
    """``CC``, else ``cc`` or ``gcc`` on ``PATH``; None when there is none."""
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


def python_command() -> str:
    """How to run this Python in a hint: the venv's, as the user would type it, when it is one."""
    exe = Path(sys.executable)
    try:
        return str(exe.relative_to(Path.cwd()))
    except ValueError:
        return str(exe)

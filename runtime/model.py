"""Load a generated model: its manifest and its CasADi functions.

The runtime reads what ``cableswing.modeling`` wrote into ``generated/`` and
never imports SymPy. A model that is missing, or was generated from other
modeling sources than the ones installed, is refused with the command that
regenerates it.

Examples
--------
>>> model = load_model(n=2, basis="paper", constraint="linear")
>>> model.n_q, model.m
(14, 4)
>>> model.functions["mass_matrix"].name()
'mass_matrix'
"""
from __future__ import annotations

import gzip
import json
import os
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import casadi as ca
import numpy as np

from ..generated import FORMAT_VERSION, GENERATED_DIR, REGENERATE_HINT, model_name, source_hash

PAPER_SHEAVES = (3, 3, 3, 3)


class ModelNotFoundError(FileNotFoundError):
    """The requested model has not been generated."""


class StaleModelError(RuntimeError):
    """The generated model does not come from the installed modeling sources."""


def generated_dir() -> Path:
    return Path(os.environ.get("CABLESWING_GENERATED", GENERATED_DIR))


def model_dirs() -> list[Path]:
    """Where models are looked up, in order: generated_dir(), then CABLESWING_MODEL_PATH.

    CABLESWING_MODEL_PATH lists extra folders (separated like PATH) that hold
    models generated with ``--out``, e.g. n = 16 for a convergence study,
    without adding them to the committed set.
    """
    extra = [Path(d) for d in os.environ.get("CABLESWING_MODEL_PATH", "").split(os.pathsep) if d]
    return [generated_dir(), *extra]


def available_models(root: Path | None = None) -> list[str]:
    root = Path(root or generated_dir())
    return sorted(p.parent.name for p in root.glob("*/manifest.json"))


def _generate_command(n, basis, constraint, sheaves) -> str:
    return (f"python -m cableswing.modeling.generate --n {n} --basis {basis} --constraint {constraint} "
            f"--sheaves {','.join(map(str, sheaves))}")


@dataclass
class Model:
    """A generated model: manifest, functions, and the names of its coordinates and parameters."""

    path: Path
    manifest: dict
    functions: dict[str, ca.Function] = field(repr=False)
    #: functions the runtime builds from the generated ones, kept with the model that they belong to
    cache: dict = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        return self.manifest["name"]

    @property
    def n_q(self) -> int:
        return self.manifest["n_q"]

    @property
    def m(self) -> int:
        return self.manifest["cables"]

    @property
    def n_b(self) -> int:
        """Modal coordinates per cable."""
        return len(self.manifest["basis_functions"])

    @property
    def constraint(self) -> str:
        return self.manifest["constraint"]

    @cached_property
    def q_names(self) -> list[str]:
        return [c["name"] for c in self.manifest["q"]]

    @cached_property
    def p_names(self) -> list[str]:
        return [p["name"] for p in self.manifest["p"]]

    @cached_property
    def dependent(self) -> np.ndarray:
        return np.asarray(self.manifest["dependent_coordinates"], dtype=int)

    def cable_block(self, i: int) -> slice:
        """Slice of q holding cable i's modal coordinates (0-based i)."""
        return slice(i * self.n_b, (i + 1) * self.n_b)

    def __getitem__(self, name: str) -> ca.Function:
        return self.functions[name]


def _check_fresh(manifest: dict, path: Path) -> None:
    if manifest.get("format") != FORMAT_VERSION:
        raise StaleModelError(f"model {path.name} has format {manifest.get('format')}, the runtime reads "
                              f"format {FORMAT_VERSION}: {REGENERATE_HINT}")
    current = source_hash()
    if current is not None and manifest["source_hash"] != current and not os.environ.get("CABLESWING_ALLOW_STALE"):
        raise StaleModelError(
            f"model {path.name} was generated from other modeling sources than the installed ones "
            f"(hash {manifest['source_hash'][:12]} vs {current[:12]}): {REGENERATE_HINT}; "
            "set CABLESWING_ALLOW_STALE=1 to use it anyway")


def load_model_dir(path: Path, check: bool = True) -> Model:
    path = Path(path)
    manifest = json.loads((path / "manifest.json").read_text())
    if check:
        _check_fresh(manifest, path)
    functions = {}
    for name, info in manifest["functions"].items():
        with gzip.open(path / info["file"], "rt") as fh:
            functions[name] = ca.Function.deserialize(fh.read())
    return Model(path, manifest, functions)


def load_model(n: int = 10, basis: str = "paper", constraint: str = "linear",
               sheaves: tuple[int, ...] = PAPER_SHEAVES, root: Path | None = None) -> Model:
    """Load the generated model for these structural choices.

    Looks in ``root`` if given, else in :func:`model_dirs`.

    Raises
    ------
    ModelNotFoundError
        If it has not been generated; the message gives the command that generates it.
    StaleModelError
        If it was generated from other modeling sources than the installed ones.
    """
    sheaves = tuple(int(s) for s in sheaves)
    name = model_name(n, basis, constraint, sheaves)
    roots = [Path(root)] if root else model_dirs()
    for folder in roots:
        if (folder / name / "manifest.json").exists():
            return load_model_dir(folder / name)
    raise ModelNotFoundError(f"model {name} is not generated in {', '.join(map(str, roots))}: run "
                             f"`{_generate_command(n, basis, constraint, sheaves)}` "
                             "(`make model` writes the default set; add `--out DIR` and list DIR in "
                             "CABLESWING_MODEL_PATH to keep it out of generated/)")

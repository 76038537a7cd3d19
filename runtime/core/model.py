"""Load a generated model: its manifest and its CasADi functions.

The runtime reads what ``cableswing.modeling`` wrote into ``generated/`` and
never imports SymPy. A model that is missing is refused with the command that
generates it; one whose files do not match the digests written with them
(edited, truncated, missing) is refused naming the file, with the command
that regenerates it.

Whether the committed models are what the modeling code produces today is
not checked here but by the test that regenerates one and compares the bytes
(tests/test_generated.py): a docstring edit in ``modeling/`` then refuses
nothing, and an edit that changes the output fails that test until
``make model`` is run.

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
import hashlib
import json
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import casadi as ca
import numpy as np

from .. import settings
from ..config.model_section import DEFAULT_BASIS, DEFAULT_N
from ..errors import CableswingError
from ..generated import (
    FORMAT_VERSION,
    GENERATED_DIR,
    MANIFEST,
    MANIFEST_DIGEST,
    REGENERATE_HINT,
    file_digest,
    model_name,
)

PAPER_SHEAVES = (3, 3, 3, 3)


class ModelNotFoundError(CableswingError, FileNotFoundError):
    """The requested model has not been generated."""


class CorruptModelError(CableswingError, RuntimeError):
    """A generated model's files do not match their digests, or it has another format than the runtime reads."""


def generated_dir() -> Path:
    return settings.generated_dir(GENERATED_DIR)


def model_dirs() -> list[Path]:
    """Where models are looked up, in order: generated_dir(), then CABLESWING_MODEL_PATH.

    CABLESWING_MODEL_PATH lists extra folders (separated like PATH) that hold
    models generated with ``--out``, e.g. n = 16 for a convergence study,
    without adding them to the committed set.
    """
    return [generated_dir(), *settings.model_path()]


def available_models(root: Path | None = None) -> list[str]:
    root = Path(root or generated_dir())
    return sorted(p.parent.name for p in root.glob(f"*/{MANIFEST}"))


def _generate_command(n, basis, constraint, sheaves) -> str:
    return (
        f"{settings.python_command()} -m cableswing.modeling.generate --n {n} --basis {basis} "
        f"--constraint {constraint} "
        f"--sheaves {','.join(map(str, sheaves))}"
    )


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

    @property
    def parameters(self) -> list[dict]:
        """The manifest's parameter entries (name, quantity, unit, description, cable, sheave), in vector order."""
        return self.manifest["p"]

    @cached_property
    def pose_names(self) -> list[str]:
        """The platform's coordinates (x, y, z, alpha, beta, gamma), as the manifest names them."""
        return [c["name"] for c in self.manifest["q"] if "cable" not in c]

    def parameter_index(self, quantity: str, cable: int | None = None, sheave: int | None = None) -> int:
        """Position in the parameter vector of ``quantity`` (of 1-based ``cable`` and ``sheave``)."""
        for k, e in enumerate(self.parameters):
            if (e["quantity"], e.get("cable"), e.get("sheave")) == (quantity, cable, sheave):
                return k
        raise KeyError(f"model {self.name} has no parameter {quantity!r} (cable {cable}, sheave {sheave})")

    def joint_positions(self, p) -> np.ndarray:
        """Joint positions b_i in body axes from the parameter vector ``p``: (m, 3) [m]."""
        return np.array([[p[self.parameter_index(f"joint_{ax}", i)] for ax in "xyz"] for i in range(1, self.m + 1)])

    def parameter_indices(self, quantity: str) -> list[int]:
        """Positions of every entry of ``quantity`` (for example ``eta``: one per cable)."""
        return [k for k, e in enumerate(self.parameters) if e["quantity"] == quantity]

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


def _regenerate_hint(path: Path) -> str:
    if path.parent.resolve() == GENERATED_DIR.resolve():
        return REGENERATE_HINT
    m = _MODEL_NAME.fullmatch(path.name)
    if not m:
        return f"regenerate it with `{settings.python_command()} -m cableswing.modeling.generate --out {path.parent}`"
    sheaves = m["sheaves"].split(".") * (int(m["m"]) if "." not in m["sheaves"] else 1)
    return f"regenerate it: `{_generate_command(m['n'], m['basis'], m['constraint'], sheaves)} --out {path.parent}`"


_MODEL_NAME = re.compile(r"m(?P<m>\d+)s(?P<sheaves>[\d.]+)-(?P<basis>\w+)-n(?P<n>\d+)-(?P<constraint>\w+)")


def _read_manifest(path: Path) -> dict:
    where = path / MANIFEST
    try:
        raw = where.read_bytes()
        recorded = (path / MANIFEST_DIGEST).read_text().split()[0]
    except (OSError, IndexError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else "empty or not text"
        raise CorruptModelError(
            f"model {path.name}: cannot read {MANIFEST_DIGEST if where.exists() else MANIFEST} "
            f"({reason}); {_regenerate_hint(path)}"
        ) from None
    if hashlib.sha256(raw).hexdigest() != recorded:
        raise CorruptModelError(
            f"model {path.name}: {where} does not match the digest written with it "
            f"({MANIFEST_DIGEST}): it was edited or damaged; {_regenerate_hint(path)}"
        )
    manifest = json.loads(raw)
    if manifest.get("format") != FORMAT_VERSION:
        raise CorruptModelError(
            f"model {path.name} has format {manifest.get('format')}, the runtime reads "
            f"format {FORMAT_VERSION}: {_regenerate_hint(path)}"
        )
    return manifest


def _read_function(path: Path, manifest: dict, name: str) -> ca.Function:
    file = path / manifest["functions"][name]["file"]
    digest = file_digest(file) if file.is_file() else None
    if digest != manifest["files"].get(file.name):
        what = "is missing" if digest is None else "does not match the digest in its manifest"
        raise CorruptModelError(f"model {path.name}: {file} {what}; {_regenerate_hint(path)}")
    return ca.Function.deserialize(gzip.decompress(file.read_bytes()).decode())


def load_model_dir(path: Path) -> Model:
    """The model in folder ``path``, every file checked against its digest."""
    path = Path(path)
    manifest = _read_manifest(path)
    functions = {name: _read_function(path, manifest, name) for name in manifest["functions"]}
    return Model(path, manifest, functions)


def model_digest(n: int, basis: str, constraint: str, sheaves) -> str | None:
    """The SHA-256 of this model's manifest (which holds every file's) where :func:`model_dirs` first has it,
    None when it is not generated; nothing is loaded or checked: what keys a result computed with it."""
    name = model_name(n, basis, constraint, tuple(int(s) for s in sheaves))
    for folder in model_dirs():
        if (folder / name / MANIFEST).exists():
            return (folder / name / MANIFEST_DIGEST).read_text().split()[0]
    return None


def model_available(n: int, basis: str, constraint: str, sheaves) -> bool:
    """Whether this model is generated in one of :func:`model_dirs` (nothing is loaded)."""
    return model_digest(n, basis, constraint, sheaves) is not None


def require_models(specs) -> None:
    """Refuse, before any work, a list of (n, basis, constraint, sheaves) of which some are not generated;
    the message gives the command that generates all of them."""
    missing = []
    for n, basis, constraint, sheaves in specs:
        if not model_available(n, basis, constraint, sheaves):
            missing.append((n, basis, constraint, tuple(sheaves)))
    if missing:
        names = ", ".join(model_name(*m) for m in missing)
        ns = ",".join(sorted({str(m[0]) for m in missing}, key=int))
        bases = ",".join(sorted({m[1] for m in missing}))
        n0, _, constraint, sheaves = missing[0]
        cmd = _generate_command(ns, bases, constraint, sheaves) + " --out DIR"
        raise ModelNotFoundError(
            f"models {names} are not generated: run `{cmd}` and list DIR in CABLESWING_MODEL_PATH (nothing was run)"
        )


def load_model(
    n: int | None = None,
    basis: str = DEFAULT_BASIS,
    constraint: str = "linear",
    sheaves: tuple[int, ...] = PAPER_SHEAVES,
    root: Path | None = None,
) -> Model:
    """Load the generated model for these structural choices.

    The defaults are a scenario's (:mod:`cableswing.config.model_section`): the enriched basis, and ``n``
    the basis's own default (1 enriched, 10 paper). Looks in ``root`` if given, else in :func:`model_dirs`.

    Raises
    ------
    ModelNotFoundError
        If it has not been generated; the message gives the command that generates it.
    CorruptModelError
        If a file of it does not match its digest.
    """
    sheaves = tuple(int(s) for s in sheaves)
    n = DEFAULT_N.get(basis, DEFAULT_N[DEFAULT_BASIS]) if n is None else n
    name = model_name(n, basis, constraint, sheaves)
    roots = [Path(root)] if root else model_dirs()
    for folder in roots:
        if (folder / name / MANIFEST).exists():
            return load_model_dir(folder / name)
    raise ModelNotFoundError(
        f"model {name} is not generated in {', '.join(map(str, roots))}: run "
        f"`{_generate_command(n, basis, constraint, sheaves)}` "
        "(`make model` writes the default set; add `--out DIR` and list DIR in "
        "CABLESWING_MODEL_PATH to keep it out of generated/)"
    )

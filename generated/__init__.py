"""The generated models, and the conventions shared by who writes them and who reads them.

Each model lives in its own folder ``<name>/`` (for example
``m4s3-paper-n10-linear``: 4 cables with 3 sheaves each, paper basis,
10 modes, linear constraints) with a ``manifest.json``, one gzip-compressed
serialized CasADi function per job and the gzip-compressed C source.
``cableswing.modeling`` writes them (``make model``); the runtime
(``cableswing``) reads them and never needs SymPy.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

#: 2: parameters carry their "quantity"; every file's SHA-256 is in the manifest, the manifest's in MANIFEST_DIGEST
FORMAT_VERSION = 2
GENERATED_DIR = Path(__file__).resolve().parent
MANIFEST = "manifest.json"
#: holds the SHA-256 of manifest.json, which holds those of the other files: one check covers the folder
MANIFEST_DIGEST = "manifest.sha256"
REGENERATE_HINT = "run `make model` (or `.venv/bin/python -m cableswing.modeling.generate --help` for other models)"


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes, as hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def model_name(n: int, basis: str, constraint: str, sheaves: tuple[int, ...]) -> str:
    """Folder name of a model: topology, basis, modes, constraint variant."""
    m = len(sheaves)
    topo = f"m{m}s{sheaves[0]}" if len(set(sheaves)) == 1 else f"m{m}s" + ".".join(map(str, sheaves))
    return f"{topo}-{basis}-n{n}-{constraint}"

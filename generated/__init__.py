"""The generated models, and the conventions shared by who writes them and who reads them.

Each model lives in its own folder ``<name>/`` (for example
``m4s3-paper-n10-linear``: 4 cables with 3 sheaves each, paper basis,
10 modes, linear constraints) with a ``manifest.json``, one gzip-compressed
serialized CasADi function per job and the gzip-compressed C source.
``cableswing.modeling`` writes them (``make model``); ``cableswing.runtime``
reads them and never needs SymPy.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

FORMAT_VERSION = 1
GENERATED_DIR = Path(__file__).resolve().parent
MODELING_DIR = GENERATED_DIR.parent / "modeling"
REGENERATE_HINT = "run `make model` (or `python -m cableswing.modeling.generate --help` for other models)"


def source_hash(modeling_dir: Path = MODELING_DIR) -> str | None:
    """SHA-256 over the modeling sources (file names and bytes, sorted by name); None if they are absent."""
    files = sorted(Path(modeling_dir).glob("*.py"))
    if not files:
        return None
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def model_name(n: int, basis: str, constraint: str, sheaves: tuple[int, ...]) -> str:
    """Folder name of a model: topology, basis, modes, constraint variant."""
    m = len(sheaves)
    topo = f"m{m}s{sheaves[0]}" if len(set(sheaves)) == 1 else f"m{m}s" + ".".join(map(str, sheaves))
    return f"{topo}-{basis}-n{n}-{constraint}"

"""The generated folder: reproducible, up to date, and loadable without SymPy."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cableswing.generated import GENERATED_DIR, source_hash
from cableswing.runtime.model import ModelNotFoundError, StaleModelError, load_model, load_model_dir

MODEL = "m2s1-paper-n2-exact"


def _generate(out: Path, *args: str) -> None:
    cmd = [sys.executable, "-m", "cableswing.modeling.generate", "--out", str(out), "--jobs", "1", *args]
    subprocess.run(cmd, check=True, capture_output=True)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_regeneration_is_byte_identical_and_matches_the_committed_model(tmp_path):
    args = ("--n", "2", "--basis", "paper", "--constraint", "exact", "--sheaves", "1,1")
    _generate(tmp_path / "a", *args)
    _generate(tmp_path / "b", *args)
    a, b = _files(tmp_path / "a" / MODEL), _files(tmp_path / "b" / MODEL)
    assert a == b
    assert a == _files(GENERATED_DIR / MODEL), "generated/ is out of date: run `make model`"


def test_every_committed_manifest_carries_the_current_source_hash():
    manifests = sorted(GENERATED_DIR.glob("*/manifest.json"))
    assert len(manifests) >= 96
    stale = [m.parent.name for m in manifests if json.loads(m.read_text())["source_hash"] != source_hash()]
    assert not stale, f"stale models {stale[:3]}...: run `make model`"


def test_missing_model_says_how_to_generate_it():
    with pytest.raises(ModelNotFoundError, match="cableswing.modeling.generate --n 99"):
        load_model(n=99)


def test_stale_model_is_refused_with_the_fix(tmp_path):
    shutil.copytree(GENERATED_DIR / MODEL, tmp_path / MODEL)
    man = tmp_path / MODEL / "manifest.json"
    data = json.loads(man.read_text())
    data["source_hash"] = "0" * 64
    man.write_text(json.dumps(data))
    with pytest.raises(StaleModelError, match="make model"):
        load_model_dir(tmp_path / MODEL)


def test_runtime_loads_a_model_with_sympy_unimportable():
    code = (
        "import sys; sys.modules['sympy'] = None\n"
        "import cableswing.runtime, cableswing.runtime.model as m, cableswing.runtime.statics\n"
        "model = m.load_model(n=2, basis='paper', constraint='linear')\n"
        "import numpy as np\n"
        "M = model['mass_matrix'](np.zeros(14), np.zeros(14), np.zeros(4), np.zeros(4), np.zeros(4),"
        " np.ones(len(model.p_names)))\n"
        "assert 'sympy' not in sys.modules or sys.modules['sympy'] is None\n"
        "print(M.shape)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=""))
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(14, 14)"

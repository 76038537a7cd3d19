"""The generated folder: reproducible, up to date, and loadable without SymPy."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cableswing import CorruptModelError, ModelNotFoundError, load_model
from cableswing.core.model import load_model_dir
from cableswing.generated import GENERATED_DIR, MANIFEST_DIGEST, file_digest

MODEL = "m2s1-paper-n2-exact"


def _command(out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "cableswing.modeling.generate", "--out", str(out), "--jobs", "1", *args]


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_regeneration_is_byte_identical_and_matches_the_committed_model(tmp_path):
    """Two generator processes (SymPy, 9 s each on 2 cores at load 2.5): what it checks, so they run side by side."""
    args = ("--n", "2", "--basis", "paper", "--constraint", "exact", "--sheaves", "1,1")
    procs = [
        subprocess.Popen(_command(tmp_path / k, *args), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for k in "ab"
    ]
    for proc in procs:
        _, err = proc.communicate()
        assert proc.returncode == 0, err.decode()[-2000:]
    a, b = _files(tmp_path / "a" / MODEL), _files(tmp_path / "b" / MODEL)
    assert a == b
    assert a == _files(GENERATED_DIR / MODEL), "generated/ is out of date: run `make model`"


def test_every_committed_model_matches_its_digests():
    folders = sorted(p.parent for p in GENERATED_DIR.glob("*/manifest.json"))
    assert len(folders) >= 96
    for folder in folders:
        manifest = json.loads((folder / "manifest.json").read_text())
        assert (folder / MANIFEST_DIGEST).read_text().split()[0] == file_digest(folder / "manifest.json"), folder
        files = {p.name for p in folder.iterdir()} - {"manifest.json", MANIFEST_DIGEST}
        assert files == set(manifest["files"]), folder
        assert all(file_digest(folder / f) == d for f, d in manifest["files"].items()), folder


def test_missing_model_says_how_to_generate_it():
    with pytest.raises(ModelNotFoundError, match="cableswing.modeling.generate --n 99"):
        load_model(n=99)


@pytest.fixture
def copy(tmp_path):
    shutil.copytree(GENERATED_DIR / MODEL, tmp_path / MODEL)
    return tmp_path / MODEL


def test_an_edited_manifest_is_refused(copy):
    """Swapping two parameter names gives a model that loads and is wrong: the digest catches it."""
    man = copy / "manifest.json"
    text = man.read_text()
    man.write_text(text.replace('"I_xx"', '"I_tmp"').replace('"I_zz"', '"I_xx"').replace('"I_tmp"', '"I_zz"'))
    with pytest.raises(CorruptModelError, match=r"manifest.json does not match.*--out"):
        load_model_dir(copy)


@pytest.mark.parametrize("damage", ["truncate", "delete"])
def test_a_damaged_function_file_is_named(copy, damage):
    f = copy / "mass_matrix.casadi.gz"
    if damage == "truncate":
        f.write_bytes(f.read_bytes()[:100])
    else:
        f.unlink()
    with pytest.raises(CorruptModelError, match=r"mass_matrix.casadi.gz (is missing|does not match).*regenerate"):
        load_model_dir(copy)


def test_a_missing_digest_is_named(copy):
    (copy / MANIFEST_DIGEST).unlink()
    with pytest.raises(CorruptModelError, match=MANIFEST_DIGEST):
        load_model_dir(copy)


def test_runtime_loads_a_model_with_sympy_unimportable():
    code = (
        "import sys; sys.modules['sympy'] = None\n"
        "import cableswing, cableswing.core.model as m, cableswing.core.statics\n"
        "model = m.load_model(n=2, basis='paper', constraint='linear')\n"
        "import numpy as np\n"
        "M = model['mass_matrix'](np.zeros(14), np.zeros(14), np.zeros(4), np.zeros(4), np.zeros(4),"
        " np.ones(len(model.p_names)))\n"
        "assert 'sympy' not in sys.modules or sys.modules['sympy'] is None\n"
        "print(M.shape)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ, PYTHONPATH="")
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(14, 14)"

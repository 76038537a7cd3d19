"""Every example of the README runs as written: each Python block as a script, each command of the shell blocks.

The set-up commands (``make ...``) are the ones CI itself runs; every other
command is run from a fresh folder, with ``.venv/bin/`` standing for this
interpreter's folder.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```(python|sh)\n(.*?)```", README.read_text(), flags=re.S)
PYTHON = [code for lang, code in BLOCKS if lang == "python"]
COMMANDS = [
    line.split("#")[0].strip()
    for lang, code in BLOCKS
    if lang == "sh"
    for line in code.splitlines()
    if line.strip() and not line.startswith("make ")
]


def test_the_readme_has_examples():
    assert len(PYTHON) >= 2 and len(COMMANDS) >= 8


@pytest.mark.parametrize("code", PYTHON, ids=[f"python-{k}" for k in range(len(PYTHON))])
def test_python_example(code, tmp_path):
    script = tmp_path / "example.py"
    script.write_text(code)
    out = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]


@pytest.mark.parametrize("command", COMMANDS, ids=[c.split()[1] if "cableswing " in c else c[:30] for c in COMMANDS])
def test_shell_example(command, tmp_path):
    words = shlex.split(command)
    assert words[0].startswith(".venv/bin/"), command
    words[0] = str(Path(sys.executable).parent / words[0].removeprefix(".venv/bin/"))
    out = subprocess.run(words, cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]

"""Faults a user meets: two writers, a bad --out, Ctrl-C at each phase, a closed pipe, a refused study.

Every case runs the command line as a user would (a subprocess) and checks what the user sees: the exit
status, an error that names the cause and no traceback, and a results folder that holds one whole run or
nothing.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr

from cableswing.io.result_folder import MARKER

CLI = [sys.executable, "-m", "cableswing"]
#: a suite started from a shell without job control inherits SIGINT ignored, and Python then installs no
#: KeyboardInterrupt handler in the CLI it starts: the interrupt tests reset SIGINT for their subprocesses
SIGINT_DEFAULT = {"preexec_fn": lambda: signal.signal(signal.SIGINT, signal.SIG_DFL)}
SHORT = ["--case", "paper-swing", "--set", "n=2", "--set", "t_end=0.5", "--set", "eta=1e-4"]
#: undamped n = 10 over 20 s: about 15 s of integration, long enough to be interrupted in it
LONG = ["--case", "paper-swing", "--set", "t_end=20"]


def run(*args, **kw):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=600, **kw)


def no_traceback(out):
    assert "Traceback" not in out.stderr, out.stderr[-2000:]


def _wait_for(path: Path, text: str, proc, limit: float = 120.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit and proc.poll() is None:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.1)
    raise AssertionError(f"{path} never held {text!r}")


def test_a_second_writer_is_refused_and_the_first_result_is_whole(tmp_path):
    out = tmp_path / "run"
    first = subprocess.Popen(
        [*CLI, "simulate", *LONG, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **SIGINT_DEFAULT,
    )
    try:
        _wait_for(tmp_path / ".run.lock", "pid", first)
        second = run("simulate", *SHORT, "--out", str(out))
        assert second.returncode == 2 and "being written by another cableswing run" in second.stderr
        no_traceback(second)
    finally:
        first.send_signal(signal.SIGINT)
        first.wait(timeout=120)
    assert first.returncode == 130 and not out.exists()  # interrupted: nothing half-written


def test_a_rerun_replaces_the_folder_whole(tmp_path):
    out = tmp_path / "run"
    assert run("simulate", *SHORT, "--out", str(out)).returncode == 0
    assert (out / "tensions.png").exists()
    assert run("simulate", *SHORT, "--no-plots", "--out", str(out)).returncode == 0
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "result.nc"]  # no stale plots beside the new result
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.") and p.is_dir()]


def test_result_files_follow_the_umask(tmp_path):
    out = tmp_path / "run"
    assert run("simulate", *SHORT, "--no-plots", "--out", str(out), preexec_fn=lambda: os.umask(0o022)).returncode == 0
    assert (out / "result.nc").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("target", ["file", "under-a-file"])
def test_an_unusable_out_is_refused_before_the_work(tmp_path, target):
    blocker = tmp_path / "blocker"
    blocker.write_text("x")
    out = blocker if target == "file" else blocker / "run"
    t0 = time.monotonic()
    res = run("simulate", *LONG, "--out", str(out))
    assert res.returncode == 2 and "output folder" in res.stderr and str(blocker) in res.stderr
    assert time.monotonic() - t0 < 15  # refused before the 15 s integration
    no_traceback(res)


@pytest.mark.parametrize("delay", [1.0, 5.0])
def test_ctrl_c_is_an_interruption_at_any_phase(tmp_path, delay):
    """1 s in: setup or compiling; 5 s in: integrating. The earlier result stays as it was."""
    out = tmp_path / "run"
    assert run("simulate", *SHORT, "--no-plots", "--out", str(out)).returncode == 0
    before = (out / "result.nc").read_bytes()
    proc = subprocess.Popen(
        [*CLI, "simulate", *LONG, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **SIGINT_DEFAULT,
    )
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err and "Traceback" not in err and "CVODES failed" not in err
    assert (out / "result.nc").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [".run.lock", "run"]


#: a Ctrl-C that lands where a library does not pass it on, as measured: CasADi's argument conversion
#: swallowed one (the run went on and wrote its result), a dataclass's __set_name__ turned one into a RuntimeError
LOST_CTRL_C = """
import os, signal, sys, time
import cableswing.core.resolve as where  # where a run solves its statics
from cableswing.__main__ import main
solve = where.static_equilibrium
def interrupted_inside(*args):
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
    except KeyboardInterrupt as exc:
        if sys.argv[1] == "converted":
            raise RuntimeError("a library's own error") from exc
    return solve(*args)
where.static_equilibrium = interrupted_inside
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("fate", ["swallowed", "converted"])
def test_a_ctrl_c_a_library_loses_still_interrupts(tmp_path, fate):
    out = tmp_path / "run"
    res = subprocess.run(
        [sys.executable, "-c", LOST_CTRL_C, fate, "simulate", *SHORT, "--no-plots", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        **SIGINT_DEFAULT,
    )
    assert res.returncode == 130, res.stderr[-2000:]
    assert res.stderr.count("interrupted") == 1
    no_traceback(res)
    assert not out.exists()


def test_a_closed_pipe_is_no_error():
    res = subprocess.run(
        f"{sys.executable} -m cableswing statics --case paper-swing --json | head -1",
        shell=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.stdout.strip() == "{" and res.stderr == ""


def test_an_interrupted_pool_study_stops_cleanly_every_time(tmp_path):
    """Three Ctrl-Cs, each 8 s into a two-worker study (the workers started and running): that waiting, 24 s in
    all, is what it checks (24.4 s in the suite)."""
    for k in range(3):
        out = tmp_path / f"s{k}"
        proc = subprocess.Popen(
            [*CLI, "study", *SHORT, "--ranges", "paper-swing", "--samples", "512", "--workers", "2", "--out", str(out)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            **SIGINT_DEFAULT,
        )
        time.sleep(8.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)  # a hang fails here
        assert proc.returncode == 130, err[-2000:]
        assert "leaked" not in err and "Traceback" not in err
        if (out / "study.nc").exists():
            assert xr.load_dataset(out / "study.nc").attrs["n_done"] >= 0


@pytest.mark.parametrize(
    "option, words", [(["--workers", "0"], "workers = 0"), (["--scheduler", "tcp://127.0.0.1:1"], "tcp://127.0.0.1:1")]
)
def test_a_refused_study_leaves_nothing_behind(tmp_path, option, words):
    """With the scheduler option the refusal comes after the runtime's 10 s wait for a Dask scheduler to answer,
    which the message states (the refused command alone: 18.7 s at load 2.5); then a study runs in the folder."""
    out = tmp_path / "study"
    res = run("study", *SHORT, "--ranges", "paper-swing", "--samples", "2", *option, "--out", str(out))
    assert res.returncode == 2 and words in res.stderr
    no_traceback(res)
    assert not (out / "study.nc").exists()
    again = run("study", *SHORT, "--ranges", "paper-swing", "--method", "morris", "--samples", "2", "--out", str(out))
    assert again.returncode == 0, again.stderr[-2000:]

"""Figures drawn by forked workers: the same files as drawn here, a failure named, Ctrl-C and a killed parent
leaving no process and no half-written file behind."""

from __future__ import annotations

import functools
import multiprocessing
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import xarray as xr

import cableswing as cs
from cableswing.config.checks import ScenarioError
from cableswing.io import figure_pool, result_figures
from cableswing.io.figure_pool import FigurePool, WorkerTraceback, draw, worker_count

forks = pytest.mark.skipif(
    not figure_pool.can_fork() or figure_pool.available_cores() < 2, reason="needs fork and two cores"
)


@pytest.fixture(scope="module")
def results():
    """A short paper-swing run and, as the reference beside it, a second model's run of the same scenario."""
    sc = cs.load_case("paper-swing").replace(t_end=2, basis="enriched", n=1)
    return cs.Simulation(sc).run(), cs.Simulation(sc.replace(n=2)).run()


def _pid_file(path: Path) -> Path:
    path.write_text(str(os.getpid()))
    return path


def _started(path: Path) -> Path:
    path.write_text(repr(time.monotonic()))
    time.sleep(0.3)
    return path


def _fails(message: str) -> Path:
    raise ValueError(message)


@forks
def test_the_workers_draw_the_same_files_as_this_process(results, tmp_path):
    res, ref = results
    assert FigurePool(res.figures(tmp_path, ref)).workers > 1  # the default forks workers on two cores or more
    files = {}
    for workers in (1, 2):
        folder = tmp_path / f"w{workers}"
        folder.mkdir()
        files[workers] = res.write(folder, plots=True, converged=ref, workers=workers)
    assert [p.name for p in files[1]] == [p.name for p in files[2]]
    assert sorted(p.name for p in (tmp_path / "w2").iterdir()) == sorted(p.name for p in files[1])  # no temp file
    pngs = [p.name for p in files[1] if p.suffix == ".png"]
    assert {"tensions.png", "rope_tension.png", "tensions_vs_converged.png"} <= set(pngs) and len(pngs) == 6
    for name in pngs:
        assert (tmp_path / "w1" / name).read_bytes() == (tmp_path / "w2" / name).read_bytes(), name


@forks
def test_the_figures_are_drawn_in_other_processes(tmp_path):
    figures = {f"{k}.txt": functools.partial(_pid_file, tmp_path / f"{k}.txt") for k in range(4)}
    paths = draw(figures, workers=2)
    assert paths == [tmp_path / f"{k}.txt" for k in range(4)]  # in the order given
    pids = {int(p.read_text()) for p in paths}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2
    assert multiprocessing.active_children() == []


@forks
def test_the_slowest_figures_are_started_first(tmp_path):
    figures = {f"{k}.txt": functools.partial(_started, tmp_path / f"{k}.txt") for k in range(4)}
    paths = draw(figures, workers=2, first=["3.txt"])
    assert paths == [tmp_path / f"{k}.txt" for k in range(4)]  # returned in the order given
    start = {p.name: float(p.read_text()) for p in paths}
    # two workers take 3 and 0 at once, then 1 and 2 when those end, 0.3 s later
    assert max(start["3.txt"], start["0.txt"]) + 0.2 < min(start["1.txt"], start["2.txt"])


@forks
def test_a_failing_figure_raises_here_with_its_message_and_name(tmp_path):
    figures = {
        "fine.txt": functools.partial(_pid_file, tmp_path / "fine.txt"),
        "bad.png": functools.partial(_fails, "no ink left"),
    }
    with pytest.raises(ValueError, match="no ink left") as info:
        draw(figures, workers=2)
    assert any("bad.png" in note and "worker" in note for note in info.value.__notes__)
    cause = info.value.__cause__
    assert isinstance(cause, WorkerTraceback) and "_fails" in str(cause)  # the worker's own traceback
    assert multiprocessing.active_children() == []
    with pytest.raises(ValueError, match="no ink left") as here:  # drawn here: named as well
        draw(figures, workers=1)
    assert any("bad.png" in note for note in here.value.__notes__)


def _crashes() -> Path:
    os.kill(os.getpid(), signal.SIGKILL)  # as a crash in a C library ends a worker: no exception, no message


@forks
def test_a_worker_that_dies_is_an_error_naming_what_was_not_drawn(tmp_path):
    figures = {"fine.txt": functools.partial(_pid_file, tmp_path / "fine.txt"), "crash.png": _crashes}
    with pytest.raises(RuntimeError, match=r"ended with exit code -9; not drawn: .*crash\.png"):
        draw(figures, workers=2)
    assert multiprocessing.active_children() == []


@forks
def test_a_failing_figure_publishes_no_folder(results, tmp_path, monkeypatch):
    def boom(ds, path):
        raise RuntimeError("the pose figure broke")

    res, _ = results
    monkeypatch.setitem(result_figures.FIGURES, "pose.png", boom)  # the forked workers inherit the patch
    with pytest.raises(RuntimeError, match="the pose figure broke") as info:
        res.save(tmp_path / "run", plots=True, workers=2)
    assert any("pose.png" in note for note in info.value.__notes__)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".run.lock"]  # no folder, no temporary one
    assert multiprocessing.active_children() == []


def test_the_worker_count_is_checked_and_capped(monkeypatch):
    for bad, words in ((0, "workers = 0: must be an integer >= 1"), ("2", "workers = '2': expected an integer")):
        with pytest.raises(ScenarioError, match=words):
            worker_count(3, bad)
        with pytest.raises(ScenarioError, match=words):  # before anything is drawn
            result_figures.plot_all(xr.Dataset(), "unused", workers=bad)
    if figure_pool.can_fork():
        assert worker_count(3, 8) == 3  # at most one per figure
        assert worker_count(8, 2) == 2 and worker_count(8, 1) == 1 and worker_count(0) == 1
        assert worker_count(8) == min(8, figure_pool.available_cores())
    monkeypatch.setattr(figure_pool, "can_fork", lambda: False)
    assert worker_count(8, 4) == 1  # drawn here


#: a figure pool whose figures never finish: each worker writes its pid, then sits in an atomic write;
#: "swallowed": this process takes a Ctrl-C that it lets pass, as a library may, before it waits for them
STUCK = textwrap.dedent(
    """
    import functools, os, signal, sys, time
    from pathlib import Path
    from cableswing import interrupts
    from cableswing.io.atomic import atomic_path
    from cableswing.io.figure_pool import FigurePool

    def stuck(path):
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            (path.parent / f"pid-{os.getpid()}").touch()
            time.sleep(120)
        return path

    interrupts.install()
    folder = Path(sys.argv[1])
    print("before the fork", end="")  # unflushed: a fork that copied it would print it twice (multiprocessing flushes)
    with FigurePool({f"{k}.png": functools.partial(stuck, folder / f"{k}.png") for k in range(3)}, 2) as pool:
        if sys.argv[2] == "swallowed":
            while len(list(folder.glob("pid-*"))) < 2:
                time.sleep(0.05)
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(5)
            except KeyboardInterrupt:
                pass
        pool.paths()
    """
)


def _workers_started(folder: Path, proc) -> list[int]:
    t0 = time.monotonic()
    while time.monotonic() - t0 < 60 and proc.poll() is None:
        pids = [int(p.name[4:]) for p in folder.glob("pid-*")]
        if len(pids) == 2:
            return pids
        time.sleep(0.05)
    raise AssertionError(f"the workers never started: {proc.communicate(timeout=10)}")


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] not in "ZX"
    except (OSError, IndexError):
        return False


@forks
@pytest.mark.parametrize("stop", ["ctrl-c", "kill -9", "swallowed"])
def test_stopping_the_parent_ends_its_workers_and_their_files(tmp_path, stop):
    """Ctrl-C reaches the whole process group, as a terminal sends it; the workers leave it to the parent. A Ctrl-C
    the parent let pass stops them as soon as it waits for them."""
    proc = subprocess.Popen(
        [sys.executable, "-c", STUCK, str(tmp_path), stop],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    pids = _workers_started(tmp_path, proc)
    t0 = time.monotonic()
    if stop == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)
    elif stop == "kill -9":
        proc.kill()
    out, err = proc.communicate(timeout=30)
    while any(map(_alive, pids)) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert not any(map(_alive, pids)) and time.monotonic() - t0 < 10  # not the figures' 120 s
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.startswith("pid-")) == []  # no temp file
    if stop != "kill -9":
        # library use: Python's own ending of an unhandled interrupt, by the signal
        assert proc.returncode == -signal.SIGINT and "KeyboardInterrupt" in err
        assert out == "before the fork"


#: `cableswing simulate` with its pose figure pressing Ctrl-C, as the terminal does: to the whole process group
CTRL_C_WHILE_DRAWING = textwrap.dedent(
    """
    import os, signal, sys, time
    from pathlib import Path
    from cableswing.io import result_figures
    from cableswing.__main__ import main

    def pressed(ds, path):
        (Path(sys.argv[1]) / f"pid-{os.getpid()}").touch()
        os.killpg(0, signal.SIGINT)
        time.sleep(120)

    result_figures.FIGURES["pose.png"] = pressed
    sys.exit(main(sys.argv[2:]))
    """
)


@forks
def test_ctrl_c_while_the_workers_draw_publishes_nothing(tmp_path):
    out = tmp_path / "run"
    short = ["--case", "paper-swing", "--set", "n=2", "--set", "t_end=0.5", "--set", "eta=1e-4"]
    t0 = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-c", CTRL_C_WHILE_DRAWING, str(tmp_path), "simulate", *short, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        start_new_session=True,
    )
    assert proc.returncode == 130, proc.stderr[-2000:]
    assert time.monotonic() - t0 < 60  # the pose figure's 120 s not waited for, wherever the Ctrl-C landed
    assert proc.stderr.count("interrupted") == 1 and "Traceback" not in proc.stderr
    (pid,) = [int(p.name[4:]) for p in tmp_path.glob("pid-*")]
    assert not _alive(pid)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".run.lock", f"pid-{pid}"]  # no folder, no temporary one

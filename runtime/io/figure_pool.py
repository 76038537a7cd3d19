"""Figures drawn in worker processes while the caller goes on (writing the NetCDF files), or here, one by one.

Matplotlib holds the GIL while it draws, so a second core helps only from a second process. On Linux the
workers are forks of the caller: they inherit its Dataset and its imported matplotlib (and font list)
without pickling anything; a worker takes the next figure's index from a shared counter and sends back its
path. Where fork is unavailable or unsafe (Windows has none; on macOS the system frameworks may crash in a
forked child, which is why spawn is Python's default there), on one core, in a daemonic process (which may
start none) or with ``workers=1``, :meth:`FigurePool.paths` draws them here, one after the other.

A figure that raises re-raises in the caller, its name added as a note and the worker's traceback as its
cause. A failure or an interrupt in the caller terminates the workers and waits for them, so that none
writes into a folder after it is removed; a terminated worker removes the temporary file of the figure it
was saving (each figure is written atomically), and a worker whose parent dies (``kill -9``) is ended too.

Examples
--------
>>> import functools, tempfile
>>> def note(path):
...     _ = path.write_text("drawn")
...     return path
>>> folder = Path(tempfile.mkdtemp())
>>> figures = {name: functools.partial(note, folder / name) for name in ("a.txt", "b.txt")}
>>> [p.name for p in draw(figures, workers=2)]
['a.txt', 'b.txt']
>>> draw(figures, workers=0)
Traceback (most recent call last):
...
cableswing.config.checks.ScenarioError: workers = 0: must be an integer >= 1
"""

from __future__ import annotations

import ctypes
import itertools
import multiprocessing
import os
import pickle
import signal
import sys
import traceback
from collections.abc import Callable, Mapping, Sequence
from multiprocessing.connection import wait
from pathlib import Path

from .. import interrupts
from ..config.checks import check_integer

#: a figure to draw: a function of no arguments that draws it into its file and returns the file's path
Drawing = Callable[[], Path]
#: s a terminated worker has to remove its temporary file and exit before it is killed: it exits at its next
#: Python instruction, and a whole figure of the demo takes at most 1.0 s of CPU
TERMINATE_WAIT_S = 5.0
#: prctl(2)'s option for the signal a process gets when its parent dies (linux/prctl.h)
PR_SET_PDEATHSIG = 1

# what each pool draws, by a key that goes to its workers: set before they are forked, which inherit it; (index
# in the figures given, figure) in the order the workers take them
_drawing: dict[int, list[tuple[int, Drawing]]] = {}
_keys = itertools.count()


class WorkerTraceback(Exception):
    """The traceback of a figure's failure in a worker process (the cause of the exception re-raised here)."""


def available_cores() -> int:
    """The cores this process may run on (its affinity mask where the OS has one, else the machine's)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def can_fork() -> bool:
    """Whether worker processes can be forks of this one (see the module's text)."""
    return (
        sys.platform.startswith("linux")
        and "fork" in multiprocessing.get_all_start_methods()
        and not multiprocessing.current_process().daemon
    )


def worker_count(n_figures: int, workers: int | None = None) -> int:
    """The worker processes that draw ``n_figures``: ``workers`` (default: the cores this process may use), at
    most one per figure; 1, meaning here and one by one, where workers cannot be forks of this process."""
    cores = available_cores() if workers is None else check_integer("workers", workers)
    return max(1, min(cores, n_figures)) if can_fork() else 1


class FigurePool:
    """Draws ``figures`` (file name -> :data:`Drawing`): with workers from entering the block, which
    :meth:`paths` ends; without, in :meth:`paths`. ``workers`` as in :func:`worker_count`; ``first``: the
    names of the slowest figures, which the workers start first so that none is left drawing a long one alone
    at the end."""

    def __init__(self, figures: Mapping[str, Drawing], workers: int | None = None, first: Sequence[str] = ()):
        self.figures = list(figures.items())
        self.workers = worker_count(len(self.figures), workers)
        names = [name for name, _ in self.figures]
        # the indices in the order the workers take them
        self.order = [names.index(n) for n in first if n in names] + [i for i, n in enumerate(names) if n not in first]
        self._procs: list = []
        self._conns: dict = {}  # a worker's end of the results pipe -> its process
        self._key = None

    def __enter__(self) -> FigurePool:
        if self.workers > 1:
            try:
                self._start()
            except BaseException:  # a failure, or the Ctrl-C held back while forking, raised once let through
                self._stop()
                raise
        return self

    def __exit__(self, *exc) -> None:
        self._stop()

    def _start(self) -> None:
        # imported once here and inherited by every worker, which else imports it itself: 0.9 to 1.1 s of CPU
        import matplotlib.backends.backend_agg  # noqa: F401
        import matplotlib.figure  # noqa: F401

        ctx = multiprocessing.get_context("fork")
        self._key = next(_keys)
        _drawing[self._key] = [(i, self.figures[i][1]) for i in self.order]
        counter = ctx.Value("i", 0)
        # Ctrl-C held back until the workers ignore it: it is the parent's to handle (it then stops them)
        held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            for _ in range(self.workers):
                mine, theirs = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_work, args=(self._key, counter, theirs, os.getpid()), daemon=True)
                proc.start()
                theirs.close()  # the worker's end: closed here, its pipe reads EOF once the worker has ended
                self._procs.append(proc)
                self._conns[mine] = proc
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)

    def paths(self) -> list[Path]:
        """The figures' paths, in the order given, once all are drawn; the first failure is raised."""
        if not self._procs:
            return [_draw_here(name, figure) for name, figure in self.figures]
        done: dict[int, Path] = {}
        while self._conns:
            # a Ctrl-C that what it interrupted swallowed (cableswing.interrupts) while this process wrote its
            # own files: the workers are stopped now, not once their figures are done
            interrupts.check()
            for conn in wait(list(self._conns)):
                try:
                    index, path, failure = conn.recv()
                except EOFError:  # the worker has ended: after its last figure, or not
                    self._ended(conn, done)
                    continue
                if failure is not None:
                    raise _reraised(self.figures[index][0], *failure)
                done[index] = path
        return [done[i] for i in range(len(self.figures))]

    def _ended(self, conn, done: dict) -> None:
        proc = self._conns.pop(conn)
        conn.close()
        proc.join()
        if proc.exitcode != 0:
            missing = [name for i, (name, _) in enumerate(self.figures) if i not in done]
            raise RuntimeError(
                f"a figure worker (process {proc.pid}) ended with exit code {proc.exitcode}; not drawn: "
                + ", ".join(missing)
            )

    def _stop(self) -> None:
        for proc in self._procs:
            if proc.is_alive():
                proc.terminate()
        for proc in self._procs:
            proc.join(TERMINATE_WAIT_S)
            if proc.is_alive():
                proc.kill()
                proc.join()
        for conn in self._conns:
            conn.close()
        self._procs, self._conns = [], {}
        _drawing.pop(self._key, None)


def draw(figures: Mapping[str, Drawing], workers: int | None = None, first: Sequence[str] = ()) -> list[Path]:
    """Draw ``figures`` (file name -> :data:`Drawing`) with :class:`FigurePool`; their paths, in that order."""
    with FigurePool(figures, workers, first) as pool:
        return pool.paths()


def _draw_here(name: str, figure: Drawing) -> Path:
    try:
        return figure()
    except Exception as exc:
        exc.add_note(f"while drawing {name}")
        raise


def _reraised(name: str, exc: BaseException, remote: str) -> BaseException:
    exc.__cause__ = WorkerTraceback(f"\n{remote}")
    exc.add_note(f"while drawing {name} (in a figure worker process)")
    return exc


def _work(key: int, counter, conn, parent: int) -> None:
    _settle(parent)
    figures = _drawing[key]
    while True:
        with counter.get_lock():
            index = counter.value
            counter.value += 1
        if index >= len(figures):
            break
        given, drawing = figures[index]
        try:
            conn.send((given, drawing(), None))
        except Exception as exc:
            conn.send((given, None, _portable(exc)))
            break
    conn.close()


def _settle(parent: int) -> None:
    """A forked worker's signals: Ctrl-C left to the parent, SIGTERM (terminate, or the parent's death) an exit
    that runs the ``finally`` blocks (the atomic writes' clean-up)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):  # no prctl: the worker then outlives a killed parent
        pass
    if os.getppid() != parent:  # the parent died before prctl
        raise SystemExit(1)


def _exit(signum, frame):
    raise SystemExit(128 + signum)


def _portable(exc: Exception) -> tuple[BaseException, str]:
    """The exception as it can cross to the parent, with its traceback's text."""
    remote = "".join(traceback.format_exception(exc))
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:  # an exception that does not pickle: its type and message
        exc = RuntimeError(f"{type(exc).__name__}: {exc}")
    return exc, remote

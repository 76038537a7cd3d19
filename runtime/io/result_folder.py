"""A results folder that appears whole or not at all, with one writer at a time.

:func:`result_folder` checks that the target can be written, takes a lock
that dies with its process (``flock`` on a hidden file beside the folder),
and hands out a temporary folder beside the target. When the block ends
normally the temporary folder replaces the target (files of an earlier run
that this one did not write go with it); on a failure or an interrupt it is
removed and the target is left as it was.

Examples
--------
>>> import tempfile, pathlib
>>> target = pathlib.Path(tempfile.mkdtemp()) / "run"
>>> with result_folder(target) as tmp:
...     _ = (tmp / "a.txt").write_text("1")
>>> with result_folder(target) as tmp:
...     _ = (tmp / "b.txt").write_text("2")
>>> sorted(p.name for p in target.iterdir())
['b.txt']
"""

from __future__ import annotations

import fcntl
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .. import interrupts
from ..errors import CableswingError
from .atomic import umask


class ResultFolderError(CableswingError, OSError):
    """The results folder cannot be written: the message names it and says why."""


def check_writable(folder: Path) -> None:
    """Refuse a target that is a file, or whose parent cannot be created or written."""
    if folder.exists() and not folder.is_dir():
        raise ResultFolderError(f"output folder {str(folder)!r} is a file; give a folder (--out DIR)")
    parent = folder.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ResultFolderError(
            f"output folder {str(folder)!r}: cannot create {str(parent)!r} ({exc.strerror})"
        ) from None
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ResultFolderError(f"output folder {str(folder)!r}: {str(parent)!r} is not writable")


@contextmanager
def writer_lock(folder: Path) -> Iterator[None]:
    """Hold the folder's writer lock for the block (refused while another process holds it)."""
    path = folder.parent / f".{folder.name}.lock"
    with open(path, "a+") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            owner = fh.read().strip() or "another process"
            raise ResultFolderError(
                f"output folder {str(folder)!r} is being written by another cableswing run "
                f"({owner}); wait for it or choose another --out"
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}")
        fh.flush()
        yield  # the lock is released when the file is closed, or when the process dies


@contextmanager
def result_folder(folder: str | Path) -> Iterator[Path]:
    """A temporary folder that replaces ``folder`` when the block succeeds; one writer at a time."""
    folder = Path(folder)
    check_writable(folder)
    with writer_lock(folder):
        tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
        try:
            yield tmp
            interrupts.check()  # a Ctrl-C that what it interrupted swallowed: still nothing is published
            os.chmod(tmp, 0o777 & ~umask())
            _swap(tmp, folder)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def _swap(new: Path, folder: Path) -> None:
    old = None
    if folder.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{folder.name}.old.", dir=folder.parent))
        os.replace(folder, old / folder.name)
    os.replace(new, folder)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)

"""Tables of actuator motion: reading a ``t,l`` CSV file into checked columns.

Examples
--------
>>> import tempfile, os
>>> f = os.path.join(tempfile.mkdtemp(), "p.csv")
>>> _ = open(f, "w").write("t,l\\n0,0\\n1,1\\n2,4\\n3,9\\n")
>>> read_table(Path(f))[1]
(0.0, 1.0, 4.0, 9.0)
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from .checks import ProfileError


def read_table(path: Path, key: str = "file") -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read a CSV with header ``t,l`` (extra whitespace allowed) into two tuples, t strictly increasing."""
    try:
        with open(path, newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except OSError as exc:
        raise ProfileError(f"{key} = {str(path)!r}: cannot read ({exc.strerror})") from None
    header = [c.strip() for c in rows[0]] if rows else []
    if header != ["t", "l"]:
        raise ProfileError(f"{key} = {str(path)!r}: first row must be the header 't,l', got {','.join(header)!r}")
    t, l = [], []
    for lineno, row in enumerate(rows[1:], start=2):
        try:
            tv, lv = (float(c) for c in row)
        except ValueError:
            raise ProfileError(f"{key} = {str(path)!r}, row {lineno}: expected two numbers t,l, got {row!r}") from None
        if not (math.isfinite(tv) and math.isfinite(lv)):
            raise ProfileError(f"{key} = {str(path)!r}, row {lineno}: values must be finite, got {row!r}")
        t.append(tv)
        l.append(lv)
    if len(t) < 4:
        raise ProfileError(f"{key} = {str(path)!r}: needs at least 4 data rows, got {len(t)}")
    bad = [k for k in range(1, len(t)) if t[k] <= t[k - 1]]
    if bad:
        raise ProfileError(
            f"{key} = {str(path)!r}: t must be strictly increasing; row {bad[0] + 2} has t = {t[bad[0]]}"
            f" after {t[bad[0] - 1]}"
        )
    return tuple(t), tuple(l)

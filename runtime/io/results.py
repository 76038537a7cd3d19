"""Result files: a result Dataset written to NetCDF (h5netcdf), atomically.

Examples
--------
>>> import numpy as np, xarray as xr, tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "r.nc"
>>> ds = xr.Dataset({"tension": (("time",), np.ones(3))}, coords={"time": [0.0, 0.1, 0.2]})
>>> float(xr.load_dataset(write_netcdf(ds, path)).tension.sum())
3.0
"""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from .atomic import atomic_path


def write_netcdf(ds: xr.Dataset, path: Path, compress: bool = False) -> Path:
    """Write ``ds`` to ``path``; a reader never sees half a file, a failure leaves the old one. ``compress``:
    zlib on every variable (a shipped reference: 3.5 to 1.4 MB for paper-swing at n = 8)."""
    path = Path(path)
    encoding = {v: {"zlib": True, "complevel": 6} for v in ds.data_vars} if compress else None
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", encoding=encoding)
    return path

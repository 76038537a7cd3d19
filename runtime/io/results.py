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


def write_netcdf(ds: xr.Dataset, path: Path) -> Path:
    """Write ``ds`` to ``path``; a reader never sees half a file, a failure leaves the old one."""
    path = Path(path)
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    return path

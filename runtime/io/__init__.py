"""Files: atomic writes, result files (NetCDF) and figures.

Below the computation: it imports nothing of cableswing but :mod:`cableswing.settings`
and knows results only as xarray Datasets and plain objects.
"""

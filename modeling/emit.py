"""Write one model's CasADi functions, their C source and its manifest into generated/.

Layout of one model folder ``generated/<name>/``:

- ``<function>.casadi.gz``: each function serialized in CasADi's own format
  (``Function.serialize``), gzip-compressed (a tenth of the size, so the
  whole default set can live in git);
- ``<name>.c.gz``: the C source CasADi generates for all of them, compressed too;
- ``manifest.json``: what the model is (see :func:`manifest`), with the SHA-256 of
  every other file;
- ``manifest.sha256``: the SHA-256 of ``manifest.json``, so that one check
  covers the whole folder.

A folder is written to a temporary sibling and renamed into place, so a
failed or interrupted run leaves the previous model intact. Nothing in the
output depends on the time or the machine's paths, so the same sources and
tool versions give byte-identical files.
"""

from __future__ import annotations

import gzip
import json
import os
import platform as _platform
import shutil
import tempfile
from pathlib import Path

import casadi as ca
import sympy as sp

from ..generated import FORMAT_VERSION, GENERATED_DIR, MANIFEST, MANIFEST_DIGEST, file_digest
from .rig import Rig

DEFAULT_OUT = GENERATED_DIR

_UNITS = {
    "q": "m (modal) | m, rad (pose)",
    "qd": "m/s (modal) | m/s, rad/s (pose)",
    "l": "m",
    "v": "m/s",
    "a": "m/s^2",
    "p": "SI, see parameters",
    "qdd": "m/s^2 (modal) | m/s^2, rad/s^2 (pose)",
    "lam": "N",
    "xi": "1 (material coordinate, 0 at actuator, 1 at platform)",
}
_OUTPUT_UNITS = {
    "M": "kg | kg m | kg m^2",
    "Q": "N | N m",
    "g": "m",
    "G": "1 | m",
    "g_dot": "m/s",
    "gamma": "m/s^2",
    "F": "N",
    "kinetic": "J",
    "potential": "J",
    "total": "J",
    "D": "W",
    "u_end": "m",
    "u": "m",
    "tension": "N",
}
_DOC = {
    "mass_matrix": "M(q, l): d2T/dqd2, block diagonal (cables, then platform)",
    "generalized_forces": "Q: M qdd = Q + G^T lam; all forces except the constraint forces",
    "constraint": "g(q, l) per cable; zero when the cable end meets its joint",
    "constraint_jacobian": "G = dg/dq",
    "constraint_rate": "dg/dt = G qd + dg/dl v",
    "constraint_acceleration_bias": "gamma: d2g/dt2 = G qdd + gamma",
    "actuator_force": "F_i: force actuator i applies along +l_i (docs/model.md section 5)",
    "energy": "kinetic, potential and total mechanical energy",
    "dissipation": "Rayleigh dissipation function D (dE/dt = F.v - 2 D)",
    "cable_end_displacement": "u_i(1): axial displacement of each cable's platform end",
    "axial_displacement": "u_i(xi) of each cable at material coordinate xi",
    "axial_tension": "(EA/L)(u_xi + eta u_xi,t) of each cable at material coordinate xi",
}


def _io(f: ca.Function, k: int, inp: bool) -> dict:
    name = f.name_in(k) if inp else f.name_out(k)
    shape = list(f.size_in(k) if inp else f.size_out(k))
    unit = (_UNITS if inp else _OUTPUT_UNITS).get(name, "")
    return {"name": name, "shape": shape, "unit": unit}


def manifest(rig: Rig, functions: dict[str, ca.Function], c_file: str, digests: dict[str, str]) -> dict:
    spec = rig.spec
    return {
        "format": FORMAT_VERSION,
        "name": spec.name,
        "n": spec.n,
        "basis": spec.basis,
        "basis_functions": list(rig.basis.labels),
        "constraint": spec.constraint,
        "cables": spec.m,
        "sheaves": list(spec.sheaves),
        "n_q": rig.n_q,
        "q": rig.coordinates(),
        "p": rig.parameters(),
        "dependent_coordinates": rig.dependent_coordinates(),
        "functions": {
            name: {
                "file": f"{name}.casadi.gz",
                "doc": _DOC[name],
                "n_nodes": f.n_nodes(),
                "inputs": [_io(f, k, True) for k in range(f.n_in())],
                "outputs": [_io(f, k, False) for k in range(f.n_out())],
            }
            for name, f in functions.items()
        },
        "c_source": f"{c_file}.gz",
        # the runtime checks every file it reads against these (and the manifest against MANIFEST_DIGEST)
        "files": dict(sorted(digests.items())),
        "versions": {"casadi": ca.__version__, "sympy": sp.__version__, "python": _platform.python_version()},
    }


def _write_gz(path: Path, data: bytes) -> None:
    # mtime=0 and no file name in the header keep the bytes reproducible
    with open(path, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", compresslevel=9, mtime=0, filename="") as gz:
        gz.write(data)


def write_model(rig: Rig, out_dir: Path = DEFAULT_OUT) -> Path:
    """Derive, translate and write one model; returns its folder."""
    functions = rig.functions()
    name = rig.spec.name
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=out_dir))
    try:
        for fname, f in functions.items():
            _write_gz(tmp / f"{fname}.casadi.gz", f.serialize().encode())
        c_file = f"{name.replace('-', '_')}.c"
        cg = ca.CodeGenerator(c_file, {"with_header": False})
        for f in functions.values():
            cg.add(f)
        cg.generate(str(tmp) + os.sep)
        c_path = tmp / c_file
        _write_gz(tmp / f"{c_file}.gz", c_path.read_bytes())
        c_path.unlink()
        digests = {p.name: file_digest(p) for p in tmp.iterdir()}
        text = json.dumps(manifest(rig, functions, c_file, digests), indent=1, sort_keys=True) + "\n"
        (tmp / MANIFEST).write_text(text)
        (tmp / MANIFEST_DIGEST).write_text(f"{file_digest(tmp / MANIFEST)}  {MANIFEST}\n")
        target = out_dir / name
        old = out_dir / f".{name}.old"
        if target.exists():
            target.rename(old)
        tmp.chmod(0o755)
        tmp.rename(target)
        shutil.rmtree(old, ignore_errors=True)
        return target
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise

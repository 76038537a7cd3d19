"""What the cases of ``make bench`` share: printing, the machine, fresh processes, the fast runs, the JSON.

Each case is a module of its own (``swing_baselines``, ``n_scaling``, ``model_generation``, ``batch_throughput``,
``peak_memory``, ``targets``, ``time_to_accuracy``) with ``add_arguments(ap)``, ``run(args) -> dict`` and
``report(res)``; :func:`case_main` runs one on its own, ``bench.py`` runs any of them in one process. Every
case writes its numbers to ``benchmarks/<case>.json`` (``results/<case>-quick.json`` with ``--quick``, so that
a smoke run leaves the full run's numbers alone), beside its plot if it has one.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import casadi as ca
import numpy as np
from bench_args import check_repeat

from cableswing import Scenario, load_case
from cableswing.core import pipeline
from cableswing.core.model import CorruptModelError, Model, load_model
from cableswing.io.atomic import atomic_path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MODEL_CACHE = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "cableswing" / "bench-models"
BLAS1 = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

#: options more than one case reads: name -> (flags, argparse keywords)
SHARED_OPTIONS = {
    "quick": (
        ("--quick",),
        {"action": "store_true", "help": "smoke run: short t_end, few n, small batch, budget <= 60 s"},
    ),
    "repeat": (("--repeat",), {"type": int, "default": 3, "help": "runs of each fast simulation (the best counts)"}),
    "budget": (
        ("--budget",),
        {"type": float, "default": 900.0, "help": "wall-time budget of each baseline run [s]"},
    ),
    "blas_variant": (
        ("--no-blas-variant",),
        {"dest": "blas_variant", "action": "store_false", "help": "skip the runs with OPENBLAS_NUM_THREADS=1"},
    ),
}


def say(*args) -> None:
    print(*args, flush=True)


def fmt_s(x: float) -> str:
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def swing(n: int = 10, basis: str = "paper", eta: float = 1e-4, t_end: float = 20.0) -> Scenario:
    """paper-swing with these choices, rtol 1e-6 (atol is the scenario's, 1e-9)."""
    return load_case("paper-swing").replace(n=n, basis=basis, eta=eta, t_end=t_end, rtol=1e-6)


def machine() -> dict:
    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        ),
        platform.processor(),
    )
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    import scipy

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "casadi": ca.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "commit": commit.stdout.strip(),
        "loadavg_start": os.getloadavg(),
    }


# ---------------------------------------------------------------------------
# the fast runtime, and the models it runs
# ---------------------------------------------------------------------------


def run_fast(model: Model, sc: Scenario, repeat: int, label: str = "cableswing") -> dict:
    """``simulate`` with the model loaded and its compiled library warmed by a short run first."""
    short = sc.replace(t_end=0.05)
    pipeline.simulate(short, model=model)
    walls, integrations, ds = [], [], None
    for _ in range(repeat):
        tic = time.perf_counter()
        ds = pipeline.simulate(sc, model=model)
        walls.append(time.perf_counter() - tic)
        integrations.append(float(ds.attrs["solve_wall_s"]))
        if walls[-1] > 5.0:
            break  # long runs once
    stats = json.loads(ds.attrs["solver_stats"])
    return {
        "method": label,
        "status": "done",
        "t_reached": sc.t_end,
        "wall_s": min(walls),
        "walls_s": walls,
        "integration_s": min(integrations),  # the fastest, as the wall time (not the last run's)
        "steps": int(ds.attrs["n_steps"]),
        "nfev": stats.get("nfevals"),
        "nlu": stats.get("nlinsetups"),
        "scheme": stats.get("scheme"),
        "tension": ds.tension.values,
        "energy_balance": json.loads(ds.attrs["energy_balance"]),
    }


def generate_models(ns, bases, out: Path) -> dict:
    """modeling.generate --out (one process, --jobs 1); returns the seconds it printed per model."""
    cmd = [sys.executable, "-m", "cableswing.modeling.generate", "--n", ",".join(map(str, ns))]
    cmd += ["--basis", ",".join(bases), "--constraint", "linear", "--jobs", "1", "--out", str(out)]
    tic = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"model generation failed:\n{res.stderr[-3000:]}")
    per = {m.group(1): float(m.group(2)) for m in re.finditer(r"\]\s+(\S+)\s+([\d.]+) s", res.stdout)}
    return {"models_s": per, "process_s": time.perf_counter() - tic}


def cached_model(n: int, basis: str) -> tuple[Model, Path | None, float | None]:
    """The model from generated/, else from the bench cache (generated there first if missing or stale):
    (model, the folder it came from if not generated/, seconds it took to generate it now)."""
    try:
        return load_model(n=n, basis=basis), None, None
    except (FileNotFoundError, CorruptModelError):
        pass
    try:
        return load_model(n=n, basis=basis, root=MODEL_CACHE), MODEL_CACHE, None
    except (FileNotFoundError, CorruptModelError):
        say(f"  generating n={n} {basis} into {MODEL_CACHE} (once) ...")
        gen = generate_models([n], [basis], MODEL_CACHE)
        return load_model(n=n, basis=basis, root=MODEL_CACHE), MODEL_CACHE, gen["process_s"]


# ---------------------------------------------------------------------------
# fresh processes and their memory
# ---------------------------------------------------------------------------


def status_mb(pid, field: str) -> float:
    """VmHWM (peak RSS of the process's memory map) or VmRSS from /proc, MB; 0 if the process is gone."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0.0
    m = re.search(rf"^{field}:\s+(\d+) kB", text, re.M)
    return int(m.group(1)) / 1024.0 if m else 0.0


def peak_rss_mb() -> float:
    """This process's peak RSS. Not getrusage's ru_maxrss: Linux carries a parent's high-water mark over
    fork and exec into the child's, so a child started from a large process reports the parent's size."""
    return status_mb("self", "VmHWM")


class ChildMemory:
    """Samples the children of this process (the pool's workers) every ``dt`` s, in a thread: each one's
    peak RSS (VmHWM, the last sample before it exits) and the largest sum of RSS over this process and them."""

    def __init__(self, dt: float = 0.2):
        self.dt, self.peaks, self.total = dt, {}, 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        import psutil

        me = psutil.Process()
        while not self._stop.is_set():
            kids = [c.pid for c in me.children(recursive=True)]
            for pid in kids:
                self.peaks[pid] = max(self.peaks.get(pid, 0.0), status_mb(pid, "VmHWM"))
            self.total = max(self.total, status_mb("self", "VmRSS") + sum(status_mb(k, "VmRSS") for k in kids))
            self._stop.wait(self.dt)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def run_child(case: str, task: str, args: dict, env: dict | None = None, timeout: float | None = None) -> dict:
    """``task`` of benchmarks/<case>.py in a fresh Python process (its own RSS, its own environment); its last
    stdout line is JSON."""
    cmd = [sys.executable, str(HERE / f"{case}.py"), "--child", task, json.dumps(args)]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **(env or {})}, timeout=timeout)
    if res.returncode != 0:
        raise RuntimeError(f"child {case} {task} failed:\n{res.stderr[-3000:]}")
    return {**json.loads(res.stdout.strip().splitlines()[-1]), "stderr": res.stderr[-3000:]}


# ---------------------------------------------------------------------------
# command line and results
# ---------------------------------------------------------------------------


def add_shared(ap: argparse.ArgumentParser, *names: str) -> None:
    """The options of SHARED_OPTIONS named, unless another case has added them to this parser already."""
    for name in names:
        flags, kw = SHARED_OPTIONS[name]
        try:
            ap.add_argument(*flags, **kw)
        except argparse.ArgumentError:  # the runner's parser: added by an earlier case
            pass


def jsonable(x):
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return str(x) if isinstance(x, Path) else x


def write_json(path: Path, data: dict) -> None:
    """``data`` to ``path``, whole or not at all (an interrupted run leaves the last complete file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(jsonable(data), indent=1))


def command_line() -> str:
    """The command that is running, as the docs quote it: ``.venv/bin/python benchmarks/<script>.py ...``."""
    script = Path(sys.argv[0]).resolve()
    script = script.relative_to(ROOT) if ROOT in script.parents else script
    return " ".join([".venv/bin/python", str(script), *sys.argv[1:]])


def write_record(path: Path, data: dict, load_start: tuple | None = None) -> None:
    """A benchmark's numbers to ``path`` atomically, with the command line, the date (UTC) and the load average
    (at the start, if given, and now) that the docs' tables quote beside them."""
    head = {"command": command_line(), "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    if load_start is not None:
        head["loadavg_start"] = load_start
    head["loadavg_end"] = os.getloadavg()
    head["cores"] = os.cpu_count()
    write_json(path, {**head, **data})


def case_json(name: str, res: dict, quick: bool) -> Path:
    """Where a case's numbers go: beside its plot, else benchmarks/<case>.json (results/<case>-quick.json)."""
    if res.get("png"):
        return Path(res["png"]).with_suffix(".json")
    return ROOT / "results" / f"{name}-quick.json" if quick else HERE / f"{name}.json"


def write_case(name: str, res: dict, args: argparse.Namespace, started: dict) -> Path:
    """The case's JSON: the command that produced it, the machine (``started``: :func:`machine` before the
    run), the options, then the case's own numbers."""
    path = case_json(name, res, args.quick)
    options = {k: v for k, v in vars(args).items() if k != "child"}
    write_json(path, {"case": name, "command": command_line(), "machine": started, "args": options, **res})
    return path


def case_main(module, argv=None, extra=None) -> int:
    """Run one case module on its own: its options (and ``extra(ap)``'s, those it has only on its own),
    ``--child TASK JSON`` for its fresh processes, the run, its report and its JSON."""
    name = Path(module.__file__).stem
    ap = argparse.ArgumentParser(description=module.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    module.add_arguments(ap)
    if extra:
        extra(ap)
    add_shared(ap, "quick", "repeat")
    ap.add_argument("--child", nargs=2, metavar=("TASK", "JSON"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        task, payload = args.child
        print(json.dumps(module.CHILDREN[task](json.loads(payload))))
        return 0
    check_repeat(args.repeat)
    started, tic = machine(), time.perf_counter()
    res = module.run(args)
    res["wall_s"], res["loadavg_end"] = time.perf_counter() - tic, os.getloadavg()
    module.report(res)
    say(f"\n(numbers in {write_case(name, res, args, started)})")
    return 0

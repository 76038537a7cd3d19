# cableswing: everything a fresh machine needs, from two commands (`make demo`, `make test`).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
# the runtime alone, what `make demo` needs: no test tools, no SymPy, no study backends (see `demo`)
RUNTIME_STAMP := $(VENV)/.runtime-stamp
# what the demo imports, byte-compiled at install (every module these load): pip's own byte-compiling would compile
# every module of every package; without either, each run compiles these itself (also where PYTHONDONTWRITEBYTECODE
# is set, as on this project's machine, an import never writes its bytecode, so py_compile writes it here); only
# the venv's and this checkout's files: the system Python's own library is compiled at its install, and may be read-only
DEMO_IMPORTS := cableswing.cli, cableswing.io.result_figures, cableswing.io.comparison_figures, matplotlib.figure, \
	matplotlib.backends.backend_agg, h5netcdf, tqdm, PIL.PngImagePlugin
OUT    ?= results/paper-swing

.PHONY: venv model references test fuzz demo bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[model,test]'
	touch $(STAMP)

venv: $(STAMP)

$(RUNTIME_STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	[ $(STAMP) -nt pyproject.toml ] || $(PY) -m pip install --quiet --no-compile -e .
	$(PY) -c "import os, sys, py_compile, $(DEMO_IMPORTS); roots = (sys.prefix, os.getcwd()); \
	[py_compile.compile(f) for f in sorted({getattr(m, '__file__', None) or '' for m in list(sys.modules.values())}) \
	if f.endswith('.py') and f.startswith(roots)]"
	touch $(RUNTIME_STAMP)

## regenerate generated/ (SymPy stage); ARGS="--n 10 --sheaves 1,1" for other models
model: $(STAMP)
	$(PY) -m cableswing.modeling.generate $(ARGS)

## measure the converged references the package ships (the demo's; minutes): runtime/references/, keyed by a hash
## of the physics and the models, so a stale one is never read (tests/test_shipped_references.py checks they are current);
## a budget of 900 s, three times a run's default, so that a loaded machine still reaches n = 8
references: $(RUNTIME_STAMP)
	rm -f runtime/references/*.nc
	$(VENV)/bin/cableswing reference --case paper-swing --rerun --budget 900 --into runtime/references

## ruff (lint and format) and the tests
test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m pytest -q

## the property tests with 3000 examples each (a few minutes)
fuzz: $(STAMP)
	$(PY) -m pytest -q tests/test_fuzz_inputs.py --hypothesis-profile=fuzz --hypothesis-show-statistics

## the paper's swing case beside the converged model: result files, plots (tensions_vs_converged.png) and a summary in $(OUT)
## (only the runtime's own dependencies installed, and of them byte-compiled only what the demo imports)
demo: $(RUNTIME_STAMP)
	$(VENV)/bin/cableswing simulate --case paper-swing --compare-converged --out $(OUT)

## benchmarks/README.md: the speed benchmarks with their baselines (an hour or more); ARGS="--quick" for a smoke run
bench: $(STAMP)
	$(PY) benchmarks/bench.py $(ARGS)

clean:
	rm -rf $(VENV) results build *.egg-info

# FootSee workbench. `make demo` and `make test` set everything up in .venv first.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.footsee-installed
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export VTK_DEFAULT_OPENGL_WINDOW ?= vtkEGLRenderWindow
export PYVISTA_OFF_SCREEN ?= true
export MPLBACKEND ?= Agg
# The Mesa EGL / GL libraries VTK needs to render offscreen (Debian names).
SYSDEPS := libegl1 libegl-mesa0 libgl1 libglx-mesa0 libgl1-mesa-dri libxrender1 libxt6
PYTEST_WORKERS ?= 2

.PHONY: help setup sysdeps demo test test-fast fuzz lab figures figures-real bench clean

help:
	@echo "make demo    - set up .venv, build the default data, run the full demo"
	@echo "make test    - set up .venv, run the whole test suite (notebooks included)"
	@echo "make figures - regenerate figures/"
	@echo "make figures-real - regenerate the tables on the shared real data (~10 min)"
	@echo "make bench   - print the benchmark figures"
	@echo "make fuzz    - the long fuzz run of every reader and the kill-safe saves (~30 min)"
	@echo "make lab     - open the notebooks in JupyterLab"

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test,data,experiments]"
	$(PY) -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (footsee)" >/dev/null
	@touch $(STAMP)

setup: $(STAMP) sysdeps

# Install the Debian packages the 3D view needs, only where they are missing; and Chromium for the
# browser test of the player (tests/test_browser_player.py skips without it).
sysdeps:
	@if ! command -v chromium >/dev/null && [ ! -x /usr/bin/chromium ]; then \
	  if command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
	    echo "installing chromium (the browser test of the player)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null \
	      || echo "warning: chromium could not be installed; the browser test will be skipped"; \
	  else \
	    echo "warning: chromium missing and apt-get unavailable; the browser test will be skipped"; \
	  fi; \
	fi
	@if ! ldconfig -p | grep -q 'libEGL.so.1' || ! ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 && \
	     ! ls /usr/lib/*/dri/*_dri.so >/dev/null 2>&1; then \
	  if command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
	    echo "installing Mesa EGL/GL libraries: $(SYSDEPS)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(SYSDEPS) >/dev/null; \
	  else \
	    echo "warning: Mesa EGL/GL libraries missing and apt-get unavailable; 3D views will be skipped"; \
	  fi; \
	fi

demo: setup
	$(PY) -m footsee.cli demo

test: setup
	$(PY) -m pytest -n $(PYTEST_WORKERS) --dist loadfile tests notebooks --nbmake -p no:cacheprovider

test-fast: setup
	$(PY) -m pytest -n $(PYTEST_WORKERS) tests -m "not slow"

# The long robustness run: FUZZ_EXAMPLES mutated inputs per reader, FUZZ_KILLS killed saves; prints the counts.
FUZZ_EXAMPLES ?= 10000
FUZZ_KILLS ?= 35
FUZZ_REPORT ?= out/fuzz_report.jsonl
fuzz: setup
	@mkdir -p $(dir $(FUZZ_REPORT)) && rm -f $(FUZZ_REPORT)
	FOOTSEE_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) FOOTSEE_KILLS=$(FUZZ_KILLS) FOOTSEE_FUZZ_REPORT=$(abspath $(FUZZ_REPORT)) \
	  $(PY) -m pytest -n $(PYTEST_WORKERS) -p no:cacheprovider -q tests/test_fuzz.py tests/test_kill_save.py; \
	  status=$$?; $(PY) tests/fuzz_report.py $(FUZZ_REPORT) || status=1; exit $$status

figures: setup
	$(PY) -m experiments.make_figures

# tables that need the shared real data: pad validation, HDM05 protocols, recognition ceilings
figures-real: setup
	$(PY) -m experiments.validate_pad
	$(PY) -m experiments.real_mocap --workers 2
	$(PY) -m experiments.recognition_ceiling --workers 2

bench: setup
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b; done

lab: setup
	$(PY) -m pip install --quiet -e ".[lab]"
	PYVISTA_JUPYTER_BACKEND=static $(VENV)/bin/jupyter lab notebooks

clean:
	rm -rf $(VENV) data/default .pytest_cache

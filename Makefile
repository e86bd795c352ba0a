# Two entry points (see README): `make demo` installs everything and runs the main demo,
# `make test` installs what the tests need and runs the default (fast) test suite.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= results/demo
# Small matrices: multi-threaded BLAS only adds contention on this 2-core machine.
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: install system-deps demo demo-lipm test test-slow lint typecheck bench clean

system-deps:
	@bash scripts/install_system_deps.sh

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: system-deps $(STAMP)

demo: install
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(VENV)/bin/coexistence demo --out $(OUT)

demo-lipm: install
	$(VENV)/bin/coexistence demo --model lipm --out $(OUT)-lipm

test: install
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(PY) -m pytest -q

test-slow: install
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(PY) -m pytest -q -m slow

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests
	$(VENV)/bin/ruff format --check src tests

typecheck: $(STAMP)
	$(VENV)/bin/mypy

bench: $(STAMP)
	$(PY) benchmarks/run_all.py

clean:
	rm -rf $(VENV) results .pytest_cache .mypy_cache .ruff_cache

# kinova_splat: one command for the main job, one for the tests; both set up .venv.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
export MUJOCO_GL ?= egl

.PHONY: compare demo test lint format bench mutation clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip

$(VENV)/.installed-run: pyproject.toml | $(PY)
	$(PIP) install -q -e .
	touch $@

$(VENV)/.installed-dev: pyproject.toml | $(PY)
	$(PIP) install -q -e ".[dev]"
	touch $@ $(VENV)/.installed-run

## The main job: the default comparison on the shelf scene (results in runs/compare/).
compare: $(VENV)/.installed-run
	$(PY) -m kinova_splat compare --out runs --name compare

## Rendering demo: wrist RGB-D views and the ground-truth map as PLY (runs/demo).
demo: $(VENV)/.installed-run
	$(PY) -m kinova_splat demo --out runs/demo

## Lint, type check (mypy over the package) and the whole test suite.
test: $(VENV)/.installed-dev
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy
	$(PY) -m pytest -n 2 --dist loadfile

## Mutation testing of the safety rows (mutmut; not part of `make test`): runs/mutation/report.md
mutation: $(VENV)/.installed-dev
	$(PY) tools/mutation.py

lint: $(VENV)/.installed-dev
	$(VENV)/bin/ruff check .

format: $(VENV)/.installed-dev
	$(VENV)/bin/ruff format .

bench: $(VENV)/.installed-run
	$(PY) -m kinova_splat bench sim

clean:
	rm -rf $(VENV) runs out mutants .pytest_cache .ruff_cache

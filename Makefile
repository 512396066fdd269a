# The two commands of the README's quick start, `make demo` and `make test`. Each
# creates its own virtual environment ($(VENV)) on first use, so a fresh machine needs
# only python3 and pip. The environment gets the newest release of every dependency,
# downloaded afresh (no pip cache), so the tests run against what a new user installs.
#
# Other targets: `make lint`; `make pytest` (the test suite alone); `make install`.
# CONSTRAINTS=FILE installs through a pip constraints file instead, e.g. the minimum
# versions CI tests:  make pytest VENV=/tmp/venv-min CONSTRAINTS=.ci/minimum-versions.txt
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= results
CONSTRAINTS ?=
# pytest workers: the suite is sized for two cores
WORKERS ?= 2

PIP_INSTALL = $(BIN)/python -m pip install --quiet --no-cache-dir --upgrade
# The one definition of the test command (make test, make pytest and CI's minimum-versions run).
# Bytecode is written even where PYTHONDONTWRITEBYTECODE is set: the suite starts about a hundred
# interpreters, and each would compile the package and the rewritten test modules again.
PYTEST = env -u PYTHONDONTWRITEBYTECODE OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 \
	$(BIN)/pytest -n $(WORKERS) --durations=15

.PHONY: demo test pytest lint install clean

$(BIN)/.installed: pyproject.toml $(CONSTRAINTS)
	$(PYTHON) -m venv $(VENV)
	$(PIP_INSTALL) pip
	$(PIP_INSTALL) --upgrade-strategy eager $(if $(CONSTRAINTS),--constraint $(CONSTRAINTS)) -e '.[test]'
	$(BIN)/python -m saltation._compile
	touch $@

install: $(BIN)/.installed

demo: $(BIN)/.installed
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(BIN)/saltation reproduce --out $(OUT)

lint: $(BIN)/.installed
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/lint-imports
	$(BIN)/python .ci/minimum_versions.py --check

test: lint
	$(PYTEST)

pytest: $(BIN)/.installed
	$(PYTEST)

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .mypy_cache .ruff_cache

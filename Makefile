# Every target bootstraps .venv from pyproject.toml when .venv is missing or older than it.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint notebooks clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,symbolic]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/manip demo --force

test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder  # the files in tests/conftest.py's order

bench: $(STAMP)
	-$(BIN)/python -m pip install --quiet -e '.[test,symbolic,bench]' || echo "bench extra (roboticstoolbox-python) not installable: comparing against Pinocchio only"
	$(BIN)/python benchmarks/run.py

notebooks: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,symbolic,notebooks]'
	$(BIN)/jupyter lab examples

lint: $(STAMP)
	$(BIN)/ruff check manip tests tools benchmarks
	$(BIN)/ruff format --check manip tests tools benchmarks
	$(BIN)/lint-imports
	$(BIN)/mypy

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis

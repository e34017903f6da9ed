# Every target sets up .venv/ itself when it is missing or older than pyproject.toml.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: translate test lint format bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

## The README's first command (until the service lands): translate the bundled pancake plan.
translate: $(STAMP)
	$(BIN)/symbolink translate examples/pancake.plan

## The whole test suite, lint and architecture contracts included.
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

## Run every bench/NAME.py and collect their last-line JSON into docs/benchmarks.md.
bench: $(STAMP)
	$(BIN)/python bench/collect.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache

# Quick start: `make reproduce` (the paper reproduction into results/) and `make test` (the whole suite).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install reproduce test verify lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	$(BIN)/graindem warmup
	touch $(STAMP)

install: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/graindem reproduce --out results

test: $(STAMP)
	$(BIN)/ruff check src tests
	$(BIN)/mypy
	$(BIN)/python -m pytest -q
	$(BIN)/graindem verify --quick --out build/verify

verify: $(STAMP)
	$(BIN)/graindem verify --out results/verification

lint: $(STAMP)
	$(BIN)/ruff check src tests
	$(BIN)/mypy

clean:
	rm -rf $(VENV) results build .pytest_cache .mypy_cache

# The two commands of the README: `make demo` and `make test`. Both set up .venv/ first.
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?=
OUT ?= runs/demo

.PHONY: setup demo simulate test test-fast lint clean

setup:
	@bash scripts/setup.sh

demo: setup
	$(BIN)/baxter-dac demo $(SCENARIO) --out $(OUT)

simulate: setup
	$(BIN)/baxter-dac simulate $(SCENARIO) --out runs/simulate

test: setup
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

test-fast: setup
	$(BIN)/python -m pytest -m "not process"

lint: setup
	$(BIN)/ruff check .

clean:
	rm -rf runs build install log .pytest_cache

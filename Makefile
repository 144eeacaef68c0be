# The two commands of the README: `make demo` and `make test`. Both set up .venv/ first.
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?=
OUT ?= runs/demo

.PHONY: setup demo simulate test test-fast lint mutation mutation-module clean

setup:
	@bash scripts/setup.sh

demo: setup
	$(BIN)/baxter-dac demo $(SCENARIO) --out $(OUT)

simulate: setup
	$(BIN)/baxter-dac simulate $(SCENARIO) --out runs/simulate

test: setup
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

# The tests that need no DDS and no subprocess, spread over every core by pytest-xdist
# (FAST_JOBS=0: in one process; FAST_JOBS=N: N workers).
FAST_JOBS ?= auto
test-fast: setup
	$(BIN)/python -m pytest -m "not process" -n $(FAST_JOBS)

# Mutation testing of the safety core (setup.cfg [mutmut]; not in CI: docs/mutation.md says how long it takes).
# Every module in turn, judged by its own tests (scripts/mutation_all.py), then docs/mutation.md's table.
# MODULES narrows it to module names, e.g. MODULES='baxter_dac.gain_policy' or MODULES='baxter_sim.*'.
MODULES ?= *
mutation: setup
	$(BIN)/python scripts/mutation_all.py --only '$(MODULES)'

MUTANTS ?=
# One module's mutants judged by the tests you name (what `make mutation` does per module, without the table);
# its counts: `mutmut results --all true`.
#   make mutation-module MUTANTS='baxter_dac.loop*' TESTS=test_loop
TESTS ?=
mutation-module: setup
	@scripts/mutate_module.sh '$(MUTANTS)' '$(TESTS)'

lint: setup
	$(BIN)/ruff check .

clean:
	rm -rf runs build install log .pytest_cache mutants

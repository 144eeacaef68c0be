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

test-fast: setup
	$(BIN)/python -m pytest -m "not process"

# Mutation testing of the safety core (setup.cfg [mutmut]; not in CI: see docs/mutation.md for how long it takes).
# MUTANTS narrows the run to mutant name patterns, e.g. MUTANTS='baxter_dac.gain_policy*'.
MUTANTS ?=
mutation: setup
	@start=$$(date +%s); $(BIN)/mutmut run --max-children 2 $(MUTANTS) && \
	$(BIN)/python scripts/mutation_summary.py docs/mutation.md --seconds $$(( $$(date +%s) - start ))

# One module's mutants judged by its own tests (much faster for the loop, the laws and the trajectory); its counts:
# `mutmut results --all true` (docs/mutation.md's table is kept by hand from such runs: see there why).
#   make mutation-module MUTANTS='baxter_dac.loop*' TESTS=test_loop
TESTS ?=
mutation-module: setup
	@scripts/mutate_module.sh '$(MUTANTS)' '$(TESTS)'

lint: setup
	$(BIN)/ruff check .

clean:
	rm -rf runs build install log .pytest_cache mutants

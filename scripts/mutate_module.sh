#!/usr/bin/env bash
# Mutants of one module judged by its own fast tests: mutmut picks, per mutant, every fast test that reaches the
# mutated function, and for the loop, the laws or the trajectory that is most of the suite (each episode test
# reaches them), about 6 mutants a minute here. Narrowed to the module's own test file(s) with pytest's -k, the
# loop's 1513 mutants take about 16 minutes. A mutant that only another module's test kills counts as survived
# here: the narrowing can only make the result worse.
#
#   scripts/mutate_module.sh 'baxter_dac.loop*' test_loop
#   scripts/mutate_module.sh 'baxter_dac.trajectory.*' 'test_trajectory or test_goal_check'
#
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 2 ]; then
    echo "usage: $0 MUTANT_PATTERN PYTEST_K_EXPRESSION" >&2
    exit 2
fi
pattern=$1
tests=$2
# The selection is narrowed with PYTEST_ADDOPTS, which every pytest run of mutmut (the clean run, the stats, each
# mutant) reads: setup.cfg is not touched (an edited setup.cfg had ended up in a commit made during a run).
export PYTEST_ADDOPTS="${PYTEST_ADDOPTS:+$PYTEST_ADDOPTS }-k '$tests'"
.venv/bin/mutmut run --max-children 2 "$pattern"

#!/usr/bin/env bash
# Mutants of one module judged by its own fast tests: mutmut picks, per mutant, every fast test that reaches the
# mutated function, and for the loop, the laws or the trajectory that is most of the suite (each episode test
# reaches them), about 6 mutants a minute here. Narrowed to the module's own test file(s) with pytest's -k, the
# loop's 1444 mutants take about 15 minutes. A mutant that only another module's test kills counts as survived
# here: the narrowing can only make the result worse.
#
#   scripts/mutate_module.sh 'baxter_dac.loop*' test_loop
#   scripts/mutate_module.sh 'baxter_dac.trajectory.*' 'test_trajectory or test_goal_check'
#
# setup.cfg gets the -k for the run and is put back afterwards, whatever happens.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 2 ]; then
    echo "usage: $0 MUTANT_PATTERN PYTEST_K_EXPRESSION" >&2
    exit 2
fi
pattern=$1
tests=$2
cp setup.cfg setup.cfg.mutation-backup
trap 'mv setup.cfg.mutation-backup setup.cfg' EXIT
.venv/bin/python - "$tests" <<'PY'
import sys
from pathlib import Path

p = Path("setup.cfg")
s = p.read_text()
anchor = "pytest_add_cli_args_test_selection =\n    -m\n    not process\n"
if anchor not in s:
    sys.exit("setup.cfg: no pytest_add_cli_args_test_selection with '-m not process' to narrow")
p.write_text(s.replace(anchor, anchor + f"    -k\n    {sys.argv[1]}\n", 1))
PY
.venv/bin/mutmut run --max-children 2 "$pattern"

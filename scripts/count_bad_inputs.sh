#!/usr/bin/env bash
# Counts the bad inputs the test suite feeds lfd (docs/reliability.md "Counts"): the assertion
# sites that expect a refusal, and the files the fuzz regression test replays. A lower bound:
# a table-driven test counts once however many cases its table holds.
#   scripts/count_bad_inputs.sh [COMMIT]   (default: the working tree)
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:-}
grep_count() {  # pattern → matches in the tests (*_test.cc and tests/*.cc)
  if [ -n "$rev" ]; then git grep -hoE "$1" "$rev" -- '*_test.cc' 'tests/*.cc' | wc -l
  else git grep -hoE "$1" -- '*_test.cc' 'tests/*.cc' | wc -l; fi
}
files_under() {
  if [ -n "$rev" ]; then git ls-tree -r --name-only "$rev" -- "$1" | wc -l
  else git ls-files -- "$1" | wc -l; fi
}
library=$(grep_count 'InputErrorMessage\(|(EXPECT|ASSERT)_THROW\(')
cli=$(grep_count '\.code, [12]\)|EXPECT_NE\([a-z_.]*code, 0\)')
http=$(grep_count 'status, (400|404|405|408|413|415|503)\)')
seeds=$(files_under fuzz/corpus)
found=$(files_under tests/corpus)
echo "library refusals asserted: $library"
echo "CLI refusals asserted (exit 1 or 2): $cli"
echo "HTTP refusals asserted (4xx/503): $http"
echo "fuzz seeds replayed by FuzzRegression: $seeds"
echo "regression inputs replayed (tests/corpus): $found"
echo "total: $((library + cli + http + seeds + found))"

#!/usr/bin/env bash
# The short reliability jobs of issue #11, for CI: memcheck (the C host under valgrind),
# fuzz (every target for a short budget) and soak (10^5 DoSteps, 200 instantiate/free
# cycles). Runs all three, then fails if any failed. docs/reliability.md has the long runs.
#
#   scripts/reliability.sh
#
# Environment: RELIABILITY_FUZZ_SECONDS (per target, default 20); FMU, FMU_LIB,
# MODEL_DESCRIPTION, FMU_RESOURCES choose what memcheck and soak test (see those scripts).
set -uo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh || exit 1

if [ -z "${FMU:-}" ] && [ -z "${FMU_LIB:-}" ]; then
  echo "reliability: building the FMU library"
  cargo build -q --release -p uuv-tmv-fmu --lib || exit 1
fi

passed=0
failed=()
run() {
  local name=$1
  shift
  echo "=== reliability: $name: $*"
  local t0=$SECONDS
  if "$@"; then
    passed=$((passed + 1))
    echo "=== reliability: $name ok ($((SECONDS - t0)) s)"
  else
    failed+=("$name")
    echo "=== reliability: $name FAILED ($((SECONDS - t0)) s)"
  fi
}

run memcheck scripts/memcheck.sh -calls 3000 -cycles 10
run fuzz scripts/fuzz.sh "${RELIABILITY_FUZZ_SECONDS:-20}"
run soak python3 scripts/soak.py --steps 100000 --cycles 200

[ ${#failed[@]} -gt 0 ] && echo "reliability: failed: ${failed[*]}"
echo "reliability: $passed passed, ${#failed[@]} failed"
[ ${#failed[@]} -eq 0 ]

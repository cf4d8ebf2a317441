#!/usr/bin/env bash
# Every test: formatting and lints (Rust: rustfmt, clippy; Python: ruff, mypy), the Rust
# unit and integration tests, the FMU packaged for every platform and checked, the FMPy /
# libcosimpy / fmi-crate / Wine / Dask suites against it, then the bounded reliability jobs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# The fuzz targets' build (ASan + coverage, its own target directory fuzz/target) starts
# now in the background at the lowest priority: it takes the cycles the steps below leave
# idle (single-threaded link-time optimisation, the Python suites), and the reliability
# jobs at the end wait for it. Its output is shown if it fails.
fuzz_log="$(mktemp)"
set -m # the build gets its own process group, so that an early exit stops all of it
nice -n 19 scripts/fuzz.sh --build >"$fuzz_log" 2>&1 &
fuzz_build=$!
set +m
trap '[ -n "$fuzz_build" ] && kill -- -"$fuzz_build" 2>/dev/null; rm -f "$fuzz_log"' EXIT
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -q -- -D warnings
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/mypy --config-file python/pyproject.toml
cargo run -q --release -p fmu-build -- --check
cargo run -q --release -p fmu-build -- --osp
# The binaries the Python suites run (fmu-check, hydro-fit, paper-study; fmu-build is built
# above), then the Rust tests in their own profile (Cargo.toml: release without LTO).
cargo build -q --release -p fmu-check -p hydro-fit -p uuv-tmv --bins
cargo test --workspace --profile release-test
.venv/bin/python -m pytest -q tests/python
if ! wait "$fuzz_build"; then
  fuzz_build=""
  cat "$fuzz_log" >&2
  echo "test: building the fuzz targets failed" >&2
  exit 1
fi
fuzz_build="" # done: nothing left for the exit trap to stop
sed -n 's/^/test: /p' "$fuzz_log"
# The short, bounded reliability jobs: memcheck (C host under valgrind, load/unload
# cycles), every fuzz target for 10 s, a 10^5-step soak (docs/reliability.md).
FMU=target/fmu/UuvTmvSeparation.fmu RELIABILITY_FUZZ_SECONDS=10 scripts/reliability.sh

#!/usr/bin/env bash
# Every test: formatting and lints (Rust: rustfmt, clippy; Python: ruff, mypy), the Rust
# unit and integration tests, the FMU packaged for every platform and checked, the FMPy /
# libcosimpy / fmi-crate / Wine / Dask suites against it, then the bounded reliability jobs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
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
# The short, bounded reliability jobs: memcheck (C host under valgrind, load/unload
# cycles), every fuzz target for 10 s, a 10^5-step soak (docs/reliability.md).
FMU=target/fmu/UuvTmvSeparation.fmu RELIABILITY_FUZZ_SECONDS=10 scripts/reliability.sh

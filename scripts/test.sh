#!/usr/bin/env bash
# Every test: formatting and lints, the Rust unit and integration tests, the FMU
# packaged and checked, then the FMPy / libcosimpy / fmi-crate suites against it.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -q -- -D warnings
cargo run -q --release -p fmu-build -- --check
cargo run -q --release -p fmu-build -- --osp
cargo test --workspace --release
cargo build --release --workspace
.venv/bin/python -m pytest -q tests/python

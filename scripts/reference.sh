#!/usr/bin/env bash
# The main job: build target/fmu/UuvTmvSeparation.fmu and simulate the paper's reference
# separation (k_m = 5, 10 m) through FMPy; prints the result beside the paper's Table 5
# and writes out/reference.png. Then the native replay of the whole study.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
# The build is quiet unless it fails (fmu-build shows cargo's output with the error).
echo "building target/fmu/*.fmu (a few minutes on a fresh machine) ..."
cargo run -q --release -p fmu-build -- --osp >out/fmu-build.log
.venv/bin/python python/reference.py "$@"
echo
cargo run -q --release --bin paper-study -- --csv-dir out/csv

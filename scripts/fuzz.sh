#!/usr/bin/env bash
# Coverage-guided fuzzing (libFuzzer) of the fuzz/ crate's targets, each for a bounded
# time. Fails on any crash, panic, hang (an input slower than FUZZ_TIMEOUT), leak or
# out-of-memory, and on any reproducer under fuzz/regressions/<target>/ that still fails.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     # SECONDS per target, default 25; all targets
#   scripts/fuzz.sh --build [TARGET...]       # only build them (scripts/test.sh does this
#                                             # in the background, then fuzzes)
#
# Environment: FUZZ_TIMEOUT (s per input, default 10), FUZZ_RSS_MB (default 2048),
# FUZZ_JOBS (targets fuzzed at a time, default the number of cores).
#
# The build is what `cargo fuzz build` does (cargo-fuzz 0.13.2 defaults: ASan, sancov
# inline-8bit-counters + pc-table + trace-compares, debug assertions, --cfg fuzzing,
# --target so build scripts and proc macros stay uninstrumented), done with cargo
# directly so that CI needs no `cargo install cargo-fuzz`; RUSTC_BOOTSTRAP=1 lets the
# stable toolchain take the -Z flag. `cargo fuzz run <target>` works on the same crate
# (see fuzz/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."

build_only=0
if [ "${1:-}" = "--build" ]; then
  build_only=1
  shift
  secs=0
else
  secs=${1:-25}
  shift || true
fi
timeout_s=${FUZZ_TIMEOUT:-10}
rss_mb=${FUZZ_RSS_MB:-2048}
triple=$(rustc -vV | sed -n 's/^host: //p')

all_targets=$(sed -n 's/^name = "\(.*\)"$/\1/p' fuzz/Cargo.toml | grep -v '^uuv-tmv-fuzz$')
targets=${*:-$all_targets}

# Exactly the RUSTFLAGS of `cargo fuzz build` (cargo-fuzz 0.13.2, defaults, x86_64 Linux),
# in its order, so that `cargo fuzz` and this script share one build in fuzz/target.
flags="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4"
flags+=" -Cllvm-args=-sanitizer-coverage-inline-8bit-counters"
flags+=" -Cllvm-args=-sanitizer-coverage-pc-table"
flags+=" -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
flags+=" -Cllvm-args=-simplifycfg-branch-fold-threshold=0 -Zsanitizer=address"
flags+=" -Cllvm-args=-sanitizer-coverage-stack-depth -Cdebug-assertions -Ccodegen-units=1"

echo "fuzz: building targets ($triple, ASan + coverage)"
t0=$(date +%s)
RUSTC_BOOTSTRAP=1 RUSTFLAGS="$flags${RUSTFLAGS:+ $RUSTFLAGS}" \
  cargo build -q --manifest-path fuzz/Cargo.toml --target "$triple" \
  --release --config 'profile.release.debug="line-tables-only"' \
  $(for t in $targets; do printf -- '--bin %s ' "$t"; done)
echo "fuzz: build took $(( $(date +%s) - t0 )) s"
[ "$build_only" -eq 1 ] && exit 0
bindir=fuzz/target/$triple/release

export ASAN_OPTIONS="detect_odr_violation=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
mkdir -p fuzz/work fuzz/artifacts

# fuzz_one TARGET: replay its reproducers, then fuzz it; prints its lines, returns 1 on
# a failure.
fuzz_one() {
  local t=$1
  local bin=$bindir/$t
  local log=fuzz/work/$t.log
  # 1. Known reproducers: each input once. They stay failing until the library is fixed.
  if compgen -G "fuzz/regressions/$t/*" >/dev/null; then
    if ! "$bin" -runs=1 -timeout="$timeout_s" -rss_limit_mb="$rss_mb" fuzz/regressions/"$t"/* \
        >"$log.regressions" 2>&1; then
      echo "fuzz: $t: FAILED on a reproducer in fuzz/regressions/$t/ (log: $log.regressions)"
      grep -m3 -E "panicked at|ERROR: libFuzzer|Running: " "$log.regressions" | sed 's/^/    /' || true
      return 1
    fi
  fi
  # 2. Fuzz from the committed seeds (read-only) into a scratch corpus.
  mkdir -p fuzz/work/"$t" fuzz/artifacts/"$t"
  if "$bin" -max_total_time="$secs" -timeout="$timeout_s" -rss_limit_mb="$rss_mb" \
      -print_final_stats=1 -artifact_prefix=fuzz/artifacts/"$t"/ \
      fuzz/work/"$t" fuzz/corpus/"$t" >"$log" 2>&1; then
    stats=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 | sed 's/^#\([0-9]*\)[[:space:]]*DONE/\1 runs,/')
    echo "fuzz: $t: ok in ${secs}s: $stats"
  else
    echo "fuzz: $t: FAILED (log: $log)"
    grep -m5 -E "panicked at|ERROR: |SUMMARY: |Test unit written to" "$log" | sed 's/^/    /' || true
    echo "    reproduce: $bin <artifact>; minimise: $bin -minimize_crash=1 -runs=10000 <artifact>"
    return 1
  fi
}

# FUZZ_JOBS targets at a time (default: the number of cores; libFuzzer runs one thread
# per process), each with its own SECONDS; their lines are printed in target order.
jobs_max=${FUZZ_JOBS:-$(nproc)}
pids=()
for t in $targets; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do
    wait -n || true
  done
  fuzz_one "$t" >fuzz/work/"$t".result 2>&1 &
  pids+=("$!")
done
passed=0
failed=0
i=0
for t in $targets; do
  if wait "${pids[$i]}"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
  fi
  cat fuzz/work/"$t".result
  i=$((i + 1))
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

#!/usr/bin/env bash
# The plant FMU built with profile-guided optimisation (linux64 only): the same source and
# the same results, its hot paths laid out together by the compiler from a profile of the
# reference scenario. For real-time and closed-loop users: through FMPy the closed-loop
# step's cost above the trivial FMU's drops by about a quarter (docs/performance.md,
# "Profile-guided layout").
#
#   scripts/pgo_fmu.sh [OUT_DIR]        # default target/fmu-pgo; needs scripts/setup.sh
#
# 1. the plant's library instrumented (-Cprofile-generate), in target/pgo/gen (target/ is
#    $CARGO_TARGET_DIR where that is set);
# 2. trained by benches/layer_cost.c, a C host: the reference scenario at 1 ms, plain
#    (doStep alone) and closed loop (setReal(M_elev) + doStep), through FMI 2 and FMI 3;
#    the profile merged by llvm-profdata (rustup's llvm-tools component, added here);
# 3. the FMU built with -Cprofile-use by fmu-build in target/pgo/use (CARGO_TARGET_DIR:
#    the usual target/ is left alone), written to OUT_DIR;
# 4. checked: layer_cost's final pitch, plain and closed loop, FMI 2 and FMI 3, must have
#    the same 17 digits as the usual build's (target/release), else the script fails.
#    It prints both builds' time per step beside each other (best of 20 runs, one after
#    the other: a figure, not a test).
#
# About 2.5 minutes on 2 cores (two release builds of the plant and its dependencies with
# other flags). Not part of scripts/test.sh; the FMU it writes passes the Python suites
# with UUVTMV_FMU=OUT_DIR/UuvTmvSeparation.fmu.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
out=$(realpath -m "${1:-target/fmu-pgo}")
usual_target=${CARGO_TARGET_DIR:-$root/target} # the usual build's, for fmu-build and the comparison
pgo=$usual_target/pgo

rustup component add llvm-tools-preview >/dev/null 2>&1 || true
profdata=$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/llvm-profdata
if [ ! -x "$profdata" ]; then
  echo "pgo_fmu: llvm-profdata not found ($profdata): rustup component add llvm-tools-preview" >&2
  exit 1
fi

res=$root/resources
# layer_cost reads the value references from the model description of the mode's ABI
md_of() { case $1 in *3) echo "$root/modelDescription/fmi3/UuvTmvSeparation.xml" ;; *) echo "$root/modelDescription/UuvTmvSeparation.xml" ;; esac; }
host=$pgo/layer_cost
mkdir -p "$pgo"
rm -rf "$pgo/raw" "$pgo/merged.profdata"
cc -O2 -o "$host" benches/layer_cost.c -ldl

echo "pgo_fmu: 1/4 the instrumented build"
RUSTFLAGS="-Cprofile-generate=$pgo/raw" CARGO_TARGET_DIR=$pgo/gen \
  cargo build -q --release -p uuv-tmv-fmu --lib
echo "pgo_fmu: 2/4 training on the reference scenario"
for mode in plain closed plain3 closed3; do
  "$host" "$pgo/gen/release/libuuv_tmv_fmu.so" "$(md_of $mode)" "$mode" 20 "$res" >/dev/null
done
"$profdata" merge -o "$pgo/merged.profdata" "$pgo/raw"
echo "pgo_fmu: 3/4 the optimised build"
cargo build -q --release -p fmu-build
RUSTFLAGS="-Cprofile-use=$pgo/merged.profdata" CARGO_TARGET_DIR=$pgo/use \
  "$usual_target/release/fmu-build" --fmu UuvTmvSeparation --platform linux64 --out-dir "$out" --osp
echo "pgo_fmu: 4/4 the same bits as the usual build"
cargo build -q --release -p uuv-tmv-fmu --lib
usual=$usual_target/release/libuuv_tmv_fmu.so
optimised=$pgo/use/release/libuuv_tmv_fmu.so
status=0
for mode in plain closed plain3 closed3; do
  a=$("$host" "$usual" "$(md_of $mode)" "$mode" 20 "$res")
  b=$("$host" "$optimised" "$(md_of $mode)" "$mode" 20 "$res")
  # "MODE: 20 x 830 steps, final eta X, best T ns per step"
  eta_a=$(sed -n 's/.*final eta \([^,]*\),.*/\1/p' <<<"$a")
  eta_b=$(sed -n 's/.*final eta \([^,]*\),.*/\1/p' <<<"$b")
  ns_a=$(sed -n 's/.*best \([0-9.]*\) ns.*/\1/p' <<<"$a")
  ns_b=$(sed -n 's/.*best \([0-9.]*\) ns.*/\1/p' <<<"$b")
  same=yes
  if [ -z "$eta_a" ] || [ "$eta_a" != "$eta_b" ]; then
    same=NO
    status=1
  fi
  printf '  %-8s final eta %s (usual) %s (pgo): same bits %s; best %s ns vs %s ns per step\n' \
    "$mode" "$eta_a" "$eta_b" "$same" "$ns_a" "$ns_b"
done
if [ $status -ne 0 ]; then
  echo "pgo_fmu: the optimised build does not reproduce the usual one's results" >&2
  exit 1
fi
echo "pgo_fmu: wrote $out/UuvTmvSeparation.fmu and $out/fmi3/UuvTmvSeparation.fmu"

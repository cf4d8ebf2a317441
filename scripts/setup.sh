#!/usr/bin/env bash
# Install what the build and the tests need on a fresh Debian machine:
# libclang for fmi-sys's bindgen, and a Python venv (.venv) with the pinned packages of
# requirements.txt (FMPy, libcosimpy, pytest, matplotlib). Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

# apt_need WHY [APT-OPTION...] -- PACKAGE...: install the Debian packages not yet installed.
apt_need() {
  local why=$1; shift
  local opts=()
  while [ "$1" != "--" ]; do opts+=("$1"); shift; done
  shift
  local missing=()
  for pkg in "$@"; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "setup: installing ${missing[*]} ($why)"
  local sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  # apt's progress and debconf notes go to a log, shown only if the install fails.
  local log; log="$(mktemp)"
  if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${opts[@]}" "${missing[@]}"; } >"$log" 2>&1; then
    cat "$log" >&2; rm -f "$log"; echo "setup: apt-get failed" >&2; return 1
  fi
  rm -f "$log"
}

apt_need "bindgen for fmi-sys" -- libclang1-14 libclang-common-14-dev

if [ ! -x .venv/bin/python ] || ! cmp -s requirements.txt .venv/.requirements 2>/dev/null; then
  echo "setup: creating .venv with requirements.txt"
  python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check -r requirements.txt
  cp requirements.txt .venv/.requirements
fi

# The uuvtmv package (python/, console command `uuvtmv`), editable, its dependencies
# already pinned above.
if ! .venv/bin/python -c 'import uuvtmv.sweep' >/dev/null 2>&1 || [ ! -x .venv/bin/uuvtmv ]; then
  echo "setup: installing python/ (uuvtmv) into .venv"
  .venv/bin/pip install -q --disable-pip-version-check --no-deps -e python
fi

# --- Cross platforms (issue #10, docs/platforms.md) -----------------------------------
# fmu-build packs win64 and darwin64 binaries besides linux64: Rust's standard library for
# the three cross targets, Debian's mingw-w64 linker (win64), Wine for the win64 test, and
# zig + cargo-zigbuild from PyPI in .venv-cross (darwin64). Safe to run again.
if command -v rustup >/dev/null 2>&1; then
  installed_targets="$(rustup target list --installed)"
  for t in x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin; do
    grep -qx "$t" <<<"$installed_targets" || { echo "setup: rustup target add $t"; rustup --quiet target add "$t" 2>/dev/null || rustup target add "$t"; }
  done
else
  echo "setup: rustup not found: fmu-build will report win64/darwin64 as unavailable" >&2
fi
apt_need "cross platforms" --no-install-recommends -- gcc-mingw-w64-x86-64 wine wine64
if [ ! -x .venv-cross/bin/cargo-zigbuild ] || ! cmp -s requirements-cross.txt .venv-cross/.requirements 2>/dev/null; then
  echo "setup: creating .venv-cross with requirements-cross.txt"
  python3 -m venv .venv-cross
  .venv-cross/bin/pip install -q --disable-pip-version-check -r requirements-cross.txt
  cp requirements-cross.txt .venv-cross/.requirements
fi
# --- end of cross platforms ---------------------------------------------------------

# --- Reliability jobs (scripts/reliability.sh; docs/reliability.md) ---------------------
# valgrind for scripts/memcheck.sh; gcc/g++ for its C host and for the libFuzzer runtime
# that the libfuzzer-sys crate compiles. Nothing else: scripts/fuzz.sh builds the fuzz
# targets with plain cargo (no cargo-fuzz install), and the ASan runtime ships with rustc.
apt_need "reliability jobs" -- valgrind gcc g++

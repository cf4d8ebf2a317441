#!/usr/bin/env bash
# Install what the build and the tests need on a fresh Debian machine:
# libclang for fmi-sys's bindgen, and a Python venv (.venv) with the pinned packages of
# requirements.txt (FMPy, libcosimpy, pytest, matplotlib). Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
for pkg in libclang1-14 libclang-common-14-dev; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing ${need_apt[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ] || ! cmp -s requirements.txt .venv/.requirements 2>/dev/null; then
  echo "setup: creating .venv with requirements.txt"
  python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check -r requirements.txt
  cp requirements.txt .venv/.requirements
fi

# --- Reliability jobs (scripts/reliability.sh; docs/reliability.md) ---------------------
# valgrind for scripts/memcheck.sh; gcc/g++ for its C host and for the libFuzzer runtime
# that the libfuzzer-sys crate compiles. Nothing else: scripts/fuzz.sh builds the fuzz
# targets with plain cargo (no cargo-fuzz install), and the ASan runtime ships with rustc.
need_rel=()
for pkg in valgrind gcc g++; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_rel+=("$pkg")
done
if [ ${#need_rel[@]} -gt 0 ]; then
  echo "setup: installing ${need_rel[*]} (reliability jobs)"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_rel[@]}" >/dev/null
fi

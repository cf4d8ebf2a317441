#!/usr/bin/env bash
# Memcheck job: tests/memcheck/host.c (a hostile C master, dlopen/dlsym on the FMU's
# shared library) under valgrind. Fails on any host check (a status outside 0..4, a
# crash, a valid instantiate refused, ...), any valgrind error and any definite leak.
#
#   scripts/memcheck.sh [-calls N] [-cycles N] [-seed S] [-instances K] [-tmax T] [-big N]
#       defaults: 3000 random calls, 10 load/unload cycles (after the first load)
#
# What is tested (environment):
#   FMU=path.fmu          an FMU archive: its binary, modelDescription.xml and resources/
#   FMU_LIB=path.so       else this library (default target/release/libuuv_tmv_fmu.so, built
#                         with `cargo build --release -p uuv-tmv --lib` when missing)
#   MODEL_DESCRIPTION=    default modelDescription/UuvTmvSeparation.xml
#   FMU_RESOURCES=dir     default resources/ (what fmu-build packs); the host also uses a
#                         copy with tests/memcheck/hydro.json added (the coefficient database)
#   MEMCHECK_NATIVE_ONLY=1  skip valgrind (a quick run of the host's own checks)
#   MEMCHECK_SUPPRESSIONS=file  valgrind suppressions, e.g. tests/memcheck/issue-11-guid.supp
#                         to look past the known leak of issue #11 (never in CI)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
work=$root/target/memcheck
mkdir -p "$work"

if [ -n "${FMU:-}" ]; then
  rm -rf "$work/fmu"
  python3 -c 'import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])' "$FMU" "$work/fmu"
  lib=$(ls "$work"/fmu/binaries/linux64/*.so | head -1)
  md=$work/fmu/modelDescription.xml
  res=$work/fmu/resources
else
  lib=${FMU_LIB:-target/release/libuuv_tmv_fmu.so}
  if [ -z "${FMU_LIB:-}" ] && [ ! -f "$lib" ]; then
    echo "memcheck: building the FMU library"
    cargo build -q --release -p uuv-tmv-fmu --lib
  fi
  md=${MODEL_DESCRIPTION:-modelDescription/UuvTmvSeparation.xml}
  res=${FMU_RESOURCES:-resources}
fi
[ -f "$lib" ] || { echo "memcheck: no library at $lib" >&2; exit 1; }
lib=$(realpath "$lib")
res=$(realpath "$res")

# The variables and GUID for the host, from the model description.
python3 tests/memcheck/gen_vars.py "$md" "$work/vars.h"
gcc -std=c11 -D_GNU_SOURCE -O1 -g -Wall -Wextra -Werror -I"$work" \
  tests/memcheck/host.c -o "$work/host" -ldl -lm

# Two resource dirs: as packed, and with a coefficient database (hydro.json) beside it.
rm -rf "$work/res-hydro"
cp -r "$res" "$work/res-hydro"
cp tests/memcheck/hydro.json "$work/res-hydro/hydro.json"
uris=("file://$res" "file://$work/res-hydro")

args=(-calls 3000 -cycles 10 "$@")
echo "memcheck: native run"
"$work/host" "$lib" "${uris[@]}" "${args[@]}"
if [ "${MEMCHECK_NATIVE_ONLY:-0}" = 1 ]; then
  echo "memcheck: 1 passed, 0 failed (native only)"
  exit 0
fi

echo "memcheck: valgrind run"
log=$work/valgrind.log
t0=$(date +%s)
set +e
# --keep-debuginfo keeps the symbols of the library after dlclose, for the leak stacks.
supp=()
[ -n "${MEMCHECK_SUPPRESSIONS:-}" ] && supp=(--suppressions="$MEMCHECK_SUPPRESSIONS")
valgrind -q "${supp[@]}" --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
  --show-leak-kinds=definite --keep-debuginfo=yes --num-callers=30 --log-file="$log" \
  "$work/host" "$lib" "${uris[@]}" "${args[@]}"
rc=$?
set -e
echo "memcheck: valgrind took $(( $(date +%s) - t0 )) s (log: ${log#"$root"/})"
if [ "$rc" -ne 0 ]; then
  echo "memcheck: FAILED (exit $rc)"
  grep -E "Invalid |uninitialised|Mismatched|Jump to|Syscall param|overlap" "$log" | sed 's/^==[0-9]*== /    /' | sort | uniq -c | head -20 || true
  awk '/definitely lost in/ {b += $2; gsub(/,/, "", $5); n += $5}
       END {if (b) printf "    definitely lost: %d bytes in %d blocks\n", b, n}' "$log"
  # The first frame inside the FMU of each definite leak, to name its cause.
  awk '/definitely lost in/ {inleak=1; next}
       inleak && /by 0x/ && !/alloc::|core::fmt|RawVec|realloc|malloc|calloc/ {sub(/^==[0-9]*== +by 0x[0-9A-F]+: /, ""); print "    leak from: " $0; inleak=0}
       /^==[0-9]*== $/ {inleak=0}' "$log" | sort | uniq -c || true
  echo "memcheck: 0 passed, 1 failed"
  exit 1
fi
# FMI 3.0: one load/run/unload cycle of the same library through its fmi3* functions, by
# tests/platforms/fmu_host3.c (event mode and early return on the reference scenario).
# Its FMI 3.0 description is the committed one of the model identifier (the library's
# name inside an FMU; the plant's for the default library).
id=$(basename "$lib" .so); id=${id#lib}
[ "$id" = uuv_tmv_fmu ] && id=UuvTmvSeparation
md3=$root/modelDescription/fmi3/$id.xml
if [ -f "$md3" ]; then
  gcc -std=c11 -D_GNU_SOURCE -O1 -g -Wall -Wextra -Werror tests/platforms/fmu_host3.c -o "$work/host3" -ldl
  mapfile -t host3_args < <(python3 - "$md3" <<'PY'
import sys, xml.etree.ElementTree as ET
r = ET.parse(sys.argv[1]).getroot()
vr = {v.get("name"): v.get("valueReference") for v in r.find("ModelVariables")}
print(r.get("instantiationToken"))
for n in ["T_trim", "M_elev_trim", "T_thrust", "M_elev", "f_sep", "phase", "d_eta", "v_s", "t_L", "t_exit"]:
    print(vr[n])
PY
)
  echo "memcheck: FMI 3.0 load/unload cycle under valgrind"
  log3=$work/valgrind-fmi3.log
  set +e
  valgrind -q "${supp[@]}" --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
    --show-leak-kinds=definite --keep-debuginfo=yes --num-callers=30 --log-file="$log3" \
    "$work/host3" "$lib" "$res/" "${host3_args[@]}" >/dev/null
  rc=$?
  set -e
  if [ "$rc" -ne 0 ]; then
    echo "memcheck: FMI 3.0 cycle FAILED (exit $rc, log: ${log3#"$root"/})"
    echo "memcheck: 0 passed, 1 failed"
    exit 1
  fi
fi
echo "memcheck: 1 passed, 0 failed"

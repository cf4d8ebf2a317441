"""Pack the bench's SSP archive: bench/SystemStructure.ssd plus the three FMUs from
target/fmu under resources/ (the FMUs are build outputs, so the .ssp is too).

    python bench/pack_ssp.py                      # -> target/bench/UuvTmvBench.ssp
    python bench/pack_ssp.py --out X.ssp --fmu-dir DIR
"""

from __future__ import annotations

import argparse
import os
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import make_bench  # noqa: E402

DEFAULT_OUT = os.path.join(make_bench.ROOT, "target", "bench", make_bench.NAME + ".ssp")


def pack(out: str = DEFAULT_OUT, fmu_dir: str = make_bench.FMU_DIR, ssd: str = make_bench.SSD) -> str:
    """Write the .ssp and return its path; fails naming a missing FMU."""
    fmus = [make_bench.fmu_path(c, fmu_dir) for c in make_bench.COMPONENTS]
    missing = [f for f in fmus if not os.path.exists(f)]
    if missing:
        raise FileNotFoundError(f"{', '.join(missing)} missing: build with `cargo run --release -p fmu-build -- --osp`")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    tmp = out + ".tmp"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(ssd, "SystemStructure.ssd")
        for f in fmus:
            z.write(f, "resources/" + os.path.basename(f))
    os.replace(tmp, out)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=DEFAULT_OUT)
    ap.add_argument("--fmu-dir", default=make_bench.FMU_DIR)
    args = ap.parse_args(argv)
    print(f"wrote {pack(args.out, args.fmu_dir)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Speed of a sweep: the same Monte Carlo cases (the worked example, to 0.9 s) several
ways in one run, side by side, and the ratios the sweeps are held to (docs/sweeps.md).

    .venv/bin/python scripts/bench_sweep.py [--cases 500000] [--baseline-cases 20000] [--step 0.01]

1. a plain single-process FMPy loop (FMU2Slave's own methods, one instance, fmi2Reset
   between cases, f_sep set only at the pulse edges, the metrics read once at the end)
   over the first --baseline-cases cases (its rate does not depend on how many);
2. the FMPy case runner (`--runner fmpy`) in this process, over the same baseline cases;
3. the compiled case runner (`--runner compiled`, sweep-runner/) in this process, every case;
4. the native plant on every case, in-process Rust with no FMI layer
   (`cargo build --release -p uuv-tmv-fmu --example native_cases`);
5. the compiled runner in one process alone, then in two processes at once (100 000
   cases each, this script with --runner-child), alternating --sweep-repeats times, the
   best of each: the machine's own scaling for two busy processes, which bounds the
   cases' phase of two workers;
6. `uuvtmv sweep STUDY --workers 1` and `--workers 2` as a user runs them (this checkout's
   package), --sweep-repeats times each, alternating, the best of each compared (as the
   plain loop of 1. is the best of as many runs; every run is printed):
   the command's wall time from start to exit, with the interpreter's start-up,
   the Dask LocalCluster, the Parquet parts, results.parquet, the summary and the plots;
   the CPU time of all its processes; and where the wall time went (its summary's timing);
7. the compiled runner at a 1-s step on 2000 cases: the same metrics as at --step.

Besides the ratios it prints, for the 2-worker sweep, the most its end-to-end ratio could
be with the CPU time it took: on C cores its wall time is at least its CPU time / C.

Prints cases/min, CPU µs per case, the ratios against their targets, and the load average
at the start and the end. A figure, not a test: the machine's other load shows in it.
"""

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import psutil

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

import pyarrow.parquet as pq  # noqa: E402

from uuvtmv import compiled  # noqa: E402
from uuvtmv.driver import DEFAULT_FMU, Plant  # noqa: E402
from uuvtmv.plan import make_plan  # noqa: E402
from uuvtmv.runner import FmuSource, communication_points, run_batch  # noqa: E402
from uuvtmv.study import FmuInfo, load_study, with_settings  # noqa: E402
from uuvtmv.sweep import run_serial_batch  # noqa: E402

EXAMPLE = os.path.join(ROOT, "studies", "mc_depth_pulse.toml")  # the worked example study


def rss():
    return psutil.Process().memory_info().rss


def plain_loop(plan, fmu, n):
    """FMPy's FMU2Slave methods, nothing else: the baseline."""
    p = Plant(fmu)
    vr = p.vr
    metric_vrs = [vr[m.name] for m in plan.study.info.metrics if m.type == "Real"] + [vr["etad_min"], vr["sink_max"]]
    f_vr = [vr["f_sep"]]
    st = plan.study
    out = np.empty(n)

    def case(i):
        _, params, scen = plan.case(i)
        fmu_ = p.fmu
        fmu_.setupExperiment(startTime=0.0, stopTime=st.end)
        p.set(**params)
        fmu_.enterInitializationMode()
        fmu_.exitInitializationMode()
        T, M = fmu_.getReal([vr["T_trim"], vr["M_elev_trim"]])
        fmu_.setReal([vr["T_thrust"], vr["M_elev"]], [T, M])
        t0 = scen["fire_time"]
        t1 = t0 + scen["pulse_duration"]
        pts = communication_points(st.step, st.end, (t0, t1))
        for a, b in zip(pts, pts[1:]):
            if a == t0:
                fmu_.setReal(f_vr, [scen["pulse_force"]])
            elif a == t1:
                fmu_.setReal(f_vr, [0.0])
            fmu_.doStep(a, b - a)
        m = fmu_.getReal(metric_vrs)  # the event metrics and the trajectory extrema
        fmu_.reset()
        return m[metric_vrs.index(vr["d_eta"])]

    case(0)  # warm
    m0 = rss()
    t, c = time.perf_counter(), time.process_time()
    for i in range(n):
        out[i] = case(i)
    dt, cpu = time.perf_counter() - t, time.process_time() - c
    return dt, cpu, rss() - m0, out


def fmpy_runner(plan, src, n):
    """The FMPy case runner in this process over the first n cases."""
    st = plan.study
    run_batch(src, None, st.step, st.end, plan.metric_vars, [plan.case(0)])  # warm
    cases = [plan.case(i) for i in range(n)]
    t, c = time.perf_counter(), time.process_time()
    cols = run_batch(src, None, st.step, st.end, plan.metric_vars, cases)
    dt, cpu = time.perf_counter() - t, time.process_time() - c
    return dt, cpu, np.array(cols["d_eta"], dtype=float)


def compiled_runner(plan, src, batch=20000):
    """The compiled case runner in this process over every case, in batches."""
    run_serial_batch(plan, src, [0], "compiled")  # warm: FMU unpacked, library loaded, instance made
    m0 = rss()
    t, c = time.perf_counter(), time.process_time()
    parts = [run_serial_batch(plan, src, range(k, min(plan.n, k + batch)), "compiled") for k in range(0, plan.n, batch)]
    dt, cpu = time.perf_counter() - t, time.process_time() - c
    d_eta = np.concatenate([p.column("d_eta").to_numpy(zero_copy_only=False) for p in parts])
    return dt, cpu, rss() - m0, d_eta, parts


def native(plan, fmu):
    """The native plant on every case (examples/native_cases of uuv-tmv-fmu)."""
    exe = os.path.join(ROOT, "target", "release", "examples", "native_cases")
    if not os.path.exists(exe):
        return None
    from fmpy import extract

    st = plan.study
    fmu_cols, scen = plan._target_columns()
    lines = "\n".join(
        f"{d!r} {f!r} {s!r} {u!r}"
        for d, f, s, u in zip(
            fmu_cols["depth0"].tolist(),
            scen["pulse_force"].tolist(),
            scen["fire_time"].tolist(),
            scen["pulse_duration"].tolist(),
        )
    )
    with tempfile.TemporaryDirectory() as tmp:
        unz = extract(fmu, unzipdir=tmp)
        res = os.path.join(unz, "resources")
        subprocess.run(
            [exe, res, repr(st.step), repr(st.end)],
            input="\n".join(lines.splitlines()[:200]),
            capture_output=True,
            text=True,
            check=True,
        )  # warm
        r = subprocess.run(
            [exe, res, repr(st.step), repr(st.end)], input=lines, capture_output=True, text=True, check=True
        )
    n, dt, cpu, total = r.stdout.split()
    return float(dt), float(cpu), float(total)


def runner_processes(a, k, n):
    """The compiled runner over the first `n` cases in `k` processes started at once (this
    script with --runner-child), each timing its own cases after a warm batch: (the
    slowest process's wall time, [each process's CPU time]). Two at once against one
    alone is the machine's own scaling for two busy processes, the most the cases' phase
    of two workers can reach."""
    cmd = [sys.executable, os.path.abspath(__file__), "--runner-child", "--cases", str(n)]
    cmd += ["--step", repr(a.step), "--fmu", a.fmu]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) for _ in range(k)]
    out = [p.communicate()[0] for p in procs]
    if any(p.returncode for p in procs):
        raise SystemExit("the compiled runner's child process failed")
    runs = [[float(x) for x in o.split()] for o in out]
    return max(w for w, _ in runs), [c for _, c in runs]


def children_cpu():
    """CPU seconds (user + system) of this process's finished children and theirs."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cli(study_path, fmu, workers, out):
    """`uuvtmv sweep` as a user types it (this checkout's package): wall time from the
    command's start to its exit, and the CPU time of all its processes (the client, the
    scheduler in it, the workers)."""
    exe = os.path.join(os.path.dirname(sys.executable), "uuvtmv")
    pp = os.environ.get("PYTHONPATH", "")
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python") + (os.pathsep + pp if pp else ""))
    c = children_cpu()
    t = time.perf_counter()
    r = subprocess.run(
        [exe, "sweep", study_path, "--workers", str(workers), "--out", out, "--fmu", fmu, "--quiet"],
        capture_output=True,
        text=True,
        env=env,
    )
    dt = time.perf_counter() - t
    cpu = children_cpu() - c
    if r.returncode != 0:
        raise SystemExit(f"uuvtmv sweep failed: {r.stderr}")
    with open(os.path.join(out, "summary.json")) as f:
        timing = json.load(f)["timing"]
    d_eta = pq.read_table(os.path.join(out, "results.parquet"), columns=["d_eta"]).column("d_eta")
    return dt, cpu, timing, d_eta.to_numpy(zero_copy_only=False)


def phases(dt, timing):
    """Where the command's wall time `dt` went, from its summary's timing (seconds)."""
    known = ("prepare_s", "startup_wait_s", "run_s", "combine_s", "report_s", "close_wait_s")
    rest = dt - sum(timing.get(k, 0.0) for k in known)
    return (
        f"interpreter, imports, study and exit {rest:.2f}, plan and DIR {timing['prepare_s']:.2f} "
        f"(LocalCluster start {timing['startup_s']:.2f} beside it, then waited {timing['startup_wait_s']:.2f}), "
        f"cases {timing['run_s']:.2f}, results {timing.get('combine_s', 0.0):.2f}, "
        f"figures and summary {timing.get('report_s', 0.0):.2f}, the workers' shutdown "
        f"{timing.get('close_wait_s', 0.0):.2f}; the client's CPU over the cases "
        f"{timing.get('run_client_cpu_s', float('nan')):.2f}"
    )


def memory(plan, text, study, src, fmu, workers=2):
    """Worker RSS growth over a whole sweep on a warmed LocalCluster (default batches)."""
    import logging

    from distributed import Client, LocalCluster

    from uuvtmv.sweep import sweep

    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
        memory_limit=0,
    )
    client = Client(cluster)
    try:
        client.wait_for_workers(workers)
        with tempfile.TemporaryDirectory() as out:  # warm: imports, FMU unpacked, instance made
            sweep(
                None,
                os.path.join(out, "warm"),
                scheduler=cluster.scheduler_address,
                fmu=fmu,
                study=load_study(with_settings(text, cases=200), study.info, text=True),
                progress=False,
                report=False,
            )
            m0 = client.run(rss)
            t = time.perf_counter()
            r = sweep(
                None,
                os.path.join(out, "run"),
                scheduler=cluster.scheduler_address,
                fmu=fmu,
                study=study,
                study_text=text,
                progress=False,
                report=False,
            )
            dt = time.perf_counter() - t
            m1 = client.run(rss)
        return dt, r.timing["batch"], [m1[a] - m0[a] for a in m0]
    finally:
        client.close()
        cluster.close()


def same(a, b):
    return bool(np.array_equal(np.asarray(a, dtype=float).view(np.int64), np.asarray(b, dtype=float).view(np.int64)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=500000)
    ap.add_argument("--baseline-cases", type=int, default=20000, help="cases of the FMPy loops (1, 2)")
    ap.add_argument("--fmu", default=DEFAULT_FMU)
    ap.add_argument("--step", type=float, default=0.01, help="communication step, s")
    ap.add_argument(
        "--sweep-repeats",
        type=int,
        default=3,
        help="runs of `uuvtmv sweep --workers 1` and `--workers 2`, alternating; the best of each is compared",
    )
    ap.add_argument(
        "--memory",
        action="store_true",
        help="only the worker memory growth over one sweep of --cases on 2 warmed workers",
    )
    ap.add_argument("--runner-child", action="store_true", help=argparse.SUPPRESS)  # see runner_processes
    a = ap.parse_args()
    if a.sweep_repeats < 1:
        ap.error("--sweep-repeats must be >= 1")
    if not compiled.available():
        raise SystemExit("the compiled runner is not installed: scripts/setup.sh builds it")
    with open(EXAMPLE) as f:
        text = with_settings(f.read(), cases=a.cases, step=a.step)
    study = load_study(text, FmuInfo.from_fmu(a.fmu), text=True)
    plan = make_plan(study)
    src = FmuSource.of(a.fmu)
    if a.runner_child:
        dt, cpu, *_ = compiled_runner(plan, src)
        print(dt, cpu)
        return
    n, nb = plan.n, min(a.baseline_cases, plan.n)
    load0 = os.getloadavg()
    print(
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}: {n} cases (Monte Carlo over depth0, pulse_force, "
        f"pulse_duration), {a.step * 1e3:g}-ms step to 0.9 s, {os.cpu_count()} cores, load average "
        f"{load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} at the start"
    )
    mb = 1 / 2**20
    if a.memory:
        dt, b, growth = memory(plan, text, study, src, a.fmu)
        print(
            f"sweep of {n} cases on 2 workers in {dt:.1f} s ({60 * n / dt:.0f} cases/min, batches of {b}): "
            f"worker RSS +{', +'.join(f'{g * mb:.1f}' for g in growth)} MiB; load average "
            f"{os.getloadavg()[0]:.2f} at the end"
        )
        return
    print(f"{'':<40}{'cases/min':>11}{'CPU µs/case':>13}")
    # the baseline as the best of as many runs as the sweeps get (below)
    dt, cpu, _, ref = min((plain_loop(plan, a.fmu, nb) for _ in range(a.sweep_repeats)), key=lambda r: r[0])
    plain_rate = 60 * nb / dt
    print(f"{f'plain FMPy loop, 1 process ({nb})':<40}{plain_rate:>11.0f}{1e6 * cpu / nb:>13.0f}")
    dt, cpu, d = fmpy_runner(plan, src, nb)
    print(
        f"{f'FMPy case runner, 1 process ({nb})':<40}{60 * nb / dt:>11.0f}{1e6 * cpu / nb:>13.0f}  "
        f"same d_eta bits as the loop: {same(d, ref)}"
    )
    dt, cpu, dm, d_c, _ = compiled_runner(plan, src)
    comp_us, comp_cpu = 1e6 * dt / n, 1e6 * cpu / n
    print(
        f"{f'compiled case runner, 1 process ({n})':<40}{60 * n / dt:>11.0f}{1e6 * cpu / n:>13.0f}  "
        f"{comp_us:.1f} µs/case wall; RSS +{dm * mb:.1f} MiB; same d_eta bits as the FMPy loop: "
        f"{same(d_c[:nb], ref)}"
    )
    nat = native(plan, a.fmu)
    if nat is None:
        print("native plant: not built (cargo build --release -p uuv-tmv-fmu --example native_cases)")
    else:
        ndt, ncpu, nsum = nat
        csum = float(np.nansum(d_c))
        print(
            f"{f'native plant, 1 process ({n})':<40}{60 * n / ndt:>11.0f}{1e6 * ncpu / n:>13.0f}  "
            f"{1e6 * ndt / n:.1f} µs/case wall; sum of d_eta native {nsum:.12g}, compiled {csum:.12g} "
            f"(rel. diff {abs(nsum - csum) / abs(csum):.1e})"
        )
    ns = min(100000, n)
    # alternating, --sweep-repeats times, the best of each (the machine's speed drifts)
    rounds = [(runner_processes(a, 1, ns), runner_processes(a, 2, ns)) for _ in range(a.sweep_repeats)]
    (alone_wall, (alone_cpu,)), (both_wall, both_cpu) = min(r[0] for r in rounds), min(r[1] for r in rounds)
    print(
        f"{f'compiled runner alone ({ns})':<40}{60 * ns / alone_wall:>11.0f}{1e6 * alone_cpu / ns:>13.0f}  "
        f"in a process of its own"
    )
    print(
        f"{f'2 compiled runners at once ({ns} each)':<40}{60 * ns * 2 / both_wall:>11.0f}"
        f"{1e6 * sum(both_cpu) / (2 * ns):>13.0f}  "
        f"{', '.join(f'{1e6 * c / ns:.1f}' for c in both_cpu)} µs of CPU a case, each in its own process"
    )
    scaling = 2 * alone_wall / both_wall
    with tempfile.TemporaryDirectory() as tmp:
        sp = os.path.join(tmp, "study.toml")
        with open(sp, "w") as f:
            f.write(text)
        runs = {}  # workers -> the run with the least wall time: (wall, timing, cpu)
        pairs = []  # each round's (wall with 1 worker, wall with 2)
        for k in range(a.sweep_repeats):
            walls = {}
            for w in (1, 2):
                out = os.path.join(tmp, f"w{w}-{k}")
                dt, cpu, timing, d = cli(sp, a.fmu, w, out)
                walls[w] = dt
                if w not in runs or dt < runs[w][0]:
                    runs[w] = (dt, timing, cpu)
                tail = f", the last round of {timing['tail_batch']}" if "tail_batch" in timing else ""
                print(
                    f"{f'uuvtmv sweep --workers {w} ({n})':<40}{60 * n / dt:>11.0f}{1e6 * cpu / n:>13.0f}  "
                    f"wall {dt:.2f} s, CPU {cpu:.2f} s in all processes; cases {timing['run_s']:.2f} s = "
                    f"{timing['cases_per_min']:.0f} cases/min in batches of {timing['batch']}{tail}; "
                    f"same d_eta bits as in process: {same(d, d_c)}"
                )
                print(f"{'':<42}{phases(dt, timing)}")
                shutil.rmtree(out)
            pairs.append((walls[1], walls[2]))
    # results independent of the step
    m = min(2000, n)
    t1 = load_study(with_settings(text, step=1.0), study.info, text=True)
    p1 = make_plan(t1)
    a1 = run_serial_batch(p1, src, range(m), "compiled")
    a0 = run_serial_batch(plan, src, range(m), "compiled")
    cols = ["phase", "t_release", "t_exit", "t_L", "d_eta", "v_s", "traj_etad_min", "traj_d_depth_max"]
    indep = []
    for c in cols:
        x = a0.column(c).to_numpy(zero_copy_only=False).astype(float)
        y = a1.column(c).to_numpy(zero_copy_only=False).astype(float)
        diff = x.view(np.int64) != y.view(np.int64)
        rel = np.nanmax(np.abs(x - y) / np.maximum(np.abs(x), 1e-300)) if diff.any() else 0.0
        indep.append(f"{c} {'same bits' if not diff.any() else f'{diff.sum()} differ, max rel. {rel:.1e}'}")
    load1 = os.getloadavg()
    print()
    r1 = 60 * n / runs[2][0] / plain_rate
    print(f"uuvtmv sweep --workers 2 (everything included) / plain FMPy loop = {r1:.2f}x (target >= 4x)")
    if nat is not None:
        print(
            f"compiled runner / native plant, cost per case = {comp_cpu / (1e6 * ncpu / n):.2f}x CPU time, "
            f"{comp_us / (1e6 * ndt / n):.2f}x wall (target <= 1.5x); "
            f"{comp_cpu - 1e6 * ncpu / n:.1f} µs/case of CPU between them"
        )
    print(
        f"uuvtmv sweep --workers 2 / --workers 1 = {runs[1][0] / runs[2][0]:.2f}x end to end, "
        f"{runs[1][1]['run_s'] / runs[2][1]['run_s']:.2f}x their cases' phases (target >= 1.8x; the best of "
        f"{len(pairs)} runs of each, alternating; round by round "
        f"{', '.join(f'{w1 / w2:.2f}x' for w1, w2 in pairs)} end to end, median "
        f"{float(np.median([w1 / w2 for w1, w2 in pairs])):.2f}x)"
    )
    cores = os.cpu_count() or 1
    for w in (1, 2):
        dt, timing, cpu = runs[w]
        print(
            f"  --workers {w}: fixed costs (wall - cases) {dt - timing['run_s']:.2f} s; "
            f"{1e6 * cpu / n:.1f} µs of CPU a case in all processes, the {cores} cores "
            f"{100 * cpu / (cores * dt):.1f} % busy"
        )
    print(
        f"  two compiled runners at once / one alone = {scaling:.2f}x (wall, the slower of the two): this "
        f"machine's own scaling for two busy processes, the most the cases' phase of 2 workers can reach"
    )
    # the 2-worker run cannot take less wall time than its CPU time spread over every core
    dt1, cpu2 = runs[1][0], runs[2][2]
    print(
        f"  the most that --workers 2 / --workers 1 can be with that CPU time on {cores} cores: "
        f"{cores} x {dt1:.2f} s / {cpu2:.2f} s = {cores * dt1 / cpu2:.2f}x (the client and both workers "
        f"share them; {1e6 * (cpu2 - runs[1][2]) / n:+.1f} µs of CPU a case with 2 workers)"
    )
    print(f"results at a 1-s step vs {a.step:g} s ({m} cases): {'; '.join(indep)}")
    print(f"load average {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} at the end")


if __name__ == "__main__":
    main()

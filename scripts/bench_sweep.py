"""Speed of a sweep: the same cases three ways in one run, at a 10-ms communication step.

    .venv/bin/python scripts/bench_sweep.py [--cases 20000] [--fmu PATH]

1. a plain single-process FMPy loop (FMU2Slave's own methods, one instance, fmi2Reset
   between cases, f_sep set only at the pulse edges, the metrics and the trajectory
   extrema read once at the end as the sweep does), and the sweep's own case runner in
   this process without Dask;
2. the sweep (`uuvtmv.sweep.sweep`, Parquet parts included) on 1 Dask worker;
3. the same on 2 workers.

Prints cases/min, the Dask start-up time (LocalCluster up and every worker connected),
and the resident memory growth of the loop's process / of each worker over the run. The
workers are warmed (import, FMU unpacked, instance made) before the clock starts; the
start-up figure is separate. A figure, not a test: the machine's other load shows in it.
"""

import argparse
import logging
import os
import sys
import tempfile
import time

import numpy as np
import psutil

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

from uuvtmv.driver import DEFAULT_FMU, Plant  # noqa: E402
from uuvtmv.runner import FmuSource, communication_points, run_batch  # noqa: E402
from uuvtmv.study import FmuInfo, load_study, with_settings  # noqa: E402
from uuvtmv.sweep import make_plan, sweep  # noqa: E402

EXAMPLE = os.path.join(ROOT, "studies", "mc_depth_pulse.toml")  # the worked example study


def rss():
    return psutil.Process().memory_info().rss


def plain_loop(plan, fmu):
    """FMPy's FMU2Slave methods, nothing else: the baseline."""
    p = Plant(fmu)
    vr = p.vr
    metric_vrs = [vr[m.name] for m in plan.study.info.metrics if m.type == "Real"] + [vr["etad_min"], vr["sink_max"]]
    f_vr = [vr["f_sep"]]
    st = plan.study
    out = np.empty(plan.n)

    def case(i):
        _, params, scen = plan.case(i)
        fmu_ = p.fmu
        fmu_.setupExperiment(startTime=0.0, stopTime=st.end)
        p.set(**params)
        fmu_.enterInitializationMode()
        fmu_.exitInitializationMode()
        T, M = fmu_.getReal([vr["T_trim"], vr["M_elev_trim"]])
        fmu_.setReal([vr["T_thrust"], vr["M_elev"]], [T, M])
        t0 = scen["pulse_start"]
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
    for i in range(plan.n):
        out[i] = case(i)
    dt, cpu = time.perf_counter() - t, time.process_time() - c
    return dt, cpu, rss() - m0, out


def in_process(plan, src):
    st = plan.study
    run_batch(src, None, st.step, st.end, plan.metric_vars, [plan.case(0)])  # warm
    cases = [plan.case(i) for i in range(plan.n)]
    m0 = rss()
    t, c = time.perf_counter(), time.process_time()
    cols = run_batch(src, None, st.step, st.end, plan.metric_vars, cases)
    dt, cpu = time.perf_counter() - t, time.process_time() - c
    return dt, cpu, rss() - m0, np.array(cols["d_eta"], dtype=float)


def dask_run(plan, text, study, src, workers, fmu):
    from distributed import Client, LocalCluster
    t = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR, memory_limit=0)
    client = Client(cluster)
    client.wait_for_workers(workers)
    startup = time.perf_counter() - t
    try:
        st = plan.study
        addrs = list(client.scheduler_info()["workers"])
        warm = [client.submit(run_batch, src, None, st.step, st.end, plan.metric_vars, [plan.case(0)],
                              workers=[a], pure=False) for a in addrs]
        client.gather(warm)
        del warm

        def worker_rss():
            return psutil.Process().memory_info().rss

        def worker_cpu():
            c = psutil.Process().cpu_times()
            return c.user + c.system
        m0 = client.run(worker_rss)
        c0 = client.run(worker_cpu)
        with tempfile.TemporaryDirectory() as out:
            t, cm = time.perf_counter(), time.process_time()
            r = sweep(None, out, scheduler=cluster.scheduler_address, fmu=fmu, study=study, study_text=text,
                      progress=False, report=False, batch=max(100, plan.n // (8 * workers)))
            dt, client_cpu = time.perf_counter() - t, time.process_time() - cm
        m1 = client.run(worker_rss)
        c1 = client.run(worker_cpu)
        growth = [m1[a] - m0[a] for a in m0]
        cpu = sum(c1[a] - c0[a] for a in c0)
        d_eta = np.array(r.table.column("d_eta").to_pylist(), dtype=float)
        return startup, dt, r.timing["run_s"], growth, cpu, client_cpu, d_eta
    finally:
        client.close()
        cluster.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=20000)
    ap.add_argument("--fmu", default=DEFAULT_FMU)
    ap.add_argument("--step", type=float, default=0.01,
                    help="communication step, s (the results do not depend on it; 1.0 steps only at the pulse edges)")
    a = ap.parse_args()
    with open(EXAMPLE) as f:
        text = with_settings(f.read(), cases=a.cases, step=a.step)
    study = load_study(text, FmuInfo.from_fmu(a.fmu), text=True)
    plan = make_plan(study)
    src = FmuSource.of(a.fmu)
    n = plan.n
    print(f"{n} cases (Monte Carlo over depth0, pulse_force, pulse_duration), {a.step * 1e3:g}-ms step to 0.9 s, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at the start")
    mb = 1 / 2 ** 20

    print(f"{'':<34}{'cases/min':>11}{'CPU µs/case':>13}  (CPU time of the process(es) running cases)")
    dt, cpu, dm, ref = plain_loop(plan, a.fmu)
    print(f"{'plain FMPy loop, 1 process':<34}{60 * n / dt:>11.0f}{1e6 * cpu / n:>13.0f}  "
          f"RSS +{dm * mb:.1f} MiB")
    dt, cpu, dm, d = in_process(plan, src)
    print(f"{'sweep case runner, in process':<34}{60 * n / dt:>11.0f}{1e6 * cpu / n:>13.0f}  "
          f"RSS +{dm * mb:.1f} MiB, same d_eta bits: {np.array_equal(d.view(np.int64), ref.view(np.int64))}")
    rates, total_cpu = {}, {}
    for w in (1, 2):
        startup, dt, run_s, growth, cpu, client_cpu, d = dask_run(plan, text, study, src, w, a.fmu)
        total_cpu[w] = cpu + client_cpu
        rates[w] = 60 * n / dt
        print(f"{f'sweep on Dask, {w} worker' + ('s' if w > 1 else ''):<34}{rates[w]:>11.0f}{1e6 * cpu / n:>13.0f}  "
              f"wall {dt:.2f} s incl. parts and results.parquet (tasks {run_s:.2f} s); "
              f"Dask start-up {startup:.2f} s; worker RSS +{', +'.join(f'{g * mb:.1f}' for g in growth)} MiB; "
              f"same d_eta bits: {np.array_equal(d.view(np.int64), ref.view(np.int64))}; "
              f"client + scheduler CPU {1e6 * client_cpu / n:.0f} µs/case")
    ceiling = (os.cpu_count() or 1) * 60.0 * n / total_cpu[2]
    print(f"\nCPU-bound ceiling on {os.cpu_count()} cores to ourselves (from the 2-worker run's CPU time, workers + "
          f"client + scheduler): {ceiling:.0f} cases/min -- a projection, not a measurement")
    print(f"2 workers / 1 worker = {rates[2] / rates[1]:.2f}x (target >= 1.7x); 2 workers "
          f"{rates[2]:.0f} cases/min (target >= 450000); load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()

"""A real Dask cluster (issue #17): `dask scheduler` and two `dask worker` processes
started from the command line on loopback, each in its own empty working directory with
no PYTHONPATH (they import the installed uuvtmv only), and `uuvtmv sweep --scheduler`
on them: the same results file as `--workers 2`, and every case once when a worker is
killed in the middle. Every process is ended in the end, whatever happens."""

import os
import signal
import socket
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest
from conftest import ROOT
from test_sweep import EXAMPLE, assert_same

BIN = os.path.dirname(sys.executable)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def clean_env():
    """This environment without PYTHONPATH (and without a Dask config of the caller's)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "DASK_"))}
    env["PYTHONUNBUFFERED"] = "1"
    return env


def wait_for_workers(address, n, timeout=60):
    from distributed import Client

    with Client(address, timeout=timeout) as c:
        c.wait_for_workers(n, timeout=timeout)
        return list(c.scheduler_info()["workers"])


@pytest.fixture
def cluster(tmp_path):
    """(address, [worker processes]) of a scheduler and two nanny-less workers."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []
    logs = []

    def start(name, args):
        d = tmp_path / name
        d.mkdir()
        log = open(tmp_path / f"{name}.log", "w")
        logs.append(log)
        p = subprocess.Popen(
            [os.path.join(BIN, "dask"), *args],
            cwd=d,
            env=clean_env(),
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        procs.append(p)
        return p

    try:
        start("scheduler", ["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])
        workers = [
            start(
                f"worker{i}",
                [
                    "worker",
                    address,
                    "--host",
                    "127.0.0.1",
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--no-dashboard",
                    "--memory-limit",
                    "0",
                ],
            )
            for i in (1, 2)
        ]
        wait_for_workers(address, 2)
        yield address, workers
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)
        for log in logs:
            log.close()


def uuvtmv(*args, **kw):
    return subprocess.Popen(
        [os.path.join(BIN, "uuvtmv"), "sweep", EXAMPLE, "--quiet", "--no-report", *args],
        cwd=ROOT,
        env=clean_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def finish(p, timeout=180):
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    assert p.returncode == 0, (out, err)
    return out


def test_cli_workers_on_a_scheduler_give_the_local_clusters_results(cluster, tmp_path, fmu_path):
    address, workers = cluster
    finish(uuvtmv("--workers", "2", "--out", str(tmp_path / "local"), "--fmu", fmu_path))
    ref = pq.read_table(tmp_path / "local" / "results.parquet")
    assert ref.num_rows == 2000
    finish(uuvtmv("--scheduler", address, "--out", str(tmp_path / "remote"), "--fmu", fmu_path))
    assert_same(ref, pq.read_table(tmp_path / "remote" / "results.parquet"))

    # a worker killed in the middle (the FMPy runner and small batches make the run last)
    out = tmp_path / "killed"
    p = uuvtmv("--scheduler", address, "--out", str(out), "--fmu", fmu_path, "--runner", "fmpy", "--batch", "20")
    try:
        t0 = time.monotonic()
        while len(list((out / "parts").glob("part-*.parquet"))) < 10:
            assert p.poll() is None, p.communicate()
            assert time.monotonic() - t0 < 120, "no parts"
            time.sleep(0.02)
        os.killpg(workers[0].pid, signal.SIGKILL)
        done_at_kill = len(list((out / "parts").glob("part-*.parquet")))
    finally:
        text = finish(p)
    assert done_at_kill < 100, "the sweep had finished before the kill"
    assert workers[0].wait(timeout=10) is not None
    t = pq.read_table(out / "results.parquet")
    assert t.column("case").to_pylist() == list(range(2000))
    assert_same(ref, t)
    assert "2000 ok, 0 failed" in text

"""Random call sequences (legal and not, good and bad values) never crash the host or
corrupt the instance: every call returns OK, Error or Discard, and after Reset the
instance reproduces a fresh run exactly (issue #3: an FMI call never panics across the
C ABI, never aborts the host, and leaves the instance usable or clearly failed). It runs
against every FMU of the workspace (conftest.PROFILES)."""

import random

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Discard, fmi2Error

from uuvtmv.driver import Plant


def fresh_run(p, profile, steps=400, h=1e-3):
    """All Real outputs over a fixed input history (a pulse on the profile's input)."""
    outs = [v.name for v in p.md.modelVariables if v.causality == "output" and v.type == "Real"]
    rows = []
    for k in range(steps):
        p.set(**{profile["input"]: 145600.0 if 300 <= k < 360 else 1.0})
        p.fmu.doStep(k * h, h)
        rows.append(p.get(*outs))
    return np.array(rows)


def test_random_call_sequences_leave_the_instance_usable(profile):
    rng = random.Random(20261214)
    log = []
    p = Plant(profile["path"], logger=lambda s, c, m: log.append(s))
    n_vars = len(p.md.modelVariables)
    reals = [v.valueReference for v in p.md.modelVariables if v.type == "Real"]
    weird = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 0.0, -1.0, 5e-324, 145600.0]
    states = []
    t = 0.0
    statuses = {"ok": 0, "error": 0, "discard": 0}
    for i in range(3000):
        op = rng.choice(
            [
                "setup",
                "enter",
                "exit",
                "step",
                "step",
                "step",
                "setr",
                "setr",
                "getr",
                "geti",
                "reset",
                "terminate",
                "getstate",
                "setstate",
                "serialize",
                "deserialize",
                "status",
            ]
        )
        try:
            if op == "setup":
                p.fmu.setupExperiment(startTime=rng.choice([0.0, 0.0, 1.0, -3.0]))
            elif op == "enter":
                p.fmu.enterInitializationMode()
            elif op == "exit":
                p.fmu.exitInitializationMode()
                t = p.fmu.getRealStatus(2)
            elif op == "step":
                h = rng.choice([1e-3, 1e-3, 5e-3, 0.05, 0.0, -1e-3, float("nan"), 1e-9])
                ccp = t if rng.random() < 0.9 else t + rng.choice([1e-3, -1.0, float("nan")])
                p.fmu.doStep(ccp, h)
                t = ccp + h
            elif op == "setr":
                k = rng.randint(1, 4)
                vrs = [rng.choice(reals + [n_vars + 5]) for _ in range(k)]
                vals = [rng.choice(weird + [rng.uniform(-1e4, 1e4)]) for _ in range(k)]
                p.fmu.setReal(vrs, vals)
            elif op == "getr":
                p.fmu.getReal([rng.choice(reals + [n_vars + 7]) for _ in range(rng.randint(1, 5))])
            elif op == "geti":
                p.fmu.getInteger([rng.randrange(n_vars + 3)])
            elif op == "reset":
                p.fmu.reset()
                t = 0.0
            elif op == "terminate":
                p.fmu.terminate()
            elif op == "getstate":
                states.append(p.fmu.getFMUstate())
            elif op == "setstate" and states:
                p.fmu.setFMUstate(rng.choice(states))
                t = p.fmu.getRealStatus(2)
            elif op == "serialize" and states:
                blob = p.fmu.serializeFMUstate(rng.choice(states))
                if rng.random() < 0.5:
                    blob = bytearray(blob)
                    blob[rng.randrange(len(blob))] ^= 0xFF
                    blob = bytes(blob)
                states.append(p.fmu.deSerializeFMUstate(blob))
            elif op == "deserialize":
                p.fmu.deSerializeFMUstate(bytes(rng.randrange(256) for _ in range(rng.randint(0, 64))))
            elif op == "status":
                p.fmu.getRealStatus(2)
            statuses["ok"] += 1
        except FMICallException as e:
            assert e.status in (fmi2Error, fmi2Discard), (i, op, e.status)
            statuses["error" if e.status == fmi2Error else "discard"] += 1
    assert statuses["ok"] > 300 and statuses["error"] > 300, statuses
    assert all(s in (0, 1, 2, 3) for s in log)  # never Fatal
    # After all that, Reset gives the fresh run, bit for bit.
    p.fmu.reset()
    p.initialize()
    again = fresh_run(p, profile)
    q = Plant(profile["path"])
    q.initialize()
    fresh = fresh_run(q, profile)
    assert np.array_equal(again, fresh, equal_nan=True)

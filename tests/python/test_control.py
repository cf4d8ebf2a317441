"""A pitch-control loop closed around the FMU through FMPy (the users' typical set-up):
the elevator input changes every step and the PD loop holds η through the separation."""

import math

from pitch_control import run


def test_pd_loop_holds_pitch_through_the_separation(fmu_path):
    t, open_eta, _ = run(fmu_path, t_end=1.2)
    _, pd_eta, moments = run(fmu_path, kp=4e4, kd=6e4, t_end=1.2)
    eta0 = open_eta[0]
    worst_open = max(abs(e - eta0) for e in open_eta)
    worst_pd = max(abs(e - eta0) for e in pd_eta)
    assert worst_open > math.radians(0.5)
    assert worst_pd < 0.4 * worst_open, (math.degrees(worst_open), math.degrees(worst_pd))
    # The controller really acted: the elevator moment moved away from the trim.
    assert max(moments) - min(moments) > 100.0

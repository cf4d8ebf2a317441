"""Write table7_pmm_heave.csv and table9_pmm_pitch.csv: Hua et al.'s Tables 7 and 9 give
the first-harmonic amplitudes of their PMM records, not the records; these are the
records those amplitudes describe (3 whole cycles, 40 samples a cycle)."""

import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
RHO, L, V = 1000.0, 2.4, 0.5


def write(name, f_hz, zs, zc, ms, mc, note):
    w = 2 * math.pi * f_hz
    qz, qm = 0.5 * RHO * L**2 * V**2, 0.5 * RHO * L**3 * V**2
    n, period = 120, 1 / f_hz
    with open(os.path.join(HERE, name), "w") as fh:
        fh.write(note)
        fh.write("t_s,Z_N,M_Nm\n")
        for i in range(n):
            t = 3 * period * i / n
            z = qz * (zs * math.sin(w * t) + zc * math.cos(w * t))
            m = qm * (ms * math.sin(w * t) + mc * math.cos(w * t))
            fh.write(f"{t!r},{z!r},{m!r}\n")


write(
    "table7_pmm_heave.csv",
    0.8,
    0.073,
    -0.0072,
    0.00121,
    0.00197,
    "# Synthesised from Hua et al. Table 7: the PMM pure-heave record whose first harmonic is\n"
    "# Z1/(0.5 rho L^2 V^2) = 0.073 (sin), Z2/... = -0.0072 (cos), "
    "M1/(0.5 rho L^3 V^2) = 0.00121, M2/... = 0.00197,\n"
    "# with rho = 1000 kg/m3, L = 2.4 m (implied by the table's -aL w^2/V^2 = -9.7), "
    "V = 0.5 m/s, a = 0.04 m, f = 0.8 Hz.\n",
)
write(
    "table9_pmm_pitch.csv",
    10.0 / (2 * math.pi),
    0.08817,
    -0.0645,
    0.0721,
    -0.02396,
    "# Synthesised from Hua et al. Table 9: the PMM pure-pitch record whose first harmonic is\n"
    "# Z3/(0.5 rho L^2 V^2) = 0.08817 (sin), Z4/... = -0.0645 (cos), "
    "M3/(0.5 rho L^3 V^2) = 0.0721, M4/... = -0.02396,\n"
    "# with rho = 1000 kg/m3, L = 2.4 m, V = 0.5 m/s, omega = 10 1/s (f = 1.59155 Hz), "
    "theta0 = 0.0401 rad = 2.2976 deg\n"
    "# (the table's theta0 w/V = 0.802).\n",
)

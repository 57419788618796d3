#!/usr/bin/python3
"""Independent numpy/scipy oracle for `rms --model` (sky_model_rms, docs/models.md).

Run from the source tree top:  /usr/bin/python3 tests/oracle/gen_model_rms.py
Writes tests/data/model_rms_random.model and tests/data/model_rms_ref.txt.  Deterministic
(numpy.random.default_rng(1313)).

The model: n = 4 states (two damped complex pairs, A = S diag-blocks S^-1), five inputs
reading all four track quantities at several positions and derivative orders, two outputs
(one in m/s^2, so it has a Wd-weighted RMS).  Numbers are written '%.17g' so the C program
reads the same doubles.

The reference, per speed v (m/s) and output o:
    sigma_o^2 = sum_q int_band G_q(n) |sum_{i reads q} (j w)^k_i e^(-j w x_i / v) H_o,i(j w)|^2 dn
with w = 2 pi v n, H_o,i = C_o (j w I - A)^-1 B_i + D_o,i by numpy.linalg.solve, vertical-left
and vertical-right two independent tracks of the same vertical spectrum, the quantities
independent; the Wd-weighted one has |Wd(v n)|^2 (ISO 8041 stages, as tests/oracle/gen_rms.py)
inside.  Spectra: the ORE B176 "low" alignment and cross-level and "high" vertical formulas
(spectra/*.spec, docs/spectra.md), band 0.5..80 m.  Integration: scipy.integrate.quad,
epsrel 1e-13, between breakpoints (8 per decade, the modes' resonances n = Im(lambda)/(2 pi v)
with +-10 %).

model_rms_ref.txt lines ('#' comments):
  rms SPEED_KMH RMS_o... WD_o...     the RMS of every output, then the Wd-weighted RMS of each
"""
import math
import os

import numpy as np
from scipy.integrate import quad

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TWO_PI = 2 * math.pi
rng = np.random.default_rng(1313)
n = 4

# two damped pairs: 1.1 Hz, zeta 0.15 and 3.3 Hz, zeta 0.08
L = np.zeros((n, n))
for k, (f, z) in enumerate([(1.1, 0.15), (3.3, 0.08)]):
    w = TWO_PI * f
    s, wd = -z * w, w * math.sqrt(1 - z * z)
    L[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[s, wd], [-wd, s]]
S = rng.standard_normal((n, n)) + 3 * np.eye(n)
A = S @ L @ np.linalg.inv(S)
assert np.all(np.linalg.eigvals(A).real < 0)

# inputs: (name, quantity, order, x)
inputs = [("al", "alignment", 0, 0.0), ("al_d", "alignment", 1, 1.5), ("cl", "crosslevel", 0, 0.7),
          ("vl", "vertical-left", 0, 0.0), ("vr_d", "vertical-right", 1, 2.0)]
ni, no = len(inputs), 2
B = rng.standard_normal((n, ni))
C = rng.standard_normal((no, n))
D = rng.standard_normal((no, ni)) * 0.3
D[:, 4] = 0.0   # a derivative input straight through: keep the acceleration output bounded
outputs = [("acc", "m/s^2"), ("travel", "m")]


def ore(Av, Oc=0.8246, Or=0.0206):
    return lambda nn: TWO_PI * Av * Oc**2 / (((TWO_PI * nn)**2 + Or**2) * ((TWO_PI * nn)**2 + Oc**2))


def ore_cross(Av, br=0.75, Oc=0.8246, Or=0.0206, Os=0.438):
    def G(nn):
        O = TWO_PI * nn
        return TWO_PI * 4 * br**2 * (Av / br**2) * Oc**2 * O**2 / ((O**2 + Or**2) * (O**2 + Oc**2) * (O**2 + Os**2))
    return G


G = {"alignment": ore(2.119e-7), "crosslevel": ore_cross(4.032e-7), "vertical-left": ore(1.080e-6),
     "vertical-right": ore(1.080e-6)}
NMIN, NMAX = 1 / 80, 1 / 0.5


def wd2(f):
    if f <= 0:
        return 0.0
    s = 1j * TWO_PI * f
    w1, w2, w3, w4 = (TWO_PI * x for x in (0.4, 100.0, 2.0, 2.0))
    Q1 = Q2 = 1 / math.sqrt(2)
    Hh = 1 / (1 + w1 / (Q1 * s) + (w1 / s) ** 2)
    Hl = 1 / (1 + s / (Q2 * w2) + (s / w2) ** 2)
    Ht = (1 + s / w3) / (1 + s / (0.63 * w4) + (s / w4) ** 2)
    return abs(Hh * Hl * Ht) ** 2


def Hq(q, v, nn):
    w = TWO_PI * v * nn
    X = np.linalg.solve(1j * w * np.eye(n) - A, B)
    H = C @ X + D   # no x ni
    h = np.zeros(no, complex)
    for i, (_, qi, k, x) in enumerate(inputs):
        if qi == q:
            h += (1j * w) ** k * np.exp(-1j * w * x / v) * H[:, i]
    return h


def rms(v_kmh):
    v = v_kmh / 3.6
    pts = [NMIN * 10 ** (k / 8) for k in range(1, 40) if NMIN * 10 ** (k / 8) < NMAX]
    for lam in np.linalg.eigvals(A):
        if lam.imag > 0:
            for f in (0.9, 1.0, 1.1):
                if NMIN < lam.imag / (TWO_PI * v) * f < NMAX:
                    pts.append(lam.imag / (TWO_PI * v) * f)
    edges = [NMIN] + sorted(pts) + [NMAX]
    var = np.zeros(2 * no)
    for q in G:
        for c in range(2 * no):
            o = c % no
            wt = (lambda nn: 1.0) if c < no else (lambda nn: wd2(v * nn))
            f = lambda nn: G[q](nn) * abs(Hq(q, v, nn)[o]) ** 2 * wt(nn)
            for lo, hi in zip(edges[:-1], edges[1:]):
                val, err = quad(f, lo, hi, epsabs=0, epsrel=1e-13, limit=2000)
                var[c] += val
    return np.sqrt(var)


def mat_text(M):
    return ";\n    ".join(", ".join("%.17g" % M[i, j] for j in range(M.shape[1])) for i in range(M.shape[0]))


model = "# A random stable model for tests/test_model_rms.c, written by tests/oracle/gen_model_rms.py\n" \
        "# (do not edit: rerun the script).\n[model]\nname = random stable rms test model (seed 1313)\n\n[inputs]\n"
model += "".join("%s = %s%s at %g\n" % (nm, q, "'" * k, x) for nm, q, k, x in inputs)
model += "\n[outputs]\n" + "".join("%s = %s\n" % o for o in outputs)
model += "\n[ss]\nA = %s\nB = %s\nC = %s\nD = %s\n" % (mat_text(A), mat_text(B), mat_text(C), mat_text(D))
with open(os.path.join(TOP, "tests/data/model_rms_random.model"), "w") as f:
    f.write(model)

lines = ["# reference RMS for tests/data/model_rms_random.model (tests/oracle/gen_model_rms.py):",
         "# rms SPEED_KMH rms_acc rms_travel rms_acc_wd rms_travel_wd"]
for v in (20.0, 50.0, 120.0):
    r = rms(v)
    lines.append("rms %g " % v + " ".join("%.17g" % x for x in r))
with open(os.path.join(TOP, "tests/data/model_rms_ref.txt"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("wrote tests/data/model_rms_random.model, tests/data/model_rms_ref.txt")

#!/usr/bin/python3
"""Independent reference for `simulate --model` (sky_model_simulate, docs/models.md).

Run from the source tree top:  /usr/bin/python3 tests/oracle/gen_model_sim.py
Writes tests/data/model_sim_random.model, tests/data/model_sim_profile.csv and
tests/data/model_sim_ref.txt.  Deterministic (numpy.random.default_rng(1331)).

The profile: n = 800 samples at dx = 0.25 m (period P = 200 m) of left, right and alignment
columns, each a sum of four harmonics k/P, k = 3, 7, 15, 40 (below the Nyquist 400/P), with
random amplitudes and phases: band-limited and periodic, so the program's reading of a profile
(the periodic extension, harmonics up to 1/(2 dx)) is this signal exactly.

The model: n = 4 states (two damped pairs, A = S diag-blocks S^-1), five inputs reading every
quantity at several positions and derivative orders, two outputs, written '%.17g'.

The reference is the exact continuous-time response, not a discretisation: the inputs are sums
of sinusoids u_i(t) = Re(U_i e^(j w t)) (the derivative orders and positions in U_i), so
    x(t) = x_ss(t) + e^(A (t - t0)) (x(t0) - x_ss(t0)),  x_ss(t) = Re((j w I - A)^-1 B U e^(j w t))
(scipy.linalg.expm), from rest x(t0) = 0 at the program's first row, y = C x + D u.  The row times
follow the program's grid (sky_track_grid: M the smallest 2,3,5,7-smooth number at least the
rate rule and > n, the first row where every axle lies on the record), computed here again.
As a cross-check the script also runs scipy.signal.lsim on the same grid (first-order hold of every
input, derivative inputs included) and asserts it agrees with the exact response to its own
O((w dt)^2) discretisation error.

model_sim_ref.txt lines ('#' comments):
  grid FS_MIN SPEED_MPS M I0 ROWS DT
  y ROW Y_0 Y_1        the exact outputs at that row (every 997th row, and the last)
"""
import math
import os

import numpy as np
from scipy.linalg import expm
from scipy.signal import lsim

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TWO_PI = 2 * math.pi
rng = np.random.default_rng(1331)
ns = 4

L = np.zeros((ns, ns))
for k, (f, z) in enumerate([(0.9, 0.2), (2.4, 0.1)]):
    w = TWO_PI * f
    L[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[-z * w, w * math.sqrt(1 - z * z)], [-w * math.sqrt(1 - z * z), -z * w]]
S = rng.standard_normal((ns, ns)) + 3 * np.eye(ns)
A = S @ L @ np.linalg.inv(S)
inputs = [("al", "alignment", 0, 0.0), ("al_d", "alignment", 1, 1.2), ("cl", "crosslevel", 0, 2.0),
          ("vl", "vertical-left", 0, 0.5), ("vr_dd", "vertical-right", 2, 3.0)]
ni, no = len(inputs), 2
B = rng.standard_normal((ns, ni))
C = rng.standard_normal((no, ns))
D = rng.standard_normal((no, ni)) * 0.3

# the profile
n, dx = 800, 0.25
P = n * dx
harm = [3, 7, 15, 40]
amp = {c: rng.uniform(0.2e-3, 1e-3, len(harm)) * np.exp(1j * rng.uniform(0, TWO_PI, len(harm)))
       for c in ("left", "right", "alignment")}
xs = np.arange(n) * dx


def column(c):
    return sum((amp[c][j] * np.exp(1j * TWO_PI * harm[j] / P * xs)).real for j in range(len(harm)))


cols = {c: column(c) for c in amp}
with open(os.path.join(TOP, "tests/data/model_sim_profile.csv"), "w") as f:
    f.write("x_m,left_m,right_m,alignment_m\n")
    for k in range(n):
        f.write("%.17g,%.17g,%.17g,%.17g\n" % (xs[k], cols["left"][k], cols["right"][k], cols["alignment"][k]))

quantity_amp = {"alignment": amp["alignment"], "vertical-left": amp["left"], "vertical-right": amp["right"],
                "crosslevel": amp["left"] - amp["right"]}


def smooth_size(m):
    while True:
        q = m
        for p in (2, 3, 5, 7):
            while q % p == 0:
                q //= p
        if q == 1:
            return m
        m += 1


def grid(v, fs_min, reach):
    rate = max(fs_min, 4.0 * v / (2 * dx))
    want = math.ceil(rate * P / v)
    M = smooth_size(want if want > n else n + 1)
    h = P / M
    i0 = math.ceil(reach / h - 1e-9)
    last = ((n - 1) * dx - reach) / h + 1e-9
    return M, h, i0, math.floor(last) - i0 + 1


def run(v, fs_min):
    X = max(x for _, _, _, x in inputs)
    M, h, i0, rows = grid(v, fs_min, X / 2)
    dt = h / v
    t = (i0 + np.arange(rows)) * h / v          # time from the profile's first sample (x0 = 0)
    # complex input amplitudes per harmonic: u_i(t) = Re(sum_j U[j, i] e^(j w_j t))
    w = np.array([TWO_PI * k / P * v for k in harm])
    U = np.zeros((len(harm), ni), complex)
    for i, (_, q, order, x) in enumerate(inputs):
        s = X / 2 - x                            # reads the track at x_mid + X/2 - x_i
        U[:, i] = quantity_amp[q] * np.exp(1j * TWO_PI * np.array(harm) / P * s) * (1j * w) ** order
    Xss = [np.linalg.solve(1j * w[j] * np.eye(ns) - A, B @ U[j]) for j in range(len(harm))]

    def xss(tt):
        return sum((Xss[j][:, None] * np.exp(1j * w[j] * tt)[None, :]).real for j in range(len(harm)))

    def u(tt):
        return sum((U[j][:, None] * np.exp(1j * w[j] * tt)[None, :]).real for j in range(len(harm)))

    picks = list(range(0, rows, 997)) + [rows - 1]
    x0 = -xss(t[:1])[:, 0]
    tp = t[picks]
    xp = xss(tp) + np.column_stack([expm(A * (tt - t[0])) @ x0 for tt in tp])
    yp = C @ xp + D @ u(tp)
    # cross-check: scipy.signal.lsim (first-order hold of every input) on the same grid
    _, ylsim, _ = lsim((A, B, C, D), u(t).T, t - t[0], X0=np.zeros(ns), interp=True)
    dev = np.max(np.abs(ylsim[picks].T - yp)) / np.max(np.abs(yp))
    assert dev < (w.max() * dt) ** 2, dev
    return M, i0, rows, dt, picks, yp, dev


model = "# A random stable model for tests/test_model_sim.c, written by tests/oracle/gen_model_sim.py\n" \
        "# (do not edit: rerun the script).\n[model]\nname = random stable simulate test model (seed 1331)\n\n[inputs]\n"
model += "".join("%s = %s%s at %g\n" % (nm, q, "'" * k, x) for nm, q, k, x in inputs)
model += "\n[outputs]\nacc = m/s^2\ntravel = m\n"


def mat_text(Mx):
    return ";\n    ".join(", ".join("%.17g" % Mx[i, j] for j in range(Mx.shape[1])) for i in range(Mx.shape[0]))


model += "\n[ss]\nA = %s\nB = %s\nC = %s\nD = %s\n" % (mat_text(A), mat_text(B), mat_text(C), mat_text(D))
with open(os.path.join(TOP, "tests/data/model_sim_random.model"), "w") as f:
    f.write(model)

lines = ["# exact response of tests/data/model_sim_random.model to tests/data/model_sim_profile.csv",
         "# (tests/oracle/gen_model_sim.py): grid FS_MIN SPEED M I0 ROWS DT, then y ROW ACC TRAVEL"]
for v, fs_min in ((50 / 3.6, 5000.0), (100 / 3.6, 5000.0)):
    M, i0, rows, dt, picks, yp, dev = run(v, fs_min)
    lines.append("# lsim (first-order hold of every input) departs from it by %.3g of the largest output" % dev)
    lines.append("grid %.17g %.17g %d %d %d %.17g" % (fs_min, v, M, i0, rows, dt))
    for j, r in enumerate(picks):
        lines.append("y %d %.17g %.17g" % (r, yp[0, j], yp[1, j]))
with open(os.path.join(TOP, "tests/data/model_sim_ref.txt"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("wrote tests/data/model_sim_random.model, model_sim_profile.csv, model_sim_ref.txt")

#!/usr/bin/python3
"""Independent numpy oracle for model files (docs/models.md).

Run from the source tree top:  /usr/bin/python3 tests/oracle/gen_model.py
Writes tests/data/model_random.model and tests/data/model_random_ref.txt.  Deterministic
(numpy.random.default_rng(13)).

The model: n = 6 states, 2 inputs, 3 outputs, a random STABLE A = S diag-blocks S^-1 with
three complex pairs (sigma_k +- j w_k, sigma_k < 0) and S = rng.standard_normal((6,6)) + 3 I
(well conditioned), B, C, D random.  Most entries are written as numbers ('%.17g', so the C
program reads the same doubles); a few as expressions over [parameters] (k, mass, and the
derived omega and zeta), which the C side evaluates with muparser and this script with Python's
math, to within an ulp or so: the tolerances below cover that.

model_random_ref.txt lines ('#' comments):
  param NAME VALUE                       every parameter, Python's value
  H IN OUT OMEGA RE IM COND SCALE        C (j omega I - A)^-1 B[:,IN] + D[OUT,IN] by
                                         numpy.linalg.solve, the 2-norm condition number of
                                         j omega I - A and SCALE = |C[OUT,:]| |x| + |D[OUT,IN]|,
                                         x = the solution (a bound on |H| that does not cancel)
  eig RE IM                              numpy.linalg.eigvals(A)
  condV X                                2-norm condition number of numpy's eigenvector matrix
  normA X                                2-norm of A
A solve backward-stable to eps gives |dH| <= ~cond eps SCALE; an eigenvalue moves by at most
condV eps |A| (Bauer-Fike) under a backward error eps |A|.  The C test takes 64x those.
"""
import math
import os

import numpy as np

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
rng = np.random.default_rng(13)
n, ni, no = 6, 2, 3

# parameters: two free ones, two derived (Python evaluates the same expressions)
params = [("k", "2.5e3", None), ("mass", "40", None)]
vals = {"k": 2.5e3, "mass": 40.0, "pi": math.pi}
derived = [("omega", "sqrt(k/mass)", lambda v: math.sqrt(v["k"] / v["mass"])),
           ("zeta", "0.05 + exp(-3)*sin(pi/6)^2", lambda v: 0.05 + math.exp(-3) * math.sin(math.pi / 6) ** 2)]
for name, expr, f in derived:
    vals[name] = f(vals)

# A: three 2x2 blocks; the first block written with expressions
blocks = [(-vals["zeta"] * vals["omega"], vals["omega"] * math.sqrt(1 - vals["zeta"] ** 2)),
          (-0.8, 3.1), (-0.15, 0.7)]
L = np.zeros((n, n))
for k, (s, w) in enumerate(blocks):
    L[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [[s, w], [-w, s]]
# entries given as expressions replace the random ones (the same values for numpy); draw S
# again (same generator, so still deterministic) until A stays stable with them
A_expr = {(0, 0): ("-k/mass*0.01", -vals["k"] / vals["mass"] * 0.01),
          (2, 3): ("-(omega*zeta)^2", -(vals["omega"] * vals["zeta"]) ** 2)}
for attempt in range(1000):
    S = rng.standard_normal((n, n)) + 3 * np.eye(n)
    A = S @ L @ np.linalg.inv(S)
    for (i, j), (_, v) in A_expr.items():
        A[i, j] = v
    if np.all(np.linalg.eigvals(A).real < -0.01):
        break
B = rng.standard_normal((n, ni))
C = rng.standard_normal((no, n))
D = rng.standard_normal((no, ni))
B_expr = {(1, 1): ("1/mass", 1 / vals["mass"])}
for (i, j), (_, v) in B_expr.items():
    B[i, j] = v
D_expr = {(2, 0): ("cos(pi/3)*2", math.cos(math.pi / 3) * 2)}
for (i, j), (_, v) in D_expr.items():
    D[i, j] = v

ev = np.linalg.eigvals(A)
assert np.all(ev.real < 0), "A must be stable"


def mat_text(M, exprs):
    rows = []
    for i in range(M.shape[0]):
        rows.append(", ".join(exprs[(i, j)][0] if (i, j) in exprs else "%.17g" % M[i, j]
                              for j in range(M.shape[1])))
    return ";\n    ".join(rows)


model = f"""# A random stable model for tests/test_model_file.c, written by tests/oracle/gen_model.py
# (do not edit: rerun the script).  n = {n}, {ni} inputs, {no} outputs.
[model]
name = random stable test model (seed 13)

[parameters]
k = 2.5e3            ; a stiffness [N/m]
mass = 40            ; [kg]
omega = sqrt(k/mass) ; derived [1/s]
zeta = 0.05 + exp(-3)*sin(pi/6)^2

[inputs]
u_align = alignment at 0
u_vl = vertical-left'' at 3.5

[outputs]
y_disp = m
y_vel = m/s
y_force = N

[ss]
A = {mat_text(A, A_expr)}
B = {mat_text(B, B_expr)}
C = {mat_text(C, {})}
D = {mat_text(D, D_expr)}
"""
with open(os.path.join(TOP, "tests/data/model_random.model"), "w") as f:
    f.write(model)

omegas = [0.0, 0.1, 0.5, 1.0, 2.0, 3.1, 5.0, 7.9, 10.0, 50.0, 1e3, 1e5]
lines = ["# reference values for tests/data/model_random.model (tests/oracle/gen_model.py)"]
for name in ["k", "mass", "omega", "zeta"]:
    lines.append("param %s %.17g" % (name, vals[name]))
for j in range(ni):
    for i in range(no):
        for w in omegas:
            M = 1j * w * np.eye(n) - A
            x = np.linalg.solve(M, B[:, j])
            H = C[i, :] @ x + D[i, j]
            scale = np.linalg.norm(C[i, :]) * np.linalg.norm(x) + abs(D[i, j])
            lines.append("H %d %d %.17g %.17g %.17g %.17g %.17g" % (j, i, w, H.real, H.imag, np.linalg.cond(M), scale))
w_, V = np.linalg.eig(A)
for lam in ev:
    lines.append("eig %.17g %.17g" % (lam.real, lam.imag))
lines.append("condV %.17g" % np.linalg.cond(V))
lines.append("normA %.17g" % np.linalg.norm(A, 2))
with open(os.path.join(TOP, "tests/data/model_random_ref.txt"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("wrote tests/data/model_random.model, tests/data/model_random_ref.txt")

# ---------------------------------------------------------------- the [mck] form
# model_mck.model: 3 degrees of freedom, M q'' + C q' + K q = F u, y = Cq q + Cv q' + Ca q'' + D u,
# with random symmetric positive definite M, K and a positive semidefinite C (so stable), 2 inputs,
# 3 outputs.  model_mck_ref.txt:
#   H IN OUT OMEGA RE IM COND SCALE   from the second-order form directly,
#                                     (Cq + j w Cv - w^2 Ca) Z^-1 F + D, Z = K - w^2 M + j w C
#                                     (no state space, no M^-1); COND = cond(j w I - A) cond(M),
#                                     A the state matrix, SCALE = |Cq + j w Cv - w^2 Ca| |Z^-1 F| + |D|
#   eig RE IM                         the quadratic eigenvalues: scipy.linalg.eigvals of the pencil
#                                     [[0, I], [-K, -C]] - lambda [[I, 0], [0, M]] (no M^-1)
#   condV X, normA X                  as above, for A = [[0, I], [-M^-1 K, -M^-1 C]]
import scipy.linalg

rng = np.random.default_rng(14)
f, ni2, no2 = 3, 2, 3
G = rng.standard_normal((f, f))
M = G @ G.T + f * np.eye(f)
G = rng.standard_normal((f, f))
K = 50 * (G @ G.T + f * np.eye(f))
G = rng.standard_normal((f, f))
Cd = 0.5 * (G @ G.T)
F = rng.standard_normal((f, ni2))
Cq = rng.standard_normal((no2, f))
Cv = rng.standard_normal((no2, f))
Ca = rng.standard_normal((no2, f))
D2 = rng.standard_normal((no2, ni2))
# one stiffness entry pair as an expression of the parameters (k, mass above)
K_expr = {(0, 1): ("-k/mass", -vals["k"] / vals["mass"]), (1, 0): ("-k/mass", -vals["k"] / vals["mass"])}
for (i, j), (_, v) in K_expr.items():
    K[i, j] = v
assert np.all(np.linalg.eigvalsh(K) > 0)
mck = f"""# A random 3-degree-of-freedom model in [mck] form for tests/test_model_file.c, written by
# tests/oracle/gen_model.py (do not edit: rerun the script).
[model]
name = random mck test model (seed 14)

[parameters]
k = 2.5e3
mass = 40

[inputs]
u1 = vertical-left at 0
u2 = vertical-right' at 2

[outputs]
y1 = m
y2 = m/s^2
y3 = N

[dofs]
z = m
phi = rad
theta = rad

[mck]
M = {mat_text(M, {})}
C = {mat_text(Cd, {})}
K = {mat_text(K, K_expr)}
F = {mat_text(F, {})}
Cq = {mat_text(Cq, {})}
Cv = {mat_text(Cv, {})}
Ca = {mat_text(Ca, {})}
D = {mat_text(D2, {})}
"""
with open(os.path.join(TOP, "tests/data/model_mck.model"), "w") as fh:
    fh.write(mck)
Minv = np.linalg.inv(M)
A2 = np.block([[np.zeros((f, f)), np.eye(f)], [-Minv @ K, -Minv @ Cd]])
lines = ["# reference values for tests/data/model_mck.model (tests/oracle/gen_model.py)"]
for j in range(ni2):
    for i in range(no2):
        for w in omegas:
            Z = K - w * w * M + 1j * w * Cd
            z = np.linalg.solve(Z, F[:, j])
            row = Cq[i, :] + 1j * w * Cv[i, :] - w * w * Ca[i, :]
            H = row @ z + D2[i, j]
            scale = np.linalg.norm(row) * np.linalg.norm(z) + abs(D2[i, j])
            cond = np.linalg.cond(1j * w * np.eye(2 * f) - A2) * np.linalg.cond(M)
            lines.append("H %d %d %.17g %.17g %.17g %.17g %.17g" % (j, i, w, H.real, H.imag, cond, scale))
P = np.block([[np.zeros((f, f)), np.eye(f)], [-K, -Cd]])
Q = np.block([[np.eye(f), np.zeros((f, f))], [np.zeros((f, f)), M]])
ev2 = scipy.linalg.eigvals(P, Q)
evA = np.linalg.eigvals(A2)
assert max(min(abs(lam - evA)) for lam in ev2) < 1e-9 * np.linalg.norm(A2, 2)
for lam in ev2:
    lines.append("eig %.17g %.17g" % (lam.real, lam.imag))
lines.append("condV %.17g" % np.linalg.cond(np.linalg.eig(A2)[1]))
lines.append("normA %.17g" % np.linalg.norm(A2, 2))
with open(os.path.join(TOP, "tests/data/model_mck_ref.txt"), "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("wrote tests/data/model_mck.model, tests/data/model_mck_ref.txt")

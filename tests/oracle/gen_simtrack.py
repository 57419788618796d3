#!/usr/bin/python3
"""Reference data for `skytrain simulate --track` (src/track.c sky_track_simulate, src/cli/simtrack.c).

Run from the source tree top:  /usr/bin/python3 tests/oracle/gen_simtrack.py
Writes tests/data/simtrack_p025.csv, tests/data/simtrack_p100.csv (the profiles) and
tests/data/simtrack_ref.txt (the exact answers).  Deterministic (numpy PCG64, fixed seed).

The profile: two rails, each an independent random draw of the ORE B176 "low" vertical spectrum
    S(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))  [m^2/(rad/m), one-sided],
    A_v = 4.032e-7 m rad, Omega_c = 0.8246 rad/m, Omega_r = 0.0206 rad/m
(ORE B176 / ERRI; the constants of spectra/ore-low-crosslevel.spec), wavelengths 0.5 .. 80 m,
plus a harmonic of 0.3 mm amplitude and 2 m wavelength on the left rail only.  It is drawn by the
spectral representation on a 0.25 m grid over 1.25 times the record and cut to the record, so the
record is not periodic (as a measured one is not).  The 1 m profile is every fourth sample of the
0.25 m one.  Values are written with '%.9e' and the references are computed from the written
(rounded) values.

The exact reference for a profile and a speed v: the steady response of the profile's periodic
extension (period n dx); when the step across the join departs from its neighbours' by more than 4
times the RMS of that departure along the record (the 0.25 m record here: 24 times; not the 1 m one:
2.8 times), a line is taken out first and its own exact steady response added (see end_line), so that
the jump does not ring through beta'' near the ends.  With Z_k the DFT of the cross-level dz = left - right, n_k = k/(n dx),
omega_k = 2 pi v n_k:
    beta_k = Z_k cos(pi n_k L_a) cos(pi n_k L_b) / (2a)        (L_a = 2 m, L_b = 6 m)
    a_CG   = IFFT[H_ab(j omega_k) beta_k],  H_ab = -omega^2 (b w0^2 - b r omega^2 + j 2 D w0 (b + l_c) omega)
                                                          / (w0^2 - omega^2 + j 2 D w0 omega)
    phi    = IFFT[H_pb beta_k],  H_pb = (j 2 D w0 omega + kappa b omega^2) / (w0^2 - omega^2 + j 2 D w0 omega)
    y_c    = b beta + l_c phi
(docs/model.md, "Damped model"; the paper's vehicle: m 5000 kg, J_C 10000 kg m^2, l_c 2 m, a 0.2 m,
b 0.6 m, D 0.2, g 9.81 m/s^2), each series evaluated on a grid 8 times finer than the profile's
(zero-padded inverse FFT; an even n's Nyquist bin split between +-n/2).  Wd-weighted: the same
with W_d(j 2 pi f) of ISO 8041 / EN 12299 (weighting_ba('wd') of gen_comfort.py) as a further
factor -- the steady state of the analog filter.  The window: the positions whose four axles lie
on the record, x_first = (L_a + L_b)/2 .. x_last = (n-1) dx - (L_a + L_b)/2, and of those the
last 90 % of the time span, t in [t_first + 0.1 (t_last - t_first), t_last]; RMS = root of the
mean of the fine-grid squares in that window.  The EN 12299 5 s values: consecutive 5 s windows
from the window's start (complete ones only), a_y95 = their 95th percentile (numpy 'linear').

simtrack_ref.txt lines:  file speed_kmh rms_acc rms_phi rms_yc rms_acc_wd a_y95 nwin
"""
import os
import sys
import numpy as np
from scipy.signal import freqs

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gen_comfort import weighting_ba  # noqa: E402

TOP = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(TOP, "tests", "data")

LENGTH = 3000.0          # m, the record
DX = 0.25                # m
SPEEDS = [20, 50, 80, 120]
A_V, OM_C, OM_R = 4.032e-7, 0.8246, 0.0206
LA, LB = 2.0, 6.0
M, JC, LC, A, B, D, G = 5000.0, 10000.0, 2.0, 0.2, 0.6, 0.2, 9.81
FINE = 8


def ore_vertical(om):
    return A_V * OM_C**2 / ((om**2 + OM_R**2) * (om**2 + OM_C**2))


def rail(rng, N, dx):
    """One rail by the spectral representation: a_k^2/2 = S(n_k) dn over 0.5 .. 80 m."""
    n = np.arange(N // 2 + 1) / (N * dx)
    dn = 1.0 / (N * dx)
    G = ore_vertical(2 * np.pi * n) * 2 * np.pi          # m^2/(cycle/m)
    G[(n < 1 / 80.0) | (n > 1 / 0.5)] = 0.0
    amp = np.sqrt(2 * G * dn)
    ph = rng.uniform(0, 2 * np.pi, n.size)
    X = 0.5 * amp * np.exp(1j * ph) * N
    X[0] = 0
    X[-1] = 0
    return np.fft.irfft(X, N)


def write_profile(path, x, left, right):
    with open(path, "w") as f:
        f.write("x_m,left_m,right_m\n")
        for xi, l, r in zip(x, left, right):
            f.write("%.9g,%.9e,%.9e\n" % (xi, l, r))
    back = np.loadtxt(path, delimiter=",", skiprows=1)
    return back[:, 1], back[:, 2]


def end_line(dz):
    """The end rule of sky_track_simulate (SKY_TRACK_END_STEPS = 4): the step across the join (last
    sample to first) departs from the mean of its two neighbouring steps by e; if |e| exceeds 4 times
    the RMS of the same departure along the record, the line -(e/n) j is taken out (then the join's
    step is consistent with its neighbours) and its own exact response added back."""
    s = np.diff(dz)
    dev = s[1:-1] - 0.5 * (s[2:] + s[:-2])
    e = (dz[0] - dz[-1]) - 0.5 * ((dz[1] - dz[0]) + (dz[-1] - dz[-2]))
    return abs(e) > 4 * np.sqrt(np.mean(dev**2)), 0.0, -e / dz.size


def steady(dz, dx, v):
    n = dz.size
    P = n * dx
    line, z0, sl = end_line(dz)
    if line:
        dz = dz - (z0 + sl * np.arange(n))
    Z = np.fft.rfft(dz)
    k = np.arange(Z.size)
    nk = k / P
    beta = Z * np.cos(np.pi * nk * LA) * np.cos(np.pi * nk * LB) / (2 * A) / n
    JB = JC + M * LC**2
    r = JC / JB
    w0 = np.sqrt(M * G * LC / JB)
    kappa = w0**2 / G
    om = 2 * np.pi * v * nk
    den = w0**2 - om**2 + 2j * D * w0 * om
    Hyc = (B * w0**2 - B * r * om**2 + 2j * D * w0 * (B + LC) * om) / den
    Hacc = -om**2 * Hyc
    Hphi = (2j * D * w0 * om + kappa * B * om**2) / den
    bw, aw = weighting_ba("wd")
    _, Hwd = freqs(bw, aw, om)
    Q = FINE * n

    def series(H):
        Y = np.zeros(Q // 2 + 1, dtype=complex)
        Y[: Z.size] = H * beta
        if n % 2 == 0:
            Y[n // 2] *= 0.5
        return np.fft.irfft(Y * Q, Q)

    out = {"acc": series(Hacc), "phi": series(Hphi), "yc": series(B + LC * Hphi), "wd": series(Hacc * Hwd)}
    if line:
        # beta = (z0 + sl x/dx)/(2a), x = v t: the cabin's steady response to a ramp of slope
        # beta1 = sl v/(dx 2a) is the constant phi = 2 D w0 beta1 / w0^2 (phi'' = phi' = 0 in
        # phi'' + 2 D w0 phi' + w0^2 phi = 2 D w0 beta' - kappa b beta''), no acceleration
        xq = np.arange(Q) * (P / Q)
        beta_l = (z0 + sl * xq / dx) / (2 * A)
        phi_l = 2 * D * w0 * (sl * v / (dx * 2 * A)) / w0**2
        out["phi"] = out["phi"] + phi_l
        out["yc"] = out["yc"] + B * beta_l + LC * phi_l
    return out, P / Q


def main():
    rng = np.random.default_rng(20261218)
    Ngen = int(round(1.25 * LENGTH / DX))
    Nrec = int(round(LENGTH / DX)) + 1
    x = np.arange(Ngen) * DX
    left = rail(rng, Ngen, DX)
    right = rail(rng, Ngen, DX)
    left = left + 0.3e-3 * np.cos(2 * np.pi * x / 2.0 + 0.7)
    out = []
    for name, step in (("simtrack_p025.csv", 1), ("simtrack_p100.csv", 4)):
        sel = slice(0, Nrec, step)
        xs = x[sel]
        l, r = write_profile(os.path.join(DATA, name), xs, left[sel], right[sel])
        dx = DX * step
        dz = l - r
        for kmh in SPEEDS:
            v = kmh / 3.6
            s, h = steady(dz, dx, v)
            reach = (LA + LB) / 2
            xg = np.arange(s["acc"].size) * h
            x_first, x_last = reach, (dz.size - 1) * dx - reach
            t_first, t_last = x_first / v, x_last / v
            tg = xg / v
            ta = t_first + 0.1 * (t_last - t_first)
            win = (tg >= ta) & (tg <= t_last + 1e-9)
            rms = {q: np.sqrt(np.mean(s[q][win] ** 2)) for q in s}
            nwin = int(np.floor((t_last - ta) / 5.0 + 1e-9))
            vals = []
            for j in range(nwin):
                w = (tg >= ta + 5 * j) & (tg < ta + 5 * (j + 1))
                vals.append(np.sqrt(np.mean(s["wd"][w] ** 2)))
            a95 = np.percentile(vals, 95) if vals else float("nan")
            out.append("%s %g %.12g %.12g %.12g %.12g %.12g %d" % (name, kmh, rms["acc"], rms["phi"], rms["yc"],
                                                                rms["wd"], a95, nwin))
            print(out[-1])
    with open(os.path.join(DATA, "simtrack_ref.txt"), "w") as f:
        f.write("# gen_simtrack.py: exact steady-state RMS of the periodic extension over the settled window\n")
        f.write("# file speed_kmh rms_acc_mps2 rms_phi_rad rms_yc_m rms_acc_wd_mps2 a_y95_mps2 nwin\n")
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()

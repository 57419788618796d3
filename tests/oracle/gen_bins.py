#!/usr/bin/env python3
"""Independent reference for the RMS cabin response to a table of bins (a PSD
estimate): sigma^2 = sum_k G_k int_bin |H|^2 |H_geo|^2 / (2a)^2 dn, each bin's
integral by scipy.integrate.quad (QUADPACK), split at the bin edges, the cabin
resonance and the zeros of H_geo, epsrel 1e-13.  The cabin, the Wd and
Sperling weightings and the quadrature are those of tests/oracle/gen_rms.py
(first principles, not skytrain's code).

Writes tests/data/bins_table.csv (the table, with its DC row at n = 0, as
`skytrain psd` writes it) and tests/data/bins_ref.txt.  Run from the tree top:
    /usr/bin/python3 tests/oracle/gen_bins.py
"""
import math, os, sys
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_rms as R

DN = 0.0125          # bin width, cycles/m (an 80 m segment)
K = 40               # bins above n = 0: n_k = k DN, k = 1..K

def table():
    rng = np.random.RandomState(3)
    ore = R.ore_cross(4.032e-7)
    G = [0.0]        # the DC bin, skipped by the reader
    for k in range(1, K + 1):
        g = ore(k * DN) * rng.uniform(0.5, 1.5)
        if k in (7, 20): g = 0.0          # empty bins are legal in an estimate
        if k == 12: g *= 50.0             # a periodic line's power in one bin
        G.append(g)
    return G

def main():
    G = table()
    with open("tests/data/bins_table.csv", "w") as f:
        f.write("n_cpm,crosslevel_psd\n")
        for k, g in enumerate(G):
            f.write("%.17g,%.17g\n" % (k * DN, g))
    lo, hi = 0.5 * DN, (K + 0.5) * DN
    edges = [lo + k * DN for k in range(K + 1)]
    def Gf(n):
        k = min(int((n - lo) / DN), K - 1)
        return G[k + 1]
    lines = ["# RMS response to the bins of tests/data/bins_table.csv (tests/oracle/gen_bins.py)",
             "# v_kmh D La Lb rms_acc[m/s^2] rms_phi[rad] rms_yc[m] rms_acc_wd[m/s^2] wz[-]"]
    for D in (0.2, 0.02):
        for v in (5.0, 20.0, 50.0, 100.0):
            for La, Lb in ((2.0, 6.0), (0.0, 0.0)):
                # every bin its own quad call: pass each bin as the band
                tot = np.zeros(5)
                for a, b in zip(edges[:-1], edges[1:]):
                    r = R.rms(Gf, 1.0, a, b, La, Lb, v, D)
                    sq = [x * x for x in r[:4]] + [r[4] ** (1 / 0.15) / 2e4]
                    tot += np.array(sq)
                out = [math.sqrt(x) for x in tot[:4]] + [(2e4 * tot[4]) ** 0.15]
                lines.append("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"
                             % (v, D, La, Lb, *out))
    with open("tests/data/bins_ref.txt", "w") as f:
        f.write("\n".join(lines) + "\n")

if __name__ == "__main__":
    main()

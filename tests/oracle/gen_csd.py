#!/usr/bin/python3
"""scipy oracle for skytrain's cross-spectral Welch estimates (sky_welch_pair, sky_welch_coherence,
sky_tfestimate in src/welch.c, include/skytrain/welch.h).

Run from the source tree top:  /usr/bin/python3 tests/oracle/gen_csd.py
Writes tests/data/csd_ref.txt.  Deterministic: numpy.random.default_rng with fixed seeds;
every float is written with '%.17g'.

Reference values (scipy 1.10):
  Pxy = scipy.signal.csd(x, y, fs, window, nperseg, noverlap, detrend=D, return_onesided=True,
        scaling='density', average=A)  (scipy's convention Pxy = conj(X) Y; the median is taken
        of Re and Im separately, then divided by the median bias)
  Pxx, Pyy = scipy.signal.welch(x or y, same arguments)
  coh = |Pxy|^2 / Pxx / Pyy; for average='mean' asserted equal (rtol 1e-13) to
        scipy.signal.coherence(x, y, same arguments), which has no median
  H1 = Pxy / Pxx, H2 = Pyy / conj(Pxy) (MATLAB tfestimate's 'Estimator','H1' / 'H2'; scipy has none)
A record split into pieces (a profile cut by long gaps; sky_welch_restart between pieces):
  mean:   sum_p nseg_p * P_p / sum_p nseg_p, P_p = scipy.signal.csd / welch of piece p
          (pieces with no whole segment contribute nothing)
  median: numpy.median over the per-segment periodograms of all pieces, taken from
          scipy.signal._spectral_helper(mode='psd') (the helper csd and welch call), Re and Im
          separately, divided by scipy.signal._spectral_py._median_bias(total segments)
Each piece-combined mean is also asserted (rtol 1e-12) against the same median-path
construction with numpy.mean, so the two constructions agree.

File format (one record per line, whitespace separated):
  signal NAME LEN v_0 ... v_{LEN-1}
  case NAME XSIG YSIG WINDOW DETREND AVERAGE NPERSEG NOVERLAP FS NPIECES L_1 .. L_NPIECES NSEG NFREQ
       pxx[NFREQ] pyy[NFREQ] pxy_re[NFREQ] pxy_im[NFREQ] coh[NFREQ] h1_re[NFREQ] h1_im[NFREQ]
       h2_re[NFREQ] h2_im[NFREQ]
where the pieces L_i are consecutive lengths summing to LEN (NPIECES 1: the whole signal) and
NSEG is the total of whole segments.  Densities are one-sided, [units^2 / unit of fs].

Signals (all 4001 samples):
  x      default_rng(21).standard_normal
  fir    x through the FIR h = [0.5, 0.3, -0.2, 0.1] (scipy.signal.lfilter) plus
         0.1 * default_rng(22).standard_normal: coherence ~0.97
  indep  default_rng(23).standard_normal, independent of x: coherence ~1/nseg
  xt     100 + 3 t + x,            t = k / 4 (fs = 4): strong trends on both
  yt     -50 - 0.5 t + fir
"""
import os
import numpy as np
import scipy
import scipy.signal as ss
from scipy.signal import _spectral_py as sp

OUT = os.path.join("tests", "data")
F = "%.17g"
N = 4001


def fmt(vals):
    return " ".join(F % (float(v) + 0.0) for v in vals)


def signals():
    s = {}
    x = np.random.default_rng(21).standard_normal(N)
    s["x"] = x
    s["fir"] = ss.lfilter([0.5, 0.3, -0.2, 0.1], [1.0], x) + 0.1 * np.random.default_rng(22).standard_normal(N)
    s["indep"] = np.random.default_rng(23).standard_normal(N)
    t = np.arange(N) / 4.0
    s["xt"] = 100.0 + 3.0 * t + x
    s["yt"] = -50.0 - 0.5 * t + s["fir"]
    return s


def kw(w, d, N_, L, fs):
    return dict(fs=fs, window=w, nperseg=N_, noverlap=L, detrend=False if d == "none" else d,
                return_onesided=True, scaling="density")


def whole(x, y, w, d, a, N_, L, fs):
    k = kw(w, d, N_, L, fs)
    _, pxy = ss.csd(x, y, average=a, **k)
    _, pxx = ss.welch(x, average=a, **k)
    _, pyy = ss.welch(y, average=a, **k)
    nseg = (len(x) - L) // (N_ - L)
    if a == "mean":
        _, c = ss.coherence(x, y, fs=fs, window=w, nperseg=N_, noverlap=L,
                            detrend=False if d == "none" else d)
        cc = np.abs(pxy) ** 2 / pxx / pyy
        assert np.allclose(c, cc, rtol=1e-13, atol=0), "coherence"
    return pxx, pyy, pxy, nseg


def segments(x, y, w, d, N_, L, fs):
    """Per-segment one-sided density periodograms, as scipy's own helper makes them."""
    k = kw(w, d, N_, L, fs)
    del k["return_onesided"]
    _, _, P = sp._spectral_helper(x, y, return_onesided=True, mode="psd", **k)
    return P   # shape (nfreq, nseg)


def pieces(x, y, w, d, a, N_, L, fs, lens):
    pos = 0
    acc = None
    nsum = 0
    segs = {"xx": [], "yy": [], "xy": []}
    for n in lens:
        px, py = x[pos:pos + n], y[pos:pos + n]
        pos += n
        if n < N_:
            continue
        nseg = (n - L) // (N_ - L)
        if a == "mean":
            pxx, pyy, pxy, nseg2 = whole(px, py, w, d, "mean", N_, L, fs)
            assert nseg2 == nseg
            part = np.array([pxx * nseg, pyy * nseg, pxy * nseg])
            acc = part if acc is None else acc + part
        segs["xx"].append(segments(px, px, w, d, N_, L, fs).real)
        segs["yy"].append(segments(py, py, w, d, N_, L, fs).real)
        segs["xy"].append(segments(px, py, w, d, N_, L, fs))
        nsum += nseg
    assert pos == len(x)
    S = {k: np.concatenate(v, axis=1) for k, v in segs.items()}
    assert S["xx"].shape[1] == nsum
    if a == "mean":
        pxx, pyy, pxy = acc[0].real / nsum, acc[1].real / nsum, acc[2] / nsum
        for q, ref in (("xx", pxx), ("yy", pyy), ("xy", pxy)):
            m = S[q].mean(axis=1)
            assert np.max(np.abs(m - ref)) <= 1e-12 * np.max(np.abs(ref)), "piece mean " + q
        return pxx, pyy, pxy, nsum
    bias = sp._median_bias(nsum) if nsum > 1 else 1.0
    pxx = np.median(S["xx"], axis=1) / bias
    pyy = np.median(S["yy"], axis=1) / bias
    pxy = (np.median(S["xy"].real, axis=1) + 1j * np.median(S["xy"].imag, axis=1)) / bias
    return pxx, pyy, pxy, nsum


def cases():
    c = []
    for w in ("hann", "hamming", "blackman", "boxcar"):
        for d in ("none", "constant", "linear"):
            c.append(("x", "fir", w, d, "mean", 256, 128, 1.0, None))
    c.append(("x", "indep", "hann", "constant", "mean", 256, 128, 1.0, None))
    c.append(("x", "fir", "hann", "constant", "median", 256, 128, 1.0, None))     # 30 segments
    c.append(("x", "fir", "hamming", "linear", "median", 200, 150, 1.0, None))    # 77 segments
    c.append(("x", "indep", "blackman", "none", "median", 333, 0, 1.0, None))     # 12 segments (even)
    c.append(("x", "fir", "hann", "none", "median", 4001, 0, 1.0, None))          # 1 segment
    c.append(("x", "fir", "hann", "constant", "mean", 255, 100, 1.0, None))       # odd nperseg
    c.append(("x", "fir", "boxcar", "none", "mean", 3, 1, 1.0, None))
    c.append(("xt", "yt", "hann", "linear", "mean", 512, 256, 4.0, None))
    c.append(("xt", "yt", "hann", "constant", "mean", 512, 384, 4.0, None))
    c.append(("xt", "yt", "blackman", "linear", "median", 400, 300, 4.0, None))
    # pieces (restart): a piece shorter than nperseg contributes no segment
    c.append(("x", "fir", "hann", "constant", "mean", 256, 128, 1.0, (1000, 37, 1500, 1464)))
    c.append(("x", "fir", "hann", "constant", "median", 256, 128, 1.0, (1000, 37, 1500, 1464)))
    c.append(("xt", "yt", "hann", "linear", "mean", 300, 100, 4.0, (700, 299, 3002)))
    c.append(("x", "indep", "hamming", "none", "median", 128, 0, 1.0, (129, 255, 3617)))
    return c


def main():
    sig = signals()
    lines = []
    for name, v in sig.items():
        lines.append("signal %s %d %s" % (name, len(v), fmt(v)))
    names = set()
    for (xs, ys, w, d, a, N_, L, fs, lens) in cases():
        x, y = sig[xs], sig[ys]
        if lens is None:
            pxx, pyy, pxy, nseg = whole(x, y, w, d, a, N_, L, fs)
            lens = (len(x),)
        else:
            pxx, pyy, pxy, nseg = pieces(x, y, w, d, a, N_, L, fs, lens)
        nf = N_ // 2 + 1
        assert len(pxx) == nf and len(pxy) == nf
        coh = np.abs(pxy) ** 2 / pxx / pyy
        h1 = pxy / pxx
        h2 = pyy / np.conj(pxy)
        cname = "%s_%s_%s_%s_%s_%d_%d_p%d" % (xs, ys, w, d, a, N_, L, len(lens))
        assert cname not in names
        names.add(cname)
        lines.append("case %s %s %s %s %s %s %d %d %s %d %s %d %d %s"
                     % (cname, xs, ys, w, d, a, N_, L, F % fs, len(lens), " ".join(str(n) for n in lens),
                        nseg, nf, " ".join(fmt(v) for v in (pxx, pyy, pxy.real, pxy.imag, coh,
                                                            h1.real, h1.imag, h2.real, h2.imag))))
    path = os.path.join(OUT, "csd_ref.txt")
    with open(path, "w") as fo:
        for h in __doc__.strip("\n").split("\n"):
            fo.write(("# " + h).rstrip() + "\n")
        fo.write("# generated with numpy %s, scipy %s\n" % (np.__version__, scipy.__version__))
        for ln in lines:
            fo.write(ln + "\n")
    print("wrote %s (%d records, %d bytes)" % (path, len(lines), os.path.getsize(path)))


if __name__ == "__main__":
    main()

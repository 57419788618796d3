/* Welch power spectral density estimates with FFTW (include/skytrain/welch.h).
 *
 * The estimate is Welch's (1967, IEEE Trans. Audio Electroacoust. 15(2), 70–73)
 * averaged modified periodogram, with the conventions of
 * scipy.signal.welch(x, fs, window, nperseg, noverlap, detrend,
 * return_onesided=True, scaling='density', average): segment s is
 * x[s·step .. s·step + nperseg), step = nperseg − noverlap, and only whole
 * segments are used (trailing samples that do not fill one are ignored, as
 * scipy's padded=False, boundary=None).  Each segment is detrended (none,
 * its mean, or its least-squares line), multiplied by the periodic window w,
 * transformed, and its periodogram
 *
 *     P_s[k] = c_k |X_s[k]|² / (fs Σ w²),   k = 0 .. nperseg/2,
 *
 * with c_k = 2 except c_0 = 1 and, for even nperseg, c_{nperseg/2} = 1
 * (one-sided density), is averaged over segments: the mean, or the median
 * divided by the bias 1 + Σ_{i=1}^{(n−1)/2} (1/(2i+1) − 1/(2i)) of the median
 * of n χ²₂ variables (Allen et al. 2012, Phys. Rev. D 85, 122006, app. B;
 * scipy's _median_bias).
 *
 * FFTW: one out-of-place r2c plan per sky_welch_plan, made with FFTW_ESTIMATE.
 * ESTIMATE chooses its algorithm from the size alone, so a given nperseg
 * gives the same plan — and the same bits — in every run and process
 * (FFTW_MEASURE picks by timing and can differ between runs).  Measured
 * for nperseg 4096 on the 2-core development machine: ESTIMATE plans in
 * ~0.1 ms and transforms in ~3.9 µs; MEASURE plans in ~0.23 s (per
 * process, before wisdom) and transforms in ~3.5 µs — 11 % faster, which
 * pays back only after ~10^5 transforms and costs reproducibility.  Each
 * estimator owns fftw_malloc'd input and output
 * arrays (so their alignment equals that of the arrays the plan was made
 * on) and runs the shared plan with fftw_execute_dft_r2c, which FFTW allows
 * from several threads at once.  FFTW's planner is not thread-safe; the
 * planner calls made here (plan creation and destruction) hold a mutex, so
 * plans may be created and destroyed from several threads, but a program
 * that calls the FFTW planner elsewhere concurrently must serialise those
 * calls itself.
 *
 * Determinism: a segment's periodogram depends only on its nperseg samples
 * (they are detrended and windowed into the estimator's aligned input array,
 * whether they come from the caller's array or from the overlap buffer), and
 * the mean sums periodograms in a fixed order — in segment order within
 * blocks of B consecutive segments, then the block sums in block order (see
 * block_segments) — so every way of chunking the input, and every number of
 * threads, gives the same bits.
 *
 * Threads: sky_welch_estimate (only) splits the segments over threads
 * (C11 <threads.h>): blocks are handed out in order, each thread computes
 * its block's sum with its own FFTW arrays, and block sums are added in
 * block order under a mutex (for the median, each thread writes its
 * segments' periodograms, then takes frequency tiles).  Measured on the
 * 2-core development machine at nperseg 4096 (bench/bench_welch.c): one
 * thread ~3.2e8 samples/s (FFT ~60 % of it, detrend/window/|X|² the rest),
 * ~7.7x scipy.signal.welch; two threads ~5.9e8 samples/s, ~14x.  The thread count is the number of processors
 * online, or the environment variable SKYTRAIN_THREADS (1 = no threads),
 * at most the number of blocks and 64.  If threads cannot be had, the serial
 * path runs and gives the same bits.  The streaming interface never starts
 * threads.
 *
 * Memory: O(nperseg) per estimator for the mean; the median keeps every
 * segment's periodogram (segments × (nperseg/2 + 1) doubles) plus a gather
 * buffer of 8 × segments.
 *
 * Pairs (sky_welch_pair): the same estimator with nq = 4 quantities per
 * segment instead of 1 — |X|², |Y|², Re and Im of conj(X)·Y, scipy.signal.csd's
 * convention — each transformed with the same plan and summed in the same
 * block order, so the pair's Pxx is bit for bit sky_welch's on x; the median
 * takes each quantity's median separately (scipy: Re and Im apart).  A
 * restart drops the incomplete segment (fill = 0); the sums and the block
 * order go on, so a restarted estimate is still independent of chunking.
 * The pair has no threaded one-call path (its users stream).
 */
#define _POSIX_C_SOURCE 200809L   /* sysconf */
#include <fftw3.h>
#include <complex.h>   /* after fftw3.h: fftw_complex stays double[2] */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "internal.h"
#include "skytrain/welch.h"

#ifndef __STDC_NO_THREADS__
#include <threads.h>
static once_flag planner_once = ONCE_FLAG_INIT;
static mtx_t planner_mtx;
static void planner_init(void) { mtx_init(&planner_mtx, mtx_plain); }
static void planner_lock(void) { call_once(&planner_once, planner_init); mtx_lock(&planner_mtx); }
static void planner_unlock(void) { mtx_unlock(&planner_mtx); }
#else
static void planner_lock(void) {}
static void planner_unlock(void) {}
#endif

/* The hot loops are compiled twice, for AVX2 and for the baseline x86-64,
 * and the processor's best is chosen when the library loads (GCC function
 * multi-versioning, target_clones).  Both do the same operations in the same
 * order: the build uses -std=c11, which keeps GCC from contracting a·b + c
 * into an FMA (-ffp-contract=off), and without -ffast-math no sum is
 * reassociated.  Checked when this was written: a build with
 * -DSKYTRAIN_NO_CLONES (baseline code only) gives the same bytes for 24
 * single and pair estimates on 2^20 samples (3 detrends × 2 averages × 4
 * segment lengths).  (Across machines the bits may differ anyway: FFTW picks
 * its own SIMD codelets by processor.)  Measured on the 2-core development
 * machine as CPU time (the machine is shared; wall-clock rates moved by 2x
 * between runs): 40 one-thread estimates of 2^22 samples at nperseg 4096
 * take 0.56 s instead of 0.60 s (-7 %); the FFTs are ~65 % of the time and
 * the three passes (mean, window, |X|²) ~9 % each.  Tried and dropped, as
 * they gained nothing measurable: batching the segments through
 * fftw_plan_many_dft_r2c (3.82 µs per 4096-point transform alone, 3.78 µs
 * in batches of 8, slower in batches of 16 or more; no gain at 256 or 1024
 * points either), FFTW_DESTROY_INPUT and an in-place transform. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(SKYTRAIN_NO_CLONES)
#define HOT __attribute__((target_clones("avx2", "default")))
#else
#define HOT
#endif

/* ------------------------------------------------------------------ names */
static const char *const window_names[] = {"hann", "hamming", "blackman", "boxcar"};
static const char *const detrend_names[] = {"none", "constant", "linear"};
static const char *const average_names[] = {"mean", "median"};
#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

static int name_parse(const char *const *names, size_t n, const char *s)
{
    if (!s) return -1;
    for (size_t i = 0; i < n; i++)
        if (strcmp(s, names[i]) == 0) return (int)i;
    return -1;
}

const char *sky_window_name(sky_window w)
{
    return (unsigned)w < COUNT(window_names) ? window_names[w] : "unknown";
}
int sky_window_parse(const char *s) { return name_parse(window_names, COUNT(window_names), s); }
const char *sky_detrend_name(sky_detrend d)
{
    return (unsigned)d < COUNT(detrend_names) ? detrend_names[d] : "unknown";
}
int sky_detrend_parse(const char *s) { return name_parse(detrend_names, COUNT(detrend_names), s); }
const char *sky_average_name(sky_average a)
{
    return (unsigned)a < COUNT(average_names) ? average_names[a] : "unknown";
}
int sky_average_parse(const char *s) { return name_parse(average_names, COUNT(average_names), s); }

sky_welch_config sky_welch_default(void)
{
    sky_welch_config c;
    c.nperseg = 256;
    c.noverlap = 128;
    c.window = SKY_WIN_HANN;
    c.detrend = SKY_DETREND_CONSTANT;
    c.average = SKY_AVG_MEAN;
    c.fs = 1.0;
    return c;
}

/* ------------------------------------------------------------------ plan */
struct sky_welch_plan {
    sky_welch_config cfg;
    size_t nfreq;      /* nperseg/2 + 1 */
    size_t step;       /* nperseg - noverlap */
    double *win;       /* periodic window, nperseg */
    double wsq;        /* Σ w² */
    double scale;      /* 1 / (fs Σ w²) */
    double ramp_c;     /* (nperseg − 1)/2: centre of the linear-detrend ramp */
    double ramp_inv;   /* 1 / Σ (i − ramp_c)² */
    int half_reuse;    /* segment sums from half sums (see segment_sum) */
    fftw_plan fft;     /* r2c, out of place, on fftw_malloc'd arrays */
};

/* Pairwise sum: halves down to leaves of at most 512 terms, each summed in
 * 16 interleaved lanes (so that the additions pipeline); error
 * O((32 + log2 n) ε) against O(n ε) for a plain loop. */
HOT static double pairwise_sum(const double *a, size_t n)
{
    if (n < 16) {
        double s = 0.0;
        for (size_t i = 0; i < n; i++) s += a[i];
        return s;
    }
    if (n <= 512) {
        double r[16];
        for (int j = 0; j < 16; j++) r[j] = a[j];
        size_t i;
        for (i = 16; i + 16 <= n; i += 16) {
            r[0] += a[i];
            r[1] += a[i + 1];
            r[2] += a[i + 2];
            r[3] += a[i + 3];
            r[4] += a[i + 4];
            r[5] += a[i + 5];
            r[6] += a[i + 6];
            r[7] += a[i + 7];
            r[8] += a[i + 8];
            r[9] += a[i + 9];
            r[10] += a[i + 10];
            r[11] += a[i + 11];
            r[12] += a[i + 12];
            r[13] += a[i + 13];
            r[14] += a[i + 14];
            r[15] += a[i + 15];
        }
        for (int j = 0; j < 8; j++) r[j] += r[j + 8];
        double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; i++) s += a[i];
        return s;
    }
    size_t h = n / 2;
    h -= h % 16;
    return pairwise_sum(a, h) + pairwise_sum(a + h, n - h);
}

/* scipy.signal.get_window(name, N, fftbins=True): the symmetric window of
 * length N+1 without its last point, evaluated as scipy's general_cosine
 * does (fac = linspace(−π, π, N+1), w = Σ a_k cos(k fac)). */
static void make_window(sky_window type, size_t n, double *w)
{
    static const double coef[][3] = {
        {0.5, 0.5, 0.0},    /* hann = general_hamming(0.5)  */
        {0.54, 0.46, 0.0},  /* hamming = general_hamming(0.54) */
        {0.42, 0.50, 0.08}, /* blackman */
    };
    if (type == SKY_WIN_BOXCAR) {
        for (size_t i = 0; i < n; i++) w[i] = 1.0;
        return;
    }
    const double *a = coef[type];
    const double pi = 3.14159265358979323846;
    double step = (2.0 * pi) / (double)n;
    for (size_t i = 0; i < n; i++) {
        double fac = (double)i * step - pi;
        double v = a[0] + a[1] * cos(fac);
        if (a[2] != 0.0) v += a[2] * cos(2.0 * fac);
        w[i] = v;
    }
}

static int check_config(const sky_welch_config *cfg, sky_error *err)
{
    if (!cfg) return sky_fail(err, SKY_EINVAL, "no Welch configuration");
    if (cfg->nperseg < 2)
        return sky_fail(err, SKY_EINVAL, "nperseg must be >= 2 (got %zu)", cfg->nperseg);
    /* FFTW takes an int length; nperseg doubles must also be addressable. */
    if (cfg->nperseg > (size_t)INT_MAX || cfg->nperseg > SIZE_MAX / (4 * sizeof(double)))
        return sky_fail(err, SKY_EINVAL, "nperseg %zu is too large (at most %d)", cfg->nperseg, INT_MAX);
    if (cfg->noverlap >= cfg->nperseg)
        return sky_fail(err, SKY_EINVAL, "noverlap must be < nperseg (got noverlap %zu, nperseg %zu)",
                        cfg->noverlap, cfg->nperseg);
    if (!(cfg->fs > 0.0) || !isfinite(cfg->fs))
        return sky_fail(err, SKY_EINVAL, "fs must be finite and > 0 (got %g)", cfg->fs);
    if ((unsigned)cfg->window >= COUNT(window_names))
        return sky_fail(err, SKY_EINVAL, "window %d is not a known window", (int)cfg->window);
    if ((unsigned)cfg->detrend >= COUNT(detrend_names))
        return sky_fail(err, SKY_EINVAL, "detrend %d is not a known detrend type", (int)cfg->detrend);
    if ((unsigned)cfg->average >= COUNT(average_names))
        return sky_fail(err, SKY_EINVAL, "average %d is not a known average", (int)cfg->average);
    return SKY_OK;
}

int sky_welch_plan_create(const sky_welch_config *cfg, sky_welch_plan **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the Welch plan");
    *out = NULL;
    int rc = check_config(cfg, err);
    if (rc) return rc;
    size_t n = cfg->nperseg;
    sky_welch_plan *p = sky_calloc(1, sizeof *p);
    if (!p) return sky_fail(err, SKY_ENOMEM, "out of memory for a Welch plan");
    p->cfg = *cfg;
    p->nfreq = n / 2 + 1;
    p->step = n - cfg->noverlap;
    p->win = sky_malloc(n * sizeof *p->win);
    double *sq = sky_malloc(n * sizeof *sq);
    if (!p->win || !sq) {
        sky_free(sq);
        sky_welch_plan_destroy(p);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a Welch window of %zu points", n);
    }
    make_window(cfg->window, n, p->win);
    for (size_t i = 0; i < n; i++) sq[i] = p->win[i] * p->win[i];
    p->wsq = pairwise_sum(sq, n);
    p->scale = 1.0 / (cfg->fs * p->wsq);
    sky_free(sq);
    /* Σ (i − c)² for i = 0..n−1, c = (n−1)/2, is (n³ − n)/12; computed in
     * doubles it is exact up to n ≈ 2^17 and correct to ε beyond. */
    double dn = (double)n;
    p->ramp_c = 0.5 * (dn - 1.0);
    p->ramp_inv = 12.0 / (dn * (dn * dn - 1.0));
    /* pairwise_sum(a, n) is pairwise_sum(a, n/2) + pairwise_sum(a + n/2, n/2)
     * exactly when n > 512 and n/2 is a multiple of 16 (its split point); with
     * 50 % overlap the first half of a segment is the second half of the one
     * before, so its sum can be kept instead of summed again */
    p->half_reuse = n > 512 && n % 32 == 0 && p->step == n / 2 && cfg->detrend != SKY_DETREND_NONE;

    double *in = sky_fftw_malloc(n * sizeof *in);
    fftw_complex *spec = sky_fftw_malloc(p->nfreq * sizeof *spec);
    if (in && spec && !sky_fault_hit()) {
        planner_lock();
        p->fft = fftw_plan_dft_r2c_1d((int)n, in, spec, FFTW_ESTIMATE);
        planner_unlock();
    }
    fftw_free(in);
    fftw_free(spec);
    if (!p->fft) {
        sky_welch_plan_destroy(p);
        return sky_fail(err, SKY_ENOMEM, "out of memory: FFTW could not plan a real transform of %zu points", n);
    }
    *out = p;
    return SKY_OK;
}

void sky_welch_plan_destroy(sky_welch_plan *p)
{
    if (!p) return;
    if (p->fft) {
        planner_lock();
        fftw_destroy_plan(p->fft);
        planner_unlock();
    }
    sky_free(p->win);
    sky_free(p);
}

size_t sky_welch_nfreq(const sky_welch_plan *p) { return p ? p->nfreq : 0; }

int sky_welch_plan_set_fs(sky_welch_plan *p, double fs, sky_error *err)
{
    if (!(fs > 0.0) || !isfinite(fs)) return sky_fail(err, SKY_EINVAL, "fs must be finite and > 0 (got %g)", fs);
    p->cfg.fs = fs;
    p->scale = 1.0 / (fs * p->wsq);   /* as sky_welch_plan_create computes it */
    return SKY_OK;
}

void sky_welch_freqs(const sky_welch_plan *p, double *freq)
{
    /* scipy.fft.rfftfreq(n, 1/fs) = arange(n/2 + 1) * (1 / (n · (1/fs))). */
    double val = 1.0 / ((double)p->cfg.nperseg * (1.0 / p->cfg.fs));
    for (size_t k = 0; k < p->nfreq; k++) freq[k] = (double)k * val;
}

/* The inner loops, written two or four lanes at a time with restrict
 * pointers so that the compiler can pair them into SIMD instructions at -O2;
 * each lane does exactly what the one-at-a-time tail does, so the results do
 * not depend on n or on where a segment starts. */
HOT static void window_only(double *restrict out, const double *restrict x, const double *restrict w, size_t n)
{
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        out[i] = w[i] * x[i];
        out[i + 1] = w[i + 1] * x[i + 1];
        out[i + 2] = w[i + 2] * x[i + 2];
        out[i + 3] = w[i + 3] * x[i + 3];
    }
    for (; i < n; i++) out[i] = w[i] * x[i];
}

HOT static void window_minus_mean(double *restrict out, const double *restrict x, const double *restrict w,
                              double m, size_t n)
{
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        out[i] = w[i] * (x[i] - m);
        out[i + 1] = w[i + 1] * (x[i + 1] - m);
        out[i + 2] = w[i + 2] * (x[i + 2] - m);
        out[i + 3] = w[i + 3] * (x[i + 3] - m);
    }
    for (; i < n; i++) out[i] = w[i] * (x[i] - m);
}

/* out = w (x − m − b (i − c)) */
HOT static void window_minus_line(double *restrict out, const double *restrict x, const double *restrict w,
                              double m, double b, double c, size_t n)
{
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        double t = (double)i - c;
        out[i] = w[i] * ((x[i] - m) - b * t);
        out[i + 1] = w[i + 1] * ((x[i + 1] - m) - b * (t + 1.0));
        out[i + 2] = w[i + 2] * ((x[i + 2] - m) - b * (t + 2.0));
        out[i + 3] = w[i + 3] * ((x[i + 3] - m) - b * (t + 3.0));
    }
    for (; i < n; i++) out[i] = w[i] * ((x[i] - m) - b * ((double)i - c));
}

/* Σ (i − c) x_i in four interleaved partial sums. */
HOT static double ramp_dot(const double *restrict x, double c, size_t n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        double t = (double)i - c;
        s0 += t * x[i];
        s1 += (t + 1.0) * x[i + 1];
        s2 += (t + 2.0) * x[i + 2];
        s3 += (t + 3.0) * x[i + 3];
    }
    for (; i < n; i++) s0 += ((double)i - c) * x[i];
    return (s0 + s1) + (s2 + s3);
}

/* dst[k] (+)= |X[k]|² (re² + im², as numpy's conj(X)·X). */
HOT static void power_add(double *restrict dst, const double *restrict X, size_t nf)
{
    size_t k = 0;
    for (; k + 2 <= nf; k += 2) {
        dst[k] += X[2 * k] * X[2 * k] + X[2 * k + 1] * X[2 * k + 1];
        dst[k + 1] += X[2 * k + 2] * X[2 * k + 2] + X[2 * k + 3] * X[2 * k + 3];
    }
    for (; k < nf; k++) dst[k] += X[2 * k] * X[2 * k] + X[2 * k + 1] * X[2 * k + 1];
}

HOT static void power_set(double *restrict dst, const double *restrict X, size_t nf)
{
    size_t k = 0;
    for (; k + 2 <= nf; k += 2) {
        dst[k] = X[2 * k] * X[2 * k] + X[2 * k + 1] * X[2 * k + 1];
        dst[k + 1] = X[2 * k + 2] * X[2 * k + 2] + X[2 * k + 3] * X[2 * k + 3];
    }
    for (; k < nf; k++) dst[k] = X[2 * k] * X[2 * k] + X[2 * k + 1] * X[2 * k + 1];
}

/* ------------------------------------------------------------ one segment */

/* The arrays one thread works in: the detrended, windowed segment `in`, its
 * transform `spec`, a block sum `blk` (nfreq) and a copy of the window.  They
 * share one fftw_malloc'd allocation at fixed offsets — page-aligned regions
 * staggered by a quarter page (in at 0, spec at 1/4, blk at 1/2, win at 3/4
 * of a page, modulo 4096) — so that the relative placement of the hot
 * arrays is the same in every estimator and thread.  (Left to the heap,
 * some placements made one thread ~35 % slower than another on the
 * development machine.)  All offsets are multiples of 1024 bytes, so the
 * arrays have the alignment FFTW planned with (fftw_alignment_of = 0). */
typedef struct workspace {
    void *mem;
    double *in;
    fftw_complex *spec;
    double *blk;
    double *win;
    double half;       /* Σ of the second half of the last segment transformed ... */
    int half_ok;       /* ... when the next segment follows it directly (see segment_sum) */
} workspace;

static size_t page_round(size_t bytes) { return (bytes + 4095) / 4096 * 4096; }

static int workspace_alloc(const sky_welch_plan *p, workspace *ws)
{
    size_t n = p->cfg.nperseg, nf = p->nfreq;
    size_t r_in = page_round(n * sizeof(double)), r_spec = page_round(nf * sizeof(fftw_complex) + 1024);
    size_t r_blk = page_round(nf * sizeof(double) + 2048), r_win = page_round(n * sizeof(double) + 3072);
    memset(ws, 0, sizeof *ws);
    ws->mem = sky_fftw_malloc(4096 + r_in + r_spec + r_blk + r_win);
    if (!ws->mem) return -1;
    char *base = (char *)ws->mem + (4096 - (uintptr_t)ws->mem % 4096) % 4096;
    ws->in = (double *)(void *)base;
    ws->spec = (fftw_complex *)(void *)(base + r_in + 1024);
    ws->blk = (double *)(void *)(base + r_in + r_spec + 2048);
    ws->win = (double *)(void *)(base + r_in + r_spec + r_blk + 3072);
    memcpy(ws->win, p->win, n * sizeof *ws->win);
    return 0;
}

static void workspace_free(workspace *ws)
{
    fftw_free(ws->mem);
    ws->mem = NULL;
}

/* Σ seg[0..nperseg), the same bits as pairwise_sum(seg, nperseg).  With
 * half_reuse (50 % overlap, see sky_welch_plan_create) it is the sum of the
 * two halves' sums, the first half's being the second half of the segment
 * transformed last with this workspace, when that one came directly before
 * (half_ok; whoever breaks the sequence — a restart, a new block of another
 * thread, a failed segment — clears it). */
static double segment_sum(const sky_welch_plan *p, workspace *ws, const double *seg)
{
    size_t n = p->cfg.nperseg;
    if (!p->half_reuse) return pairwise_sum(seg, n);
    double first = ws->half_ok ? ws->half : pairwise_sum(seg, n / 2);
    ws->half = pairwise_sum(seg + n / 2, n / 2);
    ws->half_ok = 1;
    return first + ws->half;
}

/* One whole segment seg[0..nperseg): detrend, window into ws->in and
 * transform into ws->spec. */
HOT static void transform(const sky_welch_plan *p, workspace *ws, const double *seg)
{
    size_t n = p->cfg.nperseg;
    double *in = ws->in;
    switch (p->cfg.detrend) {
    case SKY_DETREND_NONE:
        window_only(in, seg, ws->win, n);
        break;
    case SKY_DETREND_CONSTANT:
        window_minus_mean(in, seg, ws->win, segment_sum(p, ws, seg) / (double)n, n);
        break;
    case SKY_DETREND_LINEAR: {
        /* Least-squares line m + b (i − c), c = (n−1)/2: m is the mean and
         * b = Σ (i − c) x_i / Σ (i − c)² (the centred ramp is orthogonal to
         * the constant, so the two fits decouple). */
        double m = segment_sum(p, ws, seg) / (double)n;
        double b = ramp_dot(seg, p->ramp_c, n) * p->ramp_inv;
        window_minus_line(in, seg, ws->win, m, b, p->ramp_c, n);
        break;
    }
    }
    fftw_execute_dft_r2c(p->fft, in, ws->spec);
}

/* The periodogram of one whole segment without its scale: transform, and
 * |X[k]|² into dst (add = 0) or added to dst (add = 1). */
static void periodogram(const sky_welch_plan *p, workspace *ws, const double *seg, double *dst, int add)
{
    transform(p, ws, seg);
    const double *X = (const double *)ws->spec;   /* fftw_complex is double[2] */
    if (add) power_add(dst, X, p->nfreq);
    else power_set(dst, X, p->nfreq);
}

/* The cross periodogram of a pair from its two transforms X, Y (as left by
 * transform), unscaled, into q (4 rows of nf: |X|², |Y|², Re and Im of
 * conj(X)·Y, scipy's csd convention), set (add = 0) or added (add = 1). */
HOT static void cross_power(double *restrict q, const double *restrict X, const double *restrict Y, size_t nf,
                        int add)
{
    double *restrict xx = q, *restrict yy = q + nf, *restrict re = q + 2 * nf, *restrict im = q + 3 * nf;
    for (size_t k = 0; k < nf; k++) {
        double a = X[2 * k], b = X[2 * k + 1], c = Y[2 * k], d = Y[2 * k + 1];
        double pxx = a * a + b * b, pyy = c * c + d * d, r = a * c + b * d, i = a * d - b * c;
        if (add) {
            xx[k] += pxx;
            yy[k] += pyy;
            re[k] += r;
            im[k] += i;
        } else {
            xx[k] = pxx;
            yy[k] = pyy;
            re[k] = r;
            im[k] = i;
        }
    }
}

/* acc[k] += blk[k] */
HOT static void add_into(double *restrict acc, const double *restrict blk, size_t nf)
{
    for (size_t k = 0; k < nf; k++) acc[k] += blk[k];
}

/* ---------------------------------------------------------- final average */

/* Frequencies gathered per pass over the stored periodograms (median). */
#define TILE 8

/* a[k] after partial sorting: introselect (median-of-3 quickselect, with a
 * full sort of the remaining range if it fails to shrink fast enough). */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void swap(double *a, double *b)
{
    double t = *a;
    *a = *b;
    *b = t;
}

static void select_kth(double *a, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;  /* inclusive */
    int budget = 128;
    while (hi > lo) {
        if (budget-- == 0) {
            qsort(a + lo, hi - lo + 1, sizeof *a, cmp_double);
            return;
        }
        size_t mid = lo + (hi - lo) / 2;
        if (a[mid] < a[lo]) swap(&a[mid], &a[lo]);
        if (a[hi] < a[lo]) swap(&a[hi], &a[lo]);
        if (a[hi] < a[mid]) swap(&a[hi], &a[mid]);
        double pivot = a[mid];
        size_t i = lo, j = hi;
        for (;;) {          /* Hoare partition: a[lo..j] <= pivot <= a[j+1..hi] */
            while (a[i] < pivot) i++;
            while (pivot < a[j]) j--;
            if (i >= j) break;
            swap(&a[i], &a[j]);
            i++;
            j--;
        }
        if (k <= j) hi = j;
        else lo = j + 1;
    }
}

/* numpy.median of v[0..n) (v is reordered): the middle value, or the mean
 * of the two middle values. */
static double median(double *v, size_t n)
{
    size_t k = n / 2;
    select_kth(v, n, k);
    if (n % 2) return v[k];
    double below = v[0];
    for (size_t i = 1; i < k; i++)
        if (v[i] > below) below = v[i];
    return (below + v[k]) / 2.0;
}

/* scipy.signal._spectral_py._median_bias(n). */
static double median_bias(size_t n)
{
    double s = 0.0;
    for (size_t i = 1; i <= (n - 1) / 2; i++) {
        double ii2 = 2.0 * (double)i;
        s += 1.0 / (ii2 + 1.0) - 1.0 / ii2;
    }
    return 1.0 + s;
}

/* Median of the bins k0 .. k0+TILE−1 (those below nfreq) from store (row s
 * at store + s·stride), with scratch of TILE × nseg doubles. */
static void median_tile(const sky_welch_plan *p, size_t nseg, const double *store, size_t stride,
                        double *scratch, size_t k0, double *psd)
{
    size_t nf = p->nfreq, nt = nf - k0 < TILE ? nf - k0 : TILE;
    size_t last_doubled = p->cfg.nperseg % 2 ? nf - 1 : nf - 2;
    double bias = nseg > 1 ? median_bias(nseg) : 1.0;
    for (size_t s = 0; s < nseg; s++)        /* gather TILE columns row by row */
        for (size_t t = 0; t < nt; t++) scratch[t * nseg + s] = store[s * stride + k0 + t];
    for (size_t t = 0; t < nt; t++) {
        size_t k = k0 + t;
        double f = (k >= 1 && k <= last_doubled) ? 2.0 : 1.0;
        psd[k] = median(scratch + t * nseg, nseg) * (f * p->scale) / bias;
    }
}

/* The PSD from nseg >= 1 segments: mean from acc (+ blk if inblk), or
 * median from store (row stride `stride`) with scratch (TILE × nseg doubles). */
static void finish(const sky_welch_plan *p, size_t nseg, const double *acc, const double *blk, size_t inblk,
                   const double *store, size_t stride, double *scratch, double *psd)
{
    size_t nf = p->nfreq;
    if (p->cfg.average == SKY_AVG_MEDIAN) {
        for (size_t k0 = 0; k0 < nf; k0 += TILE) median_tile(p, nseg, store, stride, scratch, k0, psd);
        return;
    }
    /* one-sided density: ×2 except DC and, for even nperseg, Nyquist */
    size_t last_doubled = p->cfg.nperseg % 2 ? nf - 1 : nf - 2;
    for (size_t k = 0; k < nf; k++) {
        double f = (k >= 1 && k <= last_doubled) ? 2.0 : 1.0;
        double sum = inblk ? acc[k] + blk[k] : acc[k];
        psd[k] = sum / (double)nseg * (f * p->scale);
    }
}

/* -------------------------------------------------------------- estimator */

/* Segments per summation block.  The mean's sum is defined block-wise:
 * within a block of B consecutive segments the periodograms are summed in
 * order, and the block sums are added in order into the total (the last,
 * partial block included).  The streaming path and the threaded one-call
 * path both follow this order, so they agree bit for bit, whatever the
 * chunking or the number of threads.  B depends on nperseg only, so that a
 * block is ~2^17 samples of work (≥ 16 segments). */
static size_t block_segments(const sky_welch_plan *p)
{
    size_t b = ((size_t)1 << 17) / p->cfg.nperseg;
    return b < 16 ? 16 : b;
}

/* A running estimate of one signal (nq = 1: |X|²) or of a pair (nq = 4:
 * |X|², |Y|², Re and Im of conj(X)·Y, each a row of nfreq). */
struct sky_welch {
    const sky_welch_plan *p;
    size_t nq;             /* quantities per segment: 1, or 4 for a pair */
    workspace ws;          /* in, spec, blk (one signal: Σ over the current block), window */
    workspace wy;          /* pair: y's in and spec */
    double *blk;           /* mean: Σ over the current block, nq × nfreq (ws.blk for one signal) */
    double *pblk;          /* pair: the allocation behind blk */
    double *buf, *ybuf;    /* samples of the current, incomplete segment (ybuf: pair) */
    size_t fill;           /* how many of them */
    size_t pushed;         /* samples pushed in all */
    size_t nseg;           /* segments completed */
    size_t bseg;           /* segments per block */
    size_t inblk;          /* mean: segments in the current block */
    double *acc;           /* mean: Σ of the completed blocks' sums, nq × nfreq */
    double *store;         /* median: quantity q of segment s at store[(s·nq + q)·nfreq + k] */
    double *scratch;       /* median: TILE × cap */
    size_t cap;            /* median: segments store has room for */
};

struct sky_welch_pair {
    sky_welch core;        /* nq = 4 */
};

static void estimator_free(sky_welch *w)
{
    workspace_free(&w->ws);
    workspace_free(&w->wy);
    fftw_free(w->pblk);
    sky_free(w->buf);
    sky_free(w->ybuf);
    sky_free(w->acc);
    sky_free(w->store);
    sky_free(w->scratch);
}

/* Set up *w (zeroed memory) for nq quantities; -1 when out of memory. */
static int estimator_init(sky_welch *w, const sky_welch_plan *p, size_t nq)
{
    size_t n = p->cfg.nperseg;
    int mean = p->cfg.average == SKY_AVG_MEAN, pair = nq > 1;
    w->p = p;
    w->nq = nq;
    w->bseg = block_segments(p);
    int ok = workspace_alloc(p, &w->ws) == 0;
    if (ok && pair) ok = workspace_alloc(p, &w->wy) == 0;
    if (ok) ok = (w->buf = sky_malloc(n * sizeof *w->buf)) != NULL;
    if (ok && pair) ok = (w->ybuf = sky_malloc(n * sizeof *w->ybuf)) != NULL;
    if (ok && mean) ok = (w->acc = sky_calloc(nq * p->nfreq, sizeof *w->acc)) != NULL;
    if (ok && mean && pair) ok = (w->pblk = sky_fftw_malloc(nq * p->nfreq * sizeof *w->pblk)) != NULL;
    w->blk = pair ? w->pblk : w->ws.blk;
    return ok ? 0 : -1;
}

int sky_welch_create(const sky_welch_plan *p, sky_welch **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the Welch estimator");
    *out = NULL;
    if (!p) return sky_fail(err, SKY_EINVAL, "no Welch plan");
    sky_welch *w = sky_calloc(1, sizeof *w);
    if (!w) return sky_fail(err, SKY_ENOMEM, "out of memory for a Welch estimator");
    if (estimator_init(w, p, 1)) {
        sky_welch_destroy(w);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a Welch estimator of %zu points", p->cfg.nperseg);
    }
    *out = w;
    return SKY_OK;
}

void sky_welch_destroy(sky_welch *w)
{
    if (!w) return;
    estimator_free(w);
    sky_free(w);
}

size_t sky_welch_segments(const sky_welch *w) { return w ? w->nseg : 0; }

/* The next segment does not follow the last one: no half sum to reuse. */
static void break_sequence(sky_welch *w)
{
    w->ws.half_ok = 0;
    w->wy.half_ok = 0;
}

/* Room in store for one more segment (median only); doubles the capacity. */
static int grow(sky_welch *w, sky_error *err)
{
    if (w->nseg < w->cap) return SKY_OK;
    size_t nf = w->p->nfreq, row = w->nq * nf;
    size_t cap = w->cap ? 2 * w->cap : 16;
    if (cap > SIZE_MAX / sizeof(double) / row / TILE)
        return sky_fail(err, SKY_ENOMEM, "too many segments (%zu) to keep for the median", w->nseg);
    double *store = sky_malloc(cap * row * sizeof *store);
    double *scratch = sky_malloc(TILE * cap * sizeof *scratch);
    if (!store || !scratch) {
        sky_free(store);
        sky_free(scratch);
        return sky_fail(err, SKY_ENOMEM, "out of memory keeping %zu segments of %zu frequencies for the median",
                        cap, nf);
    }
    if (w->nseg) memcpy(store, w->store, w->nseg * row * sizeof *store);
    sky_free(w->store);
    sky_free(w->scratch);
    w->store = store;
    w->scratch = scratch;
    w->cap = cap;
    return SKY_OK;
}

/* The unscaled periodogram(s) of one whole segment (y: the pair's second
 * signal, else NULL) into dst, set or added. */
static void segment_power(sky_welch *w, const double *seg, const double *yseg, double *dst, int add)
{
    const sky_welch_plan *p = w->p;
    if (!yseg) {
        periodogram(p, &w->ws, seg, dst, add);
        return;
    }
    transform(p, &w->ws, seg);
    transform(p, &w->wy, yseg);
    cross_power(dst, (const double *)w->ws.spec, (const double *)w->wy.spec, p->nfreq, add);
}

/* One whole segment into the running estimate. */
static int segment(sky_welch *w, const double *seg, const double *yseg, sky_error *err)
{
    const sky_welch_plan *p = w->p;
    size_t row = w->nq * p->nfreq;
    if (p->cfg.average == SKY_AVG_MEDIAN) {
        int rc = grow(w, err);
        if (rc) {
            break_sequence(w);   /* this segment is not taken */
            return rc;
        }
        segment_power(w, seg, yseg, w->store + w->nseg * row, 0);
    } else {
        segment_power(w, seg, yseg, w->blk, w->inblk > 0);
        if (++w->inblk == w->bseg) {
            add_into(w->acc, w->blk, row);
            w->inblk = 0;
        }
    }
    w->nseg++;
    return SKY_OK;
}

/* Samples x[0..n) (and, for a pair, y[0..n)) into the estimate.  On
 * SKY_ENOMEM (the median's store could not grow) the samples of this call
 * from the failed segment on are not taken; the estimate so far stays valid. */
static int push(sky_welch *w, const double *x, const double *y, size_t n, sky_error *err)
{
    const size_t len = w->p->cfg.nperseg, step = w->p->step, keep = len - step;
    const int pair = w->nq > 1;
    size_t pos = 0;   /* next sample of x not yet in buf (while fill > 0) */
    int rc;
    w->pushed += n;
    /* buf holds the first `fill` samples of the next segment; top it up. */
    while (w->fill > 0) {
        size_t take = len - w->fill;
        if (take > n - pos) take = n - pos;
        memcpy(w->buf + w->fill, x + pos, take * sizeof *x);
        if (pair) memcpy(w->ybuf + w->fill, y + pos, take * sizeof *y);
        w->fill += take;
        pos += take;
        if (w->fill < len) return SKY_OK;
        if ((rc = segment(w, w->buf, pair ? w->ybuf : NULL, err))) return rc;
        w->fill = keep;
        if (keep == 0) break;
        if (pos >= keep) {          /* the kept samples are all in x: read x directly */
            pos -= keep;
            w->fill = 0;
            break;
        }
        memmove(w->buf, w->buf + step, keep * sizeof *w->buf);
        if (pair) memmove(w->ybuf, w->ybuf + step, keep * sizeof *w->ybuf);
    }
    /* buf is empty: the next segment starts at x + pos. */
    while (n - pos >= len) {
        if ((rc = segment(w, x + pos, pair ? y + pos : NULL, err))) return rc;
        pos += step;
    }
    w->fill = n - pos;
    memcpy(w->buf, x + pos, w->fill * sizeof *x);
    if (pair) memcpy(w->ybuf, y + pos, w->fill * sizeof *y);
    return SKY_OK;
}

int sky_welch_push(sky_welch *w, const double *x, size_t n, sky_error *err)
{
    if (!w) return sky_fail(err, SKY_EINVAL, "no Welch estimator");
    if (n == 0) return SKY_OK;
    if (!x) return sky_fail(err, SKY_EINVAL, "no samples (NULL) for %zu samples", n);
    return push(w, x, NULL, n, err);
}

void sky_welch_restart(sky_welch *w)
{
    if (!w) return;
    w->fill = 0;
    break_sequence(w);
}

/* Quantity q of the estimate into out[nfreq]; nseg >= 1. */
static void result_row(const sky_welch *w, size_t q, double *out)
{
    size_t nf = w->p->nfreq;
    finish(w->p, w->nseg, w->acc ? w->acc + q * nf : NULL, w->acc ? w->blk + q * nf : NULL, w->inblk,
           w->store ? w->store + q * nf : NULL, w->nq * nf, w->scratch, out);
}

/* A PSD bin that is not finite: the samples' squares (|X|² of a segment)
 * left a double's range.  The input is finite (the readers check), so this
 * is an input too large to estimate, not a computing failure. */
static int check_finite(const double *v, size_t nf, const char *what, sky_error *err)
{
    for (size_t k = 0; k < nf; k++)
        if (!isfinite(v[k]))
            return sky_fail(err, SKY_ERANGE,
                            "the %s overflows a double at frequency bin %zu: the samples are too large (a "
                            "segment's |FFT|^2 leaves the range of a double); rescale the data (e.g. mm to km)",
                            what, k);
    return SKY_OK;
}

static int need_segment(const sky_welch *w, sky_error *err)
{
    if (w->nseg > 0) return SKY_OK;
    return sky_fail(err, SKY_EINVAL, "need at least %zu samples for one segment (got %zu)", w->p->cfg.nperseg,
                    w->pushed);
}

int sky_welch_result(const sky_welch *w, double *psd, sky_error *err)
{
    if (!w) return sky_fail(err, SKY_EINVAL, "no Welch estimator");
    if (!psd) return sky_fail(err, SKY_EINVAL, "no array for the PSD");
    int rc = need_segment(w, err);
    if (rc) return rc;
    result_row(w, 0, psd);
    return check_finite(psd, w->p->nfreq, "PSD", err);
}

/* ------------------------------------------------------------------ pairs */

int sky_welch_pair_create(const sky_welch_plan *p, sky_welch_pair **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the cross-spectral estimator");
    *out = NULL;
    if (!p) return sky_fail(err, SKY_EINVAL, "no Welch plan");
    sky_welch_pair *w = sky_calloc(1, sizeof *w);
    if (!w) return sky_fail(err, SKY_ENOMEM, "out of memory for a cross-spectral estimator");
    if (estimator_init(&w->core, p, 4)) {
        sky_welch_pair_destroy(w);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a cross-spectral estimator of %zu points",
                        p->cfg.nperseg);
    }
    *out = w;
    return SKY_OK;
}

void sky_welch_pair_destroy(sky_welch_pair *w)
{
    if (!w) return;
    estimator_free(&w->core);
    sky_free(w);
}

int sky_welch_pair_push(sky_welch_pair *w, const double *x, const double *y, size_t n, sky_error *err)
{
    if (!w) return sky_fail(err, SKY_EINVAL, "no cross-spectral estimator");
    if (n == 0) return SKY_OK;
    if (!x || !y) return sky_fail(err, SKY_EINVAL, "no %s samples (NULL) for %zu samples", x ? "y" : "x", n);
    return push(&w->core, x, y, n, err);
}

void sky_welch_pair_restart(sky_welch_pair *w)
{
    if (w) sky_welch_restart(&w->core);
}

size_t sky_welch_pair_segments(const sky_welch_pair *w) { return w ? w->core.nseg : 0; }

int sky_welch_pair_result(const sky_welch_pair *w, double *pxx, double *pyy, double complex *pxy,
                          sky_error *err)
{
    if (!w) return sky_fail(err, SKY_EINVAL, "no cross-spectral estimator");
    if (!pxx || !pyy || !pxy) return sky_fail(err, SKY_EINVAL, "no array for the %s", !pxx ? "Pxx" : !pyy ? "Pyy" : "Pxy");
    const sky_welch *c = &w->core;
    int rc = need_segment(c, err);
    if (rc) return rc;
    size_t nf = c->p->nfreq;
    double *ri = sky_malloc(2 * nf * sizeof *ri);
    if (!ri) return sky_fail(err, SKY_ENOMEM, "out of memory for a cross spectrum of %zu frequencies", nf);
    result_row(c, 0, pxx);
    result_row(c, 1, pyy);
    result_row(c, 2, ri);
    result_row(c, 3, ri + nf);
    for (size_t k = 0; k < nf; k++) pxy[k] = CMPLX(ri[k], ri[nf + k]);
    rc = check_finite(pxx, nf, "PSD of x", err);
    if (!rc) rc = check_finite(pyy, nf, "PSD of y", err);
    if (!rc) rc = check_finite(ri, 2 * nf, "cross spectrum", err);
    for (int q = 0; q < 2 && !rc; q++) {   /* no power at all: coherence and H are 0/0 */
        const double *v = q ? pyy : pxx;
        size_t k = 0;
        while (k < nf && v[k] == 0) k++;
        if (k == nf)
            rc = sky_fail(err, SKY_EDOMAIN, "the PSD of %c is 0 at every frequency (a constant signal, or samples "
                          "so small that their squares underflow, below about 1e-154): coherence and transfer "
                          "function are undefined; rescale the data (e.g. m to mm)", q ? 'y' : 'x');
    }
    sky_free(ri);
    return rc;
}

void sky_welch_coherence(const double *pxx, const double *pyy, const double complex *pxy, size_t nf,
                         double *coh)
{
    for (size_t k = 0; k < nf; k++) {
        double re = creal(pxy[k]), im = cimag(pxy[k]);
        coh[k] = (re * re + im * im) / pxx[k] / pyy[k];
        if (!isfinite(coh[k]) && pxx[k] > 0 && pyy[k] > 0) {   /* |Pxy|² overflowed: the same, scaled */
            double m = hypot(re, im);
            coh[k] = (m / pxx[k]) * (m / pyy[k]);
        }
    }
}

void sky_tfestimate(const double *pxx, const double *pyy, const double complex *pxy, size_t nf,
                    double complex *h1, double complex *h2)
{
    for (size_t k = 0; k < nf; k++) {
        if (h1) h1[k] = CMPLX(creal(pxy[k]) / pxx[k], cimag(pxy[k]) / pxx[k]);
        if (h2) h2[k] = creal(pxy[k]) == 0.0 && cimag(pxy[k]) == 0.0 ? CMPLX(NAN, NAN) : pyy[k] / conj(pxy[k]);
    }
}

/* ------------------------------------------------------ one call, threaded */

#define MAX_THREADS 64

/* Threads for the one-call path: SKYTRAIN_THREADS if set (1 = no threads),
 * else the processors online; never more than blocks or MAX_THREADS. */
static size_t thread_count(size_t nblocks)
{
    long t = 1;
    const char *env = getenv("SKYTRAIN_THREADS");
    if (env && *env) {
        char *end;
        long v = strtol(env, &end, 10);
        t = (*end == '\0' && v >= 1) ? v : 1;
    } else {
#if defined(_SC_NPROCESSORS_ONLN)
        t = sysconf(_SC_NPROCESSORS_ONLN);
#endif
        if (t < 1) t = 1;
    }
    if (t > MAX_THREADS) t = MAX_THREADS;
    if ((size_t)t > nblocks) t = (long)nblocks;
    return (size_t)t;
}

#ifndef __STDC_NO_THREADS__
/* Work shared by the threads of one call.  Blocks of segments are handed
 * out in order (next_block).  Mean: a thread sums its block into ring slot
 * j mod nslot; whoever completes the block that is next in line (next_add)
 * adds it and every later block already waiting into acc, so acc is summed
 * in block order whichever thread did which block, and a slow thread holds
 * up the others only when the ring is full.  Median: a thread writes its
 * segments' rows of store; when all are written, the frequency tiles are
 * handed out the same way, each median computed by one thread. */
typedef struct shared_work {
    const sky_welch_plan *p;
    const double *x;
    size_t nseg, bseg, nblocks, ntiles;
    double *acc;            /* mean: nfreq */
    double *slots;          /* mean: nslot × nfreq block sums */
    unsigned char *ready;   /* mean: nslot flags */
    size_t nslot;
    double *store;          /* median: nseg × nfreq */
    double *psd;            /* median: written tile by tile */
    mtx_t lock;
    cnd_t turn;
    size_t next_block, next_add, blocks_done, next_tile;
} shared_work;

typedef struct worker {
    shared_work *sh;
    workspace ws;
    double *scratch;        /* median: TILE × nseg */
    thrd_t thread;
    int started;
} worker;

static int work(void *arg)
{
    worker *wk = arg;
    shared_work *sh = wk->sh;
    const sky_welch_plan *p = sh->p;
    size_t nf = p->nfreq;
    int mean = p->cfg.average == SKY_AVG_MEAN;
    mtx_lock(&sh->lock);
    for (;;) {
        size_t j = sh->next_block;
        if (j >= sh->nblocks) break;
        if (mean && j >= sh->next_add + sh->nslot) {   /* ring full: wait for the adder */
            cnd_wait(&sh->turn, &sh->lock);
            continue;
        }
        sh->next_block++;
        mtx_unlock(&sh->lock);
        size_t s0 = j * sh->bseg, s1 = s0 + sh->bseg < sh->nseg ? s0 + sh->bseg : sh->nseg;
        wk->ws.half_ok = 0;   /* this thread's last block was another one */
        for (size_t s = s0; s < s1; s++) {
            const double *seg = sh->x + s * p->step;
            if (mean) periodogram(p, &wk->ws, seg, wk->ws.blk, s > s0);
            else periodogram(p, &wk->ws, seg, sh->store + s * nf, 0);
        }
        if (mean) memcpy(sh->slots + (j % sh->nslot) * nf, wk->ws.blk, nf * sizeof *wk->ws.blk);
        mtx_lock(&sh->lock);
        sh->blocks_done++;
        if (mean) {
            sh->ready[j % sh->nslot] = 1;
            while (sh->next_add < sh->nblocks && sh->ready[sh->next_add % sh->nslot]) {
                size_t q = sh->next_add % sh->nslot;
                add_into(sh->acc, sh->slots + q * nf, nf);
                sh->ready[q] = 0;
                sh->next_add++;
            }
        }
        cnd_broadcast(&sh->turn);
    }
    if (!mean) {
        while (sh->blocks_done < sh->nblocks) cnd_wait(&sh->turn, &sh->lock);
        while (sh->next_tile < sh->ntiles) {
            size_t t = sh->next_tile++;
            mtx_unlock(&sh->lock);
            median_tile(p, sh->nseg, sh->store, nf, wk->scratch, t * TILE, sh->psd);
            mtx_lock(&sh->lock);
        }
    }
    mtx_unlock(&sh->lock);
    return 0;
}

/* All of x through nt threads (the caller's thread is one of them).  Returns
 * SKY_OK, or -1 when the resources for threads are missing (the caller then
 * runs the serial path, which gives the same bits). */
static int estimate_threaded(const sky_welch_plan *p, const double *x, size_t nseg, size_t nt, double *psd)
{
    size_t nf = p->nfreq;
    int mean = p->cfg.average == SKY_AVG_MEAN;
    shared_work sh;
    memset(&sh, 0, sizeof sh);
    sh.p = p;
    sh.x = x;
    sh.nseg = nseg;
    sh.bseg = block_segments(p);
    sh.nblocks = (nseg + sh.bseg - 1) / sh.bseg;
    sh.ntiles = (nf + TILE - 1) / TILE;
    sh.psd = psd;
    worker wk[MAX_THREADS];
    memset(wk, 0, sizeof wk);
    int ok = 1;
    if (mean) {
        sh.nslot = 2 * nt + 2;
        sh.acc = sky_calloc(nf, sizeof *sh.acc);
        sh.slots = sky_malloc(sh.nslot * nf * sizeof *sh.slots);
        sh.ready = sky_calloc(sh.nslot, 1);
        ok = sh.acc && sh.slots && sh.ready;
    } else if (nseg <= SIZE_MAX / sizeof(double) / nf / TILE) {
        sh.store = sky_malloc(nseg * nf * sizeof *sh.store);
        ok = sh.store != NULL;
    } else {
        ok = 0;
    }
    for (size_t t = 0; ok && t < nt; t++) {
        wk[t].sh = &sh;
        ok = workspace_alloc(p, &wk[t].ws) == 0;
        if (ok && !mean) ok = (wk[t].scratch = sky_malloc(TILE * nseg * sizeof *wk[t].scratch)) != NULL;
    }
    int have_lock = 0, have_cnd = 0;
    if (ok) ok = have_lock = mtx_init(&sh.lock, mtx_plain) == thrd_success;
    if (ok) ok = have_cnd = cnd_init(&sh.turn) == thrd_success;
    if (ok) {
        /* a thread that cannot be started leaves its share to the others */
        for (size_t t = 1; t < nt; t++) wk[t].started = !sky_fault_hit() && thrd_create(&wk[t].thread, work, &wk[t]) == thrd_success;
        work(&wk[0]);
        for (size_t t = 1; t < nt; t++)
            if (wk[t].started) thrd_join(wk[t].thread, NULL);
        if (mean) finish(p, nseg, sh.acc, NULL, 0, NULL, 0, NULL, psd);
    }
    if (have_cnd) cnd_destroy(&sh.turn);
    if (have_lock) mtx_destroy(&sh.lock);
    for (size_t t = 0; t < nt; t++) {
        workspace_free(&wk[t].ws);
        sky_free(wk[t].scratch);
    }
    sky_free(sh.acc);
    sky_free(sh.slots);
    sky_free(sh.ready);
    sky_free(sh.store);
    return ok ? SKY_OK : -1;
}
#endif

int sky_welch_estimate(const sky_welch_config *cfg, const double *x, size_t n, double *psd,
                       sky_error *err)
{
    sky_welch_plan *p;
    sky_welch *w = NULL;
    int rc = sky_welch_plan_create(cfg, &p, err);
    if (rc) return rc;
    if (n < cfg->nperseg) {
        sky_welch_plan_destroy(p);
        return sky_fail(err, SKY_EINVAL, "need at least %zu samples for one segment (got %zu)",
                        cfg->nperseg, n);
    }
    if (!x || !psd) {
        sky_welch_plan_destroy(p);
        return sky_fail(err, SKY_EINVAL, "no %s array", x ? "PSD" : "sample");
    }
#ifndef __STDC_NO_THREADS__
    size_t nseg = (n - cfg->noverlap) / p->step, bseg = block_segments(p);
    size_t nt = thread_count((nseg + bseg - 1) / bseg);
    if (nt > 1 && estimate_threaded(p, x, nseg, nt, psd) == SKY_OK) {
        rc = check_finite(psd, p->nfreq, "PSD", err);
        sky_welch_plan_destroy(p);
        return rc;
    }
#endif
    if ((rc = sky_welch_create(p, &w, err)) == SKY_OK && (rc = sky_welch_push(w, x, n, err)) == SKY_OK)
        rc = sky_welch_result(w, psd, err);
    sky_welch_destroy(w);
    sky_welch_plan_destroy(p);
    return rc;
}

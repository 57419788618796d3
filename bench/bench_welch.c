/* skytrain Welch benchmark: sky_welch_estimate on 2^24 samples of seeded
 * noise, nperseg 4096, scipy's defaults otherwise (hann, 50 % overlap,
 * constant detrend, mean), beside scipy.signal.welch on the same samples,
 * timed in the same run (/usr/bin/python3; skipped with a note if it or
 * scipy is missing).  Medians of REPS runs after one warm-up; plan (setup)
 * time reported apart.  sky_welch_estimate uses the processors online (or
 * SKYTRAIN_THREADS); it is also timed with one thread, and the streaming
 * push path (always one thread) beside it.
 * Then the cross-spectral estimator (sky_welch_pair, coherence, H1/H2: what
 * skytrain csd and tfestimate compute) beside scipy.signal.csd.
 *   build/bench/bench_welch [--quick]      (--quick: 2^20 samples, 3 runs)
 */
#define _POSIX_C_SOURCE 200809L
#include <complex.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <fftw3.h>
#include "skytrain.h"
#include "bench.h"
#include "skytrain/welch.h"

#define PYTHON "/usr/bin/python3"

/* CPU seconds of this process (all its threads). */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}


static uint64_t rng_state = 20240601;
static double rng_normal(void)   /* SplitMix64 + Box–Muller */
{
    double u[2];
    for (int i = 0; i < 2; i++) {
        uint64_t z = (rng_state += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        z ^= z >> 31;
        u[i] = ((double)(z >> 11) + 0.5) * 0x1.0p-53;
    }
    return sqrt(-2.0 * log(u[0])) * cos(6.283185307179586 * u[1]);
}

/* scipy.signal.welch on the samples in xpath: prints "median_s min_s max_s"
 * for REPS timed runs (after one warm-up) and writes the PSD to psdpath. */
static int run_scipy(const char *xpath, const char *psdpath, const sky_welch_config *c, int reps,
                     double t[4])
{
    if (access(PYTHON, X_OK) != 0) {
        printf("baseline: %s not found — scipy baseline skipped\n", PYTHON);
        return -1;
    }
    char cmd[2048];
    snprintf(cmd, sizeof cmd,
             "%s -c \"\n"
             "import sys, time\n"
             "try:\n"
             "    import numpy as np, scipy.signal as ss\n"
             "except ImportError as e:\n"
             "    print('missing', e); sys.exit(0)\n"
             "x = np.fromfile('%s', dtype=np.float64)\n"
             "kw = dict(fs=%.17g, window='%s', nperseg=%zu, noverlap=%zu, detrend='%s', average='%s')\n"
             "f, p = ss.welch(x, **kw)\n"
             "ts, cs = [], []\n"
             "for i in range(%d):\n"
             "    t0 = time.perf_counter(); c0 = time.process_time(); f, p = ss.welch(x, **kw)\n"
             "    ts.append(time.perf_counter() - t0); cs.append(time.process_time() - c0)\n"
             "p.astype(np.float64).tofile('%s')\n"
             "ts.sort(); cs.sort()\n"
             "print('ok', ts[len(ts) // 2], ts[0], ts[-1], np.__version__, __import__('scipy').__version__, cs[len(cs) // 2])\n"
             "\" 2>&1",
             PYTHON, xpath, c->fs, sky_window_name(c->window), c->nperseg, c->noverlap,
             sky_detrend_name(c->detrend), sky_average_name(c->average), reps, psdpath);
    FILE *p = popen(cmd, "r");
    if (!p) {
        printf("baseline: cannot run %s — scipy baseline skipped\n", PYTHON);
        return -1;
    }
    char line[512] = "";
    char *got = fgets(line, sizeof line, p);
    pclose(p);
    char npv[32] = "?", spv[32] = "?";
    if (!got || sscanf(line, "ok %lf %lf %lf %31s %31s %lf", &t[0], &t[1], &t[2], npv, spv, &t[3]) != 6) {
        line[strcspn(line, "\n")] = '\0';
        printf("baseline: numpy/scipy not usable (%s) — scipy baseline skipped\n", line);
        return -1;
    }
    printf("baseline: scipy %s, numpy %s (%s)\n", spv, npv, PYTHON);
    return 0;
}

/* scipy.signal.csd(x, y) on the samples in xpath, ypath, and what a
 * transfer-function estimate needs from scipy (csd + welch of x and of y,
 * scipy having no tfestimate): t[0] csd median, t[1] csd + 2 welch median;
 * the csd's real and imaginary parts to pxypath. */
static int run_scipy_csd(const char *xpath, const char *ypath, const char *pxypath, const sky_welch_config *c,
                         int reps, double t[3])
{
    if (access(PYTHON, X_OK) != 0) return -1;
    char cmd[3072];
    snprintf(cmd, sizeof cmd,
             "%s -c \"\n"
             "import sys, time\n"
             "try:\n"
             "    import numpy as np, scipy.signal as ss\n"
             "except ImportError as e:\n"
             "    print('missing', e); sys.exit(0)\n"
             "x = np.fromfile('%s', dtype=np.float64); y = np.fromfile('%s', dtype=np.float64)\n"
             "kw = dict(fs=%.17g, window='%s', nperseg=%zu, noverlap=%zu, detrend='%s', average='%s')\n"
             "f, p = ss.csd(x, y, **kw)\n"
             "a, b, ca = [], [], []\n"
             "for i in range(%d):\n"
             "    t0 = time.perf_counter(); c0 = time.process_time(); f, p = ss.csd(x, y, **kw)\n"
             "    t1 = time.perf_counter(); c1 = time.process_time()\n"
             "    ss.welch(x, **kw); ss.welch(y, **kw); t2 = time.perf_counter()\n"
             "    a.append(t1 - t0); b.append(t2 - t0); ca.append(c1 - c0)\n"
             "np.column_stack([p.real, p.imag]).astype(np.float64).tofile('%s')\n"
             "a.sort(); b.sort(); ca.sort()\n"
             "print('ok', a[len(a) // 2], b[len(b) // 2], ca[len(ca) // 2])\n"
             "\" 2>&1",
             PYTHON, xpath, ypath, c->fs, sky_window_name(c->window), c->nperseg, c->noverlap,
             sky_detrend_name(c->detrend), sky_average_name(c->average), reps, pxypath);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    char line[512] = "";
    char *got = fgets(line, sizeof line, p);
    pclose(p);
    return got && sscanf(line, "ok %lf %lf %lf", &t[0], &t[1], &t[2]) == 3 ? 0 : -1;
}

/* Write n doubles to a fresh temporary file (path into tmpl); 0 or -1. */
static int write_temp(char *tmpl, const double *v, size_t n)
{
    int fd = mkstemp(tmpl);
    if (fd < 0) return -1;
    FILE *f = fdopen(fd, "wb");
    size_t wrote = fwrite(v, sizeof *v, n, f);
    fclose(f);
    return wrote == n ? 0 : -1;
}

/* The cross-spectral estimator: sky_welch_pair over x, y in 64 Ki chunks,
 * then the coherence and H1, H2 (what skytrain csd / tfestimate compute),
 * beside scipy.signal.csd (and csd + 2 welch for a transfer function). */
static void bench_pair(const sky_welch_config *cfg, const double *x, size_t N, int reps)
{
    size_t nf = cfg->nperseg / 2 + 1;
    double *y = malloc(N * sizeof *y), *pxx = malloc(nf * sizeof *pxx), *pyy = malloc(nf * sizeof *pyy);
    double *coh = malloc(nf * sizeof *coh), *ri = malloc(2 * nf * sizeof *ri);
    double complex *pxy = malloc(nf * sizeof *pxy), *h1 = malloc(nf * sizeof *h1), *h2 = malloc(nf * sizeof *h2);
    if (!y || !pxx || !pyy || !coh || !ri || !pxy || !h1 || !h2) { printf("bench_pair: out of memory\n"); return; }
    y[0] = x[0];
    for (size_t i = 1; i < N; i++) y[i] = 0.5 * x[i] + 0.3 * x[i - 1];   /* a known FIR */
    double t_csd[16], t_tf[16], c_csd[16];
    sky_welch_plan *plan;
    sky_welch_plan_create(cfg, &plan, NULL);
    for (int k = 0; k < reps; k++) {
        sky_welch_pair *w;
        sky_welch_pair_create(plan, &w, NULL);
        double t0 = bench_now(), c0 = cpu_now();
        for (size_t pos = 0; pos < N; pos += 65536)
            sky_welch_pair_push(w, x + pos, y + pos, N - pos < 65536 ? N - pos : 65536, NULL);
        sky_welch_pair_result(w, pxx, pyy, pxy, NULL);
        sky_welch_coherence(pxx, pyy, pxy, nf, coh);
        double t1 = bench_now();
        c_csd[k] = cpu_now() - c0;
        sky_tfestimate(pxx, pyy, pxy, nf, h1, h2);
        t_csd[k] = t1 - t0;
        t_tf[k] = bench_now() - t0;
        sky_welch_pair_destroy(w);
    }
    sky_welch_plan_destroy(plan);
    double csd_s = bench_median(t_csd, reps), tf_s = bench_median(t_tf, reps);
    double t_py[3];
    int have = -1;
    char xp[] = "/tmp/skytrain-bench-csdx-XXXXXX", yp[] = "/tmp/skytrain-bench-csdy-XXXXXX";
    char pp[64] = "";
    if (write_temp(xp, x, N) == 0 && write_temp(yp, y, N) == 0) {
        snprintf(pp, sizeof pp, "%s.pxy", xp);
        have = run_scipy_csd(xp, yp, pp, cfg, reps, t_py);
    }
    unlink(xp);
    unlink(yp);
    double agree = NAN;
    if (have == 0) {
        FILE *f = fopen(pp, "rb");
        if (f && fread(ri, sizeof *ri, 2 * nf, f) == 2 * nf) {
            double peak = 0;
            for (size_t k = 0; k < nf; k++) peak = fmax(peak, sqrt(pxx[k] * pyy[k]));
            agree = 0;
            for (size_t k = 0; k < nf; k++)
                agree = fmax(agree, cabs(pxy[k] - CMPLX(ri[2 * k], ri[2 * k + 1])) / sqrt(pxx[k] * pyy[k]));
        }
        if (f) fclose(f);
        unlink(pp);
    }
    printf("\nCross spectra, the same %zu samples and y = 0.5 x[i] + 0.3 x[i-1]; median of %d runs, 1 thread\n", N,
           reps);
    printf("%-40s %12s %14s %10s\n", "", "time [s]", "samples/s", "vs scipy");
    if (have == 0) {
        printf("%-40s %12.4f %14.4g %9.1fx\n", "skytrain csd (pair push + coherence)", csd_s, (double)N / csd_s,
               t_py[0] / csd_s);
        printf("%-40s %12.4f %14.4g %9.1fx\n", "skytrain tfestimate (+ H1, H2)", tf_s, (double)N / tf_s,
               t_py[1] / tf_s);
        printf("%-40s %12.4f %14.4g\n", "scipy.signal.csd", t_py[0], (double)N / t_py[0]);
        printf("%-40s %12.4f %14.4g\n", "scipy csd + welch(x) + welch(y)", t_py[1], (double)N / t_py[1]);
        printf("max |Pxy - scipy| / sqrt(Pxx Pyy) over the bins: %.2g\n", agree);
        printf("CPU time of the csd, one core each: skytrain %.4f s, scipy %.4f s: ratio %.1fx\n",
               bench_median(c_csd, reps), t_py[2], t_py[2] / bench_median(c_csd, reps));
    } else {
        printf("%-40s %12.4f %14.4g\n", "skytrain csd (pair push + coherence)", csd_s, (double)N / csd_s);
        printf("%-40s %12.4f %14.4g\n", "skytrain tfestimate (+ H1, H2)", tf_s, (double)N / tf_s);
        printf("scipy baseline skipped\n");
    }
    free(y); free(pxx); free(pyy); free(coh); free(ri); free(pxy); free(h1); free(h2);
}

/* The transforms alone: one r2c plan of nperseg points (ESTIMATE, as the
 * library plans, or MEASURE), executed on a cache-resident array; the
 * median time per transform over reps runs of 2000 [s]. */
static double fft_alone(size_t n, unsigned flags, int reps)
{
    double *in = fftw_malloc(n * sizeof *in), t[16];
    fftw_complex *out = fftw_malloc((n / 2 + 1) * sizeof *out);
    fftw_plan p = fftw_plan_dft_r2c_1d((int)n, in, out, flags);   /* MEASURE overwrites in: fill after */
    for (size_t i = 0; i < n; i++) in[i] = rng_normal();
    for (int k = 0; k < reps; k++) {
        double t0 = bench_now();
        for (int q = 0; q < 2000; q++) fftw_execute(p);
        t[k] = (bench_now() - t0) / 2000;
    }
    fftw_destroy_plan(p);
    fftw_free(in);
    fftw_free(out);
    return bench_median(t, reps);
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    const int REPS = quick ? 3 : 5;
    const size_t N = quick ? (size_t)1 << 20 : (size_t)1 << 24;

    sky_welch_config cfg = sky_welch_default();
    cfg.nperseg = 4096;
    cfg.noverlap = cfg.nperseg / 2;
    size_t nf = cfg.nperseg / 2 + 1;
    size_t nseg = (N - cfg.noverlap) / (cfg.nperseg - cfg.noverlap);

    double *x = malloc(N * sizeof *x), *psd = malloc(nf * sizeof *psd), *ref = malloc(nf * sizeof *ref);
    if (!x || !psd || !ref) { fprintf(stderr, "bench_welch: out of memory\n"); return 1; }
    for (size_t i = 0; i < N; i++) x[i] = rng_normal();

    /* setup: plan create + destroy (FFTW_ESTIMATE plan, window, Σw²) */
    double t_plan[16], t_est[16], t_push[16];
    sky_error err;
    for (int k = 0; k < REPS; k++) {
        const int M = 200;
        double t0 = bench_now();
        for (int q = 0; q < M; q++) {
            sky_welch_plan *p;
            if (sky_welch_plan_create(&cfg, &p, &err)) { fprintf(stderr, "bench_welch: %s\n", err.msg); return 1; }
            sky_welch_plan_destroy(p);
        }
        t_plan[k] = (bench_now() - t0) / M;
    }
    /* one call (plan + push + result) */
    if (sky_welch_estimate(&cfg, x, N, psd, &err)) { fprintf(stderr, "bench_welch: %s\n", err.msg); return 1; }
    for (int k = 0; k < REPS; k++) {
        double t0 = bench_now();
        sky_welch_estimate(&cfg, x, N, psd, NULL);
        t_est[k] = bench_now() - t0;
    }
    /* the same, one thread (the threads' speed-up) */
    const char *saved = getenv("SKYTRAIN_THREADS");
    char keep[32] = "";
    if (saved) snprintf(keep, sizeof keep, "%s", saved);
    long nthreads = saved ? strtol(saved, NULL, 10) : sysconf(_SC_NPROCESSORS_ONLN);
    if (nthreads < 1) nthreads = 1;
    setenv("SKYTRAIN_THREADS", "1", 1);
    double t_est1[16], c_est1[16];
    for (int k = 0; k < REPS; k++) {
        double t0 = bench_now(), c0 = cpu_now();
        sky_welch_estimate(&cfg, x, N, ref, NULL);
        t_est1[k] = bench_now() - t0;
        c_est1[k] = cpu_now() - c0;
    }
    if (saved) setenv("SKYTRAIN_THREADS", keep, 1);
    else unsetenv("SKYTRAIN_THREADS");
    int same1 = memcmp(ref, psd, nf * sizeof *psd) == 0;
    double est1_s = bench_median(t_est1, REPS);

    /* execute only: push in 64 Ki-sample chunks through one estimator per run, plan made once */
    sky_welch_plan *plan;
    sky_welch_plan_create(&cfg, &plan, NULL);
    for (int k = 0; k < REPS; k++) {
        sky_welch *w;
        sky_welch_create(plan, &w, NULL);
        double t0 = bench_now();
        for (size_t pos = 0; pos < N; pos += 65536)
            sky_welch_push(w, x + pos, N - pos < 65536 ? N - pos : 65536, NULL);
        sky_welch_result(w, ref, NULL);
        t_push[k] = bench_now() - t0;
        sky_welch_destroy(w);
    }
    sky_welch_plan_destroy(plan);
    int same = memcmp(ref, psd, nf * sizeof *psd) == 0 && same1;

    double plan_s = bench_median(t_plan, REPS), est_min, est_max, est_s, push_s;
    qsort(t_est, (size_t)REPS, sizeof *t_est, bench_cmp);
    est_min = t_est[0];
    est_max = t_est[REPS - 1];
    est_s = bench_median(t_est, REPS);
    push_s = bench_median(t_push, REPS);

    /* scipy on the same samples */
    double t_py[4] = {0, 0, 0, 0};
    int have_py = -1;
    char xpath[] = "/tmp/skytrain-bench-welch-XXXXXX";
    int fd = mkstemp(xpath);
    char psdpath[64] = "";
    if (fd >= 0) {
        FILE *f = fdopen(fd, "wb");
        size_t wrote = fwrite(x, sizeof *x, N, f);
        fclose(f);
        snprintf(psdpath, sizeof psdpath, "%s.psd", xpath);
        if (wrote == N) have_py = run_scipy(xpath, psdpath, &cfg, REPS, t_py);
        else printf("baseline: cannot write the samples to %s — scipy baseline skipped\n", xpath);
        unlink(xpath);
    } else {
        printf("baseline: cannot create a temporary file — scipy baseline skipped\n");
    }
    double agree = NAN;
    if (have_py == 0) {
        FILE *f = fopen(psdpath, "rb");
        if (f && fread(ref, sizeof *ref, nf, f) == nf) {
            double peak = 0, d = 0;
            for (size_t k = 0; k < nf; k++) peak = fmax(peak, ref[k]);
            agree = 0;
            for (size_t k = 0; k < nf; k++) {
                d = fabs(psd[k] - ref[k]);
                if (ref[k] >= 1e-10 * peak) agree = fmax(agree, d / ref[k]);
            }
        }
        if (f) fclose(f);
        unlink(psdpath);
    }

    printf("\nWelch PSD: %zu samples, nperseg %zu, noverlap %zu (%zu segments), %s, detrend %s, %s;"
           " median of %d runs\n", N, cfg.nperseg, cfg.noverlap, nseg, sky_window_name(cfg.window),
           sky_detrend_name(cfg.detrend), sky_average_name(cfg.average), REPS);
    printf("%-40s %12s %12s %14s\n", "", "time [s]", "min..max", "samples/s");
    printf("%-40s %12.3e %12s %14s\n", "skytrain plan (setup, create+destroy)", plan_s, "", "");
    char label[64];
    snprintf(label, sizeof label, "skytrain sky_welch_estimate, %ld thread%s", nthreads, nthreads > 1 ? "s" : "");
    printf("%-40s %12.4f %5.3f..%5.3f %14.4g\n", label, est_s, est_min, est_max, (double)N / est_s);
    printf("%-40s %12.4f %12s %14.4g\n", "skytrain sky_welch_estimate, 1 thread", est1_s, "", (double)N / est1_s);
    printf("%-40s %12.4f %12s %14.4g\n", "skytrain push (64 Ki chunks), 1 thread", push_s, "",
           (double)N / push_s);
    if (have_py == 0) {
        printf("%-40s %12.4f %5.3f..%5.3f %14.4g\n", "scipy.signal.welch", t_py[0], t_py[1], t_py[2],
               (double)N / t_py[0]);
        printf("\nratio scipy time / sky_welch_estimate time: %.1fx (%ld thread%s), %.1fx (1 thread)\n",
               t_py[0] / est_s, nthreads, nthreads > 1 ? "s" : "", t_py[0] / est1_s);
        printf("max relative difference to scipy (bins >= 1e-10 of the peak): %.2g\n", agree);
        /* CPU time is what a shared machine does not disturb much: one core each */
        printf("CPU time, one core each: skytrain %.4f s, scipy %.4f s: ratio %.1fx\n", bench_median(c_est1, REPS),
               t_py[3], t_py[3] / bench_median(c_est1, REPS));
    }
    printf("one call (threads), one call (1 thread) and chunked push agree bit for bit: %s\n", same ? "yes" : "NO");
    /* what any code on these transforms can reach: the transforms and nothing else */
    double f_est = fft_alone(cfg.nperseg, FFTW_ESTIMATE, REPS), f_meas = fft_alone(cfg.nperseg, FFTW_MEASURE, REPS);
    printf("the transforms alone (%zu-point r2c, cache-resident): %.3g us (FFTW_ESTIMATE), %.3g us (FFTW_MEASURE);"
           " %zu of them: %.4f s on one core, %.4f s on %ld\n", cfg.nperseg, 1e6 * f_est, 1e6 * f_meas, nseg,
           (double)nseg * f_meas, (double)nseg * f_meas / (double)nthreads, nthreads);
    if (have_py == 0)
        printf("bound for Welch on these transforms: scipy time / (transforms alone, MEASURE, %ld core%s) = %.1fx\n",
               nthreads, nthreads > 1 ? "s" : "", t_py[0] / ((double)nseg * f_meas / (double)nthreads));
    bench_pair(&cfg, x, N, REPS);
    free(x);
    free(psd);
    free(ref);
    return same ? 0 : 1;
}

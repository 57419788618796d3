/* Welch PSD: scipy.signal.welch references (tests/oracle/gen_welch.py ->
 * tests/data/welch_ref.txt), analytic identities, streaming determinism,
 * every invalid configuration. */
#include "testutil.h"
#include <threads.h>
#include "skytrain/welch.h"
#include "../src/internal.h"   /* sky_fault_arm: the allocation-failure sweep of the pair */

/* Tolerance against scipy.  Both sides compute the same sums in a different
 * order (FFTW vs pocketfft, our detrend vs lstsq, our averaging vs numpy's):
 * each FFT coefficient carries a rounding error of about log2(N)·ε relative
 * to the LARGEST coefficient of its segment (the error of a fast transform
 * is bounded in the 2-norm), i.e. ≲ 12·ε ≈ 3e-15 for N ≤ 4096; squaring
 * doubles it, the segment average adds ≤ nseg·ε (naive sum of ≤ 3000
 * positive terms: ≤ 7e-13).  1e-10 relative leaves a factor > 100 over the
 * worst of these.  Bins many decades below the spectrum's peak inherit the
 * FFT's error relative to the largest coefficient, so they are compared with
 * an absolute floor of 1e-10 × max(PSD).  The same holds for detrending: a
 * segment's residual is known only to ~ε × |trend| per sample, so for the
 * trend_sine cases (trend 250..5250 on noise of 0.01) the small bins differ
 * from a long-double detrend by ~3e-9 relative in scipy and in skytrain
 * alike — inside the floor, as the floor is relative to the peak. */
#define RTOL_SCIPY 1e-10
#define AFLOOR_SCIPY 1e-10

/* ------------------------------------------------------------ reference data */
typedef struct ref_signal {
    char name[64];
    size_t n;
    double *x;
} ref_signal;

typedef struct ref_case {
    char name[128], signal[64];
    sky_welch_config cfg;
    size_t nseg, nfreq;
    double *psd;
} ref_case;

typedef struct ref_data {
    ref_signal sig[16];
    size_t nsig;
    ref_case cs[128];
    size_t ncase;
} ref_data;

static double *read_values(char **p, size_t n)
{
    double *v = malloc((n ? n : 1) * sizeof *v);
    for (size_t i = 0; i < n; i++) {
        char *end;
        v[i] = strtod(*p, &end);
        if (end == *p) fail_msg("reference data: expected %zu numbers, got %zu", n, i);
        *p = end;
    }
    return v;
}

static ref_data *load_ref(void)
{
    ref_data *r = calloc(1, sizeof *r);
    tu_table t = tu_load("welch_ref.txt");
    for (size_t i = 0; i < t.nlines; i++) {
        char *ln = t.line[i];
        int used = 0;
        if (strncmp(ln, "signal ", 7) == 0) {
            ref_signal *s = &r->sig[r->nsig++];
            assert_true(r->nsig <= 16);
            if (sscanf(ln, "signal %63s %zu %n", s->name, &s->n, &used) != 2) fail_msg("bad signal line");
            char *p = ln + used;
            s->x = read_values(&p, s->n);
        } else if (strncmp(ln, "case ", 5) == 0) {
            ref_case *c = &r->cs[r->ncase++];
            assert_true(r->ncase <= 128);
            char win[32], det[32], avg[32];
            c->cfg = sky_welch_default();
            if (sscanf(ln, "case %127s %63s %31s %31s %31s %zu %zu %lf %zu %zu %n", c->name, c->signal,
                       win, det, avg, &c->cfg.nperseg, &c->cfg.noverlap, &c->cfg.fs, &c->nseg,
                       &c->nfreq, &used) != 10)
                fail_msg("bad case line %.60s", ln);
            int wi = sky_window_parse(win), di = sky_detrend_parse(det), ai = sky_average_parse(avg);
            if (wi < 0 || di < 0 || ai < 0) fail_msg("case %s: unknown names %s %s %s", c->name, win, det, avg);
            c->cfg.window = (sky_window)wi;
            c->cfg.detrend = (sky_detrend)di;
            c->cfg.average = (sky_average)ai;
            char *p = ln + used;
            c->psd = read_values(&p, c->nfreq);
        }
    }
    tu_table_free(&t);
    assert_true(r->nsig > 0 && r->ncase > 0);
    return r;
}

static void free_ref(ref_data *r)
{
    for (size_t i = 0; i < r->nsig; i++) free(r->sig[i].x);
    for (size_t i = 0; i < r->ncase; i++) free(r->cs[i].psd);
    free(r);
}

static const ref_signal *find_signal(const ref_data *r, const char *name)
{
    for (size_t i = 0; i < r->nsig; i++)
        if (strcmp(r->sig[i].name, name) == 0) return &r->sig[i];
    fail_msg("signal %s not in reference data", name);
    return NULL;
}

/* Deterministic pseudo-random numbers (SplitMix64) for the C-side tests. */
static uint64_t rng_state;
static uint64_t rng_next(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static double rng_uniform(void) { return (double)(rng_next() >> 11) * 0x1.0p-53; }

/* Push x in chunks of pseudo-random sizes 1..maxchunk, return the PSD. */
static void chunked(const sky_welch_config *cfg, const double *x, size_t n, size_t maxchunk, double *psd)
{
    sky_welch_plan *p;
    sky_welch *w;
    assert_int_equal(sky_welch_plan_create(cfg, &p, NULL), SKY_OK);
    assert_int_equal(sky_welch_create(p, &w, NULL), SKY_OK);
    size_t pos = 0;
    while (pos < n) {
        size_t c = 1 + (size_t)(rng_next() % maxchunk);
        if (c > n - pos) c = n - pos;
        assert_int_equal(sky_welch_push(w, x + pos, c, NULL), SKY_OK);
        pos += c;
    }
    assert_int_equal(sky_welch_result(w, psd, NULL), SKY_OK);
    sky_welch_destroy(w);
    sky_welch_plan_destroy(p);
}

/* ------------------------------------------------------------------- tests */
static void scipy_reference(void **state)
{
    (void)state;
    ref_data *r = load_ref();
    double worst = 0.0, worst_floor = 0.0, worst_main = 0.0, worst_level = 0.0;
    const char *worst_case = "";
    size_t worst_bin = 0;
    rng_state = 42;
    for (size_t i = 0; i < r->ncase; i++) {
        const ref_case *c = &r->cs[i];
        const ref_signal *s = find_signal(r, c->signal);
        sky_welch_plan *p;
        sky_error e;
        assert_int_equal(sky_welch_plan_create(&c->cfg, &p, &e), SKY_OK);
        assert_int_equal(sky_welch_nfreq(p), c->nfreq);
        double *f = malloc(c->nfreq * sizeof *f);
        sky_welch_freqs(p, f);
        for (size_t k = 0; k < c->nfreq; k++)   /* rfftfreq: k · (1/(N/fs)) */
            assert_close(f[k], (double)k * c->cfg.fs / (double)c->cfg.nperseg, 2 * EPS, 0);
        sky_welch *w;
        assert_int_equal(sky_welch_create(p, &w, NULL), SKY_OK);
        assert_int_equal(sky_welch_push(w, s->x, s->n, NULL), SKY_OK);
        assert_int_equal(sky_welch_segments(w), c->nseg);
        double *psd = malloc(c->nfreq * sizeof *psd), *one = malloc(c->nfreq * sizeof *one);
        assert_int_equal(sky_welch_result(w, psd, &e), SKY_OK);
        double peak = 0.0;
        for (size_t k = 0; k < c->nfreq; k++) peak = fmax(peak, c->psd[k]);
        for (size_t k = 0; k < c->nfreq; k++) {
            double ref = c->psd[k], d = fabs(psd[k] - ref);
            if (!(d <= RTOL_SCIPY * fabs(ref) + AFLOOR_SCIPY * peak))
                fail_msg("%s: psd[%zu] = %.17g, scipy %.17g (rel %.3g, peak %.3g)", c->name, k, psd[k],
                         ref, d / fabs(ref), peak);
            /* worst relative error among bins >= 1e-10 of the peak and among
             * bins >= 1e-3 of it; worst error as a fraction of the peak */
            if (fabs(ref) >= AFLOOR_SCIPY * peak && d / fabs(ref) > worst) {
                worst = d / fabs(ref);
                worst_case = c->name;
                worst_bin = k;
                worst_level = ref / peak;
            }
            if (fabs(ref) >= 1e-3 * peak) worst_main = fmax(worst_main, d / fabs(ref));
            worst_floor = fmax(worst_floor, d / peak);
        }
        /* one call and random chunking give the same bits */
        assert_int_equal(sky_welch_estimate(&c->cfg, s->x, s->n, one, NULL), SKY_OK);
        assert_memory_equal(one, psd, c->nfreq * sizeof *psd);
        chunked(&c->cfg, s->x, s->n, 2 * c->cfg.nperseg + 3, one);
        assert_memory_equal(one, psd, c->nfreq * sizeof *psd);
        free(f);
        free(psd);
        free(one);
        sky_welch_destroy(w);
        sky_welch_plan_destroy(p);
    }
    print_message("welch vs scipy, %zu cases: max relative error %.3g over bins >= 1e-3 of the peak; "
                  "%.3g over bins >= 1e-10 of it (%s, bin %zu at %.2g of the peak); max |error|/peak %.3g\n",
                  r->ncase, worst_main, worst, worst_case, worst_bin, worst_level, worst_floor);
    free_ref(r);
}

/* Boxcar, no overlap, no detrend: Σ_k P[k]·df = mean square of the used
 * samples (Parseval; df = fs/N).  Both sides are sums of ~N positive terms
 * per segment plus an average over nseg segments: error ≤ (N + nseg)·ε
 * (naive summation bound; the FFT adds only log2(N)·ε). */
static void parseval(void **state)
{
    (void)state;
    const size_t n = 10000;
    double *x = malloc(n * sizeof *x);
    rng_state = 7;
    for (size_t i = 0; i < n; i++) x[i] = 3.0 + 2.0 * (rng_uniform() - 0.5);
    size_t lens[] = {64, 100, 257, 1024};
    double fss[] = {1.0, 4.0, 0.3};
    for (size_t a = 0; a < 4; a++)
        for (size_t b = 0; b < 3; b++) {
            sky_welch_config cfg = sky_welch_default();
            cfg.nperseg = lens[a];
            cfg.noverlap = 0;
            cfg.window = SKY_WIN_BOXCAR;
            cfg.detrend = SKY_DETREND_NONE;
            cfg.fs = fss[b];
            size_t nf = cfg.nperseg / 2 + 1, nseg = n / cfg.nperseg, used = nseg * cfg.nperseg;
            double *psd = malloc(nf * sizeof *psd);
            assert_int_equal(sky_welch_estimate(&cfg, x, n, psd, NULL), SKY_OK);
            long double ms = 0, tot = 0;
            for (size_t i = 0; i < used; i++) ms += (long double)x[i] * x[i];
            ms /= (long double)used;
            for (size_t k = 0; k < nf; k++) tot += psd[k];
            double df = cfg.fs / (double)cfg.nperseg;
            assert_close((double)(tot * df), (double)ms, (double)(cfg.nperseg + nseg) * EPS, 0);
            free(psd);
        }
    free(x);
}

/* A sine A sin(2π f0 t) with f0 on bin m (f0 = m fs/N), boxcar, no overlap:
 * all of its power A²/2 is in bin m, P[m] = (A²/2)/df.  With the Hann window
 * the power spreads over bins m−1, m, m+1 as 1/6, 2/3, 1/6 (the window's
 * DFT is ¼, ½, ¼ of the rectangular one's); the total is still A²/2.  The
 * other bins hold only rounding: ≤ 1e-24 of the peak.  Tolerance 64·ε:
 * sums of N = 512 terms of one sign (≤ N·ε worst case, ~√N·ε typical; the
 * observed error is a few ε). */
static void sine_power(void **state)
{
    (void)state;
    const size_t N = 512, nseg = 8, n = N * nseg + 100;  /* 100 trailing samples ignored... */
    const double A = 0.003, fs = 4.0;                       /* e.g. 3 mm at 4 samples/m */
    const size_t m = 37;
    const double f0 = (double)m * fs / (double)N, df = fs / (double)N;
    double *x = malloc(n * sizeof *x);
    for (size_t i = 0; i < n; i++) x[i] = A * sin(2 * M_PI * f0 * (double)(i % N) / fs);
    for (size_t i = N * nseg; i < n; i++) x[i] = 1e3;      /* ...so they may hold anything */
    sky_welch_config cfg = sky_welch_default();
    cfg.nperseg = N;
    cfg.noverlap = 0;
    cfg.fs = fs;
    cfg.detrend = SKY_DETREND_NONE;
    double psd[257];
    cfg.window = SKY_WIN_BOXCAR;
    assert_int_equal(sky_welch_estimate(&cfg, x, n, psd, NULL), SKY_OK);
    assert_close(psd[m], A * A / 2 / df, 64 * EPS, 0);
    for (size_t k = 0; k < 257; k++)
        if (k != m) assert_true(psd[k] <= 1e-24 * psd[m]);
    cfg.window = SKY_WIN_HANN;
    for (int avg = 0; avg < 2; avg++) {
        cfg.average = (sky_average)avg;  /* identical segments: median = mean × bias⁻¹ */
        assert_int_equal(sky_welch_estimate(&cfg, x, n, psd, NULL), SKY_OK);
        double bias = avg ? 1.0 + (1.0 / 3 - 1.0 / 2) + (1.0 / 5 - 1.0 / 4) + (1.0 / 7 - 1.0 / 6) : 1.0;
        assert_close(psd[m] * df * bias, 2.0 / 3.0 * A * A / 2, 64 * EPS, 0);
        assert_close(psd[m - 1] * df * bias, 1.0 / 6.0 * A * A / 2, 64 * EPS, 0);
        assert_close(psd[m + 1] * df * bias, 1.0 / 6.0 * A * A / 2, 64 * EPS, 0);
        double tot = 0;
        for (size_t k = 0; k < 257; k++) tot += psd[k];
        assert_close(tot * df * bias, A * A / 2, 64 * EPS, 0);
    }
    free(x);
}

/* Chunked push equals one-shot bit for bit, for every detrend, both
 * averages, overlaps 0..nperseg−1 and chunk sizes from 1 to beyond nperseg. */
static void chunking_bitwise(void **state)
{
    (void)state;
    const size_t n = 5000;
    double *x = malloc(n * sizeof *x);
    rng_state = 99;
    for (size_t i = 0; i < n; i++) x[i] = 1e3 * (double)i + rng_uniform() - 0.5;
    size_t overlaps[] = {0, 1, 50, 64, 96, 127};
    size_t maxchunks[] = {1, 3, 127, 128, 129, 1000, 6000};
    for (int d = 0; d < 3; d++)
        for (int a = 0; a < 2; a++)
            for (size_t o = 0; o < 6; o++) {
                sky_welch_config cfg = sky_welch_default();
                cfg.nperseg = 128;
                cfg.noverlap = overlaps[o];
                cfg.detrend = (sky_detrend)d;
                cfg.average = (sky_average)a;
                double ref[65], got[65];
                assert_int_equal(sky_welch_estimate(&cfg, x, n, ref, NULL), SKY_OK);
                for (size_t c = 0; c < 7; c++) {
                    chunked(&cfg, x, n, maxchunks[c], got);
                    assert_memory_equal(got, ref, sizeof ref);
                }
            }
    free(x);
}

/* With 50 % overlap and nperseg > 512, a multiple of 32, a segment's sum
 * (for its mean) is made of two half sums, the first kept from the segment
 * before.  Pushing each segment as a piece of its own, with a restart
 * before each (so nothing is kept), must give the bits of one continuous
 * push: the kept half sums change nothing. */
static void half_sums_bitwise(void **state)
{
    (void)state;
    const size_t n = 40000;
    double *x = malloc(n * sizeof *x);
    rng_state = 123;
    for (size_t i = 0; i < n; i++) x[i] = 1e3 + (double)i * 1e-2 + rng_uniform();
    size_t lens[] = {1024, 4096};
    for (size_t l = 0; l < 2; l++)
        for (int d = 1; d < 3; d++)
            for (int a = 0; a < 2; a++) {
                sky_welch_config cfg = sky_welch_default();
                cfg.nperseg = lens[l];
                cfg.noverlap = lens[l] / 2;
                cfg.detrend = (sky_detrend)d;
                cfg.average = (sky_average)a;
                size_t nf = cfg.nperseg / 2 + 1, step = cfg.nperseg / 2, nseg = (n - step) / step;
                double *one = malloc(nf * sizeof *one), *sep = malloc(nf * sizeof *sep);
                sky_welch_plan *p;
                sky_welch *w;
                assert_int_equal(sky_welch_estimate(&cfg, x, n, one, NULL), SKY_OK);
                assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
                assert_int_equal(sky_welch_create(p, &w, NULL), SKY_OK);
                for (size_t s = 0; s < nseg; s++) {
                    sky_welch_restart(w);
                    assert_int_equal(sky_welch_push(w, x + s * step, cfg.nperseg, NULL), SKY_OK);
                }
                assert_int_equal(sky_welch_segments(w), nseg);
                assert_int_equal(sky_welch_result(w, sep, NULL), SKY_OK);
                if (memcmp(one, sep, nf * sizeof *one) != 0)
                    fail_msg("nperseg %zu %s %s: kept half sums change the bits", cfg.nperseg,
                             sky_detrend_name(cfg.detrend), sky_average_name(cfg.average));
                sky_welch_destroy(w);
                sky_welch_plan_destroy(p);
                free(one);
                free(sep);
            }
    free(x);
}

/* Several estimators sharing one plan in several threads give the bits of
 * a serial run. */
typedef struct job {
    const sky_welch_plan *p;
    const double *x;
    size_t n;
    double psd[129];
    int rc;
} job;

static int run_job(void *arg)
{
    job *j = arg;
    sky_welch *w;
    j->rc = sky_welch_create(j->p, &w, NULL);
    for (size_t pos = 0; j->rc == SKY_OK && pos < j->n; pos += 1000)
        j->rc = sky_welch_push(w, j->x + pos, j->n - pos < 1000 ? j->n - pos : 1000, NULL);
    if (j->rc == SKY_OK) j->rc = sky_welch_result(w, j->psd, NULL);
    sky_welch_destroy(w);
    return 0;
}

static void threads_share_plan(void **state)
{
    (void)state;
    const size_t n = 200000;
    double *x = malloc(n * sizeof *x);
    rng_state = 5;
    for (size_t i = 0; i < n; i++) x[i] = rng_uniform();
    sky_welch_config cfg = sky_welch_default();
    sky_welch_plan *p;
    assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
    double ref[129];
    assert_int_equal(sky_welch_estimate(&cfg, x, n, ref, NULL), SKY_OK);
    job jobs[4];
    thrd_t th[4];
    for (int i = 0; i < 4; i++) {
        jobs[i] = (job){.p = p, .x = x, .n = n, .rc = -1};
        assert_int_equal(thrd_create(&th[i], run_job, &jobs[i]), thrd_success);
    }
    for (int i = 0; i < 4; i++) {
        thrd_join(th[i], NULL);
        assert_int_equal(jobs[i].rc, SKY_OK);
        assert_memory_equal(jobs[i].psd, ref, sizeof ref);
    }
    sky_welch_plan_destroy(p);
    free(x);
}

/* The one-call path splits the segments over threads (SKYTRAIN_THREADS);
 * for every thread count it equals a chunked serial push bit for bit. */
static void threads_one_call(void **state)
{
    (void)state;
    const size_t n = ((size_t)1 << 19) + 123;
    double *x = malloc(n * sizeof *x);
    rng_state = 17;
    for (size_t i = 0; i < n; i++) x[i] = 5.0 + rng_uniform() + 1e-6 * (double)i;
    struct { size_t nperseg, noverlap; } shapes[] = {{4096, 2048}, {4096, 0}, {1000, 900}, {64, 32}};
    const char *counts[] = {"1", "2", "3", "5", "64"};
    const char *saved = getenv("SKYTRAIN_THREADS");
    char *keep = saved ? strdup(saved) : NULL;
    for (size_t sh = 0; sh < 4; sh++)
        for (int a = 0; a < 2; a++)
            for (int d = 0; d < 3; d++) {
                sky_welch_config cfg = sky_welch_default();
                cfg.nperseg = shapes[sh].nperseg;
                cfg.noverlap = shapes[sh].noverlap;
                cfg.average = (sky_average)a;
                cfg.detrend = (sky_detrend)d;
                size_t nf = cfg.nperseg / 2 + 1;
                double *ref = malloc(nf * sizeof *ref), *got = malloc(nf * sizeof *got);
                chunked(&cfg, x, n, 50000, ref);
                for (int c = 0; c < 5; c++) {
                    setenv("SKYTRAIN_THREADS", counts[c], 1);
                    assert_int_equal(sky_welch_estimate(&cfg, x, n, got, NULL), SKY_OK);
                    if (memcmp(got, ref, nf * sizeof *got) != 0)
                        fail_msg("nperseg %zu noverlap %zu %s %s: %s threads differ from serial push",
                                 cfg.nperseg, cfg.noverlap, sky_average_name(cfg.average),
                                 sky_detrend_name(cfg.detrend), counts[c]);
                }
                free(ref);
                free(got);
            }
    if (keep) { setenv("SKYTRAIN_THREADS", keep, 1); free(keep); }
    else unsetenv("SKYTRAIN_THREADS");
    free(x);
}

/* ------------------------------------------------------- cross spectra */

/* Tolerances against scipy for the pair (tests/oracle/gen_csd.py ->
 * tests/data/csd_ref.txt).  Pxx, Pyy: as RTOL_SCIPY/AFLOOR_SCIPY above.
 * Pxy: each segment's conj(X)·Y carries the FFTs' rounding relative to
 * |X||Y|, and by Cauchy–Schwarz the average of |X||Y| is at most
 * √(Pxx Pyy); so Re and Im are compared within RTOL_SCIPY·√(Pxx Pyy) at the
 * bin, plus AFLOOR_SCIPY times the largest √(Pxx Pyy) (the FFT's error is
 * relative to a segment's largest coefficient, as for the PSD).  Coherence
 * C = |Pxy|²/(Pxx Pyy) then moves by at most ~2√C times the relative error
 * of Pxy plus those of Pxx and Pyy: within RTOL_SCIPY relative plus
 * 4·RTOL_SCIPY·√C absolute.  H1 = Pxy/Pxx and H2 = Pyy/conj(Pxy) inherit the
 * same relative errors: within RTOL_SCIPY·(|H| + √(Pyy/Pxx)) per bin, times
 * 1/C for H2 (dividing by a Pxy of relative error ε/√C). */
typedef struct csd_case {
    char name[160], xs[64], ys[64];
    sky_welch_config cfg;
    size_t npieces, piece[8], nseg, nfreq;
    double *v;   /* 9 rows of nfreq: pxx pyy re im coh h1re h1im h2re h2im */
} csd_case;

static size_t load_csd(ref_data *sig, csd_case *cs, size_t cap)
{
    memset(sig, 0, sizeof *sig);
    tu_table t = tu_load("csd_ref.txt");
    size_t nc = 0;
    for (size_t i = 0; i < t.nlines; i++) {
        char *ln = t.line[i];
        int used = 0;
        if (strncmp(ln, "signal ", 7) == 0) {
            ref_signal *s = &sig->sig[sig->nsig++];
            assert_true(sig->nsig <= 16);
            if (sscanf(ln, "signal %63s %zu %n", s->name, &s->n, &used) != 2) fail_msg("bad signal line");
            char *p = ln + used;
            s->x = read_values(&p, s->n);
        } else if (strncmp(ln, "case ", 5) == 0) {
            assert_true(nc < cap);
            csd_case *c = &cs[nc++];
            char win[32], det[32], avg[32];
            c->cfg = sky_welch_default();
            if (sscanf(ln, "case %159s %63s %63s %31s %31s %31s %zu %zu %lf %zu %n", c->name, c->xs, c->ys, win,
                       det, avg, &c->cfg.nperseg, &c->cfg.noverlap, &c->cfg.fs, &c->npieces, &used) != 10)
                fail_msg("bad case line %.60s", ln);
            assert_true(c->npieces >= 1 && c->npieces <= 8);
            char *p = ln + used;
            double *pl = read_values(&p, c->npieces + 2);
            for (size_t j = 0; j < c->npieces; j++) c->piece[j] = (size_t)pl[j];
            c->nseg = (size_t)pl[c->npieces];
            c->nfreq = (size_t)pl[c->npieces + 1];
            free(pl);
            c->cfg.window = (sky_window)sky_window_parse(win);
            c->cfg.detrend = (sky_detrend)sky_detrend_parse(det);
            c->cfg.average = (sky_average)sky_average_parse(avg);
            assert_true((int)c->cfg.window >= 0 && (int)c->cfg.detrend >= 0 && (int)c->cfg.average >= 0);
            c->v = read_values(&p, 9 * c->nfreq);
        }
    }
    tu_table_free(&t);
    assert_true(nc > 0);
    return nc;
}

/* Push x, y piece by piece (restart between pieces) in chunks of random
 * sizes 1..maxchunk; the single-signal estimator gets x the same way. */
static void pair_run(const csd_case *c, const double *x, const double *y, size_t maxchunk, double *pxx,
                     double *pyy, double complex *pxy, double *psd_x)
{
    sky_welch_plan *p;
    sky_welch_pair *w;
    sky_welch *s;
    assert_int_equal(sky_welch_plan_create(&c->cfg, &p, NULL), SKY_OK);
    assert_int_equal(sky_welch_pair_create(p, &w, NULL), SKY_OK);
    assert_int_equal(sky_welch_create(p, &s, NULL), SKY_OK);
    size_t pos = 0;
    for (size_t j = 0; j < c->npieces; j++) {
        size_t end = pos + c->piece[j];
        if (j > 0) {
            sky_welch_pair_restart(w);
            sky_welch_restart(s);
        }
        while (pos < end) {
            size_t k = 1 + (size_t)(rng_next() % maxchunk);
            if (k > end - pos) k = end - pos;
            assert_int_equal(sky_welch_pair_push(w, x + pos, y + pos, k, NULL), SKY_OK);
            assert_int_equal(sky_welch_push(s, x + pos, k, NULL), SKY_OK);
            pos += k;
        }
    }
    assert_int_equal(sky_welch_pair_segments(w), c->nseg);
    assert_int_equal(sky_welch_segments(s), c->nseg);
    sky_error e;
    assert_int_equal(sky_welch_pair_result(w, pxx, pyy, pxy, &e), SKY_OK);
    assert_int_equal(sky_welch_result(s, psd_x, &e), SKY_OK);
    sky_welch_destroy(s);
    sky_welch_pair_destroy(w);
    sky_welch_plan_destroy(p);
}

static void csd_reference(void **state)
{
    (void)state;
    static ref_data sig;
    static csd_case cs[64];
    size_t nc = load_csd(&sig, cs, 64);
    double worst[5] = {0};   /* pxx/pyy, pxy, coh, h1, h2: error / tolerance */
    rng_state = 4242;
    for (size_t i = 0; i < nc; i++) {
        const csd_case *c = &cs[i];
        const ref_signal *sx = find_signal(&sig, c->xs), *sy = find_signal(&sig, c->ys);
        assert_int_equal(sx->n, sy->n);
        size_t nf = c->nfreq;
        const double *rxx = c->v, *ryy = c->v + nf, *rre = c->v + 2 * nf, *rim = c->v + 3 * nf,
                     *rcoh = c->v + 4 * nf, *rh1r = c->v + 5 * nf, *rh1i = c->v + 6 * nf, *rh2r = c->v + 7 * nf,
                     *rh2i = c->v + 8 * nf;
        double *pxx = malloc(nf * sizeof *pxx), *pyy = malloc(nf * sizeof *pyy), *px = malloc(nf * sizeof *px);
        double *coh = malloc(nf * sizeof *coh), *pxx2 = malloc(nf * sizeof *pxx2), *pyy2 = malloc(nf * sizeof *pyy2);
        double complex *pxy = malloc(nf * sizeof *pxy), *pxy2 = malloc(nf * sizeof *pxy2);
        double complex *h1 = malloc(nf * sizeof *h1), *h2 = malloc(nf * sizeof *h2);
        pair_run(c, sx->x, sy->x, sx->n + 1, pxx, pyy, pxy, px);
        /* the pair's Pxx is the single estimator's, bit for bit */
        assert_memory_equal(pxx, px, nf * sizeof *px);
        /* any chunking: the same bits */
        pair_run(c, sx->x, sy->x, 2 * c->cfg.nperseg + 3, pxx2, pyy2, pxy2, px);
        assert_memory_equal(pxx2, pxx, nf * sizeof *pxx);
        assert_memory_equal(pyy2, pyy, nf * sizeof *pyy);
        assert_memory_equal(pxy2, pxy, nf * sizeof *pxy);
        pair_run(c, sx->x, sy->x, 7, pxx2, pyy2, pxy2, px);
        assert_memory_equal(pxy2, pxy, nf * sizeof *pxy);
        sky_welch_coherence(pxx, pyy, pxy, nf, coh);
        sky_tfestimate(pxx, pyy, pxy, nf, h1, h2);
        double pkx = 0, pky = 0, pkxy = 0;
        for (size_t k = 0; k < nf; k++) {
            pkx = fmax(pkx, rxx[k]);
            pky = fmax(pky, ryy[k]);
            pkxy = fmax(pkxy, sqrt(rxx[k] * ryy[k]));
        }
        for (size_t k = 0; k < nf; k++) {
            double g = sqrt(rxx[k] * ryy[k]), t, d;
            t = RTOL_SCIPY * rxx[k] + AFLOOR_SCIPY * pkx;
            d = fabs(pxx[k] - rxx[k]);
            if (!(d <= t)) fail_msg("%s: pxx[%zu] = %.17g, scipy %.17g", c->name, k, pxx[k], rxx[k]);
            worst[0] = fmax(worst[0], d / t);
            t = RTOL_SCIPY * ryy[k] + AFLOOR_SCIPY * pky;
            d = fabs(pyy[k] - ryy[k]);
            if (!(d <= t)) fail_msg("%s: pyy[%zu] = %.17g, scipy %.17g", c->name, k, pyy[k], ryy[k]);
            worst[0] = fmax(worst[0], d / t);
            t = RTOL_SCIPY * g + AFLOOR_SCIPY * pkxy;
            d = fmax(fabs(creal(pxy[k]) - rre[k]), fabs(cimag(pxy[k]) - rim[k]));
            if (!(d <= t))
                fail_msg("%s: pxy[%zu] = %.17g%+.17gi, scipy %.17g%+.17gi", c->name, k, creal(pxy[k]),
                         cimag(pxy[k]), rre[k], rim[k]);
            worst[1] = fmax(worst[1], d / t);
            if (rxx[k] < AFLOOR_SCIPY * pkx || ryy[k] < AFLOOR_SCIPY * pky) continue;  /* e.g. DC after detrend */
            t = RTOL_SCIPY * rcoh[k] + 4 * RTOL_SCIPY * sqrt(rcoh[k]);
            d = fabs(coh[k] - rcoh[k]);
            if (!(d <= t)) fail_msg("%s: coherence[%zu] = %.17g, scipy %.17g", c->name, k, coh[k], rcoh[k]);
            worst[2] = fmax(worst[2], d / t);
            double r = sqrt(ryy[k] / rxx[k]);
            t = RTOL_SCIPY * (hypot(rh1r[k], rh1i[k]) + r);
            d = cabs(h1[k] - CMPLX(rh1r[k], rh1i[k]));
            if (!(d <= t)) fail_msg("%s: H1[%zu] = %.17g%+.17gi, numpy %.17g%+.17gi", c->name, k, creal(h1[k]),
                                    cimag(h1[k]), rh1r[k], rh1i[k]);
            worst[3] = fmax(worst[3], d / t);
            t = RTOL_SCIPY * (hypot(rh2r[k], rh2i[k]) + r) / fmax(rcoh[k], 1e-6);
            d = cabs(h2[k] - CMPLX(rh2r[k], rh2i[k]));
            if (!(d <= t)) fail_msg("%s: H2[%zu] = %.17g%+.17gi, numpy %.17g%+.17gi", c->name, k, creal(h2[k]),
                                    cimag(h2[k]), rh2r[k], rh2i[k]);
            worst[4] = fmax(worst[4], d / t);
        }
        free(pxx); free(pyy); free(px); free(coh); free(pxx2); free(pyy2);
        free(pxy); free(pxy2); free(h1); free(h2);
        free(c->v);
    }
    print_message("csd vs scipy, %zu cases (incl. restarted pieces): worst error/tolerance Pxx,Pyy %.3g, "
                  "Pxy %.3g, coherence %.3g, H1 %.3g, H2 %.3g\n", nc, worst[0], worst[1], worst[2], worst[3],
                  worst[4]);
    for (size_t i = 0; i < sig.nsig; i++) free(sig.sig[i].x);
}

/* A known system: x periodic with period N (a random period repeated), y its
 * circular convolution with the FIR h, boxcar window, no detrend, segments
 * of N samples: every segment holds whole periods, so Y_s = H X_s exactly
 * and H1 = H2 = H(k) = Σ_j h_j e^{−2πi jk/N}, coherence 1, at every bin,
 * whatever the overlap.  The bound is the rounding of the two FFTs and of
 * the convolution: ≲ (log2 N + taps)·ε relative to the largest coefficient;
 * 1e-12 × (|H| + max|H|) leaves a margin of > 100 over the ~5e-15 seen. */
static void tf_known_fir(void **state)
{
    (void)state;
    const size_t N = 240, periods = 20, n = N * periods;
    const double h[] = {0.5, 0.3, -0.2, 0.1, 0.05};
    const size_t taps = 5;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    rng_state = 77;
    for (size_t i = 0; i < N; i++) x[i] = rng_uniform() - 0.5;
    for (size_t i = N; i < n; i++) x[i] = x[i % N];
    for (size_t i = 0; i < n; i++) {
        double s = 0;
        for (size_t j = 0; j < taps; j++) s += h[j] * x[(i + n - j) % n];
        y[i] = s;
    }
    size_t overlaps[] = {0, 60, 120, 239};
    for (size_t o = 0; o < 4; o++) {
        sky_welch_config cfg = sky_welch_default();
        cfg.nperseg = N;
        cfg.noverlap = overlaps[o];
        cfg.window = SKY_WIN_BOXCAR;
        cfg.detrend = SKY_DETREND_NONE;
        cfg.fs = 50.0;
        for (int a = 0; a < 2; a++) {
            cfg.average = (sky_average)a;
            /* median: Re and Im medians differ from H·median only by
             * rounding when all segments share |X| — they do (cyclic shifts
             * of one period change only the phase), but not their phases, so
             * the median is checked on the zero-overlap case alone */
            if (a == 1 && overlaps[o] != 0) continue;
            sky_welch_plan *p;
            sky_welch_pair *w;
            assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
            assert_int_equal(sky_welch_pair_create(p, &w, NULL), SKY_OK);
            assert_int_equal(sky_welch_pair_push(w, x, y, n, NULL), SKY_OK);
            size_t nf = N / 2 + 1;
            double pxx[121], pyy[121], coh[121];
            double complex pxy[121], h1[121], h2[121], H[121];
            assert_int_equal(sky_welch_pair_result(w, pxx, pyy, pxy, NULL), SKY_OK);
            sky_welch_coherence(pxx, pyy, pxy, nf, coh);
            sky_tfestimate(pxx, pyy, pxy, nf, h1, h2);
            double hmax = 0;
            for (size_t k = 0; k < nf; k++) {
                H[k] = 0;
                for (size_t j = 0; j < taps; j++) H[k] += h[j] * cexp(-2.0 * I * M_PI * (double)(j * k) / (double)N);
                hmax = fmax(hmax, cabs(H[k]));
            }
            for (size_t k = 0; k < nf; k++) {
                double tol = 1e-12 * (cabs(H[k]) + hmax);
                if (!(cabs(h1[k] - H[k]) <= tol))
                    fail_msg("noverlap %zu %s: H1[%zu] = %.17g%+.17gi, exact %.17g%+.17gi", cfg.noverlap,
                             sky_average_name(cfg.average), k, creal(h1[k]), cimag(h1[k]), creal(H[k]), cimag(H[k]));
                if (a == 0) {
                    if (!(cabs(h2[k] - H[k]) <= tol))
                        fail_msg("noverlap %zu: H2[%zu] = %.17g%+.17gi, exact %.17g%+.17gi", cfg.noverlap, k,
                                 creal(h2[k]), cimag(h2[k]), creal(H[k]), cimag(H[k]));
                    assert_close(coh[k], 1.0, 1e-12, 0);   /* same rounding bound, squared ratio */
                }
            }
            sky_welch_pair_destroy(w);
            sky_welch_plan_destroy(p);
        }
    }
    free(x);
    free(y);
}

/* Restart: a restart before anything was pushed, or twice in a row, changes
 * nothing; a piece shorter than a segment adds nothing; segments never
 * straddle a restart (the sum of each piece's segment count). */
static void restart_edges(void **state)
{
    (void)state;
    const size_t n = 3000;
    double *x = malloc(n * sizeof *x);
    rng_state = 8;
    for (size_t i = 0; i < n; i++) x[i] = rng_uniform();
    sky_welch_config cfg = sky_welch_default();
    sky_welch_plan *p;
    assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
    sky_welch *a, *b;
    assert_int_equal(sky_welch_create(p, &a, NULL), SKY_OK);
    assert_int_equal(sky_welch_create(p, &b, NULL), SKY_OK);
    sky_welch_restart(b);
    assert_int_equal(sky_welch_push(a, x, 1000, NULL), SKY_OK);
    assert_int_equal(sky_welch_push(b, x, 1000, NULL), SKY_OK);
    sky_welch_restart(b);
    sky_welch_restart(b);
    assert_int_equal(sky_welch_push(b, x + 1000, 200, NULL), SKY_OK);   /* < 256: no segment */
    sky_welch_restart(b);
    sky_welch_restart(a);
    assert_int_equal(sky_welch_push(a, x + 1200, 1800, NULL), SKY_OK);
    assert_int_equal(sky_welch_push(b, x + 1200, 1800, NULL), SKY_OK);
    /* (1000 − 128)/128 = 6 and (1800 − 128)/128 = 13 segments */
    assert_int_equal(sky_welch_segments(a), 6 + 13);
    assert_int_equal(sky_welch_segments(b), 6 + 13);
    double pa[129], pb[129];
    assert_int_equal(sky_welch_result(a, pa, NULL), SKY_OK);
    assert_int_equal(sky_welch_result(b, pb, NULL), SKY_OK);
    assert_memory_equal(pa, pb, sizeof pa);
    sky_welch_restart(NULL);
    sky_welch_pair_restart(NULL);
    sky_welch_destroy(a);
    sky_welch_destroy(b);
    sky_welch_plan_destroy(p);
    free(x);
}

static void pair_invalid(void **state)
{
    (void)state;
    sky_welch_config cfg = sky_welch_default();
    sky_welch_plan *p;
    sky_welch_pair *w = (sky_welch_pair *)1;
    sky_error e;
    assert_int_equal(sky_welch_pair_create(NULL, &w, &e), SKY_EINVAL);
    assert_null(w);
    assert_non_null(strstr(e.msg, "no Welch plan"));
    assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
    assert_int_equal(sky_welch_pair_create(p, NULL, &e), SKY_EINVAL);
    assert_int_equal(sky_welch_pair_create(p, &w, NULL), SKY_OK);
    double x[300] = {0}, pxx[129], pyy[129];
    double complex pxy[129];
    assert_int_equal(sky_welch_pair_push(w, x, NULL, 3, &e), SKY_EINVAL);
    assert_string_equal(e.msg, "no y samples (NULL) for 3 samples");
    assert_int_equal(sky_welch_pair_push(w, NULL, x, 3, &e), SKY_EINVAL);
    assert_string_equal(e.msg, "no x samples (NULL) for 3 samples");
    assert_int_equal(sky_welch_pair_push(NULL, x, x, 3, &e), SKY_EINVAL);
    assert_int_equal(sky_welch_pair_push(w, NULL, NULL, 0, &e), SKY_OK);
    assert_int_equal(sky_welch_pair_push(w, x, x, 255, &e), SKY_OK);
    assert_int_equal(sky_welch_pair_result(w, pxx, pyy, pxy, &e), SKY_EINVAL);
    assert_string_equal(e.msg, "need at least 256 samples for one segment (got 255)");
    assert_int_equal(sky_welch_pair_result(w, pxx, NULL, pxy, &e), SKY_EINVAL);
    assert_string_equal(e.msg, "no array for the Pyy");
    assert_int_equal(sky_welch_pair_result(NULL, pxx, pyy, pxy, &e), SKY_EINVAL);
    assert_int_equal(sky_welch_pair_segments(NULL), 0);
    sky_welch_pair_destroy(w);
    sky_welch_pair_destroy(NULL);
    sky_welch_plan_destroy(p);
}

/* Allocation failures of the pair (tests/test_faults.c does the others):
 * for k = 1, 2, … the k-th resource request of plan + pair + push + result
 * fails; each run returns SKY_ENOMEM with a message, or, once the k-th
 * request is never reached, the bits of the unfailed run.  Mean and median
 * (whose store grows while pushing).  Leaks on these paths fail make
 * sanitize / make valgrind. */
static int pair_once(const sky_welch_config *cfg, const double *x, const double *y, size_t n, double *pxx,
                     double *pyy, double complex *pxy, sky_error *e)
{
    sky_welch_plan *p = NULL;
    sky_welch_pair *w = NULL;
    int rc = sky_welch_plan_create(cfg, &p, e);
    if (!rc) rc = sky_welch_pair_create(p, &w, e);
    for (size_t pos = 0; !rc && pos < n; pos += 700)
        rc = sky_welch_pair_push(w, x + pos, y + pos, n - pos < 700 ? n - pos : 700, e);
    if (!rc) rc = sky_welch_pair_result(w, pxx, pyy, pxy, e);
    sky_welch_pair_destroy(w);
    sky_welch_plan_destroy(p);
    return rc;
}

static void pair_faults(void **state)
{
    (void)state;
    const size_t n = 6000;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    rng_state = 31;
    for (size_t i = 0; i < n; i++) x[i] = rng_uniform();
    for (size_t i = 0; i < n; i++) y[i] = rng_uniform() + 0.5 * x[i];
    for (int a = 0; a < 2; a++) {
        sky_welch_config cfg = sky_welch_default();
        cfg.nperseg = 64;
        cfg.noverlap = 32;
        cfg.average = (sky_average)a;
        double rxx[33], ryy[33], pxx[33], pyy[33];
        double complex rxy[33], pxy[33];
        assert_int_equal(pair_once(&cfg, x, y, n, rxx, ryy, rxy, NULL), SKY_OK);
        long k;
        for (k = 1; k < 10000; k++) {
            sky_error e;
            sky_error_clear(&e);
            sky_fault_arm(k);
            int rc = pair_once(&cfg, x, y, n, pxx, pyy, pxy, &e);
            int fired = sky_fault_fired();
            sky_fault_arm(0);
            if (!fired) {
                assert_int_equal(rc, SKY_OK);
                assert_memory_equal(pxx, rxx, sizeof rxx);
                assert_memory_equal(pyy, ryy, sizeof ryy);
                assert_memory_equal(pxy, rxy, sizeof rxy);
                break;
            }
            if (rc != SKY_ENOMEM) fail_msg("%s, request %ld failed: rc %d (%s)", sky_average_name(cfg.average), k, rc, e.msg);
            assert_non_null(strstr(e.msg, "out of memory"));
        }
        assert_true(k > 5 && k < 10000);   /* plan, pair (4 + median growth), result: all reached */
    }
    free(x);
    free(y);
}

static void expect_einval(const sky_welch_config *cfg, const char *word)
{
    sky_welch_plan *p = (sky_welch_plan *)1;
    sky_error e;
    sky_error_clear(&e);
    assert_int_equal(sky_welch_plan_create(cfg, &p, &e), SKY_EINVAL);
    assert_null(p);
    assert_int_equal(e.code, SKY_EINVAL);
    if (!strstr(e.msg, word)) fail_msg("message '%s' does not name '%s'", e.msg, word);
    double x[16] = {0}, psd[16];
    assert_int_equal(sky_welch_estimate(cfg, x, 16, psd, &e), SKY_EINVAL);
    if (!strstr(e.msg, word)) fail_msg("message '%s' does not name '%s'", e.msg, word);
}

static void invalid(void **state)
{
    (void)state;
    sky_welch_config c = sky_welch_default();
    c.nperseg = 0;
    expect_einval(&c, "nperseg");
    c.nperseg = 1;
    c.noverlap = 0;
    expect_einval(&c, "nperseg");
    c = sky_welch_default();
    c.noverlap = c.nperseg;
    expect_einval(&c, "noverlap");
    c.noverlap = c.nperseg + 5;
    expect_einval(&c, "noverlap");
    c = sky_welch_default();
    double bad_fs[] = {0.0, -1.0, NAN, INFINITY, -INFINITY};
    for (int i = 0; i < 5; i++) {
        c.fs = bad_fs[i];
        expect_einval(&c, "fs");
    }
    c = sky_welch_default();
    c.window = (sky_window)17;
    expect_einval(&c, "window");
    c = sky_welch_default();
    c.detrend = (sky_detrend)-1;
    expect_einval(&c, "detrend");
    c = sky_welch_default();
    c.average = (sky_average)2;
    expect_einval(&c, "average");
    c = sky_welch_default();
    c.nperseg = (size_t)1 << 40;
    c.noverlap = 0;
    expect_einval(&c, "nperseg");
    sky_error e;
    assert_int_equal(sky_welch_plan_create(NULL, &(sky_welch_plan *){0}, &e), SKY_EINVAL);

    /* too few samples: one call, and the streaming result */
    c = sky_welch_default();
    double x[300] = {0}, psd[129];
    assert_int_equal(sky_welch_estimate(&c, x, 255, psd, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "at least 256 samples"));
    assert_non_null(strstr(e.msg, "got 255"));
    assert_int_equal(sky_welch_estimate(&c, x, 256, psd, &e), SKY_OK);
    sky_welch_plan *p;
    sky_welch *w;
    assert_int_equal(sky_welch_plan_create(&c, &p, NULL), SKY_OK);
    assert_int_equal(sky_welch_create(p, &w, NULL), SKY_OK);
    assert_int_equal(sky_welch_result(w, psd, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "got 0"));
    assert_int_equal(sky_welch_push(w, x, 200, NULL), SKY_OK);
    assert_int_equal(sky_welch_push(w, x, 55, NULL), SKY_OK);
    assert_int_equal(sky_welch_segments(w), 0);
    assert_int_equal(sky_welch_result(w, psd, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "at least 256 samples for one segment (got 255)"));
    assert_int_equal(sky_welch_push(w, x, 1, NULL), SKY_OK);
    assert_int_equal(sky_welch_segments(w), 1);
    assert_int_equal(sky_welch_result(w, psd, &e), SKY_OK);
    assert_int_equal(sky_welch_push(w, NULL, 0, NULL), SKY_OK);
    assert_int_equal(sky_welch_push(w, NULL, 3, &e), SKY_EINVAL);
    assert_int_equal(sky_welch_push(NULL, x, 3, &e), SKY_EINVAL);
    assert_int_equal(sky_welch_result(w, NULL, &e), SKY_EINVAL);
    sky_welch_destroy(w);
    assert_int_equal(sky_welch_create(NULL, &w, &e), SKY_EINVAL);
    assert_null(w);
    sky_welch_destroy(NULL);
    sky_welch_plan_destroy(NULL);
    assert_int_equal(sky_welch_create(p, &w, NULL), SKY_OK);
    sky_welch_destroy(w);
    sky_welch_plan_destroy(p);
}

/* Issue 11: finite samples whose periodogram leaves a double's range.
 * Scaling by a power of two commutes with every rounding (no overflow or
 * underflow on the way), so x·2^500 gives exactly 2^1000 times x's PSD; at
 * 2^520 a segment's |FFT|² (about (512·2^520)² = 2^1058) overflows, and the
 * estimate is an SKY_ERANGE error instead of a table of inf. */
static void overflow_is_an_error(void **state)
{
    (void)state;
    const size_t n = 2048, N = 512, nf = N / 2 + 1;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    double *ref = malloc(nf * sizeof *ref), *psd = malloc(nf * sizeof *psd), *pyy = malloc(nf * sizeof *pyy);
    double complex *pxy = malloc(nf * sizeof *pxy);
    for (size_t i = 0; i < n; i++) x[i] = sin(0.37 * (double)i) + 0.25 * cos(1.9 * (double)i);
    sky_welch_config cfg = sky_welch_default();
    cfg.nperseg = N;
    sky_error e;
    assert_int_equal(sky_welch_estimate(&cfg, x, n, ref, &e), SKY_OK);
    for (size_t i = 0; i < n; i++) y[i] = ldexp(x[i], 500);
    assert_int_equal(sky_welch_estimate(&cfg, y, n, psd, &e), SKY_OK);
    for (size_t k = 0; k < nf; k++) assert_true(psd[k] == ldexp(ref[k], 1000));   /* exact, see above */
    for (size_t i = 0; i < n; i++) y[i] = ldexp(x[i], 520);
    for (int avg = 0; avg < 2; avg++) {
        cfg.average = (sky_average)avg;
        assert_int_equal(sky_welch_estimate(&cfg, y, n, psd, &e), SKY_ERANGE);
        assert_non_null(strstr(e.msg, "overflows a double"));
        sky_welch_plan *p;
        sky_welch *w;
        assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
        assert_int_equal(sky_welch_create(p, &w, NULL), SKY_OK);
        assert_int_equal(sky_welch_push(w, y, n, NULL), SKY_OK);
        assert_int_equal(sky_welch_result(w, psd, &e), SKY_ERANGE);
        sky_welch_destroy(w);
        sky_welch_pair *pr;
        assert_int_equal(sky_welch_pair_create(p, &pr, NULL), SKY_OK);
        assert_int_equal(sky_welch_pair_push(pr, x, y, n, NULL), SKY_OK);   /* Pyy and Pxy overflow */
        assert_int_equal(sky_welch_pair_result(pr, psd, pyy, pxy, &e), SKY_ERANGE);
        assert_non_null(strstr(e.msg, "PSD of y"));
        sky_welch_pair_destroy(pr);
        sky_welch_plan_destroy(p);
    }
    /* samples whose squares underflow: Pyy is 0 everywhere, and the pair is
     * refused (coherence and H would be 0/0); 2^-600 (exact) */
    for (size_t i = 0; i < n; i++) y[i] = ldexp(x[i], -600);
    cfg.average = SKY_AVG_MEAN;
    {
        sky_welch_plan *p;
        sky_welch_pair *pr;
        assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
        assert_int_equal(sky_welch_pair_create(p, &pr, NULL), SKY_OK);
        assert_int_equal(sky_welch_pair_push(pr, x, y, n, NULL), SKY_OK);
        assert_int_equal(sky_welch_pair_result(pr, psd, pyy, pxy, &e), SKY_EDOMAIN);
        assert_non_null(strstr(e.msg, "PSD of y is 0 at every frequency"));
        sky_welch_pair_destroy(pr);
        sky_welch_plan_destroy(p);
    }
    /* a coherence whose |Pxy|² overflows although Pxx, Pyy and Pxy are
     * finite: formed scaled, exactly 1 and 0.25 here (powers of two) */
    double cx[2] = {0x1p700, 0x1p700}, cy[2] = {0x1p700, 0x1p702}, coh[2];
    double complex cxy[2] = {CMPLX(0x1p700, 0), CMPLX(0, 0x1p700)};
    sky_welch_coherence(cx, cy, cxy, 2, coh);
    assert_true(coh[0] == 1.0);
    assert_true(coh[1] == 0.25);
    free(x); free(y); free(ref); free(psd); free(pyy); free(pxy);
}

static void names_defaults(void **state)
{
    (void)state;
    for (int i = 0; i < 4; i++) assert_int_equal(sky_window_parse(sky_window_name((sky_window)i)), i);
    for (int i = 0; i < 3; i++) assert_int_equal(sky_detrend_parse(sky_detrend_name((sky_detrend)i)), i);
    for (int i = 0; i < 2; i++) assert_int_equal(sky_average_parse(sky_average_name((sky_average)i)), i);
    assert_string_equal(sky_window_name(SKY_WIN_HANN), "hann");
    assert_string_equal(sky_window_name(SKY_WIN_BOXCAR), "boxcar");
    assert_string_equal(sky_detrend_name(SKY_DETREND_LINEAR), "linear");
    assert_string_equal(sky_average_name(SKY_AVG_MEDIAN), "median");
    assert_int_equal(sky_window_parse("hanning"), -1);
    assert_int_equal(sky_window_parse(NULL), -1);
    assert_int_equal(sky_detrend_parse("Linear"), -1);
    assert_int_equal(sky_average_parse(""), -1);
    assert_string_equal(sky_window_name((sky_window)9), "unknown");
    sky_welch_config c = sky_welch_default();
    assert_int_equal(c.nperseg, 256);
    assert_int_equal(c.noverlap, 128);
    assert_int_equal(c.window, SKY_WIN_HANN);
    assert_int_equal(c.detrend, SKY_DETREND_CONSTANT);
    assert_int_equal(c.average, SKY_AVG_MEAN);
    assert_true(c.fs == 1.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(scipy_reference),
        cmocka_unit_test(parseval),
        cmocka_unit_test(sine_power),
        cmocka_unit_test(chunking_bitwise),
        cmocka_unit_test(half_sums_bitwise),
        cmocka_unit_test(threads_share_plan),
        cmocka_unit_test(threads_one_call),
        cmocka_unit_test(csd_reference),
        cmocka_unit_test(tf_known_fir),
        cmocka_unit_test(restart_edges),
        cmocka_unit_test(pair_invalid),
        cmocka_unit_test(pair_faults),
        cmocka_unit_test(invalid),
        cmocka_unit_test(names_defaults),
        cmocka_unit_test(overflow_is_an_error),
    };
    return cmocka_run_group_tests_name("welch", tests, NULL, NULL);
}

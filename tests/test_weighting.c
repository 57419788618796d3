/* ISO 8041 frequency weightings and Sperling's weighting (src/weighting.c):
 * the analog curves against the ISO 8041-1 Annex B tables and an independent
 * scipy evaluation (tests/oracle/gen_comfort.py -> tests/data/comfort_*.txt),
 * the digital filters against the ISO 8041 tolerances at several rates, the
 * time-domain recursion against its own frequency response, and every
 * refusal. */
#include "testutil.h"
#include <complex.h>

/* ISO 8041-1 Table 4/5, written out here independently of the library's copy
 * (phonometry tests/reference_data/vibration.py, ISO8041_1_TABLE4_TRANSITIONS
 * and ISO8041_1_TABLE5_TOLERANCES): regions f <= ft1, ft1 < f < ft2,
 * ft2 <= f <= ft3, ft3 < f < ft4, f >= ft4. */
static void table5(double f, double *lo, double *hi)
{
    const double ft1 = pow(10, -0.6), ft2 = pow(10, -0.2), ft3 = pow(10, 1.8), ft4 = pow(10, 2.2);
    if (f <= ft1 || f >= ft4) { *lo = -1.00; *hi = 0.26; }
    else if (f < ft2 || f > ft3) { *lo = -0.21; *hi = 0.26; }
    else { *lo = -0.11; *hi = 0.12; }
}

static double half_unit(const char *s)
{
    if (*s == '-') s++;
    const char *dot = strchr(s, '.');
    return 0.5 * pow(10.0, dot ? -(double)strlen(dot + 1) : 0.0);
}

/* Continuous phase [deg] of W along an increasing frequency grid, starting from
 * the principal value (the convention of Annex B: near +180 at low f). */
static double branch(double prev, double complex h)
{
    double p = carg(h) * 180 / M_PI;
    return p + 360.0 * round((prev - p) / 360.0);
}

/* ------------------------------------------------------------------ analog */

/* ISO 8041-1 Annex B design goals, every 1/3-octave centre 0.1..398 Hz, Wb Wc
 * Wd Wk.  The brief's bar: |W| within 0.1 % of the printed factor — the print
 * rounding of a 4-significant-figure factor is at most 0.05 % (half a unit in
 * 1.000), so 0.1 % cannot be met by a wrong formula that is off by more than
 * 0.15 %.  Stricter, as the standard prints them: factor and phase within half
 * a unit in their last printed digit (×1.001 for the binary representation of
 * the printed decimal). */
static void annex_b(void **state)
{
    (void)state;
    tu_table t = tu_load("comfort_annexb.txt");
    double worst = 0;
    int rows = 0, refs = 0;
    char prevw[8] = "";
    double prevph = 0;
    for (size_t i = 0; i < t.nlines; i++) {
        char kind[16], w[8], a[32], b[32], c[32];
        int nf = sscanf(t.line[i], "%15s %7s %31s %31s %31s", kind, w, a, b, c);
        int wi = sky_weighting_parse(w);
        assert_true(wi > 0);
        if (strcmp(kind, "annexb") == 0 && nf == 5) {
            int n = atoi(a);
            double f = pow(10, n / 10.0), fac = strtod(b, NULL), ph = strtod(c, NULL);
            double complex h = sky_weighting_eval((sky_weighting)wi, f);
            double rel = fabs(cabs(h) / fac - 1);
            worst = fmax(worst, rel);
            if (!(rel <= 1e-3)) fail_msg("%s at %g Hz: |W| = %.6g, Annex B %s (%.3g %%)", w, f, cabs(h), b, 100 * rel);
            if (!(fabs(cabs(h) - fac) <= 1.001 * half_unit(b)))
                fail_msg("%s at %g Hz: |W| = %.7g outside the print rounding of %s", w, f, cabs(h), b);
            double p = strcmp(prevw, w) != 0 ? carg(h) * 180 / M_PI : branch(prevph, h);
            if (!(fabs(p - ph) <= 1.001 * half_unit(c)))
                fail_msg("%s at %g Hz: phase %.6g deg outside the print rounding of %s", w, f, p, c);
            prevph = p;
            snprintf(prevw, sizeof prevw, "%s", w);
            rows++;
        } else if (strcmp(kind, "ref") == 0 && nf == 4) {
            /* Table 1 at 100 rad/s: 4 significant figures, half a unit */
            double f = strtod(a, NULL), fac = strtod(b, NULL);
            assert_close(cabs(sky_weighting_eval((sky_weighting)wi, f)), fac, 0, 1.001 * half_unit(b));
            refs++;
        } else {
            fail_msg("bad line in comfort_annexb.txt: %s", t.line[i]);
        }
    }
    assert_int_equal(rows, 4 * 37);
    assert_int_equal(refs, 4);
    print_message("Annex B: %d factors and phases, largest |W| deviation %.3g %%\n", rows, 100 * worst);
    tu_table_free(&t);
}

/* Against scipy.signal.freqs of the same rational function built independently
 * from the comfort.md table.  Both evaluate W in double precision; scipy as
 * polyval of degree-8 polynomials in s (rounding ≲ 8·ε·Σ|c_k s^k|/|P(s)|, at
 * most ~1e-12 here for 0.01..1000 Hz), skytrain stage by stage; 1e-10 relative
 * to |W| leaves a margin of 100 over that and is 10^7 below any error in a
 * constant's fourth digit. */
static void against_scipy(void **state)
{
    (void)state;
    tu_table t = tu_load("comfort_freqs.txt");
    double worst = 0;
    for (size_t i = 0; i < t.nlines; i++) {
        char w[8];
        double f, re, im;
        if (sscanf(t.line[i], "%7s %lf %lf %lf", w, &f, &re, &im) != 4) fail_msg("bad line %zu", i + 1);
        double complex h = sky_weighting_eval((sky_weighting)sky_weighting_parse(w), f), r = re + I * im;
        double rel = cabs(h - r) / cabs(r);
        worst = fmax(worst, rel);
        if (!(rel <= 1e-10)) fail_msg("%s at %g Hz: %.17g%+.17gi vs scipy %.17g%+.17gi", w, f, creal(h), cimag(h), re, im);
    }
    print_message("scipy.signal.freqs: worst relative difference %.3g over %zu points\n", worst, t.nlines);
    tu_table_free(&t);
}

/* The trap comfort.md names: Wk with the (ω5/ω6)² factor dropped is doubled at
 * low frequency, (3.35/2.37)² = 2.0.  The Annex B check above already fails
 * for that; here the factor itself, as the ratio W(1 Hz)/W(1 Hz without the
 * step), which must be |H_s(1 Hz)| ≈ (ω5/ω6)² near DC (within the stage's own
 * variation there, 2 %). */
static void wk_step_factor(void **state)
{
    (void)state;
    double r = cabs(sky_weighting_eval(SKY_W_K, 0.05)) / cabs(sky_weighting_eval(SKY_W_C, 0.05));
    /* Wc and Wk differ in f3 = f4 (8 vs 12.5 Hz) and Q, ~1 at 0.05 Hz, and Wk's step */
    assert_close(r, (2.37 / 3.35) * (2.37 / 3.35), 0.02, 0);
}

/* mag2 equals |eval|² (two roundings per stage, 8 stages' worth: 32 ε), the
 * symmetries, W(0) = 0, NaN for bad input, SKY_W_NONE = 1. */
static void identities(void **state)
{
    (void)state;
    for (int w = 1; w <= 4; w++) {
        assert_true(cabs(sky_weighting_eval((sky_weighting)w, 0)) == 0);
        assert_true(sky_weighting_mag2((sky_weighting)w, 0) == 0);
        for (double f = 0.013; f < 2000; f *= 1.37) {
            double complex h = sky_weighting_eval((sky_weighting)w, f);
            assert_close(sky_weighting_mag2((sky_weighting)w, f), creal(h * conj(h)), 32 * EPS, 0);
            double complex hn = sky_weighting_eval((sky_weighting)w, -f);
            assert_close(creal(hn), creal(h), 4 * EPS, 0);
            assert_close(cimag(hn), -cimag(h), 4 * EPS, 0);
        }
        assert_true(isnan(creal(sky_weighting_eval((sky_weighting)w, NAN))));
        assert_true(isnan(sky_weighting_mag2((sky_weighting)w, INFINITY)));
    }
    assert_true(creal(sky_weighting_eval(SKY_W_NONE, 3.0)) == 1 && cimag(sky_weighting_eval(SKY_W_NONE, 3.0)) == 0);
    assert_true(sky_weighting_mag2(SKY_W_NONE, 3.0) == 1);
    assert_true(isnan(creal(sky_weighting_eval((sky_weighting)7, 1.0))));
    assert_true(isnan(sky_weighting_mag2((sky_weighting)-1, 1.0)));
}

static void names(void **state)
{
    (void)state;
    const char *n[] = {"none", "wb", "wc", "wd", "wk"};
    for (int i = 0; i < 5; i++) {
        assert_string_equal(sky_weighting_name((sky_weighting)i), n[i]);
        assert_int_equal(sky_weighting_parse(n[i]), i);
    }
    assert_int_equal(sky_weighting_parse("Wd"), SKY_W_D);
    assert_int_equal(sky_weighting_parse("WK"), SKY_W_K);
    assert_int_equal(sky_weighting_parse("we"), -1);
    assert_int_equal(sky_weighting_parse("wdd"), -1);
    assert_int_equal(sky_weighting_parse(""), -1);
    assert_int_equal(sky_weighting_parse(NULL), -1);
    assert_string_equal(sky_weighting_name((sky_weighting)9), "unknown");
}

/* Sperling's B.  No published tabulated values could be found (docs/comfort.md);
 * what is checked: the formula against an independent numpy evaluation (same
 * expression, 8 ε), B_y = 1.25 B_z exactly, B(0) = 0, evenness, and the two
 * asymptotes the formula implies — B_z/f → 0.588 √1.911 as f → 0 (relative
 * error O(f²): below 1e-4 at f = 1e-3 after the f² correction term is
 * ignored: (0.25² f⁴ + …) terms are ~1e-6) and B_z·f → 0.588·0.25/0.0368 as
 * f → ∞ (relative error O(1/f²) ~ (0.277/0.0368)²/f² ≈ 6e-5 at f = 1000). */
static void sperling(void **state)
{
    (void)state;
    tu_table t = tu_load("comfort_sperling.txt");
    for (size_t i = 0; i < t.nlines; i++) {
        double f, bz, by;
        if (sscanf(t.line[i], "%lf %lf %lf", &f, &bz, &by) != 3) fail_msg("bad line %zu", i + 1);
        assert_close(sky_sperling_B(f, 0), bz, 8 * EPS, 1e-300);
        assert_close(sky_sperling_B(f, 1), by, 8 * EPS, 1e-300);
        assert_true(sky_sperling_B(f, 1) == 1.25 * sky_sperling_B(f, 0));
        assert_true(sky_sperling_B(-f, 0) == sky_sperling_B(f, 0));
    }
    assert_true(sky_sperling_B(0, 0) == 0);
    assert_close(sky_sperling_B(1e-3, 0) / 1e-3, 0.588 * sqrt(1.911), 1e-4, 0);
    assert_close(sky_sperling_B(1000, 0) * 1000, 0.588 * 0.25 / 0.0368, 1e-4, 0);
    assert_true(isnan(sky_sperling_B(NAN, 1)));
    tu_table_free(&t);
}

/* The library's Table 5 equals the one written out above at the region edges
 * (closed central band, open skirts) and in between. */
static void tolerance_table(void **state)
{
    (void)state;
    const double edges[] = {pow(10, -0.6), pow(10, -0.2), pow(10, 1.8), pow(10, 2.2)};
    for (int k = 0; k < 4; k++)
        for (int s = -1; s <= 1; s++) {
            double f = edges[k] * (1 + s * 1e-9), lo, hi, elo, ehi;
            sky_weighting_tolerance(f, &lo, &hi);
            table5(f, &elo, &ehi);
            assert_true(lo == elo && hi == ehi);
        }
    for (double f = 0.01; f < 1e4; f *= 1.1) {
        double lo, hi, elo, ehi;
        sky_weighting_tolerance(f, &lo, &hi);
        table5(f, &elo, &ehi);
        assert_true(lo == elo && hi == ehi);
    }
    double lo, hi;
    sky_weighting_tolerance(10, &lo, NULL);   /* NULL outputs are allowed */
    sky_weighting_tolerance(10, NULL, &hi);
    assert_true(lo == -0.11 && hi == 0.12);
}

/* ----------------------------------------------------------------- digital */

static const double RATES[] = {200, 200.5, 256, 300, 359, 400, 500, 512, 1000, 1200, 2048, 4096, 10000, 48000, 1e5};
#define NRATES (sizeof RATES / sizeof RATES[0])

static sky_wfilter *make(sky_weighting w, double fs)
{
    sky_wfilter *f = NULL;
    sky_error e;
    if (sky_wfilter_create(w, fs, &f, &e)) fail_msg("create %s at %g Hz: %s", sky_weighting_name(w), fs, e.msg);
    return f;
}

/* The digital response within Table 5 of the analog one at every frequency of
 * a 6000-point grid over 0 < f < fs/2 (log-spaced from 0.005 Hz plus a linear
 * grid that is dense near fs/2), for every weighting and rate — checked here
 * with the test's own Table 5 and sky_weighting_eval, not the library's check.
 * Also: create's own verdict agrees (worst use of the tolerance < 1), and the
 * design keeps a third of the tolerance spare (the worst seen is 0.67 at
 * 359 Hz); a design regression that used up the margin fails here. */
static void digital_tolerance(void **state)
{
    (void)state;
    double worst_all = 0;
    for (int w = 1; w <= 4; w++)
        for (size_t r = 0; r < NRATES; r++) {
            double fs = RATES[r], fn = fs / 2, worst = 0, at = 0;
            sky_wfilter *flt = make((sky_weighting)w, fs);
            for (int k = 0; k < 6000; k++) {
                double f = k < 3000 ? 0.005 * pow(fn / 0.005, k / 2999.0) : fn * (k - 2999) / 3000.0;
                double rel = cabs(sky_wfilter_response(flt, f)) / cabs(sky_weighting_eval((sky_weighting)w, f)) - 1;
                double lo, hi;
                table5(f, &lo, &hi);
                if (!(rel >= lo && rel <= hi))
                    fail_msg("%s at fs %g Hz: %+.2f %% at %g Hz, outside %+.0f %%/%+.0f %%", sky_weighting_name(w), fs,
                             100 * rel, f, 100 * hi, 100 * lo);
                double use = rel >= 0 ? rel / hi : rel / lo;
                if (use > worst) { worst = use; at = f; }
            }
            double lib_at, lib = sky_wfilter_worst(flt, &lib_at);
            assert_true(lib < 1);
            /* the two grids differ, so the two maxima agree to within the variation between grid points */
            assert_close(lib, worst, 0.02, 0);
            if (!(worst < 0.7)) fail_msg("%s at %g Hz uses %.2f of the tolerance at %g Hz", sky_weighting_name(w), fs, worst, at);
            worst_all = fmax(worst_all, worst);
            sky_wfilter_destroy(flt);
        }
    print_message("digital weightings at %zu rates 200 Hz..100 kHz: at most %.3f of the ISO 8041 tolerance used\n",
                  NRATES, worst_all);
}

/* Accuracy where ride-comfort signals live, f <= 20 Hz: the design cancels
 * the (f/fs)² term of the magnitude error, so what is left scales as (f/fs)⁴;
 * measured 8.6e-4 at fs = 200 Hz, so the bound is 1e-3·(200/fs)⁴ (floor 1e-12,
 * rounding).  Phase: the one-sample delay leaves a residual time shift; it is
 * bounded by 0.3 samples (measured ≤ 0.29 at 200 Hz, ≤ 0.11 from 400 Hz up). */
static void digital_accuracy(void **state)
{
    (void)state;
    for (int w = 1; w <= 4; w++)
        for (size_t r = 0; r < NRATES; r++) {
            double fs = RATES[r], bound = fmax(1e-3 * pow(200 / fs, 4), 1e-12);
            sky_wfilter *flt = make((sky_weighting)w, fs);
            for (double f = 0.1; f <= 20; f *= 1.05) {
                double complex hd = sky_wfilter_response(flt, f), ha = sky_weighting_eval((sky_weighting)w, f);
                double rel = fabs(cabs(hd) / cabs(ha) - 1);
                if (!(rel <= bound)) fail_msg("%s fs %g: |H_d/W| - 1 = %.3g at %g Hz > %.3g", sky_weighting_name(w), fs, rel, f, bound);
                double shift = fabs(carg(hd / ha)) / (2 * M_PI * f / fs);   /* samples */
                if (!(shift <= 0.3)) fail_msg("%s fs %g: phase shift %.3g samples at %g Hz", sky_weighting_name(w), fs, shift, f);
            }
            sky_wfilter_destroy(flt);
        }
}

/* The recursion realises the response: a sine of amplitude 1 at f0 settles to
 * |H_d| sin(θn + arg H_d).  After 40 s the slowest start-up mode (the 0.4 Hz
 * high-pass, decay rate 2π·0.4/√2 = 1.78/s) is down to e^-71; what remains is
 * rounding in the recursion, amplified by the high-pass poles near z = 1 as
 * ε/(1 − r)² with 1 − r = 1.78/fs, times a constant measured as 0.05
 * (3.4e-12 at 1 kHz, 3.0e-8 at 100 kHz).  Bound, relative to |H_d|:
 * 1e-11 (the floor: 4 sections, 10⁴–10⁶ samples) + 0.5·ε·(fs/1.78)². */
static void time_domain(void **state)
{
    (void)state;
    const double fss[] = {200, 1000, 1e5};
    const double f0s[] = {0.7, 4.0, 31.0};
    for (int w = 1; w <= 4; w++)
        for (int r = 0; r < 3; r++)
            for (int q = 0; q < 3; q++) {
                double fs = fss[r], f0 = f0s[q];
                size_t n = (size_t)(42 * fs);
                double *x = malloc(n * sizeof *x);
                for (size_t k = 0; k < n; k++) x[k] = sin(2 * M_PI * f0 * (double)k / fs);
                sky_wfilter *flt = make((sky_weighting)w, fs);
                sky_wfilter_run(flt, x, x, n);
                double complex h = sky_wfilter_response(flt, f0);
                double worst = 0;
                for (size_t k = (size_t)(40 * fs); k < n; k++) {
                    double want = cabs(h) * sin(2 * M_PI * f0 * (double)k / fs + carg(h));
                    worst = fmax(worst, fabs(x[k] - want));
                }
                double bound = 1e-11 + 0.5 * EPS * (fs / 1.78) * (fs / 1.78);
                if (!(worst <= bound * cabs(h)))
                    fail_msg("%s fs %g f0 %g: |y - H x| = %.3g (|H| %.3g, bound %.3g)", sky_weighting_name(w), fs, f0,
                             worst, cabs(h), bound);
                sky_wfilter_destroy(flt);
                free(x);
            }
}

/* Streaming: any chunking, in place or not, gives the same bits; reset returns
 * to the fresh state; prime(x0) on a constant input gives exactly 0 (the
 * high-pass's DC zero is exact in the coefficients); prime then x0 + s equals
 * the zero-state response to s up to rounding (linearity; the offset 9.81
 * m/s² is gravity, 1e-12 of it). */
static void streaming(void **state)
{
    (void)state;
    const size_t n = 20000;
    double *x = malloc(n * sizeof *x), *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    uint64_t s = 7;
    for (size_t k = 0; k < n; k++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        x[k] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
    }
    for (int w = 0; w <= 4; w++) {
        sky_wfilter *f = make((sky_weighting)w, 512);
        sky_wfilter_run(f, x, a, n);
        sky_wfilter_reset(f);
        memcpy(b, x, n * sizeof *b);
        size_t k = 0, c = 1;
        while (k < n) {
            size_t m = c < n - k ? c : n - k;
            sky_wfilter_run(f, b + k, b + k, m);       /* in place, chunks 1, 4, 13, ... */
            k += m;
            c = 3 * c + 1;
        }
        assert_memory_equal(a, b, n * sizeof *a);
        /* constant input after prime */
        sky_wfilter_prime(f, 9.81);
        for (size_t i = 0; i < 1000; i++) b[i] = 9.81;
        sky_wfilter_run(f, b, b, 1000);
        for (size_t i = 0; i < 1000; i++) assert_true(b[i] == (w == 0 ? 9.81 : 0.0));
        /* offset plus signal */
        sky_wfilter_prime(f, 9.81);
        for (size_t i = 0; i < n; i++) b[i] = 9.81 + x[i];
        sky_wfilter_run(f, b, b, n);
        for (size_t i = 0; i < n; i++) assert_close(b[i], a[i] + (w == 0 ? 9.81 : 0), 0, 1e-12 * 9.81 * 100);
        sky_wfilter_destroy(f);
    }
    free(x); free(a); free(b);
}

/* SKY_W_NONE: identity at any rate, no sections, no delay. */
static void none_filter(void **state)
{
    (void)state;
    sky_wfilter *f = make(SKY_W_NONE, 1.0);
    double x[3] = {1, -2, 3}, y[3];
    sky_wfilter_run(f, x, y, 3);
    assert_memory_equal(x, y, sizeof x);
    assert_true(creal(sky_wfilter_response(f, 0.3)) == 1 && cimag(sky_wfilter_response(f, 0.3)) == 0);
    assert_int_equal(sky_wfilter_nsections(f), 0);
    assert_int_equal(sky_wfilter_delay(f), 0);
    assert_true(sky_wfilter_min_rate(SKY_W_NONE) == 0);
    sky_wfilter_destroy(f);
}

/* Accessors: sections in cascade order with a[0] = 1, the HP's exact DC zero,
 * the unit delay; the response is the product of the sections and the delay
 * (evaluated from the coefficients here: the library evaluates factored
 * forms, so the two agree to the conditioning of the polynomials, 1e-9 at
 * 1 kHz with poles 1.8e-3 from z = 1). */
static void accessors(void **state)
{
    (void)state;
    sky_wfilter *f = make(SKY_W_B, 1000);
    assert_int_equal(sky_wfilter_weighting(f), SKY_W_B);
    assert_true(sky_wfilter_rate(f) == 1000);
    assert_int_equal(sky_wfilter_nsections(f), 4);
    assert_int_equal(sky_wfilter_delay(f), 1);
    double b[3], a[3];
    assert_int_equal(sky_wfilter_section(f, 4, b, a), SKY_EINVAL);
    for (double fr = 0.5; fr < 500; fr *= 1.7) {
        double th = 2 * M_PI * fr / 1000;
        double complex z1 = cexp(-I * th), h = z1;
        for (size_t k = 0; k < 4; k++) {
            assert_int_equal(sky_wfilter_section(f, k, b, a), SKY_OK);
            assert_true(a[0] == 1);
            if (k == 0) assert_true(b[0] + b[1] + b[2] == 0);
            h *= (b[0] + b[1] * z1 + b[2] * z1 * z1) / (a[0] + a[1] * z1 + a[2] * z1 * z1);
        }
        double complex r = sky_wfilter_response(f, fr);
        assert_close(cabs(h - r) / cabs(r), 0, 0, 1e-9);
    }
    assert_true(isnan(creal(sky_wfilter_response(f, NAN))));
    sky_wfilter_destroy(f);
}

/* Every refusal: the minimum rate rule (fs >= 2 f2 = 200 Hz) with the rule in
 * the message, the maximum, bad rates, an unknown weighting, no out pointer;
 * the out pointer is NULL after a failure; destroy(NULL) is a no-op. */
static void refusals(void **state)
{
    (void)state;
    sky_wfilter *f = (sky_wfilter *)1;
    sky_error e;
    for (int w = 1; w <= 4; w++) {
        assert_true(sky_wfilter_min_rate((sky_weighting)w) == 200);
        assert_int_equal(sky_wfilter_create((sky_weighting)w, 199.999, &f, &e), SKY_EINVAL);
        assert_null(f);
        assert_non_null(strstr(e.msg, "at least 200 Hz"));
        assert_non_null(strstr(e.msg, "ISO 8041"));
        assert_int_equal(sky_wfilter_create((sky_weighting)w, 100, &f, &e), SKY_EINVAL);
        assert_int_equal(sky_wfilter_create((sky_weighting)w, 1.0000001e5, &f, &e), SKY_EINVAL);
        /* 200 Hz read back from printed times (issue 12) is 200 Hz */
        assert_int_equal(sky_wfilter_create((sky_weighting)w, 199.99999999999997, &f, &e), SKY_OK);
        sky_wfilter_destroy(f);
        f = (sky_wfilter *)1;
        assert_non_null(strstr(e.msg, "resample"));
        const double bad[] = {0, -200, NAN, INFINITY};
        for (int k = 0; k < 4; k++) assert_int_equal(sky_wfilter_create((sky_weighting)w, bad[k], &f, &e), SKY_EINVAL);
    }
    assert_int_equal(sky_wfilter_create(SKY_W_NONE, 0, &f, &e), SKY_EINVAL);
    assert_int_equal(sky_wfilter_create((sky_weighting)5, 1000, &f, &e), SKY_EINVAL);
    assert_int_equal(sky_wfilter_create(SKY_W_D, 1000, NULL, &e), SKY_EINVAL);
    assert_int_equal(sky_wfilter_create(SKY_W_D, 10, &f, NULL), SKY_EINVAL);   /* NULL err is allowed */
    assert_true(isnan(sky_wfilter_min_rate((sky_weighting)5)));
    sky_wfilter_destroy(NULL);
    sky_wfilter_reset(NULL);
    sky_wfilter_prime(NULL, 1);
    sky_wfilter_run(NULL, NULL, NULL, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(annex_b),         cmocka_unit_test(against_scipy),   cmocka_unit_test(wk_step_factor),
        cmocka_unit_test(identities),      cmocka_unit_test(names),           cmocka_unit_test(sperling),
        cmocka_unit_test(tolerance_table), cmocka_unit_test(digital_tolerance), cmocka_unit_test(digital_accuracy),
        cmocka_unit_test(time_domain),     cmocka_unit_test(streaming),       cmocka_unit_test(none_filter),
        cmocka_unit_test(accessors),       cmocka_unit_test(refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

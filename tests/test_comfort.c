/* EN 12299 mean comfort, Sperling's Wz and the acceleration CSV reader
 * (src/comfort.c), and the `weighting` and `comfort` commands: closed-form
 * answers for sines, the percentile definition, every input error with its
 * FILE:LINE, streaming determinism. */
#include "testutil.h"
#include <complex.h>

/* ------------------------------------------------------------- percentile */

/* Hyndman & Fan definition 7 (numpy 'linear'), by hand: v sorted, h = (n−1)p/100. */
static void percentile(void **state)
{
    (void)state;
    const double v[] = {4, 1, 3, 2};
    double q;
    assert_int_equal(sky_percentile(v, 4, 95, &q, NULL), SKY_OK);
    assert_close(q, 3 + 0.85 * (4 - 3), 2 * EPS, 0);      /* h = 2.85 */
    assert_int_equal(sky_percentile(v, 4, 50, &q, NULL), SKY_OK);
    assert_close(q, 2.5, 2 * EPS, 0);
    assert_int_equal(sky_percentile(v, 4, 0, &q, NULL), SKY_OK);
    assert_true(q == 1);
    assert_int_equal(sky_percentile(v, 4, 100, &q, NULL), SKY_OK);
    assert_true(q == 4);
    assert_true(v[0] == 4 && v[1] == 1);                   /* input untouched */
    const double one[] = {7};
    assert_int_equal(sky_percentile(one, 1, 95, &q, NULL), SKY_OK);
    assert_true(q == 7);
    /* 21 values 0..20: h = 19 exactly, the second largest */
    double r[21];
    for (int i = 0; i < 21; i++) r[i] = 20 - i;
    assert_int_equal(sky_percentile(r, 21, 95, &q, NULL), SKY_OK);
    assert_true(q == 19);
    sky_error e;
    assert_int_equal(sky_percentile(v, 0, 95, &q, &e), SKY_EINVAL);
    assert_int_equal(sky_percentile(v, 4, -1, &q, &e), SKY_EINVAL);
    assert_int_equal(sky_percentile(v, 4, 100.5, &q, &e), SKY_EINVAL);
    assert_int_equal(sky_percentile(v, 4, NAN, &q, &e), SKY_EINVAL);
    const double bad[] = {1, NAN};
    assert_int_equal(sky_percentile(bad, 2, 95, &q, &e), SKY_EINVAL);
    assert_int_equal(sky_percentile(v, 4, 95, NULL, &e), SKY_EINVAL);
    assert_close(sky_comfort_nmv(0.3, 0.4, 1.2), 6 * 1.3, 2 * EPS, 0);
    assert_int_equal(sky_comfort_weighting(SKY_AXIS_X), SKY_W_D);
    assert_int_equal(sky_comfort_weighting(SKY_AXIS_Y), SKY_W_D);
    assert_int_equal(sky_comfort_weighting(SKY_AXIS_Z), SKY_W_B);
    assert_int_equal(sky_comfort_window_samples(400), 2000);
    assert_int_equal(sky_comfort_window_samples(333.3), 1667);
}

/* --------------------------------------------------- closed-form signals */

/* Three sines with an integer number of periods per 5 s window (1, 2.4, 6 Hz),
 * amplitudes 0.3, 0.5, 0.2 m/s², gravity on z, 200 s at 400 Hz (40 windows).
 * After the start-up transient a window's weighted RMS is A|W(f)|/√2.  The
 * percentile at h = 0.95·39 = 37.05 interpolates the third and second largest
 * windows, so the first two (transient) windows cannot reach it unless three
 * are off.  Tolerance 1e-4 relative: the digital weighting's |H_d/W| − 1 is
 * below 1e-3·(200/400)⁴ = 6e-5 at f <= 20 Hz (test_weighting's bound), the
 * transient is down to e^{−1.78·10} = 2e-8 from the third window, and the
 * window sums are exact for whole periods. */
#define FS 400.0
#define DUR 200.0
static const double AMP[3] = {0.3, 0.5, 0.2}, FRQ[3] = {1.0, 2.4, 6.0}, OFF[3] = {0, 0, 9.81};

static double *sine(int a, size_t n)
{
    double *x = malloc(n * sizeof *x);
    for (size_t k = 0; k < n; k++) x[k] = OFF[a] + AMP[a] * sin(2 * M_PI * FRQ[a] * (double)k / FS);
    return x;
}

static double expected(int a)
{
    return AMP[a] * cabs(sky_weighting_eval(sky_comfort_weighting((sky_axis)a), FRQ[a])) / sqrt(2.0);
}

static void sine_closed_form(void **state)
{
    (void)state;
    size_t n = (size_t)(DUR * FS);
    double a95[3];
    for (int a = 0; a < 3; a++) {
        double *x = sine(a, n), series[64];
        sky_comfort_axis_result r;
        sky_error e;
        if (sky_comfort_signal(sky_comfort_weighting((sky_axis)a), FS, x, n, series, &r, &e)) fail_msg("%s", e.msg);
        assert_int_equal(r.nwin, 40);
        assert_close(r.a95, expected(a), 1e-4, 0);
        for (size_t k = 2; k < r.nwin; k++) assert_close(series[k], expected(a), 1e-4, 0);
        /* and against the digital response itself: the chain filter -> window -> RMS is exact
         * (transient 2e-8 from the third window on) */
        sky_wfilter *f;
        sky_wfilter_create(sky_comfort_weighting((sky_axis)a), FS, &f, NULL);
        double dig = AMP[a] * cabs(sky_wfilter_response(f, FRQ[a])) / sqrt(2.0);
        sky_wfilter_destroy(f);
        for (size_t k = 2; k < r.nwin; k++) assert_close(series[k], dig, 1e-7, 0);
        /* the whole-record RMS includes the first windows: between the min and max window */
        assert_true(r.rms > 0.9 * expected(a) && r.rms < 1.01 * expected(a));
        a95[a] = r.a95;
        free(x);
    }
    double want = 6 * sqrt(expected(0) * expected(0) + expected(1) * expected(1) + expected(2) * expected(2));
    assert_close(sky_comfort_nmv(a95[0], a95[1], a95[2]), want, 1e-4, 0);
    print_message("N_MV of the three sines: %.6f (closed form %.6f)\n", sky_comfort_nmv(a95[0], a95[1], a95[2]), want);
}

/* The streaming accumulator: any chunking, the same bits; counts; errors. */
static void axis_streaming(void **state)
{
    (void)state;
    size_t n = 12345;
    double *x = sine(1, n);
    for (size_t k = 0; k < n; k++) x[k] += 0.01 * sin(0.37 * (double)k * (double)k);
    sky_comfort_axis *a, *b;
    assert_int_equal(sky_comfort_axis_create(SKY_W_D, 500, &a, NULL), SKY_OK);
    assert_int_equal(sky_comfort_axis_create(SKY_W_D, 500, &b, NULL), SKY_OK);
    assert_true(isnan(sky_comfort_axis_rms(a)));
    double q;
    sky_error e;
    assert_int_equal(sky_comfort_axis_a95(a, &q, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "5 s"));
    assert_int_equal(sky_comfort_axis_push(a, x, n, NULL), SKY_OK);
    for (size_t k = 0, c = 1; k < n; k += c, c = c * 2 + 1)
        assert_int_equal(sky_comfort_axis_push(b, x + k, c < n - k ? c : n - k, NULL), SKY_OK);
    assert_int_equal(sky_comfort_axis_samples(a), n);
    assert_int_equal(sky_comfort_axis_windows(a), n / 2500);
    assert_int_equal(sky_comfort_axis_windows(b), n / 2500);
    assert_memory_equal(sky_comfort_axis_series(a), sky_comfort_axis_series(b), 4 * sizeof(double));
    assert_true(sky_comfort_axis_rms(a) == sky_comfort_axis_rms(b));
    double nanv = NAN;
    assert_int_equal(sky_comfort_axis_push(a, &nanv, 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "sample 12345"));
    sky_comfort_axis_destroy(a);
    sky_comfort_axis_destroy(b);
    sky_comfort_axis_destroy(NULL);
    /* below the filter's minimum rate */
    assert_int_equal(sky_comfort_axis_create(SKY_W_D, 150, &a, &e), SKY_EINVAL);
    assert_null(a);
    assert_non_null(strstr(e.msg, "200 Hz"));
    sky_comfort_axis_result r;
    assert_int_equal(sky_comfort_signal(SKY_W_B, 100, x, n, NULL, &r, &e), SKY_EINVAL);
    /* shorter than a window: no a95, not an error */
    assert_int_equal(sky_comfort_signal(SKY_W_D, 1000, x, 4999, NULL, &r, &e), SKY_OK);
    assert_int_equal(r.nwin, 0);
    assert_true(isnan(r.a95) && r.rms > 0);
    free(x);
}

/* --------------------------------------------------------------- Sperling */

/* A one-bin PSD: the trapezoid gives G_k Δf, so Wz = (2 (100 B(f_k))² G_k Δf)^0.15
 * to rounding (a few ε through pow). */
static void wz_psd_delta(void **state)
{
    (void)state;
    double f[11], g[11] = {0};
    for (int k = 0; k < 11; k++) f[k] = 0.5 * k;
    g[6] = 0.02;
    double wz;
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 1, &wz, NULL), SKY_OK);
    double b = 100 * sky_sperling_B(3.0, 1);
    assert_close(wz, pow(2 * b * b * 0.02 * 0.5, 0.15), 16 * EPS, 0);
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 0, &wz, NULL), SKY_OK);
    b = 100 * sky_sperling_B(3.0, 0);
    assert_close(wz, pow(2 * b * b * 0.02 * 0.5, 0.15), 16 * EPS, 0);
    /* zero PSD: Wz = 0 */
    g[6] = 0;
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 0, &wz, NULL), SKY_OK);
    assert_true(wz == 0);
    sky_error e;
    assert_int_equal(sky_sperling_wz_psd(f, g, 1, 0, &wz, &e), SKY_EINVAL);
    f[3] = f[2];
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 0, &wz, &e), SKY_EINVAL);
    f[3] = 1.5;
    g[4] = -1;
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 0, &wz, &e), SKY_EINVAL);
    g[4] = NAN;
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 0, &wz, &e), SKY_EINVAL);
    g[4] = 0;
    f[0] = -0.5;
    assert_int_equal(sky_sperling_wz_psd(f, g, 11, 0, &wz, &e), SKY_EINVAL);
}

/* Wz of a sine of amplitude A at a Welch bin centre f0 = k0 fs/N (k0 even, so
 * every segment of the 50 %-overlap Welch sees the same whole periods).  The
 * periodic Hann window puts the power A²/2 into bins k0−1, k0, k0+1 in the
 * ratio 1:4:1, so the estimate integrates B² to
 * I = (A²/2)[B²(f0−Δf) + 4B²(f0) + B²(f0+Δf)]/6 exactly (rounding: 1e-12);
 * the closed form Wz = (100 A B(f0))^0.3 differs from it only by the
 * curvature of B² over ±Δf, a relative error in Wz of 0.15·|I/I0 − 1| that
 * the test computes and allows (plus 1e-12). */
static void wz_sine(void **state)
{
    (void)state;
    const double fs = 256, A = 0.7;
    const int k0s[] = {20, 40, 80, 160};
    for (int lat = 0; lat <= 1; lat++)
        for (int i = 0; i < 4; i++) {
            size_t n = 2560 * 4;
            sky_welch_config c = sky_sperling_welch_config(fs, n);
            assert_int_equal(c.nperseg, 2048);                /* 10 s at 256 Hz = 2560 -> 2048 */
            assert_int_equal(c.noverlap, 1024);
            double df = fs / (double)c.nperseg, f0 = k0s[i] * df;
            double *x = malloc(n * sizeof *x);
            for (size_t k = 0; k < n; k++) x[k] = A * sin(2 * M_PI * f0 * (double)k / fs + 0.3);
            double wz;
            sky_error e;
            if (sky_sperling_wz_signal(x, n, fs, lat, &wz, &e)) fail_msg("%s", e.msg);
            double bm = sky_sperling_B(f0 - df, lat), b0 = sky_sperling_B(f0, lat), bp = sky_sperling_B(f0 + df, lat);
            double in = A * A / 2 * (bm * bm + 4 * b0 * b0 + bp * bp) / 6, in0 = A * A / 2 * b0 * b0;
            assert_close(wz, pow(2e4 * in, 0.15), 1e-12, 0);
            double closed = pow(100 * A * b0, 0.3);
            assert_close(wz, closed, 0.15 * fabs(in / in0 - 1) * 1.01 + 1e-12, 0);
            free(x);
        }
    sky_error e;
    double wz, x[4] = {0};
    assert_int_equal(sky_sperling_wz_signal(x, 1, 100, 0, &wz, &e), SKY_EINVAL);
    assert_int_equal(sky_sperling_wz_signal(x, 4, 0, 0, &wz, &e), SKY_EINVAL);
    /* the settings: nearest power of two to 10 s, capped by the signal */
    assert_int_equal(sky_sperling_welch_config(400, 100000).nperseg, 4096);
    assert_int_equal(sky_sperling_welch_config(1000, 100000).nperseg, 8192);
    assert_int_equal(sky_sperling_welch_config(400, 3000).nperseg, 2048);
    assert_int_equal(sky_sperling_welch_config(400, 2).nperseg, 2);
    assert_int_equal(sky_sperling_welch_config(400, 3000).window, SKY_WIN_HANN);
}

/* ----------------------------------------------------------- CSV reader */

static char *write_csv(const char *header, size_t n, double fs, int digits, const char *tail)
{
    size_t cap = 200 + n * 120 + (tail ? strlen(tail) : 0);
    char *buf = malloc(cap), *p = buf;
    p += sprintf(p, "%s\n", header);
    int ncol = 1;
    for (const char *c = header; *c; c++) ncol += *c == ',';
    for (size_t k = 0; k < n; k++) {
        p += sprintf(p, "%.*f", digits, (double)k / fs);
        for (int a = 0; a < ncol - 1; a++) {
            int ax = header[strlen("t_s,a") + 3 * a] - 'x';
            double off = ax >= 0 && ax < 3 ? OFF[ax] : 0, amp = ax >= 0 && ax < 3 ? AMP[ax] : 0;
            double frq = ax >= 0 && ax < 3 ? FRQ[ax] : 1;
            p += sprintf(p, ",%.17g", off + amp * sin(2 * M_PI * frq * (double)k / fs));
        }
        *p++ = '\n';
    }
    if (tail) p += sprintf(p, "%s", tail);
    *p = '\0';
    char *path = tu_write_temp(buf, ".csv");
    free(buf);
    return path;
}

/* sky_comfort_file on a CSV equals sky_comfort_signal on the same numbers
 * (printed with 17 digits: they round-trip), bit for bit; N_MV and the
 * lateral contribution; the CLI's JSON carries the same numbers. */
static void file_matches_signal(void **state)
{
    (void)state;
    size_t n = (size_t)(60 * FS);
    char *path = write_csv("t_s,ax,ay,az", n, FS, 6, NULL);
    sky_comfort_report *r;
    sky_error e;
    if (sky_comfort_file(path, 0, &r, &e)) fail_msg("%s", e.msg);
    assert_int_equal(r->info.n, n);
    assert_close(r->info.fs, FS, 1e-12, 0);
    assert_int_equal(r->nwin, 12);
    for (int a = 0; a < 3; a++) {
        assert_true(r->info.has[a]);
        double *x = sine(a, n), series[16];
        sky_comfort_axis_result s;
        assert_int_equal(sky_comfort_signal(sky_comfort_weighting((sky_axis)a), r->info.fs, x, n, series, &s, NULL), SKY_OK);
        assert_memory_equal(series, r->series[a], 12 * sizeof(double));
        assert_true(s.a95 == r->a95[a] && s.rms == r->rms[a]);
        double wz;
        assert_int_equal(sky_sperling_wz_signal(x, n, r->info.fs, a != 2, &wz, NULL), SKY_OK);
        assert_close(r->wz[a], wz, 1e-12, 0);
        free(x);
    }
    assert_close(r->nmv, sky_comfort_nmv(r->a95[0], r->a95[1], r->a95[2]), 2 * EPS, 0);
    assert_close(r->lateral, 6 * r->a95[1], 2 * EPS, 0);
    /* the command */
    char args[512];
    snprintf(args, sizeof args, "comfort %s --json", path);
    char *out = tu_run_ok(args);
    assert_close(tu_json_number(out, "nmv"), r->nmv, 1e-14, 0);
    assert_close(tu_json_number(out, "a95_y"), r->a95[1], 1e-14, 0);
    assert_close(tu_json_number(out, "rms_w_z"), r->rms[2], 1e-14, 0);
    assert_close(tu_json_number(out, "wz_x"), r->wz[0], 1e-14, 0);
    assert_close(tu_json_number(out, "lateral_6ay95"), r->lateral, 1e-14, 0);
    assert_int_equal((int)tu_json_number(out, "windows"), 12);
    assert_non_null(strstr(out, "\"series_x\": ["));
    free(out);
    /* text: the table and the series */
    snprintf(args, sizeof args, "comfort %s", path);
    out = tu_run_ok(args);
    assert_non_null(strstr(out, "N_MV = 6 sqrt"));
    assert_non_null(strstr(out, "t_start_s,ax_w,ay_w,az_w\n0,"));
    assert_non_null(strstr(out, "\n55,"));
    free(out);
    /* a plot */
    snprintf(args, sizeof args, "comfort %s --plot %s.png -o /dev/null", path, path);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "%s.png", path);
    assert_int_equal(access(args, F_OK), 0);
    unlink(args);
    sky_comfort_report_destroy(r);
    unlink(path);
    free(path);
}

/* Issue 11: accelerations whose squares overflow.  The same record times
 * 2^600 (printed with 17 digits: exact) must give 2^600 times the RMS, the
 * a_95 and the series exactly (the filter, the sums of squares and the
 * percentile are linear, and scaling by a power of two commutes with their
 * roundings), N_MV likewise to a few ulps (a hypot in place of the overflowing
 * squares), and Wz = (2 ∫ B² P df)^0.15 times 2^(0.3·600) = 2^180 to 8 ulps
 * (Welch sees the samples scaled by 2^-k, k the largest one's exponent, and
 * Wz is multiplied back by 2^(6·(k div 20))·exp2(0.3·(k mod 20)): pow, exp2
 * and the product each within an ulp, 0.3·(k mod 20) < 6 rounded by half an
 * ulp of 4, about 3 ulps of the factor).  Before: "percentile: value 0 is
 * NaN" (y² overflowed to inf, inf − inf in the compensated sum). */
static void huge_accelerations(void **state)
{
    (void)state;
    size_t n = (size_t)(12 * FS);
    char *buf[2];
    for (int v = 0; v < 2; v++) {
        char *b = malloc(200 + n * 120), *p = b;   /* rows of at most 11 + 3·26 bytes */
        p += sprintf(p, "t_s,ax,ay,az\n");
        for (size_t k = 0; k < n; k++) {
            p += sprintf(p, "%.6f", (double)k / FS);
            for (int a = 0; a < 3; a++) {
                double x = OFF[a] + AMP[a] * sin(2 * M_PI * FRQ[a] * (double)k / FS);
                p += sprintf(p, ",%.17g", v ? ldexp(x, 600) : x);
            }
            *p++ = '\n';
        }
        *p = '\0';
        buf[v] = tu_write_temp(b, ".csv");
        free(b);
    }
    sky_comfort_report *r[2];
    sky_error e;
    for (int v = 0; v < 2; v++)
        if (sky_comfort_file(buf[v], 0, &r[v], &e)) fail_msg("%s", e.msg);
    for (int a = 0; a < 3; a++) {
        assert_true(r[1]->rms[a] == ldexp(r[0]->rms[a], 600));
        assert_true(r[1]->a95[a] == ldexp(r[0]->a95[a], 600));
        for (size_t w = 0; w < r[0]->nwin; w++) assert_true(r[1]->series[a][w] == ldexp(r[0]->series[a][w], 600));
        assert_true(isfinite(r[1]->wz[a]));
        assert_close(r[1]->wz[a], ldexp(r[0]->wz[a], 180), 8 * EPS, 0);
    }
    assert_true(isfinite(r[1]->nmv));
    assert_close(r[1]->nmv, ldexp(r[0]->nmv, 600), 4 * EPS, 0);
    assert_true(r[1]->lateral == ldexp(r[0]->lateral, 600));
    for (int v = 0; v < 2; v++) {
        sky_comfort_report_destroy(r[v]);
        unlink(buf[v]);
        free(buf[v]);
    }
}

/* Only ay: no N_MV (NaN / null), the lateral contribution 6·a_Y95. */
static void lateral_only(void **state)
{
    (void)state;
    char *path = write_csv("t_s,ay", (size_t)(30 * 200), 200, 4, NULL);
    sky_comfort_report *r;
    sky_error e;
    if (sky_comfort_file(path, 200, &r, &e)) fail_msg("%s", e.msg);
    assert_true(!r->info.has[0] && r->info.has[1] && !r->info.has[2]);
    assert_true(isnan(r->nmv) && isnan(r->rms[0]) && r->series[0] == NULL);
    assert_close(r->lateral, 6 * r->a95[1], 2 * EPS, 0);
    /* the 2.4 Hz sine at 200 Hz: the closed form within the digital bound 1e-3 (f <= 20 Hz at 200 Hz) */
    assert_close(r->a95[1], expected(1), 1e-3, 0);
    sky_comfort_report_destroy(r);
    char args[512];
    snprintf(args, sizeof args, "comfort %s --json", path);
    char *out = tu_run_ok(args);
    assert_non_null(strstr(out, "\"nmv\": null"));
    assert_non_null(strstr(out, "\"series_x\": null"));
    free(out);
    unlink(path);
    free(path);
}

/* Accepted variants: CRLF, a byte-order mark, comments and blank lines, quoted
 * names in any order, time stamps rounded to 3 decimals at 300 Hz (steps of
 * 0.003 and 0.004 s: within the print rounding), --fs agreeing with them. */
static void reader_accepts(void **state)
{
    (void)state;
    char *buf = malloc(4 << 20), *p = buf;
    p += sprintf(p, "\xEF\xBB\xBF# recorded on the test track\r\n\r\n\"t_s\", \"az\" ,ax\r\n");
    for (int k = 0; k < 300 * 6; k++) {
        if (k == 100) p += sprintf(p, "# a comment in the data\r\n");
        p += sprintf(p, "%.3f, %.9g ,%.9g\r\n", k / 300.0, 9.81 + 0.1 * sin(k * 0.1), 0.2 * cos(k * 0.05));
    }
    char *path = tu_write_temp(buf, ".csv");
    sky_comfort_report *r;
    sky_error e;
    if (sky_comfort_file(path, 0, &r, &e)) fail_msg("%s", e.msg);
    assert_true(r->info.has[0] && !r->info.has[1] && r->info.has[2]);
    assert_int_equal(r->info.n, 1800);
    assert_close(r->info.fs, 1799 / 5.997, 1e-12, 0);
    sky_comfort_report_destroy(r);
    if (sky_comfort_file(path, 300, &r, &e)) fail_msg("%s", e.msg);
    assert_true(r->info.fs == 300);
    sky_comfort_report_destroy(r);
    unlink(path);
    free(path);
    free(buf);
}

/* Columns whose names carry a unit suffix comfort does not read (as in the CSV
 * of simulate --track: phi_rad, y_m, beta_rad, …) are skipped, unread (even a
 * non-number there): the figures are those of the file without them, bit for bit. */
static void reader_skips_unit_columns(void **state)
{
    (void)state;
    const int n = 200 * 12;
    char *a = malloc((size_t)n * 64 + 100), *b = malloc((size_t)n * 96 + 100), *pa = a, *pb = b;
    pa += sprintf(pa, "t_s,ay\n");
    pb += sprintf(pb, "t_s,phi_rad,ay,y_m,beta_rad,v_kmh\n");
    for (int k = 0; k < n; k++) {
        double y = 0.3 * sin(2 * M_PI * 2.4 * k / 200.0);
        pa += sprintf(pa, "%.3f,%.17g\n", k / 200.0, y);
        pb += sprintf(pb, "%.3f,%d,%.17g,%s,-1,50\n", k / 200.0, k, y, k == 7 ? "abc" : "0.5");
    }
    char *fa = tu_write_temp(a, ".csv"), *fb = tu_write_temp(b, ".csv");
    sky_comfort_report *ra, *rb;
    sky_error e;
    if (sky_comfort_file(fa, 0, &ra, &e) || sky_comfort_file(fb, 0, &rb, &e)) fail_msg("%s", e.msg);
    assert_true(!rb->info.has[0] && rb->info.has[1] && !rb->info.has[2]);
    assert_int_equal(rb->info.n, (size_t)n);
    assert_int_equal(rb->nwin, ra->nwin);
    assert_true(rb->rms[1] == ra->rms[1] && rb->a95[1] == ra->a95[1] && rb->wz[1] == ra->wz[1]);
    assert_memory_equal(rb->series[1], ra->series[1], ra->nwin * sizeof(double));
    sky_comfort_report_destroy(ra);
    sky_comfort_report_destroy(rb);
    unlink(fa); unlink(fb);
    free(fa); free(fb); free(a); free(b);
}

/* Every rejected input, with its line. */
static char *rows(const char *header, int n, double dt, const char *extra_at, int at)
{
    char *buf = malloc(200 + (size_t)n * 64), *p = buf;
    p += sprintf(p, "%s\n", header);
    for (int k = 0; k < n; k++) {
        if (k == at && extra_at) { p += sprintf(p, "%s\n", extra_at); continue; }
        p += sprintf(p, "%.6f,0.1,0.2\n", k * dt);
    }
    return buf;
}

static void reader_rejects(void **state)
{
    (void)state;
    /* line numbers: header is line 1, row k is line k + 2 */
    struct { char *text; double fs; int code; const char *needle; } c[] = {
        {strdup(""), 0, SKY_EPARSE, ":1: empty file"},
        {strdup("# only a comment\n\n"), 0, SKY_EPARSE, ":2: no header row"},
        {strdup("time,ax\n0,1\n"), 0, SKY_EPARSE, ":1: the first column must be t_s"},
        {strdup("t_s\n0\n"), 0, SKY_EPARSE, ":1: no acceleration column"},
        {strdup("t_s,ax,vx\n0,1,2\n"), 0, SKY_EPARSE, ":1: column 3 'vx' is not ax, ay or az"},
        /* unit-suffixed columns are skipped, but they are not accelerations */
        {strdup("t_s,phi_rad,y_m\n0,1,2\n"), 0, SKY_EPARSE, ":1: no acceleration column"},
        {strdup("t_s,ay_mps2\n0,1\n"), 0, SKY_EPARSE, ":1: column 2 'ay_mps2' is not ax, ay or az"},
        {strdup("t_s,ay,_rad\n0,1,2\n"), 0, SKY_EPARSE, ":1: column 3 '_rad' is not ax, ay or az"},
        {strdup("t_s,ay,ay\n0,1,2\n"), 0, SKY_EPARSE, ":1: column ay appears twice"},
        {strdup("t_s,ax,ay\n"), 0, SKY_EPARSE, ":1: header only"},
        {strdup("t_s,ax,ay\n0,1,2\n"), 0, SKY_EPARSE, ":2: only one data row"},
        {rows("t_s,ax,ay", 50, 0.005, "0.05,0.1", 10), 0, SKY_EPARSE, ":12: row has 2 fields, the header (line 1) has 3"},
        {rows("t_s,ax,ay", 50, 0.005, "0.05,abc,0.2", 10), 0, SKY_EPARSE, ":12: column 2 (ax): 'abc' is not a number"},
        {rows("t_s,ax,ay", 50, 0.005, "0.05,0.1,nan", 10), 0, SKY_EPARSE, ":12: column 3 (ay): 'nan' is not finite"},
        {rows("t_s,ax,ay", 50, 0.005, "0.05,-inf,0.1", 10), 0, SKY_EPARSE, ":12: column 2 (ax): '-inf' is not finite"},
        {rows("t_s,ax,ay", 50, 0.005, "0.05,1e999,0.1", 10), 0, SKY_EPARSE, ":12: column 2 (ax): '1e999' overflows"},
        {rows("t_s,ax,ay", 50, 0.005, "0.05,,0.1", 10), 0, SKY_EPARSE, ":12: column 2 (ax) is empty"},
        {rows("t_s,ax,ay", 50, 0.005, "0.045,0.1,0.1", 10), 0, SKY_EPARSE, ":12: time 0.045 s repeats"},
        {rows("t_s,ax,ay", 50, 0.005, "0.040,0.1,0.1", 10), 0, SKY_EPARSE, ":12: time 0.04 s is before"},
        {rows("t_s,ax,ay", 50, 0.005, "0.0505,0.1,0.1", 10), 0, SKY_EPARSE, ":12: irregular time step 0.0055 s"},
        {rows("t_s,ax,ay", 50, 0.005, "0.0600,0.1,0.1", 10), 0, SKY_EPARSE, ":12: gap in time: step 0.015 s is 3 times"},
        {rows("t_s,ax,ay", 50, 0.005, NULL, -1), 250, SKY_EPARSE, ":3: irregular time step 0.005 s: differs from 1/fs 0.004 s"},
        {rows("t_s,ax,ay", 800, 0.005, NULL, -1), 0, SKY_EDOMAIN, ":801: only 4 s of data (800 samples at 200 Hz)"},
        {rows("t_s,ax,ay", 2000, 0.01, NULL, -1), 0, SKY_EINVAL, ": ax: wd filter needs a sample rate of at least 200 Hz"},
    };
    size_t nc = sizeof c / sizeof c[0];
    for (size_t i = 0; i < nc; i++) {
        char *path = tu_write_temp(c[i].text, ".csv");
        sky_comfort_report *r = (sky_comfort_report *)1;
        sky_error e;
        int rc = sky_comfort_file(path, c[i].fs, &r, &e);
        if (rc != c[i].code) fail_msg("case %zu: code %d, want %d (%s)", i, rc, c[i].code, e.msg);
        assert_null(r);
        if (strncmp(e.msg, path, strlen(path)) != 0 || !strstr(e.msg, c[i].needle))
            fail_msg("case %zu: message '%s' lacks '%s%s'", i, e.msg, path, c[i].needle);
        /* and the command: exit 2, one line */
        char args[512];
        snprintf(args, sizeof args, "comfort %s%s", path, c[i].fs > 0 ? " --fs 250" : "");
        tu_run_fails(args, 2, c[i].needle);
        unlink(path);
        free(path);
        free(c[i].text);
    }
    sky_comfort_report *r;
    sky_error e;
    assert_int_equal(sky_comfort_file("/nonexistent/a.csv", 0, &r, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "cannot open"));
    assert_int_equal(sky_comfort_file("/dev/null", -1, &r, &e), SKY_EINVAL);
    assert_int_equal(sky_comfort_file("/dev/null", NAN, &r, &e), SKY_EINVAL);
    sky_comfort_report_destroy(NULL);
    sky_accel_close(NULL);
}

/* The reader's pass 2 in chunks of any size gives the rows in order. */
static void reader_chunks(void **state)
{
    (void)state;
    char *path = write_csv("t_s,az,ax", 1000, 400, 6, NULL);
    sky_accel_reader *rd;
    assert_int_equal(sky_accel_open(path, 0, &rd, NULL), SKY_OK);
    const sky_accel_info *in = sky_accel_reader_info(rd);
    assert_int_equal(in->n, 1000);
    assert_int_equal(in->last_line, 1001);
    double xa[7], za[7];
    double *const bufs[3] = {xa, NULL, za};
    size_t total = 0, got;
    do {
        assert_int_equal(sky_accel_read(rd, bufs, 7, &got, NULL), SKY_OK);
        for (size_t k = 0; k < got; k++) {   /* the writer's expressions, printed with 17 digits: exact */
            double kk = (double)(total + k);
            assert_true(xa[k] == OFF[0] + AMP[0] * sin(2 * M_PI * FRQ[0] * kk / 400));
            assert_true(za[k] == OFF[2] + AMP[2] * sin(2 * M_PI * FRQ[2] * kk / 400));
        }
        total += got;
    } while (got);
    assert_int_equal(total, 1000);
    double *const nob[3] = {NULL, NULL, NULL};
    sky_accel_close(rd);
    assert_int_equal(sky_accel_open(path, 0, &rd, NULL), SKY_OK);
    assert_int_equal(sky_accel_read(rd, nob, 7, &got, NULL), SKY_EINVAL);
    sky_accel_close(rd);
    unlink(path);
    free(path);
}

/* ------------------------------------------------------ `weighting` command */

/* CSV f_hz, re, im, mag, phase_deg: the numbers of sky_weighting_eval to the
 * printed 12 digits; the phase is one continuous branch (here: Annex B's
 * 157.6 deg at 0.1 Hz for Wd and −249.0 at 398 Hz). */
static void weighting_command(void **state)
{
    (void)state;
    char *out = tu_run_ok("weighting --name wd --log --fmin 0.1 --fmax 398.1071705534972 --points 37");
    char *line = strtok(out, "\n");
    assert_string_equal(line, "f_hz,re,im,mag,phase_deg");
    int k = 0;
    double first = 0, last = 0;
    while ((line = strtok(NULL, "\n"))) {
        double f, re, im, mag, ph;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf,%lf", &f, &re, &im, &mag, &ph), 5);
        assert_close(f, pow(10, (k - 10) / 10.0), 1e-11, 0);
        double complex h = sky_weighting_eval(SKY_W_D, f);
        assert_close(re, creal(h), 1e-11, 1e-11 * cabs(h));
        assert_close(im, cimag(h), 1e-11, 1e-11 * cabs(h));
        assert_close(mag, cabs(h), 1e-11, 0);
        if (k == 0) first = ph;
        last = ph;
        k++;
    }
    assert_int_equal(k, 37);
    assert_close(first, 157.6, 0, 0.05);
    assert_close(last, -249.0, 0, 0.05);
    free(out);
    char *tmp = tu_write_temp("", ".png");
    char args[512];
    snprintf(args, sizeof args, "weighting --name wb --log --plot %s -o /dev/null", tmp);
    free(tu_run_ok(args));
    FILE *f = fopen(tmp, "rb");
    unsigned char sig[8] = {0};
    assert_non_null(f);
    assert_int_equal(fread(sig, 1, 8, f), 8);
    fclose(f);
    assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
    unlink(tmp);
    free(tmp);
    tu_run_fails("weighting --name we", 2, "--name must be wb, wc, wd or wk");
    tu_run_fails("weighting --name none", 2, "--name must be wb, wc, wd or wk");
    tu_run_fails("weighting", 2, "needs --name");
    tu_run_fails("weighting --name wk --fmin 0", 2, "--fmin must be > 0 Hz");
    tu_run_fails("weighting --name wk --fmin 10 --fmax 5", 2, "must exceed --fmin");
    tu_run_fails("weighting --name wk --points 1", 2, "--points must be >= 2");
    tu_run_fails("weighting --name wk --plot x.gif", 2, "must end in .png");
    tu_run_fails("weighting --name wk extra", 2, "unexpected argument 'extra'");
    out = tu_run_ok("weighting --help");
    assert_non_null(strstr(out, "Example:"));
    free(out);
}

static void comfort_command_usage(void **state)
{
    (void)state;
    tu_run_fails("comfort", 2, "needs an ACCEL.csv");
    tu_run_fails("comfort a.csv --fs 0", 2, "--fs must be > 0 Hz");
    tu_run_fails("comfort a.csv --fs x", 2, "--fs");
    tu_run_fails("comfort /nonexistent/a.csv", 2, "cannot open");   /* bad input, as for every reader */
    char *out = tu_run_ok("comfort --help");
    assert_non_null(strstr(out, "Example:"));
    assert_non_null(strstr(out, "m/s^2"));
    free(out);
    out = tu_run_ok("--help");
    assert_non_null(strstr(out, "weighting"));
    assert_non_null(strstr(out, "comfort"));
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(percentile),        cmocka_unit_test(sine_closed_form), cmocka_unit_test(axis_streaming),
        cmocka_unit_test(wz_psd_delta),      cmocka_unit_test(wz_sine),          cmocka_unit_test(file_matches_signal),
        cmocka_unit_test(lateral_only),      cmocka_unit_test(reader_accepts),   cmocka_unit_test(reader_rejects),
        cmocka_unit_test(reader_skips_unit_columns),
        cmocka_unit_test(reader_chunks),     cmocka_unit_test(weighting_command),
        cmocka_unit_test(comfort_command_usage),
        cmocka_unit_test(huge_accelerations),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

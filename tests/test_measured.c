/* Measured track data (issue 10): PSD estimates integrated as bins, the
 * automatic table rule, spectra from arrays, and rms/map --profile against
 * the exact steady response of the profile itself. */
#include "testutil.h"
#include <fftw3.h>
#include <sys/resource.h>

#define PI 3.14159265358979323846

/* ---- the bins rule against scipy's QUADPACK ------------------------------ */

/* tests/data/bins_table.csv: 40 bins of 0.0125 cycle/m (two empty, one with a
 * line's power) as `skytrain psd` writes them.  Each bin's integral of |H|²
 * by QUADPACK to 1e-13 (tests/oracle/gen_bins.py), skytrain's adaptive
 * Gauss–Kronrod to 1e-12 over the whole band: 1e-10 relative leaves a factor
 * 100 for the rounding of 40 summed bins (seen: ~1e-13). */
static void bins_against_scipy(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/tests/data/bins_table.csv", tu_top());
    sky_spectrum *s;
    sky_error e;
    if (sky_spectrum_load_csv(path, 0, SKY_Q_CROSSLEVEL, &s, &e)) fail_msg("%s", e.msg);
    assert_int_equal(sky_spectrum_rule(s), SKY_TABLE_BINS);
    double edge0, dn, lo, hi;
    assert_int_equal(sky_spectrum_bins(s, &edge0, &dn), 40);
    assert_close(dn, 0.0125, 4 * EPS, 0);
    assert_close(edge0, 0.00625, 4 * EPS, 0);
    sky_spectrum_domain(s, &lo, &hi);
    assert_close(hi, 40.5 * 0.0125, 8 * EPS, 0);
    tu_table t = tu_load("bins_ref.txt");
    double worst = 0;
    for (size_t i = 0; i < t.nlines; i++) {
        double v, D, La, Lb, ref[5];
        if (sscanf(t.line[i], "%lf %lf %lf %lf %lf %lf %lf %lf %lf", &v, &D, &La, &Lb, &ref[0], &ref[1], &ref[2],
                   &ref[3], &ref[4]) != 9)
            fail_msg("bad line %zu of bins_ref.txt", i + 1);
        sky_track_input in;
        assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
        in.axle_spacing = La;
        in.bogie_spacing = Lb;
        sky_params p = sky_params_default();
        p.speed = v / 3.6;
        p.damping = D;
        sky_rms r;
        if (sky_rms_eval(&p, &in, &r, &e)) fail_msg("%s", e.msg);
        const double got[5] = {r.acc, r.phi, r.yc, r.acc_wd, r.wz};
        for (int c = 0; c < 5; c++) {
            double rel = fabs(got[c] - ref[c]) / ref[c];
            worst = fmax(worst, rel);
            if (!(rel <= 1e-10))
                fail_msg("v=%g D=%g La=%g output %d: %.15g vs scipy %.15g (rel %.2g)", v, D, La, c, got[c], ref[c],
                         rel);
        }
    }
    print_message("bins vs scipy: %zu cases, worst relative %.2g\n", t.nlines, worst);
    tu_table_free(&t);
    sky_spectrum_destroy(s);
}

/* The same table from arrays: the same spectrum bit for bit. */
static void from_arrays(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/tests/data/bins_table.csv", tu_top());
    sky_spectrum *a, *b;
    sky_error e;
    if (sky_spectrum_load_csv(path, 0, SKY_Q_CROSSLEVEL, &a, &e)) fail_msg("%s", e.msg);
    tu_table t = tu_load("bins_table.csv");   /* the header is one token line: skip it */
    double n[64], G[64];
    size_t m = 0;
    for (size_t i = 0; i < t.nlines; i++)
        if (sscanf(t.line[i], "%lf,%lf", &n[m], &G[m]) == 2) m++;
    tu_table_free(&t);
    assert_int_equal(m, 41);
    if (sky_spectrum_from_table("bins", n, G, m, SKY_Q_CROSSLEVEL, SKY_TABLE_AUTO, &b, &e)) fail_msg("%s", e.msg);
    assert_int_equal(sky_spectrum_rule(b), SKY_TABLE_BINS);
    for (int k = 0; k <= 4000; k++) {
        double x = 0.005 + k * (0.52 / 4000);
        double ga = sky_spectrum_eval(a, x), gb = sky_spectrum_eval(b, x);
        if (!(ga == gb || (isnan(ga) && isnan(gb)))) fail_msg("n = %g: %g vs %g", x, ga, gb);
    }
    /* piecewise constant: G at every point of bin k is row k's value */
    assert_true(sky_spectrum_eval(b, 12 * 0.0125 - 0.0062) == G[12]);
    assert_true(sky_spectrum_eval(b, 12 * 0.0125 + 0.0062) == G[12]);
    assert_true(isnan(sky_spectrum_eval(b, 0.006)));    /* below the first bin */
    assert_true(isnan(sky_spectrum_eval(b, 0.5066)));   /* above the last */
    /* the kinks are the 41 bin edges */
    double kink[41];
    assert_int_equal(sky_spectrum_kinks(b, kink, 41), 41);
    assert_close(kink[0], 0.00625, 4 * EPS, 0);
    assert_close(kink[40], 0.50625, 8 * EPS, 0);
    /* log-log asked for explicitly: the zero bins are refused, naming the row */
    sky_spectrum *c = NULL;
    assert_int_equal(sky_spectrum_from_table("bins", n, G, m, SKY_Q_CROSSLEVEL, SKY_TABLE_LOGLOG, &c, &e),
                     SKY_EPARSE);
    assert_non_null(strstr(e.msg, "bins:8: PSD must be > 0 for log-log interpolation"));
    assert_null(c);
    sky_spectrum_destroy(a);
    sky_spectrum_destroy(b);
}

/* Which rule the automatic choice takes, and the refusals of an explicit one. */
static void rules(void **state)
{
    (void)state;
    sky_spectrum *s;
    sky_error e;
    /* a published table, a few points a decade: log-log */
    const double n1[] = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2}, g1[] = {1e-3, 3e-4, 5e-5, 1e-5, 2e-6, 3e-7, 5e-8, 1e-8};
    assert_int_equal(sky_spectrum_from_table("pub", n1, g1, 8, SKY_Q_VERTICAL, SKY_TABLE_AUTO, &s, &e), SKY_OK);
    assert_int_equal(sky_spectrum_rule(s), SKY_TABLE_LOGLOG);
    assert_int_equal(sky_spectrum_bins(s, NULL, NULL), 0);
    assert_int_equal(sky_spectrum_kinks(s, NULL, 0), 8);
    sky_spectrum_destroy(s);
    /* uniform but only 7 rows: too few for an estimate, log-log */
    const double n2[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}, g2[] = {1, 1, 1, 1, 1, 1, 1, 1};
    assert_int_equal(sky_spectrum_from_table("u7", n2, g2, 7, SKY_Q_VERTICAL, SKY_TABLE_AUTO, &s, &e), SKY_OK);
    assert_int_equal(sky_spectrum_rule(s), SKY_TABLE_LOGLOG);
    sky_spectrum_destroy(s);
    /* 8 uniform rows from a whole multiple of the step: bins */
    assert_int_equal(sky_spectrum_from_table("u8", n2, g2, 8, SKY_Q_VERTICAL, SKY_TABLE_AUTO, &s, &e), SKY_OK);
    assert_int_equal(sky_spectrum_rule(s), SKY_TABLE_BINS);
    sky_spectrum_destroy(s);
    /* uniform from half a step (not an estimate's grid): log-log, unless asked */
    const double n3[] = {0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75};
    assert_int_equal(sky_spectrum_from_table("half", n3, g2, 8, SKY_Q_VERTICAL, SKY_TABLE_AUTO, &s, &e), SKY_OK);
    assert_int_equal(sky_spectrum_rule(s), SKY_TABLE_LOGLOG);
    sky_spectrum_destroy(s);
    /* bins asked for on a table that is not uniform: refused at the row */
    assert_int_equal(sky_spectrum_from_table("pub", n1, g1, 8, SKY_Q_VERTICAL, SKY_TABLE_BINS, &s, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "pub:3: n 0.05 is off the uniform step 0.01 of the bins (expected 0.03)"));
    /* the same through a CSV file, with its line */
    char *path = tu_write_temp("n_cpm,psd\n0.01,1e-3\n0.02,3e-4\n0.05,5e-5\n", ".csv");
    assert_int_equal(sky_spectrum_load_table(path, 0, SKY_Q_VERTICAL, SKY_TABLE_BINS, &s, &e), SKY_EPARSE);
    char want[512];
    snprintf(want, sizeof want, "%s:4: n 0.05 is off the uniform step", path);
    if (!strstr(e.msg, want)) fail_msg("'%s' lacks '%s'", e.msg, want);
    unlink(path);
    free(path);
    /* names of the rules */
    assert_int_equal(sky_table_rule_parse("bins"), SKY_TABLE_BINS);
    assert_int_equal(sky_table_rule_parse("loglog"), SKY_TABLE_LOGLOG);
    assert_int_equal(sky_table_rule_parse("auto"), SKY_TABLE_AUTO);
    assert_int_equal(sky_table_rule_parse("linear"), -1);
    assert_string_equal(sky_table_rule_name(SKY_TABLE_BINS), "bins");
}

/* ---- a measured-like profile and its exact response ------------------------ */

enum { NPROF = 80000 };            /* 20 km at 0.25 m */
static const double DX = 0.25;

/* left, right: ORE-low vertical on each rail (skytrain track's synthesis,
 * seed 7) plus a 0.3 mm harmonic of wavelength 2 m on the left rail. */
static char *write_profile(double *dz)
{
    sky_spectrum *s = tu_spectrum("ore-low-vertical");
    double lo, hi, *x = malloc(2 * NPROF * sizeof *x);
    sky_spectrum_band(s, &lo, &hi);
    sky_error e;
    if (sky_track_synthesize(s, 1.0, lo, hi, NPROF, DX, 7, 2, x, &e)) fail_msg("%s", e.msg);
    sky_spectrum_destroy(s);
    char tmpl[] = "/tmp/skytrain-measured-XXXXXX.csv";
    int fd = mkstemps(tmpl, 4);
    FILE *f = fdopen(fd, "w");
    fputs("x_m,left_m,right_m\n", f);
    for (size_t k = 0; k < NPROF; k++) {
        double xk = (double)k * DX, l = x[k] + 3e-4 * cos(2 * PI * xk / 2.0), r = x[NPROF + k];
        fprintf(f, "%.17g,%.17g,%.17g\n", xk, l, r);
        dz[k] = l - r;
    }
    fclose(f);
    free(x);
    return strdup(tmpl);
}

/* The steady response of the profile's periodic extension (exact for it):
 * β = Δz/(2a) by FFT, the four-axle average cos(πnL_a)cos(πnL_b), and the
 * cabin's transfer functions written out here from the equation of motion
 * ϕ'' + 2Dω0 ϕ' + ω0² ϕ = 2Dω0 β' − (ω0²/g) b β'', y_c = bβ + l_c ϕ,
 * a = y_c''; Parseval gives the RMS (one-sided: the Nyquist line once).
 * out: acc, phi, yc, acc_wd. */
static void exact_rms_n(const double *dz, size_t NPROF, double DX, double v, double out[4])
{
    const sky_params p = sky_params_default();
    double JB = p.inertia + p.mass * p.lc * p.lc, w0 = sqrt(p.mass * p.gravity * p.lc / JB), D = p.damping;
    size_t nf = NPROF / 2 + 1;
    double *in = fftw_malloc(NPROF * sizeof *in);
    fftw_complex *B = fftw_malloc(nf * sizeof *B);
    fftw_plan pl = fftw_plan_dft_r2c_1d(NPROF, in, B, FFTW_ESTIMATE);
    for (size_t k = 0; k < NPROF; k++) in[k] = dz[k] / (2 * p.a);
    fftw_execute(pl);
    double s2[4] = {0, 0, 0, 0};
    for (size_t k = 1; k < nf; k++) {
        double n = (double)k / (NPROF * DX), om = 2 * PI * v * n;
        double complex s = I * om, b = B[k] / NPROF;   /* fftw_complex is double complex here */
        double complex hphi = (2 * D * w0 * s - (w0 * w0 / p.gravity) * p.b * s * s) / (s * s + 2 * D * w0 * s + w0 * w0);
        double complex hyc = p.b + p.lc * hphi, ha = s * s * hyc;
        double geo = cos(PI * n * 2.0) * cos(PI * n * 6.0), w = (k == nf - 1) ? 1.0 : 2.0;
        double pw = w * geo * geo * (creal(b) * creal(b) + cimag(b) * cimag(b));
        double a2 = creal(ha) * creal(ha) + cimag(ha) * cimag(ha);
        s2[0] += a2 * pw;
        s2[1] += (creal(hphi) * creal(hphi) + cimag(hphi) * cimag(hphi)) * pw;
        s2[2] += (creal(hyc) * creal(hyc) + cimag(hyc) * cimag(hyc)) * pw;
        s2[3] += a2 * sky_weighting_mag2(SKY_W_D, v * n) * pw;   /* Wd: tests/test_weighting.c vs ISO 8041 */
    }
    for (int c = 0; c < 4; c++) out[c] = sqrt(s2[c]);
    fftw_destroy_plan(pl);
    fftw_free(in);
    fftw_free(B);
}

static void exact_rms(const double *dz, double v, double out[4]) { exact_rms_n(dz, NPROF, DX, v, out); }

/* Two independent rails of ORE-low vertical in the wavelength band lmin..lmax
 * on N samples at dx (skytrain track's synthesis): left[N], right[N]. */
static void rails(size_t N, double dx, double lmin, double lmax, uint64_t seed, double *lr)
{
    sky_spectrum *s = tu_spectrum("ore-low-vertical");
    sky_error e;
    if (sky_track_synthesize(s, 1.0, 1 / lmax, 1 / lmin, N, dx, seed, 2, lr, &e)) fail_msg("%s", e.msg);
    sky_spectrum_destroy(s);
}

/* Columns of `rms` CSV row i: 1 acc, 2 phi, 3 y, 4 acc_wd (the exact_rms order). */
static double rms_col(const char *csv, int i, int c) { return tu_csv_field(csv, i, c + 1); }

/* rms --profile within 1 % (the bar) of the exact response at 20, 50
 * and 80 km/h, for the default segment and 1024 … 8192: rms_acc and
 * rms_acc_wd always; rms_phi and rms_y wherever the coverage check is silent
 * (the resonance at least 8 bins up), and the check warns exactly where the
 * resonance is lower.  The log-log rule of before misses rms_acc by > 5 %. */
static void profile_exact(void **state)
{
    (void)state;
    double *dz = malloc(NPROF * sizeof *dz);
    char *path = write_profile(dz);
    const double speeds[3] = {20, 50, 80};
    double ex[3][4];
    for (int i = 0; i < 3; i++) exact_rms(dz, speeds[i] / 3.6, ex[i]);
    const size_t nps[] = {0, 1024, 2048, 4096, 8192};
    double worst = 0, worst_res = 0;
    sky_derived d;
    sky_params p0 = sky_params_default();
    assert_int_equal(sky_derive(&p0, &d, NULL), SKY_OK);
    double f0 = d.omega0 / (2 * PI);
    for (size_t j = 0; j < sizeof nps / sizeof nps[0]; j++) {
        char args[1400], *out, *err;
        size_t n = nps[j] ? nps[j] : 4096;   /* the default for 80 000 rows: rows/16 → 4096 */
        if (nps[j]) snprintf(args, sizeof args, "rms --profile %s --speeds 20:80:30 --nperseg %zu", path, nps[j]);
        else snprintf(args, sizeof args, "rms --profile %s --speeds 20:80:30", path);
        assert_int_equal(tu_run(args, &out, &err), 0);
        int warned_any = 0;
        for (int i = 0; i < 3; i++) {
            double nr = f0 / (speeds[i] / 3.6), bins = nr * (double)n * DX;
            int covered = bins >= 8;
            warned_any |= !covered;
            const int col[4] = {1, 2, 3, 4};
            for (int c = 0; c < 4; c++) {
                double got = tu_csv_field(out, i, col[c]), rel = fabs(got - ex[i][c]) / ex[i][c];
                int must = c == 0 || c == 3 || covered;
                if (must) worst = fmax(worst, rel);
                else worst_res = fmax(worst_res, rel);
                if (must && !(rel <= 0.01))
                    fail_msg("nperseg %zu, %g km/h, column %d: %.6g vs exact %.6g (%.2f %%)", n, speeds[i], col[c], got,
                             ex[i][c], 100 * rel);
            }
        }
        if (warned_any != (strstr(err, "warning: at") != NULL))
            fail_msg("nperseg %zu: coverage warning %s expected; stderr: '%s'", n, warned_any ? "" : "not", err);
        free(out);
        free(err);
    }
    /* the former rule, log-log between the bins, loses a line's power */
    char args[1400], *out;
    snprintf(args, sizeof args, "rms --profile %s --speeds 50:50:1 --psd-rule loglog", path);
    assert_int_equal(tu_run(args, &out, NULL), 0);
    double rel = fabs(tu_csv_field(out, 0, 1) - ex[1][0]) / ex[1][0];
    if (!(rel > 0.05)) fail_msg("log-log was expected > 5 %% off, is %.2f %%", 100 * rel);
    free(out);
    print_message("rms --profile vs exact: worst %.3f %% where checked; %.2f %% where the coverage check warns\n",
                  100 * worst, 100 * worst_res);
    /* map --profile gives rms's numbers (both print 12 digits) */
    char *o1, *o2;
    snprintf(args, sizeof args, "rms --profile %s --speeds 20:80:30", path);
    assert_int_equal(tu_run(args, &o1, NULL), 0);
    snprintf(args, sizeof args, "map --profile %s --speeds 20:80:30", path);
    assert_int_equal(tu_run(args, &o2, NULL), 0);
    for (int i = 0; i < 3; i++) {
        assert_close(tu_csv_field(o2, i, 1), tu_csv_field(o1, i, 1), 1e-9, 0);   /* rms_acc    */
        assert_close(tu_csv_field(o2, i, 2), tu_csv_field(o1, i, 4), 1e-9, 0);   /* rms_acc_wd */
    }
    free(o1);
    free(o2);
    unlink(path);
    free(path);
    free(dz);
}

/* A big noisy estimate: `psd --nperseg 32768` of the profile, 16385 bins,
 * integrated under both rules without a convergence failure. */
static void big_table(void **state)
{
    (void)state;
    double *dz = malloc(NPROF * sizeof *dz);
    char *path = write_profile(dz);
    char table[] = "/tmp/skytrain-measured-psd-XXXXXX.csv", args[1400], *out, *err;
    close(mkstemps(table, 4));
    /* the cross-level column alone, so that psd writes one PSD */
    char cl[] = "/tmp/skytrain-measured-cl-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(cl, 4), "w");
    fputs("x_m,crosslevel_m\n", f);
    for (size_t k = 0; k < NPROF; k++) fprintf(f, "%.17g,%.17g\n", (double)k * DX, dz[k]);
    fclose(f);
    snprintf(args, sizeof args, "psd %s --nperseg 32768 -o %s", cl, table);
    assert_int_equal(tu_run(args, NULL, NULL), 0);
    const char *rule[2] = {"bins", "loglog"};
    for (int r = 0; r < 2; r++) {
        snprintf(args, sizeof args, "rms --psd %s --psd-rule %s --speeds 5:100:5", table, rule[r]);
        int st = tu_run(args, &out, &err);
        if (st != 0) fail_msg("%s: exit %d: %s", rule[r], st, err);
        for (int i = 0; i < 20; i++) assert_true(isfinite(tu_csv_field(out, i, 1)) && tu_csv_field(out, i, 1) > 0);
        free(out);
        free(err);
    }
    unlink(table);
    unlink(cl);
    unlink(path);
    free(path);
    free(dz);
}

/* --psd-rule takes three words; a bins table asked of a published one fails
 * naming FILE:LINE (exit 2, nothing written). */
static void cli_rules(void **state)
{
    (void)state;
    char *err, args[1400];
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --psd-rule linear", NULL, &err), 2);
    assert_string_equal(err, "skytrain: rms: --psd-rule must be auto, bins or loglog (got 'linear')\n");
    free(err);
    char *path = tu_write_temp("n_cpm,psd\n0.01,1e-3\n0.02,3e-4\n0.05,5e-5\n", ".csv");
    char outp[] = "/tmp/skytrain-measured-out-XXXXXX";
    assert_non_null(mkdtemp(outp));
    snprintf(args, sizeof args, "rms --psd %s --psd-rule bins -o %s/r.csv", path, outp);
    assert_int_equal(tu_run(args, NULL, &err), 2);
    char want[600];
    snprintf(want, sizeof want, "skytrain: rms: %s:4: n 0.05 is off the uniform step 0.01 of the bins", path);
    if (strncmp(err, want, strlen(want)) != 0) fail_msg("'%s' does not start with '%s'", err, want);
    free(err);
    snprintf(args, sizeof args, "%s/r.csv", outp);
    assert_int_equal(access(args, F_OK), -1);
    rmdir(outp);
    unlink(path);
    free(path);
}

/* What users bring, each against an exact reference:
 * - a coarse profile: 1 m sampling (ORE-low, 2-80 m), rms --profile within
 *   1 % of its exact response at 20, 50, 80 km/h (acc, acc_wd; y and phi where
 *   the resonance is 8 bins up);
 * - the same profile written as "x [km];left [mm];right [mm]" with decimal
 *   commas: the same figures to 1e-9 (print rounding of 17 digits and the
 *   unit conversions are far below it);
 * - picked by columns: --column left,right and FILE:left,right give the
 *   default's bytes. */
static void coarse_and_formats(void **state)
{
    (void)state;
    enum { N = 20000 };
    const double dx = 1.0;
    double *lr = malloc(2 * N * sizeof *lr), dz[N];
    rails(N, dx, 2.0, 80.0, 11, lr);
    char plain[] = "/tmp/skytrain-measured-plain-XXXXXX.csv", odd[] = "/tmp/skytrain-measured-odd-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(plain, 4), "w"), *g = fdopen(mkstemps(odd, 4), "w");
    fputs("x_m,left_m,right_m\n", f);
    fputs("x [km];Left [mm];RIGHT [mm]\n", g);
    for (size_t k = 0; k < N; k++) {
        fprintf(f, "%.17g,%.17g,%.17g\n", (double)k * dx, lr[k], lr[N + k]);
        char row[256];
        snprintf(row, sizeof row, "%.17g;%.17g;%.17g\n", (double)k * dx / 1000, lr[k] * 1000, lr[N + k] * 1000);
        for (char *c = row; *c; c++) if (*c == '.') *c = ',';
        fputs(row, g);
        dz[k] = lr[k] - lr[N + k];
    }
    fclose(f);
    fclose(g);
    sky_derived d;
    sky_params p0 = sky_params_default();
    assert_int_equal(sky_derive(&p0, &d, NULL), SKY_OK);
    double f0 = d.omega0 / (2 * PI);
    char args[1400], *a, *b, *c, *err;
    snprintf(args, sizeof args, "rms --profile %s --speeds 20:80:30", plain);
    assert_int_equal(tu_run(args, &a, &err), 0);
    /* 20 000 rows: nperseg 1024 (rows/16 = 1250) */
    const double speeds[3] = {20, 50, 80};
    double worst = 0;
    for (int i = 0; i < 3; i++) {
        double ex[4];
        exact_rms_n(dz, N, dx, speeds[i] / 3.6, ex);
        int covered = f0 / (speeds[i] / 3.6) * 1024 * dx >= 8;
        for (int col = 0; col < 4; col++) {
            double got = rms_col(a, i, col), rel = fabs(got - ex[col]) / ex[col];
            if (col == 0 || col == 3 || covered) {
                worst = fmax(worst, rel);
                if (!(rel <= 0.01))
                    fail_msg("1 m profile, %g km/h, column %d: %.6g vs exact %.6g (%.2f %%)", speeds[i], col + 1, got,
                             ex[col], 100 * rel);
            }
        }
    }
    print_message("1 m profile vs exact: worst %.3f %%\n", 100 * worst);
    snprintf(args, sizeof args, "rms --profile %s --speeds 20:80:30", odd);
    assert_int_equal(tu_run(args, &b, NULL), 0);
    for (int i = 0; i < 3; i++)
        for (int col = 0; col < 5; col++) assert_close(tu_csv_field(b, i, col + 1), tu_csv_field(a, i, col + 1), 1e-9, 0);
    snprintf(args, sizeof args, "rms --profile %s:left,right --speeds 20:80:30", plain);
    assert_int_equal(tu_run(args, &c, NULL), 0);
    assert_string_equal(c, a);
    free(c);
    snprintf(args, sizeof args, "rms --profile %s --column LEFT,Right --speeds 20:80:30", plain);
    assert_int_equal(tu_run(args, &c, NULL), 0);
    assert_string_equal(c, a);
    free(a);
    free(b);
    free(c);
    free(err);
    unlink(plain);
    unlink(odd);
    free(lr);
}

/* A jittered x: the 20 km profile of wavelengths 8-300 m synthesised at
 * 0.05 m, sampled every 0.25 m ± one fine step (±20 % of the step, a fixed
 * pattern); the reader resamples it onto the uniform grid by linear
 * interpolation, whose error for a shift δ ≤ 0.2 dx of content at n <= 1/8
 * cycle/m is below δ(dx − δ)/2 · (2πn)² = 0.3 % of its amplitude: rms
 * --profile within 1 % of the exact response of the uniform samples, and a
 * note on stderr names the jitter. */
static void jittered(void **state)
{
    (void)state;
    enum { NF = 400000, STEP = 5, N = NF / STEP };
    double *lr = malloc(2 * (size_t)NF * sizeof *lr), *dz = malloc(N * sizeof *dz);
    rails(NF, 0.05, 8.0, 300.0, 5, lr);
    char path[] = "/tmp/skytrain-measured-jit-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(path, 4), "w");
    fputs("x_m,left_m,right_m\n", f);
    uint64_t lcg = 1;
    for (size_t k = 0; k < N; k++) {
        size_t j = k * STEP;
        lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
        if (k > 0 && k + 1 < N) j = j + (size_t)((lcg >> 33) % 3) - 1;   /* -1, 0, +1 fine steps at random */
        fprintf(f, "%.17g,%.17g,%.17g\n", (double)j * 0.05, lr[j], lr[NF + j]);
        dz[k] = lr[k * STEP] - lr[NF + k * STEP];
    }
    fclose(f);
    char args[1400], *out, *err;
    snprintf(args, sizeof args, "rms --profile %s --speeds 20:80:30", path);
    assert_int_equal(tu_run(args, &out, &err), 0);
    if (!strstr(err, "jitter")) fail_msg("no note on the jitter: '%s'", err);
    const double speeds[3] = {20, 50, 80};
    double worst = 0;
    for (int i = 0; i < 3; i++) {
        double ex[4];
        exact_rms_n(dz, N, 0.25, speeds[i] / 3.6, ex);
        for (int col = 0; col < 4; col++) {
            double got = rms_col(out, i, col), rel = fabs(got - ex[col]) / ex[col];
            worst = fmax(worst, rel);
            if (!(rel <= 0.01))
                fail_msg("jittered, %g km/h, column %d: %.6g vs exact %.6g (%.2f %%)", speeds[i], col + 1, got, ex[col],
                         100 * rel);
        }
    }
    print_message("jittered profile vs exact: worst %.3f %%\n", 100 * worst);
    free(out);
    free(err);
    unlink(path);
    free(lr);
    free(dz);
}

/* A long gap splits the record into two pieces; the Welch estimate averages
 * the segments of both: equal to the segment-weighted mean of the two pieces'
 * own estimates (each from its own file) to 2e-11 (the CSV's 12 significant
 * digits, three values of them in the mean). */
static void pieces(void **state)
{
    (void)state;
    enum { N1 = 5000, GAP = 40, N2 = 3000 };
    double *lr = malloc(2 * (N1 + GAP + N2) * sizeof *lr);
    rails(N1 + GAP + N2, 0.25, 0.5, 80.0, 3, lr);
    char all[] = "/tmp/skytrain-measured-gap-XXXXXX.csv", p1[] = "/tmp/skytrain-measured-p1-XXXXXX.csv",
         p2[] = "/tmp/skytrain-measured-p2-XXXXXX.csv";
    FILE *fa = fdopen(mkstemps(all, 4), "w"), *f1 = fdopen(mkstemps(p1, 4), "w"), *f2 = fdopen(mkstemps(p2, 4), "w");
    fputs("x_m,crosslevel_m\n", fa);
    fputs("x_m,crosslevel_m\n", f1);
    fputs("x_m,crosslevel_m\n", f2);
    for (size_t k = 0; k < N1 + GAP + N2; k++) {
        double x = (double)k * 0.25, v = lr[k] - lr[N1 + GAP + N2 + k];
        if (k < N1) fprintf(f1, "%.17g,%.17g\n", x, v);
        if (k >= N1 + GAP) fprintf(f2, "%.17g,%.17g\n", x, v);
        if (k >= N1 && k < N1 + GAP) fprintf(fa, "%.17g,\n", x);   /* 40 empty samples: a long gap */
        else fprintf(fa, "%.17g,%.17g\n", x, v);
    }
    fclose(fa);
    fclose(f1);
    fclose(f2);
    char args[1400], *pa, *q1, *q2, *err;
    snprintf(args, sizeof args, "psd %s --nperseg 512", all);
    assert_int_equal(tu_run(args, &pa, &err), 0);
    if (!strstr(err, "gap")) fail_msg("no note on the gap: '%s'", err);
    snprintf(args, sizeof args, "psd %s --nperseg 512", p1);
    assert_int_equal(tu_run(args, &q1, NULL), 0);
    snprintf(args, sizeof args, "psd %s --nperseg 512", p2);
    assert_int_equal(tu_run(args, &q2, NULL), 0);
    /* segments of 512 at a hop of 256: (N - 512)/256 + 1 */
    double k1 = (N1 - 512) / 256 + 1, k2 = (N2 - 512) / 256 + 1;
    for (int r = 1; r < 257; r++) {
        double want = (k1 * tu_csv_field(q1, r, 1) + k2 * tu_csv_field(q2, r, 1)) / (k1 + k2);
        assert_close(tu_csv_field(pa, r, 0), tu_csv_field(q1, r, 0), 1e-12, 0);
        assert_close(tu_csv_field(pa, r, 1), want, 2e-11, 0);
    }
    free(pa);
    free(q1);
    free(q2);
    free(err);
    unlink(all);
    unlink(p1);
    unlink(p2);
    free(lr);
}

/* ---- cost before the first byte (issue 11) ------------------------------ */

/* A file of ncol signal columns c0_mm.. and nrow rows, value (3r + 7c) % 10
 * mm (and the same columns' values into want[c·nrow + r] in m, for the
 * columns c < nwant). */
static char *grid_file(size_t ncol, size_t nrow, double *want, size_t nwant)
{
    char tmpl[] = "/tmp/skytrain-measured-wide-XXXXXX.csv";
    int fd = mkstemps(tmpl, 4);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs("x_m", f);
    for (size_t c = 0; c < ncol; c++) fprintf(f, ",c%zu_mm", c);
    fputc('\n', f);
    for (size_t r = 0; r < nrow; r++) {
        fprintf(f, "%zu", r);
        for (size_t c = 0; c < ncol; c++) {
            int v = (int)((3 * r + 7 * c) % 10);
            fputc(',', f);
            fputc('0' + v, f);
            if (c < nwant) want[c * nrow + r] = v / 1000.0;   /* the reader's mm → m */
        }
        fputc('\n', f);
    }
    assert_int_equal(fclose(f), 0);
    return strdup(tmpl);
}

/* The PSDs sky_measure_run gives for the named columns equal sky_welch's
 * one-call estimate of the same samples bit for bit (the same segments and
 * sums, pushed in other blocks). */
static void expect_columns(const char *path, const char *const *names, const size_t *idx, size_t k,
                           const double *want, size_t nrow, size_t nperseg)
{
    sky_measure_request q = sky_measure_default();
    q.columns = names;
    q.ncolumns = k;
    q.welch.nperseg = nperseg;
    q.welch.noverlap = nperseg / 2;
    sky_measure *m;
    sky_error e;
    if (sky_measure_run(path, &q, &m, &e)) fail_msg("%s", e.msg);
    assert_int_equal(sky_measure_nseries(m), k);
    sky_welch_config cfg = q.welch;
    cfg.fs = 1.0;   /* dx = 1 m */
    size_t nf = nperseg / 2 + 1;
    double *ref = malloc(nf * sizeof *ref);
    for (size_t i = 0; i < k; i++) {
        if (sky_welch_estimate(&cfg, want + idx[i] * nrow, nrow, ref, &e)) fail_msg("%s", e.msg);
        assert_memory_equal(sky_measure_psd(m, i), ref, nf * sizeof *ref);
    }
    free(ref);
    sky_measure_destroy(m);
}

/* One column of 10^5: the block holds that column only (it was 10^5 × 65536
 * doubles, 52 GB: "out of memory"); and many columns at once: blocks of
 * fewer rows (1025 columns: 8184 rows within 64 MB), the same numbers. */
static void wide_files(void **state)
{
    (void)state;
    size_t nrow = 40;
    double *want = malloc(100000 * sizeof *want);
    char *path = grid_file(100000, nrow, want, 1);
    const char *one[] = {"c0"};
    size_t i0[] = {0};
    expect_columns(path, one, i0, 1, want, nrow, 16);
    unlink(path);
    free(path);
    free(want);
    /* 1025 columns of 8200 rows: two blocks, the second of 16 rows */
    nrow = 8200;
    want = malloc(1025 * nrow * sizeof *want);
    path = grid_file(1025, nrow, want, 1025);
    sky_measure_request q = sky_measure_default();
    q.welch.nperseg = 512;
    q.welch.noverlap = 256;
    sky_measure *m;
    sky_error e;
    if (sky_measure_run(path, &q, &m, &e)) fail_msg("%s", e.msg);
    assert_int_equal(sky_measure_nseries(m), 1025);
    sky_welch_config cfg = q.welch;
    double ref[257];
    for (size_t c = 0; c < 1025; c += 256) {   /* columns 0, 256, …, 1024 */
        if (sky_welch_estimate(&cfg, want + c * nrow, nrow, ref, &e)) fail_msg("%s", e.msg);
        assert_memory_equal(sky_measure_psd(m, c), ref, sizeof ref);
    }
    sky_measure_destroy(m);
    unlink(path);
    free(path);
    free(want);
}

/* A segment longer than the file can hold: no plan is made (it took 1.97 GB
 * and 7.8 s at nperseg 10^8), the count of samples is reported, and an error
 * in the rows still comes first. */
static void segment_beyond_file(void **state)
{
    (void)state;
    char *path = tu_write_temp("x_m,crosslevel_mm\n0,1\n1,2\n2,3\n3,4\n", ".csv");
    sky_measure_request q = sky_measure_default();
    q.welch.nperseg = 100000000;
    q.welch.noverlap = 0;
    sky_measure *m = (sky_measure *)&m;
    sky_error e;
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    long before = ru.ru_maxrss;
    assert_int_equal(sky_measure_run(path, &q, &m, &e), SKY_EINVAL);
    getrusage(RUSAGE_SELF, &ru);
    assert_null(m);
    char want[300];
    snprintf(want, sizeof want, "%s: 4 samples, fewer than one segment (--nperseg 100000000)", path);
    assert_string_equal(e.msg, want);
    print_message("  nperseg 1e8 on 4 rows: peak RSS %ld KiB before, %ld KiB after\n", before, ru.ru_maxrss);
    /* the window and FFTW arrays of 10^8 points alone are 1.6 GB: the peak would grow by that */
    assert_true(ru.ru_maxrss < before + 256 * 1024);
    unlink(path);
    free(path);
    path = tu_write_temp("x_m,crosslevel_mm\n0,1\n1,2\n2,-inf\n3,4\n", ".csv");
    assert_int_equal(sky_measure_run(path, &q, &m, &e), SKY_EPARSE);
    snprintf(want, sizeof want, "%s:4: column 2 (crosslevel): '-inf' is not finite", path);
    assert_string_equal(e.msg, want);
    unlink(path);
    free(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bins_against_scipy), cmocka_unit_test(from_arrays), cmocka_unit_test(rules),
        cmocka_unit_test(profile_exact),      cmocka_unit_test(big_table),   cmocka_unit_test(cli_rules),
        cmocka_unit_test(coarse_and_formats), cmocka_unit_test(jittered),    cmocka_unit_test(pieces),
        cmocka_unit_test(wide_files),         cmocka_unit_test(segment_beyond_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

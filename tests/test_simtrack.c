/* simulate --track at any sampling (issue 10, item 4): the band-limited
 * resampling of sky_track_simulate and the program against the exact
 * steady-state response of tests/oracle/gen_simtrack.py. */
#include "testutil.h"
#include <sys/stat.h>

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/skytrain-simtrack-XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

/* A one-column profile in memory (caller frees data). */
static sky_profile column_profile(const char *name, size_t n, double dx, double *data)
{
    static char *names[1];
    names[0] = (char *)name;
    sky_profile p = {0};
    p.n = n;
    p.ncols = 1;
    p.x0 = 0;
    p.dx = dx;
    p.names = names;
    p.data = data;
    return p;
}

/* A harmonic with a whole number of periods over the record's period n dx is
 * band-limited and periodic: the resampled β, β' and β'' must be the sampled
 * closed forms (A/2a) cos, −ω (A/2a) sin, −ω² (A/2a) cos, to FFT rounding.
 * FFTW's error is O(ε log2 N) of the signal's norm (Frigo & Johnson 2005),
 * spread over all bins; a derivative multiplies bin k by ω_k^q, so the
 * rounding of the top bins grows with the band limit ω_top = 2π v/(2dx):
 * we allow 64 ε log2 M of the amplitude times ω_top^q (q the order).
 * The harmonics: an ordinary one, one at 0.9 of the Nyquist, and the Nyquist
 * itself (n even, cos(πj) on the samples: the band-limited cosine). */
static void derivatives_exact(void **state)
{
    (void)state;
    const size_t n = 2000;
    const double dx = 0.25, P = (double)n * dx, A = 1e-3;
    const size_t ks[3] = {123, 900, 1000};
    double *z = malloc(n * sizeof *z);
    for (int i = 0; i < 3; i++) {
        const double th = ks[i] == n / 2 ? 0.0 : 0.7, nk = (double)ks[i] / P;
        for (size_t j = 0; j < n; j++) z[j] = A * cos(2 * M_PI * (double)((ks[i] * j) % n) / (double)n + th);
        sky_profile prof = column_profile("crosslevel", n, dx, z);
        sky_params p = sky_params_default();
        p.speed = 50 / 3.6;
        sky_track_run r;
        sky_error e;
        if (sky_track_simulate(&p, &prof, 0, 0, 200, &r, &e)) fail_msg("%s", e.msg);
        /* the grid: at least 200 Hz and 4 samples per period of v/(2dx) */
        assert_true(r.fs >= 200 && r.fs >= 4 * p.speed / (2 * dx));
        assert_close(r.f_top, p.speed / (2 * dx), 1e-15, 0);
        const double w = 2 * M_PI * nk * p.speed, amp = A / (2 * p.a);
        const double M = P / (p.speed * r.dt), tol = 64 * EPS * log2(M) * amp, wt = 2 * M_PI * r.f_top;
        double worst[3] = {0, 0, 0};
        /* the phase from integers: n_k x = k_i (i0 + k)/M on the grid x = (i0 + k) P/M, so the
         * reference carries no rounding of a large phase */
        const unsigned long long Mi = (unsigned long long)llround(M), i0 = (unsigned long long)llround(r.x_first / (P / M));
        for (size_t k = 0; k < r.rows; k++) {
            double ph = 2 * M_PI * (double)((ks[i] * (i0 + k)) % Mi) / (double)Mi + th;
            worst[0] = fmax(worst[0], fabs(r.beta[k] - amp * cos(ph)));
            worst[1] = fmax(worst[1], fabs(r.dbeta[k] + w * amp * sin(ph)));
            worst[2] = fmax(worst[2], fabs(r.ddbeta[k] + w * w * amp * cos(ph)));
        }
        print_message("k = %zu (%.4g Hz, fs %.5g Hz): |err| beta %.2g, beta' %.2g (/w_top), beta'' %.2g (/w_top^2); "
                      "tol %.2g\n", ks[i], w / (2 * M_PI), r.fs, worst[0], worst[1] / wt, worst[2] / (wt * wt), tol);
        assert_true(worst[0] <= tol);
        assert_true(worst[1] <= tol * wt);
        assert_true(worst[2] <= tol * wt * wt);
        sky_track_run_free(&r);
    }
    free(z);
}

/* The axle/bogie average of a harmonic e^{2πinx} over x ± L_b/2 ± L_a/2 is
 * the harmonic times cos(πnL_a)cos(πnL_b), exactly; here the half spacings
 * (1 m, 3 m, 4 m) are not whole numbers of the 0.3 m samples, so a linear
 * interpolation would be off by O((πn dx)²).  Both the native-grid β
 * (sky_track_beta) and the resampled one (sky_track_simulate).  Tolerance
 * as in derivatives_exact. */
static void axle_average_exact(void **state)
{
    (void)state;
    const size_t n = 3000;
    const double dx = 0.3, P = (double)n * dx, A = 1e-3, La = 2, Lb = 6;
    const double nk = 137 / P, th = 0.3;
    double *d = malloc(2 * n * sizeof *d);
    for (size_t j = 0; j < n; j++) {
        d[j] = A * cos(2 * M_PI * (double)((137 * j) % n) / (double)n + th);    /* left; the phase from integers */
        d[n + j] = 0;                                             /* right */
    }
    static char *names[2] = {"left", "right"};
    sky_profile prof = {0};
    prof.n = n;
    prof.ncols = 2;
    prof.dx = dx;
    prof.names = names;
    prof.data = d;
    sky_params p = sky_params_default();
    const double g = cos(M_PI * nk * La) * cos(M_PI * nk * Lb), amp = A / (2 * p.a) * g;
    assert_true(fabs(g) > 0.3);   /* the averaging changes the amplitude visibly */
    double *beta, x0;
    size_t nb;
    assert_int_equal(sky_track_beta(&prof, p.a, La, Lb, &beta, &nb, &x0, NULL), SKY_OK);
    assert_close(x0, 4.2, 0, 1e-12);   /* ceil(4 m / 0.3 m) samples in */
    double tol = 64 * EPS * log2((double)n) * A / (2 * p.a), worst = 0;
    for (size_t k = 0; k < nb; k++)   /* sample 14 + k */
        worst = fmax(worst, fabs(beta[k] - amp * cos(2 * M_PI * (double)((137 * (14 + k)) % n) / (double)n + th)));
    print_message("native grid: |err| %.2g (tol %.2g)\n", worst, tol);
    assert_true(worst <= tol);
    free(beta);
    sky_track_run r;
    sky_error e;
    if (sky_track_simulate(&p, &prof, La, Lb, 200, &r, &e)) fail_msg("%s", e.msg);
    worst = 0;
    const double h = p.speed * r.dt;
    const unsigned long long M = (unsigned long long)llround(P / h), i0 = (unsigned long long)llround(r.x_first / h);
    for (size_t k = 0; k < r.rows; k++)
        worst = fmax(worst, fabs(r.beta[k] - amp * cos(2 * M_PI * (double)((137 * (i0 + k)) % M) / (double)M + th)));
    tol = 64 * EPS * log2(P / (p.speed * r.dt)) * A / (2 * p.a);
    print_message("resampled: |err| %.2g (tol %.2g)\n", worst, tol);
    assert_true(worst <= tol);
    /* the rows are the positions whose four axles lie on the record */
    assert_true(r.x_first >= 4.0 - 1e-9 && r.x_first < 4.0 + p.speed * r.dt);
    double x_end = r.x_first + (double)(r.rows - 1) * p.speed * r.dt;
    assert_true(x_end <= (double)(n - 1) * dx - 4.0 + 1e-9 && x_end > (double)(n - 1) * dx - 4.0 - p.speed * r.dt);
    sky_track_run_free(&r);
    free(d);
}

/* A record whose ends do not meet (a trend, a cant change): a line is taken
 * out before the FFT and added back exactly (SKY_TRACK_END_STEPS), instead of
 * becoming a jump of the periodic extension.  A harmonic whose end samples are
 * equal (θ = πk/n: its step across the join is zero, like its neighbours'
 * mean departure), plus a 50 mm ramp: the rule's line is then exactly the
 * ramp, and β, β', β'' are the harmonic's plus the ramp's own (line/(2a),
 * slope·v/(2a), 0), to rounding (64 ε log2 M of the largest term, as above). */
static void trend_is_not_a_jump(void **state)
{
    (void)state;
    const size_t n = 4000, k = 321;
    const double dx = 0.5, P = (double)n * dx, A = 1e-3, ramp = 0.05, th = M_PI * (double)k / (double)n;
    double *zh = malloc(n * sizeof *zh), *zr = malloc(n * sizeof *zr);
    for (size_t j = 0; j < n; j++) {
        zh[j] = A * cos(2 * M_PI * (double)((k * j) % n) / (double)n + th);
        zr[j] = zh[j] + ramp * (double)j / (double)(n - 1);
    }
    assert_true(fabs(zh[n - 1] - zh[0]) < 1e-18);
    sky_profile ph = column_profile("crosslevel", n, dx, zh), pr = ph;
    pr.data = zr;
    sky_params p = sky_params_default();
    sky_track_run a, b;
    sky_error e;
    if (sky_track_simulate(&p, &ph, 2, 6, 200, &a, &e) || sky_track_simulate(&p, &pr, 2, 6, 200, &b, &e))
        fail_msg("%s", e.msg);
    assert_int_equal(a.rows, b.rows);
    const double h = p.speed * a.dt, slope = ramp / ((double)(n - 1) * dx), wt = 2 * M_PI * a.f_top;
    const double tol = 64 * EPS * log2(P / h) * (A + ramp) / (2 * p.a);
    double worst[3] = {0, 0, 0};
    for (size_t i = 0; i < a.rows; i++) {
        double x = a.x_first + (double)i * h;
        worst[0] = fmax(worst[0], fabs(b.beta[i] - a.beta[i] - slope * x / (2 * p.a)));
        worst[1] = fmax(worst[1], fabs(b.dbeta[i] - a.dbeta[i] - slope * p.speed / (2 * p.a)));
        worst[2] = fmax(worst[2], fabs(b.ddbeta[i] - a.ddbeta[i]));
    }
    print_message("ramp: |err| beta %.2g, beta' %.2g (/w_top), beta'' %.2g (/w_top^2); tol %.2g\n", worst[0],
                  worst[1] / wt, worst[2] / (wt * wt), tol);
    assert_true(worst[0] <= tol && worst[1] <= tol * wt && worst[2] <= tol * wt * wt);
    sky_track_run_free(&a);
    sky_track_run_free(&b);
    free(zh);
    free(zr);
    /* the program: the 0.25 m test profile plus a 20 mm cross-level ramp over its 3 km gives the
     * same rms_acc (the ramp's own acceleration is only the decaying start-up of the constant roll
     * offset 2Dω0β'/ω0² it asks for, e^{-Dω0 t} ≤ e^{-2.6} by the settled part and 1e-5 of
     * the signal there); taken as periodic as it stands, it was 25 % high */
    char path[512], args[2048];
    snprintf(path, sizeof path, "%s/ramp.csv", tmpdir);
    snprintf(args, sizeof args, "%s/tests/data/simtrack_p025.csv", tu_top());
    FILE *in = fopen(args, "r"), *out = fopen(path, "w");
    char line[256];
    assert_non_null(fgets(line, sizeof line, in));
    fputs(line, out);
    while (fgets(line, sizeof line, in)) {
        double x, l, r;
        if (sscanf(line, "%lf,%lf,%lf", &x, &l, &r) != 3) fail_msg("bad line %s", line);
        fprintf(out, "%.9g,%.17g,%.17g\n", x, l + 0.02 * x / 3000, r);
    }
    fclose(in);
    fclose(out);
    snprintf(args, sizeof args, "simulate --track %s/tests/data/simtrack_p025.csv --speed 80 --json", tu_top());
    char *j0 = tu_run_ok(args);
    snprintf(args, sizeof args, "simulate --track %s --speed 80 --json", path);
    char *j1 = tu_run_ok(args);
    assert_close(tu_json_number(j1, "rms_acc"), tu_json_number(j0, "rms_acc"), 1e-5, 0);
    assert_close(tu_json_number(j1, "rms_acc_wd"), tu_json_number(j0, "rms_acc_wd"), 1e-5, 0);
    free(j0);
    free(j1);
}

/* sky_sim_track (a β series at its own step, no resampling) at a coarse step:
 * 6 samples per period (ωΔt = π/3), where the fourth-order differences it
 * used to take were (ωΔt)⁴/90 = 1.3 % low in β''.  The steady acceleration's
 * amplitude and phase, fitted over 200 whole periods (exact for a sampled
 * sinusoid), against H_aβ(jω)·A.  What remains is the first-order hold of the
 * states at Δt: the piecewise-linear β differs from the sinusoid by up to
 * 1 − sinc²(ωΔt/2) = 9 %, but the states enter a_CG only through
 * 2Dω0 l_c (w₂ + cβ), 2.9e-4 of b r ω² β here: ≤ 3e-5; bound 1e-4. */
static void sim_track_coarse_exact(void **state)
{
    (void)state;
    const size_t n = 6000, k = 1000;
    const double dt = 0.01, A = 2e-3, w = 2 * M_PI * (double)k / ((double)n * dt);
    double *beta = malloc(n * sizeof *beta), *acc = malloc(n * sizeof *acc);
    for (size_t j = 0; j < n; j++) beta[j] = A * cos(2 * M_PI * (double)((k * j) % n) / (double)n);
    sky_params p = sky_params_default();
    assert_int_equal(sky_sim_track(&p, beta, n, dt, NULL, acc, NULL, NULL), SKY_OK);
    sky_derived d;
    sky_response r;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, SKY_OUT_ACC, NULL), SKY_OK);
    double complex H = sky_response_eval(&r, w) * A, fit = 0;
    /* acc[o] is sample o + 2; the last 1200 samples (200 periods), from t = 47.96 s on */
    size_t o0 = n - 4 - 1200;
    for (size_t o = o0; o < o0 + 1200; o++) {
        double ph = 2 * M_PI * (double)((k * (o + 2)) % n) / (double)n;
        fit += acc[o] * (cos(ph) - I * sin(ph)) * (2.0 / 1200);
    }
    print_message("coarse step: fitted %.8g%+.8gi, H A %.8g%+.8gi (|err| %.2g relative)\n", creal(fit), cimag(fit),
                  creal(H), cimag(H), cabs(fit - H) / cabs(H));
    assert_true(cabs(fit - H) <= 1e-4 * cabs(H));
    free(beta);
    free(acc);
}

/* RMS over the settled part (last 90 % of the time span) of CSV column col. */
static double csv_settled_rms(const char *path, int col, size_t *rows)
{
    size_t len;
    char *b = tu_read_file(path, &len);
    if (!b) fail_msg("cannot read %s", path);
    size_t cap = 1 << 16, m = 0;
    double *t = malloc(cap * sizeof *t), *y = malloc(cap * sizeof *y);
    char *line = strchr(b, '\n') + 1;
    while (line && *line) {
        if (m == cap) { cap *= 2; t = realloc(t, cap * sizeof *t); y = realloc(y, cap * sizeof *y); }
        char *p = line;
        t[m] = strtod(p, &p);
        for (int i = 0; i < col; i++) p = strchr(p, ',') + 1;
        y[m++] = strtod(p, NULL);
        line = strchr(line, '\n');
        if (line) line++;
    }
    double ta = t[0] + 0.1 * (t[m - 1] - t[0]), s2 = 0;
    size_t cnt = 0;
    for (size_t k = 0; k < m; k++)
        if (t[k] >= ta) { s2 += y[k] * y[k]; cnt++; }
    free(t); free(y); free(b);
    *rows = m;
    return sqrt(s2 / (double)cnt);
}

/* The program against the exact steady-state response (gen_simtrack.py): a
 * 3 km left/right profile (ORE B176 low per rail, a 0.3 mm 2 m harmonic on
 * the left) at 0.25 m and at 1 m, 20 … 120 km/h.  Bound: 1 % (the issue's).
 * What remains between the two: the cabin's start-up from rest, which decays
 * as e^{−Dω0 t} (Dω0 = 0.36 1/s) and is excluded with the first 10 % of the
 * run (≥ 7 s, so ≤ e^{−2.6} of the initial mismatch, and that mismatch sits
 * at f0 where the acceleration is small); the digital Wd filter against the
 * analog weighting (within a small part of the ISO 8041 tolerance where the
 * acceleration's power is); for a_y95, EN 12299 windows of round(5 fs)
 * samples against exact 5 s windows, and the 95th percentile of 16 … 96
 * values.  Observed: RMS figures within 0.14 %, a_y95 within 0.8 %. */
static void oracle(void **state)
{
    (void)state;
    tu_table ref = tu_load("simtrack_ref.txt");
    assert_int_equal(ref.nlines, 8);
    double worst_rms = 0, worst_a95 = 0;
    for (size_t i = 0; i < ref.nlines; i++) {
        char file[64];
        double kmh, acc, phi, yc, wd, a95;
        int nwin;
        if (sscanf(ref.line[i], "%63s %lf %lf %lf %lf %lf %lf %d", file, &kmh, &acc, &phi, &yc, &wd, &a95, &nwin) != 8)
            fail_msg("bad reference line %s", ref.line[i]);
        char args[1024], csv[512];
        snprintf(args, sizeof args, "simulate --track %s/tests/data/%s --speed %g --json", tu_top(), file, kmh);
        char *out = tu_run_ok(args);
        double got[5] = {tu_json_number(out, "rms_acc"), tu_json_number(out, "rms_phi"), tu_json_number(out, "rms_y_cg"),
                         tu_json_number(out, "rms_acc_wd"), tu_json_number(out, "a_y95")};
        double want[5] = {acc, phi, yc, wd, a95};
        const char *what[5] = {"rms_acc", "rms_phi", "rms_y_cg", "rms_acc_wd", "a_y95"};
        for (int q = 0; q < 5; q++) {
            double rel = got[q] / want[q] - 1;
            print_message("%s %g km/h %-10s %.6g exact %.6g (%+.3f %%)\n", file, kmh, what[q], got[q], want[q], 100 * rel);
            if (q < 4) worst_rms = fmax(worst_rms, fabs(rel)); else worst_a95 = fmax(worst_a95, fabs(rel));
            assert_close(got[q], want[q], 0.01, 0);
        }
        /* n_mv_lateral = 6 a_y95; as many 5 s windows as the exact 5 s split, or one more:
         * EN 12299 windows of round(5 fs) samples may be up to 0.5/fs shorter than 5 s */
        assert_close(tu_json_number(out, "n_mv_lateral"), 6 * got[4], 1e-14, 0);
        size_t nw = 1;
        for (const char *p = strstr(out, "\"rms_5s\": [") + 11; *p && *p != ']'; p++) nw += *p == ',';
        assert_true(nw == (size_t)nwin || nw == (size_t)nwin + 1);
        /* the CSV's ay over the same window: the same number to its print rounding (12 digits) */
        snprintf(csv, sizeof csv, "%s/s.csv", tmpdir);
        snprintf(args, sizeof args, "simulate --track %s/tests/data/%s --speed %g -o %s", tu_top(), file, kmh, csv);
        free(tu_run_ok(args));
        size_t rows;
        double r_csv = csv_settled_rms(csv, 1, &rows);
        assert_int_equal(rows, (size_t)tu_json_number(out, "steps"));
        assert_close(r_csv, got[0], 1e-10, 0);
        assert_close(r_csv, acc, 0.01, 0);
        /* rms_y_cg is the RMS of the CSV's y_cg_m (the CG's displacement, not
         * y_joint_m, the joint's), to the same print rounding */
        assert_close(csv_settled_rms(csv, 6, &rows), got[2], 1e-10, 0);
        free(out);
    }
    print_message("worst: RMS figures %.3f %%, a_y95 %.3f %%\n", 100 * worst_rms, 100 * worst_a95);
    tu_table_free(&ref);
}

/* The CSV is an acceleration record comfort reads: t_s, ay and columns with
 * a unit suffix it skips; its sample count and rate are the run's. */
static void csv_for_comfort(void **state)
{
    (void)state;
    char args[1024], csv[512];
    snprintf(csv, sizeof csv, "%s/c.csv", tmpdir);
    snprintf(args, sizeof args, "simulate --track %s/tests/data/simtrack_p100.csv --speed 50 -o %s", tu_top(), csv);
    free(tu_run_ok(args));
    size_t len;
    char *b = tu_read_file(csv, &len);
    const char *hdr = "t_s,ay,phi_rad,phidot_radps,y_joint_m,ydot_joint_mps,y_cg_m,beta_rad\n";
    assert_true(strncmp(b, hdr, strlen(hdr)) == 0);
    /* y_joint_m = b beta, y_cg_m = b beta + l_c phi (b 0.6 m, l_c 2 m), to the 12-digit print */
    for (int row = 0; row < 2000; row += 500) {
        double phi = tu_csv_field(b, row, 2), y = tu_csv_field(b, row, 4), yc = tu_csv_field(b, row, 6),
               beta = tu_csv_field(b, row, 7);
        assert_close(y, 0.6 * beta, 1e-11, 0);
        assert_close(yc, 0.6 * beta + 2 * phi, 1e-11, 1e-15);
    }
    free(b);
    snprintf(args, sizeof args, "simulate --track %s/tests/data/simtrack_p100.csv --speed 50 --json", tu_top());
    char *js = tu_run_ok(args);
    snprintf(args, sizeof args, "comfort %s --json", csv);
    char *cj = tu_run_ok(args);
    assert_close(tu_json_number(cj, "samples"), tu_json_number(js, "steps"), 0, 0);
    assert_close(tu_json_number(cj, "fs_hz"), tu_json_number(js, "fs"), 1e-9, 0);
    free(js);
    free(cj);
}

/* Warnings (stderr, exit 0) when the profile cannot resolve what is asked. */
static void band_warnings(void **state)
{
    (void)state;
    struct { double dx, len, kmh; const char *needle; } cases[] = {
        {10, 3000, 20, "below the cabin resonance 0.2878 Hz"},
        {2, 3000, 20, "below the end of the Wd plateau (2 Hz)"},
        {0.25, 60, 120, "shorter than two periods of the cabin resonance"},
    };
    for (int i = 0; i < 3; i++) {
        char path[512], args[1024];
        snprintf(path, sizeof path, "%s/w%d.csv", tmpdir, i);
        FILE *f = fopen(path, "w");
        fprintf(f, "x_m,crosslevel_m\n");
        size_t n = (size_t)(cases[i].len / cases[i].dx) + 1;
        for (size_t k = 0; k < n; k++) fprintf(f, "%.6g,%.6g\n", (double)k * cases[i].dx, 1e-3 * sin(0.37 * (double)k));
        fclose(f);
        snprintf(args, sizeof args, "simulate --track %s --speed %g --json", path, cases[i].kmh);
        char *out, *err;
        int st = tu_run(args, &out, &err);
        if (st != 0) fail_msg("%s: exit %d: %s", args, st, err);
        if (!strstr(err, cases[i].needle) || strncmp(err, "skytrain: simulate: warning: ", 29) != 0)
            fail_msg("%s: stderr lacks '%s': %s", args, cases[i].needle, err);
        if (i == 2) {   /* 1.6 s of run: no complete 5 s window in the settled part */
            if (!strstr(err, "shorter than one EN 12299 window (5 s): a_y95, n_mv_lateral are null"))
                fail_msg("%s: no window warning: %s", args, err);
            assert_non_null(strstr(out, "\"a_y95\": null, \"n_mv_lateral\": null, \"rms_5s\": []"));
        }
        free(out);
        free(err);
    }
    /* a well-resolved profile: no warning */
    char args[1024], *out, *err;
    snprintf(args, sizeof args, "simulate --track %s/tests/data/simtrack_p025.csv --speed 50 --json", tu_top());
    assert_int_equal(tu_run(args, &out, &err), 0);
    assert_string_equal(err, "");
    free(out);
    free(err);
}

/* Bad input: one line naming the file (and line), status 2, no output file. */
static void bad_input(void **state)
{
    (void)state;
    char path[512], args[2048], outp[512];
    snprintf(path, sizeof path, "%s/nocol.csv", tmpdir);
    FILE *f = fopen(path, "w");
    fputs("# no cross-level here\nx_m,height_m\n0,1\n1,2\n2,3\n", f);
    fclose(f);
    snprintf(outp, sizeof outp, "%s/none.csv", tmpdir);
    snprintf(args, sizeof args, "simulate --track %s --speed 50 -o %s", path, outp);
    char want[600];
    snprintf(want, sizeof want, "%s:2: needs a 'crosslevel' column or 'left' and 'right' columns", path);
    tu_run_fails(args, 2, want);
    struct stat sb;
    assert_true(stat(outp, &sb) != 0);
    snprintf(path, sizeof path, "%s/short.csv", tmpdir);
    f = fopen(path, "w");
    fputs("x_m,crosslevel_m\n0,1\n1,2\n2,3\n", f);
    fclose(f);
    snprintf(args, sizeof args, "simulate --track %s --speed 50 -o %s", path, outp);
    tu_run_fails(args, 2, "the profile (2 m) is not longer than the vehicle's axle span (8 m)");
    assert_true(stat(outp, &sb) != 0);
    snprintf(args, sizeof args, "simulate --track %s/tests/data/simtrack_p100.csv --speed 0", tu_top());
    tu_run_fails(args, 2, "--track needs --speed > 0");
    /* 0.5 mm samples at 120 km/h: the rate rule asks 133 kHz, above what the Wd filter takes */
    snprintf(path, sizeof path, "%s/fine.csv", tmpdir);
    f = fopen(path, "w");
    fputs("x_m,crosslevel_m\n", f);
    for (int k = 0; k < 20000; k++) fprintf(f, "%.4f,%.6g\n", k * 0.0005, 1e-4 * sin(0.01 * k));
    fclose(f);
    snprintf(args, sizeof args, "simulate --track %s --speed 120 --json -o %s", path, outp);
    tu_run_fails(args, 2, "at 120 km/h its 0.0005 m samples need 133333 Hz (4 per period of their band limit 33333.3 Hz), "
                          "above the 100000 Hz the Wd filter takes: use samples of at least 0.000666667 m for --json");
    assert_true(stat(outp, &sb) != 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(derivatives_exact), cmocka_unit_test(axle_average_exact), cmocka_unit_test(trend_is_not_a_jump),
        cmocka_unit_test(sim_track_coarse_exact), cmocka_unit_test(oracle),
        cmocka_unit_test(csv_for_comfort),   cmocka_unit_test(band_warnings),      cmocka_unit_test(bad_input),
    };
    return cmocka_run_group_tests_name("simtrack", tests, setup, teardown);
}

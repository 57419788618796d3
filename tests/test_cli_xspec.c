/* skytrain csd and tfestimate end to end: columns and units, against scipy
 * (tests/data/csd_ref.txt, tests/oracle/gen_csd.py) and against a system
 * with a known transfer function; bad input (one line, exit 2, no output
 * left behind); the simulation's own output fed back. */
#include "testutil.h"
#include <complex.h>
#include <sys/stat.h>

TU_SCRATCH_GROUP("xspec")

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Values of a "signal NAME LEN v..." line of a reference file. */
static double *ref_signal(const tu_table *t, const char *name, size_t *n)
{
    char key[80];
    snprintf(key, sizeof key, "signal %s ", name);
    for (size_t i = 0; i < t->nlines; i++)
        if (strncmp(t->line[i], key, strlen(key)) == 0) {
            char *p = t->line[i] + strlen(key), *end;
            *n = strtoul(p, &end, 10);
            double *v = malloc(*n * sizeof *v);
            for (size_t k = 0; k < *n; k++) v[k] = strtod(end, &end);
            return v;
        }
    fail_msg("signal %s not in reference data", name);
    return NULL;
}

/* The 9 × nfreq values of the case line that starts with "case NAME ". */
static double *ref_case(const tu_table *t, const char *name, size_t nf)
{
    char key[200];
    snprintf(key, sizeof key, "case %s ", name);
    for (size_t i = 0; i < t->nlines; i++)
        if (strncmp(t->line[i], key, strlen(key)) == 0) {
            char *p = t->line[i];
            for (int f = 0; f < 14; f++) p = strchr(p, ' ') + 1;   /* 'case' + 13 fields (1 piece) */
            double *v = malloc(9 * nf * sizeof *v);
            for (size_t k = 0; k < 9 * nf; k++) v[k] = strtod(p, &p);
            return v;
        }
    fail_msg("case %s not in reference data", name);
    return NULL;
}

/* csd and tfestimate against scipy on the oracle's x / fir pair written as a
 * time series (t_s = k s: fs = 1 Hz) and as a distance series (x_m = 0.5 k:
 * fs = 2 samples/m, densities halved, frequencies doubled).  The CSV prints
 * 12 significant digits: 5e-12 relative per number; tolerances as in
 * test_welch (RTOL 1e-10 against √(Pxx Pyy) per bin plus 1e-10 of its peak),
 * which the printing stays far inside. */
static void against_scipy(void **state)
{
    (void)state;
    tu_table t = tu_load("csd_ref.txt");
    size_t n, n2;
    double *x = ref_signal(&t, "x", &n), *y = ref_signal(&t, "fir", &n2);
    assert_int_equal(n, n2);
    const size_t nf = 129;
    double *v = ref_case(&t, "x_fir_hann_constant_mean_256_128_p1", nf);
    for (int axis = 0; axis < 2; axis++) {
        char path[512], args[1024];
        snprintf(path, sizeof path, "%s/pair%d.csv", dir, axis);
        FILE *f = fopen(path, "w");
        fprintf(f, axis ? "x [m],x,FIR\n" : "t_s,x,FIR\n");
        for (size_t k = 0; k < n; k++) fprintf(f, "%.17g,%.17g,%.17g\n", axis ? 0.5 * (double)k : (double)k, x[k], y[k]);
        fclose(f);
        double fs = axis ? 2.0 : 1.0;
        snprintf(args, sizeof args, "csd %s --x X --y fir", path);
        char *out = tu_run_ok(args);
        const char *hdr = axis ? "n_cpm,csd_re,csd_im,coherence\n" : "f_hz,csd_re,csd_im,coherence\n";
        assert_memory_equal(out, hdr, strlen(hdr));
        double peak = 0;
        for (size_t k = 0; k < nf; k++) peak = fmax(peak, sqrt(v[k] * v[nf + k]) / fs);
        for (size_t k = 0; k < nf; k++) {
            double g = sqrt(v[k] * v[nf + k]) / fs, tol = 1e-10 * g + 1e-10 * peak;
            assert_close(tu_csv_field(out, (int)k, 0), (double)k * fs / 256.0, 1e-15, 0);
            assert_close(tu_csv_field(out, (int)k, 1), v[2 * nf + k] / fs, 0, tol);
            assert_close(tu_csv_field(out, (int)k, 2), v[3 * nf + k] / fs, 0, tol);
            /* coherence: dimensionless, the same on either axis */
            assert_close(tu_csv_field(out, (int)k, 3), v[4 * nf + k], 1e-10, 4e-10 * sqrt(v[4 * nf + k]));
        }
        free(out);
        snprintf(args, sizeof args, "tfestimate %s --input x --output fir", path);
        out = tu_run_ok(args);
        hdr = axis ? "n_cpm,h1_re,h1_im,h1_mag,h1_phase_deg,h2_re,h2_im,coherence\n"
                   : "f_hz,h1_re,h1_im,h1_mag,h1_phase_deg,h2_re,h2_im,coherence\n";
        assert_memory_equal(out, hdr, strlen(hdr));
        for (size_t k = 1; k < nf; k++) {
            double complex h1 = CMPLX(v[5 * nf + k], v[6 * nf + k]), h2 = CMPLX(v[7 * nf + k], v[8 * nf + k]);
            double r = sqrt(v[nf + k] / v[k]), coh = v[4 * nf + k];
            double t1 = 1e-10 * (cabs(h1) + r), t2 = 1e-10 * (cabs(h2) + r) / coh;
            assert_close(tu_csv_field(out, (int)k, 1), creal(h1), 0, t1);
            assert_close(tu_csv_field(out, (int)k, 2), cimag(h1), 0, t1);
            assert_close(tu_csv_field(out, (int)k, 3), cabs(h1), 0, t1);
            /* phase in degrees: δφ ≤ |δH|/|H| rad */
            assert_close(tu_csv_field(out, (int)k, 4), carg(h1) * 180.0 / M_PI, 0, t1 / cabs(h1) * 180.0 / M_PI + 1e-9);
            assert_close(tu_csv_field(out, (int)k, 5), creal(h2), 0, t2);
            assert_close(tu_csv_field(out, (int)k, 6), cimag(h2), 0, t2);
            assert_close(tu_csv_field(out, (int)k, 7), coh, 1e-10, 4e-10 * sqrt(coh));
        }
        free(out);
    }
    free(v);
    free(x);
    free(y);
    tu_table_free(&t);
}

/* The model of docs/model.md in closed form, written here from the paper's
 * formulas (not the library's): ω0² = m g l_c / J_B, J_B = J_C + m l_c²,
 * κ = ω0²/g, H_ϕβ(s) = (2Dω0 s − κ b s²)/(s² + 2Dω0 s + ω0²),
 * H_aβ(s) = s² (b + l_c H_ϕβ(s)). */
static double complex h_acc_beta(double f)
{
    const double m = 5000, Jc = 10000, lc = 2, b = 0.6, D = 0.2, g = 9.81;
    double Jb = Jc + m * lc * lc, w0sq = m * g * lc / Jb, w0 = sqrt(w0sq), kappa = w0sq / g;
    double complex s = 2.0 * M_PI * f * I;
    double complex hphi = (2 * D * w0 * s - kappa * b * s * s) / (s * s + 2 * D * w0 * s + w0sq);
    return s * s * (b + lc * hphi);
}

/* The CSV of tfestimate on the known system: H1, H2 and the model columns
 * against the closed form at bins 1..K (bounds as explained above). */
static void check_known(const char *out, size_t N, double dt, size_t K, int axis, double v)
{
    const char *hdr = axis ? "n_cpm,h1_re,h1_im,h1_mag,h1_phase_deg,h2_re,h2_im,coherence,model_re,model_im\n"
                           : "f_hz,h1_re,h1_im,h1_mag,h1_phase_deg,h2_re,h2_im,coherence,model_re,model_im\n";
    assert_memory_equal(out, hdr, strlen(hdr));
    double hmax = cabs(h_acc_beta((double)K / ((double)N * dt)));
    for (size_t k = 1; k <= K; k++) {
        double fk = (double)k / ((double)N * dt);
        double complex H = h_acc_beta(fk);
        assert_close(tu_csv_field(out, (int)k, 0), axis ? fk / v : fk, 1e-12, 0);
        assert_close(tu_csv_field(out, (int)k, 1), creal(H), 0, 1e-9 * hmax);
        assert_close(tu_csv_field(out, (int)k, 2), cimag(H), 0, 1e-9 * hmax);
        assert_close(tu_csv_field(out, (int)k, 5), creal(H), 0, 1e-9 * hmax);
        assert_close(tu_csv_field(out, (int)k, 6), cimag(H), 0, 1e-9 * hmax);
        assert_close(tu_csv_field(out, (int)k, 7), 1.0, 1e-9, 0);
        /* the model columns: the library's H against the closed form (12 digits
         * printed; over distance f = v n adds the rounding of x = v t in km) */
        assert_close(tu_csv_field(out, (int)k, 8), creal(H), 0, 1e-10 * cabs(H));
        assert_close(tu_csv_field(out, (int)k, 9), cimag(H), 0, 1e-10 * cabs(H));
    }
}

/* A known system: β(t) a sum of sines at bins 1..K of a 1024-sample period
 * (dt = 0.01 s), ay the exact steady-state response Σ A_k |H| sin(ω t + φ_k
 * + ∠H).  With a boxcar window, no detrend and whole periods per segment,
 * Y = H X exactly in every bin, so H1 = H2 = H and the coherence is 1, to
 * the rounding of the FFTs and the 17-digit input (≲ 1e-13 relative to
 * max|H|; bound 1e-9 of max|H| covers the 12-digit CSV output too). */
static void known_system(void **state)
{
    (void)state;
    const size_t N = 1024, periods = 8, K = 150;
    const double dt = 0.01;
    char path[512], args[1400];
    snprintf(path, sizeof path, "%s/sys.csv", dir);
    double A[151], ph[151];
    uint64_t z = 12345;
    for (size_t k = 1; k <= K; k++) {
        z = z * 6364136223846793005ULL + 1442695040888963407ULL;
        A[k] = 1e-3 * (0.5 + (double)(z >> 11) * 0x1.0p-53);
        z = z * 6364136223846793005ULL + 1442695040888963407ULL;
        ph[k] = 2 * M_PI * (double)(z >> 11) * 0x1.0p-53;
    }
    /* axis 0: time [s]; axis 1: the same record over distance in km at
     * 36 km/h (x = v t, 0.1 m steps): n = f / v, and the model at f = v n */
    for (int axis = 0; axis < 2; axis++) {
        const double v = 10.0;   /* m/s = 36 km/h */
        FILE *f = fopen(path, "w");
        fprintf(f, axis ? "x [km],beta_rad,ay\n" : "time [s],beta_rad,ay\n");
        for (size_t i = 0; i < N * periods; i++) {
            double t = (double)i * dt, b = 0, a = 0;
            for (size_t k = 1; k <= K; k++) {
                double fk = (double)k / ((double)N * dt), arg = 2 * M_PI * (double)((i * k) % N) / (double)N + ph[k];
                double complex H = h_acc_beta(fk);
                b += A[k] * sin(arg);
                a += A[k] * cabs(H) * sin(arg + carg(H));
            }
            fprintf(f, "%.17g,%.17g,%.17g\n", axis ? v * t / 1000.0 : t, b, a);
        }
        fclose(f);
        /* the time record also draws the Bode plot; the distance one writes -o */
        snprintf(args, sizeof args,
                 "tfestimate %s --input beta --output AY --window boxcar --detrend none --nperseg 1024 --noverlap 0 "
                 "--model beta:acc --mass 5000 --inertia 10000 --lc 2 --b 0.6 --damping 0.2 --gravity 9.81 "
                 "--speed 36 %s %s/%s",
                 path, axis ? "-o" : "--plot", dir, axis ? "sysx_tf.csv" : "bode.png");
        char *out = tu_run_ok(args);
        if (axis) {
            char csv[600];
            snprintf(csv, sizeof csv, "%s/sysx_tf.csv", dir);
            free(out);
            out = tu_read_file(csv, NULL);
            assert_non_null(out);
        }
        check_known(out, N, dt, K, axis, v);
        free(out);
    }
    char png[600];
    snprintf(png, sizeof png, "%s/bode.png", dir);
    assert_true(exists(png));
}

/* A record with a long gap (20 missing rows in both signals): two pieces,
 * the segmentation restarts after the gap, and csd averages the segments of
 * both — equal to the library's pair pushed piece by piece with
 * sky_welch_pair_restart between (12 printed digits: 1e-11 relative to
 * √(Pxx Pyy), ample for 5e-12 rounding of the print). */
static void gap_restarts(void **state)
{
    (void)state;
    const size_t n1 = 1000, gap = 20, n2 = 2000;
    double *x = malloc((n1 + n2) * sizeof *x), *y = malloc((n1 + n2) * sizeof *y);
    uint64_t z = 99;
    for (size_t i = 0; i < n1 + n2; i++) {
        z = z * 6364136223846793005ULL + 1442695040888963407ULL;
        x[i] = (double)(z >> 11) * 0x1.0p-53 - 0.5;
        y[i] = 0.7 * x[i] + (i ? 0.2 * x[i - 1] : 0.0);
    }
    char path[512], args[1024];
    snprintf(path, sizeof path, "%s/gap.csv", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "t_s,x,y\n");
    for (size_t i = 0, j = 0; i < n1 + gap + n2; i++) {
        if (i >= n1 && i < n1 + gap) { fprintf(f, "%.17g,,\n", 0.01 * (double)i); continue; }
        fprintf(f, "%.17g,%.17g,%.17g\n", 0.01 * (double)i, x[j], y[j]);
        j++;
    }
    fclose(f);
    snprintf(args, sizeof args, "csd %s --x x --y y", path);
    char *out = NULL, *err = NULL;
    assert_int_equal(tu_run(args, &out, &err), 0);
    assert_non_null(strstr(err, "note:"));   /* the reader says it split the record */
    sky_welch_config cfg = sky_welch_default();
    cfg.fs = 100.0;
    sky_welch_plan *p;
    sky_welch_pair *w;
    assert_int_equal(sky_welch_plan_create(&cfg, &p, NULL), SKY_OK);
    assert_int_equal(sky_welch_pair_create(p, &w, NULL), SKY_OK);
    assert_int_equal(sky_welch_pair_push(w, x, y, n1, NULL), SKY_OK);
    sky_welch_pair_restart(w);
    assert_int_equal(sky_welch_pair_push(w, x + n1, y + n1, n2, NULL), SKY_OK);
    assert_int_equal(sky_welch_pair_segments(w), (n1 - 128) / 128 + (n2 - 128) / 128);
    double pxx[129], pyy[129], coh[129];
    double complex pxy[129];
    assert_int_equal(sky_welch_pair_result(w, pxx, pyy, pxy, NULL), SKY_OK);
    sky_welch_coherence(pxx, pyy, pxy, 129, coh);
    for (size_t k = 0; k < 129; k++) {
        double g = sqrt(pxx[k] * pyy[k]);
        assert_close(tu_csv_field(out, (int)k, 0), (double)k * 100.0 / 256.0, 1e-12, 0);
        assert_close(tu_csv_field(out, (int)k, 1), creal(pxy[k]), 0, 1e-11 * g);
        assert_close(tu_csv_field(out, (int)k, 2), cimag(pxy[k]), 0, 1e-11 * g);
        assert_close(tu_csv_field(out, (int)k, 3), coh[k], 1e-11, 1e-11);
    }
    sky_welch_pair_destroy(w);
    sky_welch_plan_destroy(p);
    free(out);
    free(err);
    free(x);
    free(y);
}

/* Bad input: one line naming what is wrong and where, exit 2, no output. */
static void bad_input(void **state)
{
    (void)state;
    char good[512], bad[512], shortf[512], outp[512], args[2048];
    snprintf(good, sizeof good, "%s/good.csv", dir);
    snprintf(bad, sizeof bad, "%s/bad.csv", dir);
    snprintf(shortf, sizeof shortf, "%s/short.csv", dir);
    snprintf(outp, sizeof outp, "%s/out.csv", dir);
    FILE *f = fopen(good, "w"), *g = fopen(bad, "w"), *h = fopen(shortf, "w");
    fprintf(f, "t_s,in,out\n");
    fprintf(g, "t_s,in,out\n");
    fprintf(h, "t_s,in,out\n");
    for (int i = 0; i < 600; i++) {
        fprintf(f, "%g,%g,%g\n", 0.01 * i, sin(0.1 * i), cos(0.1 * i));
        if (i == 400) fprintf(g, "%g,%g,oops\n", 0.01 * i, sin(0.1 * i));
        else fprintf(g, "%g,%g,%g\n", 0.01 * i, sin(0.1 * i), cos(0.1 * i));
        if (i < 100) fprintf(h, "%g,%g,%g\n", 0.01 * i, sin(0.1 * i), cos(0.1 * i));
    }
    fclose(f);
    fclose(g);
    fclose(h);
    struct { const char *fmt; const char *msg; } cases[] = {
        {"csd %s --x in --y nope -o %s", "skytrain: csd: %s:1: no column 'nope' (columns: in, out)\n"},
        {"tfestimate %s --input nope --output out -o %s",
         "skytrain: tfestimate: %s:1: no column 'nope' (columns: in, out)\n"},
        {"csd %s --x in -o %s", "skytrain: csd: needs --x NAME and --y NAME (the two signal columns)\n"},
        {"tfestimate %s --input in -o %s",
         "skytrain: tfestimate: needs --input NAME and --output NAME (the two signal columns)\n"},
        {"tfestimate %s --input in --output out --model beta -o %s",
         "skytrain: tfestimate: --model must be IN:OUT with IN beta or y and OUT acc, phi or yc (got 'beta')\n"},
        {"tfestimate %s --input in --output out --model beta:speed -o %s",
         "skytrain: tfestimate: --model must be IN:OUT with IN beta or y and OUT acc, phi or yc (got 'beta:speed')\n"},
        {"csd %s --x in --y out --nperseg 1024 -o %s",
         "skytrain: csd: %s: 600 samples, fewer than one segment (--nperseg 1024)\n"},
        {"csd %s --x in --y out --window hanning -o %s",
         "skytrain: csd: --window must be hann, hamming, blackman or boxcar (got 'hanning')\n"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(args, sizeof args, cases[i].fmt, good, outp);
        char want[1024], *out = NULL, *err = NULL;
        snprintf(want, sizeof want, cases[i].msg, good);
        int st = tu_run(args, &out, &err);
        if (st != 2) fail_msg("%s: exit %d, want 2 (%s)", args, st, err);
        if (strcmp(err, want) != 0) fail_msg("%s:\n got  %s want %s", args, err, want);
        assert_false(exists(outp));
        free(out);
        free(err);
    }
    /* a figure name the plotter cannot write: refused before anything is read or written */
    snprintf(args, sizeof args, "tfestimate %s --input in --output out -o %s --plot %s/f.gif", good, outp, dir);
    tu_run_fails(args, 2, "the name must end in .png, .svg or .pdf");
    assert_false(exists(outp));
    /* a bad number on line 402 (header is line 1), a short file, a missing file */
    snprintf(args, sizeof args, "csd %s --x in --y out -o %s", bad, outp);
    char want[1024];
    snprintf(want, sizeof want, "%s:402", bad);
    tu_run_fails(args, 2, want);
    assert_false(exists(outp));
    snprintf(args, sizeof args, "tfestimate %s --input in --output out -o %s", shortf, outp);
    snprintf(want, sizeof want, "%s: 100 samples, fewer than one segment (--nperseg 256)", shortf);
    tu_run_fails(args, 2, want);
    assert_false(exists(outp));
    snprintf(args, sizeof args, "csd %s/none.csv --x in --y out -o %s", dir, outp);
    tu_run_fails(args, 2, "none.csv");
    assert_false(exists(outp));
    /* the good file works, and --help teaches the columns and their units */
    snprintf(args, sizeof args, "csd %s --x in --y out -o %s", good, outp);
    free(tu_run_ok(args));
    assert_true(exists(outp));
    char *help = tu_run_ok("csd --help");
    assert_non_null(strstr(help, "n_cpm (spatial frequency, cycles/m; f_hz, Hz"));
    assert_non_null(strstr(help, "coherence (magnitude-squared, dimensionless, 0..1)"));
    free(help);
    help = tu_run_ok("tfestimate --help");
    assert_non_null(strstr(help, "H1 = Pxy / Pxx"));
    assert_non_null(strstr(help, "f = v n with v = --speed (km/h)"));
    free(help);
}

/* The simulation's own output fed back (issue 10): a 20 km cross-level
 * profile from `skytrain track` (ORE low, wavelengths 0.5–80 m, 0.25 m
 * steps), `simulate --track` at 50 km/h, then tfestimate beta -> ay with
 * the model beta:acc: within 1 % of the model wherever the coherence
 * exceeds 0.99, over the band the profile excites, v/80 m … v/0.5 m
 * (0.174–27.8 Hz) less 4 bins at each end.  Conditions, each measured:
 *  - the axle/bogie average is off (--axle-spacing 0 --bogie-spacing 0):
 *    with it, β has notches (n = 1/(2 L_b): 1.16 Hz) and, like the band
 *    ends, bins there hold only window leakage from neighbouring bins: the
 *    coherence stays > 0.99 while H1 is a leakage-weighted mean of H over
 *    the neighbours (10 % off at 29 Hz, 2.5 % at 1.1 Hz);
 *  - nperseg 16384 (82 s) with 75 % overlap: the cabin's memory
 *    1/(D ω0) = 2.8 s carries response to input from outside each segment,
 *    which biases H1 near the 0.29 Hz resonance by ~τ/T and lowers the
 *    coherence there to ~0.99; with 50 % overlap the worst bin is 1.2 %,
 *    with nperseg 4096 2.9 %.  Measured here: 0.88 %. */
static void simulation_round_trip(void **state)
{
    (void)state;
    char prof[512], sim[512], args[2048];
    snprintf(prof, sizeof prof, "%s/track.csv", dir);
    snprintf(sim, sizeof sim, "%s/sim.csv", dir);
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 20000 --dx 0.25 -o %s", prof);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "simulate --track %s --speed 50 --axle-spacing 0 --bogie-spacing 0 -o %s", prof, sim);
    free(tu_run_ok(args));
    snprintf(args, sizeof args,
             "tfestimate %s --input beta --output ay --model beta:acc --speed 50 --nperseg 16384 --noverlap 12288",
             sim);
    char *out = tu_run_ok(args);
    const double v = 50 / 3.6, fmin = v / 80.0, fmax = v / 0.5;
    double df = tu_csv_field(out, 1, 0);
    size_t rows = 0, used = 0;
    double worst = 0, fworst = 0;
    for (char *p = strchr(out, '\n'); p && p[1]; p = strchr(p + 1, '\n')) rows++;
    for (size_t k = 1; k < rows; k++) {
        double f = tu_csv_field(out, (int)k, 0), coh = tu_csv_field(out, (int)k, 7);
        if (!(coh > 0.99) || f < fmin + 4 * df || f > fmax - 4 * df) continue;
        double complex h = CMPLX(tu_csv_field(out, (int)k, 1), tu_csv_field(out, (int)k, 2));
        double complex m = CMPLX(tu_csv_field(out, (int)k, 8), tu_csv_field(out, (int)k, 9));
        double e = cabs(h - m) / cabs(m);
        if (e > worst) { worst = e; fworst = f; }
        used++;
    }
    print_message("round trip: %zu bins with coherence > 0.99 in the excited band, worst |H1 - H|/|H| %.3g at "
                  "%.3g Hz\n", used, worst, fworst);
    assert_true(used > 2000);   /* nearly all of the band's 2262 bins */
    assert_true(worst <= 0.01);
    free(out);
}

/* K13 of the property test: where Pxy is exactly 0, H2 = Pyy/conj(Pxy) is
 * undefined.  Five disjoint boxcar segments, constant detrend, median: x is
 * integer-valued in segments 1-2 and y in 3-4, so their DC terms are exactly
 * 0 there (integers minus a mean S/256 are exact dyadic rationals, and so is
 * their sum); Pxy at DC is the median of 0,0,0,0,p = 0 while Pxx and Pyy are
 * not.  The DC row's h2 cells are empty (nothing else), every other cell is
 * a finite number, and one warning names the bin. */
static void h2_undefined(void **state)
{
    (void)state;
    char path[512], args[1024], *out, *err;
    snprintf(path, sizeof path, "%s/k13.csv", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "t_s,x,y\n");
    for (int s = 0; s < 5; s++)
        for (int i = 0; i < 256; i++) {
            int k = s * 256 + i;
            double x = s < 2 ? (double)((k * 7) % 13 - 6) : sin(0.37 * k) + 0.1 * cos(1.3 * k);
            double y = s == 2 || s == 3 ? (double)((k * 5) % 11 - 5) : cos(0.23 * k) + 0.2 * sin(0.9 * k);
            fprintf(f, "%.2f,%.17g,%.17g\n", 0.01 * k, x, y);
        }
    fclose(f);
    snprintf(args, sizeof args, "tfestimate %s --input x --output y --nperseg 256 --noverlap 0 --window boxcar "
             "--average median", path);
    assert_int_equal(tu_run(args, &out, &err), 0);
    assert_string_equal(err, "skytrain: tfestimate: warning: Pxy is exactly 0 at 1 frequency (the first at f = 0 Hz): "
                             "H2 = Pyy/conj(Pxy) is undefined there and its cells h2_re, h2_im are left empty\n");
    const char *row = strchr(out, '\n') + 1;
    assert_true(strncmp(row, "0,", 2) == 0);
    const char *end = strchr(row, '\n');
    char dc[256];
    snprintf(dc, sizeof dc, "%.*s", (int)(end - row), row);
    /* f, h1_re, h1_im, h1_mag, h1_phase_deg, (h2_re), (h2_im), coherence */
    int fields = 1, empty = 0;
    const char *p = dc;
    for (const char *q; (q = strchr(p, ',')); p = q + 1, fields++) empty += q == p;
    assert_int_equal(fields, 8);
    assert_int_equal(empty, 2);
    assert_non_null(strstr(dc, ",,,"));
    assert_null(strstr(out, "nan"));
    assert_null(strstr(out, "inf"));
    free(out);
    free(err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(against_scipy),
        cmocka_unit_test(known_system),
        cmocka_unit_test(gap_restarts),
        cmocka_unit_test(bad_input),
        cmocka_unit_test(simulation_round_trip),
        cmocka_unit_test(h2_undefined),
    };
    return cmocka_run_group_tests_name("cli_xspec", tests, setup, teardown);
}

/* Comfort maps of a model file (map.h, "maps of a model file"): the shipped
 * meisinger-cabin.model against the built-in cabin's map, a random stable
 * model against an independent integration of sky_model_freqresp_quantity,
 * the modal kernel against the per-node solve, thread independence, the
 * axis rules, and the program's map --model. */
#include "testutil.h"
#include <complex.h>

/* The engines' agreed bar: both quadratures aim at 1e-12 relative, so the
 * built-in and the model file's maps differ by a few 1e-12; 1e-9 is asserted. */
#define RTOL_MAP 1e-9
/* The independent integral: composite Simpson in u = ln n with NSIMP
 * intervals; the narrowest feature (a pole of damping 0.1, or the phase of an
 * input at 3.5 m, period 0.29 cycles/m) spans > 500 intervals, so the error
 * is ~(1/500)^4 ≈ 2e-11 relative; 1e-8 leaves room for the sum's rounding. */
#define NSIMP 40000
#define RTOL_INDEP 1e-8
/* Modal sum vs per-node solve: the same quadrature sum, each term to
 * cond(V)·ε with cond(V) below 1e3 here: 1e-11. */
#define RTOL_SAME 1e-11

static double rel(double a, double b) { return a == b ? 0 : fabs(a - b) / fabs(b); }

static sky_model *load(const char *path)
{
    sky_model *m = NULL;
    sky_error e;
    if (sky_model_load(path, &m, &e)) fail_msg("%s: %s", path, e.msg);
    return m;
}

static void model_axis(const sky_model *m, sky_map_spec *S, const char *text)
{
    sky_error e;
    if (sky_map_model_axis_parse(m, text, &S->axes[S->naxes], &e)) fail_msg("%s: %s", text, e.msg);
    S->naxes++;
}

static sky_map_result *run(const sky_map_spec *S, size_t *N)
{
    sky_map_plan *P;
    sky_error e;
    if (sky_map_plan_create(S, &P, &e)) fail_msg("create: %s", e.msg);
    *N = sky_map_plan_size(P);
    sky_map_result *R = malloc(*N * sizeof *R);
    if (sky_map_execute(P, 0, *N, R, &e)) fail_msg("execute: %s", e.msg);
    sky_map_plan_destroy(P);
    return R;
}

/* ---- the shipped cabin model against the built-in map */
static void cabin_vs_builtin(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/models/meisinger-cabin.model", tu_top());
    sky_model *m = load(path);
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    const double speeds[3] = {20 / 3.6, 50 / 3.6, 90 / 3.6};
    sky_map_spec B, M;
    sky_error e;
    sky_map_spec_init(&B, s, &e);
    B.speeds = speeds;
    B.nspeeds = 3;
    B.path = SKY_MAP_DIRECT;
    sky_map_axis_parse("lc=1:4:4", &B.axes[0], &e);
    sky_map_axis_parse("damping=0.05,0.2,0.5", &B.axes[1], &e);
    B.naxes = 2;
    M = B;
    M.naxes = 0;
    model_axis(m, &M, "lc=1:4:4");
    model_axis(m, &M, "damping=0.05,0.2,0.5");
    sky_map_source *src;
    const sky_map_model *mm;
    int acc = sky_model_output_index(m, "acc");
    assert_true(acc >= 0);
    if (sky_map_source_create(m, SKY_MQ_CROSSLEVEL, (size_t)acc, M.axes, M.naxes, 0, &src, &mm, &e))
        fail_msg("source: %s", e.msg);
    assert_int_equal(mm->speed_dependent, 1);   /* the cabin file has a parameter "speed" */
    M.model = mm;
    M.path = SKY_MAP_GENERAL;
    size_t nb, nm;
    sky_map_result *rb = run(&B, &nb), *rm = run(&M, &nm);
    assert_int_equal(nb, 36);
    assert_int_equal(nm, nb);
    double worst = 0;
    for (size_t i = 0; i < nb; i++) {
        worst = fmax(worst, rel(rm[i].acc, rb[i].acc));
        worst = fmax(worst, rel(rm[i].acc_wd, rb[i].acc_wd));
        worst = fmax(worst, rel(rm[i].wz, rb[i].wz));
        assert_true(rb[i].acc > 0);
    }
    print_message("cabin model vs built-in map: worst relative difference %.3g\n", worst);
    assert_true(worst < RTOL_MAP);
    free(rb);
    free(rm);
    sky_map_source_destroy(src);
    sky_model_destroy(m);
    sky_spectrum_destroy(s);
}

/* ---- a random stable model: three coupled oscillators, crosslevel inputs at
 * 0 m (displacement) and 3.5 m (its rate), an alignment input (not excited) */
static char *random_model_file(void)
{
    unsigned long long st = 20261219;
    double r[64];
    for (int i = 0; i < 64; i++) {
        st = st * 6364136223846793005ULL + 1442695040888963407ULL;
        r[i] = (double)(st >> 11) / 9007199254740992.0 - 0.5;   /* uniform in [-0.5, 0.5) */
    }
    const double w[3] = {4, 11, 27}, z[3] = {0.12, 0.2, 0.3};
    char A[4096] = "", Bm[2048] = "", C[512] = "", D[256] = "";
    size_t a = 0;
    int k = 0;
    for (int i = 0; i < 6; i++) {
        for (int j = 0; j < 6; j++) {
            int bi = i / 2, bj = j / 2;
            char ent[64];
            if (bi == bj) {
                double v = (i % 2 == 0) ? (j % 2 == 0 ? -z[bi] * w[bi] : w[bi]) : (j % 2 == 0 ? -w[bi] : -z[bi] * w[bi]);
                snprintf(ent, sizeof ent, "%.17g", v);
            } else {
                snprintf(ent, sizeof ent, "kc*%.17g", 0.6 * r[k++]);
            }
            a += (size_t)snprintf(A + a, sizeof A - a, "%s%s", j ? ", " : (i ? "; " : ""), ent);
        }
    }
    size_t b = 0, c = 0;
    for (int i = 0; i < 6; i++)
        b += (size_t)snprintf(Bm + b, sizeof Bm - b, "%s%.17g, %.17g*g2, %.17g", i ? "; " : "", 3 * r[k], 2 * r[k + 1],
                              r[k + 2]), k += 3;
    for (int j = 0; j < 6; j++) c += (size_t)snprintf(C + c, sizeof C - c, "%s%.17g", j ? ", " : "", 5 * r[k++]);
    snprintf(D, sizeof D, "0.1, 0.02*g2, 0");
    char *text = malloc(16384);
    snprintf(text, 16384,
             "[model]\nname = random coupled oscillators\n[parameters]\nkc = 1\ng2 = 1\nx2 = 3.5\nhalf = kc/2\n"
             "[inputs]\nu1 = crosslevel at 0\nu2 = crosslevel' at x2\nu3 = alignment at 1\n"
             "[outputs]\nacc = m/s^2\n[states]\ns1 = -\ns2 = -\ns3 = -\ns4 = -\ns5 = -\ns6 = -\n"
             "[ss]\nA = %s\nB = %s\nC = %s\nD = %s\n", A, Bm, C, D);
    char *path = tu_write_temp(text, ".model");
    free(text);
    return path;
}

/* The variances ∫ gain G(n) |H_q(j2πvn)|² {1, |Wd|²} dn by Simpson in ln n. */
static void independent(sky_model *m, const sky_track_input *in, double v, double *acc, double *acc_wd)
{
    size_t N = NSIMP;
    double lo = log(in->nmin), hi = log(in->nmax), h = (hi - lo) / (double)N;
    double *om = malloc((N + 1) * sizeof *om);
    double complex *H = malloc((N + 1) * sizeof *H);
    for (size_t i = 0; i <= N; i++) om[i] = 2 * M_PI * v * exp(lo + h * (double)i);
    sky_error e;
    if (sky_model_freqresp_quantity(m, SKY_MQ_CROSSLEVEL, 0, v, om, N + 1, H, &e)) fail_msg("%s", e.msg);
    double s0 = 0, s1 = 0;
    for (size_t i = 0; i <= N; i++) {
        double n = exp(lo + h * (double)i), wgt = (i == 0 || i == N) ? 1 : (i % 2 ? 4 : 2);
        double f = in->gain * sky_spectrum_eval(in->spectrum, n) * creal(H[i] * conj(H[i])) * n;   /* dn = n du */
        s0 += wgt * f;
        s1 += wgt * f * sky_weighting_mag2(SKY_W_D, v * n);
    }
    *acc = sqrt(s0 * h / 3);
    *acc_wd = sqrt(s1 * h / 3);
    free(om);
    free(H);
}

/* (This found a defect of the general path's small complex solve: it
 * interleaved the row swaps with the elimination, pairing rows of b with
 * other rows' multipliers once a pivot moved below the first step: 37 %
 * off here before the fix, the two-state cabin unaffected.) */
static void random_vs_independent(void **state)
{
    (void)state;
    char *path = random_model_file();
    sky_model *m = load(path);
    sky_mode modes[6];
    sky_error e;
    if (sky_model_modes(m, modes, NULL, NULL, &e)) fail_msg("%s", e.msg);
    for (int i = 0; i < 6; i++) assert_true(creal(modes[i].lambda) < 0);   /* stable, as the map requires */
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    const double speeds[2] = {40 / 3.6, 80 / 3.6};
    sky_map_spec S;
    sky_map_spec_init(&S, s, &e);
    S.speeds = speeds;
    S.nspeeds = 2;
    model_axis(m, &S, "kc=0.5:1.5:3");
    model_axis(m, &S, "x2=2,3.5");
    sky_map_source *src;
    const sky_map_model *mm;
    if (sky_map_source_create(m, SKY_MQ_CROSSLEVEL, 0, S.axes, S.naxes, 2, &src, &mm, &e)) fail_msg("%s", e.msg);
    assert_int_equal(mm->ninputs, 2);   /* the alignment input is not excited */
    S.model = mm;
    S.path = SKY_MAP_GENERAL;
    S.threads = 1;
    size_t N;
    sky_map_result *R = run(&S, &N);
    assert_int_equal(N, 12);
    double worst = 0;
    for (size_t i = 0; i < N; i++) {
        size_t is = i / 6, ik = (i / 2) % 3, ix = i % 2;
        double kc = 0.5 + 0.5 * (double)ik, x2 = ix ? 3.5 : 2;
        if (sky_model_set(m, "kc", kc, &e) || sky_model_set(m, "x2", x2, &e)) fail_msg("%s", e.msg);
        double a, awd;
        independent(m, &S.input, speeds[is], &a, &awd);
        worst = fmax(worst, fmax(rel(R[i].acc, a), rel(R[i].acc_wd, awd)));
    }
    print_message("random model vs independent integral: worst relative difference %.3g\n", worst);
    assert_true(worst < RTOL_INDEP);
    /* the per-node solve (naive path) and two threads give the same map */
    S.path = SKY_MAP_NAIVE;
    sky_map_result *Rn = run(&S, &N);
    S.path = SKY_MAP_GENERAL;
    S.threads = 2;
    sky_map_result *R2 = run(&S, &N);
    for (size_t i = 0; i < N; i++) {
        assert_true(rel(Rn[i].acc, R[i].acc) < RTOL_SAME);
        assert_true(rel(Rn[i].wz, R[i].wz) < RTOL_SAME);
        assert_true(R2[i].acc == R[i].acc && R2[i].acc_wd == R[i].acc_wd && R2[i].wz == R[i].wz);
    }
    /* blocks of 5 (each splitting the axis points across speeds) give the same bits */
    {
        sky_map_plan *P;
        if (sky_map_plan_create(&S, &P, &e)) fail_msg("%s", e.msg);
        sky_map_result Rb[12];
        for (size_t f = 0; f < N; f += 5)
            if (sky_map_execute(P, f, N - f < 5 ? N - f : 5, Rb + f, &e)) fail_msg("%s", e.msg);
        for (size_t i = 0; i < N; i++) assert_true(Rb[i].acc == R[i].acc && Rb[i].wz == R[i].wz);
        sky_map_plan_destroy(P);
    }
    assert_int_equal(mm->speed_dependent, 0);   /* no parameter "speed": one fill per axis point */
    free(R);
    free(Rn);
    free(R2);
    sky_map_source_destroy(src);
    /* the copies are re-read from the file: a file changed since m was read is refused */
    {
        size_t len = 0;
        char *text = tu_read_file(path, &len);
        char *pos = strstr(text, "D = 0.1,");
        assert_non_null(pos);
        pos[6] = '3';   /* D = 0.3, ...: another feed-through */
        FILE *f = fopen(path, "w");
        fwrite(text, 1, len, f);
        fclose(f);
        free(text);
        assert_int_equal(sky_map_source_create(m, SKY_MQ_CROSSLEVEL, 0, S.axes, S.naxes, 1, &src, &mm, &e), SKY_EINVAL);
        assert_non_null(strstr(e.msg, "changed since it was read"));
    }
    sky_model_destroy(m);
    sky_spectrum_destroy(s);
    unlink(path);
    free(path);
}

/* ---- axes: free parameters only */
static void axis_rules(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/models/meisinger-cabin.model", tu_top());
    sky_model *m = load(path);
    sky_map_axis ax;
    sky_error e;
    assert_int_equal(sky_map_model_axis_parse(m, "J_B=1:2:3", &ax, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "derived"));
    assert_non_null(strstr(e.msg, "mass inertia lc a b wavelength amplitude damping gravity La Lb"));
    assert_int_equal(sky_map_model_axis_parse(m, "speed=1:2:3", &ax, &e), SKY_EINVAL);
    assert_int_equal(sky_map_model_axis_parse(m, "nosuch=1:2:3", &ax, &e), SKY_EPARSE);
    assert_int_equal(sky_map_model_axis_parse(m, "La=1:2:0", &ax, &e), SKY_EPARSE);
    assert_int_equal(sky_map_model_axis_parse(m, "La=1:3:3", &ax, &e), SKY_OK);
    assert_int_equal(ax.param, SKY_MAP_MODEL_PARAM + sky_model_param_index(m, "La"));
    assert_int_equal(ax.count, 3);
    /* a built-in parameter axis on a model-form map is refused */
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    const double v = 10;
    sky_map_spec S;
    sky_map_spec_init(&S, s, &e);
    S.speeds = &v;
    S.nspeeds = 1;
    sky_map_source *src;
    const sky_map_model *mm;
    if (sky_map_source_create(m, SKY_MQ_CROSSLEVEL, 2, NULL, 0, 1, &src, &mm, &e)) fail_msg("%s", e.msg);
    S.model = mm;
    sky_map_axis_parse("mass=1000:2000:2", &S.axes[0], &e);
    S.naxes = 1;
    sky_map_plan *P = NULL;
    assert_int_equal(sky_map_plan_create(&S, &P, &e), SKY_EINVAL);
    assert_null(P);
    sky_map_source_destroy(src);
    assert_int_equal(sky_map_source_create(m, SKY_MQ_ALIGNMENT, 2, NULL, 0, 1, &src, &mm, &e), SKY_EINVAL);
    sky_spectrum_destroy(s);
    sky_model_destroy(m);
}

/* ---- the program: map --model equals map, and its refusals */
static void cli_map_model(void **state)
{
    (void)state;
    char *a = tu_run_ok("map --speeds 30:90:30 --vary lc=1:4:4 --vary damping=0.1,0.3 --spectrum ore-low-crosslevel");
    char *b = tu_run_ok("map --model meisinger-cabin --speeds 30:90:30 --vary lc=1:4:4 --vary damping=0.1,0.3 "
                        "--spectrum ore-low-crosslevel");
    assert_non_null(strstr(b, "speed_kmh,lc,damping,rms_acc,rms_acc_wd,wz\n"));
    for (int row = 0; row < 24; row++)
        for (int k = 3; k < 6; k++) assert_true(rel(tu_csv_field(b, row, k), tu_csv_field(a, row, k)) < RTOL_MAP);
    free(a);
    free(b);
    /* --output: the CG displacement yc (m) instead of the first m/s^2 output */
    char *y = tu_run_ok("map --model meisinger-cabin --speeds 50 --vary lc=2 --output yc --outputs rms_acc "
                        "--spectrum ore-low-crosslevel");
    char *r = tu_run_ok("rms --speeds 50 --lc 2 --spectrum ore-low-crosslevel");   /* speed_kmh,rms_acc,rms_phi,rms_y */
    assert_true(rel(tu_csv_field(y, 0, 2), tu_csv_field(r, 0, 3)) < RTOL_MAP);
    /* named for what it is (rms_yc, in m), and alone: Wd and Wz are for accelerations */
    assert_non_null(strstr(y, "speed_kmh,lc,rms_yc\n"));
    free(y);
    char *p = tu_run_ok("map --model meisinger-cabin --speeds 50 --vary lc=2 --output phi --spectrum ore-low-crosslevel");
    assert_non_null(strstr(p, "speed_kmh,lc,rms_phi\n"));
    assert_true(rel(tu_csv_field(p, 0, 2), tu_csv_field(r, 0, 2)) < RTOL_MAP);
    free(p);
    free(r);
    tu_run_fails("map --model meisinger-cabin --speeds 50 --vary lc=2 --output phi --outputs rms_acc_wd "
                 "--spectrum ore-low-crosslevel", 2, "output phi is in rad, not m/s^2");
    tu_run_fails("map --model meisinger-cabin --speeds 50 --vary J_B=1:2:2 --spectrum ore-low-crosslevel", 2,
                 "'J_B' is derived");
    tu_run_fails("map --model meisinger-cabin --speeds 50 --vary lc=1:2:2 --output nosuch --spectrum ore-low-crosslevel",
                 2, "has no output 'nosuch'");
    tu_run_fails("map --model meisinger-cabin --speeds 50 --vary lc=1:2:2 --periodic --spectrum ore-low-crosslevel", 2,
                 "--periodic is for the built-in cabin");
    tu_run_fails("map --speeds 50 --vary lc=1:2:2 --set lc=3 --spectrum ore-low-crosslevel", 2, "--set needs --model");
    tu_run_fails("map --model meisinger-cabin --speeds 50 --outputs rms_phi --spectrum ore-low-crosslevel", 2,
                 "--outputs rms_phi: with --model the columns are of one model output");
    /* --set and a model option fix parameters: lc = 4 by either equals --vary lc=4 */
    char *v4 = tu_run_ok("map --model meisinger-cabin --speeds 50 --vary lc=4 --spectrum ore-low-crosslevel");
    char *s4 = tu_run_ok("map --model meisinger-cabin --speeds 50 --vary damping=0.2 --set lc=4 --spectrum ore-low-crosslevel");
    char *o4 = tu_run_ok("map --model meisinger-cabin --speeds 50 --vary damping=0.2 --lc 4 --spectrum ore-low-crosslevel");
    assert_true(tu_csv_field(v4, 0, 2) == tu_csv_field(s4, 0, 2) && tu_csv_field(v4, 0, 2) == tu_csv_field(o4, 0, 2));
    free(v4);
    free(s4);
    free(o4);
}

/* A light resonance at an interior design value (found in review): a 1-DOF
 * model k varied, c = 0.2 (zeta 0.004 at k = 640).  The grid was built from
 * the corners' resonances only and k = 640 came out 5e-4 low, k = 160 2e-5,
 * silently.  Now every design point (up to 64) probes the grid and every
 * point's poles grade it: each map point equals rms --model at that k to
 * 1e-9 (the engines' bar). */
static void interior_resonance(void **state)
{
    (void)state;
    char path[] = "/tmp/skytrain-sdof-XXXXXX.model";
    FILE *f = fdopen(mkstemps(path, 6), "w");
    fputs("[model]\nname = sdof\n[parameters]\nk = 40\nc = 0.2\n[inputs]\nu = crosslevel at 0\n[outputs]\ny = m\n"
          "[ss]\nA = 0, 1; -k, -c\nB = 0; k\nC = 1, 0\n", f);
    fclose(f);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "map --model %s --spectrum ore-low-crosslevel --speeds 50 --vary k=10,40,160,640,2560 "
             "--output y --threads 1", path);
    char *m = tu_run_ok(cmd);
    for (int r = 0; r < 5; r++) {
        snprintf(cmd, sizeof cmd, "rms --model %s --spectrum ore-low-crosslevel --speeds 50 --set k=%.17g", path,
                 tu_csv_field(m, r, 1));
        char *ref = tu_run_ok(cmd);
        assert_close(tu_csv_field(m, r, 2), tu_csv_field(ref, 0, 1), 1e-9, 0);
        free(ref);
    }
    free(m);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cabin_vs_builtin),
        cmocka_unit_test(random_vs_independent),
        cmocka_unit_test(axis_rules),
        cmocka_unit_test(cli_map_model),
        cmocka_unit_test(interior_resonance),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

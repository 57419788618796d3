/* Comfort maps (include/skytrain/map.h): grid points against sky_rms_eval,
 * the closed form against the state-space paths, the b-structure against
 * the direct kernel, thread-count independence, streaming in blocks, the
 * flat index order, and every invalid range rejected before any work. */
#include "testutil.h"
#ifdef _OPENMP
#include <omp.h>
#endif

/* Both quadratures aim at 1e-12 relative (sky_rms_eval: adaptive GK21 with
 * its error estimate; the map: the plan's composite Gauss–Legendre grid
 * with rtol 1e-12), so their difference is a few 1e-12; the bar is
 * 1e-9 and that is what is asserted (observed: ~1e-15 on the analytic
 * spectra, ~1e-11 on the 9-row table, limited by the reference). */
#define RTOL_RMS 1e-9
/* Two evaluations of the same quadrature sum (closed form vs modal, direct
 * vs moments): each term is rounded to a few ε and the sum has ~10³ positive
 * terms, so 1e-12 is a generous bound (observed ~1e-15). */
#define RTOL_SAME 1e-12
/* Modal vs closed form near a defective eigenvalue is covered by the
 * zgesv fallback, but the modal sum itself carries cond(V)·ε ≤ 1e5·ε. */
#define RTOL_MODAL 1e-9

enum { NDIM_T = 1 + SKY_MAP_MAX_AXES };

static double rel(double a, double b)
{
    if (a == b) return 0;
    if (isinf(a) || isinf(b)) return INFINITY;
    return fabs(a - b) / fabs(b);
}

static void spec_for(sky_map_spec *S, sky_spectrum *s, const double *speeds, size_t ns)
{
    sky_error e;
    if (sky_map_spec_init(S, s, &e)) fail_msg("%s", e.msg);
    S->speeds = speeds;
    S->nspeeds = ns;
}

static void add_axis(sky_map_spec *S, const char *text)
{
    sky_error e;
    if (sky_map_axis_parse(text, &S->axes[S->naxes], &e)) fail_msg("%s: %s", text, e.msg);
    S->naxes++;
}

/* Run the plan; compare each point with sky_rms_eval for its parameters. */
static double check_against_rms(const sky_map_spec *S, int with_w)
{
    sky_map_plan *P;
    sky_error e;
    if (sky_map_plan_create(S, &P, &e)) fail_msg("create: %s", e.msg);
    size_t N = sky_map_plan_size(P);
    sky_map_result *R = malloc(N * sizeof *R);
    if (sky_map_execute(P, 0, N, R, &e)) fail_msg("execute: %s", e.msg);
    unsigned outs = sky_map_plan_outputs(P);
    double worst = 0;
    for (size_t i = 0; i < N; i++) {
        sky_params p;
        assert_int_equal(sky_map_plan_point(P, i, &p, NULL, &e), SKY_OK);
        sky_rms r;
        if (sky_rms_eval(&p, &S->input, &r, &e)) fail_msg("rms: %s", e.msg);
        const double got[6] = {R[i].acc, R[i].acc_wd, R[i].wz, R[i].acc_w, R[i].phi, R[i].yc};
        const double ref[6] = {r.acc, r.acc_wd, r.wz, r.acc_w, r.phi, r.yc};
        const unsigned bit[6] = {SKY_MAP_ACC, SKY_MAP_ACC_WD, SKY_MAP_WZ, SKY_MAP_ACC_W, SKY_MAP_PHI, SKY_MAP_YC};
        for (int c = 0; c < 6; c++) {
            if (!(outs & bit[c])) {
                assert_true(isnan(got[c]));
                continue;
            }
            if (c == 3 && !with_w) continue;
            if (isinf(ref[c])) {
                if (!isinf(got[c])) fail_msg("point %zu output %d: %g, sky_rms_eval inf", i, c, got[c]);
                continue;
            }
            double d = rel(got[c], ref[c]);
            worst = fmax(worst, d);
            if (!(d <= RTOL_RMS))
                fail_msg("point %zu (v=%g km/h D=%g lc=%g b=%g m=%g J=%g a=%g) output %d: %.15g vs sky_rms_eval %.15g "
                         "(rel %.2g)",
                         i, p.speed * 3.6, p.damping, p.lc, p.b, p.mass, p.inertia, p.a, c, got[c], ref[c], d);
        }
        if (S->input.periodic != SKY_PERIODIC_NONE) {
            sky_derived d;
            sky_derive(&p, &d, NULL);
            double amp = sky_acc_damped(&d) * sqrt(sky_geo_filter2(1 / p.wavelength, S->input.axle_spacing,
                                                                   S->input.bogie_spacing));
            assert_close(R[i].periodic, amp, 1e-13, 0);
        } else {
            assert_true(isnan(R[i].periodic));
        }
    }
    free(R);
    sky_map_plan_destroy(P);
    return worst;
}

static const double SPEEDS[] = {5 / 3.6, 20 / 3.6, 50 / 3.6, 80 / 3.6, 100 / 3.6};

/* Several spectra, speeds 5..100 km/h, damping 0.05..0.5, l_c and b varied
 * (the b-structure path), every closed-form output. */
static void points_vs_rms(void **state)
{
    (void)state;
    const char *names[] = {"ore-low-crosslevel", "ore-high-crosslevel", "ore-high-vertical", "sncf-good",
                           "iso8608-c", "example-table"};
    double worst = 0;
    for (size_t k = 0; k < sizeof names / sizeof *names; k++) {
        sky_spectrum *s = tu_spectrum(names[k]);
        sky_map_spec S;
        spec_for(&S, s, SPEEDS, 5);
        add_axis(&S, "damping=0.05:0.5:4");
        add_axis(&S, "lc=1.5:3:3");
        add_axis(&S, "b=0:1:3");
        S.outputs = SKY_MAP_COMFORT | SKY_MAP_PHI | SKY_MAP_YC;
        worst = fmax(worst, check_against_rms(&S, 0));
        sky_spectrum_destroy(s);
    }
    print_message("map vs sky_rms_eval: worst relative difference %.3g (6 spectra x 180 points x 5 outputs)\n",
                  worst);
}

/* Mass, inertia and a varied, the periodic line added, a weighting. */
static void mass_inertia_periodic(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_map_spec S;
    spec_for(&S, s, SPEEDS, 5);
    add_axis(&S, "mass=2000:10000:3");
    add_axis(&S, "inertia=0:20000:3");
    add_axis(&S, "a=0.1:0.3:2");
    add_axis(&S, "amplitude=0.0005:0.002:2");
    S.input.periodic = SKY_PERIODIC_ADD;
    S.input.weighting = SKY_W_B;
    double w = check_against_rms(&S, 1);
    /* the direct kernel on the same grid */
    S.path = SKY_MAP_DIRECT;
    w = fmax(w, check_against_rms(&S, 1));
    /* the harmonic alone (no spectrum) */
    S.input.periodic = SKY_PERIODIC_ONLY;
    S.path = SKY_MAP_AUTO;
    w = fmax(w, check_against_rms(&S, 1));
    print_message("mass/inertia/a/amplitude + periodic line: worst %.3g\n", w);
    sky_spectrum_destroy(s);
}

/* D = 0 in the range: points whose resonance is in the band are +inf as in
 * sky_rms_eval, the others finite and equal to it. */
static void undamped_points(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_map_spec S;
    spec_for(&S, s, SPEEDS, 5);
    add_axis(&S, "damping=0:0.3:4");
    add_axis(&S, "lc=1:3:3");
    check_against_rms(&S, 0);
    sky_spectrum_destroy(s);
}

static sky_map_result *run(const sky_map_spec *S, size_t *n)
{
    sky_map_plan *P;
    sky_error e;
    if (sky_map_plan_create(S, &P, &e)) fail_msg("create: %s", e.msg);
    *n = sky_map_plan_size(P);
    sky_map_result *R = malloc(*n * sizeof *R);
    if (sky_map_execute(P, 0, *n, R, &e)) fail_msg("execute: %s", e.msg);
    sky_map_plan_destroy(P);
    return R;
}

static void compare(const sky_map_result *a, const sky_map_result *b, size_t n, double tol, const char *what)
{
    double worst = 0;
    for (size_t i = 0; i < n; i++) {
        const double x[4] = {a[i].acc, a[i].acc_wd, a[i].wz, a[i].periodic};
        const double y[4] = {b[i].acc, b[i].acc_wd, b[i].wz, b[i].periodic};
        for (int c = 0; c < 4; c++) {
            if (isnan(x[c]) && isnan(y[c])) continue;
            double d = rel(x[c], y[c]);
            worst = fmax(worst, d);
            if (!(d <= tol)) fail_msg("%s: point %zu output %d: %.17g vs %.17g (rel %.2g)", what, i, c, x[c], y[c], d);
        }
    }
    print_message("%s: worst relative difference %.3g over %zu points\n", what, worst, n);
}

/* The closed form against the general (dgeev + modal) and the naive (zgesv
 * per frequency) paths on the same grid; D = 1 (a defective A) goes through
 * the fallback. */
static void closed_vs_general(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-high-crosslevel");
    sky_map_spec S;
    spec_for(&S, s, SPEEDS, 5);
    add_axis(&S, "damping=0.05:0.5:4");
    add_axis(&S, "lc=1.5:3:3");
    add_axis(&S, "b=0:1:3");
    S.input.periodic = SKY_PERIODIC_ADD;
    size_t n1, n2, n3;
    S.path = SKY_MAP_DIRECT;
    sky_map_result *a = run(&S, &n1);
    S.path = SKY_MAP_GENERAL;
    sky_map_result *b = run(&S, &n2);
    S.path = SKY_MAP_NAIVE;
    sky_map_result *c = run(&S, &n3);
    assert_int_equal(n1, n2);
    assert_int_equal(n1, n3);
    compare(b, a, n1, RTOL_MODAL, "general (modal) vs closed form");
    compare(c, a, n1, RTOL_MODAL, "naive (zgesv) vs closed form");
    free(a);
    free(b);
    free(c);
    S.naxes = 0;
    add_axis(&S, "damping=0.5:1:2");     /* 0.5 and exactly 1: a double eigenvalue */
    S.path = SKY_MAP_DIRECT;
    a = run(&S, &n1);
    S.path = SKY_MAP_GENERAL;
    b = run(&S, &n2);
    compare(b, a, n1, RTOL_MODAL, "general vs closed form through D = 1");
    free(a);
    free(b);
    sky_spectrum_destroy(s);
}

/* A 3-state model of the user's: the cabin plus a decoupled, unobservable
 * first-order state.  Its map must equal sky_rms_eval (the plan grades its
 * grid from the model's poles at the grid's corners). */
static int fill3(const sky_params *p, double *A, double *B, double *C, double *D, void *ctx, sky_error *err)
{
    (void)ctx;
    double A2[4], B2[6], C2[6], D2[9];
    int rc = sky_ss_cabin(p, A2, B2, C2, D2, err);
    if (rc) return rc;
    memset(A, 0, 9 * sizeof *A);
    memset(B, 0, 9 * sizeof *B);
    A[0] = -3.0;                         /* x0' = −3 x0 + β (not seen by C) */
    A[1 + 3 * 1] = A2[0]; A[2 + 3 * 1] = A2[1]; A[1 + 3 * 2] = A2[2]; A[2 + 3 * 2] = A2[3];
    B[0] = 1.0;
    for (int j = 0; j < 3; j++) { B[1 + 3 * j] = B2[2 * j]; B[2 + 3 * j] = B2[1 + 2 * j]; }
    C[0] = 0;
    C[1] = C2[2];
    C[2] = C2[5];
    D[0] = D2[2]; D[1] = D2[5]; D[2] = D2[8];
    return SKY_OK;
}

static void user_model(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_map_spec S;
    spec_for(&S, s, SPEEDS, 5);
    add_axis(&S, "damping=0.1:0.4:2");
    add_axis(&S, "b=0.2:0.8:2");
    sky_map_model m = {3, fill3, NULL, 0, NULL, 0};
    S.model = &m;
    S.path = SKY_MAP_GENERAL;
    double w = check_against_rms(&S, 0);
    print_message("3-state user model vs sky_rms_eval: worst %.3g\n", w);
    sky_spectrum_destroy(s);
}

/* The b-structure (moments per denominator class) against the direct kernel. */
static void structure_vs_direct(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_map_spec S;
    spec_for(&S, s, SPEEDS, 5);
    add_axis(&S, "b=0:1.2:7");           /* b slowest among the axes: classes are strided */
    add_axis(&S, "lc=1.5:3:4");
    add_axis(&S, "a=0.1:0.3:3");
    add_axis(&S, "damping=0.05:0.5:3");
    S.outputs = SKY_MAP_COMFORT | SKY_MAP_PHI | SKY_MAP_YC;
    sky_map_plan *P;
    sky_error e;
    assert_int_equal(sky_map_plan_create(&S, &P, &e), SKY_OK);
    assert_int_equal(sky_map_plan_path(P), SKY_MAP_STRUCTURED);
    sky_map_plan_destroy(P);
    size_t n1, n2;
    sky_map_result *a = run(&S, &n1);
    S.path = SKY_MAP_DIRECT;
    sky_map_result *b = run(&S, &n2);
    assert_int_equal(n1, n2);
    compare(a, b, n1, RTOL_SAME, "b-structure vs direct kernel");
    for (size_t i = 0; i < n1; i++) {
        assert_close(a[i].phi, b[i].phi, RTOL_SAME, 0);
        assert_close(a[i].yc, b[i].yc, RTOL_SAME, 0);
    }
    free(a);
    free(b);
    sky_spectrum_destroy(s);
}

static void set_threads(sky_map_spec *S, int n)
{
    S->threads = 0;
#ifdef _OPENMP
    omp_set_num_threads(n);
#else
    (void)n;
#endif
}

/* 1 and 2 threads give the same bits on every path. */
static void thread_independence(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    const sky_map_path paths[4] = {SKY_MAP_DIRECT, SKY_MAP_STRUCTURED, SKY_MAP_GENERAL, SKY_MAP_NAIVE};
    for (int k = 0; k < 4; k++) {
        sky_map_spec S;
        spec_for(&S, s, SPEEDS, 5);
        add_axis(&S, "lc=1.5:3:5");
        add_axis(&S, "b=0:1:5");
        add_axis(&S, "damping=0.05:0.5:3");
        S.path = paths[k];
        S.input.periodic = SKY_PERIODIC_ADD;
        size_t n1, n2, n3;
        set_threads(&S, 1);
        sky_map_result *a = run(&S, &n1);
        set_threads(&S, 2);
        sky_map_result *b = run(&S, &n2);
        S.threads = 2;                    /* the spec's own thread count */
        sky_map_result *c = run(&S, &n3);
        assert_int_equal(n1, n2);
        assert_memory_equal(a, b, n1 * sizeof *a);
        assert_memory_equal(a, c, n1 * sizeof *a);
        free(a);
        free(b);
        free(c);
    }
#ifdef _OPENMP
    omp_set_num_threads(omp_get_num_procs());
#endif
    sky_spectrum_destroy(s);
}

/* A grid larger than the block, executed block by block, equals the one-shot
 * result bit for bit (blocks of 37 cut through every class). */
static void streaming(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("sncf-good");
    for (int k = 0; k < 2; k++) {
        sky_map_spec S;
        spec_for(&S, s, SPEEDS, 5);
        add_axis(&S, "b=0:1:6");
        add_axis(&S, "lc=1.5:3:3");
        add_axis(&S, "amplitude=0.001:0.003:2");
        add_axis(&S, "damping=0.1:0.3:2");
        S.input.periodic = SKY_PERIODIC_ADD;
        S.path = k ? SKY_MAP_DIRECT : SKY_MAP_AUTO;
        sky_map_plan *P;
        sky_error e;
        assert_int_equal(sky_map_plan_create(&S, &P, &e), SKY_OK);
        size_t N = sky_map_plan_size(P), B = 37;
        assert_int_equal(N, 5 * 6 * 3 * 2 * 2);
        sky_map_result *all = malloc(N * sizeof *all), *blk = malloc(B * sizeof *blk);
        assert_int_equal(sky_map_execute(P, 0, N, all, &e), SKY_OK);
        for (size_t f = 0; f < N; f += B) {
            size_t c = N - f < B ? N - f : B;
            assert_int_equal(sky_map_execute(P, f, c, blk, &e), SKY_OK);
            assert_memory_equal(blk, all + f, c * sizeof *blk);
        }
        /* past the end */
        assert_int_equal(sky_map_execute(P, N - 1, 2, blk, &e), SKY_ERANGE);
        assert_int_equal(sky_map_execute(P, N, 0, blk, &e), SKY_OK);
        free(all);
        free(blk);
        sky_map_plan_destroy(P);
    }
    sky_spectrum_destroy(s);
}

/* index = ((i_speed·N1 + i1)·N2 + i2): speed slowest, last axis fastest;
 * axis values are sky_linspace's. */
static void index_order(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("sncf-good");
    sky_map_spec S;
    spec_for(&S, s, SPEEDS, 3);
    add_axis(&S, "lc=1:2:3");
    add_axis(&S, "b=0.1:0.7:4");
    sky_map_plan *P;
    sky_error e;
    assert_int_equal(sky_map_plan_create(&S, &P, &e), SKY_OK);
    size_t shape[1 + SKY_MAP_MAX_AXES];
    assert_int_equal(sky_map_plan_shape(P, shape), 3);
    assert_int_equal(shape[0], 3);
    assert_int_equal(shape[1], 3);
    assert_int_equal(shape[2], 4);
    double lc[3], b[4];
    sky_linspace(1, 2, 3, lc);
    sky_linspace(0.1, 0.7, 4, b);
    for (size_t is = 0; is < 3; is++)
        for (size_t i1 = 0; i1 < 3; i1++)
            for (size_t i2 = 0; i2 < 4; i2++) {
                size_t idx = (is * 3 + i1) * 4 + i2, c[3];
                sky_params p;
                assert_int_equal(sky_map_plan_point(P, idx, &p, c, &e), SKY_OK);
                assert_int_equal(c[0], is);
                assert_int_equal(c[1], i1);
                assert_int_equal(c[2], i2);
                assert_true(p.speed == SPEEDS[is]);
                assert_true(p.lc == lc[i1]);
                assert_true(p.b == b[i2]);
                assert_true(p.mass == S.base.mass);
            }
    assert_int_equal(sky_map_plan_point(P, 36, &(sky_params){0}, NULL, &e), SKY_ERANGE);
    /* the nodes: inside the band, increasing, weights >= 0 */
    size_t nn = sky_map_plan_nodes(P, 1, NULL, NULL, NULL, NULL);
    assert_true(nn > 0);
    double *n = malloc(nn * sizeof *n), *w = malloc(nn * sizeof *w);
    assert_int_equal(sky_map_plan_nodes(P, 1, n, w, NULL, NULL), nn);
    for (size_t k = 0; k < nn; k++) {
        assert_true(n[k] > S.input.nmin && n[k] < S.input.nmax);
        assert_true(w[k] >= 0);
        if (k) assert_true(n[k] > n[k - 1]);
    }
    free(n);
    free(w);
    sky_map_plan_destroy(P);
    /* the one-call wrapper */
    sky_map_result R[36];
    size_t np = 0;
    assert_int_equal(sky_map_eval(&S, R, 35, &np, &e), SKY_ERANGE);
    assert_int_equal(np, 36);
    assert_int_equal(sky_map_eval(&S, R, 36, &np, &e), SKY_OK);
    for (size_t i = 0; i < 36; i++) assert_true(R[i].acc > 0 && isnan(R[i].phi));
    sky_spectrum_destroy(s);
}

/* Every invalid range is refused by create, naming the parameter and value. */
static void expect_fail(const sky_map_spec *S, int code, const char *n1, const char *n2)
{
    sky_map_plan *P = (sky_map_plan *)1;
    sky_error e;
    sky_error_clear(&e);
    int rc = sky_map_plan_create(S, &P, &e);
    if (rc != code) fail_msg("create returned %d, want %d (%s)", rc, code, e.msg);
    assert_null(P);
    assert_int_equal(e.code, code);
    if (n1 && !strstr(e.msg, n1)) fail_msg("message lacks '%s': %s", n1, e.msg);
    if (n2 && !strstr(e.msg, n2)) fail_msg("message lacks '%s': %s", n2, e.msg);
}

static void bad_ranges(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_map_spec S;
    sky_error e;
    spec_for(&S, s, SPEEDS, 5);
    S.naxes = 1;
    S.axes[0] = (sky_map_axis){.param = sky_param_index("b"), .from = 0.5, .to = -0.1, .count = 7};
    expect_fail(&S, SKY_EPARAM, "b (", "got -0.1");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("b"), .from = 0.5, .to = 1, .count = 0};
    expect_fail(&S, SKY_EINVAL, "count", "b=");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("mass"), .from = NAN, .to = 1, .count = 3};
    expect_fail(&S, SKY_EPARAM, "mass", "nan");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("mass"), .from = 0, .to = 5000, .count = 3};
    expect_fail(&S, SKY_EPARAM, "mass", "got 0");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("damping"), .from = -0.1, .to = 0.5, .count = 3};
    expect_fail(&S, SKY_EPARAM, "damping", "got -0.1");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("lc"), .from = 1, .to = INFINITY, .count = 3};
    expect_fail(&S, SKY_EPARAM, "lc", "inf");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("wavelength"), .from = -1, .to = 2, .count = 3};
    expect_fail(&S, SKY_EPARAM, "wavelength", "got -1");
    S.axes[0] = (sky_map_axis){.param = sky_param_index("speed"), .from = 1, .to = 2, .count = 3};
    expect_fail(&S, SKY_EINVAL, "speed", NULL);
    S.axes[0] = (sky_map_axis){.param = 99, .from = 1, .to = 2, .count = 3};
    expect_fail(&S, SKY_EINVAL, "unknown parameter", NULL);
    S.naxes = 2;
    S.axes[0] = (sky_map_axis){.param = sky_param_index("b"), .from = 0, .to = 1, .count = 3};
    S.axes[1] = (sky_map_axis){.param = sky_param_index("b"), .from = 0, .to = 1, .count = 3};
    expect_fail(&S, SKY_EINVAL, "twice", NULL);
    S.naxes = 5;
    expect_fail(&S, SKY_EINVAL, "at most", NULL);
    S.naxes = 0;
    double bad_speeds[2] = {10, -1};
    S.speeds = bad_speeds;
    S.nspeeds = 2;
    expect_fail(&S, SKY_EPARAM, "speed 1", "got -1");
    S.nspeeds = 0;
    expect_fail(&S, SKY_EINVAL, "no speeds", NULL);
    S.speeds = SPEEDS;
    S.nspeeds = 5;
    S.input.nmin = 2;
    S.input.nmax = 1;
    expect_fail(&S, SKY_EINVAL, "band", NULL);
    sky_track_input_init(&S.input, s, NULL);
    S.input.axle_spacing = -1;
    expect_fail(&S, SKY_EINVAL, "axle spacing", NULL);
    sky_track_input_init(&S.input, s, NULL);
    S.path = SKY_MAP_GENERAL;
    S.outputs = SKY_MAP_PHI;
    expect_fail(&S, SKY_EINVAL, "phi", NULL);
    S.path = SKY_MAP_AUTO;
    S.outputs = 0;
    S.base.inertia = -1;
    expect_fail(&S, SKY_EPARAM, "inertia", NULL);
    S.base = sky_params_default();
    S.rtol = 1e-20;
    expect_fail(&S, SKY_EINVAL, "rtol", NULL);
    S.rtol = 0;
    /* overflow of the derived quantities at a corner */
    S.naxes = 1;
    S.axes[0] = (sky_map_axis){.param = sky_param_index("a"), .from = 1e-300, .to = 0.2, .count = 3};
    S.base.amplitude = 1e10;
    expect_fail(&S, SKY_EDOMAIN, "corner", NULL);
    S.base = sky_params_default();
    /* parser */
    sky_map_axis ax;
    assert_int_equal(sky_map_axis_parse("b=0.1:0.6:6", &ax, &e), SKY_OK);
    assert_int_equal(ax.param, sky_param_index("b"));
    assert_true(ax.from == 0.1 && ax.to == 0.6 && ax.count == 6);
    assert_int_equal(sky_map_axis_parse("J_C=1e3:1e4:2", &ax, &e), SKY_OK);
    assert_int_equal(ax.param, sky_param_index("inertia"));
    assert_int_equal(sky_map_axis_parse("b=0.1:0.6", &ax, &e), SKY_EPARSE);
    assert_int_equal(sky_map_axis_parse("bogus=1:2:3", &ax, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "bogus"));
    assert_int_equal(sky_map_axis_parse("b=0.1:0.6:0", &ax, &e), SKY_EPARSE);
    assert_int_equal(sky_map_axis_parse("b=x:0.6:3", &ax, &e), SKY_EPARSE);
    assert_int_equal(sky_map_axis_parse("b=1:2:3:4", &ax, &e), SKY_EPARSE);
    /* count 1 is the value `from` (numpy.linspace) */
    ax = (sky_map_axis){.param = sky_param_index("b"), .from = 0.3, .to = 0.9, .count = 1};
    assert_true(sky_map_axis_value(&ax, 0) == 0.3);
    assert_int_equal(sky_map_execute(NULL, 0, 1, NULL, &e), SKY_EINVAL);
    sky_map_plan_destroy(NULL);
    sky_spectrum_destroy(s);
}

/* ---- the best point (sky_map_best_update) against a brute force over sky_rms_eval */

/* Per speed, the admissible point of least acc_wd from sky_rms_eval's values
 * ref[] (7 a point: acc acc_wd wz acc_w phi yc); SIZE_MAX when none.  Fails
 * when the answer is ambiguous at the engines' 1e-9 agreement: a second
 * admissible point within 1e-7 of the best, or a value within 1e-7 of a limit
 * (then the map could rightly choose otherwise). */
static void brute_best(const sky_map_plan *P, const double (*ref)[7], const sky_map_limit *lim, size_t nlim,
                       size_t *idx)
{
    size_t shape[NDIM_T], nd = sky_map_plan_shape(P, shape), per = 1;
    for (size_t d = 1; d < nd; d++) per *= shape[d];
    for (size_t sp = 0; sp < shape[0]; sp++) {
        idx[sp] = SIZE_MAX;
        for (size_t i = sp * per; i < (sp + 1) * per; i++) {
            int ok = 1;
            for (size_t l = 0; l < nlim; l++) {
                int c = lim[l].output == SKY_MAP_PHI ? 4 : lim[l].output == SKY_MAP_YC ? 5 : 2;
                if (fabs(ref[i][c] / lim[l].max - 1) < 1e-7) fail_msg("point %zu is on limit %zu: ambiguous", i, l);
                ok &= ref[i][c] <= lim[l].max;
            }
            if (ok && (idx[sp] == SIZE_MAX || ref[i][1] < ref[idx[sp]][1])) idx[sp] = i;
        }
        for (size_t i = sp * per; idx[sp] != SIZE_MAX && i < (sp + 1) * per; i++) {
            int ok = 1;
            for (size_t l = 0; l < nlim; l++)
                ok &= ref[i][lim[l].output == SKY_MAP_PHI ? 4 : lim[l].output == SKY_MAP_YC ? 5 : 2] <= lim[l].max;
            if (ok && i != idx[sp] && rel(ref[i][1], ref[idx[sp]][1]) < 1e-7)
                fail_msg("points %zu and %zu tie at speed %zu: ambiguous", i, idx[sp], sp);
        }
    }
}

static void best_vs_brute_force(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    static const double speeds[] = {30 / 3.6, 60 / 3.6, 90 / 3.6};
    sky_map_spec S;
    spec_for(&S, s, speeds, 3);
    add_axis(&S, "damping=0.02:0.5:7");
    add_axis(&S, "lc=1:4.5:8");
    add_axis(&S, "b=0.1:0.5:3");
    add_axis(&S, "gravity=9.81:9.81:1");   /* one value: never an edge */
    S.outputs = SKY_MAP_COMFORT | SKY_MAP_PHI | SKY_MAP_YC;
    sky_map_plan *P;
    sky_error e;
    if (sky_map_plan_create(&S, &P, &e)) fail_msg("%s", e.msg);
    size_t N = sky_map_plan_size(P);
    assert_int_equal(N, 3 * 7 * 8 * 3);
    sky_map_result *R = malloc(N * sizeof *R);
    double(*ref)[7] = malloc(N * sizeof *ref);
    size_t(*coord)[NDIM_T] = malloc(N * sizeof *coord);
    assert_int_equal(sky_map_execute(P, 0, N, R, &e), SKY_OK);
    for (size_t i = 0; i < N; i++) {
        sky_params p;
        assert_int_equal(sky_map_plan_point(P, i, &p, coord[i], &e), SKY_OK);
        sky_rms r;
        if (sky_rms_eval(&p, &S.input, &r, &e)) fail_msg("%s", e.msg);
        double v[7] = {r.acc, r.acc_wd, r.wz, r.acc_w, r.phi, r.yc, 0};
        memcpy(ref[i], v, sizeof v);
    }
    /* three cases: no limit; yc just below the unconstrained best's at the
     * first speed (so the answer moves there); phi below the least phi of the
     * speed where that is largest (no admissible point there, some elsewhere),
     * with a loose yc limit beside it */
    size_t free_best[3], want[3];
    brute_best(P, (const double(*)[7])ref, NULL, 0, free_best);
    double phimin[3] = {INFINITY, INFINITY, INFINITY};
    for (size_t i = 0; i < N; i++) phimin[coord[i][0]] = fmin(phimin[coord[i][0]], ref[i][4]);
    size_t worst = 0;
    for (size_t k = 1; k < 3; k++) if (phimin[k] > phimin[worst]) worst = k;
    sky_map_limit cases[3][2] = {{{0, 0}}, {{SKY_MAP_YC, 0.999 * ref[free_best[0]][5]}},
                                 {{SKY_MAP_PHI, 0.999 * phimin[worst]}, {SKY_MAP_YC, 1}}};
    const size_t ncase[3] = {0, 1, 2};
    unsigned edges = 0, inner = 0;
    for (int k = 0; k < 3; k++) {
        brute_best(P, (const double(*)[7])ref, cases[k], ncase[k], want);
        if (k == 1) assert_true(want[0] != free_best[0] && want[0] != SIZE_MAX);   /* the limit matters */
        if (k == 2) {
            assert_true(want[worst] == SIZE_MAX);
            assert_true(want[(worst + 1) % 3] != SIZE_MAX || want[(worst + 2) % 3] != SIZE_MAX);
        }
        sky_map_best b[3], c[3];
        sky_map_best_init(P, b);
        assert_int_equal(sky_map_best_update(P, SKY_MAP_ACC_WD, cases[k], ncase[k], 0, N, R, b, &e), SKY_OK);
        /* the same from blocks of 13 in reverse order */
        sky_map_best_init(P, c);
        for (size_t f = (N - 1) / 13 * 13;; f -= 13) {
            size_t n = N - f < 13 ? N - f : 13;
            assert_int_equal(sky_map_best_update(P, SKY_MAP_ACC_WD, cases[k], ncase[k], f, n, R + f, c, &e), SKY_OK);
            if (f == 0) break;
        }
        for (size_t sp = 0; sp < 3; sp++) {
            assert_int_equal(b[sp].index, want[sp]);
            assert_int_equal(c[sp].index, want[sp]);
            if (want[sp] == SIZE_MAX) continue;
            size_t i = want[sp];
            assert_true(c[sp].figure == b[sp].figure && c[sp].edge == b[sp].edge);
            assert_true(b[sp].figure == R[i].acc_wd && b[sp].result.phi == R[i].phi && b[sp].result.yc == R[i].yc);
            assert_close(b[sp].figure, ref[i][1], RTOL_RMS * ref[i][1], 0);
            unsigned edge = 0;
            const size_t count[4] = {7, 8, 3, 1};
            for (int a = 0; a < 4; a++)
                if (count[a] > 1 && (coord[i][1 + a] == 0 || coord[i][1 + a] == count[a] - 1)) edge |= 1u << a;
            assert_int_equal(b[sp].edge, edge);
            edges |= edge;
            inner |= ~edge & 7u;
        }
    }
    assert_true(edges && inner);   /* both kinds of coordinate were checked */
    /* errors: an output the plan does not compute, one that is no output, a NaN limit, past the end */
    sky_map_best b[3];
    sky_map_best_init(P, b);
    sky_map_limit w = {SKY_MAP_ACC_W, 1};
    assert_int_equal(sky_map_best_update(P, SKY_MAP_ACC_WD, &w, 1, 0, N, R, b, &e), SKY_EINVAL);
    assert_int_equal(sky_map_best_update(P, SKY_MAP_ACC_W, NULL, 0, 0, N, R, b, &e), SKY_EINVAL);
    assert_int_equal(sky_map_best_update(P, SKY_MAP_PHI | SKY_MAP_YC, NULL, 0, 0, N, R, b, &e), SKY_EINVAL);
    w = (sky_map_limit){SKY_MAP_PHI, NAN};
    assert_int_equal(sky_map_best_update(P, SKY_MAP_ACC_WD, &w, 1, 0, N, R, b, &e), SKY_EINVAL);
    assert_int_equal(sky_map_best_update(P, SKY_MAP_ACC_WD, NULL, 0, 1, N, R, b, &e), SKY_ERANGE);
    for (size_t sp = 0; sp < 3; sp++) assert_true(b[sp].index == SIZE_MAX);   /* untouched */
    /* outputs by name */
    const unsigned bits[6] = {SKY_MAP_ACC, SKY_MAP_ACC_WD, SKY_MAP_WZ, SKY_MAP_ACC_W, SKY_MAP_PHI, SKY_MAP_YC};
    const char *names[6] = {"rms_acc", "rms_acc_wd", "wz", "rms_acc_w", "rms_phi", "rms_y"};
    const char *brief[6] = {"acc", "acc_wd", "wz", "acc_w", "phi", "y"};
    const char *units[6] = {"m/s^2", "m/s^2", "-", "m/s^2", "rad", "m"};
    for (int k = 0; k < 6; k++) {
        assert_string_equal(sky_map_output_name(bits[k]), names[k]);
        assert_string_equal(sky_map_output_unit(bits[k]), units[k]);
        assert_int_equal(sky_map_output_parse(names[k]), bits[k]);
        assert_int_equal(sky_map_output_parse(brief[k]), bits[k]);
    }
    assert_int_equal(sky_map_output_parse("yc"), 0);
    assert_null(sky_map_output_name(SKY_MAP_COMFORT));
    assert_true(sky_map_result_value(&R[5], SKY_MAP_PHI) == R[5].phi && isnan(sky_map_result_value(&R[5], 0)));
    free(coord);
    free(ref);
    free(R);
    sky_map_plan_destroy(P);
    sky_spectrum_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(points_vs_rms),
        cmocka_unit_test(mass_inertia_periodic),
        cmocka_unit_test(undamped_points),
        cmocka_unit_test(closed_vs_general),
        cmocka_unit_test(user_model),
        cmocka_unit_test(structure_vs_direct),
        cmocka_unit_test(thread_independence),
        cmocka_unit_test(streaming),
        cmocka_unit_test(index_order),
        cmocka_unit_test(bad_ranges),
        cmocka_unit_test(best_vs_brute_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* Model files (sky_model_*, docs/models.md): a random stable model against
 * numpy (tests/oracle/gen_model.py), the shipped meisinger-cabin.model
 * against the built-in cabin (params, modes, freqresp) to 1e-10, parameter
 * changes, malformed files with FILE:LINE messages, and the program's
 * params/modes/freqresp --model. */
#include "testutil.h"
#include "../src/internal.h"
#include <complex.h>

static sky_model *cabin(void) { return tu_model_load("models/meisinger-cabin.model"); }

static double param(const sky_model *m, const char *name)
{
    int i = sky_model_param_index(m, name);
    if (i < 0) fail_msg("model has no parameter %s", name);
    return sky_model_param_value(m, (size_t)i);
}

/* ------------------------------------------------ random model vs numpy */

/* A model against its numpy reference: H at every listed omega and input and
 * output, the eigenvalues, the residuals (n states; the file has 2 inputs, 3
 * outputs, 12 frequencies). */
static void check_oracle(sky_model *m, const char *ref, int n)
{
    tu_table t = tu_load(ref);
    assert_int_equal(sky_model_nstates(m), (size_t)n);
    double condV = NAN, normA = NAN;
    size_t nH = 0, nE = 0;
    double complex ev[16];
    for (size_t l = 0; l < t.nlines; l++) {
        char kind[16], name[64];
        if (sscanf(t.line[l], "%15s", kind) != 1) continue;
        if (!strcmp(kind, "param")) {
            double v;
            assert_int_equal(sscanf(t.line[l], "%*s %63s %lf", name, &v), 2);
            /* muparser against Python's math: sqrt, exp, sin each correctly
             * rounded or within an ulp, a few operations: 8 eps */
            assert_close(param(m, name), v, 8 * EPS, 0);
        } else if (!strcmp(kind, "H")) {
            int in, out;
            double w, re, im, cond, scale;
            assert_int_equal(sscanf(t.line[l], "%*s %d %d %lf %lf %lf %lf %lf", &in, &out, &w, &re, &im, &cond, &scale), 7);
            double complex H, Hn;
            assert_int_equal(sky_model_freqresp(m, (size_t)in, (size_t)out, w, &H, NULL), SKY_OK);
            /* the Hessenberg path, batch of one */
            assert_int_equal(sky_model_freqresp_n(m, (size_t)in, (size_t)out, &w, 1, &Hn, NULL), SKY_OK);
            /* every solve here backward stable: |dH| <= ~cond(jwI - A) eps SCALE
             * each (SCALE = |C| |x| + |D| bounds |H| without cancellation; the
             * Hessenberg reduction is orthogonal), and the expression entries
             * differ by an ulp at most: 64 cond eps SCALE */
            double tol = 64 * cond * EPS * scale;
            if (!(cabs(H - CMPLX(re, im)) <= tol) || !(cabs(Hn - CMPLX(re, im)) <= tol))
                fail_msg("H(%d->%d, w=%g) = %.17g%+.17gi (Hessenberg %.17g%+.17gi), numpy %.17g%+.17gi (tol %.3g)", in,
                         out, w, creal(H), cimag(H), creal(Hn), cimag(Hn), re, im, tol);
            nH++;
        } else if (!strcmp(kind, "eig")) {
            double re, im;
            assert_int_equal(sscanf(t.line[l], "%*s %lf %lf", &re, &im), 2);
            ev[nE++] = CMPLX(re, im);
        } else if (!strcmp(kind, "condV")) {
            condV = strtod(t.line[l] + 6, NULL);
        } else if (!strcmp(kind, "normA")) {
            normA = strtod(t.line[l] + 6, NULL);
        }
    }
    assert_int_equal(nH, 2 * 3 * 12);
    assert_int_equal(nE, (size_t)n);
    sky_mode md[16];
    double complex V[256];
    double res[16];
    assert_int_equal(sky_model_modes(m, md, V, res, NULL), SKY_OK);
    /* Bauer-Fike: an eigenvalue moves by <= condV |dA| with |dA| ~ n eps |A|
     * for either solver; 64 times that */
    double tol = 64 * n * condV * EPS * normA;
    for (int k = 0; k < n; k++) {
        double best = INFINITY;
        for (int j = 0; j < n; j++)
            if (cabs(md[k].lambda - ev[j]) < best) best = cabs(md[k].lambda - ev[j]);
        if (!(best <= tol)) fail_msg("eigenvalue %d = %g%+gi: nearest numpy one %.3g away (> %.3g)", k, creal(md[k].lambda),
                                     cimag(md[k].lambda), best, tol);
        assert_close(md[k].omega_n, cabs(md[k].lambda), 4 * EPS, 0);
        assert_close(md[k].zeta, -creal(md[k].lambda) / cabs(md[k].lambda), 4 * EPS, 0);
        assert_true(res[k] <= SKY_MODEL_RESIDUAL_BOUND(n));
        /* the residual as reported: |A v - lambda v|_inf / (|A|_1 |v|_inf), here recomputed */
        const double *A = sky_model_A(m);
        double rmax = 0, vmax = 0, n1 = 0;
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int i = 0; i < n; i++) s += fabs(A[i + n * j]);
            if (s > n1) n1 = s;
        }
        for (int i = 0; i < n; i++) {
            double complex s = -md[k].lambda * V[i + n * k];
            for (int j = 0; j < n; j++) s += A[i + n * j] * V[j + n * k];
            if (cabs(s) > rmax) rmax = cabs(s);
            if (cabs(V[i + n * k]) > vmax) vmax = cabs(V[i + n * k]);
        }
        assert_close(res[k], rmax / (n1 * vmax), 1e-6, 1e-300);
    }
    tu_table_free(&t);
}

static void random_vs_numpy(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("tests/data/model_random.model");
    assert_int_equal(sky_model_ninputs(m), 2);
    assert_int_equal(sky_model_noutputs(m), 3);
    assert_string_equal(sky_model_output_unit(m, 1), "m/s");
    sky_model_quantity q;
    int order;
    double x;
    assert_int_equal(sky_model_input(m, 1, &q, &order, &x), SKY_OK);
    assert_int_equal(q, SKY_MQ_VERTICAL_LEFT);
    assert_int_equal(order, 2);
    assert_true(x == 3.5);
    check_oracle(m, "model_random_ref.txt", 6);
    sky_model_destroy(m);
}

/* The [mck] form: its state space against numpy's second-order response
 * (no state space there) and the quadratic eigenvalues of the pencil. */
static void mck_vs_numpy(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("tests/data/model_mck.model");
    assert_int_equal(sky_model_ninputs(m), 2);
    assert_int_equal(sky_model_noutputs(m), 3);
    check_oracle(m, "model_mck_ref.txt", 6);
    /* x = [q; q']: the states are the degrees of freedom, then their rates */
    static const char *const names[6] = {"z", "phi", "theta", "z_d", "phi_d", "theta_d"};
    for (int i = 0; i < 6; i++) assert_string_equal(sky_model_state_name(m, (size_t)i), names[i]);
    /* A = [0 I; ...] exactly */
    const double *A = sky_model_A(m);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 6; j++) assert_true(A[i + 6 * j] == (j == i + 3 ? 1.0 : 0.0));
    sky_model_destroy(m);
}

/* ------------------------------------------ the cabin model vs built-in */

/* Parameter sets: the paper's, and changes of each parameter the matrices use. */
typedef struct pset { const char *name; double value; } pset;
static const pset psets[][3] = {
    {{NULL, 0}},
    {{"damping", 0.05}, {NULL, 0}},
    {{"mass", 6500}, {"lc", 2.5}, {NULL, 0}},
    {{"b", 0.1}, {"inertia", 4000}, {NULL, 0}},
    {{"speed", 100 / 3.6}, {"gravity", 9.80665}, {NULL, 0}},
    {{"a", 0.35}, {"damping", 1.7}, {NULL, 0}},
    {{"b", 0}, {"damping", 0}, {NULL, 0}},
};
#define NPSETS (sizeof psets / sizeof psets[0])

static void apply(sky_model *m, sky_params *p, const pset *s)
{
    for (; s->name; s++) {
        sky_error e;
        if (sky_model_set(m, s->name, s->value, &e)) fail_msg("set %s: %s", s->name, e.msg);
        *sky_param_field(p, sky_param_index(s->name)) = s->value;
    }
}

/* Both sides evaluate the same closed forms in a few floating-point
 * operations (in other orders): agreement to 1e-10 relative is the issue's
 * requirement and leaves a margin of about 1e5 over rounding. */
#define REL 1e-10

static void cabin_params(void **state)
{
    (void)state;
    for (size_t s = 0; s < NPSETS; s++) {
        sky_model *m = cabin();
        sky_params p = sky_params_default();
        apply(m, &p, psets[s]);
        for (int i = 0; i < SKY_PARAM_COUNT; i++)
            assert_close(param(m, sky_param_name(i)), *sky_param_field(&p, i), REL, 0);
        sky_derived d;
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        const struct { const char *k; double v; } rows[] = {
            {"J_B", d.JB}, {"ratio", d.ratio}, {"kappa", d.kappa}, {"omega0", d.omega0}, {"f0", d.f0},
            {"f_exc", d.f_exc}, {"Omega", d.Omega}, {"eta", d.eta}, {"beta0", d.beta0}, {"y0", d.y0},
            {"joint_acc", d.joint_acc}};
        for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) assert_close(param(m, rows[r].k), rows[r].v, REL, 0);
        sky_model_destroy(m);
    }
}

static void cabin_modes(void **state)
{
    (void)state;
    for (size_t s = 0; s < NPSETS; s++) {
        sky_model *m = cabin();
        sky_params p = sky_params_default();
        apply(m, &p, psets[s]);
        double Ac[4], Bc[6], Cc[6], Dc[9];
        sky_mode ref[2], md[2];
        double complex Vr[4], V[4];
        double res[2];
        assert_int_equal(sky_ss_cabin(&p, Ac, Bc, Cc, Dc, NULL), SKY_OK);
        assert_int_equal(sky_eig(2, Ac, 2, ref, Vr, NULL), SKY_OK);
        assert_int_equal(sky_model_modes(m, md, V, res, NULL), SKY_OK);
        for (int k = 0; k < 2; k++) {
            double sc = cabs(ref[k].lambda);
            assert_close(creal(md[k].lambda), creal(ref[k].lambda), 0, REL * sc);
            assert_close(cimag(md[k].lambda), cimag(ref[k].lambda), 0, REL * sc);
            assert_close(md[k].omega_n, ref[k].omega_n, REL, 0);
            assert_close(md[k].f_n, ref[k].f_n, REL, 0);
            if (isnan(ref[k].zeta)) assert_true(isnan(md[k].zeta));
            else assert_close(md[k].zeta, ref[k].zeta, REL, 1e-300);
            for (int i = 0; i < 2; i++) assert_true(cabs(V[i + 2 * k] - Vr[i + 2 * k]) <= REL);
            assert_true(res[k] <= SKY_MODEL_RESIDUAL_BOUND(2));
        }
        sky_model_destroy(m);
    }
}

/* H of the built-in cabin from the state-space form (sky_ss_cabin), for one
 * of its inputs u_j (beta, beta', beta''), solved in closed form (2x2). */
/* (j w)^k, exactly: cpow(0, 0) is not 1 in every libm */
static double complex jw_pow(double w, int k)
{
    double complex r = 1;
    while (k-- > 0) r *= CMPLX(0, w);
    return r;
}

static double complex cabin_ss_H(const double *A, const double *B, const double *C, const double *D, int out, int j,
                                 double w, double *scale)
{
    double complex m11 = CMPLX(-A[0], w), m12 = -A[2], m21 = -A[1], m22 = CMPLX(-A[3], w);
    double complex det = m11 * m22 - m12 * m21;
    double complex b1 = B[0 + 2 * j], b2 = B[1 + 2 * j];
    double complex x1 = (m22 * b1 - m12 * b2) / det, x2 = (m11 * b2 - m21 * b1) / det;
    /* the size of the terms, a scale for the rounding error when they cancel */
    if (scale) *scale = cabs(C[out] * x1) + cabs(C[out + 3] * x2) + fabs(D[out + 3 * j]);
    return C[out + 3 * 0] * x1 + C[out + 3 * 1] * x2 + D[out + 3 * j];
}

static void cabin_freqresp(void **state)
{
    (void)state;
    static const char *const outs[3] = {"phi", "yc", "acc"};
    static const sky_output bout[3] = {SKY_OUT_PHI, SKY_OUT_YC, SKY_OUT_ACC};
    static const char *const suffix[3] = {"", "_d", "_dd"};
    const double w[] = {0.0, 0.01, 0.3, 1.0, 1.77, 1.8083141320025125, 2.5, 10.0, 43.6, 300.0, 1e4};
    for (size_t s = 0; s < NPSETS; s++) {
        sky_model *m = cabin();
        sky_params p = sky_params_default();
        apply(m, &p, psets[s]);
        sky_derived d;
        double A[4], B[6], C[6], D[9];
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        assert_int_equal(sky_ss_cabin(&p, A, B, C, D, NULL), SKY_OK);
        for (int o = 0; o < 3; o++) {
            int oi = sky_model_output_index(m, outs[o]);
            assert_true(oi >= 0);
            /* the batch (Hessenberg) path against the single-point zgesv one */
            for (size_t ii = 0; ii < 12; ii++) {
                enum { NW = sizeof w / sizeof w[0] };
                double complex Hb[NW];
                assert_int_equal(sky_model_freqresp_n(m, ii, (size_t)oi, w, NW, Hb, NULL), SKY_OK);
                for (size_t k = 0; k < NW; k++) {
                    double complex H1;
                    assert_int_equal(sky_model_freqresp(m, ii, (size_t)oi, w[k], &H1, NULL), SKY_OK);
                    double sc;
                    cabin_ss_H(A, B, C, D, o, (int)(ii % 3), w[k], &sc);
                    sc /= 4 * 2 * p.a;
                    if (isinf(creal(H1))) assert_true(isinf(creal(Hb[k])));
                    else if (!(cabs(Hb[k] - H1) <= REL * sc + 1e-300))
                        fail_msg("set %zu input %zu %s w=%g: batch %.17g%+.17gi, single %.17g%+.17gi", s, ii, outs[o],
                                 w[k], creal(Hb[k]), cimag(Hb[k]), creal(H1), cimag(H1));
                }
            }
            sky_response r;
            assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, bout[o], NULL), SKY_OK);
            for (size_t k = 0; k < sizeof w / sizeof w[0]; k++) {
                if (p.damping == 0 && fabs(w[k] - d.omega0) < 1e-3) continue;   /* the undamped pole itself */
                double complex sum = 0, Hb = sky_response_eval(&r, w[k]);
                for (int axle = 1; axle <= 4; axle++)
                    for (int j = 0; j < 3; j++) {
                        char name[16];
                        snprintf(name, sizeof name, "cl%d%s", axle, suffix[j]);
                        int ii = sky_model_input_index(m, name);
                        assert_true(ii >= 0);
                        double complex H;
                        assert_int_equal(sky_model_freqresp(m, (size_t)ii, (size_t)oi, w[k], &H, NULL), SKY_OK);
                        /* the single input: a quarter of beta's column over 2a */
                        double sc;
                        double complex ref = cabin_ss_H(A, B, C, D, o, j, w[k], &sc) / (4 * 2 * p.a);
                        sc = sc / (4 * 2 * p.a) + 1e-300;
                        if (!(cabs(H - ref) <= REL * sc))
                            fail_msg("set %zu %s<-%s w=%g: %.17g%+.17gi vs %.17g%+.17gi", s, outs[o], name, w[k],
                                     creal(H), cimag(H), creal(ref), cimag(ref));
                        sum += jw_pow(w[k], j) * H;
                    }
                /* all twelve inputs of one crosslevel seen at zero delay: the
                 * built-in H from beta, times beta per crosslevel 1/(2a) */
                double complex want = Hb / (2 * p.a);
                /* |H| terms of the sum can exceed |H_beta| (cancellation near
                 * the anti-resonance): scale by the largest term */
                double sc = cabs(want) + 1e-300;
                double big = 0;
                for (int j = 0; j < 3; j++) {
                    double t;
                    cabin_ss_H(A, B, C, D, o, j, w[k], &t);
                    t *= cabs(jw_pow(w[k], j)) / (2 * p.a);
                    if (t > big) big = t;
                }
                if (big > sc) sc = big;
                if (!(cabs(sum - want) <= REL * sc))
                    fail_msg("set %zu %s w=%g: sum %.17g%+.17gi vs built-in %.17g%+.17gi", s, outs[o], w[k], creal(sum),
                             cimag(sum), creal(want), cimag(want));
            }
        }
        sky_model_destroy(m);
    }
}

/* The whole vehicle from the crosslevel at speed v: the four axles' delays
 * give the built-in model's planar filter, |H_cl| 2a = |H_beta| |cos(pi n La)
 * cos(pi n Lb)|, n = omega/(2 pi v) (sky_geo_filter2), and the phase of the
 * axle average, e^(-j omega (La + Lb)/(2v)) times the sign of the cosines. */
static void cabin_quantity(void **state)
{
    (void)state;
    static const char *const outs[3] = {"phi", "yc", "acc"};
    static const sky_output bout[3] = {SKY_OUT_PHI, SKY_OUT_YC, SKY_OUT_ACC};
    const double speeds[3] = {20 / 3.6, 50 / 3.6, 120 / 3.6};
    double w[40];
    for (int k = 0; k < 40; k++) w[k] = 0.05 * pow(1.25, k);   /* 0.05 .. 300 rad/s */
    for (size_t s = 0; s < NPSETS; s++) {
        sky_model *m = cabin();
        sky_params p = sky_params_default();
        apply(m, &p, psets[s]);
        sky_derived d;
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        for (int o = 0; o < 3; o++) {
            sky_response r;
            assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, bout[o], NULL), SKY_OK);
            for (int iv = 0; iv < 3; iv++) {
                double v = speeds[iv];
                double complex Hq[40];
                assert_int_equal(sky_model_freqresp_quantity(m, SKY_MQ_CROSSLEVEL, (size_t)sky_model_output_index(m, outs[o]),
                                                             v, w, 40, Hq, NULL), SKY_OK);
                for (int k = 0; k < 40; k++) {
                    double complex Hb = sky_response_eval(&r, w[k]);
                    if (isinf(creal(Hb))) continue;
                    double n = w[k] / (2 * M_PI * v);
                    double g = cos(M_PI * n * 2) * cos(M_PI * n * 6);
                    assert_close(g * g, sky_geo_filter2(n, 2, 6), 1e-12, 1e-15);
                    double complex want = Hb / (2 * p.a) * g * cexp(CMPLX(0, -w[k] * 4 / v));
                    /* the 1e-10, relative to |H_beta|/(2a) (the largest
                     * difference seen is 3.3e-14, at D = 1.7, 0.05 rad/s, where
                     * the derivative terms cancel most) */
                    double sc = cabs(Hb) / (2 * p.a) + 1e-300;
                    if (!(cabs(Hq[k] - want) <= REL * sc))
                        fail_msg("set %zu %s v=%g w=%g: %.17g%+.17gi, built-in x filter %.17g%+.17gi", s, outs[o], v,
                                 w[k], creal(Hq[k]), cimag(Hq[k]), creal(want), cimag(want));
                }
            }
        }
        sky_error e;
        double complex H;
        assert_int_equal(sky_model_freqresp_quantity(m, SKY_MQ_ALIGNMENT, 0, 10, w, 1, &H, &e), SKY_EINVAL);
        assert_non_null(strstr(e.msg, "has no input reading alignment"));
        assert_int_equal(sky_model_freqresp_quantity(m, SKY_MQ_CROSSLEVEL, 0, 0, w, 1, &H, &e), SKY_EINVAL);
        sky_model_destroy(m);
    }
}

static void cabin_geometry(void **state)
{
    (void)state;
    sky_model *m = cabin();
    assert_int_equal(sky_model_ninputs(m), 12);
    const double x[4] = {0, 2, 6, 8};
    for (size_t i = 0; i < 12; i++) {
        sky_model_quantity q;
        int order;
        double xi;
        assert_int_equal(sky_model_input(m, i, &q, &order, &xi), SKY_OK);
        assert_int_equal(q, SKY_MQ_CROSSLEVEL);
        assert_int_equal(order, (int)(i % 3));
        assert_true(xi == x[i / 3]);
    }
    /* positions are expressions: they follow their parameters */
    assert_int_equal(sky_model_set(m, "La", 2.5, NULL), SKY_OK);
    double xi;
    sky_model_input(m, 11, NULL, NULL, &xi);
    assert_true(xi == 8.5);
    sky_model_input(m, 4, NULL, NULL, &xi);
    assert_true(xi == 2.5);
    assert_string_equal(sky_model_state_name(m, 1), "phidot");
    assert_int_equal(sky_model_state_index(m, "phi"), 0);
    assert_int_equal(sky_model_input(m, 12, NULL, NULL, NULL), SKY_EINVAL);
    sky_model_destroy(m);
}

/* ---------------------------------------------------- parameter changes */

static void set_rules(void **state)
{
    (void)state;
    sky_model *m = cabin();
    sky_error e;
    assert_int_equal(sky_model_set(m, "J_B", 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "derived"));
    assert_int_equal(sky_model_set(m, "nosuch", 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "no parameter 'nosuch'"));
    assert_int_equal(sky_model_set(m, "mass", NAN, &e), SKY_EPARAM);
    /* a value that leaves the derived ones non-finite: refused with the line,
     * and the model keeps its values */
    double w0 = param(m, "omega0"), a21 = sky_model_A(m)[1];
    assert_int_equal(sky_model_set(m, "gravity", -1, &e), SKY_EPARAM);
    assert_non_null(strstr(e.msg, "with gravity = -1: "));
    assert_non_null(strstr(e.msg, "meisinger-cabin.model:35: parameter 'omega0' = 'sqrt(kappa*gravity)' is nan"));
    assert_true(param(m, "omega0") == w0);
    assert_true(param(m, "gravity") == 9.81);
    assert_true(sky_model_A(m)[1] == a21);
    /* a good change re-evaluates the derived parameters and the matrices */
    assert_int_equal(sky_model_set(m, "mass", 6000, &e), SKY_OK);
    assert_close(param(m, "J_B"), 10000 + 6000 * 4, 4 * EPS, 0);
    assert_close(sky_model_A(m)[1], -6000 * 2 * 9.81 / 34000.0, 8 * EPS, 0);
    assert_string_equal(sky_model_param_expr(m, (size_t)sky_model_param_index(m, "mass")), "6000");
    assert_int_equal(sky_model_set(m, "damping", 0.1, &e), SKY_OK);
    assert_string_equal(sky_model_param_expr(m, (size_t)sky_model_param_index(m, "damping")), "0.1");
    sky_model_destroy(m);
}

/* ------------------------------------------------------ malformed files */

static const char good_head[] = "[model]\nname = t\n[parameters]\nk = 2\n";

static void expect_bad(const char *text, int code, const char *msg)
{
    sky_model *m = (sky_model *)1;
    sky_error e;
    int rc = sky_model_parse(text, strlen(text), "t.model", &m, &e);
    if (rc != code) fail_msg("code %d, want %d (%s) for:\n%s", rc, code, e.msg, text);
    assert_null(m);
    if (!strstr(e.msg, msg)) fail_msg("message '%s' lacks '%s'", e.msg, msg);
}

static void bad_files(void **state)
{
    (void)state;
    char buf[2048];
#define WITH(body) (snprintf(buf, sizeof buf, "%s%s", good_head, body), buf)
    expect_bad(WITH("[ss]\nA = -k, foo; 1, 2\n"), SKY_EPARSE, "t.model:6: A(1,2) = 'foo': unknown name 'foo'");
    expect_bad(WITH("j = q + 1\nq = 3\n[ss]\nA = -1\n"), SKY_EPARSE,
               "t.model:5: parameter 'j' = 'q + 1' uses 'q' before it is defined (line 6)");
    expect_bad(WITH("j = j + 1\n[ss]\nA = -1\n"), SKY_EPARSE, "t.model:5: parameter 'j' = 'j + 1' names itself");
    expect_bad(WITH("[ss]\nA = 0, 1;\n    -k\n"), SKY_EPARSE, "t.model:7: A: row 2 has 1 entries, row 1 has 2");
    expect_bad(WITH("[ss]\nA = 0, 1, 2; 3, 4, 5\n"), SKY_EPARSE, "t.model:6: A is 2×3; it must be square");
    expect_bad(WITH("[inputs]\nu = crosslevel at 0\n[ss]\nA = -1\nB = 1, 2\n"), SKY_EPARSE,
               "t.model:9: B is 1×2; it must be 1×1 (states × inputs");
    expect_bad(WITH("[outputs]\ny = m\n[ss]\nA = -1\n"), SKY_EPARSE, "t.model: [ss] has no C; it must be 1×1");
    expect_bad(WITH("[inputs]\nu = heave at 0\n[ss]\nA = -1\nB = 1\n"), SKY_EPARSE,
               "t.model:6: input 'u': 'heave' is not a track quantity");
    expect_bad(WITH("[inputs]\nu = alignment''' at 0\n[ss]\nA = -1\nB = 1\n"), SKY_EPARSE,
               "t.model:6: input 'u': at most the second derivative");
    expect_bad(WITH("[inputs]\nu = alignment 0\n[ss]\nA = -1\nB = 1\n"), SKY_EPARSE,
               "t.model:6: input 'u': expected 'QUANTITY at X'");
    /* found in review: an external input with a position (it has none), and a
     * name too long for the derived names (NAME_d was cut, and could clash) */
    expect_bad(WITH("[inputs]\nT = external at 3\n[ss]\nA = -1\nB = 1\n"), SKY_EPARSE,
               "t.model:6: input 'T': an external input (an actuator) has no position on the track");
    {
        char longname[200], body[400];
        memset(longname, 'q', 65);
        longname[65] = '\0';
        snprintf(body, sizeof body, "%s = 3\n[ss]\nA = -1\n", longname);
        expect_bad(WITH(body), SKY_EPARSE, "is not a parameter name (letters, digits and _, starting with a letter "
                   "or _, at most 64)");
        longname[64] = '\0';   /* 64 bytes are a name */
        snprintf(body, sizeof body, "%s = 3\n[ss]\nA = -1\n", longname);
        sky_model *mm = NULL;
        sky_error e;
        const char *text = WITH(body);
        assert_int_equal(sky_model_parse(text, strlen(text), "t.model", &mm, &e), SKY_OK);
        sky_model_destroy(mm);
    }
    expect_bad(WITH("[inputs]\nu = vertical-right at -k\n[ss]\nA = -1\nB = 1\n"), SKY_EPARAM,
               "t.model:6: input 'u' at -2 m: a position is >= 0 m");
    expect_bad(WITH("[ss]\nA = 1/0\n"), SKY_EPARAM, "t.model:6: A(1,1) = '1/0' is inf, not a finite number");
    expect_bad(WITH("z = sqrt(-k)\n[ss]\nA = z\n"), SKY_EPARAM, "t.model:5: parameter 'z' = 'sqrt(-k)' is nan");
    expect_bad(WITH("[ss]\nA = (k + 1\n"), SKY_EPARSE, "t.model:6: A: unbalanced parentheses");
    expect_bad(WITH("[ss]\nA = k +* 2\n"), SKY_EPARSE, "t.model:6: A(1,1) = 'k +* 2': malformed expression (muparser: Unexpected operator \"*\" found at position 3)");
    expect_bad(WITH("k = 3\n[ss]\nA = -1\n"), SKY_EPARSE, "t.model:5: parameter 'k' defined twice (first at line 4)");
    expect_bad(WITH("sin = 3\n[ss]\nA = -1\n"), SKY_EPARSE, "t.model:5: 'sin' is a built-in name");
    expect_bad(WITH("[gizmo]\n"), SKY_EPARSE, "t.model:5: unknown section [gizmo]");
    expect_bad(WITH("[outputs]\ny =\n[ss]\nA = -1\nC = 1\n"), SKY_EPARSE, "t.model:6: output 'y' has no unit");
    expect_bad(WITH("[states]\np = m\nq = m/s\n[ss]\nA = -1\n"), SKY_EPARSE,
               "t.model:5: [states] names 2 states, but A is 1×1");
    expect_bad(WITH("[ss]\nA = -1\nA = -2\n"), SKY_EPARSE, "t.model:7: A given twice (first at line 6)");
    expect_bad(WITH("[ss]\nA = 1,,2\n"), SKY_EPARSE, "t.model:6: A: empty entry in row 1");
    expect_bad(WITH(""), SKY_EPARSE, "t.model: no [ss] section: the model needs A, B, C, D (or M, C, K in [mck]");
    /* the [mck] form */
    expect_bad(WITH("[dofs]\nq = m\np = rad\n[mck]\nM = 1, 1; 1, 1\nK = k, 0; 0, k\n"), SKY_EPARAM,
               "t.model:9: the mass matrix M is singular (pivot 2 is 0)");
    expect_bad(WITH("[dofs]\nq = m\np = rad\n[mck]\nM = 1, 1; 1, 1 + 1e-15\n"), SKY_EPARAM,
               "t.model:9: the mass matrix M is singular to working precision (reciprocal condition number");
    expect_bad(WITH("[inputs]\nu = alignment at 0\n[dofs]\nq = m\n[mck]\nM = 1\nF = 1, 2\n"), SKY_EPARSE,
               "t.model:11: F is 1×2; it must be 1×1 (dofs × inputs");
    expect_bad(WITH("[outputs]\ny = m\n[dofs]\nq = m\n[mck]\nM = 1\nCa = 1, 2\n"), SKY_EPARSE,
               "t.model:11: Ca is 1×2; it must be 1×1 (outputs × dofs");
    expect_bad(WITH("[mck]\nM = 1\n"), SKY_EPARSE, "t.model: [mck] needs the degrees of freedom in [dofs]");
    expect_bad(WITH("[dofs]\nq = m\n[mck]\nK = 1\n"), SKY_EPARSE, "t.model: [mck] needs the mass matrix M (1×1");
    expect_bad(WITH("[dofs]\nq = m\n[mck]\nM = 1\n[ss]\nA = -1\n"), SKY_EPARSE,
               "t.model:7: [mck] and [ss] (line 9) both given");
    expect_bad(WITH("[dofs]\nq = m\n[states]\na = m\n[mck]\nM = 1\n"), SKY_EPARSE,
               "t.model:7: [states] with [mck]");
    expect_bad(WITH("[dofs]\nq = m\n[ss]\nA = -1\n"), SKY_EPARSE, "t.model:5: [dofs] belongs to the [mck] form");
    expect_bad(WITH("[dofs]\nq = m\nq_d = m\n[mck]\nM = 1, 0; 0, 1\n"), SKY_EPARSE,
               "t.model:6: the rate of 'q' is the state 'q_d', which is a degree of freedom too");
    expect_bad(WITH("[dofs]\nq = m\n[mck]\nM = 1\nA = 1\n"), SKY_EPARSE,
               "t.model:9: [mck] holds M, C, K, F, Cq, Cv, Ca and D, not 'A'");
    expect_bad("k = 1\n", SKY_EPARSE, "t.model:1: text before the first section");
    expect_bad(WITH("[ss]\nA = -1\nE = 1\n"), SKY_EPARSE, "t.model:7: [ss] holds A, B, C and D, not 'E'");
    static const char nul[] = "[model]\nname = t\0x\n";
    sky_model *m;
    sky_error e;
    assert_int_equal(sky_model_parse(nul, sizeof nul - 1, "n.model", &m, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "n.model:2: a NUL byte"));
    assert_int_equal(sky_model_load("/nonexistent/x.model", &m, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "/nonexistent/x.model"));
#undef WITH
}

/* Accepted forms: comments, continuation lines, "M = 0", omitted D, CRLF. */
static void good_forms(void **state)
{
    (void)state;
    static const char text[] =
        "\xEF\xBB\xBF# a comment\r\n"
        "[model]\r\nname = two masses ; comment\r\n"
        "[parameters]\r\nk = 2 # stiffness\r\nc = 0.1*k\r\n"
        "[inputs]\r\nu = alignment' at 1.5\r\n"
        "[outputs]\r\ny = m\r\nf = N\r\n"
        "[ss]\r\n"
        "A = 0, 1;\r\n"
        "    -k, -c   # continuation\r\n"
        "\r\n"
        "B = 0; 1\r\n"
        "C = 1, 0; k, c\r\n";
    sky_model *m;
    sky_error e;
    if (sky_model_parse(text, sizeof text - 1, "g.model", &m, &e)) fail_msg("%s", e.msg);
    assert_string_equal(sky_model_title(m), "two masses");
    assert_int_equal(sky_model_nstates(m), 2);
    assert_string_equal(sky_model_state_name(m, 1), "x2");
    assert_true(sky_model_A(m)[1] == -2 && sky_model_A(m)[3] == -0.2);
    assert_true(sky_model_C(m)[1] == 2);
    assert_true(sky_model_D(m)[0] == 0 && sky_model_D(m)[1] == 0);
    assert_int_equal(sky_model_param_derived(m, 1), 1);
    assert_int_equal(sky_model_param_derived(m, 0), 0);
    /* H = C (jw - A)^-1 B: for y, 1/(k - w^2 + j c w) */
    double complex H;
    assert_int_equal(sky_model_freqresp(m, 0, 0, 0.5, &H, NULL), SKY_OK);
    double complex ref = 1.0 / CMPLX(2 - 0.25, 0.2 * 0.5);
    assert_true(cabs(H - ref) <= 8 * EPS * cabs(ref));
    assert_int_equal(sky_model_freqresp(m, 1, 0, 0.5, &H, &e), SKY_EINVAL);
    sky_model_destroy(m);
    /* "D = 0" is the zero matrix of any shape; an undamped pole gives inf */
    static const char t2[] = "[inputs]\nu = crosslevel at 0\nv = crosslevel at 1\n[outputs]\ny = m\n"
                             "[ss]\nA = 0, 1; -4, 0\nB = 0, 0; 1, 1\nC = 1, 0\nD = 0\n";
    if (sky_model_parse(t2, sizeof t2 - 1, "z.model", &m, &e)) fail_msg("%s", e.msg);
    assert_int_equal(sky_model_freqresp(m, 1, 0, 2.0, &H, NULL), SKY_OK);
    assert_true(isinf(creal(H)));
    /* the batch path: the pole exactly (the Hessenberg form of this A is A
     * itself, so the pivot is exactly 0), and 1/(4 - w^2) beside it */
    double wz[2] = {2.0, 1.0};
    double complex Hz[2];
    assert_int_equal(sky_model_freqresp_n(m, 1, 0, wz, 2, Hz, NULL), SKY_OK);
    assert_true(isinf(creal(Hz[0])));
    assert_true(cabs(Hz[1] - 1.0 / 3.0) <= 4 * EPS);
    assert_int_equal(sky_model_freqresp_n(m, 1, 0, (double[]){NAN}, 1, Hz, &e), SKY_EINVAL);
    sky_model_destroy(m);
}

/* Allocation failures: the k-th request of load, set, freqresp(_n) and modes
 * failed in turn (the sweep of tests/test_faults.c, for this module): every
 * one gives SKY_ENOMEM with a message and frees what it took (valgrind and
 * ASan check the latter), and the clean run still gives the same H. */
static int run_all(double complex *H, sky_error *e)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/models/meisinger-cabin.model", tu_top());
    sky_model *m;
    int rc = sky_model_load(path, &m, e);
    if (rc) return rc;
    sky_mode md[2];
    double w2[2] = {3.0, 5.0};
    double complex H2[2];
    if (!(rc = sky_model_set(m, "mass", 6000, e)) && !(rc = sky_model_freqresp(m, 2, 2, 3.0, H, e)) &&
        !(rc = sky_model_freqresp_n(m, 2, 2, w2, 2, H2, e)))
        rc = sky_model_modes(m, md, NULL, NULL, e);
    sky_model_destroy(m);
    return rc;
}

static void alloc_failures(void **state)
{
    (void)state;
    double complex ref, H;
    sky_error e;
    assert_int_equal(run_all(&ref, &e), SKY_OK);
    long k = 1;
    for (;; k++) {
        sky_fault_arm(k);
        int rc = run_all(&H, &e);
        int fired = sky_fault_fired();
        sky_fault_arm(0);
        if (!fired) {
            assert_int_equal(rc, SKY_OK);
            assert_true(H == ref);
            break;
        }
        if (rc != SKY_ENOMEM || e.code != SKY_ENOMEM || !e.msg[0])
            fail_msg("request %ld failed: code %d (%s)", k, rc, e.msg);
    }
    assert_true(k > 50);   /* the path does allocate: names, entries, matrices */
}

/* ------------------------------------------------------------- program */

static void cli_params(void **state)
{
    (void)state;
    char args[512];
    snprintf(args, sizeof args, "params --model %s/models/meisinger-cabin.model --json --damping 0.05 --set mass=6000 "
             "--speed 80", tu_top());
    char *mj = tu_run_ok(args);
    char *bj = tu_run_ok("params --json --damping 0.05 --mass 6000 --speed 80");
    /* "name": "omega0", "value": V */
    const char *keys[] = {"J_B", "ratio", "omega0", "f0", "Omega", "f_exc", "eta", "y0", "joint_acc"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        char pat[64];
        snprintf(pat, sizeof pat, "\"name\": \"%s\", \"value\": ", keys[i]);
        const char *p = strstr(mj, pat);
        if (!p) fail_msg("%s missing in %s", keys[i], mj);
        /* JSON numbers carry 15 digits: 1e-10 is far above that rounding */
        assert_close(strtod(p + strlen(pat), NULL), tu_json_number(bj, keys[i]), REL, 0);
    }
    assert_non_null(strstr(mj, "\"name\": \"J_B\", \"value\": 34000, \"expression\": \"inertia + mass*lc^2\", \"derived\": true"));
    free(mj);
    free(bj);
    /* text: the name, the value and the expression */
    char *t = tu_run_ok("params --model meisinger-cabin --set La=2.5");
    assert_non_null(strstr(t, "La                       2.5   2.5\n"));
    assert_non_null(strstr(t, "J_B                    30000 = inertia + mass*lc^2\n"));
    free(t);
}

static void cli_modes(void **state)
{
    (void)state;
    char *mj = tu_run_ok("modes --model meisinger-cabin --json --damping 0.05");
    char *bj = tu_run_ok("modes --json --damping 0.05");
    const char *cab = strstr(bj, "\"cabin_modes\"");
    assert_non_null(cab);
    const char *keys[] = {"re", "im", "omega_n", "f_n", "zeta"};
    for (size_t i = 0; i < 5; i++) assert_close(tu_json_number(mj, keys[i]), tu_json_number(cab, keys[i]), REL, 0);
    assert_non_null(strstr(mj, "\"shape\": {\"phi\": ["));
    assert_true(tu_json_number(mj, "residual") <= tu_json_number(mj, "residual_bound"));
    free(mj);
    free(bj);
}

static void cli_freqresp(void **state)
{
    (void)state;
    char *csv = tu_run_ok("freqresp --model meisinger-cabin --input cl3_dd --output acc --fmin 0.1 --fmax 10 --points 5 --log");
    assert_int_equal(strncmp(csv, "f_hz,omega,re,im,mag,phase_deg\n", 31), 0);
    sky_model *m = cabin();
    double f[5];
    sky_logspace(0.1, 10, 5, f);
    for (int r = 0; r < 5; r++) {
        double complex H;
        double w = 2 * M_PI * f[r];
        assert_int_equal(sky_model_freqresp(m, 8, 2, w, &H, NULL), SKY_OK);
        /* CSV numbers carry 12 digits */
        assert_close(tu_csv_field(csv, r, 0), f[r], 1e-11, 0);
        assert_close(tu_csv_field(csv, r, 2), creal(H), 1e-11, 1e-300);
        assert_close(tu_csv_field(csv, r, 3), cimag(H), 1e-11, 1e-300);
        assert_close(tu_csv_field(csv, r, 4), cabs(H), 1e-11, 0);
        assert_close(tu_csv_field(csv, r, 5), carg(H) * 180 / M_PI, 1e-10, 1e-9);
    }
    sky_model_destroy(m);
    free(csv);
    /* --set changes the model: the damping scales the phi'' input term */
    char *a = tu_run_ok("freqresp --model meisinger-cabin --input cl1_d --output phi --points 2 --set damping=0.4");
    char *b = tu_run_ok("freqresp --model meisinger-cabin --input cl1_d --output phi --points 2 --damping 0.4");
    assert_string_equal(a, b);
    char *c = tu_run_ok("freqresp --model meisinger-cabin --input cl1_d --output phi --points 2");
    assert_true(strcmp(a, c) != 0);
    free(a); free(b); free(c);
    /* a track quantity as --input: the whole vehicle at the model's speed (--speed in km/h) */
    char *q = tu_run_ok("freqresp --model meisinger-cabin --input crosslevel --output acc --speed 80 --fmin 0.5 "
                        "--fmax 5 --points 4");
    m = cabin();
    assert_int_equal(sky_model_set(m, "speed", 80 / 3.6, NULL), SKY_OK);
    double wq[4];
    double complex Hq[4];
    for (int r = 0; r < 4; r++) wq[r] = 2 * M_PI * (0.5 + 1.5 * r);
    assert_int_equal(sky_model_freqresp_quantity(m, SKY_MQ_CROSSLEVEL, 2, 80 / 3.6, wq, 4, Hq, NULL), SKY_OK);
    for (int r = 0; r < 4; r++) {
        assert_close(tu_csv_field(q, r, 2), creal(Hq[r]), 1e-11, 1e-300);
        assert_close(tu_csv_field(q, r, 3), cimag(Hq[r]), 1e-11, 1e-300);
    }
    sky_model_destroy(m);
    free(q);
}

static void cli_errors(void **state)
{
    (void)state;
    tu_run_fails("params --model meisinger-cabin --set J_B=3", 2,
                 "skytrain: params: --set J_B=3: parameter 'J_B' of models/meisinger-cabin.model is derived");
    tu_run_fails("params --model meisinger-cabin --set nosuch=3", 2, "model models/meisinger-cabin.model has no parameter 'nosuch'");
    tu_run_fails("params --model meisinger-cabin --set mass", 2, "--set must be NAME=VALUE (got 'mass')");
    /* a track quantity as input needs the model's speed > 0, and says which parameter (review) */
    tu_run_fails("freqresp --model meisinger-cabin --input crosslevel --output acc --set speed=0 --points 3", 2,
                 "parameter speed is 0 m/s: give --speed V (km/h) or --set speed=V (m/s) > 0");
    tu_run_fails("params --model meisinger-cabin --set mass=1 --set mass=2", 2, "both set 'mass'");
    tu_run_fails("params --model meisinger-cabin --set mass=1 --mass 2", 2, "--mass 2 and --set mass=1 both set 'mass'");
    tu_run_fails("params --model meisinger-cabin --set mass=abc", 2, "--set mass=abc: ");
    tu_run_fails("params --model meisinger-cabin --gravity -1", 2, "--gravity -1: with gravity = -1: ");
    tu_run_fails("params --model meisinger-cabin --config x.ini", 2, "--config sets the built-in cabin's parameters");
    tu_run_fails("params --model no-such-model", 2, "--model no-such-model: no such file");
    tu_run_fails("params --model /nonexistent/x.model", 2, "cannot open model file '/nonexistent/x.model'");
    char args[512];
    snprintf(args, sizeof args, "modes --model %s/tests/data/model_random.model --inertia 3", tu_top());
    tu_run_fails(args, 2, "--inertia 3: model ");
    tu_run_fails("freqresp --model meisinger-cabin --output acc", 2,
                 "--input NAME is required with --model (its inputs: cl1, cl1_d, cl1_dd, cl2");
    tu_run_fails("freqresp --model meisinger-cabin --input cl9 --output acc", 2, "--input cl9: model ");
    snprintf(args, sizeof args, "freqresp --model %s/tests/data/model_random.model --input alignment --output y_disp", tu_top());
    tu_run_fails(args, 2, "--input alignment: the response to a track quantity needs the vehicle speed");
    tu_run_fails("freqresp --model meisinger-cabin --input cl1 --output jerk", 2,
                 "no such output (its outputs: phi, yc, acc)");
    tu_run_fails("freqresp --model meisinger-cabin --input cl1 --output acc --log --fmin 0", 2, "--log needs --fmin > 0");
    /* repeated --set is allowed; a repeated --model is not */
    char *o = tu_run_ok("params --model meisinger-cabin --set mass=1 --set lc=3");
    free(o);
    tu_run_fails("params --model meisinger-cabin --model meisinger-cabin", 2, "--model given twice");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_vs_numpy), cmocka_unit_test(mck_vs_numpy), cmocka_unit_test(cabin_params), cmocka_unit_test(cabin_modes),
        cmocka_unit_test(cabin_freqresp), cmocka_unit_test(cabin_quantity), cmocka_unit_test(cabin_geometry), cmocka_unit_test(set_rules),
        cmocka_unit_test(bad_files), cmocka_unit_test(good_forms), cmocka_unit_test(alloc_failures), cmocka_unit_test(cli_params),
        cmocka_unit_test(cli_modes), cmocka_unit_test(cli_freqresp), cmocka_unit_test(cli_errors),
    };
    return cmocka_run_group_tests_name("model_file", tests, NULL, NULL);
}

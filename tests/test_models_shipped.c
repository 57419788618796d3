/* The shipped models beyond the paper's cabin: cabin-lateral-suspension.model
 * against the built-in cabin (sky_response, at k_s = c_s = 0) and against the
 * closed forms of its spring, damper and actuator derived in docs/models.md. */
#include "testutil.h"

/* k_s = c_s = 0: the crosslevel response equals the built-in cabin's
 * H_β(jω)/(2a) times the four-axle average ¼ Σ e^(−jωx_i/v), for phi, yc and
 * acc, at 30 frequencies 0.01–100 rad/s, three damping ratios and speeds.
 * The same arithmetic in another order: 1e-10 relative to |H|. */
static void suspension_free_is_paper_cabin(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/cabin-lateral-suspension.model");
    const double Ds[] = {0.05, 0.2, 1.0}, vs[] = {20, 50, 120};
    const char *outs[] = {"acc", "phi", "yc"};
    const sky_output bout[] = {SKY_OUT_ACC, SKY_OUT_PHI, SKY_OUT_YC};
    enum { NW = 30 };
    double w[NW];
    for (int k = 0; k < NW; k++) w[k] = 0.01 * pow(10.0, 4.0 * k / (NW - 1));
    for (int id = 0; id < 3; id++)
        for (int iv = 0; iv < 3; iv++) {
            tu_model_set(m, "damping", Ds[id]);
            double v = vs[iv] / 3.6;
            tu_model_set(m, "speed", v);
            sky_params p = sky_params_default();
            p.damping = Ds[id];
            p.speed = v;
            sky_derived d;
            assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
            for (int o = 0; o < 3; o++) {
                double complex H[NW];
                int oi = sky_model_output_index(m, outs[o]);
                assert_true(oi >= 0);
                sky_error e;
                if (sky_model_freqresp_quantity(m, SKY_MQ_CROSSLEVEL, (size_t)oi, v, w, NW, H, &e))
                    fail_msg("%s", e.msg);
                sky_response r;
                assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, bout[o], NULL), SKY_OK);
                for (int k = 0; k < NW; k++) {
                    double complex avg = 0;
                    const double x[4] = {0, 2, 6, 8};
                    for (int i = 0; i < 4; i++) avg += cexp(-I * w[k] * x[i] / v) / 4;
                    double complex want = sky_response_eval(&r, w[k]) / (2 * p.a) * avg;
                    if (!(cabs(H[k] - want) <= 1e-10 * cabs(want) + 1e-300))
                        fail_msg("D=%g v=%g %s w=%g: model %.15g%+.15gi, built-in %.15g%+.15gi", Ds[id], vs[iv],
                                 outs[o], w[k], creal(H[k]), cimag(H[k]), creal(want), cimag(want));
                }
            }
        }
    sky_model_destroy(m);
}

/* The actuator: J_B ϕ'' + (d + c_s) ϕ' + (m g l_c + k_s) ϕ = T, so
 * H_Tϕ = 1/(J_B (kk − ω² + j cc ω)), kk = ω0² + k_s/J_B, cc = 2Dω0 + c_s/J_B,
 * H_T,acc = −ω² l_c H_Tϕ, H_T,torque = −(k_s + jω c_s) H_Tϕ, H_T,rel = H_Tϕ.
 * The model's own numbers (J_B, ω0) are not used: they are computed here
 * from m, J_C, l_c, g.  1e-12 relative (a 2×2 solve). */
static void suspension_actuator_closed_form(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/cabin-lateral-suspension.model");
    const double ks[] = {0, 3e5, 2e6}, cs[] = {0, 2e4, 1e5};
    int iT = sky_model_input_index(m, "T");
    assert_true(iT >= 0);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            tu_model_set(m, "k_s", ks[a]);
            tu_model_set(m, "c_s", cs[b]);
            const double mass = 5000, JC = 10000, lc = 2, g = 9.81, D = 0.2;
            double JB = JC + mass * lc * lc, w0 = sqrt(mass * g * lc / JB);
            double kk = w0 * w0 + ks[a] / JB, cc = 2 * D * w0 + cs[b] / JB;
            for (int k = 0; k < 12; k++) {
                double w = 0.05 * pow(10.0, k / 4.0);
                double complex Hphi = 1.0 / (JB * (kk - w * w + I * cc * w));
                const char *outs[] = {"phi", "acc", "rel", "torque"};
                double complex want[] = {Hphi, -w * w * lc * Hphi, Hphi, -(ks[a] + I * w * cs[b]) * Hphi};
                for (int o = 0; o < 4; o++) {
                    double complex H;
                    assert_int_equal(sky_model_freqresp(m, (size_t)iT, (size_t)sky_model_output_index(m, outs[o]),
                                                        w, &H, NULL), SKY_OK);
                    /* acc = C x + (l_c/J_B) T cancels below the resonance: its
                     * rounding is relative to the direct term l_c/J_B */
                    double scale = o == 1 ? fmax(cabs(want[o]), lc / JB) : cabs(want[o]);
                    if (!(cabs(H - want[o]) <= 1e-12 * scale + 1e-300))
                        fail_msg("k_s=%g c_s=%g %s w=%g: %.15g%+.15gi, closed form %.15g%+.15gi", ks[a], cs[b],
                                 outs[o], w, creal(H), cimag(H), creal(want[o]), cimag(want[o]));
                }
            }
            /* the modes are the roots of s² + cc s + kk (a pair, or two real ones when
             * overdamped): their sum −cc and product kk, within the residual bound */
            sky_mode modes[2];
            double res[2];
            assert_int_equal(sky_model_modes(m, modes, NULL, res, NULL), SKY_OK);
            double complex sum = modes[0].lambda + modes[1].lambda, prod = modes[0].lambda * modes[1].lambda;
            assert_close(creal(sum), -cc, 1e-12, 0);
            assert_close(creal(prod), kk, 1e-12, 0);
            assert_close(cimag(sum), 0, 0, 1e-12 * cc);
            assert_close(cimag(prod), 0, 0, 1e-12 * kk);
        }
    sky_model_destroy(m);
}

/* The static limit: a spring k_s makes the cabin follow the bogie's roll in
 * part.  At ω = 0, (m g l_c + k_s) ϕ = k_s β, so ϕ/Δz = k_s/((m g l_c + k_s) 2a)
 * (the four axles see the same Δz), the deflection ϕ − β = −m g l_c β/(m g l_c + k_s),
 * and y_c = b β + l_c ϕ. */
static void suspension_static_limit(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/cabin-lateral-suspension.model");
    const double ks[] = {1e4, 3e5, 1e7};
    for (int a = 0; a < 3; a++) {
        tu_model_set(m, "k_s", ks[a]);
        tu_model_set(m, "c_s", 5e4);
        double mgl = 5000 * 9.81 * 2, beta = 1 / (2 * 0.2);
        const char *outs[] = {"phi", "rel", "yc", "acc"};
        double want[] = {ks[a] / (mgl + ks[a]) * beta, -mgl / (mgl + ks[a]) * beta,
                         0.6 * beta + 2 * ks[a] / (mgl + ks[a]) * beta, 0};
        for (int o = 0; o < 4; o++) {
            double w0 = 0;
            double complex H;
            assert_int_equal(sky_model_freqresp_quantity(m, SKY_MQ_CROSSLEVEL,
                                                         (size_t)sky_model_output_index(m, outs[o]), 50 / 3.6, &w0,
                                                         1, &H, NULL), SKY_OK);
            assert_close(creal(H), want[o], 1e-12, 1e-15);
            assert_close(cimag(H), 0, 0, 1e-15);
        }
    }
    sky_model_destroy(m);
}

/* The commands run on it: modes (residuals checked) and freqresp --input T. */
static void suspension_cli(void **state)
{
    (void)state;
    char *out = tu_run_ok("modes --model cabin-lateral-suspension --set k_s=3e5 --set c_s=2e4");
    assert_non_null(strstr(out, "2 states"));
    free(out);
    out = tu_run_ok("freqresp --model cabin-lateral-suspension --input T --output acc --fmin 1 --fmax 2 --points 2");
    /* |H| at 1 Hz, k_s = c_s = 0: ω² l_c / (J_B |ω0² − ω² + j 2Dω0 ω|) */
    double w = 2 * M_PI, JB = 30000, w0 = sqrt(5000 * 9.81 * 2 / JB);
    double want = w * w * 2 / (JB * cabs(w0 * w0 - w * w + I * 0.4 * w0 * w));
    assert_close(tu_csv_field(out, 0, 4), want, 1e-10, 0);
    free(out);
}

/* ---------------------------------------------------------------- h-bahn */

static double complex H1(sky_model *m, const char *in, const char *out, double w)
{
    double complex H;
    int ii = sky_model_input_index(m, in), oi = sky_model_output_index(m, out);
    if (ii < 0 || oi < 0) fail_msg("no input %s or output %s", in, out);
    sky_error e;
    if (sky_model_freqresp(m, (size_t)ii, (size_t)oi, w, &H, &e)) fail_msg("%s", e.msg);
    return H;
}

static double complex Hq(sky_model *m, sky_model_quantity q, const char *out, double w)
{
    double complex H;
    sky_error e;
    if (sky_model_freqresp_quantity(m, q, (size_t)sky_model_output_index(m, out), sky_model_param_value(m,
                                    (size_t)sky_model_param_index(m, "speed")), &w, 1, &H, &e))
        fail_msg("%s", e.msg);
    return H;
}

/* The paper's cabin where it should be: with the paper's mass, inertia
 * (a box of W = H = √12 m: J_C = m (W² + H²)/12 = 10000 kg m²), l_c = 2 m,
 * bogie distance 6 m and a rigid guide, both bogies' roll averages to the
 * paper's four-axle β and the bogies stay on the guideway: the crosslevel
 * response is the built-in cabin's.  A guide of stiffness k_g leaves an
 * error of order 1/k_g (the bogies' lateral modes at √(k_g/m) stand far
 * above): checked as the error's ratio 4 between k_g and 4 k_g (3.8 to 4.2),
 * and below 1e-6 relative at k_g = 1e12 N/m. */
static void hbahn_rigid_guide_is_paper_cabin(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/h-bahn.model");
    tu_model_set(m, "m_empty", 5000);
    tu_model_set(m, "Wcab", sqrt(12.0));
    tu_model_set(m, "Hcab", sqrt(12.0));
    tu_model_set(m, "hanger", 2 - sqrt(12.0) / 2);
    tu_model_set(m, "Lb", 6);
    assert_close(sky_model_param_value(m, (size_t)sky_model_param_index(m, "inertia")), 10000, 1e-14, 0);
    assert_close(sky_model_param_value(m, (size_t)sky_model_param_index(m, "lc")), 2, 1e-15, 0);
    sky_params p = sky_params_default();
    p.speed = 50 / 3.6;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    const char *outs[] = {"acc", "phi", "yc"};
    const sky_output bout[] = {SKY_OUT_ACC, SKY_OUT_PHI, SKY_OUT_YC};
    for (int o = 0; o < 3; o++) {
        sky_response r;
        assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, bout[o], NULL), SKY_OK);
        for (int k = 0; k < 9; k++) {
            double w = 0.05 * pow(10.0, k / 3.0);   /* 0.05 to 23 rad/s */
            double complex avg = 0;
            const double x[4] = {0, 2, 6, 8};
            for (int i = 0; i < 4; i++) avg += cexp(-I * w * x[i] / p.speed) / 4;
            double complex want = sky_response_eval(&r, w) / (2 * p.a) * avg;
            double dev[3];
            const double kg[3] = {1e8, 4e8, 1e12};
            for (int j = 0; j < 3; j++) {
                tu_model_set(m, "k_g", kg[j]);
                dev[j] = cabs(Hq(m, SKY_MQ_CROSSLEVEL, outs[o], w) - want) / cabs(want);
            }
            if (!(dev[0] / dev[1] > 3.8 && dev[0] / dev[1] < 4.2))
                fail_msg("%s w=%g: error %.3g at k_g=1e8, %.3g at 4e8: not of order 1/k_g", outs[o], w, dev[0],
                         dev[1]);
            if (!(dev[2] < 1e-6)) fail_msg("%s w=%g: error %.3g at k_g = 1e12", outs[o], w, dev[2]);
        }
    }
    sky_model_destroy(m);
}

/* The quasi-static limits (ω = 0), derived in docs/models.md: the cabin hangs
 * plumb under a steady bogie roll (ϕ = 0) and its CG moves with the joints,
 * y_c = b β = b Δz/(2a); it follows a steady alignment (y_c = 1 m/m, the
 * guide springs unloaded); one bogie displaced by u yaws it by u/L_b.  At
 * the published data and at full payload.  The zeros to 1e-13 absolute: the
 * rounding of M⁻¹K (entries to 1e3 1/s²) against the unit gains. */
static void hbahn_static_limits(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/h-bahn.model");
    for (int pl = 0; pl < 2; pl++) {
        tu_model_set(m, "payload", pl ? 4923 : 0);
        const double a = 0.2, b = 0.6, Lb = 5.689;
        assert_close(creal(Hq(m, SKY_MQ_CROSSLEVEL, "phi", 0)), 0, 0, 1e-13);
        assert_close(creal(Hq(m, SKY_MQ_CROSSLEVEL, "yc", 0)), b / (2 * a), 1e-13, 0);
        assert_close(creal(Hq(m, SKY_MQ_CROSSLEVEL, "psi", 0)), 0, 0, 1e-13);
        assert_close(creal(Hq(m, SKY_MQ_ALIGNMENT, "yc", 0)), 1, 1e-13, 0);
        assert_close(creal(Hq(m, SKY_MQ_ALIGNMENT, "phi", 0)), 0, 0, 1e-13);
        assert_close(creal(Hq(m, SKY_MQ_ALIGNMENT, "guide1", 0)), 0, 0, 1e-13);
        assert_close(creal(H1(m, "al1", "psi", 0)), 1 / Lb, 1e-13, 0);
        assert_close(creal(H1(m, "al2", "psi", 0)), -1 / Lb, 1e-13, 0);
        /* one axle's crosslevel rolls its bogie by Δz/(2·2a): the joint moves b β */
        assert_close(creal(H1(m, "cl1", "psi", 0)), b / (4 * a) / Lb, 1e-13, 0);
        assert_close(creal(H1(m, "cl1", "yc", 0)), b / (4 * a) / 2, 1e-13, 0);
    }
    sky_model_destroy(m);
    /* the same through the program (%.12g) */
    char *out = tu_run_ok("freqresp --model h-bahn --input alignment --output yc --fmin 0 --fmax 1 --points 2");
    assert_close(tu_csv_field(out, 0, 4), 1, 1e-11, 0);
    free(out);
    out = tu_run_ok("freqresp --model h-bahn --input crosslevel --output yc --fmin 0 --fmax 1 --points 2 --set payload=4923");
    assert_close(tu_csv_field(out, 0, 4), 0.6 / 0.4, 1e-11, 0);
    free(out);
}

/* Front–rear symmetry: the axles of either bogie act alike on roll and
 * lateral motion, and oppositely on yaw, to rounding: 1e-12 relative plus
 * 1e-13 absolute, the rounding of M⁻¹K (entries to 1e3 1/s²) against the
 * unit static gains (y_c per alignment), where a response tends to zero
 * (ϕ per alignment as ω → 0). */
static void hbahn_symmetry(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/h-bahn.model");
    for (int k = 0; k < 12; k++) {
        double w = 0.1 * pow(10.0, k / 4.0);
        const char *outs[] = {"phi", "yc", "acc"};
        for (int o = 0; o < 3; o++) {
            double complex a = H1(m, "cl1_dd", outs[o], w), b = H1(m, "cl4_dd", outs[o], w);
            assert_true(cabs(a - b) <= 1e-12 * cabs(a) + 1e-13);
            a = H1(m, "al1", outs[o], w), b = H1(m, "al2", outs[o], w);
            assert_true(cabs(a - b) <= 1e-12 * cabs(a) + 1e-13);
        }
        double complex a = H1(m, "al1", "psi", w), b = H1(m, "al2", "psi", w);
        assert_true(cabs(a + b) <= 1e-12 * cabs(a) + 1e-13);
        a = H1(m, "al1", "guide1", w), b = H1(m, "al2", "guide2", w);
        assert_true(cabs(a - b) <= 1e-12 * cabs(a) + 1e-13);
    }
    sky_model_destroy(m);
}

/* The modes: all in the left half-plane with their residuals checked
 * (sky_model_modes), the cabin pendulum within 1 % of the rigid-guide
 * ω0 = √(m g l_c/J_B) (the guide modes stand ten times higher) and in the
 * paper's range (0.2–0.5 Hz; the paper's cabin 0.29 Hz); the yaw mode
 * (y1 = −y2, ϕ = 0: the cabin's mass cancels, its yaw inertia remains) the
 * roots of (m_b + 2 J_z/L_b²) s² + c_g s + k_g, exactly (1e-12). */
static void hbahn_modes(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/h-bahn.model");
    for (int pl = 0; pl < 3; pl++) {
        tu_model_set(m, "payload", pl * 4923.0 / 2);
        sky_mode modes[6];
        double res[6];
        sky_error e;
        if (sky_model_modes(m, modes, NULL, res, &e)) fail_msg("%s", e.msg);
        double mass = 4955 + pl * 4923.0 / 2, Lc = 8.232, W = 2.244, H = 2.623, lc = 0.5 + H / 2;
        double JC = mass * (W * W + H * H) / 12, Jz = mass * (Lc * Lc + W * W) / 12, JB = JC + mass * lc * lc;
        double w0 = sqrt(mass * 9.81 * lc / JB), mb = 1750, kg = 2e6, Lb = 5.689;
        double cg = 2 * 0.1 * sqrt(kg * (mb + mass / 4)), my = mb + 2 * Jz / (Lb * Lb);
        int found_pend = 0, found_yaw = 0;
        for (int k = 0; k < 6; k++) {
            assert_true(creal(modes[k].lambda) < 0);
            if (fabs(modes[k].omega_n - w0) < 0.01 * w0) {
                found_pend++;
                assert_true(modes[k].f_n > 0.2 && modes[k].f_n < 0.5);
            }
            /* a root of my s² + cg s + kg */
            double complex l = modes[k].lambda, r = my * l * l + cg * l + kg;
            if (cabs(r) <= 1e-12 * (my * cabs(l * l) + cg * cabs(l) + kg)) found_yaw++;
        }
        assert_int_equal(found_pend, 2);
        assert_int_equal(found_yaw, 2);
    }
    sky_model_destroy(m);
}

/* Against tests/oracle/gen_hbahn.py: the same vehicle from its energies
 * (positions of the joints and the CG, Lagrange's equations by numpy), not
 * from the file's hand-expanded matrices.  Crosslevel and alignment, six
 * outputs, 0.05–50 rad/s, empty and fully loaded: 1e-10 relative (two
 * backward-stable solves of a 3×3 system of condition below 1e4) plus 1e-13
 * absolute where a response tends to zero (ϕ per alignment as ω → 0). */
static void hbahn_against_energies(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/h-bahn.model");
    tu_table t = tu_load("hbahn_ref.txt");
    double worst = 0;
    for (size_t i = 0; i < t.nlines; i++) {
        char q[32], out[32];
        double payload, w, re, im;
        if (sscanf(t.line[i], "%31s %31s %lf %lf %lf %lf", q, out, &payload, &w, &re, &im) != 6)
            fail_msg("bad line %zu of hbahn_ref.txt", i + 1);
        tu_model_set(m, "payload", payload);
        double complex H = Hq(m, sky_model_quantity_parse(q), out, w), want = re + I * im;
        double err = cabs(H - want);
        worst = fmax(worst, err / (cabs(want) + 1e-3));
        if (!(err <= 1e-10 * cabs(want) + 1e-13))
            fail_msg("%s -> %s payload %g w=%g: model %.15g%+.15gi, oracle %.15g%+.15gi", q, out, payload, w,
                     creal(H), cimag(H), re, im);
    }
    print_message("h-bahn vs its energies (numpy): worst relative difference %.3g over %zu points\n", worst,
                  t.nlines);
    tu_table_free(&t);
    sky_model_destroy(m);
}

/* 'NAME = external' inputs: the quantity, and no track quantity excites them. */
static void external_inputs(void **state)
{
    (void)state;
    const char *t = "[inputs]\nu = alignment at 0\nF = external N\n[outputs]\ny = m\n[ss]\nA = -1\nB = 1, 2\nC = 1\n";
    sky_model *m = NULL;
    sky_error e;
    if (sky_model_parse(t, strlen(t), "x.model", &m, &e)) fail_msg("%s", e.msg);
    sky_model_quantity q;
    int order;
    double x;
    assert_int_equal(sky_model_input(m, 1, &q, &order, &x), SKY_OK);
    assert_int_equal(q, SKY_MQ_EXTERNAL);
    assert_int_equal(order, 0);
    assert_string_equal(sky_model_quantity_name(q), "external");
    assert_int_equal(sky_model_quantity_parse("external"), -1);   /* not a track quantity */
    double w = 2.0;
    double complex H;
    assert_int_equal(sky_model_freqresp_quantity(m, SKY_MQ_ALIGNMENT, 0, 10, &w, 1, &H, NULL), SKY_OK);
    assert_close(creal(H), creal(1.0 / (2.0 * I + 1.0)), 1e-14, 0);   /* u alone, not F's 2 */
    assert_close(cimag(H), cimag(1.0 / (2.0 * I + 1.0)), 1e-14, 0);
    sky_model_destroy(m);
    const char *bad = "[inputs]\nF = externally at 0\n[ss]\nA = -1\nB = 1\n";
    assert_int_equal(sky_model_parse(bad, strlen(bad), "x.model", &m, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "x.model:2: input 'F': 'externally' is not a track quantity"));
}

/* A model with an external input (the actuator torque T) through rms and
 * simulate: T is not driven by the track (it once indexed the spectra past
 * their end: a crash).  With k_s = c_s = 0 the suspension model is the paper's
 * cabin, so its phi, yc, acc and acc_wd equal meisinger-cabin's (to 1e-10,
 * the model tests' bar) and its torque output is 0. */
static void external_input_in_rms_and_simulate(void **state)
{
    (void)state;
    char *a = tu_run_ok("rms --model cabin-lateral-suspension --spectrum ore-low-crosslevel --speeds 20,50");
    char *b = tu_run_ok("rms --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 20,50");
    /* a: speed,phi,yc,acc,rel,torque,acc_wd; b: speed,phi,yc,acc,acc_wd */
    for (int r = 0; r < 2; r++) {
        for (int k = 1; k <= 3; k++) assert_close(tu_csv_field(a, r, k), tu_csv_field(b, r, k), 1e-10, 0);
        assert_close(tu_csv_field(a, r, 6), tu_csv_field(b, r, 4), 1e-10, 0);
        assert_true(tu_csv_field(a, r, 5) == 0.0);
    }
    free(a);
    free(b);
    char prof[] = "/tmp/skytrain-ext-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(prof, 4), "w");
    fputs("x_m,crosslevel_m\n", f);
    for (int k = 0; k < 2000; k++) fprintf(f, "%g,%.12g\n", 0.25 * k, 1e-3 * sin(0.02 * k) + 4e-4 * cos(0.3 * k));
    fclose(f);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "simulate --model cabin-lateral-suspension --track %s --speed 50", prof);
    a = tu_run_ok(cmd);
    snprintf(cmd, sizeof cmd, "simulate --model meisinger-cabin --track %s --speed 50", prof);
    b = tu_run_ok(cmd);
    for (int r = 0; r < 50; r++)
        for (int k = 0; k <= 4; k++) {
            double x = tu_csv_field(a, r, k), y = tu_csv_field(b, r, k);
            assert_true(fabs(x - y) <= 1e-10 * fmax(fabs(y), 1e-12));
        }
    free(a);
    free(b);
    unlink(prof);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(suspension_free_is_paper_cabin), cmocka_unit_test(suspension_actuator_closed_form),
        cmocka_unit_test(suspension_static_limit),        cmocka_unit_test(suspension_cli),
        cmocka_unit_test(hbahn_rigid_guide_is_paper_cabin), cmocka_unit_test(hbahn_static_limits),
        cmocka_unit_test(hbahn_symmetry),                 cmocka_unit_test(hbahn_modes),
        cmocka_unit_test(hbahn_against_energies), cmocka_unit_test(external_inputs),
        cmocka_unit_test(external_input_in_rms_and_simulate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* The shipped models beyond the paper's cabin: cabin-lateral-suspension.model
 * against the built-in cabin (sky_response, at k_s = c_s = 0) and against the
 * closed forms of its spring, damper and actuator derived in docs/models.md. */
#include "testutil.h"

static sky_model *load(const char *rel)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", tu_top(), rel);
    sky_model *m = NULL;
    sky_error e;
    if (sky_model_load(path, &m, &e)) fail_msg("%s", e.msg);
    return m;
}

static void set(sky_model *m, const char *name, double v)
{
    sky_error e;
    if (sky_model_set(m, name, v, &e)) fail_msg("%s", e.msg);
}

/* k_s = c_s = 0: the crosslevel response equals the built-in cabin's
 * H_β(jω)/(2a) times the four-axle average ¼ Σ e^(−jωx_i/v), for phi, yc and
 * acc, at 30 frequencies 0.01–100 rad/s, three damping ratios and speeds.
 * The same arithmetic in another order: 1e-10 relative to |H|. */
static void suspension_free_is_paper_cabin(void **state)
{
    (void)state;
    sky_model *m = load("models/cabin-lateral-suspension.model");
    const double Ds[] = {0.05, 0.2, 1.0}, vs[] = {20, 50, 120};
    const char *outs[] = {"acc", "phi", "yc"};
    const sky_output bout[] = {SKY_OUT_ACC, SKY_OUT_PHI, SKY_OUT_YC};
    enum { NW = 30 };
    double w[NW];
    for (int k = 0; k < NW; k++) w[k] = 0.01 * pow(10.0, 4.0 * k / (NW - 1));
    for (int id = 0; id < 3; id++)
        for (int iv = 0; iv < 3; iv++) {
            set(m, "damping", Ds[id]);
            double v = vs[iv] / 3.6;
            set(m, "speed", v);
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
    sky_model *m = load("models/cabin-lateral-suspension.model");
    const double ks[] = {0, 3e5, 2e6}, cs[] = {0, 2e4, 1e5};
    int iT = sky_model_input_index(m, "T");
    assert_true(iT >= 0);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            set(m, "k_s", ks[a]);
            set(m, "c_s", cs[b]);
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
    sky_model *m = load("models/cabin-lateral-suspension.model");
    const double ks[] = {1e4, 3e5, 1e7};
    for (int a = 0; a < 3; a++) {
        set(m, "k_s", ks[a]);
        set(m, "c_s", 5e4);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(suspension_free_is_paper_cabin), cmocka_unit_test(suspension_actuator_closed_form),
        cmocka_unit_test(suspension_static_limit),        cmocka_unit_test(suspension_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

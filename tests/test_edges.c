/* Numerical edge cases (issue 6): every one has a defined, documented answer
 * (docs/model.md, "Edge cases").  Expected values come from closed forms
 * written out here, from the physics (no excitation → zero response), or
 * from an integral computed here by a separate rule. */
#include "testutil.h"
#include <complex.h>

#define TWO_PI 6.283185307179586476925286766559

/* ---- a parameter set with η = 1 exactly in floating point -----------------
 * J_C = 0, l_c = 1 → J_B = m, κ = m l_c/J_B = 1, ω0 = sqrt(g).  With
 * g = fl((2π)²) = 39.47841760435743, sqrt(g) = fl(2π) exactly (in binary
 * floating point sqrt(fl(x²)) = x for every x that does not over- or
 * underflow), and v = 1 m/s, l = 1 m give Ω = 2π·(v/l) = fl(2π) too. */
#define G_2PI2 "39.47841760435743"
#define RES_MODEL "--inertia 0 --lc 1 --gravity " G_2PI2 " --wavelength 1 --damping 0"
#define RES_ARGS RES_MODEL " --speed 1m/s"

static sky_params resonant_params(void)
{
    sky_params p = sky_params_default();
    p.inertia = 0;
    p.lc = 1;
    p.gravity = TWO_PI * TWO_PI;
    p.speed = 1;
    p.wavelength = 1;
    p.damping = 0;
    return p;
}

/* Independent closed form of H_ycβ(jω) (docs/model.md):
 *   (b ω0² − b r ω² + j 2Dω0 (b + l_c) ω) / (ω0² − ω² + j 2Dω0 ω),
 * with ω0, r from the parameters; the acceleration is −ω² H_ycβ, the angle
 * (2Dω0 jω + κ b ω²)/den. */
static double complex closed_H(const sky_params *p, sky_output out, double w)
{
    double JB = p->inertia + p->mass * p->lc * p->lc, r = p->inertia / JB;
    double kappa = p->mass * p->lc / JB, w0 = sqrt(kappa * p->gravity), D = p->damping, b = p->b;
    double complex den = w0 * w0 - w * w + I * 2 * D * w0 * w;
    if (out == SKY_OUT_PHI) return (I * 2 * D * w0 * w + kappa * b * w * w) / den;
    double complex yc = (b * w0 * w0 - b * r * w * w + I * 2 * D * w0 * (b + p->lc) * w) / den;
    return out == SKY_OUT_ACC ? -w * w * yc : yc;
}

/* ---- η = 1, D = 0: +∞ in the library, "inf"/null+reason in the program ---- */

static void undamped_resonance_library(void **state)
{
    (void)state;
    assert_true(sqrt(TWO_PI * TWO_PI) == TWO_PI);   /* the premise above */
    sky_params p = resonant_params();
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    assert_true(d.eta == 1.0);
    assert_true(d.omega0 == d.Omega);
    /* eq. (6) at r = 0, η = 1: 1/0 → +∞ */
    double e6 = sky_eq6(d.ratio, d.eta);
    assert_true(isinf(e6) && e6 > 0);
    double au = sky_acc_undamped(&d), ad = sky_acc_damped(&d);
    assert_true(isinf(au) && au > 0);
    assert_true(isinf(ad) && ad > 0);
    /* every response at ω = ω0: +∞ + 0j, never NaN */
    for (int in = 0; in < 2; in++)
        for (int out = 0; out < 3; out++) {
            sky_response r;
            assert_int_equal(sky_response_init(&r, &d, in, out, NULL), SKY_OK);
            double complex H = sky_response_eval(&r, d.omega0);
            if (!(isinf(creal(H)) && creal(H) > 0 && cimag(H) == 0.0))
                fail_msg("in %d out %d: H(j omega0) = %g%+gj, want +inf+0j", in, out, creal(H), cimag(H));
            double m2;
            sky_response_eval_n(&r, &d.omega0, 1, NULL, &m2);
            assert_true(isinf(m2));
        }
    /* the periodic line alone at η = 1: the RMS is |H(jΩ)| β0/√2 = ∞ */
    sky_track_input in;
    sky_track_input_init(&in, NULL, NULL);
    in.periodic = SKY_PERIODIC_ONLY;
    sky_rms R;
    assert_int_equal(sky_rms_eval(&p, &in, &R, NULL), SKY_OK);
    assert_true(isinf(R.acc) && isinf(R.phi) && isinf(R.yc) && isinf(R.acc_wd) && isinf(R.wz));
}

static void undamped_resonance_cli(void **state)
{
    (void)state;
    char *out = tu_run_ok("params " RES_ARGS);
    /* the two amplitudes: value "inf" and the reason spelled out */
    const char *keys[] = {"\nacc_undamped ", "\nacc_damped "};
    for (int i = 0; i < 2; i++) {
        const char *l = strstr(out, keys[i]);
        assert_non_null(l);
        const char *nl = strchr(l + 1, '\n');
        char line[256];
        snprintf(line, sizeof line, "%.*s", (int)(nl - l - 1), l + 1);
        if (!strstr(line, " inf ") || !strstr(line, "infinite (undamped resonance)"))
            fail_msg("params line lacks inf / the reason: %s", line);
    }
    assert_null(strstr(out, " nan "));
    free(out);
    /* JSON: null plus "infinite": {key: reason}; no bare inf/nan tokens */
    out = tu_run_ok("params --json " RES_ARGS);
    assert_non_null(strstr(out, "\"acc_undamped\": null"));
    assert_non_null(strstr(out, "\"acc_damped\": null"));
    assert_non_null(strstr(out, "\"infinite\": {\"acc_undamped\": \"undamped resonance\", "
                                "\"acc_damped\": \"undamped resonance\"}}"));
    assert_null(strstr(out, ": inf"));
    assert_null(strstr(out, ": -inf"));
    assert_null(strstr(out, ": nan"));
    assert_null(strstr(out, "NaN"));
    assert_null(strstr(out, "Infinity"));
    free(out);
    /* the ordinary case has no "infinite" key */
    out = tu_run_ok("params --json");
    assert_null(strstr(out, "infinite"));
    free(out);
    /* freqresp at f = 1 Hz = f0: re and mag "inf", im 0, and the phase is the
     * D → 0+ limit at ω = ω0: H_yc = (b+l_c) − j b(1−r)ω0/c1 → −90°, the
     * angle likewise −90°, the acceleration (× −ω0²) +90° */
    const struct { const char *out; const char *row; } want[] = {
        {"acc", "\n1,6.28318530718,1,inf,0,inf,90\n"},
        {"phi", "\n1,6.28318530718,1,inf,0,inf,-90\n"},
        {"yc", "\n1,6.28318530718,1,inf,0,inf,-90\n"},
    };
    for (int i = 0; i < 3; i++) {
        char args[256];
        snprintf(args, sizeof args, "freqresp --fmin 0 --fmax 2 --points 3 --output %s " RES_ARGS, want[i].out);
        out = tu_run_ok(args);
        if (!strstr(out, want[i].row)) fail_msg("%s: no row %s in\n%s", args, want[i].row, out);
        assert_null(strstr(out, "nan"));   /* a CSV of numbers: any "nan" is a value */
        /* ω = 0: the response is 0 (acc: −ω²·b; φ: 0) or b (yc), and the
         * phase of a zero is written 0, never "-0" or -180 */
        assert_null(strstr(out, "-0,"));
        free(out);
    }
    /* rms and map print "inf" in every column */
    out = tu_run_ok("rms --periodic-only --speeds 3.6:3.6:1 " RES_MODEL);   /* 3.6 km/h = 1 m/s */
    assert_non_null(strstr(out, "\n3.6,inf,inf,inf,inf,inf\n"));
    free(out);
    out = tu_run_ok("map --periodic-only --speeds 3.6:3.6:1 --quiet " RES_MODEL);
    assert_non_null(strstr(out, "\n3.6,inf,inf,inf,inf\n"));
    free(out);
}

/* D = 0 and b = 0 (input β): the cabin is not excited at all (no joint motion,
 * no damper coupling), so H ≡ 0, including ω = ω0 where the formula is 0/0. */
static void undamped_removable(void **state)
{
    (void)state;
    sky_params p = resonant_params();
    p.b = 0;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    for (int out = 0; out < 3; out++) {
        sky_response r;
        assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, out, NULL), SKY_OK);
        const double w[] = {0, 0.5 * d.omega0, d.omega0, 2 * d.omega0};
        for (int k = 0; k < 4; k++) {
            double complex H = sky_response_eval(&r, w[k]);
            if (!(creal(H) == 0 && cimag(H) == 0)) fail_msg("out %d at %g: %g%+gj, want 0", out, w[k], creal(H), cimag(H));
        }
    }
    /* the amplitudes are 0, not 0·∞ = NaN */
    assert_true(sky_acc_undamped(&d) == 0.0);
    assert_true(sky_acc_damped(&d) == 0.0);
    p.b = 0.6;
    p.amplitude = 0;   /* no track irregularity: nothing moves either */
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    assert_true(sky_acc_undamped(&d) == 0.0);
    assert_true(sky_acc_damped(&d) == 0.0);
    char *out = tu_run_ok("params --json --b 0 " RES_ARGS);
    assert_non_null(strstr(out, "\"acc_undamped\": 0, \"acc_eq7\": 0, \"acc_damped\": 0}"));
    free(out);
    /* J_C/J_B = 1 to working precision (l_c = 1e-9: m l_c² = 5e-15 is below
     * half an ulp of J_C = 1e4): y_c = b β + l_c ϕ, and with input β and
     * D = 0 the formula at ω = ω0 is b·0/0; the removable value is b (the
     * factor (ω0² − r ω²)/(ω0² − ω²) is 1 for r = 1). */
    p = sky_params_default();
    p.lc = 1e-9;
    p.damping = 0;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    assert_true(d.ratio == 1.0);
    sky_response r;
    assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, SKY_OUT_YC, NULL), SKY_OK);
    double complex H = sky_response_eval(&r, d.omega0);
    assert_true(creal(H) == p.b && cimag(H) == 0.0);
}

/* Near a pole |den|² underflows: D = 1e-300 at ω = ω0 exactly.  Closed form:
 * H_ycβ(jω0) = (b(1−r)ω0² + j c1 (b+l_c) ω0)/(j c1 ω0) = (b+l_c) − j b(1−r)/(2D).
 * Finite (about −2e299 j), not +∞ and not NaN. */
static void near_pole_scaled(void **state)
{
    (void)state;
    sky_params p = sky_params_default();
    p.damping = 1e-300;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    sky_response r;
    assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, SKY_OUT_YC, NULL), SKY_OK);
    double complex H = sky_response_eval(&r, d.omega0);
    double re = p.b + p.lc, im = -p.b * (1 - d.ratio) / (2 * p.damping);
    /* a handful of roundings in the coefficients and Smith's division: 16 ε */
    assert_close(creal(H), re, 16 * EPS, 0);
    assert_close(cimag(H), im, 16 * EPS, 0);
    /* ω beyond 1e154 (ω² overflows): the ω → ∞ limit, −n2 = b r for y_c */
    H = sky_response_eval(&r, 1e200);
    assert_close(creal(H), p.b * d.ratio, 4 * EPS, 0);
    assert_true(cimag(H) == 0.0);
    assert_true(isnan(creal(sky_response_eval(&r, NAN))));
}

/* ---- D >= 1: overdamped, everything works normally ------------------------ */

static const double OVER_D[] = {1 - 1e-9, 1.0, 1 + 1e-9, 1.5, 3.0, 10.0};

static void overdamped_response(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof OVER_D / sizeof OVER_D[0]; i++) {
        sky_params p = sky_params_default();
        p.damping = OVER_D[i];
        sky_derived d;
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        for (int out = 0; out < 3; out++) {
            sky_response r;
            assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, out, NULL), SKY_OK);
            for (double w = 1e-3; w < 2e3; w *= 1.7) {
                double complex H = sky_response_eval(&r, w), E = closed_H(&p, out, w);
                /* for D >= 1, |den| >= ω0² + ω² (no cancellation); the two
                 * evaluations differ by a few roundings of |H|: 64 ε |H| */
                if (!(cabs(H - E) <= 64 * EPS * cabs(E)))
                    fail_msg("D=%.17g out %d w=%g: %g%+gj vs %g%+gj", p.damping, out, w, creal(H), cimag(H),
                             creal(E), cimag(E));
            }
        }
        /* D = 1 exactly: the denominator is (ω0 + jω)², a double pole at −ω0 */
        if (p.damping == 1.0) {
            sky_response r;
            sky_response_init(&r, &d, SKY_IN_BETA, SKY_OUT_YC, NULL);
            double w = 0.7, w0 = d.omega0;
            double complex E = (p.b * w0 * w0 - p.b * d.ratio * w * w + I * 2 * w0 * (p.b + p.lc) * w) /
                               ((w0 + I * w) * (w0 + I * w));
            assert_true(cabs(sky_response_eval(&r, w) - E) <= 64 * EPS * cabs(E));
        }
    }
}

static void overdamped_modes(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof OVER_D / sizeof OVER_D[0]; i++) {
        sky_params p = sky_params_default();
        double D = OVER_D[i];
        p.damping = D;
        sky_derived d;
        sky_derive(&p, &d, NULL);
        double A[4], B[6], C[6], Dm[9];
        sky_mode m[2];
        assert_int_equal(sky_ss_cabin(&p, A, B, C, Dm, NULL), SKY_OK);
        assert_int_equal(sky_eig(2, A, 2, m, NULL, NULL), SKY_OK);
        double w0 = d.omega0;
        if (D > 1 + 1e-6) {
            /* two real poles −Dω0 ∓ ω0 sqrt(D² − 1); distinct and well
             * conditioned: 1e3 ε of the matrix norm ~ 2Dω0 */
            double s = sqrt(D * D - 1);
            double l1 = -w0 * (D - s), l2 = -w0 * (D + s);   /* |l1| < |l2| */
            assert_close(creal(m[0].lambda), l1, 0, 1e3 * EPS * 2 * D * w0);
            assert_close(creal(m[1].lambda), l2, 0, 1e3 * EPS * 2 * D * w0);
            assert_true(cimag(m[0].lambda) == 0 && cimag(m[1].lambda) == 0);
            /* ζ = −Re λ/|λ| = 1 for a negative real λ */
            assert_true(m[0].zeta == 1.0 && m[1].zeta == 1.0);
        } else {
            /* at and within 1e-9 of D = 1 the pair is (nearly) a defective double
             * root −ω0: a perturbation δ of the matrix moves it by ~sqrt(δ ω0),
             * δ ~ ε ω0²: tolerance 8 sqrt(ε) ω0 (plus the true split ω0 sqrt(2e-9)) */
            double tol = 8 * sqrt(EPS) * w0 + w0 * sqrt(fabs(D * D - 1));
            for (int k = 0; k < 2; k++) {
                assert_close(creal(m[k].lambda), -w0, 0, tol);
                assert_close(cimag(m[k].lambda), 0, 0, tol);
                assert_close(m[k].zeta, 1.0, 0, 2 * tol / w0);
            }
        }
        /* eq. (10): the same cabin pair and the track pair ±jΩ */
        double A4[16], C4[4];
        sky_mode m4[4];
        assert_int_equal(sky_ss_eq10(&p, A4, C4, NULL, NULL), SKY_OK);
        assert_int_equal(sky_eig(4, A4, 4, m4, NULL, NULL), SKY_OK);
        assert_close(cabs(m4[3].lambda), d.Omega, 64 * EPS, 0);
        assert_close(creal(m4[3].lambda), 0, 0, 64 * EPS * d.Omega);
    }
    char *out = tu_run_ok("modes --json --damping 2.5");
    assert_null(strstr(out, "null"));   /* every ζ is defined */
    free(out);
}

/* Eq. (10) simulated at D >= 1 against the steady state from the closed form:
 * after the transients (slowest pole −ω0 (D − sqrt(D² − 1)): e^{−0.48 t} at
 * D = 2, so by t = 70 s below 2e-15) the CG acceleration is
 * Re(H_aβ(jΩ) β0 e^{jΩt}).  Tolerance 1e-9 of the amplitude: 7e4 steps of
 * rounding (~k ε) plus the decayed transient. */
static void overdamped_simulate(void **state)
{
    (void)state;
    const double Ds[] = {1.0, 2.0};
    for (int i = 0; i < 2; i++) {
        sky_params p = sky_params_default();
        p.damping = Ds[i];
        p.speed = 10 / 3.6;       /* η ≈ 4.8, a moderate excitation period */
        sky_derived d;
        sky_derive(&p, &d, NULL);
        double dt = 1e-3;
        size_t n = 70000;
        double *acc = malloc((n + 1) * sizeof *acc);
        assert_int_equal(sky_sim_eq10(&p, dt, n, NULL, acc, NULL), SKY_OK);
        double complex H = closed_H(&p, SKY_OUT_ACC, d.Omega) * d.beta0;
        for (size_t k = n - 2000; k <= n; k += 97) {
            double t = (double)k * dt;
            double want = creal(H * cexp(I * d.Omega * t));
            assert_close(acc[k], want, 0, 1e-9 * cabs(H));
        }
        free(acc);
    }
}

/* ---- an RMS reference computed here: composite Gauss–Legendre (8 points)
 * on a log-spaced grid of `panels` panels, with the closed form above.  A
 * different rule, panel layout and H from the library's. */
static double ref_var(const sky_params *p, const sky_spectrum *s, double gain, double nlo, double nhi,
                      sky_output out, int panels)
{
    static const double x8[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static const double w8[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    double sum = 0, r = pow(nhi / nlo, 1.0 / panels);
    for (int j = 0; j < panels; j++) {
        double a = nlo * pow(r, j), b = j + 1 == panels ? nhi : nlo * pow(r, j + 1);
        double c = 0.5 * (a + b), h = 0.5 * (b - a);
        for (int q = 0; q < 8; q++) {
            double n = c + (q < 4 ? -1 : 1) * h * x8[q % 4], w = w8[q % 4] * h;
            double cA = cos(M_PI * n * 2.0), cB = cos(M_PI * n * 6.0);
            double G = gain * sky_spectrum_eval(s, n) * cA * cA * cB * cB / (4 * p->a * p->a);
            double complex H = closed_H(p, out, TWO_PI * p->speed * n);
            sum += w * G * (creal(H) * creal(H) + cimag(H) * cimag(H));
        }
    }
    return sum;
}

/* D = 1 exactly and D > 1 through sky_rms_eval and all four map paths (the
 * general path falls back to zgesv at D = 1, where the eigenvectors are
 * parallel), against the reference integral.  The reference converges to
 * ~1e-12 with 4000 panels (checked against 2000 in the test itself);
 * tolerance 1e-9 as test_map's. */
static void overdamped_rms_map(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    const double Ds[] = {1.0, 1 + 1e-12, 2.0};
    const double speeds[] = {10 / 3.6, 50 / 3.6};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 2; k++) {
            sky_params p = sky_params_default();
            p.damping = Ds[i];
            p.speed = speeds[k];
            sky_track_input in;
            assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
            double ref = ref_var(&p, s, in.gain, in.nmin, in.nmax, SKY_OUT_ACC, 4000);
            double ref2 = ref_var(&p, s, in.gain, in.nmin, in.nmax, SKY_OUT_ACC, 2000);
            assert_close(ref2, ref, 1e-11, 0);
            ref = sqrt(ref);
            sky_rms R;
            sky_error e;
            if (sky_rms_eval(&p, &in, &R, &e)) fail_msg("%s", e.msg);
            assert_close(R.acc, ref, 1e-9, 0);
            double ryc = sqrt(ref_var(&p, s, in.gain, in.nmin, in.nmax, SKY_OUT_YC, 4000));
            double rphi = sqrt(ref_var(&p, s, in.gain, in.nmin, in.nmax, SKY_OUT_PHI, 4000));
            assert_close(R.yc, ryc, 1e-9, 0);
            assert_close(R.phi, rphi, 1e-9, 0);
            const sky_map_path paths[] = {SKY_MAP_DIRECT, SKY_MAP_STRUCTURED, SKY_MAP_GENERAL, SKY_MAP_NAIVE};
            for (int q = 0; q < 4; q++) {
                sky_map_spec S;
                assert_int_equal(sky_map_spec_init(&S, s, &e), SKY_OK);
                S.base = p;
                S.speeds = &speeds[k];
                S.nspeeds = 1;
                S.path = paths[q];
                sky_map_model cab = sky_map_model_cabin();
                if (paths[q] >= SKY_MAP_GENERAL) S.model = &cab;
                sky_map_result M;
                size_t np;
                if (sky_map_eval(&S, &M, 1, &np, &e)) fail_msg("path %d D=%g: %s", q, p.damping, e.msg);
                if (!(fabs(M.acc - ref) <= 1e-9 * ref))
                    fail_msg("map path %d D=%.17g v=%g: %.15g vs reference %.15g", q, p.damping, p.speed, M.acc, ref);
            }
        }
    sky_spectrum_destroy(s);
}

/* ---- b = 0, J_C = 0, l_c → 0 ---------------------------------------------- */

static void b_zero(void **state)
{
    (void)state;
    sky_params p = sky_params_default();
    p.b = 0;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    /* input β works: with b = 0, H_ycβ = l_c H_ϕβ = l_c 2Dω0 jω/den */
    for (int out = 0; out < 3; out++) {
        sky_response r;
        assert_int_equal(sky_response_init(&r, &d, SKY_IN_BETA, out, NULL), SKY_OK);
        for (double w = 0.01; w < 1e3; w *= 3.1) {
            double complex H = sky_response_eval(&r, w), E = closed_H(&p, out, w);
            assert_true(cabs(H - E) <= 64 * EPS * cabs(E) / (2 * p.damping));   /* den cancels by ~1/(2D) */
        }
    }
    /* input y and eq. (10) are undefined: errors naming b and its range */
    sky_response r;
    sky_error e;
    assert_int_equal(sky_response_init(&r, &d, SKY_IN_Y, SKY_OUT_ACC, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "b > 0"));
    double A[16], C[4];
    assert_int_equal(sky_ss_eq10(&p, A, C, NULL, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "b > 0 m"));
    tu_run_fails("freqresp --b 0", 2, "b > 0");
    tu_run_fails("modes --b 0", 2, "b > 0 m");
    tu_run_fails("simulate --b 0", 2, "b > 0 m");
    /* undamped amplitude of eq. (6) is 0: the joint does not move */
    assert_true(sky_acc_undamped(&d) == 0.0);
    /* b < 0 is a validation error naming b */
    tu_run_fails("params --b -0.1", 2, "b (roll-centre-to-joint distance b) must be >= 0 m (got -0.1)");
}

static void inertia_zero(void **state)
{
    (void)state;
    sky_params p = sky_params_default();
    p.inertia = 0;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    /* J_B = m l_c², r = 0, ω0 = sqrt(g/l_c): a point mass on a pendulum */
    assert_true(d.ratio == 0.0);
    assert_close(d.omega0, sqrt(p.gravity / p.lc), 2 * EPS, 0);
    /* eq. (6) with r = 0: 1/(1 − η²); eq. (7): 0 */
    assert_close(sky_eq6(0.0, 3.0), -1.0 / 8, EPS, 0);
    assert_true(sky_eq7(0.0) == 0.0);
    for (int out = 0; out < 3; out++) {
        sky_response r;
        sky_response_init(&r, &d, SKY_IN_Y, out, NULL);
        for (double w = 0.01; w < 1e3; w *= 3.1) {
            double complex E = closed_H(&p, out, w) / p.b, H = sky_response_eval(&r, w);
            assert_true(cabs(H - E) <= 64 * EPS * cabs(E) / (2 * p.damping));
        }
    }
    tu_run_fails("params --inertia -1", 2, "inertia (cabin inertia J_C) must be >= 0 kg m^2 (got -1)");
}

static void lc_to_zero(void **state)
{
    (void)state;
    const double lcs[] = {1e-3, 1e-8, 1e-12, 1e-200};
    for (int i = 0; i < 4; i++) {
        sky_params p = sky_params_default();
        p.lc = lcs[i];
        sky_derived d;
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        double JB = p.inertia + p.mass * p.lc * p.lc;
        assert_close(d.ratio, p.inertia / JB, EPS, 0);
        assert_close(d.omega0, sqrt(p.mass * p.gravity * p.lc / JB), 4 * EPS, 0);
        /* J_C/J_B → 1: eq. (6) → 1 for every η (the CG is at the joint) */
        if (d.ratio == 1.0) {
            assert_true(sky_eq6(d.ratio, d.eta) == 1.0);
            assert_true(sky_acc_undamped(&d) == d.joint_acc);
        }
        /* the damped amplitude tends to the joint's: |H_aβ| β0 → Ω² b β0 as
         * l_c → 0 (H_yc → b), within the O(l_c) damper term 2Dω0 l_c/Ω */
        assert_close(sky_acc_damped(&d), d.joint_acc, 2 * (p.lc + 1e-12) + 1e-12, 0);
    }
    /* l_c = 0 and below: validation error with the valid range */
    tu_run_fails("params --lc 0", 2, "lc (joint-to-CG distance l_c) must be > 0 m (got 0)");
    /* l_c so small that ω0 underflows: a clear error, not 0 or NaN downstream */
    sky_params p = sky_params_default();
    p.lc = 4.9e-324;
    sky_derived d;
    sky_error e;
    assert_int_equal(sky_derive(&p, &d, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "underflows"));
    assert_non_null(strstr(e.msg, "l_c is too small"));
    tu_run_fails("params --lc 5e-324", 2, "l_c is too small");
}

/* ---- speed 0: a static vehicle ------------------------------------------- */

static void speed_zero(void **state)
{
    (void)state;
    sky_params p = sky_params_default();
    p.speed = 0;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    assert_true(d.Omega == 0 && d.eta == 0 && d.joint_acc == 0);
    assert_true(sky_acc_undamped(&d) == 0 && sky_acc_damped(&d) == 0);
    /* eq. (10) from y(0) = y0: y stays y0 (Ω = 0), nothing forces the cabin:
     * acc ≡ 0 exactly */
    double acc[101];
    assert_int_equal(sky_sim_eq10(&p, 0.01, 100, NULL, acc, NULL), SKY_OK);
    for (int k = 0; k <= 100; k++) assert_true(acc[k] == 0.0);
    /* modes: the track pair ±jΩ becomes a double 0 with ζ undefined (null) */
    char *out = tu_run_ok("modes --json --speed 0");
    assert_non_null(strstr(out, "\"modes\": [{\"re\": 0, \"im\": 0, \"omega_n\": 0, \"f_n\": 0, \"zeta\": null}, "
                                "{\"re\": 0, \"im\": 0, \"omega_n\": 0, \"f_n\": 0, \"zeta\": null}"));
    free(out);
    out = tu_run_ok("simulate --speed 0 --duration 1 --json");
    assert_non_null(strstr(out, "\"steady_amplitude\": 0, \"peak\": 0,"));
    free(out);
    /* RMS at v = 0: the temporal PSD is concentrated at f = 0, where
     * H_aβ(0) = H_ϕβ(0) = 0 and the comfort weightings vanish: acc, phi,
     * acc_wd, wz are exactly 0.  y_c = b β statically (H_ycβ(0) = b): its
     * RMS over standing positions is b σ_β, σ_β² = ∫ G |H_geo|²/(2a)² dn. */
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_track_input in;
    sky_track_input_init(&in, s, NULL);
    in.periodic = SKY_PERIODIC_ADD;
    sky_rms R;
    assert_int_equal(sky_rms_eval(&p, &in, &R, NULL), SKY_OK);
    assert_true(R.acc == 0 && R.phi == 0 && R.acc_wd == 0 && R.wz == 0 && R.acc_w == 0);
    /* the reference: b² σ_β² from the spectrum plus the line b² β0²/2 (|H_geo(1/l)| = 1) */
    double var = ref_var(&p, s, in.gain, in.nmin, in.nmax, SKY_OUT_YC, 4000) + p.b * p.b * d.beta0 * d.beta0 / 2;
    assert_close(R.yc, sqrt(var), 1e-10, 0);
    /* the same with D = 0 (no resonance at v = 0: it sits at n = ∞) */
    p.damping = 0;
    assert_int_equal(sky_rms_eval(&p, &in, &R, NULL), SKY_OK);
    assert_true(R.acc == 0 && isfinite(R.yc));
    /* the map path at v = 0 */
    sky_map_spec S;
    sky_map_spec_init(&S, s, NULL);
    S.base = sky_params_default();
    double v0 = 0;
    S.speeds = &v0;
    S.nspeeds = 1;
    S.input.periodic = SKY_PERIODIC_ADD;
    S.outputs = SKY_MAP_COMFORT | SKY_MAP_YC | SKY_MAP_PHI;
    sky_map_result M;
    assert_int_equal(sky_map_eval(&S, &M, 1, NULL, NULL), SKY_OK);
    assert_true(M.acc == 0 && M.acc_wd == 0 && M.wz == 0 && M.phi == 0 && M.periodic == 0);
    assert_close(M.yc, sqrt(var), 1e-10, 0);
    sky_spectrum_destroy(s);
    /* the program: a zero row; simulate --track refuses v = 0 (dt = dx/v) */
    char args[512];
    snprintf(args, sizeof args, "rms --spectrum %s/spectra/ore-low-crosslevel.spec --speeds 0:0:1", tu_top());
    out = tu_run_ok(args);
    assert_non_null(strstr(out, "\n0,0,0,"));
    assert_non_null(strstr(out, ",0,0\n"));
    free(out);
    snprintf(args, sizeof args, "map --spectrum %s/spectra/ore-low-crosslevel.spec --speeds 0:0:1 --periodic --quiet",
             tu_top());
    out = tu_run_ok(args);
    assert_non_null(strstr(out, "\n0,0,0,0,0\n"));
    free(out);
    char *prof = tu_write_temp("x_m,crosslevel_m\n0,0\n1,0.001\n2,0\n3,-0.001\n4,0\n5,0.001\n6,0\n7,0\n8,0\n9,0\n10,0\n",
                               ".csv");
    snprintf(args, sizeof args, "simulate --track %s --speed 0", prof);
    tu_run_fails(args, 2, "--speed > 0");
    unlink(prof);
    free(prof);
}

/* ---- the RMS over an undamped resonance, and light damping ---------------- */

static void rms_resonance(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_track_input in;
    sky_track_input_init(&in, s, NULL);
    sky_params p = sky_params_default();
    p.speed = 10 / 3.6;
    sky_derived d;
    sky_derive(&p, &d, NULL);
    double nres = d.omega0 / (TWO_PI * p.speed);
    sky_rms R;
    sky_error e;
    /* D = 0 with the resonance in the band, or exactly at either end: the
     * integrand ~ 1/(n − nres)² is not integrable: +∞ in every output */
    p.damping = 0;
    const double lo[] = {in.nmin, nres, nres / 2}, hi[] = {in.nmax, 2 * nres, nres};
    for (int i = 0; i < 3; i++) {
        in.nmin = lo[i];
        in.nmax = hi[i];
        assert_int_equal(sky_rms_eval(&p, &in, &R, &e), SKY_OK);
        assert_true(isinf(R.acc) && isinf(R.phi) && isinf(R.yc) && isinf(R.acc_wd) && isinf(R.wz) && isinf(R.acc_w));
    }
    sky_track_input_init(&in, s, NULL);
    /* light damping: RMS² = (peak term)/D + O(1), so RMS·sqrt(D) tends to a
     * constant; from D = 4e-8 to 1e-8 it changes by O(sqrt(D)) relative,
     * ~1e-6 (seen: 2.5e-5 between 1e-6 and 1e-8) */
    p.damping = 1e-8;
    if (sky_rms_eval(&p, &in, &R, &e)) fail_msg("%s", e.msg);
    double a1 = R.acc * sqrt(p.damping);
    p.damping = 4e-8;
    if (sky_rms_eval(&p, &in, &R, &e)) fail_msg("%s", e.msg);
    double a4 = R.acc * sqrt(p.damping);
    assert_close(a1, a4, 1e-5, 0);
    /* below SKY_RMS_MIN_DAMPING with the resonance in the band: a clear
     * error naming D and the bound, at once (not a long quadrature) */
    p.damping = 1e-12;
    assert_int_equal(sky_rms_eval(&p, &in, &R, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "damping D = 1e-12"));
    assert_non_null(strstr(e.msg, "D >= 1e-08"));
    /* ... but fine when the resonance is outside the band */
    in.nmin = 2 * nres;
    assert_int_equal(sky_rms_eval(&p, &in, &R, &e), SKY_OK);
    assert_true(isfinite(R.acc) && R.acc > 0);
    char args[512];
    snprintf(args, sizeof args, "rms --spectrum %s/spectra/ore-low-crosslevel.spec --speeds 10:10:1 --damping 0",
             tu_top());
    char *out = tu_run_ok(args);
    assert_non_null(strstr(out, "\n10,inf,inf,inf,inf,inf\n"));
    free(out);
    snprintf(args, sizeof args, "rms --spectrum %s/spectra/ore-low-crosslevel.spec --speeds 10:10:1 --damping 1e-12",
             tu_top());
    tu_run_fails(args, 2, "too light");
    sky_spectrum_destroy(s);
}

/* ---- spectra at n = 0 ------------------------------------------------------
 * Defined answer (docs/spectra.md, kept): an analytic spectrum gives the
 * formula's limit n → 0+ — finite (ORE vertical and alignment, SNCF), 0 (ORE
 * cross-level and gauge, which carry Ω²/(Ω² + Ω_s²)), +∞ (the 1/Ω² FRA and
 * ISO 8608 n^−w forms) — never NaN; a table gives NaN below its first row
 * (no extrapolation).  Checked against the limit itself: G(n) at n = 1e-12
 * and 1e-9 (far below every corner frequency, >= 0.0206 rad/m). */
static void spectra_at_zero(void **state)
{
    (void)state;
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/spectra", tu_top());
    char **names;
    size_t nn;
    assert_int_equal(sky_spectrum_list(dir, &names, &nn, NULL), SKY_OK);
    assert_true(nn >= 25);
    for (size_t k = 0; k < nn; k++) {
        sky_spectrum *s = tu_spectrum(names[k]);
        double lo, hi;
        sky_spectrum_domain(s, &lo, &hi);
        double g0 = sky_spectrum_eval(s, 0.0), g1 = sky_spectrum_eval(s, 1e-12), g2 = sky_spectrum_eval(s, 1e-9);
        const char *nm = names[k];
        if (lo > 0) {   /* a table */
            assert_true(isnan(g0));
        } else if (strncmp(nm, "fra-", 4) == 0 || strncmp(nm, "iso8608-", 8) == 0) {
            /* 1/n^w, w = 2 (FRA below Ω_c, ISO 8608): +∞, and G grows like n^−2 */
            if (!(isinf(g0) && g0 > 0)) fail_msg("%s: G(0) = %g, want +inf", nm, g0);
            assert_close(g1 / g2, 1e6, 1e-6, 0);
        } else if (strstr(nm, "crosslevel") || strstr(nm, "gauge")) {
            /* Ω²/(Ω² + Ω_s²) → 0 like n²: exactly 0 at 0 */
            if (!(g0 == 0.0)) fail_msg("%s: G(0) = %g, want 0", nm, g0);
            assert_close(g2 / g1, 1e6, 1e-6, 0);
        } else {
            /* finite and continuous: G(0) = lim, within O((2π n/Ω_r)²) = 1e-13 */
            if (!(isfinite(g0) && g0 > 0)) fail_msg("%s: G(0) = %g, want finite > 0", nm, g0);
            assert_close(g1, g0, 1e-9, 0);
        }
        /* the radian form follows: S(0) = G(0)/2π */
        double s0 = sky_spectrum_eval_rad(s, 0.0);
        assert_true(isnan(g0) ? isnan(s0) : (s0 == g0 / TWO_PI));
        sky_spectrum_destroy(s);
        free(names[k]);
    }
    free(names);
    /* the program: spectrum show needs n > 0 (log spacing), a clear error */
    tu_run_fails("spectrum show ore-low-crosslevel --nmin 0 --nmax 1", 2, "0 < --nmin");
}

/* A band reaching where the integrand leaves the range of a double (n up
 * to 1e80 cycles/m: ω⁴ overflows while G underflows) is refused, naming the
 * band, never a silent NaN (issue 11); a band too wide to converge says to
 * narrow it; a result that is printed is finite. */
static void rms_band_beyond_double(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_track_input in;
    assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
    sky_params p = sky_params_default();
    p.speed = 50 / 3.6;
    sky_rms r;
    sky_error e;
    in.nmin = 1.0 / 80;
    in.nmax = 1e80;
    assert_int_equal(sky_rms_eval(&p, &in, &r, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "the RMS integrand is not finite between n = "));
    assert_non_null(strstr(e.msg, "narrow the band"));
    in.nmin = 1e5;
    in.nmax = 1e50;
    assert_int_equal(sky_rms_eval(&p, &in, &r, &e), SKY_EQUAD);
    assert_non_null(strstr(e.msg, "a narrower band may converge"));
    /* one code per cause (issue 12): a quadrature is no eigenvalue iteration */
    assert_string_equal(sky_strerror(e.code), "numerical integration did not reach its tolerance");
    assert_null(strstr(sky_strerror(e.code), "eigenvalue"));
    char *out, *err;
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --band 1e-80:80 --speeds 50:50:1", &out, &err), 2);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "skytrain: rms: the RMS integrand is not finite"));
    free(out);
    free(err);
    sky_spectrum_destroy(s);
}

/* Derived quantities at the ends of a double's range (issue 11): eq. (6) at
 * an η whose square overflows is its limit J_C/J_B (params printed nan);
 * an ω0 that underflows names the parameter that makes it so. */
static void derive_extremes(void **state)
{
    (void)state;
    sky_params p = sky_params_default();
    p.gravity = 2.2250738585072014e-308;
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    assert_true(d.eta > 1e150);
    /* (1 − r η²)/(1 − η²) = r − (1 − r)/η² + …: r to 1e-300 here */
    assert_close(sky_eq6(d.ratio, d.eta), d.ratio, 2 * EPS, 0);
    assert_close(sky_acc_undamped(&d), d.ratio * d.joint_acc, 4 * EPS, 0);
    assert_close(sky_eq6(0.25, 1e200), 0.25, EPS, 0);
    assert_close(sky_eq6(0.25, -1e200), 0.25, EPS, 0);
    tu_run_fails("params --lc 1e300", 2, "J_B = J_C + m l_c^2 overflows: l_c or m is too large");
    tu_run_fails("modes --inertia 1e300 --mass 1e-200", 2, "J_C is too large");
    tu_run_fails("params --gravity 1e-320 --mass 1e-10", 2, "g is too small");
}

/* The library's side of "nothing left behind" (issue 11), in a child process
 * (sky_atomic_remove_all is for a program about to end: after it, the
 * process's later outputs cannot be committed).  Two outputs under way, one of
 * them with a 255-byte name (its temporary name must fit NAME_MAX too):
 * sky_atomic_remove_all leaves the directory empty; the objects can still be
 * aborted, and a commit fails rather than putting an output in place. */
static int remove_all_child(const char *dir)
{
    char a[600], b[600];
    snprintf(a, sizeof a, "%s/a.csv", dir);
    int n = snprintf(b, sizeof b, "%s/", dir);
    memset(b + n, 'n', 255);
    b[n + 255] = '\0';
    sky_atomic_file *fa, *fb;
    if (sky_atomic_open(a, &fa, NULL) || sky_atomic_open(b, &fb, NULL)) return 10;
    fputs("a\n", sky_atomic_stream(fa));
    fputs("b\n", sky_atomic_stream(fb));
    if (fflush(sky_atomic_stream(fa)) || fflush(sky_atomic_stream(fb))) return 11;
    char cmd[700];
    snprintf(cmd, sizeof cmd, "test $(ls -A '%s' | wc -l) = 2", dir);
    if (system(cmd) != 0) return 12;               /* both temporary files are there */
    sky_atomic_remove_all();
    snprintf(cmd, sizeof cmd, "test -z \"$(ls -A '%s')\"", dir);
    if (system(cmd) != 0) return 13;               /* and gone */
    sky_error e;
    if (sky_atomic_commit(fb, &e) != SKY_EIO) return 14;
    sky_atomic_abort(fa);
    if (system(cmd) != 0) return 15;               /* nothing was put in place */
    return 0;
}

static void atomic_remove_all(void **state)
{
    (void)state;
    char dir[] = "/tmp/skytrain-edges-XXXXXX";
    assert_non_null(mkdtemp(dir));
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) _exit(remove_all_child(dir));
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    if (WEXITSTATUS(st) != 0) fail_msg("remove_all_child failed at step %d", WEXITSTATUS(st));
    assert_int_equal(rmdir(dir), 0);   /* empty */
}

/* Property test K8: eq. (10) at a tiny b.  a24 = 2 D omega0 / b dwarfed the
 * other entries and the matrix exponential lost the track states (b = 1e-100:
 * y(dt) = 0).  The track states obey y'' = -Omega^2 y exactly, so y(t) =
 * y0 cos(Omega t): 1e-12 relative to y0 bounds the rounding of 300 steps of
 * a rotation (about 300 ulps).  phi barely depends on b at such b (the
 * kappa b beta'' forcing is kappa b Omega / (2 D omega0) = 4e-5 of 2 D omega0
 * beta' at b = 2^-19, with beta = y/b the same for every b): within 1e-3 of
 * its largest value at b = 2^-19, a run on the unscaled path. */
static void eq10_tiny_b(void **state)
{
    (void)state;
    const size_t n = 300;
    const double dt = 1e-3;
    double *X = malloc(4 * (n + 1) * sizeof *X), *R = malloc(4 * (n + 1) * sizeof *R);
    double *acc = malloc((n + 1) * sizeof *acc);
    sky_params p = sky_params_default();
    p.b = 0x1p-19;
    assert_int_equal(sky_sim_eq10(&p, dt, n, R, acc, NULL), SKY_OK);
    double pmax = 0;
    for (size_t k = 0; k <= n; k++) pmax = fmax(pmax, fabs(R[4 * k]));
    assert_true(pmax > 0);
    static const double bs[] = {1e-100, 2.2250738585072014e-308, 1e-200};
    for (size_t i = 0; i < sizeof bs / sizeof *bs; i++) {
        p.b = bs[i];
        sky_derived d;
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        assert_int_equal(sky_sim_eq10(&p, dt, n, X, acc, NULL), SKY_OK);
        for (size_t k = 0; k <= n; k++) {
            assert_close(X[4 * k + 2], d.y0 * cos(d.Omega * (double)k * dt), 0, 1e-12 * d.y0);
            assert_close(X[4 * k], R[4 * k], 0, 1e-3 * pmax);
            assert_true(isfinite(acc[k]));
        }
    }
    free(X);
    free(R);
    free(acc);
}

/* Issue 11: "a nearly full /tmp gives wrong RMS with exit 0" — rms --profile
 * wrote the Welch table to /tmp/skytrain-psd-XXXXXX unchecked and read a
 * truncated table back.  The bins now go to the spectrum as arrays, and the
 * only temporary files left are the atomic outputs' own, beside the output.
 * In a private mount namespace with a read-only 64 KiB /tmp (skipped where
 * unshare or mount is not permitted), and again with TMPDIR naming a
 * directory that does not exist, rms --profile and map --profile (profile
 * on standard input, so /tmp is not needed to read it) exit 0 with the
 * bytes of a normal run. */
static void no_temporary_files(void **state)
{
    (void)state;
    if (system("unshare -m sh -c 'mount -t tmpfs -o ro,size=64k tmpfs /tmp && ! touch /tmp/x' >/dev/null 2>&1") != 0)
        skip();
    if (strncmp(tu_bin(), "/tmp/", 5) == 0) skip();   /* the program itself would be hidden */
    char args[1024];
    char *path = tu_write_temp("", ".csv");
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 3000 --dx 0.25 --seed 3 -o %s", path);
    free(tu_run_ok(args));
    static const char *const cmd[] = {"rms --profile - --speeds 20:80:30 --nperseg 4096",
                                      "map --profile - --speeds 20:80:30 --nperseg 4096 --threads 1"};
    for (int i = 0; i < 2; i++) {
        char *ref, *out, *err;
        snprintf(args, sizeof args, "%s < %s", cmd[i], path);
        assert_int_equal(tu_run(args, &ref, &err), 0);
        free(err);
        assert_non_null(strstr(ref, "\n20,"));
        char sh[2048];
        snprintf(sh, sizeof sh, "unshare -m sh -c 'mount -t tmpfs -o ro,size=64k tmpfs /tmp && exec %s %s' < %s",
                 tu_bin(), cmd[i], path);
        FILE *p = popen(sh, "r");
        assert_non_null(p);
        out = calloc(1, 1 << 16);
        size_t n = fread(out, 1, (1 << 16) - 1, p);
        out[n] = '\0';
        assert_int_equal(pclose(p), 0);
        assert_string_equal(out, ref);
        free(out);
        snprintf(args, sizeof args, "%s < %s", cmd[i], path);
        setenv("TMPDIR", "/nonexistent-skytrain-tmpdir", 1);
        assert_int_equal(tu_run(args, &out, &err), 0);
        unsetenv("TMPDIR");
        assert_string_equal(out, ref);
        free(out);
        free(err);
        free(ref);
    }
    unlink(path);
    free(path);
}

/* csd and tfestimate on samples whose squares underflow (1e-160 m): the PSD
 * is 0, so the coherence (0/0) and H are undefined: refused naming the column
 * (they printed nan with exit 0: K1 of the property test). */
static void xspec_underflow(void **state)
{
    (void)state;
    /* 1e-160: squares in the subnormal doubles, refused by the measurement
     * itself (K14); a constant column: a PSD of exactly 0, refused by csd and
     * tfestimate */
    for (int zero = 0; zero < 2; zero++) {
        char path[] = "/tmp/skytrain-edges-tiny-XXXXXX.csv";
        FILE *f = fdopen(mkstemps(path, 4), "w");
        fputs("x_m,left_m,right_m\n", f);
        for (int k = 0; k < 2048; k++)
            fprintf(f, "%g,%.6e,%.6e\n", 0.25 * k, zero ? 0.0 : 1e-160 * sin(0.3 * k),
                    (zero ? 1e-3 : 1e-160) * cos(0.2 * k));
        fclose(f);
        char args[600], *out, *err;
        snprintf(args, sizeof args, "csd %s --x left --y right", path);
        assert_int_equal(tu_run(args, &out, &err), 2);
        assert_string_equal(out, "");
        assert_non_null(strstr(err, zero ? "the PSD of x is 0 at every frequency"
                                         : "the PSD of left peaks at "));
        if (!zero) assert_non_null(strstr(err, "below 1e-200 where double precision underflows"));
        free(out);
        free(err);
        snprintf(args, sizeof args, "tfestimate %s --input left --output right", path);
        assert_int_equal(tu_run(args, &out, &err), 2);
        assert_non_null(strstr(err, zero ? "coherence and transfer function are undefined"
                                         : "below 1e-200 where double precision underflows"));
        free(out);
        free(err);
        unlink(path);
    }
}

/* A figure that fails after its table was made leaves no table on standard
 * output either (K5 of the property test): psd of a zero profile cannot be
 * drawn on log axes; exit 2, one line, nothing on stdout.  A figure that
 * works lets the table out whole. */
static void figure_fails_no_table(void **state)
{
    (void)state;
    char path[] = "/tmp/skytrain-edges-zero-XXXXXX.csv", png[64];
    FILE *f = fdopen(mkstemps(path, 4), "w");
    fputs("x_m,crosslevel_m\n", f);
    for (int k = 0; k < 300; k++) fprintf(f, "%g,0\n", 0.25 * k);
    fclose(f);
    snprintf(png, sizeof png, "%s.png", path);
    char args[600], *out, *err;
    snprintf(args, sizeof args, "psd %s --nperseg 64 --plot %s", path, png);
    assert_int_equal(tu_run(args, &out, &err), 2);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "no finite point to draw"));
    assert_true(strchr(err, '\n') == err + strlen(err) - 1);   /* one line */
    assert_int_equal(access(png, F_OK), -1);
    free(out);
    free(err);
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --speeds 10:30:10 --plot /tmp/skytrain-edges-ok.png",
                            &out, NULL), 0);
    assert_int_equal((int)strlen(out) > 0 && out[strlen(out) - 1] == '\n', 1);
    assert_non_null(strstr(out, "speed_kmh,rms_acc"));
    unlink("/tmp/skytrain-edges-ok.png");
    free(out);
    unlink(path);
}

/* The same refusal in map as in rms for a damping too light to integrate
 * (map printed the undamped inf for D = 4.9e-324: K6), and a number near
 * DBL_MAX printed so that it reads back finite (1.79769313486232e+308, 15
 * digits, read back as inf: K7). */
static void map_light_damping_and_dbl_max(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(tu_run("map --spectrum ore-low-crosslevel --speeds 20:20:1 --damping 4.9e-324", &out, &err), 2);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "is too light for the RMS integral"));
    free(out);
    free(err);
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --speeds 20:20:1 --damping 4.9e-324", NULL, &err), 2);
    assert_non_null(strstr(err, "is too light for the RMS integral"));
    free(err);
    assert_int_equal(tu_run("params --json --inertia 1.7976931348623157e308", &out, NULL), 0);
    double jb = tu_json_number(out, "J_B");
    assert_true(isfinite(jb) && jb > 1.797e308);
    free(out);
    assert_int_equal(tu_run("params --inertia 1.7976931348623157e308 -o /dev/stdout", &out, NULL), 0);
    free(out);
}

/* simulate --track --json on a profile of 1e200 m: the RMS figures are 1e200
 * times the plain profile's (the sums of squares overflowed to null: K9),
 * to the rounding of the 10-digit profile file. */
static void simtrack_huge_profile(void **state)
{
    (void)state;
    char plain[] = "/tmp/skytrain-edges-sim-XXXXXX.csv", huge[96], args[800], *a, *b;
    close(mkstemps(plain, 4));
    snprintf(huge, sizeof huge, "%s.huge.csv", plain);
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 2000 --dx 0.25 -o %s && awk -F, "
             "'NR == 1 { print; next } { printf \"%%s,%%.10e\\n\", $1, $2 * 1e200 }' %s > %s", plain, plain, huge);
    assert_int_equal(tu_run(args, NULL, NULL), 0);
    snprintf(args, sizeof args, "simulate --track %s --speed 50 --json", plain);
    assert_int_equal(tu_run(args, &a, NULL), 0);
    snprintf(args, sizeof args, "simulate --track %s --speed 50 --json", huge);
    assert_int_equal(tu_run(args, &b, NULL), 0);
    const char *keys[] = {"rms_acc", "rms_phi", "rms_y_cg", "rms_acc_wd"};
    for (int i = 0; i < 4; i++) assert_close(tu_json_number(b, keys[i]), 1e200 * tu_json_number(a, keys[i]), 1e-9, 0);
    free(a);
    free(b);
    unlink(plain);
    unlink(huge);
}

/* Sperling's Wz of an integral whose 2·10⁴ multiple overflows is finite:
 * (2·10⁴ I)^0.15 = 2·10⁴^0.15 I^0.15 (map printed wz inf: K4), the same bits
 * below; two such responses combine to a finite Wz. */
static void wz_large(void **state)
{
    (void)state;
    assert_true(sky_wz(1.0) == pow(2e4, 0.15));
    double w = sky_wz(1e306);
    assert_true(isfinite(w));
    assert_close(w, pow(2e4, 0.15) * pow(1e306, 0.15), 4 * EPS, 0);
    assert_true(isinf(sky_wz(INFINITY)));
    sky_rms a = {1, 1, 1, 1, w, 1}, sum;
    sky_rms_combine(&a, &a, &sum);
    assert_close(sum.wz, sky_wz(2e306), 64 * EPS, 0);   /* pow's rounding, twice */
}

/* A response per metre of joint motion beyond a double (input y at b =
 * 2.2e-308: H_y = H_beta/b printed inf, K10) is refused; b = 1e-100 still
 * works (its peak ~1e102 is a double). */
static void response_y_tiny_b(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(tu_run("freqresp --b 2.2250738585072014e-308 --points 3", &out, &err), 2);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "input y with b = 2.22507e-308 m: the response per metre of joint motion"));
    free(out);
    free(err);
    assert_int_equal(tu_run("freqresp --b 1e-100 --points 3", &out, NULL), 0);
    for (int r = 0; r < 3; r++) assert_true(isfinite(tu_csv_field(out, r, 5)));
    free(out);
}

/* The simulate command at b = 2.2e-308 (acc_cg printed nan: K8): the track
 * states in scaled units as sky_sim_eq10 takes them (sky_eq10_discrete);
 * every number finite, and the default run unchanged. */
static void simulate_tiny_b(void **state)
{
    (void)state;
    char *out;
    assert_int_equal(tu_run("simulate --b 2.2250738585072014e-308 --duration 0.01 --dt 0.001", &out, NULL), 0);
    for (int r = 0; r <= 10; r++)
        for (int k = 0; k < 6; k++) assert_true(isfinite(tu_csv_field(out, r, k)));
    free(out);
    /* where 1/b itself overflows in a24 lc (the property test's soak, seed 2,
     * case 2216: ay printed nan, then -inf): the entries with 1/b are formed
     * at the scaled b.  phi does not depend on b (beta = y/b = A/a), so it
     * equals the run at b = 1e-100 to the exponential's rounding (1e-9
     * relative, or 1e-20 rad near its zeros); ay is finite throughout. */
    char *ref;
    const char *rest = "--duration 1.01263 --dt 0.0152087 --lc 4.86847 --wavelength 67.3277 --damping 0.569465";
    char cmd[300];
    snprintf(cmd, sizeof cmd, "simulate --b 2.2250738585072014e-308 %s", rest);
    assert_int_equal(tu_run(cmd, &out, NULL), 0);
    snprintf(cmd, sizeof cmd, "simulate --b 1e-100 %s", rest);
    assert_int_equal(tu_run(cmd, &ref, NULL), 0);
    for (int r = 0; r <= 66; r++) {
        for (int k = 0; k < 6; k++) assert_true(isfinite(tu_csv_field(out, r, k)));
        assert_close(tu_csv_field(out, r, 1), tu_csv_field(ref, r, 1), 1e-9, 1e-20);
    }
    free(out);
    free(ref);
}

/* map at model values whose squares leave a double (K2: it printed nan
 * where rms prints numbers): g = 1.8e308 (ω0² = 3e304), on the direct path
 * and with a swept b (which would take the structured moments), and a speed
 * of 1e-300 m/s with J_C = 1e300: map equals rms to 1e-9, as
 * tests/test_map.c allows. */
static void map_extreme_squares(void **state)
{
    (void)state;
    /* At g = DBL_MAX the pendulum is rigid: rms_phi (3.6e-157 rad) is below
     * SKY_RMS_TINY, where its variance loses digits, so rms refuses the run
     * (one line, exit 2).  map, asked for acc, acc_wd and wz only, gives them;
     * they equal rms at g = 1e300 (the same rigid limit: they differ by
     * O(omega/omega0) ~ 1e-150 relative) to 1e-9, on the direct path and with
     * a swept b.  A speed of 1e-300 m/s with J_C = 1e300 as before: map = rms. */
    char *a, *b, *err;
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --speeds 20 --gravity 1.7976931348623157e308 --b 0.5",
                            &a, &err), 2);
    assert_string_equal(a, "");
    assert_non_null(strstr(err, "rms_phi = "));
    assert_non_null(strstr(err, "where its variance nears the end of double precision"));
    free(a);
    free(err);
    const char *cases[][2] = {
        {"rms --spectrum ore-low-crosslevel --speeds 20 --gravity 1e300 --b 0.5",
         "map --spectrum ore-low-crosslevel --speeds 20:20:1 --gravity 1.7976931348623157e308 --vary b=0.1:0.5:3"},
        {"rms --spectrum ore-low-crosslevel --speeds 20 --gravity 1e300",
         "map --spectrum ore-low-crosslevel --speeds 20:20:1 --gravity 1.7976931348623157e308"},
        {"rms --spectrum ore-low-crosslevel --speeds 1e-300:1e-300:1 --inertia 1e300",
         "map --spectrum ore-low-crosslevel --speeds 1e-300:1e-300:1 --inertia 1e300"},
    };
    for (int i = 0; i < 3; i++) {
        assert_int_equal(tu_run(cases[i][0], &a, NULL), 0);
        assert_int_equal(tu_run(cases[i][1], &b, NULL), 0);
        int row = i == 0 ? 2 : 0, off = i == 0 ? 1 : 0;   /* the swept map has a b column */
        const int rcol[3] = {1, 4, 5}, mcol[3] = {1, 2, 3};   /* acc, acc_wd, wz */
        for (int k = 0; k < 3; k++) {
            double va = tu_csv_field(a, 0, rcol[k]), vb = tu_csv_field(b, row, mcol[k] + off);
            assert_true(isfinite(vb));
            assert_close(vb, va, 1e-9, 1e-300);
        }
        free(a);
        free(b);
    }
}

/* An RMS whose variance leaves a double (K11: a = 2.2e-308; K12: a periodic
 * line of amplitude 1e300) is refused by rms and map alike, exit 2, one line,
 * nothing on standard output; the undamped inf stays. */
static void variance_beyond_double(void **state)
{
    (void)state;
    const char *args[] = {"--periodic --amplitude 1e300", "--a 2.2250738585072014e-308"};
    for (int i = 0; i < 2; i++)
        for (int m = 0; m < 2; m++) {
            char cmd[300], *out, *err;
            snprintf(cmd, sizeof cmd, "%s --spectrum ore-low-crosslevel --speeds 20:20:1 %s", m ? "map" : "rms", args[i]);
            assert_int_equal(tu_run(cmd, &out, &err), 2);
            assert_string_equal(out, "");
            assert_non_null(strstr(err, m ? "the RMS response's variance leaves" : "leaves the range of a double"));
            assert_true(strchr(err, '\n') == err + strlen(err) - 1);
            free(out);
            free(err);
        }
    char *out;
    assert_int_equal(tu_run("map --spectrum ore-low-crosslevel --speeds 20:20:1 --damping 0", &out, NULL), 0);
    assert_true(isinf(tu_csv_field(out, 0, 1)));
    free(out);
}

/* K14 of the property test: data so small that a PSD peaks below
 * SKY_TABLE_PSD_MIN (1e-200) lose digits in the subnormal doubles, where rms
 * and map differed by 10 %.  Such a profile (psd, rms, map) and such a table
 * (rms, map; FILE:LINE of the peak) are refused alike, one line, exit 2;
 * just above the limit the results are right: the RMS of a table scaled by
 * 1e-190 is the unscaled one times 1e-95 (the RMS scales with the square
 * root of the PSD; 1e-12 relative, the quadrature's target), in rms and in
 * map. */
static void tiny_data_refused(void **state)
{
    (void)state;
    char prof[] = "/tmp/skytrain-edges-k14-XXXXXX.csv", tab[] = "/tmp/skytrain-edges-k14t-XXXXXX.csv";
    char big[] = "/tmp/skytrain-edges-k14b-XXXXXX.csv", small[] = "/tmp/skytrain-edges-k14s-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(prof, 4), "w");
    fputs("x_m;crosslevel_mm\n", f);
    for (int k = 0; k < 2048; k++) fprintf(f, "%g;%.6e\n", 0.1 * k, 3e-158 * sin(0.05 * k) + 1e-158 * cos(0.7 * k));
    fclose(f);
    f = fdopen(mkstemps(tab, 4), "w");
    fputs("n_cpm,psd_m2cpm\n0.01,1e-250\n0.02,2e-250\n0.03,1e-250\n", f);
    fclose(f);
    FILE *fb = fdopen(mkstemps(big, 4), "w"), *fs = fdopen(mkstemps(small, 4), "w");
    fputs("n_cpm,psd_m2cpm\n", fb);
    fputs("n_cpm,psd_m2cpm\n", fs);
    for (int k = 1; k <= 400; k++) {
        double n = 0.005 * k, G = 1e-6 / (1.0 + (n / 0.05) * (n / 0.05));
        fprintf(fb, "%.17g,%.17g\n", n, G);
        fprintf(fs, "%.17g,%.17g\n", n, G * 1e-190);
    }
    fclose(fb);
    fclose(fs);
    const char *cmds[] = {"psd %s", "rms --profile %s --speeds 50:50:1", "map --profile %s --speeds 50:50:1",
                          "rms --psd %s --speeds 50:50:1", "map --psd %s --speeds 50:50:1"};
    for (int i = 0; i < 5; i++) {
        char fmt[200], cmd[400], *out, *err;
        snprintf(fmt, sizeof fmt, "%s", cmds[i]);
        snprintf(cmd, sizeof cmd, fmt, i < 3 ? prof : tab);
        assert_int_equal(tu_run(cmd, &out, &err), 2);
        assert_string_equal(out, "");
        assert_non_null(strstr(err, "below 1e-200 where double precision underflows"));
        if (i >= 3) {
            char where[200];
            snprintf(where, sizeof where, "%s:3: the PSD peaks at 2e-250", tab);
            assert_non_null(strstr(err, where));
        }
        assert_true(strchr(err, '\n') == err + strlen(err) - 1);
        free(out);
        free(err);
    }
    for (int m = 0; m < 2; m++) {
        char cmd[400], *ob, *os;
        snprintf(cmd, sizeof cmd, "%s --psd %s --speeds 50:50:1", m ? "map" : "rms", big);
        assert_int_equal(tu_run(cmd, &ob, NULL), 0);
        snprintf(cmd, sizeof cmd, "%s --psd %s --speeds 50:50:1", m ? "map" : "rms", small);
        assert_int_equal(tu_run(cmd, &os, NULL), 0);
        double vb = tu_csv_field(ob, 0, 1), vs = tu_csv_field(os, 0, 1);
        assert_true(vb > 0 && isfinite(vb));
        assert_true(fabs(vs / (vb * 1e-95) - 1.0) <= 1e-12);
        free(ob);
        free(os);
    }
    unlink(prof);
    unlink(tab);
    unlink(big);
    unlink(small);
}

/* The soak's seed 1, case 1769: a profile of 4e-211 mm, whose squares
 * underflow to a PSD of exactly 0, with b = 1e300, whose response
 * overflows: 0 × ∞ is NaN.  rms refused (its integrand not finite) while
 * map printed nan with exit 0; now both refuse, one line, exit 2. */
static void map_nan_refused(void **state)
{
    (void)state;
    char prof[] = "/tmp/skytrain-edges-nan-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(prof, 4), "w");
    fputs("x_m,crosslevel_mm\n", f);
    for (int k = 0; k < 2048; k++) fprintf(f, "%g,%.6e\n", 0.5 * k, 4e-211 * sin(0.05 * k) + 1e-211 * cos(0.9 * k));
    fclose(f);
    for (int m = 0; m < 2; m++) {
        char cmd[300], *out, *err;
        snprintf(cmd, sizeof cmd, "%s --profile %s --speeds 50 --b 1e300", m ? "map" : "rms", prof);
        assert_int_equal(tu_run(cmd, &out, &err), 2);
        assert_string_equal(out, "");
        assert_non_null(strstr(err, "leaves the range of a double"));
        assert_true(strchr(err, '\n') == err + strlen(err) - 1);
        free(out);
        free(err);
    }
    unlink(prof);
}

/* The soak's seed 8, case 1373: undamped, the resonance inside a band of
 * 600 decades.  rms printed the defined inf; map could not build a
 * quadrature grid for it (more than 100000 panels, exit 1).  A speed whose
 * every point is such a resonance needs no grid: map prints inf too. */
static void map_undamped_wide_band(void **state)
{
    (void)state;
    const char *rest = "--spectrum iso8608-a --band 1e-300:1e300 --speeds 5.18959 --lc 4.5293 --damping 0 "
                       "--gravity 25.7843";
    for (int m = 0; m < 2; m++) {
        char cmd[300], *out;
        snprintf(cmd, sizeof cmd, "%s %s", m ? "map" : "rms", rest);
        assert_int_equal(tu_run(cmd, &out, NULL), 0);
        for (int k = 1; k <= 3; k++) assert_true(isinf(tu_csv_field(out, 0, k)));   /* map: 3 outputs */
        free(out);
    }
}

/* The soak's seed 2, case 2363: g = 1e308 with D = 2.52, where
 * c1² = (2 D ω0)² overflows: at speed 0 map printed nan (inf × ω² = 0) and
 * at 10 km/h too, where rms printed numbers. */
static void map_damping_squares(void **state)
{
    (void)state;
    /* rms at g = 1e308 refuses (rms_phi, 3.2e-156 rad at 10 km/h, is below
     * SKY_RMS_TINY); map gives acc, acc_wd, wz and rms_y, which equal rms at
     * g = 1e300 (no overflow there; the same rigid limit to ~1e-150) to 1e-9,
     * at speed 0 (the static answer) and 10 km/h, b swept. */
    const char *rest = "--spectrum ore-low-crosslevel --lc 2.71768 --damping 2.52008";
    char cmd[400], *m;
    snprintf(cmd, sizeof cmd, "map --speeds 0,10 --vary b=0.05:0.1:3 %s --gravity 1e308 --threads 1 --outputs "
             "rms_acc,rms_acc_wd,wz,rms_y", rest);
    assert_int_equal(tu_run(cmd, &m, NULL), 0);
    for (int r = 0; r < 6; r++) {
        char *ref;
        snprintf(cmd, sizeof cmd, "rms --speeds %g --b %.17g %s --gravity 1e300", tu_csv_field(m, r, 0),
                 tu_csv_field(m, r, 1), rest);
        assert_int_equal(tu_run(cmd, &ref, NULL), 0);
        const int rcol[4] = {1, 4, 5, 3};   /* rms: acc, acc_wd, wz, y */
        for (int k = 0; k < 4; k++) {
            double a = tu_csv_field(m, r, k + 2), b = tu_csv_field(ref, 0, rcol[k]);
            assert_true(isfinite(a));
            assert_close(a, b, 1e-9, 0);
        }
        free(ref);
    }
    free(m);
    char *out, *err;
    snprintf(cmd, sizeof cmd, "rms --speeds 10 --b 0.05 %s --gravity 1e308", rest);
    assert_int_equal(tu_run(cmd, &out, &err), 2);
    assert_non_null(strstr(err, "rms_phi = "));
    free(out);
    free(err);
}

/* The soak's seed 5, case 2297: speed 0 over a band of 200 decades.  map's
 * grid held the axle/bogie filter's period over the whole band and marked
 * every G-jump test as a kink, however small the panel's share (exit 1,
 * more than 100000 panels); rms integrates it.  Now map equals rms to
 * 1e-9. */
static void map_static_wide_band(void **state)
{
    (void)state;
    const char *rest = "--spectrum iso8608-h --band 1e-100:1e100 --speeds 0 --periodic --weighting wd --lc 0.984365 "
                       "--b 0.0283519 --damping 1.04259 --gravity 10.6113";
    char cmd[400], *m, *r;
    snprintf(cmd, sizeof cmd, "map %s --outputs rms_y", rest);
    assert_int_equal(tu_run(cmd, &m, NULL), 0);
    snprintf(cmd, sizeof cmd, "rms %s", rest);
    assert_int_equal(tu_run(cmd, &r, NULL), 0);
    assert_true(tu_csv_field(r, 0, 3) > 0);
    assert_close(tu_csv_field(m, 0, 1), tu_csv_field(r, 0, 3), 1e-9, 0);
    free(m);
    free(r);
}

/* The soak's seed 9, case 617: a profile sampled every 0.13 mm at 2 km/h,
 * J_C = 13.6 kg m², Wk: the acceleration integrand is large over thousands
 * of the axle/bogie filter's periods, and map's grid needed more than
 * 100000 panels (exit 1) where rms integrates.  Such a speed's points are
 * now integrated as rms does: map equals rms (to 1e-9, as tests/test_map.c
 * allows), for every output, at that speed and beside others. */
static void map_grid_fallback(void **state)
{
    (void)state;
    char prof[] = "/tmp/skytrain-edges-fine-XXXXXX.csv";
    FILE *f = fdopen(mkstemps(prof, 4), "w");
    fputs("x_m,left_mm,right_mm\n", f);
    unsigned long long r = 617;
    for (int k = 0; k < 3735; k++) {
        double u[2];
        for (int j = 0; j < 2; j++) {
            r = r * 6364136223846793005ULL + 1442695040888963407ULL;
            u[j] = (double)(r >> 11) / 9007199254740992.0;
        }
        fprintf(f, "%.10g,%.12g,%.12g\n", 0.0001299733179 * k, 0.3 + 0.2 * u[0] + 0.1 * sin(0.01 * k),
                0.9 + 0.2 * u[1] + 0.1 * cos(0.013 * k));
    }
    fclose(f);
    const char *rest = "--weighting wk --inertia 13.5682 --amplitude 5.68908e-05 --gravity 13.5826";
    char cmd[600], *m;
    snprintf(cmd, sizeof cmd, "map --profile %s --speeds 1,2.0763 --vary b=0.3,0.6 %s --threads 1 "
             "--outputs rms_acc,rms_phi,rms_y,rms_acc_wd,wz,rms_acc_w", prof, rest);
    assert_int_equal(tu_run(cmd, &m, NULL), 0);
    for (int row = 0; row < 4; row++) {
        char *ref;
        snprintf(cmd, sizeof cmd, "rms --profile %s --speeds %.17g --b %.17g %s", prof, tu_csv_field(m, row, 0),
                 tu_csv_field(m, row, 1), rest);
        assert_int_equal(tu_run(cmd, &ref, NULL), 0);
        for (int k = 1; k <= 6; k++) {
            double a = tu_csv_field(m, row, k + 1), b = tu_csv_field(ref, 0, k);
            assert_true(isfinite(a) && a > 0);
            assert_close(a, b, 1e-9, 0);
        }
        free(ref);
    }
    free(m);
    unlink(prof);
}

/* The soak's seed 1 at 20000 cases: D = 1e300 (case 15011: map nan, rms
 * numbers; now map = rms to 1e-9) and D = 0 with the periodic line and
 * b = 1e300 (case 19523: rms refuses the overflowing integrand, map printed
 * inf; now both refuse, exit 2, one line). */
static void map_soak_seed1(void **state)
{
    (void)state;
    const char *rest = "--spectrum iso8608-a --speeds 1.00881 --periodic --weighting wk --inertia 79864 --b 0.0700856 "
                       "--damping 1e300";
    char cmd[400], *m, *r, *err;
    snprintf(cmd, sizeof cmd, "map %s --outputs rms_acc,rms_phi,rms_y,rms_acc_wd,wz,rms_acc_w", rest);
    assert_int_equal(tu_run(cmd, &m, NULL), 0);
    snprintf(cmd, sizeof cmd, "rms %s", rest);
    assert_int_equal(tu_run(cmd, &r, NULL), 0);
    for (int k = 1; k <= 6; k++) {
        assert_true(isfinite(tu_csv_field(m, 0, k)));
        assert_close(tu_csv_field(m, 0, k), tu_csv_field(r, 0, k), 1e-9, 0);
    }
    free(m);
    free(r);
    for (int c = 0; c < 2; c++) {
        snprintf(cmd, sizeof cmd, "%s --spectrum iso8608-a --band 1.48:2.978 --speeds 221.39 --periodic --lc 0.828079 "
                 "--b 1e300 --damping 0", c ? "map" : "rms");
        assert_int_equal(tu_run(cmd, &m, &err), 2);
        assert_string_equal(m, "");
        assert_non_null(strstr(err, "range of a double"));
        assert_true(strchr(err, '\n') == err + strlen(err) - 1);
        free(m);
        free(err);
    }
}

/* The soak's seed 2, case 1508: a map figure with no finite point (D = 0,
 * every point inf) fails naming its panel's title, which holds a caption
 * line: the message came out on two lines.  sky_fail keeps every message on
 * one line. */
static void figure_error_one_line(void **state)
{
    (void)state;
    char *out, *err;
    assert_int_equal(tu_run("map --spectrum ore-high-crosslevel --speeds 1.075:3.65:10.79 --bogie-spacing 2.28726 "
                            "--vary inertia=0.2381:5.135:3 --threads 1 --amplitude 0.0345916 --damping 0 "
                            "--plot /tmp/skytrain-edges-oneline.svg", &out, &err), 2);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "no finite point to draw"));
    assert_true(strchr(err, '\n') == err + strlen(err) - 1);
    assert_int_equal(access("/tmp/skytrain-edges-oneline.svg", F_OK), -1);
    free(out);
    free(err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(undamped_resonance_library),
        cmocka_unit_test(undamped_resonance_cli),
        cmocka_unit_test(undamped_removable),
        cmocka_unit_test(near_pole_scaled),
        cmocka_unit_test(overdamped_response),
        cmocka_unit_test(overdamped_modes),
        cmocka_unit_test(overdamped_simulate),
        cmocka_unit_test(overdamped_rms_map),
        cmocka_unit_test(b_zero),
        cmocka_unit_test(inertia_zero),
        cmocka_unit_test(lc_to_zero),
        cmocka_unit_test(speed_zero),
        cmocka_unit_test(rms_resonance),
        cmocka_unit_test(spectra_at_zero),
        cmocka_unit_test(rms_band_beyond_double),
        cmocka_unit_test(derive_extremes),
        cmocka_unit_test(xspec_underflow),
        cmocka_unit_test(figure_fails_no_table),
        cmocka_unit_test(map_light_damping_and_dbl_max),
        cmocka_unit_test(simtrack_huge_profile),
        cmocka_unit_test(wz_large),
        cmocka_unit_test(response_y_tiny_b),
        cmocka_unit_test(simulate_tiny_b),
        cmocka_unit_test(map_extreme_squares),
        cmocka_unit_test(variance_beyond_double),
        cmocka_unit_test(tiny_data_refused),
        cmocka_unit_test(map_nan_refused),
        cmocka_unit_test(map_undamped_wide_band),
        cmocka_unit_test(map_damping_squares),
        cmocka_unit_test(map_static_wide_band),
        cmocka_unit_test(map_grid_fallback),
        cmocka_unit_test(map_soak_seed1),
        cmocka_unit_test(figure_error_one_line),
        cmocka_unit_test(atomic_remove_all),
        cmocka_unit_test(no_temporary_files),
        cmocka_unit_test(eq10_tiny_b),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

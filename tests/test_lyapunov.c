/* Exact whole-axis variances by a Lyapunov solve (lyapunov.h): the solver
 * against a closed form and its residual, the shaping filters against the
 * spectra they shape, the cabin's variances against the adaptive quadrature
 * (sky_rms_eval) over a band wide enough that the band's effect is below the
 * tolerance, and rms --method lyapunov with its refusals. */
#include "testutil.h"

/* A first-order filter ξ' = −β ξ + w into a first-order system x' = −α x + ξ:
 * from A P + P Aᵀ + B Bᵀ = 0, P_ξξ = 1/(2β), P_xξ = P_ξξ/(α + β),
 * P_xx = P_xξ/α = 1/(2αβ(α + β)) (MATLAB covar's textbook case).  SB03MD is
 * backward stable and these A are well conditioned: 1e-13 relative. */
static void closed_form_first_order(void **state)
{
    (void)state;
    const double ab[][2] = {{1, 1}, {0.3, 7}, {50, 0.02}, {2.5, 2.5e3}};
    for (size_t k = 0; k < sizeof ab / sizeof ab[0]; k++) {
        double al = ab[k][0], be = ab[k][1];
        /* states [x, ξ] */
        double A[4] = {-al, 0, 1, -be}, Q[4] = {0, 0, 0, 1}, P[4];
        sky_error e;
        if (sky_lyapunov_solve(2, A, Q, P, &e)) fail_msg("%s", e.msg);
        double pxx = 1.0 / (2 * al * be * (al + be)), pxz = 1.0 / (2 * be * (al + be)), pzz = 1.0 / (2 * be);
        assert_close(P[0], pxx, 1e-13, 0);
        assert_close(P[1], pxz, 1e-13, 0);
        assert_close(P[2], pxz, 1e-13, 0);
        assert_close(P[3], pzz, 1e-13, 0);
    }
}

/* A random stable 12×12 A and Q = B Bᵀ: the residual ‖A X + X Aᵀ + Q‖₁ is a
 * few ε ‖A‖₁ ‖X‖₁ (Bartels–Stewart is backward stable): bound 1e3 ε. */
static void residual_random(void **state)
{
    (void)state;
    enum { N = 12 };
    double A[N * N], Bm[N * 3], Q[N * N], X[N * N];
    unsigned s = 12345;
    for (int i = 0; i < N * N; i++) { s = s * 1103515245u + 12345u; A[i] = ((s >> 8) % 2001) / 1000.0 - 1.0; }
    for (int i = 0; i < N; i++) A[i + i * N] -= 6.0;   /* Gershgorin: every eigenvalue left of −6 + 12 */
    for (int i = 0; i < N; i++) A[i + i * N] -= 7.0;
    for (int i = 0; i < N * 3; i++) { s = s * 1103515245u + 12345u; Bm[i] = ((s >> 8) % 2001) / 1000.0 - 1.0; }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double sum = 0;
            for (int k = 0; k < 3; k++) sum += Bm[i + k * N] * Bm[j + k * N];
            Q[i + j * N] = sum;
        }
    sky_error e;
    if (sky_lyapunov_solve(N, A, Q, X, &e)) fail_msg("%s", e.msg);
    double rmax = 0, an = 0, xn = 0;
    for (int j = 0; j < N; j++) {
        double ca = 0, cx = 0, cr = 0;
        for (int i = 0; i < N; i++) {
            double r = Q[i + j * N];
            for (int k = 0; k < N; k++) r += A[i + k * N] * X[k + j * N] + X[i + k * N] * A[j + k * N];
            ca += fabs(A[i + j * N]);
            cx += fabs(X[i + j * N]);
            cr += fabs(r);
        }
        an = fmax(an, ca);
        xn = fmax(xn, cx);
        rmax = fmax(rmax, cr);
    }
    if (!(rmax <= 1e3 * EPS * an * xn)) fail_msg("residual %.3g > 1e3 eps |A| |X| = %.3g", rmax, 1e3 * EPS * an * xn);
    /* symmetric, and positive on the diagonal (a covariance) */
    for (int i = 0; i < N; i++) {
        assert_true(X[i + i * N] > 0);
        for (int j = 0; j < N; j++) assert_close(X[i + j * N], X[j + i * N], 1e-12, 1e-15 * xn);
    }
}

static void solve_errors(void **state)
{
    (void)state;
    sky_error e;
    double A[4] = {0.1, 0, 1, -1}, Q[4] = {1, 0, 0, 1}, X[4];   /* eigenvalue +0.1 */
    assert_int_equal(sky_lyapunov_solve(2, A, Q, X, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "left half-plane"));
    double An[4] = {-1, 0, NAN, -1};
    assert_int_equal(sky_lyapunov_solve(2, An, Q, X, &e), SKY_EINVAL);
    assert_int_equal(sky_lyapunov_solve(0, A, Q, X, &e), SKY_EINVAL);
}

/* |Cf_j (jωI − Af)⁻¹ Bf + Df_j|² = ω^(2j) gain G(ω/(2πv))/(2v) for the rows
 * Δz, Δz', Δz'' (Δz', Δz'' for FRA, whose Δz is not stationary), at 25 frequencies 1e-3 to 1e3 rad/s and three speeds (the
 * 2×2/3×3 complex solve in closed arithmetic; 1e-11 relative, the companion
 * form's rounding at the far ends, relative to the terms summed). */
static void shaping_matches_spectrum(void **state)
{
    (void)state;
    const char *names[] = {"ore-low-crosslevel", "ore-high-crosslevel", "ore-low-vertical", "ore-high-vertical",
                           "fra-1-vertical", "fra-6-vertical"};
    const double speeds[] = {2.0, 13.9, 50.0};
    for (int k = 0; k < 6; k++) {
        sky_spectrum *s = tu_spectrum(names[k]);
        sky_track_input in;
        assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
        for (int iv = 0; iv < 3; iv++) {
            double v = speeds[iv], Af[9], Bf[3], Cf[9], Df[3];
            size_t n;
            int dz_ok;
            sky_error e;
            if (sky_lyapunov_shaping(s, in.gain, v, &n, Af, Bf, Cf, Df, &dz_ok, &e)) fail_msg("%s", e.msg);
            int fra = strncmp(names[k], "fra", 3) == 0;
            assert_int_equal(dz_ok, !fra);   /* FRA: Δz not stationary, Δz' is */
            assert_true(n == (fra ? 1u : strstr(names[k], "crosslevel") ? 3u : 2u));
            for (int i = 0; i < 25; i++) {
                double w = 1e-3 * pow(10.0, i / 4.0);
                /* x = (jωI − Af)⁻¹ Bf by Gaussian elimination (n <= 3) */
                double complex M[3][4];
                for (size_t r = 0; r < n; r++) {
                    for (size_t c = 0; c < n; c++) M[r][c] = (r == c ? I * w : 0) - Af[r + c * n];
                    M[r][n] = Bf[r];
                }
                for (size_t c = 0; c < n; c++)
                    for (size_t r = c + 1; r < n; r++) {
                        double complex f = M[r][c] / M[c][c];
                        for (size_t q = c; q <= n; q++) M[r][q] -= f * M[c][q];
                    }
                double complex x[3];
                for (size_t r = n; r-- > 0;) {
                    double complex sum = M[r][n];
                    for (size_t q = r + 1; q < n; q++) sum -= M[r][q] * x[q];
                    x[r] = sum / M[r][r];
                }
                double S = in.gain * sky_spectrum_eval(s, w / (2 * M_PI * v)) / (2 * v);
                for (int j = fra; j < 3; j++) {
                    double complex F = Df[j];
                    double mag = fabs(Df[j]);
                    for (size_t q = 0; q < n; q++) {
                        F += Cf[j + 3 * q] * x[q];
                        mag += fabs(Cf[j + 3 * q]) * cabs(x[q]);
                    }
                    /* the row Δz'' = K (w − Σ d ξ) cancels at low ω: its rounding is
                     * relative to the terms' magnitudes, not to the sum */
                    double got = creal(F * conj(F)), want = pow(w, 2 * j) * S;
                    if (!(fabs(got - want) <= 1e-11 * fmax(want, mag * mag)))
                        fail_msg("%s v=%g w=%g row %d: |F|^2 = %.15g, S = %.15g", names[k], v, w, j, got, want);
                }
            }
        }
        sky_spectrum_destroy(s);
    }
}

/* The exact whole-axis RMS against sky_rms_eval's quadrature (1e-12) over
 * n = 1e-12 to 500 cycles/m.  What that band leaves out, relative to the
 * variance: above 500, G ~ Ω^-4 while |H_phi|, |H_y| tend to constants, so
 * ≈ (n_c/500)³ with n_c = Ω_c/2π = 0.131 cycle/m: 2e-11; below 1e-12, the
 * integrand tends to its n = 0 value (b² G(0)/(2a)², vertical) or to zero
 * (cross-level, G ~ n²), a fraction ≈ 1e-12/n_r = 3e-10 at most
 * (n_r = Ω_r/2π = 3.3e-3 cycle/m).  Both are below the 1e-8 asked of the
 * RMS (a variance fraction f changes the RMS by f/2).  FRA (G ~ Ω^-4 above
 * Ω_c too; ~ 1/Ω² below): phi only, whose |H_ϕβ|² ~ ω² makes the integrand
 * tend to a constant at n = 0, so the band leaves out 1e-12/n_c = 8e-12;
 * y_c's whole-axis variance is infinite. */
static void cabin_against_quadrature(void **state)
{
    (void)state;
    const char *names[] = {"ore-low-crosslevel", "ore-high-crosslevel", "ore-low-vertical", "ore-high-vertical",
                           "fra-1-vertical", "fra-6-vertical"};
    const double speeds[] = {10, 50, 120}, damping[] = {0.05, 0.2, 1.0}, spacing[][2] = {{2, 6}, {0, 0}, {3, 0}};
    double worst = 0;
    for (int k = 0; k < 6; k++) {
        sky_spectrum *s = tu_spectrum(names[k]);
        int fra = strncmp(names[k], "fra", 3) == 0;
        for (int iv = 0; iv < 3; iv++)
            for (int id = 0; id < 3; id++)
                for (int is = 0; is < 3; is++) {
                    sky_track_input in;
                    assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
                    in.axle_spacing = spacing[is][0];
                    in.bogie_spacing = spacing[is][1];
                    sky_params p = sky_params_default();
                    p.speed = speeds[iv] / 3.6;
                    p.damping = damping[id];
                    sky_lyapunov_rms L;
                    sky_error e;
                    if (sky_lyapunov_cabin_rms(&p, &in, &L, &e)) fail_msg("%s", e.msg);
                    in.nmin = 1e-12;
                    in.nmax = 500;
                    sky_rms Q;
                    if (sky_rms_eval(&p, &in, &Q, &e)) fail_msg("%s", e.msg);
                    const double got[2] = {L.phi, L.yc}, want[2] = {Q.phi, Q.yc};
                    if (fra) assert_true(isinf(L.yc));   /* y_c needs β itself: G ~ 1/n² at 0 */
                    for (int c = 0; c < 2 - fra; c++) {
                        double rel = fabs(got[c] - want[c]) / want[c];
                        worst = fmax(worst, rel);
                        if (!(rel < 1e-8))
                            fail_msg("%s v=%g D=%g La=%g Lb=%g %s: lyapunov %.15g, quadrature %.15g (rel %.2g)",
                                     names[k], speeds[iv], damping[id], spacing[is][0], spacing[is][1],
                                     c ? "yc" : "phi", got[c], want[c], rel);
                    }
                    /* the β'' PSD is flat at high n: the acceleration's whole-axis variance diverges */
                    assert_true(isinf(L.acc));
                }
        sky_spectrum_destroy(s);
    }
    print_message("lyapunov vs quadrature: worst relative difference %.3g\n", worst);
}

static void cabin_errors(void **state)
{
    (void)state;
    sky_error e;
    sky_params p = sky_params_default();
    sky_lyapunov_rms L;
    const char *bad[] = {"iso8608-a", "sncf-good"};
    const char *why[] = {"not rational", "not rational"};
    for (int k = 0; k < 2; k++) {
        sky_spectrum *s = tu_spectrum(bad[k]);
        sky_track_input in;
        assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
        assert_int_equal(sky_lyapunov_cabin_rms(&p, &in, &L, &e), SKY_EINVAL);
        if (!strstr(e.msg, why[k])) fail_msg("%s: %s", bad[k], e.msg);
        sky_spectrum_destroy(s);
    }
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    sky_track_input in;
    assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
    in.periodic = SKY_PERIODIC_ADD;
    assert_int_equal(sky_lyapunov_cabin_rms(&p, &in, &L, &e), SKY_EINVAL);
    in.periodic = SKY_PERIODIC_NONE;
    p.damping = 0;
    assert_int_equal(sky_lyapunov_cabin_rms(&p, &in, &L, &e), SKY_EDOMAIN);
    p = sky_params_default();
    p.speed = 0;
    assert_int_equal(sky_lyapunov_cabin_rms(&p, &in, &L, &e), SKY_EDOMAIN);
    sky_spectrum_destroy(s);
}

/* rms --method lyapunov prints the library's values (%.12g: 1e-11) and
 * refuses what does not qualify with exit 2. */
static void cli_method(void **state)
{
    (void)state;
    char *out = tu_run_ok("rms --spectrum ore-high-crosslevel --speeds 30,80 --method lyapunov --damping 0.1");
    assert_non_null(strstr(out, "speed_kmh,rms_phi,rms_y\n"));
    sky_spectrum *s = tu_spectrum("ore-high-crosslevel");
    sky_track_input in;
    assert_int_equal(sky_track_input_init(&in, s, NULL), SKY_OK);
    for (int r = 0; r < 2; r++) {
        sky_params p = sky_params_default();
        p.damping = 0.1;
        p.speed = (r ? 80 : 30) / 3.6;
        sky_lyapunov_rms L;
        assert_int_equal(sky_lyapunov_cabin_rms(&p, &in, &L, NULL), SKY_OK);
        assert_close(tu_csv_field(out, r, 1), L.phi, 1e-11, 0);
        assert_close(tu_csv_field(out, r, 2), L.yc, 1e-11, 0);
    }
    sky_spectrum_destroy(s);
    free(out);
    tu_run_fails("rms --spectrum iso8608-a --method lyapunov", 2, "the ORE and FRA vertical and crosslevel spectra qualify");
    tu_run_fails("rms --spectrum sncf-poor --method lyapunov", 2, "not rational");
    out = tu_run_ok("rms --spectrum fra-3-vertical --speeds 40 --method lyapunov");
    assert_true(tu_csv_field(out, 0, 1) > 0 && isinf(tu_csv_field(out, 0, 2)));
    free(out);
    tu_run_fails("rms --spectrum ore-low-crosslevel --band 1:50 --method lyapunov", 2, "not with --band");
    tu_run_fails("rms --spectrum ore-low-crosslevel --periodic --method lyapunov", 2, "not with --periodic");
    tu_run_fails("rms --spectrum ore-low-crosslevel --method simpson", 2, "quadrature or lyapunov");
    tu_run_fails("rms --spectrum ore-low-crosslevel --method lyapunov --speeds 0:10:5", 2, "needs a speed > 0");
    tu_run_fails("rms --spectrum ore-low-crosslevel --method lyapunov --damping 0 --speeds 10", 2, "needs damping > 0");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(closed_form_first_order), cmocka_unit_test(residual_random),
        cmocka_unit_test(solve_errors),            cmocka_unit_test(shaping_matches_spectrum),
        cmocka_unit_test(cabin_against_quadrature), cmocka_unit_test(cabin_errors),
        cmocka_unit_test(cli_method),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

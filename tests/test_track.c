/* Random track synthesis and the cabin driven by a profile in time. */
#include "testutil.h"


/* ∫ G over [a, b] by composite Simpson on a log grid: an independent check of
 * the synthesis' cell integrals (10^5 panels: error << 1e-9 relative). */
static double simpson_log(const sky_spectrum *s, double a, double b)
{
    const size_t K = 100000;
    double la = log(a), h = (log(b) - la) / (double)K, sum = 0;
    for (size_t k = 0; k <= K; k++) {
        double u = la + (double)k * h, n = exp(u), f = sky_spectrum_eval(s, n) * n;
        sum += f * ((k == 0 || k == K) ? 1 : (k % 2 ? 4 : 2));
    }
    return sum * h / 3;
}

static void variance_is_band_integral(void **state)
{
    (void)state;
    const char *names[] = {"ore-low-vertical", "ore-high-crosslevel", "iso8608-d", "fra-4-vertical"};
    for (int i = 0; i < 4; i++) {
        sky_spectrum *s = tu_spectrum(names[i]);
        double nmin, nmax;
        sky_spectrum_band(s, &nmin, &nmax);
        const size_t N = 1 << 16;
        const double dx = 0.1;
        double *x = malloc(2 * N * sizeof *x), var;
        assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, dx, 42, 2, x, NULL), SKY_OK);
        assert_int_equal(sky_track_variance(s, 1.0, nmin, nmax, N, dx, &var, NULL), SKY_OK);
        /* the grid resolves Δn/2 … (N/2 − 1/2)Δn; the band lies inside for these */
        double dn = 1.0 / ((double)N * dx);
        double lo = fmax(nmin, dn / 2), hi = fmin(nmax, ((double)(N / 2) - 0.5) * dn);
        assert_close(var, simpson_log(s, lo, hi), 1e-9, 0);
        for (int c = 0; c < 2; c++) {
            /* discrete Parseval: mean square over the record = Σ a_k²/2, to FFT rounding
             * (log2 N · ε relative); the mean is zero (no DC term) */
            double m = 0, ms = 0;
            for (size_t k = 0; k < N; k++) { m += x[c * N + k]; ms += x[c * N + k] * x[c * N + k]; }
            assert_close(ms / (double)N, var, 64 * 16 * EPS, 0);
            assert_close(m / (double)N, 0.0, 0, 64 * 16 * EPS * sqrt(var));
        }
        /* the two columns are independent draws */
        assert_true(x[10] != x[N + 10]);
        free(x);
        sky_spectrum_destroy(s);
    }
}

static void same_seed_same_profile(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    double nmin, nmax;
    sky_spectrum_band(s, &nmin, &nmax);
    const size_t N = 4096;
    double *a = malloc(N * sizeof *a), *b = malloc(N * sizeof *b), *c = malloc(N * sizeof *c);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, 0.05, 7, 1, a, NULL), SKY_OK);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, 0.05, 7, 1, b, NULL), SKY_OK);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, 0.05, 8, 1, c, NULL), SKY_OK);
    assert_memory_equal(a, b, N * sizeof *a);
    assert_true(memcmp(a, c, N * sizeof *a) != 0);
    sky_error e;
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, 4095, 0.05, 7, 1, a, &e), SKY_EINVAL);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, 0.0, 7, 1, a, &e), SKY_EINVAL);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmax, nmin, N, 0.05, 7, 1, a, &e), SKY_EINVAL);
    free(a); free(b); free(c);
    sky_spectrum_destroy(s);
}

/* The Welch PSD of a synthesised profile follows the target.  Statistical bound:
 * a Hann-windowed periodogram of random-phase harmonics has relative standard
 * deviation ≈ 1 per bin; Welch with K half-overlapping segments reduces that to
 * ≈ 1/√(0.53 K) (overlap correlation for Hann, Welch 1967), and averaging M adjacent
 * bins to ≈ 1/√(0.53 K M).  We require every block of M bins within 5 such
 * standard errors (fixed seed). */
static void welch_of_synthesis(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-high-vertical");
    double nmin, nmax;
    sky_spectrum_band(s, &nmin, &nmax);
    const size_t N = 1 << 20, nper = 2048;
    const double dx = 0.1;
    double *x = malloc(N * sizeof *x);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, dx, 2026, 1, x, NULL), SKY_OK);
    sky_welch_config cfg = sky_welch_default();
    cfg.nperseg = nper;
    cfg.noverlap = nper / 2;
    cfg.fs = 1 / dx;
    size_t nf = nper / 2 + 1;
    double *psd = malloc(nf * sizeof *psd);
    assert_int_equal(sky_welch_estimate(&cfg, x, N, psd, NULL), SKY_OK);
    double K = (double)(2 * N / nper - 1);
    const size_t M = 16;
    double df = cfg.fs / (double)nper, bound = 5 / sqrt(0.53 * K * (double)M);
    int blocks = 0;
    /* bins well inside the band (leakage from outside it is negligible there) */
    for (size_t k0 = 8; k0 + M < nf; k0 += M) {
        double n0 = (double)k0 * df, n1 = (double)(k0 + M - 1) * df;
        if (n0 < 4 * nmin || n1 > nmax / 1.5) continue;
        double est = 0, tgt = 0;
        for (size_t k = k0; k < k0 + M; k++) { est += psd[k]; tgt += sky_spectrum_eval(s, (double)k * df); }
        if (!(fabs(est / tgt - 1) < bound))
            fail_msg("bins %zu..%zu (n %.3g..%.3g): Welch/target = %.4f, bound ±%.3f", k0, k0 + M - 1, n0,
                     n1, est / tgt, bound);
        blocks++;
    }
    assert_true(blocks > 10);
    free(x);
    free(psd);
    sky_spectrum_destroy(s);
}

/* Time-domain RMS of a long random run (sky_track_simulate) against the
 * frequency-domain RMS of the spectrum (3 %: one 26 km realisation of a
 * random profile; the statistical scatter of its RMS, not the simulation,
 * sets the bound — tests/test_simtrack.c checks the simulation to 0.14 %). */
static void time_vs_frequency_domain(void **state)
{
    (void)state;
    sky_spectrum *s = tu_spectrum("ore-low-crosslevel");
    double nmin, nmax;
    sky_spectrum_band(s, &nmin, &nmax);
    const size_t N = 1 << 19;   /* 26 km at 0.05 m */
    const double dx = 0.05;
    sky_profile prof = {0};
    prof.n = N;
    prof.ncols = 1;
    prof.x0 = 0;
    prof.dx = dx;
    char *names[1] = {"crosslevel"};
    prof.names = names;
    prof.data = malloc(N * sizeof *prof.data);
    assert_int_equal(sky_track_synthesize(s, 1.0, nmin, nmax, N, dx, 99, 1, prof.data, NULL), SKY_OK);
    const double speeds[] = {20, 50, 80};
    int wd_checked = 0;
    for (int i = 0; i < 3; i++) {
        sky_params p = sky_params_default();
        p.speed = speeds[i] / 3.6;
        /* the band-limited simulation at max(200 Hz, 4 v/(2dx)) */
        sky_track_run run;
        sky_error e;
        if (sky_track_simulate(&p, &prof, 2, 6, sky_wfilter_min_rate(SKY_W_D), &run, &e)) fail_msg("%s", e.msg);
        assert_close(run.x_first, 4.0, 0, p.speed * run.dt);
        size_t m = run.rows;
        double s2[3] = {0, 0, 0};
        size_t from = m / 10;
        for (size_t k = from; k < m; k++) {
            s2[0] += run.acc[k] * run.acc[k];
            s2[1] += run.phi[k] * run.phi[k];
            s2[2] += run.yc[k] * run.yc[k];
        }
        double cnt = (double)(m - from);
        sky_track_input in;
        sky_track_input_init(&in, s, NULL);
        sky_rms r;
        assert_int_equal(sky_rms_eval(&p, &in, &r, NULL), SKY_OK);
        double t_acc = sqrt(s2[0] / cnt), t_phi = sqrt(s2[1] / cnt), t_yc = sqrt(s2[2] / cnt);
        print_message("v = %g km/h (fs %.5g Hz): rms_acc time %.5g / freq %.5g, phi %.5g / %.5g, y_c %.5g / %.5g\n",
                      speeds[i], run.fs, t_acc, r.acc, t_phi, r.phi, t_yc, r.yc);
        assert_close(t_acc, r.acc, 0.03, 0);
        assert_close(t_phi, r.phi, 0.03, 0);
        assert_close(t_yc, r.yc, 0.03, 0);
        /* the Wd-weighted RMS: the digital EN 12299 filter on the simulated signal
         * against the analog weighting in the frequency integral (issue 4); the
         * resampled rate reaches the filter's 200 Hz at every speed (issue 10) */
        assert_true(run.fs >= sky_wfilter_min_rate(SKY_W_D));
        wd_checked++;
        sky_comfort_axis_result cr;
        if (sky_comfort_signal(SKY_W_D, run.fs, run.acc + from, m - from, NULL, &cr, &e))
            fail_msg("%s", e.msg);
        print_message("v = %g km/h: Wd-weighted rms time %.5g / freq %.5g\n", speeds[i], cr.rms, r.acc_wd);
        assert_close(cr.rms, r.acc_wd, 0.03, 0);
        sky_track_run_free(&run);
    }
    assert_int_equal(wd_checked, 3);
    free(prof.data);
    sky_spectrum_destroy(s);
}

/* A pure harmonic profile at the paper's wavelength reproduces the harmonic response. */
static void harmonic_profile(void **state)
{
    (void)state;
    const size_t N = 200000;
    const double dx = 0.01, A = 0.001;
    sky_profile prof = {0};
    prof.n = N;
    prof.ncols = 2;
    prof.dx = dx;
    char *names[2] = {"left", "right"};
    prof.names = names;
    prof.data = malloc(2 * N * sizeof *prof.data);
    for (size_t k = 0; k < N; k++) {
        double x = (double)k * dx;
        prof.data[k] = A * cos(2 * M_PI * x / 2.0);     /* z_L = +A cos, z_R = −A cos (eq. 1) */
        prof.data[N + k] = -A * cos(2 * M_PI * x / 2.0);
    }
    sky_params p = sky_params_default();
    double *beta, x0;
    size_t nb;
    assert_int_equal(sky_track_beta(&prof, p.a, 2, 6, &beta, &nb, &x0, NULL), SKY_OK);
    /* axle averaging at the critical wavelength changes nothing: β = (A/a) cos */
    for (size_t k = 0; k < nb; k += 997)
        assert_close(beta[k], A / p.a * cos(2 * M_PI * (x0 + (double)k * dx) / 2.0), 0, 1e-12);
    size_t m = nb - 4;
    double *acc = malloc(m * sizeof *acc);
    assert_int_equal(sky_sim_track(&p, beta, nb, dx / p.speed, NULL, acc, NULL, NULL), SKY_OK);
    sky_derived d;
    sky_derive(&p, &d, NULL);
    /* steady amplitude after the transient (≈ 140 s run, transient e^{-Dω0 t} ≈ 1e-22):
     * β' and β'' are exact (FFT of the periodic harmonic), the sampled maximum
     * undershoots the true peak by at most 1 − cos(ΩΔt/2) ≈ (ΩΔt)²/8 ≈ 1.2e-4, and the
     * first-order hold of the states costs (ΩΔt)²/12 of the small state-dependent part
     * of a_CG (2Dω0 l_c c β beside b r Ω² β: 1.6e-3), ≈ 1.3e-7 */
    double Wdt = d.Omega * dx / p.speed;
    assert_close(sky_max_abs(acc, m - m / 10, m), sky_acc_damped(&d), Wdt * Wdt / 8 + 2e-7, 0);
    free(beta); free(acc); free(prof.data);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(variance_is_band_integral), cmocka_unit_test(same_seed_same_profile),
        cmocka_unit_test(welch_of_synthesis),        cmocka_unit_test(time_vs_frequency_domain),
        cmocka_unit_test(harmonic_profile),
    };
    return cmocka_run_group_tests_name("track", tests, NULL, NULL);
}

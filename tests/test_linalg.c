/* Eigen-analysis (dgeev), the matrix exponential and exact discretisation. */
#include "testutil.h"

/* Parse "name n A... rest..." into A (column-major); returns pointer past A. */
static char *read_matrix(char *line, char *name, size_t *n, double *A)
{
    int used;
    if (sscanf(line, "%63s %zu%n", name, n, &used) != 2) fail_msg("bad data line");
    char *p = line + used;
    for (size_t k = 0; k < *n * *n; k++) A[k] = strtod(p, &p);
    return p;
}

static double mat_norm1(size_t n, const double *A)
{
    double best = 0;
    for (size_t j = 0; j < n; j++) {
        double s = 0;
        for (size_t i = 0; i < n; i++) s += fabs(A[i + j * n]);
        best = fmax(best, s);
    }
    return best;
}

/* --- eigenvalues against numpy, with eigenpair residuals --------------------- */
static void eig_vs_oracle(void **state)
{
    (void)state;
    tu_table t = tu_load("core_eig.txt");
    for (size_t c = 0; c < t.nlines; c++) {
        char name[64];
        size_t n;
        double A[64];
        char *p = read_matrix(t.line[c], name, &n, A);
        sky_mode m[8];
        double complex V[64];
        assert_int_equal(sky_eig(n, A, n, m, V, NULL), SKY_OK);
        double nrm = mat_norm1(n, A);
        /* a defective double root (critical damping) is only determined to √ε */
        double tol = strstr(name, "D1") && !strstr(name, "D1.5") ? 1e-6 : 64 * n * EPS;
        for (size_t k = 0; k < n; k++) {
            double re = strtod(p, &p), im = strtod(p, &p);
            if (!(cabs(m[k].lambda - CMPLX(re, im)) <= tol * nrm))
                fail_msg("%s eigenvalue %zu: %.17g%+.17gj vs numpy %.17g%+.17gj", name, k,
                         creal(m[k].lambda), cimag(m[k].lambda), re, im);
            /* residual ‖A v − λ v‖ <= c n ε ‖A‖ ‖v‖ (backward stability of QR) */
            double res = 0, vn = 0;
            for (size_t i = 0; i < n; i++) {
                double complex s = -m[k].lambda * V[i + k * n];
                for (size_t j = 0; j < n; j++) s += A[i + j * n] * V[j + k * n];
                res += creal(s * conj(s));
                vn += creal(V[i + k * n] * conj(V[i + k * n]));
            }
            assert_close(sqrt(vn), 1.0, 8 * n * EPS, 0);
            if (!(sqrt(res) <= 64 * n * EPS * nrm))
                fail_msg("%s eigenpair %zu residual %.3g > %.3g", name, k, sqrt(res), 64 * n * EPS * nrm);
            assert_close(m[k].omega_n, cabs(m[k].lambda), 2 * EPS, 0);
            if (m[k].omega_n > 0) assert_close(m[k].zeta, -creal(m[k].lambda) / m[k].omega_n, 2 * EPS, 0);
        }
        for (size_t k = 1; k < n; k++) assert_true(m[k].omega_n >= m[k - 1].omega_n * (1 - 1e-12));
    }
    tu_table_free(&t);
}

/* --- eq. (10) eigenvalues against the closed form ----------------------------- */
static void eq10_closed_form(void **state)
{
    (void)state;
    const double Ds[] = {0.0, 0.05, 0.2, 0.5, 0.9, 1.3};
    const double vs[] = {5, 50, 100};
    for (size_t i = 0; i < 6; i++)
        for (size_t j = 0; j < 3; j++) {
            sky_params p = sky_params_default();
            p.damping = Ds[i];
            p.speed = vs[j] / 3.6;
            sky_derived d;
            assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
            double A[16], C[4], x0[4];
            assert_int_equal(sky_ss_eq10(&p, A, C, x0, NULL), SKY_OK);
            sky_mode m[4];
            assert_int_equal(sky_eig(4, A, 4, m, NULL, NULL), SKY_OK);
            /* cabin pair −Dω0 ± jω0√(1−D²) (real pair −Dω0 ± ω0√(D²−1) if D > 1), track ±jΩ */
            double complex ex[4];
            double D = p.damping, w0 = d.omega0;
            if (D <= 1) {
                ex[0] = CMPLX(-D * w0, w0 * sqrt(1 - D * D));
                ex[1] = conj(ex[0]);
            } else {
                ex[0] = -D * w0 + w0 * sqrt(D * D - 1);
                ex[1] = -D * w0 - w0 * sqrt(D * D - 1);
            }
            ex[2] = CMPLX(0, d.Omega);
            ex[3] = CMPLX(0, -d.Omega);
            double nrm = mat_norm1(4, A);
            for (int e = 0; e < 4; e++) {
                double best = INFINITY;
                for (int k = 0; k < 4; k++) best = fmin(best, cabs(m[k].lambda - ex[e]));
                if (!(best <= 256 * EPS * nrm))
                    fail_msg("D=%g v=%g: eigenvalue %.17g%+.17gj missing (closest %.3g away)", D,
                             vs[j], creal(ex[e]), cimag(ex[e]), best);
            }
            /* the cabin-only matrix has exactly the cabin pair */
            double Ac[4], Bc[6], Cc[6], Dc[9];
            sky_mode mc[2];
            assert_int_equal(sky_ss_cabin(&p, Ac, Bc, Cc, Dc, NULL), SKY_OK);
            assert_int_equal(sky_eig(2, Ac, 2, mc, NULL, NULL), SKY_OK);
            for (int k = 0; k < 2; k++) {
                double best = fmin(cabs(mc[k].lambda - ex[0]), cabs(mc[k].lambda - ex[1]));
                assert_true(best <= 64 * EPS * mat_norm1(2, Ac));
                if (D <= 1) assert_close(mc[k].zeta, D, 64 * EPS, 64 * EPS);
                assert_close(mc[k].omega_n, D <= 1 ? w0 : cabs(mc[k].lambda), 64 * EPS, 0);
            }
            assert_true(x0[2] == d.y0 && x0[0] == 0 && x0[1] == 0 && x0[3] == 0);
        }
}

/* --- high damping: the slow root of λ² + 2Dω0 λ + ω0² (issue 11) --------------
 * dgeev's absolute error ε‖A‖ ≈ 2Dω0 ε swamped the slow root ≈ −ω0/(2D): at
 * D = 1e7 λ1·λ2 was off by 1.1 %, at D = 1e8 the root came out 0.  Vieta's
 * formulas are the reference: λ1 λ2 = ω0² and λ1 + λ2 = −2Dω0, each to a few
 * ε relative (one rounding in the product, the sum's terms of one sign). */
static void high_damping_roots(void **state)
{
    (void)state;
    const double Ds[] = {1.5, 1e3, 1e7, 1e8, 1e12, 1e150};
    for (size_t i = 0; i < sizeof Ds / sizeof Ds[0]; i++) {
        sky_params p = sky_params_default();
        p.damping = Ds[i];
        sky_derived d;
        assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
        double w0sq = d.omega0 * d.omega0, sum = -2.0 * p.damping * d.omega0;
        double Ac[4], Bc[6], Cc[6], Dc[9], A[16], C[4];
        assert_int_equal(sky_ss_cabin(&p, Ac, Bc, Cc, Dc, NULL), SKY_OK);
        assert_int_equal(sky_ss_eq10(&p, A, C, NULL, NULL), SKY_OK);
        sky_mode mc[2], m[4];
        double complex V[16];
        assert_int_equal(sky_eig(2, Ac, 2, mc, NULL, NULL), SKY_OK);
        assert_int_equal(sky_eig(4, A, 4, m, V, NULL), SKY_OK);
        assert_close(creal(mc[0].lambda) * creal(mc[1].lambda), w0sq, 4 * EPS, 0);
        assert_close(creal(mc[0].lambda) + creal(mc[1].lambda), sum, 4 * EPS, 0);
        assert_true(cimag(mc[0].lambda) == 0 && cimag(mc[1].lambda) == 0);
        /* eq. (10): the slow and the fast cabin roots are its first and last mode
         * (|λ| sorted, ω0/(2D) < Ω < 2Dω0 here), the excitation's ±jΩ between */
        if (Ds[i] >= 1e3) {
            assert_close(creal(m[0].lambda) * creal(m[3].lambda), w0sq, 4 * EPS, 0);
            assert_close(creal(m[0].lambda) + creal(m[3].lambda), sum, 4 * EPS, 0);
            assert_close(cimag(m[1].lambda), d.Omega, 4 * EPS, 0);
            assert_close(cimag(m[2].lambda), -d.Omega, 4 * EPS, 0);
        }
        /* the eigenvectors of the structured path: residual ‖A v − λ v‖ within
         * 64 n ε ‖A‖₁ (the bound dgeev's are held to in eig_vs_oracle), unit norm */
        double nrm = mat_norm1(4, A);
        for (int k = 0; k < 4; k++) {
            double res = 0, vn = 0;
            for (int r = 0; r < 4; r++) {
                double complex s = -m[k].lambda * V[r + 4 * k];
                for (int c = 0; c < 4; c++) s += A[r + 4 * c] * V[c + 4 * k];
                res += creal(s * conj(s));
                vn += creal(V[r + 4 * k] * conj(V[r + 4 * k]));
            }
            assert_close(sqrt(vn), 1.0, 32 * EPS, 0);
            if (!(sqrt(res) <= 64 * 4 * EPS * nrm))
                fail_msg("D=%g eigenpair %d residual %.3g > %.3g", Ds[i], k, sqrt(res), 64 * 4 * EPS * nrm);
        }
    }
}

/* --- the closed form keeps its squares in range: [[s, s], [−s, s]] has the
 * eigenvalues s(1 ± j) exactly for any s, and diag-block triangular
 * [[s, 1], [0, 2s]] the real pair s, 2s; at s = 1e300 ((a−d)/2)² would
 * overflow and at 1e-300 underflow without the power-of-two scaling.  The
 * results are exact but for a rounding of the square root: 4 ε. */
static void closed_form_range(void **state)
{
    (void)state;
    const double ss[] = {1e-300, 1e-150, 1.0, 1e150, 1e300};
    for (size_t i = 0; i < sizeof ss / sizeof ss[0]; i++) {
        double s = ss[i];
        double A[4] = {s, -s, s, s};   /* column-major [[s, s], [−s, s]] */
        sky_mode m[2];
        assert_int_equal(sky_eig(2, A, 2, m, NULL, NULL), SKY_OK);
        assert_close(creal(m[0].lambda), s, 4 * EPS, 0);
        assert_close(cimag(m[0].lambda), s, 4 * EPS, 0);
        assert_close(cimag(m[1].lambda), -s, 4 * EPS, 0);
        double B[4] = {s, 0, 1e-300, 2 * s};   /* [[s, 1e-300], [0, 2s]]: upper triangular */
        assert_int_equal(sky_eig(2, B, 2, m, NULL, NULL), SKY_OK);
        assert_close(creal(m[0].lambda), s, 4 * EPS, 0);
        assert_close(creal(m[1].lambda), 2 * s, 4 * EPS, 0);
        assert_true(cimag(m[0].lambda) == 0 && cimag(m[1].lambda) == 0);
    }
}

/* --- a matrix without block structure goes to dgeev, whose eigenpairs are
 * checked by their residual: the eq. (10) matrix turned by an orthogonal
 * similarity (a plane rotation of rows/columns 2 and 3) has the same
 * eigenvalues, no zero block, and must give them to 256 ε ‖A‖. */
static void general_path_checked(void **state)
{
    (void)state;
    sky_params p = sky_params_default();
    sky_derived d;
    assert_int_equal(sky_derive(&p, &d, NULL), SKY_OK);
    double A[16], C[4], R[16] = {0}, T[16], B[16];
    assert_int_equal(sky_ss_eq10(&p, A, C, NULL, NULL), SKY_OK);
    double c = cos(0.3), s = sin(0.3);
    R[0] = R[15] = 1;
    R[5] = c; R[6] = s; R[9] = -s; R[10] = c;   /* column-major: R(1,1)=c R(2,1)=s R(1,2)=-s R(2,2)=c */
    for (int i = 0; i < 4; i++)      /* T = A R, B = Rᵀ T */
        for (int j = 0; j < 4; j++) {
            double t = 0;
            for (int k = 0; k < 4; k++) t += A[i + 4 * k] * R[k + 4 * j];
            T[i + 4 * j] = t;
        }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double t = 0;
            for (int k = 0; k < 4; k++) t += R[k + 4 * i] * T[k + 4 * j];
            B[i + 4 * j] = t;
        }
    int zero_below = 1;
    for (int i = 2; i < 4; i++)
        for (int j = 0; j < 2; j++) zero_below &= B[i + 4 * j] == 0;
    assert_false(zero_below);
    sky_mode mb[4], ma[4];
    assert_int_equal(sky_eig(4, B, 4, mb, NULL, NULL), SKY_OK);
    assert_int_equal(sky_eig(4, A, 4, ma, NULL, NULL), SKY_OK);
    for (int k = 0; k < 4; k++)
        if (!(cabs(mb[k].lambda - ma[k].lambda) <= 256 * EPS * mat_norm1(4, A)))
            fail_msg("eigenvalue %d: %.17g%+.17gj vs %.17g%+.17gj", k, creal(mb[k].lambda), cimag(mb[k].lambda),
                     creal(ma[k].lambda), cimag(ma[k].lambda));
}

static void eig_errors(void **state)
{
    (void)state;
    double A[4] = {1, 2, NAN, 4};
    sky_mode m[2];
    sky_error e;
    assert_int_equal(sky_eig(2, A, 2, m, NULL, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "(1,2)"));
    assert_int_equal(sky_eig(0, A, 2, m, NULL, NULL), SKY_EINVAL);
    assert_int_equal(sky_eig(2, A, 1, m, NULL, NULL), SKY_EINVAL);
    /* A is not modified, and a zero eigenvalue gets zeta NaN */
    double Z[4] = {0, 0, 1, 0}, Zc[4];
    memcpy(Zc, Z, sizeof Z);
    assert_int_equal(sky_eig(2, Z, 2, m, NULL, NULL), SKY_OK);
    assert_memory_equal(Z, Zc, sizeof Z);
    assert_true(isnan(m[0].zeta) && m[0].omega_n == 0);
    /* b = 0 has no eq. (10) */
    sky_params p = sky_params_default();
    p.b = 0;
    double A4[16], C4[4];
    assert_int_equal(sky_ss_eq10(&p, A4, C4, NULL, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "b > 0"));
}

/* --- matrix exponential against scipy.linalg.expm ----------------------------- */
static void expm_vs_oracle(void **state)
{
    (void)state;
    tu_table t = tu_load("core_expm.txt");
    for (size_t c = 0; c < t.nlines; c++) {
        char name[64];
        size_t n;
        double A[64], Eref[64], E[64];
        char *p = read_matrix(t.line[c], name, &n, A);
        for (size_t k = 0; k < n * n; k++) Eref[k] = strtod(p, &p);
        assert_int_equal(sky_expm(n, A, n, E, n, NULL), SKY_OK);
        /* Higham's algorithm has backward error <= ε; forward error <= cond_exp(A)·ε
         * ≈ ‖A‖·ε for these normal-ish matrices; squarings add s·ε.  Bound per element:
         * 100 n ε (1 + ‖A‖) ‖E‖. (rand6_n100: the oracle itself is only as good.) */
        double nA = mat_norm1(n, A), nE = mat_norm1(n, Eref);
        double tol = 100 * n * EPS * (1 + nA) * nE;
        for (size_t k = 0; k < n * n; k++)
            if (!(fabs(E[k] - Eref[k]) <= tol))
                fail_msg("%s: E[%zu] = %.17g vs scipy %.17g (tol %.3g)", name, k, E[k], Eref[k], tol);
    }
    tu_table_free(&t);
}

static void expm_identities(void **state)
{
    (void)state;
    /* e^{A} e^{−A} = I and e^{2A} = (e^{A})², for a non-normal 5×5 */
    double A[25], mA[25], E[25], F[25], E2[25];
    unsigned s = 12345;
    for (int k = 0; k < 25; k++) {
        s = s * 1103515245u + 12345u;
        A[k] = ((double)(s >> 8) / 16777216.0 - 0.5) * 3.0;
        mA[k] = -A[k];
    }
    assert_int_equal(sky_expm(5, A, 5, E, 5, NULL), SKY_OK);
    assert_int_equal(sky_expm(5, mA, 5, F, 5, NULL), SKY_OK);
    double nE = mat_norm1(5, E), nF = mat_norm1(5, F);
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++) {
            double sum = 0;
            for (int k = 0; k < 5; k++) sum += E[i + 5 * k] * F[k + 5 * j];
            assert_close(sum, i == j ? 1.0 : 0.0, 0, 1e3 * EPS * nE * nF);
        }
    for (int k = 0; k < 25; k++) A[k] *= 2;
    assert_int_equal(sky_expm(5, A, 5, E2, 5, NULL), SKY_OK);
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++) {
            double sum = 0;
            for (int k = 0; k < 5; k++) sum += E[i + 5 * k] * E[k + 5 * j];
            assert_close(E2[i + 5 * j], sum, 0, 1e3 * EPS * nE * nE);
        }
    /* a leading dimension larger than n */
    double Al[12] = {0, 1, 99, -1, 0, 99, 0, 0, 0, 0, 0, 0}, El[6];
    assert_int_equal(sky_expm(2, Al, 3, El, 3, NULL), SKY_OK);
    assert_close(El[0], cos(1.0), 0, 8 * EPS);
    assert_close(El[1], sin(1.0), 0, 8 * EPS);
    assert_close(El[3], -sin(1.0), 0, 8 * EPS);
    double bad[4] = {0, INFINITY, 0, 0};
    assert_int_equal(sky_expm(2, bad, 2, El, 2, NULL), SKY_EINVAL);
}

/* --- first-order-hold discretisation against the scalar closed form ---------- */
static void discretize_scalar(void **state)
{
    (void)state;
    const double as[] = {0.3, 2.0, 40.0};
    const double dts[] = {1e-4, 1e-2, 0.5};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            /* dx/dt = −a x + u:  Φ = e^{−aΔt}, Γ0 = (1 − Φ)/a,
             * Γ1 = (1/Δt)∫0^Δt e^{−aτ}(Δt − τ)dτ = (1 − Φ)/a − (1 − Φ(1 + aΔt))/(a²Δt) */
            double a = as[i], dt = dts[j], A = -a, B = 1, Phi, G0, G1;
            assert_int_equal(sky_discretize(1, 1, &A, 1, &B, 1, dt, &Phi, &G0, &G1, NULL), SKY_OK);
            double ph = exp(-a * dt), g0 = -expm1(-a * dt) / a;
            /* series form of Γ1 for small aΔt avoids the closed form's cancellation */
            double x = a * dt, g1;
            if (x < 1e-2) g1 = dt * (0.5 - x / 6 + x * x / 24 - x * x * x / 120);
            else g1 = g0 - (1 - ph * (1 + x)) / (a * x);
            /* backward error ε‖AΔt‖ means relative forward error ~ aΔt·ε for a scalar */
            assert_close(Phi, ph, 16 * EPS * (1 + x), 0);
            assert_close(G0, g0, 64 * EPS * (1 + x), 0);
            assert_close(G1, g1, 1e-10, 0); /* series truncated at x⁴/720 <= 1.4e-12 */
        }
    double A = -1, B = 1, P, G;
    assert_int_equal(sky_discretize(1, 1, &A, 1, &B, 1, 0.0, &P, &G, &G, NULL), SKY_EINVAL);
    assert_int_equal(sky_discretize(1, 1, &A, 1, NULL, 1, 0.1, &P, &G, &G, NULL), SKY_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(eig_vs_oracle),      cmocka_unit_test(eq10_closed_form),
        cmocka_unit_test(eig_errors),         cmocka_unit_test(expm_vs_oracle),
        cmocka_unit_test(high_damping_roots), cmocka_unit_test(general_path_checked),
        cmocka_unit_test(closed_form_range),
        cmocka_unit_test(expm_identities),    cmocka_unit_test(discretize_scalar),
    };
    return cmocka_run_group_tests_name("linalg", tests, NULL, NULL);
}

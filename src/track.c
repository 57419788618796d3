#include <math.h>
#include <string.h>
#include <fftw3.h>
#include "internal.h"

#define PI 3.14159265358979323846

/* ---- deterministic random numbers: splitmix64 (Steele, Lea, Flood 2014) ---- */
static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double uniform01(uint64_t *s) { return (double)(splitmix64(s) >> 11) * 0x1.0p-53; }

/* ∫ G over [a, b] by 21-point Gauss–Kronrod (the cells are narrow). */
static double cell_integral(const sky_spectrum *s, double a, double b)
{
    const double *x = sky_gk21_x, *w = sky_gk21_wk;
    double c = 0.5 * (a + b), h = 0.5 * (b - a), sum = w[10] * sky_spectrum_eval(s, c);
    for (int j = 0; j < 10; j++)
        sum += w[j] * (sky_spectrum_eval(s, c - h * x[j]) + sky_spectrum_eval(s, c + h * x[j]));
    return sum * h;
}

static int check_synth(const sky_spectrum *s, double gain, double nmin, double nmax, size_t N,
                       double dx, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EINVAL, "no spectrum given");
    if (N < 4 || N % 2) return sky_fail(err, SKY_EINVAL, "sample count must be even and >= 4 (got %zu)", N);
    if (N > ((size_t)1 << 40)) return sky_fail(err, SKY_EINVAL, "sample count %zu too large", N);
    if (!(dx > 0) || !isfinite(dx)) return sky_fail(err, SKY_EINVAL, "spacing dx must be > 0 m (got %g)", dx);
    if (!(gain > 0) || !isfinite(gain)) return sky_fail(err, SKY_EINVAL, "gain must be > 0 (got %g)", gain);
    if (!(nmin > 0) || !(nmax > nmin) || !isfinite(nmax))
        return sky_fail(err, SKY_EINVAL, "band %g..%g cycles/m must satisfy 0 < nmin < nmax", nmin, nmax);
    double lo, hi;
    sky_spectrum_domain(s, &lo, &hi);
    if (nmin < lo * (1 - 1e-12) || nmax > hi * (1 + 1e-12))
        return sky_fail(err, SKY_EINVAL, "band %g..%g cycles/m reaches outside spectrum '%s' (%g..%g)",
                        nmin, nmax, sky_spectrum_name(s), lo, hi);
    double dn = 1.0 / ((double)N * dx);
    if (nmax < dn / 2 || nmin > (double)(N / 2 - 1) * dn + dn / 2)
        return sky_fail(err, SKY_EINVAL,
                        "band %g..%g cycles/m holds no harmonic of a %g m grid with %zu samples "
                        "(resolves %g..%g cycles/m)", nmin, nmax, dx, N, dn, 0.5 / dx);
    return SKY_OK;
}

/* a_k²/2 for k = 1 … N/2−1 into half[k] (half[0] = 0). */
static void cell_powers(const sky_spectrum *s, double gain, double nmin, double nmax, size_t N, double dx,
                        double *half)
{
    double dn = 1.0 / ((double)N * dx);
    half[0] = 0;
    for (size_t k = 1; k < N / 2; k++) {
        double a = fmax(((double)k - 0.5) * dn, nmin), b = fmin(((double)k + 0.5) * dn, nmax);
        half[k] = b > a ? gain * cell_integral(s, a, b) : 0.0;
    }
}

int sky_track_variance(const sky_spectrum *s, double gain, double nmin, double nmax, size_t N, double dx,
                       double *var, sky_error *err)
{
    int rc = check_synth(s, gain, nmin, nmax, N, dx, err);
    if (rc) return rc;
    double *half = sky_malloc(N / 2 * sizeof *half);
    if (!half) return sky_fail(err, SKY_ENOMEM, "out of memory");
    cell_powers(s, gain, nmin, nmax, N, dx, half);
    double v = 0;
    for (size_t k = 1; k < N / 2; k++) v += half[k];
    sky_free(half);
    *var = v;
    return SKY_OK;
}

int sky_track_synthesize(const sky_spectrum *s, double gain, double nmin, double nmax, size_t N, double dx,
                         uint64_t seed, size_t ncols, double *out, sky_error *err)
{
    int rc = check_synth(s, gain, nmin, nmax, N, dx, err);
    if (rc) return rc;
    if (ncols == 0) return SKY_OK;
    double *half = sky_malloc(N / 2 * sizeof *half);
    fftw_complex *X = sky_fftw_malloc((N / 2 + 1) * sizeof *X);
    double *x = sky_fftw_malloc(N * sizeof *x);
    fftw_plan plan = (X && x && N <= 0x7fffffff && !sky_fault_hit()) ? fftw_plan_dft_c2r_1d((int)N, X, x, FFTW_ESTIMATE) : NULL;
    if (!half || !X || !x || !plan) {
        sky_free(half); fftw_free(X); fftw_free(x);
        if (plan) fftw_destroy_plan(plan);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a %zu-sample profile", N);
    }
    cell_powers(s, gain, nmin, nmax, N, dx, half);
    uint64_t state = seed;
    for (size_t c = 0; c < ncols; c++) {
        /* x_j = Σ_k a_k cos(2π jk/N + θ_k): c2r sums X_0 + 2 Re Σ X_k e^{…}, so X_k = a_k/2 e^{iθ} */
        X[0][0] = X[0][1] = 0;
        X[N / 2][0] = X[N / 2][1] = 0;
        for (size_t k = 1; k < N / 2; k++) {
            double th = 2 * PI * uniform01(&state);
            double amp = 0.5 * sqrt(2 * half[k]);
            X[k][0] = amp * cos(th);
            X[k][1] = amp * sin(th);
        }
        fftw_execute(plan);
        memcpy(out + c * N, x, N * sizeof *x);
    }
    fftw_destroy_plan(plan);
    fftw_free(X);
    fftw_free(x);
    sky_free(half);
    return SKY_OK;
}

int sky_track_beta(const sky_profile *prof, double a, double La, double Lb, double **beta, size_t *count,
                   double *x_first, sky_error *err)
{
    *beta = NULL;
    *count = 0;
    if (!(a > 0)) return sky_fail(err, SKY_EPARAM, "a must be > 0 m (got %g)", a);
    if (!(La >= 0) || !(Lb >= 0) || !isfinite(La + Lb))
        return sky_fail(err, SKY_EINVAL, "axle and bogie spacings must be >= 0 m (got %g, %g)", La, Lb);
    int cl = sky_profile_column(prof, "crosslevel");
    int il = sky_profile_column(prof, "left"), ir = sky_profile_column(prof, "right");
    if (cl < 0 && (il < 0 || ir < 0))
        return sky_fail(err, SKY_EINVAL,
                        "the profile needs a 'crosslevel' column or 'left' and 'right' columns");
    const size_t n = prof->n;
    const double *L = cl >= 0 ? prof->data + (size_t)cl * n : prof->data + (size_t)il * n;
    const double *R = cl >= 0 ? NULL : prof->data + (size_t)ir * n;
    const double off[4] = {-(Lb + La) / 2, -(Lb - La) / 2, (Lb - La) / 2, (Lb + La) / 2};
    const double reach = (Lb + La) / 2, dx = prof->dx;
    /* first and last sample whose four axles lie on the profile */
    size_t k0 = (size_t)ceil(reach / dx - 1e-9);
    if (2 * k0 + 1 > n)
        return sky_fail(err, SKY_EINVAL,
                        "the profile (%.6g m) is shorter than the vehicle's axle span (%.6g m)",
                        (double)(n - 1) * dx, 2 * reach);
    size_t m = n - 2 * k0;
    double *b = sky_malloc(m * sizeof *b);
    if (!b) return sky_fail(err, SKY_ENOMEM, "out of memory");
    for (size_t k = 0; k < m; k++) {
        double sum = 0;
        for (int q = 0; q < 4; q++) {
            double pos = (double)(k + k0) + off[q] / dx;
            double fl = floor(pos + 1e-9);
            size_t i = (size_t)fl;
            double fr = pos - fl;
            if (fr < 1e-9) fr = 0;
            double dz0 = L[i] - (R ? R[i] : 0);
            double dz1 = (fr > 0 && i + 1 < n) ? L[i + 1] - (R ? R[i + 1] : 0) : dz0;
            sum += dz0 + fr * (dz1 - dz0);
        }
        b[k] = sum / 4 / (2 * a);
    }
    *beta = b;
    *count = m;
    *x_first = prof->x0 + (double)k0 * dx;
    return SKY_OK;
}

int sky_sim_track(const sky_params *p, const double *beta, size_t n, double dt, double *X, double *acc,
                  double *yc, sky_error *err)
{
    sky_derived d;
    int rc = sky_derive(p, &d, err);
    if (rc) return rc;
    if (!(dt > 0) || !isfinite(dt)) return sky_fail(err, SKY_EINVAL, "time step must be > 0 s (got %g)", dt);
    if (n < 5) return sky_fail(err, SKY_EINVAL, "need at least 5 samples of the bogie roll (got %zu)", n);
    /* States w = ϕ + κbβ, w2 = w' − cβ, c = 2Dω0(1 + κb), so that only β itself drives them:
     * w' = w2 + cβ,  w2' = −ω0² w − 2Dω0 w2 + (κbω0² − 2Dω0 c) β  (docs/model.md). */
    const double w0s = d.omega0 * d.omega0, c1 = 2 * p->damping * d.omega0, kb = d.kappa * p->b;
    const double c = c1 * (1 + kb), r = d.ratio;
    double A[4] = {0, -w0s, 1, -c1}, B[2] = {c, kb * w0s - c1 * c}, Phi[4], G0[2], G1[2];
    if ((rc = sky_discretize(2, 1, A, 2, B, 2, dt, Phi, G0, G1, err))) return rc;
    double w = kb * beta[0], w2 = -c * beta[0];  /* cabin hanging at rest: ϕ = 0, ϕ' = 0 */
    for (size_t k = 0; k + 1 < n; k++) {
        if (k >= 2 && k + 2 < n) {
            size_t o = k - 2;
            const double *bb = beta + k;
            double b1 = (bb[-2] - 8 * bb[-1] + 8 * bb[1] - bb[2]) / (12 * dt);
            double b2 = (-bb[-2] + 16 * bb[-1] - 30 * bb[0] + 16 * bb[1] - bb[2]) / (12 * dt * dt);
            double phi = w - kb * bb[0];
            double dphi = w2 + c * bb[0] - kb * b1;
            double ww = -c1 * (w2 + c * bb[0]) - w0s * w + c * b1 + kb * w0s * bb[0];
            if (X) {
                X[4 * o] = phi;
                X[4 * o + 1] = dphi;
                X[4 * o + 2] = p->b * bb[0];
                X[4 * o + 3] = p->b * b1;
            }
            if (acc) acc[o] = p->lc * ww + p->b * r * b2;
            if (yc) yc[o] = p->lc * phi + p->b * bb[0];
        }
        double du = beta[k + 1] - beta[k];
        double nw = Phi[0] * w + Phi[2] * w2 + G0[0] * beta[k] + G1[0] * du;
        double nw2 = Phi[1] * w + Phi[3] * w2 + G0[1] * beta[k] + G1[1] * du;
        w = nw;
        w2 = nw2;
    }
    return SKY_OK;
}

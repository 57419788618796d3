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

/* ---- the cabin model stepped exactly (first-order hold) ---- */

/* States w = ϕ + κbβ, w2 = w' − cβ, c = 2Dω0(1 + κb), so that only β itself drives them:
 * w' = w2 + cβ,  w2' = −ω0² w − 2Dω0 w2 + (κbω0² − 2Dω0 c) β  (docs/model.md). */
typedef struct cabin {
    double w0s, c1, kb, c, r, b, lc;
    double Phi[4], G0[2], G1[2];
} cabin;

static int cabin_init(const sky_params *p, double dt, cabin *cb, sky_error *err)
{
    sky_derived d;
    int rc = sky_derive(p, &d, err);
    if (rc) return rc;
    if (!(dt > 0) || !isfinite(dt)) return sky_fail(err, SKY_EINVAL, "time step must be > 0 s (got %g)", dt);
    cb->w0s = d.omega0 * d.omega0;
    cb->c1 = 2 * p->damping * d.omega0;
    cb->kb = d.kappa * p->b;
    cb->c = cb->c1 * (1 + cb->kb);
    cb->r = d.ratio;
    cb->b = p->b;
    cb->lc = p->lc;
    double A[4] = {0, -cb->w0s, 1, -cb->c1}, B[2] = {cb->c, cb->kb * cb->w0s - cb->c1 * cb->c};
    return sky_discretize(2, 1, A, 2, B, 2, dt, cb->Phi, cb->G0, cb->G1, err);
}

/* Step through beta[0..n) from the cabin hanging at rest at sample 0 (ϕ = 0,
 * ϕ' = 0 given β'(0) = db0).  At samples k = from … to−1 write, at index
 * k − from, ϕ, ϕ', a_CG and y_c (any pointer may be NULL); d1[k], d2[k] are
 * β' and β'' there (only read for those k). */
static void cabin_run(const cabin *cb, const double *beta, const double *d1, const double *d2, size_t n,
                      double db0, size_t from, size_t to, double *phi, double *dphi, double *acc, double *yc)
{
    const double c = cb->c, kb = cb->kb, c1 = cb->c1, w0s = cb->w0s;
    double w = kb * beta[0], w2 = kb * db0 - c * beta[0];
    for (size_t k = 0; k < n; k++) {
        if (k >= from && k < to) {
            size_t o = k - from;
            double bk = beta[k], b1 = d1[k];
            double ph = w - kb * bk;
            if (phi) phi[o] = ph;
            if (dphi) dphi[o] = w2 + c * bk - kb * b1;
            if (acc) acc[o] = cb->lc * (-c1 * (w2 + c * bk) - w0s * w + c * b1 + kb * w0s * bk) + cb->b * cb->r * d2[k];
            if (yc) yc[o] = cb->lc * ph + cb->b * bk;
        }
        if (k + 1 == n || k + 1 >= to) break;
        double du = beta[k + 1] - beta[k];
        double nw = cb->Phi[0] * w + cb->Phi[2] * w2 + cb->G0[0] * beta[k] + cb->G1[0] * du;
        double nw2 = cb->Phi[1] * w + cb->Phi[3] * w2 + cb->G0[1] * beta[k] + cb->G1[1] * du;
        w = nw;
        w2 = nw2;
    }
}

/* ---- the band-limited bogie roll ---- */

/* The cross-level columns of a profile: L − R, or L alone (R = NULL). */
static int crosslevel_columns(const sky_profile *prof, const double **L, const double **R, sky_error *err)
{
    *L = *R = NULL;   /* set on every path, as gcc -O3 -Wmaybe-uninitialized wants to see */
    int cl = sky_profile_column(prof, "crosslevel");
    int il = sky_profile_column(prof, "left"), ir = sky_profile_column(prof, "right");
    if (cl < 0 && (il < 0 || ir < 0))
        return sky_fail(err, SKY_EINVAL,
                        "the profile needs a 'crosslevel' column or 'left' and 'right' columns");
    *L = prof->data + (size_t)(cl >= 0 ? cl : il) * prof->n;
    *R = cl >= 0 ? NULL : prof->data + (size_t)ir * prof->n;
    return SKY_OK;
}

/* The smallest M >= m whose only prime factors are 2, 3, 5 and 7 (FFTW's
 * fastest sizes); 0 if there is none below SIZE_MAX/8. */
static size_t fft_size(size_t m)
{
    for (size_t M = m < 1 ? 1 : m; M < SIZE_MAX / 8; M++) {
        size_t q = M;
        const size_t pr[4] = {2, 3, 5, 7};
        for (int i = 0; i < 4; i++) while (q % pr[i] == 0) q /= pr[i];
        if (q == 1) return M;
    }
    return 0;
}

/* The record's ends are joined as they are unless the step across the join
 * (from the last sample to the first) is clearly not one of the record's:
 * its departure from the mean of its two neighbouring steps,
 * e = (z_0 − z_{n−1}) − ((z_1 − z_0) + (z_{n−1} − z_{n−2}))/2, exceeds
 * SKY_TRACK_END_STEPS times the RMS of the same departure along the record.
 * Then the line −(e/n) j (j in samples), which makes that departure zero, is
 * taken out before the FFT (and its exact response added back), so that a
 * trend or a cant change does not become a jump of the periodic extension,
 * whose β'' would ring (Gibbs) near both ends.  Returns 1 and the line's
 * slope per sample when it is taken out. */
static int end_line(const double *z, size_t n, double *s)
{
    *s = 0;
    if (n < 4) return 0;
    double ss = 0;
    for (size_t j = 1; j + 2 < n; j++) {
        double d = (z[j + 1] - z[j]) - 0.5 * ((z[j + 2] - z[j + 1]) + (z[j] - z[j - 1]));
        ss += d * d;
    }
    double e = (z[0] - z[n - 1]) - 0.5 * ((z[1] - z[0]) + (z[n - 1] - z[n - 2]));
    double rms = sqrt(ss / (double)(n - 3));
    *s = -e / (double)n;
    return fabs(e) > SKY_TRACK_END_STEPS * rms;
}

/* β of the profile's periodic extension (period P = n dx; after end_line),
 * band-limited to |n| <= 1/(2dx) and averaged over the four axles exactly
 * (each harmonic times cos(πnL_a)cos(πnL_b); a straight line is its own
 * average), on the grid x0 + i P/M (M >= n): rows i = i0 … i0+rows−1 into
 * beta, and with v > 0 its time derivatives along x = x0 + v t into d1 (β')
 * and d2 (β'') (NULL: not wanted).  An even n's Nyquist harmonic is the
 * cosine through its samples (half its bin on each side of the spectrum). */
/* The per-harmonic factor of band_core: the built-in's axle average and
 * 1/(2a), or a model input's shift e^(j2πn s) (sky_track_band_shift). */
typedef struct band_mult {
    double La, Lb, div;     /* cos(πnL_a) cos(πnL_b) / div                 */
    double shift;           /* != 0: e^(j2πn shift) / div instead          */
} band_mult;

static int band_core(const double *L, const double *R, size_t n, double dx, const band_mult *bm, double v,
                     size_t M, size_t i0, size_t rows, double *beta, double *d1, double *d2, sky_error *err);

static int band_beta(const double *L, const double *R, size_t n, double dx, double a, double La, double Lb,
                     double v, size_t M, size_t i0, size_t rows, double *beta, double *d1, double *d2,
                     sky_error *err)
{
    band_mult bm = {La, Lb, 2 * a, 0.0};
    return band_core(L, R, n, dx, &bm, v, M, i0, rows, beta, d1, d2, err);
}

int sky_track_band_shift(const double *L, const double *R, size_t n, double dx, double shift, double v, size_t M,
                         size_t i0, size_t rows, double *z, double *d1, double *d2, sky_error *err)
{
    band_mult bm = {0.0, 0.0, 1.0, shift};
    return band_core(L, R, n, dx, &bm, v, M, i0, rows, z, d1, d2, err);
}

static int band_core(const double *L, const double *R, size_t n, double dx, const band_mult *bm, double v,
                     size_t M, size_t i0, size_t rows, double *beta, double *d1, double *d2, sky_error *err)
{
    const double La = bm->La, Lb = bm->Lb, sh = bm->shift;
    const size_t nh = n / 2 + 1, Mh = M / 2 + 1;
    double *x = sky_fftw_malloc((n > M ? n : M) * sizeof *x);
    fftw_complex *Z = sky_fftw_malloc(nh * sizeof *Z), *Y = sky_fftw_malloc(Mh * sizeof *Y);
    fftw_plan fw = NULL, bw = NULL;
    int ok = x && Z && Y && n <= 0x7fffffff && M <= 0x7fffffff && !sky_fault_hit();
    if (ok) fw = fftw_plan_dft_r2c_1d((int)n, x, Z, FFTW_ESTIMATE);
    if (ok && fw && !sky_fault_hit()) bw = fftw_plan_dft_c2r_1d((int)M, Y, x, FFTW_ESTIMATE);
    if (!fw || !bw) {
        if (fw) fftw_destroy_plan(fw);
        fftw_free(x); fftw_free(Z); fftw_free(Y);
        return sky_fail(err, SKY_ENOMEM, "out of memory for the spectrum of a %zu-sample profile on %zu points", n, M);
    }
    for (size_t k = 0; k < n; k++) x[k] = L[k] - (R ? R[k] : 0);
    double sl;
    int line = end_line(x, n, &sl);
    if (line)
        for (size_t k = 0; k < n; k++) x[k] -= sl * (double)k;
    fftw_execute(fw);
    /* x_fine(i) = Σ_k Y_k e^{2πi ik/M} (c2r, unnormalised) with Y_k = H_geo(n_k) Z_k / (n · 2a) */
    const double P = (double)n * dx, scale = 1.0 / ((double)n * bm->div);
    for (size_t k = 0; k < nh; k++) {
        double nk = (double)k / P;
        if (sh != 0) {   /* e^(j2πn s): the value at x + s */
            double hr = cos(2 * PI * nk * sh) * scale, hi = sin(2 * PI * nk * sh) * scale;
            if (n % 2 == 0 && k == n / 2 && M > n) { hr *= 0.5; hi *= 0.5; }
            double re = Z[k][0], im = Z[k][1];
            Z[k][0] = re * hr - im * hi;
            Z[k][1] = re * hi + im * hr;
            continue;
        }
        double h = cos(PI * nk * La) * cos(PI * nk * Lb) * scale;
        if (n % 2 == 0 && k == n / 2 && M > n) h *= 0.5;
        Z[k][0] *= h;
        Z[k][1] *= h;
    }
    double *dst[3] = {beta, d1, d2};
    for (int q = 0; q < 3; q++) {
        if (!dst[q]) continue;
        for (size_t k = 0; k < Mh; k++) {
            if (k >= nh) { Y[k][0] = Y[k][1] = 0; continue; }
            double re = Z[k][0], im = Z[k][1], w = 2 * PI * v * (double)k / P;
            if (q == 1) { Y[k][0] = -w * im; Y[k][1] = w * re; }           /* × jω  */
            else if (q == 2) { Y[k][0] = -w * w * re; Y[k][1] = -w * w * im; } /* × −ω² */
            else { Y[k][0] = re; Y[k][1] = im; }
        }
        /* M = n even: the Nyquist bin's derivative is a sine, zero at every sample */
        if (q == 1 && M == n && n % 2 == 0) Y[n / 2][0] = Y[n / 2][1] = 0;
        fftw_execute(bw);
        memcpy(dst[q], x + i0, rows * sizeof *x);
        if (line && q == 0)   /* the line back, at sample position (i0 + i) n/M (+ shift/dx) */
            for (size_t i = 0; i < rows; i++)
                dst[q][i] += sh != 0 ? sl * ((double)(i0 + i) * (double)n / (double)M + sh / dx) / bm->div
                                     : sl * (double)(i0 + i) * (double)n / (double)M / bm->div;
        if (line && q == 1)
            for (size_t i = 0; i < rows; i++) dst[q][i] += sl / dx * v / bm->div;
    }
    fftw_destroy_plan(fw);
    fftw_destroy_plan(bw);
    fftw_free(x); fftw_free(Z); fftw_free(Y);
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
    const double *L, *R;
    int rc = crosslevel_columns(prof, &L, &R, err);
    if (rc) return rc;
    const size_t n = prof->n;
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
    if ((rc = band_beta(L, R, n, dx, a, La, Lb, 0, n, k0, m, b, NULL, NULL, err))) { sky_free(b); return rc; }
    *beta = b;
    *count = m;
    *x_first = prof->x0 + (double)k0 * dx;
    return SKY_OK;
}

int sky_sim_track(const sky_params *p, const double *beta, size_t n, double dt, double *X, double *acc,
                  double *yc, sky_error *err)
{
    cabin cb;
    int rc = cabin_init(p, dt, &cb, err);
    if (rc) return rc;
    if (n < 5) return sky_fail(err, SKY_EINVAL, "need at least 5 samples of the bogie roll (got %zu)", n);
    /* β' and β'' of the band-limited β (its periodic extension, after the end
     * rule) from the FFT: band_beta with the series itself as the cross-level
     * (a = 1/2: no scaling), no axle average, unit speed over a "distance" dt */
    double *d = sky_malloc(2 * n * sizeof *d), *ph = X ? sky_malloc(2 * (n - 4) * sizeof *ph) : NULL;
    if (!d || (X && !ph)) { sky_free(d); sky_free(ph); return sky_fail(err, SKY_ENOMEM, "out of memory"); }
    double *d1 = d, *d2 = d + n;
    if ((rc = band_beta(beta, NULL, n, dt, 0.5, 0, 0, 1.0, n, 0, n, NULL, d1, d2, err))) {
        sky_free(d);
        sky_free(ph);
        return rc;
    }
    cabin_run(&cb, beta, d1, d2, n, d1[0], 2, n - 2, ph, ph ? ph + (n - 4) : NULL, acc, yc);
    if (X)
        for (size_t o = 0; o < n - 4; o++) {
            X[4 * o] = ph[o];
            X[4 * o + 1] = ph[n - 4 + o];
            X[4 * o + 2] = p->b * beta[o + 2];
            X[4 * o + 3] = p->b * d1[o + 2];
        }
    sky_free(d);
    sky_free(ph);
    return SKY_OK;
}

/* ---- the cabin driven by a profile, band-limited ---- */

double sky_track_rate(double v, double dx, double fs_min)
{
    double r = SKY_TRACK_OVERSAMPLE * v / (2 * dx);
    return r > fs_min ? r : fs_min;
}

int sky_track_grid(size_t n, double dx, double v, double fs_min, double reach, size_t *M_out, size_t *i0_out,
                   size_t *rows_out, sky_error *err)
{
    const double P = (double)n * dx;
    if (n < 2 || !(dx > 0)) return sky_fail(err, SKY_EINVAL, "the profile needs at least 2 samples");
    /* grid: M points over the period, at least the rate rule and more than n
     * (so that an even n's Nyquist harmonic is an ordinary bin) */
    double want = ceil(sky_track_rate(v, dx, fs_min) * P / v);
    if (!(want < 1e12)) return sky_fail(err, SKY_EINVAL, "%.6g samples needed: the profile is too long for this rate", want);
    size_t M = fft_size((size_t)want > n ? (size_t)want : n + 1);
    if (M == 0 || M > 0x7fffffff) return sky_fail(err, SKY_EINVAL, "%zu samples needed: at most 2^31 - 1", M);
    const double h = P / (double)M;      /* grid spacing [m] */
    size_t i0 = (size_t)ceil(reach / h - 1e-9);
    double last = ((double)(n - 1) * dx - reach) / h + 1e-9;
    if (!(last >= (double)i0 + 4))
        return sky_fail(err, SKY_EINVAL, "the profile (%.6g m) is not longer than the vehicle's axle span (%.6g m)",
                        (double)(n - 1) * dx, 2 * reach);
    *M_out = M;
    *i0_out = i0;
    *rows_out = (size_t)floor(last) - i0 + 1;
    return SKY_OK;
}

void sky_track_run_free(sky_track_run *run)
{
    if (!run) return;
    sky_free(run->beta);
    run->beta = run->dbeta = run->ddbeta = run->phi = run->dphi = run->yc = run->acc = NULL;
    run->rows = 0;
}

int sky_track_simulate(const sky_params *p, const sky_profile *prof, double La, double Lb, double fs_min,
                       sky_track_run *run, sky_error *err)
{
    memset(run, 0, sizeof *run);
    int rc = sky_derive(p, &(sky_derived){0}, err);
    if (rc) return rc;
    const double v = p->speed;
    if (!(v > 0) || !isfinite(v)) return sky_fail(err, SKY_EINVAL, "the speed must be > 0 m/s (got %g)", v);
    if (!(fs_min >= 0) || !isfinite(fs_min))
        return sky_fail(err, SKY_EINVAL, "the minimum sample rate must be a finite number >= 0 Hz (got %g)", fs_min);
    if (!(La >= 0) || !(Lb >= 0) || !isfinite(La + Lb))
        return sky_fail(err, SKY_EINVAL, "axle and bogie spacings must be >= 0 m (got %g, %g)", La, Lb);
    const double *L, *R;
    if ((rc = crosslevel_columns(prof, &L, &R, err))) return rc;
    const size_t n = prof->n;
    const double dx = prof->dx, P = (double)n * dx, reach = (La + Lb) / 2;
    size_t M, i0, rows;
    if ((rc = sky_track_grid(n, dx, v, fs_min, reach, &M, &i0, &rows, err))) return rc;
    const double h = P / (double)M;      /* grid spacing [m] */
    double *mem = sky_malloc(7 * rows * sizeof *mem);
    if (!mem) return sky_fail(err, SKY_ENOMEM, "out of memory for %zu samples of the simulation", rows);
    run->beta = mem;
    run->dbeta = mem + rows;
    run->ddbeta = mem + 2 * rows;
    run->acc = mem + 6 * rows;
    run->phi = mem + 3 * rows;
    run->dphi = mem + 4 * rows;
    run->yc = mem + 5 * rows;
    run->rows = rows;
    run->dt = h / v;
    run->fs = v / h;
    run->x_first = prof->x0 + (double)i0 * h;
    run->t_first = (double)i0 * h / v;
    run->f_top = v / (2 * dx);
    run->f_low = v / P;
    cabin cb;
    if ((rc = cabin_init(p, run->dt, &cb, err)) ||
        (rc = band_beta(L, R, n, dx, p->a, La, Lb, v, M, i0, rows, run->beta, run->dbeta, run->ddbeta, err))) {
        sky_track_run_free(run);
        return rc;
    }
    cabin_run(&cb, run->beta, run->dbeta, run->ddbeta, rows, run->dbeta[0], 0, rows, run->phi, run->dphi, run->acc,
              run->yc);
    return SKY_OK;
}

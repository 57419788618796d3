/* skytrain — exact output variances from a Lyapunov solve (lyapunov.h).
 *
 * SLICOT is Fortran 77: SB03MD is called as sb03md_ with every argument by
 * reference, INTEGER as int (Debian's libslicot is built with 4-byte
 * integers), and gfortran's hidden lengths of the four CHARACTER arguments
 * appended at the end as size_t (gfortran >= 8). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"
#include "skytrain/expm.h"
#include "skytrain/lyapunov.h"
#include "skytrain/model.h"
#include "skytrain/statespace.h"

extern void sb03md_(const char *dico, const char *job, const char *fact, const char *trana, const int *n,
                    double *a, const int *lda, double *u, const int *ldu, double *c, const int *ldc,
                    double *scale, double *sep, double *ferr, double *wr, double *wi, int *iwork,
                    double *dwork, const int *ldwork, int *info, size_t ldico, size_t ljob, size_t lfact,
                    size_t ltrana);

int sky_lyapunov_solve(size_t n, const double *A, const double *Q, double *X, sky_error *err)
{
    if (!A || !Q || !X) return sky_fail(err, SKY_EINVAL, "sky_lyapunov_solve: NULL argument");
    if (n == 0 || n > SKY_MODEL_MAX_STATES)
        return sky_fail(err, SKY_EINVAL, "Lyapunov equation: n = %zu states (1 to %d)", n,
                        SKY_MODEL_MAX_STATES);
    for (size_t k = 0; k < n * n; k++)
        if (!isfinite(A[k]) || !isfinite(Q[k]))
            return sky_fail(err, SKY_EINVAL, "Lyapunov equation: entry (%zu,%zu) of %s is not finite",
                            k % n + 1, k / n + 1, isfinite(A[k]) ? "Q" : "A");
    int N = (int)n, ld = N, ldwork = (int)(2 * n * n + 3 * n + 64), info = 0;
    double scale = 1.0, sep = 0.0, ferr = 0.0;
    double *a = sky_malloc((2 * n * n + 2 * n + (size_t)ldwork) * sizeof *a);
    if (!a) return sky_fail(err, SKY_ENOMEM, "Lyapunov equation: out of memory");
    double *u = a + n * n, *wr = u + n * n, *wi = wr + n, *dwork = wi + n;
    int iwork[1];
    memcpy(a, A, n * n * sizeof *a);
    /* SB03MD solves op(A)ᵀ X + X op(A) = scale·C; TRANA = 'T' makes it A X + X Aᵀ */
    for (size_t k = 0; k < n * n; k++) X[k] = -Q[k];
    sb03md_("C", "X", "N", "T", &N, a, &ld, u, &ld, X, &ld, &scale, &sep, &ferr, wr, wi, iwork, dwork,
            &ldwork, &info, 1, 1, 1, 1);
    int rc = SKY_OK;
    if (info < 0) {
        rc = sky_fail(err, SKY_ELAPACK, "SLICOT SB03MD: illegal argument %d", -info);
    } else if (info > 0 && info <= N) {
        rc = sky_fail(err, SKY_ENOCONV, "SLICOT SB03MD: the QR algorithm for the Schur form of A failed");
    } else {
        for (size_t k = 0; k < n && !rc; k++)
            if (!(wr[k] < 0.0))
                rc = sky_fail(err, SKY_EDOMAIN,
                              "Lyapunov equation: A has the eigenvalue %g%+gi, not in the left half-plane "
                              "(no stationary covariance)", wr[k], wi[k]);
        if (!rc && info == N + 1)
            rc = sky_fail(err, SKY_ESINGULAR,
                          "SLICOT SB03MD: A and -A have (nearly) common eigenvalues; the solution is ill-posed");
        if (!rc && scale != 1.0)
            for (size_t k = 0; k < n * n; k++) X[k] /= scale;
    }
    sky_free(a);
    return rc;
}

int sky_lyapunov_shaping(const sky_spectrum *s, double gain, double speed, size_t *n, double Af[9],
                         double Bf[3], double Cf[9], double Df[3], int *dz_ok, sky_error *err)
{
    if (!s || !n || !Af || !Bf || !Cf || !Df || !dz_ok)
        return sky_fail(err, SKY_EINVAL, "sky_lyapunov_shaping: NULL argument");
    if (!(isfinite(speed) && speed > 0.0))
        return sky_fail(err, SKY_EINVAL, "shaping filter: speed must be finite and > 0 m/s (got %g)", speed);
    if (!(isfinite(gain) && gain > 0.0))
        return sky_fail(err, SKY_EINVAL, "shaping filter: gain must be finite and > 0 (got %g)", gain);
    double g, p[SKY_SPECTRUM_RATIONAL_MAX];
    int e;
    size_t N;
    int rc = sky_spectrum_rational(s, &g, &e, p, &N, err);
    if (rc) return rc;
    /* poles at n = 0: one (FRA) leaves Δz' stationary; the filter is then Δz''s */
    size_t z0 = 0, Nf = 0;
    double pf[SKY_SPECTRUM_RATIONAL_MAX];
    for (size_t k = 0; k < N; k++) {
        if (!(p[k] >= 0.0) || !isfinite(p[k]))
            return sky_fail(err, SKY_EINVAL, "spectrum %s: pole %g rad/m is not finite and >= 0", sky_spectrum_name(s),
                            p[k]);
        if (p[k] == 0.0) z0++; else pf[Nf++] = p[k];
    }
    if (z0 > 1 || Nf == 0)
        return sky_fail(err, SKY_EINVAL, "spectrum %s has a multiple pole at n = 0: not even its slope is a "
                        "stationary process", sky_spectrum_name(s));
    if (e + 2 - (int)z0 > (int)Nf)
        return sky_fail(err, SKY_EINVAL, "spectrum %s: its second derivative is not a filtered white noise",
                        sky_spectrum_name(s));
    /* D(s) = Π (s + p_k v) over the poles off 0 = s^Nf + d[Nf−1] s^(Nf−1) + … + d[0] */
    double d[SKY_SPECTRUM_RATIONAL_MAX + 1] = {1.0};
    for (size_t k = 0; k < Nf; k++) {
        double r = pf[k] * speed;
        for (size_t j = k + 1; j > 0; j--) d[j] = d[j - 1] + r * d[j];
        d[0] *= r;
    }
    /* G(n) = g Ω^(2e)/Π(Ω² + p²) with Ω = ω/v becomes the two-sided
     * S(ω) = gain G/(2v) = K² ω^(2e)/Π(ω² + (p v)²), K² = gain g v^(2N−2e−1)/2;
     * with a pole p = 0, Δz' has ω² S = K² ω^(2e)/Π'(ω² + (p v)²) */
    double K = sqrt(gain * g * pow(speed, (double)(2 * (int)N - 2 * e - 1)) / 2.0);
    N = Nf;
    memset(Af, 0, N * N * sizeof *Af);
    memset(Bf, 0, N * sizeof *Bf);
    memset(Cf, 0, 3 * N * sizeof *Cf);
    memset(Df, 0, 3 * sizeof *Df);
    for (size_t k = 0; k + 1 < N; k++) Af[k + (k + 1) * N] = 1.0;      /* ξ_k' = ξ_(k+1) */
    for (size_t k = 0; k < N; k++) Af[(N - 1) + k * N] = -d[k];        /* ξ_(N−1)' = w − Σ d_k ξ_k */
    Bf[N - 1] = 1.0;
    for (int j = (int)z0; j < 3; j++) {   /* Δz^(j) = K ξ^(e+j−z0) */
        size_t k = (size_t)(e + j - (int)z0);
        if (k < N) {
            Cf[j + 3 * k] = K;
        } else {                          /* k = N: ξ^(N) = w − Σ d ξ */
            for (size_t i = 0; i < N; i++) Cf[j + 3 * i] = -K * d[i];
            Df[j] = K;
        }
    }
    *n = N;
    *dz_ok = z0 == 0;
    return SKY_OK;
}

/* R(τ) = c e^(Aτ) P cᵀ for one output row c (1×n) */
static int autocov(size_t n, const double *A, const double *P, const double *c, double tau, double *R,
                   double *work, sky_error *err)
{
    double *At = work, *E = At + n * n, *Pc = E + n * n;
    for (size_t i = 0; i < n; i++) {
        double sum = 0.0;
        for (size_t j = 0; j < n; j++) sum += P[i + j * n] * c[j];
        Pc[i] = sum;
    }
    if (tau > 0.0) {
        for (size_t k = 0; k < n * n; k++) At[k] = A[k] * tau;
        int rc = sky_expm(n, At, n, E, n, err);
        if (rc) return rc;
    } else {
        memset(E, 0, n * n * sizeof *E);
        for (size_t i = 0; i < n; i++) E[i + i * n] = 1.0;
    }
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) sum += c[i] * E[i + j * n] * Pc[j];
    *R = sum;
    return SKY_OK;
}

int sky_lyapunov_cabin_rms(const sky_params *p, const sky_track_input *in, sky_lyapunov_rms *out,
                           sky_error *err)
{
    if (!p || !in || !out) return sky_fail(err, SKY_EINVAL, "sky_lyapunov_cabin_rms: NULL argument");
    if (!in->spectrum || in->periodic != SKY_PERIODIC_NONE)
        return sky_fail(err, SKY_EINVAL, "the Lyapunov method takes a rational spectrum alone (no periodic line)");
    if (!(in->axle_spacing >= 0.0 && in->bogie_spacing >= 0.0 && isfinite(in->axle_spacing) &&
          isfinite(in->bogie_spacing)))
        return sky_fail(err, SKY_EINVAL, "axle and bogie spacing must be finite and >= 0 m");
    double Ac[4], Bc[6], Cc[6], Dc[9];
    int rc = sky_ss_cabin(p, Ac, Bc, Cc, Dc, err);
    if (rc) return rc;
    if (!(p->speed > 0.0))
        return sky_fail(err, SKY_EDOMAIN, "the Lyapunov method needs a speed > 0 (got %g km/h): a standing "
                        "vehicle sees no random process in time; use speeds > 0", p->speed * 3.6);
    if (!(p->damping > 0.0))
        return sky_fail(err, SKY_EDOMAIN, "the Lyapunov method needs damping > 0 (got %g): an undamped cabin has "
                                          "no stationary response", p->damping);
    size_t nf;
    int dz_ok;
    double Af[9], Bf[3], Cf[9], Df[3];
    if ((rc = sky_lyapunov_shaping(in->spectrum, in->gain, p->speed, &nf, Af, Bf, Cf, Df, &dz_ok, err))) return rc;
    /* without a stationary Δz the states may not need β (the built-in cabin's
     * B has no β column); an output that does is infinite below */
    if (!dz_ok && (Bc[0] != 0.0 || Bc[1] != 0.0))
        return sky_fail(err, SKY_EDOMAIN, "the cabin's states need the bogie roll itself, which this spectrum "
                        "does not make stationary");
    /* z = [x; ξ]: u = [β, β', β''] = (Cf ξ + Df w)/(2a) */
    const size_t n = 2 + nf;
    const double s = 1.0 / (2.0 * p->a);
    double A[25] = {0}, B[5] = {0}, Q[25], P[25], C[3 * 5] = {0}, Dw[3] = {0}, work[3 * 25 + 5];
    for (size_t i = 0; i < 2; i++)
        for (size_t j = 0; j < 2; j++) A[i + j * n] = Ac[i + 2 * j];
    for (size_t i = 0; i < 2; i++) {
        for (size_t j = 0; j < nf; j++) {
            double sum = 0.0;
            for (size_t k = 0; k < 3; k++) sum += Bc[i + 2 * k] * Cf[k + 3 * j];
            A[i + (2 + j) * n] = sum * s;
        }
        double sum = 0.0;
        for (size_t k = 0; k < 3; k++) sum += Bc[i + 2 * k] * Df[k];
        B[i] = sum * s;
    }
    for (size_t i = 0; i < nf; i++) {
        for (size_t j = 0; j < nf; j++) A[2 + i + (2 + j) * n] = Af[i + nf * j];
        B[2 + i] = Bf[i];
    }
    for (size_t r = 0; r < 3; r++) {
        for (size_t j = 0; j < 2; j++) C[r + 3 * j] = Cc[r + 3 * j];
        for (size_t j = 0; j < nf; j++) {
            double sum = 0.0;
            for (size_t k = 0; k < 3; k++) sum += Dc[r + 3 * k] * Cf[k + 3 * j];
            C[r + 3 * (2 + j)] = sum * s;
        }
        double sum = 0.0;
        for (size_t k = 0; k < 3; k++) sum += Dc[r + 3 * k] * Df[k];
        Dw[r] = sum * s;
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) Q[i + j * n] = B[i] * B[j];
    if ((rc = sky_lyapunov_solve(n, A, Q, P, err))) return rc;
    /* ¼ Σ over the four axles' pairs: cos²(a) cos²(b) with 2a = ω τa, 2b = ω τb
     * = ¼ [1 + cos ωτa + cos ωτb + ½ cos ω(τa+τb) + ½ cos ω(τb−τa)] */
    const double ta = in->axle_spacing / p->speed, tb = in->bogie_spacing / p->speed;
    const double tau[5] = {0.0, ta, tb, ta + tb, fabs(tb - ta)}, wt[5] = {0.25, 0.25, 0.25, 0.125, 0.125};
    double var[3];
    for (size_t r = 0; r < 3; r++) {
        if (Dw[r] != 0.0 || (!dz_ok && Dc[r] != 0.0)) { var[r] = INFINITY; continue; }
        double c[5], sum = 0.0;
        for (size_t j = 0; j < n; j++) c[j] = C[r + 3 * j];
        for (size_t k = 0; k < 5; k++) {
            double R;
            if ((rc = autocov(n, A, P, c, tau[k], &R, work, err))) return rc;
            sum += wt[k] * R;
        }
        var[r] = sum > 0.0 ? sum : 0.0;
    }
    out->phi = sqrt(var[0]);
    out->yc = sqrt(var[1]);
    out->acc = sqrt(var[2]);
    return SKY_OK;
}

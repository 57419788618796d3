#include <float.h>
#include <math.h>
#include <string.h>
#include "internal.h"

int sky_sim_free(size_t n, const double *Phi, const double *C, const double *x0, size_t nsteps,
                 double *X, double *y, sky_error *err)
{
    if (n == 0 || n > 64) return sky_fail(err, SKY_EINVAL, "state dimension %zu not in 1..64", n);
    double x[64], xn[64];
    memcpy(x, x0, n * sizeof *x);
    for (size_t k = 0;; k++) {
        if (X) memcpy(X + k * n, x, n * sizeof *x);
        if (y) {
            double s = 0.0;
            for (size_t i = 0; i < n; i++) s += C[i] * x[i];
            y[k] = s;
        }
        if (k == nsteps) break;
        for (size_t i = 0; i < n; i++) {
            double s = 0.0;
            for (size_t j = 0; j < n; j++) s += Phi[i + j * n] * x[j];
            xn[i] = s;
        }
        memcpy(x, xn, n * sizeof *x);
    }
    return SKY_OK;
}

int sky_eq10_discrete(const sky_params *p, double dt, double Phi[16], double C[4], double x0[4], int *e,
                      sky_error *err)
{
    if (!(dt > 0) || !isfinite(dt)) return sky_fail(err, SKY_EINVAL, "time step dt must be > 0 s (got %g)", dt);
    double A[16];
    int rc = sky_ss_eq10(p, A, C, x0, err);
    if (rc) return rc;
    /* b far from 1 m: a24 = 2 D omega0 / b dwarfs the other entries, and the
     * exponential's scaling and squaring loses the track states (b = 1e-100:
     * y(dt) came out 0, acc_cg NaN at b = 2.2e-308).  Then y, y' are taken
     * in units of s = 2^e, e = round(log2 b) (exact): A~ = S^-1 A S scales
     * a23, a24 by s, x~0 = S^-1 x0, C~ = C S, and X = S x~.  The entries
     * with 1/b (a24, C4 = a24 lc) and y0 = A b/a are formed anew at
     * b~ = b/s, so that neither 1/b overflows nor y0 underflows on the way. */
    *e = p->b >= 0x1p-20 && p->b <= 0x1p20 ? 0 : (int)lround(log2(p->b));
    if (*e) {
        sky_params q = *p;
        q.b = ldexp(p->b, -*e);
        double A2[16], C2[4], x2[4];
        if ((rc = sky_ss_eq10(&q, A2, C2, x2, err))) return rc;
        A[1 + 4 * 2] = ldexp(A[1 + 4 * 2], *e);   /* a23 s */
        A[1 + 4 * 3] = A2[1 + 4 * 3];             /* a24 s = 2 D omega0 / b~ */
        C[2] = ldexp(C[2], *e);                   /* (a23 lc - Omega^2) s */
        C[3] = C2[3];                             /* a24 s lc */
        x0[2] = x2[2];                            /* y0 / s */
    }
    /* what no scaling brings back: a model whose A, C or y0 leave a double */
    int finite = 1;
    for (int i = 0; i < 16; i++) finite &= isfinite(A[i]) != 0;
    for (int i = 0; i < 4; i++) finite &= isfinite(C[i]) && isfinite(x0[i]);
    if (!finite)
        return sky_fail(err, SKY_ERANGE,
                        "eq. (10) at b = %g m leaves the range of a double (its matrices are not finite)", p->b);
    return sky_discretize(4, 0, A, 4, NULL, 0, dt, Phi, NULL, NULL, err);
}

int sky_sim_eq10(const sky_params *p, double dt, size_t nsteps, double *X, double *acc,
                 sky_error *err)
{
    double C[4], x0[4], Phi[16];
    int e, rc = sky_eq10_discrete(p, dt, Phi, C, x0, &e, err);
    if (rc) return rc;
    rc = sky_sim_free(4, Phi, C, x0, nsteps, X, acc, err);
    for (size_t k = 0; e && X && !rc && k <= nsteps; k++) {
        X[4 * k + 2] = ldexp(X[4 * k + 2], e);
        X[4 * k + 3] = ldexp(X[4 * k + 3], e);
    }
    return rc;
}

double sky_max_abs(const double *y, size_t from, size_t n)
{
    double m = 0.0;
    for (size_t k = from; k < n; k++)
        if (fabs(y[k]) > m) m = fabs(y[k]);
    return m;
}

size_t sky_steady_from(size_t n, double dt, double Omega)
{
    if (n == 0) return 0;
    size_t w = n / 10;
    if (Omega > 0 && dt > 0) {
        double per = 2 * 3.14159265358979323846 / Omega / dt;
        size_t wp = per >= (double)n ? n : (size_t)ceil(per);
        if (wp > w) w = wp;
    }
    if (w < 1) w = 1;
    return w >= n ? 0 : n - w;
}

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <lapacke.h>
#include "internal.h"

typedef struct { double complex l; size_t idx; } keyed;

static int cmp_modes(const void *pa, const void *pb)
{
    const keyed *a = pa, *b = pb;
    double ma = cabs(a->l), mb = cabs(b->l);
    if (ma < mb) return -1;
    if (ma > mb) return 1;
    if (cimag(a->l) > cimag(b->l)) return -1;
    if (cimag(a->l) < cimag(b->l)) return 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

/* Normalise v[0..n) to unit Euclidean norm with its largest component real
 * and positive (what dgeev gives). */
static void normalise(size_t n, double complex *v)
{
    size_t big = 0;
    double nrm = 0, scale = 0;
    for (size_t i = 0; i < n; i++) scale = fmax(scale, cabs(v[i]));
    if (!(scale > 0)) return;
    for (size_t i = 0; i < n; i++) {
        v[i] /= scale;
        nrm += creal(v[i] * conj(v[i]));
        if (cabs(v[i]) > cabs(v[big])) big = i;
    }
    double complex ph = conj(v[big]) / cabs(v[big]);
    nrm = sqrt(nrm);
    for (size_t i = 0; i < n; i++) v[i] = v[i] * ph / nrm;
    v[big] = creal(v[big]);
}

/* a d − b c without cancellation (Kahan's fma form). */
static double det2(double a, double b, double c, double d)
{
    double w = b * c;
    double e = fma(-b, c, w);
    double f = fma(a, d, -w);
    return f + e;
}

/* Eigenvalues of the real 2×2 [[a b][c d]] in closed form, accurate at any
 * spread of their sizes: complex pair (a+d)/2 ± j sqrt(−disc), or the real
 * pair from the stable quadratic formula, the larger root (a+d)/2 +
 * sign((a+d)/2) sqrt(disc) and the smaller as det/larger (no cancellation:
 * at D = 1e8 the cabin's slow root −ω0/(2D) keeps full precision, where
 * dgeev's absolute error ε‖A‖ swamps it).  disc = ((a−d)/2)² + b c, all in a
 * power-of-two scaling that keeps the squares in range. */
static void eig2(double a, double b, double c, double d, double complex l[2])
{
    double s = fmax(fmax(fabs(a), fabs(b)), fmax(fabs(c), fabs(d)));
    if (s == 0) { l[0] = l[1] = 0; return; }
    s = ldexp(1.0, ilogb(s));
    a /= s; b /= s; c /= s; d /= s;
    double mean = 0.5 * (a + d), half = 0.5 * (a - d);
    double disc = fma(half, half, b * c);
    if (disc < 0) {
        double im = sqrt(-disc);
        l[0] = CMPLX(mean * s, im * s);
        l[1] = CMPLX(mean * s, -im * s);
        return;
    }
    double big = mean + copysign(sqrt(disc), mean);
    l[0] = big * s;
    l[1] = big != 0 ? det2(a, b, c, d) / big * s : 0.0;
}

/* Block upper-triangular A (every diagonal block 1×1 or 2×2, the entries
 * below them exactly zero, as in the eq. (10) matrix: cabin and excitation):
 * the eigenvalues of each block in closed form, the eigenvectors by
 * back-substitution.  Returns 0, or -1 when A has no such structure or a
 * vector cannot be had this way (an eigenvalue shared by two blocks): then
 * dgeev does it all. */
static int eig_blocks(size_t n, const double *A, size_t lda, double complex *lam, double complex *vecs)
{
    enum { MAXB = 64 };
    size_t start[MAXB + 1], nb = 0;
#define E(i, j) A[(i) + (j) * lda]
    for (size_t s0 = 0; s0 < n;) {
        size_t e0 = 0;
        for (size_t len = 1; len <= 2 && s0 + len <= n && !e0; len++) {
            int zero = 1;
            for (size_t i = s0 + len; i < n && zero; i++)
                for (size_t j = s0; j < s0 + len && zero; j++) zero = E(i, j) == 0;
            if (zero) e0 = s0 + len;
        }
        if (!e0 || nb == MAXB) return -1;
        start[nb++] = s0;
        s0 = e0;
    }
    start[nb] = n;
    if (nb == 1 && n > 2) return -1;
    for (size_t k = 0; k < nb; k++) {
        size_t s0 = start[k];
        if (start[k + 1] - s0 == 1) lam[s0] = E(s0, s0);
        else eig2(E(s0, s0), E(s0, s0 + 1), E(s0 + 1, s0), E(s0 + 1, s0 + 1), lam + s0);
    }
    if (!vecs) return 0;
    for (size_t k = 0; k < nb; k++)
        for (size_t q = start[k]; q < start[k + 1]; q++) {
            double complex l = lam[q], *v = vecs + q * n;
            for (size_t i = 0; i < n; i++) v[i] = 0;
            size_t s0 = start[k];
            if (start[k + 1] - s0 == 1) {
                v[s0] = 1;
            } else {
                double a = E(s0, s0), b = E(s0, s0 + 1), c = E(s0 + 1, s0), d = E(s0 + 1, s0 + 1);
                double complex u0 = b, u1 = l - a, w0 = l - d, w1 = c;
                if (b == 0 && c == 0) {   /* diagonal block: the unit vectors */
                    u0 = q == s0 ? 1 : 0; u1 = q == s0 ? 0 : 1;
                    if (a == d) { w0 = u0; w1 = u1; }
                    else { w0 = cabs(l - a) <= cabs(l - d) ? 1 : 0; w1 = 1 - w0; }
                    u0 = w0; u1 = w1;
                } else if (cabs(w0) + cabs(w1) > cabs(u0) + cabs(u1)) {
                    u0 = w0; u1 = w1;
                }
                v[s0] = u0;
                v[s0 + 1] = u1;
            }
            /* the blocks above: (A_jj − λ I) v_j = −Σ_{i > j} A_ji v_i */
            for (size_t j = k; j-- > 0;) {
                size_t r0 = start[j], m = start[j + 1] - r0;
                double complex rhs[2] = {0, 0};
                for (size_t r = 0; r < m; r++)
                    for (size_t col = start[j + 1]; col < start[k + 1]; col++) rhs[r] -= E(r0 + r, col) * v[col];
                if (m == 1) {
                    double complex piv = E(r0, r0) - l;
                    if (piv == 0) { if (rhs[0] != 0) return -1; v[r0] = 0; }
                    else v[r0] = rhs[0] / piv;
                } else {
                    double complex a = E(r0, r0) - l, b = E(r0, r0 + 1), c = E(r0 + 1, r0), d = E(r0 + 1, r0 + 1) - l;
                    double complex det = a * d - b * c;
                    double scale = cabs(a) * cabs(d) + cabs(b) * cabs(c);
                    if (!(cabs(det) > 1e-12 * scale)) return -1;   /* λ (nearly) an eigenvalue of A_jj */
                    v[r0] = (d * rhs[0] - b * rhs[1]) / det;
                    v[r0 + 1] = (a * rhs[1] - c * rhs[0]) / det;
                }
            }
            normalise(n, v);
        }
#undef E
    return 0;
}

int sky_eig(size_t n, const double *A, size_t lda, sky_mode *modes, double complex *vecs,
            sky_error *err)
{
    if (n == 0) return sky_fail(err, SKY_EINVAL, "matrix order must be >= 1");
    if (lda < n) return sky_fail(err, SKY_EINVAL, "leading dimension %zu < order %zu", lda, n);
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++)
            if (!isfinite(A[i + j * lda]))
                return sky_fail(err, SKY_EINVAL, "matrix entry (%zu,%zu) is not finite", i + 1, j + 1);
    if (n > 46340) return sky_fail(err, SKY_EINVAL, "matrix order %zu too large", n);
    /* real n×n copy, wr, wi, real vectors; complex eigenvalues, complex vectors */
    double *w = sky_malloc(sizeof(double) * (2 * n * n + 2 * n));
    double complex *cw = sky_malloc(sizeof(double complex) * (n + n * n));
    keyed *key = sky_malloc(sizeof(keyed) * n);
    if (!w || !key || !cw) {
        sky_free(w); sky_free(key); sky_free(cw);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a %zu x %zu eigenproblem", n, n);
    }
    double *a = w, *wr = a + n * n, *wi = wr + n, *vr = wi + n;
    double complex *lam = cw, *cv = cw + n;
    int rc = SKY_OK;
    if (eig_blocks(n, A, lda, lam, cv) == 0) goto sort;
    for (size_t j = 0; j < n; j++) memcpy(a + j * n, A + j * lda, n * sizeof *a);
    double dummy = 0.0;
    /* dgeev balances (permutes and scales) before the QR iteration; the
     * vectors are always computed, for the residual check below */
    lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', (lapack_int)n, a, (lapack_int)n, wr, wi,
                                    &dummy, 1, vr, (lapack_int)n);
    if (info < 0) {
        rc = (info == LAPACK_WORK_MEMORY_ERROR || info == LAPACK_TRANSPOSE_MEMORY_ERROR)
                 ? sky_fail(err, SKY_ENOMEM, "out of memory in LAPACKE_dgeev")
                 : sky_fail(err, SKY_ELAPACK, "LAPACKE_dgeev: argument %d illegal", (int)-info);
    } else if (info > 0) {
        rc = sky_fail(err, SKY_ENOCONV,
                      "LAPACKE_dgeev: QR iteration failed, eigenvalues %d..%zu not computed",
                      (int)info, n);
    }
    if (rc == SKY_OK) {
        for (size_t j = 0; j < n; j++) {
            lam[j] = CMPLX(wr[j], wi[j]);
            double complex *v = cv + j * n;
            if (wi[j] == 0.0) {
                for (size_t i = 0; i < n; i++) v[i] = vr[i + j * n];
            } else {
                /* dgeev stores a pair as columns (re, im) at the first index of the pair */
                int first = (j + 1 < n && wi[j] > 0 && wi[j + 1] == -wi[j]);
                size_t c = first ? j : j - 1;
                double sgn = first ? 1.0 : -1.0;
                for (size_t i = 0; i < n; i++) v[i] = CMPLX(vr[i + c * n], sgn * vr[i + (c + 1) * n]);
            }
        }
        /* check: every eigenpair's residual ‖A v − λ v‖ within n·64 ε ‖A‖₁ ‖v‖
         * (QR is backward stable, so a larger one means the iteration went wrong) */
        double nrm = 0;
        for (size_t j = 0; j < n; j++) {
            double s1 = 0;
            for (size_t i = 0; i < n; i++) s1 += fabs(A[i + j * lda]);
            nrm = fmax(nrm, s1);
        }
        for (size_t j = 0; j < n && rc == SKY_OK; j++) {
            double res = 0, vn = 0;
            for (size_t i = 0; i < n; i++) {
                double complex r = -lam[j] * cv[i + j * n];
                for (size_t k = 0; k < n; k++) r += A[i + k * lda] * cv[k + j * n];
                res = fmax(res, cabs(r));
                vn = fmax(vn, cabs(cv[i + j * n]));
            }
            if (!(res <= 64.0 * (double)n * DBL_EPSILON * nrm * vn))
                rc = sky_fail(err, SKY_ENOCONV, "LAPACKE_dgeev: eigenpair %zu has residual %.3g, more than %.3g",
                              j + 1, res, 64.0 * (double)n * DBL_EPSILON * nrm * vn);
        }
    }
sort:
    if (rc == SKY_OK) {
        for (size_t k = 0; k < n; k++) { key[k].l = lam[k]; key[k].idx = k; }
        qsort(key, n, sizeof *key, cmp_modes);
        for (size_t k = 0; k < n; k++) {
            double complex l = key[k].l;
            double mag = cabs(l);
            modes[k].lambda = l;
            modes[k].omega_n = mag;
            modes[k].f_n = mag / (2.0 * 3.14159265358979323846);
            modes[k].zeta = mag > 0 ? -creal(l) / mag + 0.0 : NAN; /* + 0.0: no -0 */
            if (vecs) memcpy(vecs + k * n, cv + key[k].idx * n, n * sizeof *vecs);
        }
    }
    sky_free(w);
    sky_free(cw);
    sky_free(key);
    return rc;
}

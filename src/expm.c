#include <math.h>
#include <string.h>
#include <cblas.h>
#include <lapacke.h>
#include "internal.h"

/* Padé coefficients b_k and 1-norm bounds θ_m of Higham (2005), Table 2.3 and eq. (2.4). */
static const double b3[] = {120.0, 60.0, 12.0, 1.0};
static const double b5[] = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
static const double b7[] = {17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0};
static const double b9[] = {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0,
                            2162160.0, 110880.0, 3960.0, 90.0, 1.0};
static const double b13[] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                             1187353796428800.0, 129060195264000.0, 10559470521600.0,
                             670442572800.0, 33522128640.0, 1323241920.0, 40840800.0,
                             960960.0, 16380.0, 182.0, 1.0};
static const double theta[] = {1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1,
                               2.097847961257068e0, 5.371920351148152e0};

static void gemm(size_t n, const double *X, const double *Y, double *Z)
{
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)n, (int)n, 1.0, X, (int)n,
                Y, (int)n, 0.0, Z, (int)n);
}

static double norm1(size_t n, const double *A)
{
    double best = 0.0;
    for (size_t j = 0; j < n; j++) {
        double s = 0.0;
        for (size_t i = 0; i < n; i++) s += fabs(A[i + j * n]);
        if (s > best) best = s;
    }
    return best;
}

/* E = e^A for the packed n×n A (ld n), work of 6 n² doubles + n ints. */
static int expm_packed(size_t n, const double *A, double *E, double *work, lapack_int *ipiv,
                       sky_error *err)
{
    const size_t nn = n * n;
    double *As = work, *A2 = As + nn, *A4 = A2 + nn, *A6 = A4 + nn, *U = A6 + nn, *V = U + nn;
    double nrm = norm1(n, A);
    int s = 0;
    const double *b;
    int m;
    if (nrm <= theta[0]) { m = 3; b = b3; }
    else if (nrm <= theta[1]) { m = 5; b = b5; }
    else if (nrm <= theta[2]) { m = 7; b = b7; }
    else if (nrm <= theta[3]) { m = 9; b = b9; }
    else {
        m = 13; b = b13;
        s = (int)ceil(log2(nrm / theta[4]));
        if (s < 0) s = 0;
    }
    double scale = ldexp(1.0, -s);
    for (size_t k = 0; k < nn; k++) As[k] = A[k] * scale;
    gemm(n, As, As, A2);
    if (m == 13) {
        gemm(n, A2, A2, A4);
        gemm(n, A4, A2, A6);
        /* U = A [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I]
         * V =    A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I */
        for (size_t k = 0; k < nn; k++) {
            U[k] = b[13] * A6[k] + b[11] * A4[k] + b[9] * A2[k];
            V[k] = b[12] * A6[k] + b[10] * A4[k] + b[8] * A2[k];
        }
        gemm(n, A6, U, E);  /* E used as scratch */
        for (size_t k = 0; k < nn; k++) U[k] = E[k] + b[7] * A6[k] + b[5] * A4[k] + b[3] * A2[k];
        gemm(n, A6, V, E);
        for (size_t k = 0; k < nn; k++) V[k] = E[k] + b[6] * A6[k] + b[4] * A4[k] + b[2] * A2[k];
        for (size_t i = 0; i < n; i++) { U[i + i * n] += b[1]; V[i + i * n] += b[0]; }
    } else {
        /* U = A Σ_k b_{2k+1} A^{2k},  V = Σ_k b_{2k} A^{2k}, powers A^{2k} built in A4/A6 */
        for (size_t k = 0; k < nn; k++) { U[k] = 0.0; V[k] = 0.0; }
        for (size_t i = 0; i < n; i++) { U[i + i * n] = b[1]; V[i + i * n] = b[0]; }
        memcpy(A4, A2, nn * sizeof *A4);        /* A4 holds A^{2k} */
        for (int k = 1; 2 * k <= m; k++) {
            for (size_t q = 0; q < nn; q++) {
                U[q] += b[2 * k + 1] * A4[q];
                V[q] += b[2 * k] * A4[q];
            }
            if (2 * (k + 1) <= m) {
                gemm(n, A4, A2, A6);
                memcpy(A4, A6, nn * sizeof *A4);
            }
        }
    }
    gemm(n, As, U, A2);            /* A2 := A·(…) = U */
    /* Solve (V − U) X = (V + U) */
    for (size_t k = 0; k < nn; k++) {
        double u = A2[k];
        E[k] = V[k] + u;
        A4[k] = V[k] - u;
    }
    lapack_int info = LAPACKE_dgesv(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)n, A4,
                                    (lapack_int)n, ipiv, E, (lapack_int)n);
    if (info > 0) return sky_fail(err, SKY_ESINGULAR, "Pade denominator is singular in expm");
    if (info < 0) return sky_fail(err, SKY_ELAPACK, "LAPACKE_dgesv: argument %d illegal", (int)-info);
    for (int k = 0; k < s; k++) {
        gemm(n, E, E, A2);
        memcpy(E, A2, nn * sizeof *E);
    }
    return SKY_OK;
}

static int check_finite(size_t rows, size_t cols, const double *A, size_t lda, const char *what,
                        sky_error *err)
{
    for (size_t j = 0; j < cols; j++)
        for (size_t i = 0; i < rows; i++)
            if (!isfinite(A[i + j * lda]))
                return sky_fail(err, SKY_EINVAL, "%s entry (%zu,%zu) is not finite", what, i + 1, j + 1);
    return SKY_OK;
}

/* Both pointers are set on every path (NULL on failure), so that no caller
 * reads an unset one and the compiler can see it (gcc -O3 -Wmaybe-uninitialized). */
static int expm_alloc(size_t n, double **work, lapack_int **ipiv, sky_error *err)
{
    *work = NULL;
    *ipiv = NULL;
    if (n > 20000) return sky_fail(err, SKY_EINVAL, "matrix order %zu too large for expm", n);
    *work = sky_malloc(sizeof(double) * 8 * n * n);
    *ipiv = sky_malloc(sizeof(lapack_int) * n);
    if (!*work || !*ipiv) {
        sky_free(*work); sky_free(*ipiv);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a %zu x %zu matrix exponential", n, n);
    }
    return SKY_OK;
}

int sky_expm(size_t n, const double *A, size_t lda, double *E, size_t lde, sky_error *err)
{
    if (n == 0) return sky_fail(err, SKY_EINVAL, "matrix order must be >= 1");
    if (lda < n || lde < n) return sky_fail(err, SKY_EINVAL, "leading dimension smaller than order");
    int rc = check_finite(n, n, A, lda, "matrix", err);
    if (rc) return rc;
    double *work;
    lapack_int *ipiv;
    if ((rc = expm_alloc(n, &work, &ipiv, err))) return rc;
    double *Ap = work + 6 * n * n, *Ep = Ap + n * n;
    for (size_t j = 0; j < n; j++) memcpy(Ap + j * n, A + j * lda, n * sizeof *Ap);
    rc = expm_packed(n, Ap, Ep, work, ipiv, err);
    if (rc == SKY_OK)
        for (size_t j = 0; j < n; j++) memcpy(E + j * lde, Ep + j * n, n * sizeof *E);
    sky_free(work);
    sky_free(ipiv);
    return rc;
}

int sky_discretize(size_t n, size_t m, const double *A, size_t lda, const double *B, size_t ldb,
                   double dt, double *Phi, double *Gamma0, double *Gamma1, sky_error *err)
{
    if (n == 0) return sky_fail(err, SKY_EINVAL, "state dimension must be >= 1");
    if (!(dt > 0) || !isfinite(dt)) return sky_fail(err, SKY_EINVAL, "time step must be > 0 s (got %g)", dt);
    if (lda < n || (m > 0 && (!B || ldb < n)))
        return sky_fail(err, SKY_EINVAL, "leading dimension smaller than the state dimension");
    int rc = check_finite(n, n, A, lda, "A", err);
    if (!rc && m) rc = check_finite(n, m, B, ldb, "B", err);
    if (rc) return rc;
    /* Van Loan block matrix M = [[AΔt, BΔt, 0], [0, 0, I], [0, 0, 0]] of order N = n + 2m:
     * e^M = [[Φ, Γ0, Γ1], [0, I, I], [0, 0, I]]. */
    size_t N = n + 2 * m;
    double *work;
    lapack_int *ipiv;
    if ((rc = expm_alloc(N, &work, &ipiv, err))) return rc;
    double *M = work + 6 * N * N, *E = M + N * N;
    memset(M, 0, N * N * sizeof *M);
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) M[i + j * N] = A[i + j * lda] * dt;
    for (size_t j = 0; j < m; j++) {
        for (size_t i = 0; i < n; i++) M[i + (n + j) * N] = B[i + j * ldb] * dt;
        M[(n + j) + (n + m + j) * N] = 1.0;
    }
    rc = expm_packed(N, M, E, work, ipiv, err);
    if (rc == SKY_OK) {
        for (size_t j = 0; j < n; j++) memcpy(Phi + j * n, E + j * N, n * sizeof *Phi);
        for (size_t j = 0; j < m; j++) {
            if (Gamma0) memcpy(Gamma0 + j * n, E + (n + j) * N, n * sizeof *Gamma0);
            if (Gamma1) memcpy(Gamma1 + j * n, E + (n + m + j) * N, n * sizeof *Gamma1);
        }
    }
    sky_free(work);
    sky_free(ipiv);
    return rc;
}

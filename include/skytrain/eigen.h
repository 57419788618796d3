/* skytrain — eigen-analysis of a real n×n state matrix (closed form per 2×2
 * block where the matrix is block triangular, else LAPACKE_dgeev). */
#ifndef SKYTRAIN_EIGEN_H
#define SKYTRAIN_EIGEN_H

#include <complex.h>
#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sky_mode {
    double complex lambda; /* eigenvalue λ                         [1/s] */
    double omega_n;        /* undamped natural frequency |λ|       [1/s] */
    double f_n;            /* |λ| / 2π                             [Hz]  */
    double zeta;           /* damping ratio −Re λ / |λ|; NaN for λ = 0   */
} sky_mode;

/* Eigenvalues of the column-major n×n matrix A (leading dimension lda >= n;
 * A is not modified) into modes[n], sorted by ascending |λ|, then by
 * descending Im λ.
 * How: a block upper-triangular A whose diagonal blocks are all 1×1 or 2×2
 * (exact zeros below them, as the eq. (10) matrix: cabin and excitation, and
 * the cabin-only matrix) gets each block's eigenvalues in closed form (a 2×2
 * by the stable quadratic formula: the larger real root (a+d)/2 + sign·√disc,
 * the smaller det/larger; so the slow root −ω0/(2D) of a heavily damped cabin
 * keeps full relative precision at any D) and the eigenvectors by
 * back-substitution.  Any other A goes to LAPACK dgeev (balanced), and every
 * eigenpair it returns is checked: ‖A v − λ v‖∞ <= 64 n ε ‖A‖₁ ‖v‖∞, else
 * SKY_ENOCONV.  dgeev's eigenvalues are accurate to about ε‖A‖ absolute, so
 * an eigenvalue much smaller than ‖A‖ has only that absolute accuracy there.  If vecs is not NULL it receives the right eigenvectors as
 * columns of an n×n column-major complex matrix (column k belongs to
 * modes[k]), each of unit Euclidean norm with its largest component real.
 * Errors: SKY_EINVAL (n = 0, lda < n, non-finite entry), SKY_ENOMEM,
 * SKY_ELAPACK (INFO < 0), SKY_ENOCONV (INFO > 0). */
int sky_eig(size_t n, const double *A, size_t lda, sky_mode *modes,
            double complex *vecs, sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

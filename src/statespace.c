#include <string.h>
#include "internal.h"

int sky_ss_eq10(const sky_params *p, double A[16], double C[4], double x0[4], sky_error *err)
{
    sky_derived d;
    int rc = sky_derive(p, &d, err);
    if (rc) return rc;
    if (!(p->b > 0))
        return sky_fail(err, SKY_EDOMAIN,
                        "eq. (10) needs b > 0 m (b, the roll-centre-to-joint distance, got %g; its a24 = "
                        "2*D*omega0/b); the cabin-only form takes b = 0", p->b);
    const double w0sq = d.omega0 * d.omega0, W2 = d.Omega * d.Omega;
    memset(A, 0, 16 * sizeof *A);
#define AT(i, j) A[((i) - 1) + 4 * ((j) - 1)]
    AT(1, 2) = 1.0;
    AT(3, 4) = 1.0;
    AT(2, 1) = -w0sq;
    AT(2, 2) = -2.0 * p->damping * d.omega0;
    AT(2, 3) = w0sq * W2 / p->gravity;
    AT(2, 4) = 2.0 * p->damping * d.omega0 / p->b;
    AT(4, 3) = -W2;
    for (int j = 1; j <= 4; j++) C[j - 1] = AT(2, j) * p->lc;
    C[2] -= W2;
#undef AT
    if (x0) {
        x0[0] = x0[1] = x0[3] = 0.0;
        x0[2] = d.y0;
    }
    return SKY_OK;
}

int sky_ss_cabin(const sky_params *p, double A[4], double B[6], double C[6], double Dm[9],
                 sky_error *err)
{
    sky_derived d;
    int rc = sky_derive(p, &d, err);
    if (rc) return rc;
    const double w0sq = d.omega0 * d.omega0, c1 = 2.0 * p->damping * d.omega0;
    const double kb = d.kappa * p->b;
    /* A (2×2): [[0, 1], [−ω0², −2Dω0]] */
    A[0] = 0.0; A[1] = -w0sq; A[2] = 1.0; A[3] = -c1;
    /* B (2×3): ϕ'' gets 2Dω0 β' − κ b β'' */
    memset(B, 0, 6 * sizeof *B);
    B[1 + 2 * 1] = c1;
    B[1 + 2 * 2] = -kb;
    /* C (3×2), rows ϕ, y_c, a_c;  Dm (3×3) */
    memset(C, 0, 6 * sizeof *C);
    memset(Dm, 0, 9 * sizeof *Dm);
    C[0 + 3 * 0] = 1.0;
    C[1 + 3 * 0] = p->lc;
    C[2 + 3 * 0] = -p->lc * w0sq;
    C[2 + 3 * 1] = -p->lc * c1;
    Dm[1 + 3 * 0] = p->b;             /* y_c = l_c ϕ + b β            */
    Dm[2 + 3 * 1] = p->lc * c1;       /* a_c = l_c ϕ'' + b β''        */
    Dm[2 + 3 * 2] = p->b - p->lc * kb;/*     = … + b (J_C/J_B) β''    */
    return SKY_OK;
}

/* skytrain — time simulation by exact discretisation (never Euler or a
 * fixed-step Runge–Kutta): x_{k+1} = e^{AΔt} x_k. */
#ifndef SKYTRAIN_SIMULATE_H
#define SKYTRAIN_SIMULATE_H

#include <stddef.h>
#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Free response x_{k+1} = Φ x_k from x0 for k = 0 … nsteps.  X (may be NULL)
 * receives the n × (nsteps+1) states column by column; y (may be NULL)
 * receives C x_k (C is 1×n) for every k. */
int sky_sim_free(size_t n, const double *Phi, const double *C, const double *x0,
                 size_t nsteps, double *X, double *y, sky_error *err);

/* Eq. (10) from x(0) = [0, 0, y0, 0] with step dt [s] for nsteps steps:
 * X is 4 × (nsteps+1) (may be NULL), acc[nsteps+1] the CG acceleration
 * [m/s²] (may be NULL).  SKY_EDOMAIN for b = 0, SKY_EINVAL for dt <= 0. */
/* Eq. (10) discretised with step dt: Φ = expm(A dt), C and x0 as
 * sky_ss_eq10 gives them, in scaled track units when b is far from 1 m: the
 * states are [ϕ, ϕ', y/2^e, y'/2^e] (*e = 0 for 2^-20 <= b <= 2^20), so that
 * a tiny or huge b does not drown the exponential (acc = C x is unscaled).
 * sky_sim_eq10 is sky_sim_free on these, with y, y' scaled back. */
int sky_eq10_discrete(const sky_params *p, double dt, double Phi[16], double C[4], double x0[4], int *e,
                      sky_error *err);
int sky_sim_eq10(const sky_params *p, double dt, size_t nsteps, double *X,
                 double *acc, sky_error *err);

/* Where the steady-state window of an n-sample run at step dt starts: the last
 * 10 % of the samples, but at least one excitation period 2π/Ω (Ω > 0) and at
 * least one sample; 0 when the run is shorter than that. */
size_t sky_steady_from(size_t n, double dt, double Omega);

/* max_k |y_k| over k in [from, n) (0 for an empty range). */
double sky_max_abs(const double *y, size_t from, size_t n);

#ifdef __cplusplus
}
#endif
#endif

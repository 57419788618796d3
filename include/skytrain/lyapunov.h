/* skytrain — exact output variances from a Lyapunov solve (MATLAB's covar).
 *
 * Where the track spectrum is rational in n² (the ORE and FRA families: G(n) =
 * g Ω^(2e)/Π(Ω² + p_k²), Ω = 2πn), a vehicle at speed v sees it as the output
 * of a finite-dimensional shaping filter driven by white noise, and the
 * variance of every vehicle output over the whole frequency axis follows
 * from one continuous Lyapunov equation for the augmented system
 *     A P + P Aᵀ + B Bᵀ = 0,    σ² = C P Cᵀ
 * (docs/spectra.md, "Exact variances").  The equation is solved by SLICOT's
 * SB03MD (Bartels–Stewart with a real Schur form; Debian libslicot).  The
 * four-axle average |H_geo|² = cos²(π n L_a) cos²(π n L_b) is a sum of
 * cosines cos(ω τ), so it enters exactly as the output autocovariance
 * R(τ) = C e^(Aτ) P Cᵀ at the lags τ = L_a/v, L_b/v, (L_b ± L_a)/v.
 * Matrices are column-major with leading dimension equal to their row count.
 */
#ifndef SKYTRAIN_LYAPUNOV_H
#define SKYTRAIN_LYAPUNOV_H

#include <stddef.h>
#include "error.h"
#include "params.h"
#include "rms.h"
#include "spectrum.h"

#ifdef __cplusplus
extern "C" {
#endif

/* X (n×n) solving A X + X Aᵀ + Q = 0 for the n×n A, whose eigenvalues must all
 * have negative real parts (then X is the covariance of dx = A x dt + dW with
 * E[dW dWᵀ] = Q dt), and symmetric Q.  SLICOT SB03MD, JOB = 'X', TRANA = 'T'.
 * Errors: SKY_EINVAL (n = 0 or above SKY_MODEL_MAX_STATES, non-finite entry),
 * SKY_EDOMAIN (an eigenvalue of A with real part >= 0: no stationary
 * covariance), SKY_ESINGULAR (SB03MD: A and −A nearly share an eigenvalue),
 * SKY_ENOCONV (its QR iteration failed), SKY_ENOMEM. */
int sky_lyapunov_solve(size_t n, const double *A, const double *Q, double *X, sky_error *err);

/* The shaping filter of a rational spectrum s (sky_spectrum_rational) seen at
 * speed v > 0 [m/s], for the quantity gain·G (sky_track_input.gain):
 *     dξ/dt = Af ξ + Bf w,   [Δz, Δz', Δz'']ᵀ = Cf ξ + Df w
 * with w unit white noise (E[w(t) w(t')] = δ(t − t')), so that Δz has the
 * two-sided PSD S(ω) = gain·G(ω/(2πv))/(2v) [m² s/rad] and ∫₀^∞ gain·G dn =
 * (1/2π) ∫ S dω.  *n (the number of poles, <= 3) states in controllable
 * canonical form; Af n×n, Bf n, Cf 3×n, Df 3 (only Δz'' may have a direct
 * term).  A spectrum with a simple pole at n = 0 (FRA's 1/Ω²) has no
 * stationary Δz, but Δz' is one: then *dz_ok = 0, the filter is Δz's
 * (Δz' = K s^e/Π'(s + p v) w over the other poles) and row 0 of Cf and Df[0]
 * are zero; else *dz_ok = 1.  SKY_EINVAL for a spectrum that is not
 * rational, a double pole at n = 0, or v not finite and > 0. */
int sky_lyapunov_shaping(const sky_spectrum *s, double gain, double speed, size_t *n, double Af[9],
                         double Bf[3], double Cf[9], double Df[3], int *dz_ok, sky_error *err);

/* Whole-axis RMS values of the built-in cabin (sky_ss_cabin, bogie roll
 * β = Δz/(2a)) at the speed in p, for the spectrum, gain and axle spacings of
 * in (its band is ignored: the whole axis, 0 < n < ∞).  An output with a
 * white-noise direct term has an infinite variance: +INFINITY (acc for every
 * ORE and FRA spectrum: the β'' PSD is flat at high n), and so has one that
 * needs β itself when Δz is not stationary (yc for FRA).  Errors: SKY_EINVAL (no
 * spectrum, a periodic line asked for, as sky_lyapunov_shaping), SKY_EPARAM,
 * SKY_EDOMAIN (speed 0, undamped cabin), as sky_lyapunov_solve. */
typedef struct sky_lyapunov_rms {
    double phi;  /* cabin angle                  [rad]  */
    double yc;   /* CG lateral displacement y_c  [m]    */
    double acc;  /* CG lateral acceleration      [m/s²] */
} sky_lyapunov_rms;
int sky_lyapunov_cabin_rms(const sky_params *p, const sky_track_input *in, sky_lyapunov_rms *out,
                           sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

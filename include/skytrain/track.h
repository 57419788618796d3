/* skytrain — random track profiles from a spectrum, and the cabin driven by
 * a profile in time.
 *
 * Synthesis by the spectral representation: on N samples at spacing Δx the
 * harmonics n_k = k/(N Δx), k = 1 … N/2−1, get amplitude a_k with
 * a_k²/2 = ∫ G(n) dn over the cell [n_k − Δn/2, n_k + Δn/2] ∩ band (Gauss–
 * Kronrod), and a uniform random phase; one FFTW inverse real transform
 * sums them.  The profile's variance over its length is Σ a_k²/2 exactly
 * (discrete Parseval), i.e. the spectrum's integral over the part of the
 * band the grid resolves (Δn/2 … 1/(2Δx)).  Phases come from a splitmix64
 * stream seeded with `seed`, so the same seed gives the same profile on
 * every machine.
 */
#ifndef SKYTRAIN_TRACK_H
#define SKYTRAIN_TRACK_H

#include <stddef.h>
#include <stdint.h>
#include "params.h"
#include "profile.h"
#include "rms.h"
#include "spectrum.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ncols independent profiles (each with spectrum gain·G) into out[ncols × N]
 * (column-major).  N >= 4 and even.  SKY_EINVAL for a bad size, spacing or
 * band, SKY_ENOMEM. */
int sky_track_synthesize(const sky_spectrum *s, double gain, double nmin, double nmax, size_t N,
                         double dx, uint64_t seed, size_t ncols, double *out, sky_error *err);

/* The variance the synthesis puts into one column: Σ a_k²/2. */
int sky_track_variance(const sky_spectrum *s, double gain, double nmin, double nmax, size_t N,
                       double dx, double *var, sky_error *err);

/* Bogie roll seen by the cabin from a profile: β = Δz/(2a), Δz = left − right
 * (columns "left" and "right") or the column "crosslevel", averaged over the
 * four axle positions x ± L_b/2 ± L_a/2 exactly for the band-limited profile
 * (the periodic extension of the record, after SKY_TRACK_END_STEPS' rule,
 * harmonics up to 1/(2Δx), each multiplied by cos(πnL_a)cos(πnL_b) in the
 * FFT domain; no interpolation).
 * Samples whose axles leave the profile are dropped: beta gets *count values
 * starting at distance *x_first.  The caller frees *beta. */
int sky_track_beta(const sky_profile *prof, double a, double La, double Lb, double **beta,
                   size_t *count, double *x_first, sky_error *err);

/* Time response of the cabin to a bogie-roll sequence beta[0..n) sampled at
 * Δt: exact discretisation of the cabin-only model with first-order hold
 * between samples; β' and β'' (which the CG acceleration needs, through
 * b J_C/J_B β'') exact for the band-limited β, from the FFT of its periodic
 * extension (after the end rule, SKY_TRACK_END_STEPS).  Outputs for
 * k = 0 … n−5 (sample k+2 of beta; the first and last two samples are left
 * out, as before these derivatives were exact): X[4k..4k+3] = ϕ, ϕ', y = bβ,
 * y' (may be NULL), acc[k] [m/s²] (may be NULL), yc[k] = l_c ϕ + bβ (may be
 * NULL).  Starts at rest (ϕ = ϕ' = 0).  No resampling: the hold is at Δt;
 * for a profile use sky_track_simulate. */
int sky_sim_track(const sky_params *p, const double *beta, size_t n, double dt, double *X,
                  double *acc, double *yc, sky_error *err);

/* ---- the cabin driven by a profile at any sampling (docs/model.md,
 * "Resampling a measured profile") ----
 *
 * The profile is taken as band-limited: the periodic extension of the
 * record (period n Δx; see SKY_TRACK_END_STEPS for records whose ends do not
 * meet), harmonics up to its Nyquist 1/(2Δx) cycles/m.  Its
 * spectrum (one FFT) is multiplied by the axle/bogie average
 * cos(πnL_a)cos(πnL_b) and by 1/(2a), then zero-padded to M points over the
 * period and transformed back three times: β, β' = F⁻¹[jω β̂] and
 * β'' = F⁻¹[−ω² β̂] (ω = 2πvn), exact for the band-limited signal.  The fine
 * rate fs = M v/(n Δx) is at least sky_track_rate(v, Δx, fs_min) (M the next
 * FFT-friendly size, and M > n).  The cabin then runs on that grid with the
 * exact first-order-hold discretisation (as sky_sim_track), from rest at
 * the first point whose four axles lie on the record, to the last such
 * point.  Memory: 7 doubles per output row plus the FFT buffers (≈ 3 M
 * doubles). */

/* The end rule.  A record is joined to itself as it stands (periodic
 * extension) unless the step across the join, from its last sample to its
 * first, departs from the mean of its two neighbouring steps by more than
 * this many times the RMS of that departure along the record (a trend, a
 * cant change, a long wave cut anywhere).  Then the line that makes the
 * departure zero is taken out before the FFT and its exact response added
 * back (a line is its own axle average; β' = its slope × v, β'' = 0), so
 * that the jump does not ring through β'' near both ends.  Also in
 * sky_track_beta. */
#define SKY_TRACK_END_STEPS 4.0

/* Samples per period of the profile's highest frequency v/(2Δx) in the rate rule. */
#define SKY_TRACK_OVERSAMPLE 4.0

/* The rate rule [Hz]: max(fs_min, SKY_TRACK_OVERSAMPLE · v/(2Δx)). */
double sky_track_rate(double v, double dx, double fs_min);

typedef struct sky_track_run {
    size_t rows;        /* output samples                                        */
    double fs, dt;      /* fine sample rate [Hz] and step 1/fs [s]               */
    double x_first;     /* distance of row 0 [m] (row k at x_first + k v dt)     */
    double t_first;     /* its time [s], counted from the profile's first sample */
    double f_top;       /* the profile's band limit at this speed, v/(2Δx) [Hz]  */
    double f_low;       /* its lowest harmonic, v/(nΔx) [Hz]                      */
    double *beta;       /* β [rad]                                               */
    double *dbeta;      /* β' [rad/s]                                            */
    double *ddbeta;     /* β'' [rad/s²]                                          */
    double *phi;        /* ϕ [rad]                                               */
    double *dphi;       /* ϕ' [rad/s]                                            */
    double *yc;         /* y_c = bβ + l_c ϕ [m]  (y = bβ, y' = bβ')              */
    double *acc;        /* lateral CG acceleration y_c'' [m/s²]                  */
} sky_track_run;

/* Run the model p (its speed v > 0) over prof (columns as sky_track_beta),
 * axle spacing La and bogie spacing Lb [m], at a rate of at least fs_min
 * [Hz] (e.g. sky_wfilter_min_rate(SKY_W_D) for the EN 12299 figures).
 * SKY_EPARAM (p), SKY_EINVAL (speed, fs_min, spacings, missing columns, a
 * profile not longer than the axle span, too many samples), SKY_ENOMEM.
 * On error *run is empty; otherwise free it with sky_track_run_free. */
int sky_track_simulate(const sky_params *p, const sky_profile *prof, double La, double Lb,
                       double fs_min, sky_track_run *run, sky_error *err);
void sky_track_run_free(sky_track_run *run);   /* NULL or an empty run: no-op */

#ifdef __cplusplus
}
#endif
#endif

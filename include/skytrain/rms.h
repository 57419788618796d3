/* skytrain — RMS cabin response to random track irregularities.
 *
 * The input chain (docs/spectra.md, docs/model.md): a cross-level spectrum
 * G_Δ(n) [m²/(cycle/m)] — or a vertical one on two independent support tracks,
 * G_Δ = 2 G_v — is turned into bogie roll β = Δz/(2a), averaged over the four
 * axle positions of the two bogies (the planar filter
 * |H_geo(n)|² = cos²(π n L_a) cos²(π n L_b)), and drives the cabin:
 *     σ² = ∫ |H(j 2π v n)|² |H_geo(n)|² G_Δ(n) / (2a)² dn  over the band,
 * plus |H(jΩ)|² |H_geo(1/l)|² β0²/2 for the paper's harmonic line when asked.
 * The comfort figures weight the acceleration PSD at the temporal frequency
 * f = v n: |Wd(f)|² for acc_wd, Sperling's B_y(f)² for wz, and a chosen
 * weighting for acc_w.  The integrals are computed by globally adaptive
 * Gauss–Kronrod (10/21-point) quadrature to a relative tolerance of 1e-12 for
 * every output at once, with the cabin resonance as a breakpoint.
 */
#ifndef SKYTRAIN_RMS_H
#define SKYTRAIN_RMS_H

#include <stddef.h>
#include "params.h"
#include "spectrum.h"
#include "weighting.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sky_periodic {
    SKY_PERIODIC_NONE = 0,   /* the spectrum alone                        */
    SKY_PERIODIC_ADD = 1,    /* the spectrum plus the paper's harmonic    */
    SKY_PERIODIC_ONLY = 2    /* the paper's harmonic alone                */
} sky_periodic;

typedef struct sky_track_input {
    const sky_spectrum *spectrum; /* NULL only with SKY_PERIODIC_ONLY           */
    double gain;                  /* G_Δ = gain · G: 2 vertical, 1 cross-level  */
    double nmin, nmax;            /* band [cycles/m]                            */
    double axle_spacing;          /* L_a [m]; 0 turns the factor off            */
    double bogie_spacing;         /* L_b [m]; 0 turns the factor off            */
    sky_periodic periodic;
    sky_weighting weighting;      /* for sky_rms.acc_w (SKY_W_NONE: = acc)     */
} sky_track_input;

/* Defaults: gain from the spectrum's quantity, its own band, L_a = 2 m,
 * L_b = 6 m (the paper's l and 3l), no periodic line.  SKY_EINVAL for an
 * alignment or gauge spectrum (they do not roll the bogie). */
int sky_track_input_init(sky_track_input *in, const sky_spectrum *s, sky_error *err);

/* The G_Δ multiplier for a spectrum of quantity q: 2 (vertical), 1
 * (cross-level); SKY_EINVAL otherwise. */
int sky_quantity_gain(sky_quantity q, double *gain, sky_error *err);

/* |H_geo(n)|² = cos²(π n L_a) cos²(π n L_b) (a zero spacing contributes 1). */
double sky_geo_filter2(double n, double La, double Lb);

/* RMS values of the cabin response. */
typedef struct sky_rms {
    double acc;    /* CG lateral acceleration                         [m/s²] */
    double phi;    /* cabin angle                                     [rad]  */
    double yc;     /* CG lateral displacement y_c                     [m]    */
    double acc_wd; /* Wd-weighted CG lateral acceleration (EN 12299)  [m/s²] */
    double wz;     /* Sperling's lateral ride index Wz: (2·10⁴ ∫ B_y(f)² G_a(f) df)^0.15 [-] */
    double acc_w;  /* acceleration weighted with sky_track_input.weighting [m/s²] */
} sky_rms;

/* The lightest damping ratio sky_rms_eval integrates when the cabin
 * resonance n = ω0/(2π v) lies in the band (the RMS grows as D^-1/2). */
#define SKY_RMS_MIN_DAMPING 1e-8
/* The smallest nonzero RMS sky_rms_eval (and the comfort map) gives,
 * 2^-508 ≈ 1.2e-153: below it the variance (2^-1016) comes within 6 binades
 * of the subnormal doubles, where its terms lose digits (rms_phi at
 * g = 1e306 was wrong from the 10th digit), and the output is refused
 * (SKY_ERANGE) rather than printed wrong. */
#define SKY_RMS_TINY 0x1p-508

/* The RMS response at the speed in p.  An undamped cabin (D = 0) whose
 * resonance lies in the band (ends included) gives +INFINITY in every output
 * (the integrand has a non-integrable double pole there); at speed 0 the
 * excitation is static: acc, phi, acc_wd, wz, acc_w are 0 and yc is the
 * static b·β over standing positions (H_ycβ(0) = b).  Below 1e-3 the
 * resonance peak is integrated with a rounding-smooth denominator.  Errors:
 * SKY_EPARAM, SKY_EINVAL (band not inside the spectrum's domain, inverted,
 * or <= 0; negative spacing), SKY_EDOMAIN (0 < D < SKY_RMS_MIN_DAMPING with
 * the resonance in the band, within 1e-3 relative), SKY_EQUAD (tolerance
 * not reached), SKY_ENOMEM. */
int sky_rms_eval(const sky_params *p, const sky_track_input *in, sky_rms *out, sky_error *err);

/* The same chain for a discrete (e.g. Welch) spectrum of the cross-level:
 * σ² = Σ_k |H(j2πv n_k)|² |H_geo(n_k)|² G_k Δn / (2a)², over the bins with
 * nmin <= n_k <= nmax (the DC bin, n = 0, never counts). */
int sky_rms_discrete(const sky_params *p, const double *n, const double *G, size_t count,
                     double dn, double nmin, double nmax, double La, double Lb,
                     sky_weighting w, sky_rms *out, sky_error *err);

/* Sperling's Wz from the integral I = ∫ B_y(f)² G_a(f) df [(m/s²)²]:
 * (2·10⁴ I)^0.15, formed as 2·10⁴^0.15 · I^0.15 where 2·10⁴ I would
 * overflow (the same bits elsewhere); +inf for I = +inf. */
double sky_wz(double integral);
/* The response to two independent excitations together: variances add (Wz
 * through its integral, Wz^(1/0.15)/2·10⁴).  sum may alias a or b. */
void sky_rms_combine(const sky_rms *a, const sky_rms *b, sky_rms *sum);

#ifdef __cplusplus
}
#endif
#endif

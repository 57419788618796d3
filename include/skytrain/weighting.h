/* skytrain — ride-comfort frequency weightings (ISO 2631-1, ISO 2631-4,
 * EN 12299, as specified in ISO 8041) and Sperling's weighting.
 *
 * Each ISO weighting is the product of analog stages (s = j2πf, ω_i = 2πf_i):
 * band-limiting high- and low-pass, acceleration–velocity transition and
 * upward step; constants from ISO 8041-1 Table 3, listed in docs/comfort.md.
 *
 * The analog part evaluates those transfer functions exactly.  The digital
 * part (sky_wfilter) realises them as cascades of second-order sections for
 * signals sampled at fs, designed so that |H_d(f)| stays within the ISO 8041
 * tolerances (Table 5) of |W(f)| at every frequency 0 < f < fs/2; see
 * docs/comfort.md, "Digital weighting filters".
 */
#ifndef SKYTRAIN_WEIGHTING_H
#define SKYTRAIN_WEIGHTING_H

#include <complex.h>
#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sky_weighting {
    SKY_W_NONE = 0,   /* unweighted: W = 1                                  */
    SKY_W_B = 1,      /* Wb: vertical, rail vehicles (ISO 2631-4, EN 12299) */
    SKY_W_C = 2,      /* Wc: seat back                                      */
    SKY_W_D = 3,      /* Wd: horizontal x, y                                */
    SKY_W_K = 4       /* Wk: vertical z (ISO 2631-1)                        */
} sky_weighting;

/* "none", "wb", "wc", "wd", "wk"; parse returns -1 if unknown (case is ignored). */
const char *sky_weighting_name(sky_weighting w);
int sky_weighting_parse(const char *s);

/* The analog weighting W(j2πf) at f [Hz] (f >= 0; W(0) = 0 for the ISO ones).
 * A negative f gives the complex conjugate (W is real-coefficient); a
 * non-finite f or an unknown w gives NaN. */
double complex sky_weighting_eval(sky_weighting w, double f);
/* |W(j2πf)|², cheaper. */
double sky_weighting_mag2(sky_weighting w, double f);

/* Sperling's weighting: B_z(f) (vertical) or B_y(f) = 1.25 B_z(f) (lateral),
 * B_z(f) = 0.588 sqrt((1.911 f² + (0.25 f²)²) / ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²)).
 * Even in f; NaN for a non-finite f. */
double sky_sperling_B(double f, int lateral);

/* ------------------------------------------------------------- tolerances */

/* ISO 8041-1 Table 5 limits on |H|/|W| − 1 for Wb, Wc, Wd and Wk (they share
 * the Table 4 transition frequencies ft1..ft4 = 10^-0.6, 10^-0.2, 10^1.8,
 * 10^2.2 Hz): +12 %/−11 % for ft2 <= f <= ft3, +26 %/−21 % for ft1 < f < ft2
 * and ft3 < f < ft4, +26 % and no lower limit (−100 %) for f <= ft1 and
 * f >= ft4.  *lower and *upper receive the fractions (e.g. −0.11, 0.12). */
void sky_weighting_tolerance(double f, double *lower, double *upper);

/* --------------------------------------------------------- digital filters */

/* Sample rates accepted by sky_wfilter_create for an ISO weighting:
 * fs >= 2 f2 = 200 Hz (the sampled band must reach the 100 Hz band limit;
 * docs/comfort.md gives the reasoning; 1e-9 below it counts as 200 Hz, the
 * rate comfort reads back from printed times) and fs <= 1e5 Hz (the high-pass poles
 * approach z = 1 as 1 − r ≈ 1.78/fs, and rounding in the recursion grows as
 * fs²: 3e-8 of the output at 1e5 Hz).  SKY_W_NONE takes any finite fs > 0. */
#define SKY_WFILTER_MAX_RATE 1e5
double sky_wfilter_min_rate(sky_weighting w);

/* A digital weighting filter with its running state (one per signal; not to
 * be shared between threads).  The design (per analog stage: poles mapped
 * by z = e^{sT}, finite zeros likewise, extra zeros placed to cancel the
 * (f/fs)² term of the magnitude error, the low-pass's also to match the
 * analog magnitude at fs/2, plus a one-sample delay that keeps the phase
 * close to the analog one) is checked in sky_wfilter_create against Table 5
 * on a dense grid over 0 < f < fs/2.
 * SKY_EINVAL: unknown w, fs not finite or outside the accepted rates (the
 * message names the minimum rate rule); SKY_EDOMAIN if the check fails
 * (never seen for the accepted rates); SKY_ENOMEM. */
typedef struct sky_wfilter sky_wfilter;
int sky_wfilter_create(sky_weighting w, double fs, sky_wfilter **out, sky_error *err);
void sky_wfilter_destroy(sky_wfilter *f);              /* NULL is a no-op */

/* Zero state (as after create). */
void sky_wfilter_reset(sky_wfilter *f);
/* The steady state of a constant input x0 held forever: the output then
 * starts at W(0)·x0 = 0 (ISO) with no start-up transient from an offset. */
void sky_wfilter_prime(sky_wfilter *f, double x0);
/* Filter n samples, continuing from the current state; y may equal x (in
 * place).  Any chunking of a signal gives the same output bit for bit.  A
 * non-finite input propagates into the state until reset or prime. */
void sky_wfilter_run(sky_wfilter *f, const double *x, double *y, size_t n);

/* The digital frequency response H_d(e^{j2πf/fs}) at f [Hz], including the
 * delay; NaN for a non-finite f. */
double complex sky_wfilter_response(const sky_wfilter *f, double freq);

sky_weighting sky_wfilter_weighting(const sky_wfilter *f);
double sky_wfilter_rate(const sky_wfilter *f);
/* The design check's result: the largest fraction of the Table 5 tolerance
 * used over 0 < f < fs/2 (< 1 means inside), and where (*at_hz, may be NULL). */
double sky_wfilter_worst(const sky_wfilter *f, double *at_hz);
/* The cascade: nsections second-order sections b[0..2], a[0..2] (a[0] = 1),
 * y[n] = Σ b_i x[n−i] − Σ_{i>=1} a_i y[n−i], followed by delay() samples of
 * pure delay.  section(): SKY_EINVAL for k >= nsections. */
size_t sky_wfilter_nsections(const sky_wfilter *f);
int sky_wfilter_section(const sky_wfilter *f, size_t k, double b[3], double a[3]);
size_t sky_wfilter_delay(const sky_wfilter *f);

#ifdef __cplusplus
}
#endif
#endif

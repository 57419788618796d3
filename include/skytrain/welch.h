/* skytrain — Welch power spectral density estimates with FFTW.
 *
 * Numbers equal scipy.signal.welch(x, fs, window, nperseg, noverlap,
 * detrend, return_onesided=True, scaling='density', average) with the
 * periodic (fftbins=True) windows scipy uses.  Plan/execute: the plan holds
 * the FFTW r2c plan, the window and its normalisation, made once; the
 * estimator takes the signal in chunks of any size, so memory is
 * O(nperseg) whatever the signal length (median averaging keeps every
 * segment's periodogram: O(segments × nperseg)).
 */
#ifndef SKYTRAIN_WELCH_H
#define SKYTRAIN_WELCH_H

#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sky_window { SKY_WIN_HANN, SKY_WIN_HAMMING, SKY_WIN_BLACKMAN, SKY_WIN_BOXCAR } sky_window;
typedef enum sky_detrend { SKY_DETREND_NONE, SKY_DETREND_CONSTANT, SKY_DETREND_LINEAR } sky_detrend;
typedef enum sky_average { SKY_AVG_MEAN, SKY_AVG_MEDIAN } sky_average;

/* Names as scipy spells them ("hann", "constant", "mean", …); parse: -1 if unknown. */
const char *sky_window_name(sky_window w);
int sky_window_parse(const char *s);
const char *sky_detrend_name(sky_detrend d);
int sky_detrend_parse(const char *s);
const char *sky_average_name(sky_average a);
int sky_average_parse(const char *s);

typedef struct sky_welch_config {
    size_t nperseg;     /* segment length, >= 2                          */
    size_t noverlap;    /* < nperseg; scipy's default is nperseg/2       */
    sky_window window;
    sky_detrend detrend;
    sky_average average;
    double fs;          /* sampling frequency: 1/Δx [samples/m] for a profile */
} sky_welch_config;

/* nperseg 256, noverlap 128, hann, constant, mean, fs 1 — scipy's defaults. */
sky_welch_config sky_welch_default(void);

typedef struct sky_welch_plan sky_welch_plan;
/* SKY_EINVAL naming the bad field; SKY_ENOMEM. */
int sky_welch_plan_create(const sky_welch_config *cfg, sky_welch_plan **out, sky_error *err);
void sky_welch_plan_destroy(sky_welch_plan *p);    /* NULL is a no-op */
/* Change fs, which only sky_welch_result and sky_welch_freqs use, so it
 * may be set after the samples were pushed (a streamed profile's step is
 * known only at its end); the result is the same bit for bit as with a plan
 * made with that fs.  Not while estimators of the plan are in a result call.
 * SKY_EINVAL unless fs is finite and > 0. */
int sky_welch_plan_set_fs(sky_welch_plan *p, double fs, sky_error *err);
/* nperseg/2 + 1 one-sided frequencies; freq[k] = k fs / nperseg. */
size_t sky_welch_nfreq(const sky_welch_plan *p);
void sky_welch_freqs(const sky_welch_plan *p, double *freq);

/* One running estimate of one signal (not shared between threads; several
 * estimators may use one plan concurrently). */
typedef struct sky_welch sky_welch;
int sky_welch_create(const sky_welch_plan *p, sky_welch **out, sky_error *err);
void sky_welch_destroy(sky_welch *w);              /* NULL is a no-op */
/* Feed n more samples (any chunking gives the same result bit for bit). */
int sky_welch_push(sky_welch *w, const double *x, size_t n, sky_error *err);
/* Segments completed so far. */
size_t sky_welch_segments(const sky_welch *w);
/* The PSD into psd[nfreq] [units²/(unit of fs)]; SKY_EINVAL if fewer than
 * nperseg samples were pushed ("need at least N samples for one segment"). */
int sky_welch_result(const sky_welch *w, double *psd, sky_error *err);

/* One call: plan, push all of x, result, destroy. */
int sky_welch_estimate(const sky_welch_config *cfg, const double *x, size_t n, double *psd,
                       sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

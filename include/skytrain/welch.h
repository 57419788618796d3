/* skytrain — Welch power spectral density estimates with FFTW.
 *
 * Numbers equal scipy.signal.welch(x, fs, window, nperseg, noverlap,
 * detrend, return_onesided=True, scaling='density', average) with the
 * periodic (fftbins=True) windows scipy uses.  Plan/execute: the plan holds
 * the FFTW r2c plan, the window and its normalisation, made once; the
 * estimator takes the signal in chunks of any size, so memory is
 * O(nperseg) whatever the signal length (median averaging keeps every
 * segment's periodogram: O(segments × nperseg)).  Also: cross-spectra of a
 * pair (scipy.signal.csd), coherence and the H1/H2 transfer-function
 * estimates (docs/system-id.md), and restarts for records in pieces.
 */
#ifndef SKYTRAIN_WELCH_H
#define SKYTRAIN_WELCH_H

#include <complex.h>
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
/* Drop the samples of the incomplete segment, so that the next sample pushed
 * starts a new run of segments: for a record split into pieces (by long
 * gaps), each piece pushed after a restart.  The result averages every
 * complete segment of every piece (the mean: Σ_pieces n_p P_p / Σ n_p, with
 * P_p scipy's estimate of piece p from its n_p segments; the median: over the
 * segments of all pieces).  Segments never straddle a restart. */
void sky_welch_restart(sky_welch *w);
/* The PSD into psd[nfreq] [units²/(unit of fs)]; SKY_EINVAL if fewer than
 * nperseg samples were pushed ("need at least N samples for one segment"). */
int sky_welch_result(const sky_welch *w, double *psd, sky_error *err);

/* Cross-spectral estimate of a pair of signals x, y sampled together, with
 * the plan's configuration:
 *     Pxy[k] = c_k · avg_s conj(X_s[k]) Y_s[k] / (fs Σ w²),
 * scipy.signal.csd's convention (for y = h * x, Pxy/Pxx → H), and the two
 * auto-spectra Pxx, Pyy as sky_welch gives them.  Each signal is detrended
 * and windowed by itself.  Averages: the mean, or — as scipy does it — the
 * medians of Re Pxy and of Im Pxy taken separately (and of Pxx, Pyy), each
 * divided by the median bias.  Memory O(nperseg) for the mean, 4 segments ×
 * nfreq doubles per segment for the median.  Any chunking gives the same
 * bits; restart as sky_welch_restart. */
typedef struct sky_welch_pair sky_welch_pair;
int sky_welch_pair_create(const sky_welch_plan *p, sky_welch_pair **out, sky_error *err);
void sky_welch_pair_destroy(sky_welch_pair *w);    /* NULL is a no-op */
/* Feed n more samples of each signal: x[i] and y[i] belong to the same point. */
int sky_welch_pair_push(sky_welch_pair *w, const double *x, const double *y, size_t n, sky_error *err);
void sky_welch_pair_restart(sky_welch_pair *w);
size_t sky_welch_pair_segments(const sky_welch_pair *w);
/* Pxx, Pyy [units²/(unit of fs)] and Pxy [x-unit·y-unit/(unit of fs)], each
 * nfreq long.  SKY_EINVAL as sky_welch_result; SKY_ENOMEM (2·nfreq doubles). */
int sky_welch_pair_result(const sky_welch_pair *w, double *pxx, double *pyy, double complex *pxy,
                          sky_error *err);

/* Magnitude-squared coherence |Pxy|²/(Pxx Pyy) per bin, in [0, 1]
 * (scipy.signal.coherence from mean estimates; NaN where Pxx or Pyy is 0). */
void sky_welch_coherence(const double *pxx, const double *pyy, const double complex *pxy, size_t nf,
                         double *coh);
/* Transfer-function estimates from x (input) to y (output), as MATLAB's
 * tfestimate: H1 = Pxy/Pxx (unbiased by noise on y), H2 = Pyy/Pyx with
 * Pyx = conj(Pxy) (unbiased by noise on x); H2/H1 = 1/coherence.  Either
 * output may be NULL.  Bins with Pxx = 0 give a non-finite H1; where Pxy
 * is exactly 0, H2 is undefined and set to NaN + NaN i (Pyy/0 is no
 * estimate: tfestimate leaves those cells empty). */
void sky_tfestimate(const double *pxx, const double *pyy, const double complex *pxy, size_t nf,
                    double complex *h1, double complex *h2);

/* One call: plan, push all of x, result, destroy. */
int sky_welch_estimate(const sky_welch_config *cfg, const double *x, size_t n, double *psd,
                       sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

/* skytrain — ride comfort from acceleration time signals and spectra.
 *
 * EN 12299 standard method (EN 12299, the simplified method): weight x and y
 * with Wd and z with Wb (digital filters, weighting.h); RMS over consecutive
 * 5 s windows; a_X95, a_Y95, a_Z95 = the 95th percentiles of those values;
 * N_MV = 6 sqrt(a_X95² + a_Y95² + a_Z95²); a lateral-only model gives the
 * lateral contribution 6·a_Y95.  Accelerations in m/s².
 *
 * Sperling's ride index: Wz = (2 ∫ (100 B(f))² G_a(f) df)^0.15 with G_a the
 * one-sided acceleration PSD [(m/s²)²/Hz] and B = B_y (lateral: x, y) or B_z
 * (vertical: z) of weighting.h; from a time signal, G_a is a Welch estimate
 * (sky_sperling_welch_config).
 *
 * Everything streams: a signal is pushed in chunks of any size and memory is
 * O(1) in its length (one value per 5 s window, one Welch segment).
 * docs/comfort.md has the formulas, sources and settings.
 */
#ifndef SKYTRAIN_COMFORT_H
#define SKYTRAIN_COMFORT_H

#include <stddef.h>
#include "error.h"
#include "weighting.h"
#include "welch.h"

#ifdef __cplusplus
extern "C" {
#endif

/* EN 12299 window length [s] and percentile [%]. */
#define SKY_COMFORT_WINDOW_S 5.0
#define SKY_COMFORT_PERCENTILE 95.0

typedef enum sky_axis { SKY_AXIS_X = 0, SKY_AXIS_Y = 1, SKY_AXIS_Z = 2 } sky_axis;

/* The EN 12299 weighting of an axis: Wd for x and y, Wb for z. */
sky_weighting sky_comfort_weighting(sky_axis a);
/* "x", "y", "z". */
const char *sky_axis_name(sky_axis a);

/* Samples per EN 12299 window at fs: round(5 s · fs), at least 1. */
size_t sky_comfort_window_samples(double fs);

/* The p-th percentile (0 <= p <= 100) of v[0..n) by linear interpolation
 * between order statistics (Hyndman & Fan 1996, definition 7; numpy's
 * default 'linear'): with v sorted, h = (n − 1) p/100,
 * Q = v[⌊h⌋] + (h − ⌊h⌋)(v[⌊h⌋+1] − v[⌊h⌋]).  v is not modified (a copy is
 * sorted).  SKY_EINVAL for n = 0, p outside [0, 100] or a NaN in v;
 * SKY_ENOMEM. */
int sky_percentile(const double *v, size_t n, double p, double *out, sky_error *err);

/* N_MV = 6 sqrt(ax95² + ay95² + az95²). */
double sky_comfort_nmv(double ax95, double ay95, double az95);

/* --------------------------------------------------- one axis, streaming */

/* Weighting filter (primed with the first sample, so an offset such as
 * gravity gives no start-up transient), weighted RMS of everything pushed and
 * the RMS of each complete 5 s window (consecutive, not overlapping; a
 * trailing partial window is left out). */
typedef struct sky_comfort_axis sky_comfort_axis;
/* SKY_EINVAL / SKY_EDOMAIN from sky_wfilter_create (rate below the minimum,
 * …); SKY_ENOMEM. */
int sky_comfort_axis_create(sky_weighting w, double fs, sky_comfort_axis **out, sky_error *err);
void sky_comfort_axis_destroy(sky_comfort_axis *a);             /* NULL is a no-op */
/* Feed n samples [m/s²]; any chunking gives the same results bit for bit.
 * SKY_EINVAL for a non-finite sample (naming its index in the stream);
 * SKY_ENOMEM. */
int sky_comfort_axis_push(sky_comfort_axis *a, const double *x, size_t n, sky_error *err);
size_t sky_comfort_axis_samples(const sky_comfort_axis *a);
/* Weighted RMS over all samples pushed [m/s²] (NaN before the first). */
double sky_comfort_axis_rms(const sky_comfort_axis *a);
/* The 5 s window values so far: count and a pointer valid until the next push. */
size_t sky_comfort_axis_windows(const sky_comfort_axis *a);
const double *sky_comfort_axis_series(const sky_comfort_axis *a);
/* The 95th percentile of the window values; SKY_EDOMAIN if there is no
 * complete window yet ("needs at least 5 s"). */
int sky_comfort_axis_a95(const sky_comfort_axis *a, double *a95, sky_error *err);

/* One call for a signal in memory: the weighted RMS, the window values into
 * series (room for n / sky_comfort_window_samples(fs) values; may be NULL),
 * their count, and a95 (NaN when there is no complete window — not an error
 * here).  Errors as above. */
typedef struct sky_comfort_axis_result {
    double rms;       /* weighted RMS over the whole signal [m/s²]        */
    double a95;       /* 95th percentile of the 5 s values [m/s²]         */
    size_t nwin;      /* complete 5 s windows                             */
} sky_comfort_axis_result;
int sky_comfort_signal(sky_weighting w, double fs, const double *x, size_t n, double *series,
                       sky_comfort_axis_result *res, sky_error *err);

/* --------------------------------------------------------------- Sperling */

/* Wz from a one-sided acceleration PSD tabulated at increasing frequencies
 * freq[0..n) [Hz] (psd in (m/s²)²/Hz): the integral by the trapezoidal rule
 * over the table.  SKY_EINVAL for n < 2, frequencies not increasing or
 * negative, or a negative or non-finite PSD value. */
int sky_sperling_wz_psd(const double *freq, const double *psd, size_t n, int lateral, double *wz,
                        sky_error *err);

/* The Welch settings used for Wz from n samples at fs: Hann window, segments
 * of nperseg = the power of two nearest to 10 s of samples (frequency
 * resolution ≈ 0.1 Hz), but at most the largest power of two <= n (and at
 * least 2), 50 % overlap, constant detrend, mean of the segments. */
sky_welch_config sky_sperling_welch_config(double fs, size_t n);

/* Wz of a time signal x[0..n) [m/s²] sampled at fs: its Welch PSD with the
 * settings above, then sky_sperling_wz_psd.  SKY_EINVAL for fs not > 0 or
 * n < 2; SKY_ENOMEM. */
int sky_sperling_wz_signal(const double *x, size_t n, double fs, int lateral, double *wz, sky_error *err);

/* ----------------------------------------------- recorded accelerations */

/* CSV: a header t_s, then one or more of ax, ay, az (any order, each once;
 * surrounding blanks and double quotes ignored), values in s and m/s²;
 * other columns whose names end in a unit suffix that is not an
 * acceleration's (_m, _mm, _cm, _km, _s, _ms, _mps, _kmh, _rad, _mrad,
 * _radps, _deg, _degps, _hz; e.g. simulate --track's phi_rad, y_cg_m) are
 * skipped, unread;
 * blank lines and lines starting with '#' are skipped; LF or CRLF; an
 * optional UTF-8 byte-order mark.  Every error names FILE:LINE: a missing or
 * unknown column, a row with the wrong number of fields, an empty,
 * non-numeric (strtod decimal syntax only), NaN, infinite or overflowing
 * value, a time that does not increase, a step that differs from the nominal
 * one by more than the print rounding of the four time stamps involved
 * (half a unit in the last printed digit of each) plus 1e-6 of the step (an
 * irregular step or a gap), fewer than 2 rows.  The nominal step is 1/fs when
 * the caller gives fs > 0, otherwise the first step; the rate used is then
 * (n − 1)/(t_last − t_0).  The file is read twice (check, then data), so
 * memory does not grow with its length; it must be a regular file. */
typedef struct sky_accel_info {
    size_t n;              /* data rows                                   */
    double t0, t_last;     /* first and last time [s]                     */
    double fs;             /* sample rate [Hz]                            */
    int has[3];            /* ax, ay, az present                          */
    size_t last_line;      /* line number of the last data row            */
} sky_accel_info;

typedef struct sky_accel_reader sky_accel_reader;
/* Check the whole file (pass 1).  SKY_EIO (cannot open/read), SKY_EPARSE
 * ("FILE:LINE: what"), SKY_EINVAL (fs given but not finite or < 0), SKY_ENOMEM. */
int sky_accel_open(const char *path, double fs, sky_accel_reader **out, sky_error *err);
const sky_accel_info *sky_accel_reader_info(const sky_accel_reader *r);
/* The next up to max rows (pass 2): x[a][k] for each present axis a (the
 * pointers of absent axes are not used and may be NULL); *got = 0 at the end. */
int sky_accel_read(sky_accel_reader *r, double *const x[3], size_t max, size_t *got, sky_error *err);
void sky_accel_close(sky_accel_reader *r);                    /* NULL is a no-op */

/* All comfort figures of an acceleration CSV. */
typedef struct sky_comfort_report {
    sky_accel_info info;
    double window_s;         /* actual window length: samples/fs [s]       */
    size_t nwin;             /* complete 5 s windows                       */
    double rms[3];           /* weighted RMS per axis (NaN where absent)    */
    double a95[3];           /* 95th percentile of the window values        */
    double wz[3];            /* Sperling Wz (x, y lateral; z vertical)      */
    double nmv;              /* N_MV, NaN unless all three axes are present */
    double lateral;          /* 6·a_Y95, NaN without ay                     */
    double *series[3];       /* nwin window values per present axis, else NULL */
    sky_welch_config welch;  /* the settings behind wz                      */
} sky_comfort_report;

/* Read path (fs as for sky_accel_open) and evaluate every axis present.
 * Errors of the reader and the filters, the latter prefixed "FILE: ";
 * SKY_EDOMAIN "FILE:LINE: only … s of data …" when there is no complete 5 s
 * window. */
int sky_comfort_file(const char *path, double fs, sky_comfort_report **out, sky_error *err);
void sky_comfort_report_destroy(sky_comfort_report *r);       /* NULL is a no-op */

#ifdef __cplusplus
}
#endif
#endif

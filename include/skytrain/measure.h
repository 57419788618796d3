/* skytrain — measured data in one pass: a profile or signal file streamed
 * into Welch estimates.
 *
 * The pipeline `skytrain psd`, `rms --profile`, `map --profile`, `csd` and
 * `tfestimate` share: open the file (sky_profile_open_opts: units, gaps,
 * jitter, separators), pick the series by name (any case), push them block
 * by block into Welch estimators (memory independent of the file's length),
 * restart the segmentation at every long gap so that the estimate averages
 * the segments of every piece, and set fs = 1/dx (or 1/dt for a time axis)
 * once the step is known.  The series are
 *   - every signal column, or the named ones (PSDs);
 *   - the cross-level Δz: the named column, the difference of two named
 *     columns, or by default the column "crosslevel" or "left" − "right"
 *     (one PSD; what the cabin model's bogie roll needs);
 *   - a pair x, y (the cross-spectrum, for csd and tfestimate).
 * The numbers are those of sky_welch on the same samples.
 *
 * Costs before the first result: the header (linear in its columns); the
 * blocks of rows hold only the columns the series use, at most 64 MB
 * (65536 rows or a segment's worth, fewer for many columns; only the rows
 * read touch it); the Welch plan and estimators (memory about nperseg per
 * series) are made only after the first block is read, and not at all when
 * the record cannot fill one segment: a regular file whose size cannot hold
 * nperseg samples (sky_profile_reader_bound) is read on without them, for
 * the errors in its rows, and then refused; so is a record, from a pipe
 * too, whose first block is all of it.  Only a pipe's record longer than
 * the 64 MB block and shorter than a segment still makes them.
 */
#ifndef SKYTRAIN_MEASURE_H
#define SKYTRAIN_MEASURE_H

#include <complex.h>
#include <stddef.h>
#include "error.h"
#include "profile.h"
#include "welch.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sky_measure_kind {
    SKY_MEASURE_COLUMNS = 0,     /* a PSD per column (columns, or all when ncolumns = 0) */
    SKY_MEASURE_CROSSLEVEL = 1,  /* one PSD of Δz (columns: none, Δz, or left and right) */
    SKY_MEASURE_PAIR = 2         /* the cross-spectrum of columns[0] (x) and columns[1] (y) */
} sky_measure_kind;

typedef struct sky_measure_request {
    sky_measure_kind kind;
    const char *const *columns;  /* names, matched as sky_profile_reader_find does */
    size_t ncolumns;
    sky_welch_config welch;      /* its fs is replaced by 1/step */
    sky_profile_options profile; /* series mode, gap limit */
    /* called every 2^20 rows with the rows read so far (may be NULL) */
    void (*progress)(size_t rows, void *ctx);
    void *progress_ctx;
} sky_measure_request;

/* SKY_MEASURE_COLUMNS of every column, scipy's Welch defaults, the reader's
 * default options, no progress callback. */
sky_measure_request sky_measure_default(void);

typedef struct sky_measure sky_measure;

/* Run the pipeline on path ("-" or /dev/stdin for standard input).  Errors:
 * the reader's (SKY_EIO, SKY_EPARSE "FILE:LINE: what"), SKY_EPARSE "FILE:LINE:
 * no column 'NAME' (columns: …)" naming the header line, SKY_EINVAL for
 * fewer samples than one segment ("FILE: N samples, fewer than one segment
 * (--nperseg P)") or a bad request (the Welch settings are checked when the
 * plan is made, after the first block), SKY_ENOMEM ("FILE: out of memory
 * for a block of R rows of C columns (M MB)" for the block). */
int sky_measure_run(const char *path, const sky_measure_request *req, sky_measure **out, sky_error *err);
void sky_measure_destroy(sky_measure *m);   /* NULL is a no-op */

/* nfreq one-sided frequencies k fs/nperseg: cycles/m on a distance axis, Hz
 * on a time axis. */
size_t sky_measure_nfreq(const sky_measure *m);
const double *sky_measure_freq(const sky_measure *m);
/* The PSDs: one per column, one for Δz, or Pxx and Pyy of a pair [unit²/(unit
 * of fs)]. */
size_t sky_measure_nseries(const sky_measure *m);
const double *sky_measure_psd(const sky_measure *m, size_t i);
/* Each series' name ("crosslevel" for a derived Δz, "left-right" for a
 * difference) and unit (as sky_profile_reader_unit). */
const char *sky_measure_name(const sky_measure *m, size_t i);
const char *sky_measure_unit(const sky_measure *m, size_t i);
/* The cross-spectrum Pxy (scipy.signal.csd's convention) of a pair, else NULL. */
const double complex *sky_measure_csd(const sky_measure *m);
/* The file: its axis, step [m or s], Welch segments averaged, and the
 * reader itself for its stats and notes (valid until destroy). */
sky_profile_axis sky_measure_axis(const sky_measure *m);
double sky_measure_step(const sky_measure *m);
size_t sky_measure_segments(const sky_measure *m);
const sky_profile_reader *sky_measure_reader(const sky_measure *m);

#ifdef __cplusplus
}
#endif

#endif

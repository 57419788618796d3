/* skytrain — measured or synthesised track profiles as CSV.
 *
 * Format (docs/profiles.md): a header row; the first column is the distance
 * x, in m unless its name gives a unit (m, km, cm, mm, ft: "x [km]", "x (km)",
 * "x_km", "distance_m"); then one or more signal columns whose header names a
 * length unit the same ways ("left_mm", "right [m]").  Values are stored in
 * m.  The distance must increase with a uniform step (to 1e-6 of the step,
 * relative: print rounding); blank lines and lines starting with '#' are
 * skipped.  Every error names the file and line.
 */
#ifndef SKYTRAIN_PROFILE_H
#define SKYTRAIN_PROFILE_H

#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sky_profile {
    size_t n;            /* samples per column                         */
    size_t ncols;        /* signal columns (without the distance)      */
    double x0, dx;       /* first distance and step [m]                */
    char **names;        /* ncols column names as in the header, without the unit */
    double *data;        /* ncols × n, column-major: data[c*n + k] [m] */
} sky_profile;

/* Read a whole profile.  SKY_EIO, SKY_EPARSE ("FILE:LINE: what"),
 * SKY_ENOMEM.  Memory: the columns themselves (ncols × n doubles) while
 * growing by doubling, so up to 1.5× that at the peak. */
int sky_profile_read(const char *path, sky_profile **out, sky_error *err);

/* Streaming: a profile of any length in blocks, memory independent of its
 * length (a file, a FIFO or /dev/stdin).  open reads and checks the header;
 * each next call reads up to max more rows, the signal columns in m into
 * cols[c][0..*got), with every check sky_profile_read makes as it goes.
 * *got = 0 means the end, where fewer than two rows in all is an error
 * ("header only: no data rows", "only one data row").  After an error the
 * reader only reports the end.  The same messages as sky_profile_read. */
typedef struct sky_profile_reader sky_profile_reader;
int sky_profile_open(const char *path, sky_profile_reader **out, sky_error *err);

/* What the first column of a file is (sky_axis is taken: comfort.h). */
typedef enum sky_profile_axis { SKY_AXIS_DISTANCE = 0, SKY_AXIS_TIME = 1 } sky_profile_axis;

/* Series mode, for measured signals (cross-spectra, transfer-function
 * estimates): as sky_profile_open, but the first column may also be a time
 * (a unit s or ms, or the name "t" or "time" alone: s), converted to s, and
 * a signal column need not be a length: a length unit (m, km, cm, mm, ft) is
 * converted to m, any other unit ("acc [m/s^2]", "beta_rad") or none ("ay")
 * is kept as it is.  sky_profile_open refuses a time column ("column 1 't_s'
 * is a time, not a distance") and a signal column without a length unit. */
int sky_profile_open_series(const char *path, sky_profile_reader **out, sky_error *err);
/* SKY_AXIS_DISTANCE (x in m) or SKY_AXIS_TIME (t in s). */
sky_profile_axis sky_profile_reader_axis(const sky_profile_reader *r);
/* The unit of signal column c after conversion: "m" for a length, the unit
 * as written otherwise ("m/s^2", "rad"), "" for none; NULL if c is out of
 * range. */
const char *sky_profile_reader_unit(const sky_profile_reader *r, size_t c);
size_t sky_profile_reader_ncols(const sky_profile_reader *r);
/* The line number of the header row (for messages about the columns). */
size_t sky_profile_reader_header_line(const sky_profile_reader *r);
/* Name of signal column c (without its unit), NULL if c is out of range. */
const char *sky_profile_reader_name(const sky_profile_reader *r, size_t c);
int sky_profile_next(sky_profile_reader *r, double *const *cols, size_t max, size_t *got, sky_error *err);
/* So far: first distance x0 [m], step dx = (x_last − x0)/(n − 1) [m] (0
 * before two rows) and rows n; any pointer may be NULL. */
void sky_profile_reader_step(const sky_profile_reader *r, double *x0, double *dx, size_t *n);
void sky_profile_close(sky_profile_reader *r);    /* NULL is a no-op */
void sky_profile_destroy(sky_profile *p);          /* NULL is a no-op */
/* Index of the column with that name (as stored in names), or -1. */
int sky_profile_column(const sky_profile *p, const char *name);

#ifdef __cplusplus
}
#endif
#endif

/* skytrain — measured or synthesised track profiles as CSV.
 *
 * Format (docs/profiles.md): a header row; the first column is the distance
 * x, in m unless its name gives a unit (m, km, cm, mm, ft: "x [km]", "x (km)",
 * "x_km", "distance_m"); then one or more signal columns whose header names a
 * length unit the same ways ("left_mm", "right [m]").  Values are stored in
 * m.  Separators ',', ';' or tab (from the header; decimal commas with ';' or
 * tab).  The distance must increase; the rows are delivered on the uniform
 * grid x0 + k·dx: rows on it (to 1e-6 of a step) as written, a jittered x (up
 * to a quarter step) resampled by linear interpolation, short gaps (empty,
 * NA, NaN, or missing rows) filled, long gaps ending pieces.  Blank lines and
 * lines starting with '#' are skipped.  Every error names the file and line.
 */
#ifndef SKYTRAIN_PROFILE_H
#define SKYTRAIN_PROFILE_H

#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The longest gap (in samples of one column, or missing rows) filled by
 * linear interpolation unless the options say otherwise. */
#define SKY_PROFILE_MAX_GAP 8

/* What a reader did to the file, so far (complete after the end). */
typedef struct sky_profile_stats {
    size_t rows_read;         /* data rows in the file                                   */
    size_t rows_out;          /* samples per column delivered                            */
    size_t gaps_filled;       /* short gaps (runs of missing samples in one column) filled */
    size_t samples_filled;    /* samples filled in them, all columns together            */
    size_t rows_resampled;    /* rows off the uniform grid, interpolated onto it         */
    size_t long_gaps;         /* gaps longer than the limit: each ends a piece           */
    size_t pieces;            /* pieces delivered                                        */
    size_t rows_trimmed;      /* rows dropped at the ends of the record or of a piece    */
    double max_jitter;        /* largest |x − grid point| of a row [m, or s for time]     */
    double max_jitter_frac;   /* the same as a fraction of dx                            */
    double dx;                /* the nominal step [m or s] (set at the end)              */
    double unit_factor;       /* the first column's unit in m or s (1000 for km, 0.001 for mm) */
} sky_profile_stats;

typedef struct sky_profile {
    size_t n;            /* samples per column                         */
    size_t ncols;        /* signal columns (without the distance)      */
    double x0, dx;       /* first distance and step [m]                */
    char **names;        /* ncols column names as in the header, without the unit */
    double *data;        /* ncols × n, column-major: data[c*n + k] [m] */
    sky_profile_stats stats;   /* what the reader did                  */
    size_t nnotes;       /* one-line notes for the user (gaps filled, jitter, mm labelled m…) */
    char **notes;
} sky_profile;

/* Reading options: series mode (see sky_profile_open_series) and the gap
 * limit.  Start from SKY_PROFILE_OPTIONS_INIT. */
typedef struct sky_profile_options {
    int series;          /* 0: a profile over distance; 1: series mode  */
    size_t max_gap;      /* longest gap filled [samples]; 0 fills none   */
} sky_profile_options;
#define SKY_PROFILE_OPTIONS_INIT {0, SKY_PROFILE_MAX_GAP}

/* Read a whole profile.  SKY_EIO, SKY_EPARSE ("FILE:LINE: what"),
 * SKY_ENOMEM.  Short gaps are filled and a jittered x resampled as the
 * stream does (the notes and stats say so); a gap longer than the limit is
 * refused ("FILE:LINE: the record resumes here after a gap longer than
 * ..."), as the whole-file commands need one unbroken record.  Memory: the
 * columns themselves (ncols × n doubles) while growing by doubling, so up to
 * 1.5× that at the peak. */
int sky_profile_read(const char *path, sky_profile **out, sky_error *err);
int sky_profile_read_opts(const char *path, const sky_profile_options *opt, sky_profile **out, sky_error *err);

/* Streaming: a profile of any length in blocks, memory independent of its
 * length (a file, a FIFO or /dev/stdin).  open reads and checks the header;
 * each next call reads up to max more rows, the signal columns in m into
 * cols[c][0..*got), with every check sky_profile_read makes as it goes.
 * *got = 0 means the end, where fewer than two rows in all is an error
 * ("header only: no data rows", "only one data row").  After an error the
 * reader only reports the end.  The same messages as sky_profile_read.
 * A NULL cols[c] skips column c (it is read and checked all the same), so
 * a caller that needs few columns of a wide file holds blocks of those only.
 * Lines hold at most 16 MiB (16777216 bytes) and no NUL byte, each refused
 * at its line as soon as it is read ("line longer than 16777216 bytes",
 * "line contains a NUL byte (byte B of the line): a binary file, not CSV
 * text"), so a binary file or one without line ends costs at most that. */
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
/* (The rows come on the uniform grid x0 + k·dx: short gaps filled, a
 * jittered x resampled, rows dropped at the ends of pieces; the reader holds
 * the first up to 1024 rows to estimate dx, then up to max_gap + 2 rows.) */
/* So far: first distance x0 [m], step dx = (x_last − x0)/(n − 1) [m] (0
 * before two rows) and rows n; any pointer may be NULL. */
void sky_profile_reader_step(const sky_profile_reader *r, double *x0, double *dx, size_t *n);
/* Before any row is read: an upper bound of what the rest of the file can
 * deliver, from its size at open, for checks that should not wait for the
 * rows (a Welch segment longer than the file).  A row takes at least width + 1
 * bytes (an x of one character, every signal field empty, the separators and
 * its LF; the last row may lack the LF), and a piece gives at most
 * (rows − 1)(max_gap + 1) + 1 samples per column (the filled gaps between
 * rows).  Returns 1 with the bytes after the header, that bound on the rows
 * and on the samples per column; 0, with all three SIZE_MAX, when the input
 * is not a regular file (a pipe: no bound).  Any pointer may be NULL. */
int sky_profile_reader_bound(const sky_profile_reader *r, size_t *bytes, size_t *rows, size_t *samples);
/* Open with options (NULL: the defaults of sky_profile_open). */
int sky_profile_open_opts(const char *path, const sky_profile_options *opt, sky_profile_reader **out,
                          sky_error *err);
/* The signal column of that name, matched without regard to case, '_',
 * '-' and blanks ("cross_level", "Cross-Level" find "crosslevel"), or -1. */
long sky_profile_reader_find(const sky_profile_reader *r, const char *name);
/* True after a sky_profile_next call whose rows ended a piece: a gap longer
 * than the limit follows, and the next call starts the next piece (on a new
 * stretch of the same grid).  The last piece ends with the end (*got = 0). */
int sky_profile_reader_piece_end(const sky_profile_reader *r);
/* What the reader did so far (complete once sky_profile_next gave the end). */
void sky_profile_reader_stats(const sky_profile_reader *r, sky_profile_stats *st);
/* Notes for the user, one line each ("FILE: 3 short gaps (5 samples) filled
 * by linear interpolation"), made at the end: 0 before. The library prints
 * nothing; the program shows them. */
size_t sky_profile_reader_nnotes(const sky_profile_reader *r);
const char *sky_profile_reader_note(const sky_profile_reader *r, size_t i);   /* NULL out of range */
void sky_profile_close(sky_profile_reader *r);    /* NULL is a no-op */
void sky_profile_destroy(sky_profile *p);          /* NULL is a no-op */
/* Index of the column with that name (matched as sky_profile_reader_find
 * does), or -1. */
int sky_profile_column(const sky_profile *p, const char *name);

#ifdef __cplusplus
}
#endif
#endif

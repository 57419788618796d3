/* skytrain — private helpers shared by the library's modules. */
#ifndef SKYTRAIN_INTERNAL_H
#define SKYTRAIN_INTERNAL_H

#include <stdio.h>
#include "skytrain.h"

/* The one funnel for raising errors: records code and message in err (if
 * non-NULL) and returns code, so callers write `return sky_fail(err, ...)`. */
int sky_fail(sky_error *err, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Allocation through one door, so a test can fail the k-th call: every
 * allocation the library makes itself goes through these (FFTW's aligned
 * arrays through sky_fftw_malloc, freed with fftw_free). */
void *sky_malloc(size_t n);
void *sky_calloc(size_t count, size_t size);
void *sky_realloc(void *p, size_t n);
char *sky_strdup(const char *s);
void *sky_fftw_malloc(size_t n);
void sky_free(void *p);

/* Fault injection (error.c), for the allocation-failure sweep in
 * tests/test_faults.c.  sky_fault_arm(k), k >= 1: of the resource requests
 * from then on (allocations, FFTW plans, threads, line buffers), the k-th
 * fails; k = 0 disarms.  sky_fault_hit() is the check each such request
 * makes first (1: fail it); it costs one relaxed atomic load when disarmed.
 * sky_fault_count() is the number of requests since arming and
 * sky_fault_fired() whether the failure was delivered.  In a build with
 * -DSKY_FAULT_INJECTION the environment variable SKY_FAULT_ALLOC=k arms the
 * hook at load time, so the program itself can be swept. */
void sky_fault_arm(long k);
int sky_fault_hit(void);
long sky_fault_count(void);
int sky_fault_fired(void);

/* Gauss–Kronrod 10/21 rule on [−1, 1] (QUADPACK qk21): Kronrod nodes ±x[j]
 * (x[10] = 0) with weights wk[j]; the embedded 10-point Gauss rule uses the
 * odd nodes x[1], x[3], …, x[9] with weights wg[0..4]. */
extern const double sky_gk21_x[11], sky_gk21_wk[11], sky_gk21_wg[5];

/* The integrand of sky_quad_adaptive: nout values at each of count points
 * x[k] into out[k*nout .. k*nout+nout); SKY_OK or an error code (recorded in
 * err), which ends the quadrature. */
typedef int (*sky_quad_fn)(void *ctx, const double *x, size_t count, double *out, sky_error *err);

/* Globally adaptive Gauss–Kronrod 10/21 of nout integrands at once over the
 * sorted breakpoints brk[0..nbrk) (one initial panel per interval of
 * positive width): the panel with the largest error relative to its
 * output's running total is bisected (a heap) until every output's error
 * estimate is within rtol of its total (or the total is 0), at most
 * max_bisect times.  total[nout] is the sum over the panels in panel order.
 * Errors: SKY_EDOMAIN (a total not finite: "the RMS integrand is not finite
 * between n = ..."), SKY_EQUAD (max_bisect reached: "quadrature did not reach
 * ..."), the integrand's own, SKY_ENOMEM.  rms.c and model_rms.c use it. */
int sky_quad_adaptive(sky_quad_fn fn, void *ctx, size_t nout, const double *brk, size_t nbrk, double rtol,
                      size_t max_bisect, double *total, sky_error *err);

/* ------------------------------------------------------------ CSV lines
 * The line machinery of the CSV readers (profile.c, comfort.c, spectrum.c),
 * in csv.c.  A line holds at most SKY_CSV_LINE_MAX bytes (not counting its
 * LF; docs/profiles.md says why 16 MiB) and no NUL byte: both are refused
 * as soon as the bytes are read, so a binary file or one without line ends
 * costs at most the limit, not its size.  A line ends in LF or CRLF; line 1
 * may start with a UTF-8 byte-order mark, which is dropped.  Fields are
 * separated by commas; blanks are ' ' and '\t'. */
#define SKY_CSV_LINE_MAX (16u << 20)
#define SKY_CSV_BUF (64u << 10)        /* the read buffer                   */
enum { SKY_CSV_NUL = 1, SKY_CSV_LONG = 2 };   /* sky_csv_reader.bad        */
typedef struct sky_csv_reader {
    const char *path;     /* for messages ("PATH:LINE: ..."); not owned       */
    FILE *f;              /* owned: sky_csv_open opens, sky_csv_close closes;
                             read with read(2) on its descriptor, not stdio   */
    char *line;           /* the current line, NUL-terminated, without its end
                             of line                                          */
    size_t cap;           /* bytes allocated at line                          */
    size_t lineno;        /* 1-based number of the line in `line`; 0 before   */
    size_t header_line;   /* set by sky_csv_header                            */
    char *buf;            /* the read buffer, SKY_CSV_BUF bytes (on first use) */
    size_t bpos, blen;    /* its bytes not yet taken: buf[bpos..blen)         */
    int eof;              /* read(2) gave the end                             */
    int bad;              /* why the last -2: 0 (errno), SKY_CSV_NUL, _LONG   */
    size_t bad_at;        /* NUL: its byte in the line; LONG: 1 if CRs seen   */
    unsigned long long offset;  /* bytes of the file before the next line     */
    long long size;       /* the file's size in bytes if regular, else -1     */
} sky_csv_reader;

/* Open path for reading into r (every other field zero).  Returns 0, or -1
 * with errno from fopen; either way sky_csv_close(r) is then safe. */
int sky_csv_open(sky_csv_reader *r, const char *path);

/* Close the file and free the line buffer (a closed or failed r is fine). */
void sky_csv_close(sky_csv_reader *r);

/* Back to the start of the file: line numbers restart at 1 (and a
 * byte-order mark is dropped again).  Returns 0, or -1 with errno from lseek
 * (then r is unchanged). */
int sky_csv_rewind(sky_csv_reader *r);

/* Read the next line into r->line (lineno counts it).  Returns its length in
 * bytes, -1 at the end of the file, -2 when the line cannot be had: a read
 * error or no memory (errno tells which), a NUL byte or a line longer than
 * SKY_CSV_LINE_MAX (r->bad tells which); sky_csv_read_error words it. */
long sky_csv_next(sky_csv_reader *r);

/* Record the error of a -2 from sky_csv_next (errno still set): SKY_ENOMEM
 * ("PATH:LINE: out of memory reading the line"), SKY_EIO ("PATH:LINE: read
 * error: ..."), or SKY_EPARSE ("PATH:LINE: line contains a NUL byte (byte B
 * of the line): a binary file, not CSV text", "PATH:LINE: line longer than
 * 16777216 bytes ...").  Returns the code. */
int sky_csv_read_error(const sky_csv_reader *r, sky_error *err);

/* sky_csv_next, passing over the lines sky_csv_skipped() skips. */
long sky_csv_next_record(sky_csv_reader *r);

/* Find the header: the first line that is not skipped, in r->line with its
 * number in r->lineno and r->header_line.  Returns SKY_OK, or records and
 * returns sky_csv_read_error's errors or SKY_EPARSE ("empty file", "no
 * header row (only blank or comment lines)", "CR-only line ends ..."). */
int sky_csv_header(sky_csv_reader *r, sky_error *err);

/* Read the next data row (after sky_csv_header) and split it into
 * fields[0..width).  Returns 0 with a row, 1 at the end of the file, or
 * −code after recording the error: sky_csv_read_error's, or SKY_EPARSE
 * ("row has N fields, the header (line H) has width"). */
int sky_csv_row(sky_csv_reader *r, char **fields, size_t width, sky_error *err);

/* Is s a line to skip: empty, blanks only, or a comment ('#' first after
 * blanks)?  1 or 0. */
int sky_csv_skipped(const char *s);

/* Fields in s: one more than its commas (so at least 1). */
size_t sky_csv_count_fields(const char *s);

/* Split s in place at its commas into fields, each NUL-terminated and
 * without surrounding blanks.  Stores the first max into fields[0..max) and
 * returns the count, which may exceed max. */
size_t sky_csv_split(char *s, char **fields, size_t max);
/* The same at another separator (';', a tab). */
size_t sky_csv_split_at(char *s, char sep, char **fields, size_t max);

/* Blanks trimmed from the len bytes at s (not written to): returns the start
 * and writes the trimmed length to *out_len. */
char *sky_csv_trim(char *s, size_t len, size_t *out_len);

/* A field without surrounding double quotes (and the blanks inside them),
 * in place; an unquoted field is returned as it is. */
char *sky_csv_unquote(char *s);

/* sky_csv_number's verdicts. */
enum {
    SKY_CSV_NUMBER = 0,       /* a number, in *out                          */
    SKY_CSV_NOT_NUMBER = 1,   /* empty, not strtod syntax, hex, or trailing text */
    SKY_CSV_NOT_FINITE = 2,   /* NaN or infinite                            */
    SKY_CSV_OVERFLOW = 3      /* finite in writing but beyond a double      */
};

/* The whole of s as one decimal number (strtod syntax; underflow gives
 * strtod's zero or subnormal).  Returns one of the verdicts above; *out is
 * written only for SKY_CSV_NUMBER. */
int sky_csv_number(const char *s, double *out);

/* The band-limited signal z = L − R (R may be NULL: z = L) of n samples at
 * spacing dx, as sky_track_simulate takes a profile (periodic extension after
 * the end rule SKY_TRACK_END_STEPS, harmonics up to 1/(2dx)), evaluated at
 * x + shift [m] for the grid points x = x_0 + i n dx/M, i = i0 … i0+rows−1
 * (M >= n), into z (exact: each harmonic times e^(j2πn shift)), and its time
 * derivatives along x = x_0 + v t into d1, d2 (NULL: not wanted).  track.c;
 * SKY_ENOMEM. */
int sky_track_band_shift(const double *L, const double *R, size_t n, double dx, double shift, double v, size_t M,
                         size_t i0, size_t rows, double *z, double *d1, double *d2, sky_error *err);

/* sky_track_simulate's grid for n samples at dx, speed v > 0, rate at least
 * fs_min, a vehicle reaching `reach` m ahead of and behind its reference
 * point: M points over the period n dx (FFT-friendly, > n, at least the rate
 * rule), the first row i0 and the rows whose whole vehicle is on the record.
 * SKY_EINVAL (too few samples, too many, a record not longer than 2 reach). */
int sky_track_grid(size_t n, double dx, double v, double fs_min, double reach, size_t *M, size_t *i0, size_t *rows,
                   sky_error *err);

/* Check a track input as sky_rms_eval needs it (spacings, weighting, periodic
 * mode, band inside the spectrum's domain, gain) and give the band to
 * integrate over in *nlo, *nhi (untouched for SKY_PERIODIC_ONLY).  rms.c. */
int sky_track_input_check(const sky_track_input *in, double *nlo, double *nhi, sky_error *err);

#endif

/* skytrain — parsers for the values people type: numbers, speeds, lists and
 * ranges.  Each consumes the whole string or fails with SKY_EPARSE and a
 * message quoting the text. */
#ifndef SKYTRAIN_PARSE_H
#define SKYTRAIN_PARSE_H

#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A finite decimal number, optionally written as a fraction "p/q" (so 1/3
 * means a third).  Leading/trailing blanks allowed. */
int sky_parse_double(const char *s, double *out, sky_error *err);

/* A speed: a bare number or one with the suffix "km/h" is km/h, the suffix
 * "m/s" is m/s.  Returns m/s.  Negative speeds are for the validator. */
int sky_parse_speed(const char *s, double *mps, sky_error *err);

/* A positive integer (decimal), at most max. */
int sky_parse_count(const char *s, size_t max, size_t *out, sky_error *err);

/* A comma-separated list of numbers (each as sky_parse_double) into
 * vals[max]; *count receives how many. */
int sky_parse_list(const char *s, double *vals, size_t max, size_t *count,
                   sky_error *err);

/* FROM:TO:STEP, both ends included: values FROM + k·STEP for k = 0 … count−1,
 * the last being TO when (TO−FROM)/STEP is whole to within 1e-9 of a step,
 * otherwise the last value not beyond TO.  STEP must be > 0 and TO >= FROM;
 * FROM:TO alone (or FROM == TO) is allowed with one point when FROM == TO. */
typedef struct sky_range {
    double from, to, step;
    size_t count;
} sky_range;
int sky_parse_range(const char *s, sky_range *r, sky_error *err);
/* The k-th value; the last one is exactly r->to when the range ends on it. */
double sky_range_value(const sky_range *r, size_t k);

/* n points from a to b, both ends exactly included (n >= 2; n = 1 gives a);
 * finite for any finite a, b, even when b − a overflows a double. */
void sky_linspace(double a, double b, size_t n, double *out);
/* The k-th of those points (k < n), the same bits. */
double sky_linspace_at(double a, double b, size_t n, size_t k);
/* n points logarithmically spaced from a to b (> 0), both ends exact. */
void sky_logspace(double a, double b, size_t n, double *out);

#ifdef __cplusplus
}
#endif
#endif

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

/* A set of values as people type them (--speeds, map --vary), in one of
 * three forms:
 *   V or V1,V2,...,Vn  a list: the values as given (each as sky_parse_double),
 *                      strictly increasing, at most SKY_LIST_MAX of them; a
 *                      single value is a list of one;
 *   FROM:TO:STEP       (sky_parse_range) FROM + k*STEP for k = 0 … count−1,
 *                      the last being TO when (TO−FROM)/STEP is whole to within
 *                      1e-9 of a step, otherwise the last value not beyond TO;
 *                      STEP > 0 and TO >= FROM; FROM:TO alone only when
 *                      FROM == TO (one point);
 *   FROM:TO:COUNT      (sky_parse_range_count) COUNT values evenly from FROM to
 *                      TO, both ends exact (sky_linspace; TO < FROM runs down);
 *                      COUNT 1 only when FROM == TO: 2:3:1 would silently be
 *                      just 2, so it is refused.
 * A text with ':' is a range, any other a list.  Errors are SKY_EPARSE or
 * SKY_ERANGE quoting the text. */
#define SKY_LIST_MAX 256
typedef enum sky_range_kind { SKY_RANGE_STEP = 0, SKY_RANGE_COUNT = 1, SKY_RANGE_LIST = 2 } sky_range_kind;
typedef struct sky_range {
    double from, to;           /* the first and the last value              */
    double step;               /* SKY_RANGE_STEP: the step; else 0          */
    size_t count;              /* how many values (>= 1)                    */
    sky_range_kind kind;
    double list[SKY_LIST_MAX]; /* SKY_RANGE_LIST: the values, count of them */
} sky_range;
/* A list or FROM:TO:STEP. */
int sky_parse_range(const char *s, sky_range *r, sky_error *err);
/* A list or FROM:TO:COUNT with COUNT at most max. */
int sky_parse_range_count(const char *s, size_t max, sky_range *r, sky_error *err);
/* The k-th value (k < count); the first is exactly r->from, the last exactly
 * r->to. */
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

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

static const char *skip_blank(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return s;
}

/* One finite number from s[0..len) (no fraction); 0 on success. */
static int number(const char *s, size_t len, double *out)
{
    char buf[128];
    while (len && (*s == ' ' || *s == '\t')) { s++; len--; }
    while (len && (s[len - 1] == ' ' || s[len - 1] == '\t')) len--;
    if (len == 0 || len >= sizeof buf) return -1;
    memcpy(buf, s, len);
    buf[len] = '\0';
    /* only decimal notation: reject hex floats, "inf", "nan" */
    for (size_t i = 0; i < len; i++) {
        char c = buf[i];
        if (!(isdigit((unsigned char)c) || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-'))
            return -1;
    }
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (end != buf + len || !isfinite(v)) return -1;
    if (errno == ERANGE && fabs(v) > 1.0) return -1; /* overflow; underflow gives 0 or a subnormal */
    *out = v;
    return 0;
}

static int parse_one(const char *s, size_t len, double *out)
{
    const char *slash = memchr(s, '/', len);
    if (!slash) return number(s, len, out);
    double p, q;
    if (number(s, (size_t)(slash - s), &p) || number(slash + 1, len - (size_t)(slash - s) - 1, &q))
        return -1;
    if (q == 0.0) return -1;
    *out = p / q;
    return isfinite(*out) ? 0 : -1;
}

int sky_parse_double(const char *s, double *out, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EPARSE, "missing number");
    if (parse_one(s, strlen(s), out))
        return sky_fail(err, SKY_EPARSE, "'%.60s' is not a finite number", s);
    return SKY_OK;
}

int sky_parse_speed(const char *s, double *mps, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EPARSE, "missing speed");
    size_t len = strlen(s);
    while (len && (s[len - 1] == ' ' || s[len - 1] == '\t')) len--;
    double factor = 1.0 / 3.6;
    if (len >= 4 && strncmp(s + len - 4, "km/h", 4) == 0) len -= 4;
    else if (len >= 3 && strncmp(s + len - 3, "m/s", 3) == 0) { len -= 3; factor = 1.0; }
    double v;
    if (memchr(s, '/', len) || number(s, len, &v))
        return sky_fail(err, SKY_EPARSE, "'%.60s' is not a speed (km/h, or a number with suffix m/s)", s);
    *mps = v * factor;
    return SKY_OK;
}

int sky_parse_count(const char *s, size_t max, size_t *out, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EPARSE, "missing count");
    const char *p = skip_blank(s);
    if (!isdigit((unsigned char)*p))
        return sky_fail(err, SKY_EPARSE, "'%.60s' is not a positive whole number", s);
    errno = 0;
    char *end;
    unsigned long long v = strtoull(p, &end, 10);
    end = (char *)skip_blank(end);
    if (*end || errno == ERANGE)
        return sky_fail(err, SKY_EPARSE, "'%.60s' is not a positive whole number", s);
    if (v == 0 || v > max)
        return sky_fail(err, SKY_ERANGE, "'%.60s' must be between 1 and %zu", s, max);
    *out = (size_t)v;
    return SKY_OK;
}

int sky_parse_list(const char *s, double *vals, size_t max, size_t *count, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EPARSE, "missing list");
    size_t k = 0;
    const char *p = s;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        if (k == max) return sky_fail(err, SKY_ERANGE, "list '%.60s' has more than %zu values", s, max);
        if (parse_one(p, len, &vals[k]))
            return sky_fail(err, SKY_EPARSE, "item %zu of list '%.60s' ('%.*s') is not a finite number",
                            k + 1, s, (int)(len > 40 ? 40 : len), p);
        k++;
        if (!comma) break;
        p = comma + 1;
    }
    *count = k;
    return SKY_OK;
}

/* The list form of a value set: at most SKY_LIST_MAX values, strictly increasing. */
static int parse_value_list(const char *s, const char *form, sky_range *r, sky_error *err)
{
    size_t n = 0;
    sky_error e;
    int rc = sky_parse_list(s, r->list, SKY_LIST_MAX, &n, &e);
    if (rc == SKY_ERANGE)
        return sky_fail(err, rc, "list '%.60s' has more than %d values: give a range %s", s, SKY_LIST_MAX, form);
    if (rc)
        return sky_fail(err, rc, "%s (give a value, a list V1,V2,... or a range %s)", e.msg, form);
    for (size_t k = 1; k < n; k++)
        if (!(r->list[k] > r->list[k - 1]))
            return sky_fail(err, SKY_EPARSE, "list '%.60s' must increase: item %zu (%g) is not above item %zu (%g)",
                            s, k + 1, r->list[k], k, r->list[k - 1]);
    r->kind = SKY_RANGE_LIST;
    r->count = n;
    r->from = r->list[0];
    r->to = r->list[n - 1];
    r->step = 0;
    return SKY_OK;
}

/* One field of a range, named in the error: "range '1e400:2:1': FROM '1e400'
 * is not a finite number". */
static int range_field(const char *s, const char *f, size_t len, const char *what, double *out, sky_error *err)
{
    if (parse_one(f, len, out) == 0) return SKY_OK;
    return sky_fail(err, SKY_EPARSE, "range '%.60s': %s '%.*s' is not a finite number", s, what,
                    (int)(len > 40 ? 40 : len), f);
}

/* FROM:TO[:THIRD] split at the colons; 0, or -1 when the colons are not one or two. */
static int split_range(const char *s, const char **c1, const char **c2)
{
    *c1 = strchr(s, ':');
    *c2 = *c1 ? strchr(*c1 + 1, ':') : NULL;
    return (!*c1 || (*c2 && strchr(*c2 + 1, ':'))) ? -1 : 0;
}

int sky_parse_range(const char *s, sky_range *r, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EPARSE, "missing range");
    if (!strchr(s, ':')) return parse_value_list(s, "FROM:TO:STEP", r, err);
    const char *c1, *c2;
    if (split_range(s, &c1, &c2))
        return sky_fail(err, SKY_EPARSE, "range '%.60s' must be FROM:TO:STEP (or a list V1,V2,...)", s);
    double from, to, step = 0.0;
    int rc;
    if ((rc = range_field(s, s, (size_t)(c1 - s), "FROM", &from, err)) ||
        (rc = range_field(s, c1 + 1, c2 ? (size_t)(c2 - c1 - 1) : strlen(c1 + 1), "TO", &to, err)) ||
        (c2 && (rc = range_field(s, c2 + 1, strlen(c2 + 1), "STEP", &step, err))))
        return rc;
    if (to < from) return sky_fail(err, SKY_ERANGE, "range '%.60s' ends (%g) before it starts (%g)", s, to, from);
    if (!c2) {
        if (to != from)
            return sky_fail(err, SKY_EPARSE, "range '%.60s' needs a STEP (FROM:TO:STEP), or list the values (%g,%g)",
                            s, from, to);
        step = 1.0;
    }
    if (!(step > 0)) return sky_fail(err, SKY_ERANGE, "range '%.60s' needs STEP > 0 (got %g)", s, step);
    double q = (to - from) / step;
    if (!(q < 1e12)) return sky_fail(err, SKY_ERANGE, "range '%.60s' has too many points (%.3g)", s, q + 1);
    double k = floor(q + 1e-9);
    r->kind = SKY_RANGE_STEP;
    r->from = from;
    r->to = to;
    r->step = step;
    r->count = (size_t)k + 1;
    if (fabs(q - k) > 1e-9) r->to = from + k * step; /* ends on the last point not beyond TO */
    return SKY_OK;
}

int sky_parse_range_count(const char *s, size_t max, sky_range *r, sky_error *err)
{
    if (!s) return sky_fail(err, SKY_EPARSE, "missing range");
    if (!strchr(s, ':')) return parse_value_list(s, "FROM:TO:COUNT", r, err);
    const char *c1, *c2;
    if (split_range(s, &c1, &c2) || !c2)
        return sky_fail(err, SKY_EPARSE, "range '%.60s' must be FROM:TO:COUNT (or a list V1,V2,...)", s);
    double from, to;
    int rc;
    if ((rc = range_field(s, s, (size_t)(c1 - s), "FROM", &from, err)) ||
        (rc = range_field(s, c1 + 1, (size_t)(c2 - c1 - 1), "TO", &to, err)))
        return rc;
    size_t count;
    sky_error e;
    rc = sky_parse_count(c2 + 1, max, &count, &e);
    if (rc) return sky_fail(err, rc, "range '%.60s': COUNT %s", s, e.msg);
    if (count == 1 && from != to)
        return sky_fail(err, SKY_EPARSE, "range '%.60s': COUNT 1 gives only FROM = %g, not TO = %g: give COUNT >= "
                        "2 (%g:%g:2 gives both ends), or the one value alone", s, from, to, from, to);
    r->kind = SKY_RANGE_COUNT;
    r->from = from;
    r->to = to;
    r->step = 0;
    r->count = count;
    return SKY_OK;
}

double sky_range_value(const sky_range *r, size_t k)
{
    if (r->kind == SKY_RANGE_LIST) return r->list[k];
    if (r->kind == SKY_RANGE_COUNT) return sky_linspace_at(r->from, r->to, r->count, k);
    if (k + 1 == r->count) return r->to;
    return r->from + (double)k * r->step;
}

double sky_linspace_at(double a, double b, size_t n, size_t k)
{
    if (n <= 1 || k == 0) return a;
    if (k + 1 >= n) return b;
    double h = (b - a) / (double)(n - 1);
    if (isfinite(h)) return a + (double)k * h;
    /* b − a overflows (ends near ±DBL_MAX): the same in halves, scaled back exactly */
    h = (0.5 * b - 0.5 * a) / (double)(n - 1);
    return 2.0 * (0.5 * a + (double)k * h);
}

void sky_linspace(double a, double b, size_t n, double *out)
{
    for (size_t k = 0; k < n; k++) out[k] = sky_linspace_at(a, b, n, k);
}

void sky_logspace(double a, double b, size_t n, double *out)
{
    if (n == 0) return;
    if (n == 1) { out[0] = a; return; }
    double la = log(a), lb = log(b), h = (lb - la) / (double)(n - 1);
    for (size_t k = 0; k < n; k++) out[k] = exp(la + (double)k * h);
    out[0] = a;
    out[n - 1] = b;
}

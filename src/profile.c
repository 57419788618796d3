/* Track profiles as CSV (include/skytrain/profile.h).
 *
 * Format, line by line (any length; LF or CRLF endings; an optional UTF-8
 * byte-order mark at the start of the file):
 *   - blank lines and lines whose first non-blank character is '#' are
 *     skipped anywhere;
 *   - the first other line is the header: comma-separated names (surrounding
 *     blanks and double quotes ignored).  Column 1 is the distance x; it is
 *     in m, or in mm if its name carries a mm unit.  Every further column
 *     names its unit: a name ending in "_m"/"_mm", or containing "[m]",
 *     "[mm]", "(m)" or "(mm)".  The stored name is the name without the unit
 *     ("left_mm" -> "left", "crosslevel [m]" -> "crosslevel");
 *   - every later line is a row with as many comma-separated numbers as the
 *     header has names (surrounding blanks allowed; strtod syntax, decimal
 *     only; NaN, infinities and overflow such as 1e400 are refused, underflow
 *     is zero).  Values are converted to m (mm / 1000).
 *   - x increases strictly with a uniform step: every step equals the first
 *     to 1e-6 of it, relative (allowing for print rounding); at least two
 *     rows.  The stored step is (x_last − x_0)/(n − 1).
 * Errors: SKY_EIO when the file cannot be opened or read, SKY_EPARSE for
 * everything else, each as "FILE:LINE: what" (the first error only).
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"
#include "skytrain/profile.h"

/* Relative tolerance on the step (print rounding of x). */
#define STEP_RTOL 1e-6

/* The unit a header name carries, and into base the name without it. */
typedef enum unit { UNIT_NONE, UNIT_M, UNIT_MM } unit;

static unit name_unit(char *name, char *base, size_t basecap)
{
    static const struct { const char *tok; unit u; } brackets[] = {
        {"[mm]", UNIT_MM}, {"[m]", UNIT_M}, {"(mm)", UNIT_MM}, {"(m)", UNIT_M},
    };
    size_t len = strlen(name);
    for (size_t i = 0; i < sizeof brackets / sizeof brackets[0]; i++) {
        char *at = strstr(name, brackets[i].tok);
        if (!at) continue;
        size_t pl, sl;
        const char *pre = sky_csv_trim(name, (size_t)(at - name), &pl);
        char *after = at + strlen(brackets[i].tok);
        const char *suf = sky_csv_trim(after, strlen(after), &sl);
        snprintf(base, basecap, "%.*s%s%.*s", (int)pl, pre, pl && sl ? " " : "", (int)sl, suf);
        return brackets[i].u;
    }
    if (len >= 3 && strcmp(name + len - 3, "_mm") == 0) {
        snprintf(base, basecap, "%.*s", (int)(len - 3), name);
        return UNIT_MM;
    }
    if (len >= 2 && strcmp(name + len - 2, "_m") == 0) {
        snprintf(base, basecap, "%.*s", (int)(len - 2), name);
        return UNIT_M;
    }
    snprintf(base, basecap, "%s", name);
    return UNIT_NONE;
}

void sky_profile_destroy(sky_profile *p)
{
    if (!p) return;
    if (p->names)
        for (size_t c = 0; c < p->ncols; c++) sky_free(p->names[c]);
    sky_free(p->names);
    sky_free(p->data);
    sky_free(p);
}

int sky_profile_column(const sky_profile *p, const char *name)
{
    if (!p || !name) return -1;
    for (size_t c = 0; c < p->ncols; c++)
        if (strcmp(p->names[c], name) == 0) return (int)c;
    return -1;
}

/* ------------------------------------------------------------ streaming */
struct sky_profile_reader {
    sky_csv_reader r;
    char *path;           /* owned copy, r.path points here               */
    size_t width;         /* fields per row: distance + ncols             */
    char **names;         /* ncols names without their unit               */
    char **fields;        /* width split fields of the current row        */
    double *scale;        /* per field: 1 (m) or 1000 (mm, a divisor)     */
    size_t n;             /* rows read                                    */
    double first, prev, step;
    size_t last_row_line;
    int at_end;
};

void sky_profile_close(sky_profile_reader *pr)
{
    if (!pr) return;
    if (pr->names)
        for (size_t c = 0; c + 1 < pr->width; c++) sky_free(pr->names[c]);
    sky_free(pr->names);
    sky_free(pr->fields);
    sky_free(pr->scale);
    sky_csv_close(&pr->r);
    sky_free(pr->path);
    sky_free(pr);
}

size_t sky_profile_reader_ncols(const sky_profile_reader *pr) { return pr->width - 1; }
size_t sky_profile_reader_header_line(const sky_profile_reader *pr) { return pr->r.header_line; }
const char *sky_profile_reader_name(const sky_profile_reader *pr, size_t c)
{
    return c + 1 < pr->width ? pr->names[c] : NULL;
}

void sky_profile_reader_step(const sky_profile_reader *pr, double *x0, double *dx, size_t *n)
{
    if (x0) *x0 = pr->n ? pr->first : 0.0;
    if (dx) *dx = pr->n >= 2 ? (pr->prev - pr->first) / (double)(pr->n - 1) : 0.0;
    if (n) *n = pr->n;
}

int sky_profile_open(const char *path, sky_profile_reader **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the profile reader");
    *out = NULL;
    if (!path) return sky_fail(err, SKY_EINVAL, "no profile file name");
    sky_profile_reader *pr = sky_calloc(1, sizeof *pr);
    if (!pr) return sky_fail(err, SKY_ENOMEM, "%s: out of memory", path);
    if (!(pr->path = sky_strdup(path))) { sky_free(pr); return sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); }
    int rc = SKY_OK;
    if (sky_csv_open(&pr->r, pr->path)) {
        rc = sky_fail(err, SKY_EIO, "%s: cannot open: %s", path, strerror(errno));
        goto fail;
    }
    sky_csv_reader *r = &pr->r;
    if ((rc = sky_csv_header(r, err))) goto fail;
    size_t width = sky_csv_count_fields(r->line);
    pr->fields = sky_malloc(width * sizeof *pr->fields);
    pr->scale = sky_malloc(width * sizeof *pr->scale);
    if (!pr->fields || !pr->scale) goto nomem;
    sky_csv_split(r->line, pr->fields, width);
    if (width < 2) {
        rc = sky_fail(err, SKY_EPARSE, "%s:%zu: header '%.60s' has no signal column "
                      "(need distance, then signal columns, separated by commas)", path, r->lineno, pr->fields[0]);
        goto fail;
    }
    pr->names = sky_calloc(width - 1, sizeof *pr->names);
    if (!pr->names) goto nomem;
    pr->width = width;
    for (size_t c = 0; c < width; c++) {
        char *name = sky_csv_unquote(pr->fields[c]);
        size_t basecap = strlen(name) + 2;   /* the whole name: "a [m] b" becomes "a b" */
        char *base = sky_malloc(basecap);
        if (!base) goto nomem;
        unit u = name_unit(name, base, basecap);
        if (c == 0) {                       /* distance: m unless it says mm */
            pr->scale[0] = u == UNIT_MM ? 1000.0 : 1.0;
            sky_free(base);
            continue;
        }
        pr->names[c - 1] = base;            /* owned by the reader from here on */
        if (u == UNIT_NONE) {
            rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu '%.60s' has no unit "
                          "(end the name in _m or _mm, or add [m], [mm], (m) or (mm))", path, r->lineno, c + 1, name);
            goto fail;
        }
        if (base[0] == '\0') {
            rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu '%.60s' has a unit but no name", path, r->lineno,
                          c + 1, name);
            goto fail;
        }
        for (size_t d = 0; d + 1 < c; d++)
            if (strcmp(pr->names[d], base) == 0) {
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column name '%.60s' appears twice (columns %zu and %zu)",
                              path, r->lineno, base, d + 2, c + 1);
                goto fail;
            }
        pr->scale[c] = u == UNIT_MM ? 1000.0 : 1.0;
    }
    *out = pr;
    return SKY_OK;
nomem:
    rc = sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", path, pr->r.lineno);
fail:
    sky_profile_close(pr);
    return rc;
}

/* Parse the split row in pr->fields into row[0..width) (in m) and check
 * the distance against the rows before. */
static int parse_row(sky_profile_reader *pr, double *row, sky_error *err)
{
    const char *path = pr->path;
    size_t line = pr->r.lineno;
    for (size_t c = 0; c < pr->width; c++) {
        double v;
        int bad = sky_csv_number(pr->fields[c], &v);
        const char *col = c == 0 ? "distance" : pr->names[c - 1];
        if (bad == SKY_CSV_NOT_NUMBER)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' is not a number", path, line, c + 1,
                            col, pr->fields[c]);
        if (bad == SKY_CSV_NOT_FINITE)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' is not finite", path, line, c + 1,
                            col, pr->fields[c]);
        if (bad == SKY_CSV_OVERFLOW)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' overflows a double", path, line,
                            c + 1, col, pr->fields[c]);
        row[c] = pr->scale[c] == 1.0 ? v : v / pr->scale[c];
    }
    double x = row[0];
    if (pr->n == 0) {
        pr->first = x;
    } else {
        double prev = pr->prev;
        if (x == prev)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: distance %.15g m repeats the previous row's", path, line, x);
        if (x < prev)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: distance decreases (%.15g m after %.15g m)", path, line, x,
                            prev);
        if (!isfinite(x - pr->first))   /* then the step (x_last − x_0)/(n − 1) would be infinite */
            return sky_fail(err, SKY_EPARSE, "%s:%zu: distance span %.15g m to %.15g m overflows a double", path,
                            line, pr->first, x);
        double d = x - prev;
        if (pr->n == 1) {
            pr->step = d;
        } else if (fabs(d - pr->step) > STEP_RTOL * pr->step) {
            return sky_fail(err, SKY_EPARSE, "%s:%zu: non-uniform spacing: step %.12g m differs from the first "
                            "step %.12g m by %.3g of it (more than %g)", path, line, d, pr->step,
                            fabs(d - pr->step) / pr->step, STEP_RTOL);
        }
    }
    pr->prev = x;
    pr->last_row_line = line;
    pr->n++;
    return SKY_OK;
}

int sky_profile_next(sky_profile_reader *pr, double *const *cols, size_t max, size_t *got, sky_error *err)
{
    *got = 0;
    if (pr->at_end) return SKY_OK;
    double stack[16], *row = pr->width <= 16 ? stack : sky_malloc(pr->width * sizeof *row);
    if (!row) return sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", pr->path, pr->r.lineno);
    int rc = SKY_OK;
    size_t k = 0;
    while (k < max) {
        int st = sky_csv_row(&pr->r, pr->fields, pr->width, err);
        if (st < 0) { rc = -st; break; }
        if (st == 1) {
            pr->at_end = 1;
            if (pr->n == 0)
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: header only: no data rows", pr->path, pr->r.header_line);
            else if (pr->n < 2)
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: only one data row; need at least 2 to define the step",
                              pr->path, pr->last_row_line);
            break;
        }
        if ((rc = parse_row(pr, row, err))) break;
        for (size_t c = 0; c + 1 < pr->width; c++) cols[c][k] = row[c + 1];
        k++;
    }
    if (row != stack) sky_free(row);
    if (rc) pr->at_end = 1;   /* the first error is the only one */
    *got = rc ? 0 : k;
    return rc;
}

/* ------------------------------------------------------------ whole file */
int sky_profile_read(const char *path, sky_profile **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the profile");
    *out = NULL;
    sky_profile_reader *pr;
    int rc = sky_profile_open(path, &pr, err);
    if (rc) return rc;
    size_t nc = sky_profile_reader_ncols(pr), cap = 0, n = 0;
    double *data = NULL;   /* nc columns of cap rows: data[c*cap + k] */
    double **cols = NULL;
    sky_profile *p = sky_calloc(1, sizeof *p);
    if (!p || !(cols = sky_malloc(nc * sizeof *cols)) || !(p->names = sky_calloc(nc, sizeof *p->names))) goto nomem;
    p->ncols = nc;
    for (size_t c = 0; c < nc; c++)
        if (!(p->names[c] = sky_strdup(pr->names[c]))) goto nomem;
    for (;;) {
        if (n == cap) {   /* grow: a new block with every column copied over */
            size_t ncap = cap ? 2 * cap : 1024;
            if (ncap > SIZE_MAX / sizeof(double) / nc) goto nomem;
            double *grown = sky_malloc(ncap * nc * sizeof *grown);
            if (!grown) goto nomem;
            for (size_t c = 0; c < nc && n; c++) memcpy(grown + c * ncap, data + c * cap, n * sizeof *grown);
            sky_free(data);
            data = grown;
            cap = ncap;
        }
        for (size_t c = 0; c < nc; c++) cols[c] = data + c * cap + n;
        size_t got;
        if ((rc = sky_profile_next(pr, cols, cap - n, &got, err))) goto done;
        if (got == 0) break;
        n += got;
    }
    /* pack the columns (c·n <= c·cap, so moving forward in order is safe) */
    for (size_t c = 1; c < nc; c++) memmove(data + c * n, data + c * cap, n * sizeof *data);
    p->n = n;
    sky_profile_reader_step(pr, &p->x0, &p->dx, NULL);
    p->data = data;
    data = NULL;
    *out = p;
    p = NULL;
    goto done;
nomem:
    rc = sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", path, pr->r.lineno);
done:
    sky_profile_destroy(p);
    sky_free(data);
    sky_free(cols);
    sky_profile_close(pr);
    return rc;
}

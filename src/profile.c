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
#include <ctype.h>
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

/* ------------------------------------------------------------ units
 * A header name carries its unit in brackets ("x [km]", "acc (m/s^2)"),
 * anywhere in the name, or as a suffix "_TOKEN" with a token of the table
 * below ("x_km", "t_s", "beta_rad").  Units are matched without regard to
 * case. */
typedef enum unit_kind { UNIT_NONE, UNIT_LENGTH, UNIT_TIME, UNIT_OTHER } unit_kind;

typedef struct unit_info {
    unit_kind kind;
    double mul, div;      /* value in base units (m, s) = v·mul or v/div    */
    char text[24];        /* the unit as written (UNIT_OTHER), or "m" / "s" */
} unit_info;

static const struct { const char *tok; unit_kind kind; double mul, div; } known_units[] = {
    {"m", UNIT_LENGTH, 1, 1},    {"mm", UNIT_LENGTH, 1, 1000}, {"cm", UNIT_LENGTH, 1, 100},
    {"km", UNIT_LENGTH, 1000, 1}, {"ft", UNIT_LENGTH, 0.3048, 1},
    {"s", UNIT_TIME, 1, 1},      {"ms", UNIT_TIME, 1, 1000},
};
/* Suffix tokens that name a unit which is not converted (series mode). */
static const char *const other_suffixes[] = {"rad", "mrad", "deg", "hz"};

static int ieq(const char *a, size_t na, const char *b)
{
    size_t nb = strlen(b);
    if (na != nb) return 0;
    for (size_t i = 0; i < na; i++)
        if (tolower((unsigned char)a[i]) != tolower((unsigned char)b[i])) return 0;
    return 1;
}

/* Classify the unit text u[0..n). */
static void classify_unit(const char *u, size_t n, unit_info *ui)
{
    for (size_t i = 0; i < sizeof known_units / sizeof known_units[0]; i++)
        if (ieq(u, n, known_units[i].tok)) {
            ui->kind = known_units[i].kind;
            ui->mul = known_units[i].mul;
            ui->div = known_units[i].div;
            snprintf(ui->text, sizeof ui->text, "%s", ui->kind == UNIT_LENGTH ? "m" : "s");
            return;
        }
    ui->kind = UNIT_OTHER;
    ui->mul = ui->div = 1;
    snprintf(ui->text, sizeof ui->text, "%.*s", (int)(n < sizeof ui->text ? n : sizeof ui->text - 1), u);
}

/* The unit a header name carries into *ui, and into base the name without
 * it; *written gets the unit as written (for messages). */
static void name_unit(char *name, char *base, size_t basecap, unit_info *ui, char *written, size_t wcap)
{
    *ui = (unit_info){UNIT_NONE, 1, 1, ""};
    written[0] = '\0';
    static const char open[] = "[(", close[] = "])";
    for (int b = 0; b < 2; b++) {
        char *at = strchr(name, open[b]), *end = at ? strchr(at + 1, close[b]) : NULL;
        if (!end) continue;
        size_t ul;
        const char *u = sky_csv_trim(at + 1, (size_t)(end - at - 1), &ul);
        size_t pl, sl;
        const char *pre = sky_csv_trim(name, (size_t)(at - name), &pl);
        const char *suf = sky_csv_trim(end + 1, strlen(end + 1), &sl);
        snprintf(base, basecap, "%.*s%s%.*s", (int)pl, pre, pl && sl ? " " : "", (int)sl, suf);
        snprintf(written, wcap, "%.*s", (int)ul, u);
        if (ul) classify_unit(u, ul, ui);
        return;
    }
    const char *us = strrchr(name, '_');
    if (us) {
        size_t ul = strlen(us + 1);
        int known = 0;
        for (size_t i = 0; i < sizeof known_units / sizeof known_units[0] && !known; i++)
            known = ieq(us + 1, ul, known_units[i].tok);
        for (size_t i = 0; i < sizeof other_suffixes / sizeof other_suffixes[0] && !known; i++)
            known = ieq(us + 1, ul, other_suffixes[i]);
        if (known) {
            snprintf(base, basecap, "%.*s", (int)(us - name), name);
            snprintf(written, wcap, "%s", us + 1);
            classify_unit(us + 1, ul, ui);
            return;
        }
    }
    snprintf(base, basecap, "%s", name);
}

/* A name that means time without a unit ("t", "time"): seconds. */
static int time_name(const char *base)
{
    size_t n = strlen(base);
    return ieq(base, n, "t") || ieq(base, n, "time");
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
    double *mul, *div;    /* per field: value = v·mul or v/div (unit_info) */
    char **units;         /* per signal column: its unit after conversion  */
    sky_profile_axis axis;      /* what the first column is                     */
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
    if (pr->units)
        for (size_t c = 0; c + 1 < pr->width; c++) sky_free(pr->units[c]);
    sky_free(pr->units);
    sky_free(pr->fields);
    sky_free(pr->mul);
    sky_free(pr->div);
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

sky_profile_axis sky_profile_reader_axis(const sky_profile_reader *pr) { return pr->axis; }
const char *sky_profile_reader_unit(const sky_profile_reader *pr, size_t c)
{
    return c + 1 < pr->width ? pr->units[c] : NULL;
}

void sky_profile_reader_step(const sky_profile_reader *pr, double *x0, double *dx, size_t *n)
{
    if (x0) *x0 = pr->n ? pr->first : 0.0;
    if (dx) *dx = pr->n >= 2 ? (pr->prev - pr->first) / (double)(pr->n - 1) : 0.0;
    if (n) *n = pr->n;
}

static int open_reader(const char *path, int series, sky_profile_reader **out, sky_error *err)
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
    pr->mul = sky_malloc(width * sizeof *pr->mul);
    pr->div = sky_malloc(width * sizeof *pr->div);
    if (!pr->fields || !pr->mul || !pr->div) goto nomem;
    sky_csv_split(r->line, pr->fields, width);
    if (width < 2) {
        rc = sky_fail(err, SKY_EPARSE, "%s:%zu: header '%.60s' has no signal column "
                      "(need distance, then signal columns, separated by commas)", path, r->lineno, pr->fields[0]);
        goto fail;
    }
    pr->names = sky_calloc(width - 1, sizeof *pr->names);
    pr->units = sky_calloc(width - 1, sizeof *pr->units);
    if (!pr->names || !pr->units) goto nomem;
    pr->width = width;
    for (size_t c = 0; c < width; c++) {
        char *name = sky_csv_unquote(pr->fields[c]);
        size_t basecap = strlen(name) + 2;   /* the whole name: "a [m] b" becomes "a b" */
        char *base = sky_malloc(basecap), written[64];
        if (!base) goto nomem;
        unit_info u;
        name_unit(name, base, basecap, &u, written, sizeof written);
        if (c == 0) {                       /* distance (or time, in series mode) */
            int is_time = u.kind == UNIT_TIME || (u.kind == UNIT_NONE && time_name(base));
            sky_free(base);
            if (is_time && !series) {
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column 1 '%.60s' is a time, not a distance; a profile "
                              "runs over the distance x (m, km, cm, mm, ft): convert with x = v·t for the speed v",
                              path, r->lineno, name);
                goto fail;
            }
            if (u.kind == UNIT_OTHER) {
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column 1 '%.60s': '%s' is not a unit of distance "
                              "(m, km, cm, mm, ft)%s", path, r->lineno, name, written,
                              series ? " or time (s, ms)" : "");
                goto fail;
            }
            pr->axis = is_time ? SKY_AXIS_TIME : SKY_AXIS_DISTANCE;
            pr->mul[0] = u.mul;
            pr->div[0] = u.div;
            continue;
        }
        pr->names[c - 1] = base;            /* owned by the reader from here on */
        if (!series && u.kind == UNIT_NONE) {
            rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu '%.60s' has no unit "
                          "(end the name in _m or _mm, or add [m], [mm], (m) or (mm))", path, r->lineno, c + 1, name);
            goto fail;
        }
        if (!series && u.kind != UNIT_LENGTH) {
            rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu '%.60s': '%s' is not a unit of length "
                          "(m, km, cm, mm, ft)", path, r->lineno, c + 1, name, written);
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
        /* lengths in m; in series mode, any other unit is kept as it is */
        int convert = u.kind == UNIT_LENGTH;
        pr->mul[c] = convert ? u.mul : 1.0;
        pr->div[c] = convert ? u.div : 1.0;
        if (!(pr->units[c - 1] = sky_strdup(convert ? "m" : u.text))) goto nomem;
    }
    *out = pr;
    return SKY_OK;
nomem:
    rc = sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", path, pr->r.lineno);
fail:
    sky_profile_close(pr);
    return rc;
}

int sky_profile_open(const char *path, sky_profile_reader **out, sky_error *err)
{
    return open_reader(path, 0, out, err);
}

int sky_profile_open_series(const char *path, sky_profile_reader **out, sky_error *err)
{
    return open_reader(path, 1, out, err);
}

/* Parse the split row in pr->fields into row[0..width) (in m) and check
 * the distance against the rows before. */
#define AXIS_WORD(pr) ((pr)->axis == SKY_AXIS_TIME ? "time" : "distance")
#define AXIS_UNIT(pr) ((pr)->axis == SKY_AXIS_TIME ? "s" : "m")

static int parse_row(sky_profile_reader *pr, double *row, sky_error *err)
{
    const char *path = pr->path;
    size_t line = pr->r.lineno;
    for (size_t c = 0; c < pr->width; c++) {
        double v;
        int bad = sky_csv_number(pr->fields[c], &v);
        const char *col = c == 0 ? AXIS_WORD(pr) : pr->names[c - 1];
        if (bad == SKY_CSV_NOT_NUMBER)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' is not a number", path, line, c + 1,
                            col, pr->fields[c]);
        if (bad == SKY_CSV_NOT_FINITE)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' is not finite", path, line, c + 1,
                            col, pr->fields[c]);
        if (bad == SKY_CSV_OVERFLOW)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' overflows a double", path, line,
                            c + 1, col, pr->fields[c]);
        row[c] = pr->div[c] != 1.0 ? v / pr->div[c] : pr->mul[c] != 1.0 ? v * pr->mul[c] : v;
    }
    double x = row[0];
    if (pr->n == 0) {
        pr->first = x;
    } else {
        double prev = pr->prev;
        if (x == prev)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: %s %.15g %s repeats the previous row's", path, line,
                            AXIS_WORD(pr), x, AXIS_UNIT(pr));
        if (x < prev)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: %s decreases (%.15g %s after %.15g %s)", path, line,
                            AXIS_WORD(pr), x, AXIS_UNIT(pr), prev, AXIS_UNIT(pr));
        if (!isfinite(x - pr->first))   /* then the step (x_last − x_0)/(n − 1) would be infinite */
            return sky_fail(err, SKY_EPARSE, "%s:%zu: %s span %.15g %s to %.15g %s overflows a double", path,
                            line, AXIS_WORD(pr), pr->first, AXIS_UNIT(pr), x, AXIS_UNIT(pr));
        double d = x - prev;
        if (pr->n == 1) {
            pr->step = d;
        } else if (fabs(d - pr->step) > STEP_RTOL * pr->step) {
            return sky_fail(err, SKY_EPARSE, "%s:%zu: non-uniform spacing: step %.12g %s differs from the first "
                            "step %.12g %s by %.3g of it (more than %g)", path, line, d, AXIS_UNIT(pr), pr->step, AXIS_UNIT(pr),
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

/* Track profiles as CSV (include/skytrain/profile.h; the format with every
 * rule and example: docs/profiles.md).
 *
 * Line by line (up to 16 MiB, no NUL byte; LF or CRLF endings; an optional
 * UTF-8 byte-order mark): blank lines and '#' comments are skipped anywhere; the first other
 * line is the header, whose separator (';', else ',', else a tab) every row
 * must use; names carry their unit ("x [km]", "left_mm"), lengths are
 * converted to m (series mode: a time axis in s, other units kept); rows
 * hold numbers (decimal commas with ';' or tabs) or missing values (empty,
 * NA, NaN).  The rows are delivered on a uniform grid (stage 3 below): short
 * gaps filled, a jittered x resampled, long gaps ending pieces.
 * Errors: SKY_EIO when the file cannot be opened or read, SKY_ENOMEM, and
 * SKY_EPARSE for everything else, each as "FILE:LINE: what" (the first error
 * only), at a line that the rows up to it decide.
 */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <stdarg.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"
#include "skytrain/profile.h"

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

/* ------------------------------------------------------------ names
 * Column names match without regard to case, '_', '-' and blanks:
 * "cross_level", "cross-level", "Cross Level" and "CrossLevel" all find
 * "crosslevel". */
static int name_eq(const char *a, const char *b)
{
    for (;;) {
        while (*a == '_' || *a == '-' || *a == ' ' || *a == '\t') a++;
        while (*b == '_' || *b == '-' || *b == ' ' || *b == '\t') b++;
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return 0;
        if (!*a) return 1;
        a++;
        b++;
    }
}

/* A hash of the name as name_eq sees it (FNV-1a over the lower-case
 * characters other than '_', '-' and blanks): equal names hash equal. */
static uint64_t name_hash(const char *s)
{
    uint64_t h = 1469598103934665603u;
    for (; *s; s++)
        if (*s != '_' && *s != '-' && *s != ' ' && *s != '\t') {
            h ^= (unsigned char)tolower((unsigned char)*s);
            h *= 1099511628211u;
        }
    return h;
}

/* The names seen so far, for the duplicate check of a header: open
 * addressing over 2^k >= 2 n slots, so each look-up takes O(1) expected and
 * the header O(n) (comparing every pair took 10 s at 10^5 columns). */
typedef struct name_set {
    size_t mask;
    size_t *slot;             /* column + 1, 0: empty                       */
    uint64_t *hash;
} name_set;

static int name_set_init(name_set *t, size_t n)
{
    size_t cap = 16;
    while (cap < 2 * n && cap < SIZE_MAX / 4) cap *= 2;
    t->mask = cap - 1;
    t->slot = sky_calloc(cap, sizeof *t->slot);
    t->hash = sky_malloc(cap * sizeof *t->hash);
    return t->slot && t->hash ? 0 : -1;
}

static void name_set_free(name_set *t)
{
    sky_free(t->slot);
    sky_free(t->hash);
}

/* The earlier column whose name equals names[c] (as name_eq), or c after
 * adding it. */
static size_t name_set_add(name_set *t, char *const *names, size_t c)
{
    uint64_t h = name_hash(names[c]);
    size_t i = (size_t)h & t->mask;
    for (; t->slot[i]; i = (i + 1) & t->mask)
        if (t->hash[i] == h && name_eq(names[t->slot[i] - 1], names[c])) return t->slot[i] - 1;
    t->slot[i] = c + 1;
    t->hash[i] = h;
    return c;
}

void sky_profile_destroy(sky_profile *p)
{
    if (!p) return;
    if (p->names)
        for (size_t c = 0; c < p->ncols; c++) sky_free(p->names[c]);
    sky_free(p->names);
    if (p->notes)
        for (size_t i = 0; i < p->nnotes; i++) sky_free(p->notes[i]);
    sky_free(p->notes);
    sky_free(p->data);
    sky_free(p);
}

int sky_profile_column(const sky_profile *p, const char *name)
{
    if (!p || !name) return -1;
    for (size_t c = 0; c < p->ncols; c++)
        if (name_eq(p->names[c], name)) return (int)c;
    return -1;
}

/* ------------------------------------------------------------ the reader
 * Three stages, pulled by sky_profile_next:
 *   1. raw rows: split at the separator, numbers parsed (decimal commas,
 *      missing values as NaN), the distance checked to increase;
 *   2. the first rows (up to LOOK_STEPS steps) are held to estimate the
 *      nominal step dx (est_step);
 *   3. the grid engine: every raw row is placed on a slot k of the grid
 *      x0 + (k − k0)·dx (grid_place); a ring of max_gap + 2 slots holds
 *      the rows not yet decided; the head slot is emitted (values taken as
 *      they are when x is on the grid to STEP_RTOL, else interpolated
 *      linearly between each column's neighbouring values), dropped (the
 *      ends of a piece), or ends a piece (a gap longer than max_gap). */
#define STEP_RTOL 1e-6        /* x on the grid: print rounding             */
#define JITTER_MAX 0.25       /* the most x may be off the grid, in steps  */
#define LOOK_STEPS 1024       /* steps for the step estimate               */
#define LOOK_DOUBLES (1u << 20) /* the estimate's rows hold at most 8 MB   */
#define MM_AS_M_STD 0.05      /* [m] a column labelled m with a larger standard deviation gets a note */

typedef struct grid {
    double x0, dx;            /* slot k is at x0 + (k − k0)·dx              */
    size_t k0, klast;         /* slot of x0; slot of the last row placed    */
    int started;
} grid;

typedef enum { EV_ROW, EV_BREAK, EV_END } event;

struct sky_profile_reader {
    sky_csv_reader r;
    char *path;               /* owned copy, r.path points here             */
    int series;
    char sep;                 /* ',', ';' or '\t', from the header          */
    size_t width, nc;         /* fields per row: distance + nc signals      */
    char **names, **units;    /* nc each                                    */
    char **fields;            /* width split fields of the current row      */
    double *mul, *div;        /* per field: value = v·mul or v/div          */
    unsigned char *is_m;      /* per signal: labelled m (the mm-as-m check) */
    sky_profile_axis axis;
    size_t max_gap;
    /* stage 1 */
    size_t nraw, last_row_line;
    double first_x, prev_x;
    double *raw;              /* width: the row being parsed                */
    /* stage 2: the estimate's rows, x then nc values each               */
    double *win;
    size_t *winline, wcap, wn, wpos;
    int have_win;
    double dx_nom;
    /* stage 3 */
    grid g;
    size_t S;                 /* ring slots                                 */
    double *sx, *sv;          /* per slot: raw x (NaN: no row), nc values   */
    size_t *sline;
    size_t head, tail;        /* slots head..tail−1 are in the ring         */
    double *Lx, *Lv;          /* per column: last value before the head     */
    size_t *Lk;
    unsigned char *hasL;
    double *pend;             /* a row held back while a long gap flushes   */
    size_t pend_line, pend_k;
    int pending, flushing, eof;
    grid pend_grid;           /* the grid from the held row on              */
    size_t nmiss;             /* missing slots still to push before it      */
    int queued;               /* pend is to be pushed after nmiss slots     */
    double *orow;             /* nc: the row produced                       */
    size_t piece_rows, last_emit_line, resume_line, decide_line, gap_from_line;
    double out_first_x, out_last_x;
    /* the caller's view */
    int at_end, piece_end, held, deferred;
    sky_error derr;
    sky_profile_stats st;
    double *mean, *m2;        /* per column: Welford sums of the output     */
    unsigned long long body_at;   /* bytes before the first line after the header */
    char **notes;
    size_t nnotes;
};

void sky_profile_close(sky_profile_reader *pr)
{
    if (!pr) return;
    for (size_t c = 0; c < pr->nc; c++) {
        if (pr->names) sky_free(pr->names[c]);
        if (pr->units) sky_free(pr->units[c]);
    }
    sky_free(pr->names);
    sky_free(pr->units);
    for (size_t i = 0; i < pr->nnotes; i++) sky_free(pr->notes[i]);
    sky_free(pr->notes);
    void *blocks[] = {pr->fields, pr->mul, pr->div, pr->is_m, pr->raw, pr->win, pr->winline, pr->sx, pr->sv,
                      pr->sline, pr->Lx, pr->Lv, pr->Lk, pr->hasL, pr->pend, pr->mean, pr->m2, pr->orow};
    for (size_t i = 0; i < sizeof blocks / sizeof blocks[0]; i++) sky_free(blocks[i]);
    sky_csv_close(&pr->r);
    sky_free(pr->path);
    sky_free(pr);
}

size_t sky_profile_reader_ncols(const sky_profile_reader *pr) { return pr->nc; }
size_t sky_profile_reader_header_line(const sky_profile_reader *pr) { return pr->r.header_line; }
const char *sky_profile_reader_name(const sky_profile_reader *pr, size_t c)
{
    return c < pr->nc ? pr->names[c] : NULL;
}
sky_profile_axis sky_profile_reader_axis(const sky_profile_reader *pr) { return pr->axis; }
const char *sky_profile_reader_unit(const sky_profile_reader *pr, size_t c)
{
    return c < pr->nc ? pr->units[c] : NULL;
}
long sky_profile_reader_find(const sky_profile_reader *pr, const char *name)
{
    if (!pr || !name) return -1;
    for (size_t c = 0; c < pr->nc; c++)
        if (name_eq(pr->names[c], name)) return (long)c;
    return -1;
}
int sky_profile_reader_piece_end(const sky_profile_reader *pr) { return pr->piece_end; }
void sky_profile_reader_stats(const sky_profile_reader *pr, sky_profile_stats *st) { *st = pr->st; }
size_t sky_profile_reader_nnotes(const sky_profile_reader *pr) { return pr->nnotes; }
const char *sky_profile_reader_note(const sky_profile_reader *pr, size_t i)
{
    return i < pr->nnotes ? pr->notes[i] : NULL;
}

void sky_profile_reader_step(const sky_profile_reader *pr, double *x0, double *dx, size_t *n)
{
    size_t m = pr->st.rows_out;
    if (x0) *x0 = m ? pr->out_first_x : 0.0;
    if (dx) *dx = m < 2 ? 0.0 : pr->st.pieces <= 1 ? (pr->out_last_x - pr->out_first_x) / (double)(m - 1)
                                                   : pr->dx_nom;
    if (n) *n = m;
}

int sky_profile_reader_bound(const sky_profile_reader *pr, size_t *bytes, size_t *rows, size_t *samples)
{
    size_t b = SIZE_MAX, n = SIZE_MAX, m = SIZE_MAX;
    int known = pr->r.size >= 0;
    if (known) {
        unsigned long long size = (unsigned long long)pr->r.size;
        unsigned long long rest = size > pr->body_at ? size - pr->body_at : 0;
        b = rest < SIZE_MAX ? (size_t)rest : SIZE_MAX;
        /* k rows take at least k·width + (k − 1) bytes: x of one character, every signal field empty,
           the separators, and an LF between rows */
        unsigned long long k = (rest + 1) / ((unsigned long long)pr->width + 1);
        n = k < SIZE_MAX ? (size_t)k : SIZE_MAX;
        /* between two rows of a piece at most max_gap missing rows are filled */
        size_t per = pr->max_gap < SIZE_MAX ? pr->max_gap + 1 : SIZE_MAX;
        m = n == 0 ? 0 : n - 1 > (SIZE_MAX - 1) / per ? SIZE_MAX : (n - 1) * per + 1;
    }
    if (bytes) *bytes = b;
    if (rows) *rows = n;
    if (samples) *samples = m;
    return known;
}

static const char *sep_name(char s) { return s == ',' ? "','" : s == ';' ? "';'" : "tab"; }

static size_t count_sep(const char *s, char sep)
{
    size_t k = 1;
    for (; *s; s++) k += *s == sep;
    return k;
}

/* The separator of a header line: ';' if it holds one, else ',' if it
 * holds one, else a tab if it holds one, else ','. */
static char detect_sep(const char *h)
{
    return strchr(h, ';') ? ';' : strchr(h, ',') ? ',' : strchr(h, '\t') ? '\t' : ',';
}

static int open_reader(const char *path, const sky_profile_options *opt, sky_profile_reader **out,
                       sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the profile reader");
    *out = NULL;
    if (!path) return sky_fail(err, SKY_EINVAL, "no profile file name");
    int series = opt ? opt->series : 0;
    sky_profile_reader *pr = sky_calloc(1, sizeof *pr);
    if (!pr) return sky_fail(err, SKY_ENOMEM, "%s: out of memory", path);
    if (!(pr->path = sky_strdup(path))) { sky_free(pr); return sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); }
    pr->series = series;
    pr->max_gap = opt ? opt->max_gap : SKY_PROFILE_MAX_GAP;
    int rc = SKY_OK;
    name_set seen = {0, NULL, NULL};
    if (sky_csv_open(&pr->r, pr->path)) {
        rc = sky_fail(err, SKY_EIO, "%s: cannot open: %s", path, strerror(errno));
        goto fail;
    }
    sky_csv_reader *r = &pr->r;
    if ((rc = sky_csv_header(r, err))) goto fail;
    pr->sep = detect_sep(r->line);
    size_t width = count_sep(r->line, pr->sep);
    pr->fields = sky_malloc(width * sizeof *pr->fields);
    pr->mul = sky_malloc(width * sizeof *pr->mul);
    pr->div = sky_malloc(width * sizeof *pr->div);
    if (!pr->fields || !pr->mul || !pr->div) goto nomem;
    sky_csv_split_at(r->line, pr->sep, pr->fields, width);
    if (width < 2) {
        rc = sky_fail(err, SKY_EPARSE, "%s:%zu: header '%.60s' has no signal column "
                      "(need distance, then signal columns, separated by commas, semicolons or tabs)", path,
                      r->lineno, pr->fields[0]);
        goto fail;
    }
    size_t nc = width - 1;
    pr->names = sky_calloc(nc, sizeof *pr->names);
    pr->units = sky_calloc(nc, sizeof *pr->units);
    pr->is_m = sky_calloc(nc, 1);
    if (!pr->names || !pr->units || !pr->is_m) goto nomem;
    pr->width = width;
    pr->nc = nc;
    if (name_set_init(&seen, nc)) goto nomem;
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
            pr->st.unit_factor = u.mul / u.div;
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
        size_t d = name_set_add(&seen, pr->names, c - 1);
        if (d != c - 1) {
            if (strcmp(pr->names[d], base) == 0)
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column name '%.60s' appears twice (columns %zu and %zu)",
                              path, r->lineno, base, d + 2, c + 1);
            else
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: column names '%.60s' (column %zu) and '%.60s' (column "
                              "%zu) are the same name (case, '_', '-' and blanks do not count)", path,
                              r->lineno, pr->names[d], d + 2, base, c + 1);
            goto fail;
        }
        /* lengths in m; in series mode, any other unit is kept as it is */
        int convert = u.kind == UNIT_LENGTH;
        pr->mul[c] = convert ? u.mul : 1.0;
        pr->div[c] = convert ? u.div : 1.0;
        pr->is_m[c - 1] = convert && u.mul == 1 && u.div == 1;
        if (!(pr->units[c - 1] = sky_strdup(convert ? "m" : u.text))) goto nomem;
    }
    /* the estimate's rows: up to LOOK_STEPS + 1, at most LOOK_DOUBLES numbers */
    size_t wcap = LOOK_DOUBLES / width;
    pr->wcap = wcap < 3 ? 3 : wcap > LOOK_STEPS + 1 ? LOOK_STEPS + 1 : wcap;
    pr->S = pr->max_gap + 2;
    if (pr->S < pr->max_gap || pr->S > SIZE_MAX / sizeof(double) / nc) goto nomem;
    pr->raw = sky_malloc(width * sizeof *pr->raw);
    pr->win = sky_malloc(pr->wcap * width * sizeof *pr->win);
    pr->winline = sky_malloc(pr->wcap * sizeof *pr->winline);
    pr->sx = sky_malloc(pr->S * sizeof *pr->sx);
    pr->sv = sky_malloc(pr->S * nc * sizeof *pr->sv);
    pr->sline = sky_malloc(pr->S * sizeof *pr->sline);
    pr->Lx = sky_malloc(nc * sizeof *pr->Lx);
    pr->Lv = sky_malloc(nc * sizeof *pr->Lv);
    pr->Lk = sky_malloc(nc * sizeof *pr->Lk);
    pr->hasL = sky_calloc(nc, 1);
    pr->pend = sky_malloc(width * sizeof *pr->pend);
    pr->mean = sky_calloc(nc, sizeof *pr->mean);
    pr->m2 = sky_calloc(nc, sizeof *pr->m2);
    pr->orow = sky_malloc(nc * sizeof *pr->orow);
    if (!pr->orow || !pr->raw || !pr->win || !pr->winline || !pr->sx || !pr->sv || !pr->sline || !pr->Lx || !pr->Lv ||
        !pr->Lk || !pr->hasL || !pr->pend || !pr->mean || !pr->m2)
        goto nomem;
    pr->dx_nom = NAN;
    pr->body_at = r->offset;
    name_set_free(&seen);
    *out = pr;
    return SKY_OK;
nomem:
    rc = sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", path, pr->r.lineno);
fail:
    name_set_free(&seen);
    sky_profile_close(pr);
    return rc;
}

int sky_profile_open_opts(const char *path, const sky_profile_options *opt, sky_profile_reader **out,
                          sky_error *err)
{
    return open_reader(path, opt, out, err);
}

int sky_profile_open(const char *path, sky_profile_reader **out, sky_error *err)
{
    return open_reader(path, NULL, out, err);
}

int sky_profile_open_series(const char *path, sky_profile_reader **out, sky_error *err)
{
    sky_profile_options o = SKY_PROFILE_OPTIONS_INIT;
    o.series = 1;
    return open_reader(path, &o, out, err);
}

#define AXIS_WORD(pr) ((pr)->axis == SKY_AXIS_TIME ? "time" : "distance")
#define AXIS_UNIT(pr) ((pr)->axis == SKY_AXIS_TIME ? "s" : "m")

/* A missing value: empty, NA or NaN (any case, with a sign or not). */
static int missing(const char *s)
{
    if (*s == '\0') return 1;
    if (*s == '+' || *s == '-') s++;
    if (*s != 'n' && *s != 'N') return 0;   /* the common case: a number */
    size_t n = strlen(s);
    return ieq(s, n, "nan") || ieq(s, n, "na");
}

/* ------------------------------------------------------------ stage 1
 * The next data row into pr->raw (x, then nc values in m or NaN for a
 * missing value), its line in pr->last_row_line.  0 with a row, 1 at the
 * end, or an error code. */
static int read_raw(sky_profile_reader *pr, sky_error *err)
{
    sky_csv_reader *r = &pr->r;
    const char *path = pr->path;
    long len = sky_csv_next_record(r);
    if (len == -2) return sky_csv_read_error(r, err);
    if (len == -1) return 1;
    size_t line = r->lineno;
    size_t nf = sky_csv_split_at(r->line, pr->sep, pr->fields, pr->width);
    if (nf != pr->width) {
        /* too few fields: would another separator give the header's count?  (split_sep cut the line at
           the separator, so count the other one inside the nf fields) */
        static const char seps[3] = {',', ';', '\t'};
        for (int s = 0; s < 3 && nf < pr->width; s++) {
            if (seps[s] == pr->sep) continue;
            size_t k = 1;
            for (size_t f = 0; f < nf; f++) k += count_sep(pr->fields[f], seps[s]) - 1;
            if (k == pr->width)
                return sky_fail(err, SKY_EPARSE, "%s:%zu: row is separated by %s but the header (line %zu) by %s",
                                path, line, sep_name(seps[s]), r->header_line, sep_name(pr->sep));
        }
        if (pr->sep == ',' && nf > pr->width) {
            int dots = 0;
            for (size_t f = 0; f < pr->width; f++) dots |= strchr(pr->fields[f], '.') != NULL;
            if (!dots)
                return sky_fail(err, SKY_EPARSE, "%s:%zu: row has %zu fields, the header (line %zu) has %zu; if "
                                "these are decimal commas ('%.20s,%.20s,...'), they cannot be told from the "
                                "separator: separate the fields with ';' or tabs", path, line, nf, r->header_line,
                                pr->width, pr->fields[0], pr->fields[1]);
        }
        return sky_fail(err, SKY_EPARSE, "%s:%zu: row has %zu field%s, the header (line %zu) has %zu", path, line,
                        nf, nf == 1 ? "" : "s", r->header_line, pr->width);
    }
    double *row = pr->raw;
    for (size_t c = 0; c < pr->width; c++) {
        char *f = pr->fields[c];
        const char *col = c == 0 ? AXIS_WORD(pr) : pr->names[c - 1];
        if (c > 0 && missing(f)) { row[c] = NAN; continue; }
        if (pr->sep != ',') {   /* a decimal comma: one comma, no point */
            char *comma = strchr(f, ',');
            if (comma && !strchr(comma + 1, ',') && !strchr(f, '.')) *comma = '.';
        }
        double v;
        int bad = sky_csv_number(f, &v);
        if (bad == SKY_CSV_NOT_NUMBER)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' is not a number", path, line, c + 1,
                            col, f);
        if (bad == SKY_CSV_NOT_FINITE)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' is not finite", path, line, c + 1,
                            col, f);
        if (bad == SKY_CSV_OVERFLOW)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' overflows a double", path, line,
                            c + 1, col, f);
        row[c] = pr->div[c] != 1.0 ? v / pr->div[c] : pr->mul[c] != 1.0 ? v * pr->mul[c] : v;
        if (!isfinite(row[c]))   /* km or ft of a huge value */
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' overflows a double in %s", path,
                            line, c + 1, col, f, c == 0 ? AXIS_UNIT(pr) : "m");
    }
    double x = row[0];
    if (pr->nraw == 0) {
        pr->first_x = x;
    } else {
        double prev = pr->prev_x;
        if (x == prev)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: %s %.15g %s repeats the previous row's", path, line,
                            AXIS_WORD(pr), x, AXIS_UNIT(pr));
        if (x < prev)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: %s decreases (%.15g %s after %.15g %s)", path, line,
                            AXIS_WORD(pr), x, AXIS_UNIT(pr), prev, AXIS_UNIT(pr));
        if (!isfinite(x - pr->first_x))   /* then the step would be infinite */
            return sky_fail(err, SKY_EPARSE, "%s:%zu: %s span %.15g %s to %.15g %s overflows a double", path,
                            line, AXIS_WORD(pr), pr->first_x, AXIS_UNIT(pr), x, AXIS_UNIT(pr));
    }
    pr->prev_x = x;
    pr->last_row_line = line;
    pr->nraw++;
    pr->st.rows_read = pr->nraw;
    return 0;
}

/* ------------------------------------------------------------ stage 2
 * The nominal step of the rows x[0..m) (m >= 2, increasing): the median of
 * the steps gives each row its slot (k_i = k_(i−1) + round(step/median)), a
 * least-squares line x = a + dx·k through them the step (fitted again
 * without the rows more than JITTER_MAX·dx off the first line), and that is
 * rounded to the fewest decimals that stay within three standard errors of
 * the fit (and 4 ε): 0.2500013 ± 4e-6 becomes 0.25; an exact 0.1 stays 0.1. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Least squares x_i − x_0 = a + dx·k_i over the rows with keep(i): dx, a and
 * the standard error of dx; 0 if the fit is not defined. */
static int fit_line(const double *win, size_t stride, size_t m, const double *k, double a0, double dx0,
                    double *dx, double *a, double *se)
{
    double sk = 0, sx = 0, skk = 0, skx = 0, n = 0, x0 = win[0];
    for (size_t i = 0; i < m; i++) {
        double x = win[i * stride] - x0;
        if (dx0 > 0 && fabs(x - a0 - dx0 * k[i]) > JITTER_MAX * dx0) continue;
        sk += k[i]; sx += x; skk += k[i] * k[i]; skx += k[i] * x; n++;
    }
    double dkk = skk - sk * sk / n;
    if (n < 2 || !(dkk > 0)) return 0;
    *dx = (skx - sk * sx / n) / dkk;
    *a = (sx - *dx * sk) / n;
    double ss = 0;
    for (size_t i = 0; i < m; i++) {
        double x = win[i * stride] - x0;
        if (dx0 > 0 && fabs(x - a0 - dx0 * k[i]) > JITTER_MAX * dx0) continue;
        double res = x - *a - *dx * k[i];
        ss += res * res;
    }
    *se = n > 2 ? sqrt(ss / (n - 2) / dkk) : 0.0;
    return *dx > 0 && isfinite(*dx);
}

static double est_step(const double *win, size_t stride, size_t m, size_t max_gap, double *scratch)
{
    for (size_t i = 0; i + 1 < m; i++) scratch[i] = win[(i + 1) * stride] - win[i * stride];
    qsort(scratch, m - 1, sizeof *scratch, cmp_double);
    double med = (m - 1) % 2 ? scratch[(m - 1) / 2] : 0.5 * (scratch[(m - 1) / 2 - 1] + scratch[(m - 1) / 2]);
    if (m == 2) return med;
    double k = 0;
    scratch[0] = 0;
    for (size_t i = 1; i < m; i++) {
        double q = nearbyint((win[i * stride] - win[(i - 1) * stride]) / med);
        if (q > (double)max_gap + 1) { m = i; break; }   /* the fit stays before the first long gap */
        k += q;
        scratch[i] = k;
    }
    double dx, a, se, dx2, a2, se2;
    if (!fit_line(win, stride, m, scratch, 0, 0, &dx, &a, &se)) return med;
    if (fit_line(win, stride, m, scratch, a, dx, &dx2, &a2, &se2)) { dx = dx2; se = se2; }
    double tol = fmax(3 * se, 4 * DBL_EPSILON * dx);
    for (int d = -6; d <= 17; d++) {
        double rd = d >= 0 ? nearbyint(dx * pow(10.0, d)) / pow(10.0, d)
                           : nearbyint(dx / pow(10.0, -d)) * pow(10.0, -d);
        if (rd > 0 && fabs(rd - dx) <= tol) return rd;
    }
    return dx;
}

/* Place x on grid g: its slot into *k, its distance from the slot's grid
 * point into *dev.  A gap of more than max_gap missing slots whose row is
 * off the grid restarts it there (*restart).  0, or 1 with the reason in
 * why: a row more than JITTER_MAX steps off the grid, or two rows in one
 * slot. */
static int grid_place(grid *g, double x, size_t max_gap, size_t *k, double *dev, int *restart, char *why,
                      size_t cap, const char *unit)
{
    *restart = 0;
    *dev = 0;
    if (!g->started) {
        g->started = 1;
        g->x0 = x;
        g->k0 = g->klast = *k = 0;
        return 0;
    }
    double q = nearbyint((x - g->x0) / g->dx);
    if (!(q >= 0 && q < 1e15)) {   /* cannot be placed: far beyond any record */
        snprintf(why, cap, "%s %.15g %s is %.3g steps of %.12g %s from the first row: too far", "x", x, unit,
                 (x - g->x0) / g->dx, g->dx, unit);
        return 1;
    }
    size_t kk = g->k0 + (size_t)q;
    double d = x - (g->x0 + q * g->dx);
    size_t nmiss = kk > g->klast ? kk - g->klast - 1 : 0;
    if (fabs(d) > JITTER_MAX * g->dx && kk > g->klast && nmiss > max_gap) {   /* a new grid after a long gap */
        g->x0 = x;
        g->k0 = g->klast = *k = kk;
        *restart = 1;
        return 0;
    }
    if (kk <= g->klast) {
        snprintf(why, cap, "non-uniform spacing: %.15g %s falls in the same step of %.12g %s as the row before "
                 "(steps are taken as %.12g %s, the median of the first ones)", x, unit, g->dx, unit, g->dx, unit);
        return 1;
    }
    if (fabs(d) > JITTER_MAX * g->dx) {
        snprintf(why, cap, "non-uniform spacing: %.15g %s is %.2g of the step %.12g %s off the uniform grid (next "
                 "grid point %.15g %s); up to %g of a step is taken as jitter and resampled", x, unit,
                 fabs(d) / g->dx, g->dx, unit, g->x0 + q * g->dx, unit, JITTER_MAX);
        return 1;
    }
    *dev = d;
    g->klast = *k = kk;
    return 0;
}

/* The first row among x[0..m) (stride w) that grid_place refuses with the
 * step dx: 1 with it in *f and the reason in why, or 0. */
static int check_rows(const sky_profile_reader *pr, size_t m, double dx, size_t *f, char *why, size_t cap)
{
    grid g = {0, dx, 0, 0, 0};
    size_t k;
    double dev;
    int restart;
    for (size_t i = 0; i < m; i++)
        if (grid_place(&g, pr->win[i * pr->width], pr->max_gap, &k, &dev, &restart, why, cap, AXIS_UNIT(pr))) {
            *f = i;
            return 1;
        }
    return 0;
}

/* Fill the estimate's rows, estimate the step, and check the rows with it.
 * An error among them is reported at a line that the rows up to it decide
 * alone (so that the file cut after that line fails the same way): the first
 * row off the grid of all the rows; then, while the rows up to that one
 * alone (with their own step) still have a row off the grid, that one. */
static int fill_window(sky_profile_reader *pr, sky_error *err)
{
    pr->have_win = 1;
    size_t w = pr->width;
    while (pr->wn < pr->wcap) {
        int st = read_raw(pr, err);
        if (st == 1) break;
        if (st) return st;
        memcpy(pr->win + pr->wn * w, pr->raw, w * sizeof *pr->raw);
        pr->winline[pr->wn++] = pr->last_row_line;
    }
    if (pr->wn < 2) return SKY_OK;
    double *scratch = sky_malloc(pr->wn * sizeof *scratch);
    if (!scratch) return sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", pr->path, pr->r.lineno);
    size_t m = pr->wn, f;
    double dx = est_step(pr->win, w, m, pr->max_gap, scratch);
    char why[400], why2[400];
    if (!check_rows(pr, m, dx, &f, why, sizeof why)) {
        sky_free(scratch);
        pr->dx_nom = dx;
        return SKY_OK;
    }
    while (f + 1 < m) {
        size_t m2 = f + 1, f2;
        double dx2 = est_step(pr->win, w, m2, pr->max_gap, scratch);
        if (!check_rows(pr, m2, dx2, &f2, why2, sizeof why2)) break;
        m = m2;
        f = f2;
        memcpy(why, why2, sizeof why);
    }
    sky_free(scratch);
    if (f + 1 == m) return sky_fail(err, SKY_EPARSE, "%s:%zu: %s", pr->path, pr->winline[f], why);
    return sky_fail(err, SKY_EPARSE, "%s:%zu: %s (the row at line %zu)", pr->path, pr->winline[m - 1], why,
                    pr->winline[f]);
}

/* ------------------------------------------------------------ stage 3 */
static double slot_x(const sky_profile_reader *pr, size_t k)
{
    return pr->g.x0 + (double)(k - pr->g.k0) * pr->g.dx;
}

/* Append slot tail (a row when row != NULL, else missing) to the ring. */
static void push_slot(sky_profile_reader *pr, const double *row, size_t line)
{
    size_t i = pr->tail % pr->S, nc = pr->nc;
    pr->sx[i] = row ? row[0] : NAN;
    for (size_t c = 0; c < nc; c++) pr->sv[i * nc + c] = row ? row[c + 1] : NAN;
    pr->sline[i] = line;
    pr->tail++;
}

static int valid(const sky_profile_reader *pr, size_t k, size_t c)
{
    size_t i = k % pr->S;
    return !isnan(pr->sx[i]) && !isnan(pr->sv[i * pr->nc + c]);
}

/* Remember the values of slot k as each column's last one. */
static void take_left(sky_profile_reader *pr, size_t k)
{
    size_t i = k % pr->S;
    for (size_t c = 0; c < pr->nc; c++)
        if (valid(pr, k, c)) {
            pr->hasL[c] = 1;
            pr->Lx[c] = pr->sx[i];
            pr->Lv[c] = pr->sv[i * pr->nc + c];
            pr->Lk[c] = k;
        }
}

typedef enum { D_EMIT, D_DROP, D_BREAK, D_NEED } decision;

/* Decide the head slot; for D_EMIT its values are in pr->orow. */
static decision decide(sky_profile_reader *pr, double *orow)
{
    size_t h = pr->head, i = h % pr->S, nc = pr->nc, gap = pr->max_gap;
    double xg = slot_x(pr, h), xr = pr->sx[i];
    int has_row = !isnan(xr), on = has_row && (xr == xg || fabs(xr - xg) <= STEP_RTOL * pr->g.dx);
    /* per column: need (more rows), nol (no value before: the start of a piece), lng (a long gap: 1,
       or the end of the rows: -1) */
    int need = 0, nol = 0, lng = 0, ended = pr->eof || pr->flushing;
    for (size_t c = 0; c < nc; c++) {
        double v = pr->sv[i * nc + c];
        int here = has_row && !isnan(v);
        if (here && on) { orow[c] = v; continue; }
        double lx, lv, rx = 0, rv = 0;
        size_t lk, rk = 0;
        if (here && xr < xg) { lx = xr; lv = v; lk = h; }
        else if (pr->hasL[c]) { lx = pr->Lx[c]; lv = pr->Lv[c]; lk = pr->Lk[c]; }
        else { nol = 1; continue; }
        int found = 0;
        if (here && xr > xg) { rx = xr; rv = v; rk = h; found = 1; }
        for (size_t j = h + 1; !found && j < pr->tail; j++)
            if (valid(pr, j, c)) {
                size_t q = j % pr->S;
                rx = pr->sx[q]; rv = pr->sv[q * nc + c]; rk = j; found = 1;
            }
        if (found) {
            if (rk - lk - 1 > gap) { lng = 1; continue; }
            orow[c] = lv + (rv - lv) * ((xg - lx) / (rx - lx));
            continue;
        }
        if (pr->tail - 1 >= lk + gap + 1) lng = 1;
        else if (!ended) need = 1;
        else if (!lng) lng = -1;   /* no more rows: the end of the record */
    }
    if (need) return D_NEED;
    if (!nol && !lng) return D_EMIT;
    if (!nol && lng == 1 && pr->piece_rows > 0) return D_BREAK;
    return D_DROP;
}

/* Emit the head: statistics, the column's left values, the output x. */
static void emit_head(sky_profile_reader *pr, const double *orow)
{
    size_t h = pr->head, i = h % pr->S;
    double xg = slot_x(pr, h), xr = pr->sx[i];
    int on = !isnan(xr) && (xr == xg || fabs(xr - xg) <= STEP_RTOL * pr->g.dx);
    if (!isnan(xr) && !on) pr->st.rows_resampled++;
    for (size_t c = 0; c < pr->nc; c++) {
        if (valid(pr, h, c)) continue;
        pr->st.samples_filled++;
        if (pr->Lk[c] + 1 == h) pr->st.gaps_filled++;
    }
    take_left(pr, h);
    double x = on ? xr : xg;
    if (pr->st.rows_out == 0) pr->out_first_x = x;
    pr->out_last_x = x;
    if (pr->piece_rows == 0) {   /* a long gap counts when a piece follows it */
        if (pr->st.pieces) pr->st.long_gaps++;
        pr->st.pieces++;
        if (pr->st.pieces == 2) {   /* decided with the rows up to decide_line (the step estimate's too) */
            pr->resume_line = pr->sline[i];
            pr->decide_line = pr->last_row_line;
            pr->gap_from_line = pr->last_emit_line;
        }
    }
    pr->piece_rows++;
    pr->st.rows_out++;
    double n = (double)pr->st.rows_out;
    for (size_t c = 0; c < pr->nc; c++) {   /* Welford: mean and sum of squared deviations */
        double d = orow[c] - pr->mean[c];
        pr->mean[c] += d / n;
        pr->m2[c] += d * (orow[c] - pr->mean[c]);
    }
    pr->last_emit_line = pr->sline[i];
    pr->head++;
}

static void end_piece(sky_profile_reader *pr)
{
    pr->piece_rows = 0;
    memset(pr->hasL, 0, pr->nc);
}

/* Place the row in pr->raw (its line in pr->last_row_line): into the ring
 * after its missing slots, or held back (pr->pend) while the ring flushes
 * before a gap of more than max_gap missing slots. */
static int place_row(sky_profile_reader *pr, const double *row, size_t line, sky_error *err)
{
    grid g = pr->g;
    size_t k;
    double dev;
    int restart;
    char why[400];
    if (grid_place(&g, row[0], pr->max_gap, &k, &dev, &restart, why, sizeof why, AXIS_UNIT(pr)))
        return sky_fail(err, SKY_EPARSE, "%s:%zu: %s", pr->path, line, why);
    if (fabs(dev) > pr->st.max_jitter) {
        pr->st.max_jitter = fabs(dev);
        pr->st.max_jitter_frac = fabs(dev) / g.dx;
    }
    memcpy(pr->pend, row, pr->width * sizeof *row);
    pr->pend_line = line;
    pr->pend_k = k;
    size_t nmiss = pr->g.started ? k - pr->g.klast - 1 : 0;
    if (restart || nmiss > pr->max_gap) {
        pr->pend_grid = g;
        pr->flushing = 1;
        return SKY_OK;
    }
    pr->g = g;
    pr->nmiss = nmiss;
    pr->queued = 1;
    return SKY_OK;
}

/* The next event: a row into pr->orow, the end of a piece, or the end. */
static int produce(sky_profile_reader *pr, event *ev, sky_error *err)
{
    for (;;) {
        if (pr->head < pr->tail) {
            decision d = decide(pr, pr->orow);
            if (d == D_EMIT) { emit_head(pr, pr->orow); *ev = EV_ROW; return SKY_OK; }
            if (d == D_BREAK) { end_piece(pr); *ev = EV_BREAK; return SKY_OK; }
            if (d == D_DROP) {
                take_left(pr, pr->head);
                if (!isnan(pr->sx[pr->head % pr->S])) pr->st.rows_trimmed++;
                pr->head++;
                continue;
            }
        } else if (pr->flushing) {   /* the ring is empty: the long gap ends the piece */
            pr->flushing = 0;
            pr->g = pr->pend_grid;
            pr->head = pr->tail = pr->pend_k;
            push_slot(pr, pr->pend, pr->pend_line);
            if (pr->piece_rows > 0) { end_piece(pr); *ev = EV_BREAK; return SKY_OK; }
            memset(pr->hasL, 0, pr->nc);
            continue;
        } else if (pr->eof) {
            *ev = EV_END;
            return SKY_OK;
        }
        /* D_NEED or an empty ring: more input */
        if (pr->queued) {
            if (pr->nmiss) { push_slot(pr, NULL, pr->pend_line); pr->nmiss--; continue; }
            push_slot(pr, pr->pend, pr->pend_line);
            pr->queued = 0;
            continue;
        }
        if (pr->flushing) continue;   /* decide() treats the held row as the end */
        if (pr->wpos < pr->wn) {
            int rc = place_row(pr, pr->win + pr->wpos * pr->width, pr->winline[pr->wpos], err);
            pr->wpos++;
            if (rc) return rc;
            continue;
        }
        int st = read_raw(pr, err);
        if (st == 1) { pr->eof = 1; continue; }
        if (st) return st;
        int rc = place_row(pr, pr->raw, pr->last_row_line, err);
        if (rc) return rc;
    }
}

/* The notes, once, at the end of a successful read. */
static int add_note(sky_profile_reader *pr, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int add_note(sky_profile_reader *pr, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    char **grown = sky_realloc(pr->notes, (pr->nnotes + 1) * sizeof *grown);
    if (!grown) return SKY_ENOMEM;
    pr->notes = grown;
    if (!(pr->notes[pr->nnotes] = sky_strdup(buf))) return SKY_ENOMEM;
    pr->nnotes++;
    return SKY_OK;
}

static int make_notes(sky_profile_reader *pr, sky_error *err)
{
    const sky_profile_stats *s = &pr->st;
    const char *p = pr->path, *u = AXIS_UNIT(pr);
    int rc = SKY_OK;
    if (s->gaps_filled)
        rc |= add_note(pr, "%s: %zu short gap%s (%zu sample%s) filled by linear interpolation", p, s->gaps_filled,
                       s->gaps_filled == 1 ? "" : "s", s->samples_filled, s->samples_filled == 1 ? "" : "s");
    if (s->rows_resampled)
        rc |= add_note(pr, "%s: %s jitter up to %.3g %s (%.0f %% of the %.6g %s step): %zu row%s resampled onto "
                       "the uniform grid by linear interpolation", p, pr->axis == SKY_AXIS_TIME ? "t" : "x",
                       s->max_jitter, u, 100 * s->max_jitter_frac, s->dx, u, s->rows_resampled,
                       s->rows_resampled == 1 ? "" : "s");
    if (s->long_gaps)
        rc |= add_note(pr, "%s: %zu gap%s longer than %zu samples: the record is split into %zu pieces", p,
                       s->long_gaps, s->long_gaps == 1 ? "" : "s", pr->max_gap, s->pieces);
    if (s->rows_trimmed)
        rc |= add_note(pr, "%s: %zu row%s dropped at the ends of the record or of its pieces (a column without "
                       "a value there; gaps at the ends are not interpolated)", p, s->rows_trimmed,
                       s->rows_trimmed == 1 ? "" : "s");
    for (size_t c = 0; c < pr->nc; c++) {
        double sd = s->rows_out > 1 ? sqrt(pr->m2[c] / (double)(s->rows_out - 1)) : 0.0;
        if (pr->is_m[c] && sd > MM_AS_M_STD)
            rc |= add_note(pr, "%s: column '%s' is labelled m but its standard deviation is %.3g m: millimetres "
                           "labelled m? (track irregularities are millimetres)", p, pr->names[c], sd);
    }
    if (rc) return sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", p, pr->r.lineno);
    return SKY_OK;
}

/* The end: too few rows is an error, else the notes. */
static int finish(sky_profile_reader *pr, sky_error *err)
{
    const char *p = pr->path;
    size_t out = pr->st.rows_out;
    pr->st.dx = pr->dx_nom;
    if (pr->nraw == 0) return sky_fail(err, SKY_EPARSE, "%s:%zu: header only: no data rows", p, pr->r.header_line);
    if (pr->nraw == 1)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: only one data row; need at least 2 to define the step", p,
                        pr->last_row_line);
    if (out == 0)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: no row has a value in every column (%zu data rows, all in "
                        "gaps at the ends)", p, pr->last_row_line, pr->nraw);
    if (out == 1)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: only one row with a value in every column (%zu data rows; gaps "
                        "at the ends are dropped); need at least 2", p, pr->last_row_line, pr->nraw);
    return make_notes(pr, err);
}

int sky_profile_next(sky_profile_reader *pr, double *const *cols, size_t max, size_t *got, sky_error *err)
{
    *got = 0;
    pr->piece_end = 0;
    if (pr->at_end) return SKY_OK;
    if (pr->deferred) {   /* an error met while looking past the last call's rows */
        pr->at_end = 1;
        *err = pr->derr;
        return pr->deferred;
    }
    int rc = SKY_OK;
    if (!pr->have_win) {
        if ((rc = fill_window(pr, err))) { pr->at_end = 1; return rc; }
        pr->g.dx = pr->dx_nom;
    }
    size_t k = 0;
    for (;;) {
        event ev;
        if (pr->held) {   /* the row looked at after the last call's rows */
            ev = EV_ROW;
            pr->held = 0;
        } else if ((rc = produce(pr, &ev, k ? &pr->derr : err))) {
            break;
        }
        if (ev == EV_ROW) {
            if (k == max) { pr->held = 1; break; }
            for (size_t c = 0; c < pr->nc; c++)
                if (cols[c]) cols[c][k] = pr->orow[c];   /* NULL: a column not asked for */
            k++;
            continue;   /* also at k == max: a piece that ends here is reported with these rows */
        }
        if (ev == EV_BREAK) {
            if (k) { pr->piece_end = 1; break; }
            continue;
        }
        if (k) break;   /* EV_END: the next call reports it */
        rc = finish(pr, err);
        pr->at_end = 1;
        break;
    }
    if (rc && k) {   /* deliver the rows; the error comes with the next call */
        pr->deferred = rc;
        *got = k;
        return SKY_OK;
    }
    if (rc) pr->at_end = 1;   /* the first error is the only one */
    *got = rc ? 0 : k;
    return rc;
}

/* ------------------------------------------------------------ whole file */
int sky_profile_read_opts(const char *path, const sky_profile_options *opt, sky_profile **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the profile");
    *out = NULL;
    sky_profile_reader *pr;
    int rc = open_reader(path, opt, &pr, err);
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
            /* the first block: 1024 rows, fewer for a wide file (at most LOOK_DOUBLES numbers) */
            size_t ncap = cap ? 2 * cap : nc < LOOK_DOUBLES / 1024 ? 1024 : LOOK_DOUBLES / nc < 16 ? 16 : LOOK_DOUBLES / nc;
            double *grown = ncap > SIZE_MAX / sizeof(double) / nc ? NULL : sky_malloc(ncap * nc * sizeof *grown);
            if (!grown) {   /* name the cause: the record is held whole */
                rc = sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory holding the record whole: %zu rows of %zu "
                              "columns (%.3g MB)", path, pr->r.lineno, ncap, nc, (double)ncap * (double)nc * 8e-6);
                goto done;
            }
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
        if (pr->st.pieces > 1) {   /* a whole-file read is one piece */
            /* named at the line that decided it (so the file cut there fails alike): the row that resumes
               the record, or a later one when the step estimate or the interpolation needed that */
            char where[64] = "here";
            if (pr->decide_line != pr->resume_line) snprintf(where, sizeof where, "at line %zu", pr->resume_line);
            rc = sky_fail(err, SKY_EPARSE, "%s:%zu: the record resumes %s after a gap longer than the %zu "
                          "samples that are filled by interpolation (the last row before it: line %zu); this "
                          "command needs one unbroken record: cut the file at the gap, or fill it", path,
                          pr->decide_line, where, pr->max_gap, pr->gap_from_line);
            goto done;
        }
    }
    /* pack the columns (c·n <= c·cap, so moving forward in order is safe) */
    for (size_t c = 1; c < nc; c++) memmove(data + c * n, data + c * cap, n * sizeof *data);
    p->n = n;
    sky_profile_reader_step(pr, &p->x0, &p->dx, NULL);
    p->data = data;
    data = NULL;
    p->stats = pr->st;
    p->notes = pr->notes;   /* handed over */
    p->nnotes = pr->nnotes;
    pr->notes = NULL;
    pr->nnotes = 0;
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

int sky_profile_read(const char *path, sky_profile **out, sky_error *err)
{
    return sky_profile_read_opts(path, NULL, out, err);
}

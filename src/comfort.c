/* Ride comfort from acceleration signals (include/skytrain/comfort.h):
 * EN 12299 standard method, Sperling's Wz, and the acceleration CSV reader. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "internal.h"
#include "skytrain/comfort.h"

/* ------------------------------------------------------------------ basics */

sky_weighting sky_comfort_weighting(sky_axis a) { return a == SKY_AXIS_Z ? SKY_W_B : SKY_W_D; }

const char *sky_axis_name(sky_axis a)
{
    static const char *const n[3] = {"x", "y", "z"};
    return (unsigned)a < 3 ? n[a] : "?";
}

size_t sky_comfort_window_samples(double fs)
{
    if (!(fs > 0) || !isfinite(fs)) return 1;
    double m = floor(SKY_COMFORT_WINDOW_S * fs + 0.5);
    if (m < 1) return 1;
    if (m > (double)(SIZE_MAX / 2)) return SIZE_MAX / 2;
    return (size_t)m;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int sky_percentile(const double *v, size_t n, double p, double *out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the percentile");
    *out = NAN;
    if (n == 0 || !v) return sky_fail(err, SKY_EINVAL, "percentile of no values");
    if (!(p >= 0 && p <= 100)) return sky_fail(err, SKY_EINVAL, "percentile must be in [0, 100] (got %g)", p);
    for (size_t i = 0; i < n; i++)
        if (isnan(v[i])) return sky_fail(err, SKY_EINVAL, "percentile: value %zu is NaN", i);
    if (n > SIZE_MAX / sizeof(double)) return sky_fail(err, SKY_ENOMEM, "percentile: too many values");
    double *s = sky_malloc(n * sizeof *s);
    if (!s) return sky_fail(err, SKY_ENOMEM, "out of memory for a percentile of %zu values", n);
    memcpy(s, v, n * sizeof *s);
    qsort(s, n, sizeof *s, cmp_double);
    double h = (double)(n - 1) * p / 100.0;
    size_t lo = (size_t)floor(h);
    if (lo >= n - 1) *out = s[n - 1];
    else *out = s[lo] + (h - (double)lo) * (s[lo + 1] - s[lo]);
    sky_free(s);
    return SKY_OK;
}

double sky_comfort_nmv(double ax95, double ay95, double az95)
{
    double v = 6.0 * sqrt(ax95 * ax95 + ay95 * ay95 + az95 * az95);
    return isfinite(v) || !isfinite(ax95 + ay95 + az95) ? v : 6.0 * hypot(hypot(ax95, ay95), az95);   /* squares overflowed */
}

/* ---------------------------------------------------------- one axis */

enum { CHUNK = 1024 };

/* Neumaier-compensated sum. */
typedef struct ksum { double s, c; } ksum;
static void ksum_add(ksum *k, double x)
{
    double t = k->s + x;
    if (fabs(k->s) >= fabs(x)) k->c += (k->s - t) + x;
    else k->c += (x - t) + k->s;
    k->s = t;
}
static double ksum_value(const ksum *k) { return k->s + k->c; }

/* Σ y² = 4^e (s + c) of samples of any size: the squares of samples up to
 * DBL_MAX overflow, so once a sample reaches 2^SSQ_BIG the sum is kept in
 * units of 4^e (e grows, a power of two: exact).  Below that e = 0, and the
 * sums are the plain ones bit for bit. */
enum { SSQ_BIG = 480 };
typedef struct ssq { ksum k; int e; } ssq;
static void ssq_rescale(ssq *q, int e)   /* to a larger e */
{
    q->k.s = ldexp(q->k.s, 2 * (q->e - e));
    q->k.c = ldexp(q->k.c, 2 * (q->e - e));
    q->e = e;
}
static void ssq_add(ssq *q, double y)
{
    double t = ldexp(y, -q->e);
    if (fabs(t) >= 0x1p480) {
        int ey;
        frexp(y, &ey);
        ssq_rescale(q, ey - SSQ_BIG + 20);   /* |y| / 2^e < 2^460 */
        t = ldexp(y, -q->e);
    }
    ksum_add(&q->k, t * t);
}
static void ssq_merge(ssq *into, ssq *from)
{
    if (from->e > into->e) ssq_rescale(into, from->e);
    else if (from->e < into->e) ssq_rescale(from, into->e);
    ksum_add(&into->k, ksum_value(&from->k));
}
/* sqrt(Σ y² / n) */
static double ssq_rms(const ssq *q, double n) { return ldexp(sqrt(ksum_value(&q->k) / n), q->e); }

struct sky_comfort_axis {
    sky_wfilter *f;
    double fs;
    size_t wlen;           /* samples per window     */
    size_t count;          /* samples pushed         */
    ssq total;             /* Σ y² over all samples  */
    ssq win;               /* Σ y² in the open window */
    size_t wcount;         /* samples in it          */
    double *series;
    size_t nwin, cap;
    double buf[CHUNK];
};

int sky_comfort_axis_create(sky_weighting w, double fs, sky_comfort_axis **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the comfort accumulator");
    *out = NULL;
    sky_comfort_axis *a = sky_calloc(1, sizeof *a);
    if (!a) return sky_fail(err, SKY_ENOMEM, "out of memory for the comfort accumulator");
    int rc = sky_wfilter_create(w, fs, &a->f, err);
    if (rc) { sky_free(a); return rc; }
    a->fs = fs;
    a->wlen = sky_comfort_window_samples(fs);
    *out = a;
    return SKY_OK;
}

void sky_comfort_axis_destroy(sky_comfort_axis *a)
{
    if (!a) return;
    sky_wfilter_destroy(a->f);
    sky_free(a->series);
    sky_free(a);
}

static int add_window(sky_comfort_axis *a, double v, sky_error *err)
{
    if (a->nwin == a->cap) {
        size_t cap = a->cap ? 2 * a->cap : 64;
        double *s = sky_malloc(cap * sizeof *s);
        if (!s) return sky_fail(err, SKY_ENOMEM, "out of memory for %zu window values", cap);
        if (a->nwin) memcpy(s, a->series, a->nwin * sizeof *s);
        sky_free(a->series);
        a->series = s;
        a->cap = cap;
    }
    a->series[a->nwin++] = v;
    return SKY_OK;
}

int sky_comfort_axis_push(sky_comfort_axis *a, const double *x, size_t n, sky_error *err)
{
    if (!a) return sky_fail(err, SKY_EINVAL, "no comfort accumulator");
    if (n && !x) return sky_fail(err, SKY_EINVAL, "no samples");
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return sky_fail(err, SKY_EINVAL, "sample %zu (%g) is not finite", a->count + i, x[i]);
    if (n && a->count == 0) sky_wfilter_prime(a->f, x[0]);
    while (n) {
        size_t m = n < CHUNK ? n : CHUNK;
        sky_wfilter_run(a->f, x, a->buf, m);
        for (size_t i = 0; i < m; i++) {
            if (!isfinite(a->buf[i]))
                return sky_fail(err, SKY_ERANGE, "the weighted signal overflows a double at sample %zu (input %g): "
                                "the accelerations are too large; rescale them", a->count + i, x[i]);
            ssq_add(&a->win, a->buf[i]);
            if (++a->wcount == a->wlen) {
                int rc = add_window(a, ssq_rms(&a->win, (double)a->wlen), err);
                if (rc) return rc;
                ssq_merge(&a->total, &a->win);
                a->win = (ssq){{0, 0}, 0};
                a->wcount = 0;
            }
        }
        a->count += m;
        x += m;
        n -= m;
    }
    return SKY_OK;
}

size_t sky_comfort_axis_samples(const sky_comfort_axis *a) { return a->count; }

double sky_comfort_axis_rms(const sky_comfort_axis *a)
{
    if (!a->count) return NAN;
    int e = a->total.e > a->win.e ? a->total.e : a->win.e;
    double v = ldexp(ksum_value(&a->total.k), 2 * (a->total.e - e)) + ldexp(ksum_value(&a->win.k), 2 * (a->win.e - e));
    return ldexp(sqrt(v / (double)a->count), e);
}

size_t sky_comfort_axis_windows(const sky_comfort_axis *a) { return a->nwin; }
const double *sky_comfort_axis_series(const sky_comfort_axis *a) { return a->series; }

int sky_comfort_axis_a95(const sky_comfort_axis *a, double *a95, sky_error *err)
{
    if (!a || !a95) return sky_fail(err, SKY_EINVAL, "no comfort accumulator");
    *a95 = NAN;
    if (a->nwin == 0)
        return sky_fail(err, SKY_EDOMAIN, "a_95 needs at least one complete %g s window (%zu samples at %g Hz); "
                        "got %zu samples", SKY_COMFORT_WINDOW_S, a->wlen, a->fs, a->count);
    return sky_percentile(a->series, a->nwin, SKY_COMFORT_PERCENTILE, a95, err);
}

int sky_comfort_signal(sky_weighting w, double fs, const double *x, size_t n, double *series,
                       sky_comfort_axis_result *res, sky_error *err)
{
    if (!res) return sky_fail(err, SKY_EINVAL, "no place for the result");
    res->rms = res->a95 = NAN;
    res->nwin = 0;
    sky_comfort_axis *a;
    int rc = sky_comfort_axis_create(w, fs, &a, err);
    if (rc) return rc;
    if ((rc = sky_comfort_axis_push(a, x, n, err))) goto out;
    res->rms = sky_comfort_axis_rms(a);
    res->nwin = a->nwin;
    if (series && a->nwin) memcpy(series, a->series, a->nwin * sizeof *series);
    if (a->nwin) rc = sky_comfort_axis_a95(a, &res->a95, err);
out:
    sky_comfort_axis_destroy(a);
    return rc;
}

/* ---------------------------------------------------------------- Sperling */

int sky_sperling_wz_psd(const double *freq, const double *psd, size_t n, int lateral, double *wz, sky_error *err)
{
    if (!wz) return sky_fail(err, SKY_EINVAL, "no place for Wz");
    *wz = NAN;
    if (!freq || !psd || n < 2) return sky_fail(err, SKY_EINVAL, "Wz needs a PSD at >= 2 frequencies (got %zu)", n);
    for (size_t k = 0; k < n; k++) {
        if (!(freq[k] >= 0) || !isfinite(freq[k]))
            return sky_fail(err, SKY_EINVAL, "Wz: frequency %zu (%g Hz) must be finite and >= 0", k, freq[k]);
        if (k && !(freq[k] > freq[k - 1]))
            return sky_fail(err, SKY_EINVAL, "Wz: frequencies must increase (%g Hz after %g Hz at %zu)", freq[k],
                            freq[k - 1], k);
        if (!(psd[k] >= 0) || !isfinite(psd[k]))
            return sky_fail(err, SKY_EINVAL, "Wz: PSD value %zu (%g) must be finite and >= 0", k, psd[k]);
    }
    ksum s = {0, 0};
    double prev = 0;
    for (size_t k = 0; k < n; k++) {
        double b = 100.0 * sky_sperling_B(freq[k], lateral), g = b * b * psd[k];
        if (k) ksum_add(&s, 0.5 * (g + prev) * (freq[k] - freq[k - 1]));
        prev = g;
    }
    *wz = pow(2.0 * ksum_value(&s), 0.15);
    return SKY_OK;
}

sky_welch_config sky_sperling_welch_config(double fs, size_t n)
{
    sky_welch_config c = sky_welch_default();
    c.fs = fs;
    c.window = SKY_WIN_HANN;
    c.detrend = SKY_DETREND_CONSTANT;
    c.average = SKY_AVG_MEAN;
    size_t want = 2;
    double target = 10.0 * fs;
    if (isfinite(target) && target > 2) {
        double e = floor(log2(target) + 0.5);
        if (e > 40) e = 40;
        want = (size_t)1 << (int)e;
    }
    size_t cap = 2;
    while (cap <= n / 2) cap *= 2;   /* largest power of two <= n (n >= 2) */
    c.nperseg = want < cap ? want : cap;
    c.noverlap = c.nperseg / 2;
    return c;
}

int sky_sperling_wz_signal(const double *x, size_t n, double fs, int lateral, double *wz, sky_error *err)
{
    if (!wz) return sky_fail(err, SKY_EINVAL, "no place for Wz");
    *wz = NAN;
    if (!(fs > 0) || !isfinite(fs)) return sky_fail(err, SKY_EINVAL, "Wz: sample rate must be > 0 Hz (got %g)", fs);
    if (!x || n < 2) return sky_fail(err, SKY_EINVAL, "Wz needs at least 2 samples (got %zu)", n);
    sky_welch_config c = sky_sperling_welch_config(fs, n);
    size_t nf = c.nperseg / 2 + 1;
    double *psd = sky_malloc(nf * sizeof *psd), *fr = sky_malloc(nf * sizeof *fr);
    int rc;
    if (!psd || !fr) rc = sky_fail(err, SKY_ENOMEM, "out of memory for a %zu-bin PSD", nf);
    else if (!(rc = sky_welch_estimate(&c, x, n, psd, err))) {
        for (size_t k = 0; k < nf; k++) fr[k] = (double)k * fs / (double)c.nperseg;
        rc = sky_sperling_wz_psd(fr, psd, nf, lateral, wz, err);
    }
    sky_free(psd);
    sky_free(fr);
    return rc;
}

/* ---------------------------------------------------------- CSV reader */

struct sky_accel_reader {
    char *path;
    sky_csv_reader csv;   /* the lines; csv.path is path */
    size_t width;         /* fields per row            */
    int col[3];           /* field of ax, ay, az or -1 */
    char **fields;
    double *vals;         /* one row's values (width; kept from pass 1) */
    size_t rows_read;     /* in pass 2                 */
    double amax[3];       /* max |sample| per axis (pass 1) */
    sky_accel_info info;
};

/* Half a unit in the last printed digit of a decimal number. */
static double print_half_unit(const char *s)
{
    const char *e = strpbrk(s, "eE"), *dot = strchr(s, '.');
    long ex = e ? strtol(e + 1, NULL, 10) : 0;
    /* an exponent beyond any double's (strtol clamps at LONG_MIN/MAX) gives
     * 0 or inf below all the same, without overflowing ex − dec */
    if (ex > 100000) ex = 100000;
    if (ex < -100000) ex = -100000;
    long dec = 0;
    if (dot && (!e || dot < e))
        for (const char *c = dot + 1; *c >= '0' && *c <= '9' && (!e || c < e); c++) dec++;
    return 0.5 * pow(10.0, (double)(ex - dec));
}

static const char *const AXCOL[3] = {"ax", "ay", "az"};

/* A column comfort does not read: its name ends in '_' and a unit that is not
 * an acceleration's (e.g. phi_rad, y_m, beta_rad from simulate --track). */
static int skipped_column(const char *name)
{
    static const char *const UNITS[] = {"m", "mm", "cm", "km", "s", "ms", "mps", "kmh", "rad", "mrad",
                                        "radps", "deg", "degps", "hz"};
    const char *u = strrchr(name, '_');
    if (!u || u == name) return 0;
    for (size_t k = 0; k < sizeof UNITS / sizeof *UNITS; k++)
        if (strcmp(u + 1, UNITS[k]) == 0) return 1;
    return 0;
}

static int parse_header(sky_accel_reader *r, sky_error *err)
{
    int rc = sky_csv_header(&r->csv, err);
    if (rc) return rc;
    size_t width = sky_csv_count_fields(r->csv.line);
    if (!r->fields) {
        r->fields = sky_malloc(width * sizeof *r->fields);
        if (!r->fields) return sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory", r->path, r->csv.lineno);
    } else if (width != r->width) {
        return sky_fail(err, SKY_EIO, "%s: the file changed while it was read", r->path);
    }
    r->width = width;
    sky_csv_split(r->csv.line, r->fields, width);
    const char *t = sky_csv_unquote(r->fields[0]);
    if (strcmp(t, "t_s") != 0)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: the first column must be t_s (time in s), not '%.40s'", r->path,
                        r->csv.lineno, t);
    if (width < 2)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: no acceleration column: need t_s, then one or more of ax, ay, "
                        "az (m/s^2)", r->path, r->csv.lineno);
    for (int a = 0; a < 3; a++) r->col[a] = -1;
    for (size_t c = 1; c < width; c++) {
        const char *name = sky_csv_unquote(r->fields[c]);
        int a = -1;
        for (int k = 0; k < 3; k++)
            if (strcmp(name, AXCOL[k]) == 0) a = k;
        if (a < 0 && skipped_column(name)) continue;
        if (a < 0)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu '%.40s' is not ax, ay or az (accelerations in "
                            "m/s^2)", r->path, r->csv.lineno, c + 1, name);
        if (r->col[a] >= 0)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: column %s appears twice (columns %d and %zu)", r->path,
                            r->csv.lineno, name, r->col[a] + 1, c + 1);
        r->col[a] = (int)c;
    }
    for (int a = 0; a < 3; a++) r->info.has[a] = r->col[a] >= 0;
    if (!r->info.has[0] && !r->info.has[1] && !r->info.has[2])
        return sky_fail(err, SKY_EPARSE, "%s:%zu: no acceleration column: need t_s, then one or more of ax, ay, "
                        "az (m/s^2)", r->path, r->csv.lineno);
    return SKY_OK;
}

/* The next data row's fields into vals[width] and its time's print
 * half-unit; 1 at the end, 0 for a row, −code after recording an error. */
static int next_row(sky_accel_reader *r, double *vals, double *half, sky_error *err)
{
    int st = sky_csv_row(&r->csv, r->fields, r->width, err);
    if (st) return st;
    for (size_t c = 0; c < r->width; c++) {
        if (c > 0 && r->col[0] != (int)c && r->col[1] != (int)c && r->col[2] != (int)c) {
            vals[c] = NAN;   /* a skipped column: not read */
            continue;
        }
        int bad = sky_csv_number(r->fields[c], &vals[c]);
        const char *col = c == 0 ? "t_s" : r->col[0] == (int)c ? "ax" : r->col[1] == (int)c ? "ay" : "az";
        static const char *const what[4] = {"", "is not a number", "is not finite (NaN or infinite)",
                                            "overflows a double"};
        if (bad) {
            if (r->fields[c][0] == '\0')
                return -sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s) is empty", r->path, r->csv.lineno,
                                 c + 1, col);
            return -sky_fail(err, SKY_EPARSE, "%s:%zu: column %zu (%s): '%.40s' %s", r->path, r->csv.lineno,
                             c + 1, col, r->fields[c], what[bad]);
        }
    }
    *half = print_half_unit(r->fields[0]);
    return 0;
}

void sky_accel_close(sky_accel_reader *r)
{
    if (!r) return;
    sky_csv_close(&r->csv);
    sky_free(r->fields);
    sky_free(r->vals);
    sky_free(r->path);
    sky_free(r);
}

int sky_accel_open(const char *path, double fs, sky_accel_reader **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the reader");
    *out = NULL;
    if (!path) return sky_fail(err, SKY_EINVAL, "no acceleration file name");
    if (!(fs >= 0) || !isfinite(fs))
        return sky_fail(err, SKY_EINVAL, "sample rate must be a finite number > 0 Hz, or 0 to take it from the time "
                        "column (got %g)", fs);
    sky_accel_reader *r = sky_calloc(1, sizeof *r);
    if (!r) return sky_fail(err, SKY_ENOMEM, "%s: out of memory", path);
    r->path = sky_strdup(path);
    if (!r->path) { sky_free(r); return sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); }
    int rc;
    double *vals = NULL;
    if (sky_csv_open(&r->csv, r->path)) {
        rc = sky_fail(err, SKY_EIO, "%s: cannot open: %s", path, strerror(errno));
        goto fail;
    }
    struct stat st;
    if (stat(r->path, &st) == 0 && !S_ISREG(st.st_mode)) {   /* a pipe cannot be read twice */
        rc = sky_fail(err, SKY_EINVAL, "%s: not a regular file (a pipe?): the record is read twice, so save it "
                      "to a file first", path);
        goto fail;
    }
    if ((rc = parse_header(r, err))) goto fail;
    vals = sky_malloc(r->width * sizeof *vals);
    if (!vals) { rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); goto fail; }

    double t0 = 0, tprev = 0, h0 = 0, h1 = 0, hprev = 0, nominal = fs > 0 ? 1.0 / fs : 0;
    size_t n = 0;
    for (;;) {
        double h;
        int st = next_row(r, vals, &h, err);
        if (st < 0) { rc = -st; goto fail; }
        if (st == 1) break;
        double t = vals[0];
        if (n == 0) {
            t0 = t;
            h0 = h;
        } else {
            double step = t - tprev;
            if (!(step > 0)) {
                rc = sky_fail(err, SKY_EPARSE, "%s:%zu: time %.15g s %s the previous row's %.15g s", path, r->csv.lineno,
                              t, step == 0 ? "repeats" : "is before", tprev);
                goto fail;
            }
            double tol;
            if (n == 1 && fs == 0) { nominal = step; h1 = h; }
            if (fs > 0) tol = h + hprev + 1e-6 * nominal;
            else tol = h + hprev + h0 + h1 + 1e-6 * nominal;
            if (fabs(step - nominal) > tol) {
                const char *base = fs > 0 ? "1/fs" : "the first step";
                if (step > 1.5 * nominal)
                    rc = sky_fail(err, SKY_EPARSE, "%s:%zu: gap in time: step %.9g s is %.3g times %s %.9g s", path,
                                  r->csv.lineno, step, step / nominal, base, nominal);
                else
                    rc = sky_fail(err, SKY_EPARSE, "%s:%zu: irregular time step %.9g s: differs from %s %.9g s by "
                                  "%.3g s, more than the print rounding allows (%.3g s)", path, r->csv.lineno, step,
                                  base, nominal, fabs(step - nominal), tol);
                goto fail;
            }
        }
        tprev = t;
        hprev = h;
        n++;
        r->info.last_line = r->csv.lineno;
        for (int a = 0; a < 3; a++)
            if (r->col[a] >= 0) r->amax[a] = fmax(r->amax[a], fabs(vals[r->col[a]]));
    }
    if (n < 2) {
        rc = sky_fail(err, SKY_EPARSE, "%s:%zu: %s; need at least 2 rows", path, n ? r->info.last_line : r->csv.header_line,
                      n ? "only one data row" : "header only, no data rows");
        goto fail;
    }
    r->info.n = n;
    r->info.t0 = t0;
    r->info.t_last = tprev;
    r->info.fs = fs > 0 ? fs : (double)(n - 1) / (tprev - t0);
    r->vals = vals;   /* pass 2 reuses the row buffer */
    vals = NULL;
    /* rewind for the data pass */
    if (sky_csv_rewind(&r->csv) != 0) {
        rc = sky_fail(err, SKY_EIO, "%s: cannot rewind (not a regular file?): %s", path, strerror(errno));
        vals = NULL;
        goto fail;
    }
    if ((rc = parse_header(r, err))) { vals = NULL; goto fail; }
    *out = r;
    return SKY_OK;
fail:
    sky_free(vals);
    sky_accel_close(r);
    return rc;
}

const sky_accel_info *sky_accel_reader_info(const sky_accel_reader *r) { return &r->info; }

int sky_accel_read(sky_accel_reader *r, double *const x[3], size_t max, size_t *got, sky_error *err)
{
    if (!got) return sky_fail(err, SKY_EINVAL, "no place for the count");
    *got = 0;
    if (!r || !x) return sky_fail(err, SKY_EINVAL, "no reader");
    for (int a = 0; a < 3; a++)
        if (r->info.has[a] && !x[a]) return sky_fail(err, SKY_EINVAL, "no buffer for a%s", sky_axis_name(a));
    double *vals = r->vals;
    size_t k = 0;
    while (k < max && r->rows_read < r->info.n) {
        double h;
        int st = next_row(r, vals, &h, err);
        if (st < 0) return -st;
        if (st == 1) return sky_fail(err, SKY_EIO, "%s: the file changed while it was read", r->path);
        for (int a = 0; a < 3; a++)
            if (r->col[a] >= 0) x[a][k] = vals[r->col[a]];
        k++;
        r->rows_read++;
    }
    *got = k;
    return SKY_OK;
}

/* ------------------------------------------------------- whole report */

void sky_comfort_report_destroy(sky_comfort_report *r)
{
    if (!r) return;
    for (int a = 0; a < 3; a++) sky_free(r->series[a]);
    sky_free(r);
}

int sky_comfort_file(const char *path, double fs, sky_comfort_report **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the report");
    *out = NULL;
    sky_accel_reader *rd = NULL;
    int rc = sky_accel_open(path, fs, &rd, err);
    if (rc) return rc;
    const sky_accel_info *in = sky_accel_reader_info(rd);
    sky_comfort_report *rep = sky_calloc(1, sizeof *rep);
    sky_comfort_axis *ax[3] = {NULL, NULL, NULL};
    sky_welch *we[3] = {NULL, NULL, NULL};
    sky_welch_plan *plan = NULL;
    double *buf[3] = {NULL, NULL, NULL}, *psd = NULL, *fr = NULL;
    enum { BLOCK = 4096 };
    if (!rep) { rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); goto out; }
    rep->info = *in;
    double rate = in->fs;
    size_t wlen = sky_comfort_window_samples(rate);
    rep->window_s = (double)wlen / rate;
    if (in->n < wlen) {
        rc = sky_fail(err, SKY_EDOMAIN, "%s:%zu: only %.4g s of data (%zu samples at %g Hz); EN 12299 needs at "
                      "least one complete %g s window (%zu samples)", path, in->last_line, (double)in->n / rate,
                      in->n, rate, SKY_COMFORT_WINDOW_S, wlen);
        goto out;
    }
    rep->welch = sky_sperling_welch_config(rate, in->n);
    if ((rc = sky_welch_plan_create(&rep->welch, &plan, err))) goto out;
    /* Welch (for Wz) sees an axis whose samples reach 2^400 scaled by 2^-k
     * (a power of two: exact), so that its periodograms stay in range;
     * Wz = (2 S)^0.15 then takes the factor 4^k back as 2^(0.3 k). */
    int wk[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++)
        if (rd->amax[a] >= 0x1p400) frexp(rd->amax[a], &wk[a]);
    for (int a = 0; a < 3; a++) {
        rep->rms[a] = rep->a95[a] = rep->wz[a] = NAN;
        if (!in->has[a]) continue;
        if ((rc = sky_comfort_axis_create(sky_comfort_weighting((sky_axis)a), rate, &ax[a], err))) {
            char msg[sizeof err->msg];
            if (err) {
                snprintf(msg, sizeof msg, "%s", err->msg);
                sky_fail(err, rc, "%s: a%s: %s", path, sky_axis_name((sky_axis)a), msg);
            }
            goto out;
        }
        if ((rc = sky_welch_create(plan, &we[a], err))) goto out;
        if (!(buf[a] = sky_malloc(BLOCK * sizeof *buf[a]))) { rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); goto out; }
    }
    for (;;) {
        size_t got;
        if ((rc = sky_accel_read(rd, buf, BLOCK, &got, err))) goto out;
        if (!got) break;
        for (int a = 0; a < 3; a++) {
            if (!ax[a]) continue;
            if ((rc = sky_comfort_axis_push(ax[a], buf[a], got, err))) goto out;
            if (wk[a])
                for (size_t i = 0; i < got; i++) buf[a][i] = ldexp(buf[a][i], -wk[a]);
            if ((rc = sky_welch_push(we[a], buf[a], got, err))) goto out;
        }
    }
    size_t nf = sky_welch_nfreq(plan);
    psd = sky_malloc(nf * sizeof *psd);
    fr = sky_malloc(nf * sizeof *fr);
    if (!psd || !fr) { rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", path); goto out; }
    sky_welch_freqs(plan, fr);
    for (int a = 0; a < 3; a++) {
        if (!ax[a]) continue;
        rep->rms[a] = sky_comfort_axis_rms(ax[a]);
        rep->nwin = sky_comfort_axis_windows(ax[a]);
        if ((rc = sky_comfort_axis_a95(ax[a], &rep->a95[a], err))) goto out;
        if (!(rep->series[a] = sky_malloc(rep->nwin * sizeof *rep->series[a]))) {
            rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", path);
            goto out;
        }
        memcpy(rep->series[a], sky_comfort_axis_series(ax[a]), rep->nwin * sizeof *rep->series[a]);
        if ((rc = sky_welch_result(we[a], psd, err))) goto out;
        if ((rc = sky_sperling_wz_psd(fr, psd, nf, a != SKY_AXIS_Z, &rep->wz[a], err))) goto out;
        if (wk[a]) rep->wz[a] *= ldexp(exp2(0.3 * (wk[a] % 20)), 6 * (wk[a] / 20));   /* 2^(0.3 k), 0.3 k not rounded */
    }
    rep->nmv = in->has[0] && in->has[1] && in->has[2] ? sky_comfort_nmv(rep->a95[0], rep->a95[1], rep->a95[2]) : NAN;
    rep->lateral = in->has[1] ? 6.0 * rep->a95[1] : NAN;
    *out = rep;
    rep = NULL;
out:
    sky_comfort_report_destroy(rep);
    for (int a = 0; a < 3; a++) {
        sky_comfort_axis_destroy(ax[a]);
        sky_welch_destroy(we[a]);
        sky_free(buf[a]);
    }
    sky_welch_plan_destroy(plan);
    sky_free(psd);
    sky_free(fr);
    sky_accel_close(rd);
    return rc;
}

/* Measured data in one pass (include/skytrain/measure.h): a profile or
 * signal file streamed into Welch estimates. */
#include <math.h>
#include <string.h>
#include "internal.h"
#include "skytrain/measure.h"

enum { BLOCK = 65536, PROGRESS_ROWS = 1 << 20 };
#define BLOCK_BYTES ((size_t)64 << 20)   /* the most a block of rows takes */

struct sky_measure {
    sky_profile_reader *reader;
    size_t nf, ns;
    double *freq;
    double **psd;
    double complex *csd;
    char **name;
    const char **unit;
    double step;
    size_t segments;
};

sky_measure_request sky_measure_default(void)
{
    sky_measure_request r;
    memset(&r, 0, sizeof r);
    r.kind = SKY_MEASURE_COLUMNS;
    r.welch = sky_welch_default();
    sky_profile_options o = SKY_PROFILE_OPTIONS_INIT;
    r.profile = o;
    return r;
}

void sky_measure_destroy(sky_measure *m)
{
    if (!m) return;
    for (size_t i = 0; m->psd && i < m->ns; i++) sky_free(m->psd[i]);
    for (size_t i = 0; m->name && i < m->ns; i++) sky_free(m->name[i]);
    sky_free(m->psd);
    sky_free(m->name);
    sky_free(m->unit);
    sky_free(m->freq);
    sky_free(m->csd);
    sky_profile_close(m->reader);
    sky_free(m);
}

size_t sky_measure_nfreq(const sky_measure *m) { return m ? m->nf : 0; }
const double *sky_measure_freq(const sky_measure *m) { return m ? m->freq : NULL; }
size_t sky_measure_nseries(const sky_measure *m) { return m ? m->ns : 0; }
const double *sky_measure_psd(const sky_measure *m, size_t i) { return m && i < m->ns ? m->psd[i] : NULL; }
const char *sky_measure_name(const sky_measure *m, size_t i) { return m && i < m->ns ? m->name[i] : NULL; }
const char *sky_measure_unit(const sky_measure *m, size_t i) { return m && i < m->ns ? m->unit[i] : NULL; }
const double complex *sky_measure_csd(const sky_measure *m) { return m ? m->csd : NULL; }
double sky_measure_step(const sky_measure *m) { return m ? m->step : NAN; }
size_t sky_measure_segments(const sky_measure *m) { return m ? m->segments : 0; }
const sky_profile_reader *sky_measure_reader(const sky_measure *m) { return m ? m->reader : NULL; }
sky_profile_axis sky_measure_axis(const sky_measure *m)
{
    return m && m->reader ? sky_profile_reader_axis(m->reader) : SKY_AXIS_DISTANCE;
}

/* The column called name, or a "FILE:LINE: no column" error naming them all. */
static int find(const char *path, const sky_profile_reader *r, const char *name, long *col, sky_error *err)
{
    *col = sky_profile_reader_find(r, name);
    if (*col >= 0) return SKY_OK;
    char list[512] = "";
    size_t used = 0, nc = sky_profile_reader_ncols(r);
    for (size_t j = 0; j < nc && used + 1 < sizeof list; j++)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", j ? ", " : "", sky_profile_reader_name(r, j));
    return sky_fail(err, SKY_EPARSE, "%s:%zu: no column '%.60s' (columns: %s)", path,
                    sky_profile_reader_header_line(r), name, list);
}

/* The series of the request as column indices: src[i] (and, for a
 * difference, sub[i] >= 0). */
static int resolve(const char *path, const sky_measure_request *q, const sky_profile_reader *r, long *src, long *sub,
                   size_t *ns, sky_error *err)
{
    size_t nc = sky_profile_reader_ncols(r);
    int rc = SKY_OK;
    switch (q->kind) {
    case SKY_MEASURE_COLUMNS:
        *ns = q->ncolumns ? q->ncolumns : nc;
        for (size_t i = 0; i < *ns && !rc; i++) {
            sub[i] = -1;
            if (q->ncolumns) rc = find(path, r, q->columns[i], &src[i], err);
            else src[i] = (long)i;
        }
        return rc;
    case SKY_MEASURE_CROSSLEVEL:
        *ns = 1;
        sub[0] = -1;
        if (q->ncolumns == 1) return find(path, r, q->columns[0], &src[0], err);
        if (q->ncolumns == 2) {
            if ((rc = find(path, r, q->columns[0], &src[0], err))) return rc;
            return find(path, r, q->columns[1], &sub[0], err);
        }
        if ((src[0] = sky_profile_reader_find(r, "crosslevel")) >= 0) return SKY_OK;
        src[0] = sky_profile_reader_find(r, "left");
        sub[0] = sky_profile_reader_find(r, "right");
        if (src[0] < 0 || sub[0] < 0)
            return sky_fail(err, SKY_EPARSE, "%s:%zu: needs a 'crosslevel' column or 'left' and 'right' columns", path,
                            sky_profile_reader_header_line(r));
        return SKY_OK;
    default: /* SKY_MEASURE_PAIR */
        *ns = 2;
        sub[0] = sub[1] = -1;
        if ((rc = find(path, r, q->columns[0], &src[0], err))) return rc;
        return find(path, r, q->columns[1], &src[1], err);
    }
}

static int check_request(const sky_measure_request *q, sky_error *err)
{
    if ((unsigned)q->kind > SKY_MEASURE_PAIR) return sky_fail(err, SKY_EINVAL, "unknown measure kind %d", (int)q->kind);
    if (q->ncolumns && !q->columns) return sky_fail(err, SKY_EINVAL, "NULL column names");
    for (size_t i = 0; i < q->ncolumns; i++)
        if (!q->columns[i] || !*q->columns[i]) return sky_fail(err, SKY_EINVAL, "empty column name");
    if (q->kind == SKY_MEASURE_CROSSLEVEL && q->ncolumns > 2)
        return sky_fail(err, SKY_EINVAL, "the cross-level takes one column or two (left, right), not %zu", q->ncolumns);
    if (q->kind == SKY_MEASURE_PAIR && q->ncolumns != 2)
        return sky_fail(err, SKY_EINVAL, "a pair takes two columns (x, y), not %zu", q->ncolumns);
    return SKY_OK;
}

/* The rows of a block: 65536, or a segment's worth when that is more (so
 * that a record shorter than a segment is seen whole before a plan is made,
 * through a pipe too); fewer when the columns used would take more than
 * BLOCK_BYTES (a block of 10^5 columns of 65536 rows was 52 GB).  Only the
 * rows read touch the block's memory. */
static size_t block_rows(size_t ncols, size_t nperseg)
{
    size_t want = nperseg > BLOCK ? nperseg : BLOCK, r = BLOCK_BYTES / sizeof(double) / (ncols ? ncols : 1);
    return want < r ? want : r ? r : 1;
}

/* The Welch plan, the estimators and the frequencies, once the first rows
 * are in: nothing that scales with nperseg is allocated before. */
static int start(sky_measure *m, const sky_welch_config *cfg, int is_pair, size_t nest, sky_welch_plan **plan,
                 sky_welch **est, sky_welch_pair **pair, sky_error *err)
{
    int rc = sky_welch_plan_create(cfg, plan, err);
    if (rc) return rc;
    m->nf = sky_welch_nfreq(*plan);
    if (!(m->freq = sky_malloc(m->nf * sizeof *m->freq))) return sky_fail(err, SKY_ENOMEM, "out of memory");
    if (is_pair) return sky_welch_pair_create(*plan, pair, err);
    for (size_t i = 0; !rc && i < nest; i++) rc = sky_welch_create(*plan, &est[i], err);
    return rc;
}

int sky_measure_run(const char *path, const sky_measure_request *req, sky_measure **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "NULL output pointer");
    *out = NULL;
    if (!path || !req) return sky_fail(err, SKY_EINVAL, "NULL path or request");
    int rc = check_request(req, err);
    if (rc) return rc;
    if (strcmp(path, "-") == 0) path = "/dev/stdin";
    sky_welch_config cfg = req->welch;
    cfg.fs = 1.0;   /* set once the step is known: the same bits as a plan made with it */
    sky_welch_plan *plan = NULL;
    sky_measure *m = sky_calloc(1, sizeof *m);
    if (!m) return sky_fail(err, SKY_ENOMEM, "out of memory");
    sky_welch **est = NULL;
    sky_welch_pair *pair = NULL;
    int is_pair = req->kind == SKY_MEASURE_PAIR;
    size_t nest = 0;   /* single-series estimators (0 for a pair) */
    double *buf = NULL, **col = NULL, *dz = NULL;
    long *src = NULL, *sub = NULL;
    if ((rc = sky_profile_open_opts(path, &req->profile, &m->reader, err))) goto out;
    size_t nc = sky_profile_reader_ncols(m->reader), cap = nc > req->ncolumns ? nc : req->ncolumns;
    src = sky_malloc((cap + 2) * sizeof *src);
    sub = sky_malloc((cap + 2) * sizeof *sub);
    if (!src || !sub) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    if ((rc = resolve(path, req, m->reader, src, sub, &m->ns, err))) goto out;
    /* a segment longer than the file can be (from its size: no segment can come) makes no plan; the rows
       are still read, without being pushed, so that an error in them is reported first */
    size_t maxn;
    int hopeless = sky_profile_reader_bound(m->reader, NULL, NULL, &maxn) && maxn < cfg.nperseg;
    nest = is_pair ? 0 : m->ns;
    est = sky_calloc(nest ? nest : 1, sizeof *est);
    col = sky_calloc(nc, sizeof *col);   /* NULL: a column not used, which the reader skips */
    m->psd = sky_calloc(m->ns, sizeof *m->psd);
    m->name = sky_calloc(m->ns, sizeof *m->name);
    m->unit = sky_calloc(m->ns, sizeof *m->unit);
    if (!est || !col || !m->psd || !m->name || !m->unit) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    /* the block holds the columns used (and Δz for a difference) */
    size_t nused = 0, ndz = 0, block;
    unsigned char *used = sky_calloc(nc, 1);   /* src and sub may name a column twice */
    if (!used) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    for (size_t i = 0; i < m->ns; i++) {
        long pick[2] = {src[i], sub[i]};
        for (int j = 0; j < 2; j++)
            if (pick[j] >= 0 && !used[pick[j]]) { used[pick[j]] = 1; nused++; }
        ndz |= sub[i] >= 0;
    }
    block = block_rows(nused + ndz, cfg.nperseg);
    buf = sky_malloc((nused + ndz) * block * sizeof *buf);
    for (size_t j = 0, k = 0; buf && j < nc; j++)
        if (used[j]) col[j] = buf + k++ * block;
    sky_free(used);
    if (!buf) {
        rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory for a block of %zu rows of %zu columns (%.3g MB)", path,
                      block, nused + ndz, (double)((nused + ndz) * block * sizeof *buf) / 1e6);
        goto out;
    }
    if (ndz) dz = buf + nused * block;
    for (size_t i = 0; i < m->ns; i++) {
        const char *nm = sky_profile_reader_name(m->reader, (size_t)src[i]);
        char both[160];
        if (sub[i] >= 0) {
            snprintf(both, sizeof both, "%s-%s", nm, sky_profile_reader_name(m->reader, (size_t)sub[i]));
            nm = both;
        }
        if (!(m->name[i] = sky_strdup(nm))) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
        m->unit[i] = sky_profile_reader_unit(m->reader, (size_t)src[i]);
    }
    size_t rows = 0, shown = 0;
    for (size_t got;;) {
        if ((rc = sky_profile_next(m->reader, col, block, &got, err))) goto out;
        int whole = 0;
        if (!plan && !hopeless) {   /* the first rows are in: are they all, and enough for a segment? */
            whole = got < block && !sky_profile_reader_piece_end(m->reader);
            size_t none;
            if (whole && got && (rc = sky_profile_next(m->reader, col, block, &none, err))) goto out;   /* the end */
            if (whole && got < cfg.nperseg) {
                rc = sky_fail(err, SKY_EINVAL, "%s: %zu samples, fewer than one segment (--nperseg %zu)", path, got,
                              cfg.nperseg);
                goto out;
            }
            if ((rc = start(m, &cfg, is_pair, nest, &plan, est, &pair, err))) goto out;
        }
        if (got == 0) break;
        rows += got;
        if (req->progress && rows - shown >= PROGRESS_ROWS) {
            req->progress(rows, req->progress_ctx);
            shown = rows;
        }
        if (hopeless) continue;
        if (is_pair) {
            rc = sky_welch_pair_push(pair, col[src[0]], col[src[1]], got, err);
        } else {
            for (size_t i = 0; !rc && i < m->ns; i++) {
                const double *x = col[src[i]];
                if (sub[i] >= 0) {
                    for (size_t k = 0; k < got; k++) dz[k] = col[src[i]][k] - col[sub[i]][k];
                    x = dz;
                }
                rc = sky_welch_push(est[i], x, got, err);
            }
        }
        if (rc) goto out;
        if (sky_profile_reader_piece_end(m->reader)) {   /* a long gap: the next samples start a segment */
            if (is_pair) sky_welch_pair_restart(pair);
            for (size_t i = 0; i < nest; i++) sky_welch_restart(est[i]);
        }
        if (whole) break;   /* the end was read already */
    }
    m->segments = !plan ? 0 : is_pair ? sky_welch_pair_segments(pair) : sky_welch_segments(est[0]);
    if (m->segments == 0) {
        rc = sky_fail(err, SKY_EINVAL, "%s: %zu samples, fewer than one segment (--nperseg %zu)", path, rows,
                      cfg.nperseg);
        goto out;
    }
    sky_profile_stats st;
    sky_profile_reader_stats(m->reader, &st);
    /* one unbroken record: (x_last − x0)/(n − 1) as before; in pieces the
     * reader's nominal step */
    sky_profile_reader_step(m->reader, NULL, &m->step, NULL);
    if (st.long_gaps > 0 && st.dx > 0) m->step = st.dx;
    if ((rc = sky_welch_plan_set_fs(plan, 1.0 / m->step, err))) goto out;
    sky_welch_freqs(plan, m->freq);
    for (size_t i = 0; i < m->ns; i++)
        if (!(m->psd[i] = sky_malloc(m->nf * sizeof *m->psd[i]))) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    if (is_pair) {
        if (!(m->csd = sky_malloc(m->nf * sizeof *m->csd))) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
        rc = sky_welch_pair_result(pair, m->psd[0], m->psd[1], m->csd, err);
    }
    for (size_t i = 0; !rc && i < nest; i++) rc = sky_welch_result(est[i], m->psd[i], err);
    /* Data so small that their squares come near the subnormal doubles give a
     * PSD of few digits, which no command may print or integrate (the limit
     * of tables, SKY_TABLE_PSD_MIN; docs/reliability.md, K14). */
    for (size_t i = 0; !rc && i < m->ns; i++) {
        double peak = 0.0;
        for (size_t k = 0; k < m->nf; k++)
            if (m->psd[i][k] > peak) peak = m->psd[i][k];
        if (peak > 0.0 && peak < SKY_TABLE_PSD_MIN)
            rc = sky_fail(err, SKY_ERANGE,
                          "%s: the PSD of %s peaks at %g %s²/%s, below %g where double precision underflows: "
                          "scale the data (results scale with its amplitude)",
                          path, m->name[i], peak, m->unit[i] && *m->unit[i] ? m->unit[i] : "unit",
                          sky_profile_reader_axis(m->reader) == SKY_AXIS_TIME ? "Hz" : "(cycle/m)", SKY_TABLE_PSD_MIN);
    }
out:
    for (size_t i = 0; est && i < nest; i++) sky_welch_destroy(est[i]);
    sky_free(est);
    sky_welch_pair_destroy(pair);
    sky_free(col);
    sky_free(buf);
    sky_free(src);
    sky_free(sub);
    sky_welch_plan_destroy(plan);
    if (rc) {
        sky_measure_destroy(m);
        return rc;
    }
    *out = m;
    return SKY_OK;
}

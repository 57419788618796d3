/* skytrain — a model driven in time by a track profile (model.h, "time
 * response to a track profile"; docs/models.md).  The profile's band-limited
 * signals at the inputs' positions come from track.c (sky_track_band_shift,
 * on sky_track_simulate's grid, sky_track_grid); the derivative inputs are
 * taken out of the state equation so that the first-order-hold
 * discretisation (sky_discretize) sees the undifferentiated signals only. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "model_impl.h"

void sky_model_run_free(sky_model_run *run)
{
    if (!run) return;
    sky_free(run->y);
    memset(run, 0, sizeof *run);
}

/* The columns of quantity q: L − R, or L alone (R NULL). */
static int quantity_columns(const sky_profile *prof, int q, const double **L, const double **R, sky_error *err)
{
    int cl = sky_profile_column(prof, "crosslevel"), il = sky_profile_column(prof, "left"),
        ir = sky_profile_column(prof, "right"), ia = sky_profile_column(prof, "alignment");
    *L = *R = NULL;
    const char *need = NULL;
    switch (q) {
    case SKY_MQ_CROSSLEVEL:
        if (cl >= 0) *L = prof->data + (size_t)cl * prof->n;
        else if (il >= 0 && ir >= 0) { *L = prof->data + (size_t)il * prof->n; *R = prof->data + (size_t)ir * prof->n; }
        else need = "a 'crosslevel' column or 'left' and 'right' columns";
        break;
    case SKY_MQ_ALIGNMENT:
        if (ia >= 0) *L = prof->data + (size_t)ia * prof->n;
        else need = "an 'alignment' column";
        break;
    case SKY_MQ_VERTICAL_LEFT:
        if (il >= 0) *L = prof->data + (size_t)il * prof->n;
        else need = "a 'left' column";
        break;
    default:
        if (ir >= 0) *L = prof->data + (size_t)ir * prof->n;
        else need = "a 'right' column";
    }
    if (need)
        return sky_fail(err, SKY_EINVAL, "the model reads %s, so the profile needs %s", sky_model_quantity_name(q), need);
    return SKY_OK;
}

/* y = M x for the column-major r×c M. */
static void matvec(size_t r, size_t c, const double *M, const double *x, double *y)
{
    for (size_t i = 0; i < r; i++) y[i] = 0;
    for (size_t j = 0; j < c; j++)
        for (size_t i = 0; i < r; i++) y[i] += M[i + j * r] * x[j];
}

int sky_model_simulate(const sky_model *m, const sky_profile *prof, double speed, double fs_min, sky_model_run *run,
                       sky_error *err)
{
    if (run) memset(run, 0, sizeof *run);
    if (!m || !prof || !run) return sky_fail(err, SKY_EINVAL, "sky_model_simulate: NULL argument");
    const double v = speed;
    if (!(v > 0) || !isfinite(v)) return sky_fail(err, SKY_EINVAL, "the speed must be > 0 m/s (got %g)", v);
    if (!(fs_min >= 0) || !isfinite(fs_min))
        return sky_fail(err, SKY_EINVAL, "the minimum sample rate must be a finite number >= 0 Hz (got %g)", fs_min);
    const size_t n = m->n, ni = m->ni, no = m->no;
    double span = 0;
    for (size_t i = 0; i < ni; i++) span = fmax(span, m->xpos[i]);
    size_t M, i0, rows;
    int rc = sky_track_grid(prof->n, prof->dx, v, fs_min, span / 2, &M, &i0, &rows, err);
    if (rc) return rc;
    const double h = (double)prof->n * prof->dx / (double)M;
    /* groups: one signal per (quantity, position), with the highest order read */
    size_t ng = 0, nsig = 0;
    size_t *grp = sky_malloc((ni ? ni : 1) * sizeof *grp), *gfirst = sky_malloc((ni ? ni : 1) * sizeof *gfirst);
    int *gord = sky_calloc(ni ? ni : 1, sizeof *gord);
    double *mem = NULL, *work = NULL;
    if (!grp || !gfirst || !gord) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    for (size_t i = 0; i < ni; i++) {
        size_t g = 0;
        while (g < ng && !(m->in[gfirst[g]].quantity == m->in[i].quantity && m->xpos[gfirst[g]] == m->xpos[i])) g++;
        if (g == ng) gfirst[ng++] = i;
        grp[i] = g;
        if (m->in[i].order > gord[g]) gord[g] = m->in[i].order;
    }
    for (size_t g = 0; g < ng; g++) nsig += 1 + (size_t)gord[g];
    /* the signals: sig[g][d] (d = 0..gord[g]) of rows each */
    mem = sky_malloc((nsig * rows + rows * no) * sizeof *mem);
    /* work: Bt, E0, E1, E2, Phi, G0, G1, z, zn, t, u, un, yo */
    size_t wsz = 3 * n * ng + 3 * no * ng + n * n + 3 * n + 2 * ng + no;
    work = sky_calloc(wsz, sizeof *work);
    double **sig = sky_malloc((ng ? ng : 1) * 3 * sizeof *sig);
    if (!mem || !work || !sig) {
        sky_free(sig);
        rc = sky_fail(err, SKY_ENOMEM, "out of memory for %zu samples of the simulation", rows);
        goto out;
    }
    double *p = mem;
    for (size_t g = 0; g < ng; g++)
        for (int d = 0; d < 3; d++) {
            sig[3 * g + d] = d <= gord[g] ? p : NULL;
            if (d <= gord[g]) p += rows;
        }
    double *y = p;
    for (size_t g = 0; g < ng && !rc; g++) {
        const double *L, *R;
        size_t i = gfirst[g];
        if ((int)m->in[i].quantity >= SKY_MODEL_QUANTITY_COUNT) {   /* external (an actuator): not driven, 0 */
            for (int d = 0; d <= gord[g]; d++) memset(sig[3 * g + d], 0, rows * sizeof *sig[3 * g + d]);
            continue;
        }
        if ((rc = quantity_columns(prof, m->in[i].quantity, &L, &R, err))) break;
        rc = sky_track_band_shift(L, R, prof->n, prof->dx, span / 2 - m->xpos[i], v, M, i0, rows, sig[3 * g],
                                  sig[3 * g + 1], sig[3 * g + 2], err);
    }
    if (rc) { sky_free(sig); goto out; }
    double *Bt = work, *E0 = Bt + n * ng, *E1 = E0 + no * ng, *E2 = E1 + no * ng;
    double *Phi = E2 + no * ng, *G0 = Phi + n * n, *G1 = G0 + n * ng, *z = G1 + n * ng, *zn = z + n, *t = zn + n;
    double *u = t + n, *un = u + ng, *yo = un + ng;
    double *Ab = sky_malloc(n * sizeof *Ab);
    if (!Ab) { sky_free(sig); rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    for (size_t i = 0; i < ni; i++) {
        const size_t g = grp[i];
        const int k = m->in[i].order;
        const double *b = m->B + i * n, *d = m->D + i * no;
        double *bt = Bt + g * n;
        matvec(n, n, m->A, b, Ab);             /* A b */
        if (k == 0) for (size_t r = 0; r < n; r++) bt[r] += b[r];
        if (k == 1) for (size_t r = 0; r < n; r++) bt[r] += Ab[r];
        if (k == 2) { matvec(n, n, m->A, Ab, t); for (size_t r = 0; r < n; r++) bt[r] += t[r]; }
        /* outputs: k = 0: D s; k = 1: C b s + D s'; k = 2: C A b s + C b s' + D s'' */
        for (size_t o = 0; o < no; o++) {
            double cb = 0, cab = 0;
            for (size_t r = 0; r < n; r++) { cb += m->C[o + r * no] * b[r]; cab += m->C[o + r * no] * Ab[r]; }
            if (k == 0) E0[o + g * no] += d[o];
            if (k == 1) { E0[o + g * no] += cb; E1[o + g * no] += d[o]; }
            if (k == 2) { E0[o + g * no] += cab; E1[o + g * no] += cb; E2[o + g * no] += d[o]; }
        }
        /* from rest, x = 0: z = −(b s' + A b s) for k = 2, −b s for k = 1 */
        const double s0 = sig[3 * g][0], s1 = k == 2 ? sig[3 * g + 1][0] : 0;
        for (size_t r = 0; r < n; r++) {
            if (k == 1) z[r] -= b[r] * s0;
            if (k == 2) z[r] -= b[r] * s1 + Ab[r] * s0;
        }
    }
    sky_free(Ab);
    const double dt = h / v;
    if ((rc = sky_discretize(n, ng, m->A, n, ng ? Bt : NULL, n, dt, Phi, ng ? G0 : NULL, ng ? G1 : NULL, err))) {
        sky_free(sig);
        goto out;
    }
    for (size_t k = 0; k < rows; k++) {
        for (size_t g = 0; g < ng; g++) u[g] = sig[3 * g][k];
        matvec(no, n, m->C, z, yo);
        for (size_t g = 0; g < ng; g++)
            for (size_t o = 0; o < no; o++) {
                double s = E0[o + g * no] * u[g];
                if (gord[g] >= 1) s += E1[o + g * no] * sig[3 * g + 1][k];
                if (gord[g] >= 2) s += E2[o + g * no] * sig[3 * g + 2][k];
                yo[o] += s;
            }
        memcpy(y + k * no, yo, no * sizeof *yo);
        if (k + 1 == rows) break;
        for (size_t g = 0; g < ng; g++) un[g] = sig[3 * g][k + 1] - u[g];
        matvec(n, n, Phi, z, zn);
        for (size_t g = 0; g < ng; g++)
            for (size_t r = 0; r < n; r++) zn[r] += G0[r + g * n] * u[g] + G1[r + g * n] * un[g];
        memcpy(z, zn, n * sizeof *z);
    }
    sky_free(sig);
    /* the outputs to the front of mem, the signals no longer needed */
    memmove(mem, y, rows * no * sizeof *mem);
    double *shrunk = sky_realloc(mem, rows * no * sizeof *mem);
    run->y = shrunk ? shrunk : mem;
    mem = NULL;
    run->rows = rows;
    run->noutputs = no;
    run->dt = dt;
    run->fs = v / h;
    run->x_first = prof->x0 + (double)i0 * h;
    run->t_first = (double)i0 * h / v;
    run->f_top = v / (2 * prof->dx);
    run->f_low = v / ((double)prof->n * prof->dx);
out:
    sky_free(grp);
    sky_free(gfirst);
    sky_free(gord);
    sky_free(mem);
    sky_free(work);
    return rc;
}

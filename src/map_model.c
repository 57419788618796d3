/* Comfort maps of a model file (include/skytrain/map.h, "maps of a model
 * file"): a sky_model as a model-form sky_map_model, its parameters as map
 * axes.  muparser handles are not shareable across threads, so the source
 * holds private copies of the model, one per concurrent fill, each taken
 * with an atomic flag (no lock). */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "internal.h"
#include "skytrain/map.h"

typedef struct copy_slot {
    atomic_int busy;
    sky_model *m;
} copy_slot;

struct sky_map_source {
    sky_map_model model;
    size_t n, ni, out;           /* states, excited inputs, output row      */
    size_t *in;                  /* [ni] the model inputs read              */
    size_t naxes;
    int axis_param[SKY_MAP_MAX_AXES];  /* model parameter index per axis   */
    int speed_param;             /* the free parameter "speed", or -1       */
    size_t ncopies;
    copy_slot *slot;
};

void sky_map_source_destroy(sky_map_source *s)
{
    if (!s) return;
    for (size_t i = 0; s->slot && i < s->ncopies; i++) sky_model_destroy(s->slot[i].m);
    sky_free(s->slot);
    sky_free(s->in);
    sky_free(s);
}

/* Set parameter i of m to v unless it holds v already. */
static int set_if(sky_model *m, int i, double v, sky_error *err)
{
    if (i < 0 || sky_model_param_value(m, (size_t)i) == v) return SKY_OK;
    return sky_model_set(m, sky_model_param_name(m, (size_t)i), v, err);
}

static int source_fill(double speed, const double *values, double *A, double *B, double *C, double *D, double *x,
                       int *k, void *ctx, sky_error *err)
{
    sky_map_source *s = ctx;
    copy_slot *sl = NULL;
    for (size_t i = 0; i < s->ncopies && !sl; i++) {
        int expect = 0;
        if (atomic_compare_exchange_strong(&s->slot[i].busy, &expect, 1)) sl = &s->slot[i];
    }
    if (!sl)
        return sky_fail(err, SKY_EINVAL, "more concurrent model evaluations than the map source's %zu model copies",
                        s->ncopies);
    sky_model *m = sl->m;
    int rc = set_if(m, s->speed_param, speed, err);
    for (size_t a = 0; a < s->naxes && !rc; a++) rc = set_if(m, s->axis_param[a], values[a], err);
    if (!rc) {
        size_t n = s->n, no = sky_model_noutputs(m);
        const double *mA = sky_model_A(m), *mB = sky_model_B(m), *mC = sky_model_C(m), *mD = sky_model_D(m);
        memcpy(A, mA, n * n * sizeof *A);
        for (size_t r = 0; r < n; r++) C[r] = mC[s->out + r * no];
        for (size_t j = 0; j < s->ni; j++) {
            size_t i = s->in[j];
            memcpy(B + j * n, mB + i * n, n * sizeof *B);
            D[j] = mD[s->out + i * no];
            sky_model_quantity q;
            sky_model_input(m, i, &q, &k[j], &x[j]);
        }
    }
    atomic_store(&sl->busy, 0);
    return rc;
}

/* The free parameters of m but speed, for messages: "mass inertia ..." */
static void free_list(const sky_model *m, char *buf, size_t cap)
{
    size_t w = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < sky_model_nparams(m) && w + 1 < cap; i++) {
        const char *nm = sky_model_param_name(m, i);
        if (sky_model_param_derived(m, i) || strcmp(nm, "speed") == 0) continue;
        int k = snprintf(buf + w, cap - w, "%s%s", w ? " " : "", nm);
        if (k < 0 || (size_t)k >= cap - w) break;
        w += (size_t)k;
    }
}

int sky_map_model_axis_parse(const sky_model *m, const char *text, sky_map_axis *axis, sky_error *err)
{
    if (!m || !text || !axis) return sky_fail(err, SKY_EINVAL, "no model, axis text or axis");
    const char *eq = strchr(text, '=');
    char name[128], list[512];
    if (!eq || eq == text || (size_t)(eq - text) >= sizeof name)
        return sky_fail(err, SKY_EPARSE, "'%.80s': expected NAME=FROM:TO:COUNT or NAME=V1,V2,...", text);
    memcpy(name, text, (size_t)(eq - text));
    name[eq - text] = '\0';
    free_list(m, list, sizeof list);
    int idx = sky_model_param_index(m, name);
    if (idx < 0)
        return sky_fail(err, SKY_EPARSE, "'%.80s': model %s has no parameter '%s' (free ones: %s)", text,
                        sky_model_file(m), name, list);
    if (strcmp(name, "speed") == 0)
        return sky_fail(err, SKY_EINVAL, "'%.80s': the speeds are the speed list, not an axis", text);
    if (sky_model_param_derived(m, (size_t)idx))
        return sky_fail(err, SKY_EINVAL, "'%.80s': '%s' is derived (%s = %s); vary a free parameter: %s", text, name,
                        name, sky_model_param_expr(m, (size_t)idx), list);
    /* the values as sky_map_axis_parse reads them (the name checked there is a built-in one) */
    char buf[600];
    int k = snprintf(buf, sizeof buf, "mass%s", eq);
    if (k < 0 || (size_t)k >= sizeof buf) return sky_fail(err, SKY_EPARSE, "'%.80s': too long", text);
    sky_error e;
    if (sky_map_axis_parse(buf, axis, &e)) {
        const char *msg = strstr(e.msg, "': ");
        return sky_fail(err, SKY_EPARSE, "'%.80s': %s", text, msg ? msg + 3 : e.msg);
    }
    axis->param = SKY_MAP_MODEL_PARAM + idx;
    return SKY_OK;
}

int sky_map_source_create(const sky_model *m, sky_model_quantity q, size_t output, const sky_map_axis *axes,
                          size_t naxes, int copies, sky_map_source **out_src, const sky_map_model **out,
                          sky_error *err)
{
    if (!out_src || !out) return sky_fail(err, SKY_EINVAL, "no output pointers");
    *out_src = NULL;
    *out = NULL;
    if (!m || (naxes && !axes)) return sky_fail(err, SKY_EINVAL, "no model or axes");
    if (naxes > SKY_MAP_MAX_AXES) return sky_fail(err, SKY_EINVAL, "%zu axes; at most %d", naxes, SKY_MAP_MAX_AXES);
    size_t n = sky_model_nstates(m);
    if (n == 0 || n > SKY_MAP_MAX_MODEL_STATES)
        return sky_fail(err, SKY_EINVAL, "model %s has %zu states; a map takes 1..%d", sky_model_file(m), n,
                        SKY_MAP_MAX_MODEL_STATES);
    if (output >= sky_model_noutputs(m))
        return sky_fail(err, SKY_EINVAL, "model %s has no output %zu", sky_model_file(m), output);
    if (copies < 0) return sky_fail(err, SKY_EINVAL, "copies must be >= 0 (got %d)", copies);
#ifdef _OPENMP
    if (copies == 0) copies = omp_get_max_threads();
#endif
    if (copies == 0) copies = 1;
    sky_map_source *s = sky_calloc(1, sizeof *s);
    if (!s) return sky_fail(err, SKY_ENOMEM, "out of memory");
    s->n = n;
    s->out = output;
    s->naxes = naxes;
    s->speed_param = -1;
    int sp = sky_model_param_index(m, "speed");
    if (sp >= 0 && !sky_model_param_derived(m, (size_t)sp)) s->speed_param = sp;
    char list[512];
    int rc = SKY_OK;
    for (size_t a = 0; a < naxes; a++) {
        int k = axes[a].param - SKY_MAP_MODEL_PARAM;
        if (k < 0 || (size_t)k >= sky_model_nparams(m) || sky_model_param_derived(m, (size_t)k) || k == sp) {
            free_list(m, list, sizeof list);
            rc = sky_fail(err, SKY_EINVAL, "axis %zu is not a free parameter of model %s (free ones: %s)", a + 1,
                          sky_model_file(m), list);
            goto fail;
        }
        s->axis_param[a] = k;
    }
    size_t nin = sky_model_ninputs(m);
    s->in = sky_malloc((nin ? nin : 1) * sizeof *s->in);
    if (!s->in) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto fail; }
    for (size_t i = 0; i < nin; i++) {
        sky_model_quantity qi;
        int ord;
        double x;
        sky_model_input(m, i, &qi, &ord, &x);
        if (qi == q) s->in[s->ni++] = i;
    }
    if (s->ni == 0) {
        rc = sky_fail(err, SKY_EINVAL, "model %s has no input that reads %s, the excited quantity: add one (e.g. "
                      "'u = %s at 0' in [inputs])", sky_model_file(m), sky_model_quantity_name((int)q),
                      sky_model_quantity_name((int)q));
        goto fail;
    }
    s->ncopies = (size_t)copies;
    s->slot = sky_calloc(s->ncopies, sizeof *s->slot);
    if (!s->slot) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto fail; }
    size_t no = sky_model_noutputs(m);
    for (size_t c = 0; c < s->ncopies; c++) {
        atomic_init(&s->slot[c].busy, 0);
        sky_model *cp;
        if ((rc = sky_model_load(sky_model_file(m), &cp, err))) goto fail;
        s->slot[c].m = cp;
        int same = sky_model_nstates(cp) == n && sky_model_ninputs(cp) == nin && sky_model_noutputs(cp) == no &&
                   sky_model_nparams(cp) == sky_model_nparams(m);
        for (size_t i = 0; same && i < sky_model_nparams(m); i++) {
            same = strcmp(sky_model_param_name(cp, i), sky_model_param_name(m, i)) == 0 &&
                   sky_model_param_derived(cp, i) == sky_model_param_derived(m, i);
            if (same && !sky_model_param_derived(m, i) &&
                (rc = set_if(cp, (int)i, sky_model_param_value(m, i), err)))
                goto fail;
        }
        for (size_t i = 0; same && i < nin; i++) {   /* the inputs: quantity, order, position */
            sky_model_quantity q0, q1;
            int k0, k1;
            double x0, x1;
            sky_model_input(m, i, &q0, &k0, &x0);
            sky_model_input(cp, i, &q1, &k1, &x1);
            same = q0 == q1 && k0 == k1 && x0 == x1;
        }
        same = same && memcmp(sky_model_A(cp), sky_model_A(m), n * n * sizeof(double)) == 0 &&
               memcmp(sky_model_B(cp), sky_model_B(m), n * nin * sizeof(double)) == 0 &&
               memcmp(sky_model_C(cp), sky_model_C(m), no * n * sizeof(double)) == 0 &&
               memcmp(sky_model_D(cp), sky_model_D(m), no * nin * sizeof(double)) == 0;
        if (!same) {
            rc = sky_fail(err, SKY_EINVAL, "%s changed since it was read (a fresh copy gives other matrices): "
                          "load it again", sky_model_file(m));
            goto fail;
        }
    }
    s->model.n = n;
    s->model.fill = NULL;
    s->model.ctx = s;
    s->model.ninputs = s->ni;
    s->model.fill_at = source_fill;
    s->model.speed_dependent = s->speed_param >= 0;
    *out_src = s;
    *out = &s->model;
    return SKY_OK;
fail:
    sky_map_source_destroy(s);
    return rc;
}

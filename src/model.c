/* skytrain — the model type: evaluation of its expressions (muparser),
 * accessors, parameter changes, frequency response and modes.  The file
 * parser is src/model_file.c. */
#include <ctype.h>
#include <float.h>
#include <math.h>
#include <lapacke.h>
#include <muParserDLL.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model_impl.h"

static const char *const quantity_names[SKY_MODEL_QUANTITY_COUNT] = {"crosslevel", "alignment", "vertical-left",
                                                               "vertical-right"};

const char *sky_model_quantity_name(int q)
{
    if (q == SKY_MQ_EXTERNAL) return "external";
    return q >= 0 && q < SKY_MODEL_QUANTITY_COUNT ? quantity_names[q] : NULL;
}

int sky_model_quantity_parse(const char *s)
{
    for (int q = 0; s && q < SKY_MODEL_QUANTITY_COUNT; q++)
        if (strcmp(s, quantity_names[q]) == 0) return q;
    return -1;
}

/* ------------------------------------------------------------ evaluation */

static const char names_help[] = "names: the parameters, pi, and functions such as sqrt exp sin cos";

/* A plain decimal number (digits, '.', exponent): read directly, as muparser
 * would (both round correctly), without a parse. */
static int plain_number(const char *s, double *v)
{
    for (const char *t = s; *t; t++)
        if (!(isdigit((unsigned char)*t) || *t == '.' || *t == 'e' || *t == 'E' || *t == '+' || *t == '-'))
            return 0;
    if (!isdigit((unsigned char)*s) && *s != '.') return 0;
    char *end;
    *v = strtod(s, &end);
    return *end == '\0';
}

/* Evaluate expr with the parser; `what` names it in messages ("A(2,1)",
 * "parameter 'J_B'"); `limit` >= 0: only parameters with an index below it
 * may be named (and *named says whether any was). */
static int eval_expr(sky_model *m, const char *expr, int line, const char *what, long limit, int *named,
                     double *out, sky_error *err)
{
    if (named) *named = 0;
    double v;
    if (plain_number(expr, &v)) {
        *out = v;
    } else {
        /* muparser's '=' assigns to a variable: an expression that did so
         * would change a parameter behind the file's back (found in review) */
        for (const char *c = strchr(expr, '='); c; c = strchr(c + 1, '='))
            if (!(c > expr && strchr("=<>!", c[-1])) && c[1] != '=')
                return sky_fail(err, SKY_EPARSE, "%s:%d: %s = '%s': '=' assigns, which an expression may not (for "
                                "a comparison write ==)", m->file, line, what, expr);
        muParserHandle_t h = m->parser;
        mupSetExpr(h, expr);
        int nv = mupGetExprVarNum(h);   /* parses the expression */
        int bad = mupError(h);          /* (reading the flag clears it) */
        if (!bad) {
            for (int k = 0; k < nv; k++) {
                const muChar_t *vname;
                muFloat_t *ptr;
                mupGetExprVar(h, (unsigned)k, &vname, &ptr);
                if (!ptr)   /* muparser lists an undefined name with no variable */
                    return sky_fail(err, SKY_EPARSE, "%s:%d: %s = '%s': unknown name '%s' (%s)", m->file, line, what,
                                    expr, vname, names_help);
                long idx = (long)(ptr - m->pval);
                if (limit >= 0 && idx >= limit) {
                    if (idx == limit)
                        return sky_fail(err, SKY_EPARSE, "%s:%d: %s = '%s' names itself", m->file, line, what, expr);
                    return sky_fail(err, SKY_EPARSE, "%s:%d: %s = '%s' uses '%s' before it is defined (line %d); "
                                    "define it above", m->file, line, what, expr, vname, m->par[idx].line);
                }
            }
            if (named) *named = nv > 0;
            v = mupEval(h);
            bad = mupError(h);
        }
        if (bad) {
            /* muparser 2.3 returns the message and the token in one buffer:
             * copy each before asking for the other */
            char msg[256];
            snprintf(msg, sizeof msg, "%s", mupGetErrorMsg(h));
            mupErrorReset(h);
            return sky_fail(err, SKY_EPARSE, "%s:%d: %s = '%s': malformed expression (muparser: %s)", m->file, line,
                            what, expr, msg);
        }
        *out = v;
    }
    if (!isfinite(*out))
        return sky_fail(err, SKY_EPARAM, "%s:%d: %s = '%s' is %s, not a finite number (check the values it uses)", m->file,
                        line, what, expr,
                        isnan(*out) ? "nan" : *out > 0 ? "inf" : "-inf");
    return 0;
}

static int make_parser(sky_model *m, sky_error *err)
{
    if (m->parser) return 0;
    if (m->np && !(m->pval = sky_calloc(m->np, sizeof *m->pval)))
        return sky_fail(err, SKY_ENOMEM, "%s: out of memory", m->file);
    if (sky_fault_hit()) return sky_fail(err, SKY_ENOMEM, "%s: out of memory", m->file);
    muParserHandle_t h = mupCreate(muBASETYPE_FLOAT);
    if (!h) return sky_fail(err, SKY_ENOMEM, "%s: out of memory (expression parser)", m->file);
    m->parser = h;
    mupDefineConst(h, "pi", 3.14159265358979323846);
    for (size_t i = 0; i < m->np; i++) {
        mupDefineVar(h, m->par[i].name, &m->pval[i]);
        if (mupError(h))
            return sky_fail(err, SKY_EPARSE, "%s:%d: '%s' cannot be a parameter name: %s", m->file,
                            m->par[i].line, m->par[i].name, mupGetErrorMsg(h));
    }
    return 0;
}

/* The [mck] form into state space, x = [q; q']: with X = M⁻¹ [K, C, F],
 *   A = [0 I; −X_K −X_C],  B = [0; X_F],
 *   C = [Cq − Ca X_K, Cv − Ca X_C],  D = D + Ca X_F
 * (the outputs' acceleration terms through q'' = M⁻¹ (F u − C q' − K q)).
 * v[k] are the evaluated matrices; out[0..3] receive A, B, C, D. */
static int mck_to_ss(const sky_model *m, double *const *v, double **out, sky_error *err)
{
    const size_t f = m->ndof, n = 2 * f, ni = m->ni, no = m->no, nr = 2 * f + ni;
    double *Mc = sky_malloc(f * f * sizeof *Mc), *X = sky_malloc(f * nr * sizeof *X);
    lapack_int *ipiv = sky_malloc(f * sizeof *ipiv);
    int rc = SKY_OK;
    if (!Mc || !X || !ipiv) { rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", m->file); goto out; }
    memcpy(Mc, v[SKY_MAT_M], f * f * sizeof *Mc);
    double anorm = 0;   /* ‖M‖₁, for the condition estimate */
    for (size_t j = 0; j < f; j++) {
        double cs = 0;
        for (size_t i = 0; i < f; i++) cs += fabs(Mc[i + j * f]);
        if (cs > anorm) anorm = cs;
    }
    memcpy(X, v[SKY_MAT_K], f * f * sizeof *X);
    memcpy(X + f * f, v[SKY_MAT_CD], f * f * sizeof *X);
    if (ni) memcpy(X + 2 * f * f, v[SKY_MAT_F], f * ni * sizeof *X);
    lapack_int info = LAPACKE_dgesv_work(LAPACK_COL_MAJOR, (lapack_int)f, (lapack_int)nr, Mc, (lapack_int)f, ipiv, X,
                                         (lapack_int)f);
    if (info < 0) { rc = sky_fail(err, SKY_ELAPACK, "dgesv: argument %d illegal", (int)-info); goto out; }
    if (info > 0) {
        rc = sky_fail(err, SKY_EPARAM, "%s:%d: the mass matrix M is singular (pivot %d is 0): every degree of "
                      "freedom needs inertia", m->file, m->mat[SKY_MAT_M].line, (int)info);
        goto out;
    }
    {
        /* M⁻¹ from an M singular to working precision is noise: refuse it
         * (reciprocal condition number below f ε, LAPACK dgecon on the LU) */
        double rcond = 0, *work = sky_malloc(4 * f * sizeof *work);
        lapack_int *iwork = sky_malloc(f * sizeof *iwork);
        if (!work || !iwork) {
            sky_free(work); sky_free(iwork);
            rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", m->file);
            goto out;
        }
        info = LAPACKE_dgecon_work(LAPACK_COL_MAJOR, '1', (lapack_int)f, Mc, (lapack_int)f, anorm, &rcond, work, iwork);
        sky_free(work); sky_free(iwork);
        if (info == 0 && !(rcond >= (double)f * DBL_EPSILON)) {
            rc = sky_fail(err, SKY_EPARAM, "%s:%d: the mass matrix M is singular to working precision (reciprocal "
                          "condition number %.3g): every degree of freedom needs inertia", m->file,
                          m->mat[SKY_MAT_M].line, rcond);
            goto out;
        }
    }
    const double *XK = X, *XC = X + f * f, *XF = X + 2 * f * f, *Ca = v[SKY_MAT_CA];
    double *A = out[0], *B = out[1], *C = out[2], *D = out[3];
    for (size_t i = 0; i < f; i++) {
        A[i + (f + i) * n] = 1.0;
        for (size_t j = 0; j < f; j++) {
            A[(f + i) + j * n] = -XK[i + j * f];
            A[(f + i) + (f + j) * n] = -XC[i + j * f];
        }
        for (size_t j = 0; j < ni; j++) B[(f + i) + j * n] = XF[i + j * f];
    }
    for (size_t o = 0; o < no; o++) {
        for (size_t j = 0; j < f; j++) {
            double sq = v[SKY_MAT_CQ][o + j * no], sv = v[SKY_MAT_CV][o + j * no];
            for (size_t l = 0; l < f; l++) {
                sq -= Ca[o + l * no] * XK[l + j * f];
                sv -= Ca[o + l * no] * XC[l + j * f];
            }
            C[o + j * no] = sq;
            C[o + (f + j) * no] = sv;
        }
        for (size_t j = 0; j < ni; j++) {
            double sd = v[SKY_MAT_DM][o + j * no];
            for (size_t l = 0; l < f; l++) sd += Ca[o + l * no] * XF[l + j * f];
            D[o + j * no] = sd;
        }
    }
    const size_t cnt[4] = {n * n, n * ni, no * n, no * ni};
    for (int k = 0; k < 4; k++)
        for (size_t e = 0; e < cnt[k]; e++)
            if (!isfinite(out[k][e])) {
                rc = sky_fail(err, SKY_EPARAM, "%s:%d: the mass matrix M is singular to working precision (its "
                              "inverse gives non-finite state-space entries)", m->file, m->mat[SKY_MAT_M].line);
                goto out;
            }
out:
    sky_free(Mc); sky_free(X); sky_free(ipiv);
    return rc;
}

int sky_model_eval(sky_model *m, sky_error *err)
{
    int rc = make_parser(m, err);
    if (rc) return rc;
    const size_t n = m->n, ni = m->ni, no = m->no, f = m->ndof;
    const int mck = f > 0;
    /* the shapes of every matrix of the file's form, and of the result */
    size_t rows[SKY_MAT_COUNT] = {n, n, no, no, f, f, f, f, no, no, no, no};
    size_t cols[SKY_MAT_COUNT] = {n, ni, n, ni, f, f, f, ni, f, f, f, ni};
    double *v[SKY_MAT_COUNT] = {NULL}, *res[4] = {NULL};
    double *save = m->np ? sky_malloc(m->np * sizeof *save) : NULL;
    double *x = ni ? sky_calloc(ni, sizeof *x) : NULL;
    int bad = (m->np && !save) || (ni && !x);
    for (int k = 0; k < SKY_MAT_COUNT && !bad; k++) {
        if (mck != (k >= SKY_MAT_M)) continue;
        size_t cnt = rows[k] * cols[k];
        bad = !(v[k] = sky_calloc(cnt ? cnt : 1, sizeof(double)));
    }
    for (int k = 0; k < 4 && !bad; k++) {
        if (!mck) { res[k] = v[k]; continue; }
        size_t cnt = rows[k] * cols[k];
        bad = !(res[k] = sky_calloc(cnt ? cnt : 1, sizeof(double)));
    }
    if (bad) {
        rc = sky_fail(err, SKY_ENOMEM, "%s: out of memory", m->file);
        goto fail;
    }
    if (m->np) memcpy(save, m->pval, m->np * sizeof *save);
    char what[160];
    for (size_t i = 0; i < m->np; i++) {
        snprintf(what, sizeof what, "parameter '%s'", m->par[i].name);
        int named;
        if ((rc = eval_expr(m, m->par[i].expr, m->par[i].line, what, (long)i, &named, &m->pval[i], err)))
            goto fail;
        m->par[i].derived = named;
    }
    for (size_t i = 0; i < ni; i++) {
        snprintf(what, sizeof what, "input '%s': position", m->in[i].name);
        if ((rc = eval_expr(m, m->in[i].xexpr, m->in[i].line, what, -1, NULL, &x[i], err))) goto fail;
        if (x[i] < 0) {
            rc = sky_fail(err, SKY_EPARAM, "%s:%d: input '%s' at %g m: a position is >= 0 m (behind the first axle)",
                          m->file, m->in[i].line, m->in[i].name, x[i]);
            goto fail;
        }
    }
    for (int k = 0; k < SKY_MAT_COUNT; k++) {
        const sky_mmatrix *mx = &m->mat[k];
        if (!v[k] || !mx->given || mx->zero) continue;
        for (size_t r = 0; r < mx->rows; r++)
            for (size_t c = 0; c < mx->cols; c++) {
                size_t e = r * mx->cols + c;
                snprintf(what, sizeof what, "%s(%zu,%zu)", sky_mat_names[k], r + 1, c + 1);
                if ((rc = eval_expr(m, mx->ent[e], mx->ent_line[e], what, -1, NULL, &v[k][r + c * rows[k]], err)))
                    goto fail;
            }
    }
    if (mck && (rc = mck_to_ss(m, v, res, err))) goto fail;
    sky_free(save);
    sky_free(m->xpos);
    m->xpos = x;
    sky_free(m->A); sky_free(m->B); sky_free(m->C); sky_free(m->D);
    m->A = res[0]; m->B = res[1]; m->C = res[2]; m->D = res[3];
    for (int k = SKY_MAT_M; k < SKY_MAT_COUNT; k++) sky_free(v[k]);
    return SKY_OK;
fail:
    if (save) memcpy(m->pval, save, m->np * sizeof *save);
    sky_free(save);
    sky_free(x);
    for (int k = 0; k < SKY_MAT_COUNT; k++) sky_free(v[k]);
    if (mck)
        for (int k = 0; k < 4; k++) sky_free(res[k]);
    return rc;
}

/* --------------------------------------------------------------- lifetime */

void sky_model_free_parts(sky_model *m)
{
    if (!m) return;
    for (size_t i = 0; i < m->np; i++) { sky_free(m->par[i].name); sky_free(m->par[i].expr); }
    for (size_t i = 0; i < m->ni; i++) { sky_free(m->in[i].name); sky_free(m->in[i].xexpr); }
    for (size_t i = 0; i < m->no; i++) { sky_free(m->out[i].name); sky_free(m->out[i].text); }
    for (size_t i = 0; m->st && i < m->nst; i++) { sky_free(m->st[i].name); sky_free(m->st[i].text); }
    for (size_t i = 0; m->dof && i < m->ndof; i++) { sky_free(m->dof[i].name); sky_free(m->dof[i].text); }
    for (int k = 0; k < SKY_MAT_COUNT; k++) {
        for (size_t e = 0; e < m->mat[k].nent; e++) sky_free(m->mat[k].ent[e]);
        sky_free(m->mat[k].ent);
        sky_free(m->mat[k].ent_line);
    }
    sky_free(m->par); sky_free(m->in); sky_free(m->out); sky_free(m->st); sky_free(m->dof);
    sky_free(m->pval); sky_free(m->xpos);
    sky_free(m->A); sky_free(m->B); sky_free(m->C); sky_free(m->D);
    sky_free(m->file); sky_free(m->title);
    if (m->parser) mupRelease(m->parser);
}

void sky_model_destroy(sky_model *m)
{
    if (!m) return;
    sky_model_free_parts(m);
    sky_free(m);
}

/* -------------------------------------------------------------- accessors */

const char *sky_model_title(const sky_model *m) { return m ? m->title : NULL; }
const char *sky_model_file(const sky_model *m) { return m ? m->file : NULL; }
size_t sky_model_nstates(const sky_model *m) { return m ? m->n : 0; }
size_t sky_model_ninputs(const sky_model *m) { return m ? m->ni : 0; }
size_t sky_model_noutputs(const sky_model *m) { return m ? m->no : 0; }
size_t sky_model_nparams(const sky_model *m) { return m ? m->np : 0; }

const char *sky_model_state_name(const sky_model *m, size_t i) { return m && i < m->n ? m->st[i].name : NULL; }
const char *sky_model_input_name(const sky_model *m, size_t i) { return m && i < m->ni ? m->in[i].name : NULL; }
const char *sky_model_output_name(const sky_model *m, size_t i) { return m && i < m->no ? m->out[i].name : NULL; }
const char *sky_model_output_unit(const sky_model *m, size_t i) { return m && i < m->no ? m->out[i].text : NULL; }
const char *sky_model_param_name(const sky_model *m, size_t i) { return m && i < m->np ? m->par[i].name : NULL; }

#define INDEX_OF(arr, cnt)                                               \
    do {                                                                 \
        if (!m || !name) return -1;                                      \
        for (size_t i = 0; i < (cnt); i++)                               \
            if (strcmp((arr)[i].name, name) == 0) return (int)i;          \
        return -1;                                                       \
    } while (0)

int sky_model_state_index(const sky_model *m, const char *name) { INDEX_OF(m->st, m->n); }
int sky_model_input_index(const sky_model *m, const char *name) { INDEX_OF(m->in, m->ni); }
int sky_model_output_index(const sky_model *m, const char *name) { INDEX_OF(m->out, m->no); }
int sky_model_param_index(const sky_model *m, const char *name) { INDEX_OF(m->par, m->np); }

int sky_model_input(const sky_model *m, size_t i, sky_model_quantity *q, int *order, double *x)
{
    if (!m || i >= m->ni) return SKY_EINVAL;
    if (q) *q = (sky_model_quantity)m->in[i].quantity;
    if (order) *order = m->in[i].order;
    if (x) *x = m->xpos[i];
    return SKY_OK;
}

double sky_model_param_value(const sky_model *m, size_t i) { return m && i < m->np ? m->pval[i] : NAN; }
const char *sky_model_param_expr(const sky_model *m, size_t i) { return m && i < m->np ? m->par[i].expr : NULL; }
int sky_model_param_derived(const sky_model *m, size_t i) { return m && i < m->np ? m->par[i].derived : -1; }

const double *sky_model_A(const sky_model *m) { return m ? m->A : NULL; }
const double *sky_model_B(const sky_model *m) { return m ? m->B : NULL; }
const double *sky_model_C(const sky_model *m) { return m ? m->C : NULL; }
const double *sky_model_D(const sky_model *m) { return m ? m->D : NULL; }

int sky_model_set(sky_model *m, const char *name, double value, sky_error *err)
{
    sky_error_clear(err);
    if (!m || !name) return sky_fail(err, SKY_EINVAL, "sky_model_set: NULL model or name");
    int i = sky_model_param_index(m, name);
    if (i < 0)
        return sky_fail(err, SKY_EINVAL, "model %s has no parameter '%s'", m->file, name);
    if (m->par[i].derived)
        return sky_fail(err, SKY_EINVAL, "parameter '%s' of %s is derived (%s = %s, line %d); set the parameters "
                        "it depends on", name, m->file, name, m->par[i].expr, m->par[i].line);
    if (!isfinite(value))
        return sky_fail(err, SKY_EPARAM, "parameter '%s' must be a finite number (got %g)", name, value);
    char text[40];
    for (int digits = 15; digits <= 17; digits++) {   /* the shortest text that reads back as value */
        snprintf(text, sizeof text, "%.*g", digits, value);
        if (strtod(text, NULL) == value) break;
    }
    char *nexpr = sky_strdup(text);
    if (!nexpr) return sky_fail(err, SKY_ENOMEM, "out of memory");
    char *old = m->par[i].expr;
    m->par[i].expr = nexpr;
    int rc = sky_model_eval(m, err);
    if (rc) {
        m->par[i].expr = old;
        sky_free(nexpr);
        /* say which value led there */
        if (err) {
            char msg[sizeof err->msg + 96];
            snprintf(msg, sizeof msg, "with %.40s = %g: %s", name, value, err->msg);
            size_t k = strlen(msg);
            if (k >= sizeof err->msg) k = sizeof err->msg - 1;
            memcpy(err->msg, msg, k);
            err->msg[k] = '\0';
        }
        return rc;
    }
    sky_free(old);
    return SKY_OK;
}

/* ----------------------------------------------------- frequency response */

int sky_model_freqresp(const sky_model *m, size_t in, size_t out, double omega, double complex *H, sky_error *err)
{
    if (!m || !H) return sky_fail(err, SKY_EINVAL, "sky_model_freqresp: NULL model or result");
    if (in >= m->ni) return sky_fail(err, SKY_EINVAL, "input index %zu out of range (%zu inputs)", in, m->ni);
    if (out >= m->no) return sky_fail(err, SKY_EINVAL, "output index %zu out of range (%zu outputs)", out, m->no);
    if (!isfinite(omega)) return sky_fail(err, SKY_EINVAL, "omega must be finite (got %g)", omega);
    const size_t n = m->n;
    double complex *M = sky_malloc(n * n * sizeof *M), *x = sky_malloc(n * sizeof *x);
    lapack_int *ipiv = sky_malloc(n * sizeof *ipiv);
    if (!M || !x || !ipiv) {
        sky_free(M); sky_free(x); sky_free(ipiv);
        return sky_fail(err, SKY_ENOMEM, "out of memory");
    }
    for (size_t j = 0; j < n; j++) {
        for (size_t i = 0; i < n; i++) M[i + j * n] = -m->A[i + j * n];
        M[j + j * n] += CMPLX(0.0, omega);
        x[j] = m->B[j + in * n];
    }
    lapack_int info = LAPACKE_zgesv_work(LAPACK_COL_MAJOR, (lapack_int)n, 1, M, (lapack_int)n, ipiv, x,
                                         (lapack_int)n);
    int rc = SKY_OK;
    if (info < 0) {
        rc = sky_fail(err, SKY_ELAPACK, "zgesv: argument %d illegal", (int)-info);
    } else if (info > 0) {
        *H = CMPLX(INFINITY, 0.0);
    } else {
        double complex s = m->D[out + in * m->no];
        for (size_t k = 0; k < n; k++) s += m->C[out + k * m->no] * x[k];
        *H = s;
    }
    sky_free(M); sky_free(x); sky_free(ipiv);
    return rc;
}

int sky_model_freqresp_n(const sky_model *m, size_t in, size_t out, const double *omega, size_t count,
                         double complex *H, sky_error *err)
{
    if (!m || (count && (!H || !omega))) return sky_fail(err, SKY_EINVAL, "sky_model_freqresp_n: NULL argument");
    if (in >= m->ni) return sky_fail(err, SKY_EINVAL, "input index %zu out of range (%zu inputs)", in, m->ni);
    if (out >= m->no) return sky_fail(err, SKY_EINVAL, "output index %zu out of range (%zu outputs)", out, m->no);
    for (size_t k = 0; k < count; k++)
        if (!isfinite(omega[k])) return sky_fail(err, SKY_EINVAL, "omega[%zu] must be finite (got %g)", k, omega[k]);
    if (count == 0) return SKY_OK;
    const size_t n = m->n;
    const lapack_int ln = (lapack_int)n;
    double *Hs = sky_malloc(n * n * sizeof *Hs), *Q = sky_malloc(n * n * sizeof *Q);
    double *tau = sky_malloc((n > 1 ? n - 1 : 1) * sizeof *tau), *bt = sky_malloc(n * sizeof *bt);
    double *ct = sky_malloc(n * sizeof *ct), *work = NULL;
    double complex *W = sky_malloc(n * n * sizeof *W), *y = sky_malloc(n * sizeof *y);
    int rc = SKY_OK;
    if (!Hs || !Q || !tau || !bt || !ct || !W || !y) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    memcpy(Hs, m->A, n * n * sizeof *Hs);
    /* workspace: the larger of dgehrd's and dorghr's optimal sizes */
    double q1 = 0, q2 = 0;
    lapack_int info = LAPACKE_dgehrd_work(LAPACK_COL_MAJOR, ln, 1, ln, Hs, ln, tau, &q1, -1);
    if (!info) info = LAPACKE_dorghr_work(LAPACK_COL_MAJOR, ln, 1, ln, Q, ln, tau, &q2, -1);
    lapack_int lwork = (lapack_int)(q1 > q2 ? q1 : q2);
    if (lwork < ln) lwork = ln;
    if (info < 0) { rc = sky_fail(err, SKY_ELAPACK, "dgehrd/dorghr: argument %d illegal", (int)-info); goto out; }
    if (!(work = sky_malloc((size_t)lwork * sizeof *work))) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    info = LAPACKE_dgehrd_work(LAPACK_COL_MAJOR, ln, 1, ln, Hs, ln, tau, work, lwork);
    if (!info) {
        memcpy(Q, Hs, n * n * sizeof *Q);
        info = LAPACKE_dorghr_work(LAPACK_COL_MAJOR, ln, 1, ln, Q, ln, tau, work, lwork);
    }
    if (info) { rc = sky_fail(err, SKY_ELAPACK, "dgehrd/dorghr: argument %d illegal", (int)-info); goto out; }
    for (size_t j = 0; j < n; j++)
        for (size_t i = j + 2; i < n; i++) Hs[i + j * n] = 0.0;   /* the reflectors' storage */
    /* b~ = Qᵀ b, c~ = c Q */
    for (size_t i = 0; i < n; i++) {
        double sb = 0, sc = 0;
        for (size_t k = 0; k < n; k++) {
            sb += Q[k + i * n] * m->B[k + in * n];
            sc += m->C[out + k * m->no] * Q[k + i * n];
        }
        bt[i] = sb;
        ct[i] = sc;
    }
    const double d = m->D[out + in * m->no];
    for (size_t p = 0; p < count; p++) {
        /* W = jωI − H (upper Hessenberg), y = b~ */
        for (size_t j = 0; j < n; j++) {
            size_t last = j + 1 < n ? j + 1 : n - 1;
            for (size_t i = 0; i <= last; i++) W[i + j * n] = -Hs[i + j * n];
            W[j + j * n] += CMPLX(0.0, omega[p]);
            y[j] = bt[j];
        }
        int singular = 0;
        /* elimination with partial pivoting: only row k+1 has an entry below
         * the diagonal of column k */
        for (size_t k = 0; k + 1 < n; k++) {
            double complex *pk = &W[k + k * n], *qk = &W[(k + 1) + k * n];
            if (cabs(*qk) > cabs(*pk)) {
                for (size_t j = k; j < n; j++) {
                    double complex t = W[k + j * n];
                    W[k + j * n] = W[(k + 1) + j * n];
                    W[(k + 1) + j * n] = t;
                }
                double complex t = y[k];
                y[k] = y[k + 1];
                y[k + 1] = t;
            }
            if (*pk == 0) { singular = 1; break; }
            double complex l = *qk / *pk;
            if (l != 0) {
                for (size_t j = k + 1; j < n; j++) W[(k + 1) + j * n] -= l * W[k + j * n];
                y[k + 1] -= l * y[k];
            }
        }
        /* back substitution */
        for (size_t k = n; !singular && k-- > 0;) {
            double complex s = y[k];
            for (size_t j = k + 1; j < n; j++) s -= W[k + j * n] * y[j];
            if (W[k + k * n] == 0) { singular = 1; break; }
            y[k] = s / W[k + k * n];
        }
        if (singular) { H[p] = CMPLX(INFINITY, 0.0); continue; }
        double complex s = d;
        for (size_t k = 0; k < n; k++) s += ct[k] * y[k];
        H[p] = s;
    }
out:
    sky_free(Hs); sky_free(Q); sky_free(tau); sky_free(bt); sky_free(ct); sky_free(work); sky_free(W); sky_free(y);
    return rc;
}

int sky_model_freqresp_quantity(const sky_model *m, sky_model_quantity q, size_t out, double speed,
                                const double *omega, size_t count, double complex *H, sky_error *err)
{
    if (!m || (count && (!H || !omega)))
        return sky_fail(err, SKY_EINVAL, "sky_model_freqresp_quantity: NULL argument");
    if (!(speed > 0) || !isfinite(speed))
        return sky_fail(err, SKY_EINVAL, "the speed must be finite and > 0 m/s (got %g)", speed);
    size_t nq = 0;
    for (size_t i = 0; i < m->ni; i++) nq += m->in[i].quantity == (int)q;
    if (!nq)
        return sky_fail(err, SKY_EINVAL, "model %s has no input reading %s", m->file,
                        sky_model_quantity_name((int)q) ? sky_model_quantity_name((int)q) : "that quantity");
    if (count == 0) return SKY_OK;
    double complex *Hi = sky_malloc(count * sizeof *Hi);
    if (!Hi) return sky_fail(err, SKY_ENOMEM, "out of memory");
    for (size_t k = 0; k < count; k++) H[k] = 0;
    int rc = SKY_OK;
    for (size_t i = 0; i < m->ni && !rc; i++) {
        if (m->in[i].quantity != (int)q) continue;
        if ((rc = sky_model_freqresp_n(m, i, out, omega, count, Hi, err))) break;
        for (size_t k = 0; k < count; k++) {
            if (isinf(creal(H[k]))) continue;
            if (isinf(creal(Hi[k]))) { H[k] = CMPLX(INFINITY, 0.0); continue; }
            double w = omega[k], ph = -w * m->xpos[i] / speed;
            double complex f = CMPLX(cos(ph), sin(ph));
            for (int d = 0; d < m->in[i].order; d++) f *= CMPLX(0.0, w);
            H[k] += f * Hi[k];
        }
    }
    sky_free(Hi);
    return rc;
}

/* ------------------------------------------------------------------ modes */

int sky_model_modes(const sky_model *m, sky_mode *modes, double complex *vecs, double *residual, sky_error *err)
{
    if (!m || !modes) return sky_fail(err, SKY_EINVAL, "sky_model_modes: NULL model or result");
    const size_t n = m->n;
    double complex *V = vecs ? vecs : sky_malloc(n * n * sizeof *V);
    if (!V) return sky_fail(err, SKY_ENOMEM, "out of memory");
    int rc = sky_eig(n, m->A, n, modes, V, err);
    if (rc) goto out;
    double norm1 = 0;   /* ‖A‖₁: the largest column sum */
    for (size_t j = 0; j < n; j++) {
        double s = 0;
        for (size_t i = 0; i < n; i++) s += fabs(m->A[i + j * n]);
        if (s > norm1) norm1 = s;
    }
    const double bound = SKY_MODEL_RESIDUAL_BOUND(n);
    for (size_t k = 0; k < n; k++) {
        const double complex *v = V + k * n, lam = modes[k].lambda;
        double rmax = 0, vmax = 0;
        for (size_t i = 0; i < n; i++) {
            double complex s = -lam * v[i];
            for (size_t j = 0; j < n; j++) s += m->A[i + j * n] * v[j];
            if (cabs(s) > rmax) rmax = cabs(s);
            if (cabs(v[i]) > vmax) vmax = cabs(v[i]);
        }
        double r = (norm1 > 0 && vmax > 0) ? rmax / (norm1 * vmax) : rmax;
        if (residual) residual[k] = r;
        if (!(r <= bound)) {
            rc = sky_fail(err, SKY_ENOCONV, "%s: eigenpair %zu (lambda = %g%+gi) has residual "
                          "|A v - lambda v|/(|A| |v|) = %.3g, above the bound 64 n eps = %.3g", m->file, k + 1,
                          creal(lam), cimag(lam), r, bound);
            goto out;
        }
    }
out:
    if (!vecs) sky_free(V);
    return rc;
}

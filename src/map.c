/* Comfort maps (include/skytrain/map.h): plan = validation + per-speed
 * quadrature grid and weights; execute = closed-form, b-structure or
 * state-space kernels over a block of flat grid indices, OpenMP over points
 * (or over denominator classes). */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <lapacke.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "internal.h"
#include "skytrain/map.h"

#define PI 3.14159265358979323846

#ifdef _OPENMP
#define OMP(x) _Pragma(#x)
#else
#define OMP(x)
#endif

/* The hot kernels get an AVX2 and an AVX-512 clone beside the baseline one,
 * picked at load time (GCC ifunc).  No FMA contraction (-std=c11 keeps
 * -ffp-contract=off) and lanes summed in a fixed order, so every clone gives
 * the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define HOT __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define HOT
#endif
#define INLINE static inline __attribute__((always_inline))

enum {
    NG = 16,           /* Gauss–Legendre nodes per panel                   */
    LANES = 8,         /* frequencies per inner step (node counts padded)  */
    NDIM = 1 + SKY_MAP_MAX_AXES,
    MAX_PANELS = 100000,
    MAX_PROBES = 64,
    POLE_POINTS = 4096,   /* design points of a model-form map whose poles grade its grid */
    MAX_SWEEPS = 60,
    FALLBACK_MAX = 4096   /* points per speed integrated one by one when its grid fails */
};
/* Output channels, in this order inside the plan: the acceleration family
 * (ratio |H_a|²), the displacement (same numerator, no ω⁴), the angle. */
enum { CH_ACC, CH_WD, CH_WZ, CH_W, CH_YC, CH_PHI, NCH };
static const unsigned ch_mask[NCH] = {SKY_MAP_ACC, SKY_MAP_ACC_WD, SKY_MAP_WZ,
                                      SKY_MAP_ACC_W, SKY_MAP_YC, SKY_MAP_PHI};

#define LOG_RATIO 1.2589254117941673   /* 10^(1/10): 10 panels per decade      */
#define C_RES 2.0                      /* panel width vs distance to the pole */
#define END_TOL 1e-6                   /* end-point extrapolation mismatch    */
#define RCOND_MIN 1e-5                 /* eigenvector matrix: below, zgesv     */

/* parameter indices (sky_param_index order) */
enum { P_MASS, P_INERTIA, P_LC, P_A, P_B, P_SPEED, P_WAVE, P_AMPL, P_DAMP, P_GRAV };
/* Parameters that change the denominator of |H|² (a class of the
 * b-structure) versus those that only scale or shift the numerator. */
static int is_class_param(int i) { return i == P_MASS || i == P_INERTIA || i == P_LC || i == P_DAMP || i == P_GRAV; }

/* ------------------------------------------------------------------ axes */

double sky_map_axis_value(const sky_map_axis *ax, size_t i)
{
    if (ax->is_list) return ax->list[i];
    return sky_linspace_at(ax->from, ax->to, ax->count, i);
}

int sky_map_axis_parse(const char *text, sky_map_axis *ax, sky_error *err)
{
    if (!text || !ax) return sky_fail(err, SKY_EINVAL, "no axis text");
    const char *eq = strchr(text, '=');
    char name[64];
    if (!eq || (size_t)(eq - text) >= sizeof name || eq == text)
        return sky_fail(err, SKY_EPARSE, "'%.80s': expected NAME=FROM:TO:COUNT or NAME=V1,V2,...", text);
    memcpy(name, text, (size_t)(eq - text));
    name[eq - text] = '\0';
    int idx = sky_param_index(name);
    if (idx < 0)
        return sky_fail(err, SKY_EPARSE,
                        "'%.80s': unknown parameter '%s' (mass inertia lc a b wavelength amplitude damping gravity)",
                        text, name);
    sky_error e;
    sky_range r;
    if (sky_parse_range_count(eq + 1, (size_t)1 << 40, &r, &e)) {
        char pre[96];   /* the text is quoted once: "'lc=2:3:1': COUNT ..." */
        int n = snprintf(pre, sizeof pre, "range '%.60s': ", eq + 1);
        const char *m = n > 0 && strncmp(e.msg, pre, (size_t)n) == 0 ? e.msg + n : e.msg;
        return sky_fail(err, SKY_EPARSE, "'%.80s': %s", text, m);
    }
    ax->param = idx;
    ax->from = r.from;
    ax->to = r.to;
    ax->count = r.count;
    ax->is_list = r.kind == SKY_RANGE_LIST;
    if (ax->is_list) memcpy(ax->list, r.list, r.count * sizeof *r.list);
    return SKY_OK;
}

/* ------------------------------------------------------------------ plan */

typedef struct speed_grid {
    size_t off;        /* into the node arrays                        */
    size_t n;          /* real nodes                                  */
    size_t npad;       /* padded to LANES (zero weights)              */
    int fb_mark;       /* its grid could not be built (build_grid) ...  */
    sky_map_result *fb; /* ... so its points' results come from
                           sky_rms_eval (rms_fallback); else NULL */
} speed_grid;

struct sky_map_plan {
    sky_params base;
    sky_track_input in;          /* spectrum pointer cleared after create */
    sky_map_path path;           /* resolved                             */
    unsigned outputs;
    int threads;
    int integrate;               /* a spectrum part                      */
    double nlo, nhi;             /* the band actually integrated         */
    double gunscale;             /* the weights are gain·G/gunscale (a power of two, 1 unless G is
                                  * far from 1: a spectrum near a double's range ends) */
    size_t ndim, shape[NDIM], total;
    long long stride[NDIM];
    int param[NDIM];             /* dimension → parameter (P_SPEED for 0) */
    double *values[NDIM];        /* the values of each dimension          */
    int cls[NDIM];               /* dimension changes the denominator     */
    /* channels */
    int nch, ch[NCH];            /* ch[j]: the CH_* of channel j          */
    int nr;                      /* channels with the |H_a|²/|H_yc|² ratio */
    int has_phi;                 /* last channel is CH_PHI                */
    /* quadrature */
    speed_grid *sg;
    size_t nodes;                /* Σ npad                                */
    double *om;                  /* ω = 2π v n                            */
    double *W[NCH];              /* channel weights                       */
    double *n, *wb, *wd2, *by2;  /* for sky_map_plan_nodes                */
    /* model for the general paths */
    sky_map_model model;
    int builtin_model;
    int gen;                     /* the model form (fill_at)              */
    size_t npad_max;             /* the most nodes (padded) of a speed    */
    size_t nph;                  /* its phase table: positions phx[nph]   */
    double *phx, *ph;            /* ph[(2j)·nodes + k] = cos 2π n_k x_j, ph[(2j+1)·nodes + k] = −sin */
};

static void plan_free(sky_map_plan *P)
{
    if (!P) return;
    for (size_t i = 0; P->sg && i < P->shape[0]; i++) sky_free(P->sg[i].fb);
    for (int d = 0; d < NDIM; d++) sky_free(P->values[d]);
    sky_free(P->sg);
    sky_free(P->om);
    for (int j = 0; j < NCH; j++) sky_free(P->W[j]);
    sky_free(P->n);
    sky_free(P->wb);
    sky_free(P->wd2);
    sky_free(P->by2);
    sky_free(P->phx);
    sky_free(P->ph);
    sky_free(P);
}

void sky_map_plan_destroy(sky_map_plan *plan) { plan_free(plan); }

int sky_map_spec_init(sky_map_spec *spec, const sky_spectrum *s, sky_error *err)
{
    if (!spec) return sky_fail(err, SKY_EINVAL, "no spec");
    memset(spec, 0, sizeof *spec);
    spec->base = sky_params_default();
    spec->path = SKY_MAP_AUTO;
    return sky_track_input_init(&spec->input, s, err);
}

/* The built-in cabin as a general model: the acceleration row of sky_ss_cabin. */
static int cabin_fill(const sky_params *p, double *A, double *B, double *C, double *D, void *ctx,
                      sky_error *err)
{
    (void)ctx;
    double A4[4], B6[6], C6[6], D9[9];
    int rc = sky_ss_cabin(p, A4, B6, C6, D9, err);
    if (rc) return rc;
    memcpy(A, A4, sizeof A4);
    memcpy(B, B6, sizeof B6);
    C[0] = C6[2];
    C[1] = C6[5];
    D[0] = D9[2];
    D[1] = D9[5];
    D[2] = D9[8];
    return SKY_OK;
}

sky_map_model sky_map_model_cabin(void)
{
    sky_map_model m = {2, cabin_fill, NULL, 0, NULL, 0};
    return m;
}

/* ---- closed-form coefficients (the formulas of sky_derive and
 * sky_response_init, in the same order) */
typedef struct coef {
    double w0sq, c1, c1sq, ratio, kappa;
    double n0, n1, n1sq, n2;  /* |N_yc|² = (n0 + n2 x)² + n1sq x, x = ω²; n1sq = n1² */
    double kbsq;              /* |N_phi|² = kbsq x² + c1sq x              */
    double omega0;
} coef;

static void class_coef(const sky_params *p, coef *c)
{
    double JB = p->inertia + p->mass * p->lc * p->lc;
    c->ratio = p->inertia / JB;
    c->kappa = p->mass * p->lc / JB;
    c->omega0 = sqrt(c->kappa * p->gravity);
    c->w0sq = c->omega0 * c->omega0;
    c->c1 = 2.0 * p->damping * c->omega0;
    c->c1sq = c->c1 * c->c1;
}

static void point_coef(const sky_params *p, coef *c)
{
    class_coef(p, c);
    double b = p->b;
    c->n0 = b * c->w0sq;
    c->n2 = -b * c->ratio;
    c->n1 = c->c1 * (b + p->lc);
    c->n1sq = c->n1 * c->n1;
    double kb = c->kappa * b;
    c->kbsq = kb * kb;
    /* at speed 0 every node is ω = 0, where c1² and n1² enter only times ω²:
     * zero, also when they overflow (soak seed 2, case 2363: g = 1e308 made
     * c1² inf, and inf × 0 a NaN where rms prints the static answer) */
    if (!(p->speed > 0)) c->c1sq = c->n1sq = 0.0;
}

/* D = 0 with the resonance inside the band: sky_rms_eval's +INFINITY case
 * (the same test on the same numbers). */
static int diverges(const sky_map_plan *P, const sky_params *p, double omega0)
{
    if (!P->integrate || p->damping != 0 || !(p->speed > 0)) return 0;
    double nres = omega0 / (2 * PI * p->speed);
    return nres >= P->nlo && nres <= P->nhi;
}

/* ---- validation ---------------------------------------------------------- */

static const char *pname(int i) { return sky_param_name(i); }

static int check_axis_value(const sky_map_spec *S, size_t a, size_t i, double v, sky_error *err)
{
    sky_params p = S->base;
    p.speed = 0;
    *sky_param_field(&p, S->axes[a].param) = v;
    sky_error e;
    if (sky_params_validate(&p, &e) == SKY_OK) return SKY_OK;
    const sky_map_axis *ax = &S->axes[a];
    if (ax->is_list)
        return sky_fail(err, SKY_EPARAM, "axis %zu (%s, a list of %zu values), value %zu (%g): %s", a + 1,
                        pname(ax->param), ax->count, i + 1, v, e.msg);
    return sky_fail(err, SKY_EPARAM, "axis %zu (%s=%g:%g:%zu), value %zu of %zu: %s", a + 1, pname(ax->param),
                    ax->from, ax->to, ax->count, i + 1, ax->count, e.msg);
}


static int validate(const sky_map_spec *S, sky_error *err)
{
    if (!S->speeds || S->nspeeds == 0) return sky_fail(err, SKY_EINVAL, "no speeds given");
    if (S->naxes > SKY_MAP_MAX_AXES)
        return sky_fail(err, SKY_EINVAL, "%zu varied parameters; at most %d", S->naxes, SKY_MAP_MAX_AXES);
    sky_params b = S->base;
    b.speed = 0;
    sky_error e;
    if (sky_params_validate(&b, &e)) return sky_fail(err, SKY_EPARAM, "base parameters: %s", e.msg);
    for (size_t k = 0; k < S->nspeeds; k++) {
        double v = S->speeds[k];
        if (!isfinite(v) || !(v >= 0))
            return sky_fail(err, SKY_EPARAM, "speed %zu of %zu must be finite and >= 0 m/s (got %g)", k,
                            S->nspeeds, v);
    }
    const int gen = S->model && S->model->fill_at && !S->model->fill;
    for (size_t a = 0; a < S->naxes; a++) {
        const sky_map_axis *ax = &S->axes[a];
        char mname[48];
        const char *nm = sky_param_name(ax->param);
        if (ax->param >= SKY_MAP_MODEL_PARAM) {
            if (!gen)
                return sky_fail(err, SKY_EINVAL, "axis %zu: a model parameter needs a model-form map model (fill_at)",
                                a + 1);
            snprintf(mname, sizeof mname, "model parameter %d", ax->param - SKY_MAP_MODEL_PARAM);
            nm = mname;
        } else if (gen && nm) {
            return sky_fail(err, SKY_EINVAL, "axis %zu: a model-form map varies the model's own parameters "
                            "(SKY_MAP_MODEL_PARAM + k), not %s", a + 1, nm);
        }
        if (!nm) return sky_fail(err, SKY_EINVAL, "axis %zu: unknown parameter index %d", a + 1, ax->param);
        if (ax->param == P_SPEED)
            return sky_fail(err, SKY_EINVAL, "axis %zu: speed is the speed list, not an axis", a + 1);
        for (size_t q = 0; q < a; q++)
            if (S->axes[q].param == ax->param)
                return sky_fail(err, SKY_EINVAL, "axis %zu: %s is varied twice (axes %zu and %zu)", a + 1, nm,
                                q + 1, a + 1);
        if (ax->count == 0)
            return sky_fail(err, SKY_EINVAL, "axis %zu (%s=%g:%g:%zu): count must be >= 1", a + 1, nm, ax->from,
                            ax->to, ax->count);
        if (ax->is_list && ax->count > SKY_LIST_MAX)
            return sky_fail(err, SKY_EINVAL, "axis %zu (%s): a list of %zu values; at most %d", a + 1, nm, ax->count,
                            SKY_LIST_MAX);
        if (!isfinite(ax->from) || !isfinite(ax->to))
            return sky_fail(err, SKY_EPARAM, "axis %zu (%s=%g:%g:%zu): %s must be finite (got %g)", a + 1, nm,
                            ax->from, ax->to, ax->count, nm, isfinite(ax->from) ? ax->to : ax->from);
        if (gen) {   /* a model parameter: any finite value; the model checks it at each point */
            for (size_t i = 0; ax->is_list && i < ax->count; i++)
                if (!isfinite(ax->list[i]))
                    return sky_fail(err, SKY_EPARAM, "axis %zu (%s): value %zu must be finite", a + 1, nm, i + 1);
            continue;
        }
        /* every value when there are not too many; otherwise the ends (the
         * values lie between them and every bound is a half-line) */
        if (ax->count <= 100000) {
            for (size_t i = 0; i < ax->count; i++) {
                int rc = check_axis_value(S, a, i, sky_map_axis_value(ax, i), err);
                if (rc) return rc;
            }
        } else {
            int rc = check_axis_value(S, a, 0, ax->from, err);
            if (!rc) rc = check_axis_value(S, a, ax->count - 1, ax->to, err);
            if (rc) return rc;
        }
    }
    if (gen) return SKY_OK;   /* the model's own checks, at its corners and points */
    /* derived quantities at every corner of the grid */
    double vmin = S->speeds[0], vmax = S->speeds[0];
    for (size_t k = 1; k < S->nspeeds; k++) { vmin = fmin(vmin, S->speeds[k]); vmax = fmax(vmax, S->speeds[k]); }
    for (unsigned m = 0; m < (2u << S->naxes); m++) {
        sky_params p = S->base;
        p.speed = (m & 1) ? vmax : vmin;
        for (size_t a = 0; a < S->naxes; a++)
            *sky_param_field(&p, S->axes[a].param) = (m >> (a + 1)) & 1 ? S->axes[a].to : S->axes[a].from;
        sky_derived d;
        if (sky_derive(&p, &d, &e)) {
            char where[256] = "";
            size_t w = 0;
            w += (size_t)snprintf(where + w, sizeof where - w, "speed=%g m/s", p.speed);
            for (size_t a = 0; a < S->naxes && w < sizeof where; a++)
                w += (size_t)snprintf(where + w, sizeof where - w, ", %s=%g", sky_param_name(S->axes[a].param),
                                      *sky_param_field(&p, S->axes[a].param));
            return sky_fail(err, e.code, "at the grid corner %s: %s", where, e.msg);
        }
    }
    return SKY_OK;
}

/* P_n(z) and its derivative P_n'(z) by the three-term recurrence. */
static void legendre(int n, double z, double *pn, double *dpn)
{
    double p1 = 1, p2 = 0;
    for (int j = 1; j <= n; j++) {
        double p3 = p2;
        p2 = p1;
        p1 = ((2.0 * j - 1) * z * p2 - (j - 1.0) * p3) / j;
    }
    *pn = p1;
    *dpn = n * (z * p1 - p2) / (z * z - 1);
}

/* ---- Gauss–Legendre rule on [−1, 1] (Newton on the three-term recurrence) */
static void gauss_legendre(int n, double *x, double *w)
{
    for (int i = 0; i < (n + 1) / 2; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), p1, dp = 1;
        for (int it = 0; it < 100; it++) {
            legendre(n, z, &p1, &dp);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-17) break;
        }
        legendre(n, z, &p1, &dp);
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = w[n - 1 - i] = 2.0 / ((1 - z * z) * dp * dp);
    }
}

/* ---- the per-speed quadrature grid --------------------------------------- */

typedef struct gen_point gen_point;
/* One point of a model-form map: the model's matrices, its inputs grouped
 * by position (orders 0, 1, 2 of a group folded together), the modal form,
 * and scratch.  Heap memory: n goes to SKY_MAP_MAX_MODEL_STATES. */
struct gen_point {
    size_t n, ni, ng, npad;
    double *A, *B, *C, *D, *x;
    int *k;
    double *gx;               /* [ng] group positions [m]                  */
    double *b;                /* [ng][3][n]: Σ B_i of the group, per order */
    double *d;                /* [ng][3]                                   */
    int modal;                /* the modal form below is set               */
    double *lr, *li;          /* [n] eigenvalues                           */
    double *rr, *ri;          /* [ng][n] residues                          */
    double *e;                /* [ng][6] e0r e0i e1r e1i e2r e2i           */
    /* scratch */
    double *Ac, *wr, *wi, *VR, *work;
    size_t lwork;
    double complex *V, *Vf, *cw, *G;
    lapack_int *piv;
    const double **pp;        /* [2][ng] phase pointers of the kernel        */
    double *ghr, *ghi;        /* [n][LANES]: the kernel's reciprocals      */
    double *phs;              /* [ng][2][npad]: computed phases            */
};

typedef struct probe {
    coef c;                   /* closed-form coefficients at a corner */
    sky_params p;
} probe;

typedef struct grid_ctx {
    const sky_map_plan *P;
    double v;                 /* speed */
    double La, Lb;
    /* the spectrum's kinks (a table's rows or bin edges), increasing: no
     * panel straddles one */
    size_t nkink;
    double *kink;
    /* poles of |H|² in n [cycles/m]: the segment R e^{jθ}, R in [Rlo, Rhi] */
    int have_seg;
    double Rlo, Rhi, cth, sth;
    /* undamped poles on the real axis outside the band */
    int have_real;
    double Rlo0, Rhi0;
    /* poles of a user model at the corners (n units) */
    size_t nup;
    double complex *up;
    /* probes */
    size_t npr;
    probe pr[MAX_PROBES];
    gen_point *gp;            /* the model form: the probes' points */
    int nfun;                 /* npr · nch */
    double gl_x[NG], gl_w[NG];
    double lag_l[NG], lag_r[NG];  /* Lagrange basis of the nodes at −1 and +1 */
} grid_ctx;

/* distance from the real point n to the nearest pole of |H|² (∞: none) */
static double pole_distance(const grid_ctx *g, double n)
{
    double d = INFINITY;
    if (g->have_seg) {
        double t = fmin(fmax(n * g->cth, g->Rlo), g->Rhi);
        double dx = n - t * g->cth, dy = t * g->sth;
        d = sqrt(dx * dx + dy * dy);
    }
    if (g->have_real) {
        if (g->Rlo0 < g->P->nlo) d = fmin(d, fabs(n - fmin(g->Rhi0, g->P->nlo)));
        if (g->Rhi0 > g->P->nhi) d = fmin(d, fabs(fmax(g->Rlo0, g->P->nhi) - n));
    }
    for (size_t k = 0; k < g->nup; k++) d = fmin(d, cabs(n - g->up[k]));
    return d;
}

static double panel_width(const grid_ctx *g, double n)
{
    double h = n * (LOG_RATIO - 1);
    /* the axle/bogie filter's oscillation, period 1/(La + Lb) in n: panels
     * no wider, over its first 4096 periods; beyond, the widths grow again
     * and the bisection refines where the integrand still matters (a band
     * reaching n = 1e100 would otherwise need ~1e101 panels: soak seed 5,
     * case 2297, where rms integrates adaptively) */
    if (g->La + g->Lb > 0 && n * (g->La + g->Lb) < 4096) h = fmin(h, 1.0 / (g->La + g->Lb));
    double d = pole_distance(g, n);
    if (isfinite(d)) h = fmin(h, C_RES * d / (1 + C_RES / 2));
    return fmax(h, 1e-7 * n);
}

/* The speed-independent part at n: base weight gain·G·|H_geo|² and the
 * comfort weightings at f = v n. */
static void base_eval(const grid_ctx *g, double n, double *wb, double *wd2, double *by2, double *ww2)
{
    const sky_track_input *in = &g->P->in;
    double f = g->v * n;
    *wb = in->gain * sky_spectrum_eval(in->spectrum, n) * sky_geo_filter2(n, g->La, g->Lb) / g->P->gunscale;
    *wd2 = sky_weighting_mag2(SKY_W_D, f);
    double by = sky_sperling_B(f, 1);
    *by2 = by * by;
    *ww2 = in->weighting == SKY_W_NONE ? 1.0 : sky_weighting_mag2(in->weighting, f);
}

static double complex gen_H_modal(const gen_point *g, double nk, double om);
static int gen_alloc(gen_point *g, size_t n, size_t ni, size_t npad, sky_error *err);
static void gen_free(gen_point *g);
static int gen_fill(const sky_map_plan *P, double speed, const double *vals, gen_point *g, sky_error *err);
static int gen_fill_fixed(const sky_map_plan *P, const sky_params *p, gen_point *g, sky_error *err);
static int gen_modal(gen_point *g, int stable, sky_error *err);
static int gen_H_solve(gen_point *g, double nk, double om, double complex *H);

/* The probe integrands at n: out[i·nch + j]. */
static void probe_eval(const grid_ctx *g, double n, double *out)
{
    const sky_map_plan *P = g->P;
    double wb, wd2, by2, ww2;
    base_eval(g, n, &wb, &wd2, &by2, &ww2);
    double om = 2 * PI * g->v * n, x = om * om;
    for (size_t i = 0; i < g->npr; i++) {
        double hyc, hphi, ha;
        if (P->builtin_model) {
            const coef *c = &g->pr[i].c;
            double u = c->w0sq - x, den = u * u + c->c1sq * x;
            double t = c->n0 + c->n2 * x;
            hyc = (t * t + c->n1sq * x) / den;
            hphi = (c->kbsq * x * x + c->c1sq * x) / den;
            ha = hyc * x * x;
        } else {
            gen_point *gq = &g->gp[i];
            double complex h;
            if (gq->modal) h = gen_H_modal(gq, n, om);
            else if (!gen_H_solve(gq, n, om, &h)) h = INFINITY;
            ha = creal(h) * creal(h) + cimag(h) * cimag(h);
            hyc = hphi = 0;
        }
        for (int j = 0; j < P->nch; j++) {
            double v;
            switch (P->ch[j]) {
            case CH_ACC: v = ha; break;
            case CH_WD: v = ha * wd2; break;
            case CH_WZ: v = ha * by2; break;
            case CH_W: v = ha * ww2; break;
            case CH_YC: v = hyc; break;
            default: v = hphi; break;
            }
            out[i * (size_t)P->nch + (size_t)j] = wb * v;
        }
    }
}

/* Gauss–Legendre on [a, b] of every probe function into q[nfun]; with end
 * not NULL also the largest mismatch, relative to the panel's largest value,
 * between each function at a and b and the node polynomial extrapolated
 * there (a kink or a feature between the outermost node and the panel's end
 * is invisible to the rule and to its halves; it is not to this). */
static void panel_rule(const grid_ctx *g, double a, double b, double *q, double *tmp, double *end)
{
    double c = 0.5 * (a + b), h = 0.5 * (b - a);
    double el[MAX_PROBES * NCH], er[MAX_PROBES * NCH], fm[MAX_PROBES * NCH];
    for (int f = 0; f < g->nfun; f++) q[f] = el[f] = er[f] = fm[f] = 0;
    for (int k = 0; k < NG; k++) {
        probe_eval(g, c + h * g->gl_x[k], tmp);
        for (int f = 0; f < g->nfun; f++) {
            q[f] += g->gl_w[k] * tmp[f];
            el[f] += g->lag_l[k] * tmp[f];
            er[f] += g->lag_r[k] * tmp[f];
            fm[f] = fmax(fm[f], fabs(tmp[f]));
        }
    }
    for (int f = 0; f < g->nfun; f++) q[f] *= h;
    if (!end) return;
    /* the ends from inside, 1e-9 of the panel in: a bin table's G jumps at
     * the edge itself, and that jump belongs to the next panel (the offset
     * moves a smooth integrand by ~1e-9 relative, far below END_TOL) */
    double e = 0, in = 1e-9 * (b - a);
    probe_eval(g, a + in, tmp);
    for (int f = 0; f < g->nfun; f++) if (fm[f] > 0) e = fmax(e, fabs(tmp[f] - el[f]) / fm[f]);
    probe_eval(g, b - in, tmp);
    for (int f = 0; f < g->nfun; f++) if (fm[f] > 0) e = fmax(e, fabs(tmp[f] - er[f]) / fm[f]);
    *end = isfinite(e) ? e : INFINITY;
}

typedef struct panel { double a, b; } panel;

/* Build the panels of one speed: a priori widths, then bisection where the
 * probes' rule on a panel and on its halves differ by more than the panel's
 * share of rtol.  *out (sky_malloc'd) receives np panels. */
static int build_panels(grid_ctx *g, double rtol, panel **out, size_t *npan, sky_error *err)
{
    const sky_map_plan *P = g->P;
    size_t cap = 256, np = 0;
    panel *pa = sky_malloc(cap * sizeof *pa);
    double *q = sky_malloc(4 * (size_t)g->nfun * sizeof *q);
    double *err_p = NULL;
    if (!pa || !q) goto nomem;
    double *qa = q + g->nfun, *qb = qa + g->nfun, *tmp = qb + g->nfun;
    /* a priori */
    double n = P->nlo;
    size_t ik = 0;   /* the next kink above n */
    while (n < P->nhi) {
        double h = panel_width(g, n), nn;
        if (n + h >= P->nhi) nn = P->nhi;
        else if (n + 2 * h > P->nhi) nn = 0.5 * (n + P->nhi);
        else nn = n + h;
        if (!(nn > n)) nn = P->nhi;
        while (ik < g->nkink && !(g->kink[ik] > n)) ik++;
        if (ik < g->nkink && g->kink[ik] < nn) nn = g->kink[ik];
        if (np == cap) {
            cap *= 2;
            panel *t = sky_realloc(pa, cap * sizeof *pa);
            if (!t) goto nomem;
            pa = t;
        }
        if (np >= MAX_PANELS + g->nkink) goto noconv;
        pa[np].a = n;
        pa[np].b = nn;
        np++;
        n = nn;
    }
    if (g->nfun > 0) {
        double *T = sky_calloc((size_t)g->nfun * 2, sizeof *T), *E = T + g->nfun;
        if (!T) goto nomem;
        /* totals from the a priori grid */
        for (size_t i = 0; i < np; i++) {
            panel_rule(g, pa[i].a, pa[i].b, q, tmp, NULL);
            for (int f = 0; f < g->nfun; f++) T[f] += q[f];
        }
        for (int sweep = 0;; sweep++) {
            sky_free(err_p);
            err_p = sky_malloc(np * sizeof *err_p);
            if (!err_p) { sky_free(T); goto nomem; }
            double Tn[MAX_PROBES * NCH] = {0};
            for (int f = 0; f < g->nfun; f++) E[f] = 0;
            size_t kinks = 0;
            for (size_t i = 0; i < np; i++) {
                double m = 0.5 * (pa[i].a + pa[i].b);
                double ee;
                panel_rule(g, pa[i].a, pa[i].b, q, tmp, &ee);
                panel_rule(g, pa[i].a, m, qa, tmp, NULL);
                panel_rule(g, m, pa[i].b, qb, tmp, NULL);
                double e = 0;
                /* an end mismatch (a jump in G) matters only on a panel that
                 * holds a share of some total */
                int counts = 0;
                for (int f = 0; f < g->nfun; f++)
                    counts |= !isfinite(T[f]) || (T[f] != 0 && fabs(q[f]) > 1e-3 * rtol * fabs(T[f]));
                if (ee > END_TOL && (pa[i].b - pa[i].a) > 1e-9 * pa[i].b && counts) { e = INFINITY; kinks++; }
                for (int f = 0; f < g->nfun; f++) {
                    double ef = fabs(q[f] - (qa[f] + qb[f]));
                    if (!isfinite(ef)) ef = INFINITY;
                    E[f] += ef;
                    Tn[f] += qa[f] + qb[f];
                    if (T[f] != 0 && isfinite(T[f])) e = fmax(e, ef / fabs(T[f]));
                }
                err_p[i] = e;
            }
            memcpy(T, Tn, (size_t)g->nfun * sizeof *T);
            int done = kinks == 0;
            for (int f = 0; f < g->nfun; f++)
                if (T[f] != 0 && isfinite(T[f]) && !(E[f] <= rtol * fabs(T[f]))) done = 0;
            if (done) break;
            if (sweep == MAX_SWEEPS) { sky_free(T); goto noconv; }
            /* bisect every panel above its share */
            double share = rtol / (double)np;
            size_t add = 0;
            for (size_t i = 0; i < np; i++) add += err_p[i] > share;
            if (np + add > MAX_PANELS + g->nkink) { sky_free(T); goto noconv; }
            panel *nw = sky_malloc((np + add) * sizeof *nw);
            if (!nw) { sky_free(T); goto nomem; }
            size_t k = 0;
            for (size_t i = 0; i < np; i++) {
                double m = 0.5 * (pa[i].a + pa[i].b);
                if (err_p[i] > share && m > pa[i].a && m < pa[i].b) {
                    nw[k].a = pa[i].a; nw[k].b = m; k++;
                    nw[k].a = m; nw[k].b = pa[i].b; k++;
                } else {
                    nw[k++] = pa[i];
                }
            }
            sky_free(pa);
            pa = nw;
            np = k;
        }
        sky_free(T);
    }
    sky_free(err_p);
    sky_free(q);
    *out = pa;
    *npan = np;
    return SKY_OK;
nomem:
    sky_free(pa);
    sky_free(q);
    sky_free(err_p);
    return sky_fail(err, SKY_ENOMEM, "out of memory for the quadrature grid");
noconv:
    sky_free(pa);
    sky_free(q);
    sky_free(err_p);
    if (g->have_seg && g->sth < 1e-4)   /* the likely cause, named */
        return sky_fail(err, SKY_EQUAD,
                        "quadrature grid at %g m/s would need more than %d panels for rtol %g: the lightest "
                        "damping in the grid, D = %g, makes the cabin resonance too narrow for the map's fixed "
                        "grid (skytrain rms integrates adaptively down to D = %g)",
                        g->v, MAX_PANELS, rtol, g->sth, SKY_RMS_MIN_DAMPING);
    return sky_fail(err, SKY_EQUAD,
                    "quadrature grid at %g m/s would need more than %d panels for rtol %g", g->v, MAX_PANELS, rtol);
}

/* corners of the grid as parameter sets (at most MAX_PROBES) */
static size_t corners(const sky_map_plan *P, double v, sky_params *out)
{
    size_t nax = P->ndim - 1, nc = 0;
    for (unsigned m = 0; m < (1u << nax) && nc < MAX_PROBES; m++) {
        sky_params p = P->base;
        p.speed = v;
        for (size_t a = 0; a < nax; a++) {
            size_t d = a + 1;
            *sky_param_field(&p, P->param[d]) = P->values[d][(m >> a) & 1 ? P->shape[d] - 1 : 0];
        }
        /* skip duplicates (an axis of count 1) */
        int dup = 0;
        for (size_t q = 0; q < nc && !dup; q++) dup = memcmp(&out[q], &p, sizeof p) == 0;
        if (!dup) out[nc++] = p;
    }
    return nc;
}

/* The poles of a probe's model, for the grading: s = λ ⇒ n = −jλ/(2πv). */
static void probe_poles(grid_ctx *g, const gen_point *gq, double v)
{
    for (size_t k = 0; v > 0 && k < gq->n; k++) {
        double complex w = -I * (gq->wr[k] + I * gq->wi[k]) / (2 * PI * v);
        g->up[g->nup++] = creal(w) < 0 ? -conj(w) : w;
    }
}

/* Inputs of the plan's state-space model: the model form's, or [β, β', β'']. */
static size_t gen_ninputs(const sky_map_plan *P) { return P->gen ? P->model.ninputs : 3; }

/* corners of a model-form grid as axis value vectors (at most MAX_PROBES) */
static size_t corners_gen(const sky_map_plan *P, double out[MAX_PROBES][SKY_MAP_MAX_AXES])
{
    size_t nax = P->ndim - 1, nc = 0, npts = 1;
    /* a grid of at most MAX_PROBES design points: all of them, so that the
     * bisection sees every point's resonance (from the corners alone a light
     * resonance at an interior value came out 5e-4 low) */
    for (size_t d = 1; d < P->ndim; d++) npts *= P->shape[d];
    if (npts <= MAX_PROBES) {
        for (size_t f = 0; f < npts; f++) {
            for (size_t d = P->ndim - 1, r = f; d >= 1; d--) {
                out[f][d - 1] = P->values[d][r % P->shape[d]];
                r /= P->shape[d];
            }
            for (size_t a = nax; a < SKY_MAP_MAX_AXES; a++) out[f][a] = 0;
        }
        return npts;
    }
    for (unsigned m = 0; m < (1u << nax) && nc < MAX_PROBES; m++) {
        double v[SKY_MAP_MAX_AXES] = {0};
        for (size_t a = 0; a < nax; a++) v[a] = P->values[a + 1][(m >> a) & 1 ? P->shape[a + 1] - 1 : 0];
        int dup = 0;
        for (size_t q = 0; q < nc && !dup; q++) dup = memcmp(out[q], v, sizeof v) == 0;
        if (!dup) memcpy(out[nc++], v, sizeof v);
    }
    return nc;
}

static double dim_min(const sky_map_plan *P, int param, double base)
{
    for (size_t d = 1; d < P->ndim; d++)
        if (P->param[d] == param) {
            double m = INFINITY;
            for (size_t i = 0; i < P->shape[d]; i++) m = fmin(m, P->values[d][i]);
            return m;
        }
    return base;
}
static double dim_max(const sky_map_plan *P, int param, double base)
{
    for (size_t d = 1; d < P->ndim; d++)
        if (P->param[d] == param) {
            double m = -INFINITY;
            for (size_t i = 0; i < P->shape[d]; i++) m = fmax(m, P->values[d][i]);
            return m;
        }
    return base;
}

/* ω0 over the grid's box of m, J_C, l_c, g: ω0² = g l_c / (J_C/m + l_c²),
 * decreasing in J_C/m; in l_c largest at l_c = √(J_C/m), smallest at an end. */
static void omega0_range(const sky_map_plan *P, double *lo, double *hi)
{
    const sky_params *b = &P->base;
    double mlo = dim_min(P, P_MASS, b->mass), mhi = dim_max(P, P_MASS, b->mass);
    double Jlo = dim_min(P, P_INERTIA, b->inertia), Jhi = dim_max(P, P_INERTIA, b->inertia);
    double llo = dim_min(P, P_LC, b->lc), lhi = dim_max(P, P_LC, b->lc);
    double glo = dim_min(P, P_GRAV, b->gravity), ghi = dim_max(P, P_GRAV, b->gravity);
    double jlo = Jlo / mhi, jhi = Jhi / mlo;
    double ls = fmin(fmax(sqrt(jlo), llo), lhi);
    double fmaxv = ls / (jlo + ls * ls);
    double fminv = fmin(llo / (jhi + llo * llo), lhi / (jhi + lhi * lhi));
    *lo = sqrt(glo * fminv) * (1 - 1e-9);
    *hi = sqrt(ghi * fmaxv) * (1 + 1e-9);
}

static int build_grid(sky_map_plan *P, double rtol, sky_error *err)
{
    size_t ns = P->shape[0];
    P->gunscale = 1.0;
    P->sg = sky_calloc(ns, sizeof *P->sg);
    if (!P->sg) return sky_fail(err, SKY_ENOMEM, "out of memory for the plan");
    if (!P->integrate) return SKY_OK;
    grid_ctx *g = sky_calloc(1, sizeof *g);
    panel **pan = sky_calloc(ns, sizeof *pan);
    size_t *npan = sky_calloc(ns, sizeof *npan);
    int rc = SKY_OK;
    if (!g || !pan || !npan) { rc = sky_fail(err, SKY_ENOMEM, "out of memory for the plan"); goto out; }
    g->P = P;
    g->La = P->gen ? 0 : P->in.axle_spacing;   /* the model form: from the positions */
    g->Lb = P->gen ? 0 : P->in.bogie_spacing;
    /* A spectrum far from 1 (a profile of 1e-150 m gives G ~ 1e-300, near
     * the subnormals) would leave the grid's error estimates in the range
     * where a double loses bits and the bisection never ends: the weights
     * are taken over a power of two that brings their largest near 1, and
     * the variances times it (exact; 1, so the same bits, unless G is
     * beyond 2^±256). */
    {
        double gmax = 0;
        for (int k = 0; k <= 64; k++) {
            double n = P->nlo * pow(P->nhi / P->nlo, k / 64.0), gv = P->in.gain * sky_spectrum_eval(P->in.spectrum, n);
            if (isfinite(gv) && gv > gmax) gmax = gv;
        }
        if (gmax > 0 && (gmax < 0x1p-256 || gmax > 0x1p256)) P->gunscale = ldexp(1.0, ilogb(gmax));
    }
    g->nkink = sky_spectrum_kinks(P->in.spectrum, NULL, 0);
    if (g->nkink) {
        g->kink = sky_malloc(g->nkink * sizeof *g->kink);
        if (!g->kink) { rc = sky_fail(err, SKY_ENOMEM, "out of memory for the plan"); goto out; }
        sky_spectrum_kinks(P->in.spectrum, g->kink, g->nkink);
    }
    gauss_legendre(NG, g->gl_x, g->gl_w);
    for (int k = 0; k < NG; k++) {
        double l = 1, r = 1;
        for (int m = 0; m < NG; m++)
            if (m != k) {
                l *= (-1 - g->gl_x[m]) / (g->gl_x[k] - g->gl_x[m]);
                r *= (1 - g->gl_x[m]) / (g->gl_x[k] - g->gl_x[m]);
            }
        g->lag_l[k] = l;
        g->lag_r[k] = r;
    }
    double w0lo, w0hi;
    omega0_range(P, &w0lo, &w0hi);
    /* the smallest damping ratio in (0, 1) and whether D = 0 occurs */
    double Dlo = INFINITY;
    int has0 = 0;
    {
        size_t dd = 0;
        for (size_t d = 1; d < P->ndim; d++) if (P->param[d] == P_DAMP) dd = d;
        size_t nd = dd ? P->shape[dd] : 1;
        for (size_t i = 0; i < nd; i++) {
            double D = dd ? P->values[dd][i] : P->base.damping;
            if (D == 0) has0 = 1;
            else if (D < 1) Dlo = fmin(Dlo, D);
        }
    }
    /* damping too light for the quadrature with a resonance in the band:
     * refused as sky_rms_eval refuses it (not integrated, nor taken as the
     * undamped inf, which a subnormal D would give) */
    if (Dlo < SKY_RMS_MIN_DAMPING)
        for (size_t s = 0; s < ns; s++) {
            double v = P->values[0][s], lo = w0lo / (2 * PI * v), hi = w0hi / (2 * PI * v);
            if (v > 0 && hi >= P->nlo * (1 - 1e-3) && lo <= P->nhi * (1 + 1e-3)) {
                rc = sky_fail(err, SKY_EDOMAIN,
                              "damping D = %g is too light for the RMS integral: the cabin resonance at %g m/s "
                              "(n = %g to %g cycles/m) lies in the band and its width D n is below what the "
                              "quadrature resolves; use D >= %g, or D = 0 (an infinite RMS)",
                              Dlo, v, lo, hi, SKY_RMS_MIN_DAMPING);
                goto out;
            }
        }
    /* A model-form grid takes its panel grading from the poles of every
     * design point (the corners alone miss a light resonance at an interior
     * value, 10 % low and silent); up to POLE_POINTS of them. */
    size_t npts = 1;
    for (size_t d = 1; d < P->ndim; d++) npts *= P->shape[d];
    if (P->gen && npts > POLE_POINTS) {
        rc = sky_fail(err, SKY_EINVAL, "a model-file map of %zu design points per speed: at most %d (the quadrature "
                      "grid is graded by every point's poles); vary fewer values", npts, POLE_POINTS);
        goto out;
    }
    if (!P->builtin_model) {   /* the probes of a state-space model: its points at the corners */
        g->gp = sky_calloc(MAX_PROBES + 1, sizeof *g->gp);
        g->up = sky_malloc((MAX_PROBES + (P->gen ? npts : 0)) * P->model.n * sizeof *g->up);
        if (!g->gp || !g->up) { rc = sky_fail(err, SKY_ENOMEM, "out of memory for the plan"); goto out; }
        for (size_t i = 0; i <= MAX_PROBES && !rc; i++) rc = gen_alloc(&g->gp[i], P->model.n, gen_ninputs(P), 0, err);
        if (rc) goto out;
    }
    for (size_t s = 0; s < ns && !rc; s++) {
        double v = P->values[0][s];
        g->v = v;
        g->have_seg = g->have_real = 0;
        g->nup = 0;
        sky_params cp[MAX_PROBES];
        size_t nc = P->gen ? 0 : corners(P, v, cp);
        g->npr = 0;
        if (P->gen) {
            double cv[MAX_PROBES][SKY_MAP_MAX_AXES];
            size_t ncv = corners_gen(P, cv);
            for (size_t i = 0; i < ncv && !rc; i++) {
                gen_point *gq = &g->gp[g->npr];
                sky_error e;
                int m = gen_fill(P, v, cv[i], gq, &e);
                if (!m) m = gen_modal(gq, 1, &e);
                if (m > 0) {
                    char where[200] = "";
                    size_t w = 0;
                    for (size_t a = 0; a + 1 < P->ndim && w < sizeof where; a++)
                        w += (size_t)snprintf(where + w, sizeof where - w, ", axis %zu = %g", a + 1, cv[i][a]);
                    rc = sky_fail(err, m, "model at the grid corner speed = %g m/s%s: %s", v, where, e.msg);
                    break;
                }
                probe_poles(g, gq, v);
                g->npr++;
            }
            /* the poles of every design point (gp[MAX_PROBES] is scratch) */
            for (size_t f = 0; f < npts && !rc && v > 0; f++) {
                double vals[SKY_MAP_MAX_AXES] = {0};
                for (size_t d = P->ndim - 1, r = f; d >= 1; d--) {
                    vals[d - 1] = P->values[d][r % P->shape[d]];
                    r /= P->shape[d];
                }
                gen_point *gq = &g->gp[MAX_PROBES];
                sky_error e;
                int m = gen_fill(P, v, vals, gq, &e);
                if (!m) m = gen_modal(gq, 1, &e);
                if (m > 0) { rc = sky_fail(err, m, "model at a design point, speed = %g m/s: %s", v, e.msg); break; }
                probe_poles(g, gq, v);
            }
        }
        for (size_t i = 0; i < nc; i++) {
            coef c;
            point_coef(&cp[i], &c);
            if (diverges(P, &cp[i], c.omega0)) continue;
            g->pr[g->npr].c = c;
            g->pr[g->npr].p = cp[i];
            if (!P->builtin_model) {
                gen_point *gq = &g->gp[g->npr];
                sky_error e;
                if ((rc = gen_fill_fixed(P, &cp[i], gq, &e))) {
                    rc = sky_fail(err, rc, "model at a grid corner: %s", e.msg);
                    break;
                }
                /* its poles, for the grading; without them (dgeev failed) the
                 * probes take the solve */
                if (gen_modal(gq, 0, &e) <= 0) probe_poles(g, gq, v);
                else gq->modal = 0;
            }
            g->npr++;
        }
        if (rc) break;
        g->nfun = (int)g->npr * P->nch;
        if (v > 0 && P->builtin_model) {
            double Rlo = w0lo / (2 * PI * v), Rhi = w0hi / (2 * PI * v);
            if (isfinite(Dlo)) {
                g->have_seg = 1;
                g->Rlo = Rlo;
                g->Rhi = Rhi;
                g->sth = Dlo;
                g->cth = sqrt(1 - Dlo * Dlo);
            }
            if (has0) {
                g->have_real = 1;
                g->Rlo0 = Rlo;
                g->Rhi0 = Rhi;
            }
        }
        if (nc > 0 && g->npr == 0) {
            /* every corner is an undamped resonance in the band, so every
             * point of this speed is (D = 0 on the whole box, n_res monotone
             * in the parameters): their outputs are inf whatever the grid,
             * which is then not built (over a band of hundreds of decades it
             * could not be: soak seed 8, case 1373, where rms printed inf) */
            npan[s] = 0;
            continue;
        }
        rc = build_panels(g, rtol, &pan[s], &npan[s], err);
        if (rc == SKY_EQUAD && P->builtin_model && P->total / ns <= FALLBACK_MAX) {
            /* no grid within MAX_PANELS (a band of thousands of axle-filter
             * periods where the integrand is large, soak seed 9, case 617):
             * this speed's points are integrated one by one as skytrain rms
             * does (rms_fallback), the same numbers by construction */
            sky_error_clear(err);
            rc = SKY_OK;
            npan[s] = 0;
            P->sg[s].fb_mark = 1;   /* filled by rms_fallback */
        }
    }
    if (rc) goto out;
    /* nodes */
    size_t total = 0;
    for (size_t s = 0; s < ns; s++) {
        P->sg[s].off = total;
        P->sg[s].n = npan[s] * NG;
        P->sg[s].npad = (P->sg[s].n + LANES - 1) / LANES * LANES;
        total += P->sg[s].npad;
        if (P->sg[s].npad > P->npad_max) P->npad_max = P->sg[s].npad;
    }
    P->nodes = total;
    P->om = sky_calloc(total, sizeof *P->om);
    P->n = sky_calloc(total, sizeof *P->n);
    P->wb = sky_calloc(total, sizeof *P->wb);
    P->wd2 = sky_calloc(total, sizeof *P->wd2);
    P->by2 = sky_calloc(total, sizeof *P->by2);
    double *ww2 = sky_calloc(total, sizeof *ww2);
    int bad = !P->om || !P->n || !P->wb || !P->wd2 || !P->by2 || !ww2;
    for (int j = 0; j < P->nch && !bad; j++) bad = !(P->W[j] = sky_calloc(total, sizeof(double)));
    if (bad) { sky_free(ww2); rc = sky_fail(err, SKY_ENOMEM, "out of memory for the plan's %zu nodes", total); goto out; }
    for (size_t s = 0; s < ns; s++) {
        g->v = P->values[0][s];
        size_t o = P->sg[s].off;
        for (size_t i = 0; i < npan[s]; i++) {
            double c = 0.5 * (pan[s][i].a + pan[s][i].b), h = 0.5 * (pan[s][i].b - pan[s][i].a);
            for (int k = 0; k < NG; k++, o++) {
                double n = c + h * g->gl_x[k];
                double wb, wd2, by2, w2;
                base_eval(g, n, &wb, &wd2, &by2, &w2);
                P->n[o] = n;
                P->wb[o] = wb * g->gl_w[k] * h;
                P->wd2[o] = wd2;
                P->by2[o] = by2;
                ww2[o] = w2;
                P->om[o] = 2 * PI * g->v * n;
            }
        }
        /* channel weights */
        int closed = P->path == SKY_MAP_DIRECT || P->path == SKY_MAP_STRUCTURED;
        for (size_t k = P->sg[s].off; k < P->sg[s].off + P->sg[s].n; k++) {
            double x = P->om[k] * P->om[k], a = P->wb[k] * (closed ? x * x : 1.0);
            for (int j = 0; j < P->nch; j++) {
                double w;
                switch (P->ch[j]) {
                case CH_ACC: w = a; break;
                case CH_WD: w = a * P->wd2[k]; break;
                case CH_WZ: w = a * P->by2[k]; break;
                case CH_W: w = a * ww2[k]; break;
                default: w = P->wb[k]; break;   /* yc, phi */
                }
                P->W[j][k] = w;
            }
        }
    }
    sky_free(ww2);
    /* the model form: the phases e^(−j2π n x) of the positions of the first
     * corner at every node (a point whose positions differ computes its own) */
    if (P->gen && g->npr > 0) {
        const gen_point *g0 = &g->gp[0];
        P->phx = sky_malloc((g0->ng ? g0->ng : 1) * sizeof *P->phx);
        if (!P->phx) { rc = sky_fail(err, SKY_ENOMEM, "out of memory for the plan"); goto out; }
        for (size_t q = 0; q < g0->ng; q++) if (g0->gx[q] != 0) P->phx[P->nph++] = g0->gx[q];
        if (P->nph && !(P->ph = sky_malloc(2 * P->nph * total * sizeof *P->ph))) {
            rc = sky_fail(err, SKY_ENOMEM, "out of memory for the plan's phase table");
            goto out;
        }
        for (size_t j = 0; j < P->nph; j++)
            for (size_t k = 0; k < total; k++) {
                double t = 2 * PI * P->n[k] * P->phx[j];
                P->ph[2 * j * total + k] = cos(t);
                P->ph[(2 * j + 1) * total + k] = -sin(t);
            }
    }
out:
    if (pan) for (size_t s = 0; s < ns; s++) sky_free(pan[s]);
    sky_free(pan);
    sky_free(npan);
    if (g && g->gp)
        for (size_t i = 0; i <= MAX_PROBES; i++) gen_free(&g->gp[i]);
    if (g) { sky_free(g->gp); sky_free(g->up); sky_free(g->kink); }
    sky_free(g);
    return rc;
}

static double line_closed(const sky_map_plan *P, const sky_params *p, double *var);
static void decode(const sky_map_plan *P, size_t f, size_t *c);
static void params_of(const sky_map_plan *P, const size_t *c, sky_params *p);

/* The speeds build_grid marked (no grid within MAX_PANELS): every point of
 * such a speed by sky_rms_eval on the plan's input, while the caller's
 * spectrum is still there; sky_map_execute hands these results out.  A
 * point rms refuses fails the plan with rms's error. */
static int rms_fallback(sky_map_plan *P, sky_error *err)
{
    size_t ns = P->shape[0], pps = ns ? P->total / ns : 0;
    for (size_t s = 0; s < ns; s++) {
        if (!P->sg || !P->sg[s].fb_mark) continue;
        P->sg[s].fb = sky_malloc(pps * sizeof *P->sg[s].fb);
        if (!P->sg[s].fb) return sky_fail(err, SKY_ENOMEM, "out of memory for the plan");
        for (size_t j = 0; j < pps; j++) {
            size_t c[NDIM] = {0};
            decode(P, s * pps + j, c);
            sky_params p;
            params_of(P, c, &p);
            sky_rms r;
            sky_error e;
            int rc = sky_rms_eval(&p, &P->in, &r, &e);
            if (rc) return sky_fail(err, rc, "grid point %zu: %s", s * pps + j, e.msg);
            sky_map_result *o = &P->sg[s].fb[j];
            o->acc = r.acc;
            o->acc_wd = r.acc_wd;
            o->wz = r.wz;
            o->acc_w = r.acc_w;
            o->phi = r.phi;
            o->yc = r.yc;
            double tmp[NCH] = {0};
            o->periodic = P->in.periodic != SKY_PERIODIC_NONE ? line_closed(P, &p, tmp) : NAN;
        }
    }
    return SKY_OK;
}

/* Results of the speeds rms_fallback integrated, into a computed block. */
static void apply_fallback(const sky_map_plan *P, size_t first, size_t count, sky_map_result *out)
{
    size_t pps = P->total / P->shape[0];
    for (size_t i = 0; i < count; i++) {
        const speed_grid *g = &P->sg[(first + i) / pps];
        if (g->fb) out[i] = g->fb[(first + i) % pps];
    }
}

int sky_map_plan_create(const sky_map_spec *S, sky_map_plan **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no output pointer");
    *out = NULL;
    if (!S) return sky_fail(err, SKY_EINVAL, "no spec");
    int rc = validate(S, err);
    if (rc) return rc;
    double nlo = 0, nhi = 0;
    if ((rc = sky_track_input_check(&S->input, &nlo, &nhi, err))) return rc;
    if ((unsigned)S->path > SKY_MAP_NAIVE) return sky_fail(err, SKY_EINVAL, "unknown path %d", (int)S->path);
    double rtol = S->rtol == 0 ? 1e-12 : S->rtol;
    if (!(rtol >= 1e-15) || !(rtol < 1))
        return sky_fail(err, SKY_EINVAL, "rtol must be in [1e-15, 1) (got %g)", S->rtol);
    if (S->threads < 0) return sky_fail(err, SKY_EINVAL, "threads must be >= 0 (got %d)", S->threads);
    unsigned outs = S->outputs;
    if (outs & ~(unsigned)(SKY_MAP_ACC | SKY_MAP_ACC_WD | SKY_MAP_WZ | SKY_MAP_ACC_W | SKY_MAP_PHI | SKY_MAP_YC))
        return sky_fail(err, SKY_EINVAL, "unknown output bits 0x%x", outs);
    if (outs == 0) outs = SKY_MAP_COMFORT | (S->input.weighting != SKY_W_NONE ? SKY_MAP_ACC_W : 0u);
    const int gen = S->model && S->model->fill_at && !S->model->fill;
    sky_map_path spath = gen && S->path == SKY_MAP_AUTO ? SKY_MAP_GENERAL : S->path;
    int general = spath == SKY_MAP_GENERAL || spath == SKY_MAP_NAIVE;
    if (general && (outs & (SKY_MAP_PHI | SKY_MAP_YC)))
        return sky_fail(err, SKY_EINVAL, "phi and yc are outputs of the closed-form paths only");
    if (!general && S->model)
        return sky_fail(err, SKY_EINVAL, "a model is used by the general and naive paths only");
    if (S->model && !gen && (S->model->n == 0 || S->model->n > SKY_MAP_MAX_STATES || !S->model->fill))
        return sky_fail(err, SKY_EINVAL, "model must have 1..%d states and a fill function (got %zu)",
                        SKY_MAP_MAX_STATES, S->model->n);
    if (gen && (S->model->n == 0 || S->model->n > SKY_MAP_MAX_MODEL_STATES || S->model->ninputs == 0 ||
                S->model->ninputs > SKY_MAP_MAX_MODEL_INPUTS))
        return sky_fail(err, SKY_EINVAL, "a model-form map model must have 1..%d states and 1..%d inputs (got %zu, %zu)",
                        SKY_MAP_MAX_MODEL_STATES, SKY_MAP_MAX_MODEL_INPUTS, S->model->n, S->model->ninputs);
    if (gen && S->input.periodic != SKY_PERIODIC_NONE)
        return sky_fail(err, SKY_EINVAL, "the periodic line is the built-in cabin's (its beta0 = A/a): a model-form "
                        "map takes the spectrum part only");
    /* the grid's size */
    size_t total = S->nspeeds;
    for (size_t a = 0; a < S->naxes; a++) {
        if (total > ((size_t)1 << 62) / S->axes[a].count)
            return sky_fail(err, SKY_ERANGE, "the grid has more than 2^62 points");
        total *= S->axes[a].count;
    }
    sky_map_plan *P = sky_calloc(1, sizeof *P);
    if (!P) return sky_fail(err, SKY_ENOMEM, "out of memory for the plan");
    P->base = S->base;
    P->in = S->input;
    P->outputs = outs;
    P->threads = S->threads;
    P->integrate = S->input.periodic != SKY_PERIODIC_ONLY;
    P->nlo = nlo;
    P->nhi = nhi;
    P->total = total;
    P->ndim = 1 + S->naxes;
    P->shape[0] = S->nspeeds;
    P->param[0] = P_SPEED;
    P->cls[0] = 1;
    for (size_t a = 0; a < S->naxes; a++) {
        P->shape[a + 1] = S->axes[a].count;
        P->param[a + 1] = S->axes[a].param;
        P->cls[a + 1] = is_class_param(S->axes[a].param);
    }
    P->stride[P->ndim - 1] = 1;
    for (size_t d = P->ndim - 1; d > 0; d--) P->stride[d - 1] = P->stride[d] * (long long)P->shape[d];
    for (size_t d = 0; d < P->ndim; d++) {
        P->values[d] = sky_malloc(P->shape[d] * sizeof(double));
        if (!P->values[d]) { plan_free(P); return sky_fail(err, SKY_ENOMEM, "out of memory for the plan"); }
        for (size_t i = 0; i < P->shape[d]; i++)
            P->values[d][i] = d == 0 ? S->speeds[i] : sky_map_axis_value(&S->axes[d - 1], i);
    }
    /* path */
    sky_map_path path = spath;   /* a model-form map: GENERAL for AUTO */
    if (path == SKY_MAP_AUTO) {
        size_t cheap = 1;
        for (size_t d = 1; d < P->ndim; d++) if (!P->cls[d]) cheap *= P->shape[d];
        path = cheap > 1 ? SKY_MAP_STRUCTURED : SKY_MAP_DIRECT;
        /* the structured moments square ω0² and ω² as they are: near a
         * double's range ends the direct path's careful kernel takes over */
        if (path == SKY_MAP_STRUCTURED) {
            double w0lo, w0hi, vlo = INFINITY, vhi = 0;
            omega0_range(P, &w0lo, &w0hi);
            for (size_t i = 0; i < P->shape[0]; i++) {
                vlo = fmin(vlo, P->values[0][i]);
                vhi = fmax(vhi, P->values[0][i]);
            }
            double xlo = pow(2 * PI * vlo * nlo, 2), xhi = pow(2 * PI * vhi * nhi, 2);
            if (!(w0lo * w0lo > 1e-140 && w0hi * w0hi < 1e140 && (xlo == 0 || xlo > 1e-140) && xhi < 1e140))
                path = SKY_MAP_DIRECT;
        }
    }
    P->path = path;
    P->model = S->model ? *S->model : sky_map_model_cabin();
    P->builtin_model = !S->model || (S->model->fill == cabin_fill);
    P->gen = gen;
    /* channels */
    P->nch = 0;
    for (int c = 0; c < NCH; c++) if (outs & ch_mask[c]) P->ch[P->nch++] = c;
    P->has_phi = (outs & SKY_MAP_PHI) != 0;
    P->nr = P->nch - P->has_phi;
    if ((rc = build_grid(P, rtol, err)) || (rc = rms_fallback(P, err))) { plan_free(P); return rc; }
    P->in.spectrum = NULL;   /* the plan keeps no pointer to the caller's data */
    *out = P;
    return SKY_OK;
}

size_t sky_map_plan_size(const sky_map_plan *P) { return P ? P->total : 0; }

size_t sky_map_plan_shape(const sky_map_plan *P, size_t shape[1 + SKY_MAP_MAX_AXES])
{
    if (!P) return 0;
    for (size_t d = 0; d < P->ndim; d++) shape[d] = P->shape[d];
    return P->ndim;
}

sky_map_path sky_map_plan_path(const sky_map_plan *P) { return P ? P->path : SKY_MAP_AUTO; }
unsigned sky_map_plan_outputs(const sky_map_plan *P) { return P ? P->outputs : 0u; }

size_t sky_map_plan_nodes(const sky_map_plan *P, size_t s, double *n, double *weight, double *wd2, double *by2)
{
    if (!P || !P->integrate || s >= P->shape[0]) return 0;
    const speed_grid *g = &P->sg[s];
    if (n) memcpy(n, P->n + g->off, g->n * sizeof *n);
    if (weight)
        for (size_t k = 0; k < g->n; k++) weight[k] = P->wb[g->off + k] * P->gunscale;
    if (wd2) memcpy(wd2, P->wd2 + g->off, g->n * sizeof *wd2);
    if (by2) memcpy(by2, P->by2 + g->off, g->n * sizeof *by2);
    return g->n;
}

static void decode(const sky_map_plan *P, size_t f, size_t *c)
{
    for (size_t d = P->ndim; d-- > 0;) {
        c[d] = f % P->shape[d];
        f /= P->shape[d];
    }
}

static void params_of(const sky_map_plan *P, const size_t *c, sky_params *p)
{
    *p = P->base;
    p->speed = P->values[0][c[0]];
    for (size_t d = 1; d < P->ndim; d++)
        if (P->param[d] < SKY_MAP_MODEL_PARAM) *sky_param_field(p, P->param[d]) = P->values[d][c[d]];
}

int sky_map_plan_point(const sky_map_plan *P, size_t index, sky_params *p, size_t *coords, sky_error *err)
{
    if (!P || !p) return sky_fail(err, SKY_EINVAL, "no plan or output");
    if (index >= P->total)
        return sky_fail(err, SKY_ERANGE, "grid index %zu is past the end (%zu points)", index, P->total);
    size_t c[NDIM] = {0};   /* all set by decode; zeroed for gcc -O3's sake */
    decode(P, index, c);
    params_of(P, c, p);
    if (coords) memcpy(coords, c, P->ndim * sizeof *c);
    return SKY_OK;
}

/* ------------------------------------------------------------------ kernels */

/* Σ_k W_j[k] |N|²/den over the frequencies, for nr ratio channels and an
 * optional angle channel: lanes of LANES frequencies, partial sums per lane,
 * the lanes added pairwise at the end (a fixed order). */
INLINE void direct_body(const double *restrict om, const double *const *restrict W, size_t n, const coef *c,
                        double *sum, const int nr, const int nphi)
{
    double acc[NCH][LANES];
    for (int j = 0; j < NCH; j++)
        for (int l = 0; l < LANES; l++) acc[j][l] = 0;
    const double w0sq = c->w0sq, c1sq = c->c1sq, n0 = c->n0, n2 = c->n2, n1sq = c->n1sq, kbsq = c->kbsq;
    for (size_t k = 0; k < n; k += LANES) {
        double r[LANES], rp[LANES];
        for (int l = 0; l < LANES; l++) {
            double w = om[k + l], x = w * w;
            double t = n0 + n2 * x, u = w0sq - x;
            double inv = 1.0 / (u * u + c1sq * x);
            r[l] = (t * t + n1sq * x) * inv;
            rp[l] = nphi ? (kbsq * x + c1sq) * x * inv : 0.0;
        }
        for (int j = 0; j < nr; j++) {
            const double *restrict wj = W[j] + k;
            for (int l = 0; l < LANES; l++) acc[j][l] += wj[l] * r[l];
        }
        if (nphi) {
            const double *restrict wp = W[nr] + k;
            for (int l = 0; l < LANES; l++) acc[nr][l] += wp[l] * rp[l];
        }
    }
    for (int j = 0; j < nr + nphi; j++) {
        double *a = acc[j];
        sum[j] = ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
    }
}

HOT static void kernel_direct(const double *om, const double *const *W, size_t n, const coef *c, double *sum,
                              int nr, int nphi)
{
    switch (nr * 2 + nphi) {
    case 0: break;
    case 1: direct_body(om, W, n, c, sum, 0, 1); break;
    case 2: direct_body(om, W, n, c, sum, 1, 0); break;
    case 3: direct_body(om, W, n, c, sum, 1, 1); break;
    case 4: direct_body(om, W, n, c, sum, 2, 0); break;
    case 5: direct_body(om, W, n, c, sum, 2, 1); break;
    case 6: direct_body(om, W, n, c, sum, 3, 0); break;
    case 7: direct_body(om, W, n, c, sum, 3, 1); break;
    case 8: direct_body(om, W, n, c, sum, 4, 0); break;
    case 9: direct_body(om, W, n, c, sum, 4, 1); break;
    case 10: direct_body(om, W, n, c, sum, 5, 0); break;
    default: direct_body(om, W, n, c, sum, 5, 1); break;
    }
}

/* The b-structure moments of one class: for each ratio channel
 * P_j = Σ W_j (ω0² − r x)²/den and Q_j = Σ W_j x/den; for the angle
 * Σ W x²/den and Σ W x/den. */
INLINE void moments_body(const double *restrict om, const double *const *restrict W, size_t n, const coef *c,
                         double *Ps, double *Qs, const int nr, const int nphi)
{
    double P[NCH][LANES], Q[NCH][LANES];
    for (int j = 0; j < NCH; j++)
        for (int l = 0; l < LANES; l++) P[j][l] = Q[j][l] = 0;
    const double w0sq = c->w0sq, c1sq = c->c1sq, ratio = c->ratio;
    for (size_t k = 0; k < n; k += LANES) {
        double p[LANES], q[LANES], pp[LANES];
        for (int l = 0; l < LANES; l++) {
            double w = om[k + l], x = w * w;
            double u = w0sq - x, z = w0sq - ratio * x;
            double inv = 1.0 / (u * u + c1sq * x);
            p[l] = z * z * inv;
            q[l] = x * inv;
            pp[l] = x * q[l];
        }
        for (int j = 0; j < nr; j++) {
            const double *restrict wj = W[j] + k;
            for (int l = 0; l < LANES; l++) {
                P[j][l] += wj[l] * p[l];
                Q[j][l] += wj[l] * q[l];
            }
        }
        if (nphi) {
            const double *restrict wp = W[nr] + k;
            for (int l = 0; l < LANES; l++) {
                P[nr][l] += wp[l] * pp[l];
                Q[nr][l] += wp[l] * q[l];
            }
        }
    }
    for (int j = 0; j < nr + nphi; j++) {
        double *a = P[j], *b = Q[j];
        Ps[j] = ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
        Qs[j] = ((b[0] + b[4]) + (b[2] + b[6])) + ((b[1] + b[5]) + (b[3] + b[7]));
    }
}

HOT static void kernel_moments(const double *om, const double *const *W, size_t n, const coef *c, double *Ps,
                               double *Qs, int nr, int nphi)
{
    switch (nr * 2 + nphi) {
    case 0: break;
    case 1: moments_body(om, W, n, c, Ps, Qs, 0, 1); break;
    case 2: moments_body(om, W, n, c, Ps, Qs, 1, 0); break;
    case 3: moments_body(om, W, n, c, Ps, Qs, 1, 1); break;
    case 4: moments_body(om, W, n, c, Ps, Qs, 2, 0); break;
    case 5: moments_body(om, W, n, c, Ps, Qs, 2, 1); break;
    case 6: moments_body(om, W, n, c, Ps, Qs, 3, 0); break;
    case 7: moments_body(om, W, n, c, Ps, Qs, 3, 1); break;
    case 8: moments_body(om, W, n, c, Ps, Qs, 4, 0); break;
    case 9: moments_body(om, W, n, c, Ps, Qs, 4, 1); break;
    case 10: moments_body(om, W, n, c, Ps, Qs, 5, 0); break;
    default: moments_body(om, W, n, c, Ps, Qs, 5, 1); break;
    }
}

/* LU with partial pivoting of a small complex column-major n×n matrix, in
 * place; nonzero if singular. */
static int small_lu(size_t n, double complex *A, lapack_int *piv)
{
    for (size_t k = 0; k < n; k++) {
        size_t p = k;
        double best = cabs(A[k + k * n]);
        for (size_t i = k + 1; i < n; i++)
            if (cabs(A[i + k * n]) > best) { best = cabs(A[i + k * n]); p = i; }
        piv[k] = (lapack_int)p;
        if (best == 0) return 1;
        if (p != k)
            for (size_t j = 0; j < n; j++) {
                double complex t = A[k + j * n];
                A[k + j * n] = A[p + j * n];
                A[p + j * n] = t;
            }
        double complex inv = 1.0 / A[k + k * n];
        for (size_t i = k + 1; i < n; i++) A[i + k * n] *= inv;
        for (size_t j = k + 1; j < n; j++)
            for (size_t i = k + 1; i < n; i++) A[i + j * n] -= A[i + k * n] * A[k + j * n];
    }
    return 0;
}

static void small_solve(size_t n, const double complex *LU, const lapack_int *piv, double complex *b)
{
    /* every row interchange first: small_lu swapped whole rows, L's
     * columns included, so L is that of P·A (as LAPACK's getrs applies laswp
     * before the triangular solves; interleaving the swaps with the
     * elimination would pair a row of b with another row's multipliers) */
    for (size_t k = 0; k < n; k++) {
        size_t p = (size_t)piv[k];
        if (p != k) { double complex t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (size_t k = 0; k < n; k++)
        for (size_t i = k + 1; i < n; i++) b[i] -= LU[i + k * n] * b[k];
    for (size_t k = n; k-- > 0;) {
        b[k] /= LU[k + k * n];
        for (size_t i = 0; i < k; i++) b[i] -= LU[i + k * n] * b[k];
    }
}

/* ---- the model form (sky_map_model.fill_at): inputs at positions ---------- */


static void gen_free(gen_point *g)
{
    void *p[] = {g->A, g->B, g->C, g->D, g->x, g->k, g->gx, g->b, g->d, g->lr, g->li, g->rr, g->ri, g->e,
                 g->Ac, g->wr, g->wi, g->VR, g->work, g->V, g->Vf, g->cw, g->G, g->piv, (void *)g->pp, g->ghr, g->ghi, g->phs};
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++) sky_free(p[i]);
    memset(g, 0, sizeof *g);
}

static size_t at_least1(size_t c) { return c ? c : 1; }

static int gen_alloc(gen_point *g, size_t n, size_t ni, size_t npad, sky_error *err)
{
    memset(g, 0, sizeof *g);
    g->n = n;
    g->ni = ni;
    g->npad = npad;
    g->lwork = 8 * n + 64;
#define GA(f, cnt) (g->f = sky_malloc(at_least1(cnt) * sizeof *g->f))
    int ok = GA(A, n * n) && GA(B, n * ni) && GA(C, n) && GA(D, ni) && GA(x, ni) && GA(k, ni) && GA(gx, ni) &&
             GA(b, ni * 3 * n) && GA(d, ni * 3) && GA(lr, n) && GA(li, n) && GA(rr, ni * n) && GA(ri, ni * n) &&
             GA(e, ni * 6) && GA(Ac, n * n) && GA(wr, n) && GA(wi, n) && GA(VR, n * n) && GA(work, g->lwork) &&
             GA(V, n * n) && GA(Vf, n * n) && GA(cw, n) && GA(G, 3 * n) && GA(piv, n) && GA(pp, 2 * ni) && GA(ghr, n * LANES) &&
             GA(ghi, n * LANES) && GA(phs, ni * 2 * npad);
#undef GA
    if (!ok) {
        gen_free(g);
        return sky_fail(err, SKY_ENOMEM, "out of memory for a %zu-state model point", n);
    }
    return SKY_OK;
}

/* fill_at, then the inputs grouped by position. */
static int gen_fill(const sky_map_plan *P, double speed, const double *vals, gen_point *g, sky_error *err)
{
    size_t n = g->n, ni = g->ni;
    int rc = P->model.fill_at(speed, vals, g->A, g->B, g->C, g->D, g->x, g->k, P->model.ctx, err);
    if (rc) return rc;
    g->ng = 0;
    g->modal = 0;
    for (size_t i = 0; i < ni; i++) {
        if (!(g->x[i] >= 0) || !isfinite(g->x[i]) || g->k[i] < 0 || g->k[i] > 2)
            return sky_fail(err, SKY_EPARAM, "model input %zu: position %g m, order %d (a position >= 0 m, an order "
                            "0, 1 or 2)", i + 1, g->x[i], g->k[i]);
        size_t j = 0;
        while (j < g->ng && g->gx[j] != g->x[i]) j++;
        if (j == g->ng) {
            g->gx[g->ng++] = g->x[i];
            for (size_t q = 0; q < 3 * n; q++) g->b[j * 3 * n + q] = 0;
            for (int q = 0; q < 3; q++) g->d[j * 3 + q] = 0;
        }
        double *bj = g->b + j * 3 * n + (size_t)g->k[i] * n;
        for (size_t r = 0; r < n; r++) bj[r] += g->B[r + i * n];
        g->d[j * 3 + (size_t)g->k[i]] += g->D[i];
    }
    return SKY_OK;
}

/* The fixed-input model (sky_map_model.fill: [β, β', β''], one output) as
 * one group at x = 0 with the orders 0, 1, 2. */
static int gen_fill_fixed(const sky_map_plan *P, const sky_params *p, gen_point *g, sky_error *err)
{
    size_t n = g->n;
    int rc = P->model.fill(p, g->A, g->B, g->C, g->D, P->model.ctx, err);
    if (rc) return rc;
    g->ng = 1;
    g->modal = 0;
    g->gx[0] = 0;
    memcpy(g->b, g->B, 3 * n * sizeof *g->b);
    memcpy(g->d, g->D, 3 * sizeof *g->d);
    return SKY_OK;
}

/* dgeev of A and the modal form of every group:
 *     H_g(jω) = Σ_m ρ_mg/(jω − λ_m) + e0_g + e1_g jω + e2_g (jω)².
 * SKY_OK, −1 when the eigenvector matrix is too ill-conditioned (use the
 * solve), with `stable` SKY_EPARAM for an eigenvalue with Re λ >= 0 (the RMS
 * response is not finite), or a LAPACK error. */
static int gen_modal(gen_point *g, int stable, sky_error *err)
{
    size_t n = g->n;
    lapack_int ln = (lapack_int)n;
    memcpy(g->Ac, g->A, n * n * sizeof *g->Ac);
    lapack_int info = LAPACKE_dgeev_work(LAPACK_COL_MAJOR, 'N', 'V', ln, g->Ac, ln, g->wr, g->wi, NULL, 1, g->VR, ln,
                                         g->work, (lapack_int)g->lwork);
    if (info < 0) return sky_fail(err, SKY_ELAPACK, "dgeev: argument %d illegal", (int)-info);
    if (info > 0) return sky_fail(err, SKY_ENOCONV, "dgeev: QR iteration failed to converge");
    for (size_t j = 0; stable && j < n; j++)
        if (!(g->wr[j] < 0))
            return sky_fail(err, SKY_EPARAM, "the model is not asymptotically stable (eigenvalue %g%+gj 1/s): its RMS "
                            "response is not finite", g->wr[j], g->wi[j]);
    double complex *V = g->V;
    for (size_t j = 0; j < n; j++) {
        if (g->wi[j] == 0) {
            for (size_t i = 0; i < n; i++) V[i + j * n] = g->VR[i + j * n];
        } else if (j + 1 < n) {
            for (size_t i = 0; i < n; i++) {
                V[i + j * n] = g->VR[i + j * n] + I * g->VR[i + (j + 1) * n];
                V[i + (j + 1) * n] = g->VR[i + j * n] - I * g->VR[i + (j + 1) * n];
            }
            j++;
        }
    }
    double anorm = 0;
    for (size_t j = 0; j < n; j++) {
        double s = 0;
        for (size_t i = 0; i < n; i++) s += cabs(V[i + j * n]);
        anorm = fmax(anorm, s);
    }
    memcpy(g->Vf, V, n * n * sizeof *V);
    if (small_lu(n, g->Vf, g->piv)) return -1;
    double inorm = 0;
    for (size_t j = 0; j < n; j++) {
        for (size_t i = 0; i < n; i++) g->cw[i] = i == j;
        small_solve(n, g->Vf, g->piv, g->cw);
        double s = 0;
        for (size_t i = 0; i < n; i++) s += cabs(g->cw[i]);
        inorm = fmax(inorm, s);
    }
    if (!(1.0 / (anorm * inorm) >= RCOND_MIN)) return -1;
    /* c_m = C v_m */
    for (size_t m = 0; m < n; m++) {
        double complex c = 0;
        for (size_t i = 0; i < n; i++) c += g->C[i] * V[i + m * n];
        g->cw[m] = c;
        g->lr[m] = g->wr[m];
        g->li[m] = g->wi[m];
    }
    for (size_t q = 0; q < g->ng; q++) {
        for (int o = 0; o < 3; o++) {
            for (size_t i = 0; i < n; i++) g->G[i + (size_t)o * n] = g->b[q * 3 * n + (size_t)o * n + i];
            small_solve(n, g->Vf, g->piv, g->G + (size_t)o * n);
        }
        double complex e0 = g->d[q * 3], e1 = g->d[q * 3 + 1];
        for (size_t m = 0; m < n; m++) {
            double complex l = g->wr[m] + I * g->wi[m], c = g->cw[m];
            double complex g0 = g->G[m], g1 = g->G[m + n], g2 = g->G[m + 2 * n];
            double complex rho = c * (g0 + l * (g1 + l * g2));
            e0 += c * (g1 + l * g2);
            e1 += c * g2;
            g->rr[q * n + m] = creal(rho);
            g->ri[q * n + m] = cimag(rho);
        }
        double *e = g->e + q * 6;
        e[0] = creal(e0);
        e[1] = cimag(e0);
        e[2] = creal(e1);
        e[3] = cimag(e1);
        e[4] = g->d[q * 3 + 2];
        e[5] = 0;
    }
    g->modal = 1;
    return SKY_OK;
}

/* H at one node (n_k [cycles/m], ω [rad/s]) by a complex solve of
 * (jωI − A) y = Σ_g e^(−j2π n x_g) (b0 + jω b1 + (jω)² b2) (LAPACK zgesv,
 * partial pivoting); 0 when singular. */
static int gen_H_solve(gen_point *g, double nk, double om, double complex *H)
{
    size_t n = g->n;
    double complex s = I * om, s2 = -om * om, h = 0;
    for (size_t i = 0; i < n; i++) g->cw[i] = 0;
    for (size_t q = 0; q < g->ng; q++) {
        double complex ph = g->gx[q] == 0 ? 1.0 : cexp(-I * 2 * PI * nk * g->gx[q]);
        const double *b = g->b + q * 3 * n;
        for (size_t i = 0; i < n; i++) g->cw[i] += ph * (b[i] + s * b[i + n] + s2 * b[i + 2 * n]);
        h += ph * (g->d[q * 3] + s * g->d[q * 3 + 1] + s2 * g->d[q * 3 + 2]);
    }
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) g->Vf[i + j * n] = (i == j ? s : 0) - g->A[i + j * n];
    lapack_int ln = (lapack_int)n;
    if (LAPACKE_zgesv_work(LAPACK_COL_MAJOR, ln, 1, g->Vf, ln, g->piv, g->cw, ln) != 0) return 0;
    for (size_t i = 0; i < n; i++) h += g->C[i] * g->cw[i];
    *H = h;
    return 1;
}

/* H at one node from the modal form (the probes of the grid). */
static double complex gen_H_modal(const gen_point *g, double nk, double om)
{
    double complex h = 0, s = I * om;
    for (size_t q = 0; q < g->ng; q++) {
        const double *e = g->e + q * 6;
        double complex hq = (e[0] + I * e[1]) + s * (e[2] + I * e[3]) + s * s * (e[4] + I * e[5]);
        for (size_t m = 0; m < g->n; m++)
            hq += (g->rr[q * g->n + m] + I * g->ri[q * g->n + m]) / (s - (g->lr[m] + I * g->li[m]));
        h += (g->gx[q] == 0 ? 1.0 : cexp(-I * 2 * PI * nk * g->gx[q])) * hq;
    }
    return h;
}

/* Σ_k W_j[k] |H(jω_k)|² over the nodes [0, nf) (nf a multiple of LANES),
 * from the modal form: per lane of LANES frequencies the n reciprocals
 * 1/(jω − λ_m), each group's sum, its phase e^(−j2π n x_g) (from the plan's
 * table, or computed into the scratch when the position is not in it), the
 * lanes summed in a fixed order. */
HOT static void kernel_gen(const double *restrict om, const double *const *restrict W, size_t nf,
                           const double *const *phr, const double *const *phi, gen_point *g, double *sum, int nch)
{
    double acc[NCH][LANES];
    for (int j = 0; j < NCH; j++)
        for (int l = 0; l < LANES; l++) acc[j][l] = 0;
    const size_t nm = g->n, ng = g->ng;
    const double *restrict lrv = g->lr, *restrict liv = g->li;
    double *restrict zr = g->ghr, *restrict zi = g->ghi;   /* [nm][LANES] reciprocals (ng > 1) */
    for (size_t k = 0; k < nf; k += LANES) {
        double Hr[LANES], Hi[LANES], h2[LANES];
        if (ng > 1)
            for (size_t m = 0; m < nm; m++)
                for (int l = 0; l < LANES; l++) {
                    double a = -lrv[m], b = om[k + l] - liv[m], inv = 1.0 / (a * a + b * b);
                    zr[m * LANES + l] = a * inv;
                    zi[m * LANES + l] = -b * inv;   /* 1/(a + jb) = (a − jb)/(a² + b²) */
                }
        for (int l = 0; l < LANES; l++) Hr[l] = Hi[l] = 0;
        for (size_t q = 0; q < ng; q++) {
            const double *e = g->e + q * 6, *rrq = g->rr + q * nm, *riq = g->ri + q * nm;
            double hr[LANES], hi[LANES];
            for (int l = 0; l < LANES; l++) {
                double w = om[k + l], x = w * w;
                hr[l] = e[0] - w * e[3] - x * e[4];
                hi[l] = e[1] + w * e[2] - x * e[5];
            }
            if (ng == 1) {   /* one group: the reciprocals used as they come */
                for (size_t m = 0; m < nm; m++) {
                    const double rr = rrq[m], ri = riq[m], a = -lrv[m];
                    for (int l = 0; l < LANES; l++) {
                        double b = om[k + l] - liv[m], inv = 1.0 / (a * a + b * b);
                        double ar = a * inv, ai = -b * inv;
                        hr[l] += rr * ar - ri * ai;
                        hi[l] += rr * ai + ri * ar;
                    }
                }
            } else {
                for (size_t m = 0; m < nm; m++) {
                    const double rr = rrq[m], ri = riq[m];
                    const double *ar = zr + m * LANES, *ai = zi + m * LANES;
                    for (int l = 0; l < LANES; l++) {
                        hr[l] += rr * ar[l] - ri * ai[l];
                        hi[l] += rr * ai[l] + ri * ar[l];
                    }
                }
            }
            if (!phr[q]) {
                for (int l = 0; l < LANES; l++) { Hr[l] += hr[l]; Hi[l] += hi[l]; }
            } else {
                const double *pr = phr[q] + k, *pi = phi[q] + k;
                for (int l = 0; l < LANES; l++) {
                    Hr[l] += pr[l] * hr[l] - pi[l] * hi[l];
                    Hi[l] += pr[l] * hi[l] + pi[l] * hr[l];
                }
            }
        }
        for (int l = 0; l < LANES; l++) h2[l] = Hr[l] * Hr[l] + Hi[l] * Hi[l];
        for (int j = 0; j < nch; j++) {
            const double *restrict wj = W[j] + k;
            for (int l = 0; l < LANES; l++) acc[j][l] += wj[l] * h2[l];
        }
    }
    for (int j = 0; j < nch; j++) {
        double *a = acc[j];
        sum[j] = ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
    }
}

/* ------------------------------------------------------------------ execute */

/* var[channel] → result fields */
static void finish(const sky_map_plan *P, const double *var, int inf, double amp, sky_map_result *r)
{
    r->acc = r->acc_wd = r->wz = r->acc_w = r->phi = r->yc = NAN;
    for (int j = 0; j < P->nch; j++) {
        double v = inf ? INFINITY : var[j];
        switch (P->ch[j]) {
        case CH_ACC: r->acc = sqrt(v); break;
        case CH_WD: r->acc_wd = sqrt(v); break;
        case CH_WZ: r->wz = sky_wz(v); break;
        case CH_W: r->acc_w = sqrt(v); break;
        case CH_YC: r->yc = sqrt(v); break;
        default: r->phi = sqrt(v); break;
        }
    }
    r->periodic = amp;
}

/* The periodic line, as sky_rms_eval adds it, into var[]; returns its amplitude. */
static double line_closed(const sky_map_plan *P, const sky_params *p, double *var)
{
    sky_derived d;
    sky_response r[3];
    if (sky_derive(p, &d, NULL)) return NAN;
    const sky_output outs[3] = {SKY_OUT_ACC, SKY_OUT_PHI, SKY_OUT_YC};
    for (int c = 0; c < 3; c++) sky_response_init(&r[c], &d, SKY_IN_BETA, outs[c], NULL);
    double geo = sky_geo_filter2(1.0 / p->wavelength, P->in.axle_spacing, P->in.bogie_spacing);
    double g = geo * d.beta0 * d.beta0 / 2.0, om = 2 * PI * d.f_exc, h2[3];
    for (int c = 0; c < 3; c++) {
        double complex h = sky_response_eval(&r[c], om);
        h2[c] = (creal(h) * creal(h) + cimag(h) * cimag(h)) * g;
    }
    double by = sky_sperling_B(d.f_exc, 1);
    for (int j = 0; j < P->nch; j++) {
        switch (P->ch[j]) {
        case CH_ACC: var[j] += h2[0]; break;
        case CH_WD: var[j] += h2[0] * sky_weighting_mag2(SKY_W_D, d.f_exc); break;
        case CH_WZ: var[j] += h2[0] * by * by; break;
        case CH_W: var[j] += P->in.weighting == SKY_W_NONE ? h2[0] : h2[0] * sky_weighting_mag2(P->in.weighting, d.f_exc); break;
        case CH_YC: var[j] += h2[2]; break;
        default: var[j] += h2[1]; break;
        }
    }
    double complex ha = sky_response_eval(&r[0], om);
    return cabs(ha) * sqrt(geo) * d.beta0;
}

static double line_general(const sky_map_plan *P, const sky_params *p, gen_point *g, double *var)
{
    double f = p->speed / p->wavelength, om = 2 * PI * f, beta0 = p->amplitude / p->a;
    double geo = sky_geo_filter2(1.0 / p->wavelength, P->in.axle_spacing, P->in.bogie_spacing);
    double complex h;
    if (!gen_H_solve(g, 0, om, &h)) h = INFINITY;
    double h2 = (creal(h) * creal(h) + cimag(h) * cimag(h)) * geo * beta0 * beta0 / 2.0;
    double by = sky_sperling_B(f, 1);
    for (int j = 0; j < P->nch; j++) {
        switch (P->ch[j]) {
        case CH_ACC: var[j] += h2; break;
        case CH_WD: var[j] += h2 * sky_weighting_mag2(SKY_W_D, f); break;
        case CH_WZ: var[j] += h2 * by * by; break;
        default: var[j] += P->in.weighting == SKY_W_NONE ? h2 : h2 * sky_weighting_mag2(P->in.weighting, f); break;
        }
    }
    return cabs(h) * sqrt(geo) * beta0;
}

static void channel_ptrs(const sky_map_plan *P, size_t s, const double **om, const double *W[NCH], size_t *n)
{
    const speed_grid *g = &P->sg[s];
    *om = P->om + g->off;
    for (int j = 0; j < P->nch; j++) W[j] = P->W[j] + g->off;
    *n = g->npad;
}

/* The direct kernel for a point whose ω0² or ω² lies near a double's range
 * ends (ω0² = 3e304 at g = 1.8e308, ω² below 1e-300 at a speed of 1e-300
 * m/s), where the plain form's squares overflow or underflow to nan: each
 * node's ratio with numerator and denominator over s = max(ω0², ω²), the
 * same value exactly in real arithmetic.  Slower; only for such points. */
static void careful_direct(const double *om, const double *const *W, size_t n, const coef *c, double *sum, int nr,
                           int nphi)
{
    for (int j = 0; j < nr + nphi; j++) sum[j] = 0;
    for (size_t k = 0; k < n; k++) {
        double x = om[k] * om[k], sc = fmax(c->w0sq, x);
        if (!(sc > 0)) sc = 1;
        /* c1²/s and n1²/s as (c1/√s)², (n1/√s)²: c1² itself may overflow
         * (D = 2.5 at g = 1e308, soak seed 2) */
        double rs = sqrt(sc), c1s = c->c1 / rs, n1s = c->n1 / rs;
        double xs = x / sc, ts = c->n0 / sc + c->n2 * xs, us = c->w0sq / sc - xs;
        /* and over c1s² too when that overflows (D = 1e300, soak seed 1,
         * case 15011): a ratio, so the same value */
        double q = c1s > 1e150 ? 1.0 / c1s : 1.0;
        double tq = ts * q, uq = us * q, cq = c1s * q, nq = n1s * q;
        double dens = uq * uq + (cq * cq) * xs;
        double r = (tq * tq + (nq * nq) * xs) / dens;
        for (int j = 0; j < nr; j++) sum[j] += W[j][k] * r;
        if (nphi) sum[nr] += W[nr][k] * ((c->kbsq * q) * q * xs + cq * cq) * xs / dens;
    }
}

/* Does the plain direct kernel hold at this point: ω0² and the grid's ω² at
 * both ends well inside a double's range for their squares? */
static int plain_range(const coef *c, const double *om, size_t n)
{
    double lo = 1e-140, hi = 1e140, x0 = om[0] * om[0], x1 = om[n - 1] * om[n - 1];
    return c->w0sq > lo && c->w0sq < hi && c->c1sq < hi && c->n1sq < hi && (x0 == 0 || (x0 > lo && x0 < hi)) &&
           x1 < hi && (x1 == 0 || x1 > lo);
}

/* The spectrum part of a point's variances on the direct path (0 without
 * integration). */
static void direct_integral(const sky_map_plan *P, size_t ispeed, const sky_params *p, const coef *k, double *var)
{
    if (!P->integrate) return;
    const double *om, *W[NCH];
    size_t n;
    channel_ptrs(P, ispeed, &om, W, &n);
    if (n == 0 || plain_range(k, om, n)) kernel_direct(om, W, n, k, var, P->nr, P->has_phi);
    else careful_direct(om, W, n, k, var, P->nr, P->has_phi);
    double s = P->gunscale / (4 * p->a * p->a);
    for (int j = 0; j < P->nch; j++) var[j] *= s;
}

static void point_direct(const sky_map_plan *P, size_t f, sky_map_result *res)
{
    size_t c[NDIM] = {0};   /* all set by decode; zeroed for gcc -O3's sake */
    decode(P, f, c);
    sky_params p;
    params_of(P, c, &p);
    coef k;
    point_coef(&p, &k);
    double var[NCH] = {0}, amp = NAN;
    int inf = diverges(P, &p, k.omega0);
    if (!inf) direct_integral(P, c[0], &p, &k, var);
    if (P->in.periodic != SKY_PERIODIC_NONE) {
        double tmp[NCH] = {0};
        amp = line_closed(P, &p, tmp);
        for (int j = 0; j < P->nch; j++) var[j] += tmp[j];
    }
    finish(P, var, inf, amp, res);
}

static int gen_sum(const sky_map_plan *P, size_t s, gen_point *g, int rc_modal, double *var, sky_error *err);

/* A point of the fixed-input model (sky_map_model.fill) into res, with the
 * thread's workspace g. */
static int point_general(const sky_map_plan *P, size_t f, gen_point *g, sky_map_result *res, sky_error *err)
{
    size_t c[NDIM];
    decode(P, f, c);
    sky_params p;
    params_of(P, c, &p);
    int rc = gen_fill_fixed(P, &p, g, err);
    if (rc) return rc;
    double var[NCH] = {0}, amp = NAN;
    coef k;
    class_coef(&p, &k);
    int inf = P->builtin_model && diverges(P, &p, k.omega0);
    if (!inf && P->integrate) {
        int m = P->path == SKY_MAP_NAIVE ? -1 : gen_modal(g, 0, err);
        if (m > 0) return m;
        if ((rc = gen_sum(P, c[0], g, m, var, err))) return rc;
        double s = 1 / (4 * p.a * p.a);
        for (int j = 0; j < P->nch; j++) var[j] *= s;
    }
    if (P->in.periodic != SKY_PERIODIC_NONE) {
        double tmp[NCH] = {0};
        amp = line_general(P, &p, g, tmp);
        for (int j = 0; j < P->nch; j++) var[j] += tmp[j];
    }
    finish(P, var, inf, amp, res);
    return SKY_OK;
}

/* The spectrum part of one point of a model-form map at speed index s into
 * var[], from the point's filled (and, rc_modal == SKY_OK, diagonalised)
 * model: the modal kernel, or where the eigenvectors are ill-conditioned
 * (and on the naive path) a complex solve at every node. */
static int gen_sum(const sky_map_plan *P, size_t s, gen_point *g, int rc_modal, double *var, sky_error *err)
{
    for (int j = 0; j < NCH; j++) var[j] = 0;
    const speed_grid *sg = &P->sg[s];
    if (!P->integrate || !sg->n) return SKY_OK;
    const double *om, *W[NCH];
    size_t nf;
    channel_ptrs(P, s, &om, W, &nf);
    const double *nk = P->n + sg->off;
    if (rc_modal == SKY_OK && P->path != SKY_MAP_NAIVE) {
        const double **phr = g->pp, **phi = g->pp + g->ni;
        for (size_t q = 0; q < g->ng; q++) {
            phr[q] = phi[q] = NULL;
            if (g->gx[q] == 0) continue;
            size_t j = 0;
            while (j < P->nph && P->phx[j] != g->gx[q]) j++;
            if (j < P->nph) {
                phr[q] = P->ph + 2 * j * P->nodes + sg->off;
                phi[q] = P->ph + (2 * j + 1) * P->nodes + sg->off;
            } else {   /* a position not in the table */
                double *pr = g->phs + q * 2 * g->npad, *pi = pr + g->npad;
                for (size_t k = 0; k < nf; k++) {
                    double t = 2 * PI * nk[k] * g->gx[q];
                    pr[k] = cos(t);
                    pi[k] = -sin(t);
                }
                phr[q] = pr;
                phi[q] = pi;
            }
        }
        kernel_gen(om, W, nf, phr, phi, g, var, P->nch);
    } else {
        for (size_t k = 0; k < sg->n; k++) {
            double complex h;
            if (!gen_H_solve(g, nk[k], om[k], &h))
                return sky_fail(err, SKY_ESINGULAR, "jωI − A is singular at a quadrature node");
            double h2 = creal(h) * creal(h) + cimag(h) * cimag(h);
            for (int j = 0; j < P->nch; j++) var[j] += W[j][k] * h2;
        }
    }
    for (int j = 0; j < P->nch; j++) var[j] *= P->gunscale;
    return SKY_OK;
}

/* Every grid point of the block [first, first + count) at axis point a (the
 * flat index s·pps + a at speed index s): fill_at and dgeev (its stability
 * checked) once when the model is not speed_dependent, else per speed.  On
 * failure *fidx is the lowest failing flat index. */
static int combo_gen(const sky_map_plan *P, size_t a, size_t first, size_t count, gen_point *gw, sky_map_result *out,
                     size_t *fidx, sky_error *err)
{
    size_t pps = P->total / P->shape[0], last = first + count - 1;
    size_t s0 = first <= a ? 0 : (first - a + pps - 1) / pps, s1 = (last - a) / pps;
    if (last < a || s0 > s1) return SKY_OK;
    size_t c[NDIM] = {0};
    decode(P, a, c);
    double vals[SKY_MAP_MAX_AXES] = {0};
    for (size_t d = 1; d < P->ndim; d++) vals[d - 1] = P->values[d][c[d]];
    gen_point *g = gw;
    int rc = SKY_OK, m = SKY_OK;
    for (size_t s = s0; s <= s1 && !rc; s++) {
        *fidx = s * pps + a;
        if (s == s0 || P->model.speed_dependent) {
            if ((rc = gen_fill(P, P->values[0][s], vals, g, err))) break;
            m = gen_modal(g, 1, err);
            if (m > 0) { rc = m; break; }
        }
        double var[NCH];
        if ((rc = gen_sum(P, s, g, m, var, err))) break;
        finish(P, var, 0, NAN, &out[s * pps + a - first]);
    }
    return rc;
}

/* ---- the b-structure: classes of points sharing the denominator */

typedef struct walk {
    const sky_map_plan *P;
    size_t kd[NDIM], nk;         /* cheap dimensions, slowest first */
    long long maxrest[NDIM];     /* Σ over later cheap dims of (N−1)·stride */
    long long first, last;       /* the block, inclusive */
    sky_map_result *out;
} walk;

typedef struct class_state {
    size_t c[NDIM];
    sky_params p;
    coef k;
    int have, inf;
    double Ps[NCH], Qs[NCH];
} class_state;

static void structured_point(const walk *w, class_state *cs, long long f)
{
    const sky_map_plan *P = w->P;
    if (!cs->have) {
        cs->have = 1;
        class_coef(&cs->p, &cs->k);
        cs->inf = diverges(P, &cs->p, cs->k.omega0);
        if (!cs->inf && P->integrate) {
            const double *om, *W[NCH];
            size_t n;
            channel_ptrs(P, cs->c[0], &om, W, &n);
            kernel_moments(om, W, n, &cs->k, cs->Ps, cs->Qs, P->nr, P->has_phi);
        }
    }
    sky_params p = cs->p;
    for (size_t i = 0; i < w->nk; i++) {
        size_t d = w->kd[i];
        *sky_param_field(&p, P->param[d]) = P->values[d][cs->c[d]];
    }
    double var[NCH] = {0}, amp = NAN;
    if (!cs->inf && P->integrate) {
        double s = P->gunscale / (4 * p.a * p.a), b = p.b, bl = b + p.lc;
        double fb = b * b, fq = cs->k.c1sq * bl * bl;
        for (int j = 0; j < P->nr; j++) var[j] = s * (fb * cs->Ps[j] + fq * cs->Qs[j]);
        if (P->has_phi) {
            double kb = cs->k.kappa * b;
            var[P->nr] = s * (kb * kb * cs->Ps[P->nr] + cs->k.c1sq * cs->Qs[P->nr]);
        }
    }
    if (P->in.periodic != SKY_PERIODIC_NONE) {
        double tmp[NCH] = {0};
        amp = line_closed(P, &p, tmp);
        for (int j = 0; j < P->nch; j++) var[j] += tmp[j];
    }
    finish(P, var, cs->inf, amp, &w->out[f - w->first]);
}

/* every point of the class with cheap offsets in [lo, hi] (relative to fbase) */
static void walk_level(const walk *w, class_state *cs, size_t lev, long long fb, long long lo, long long hi)
{
    if (lev == w->nk) {
        if (lo <= 0 && hi >= 0) structured_point(w, cs, fb);
        return;
    }
    size_t d = w->kd[lev];
    long long S = w->P->stride[d], N = (long long)w->P->shape[d], M = w->maxrest[lev];
    long long k0 = lo - M <= 0 ? 0 : (lo - M + S - 1) / S;
    long long k1 = hi < 0 ? -1 : hi / S;
    if (k1 > N - 1) k1 = N - 1;
    for (long long k = k0; k <= k1; k++) {
        cs->c[d] = (size_t)k;
        walk_level(w, cs, lev + 1, fb + k * S, lo - k * S, hi - k * S);
    }
}

/* fbase of class index cl (row-major over the class dimensions) */
static long long class_base(const sky_map_plan *P, const size_t *cd, size_t ncd, size_t cl, size_t *c)
{
    long long f = 0;
    for (size_t i = ncd; i-- > 0;) {
        size_t d = cd[i];
        c[d] = cl % P->shape[d];
        cl /= P->shape[d];
        f += (long long)c[d] * P->stride[d];
    }
    return f;
}

static int nthreads(const sky_map_plan *P)
{
#ifdef _OPENMP
    return P->threads > 0 ? P->threads : omp_get_max_threads();
#else
    (void)P;
    return 1;
#endif
}

static void execute_structured(const sky_map_plan *P, size_t first, size_t count, sky_map_result *out)
{
    walk w;
    memset(&w, 0, sizeof w);
    w.P = P;
    w.first = (long long)first;
    w.last = (long long)(first + count - 1);
    w.out = out;
    size_t cd[NDIM], ncd = 0, nclass = 1;
    for (size_t d = 0; d < P->ndim; d++) {
        if (P->cls[d]) { cd[ncd++] = d; nclass *= P->shape[d]; }
        else w.kd[w.nk++] = d;
    }
    long long span = 0;
    for (size_t i = w.nk; i-- > 0;) {
        w.maxrest[i] = span;
        span += (long long)(P->shape[w.kd[i]] - 1) * P->stride[w.kd[i]];
    }
    /* classes whose fbase lies in [first − span, last]: a run of class indices */
    size_t c[NDIM];
    long long tlo = w.first - span < 0 ? 0 : w.first - span;
    decode(P, (size_t)tlo, c);
    size_t cl_lo = 0;
    for (size_t i = 0; i < ncd; i++) cl_lo = cl_lo * P->shape[cd[i]] + c[cd[i]];
    size_t lo = cl_lo, hi = nclass;      /* first class with fbase > last */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (class_base(P, cd, ncd, mid, c) > w.last) hi = mid;
        else lo = mid + 1;
    }
    size_t cl_hi = lo;
    int nt = nthreads(P);
    OMP(omp parallel for num_threads(nt) schedule(dynamic, 1))
    for (size_t cl = cl_lo; cl < cl_hi; cl++) {
        class_state cs;
        memset(&cs, 0, sizeof cs);
        long long fb = class_base(P, cd, ncd, cl, cs.c);
        params_of(P, cs.c, &cs.p);   /* the cheap dims are set per point */
        walk_level(&w, &cs, 0, fb, w.first - fb, w.last - fb);
    }
}

/* The only inf a map point may hold is an undamped resonance's (D = 0: of
 * the spectrum part, or of the periodic line), as sky_rms_eval gives it; any
 * other is a variance beyond a double, refused as sky_rms_eval refuses it. */
static int check_block(const sky_map_plan *P, size_t first, size_t count, const sky_map_result *out, sky_error *err)
{
    for (size_t i = 0; i < count; i++) {
        const sky_map_result *r = &out[i];
        const double v[6] = {r->acc, r->acc_wd, r->wz, r->acc_w, r->phi, r->yc};
        static const unsigned bit[6] = {SKY_MAP_ACC, SKY_MAP_ACC_WD, SKY_MAP_WZ, SKY_MAP_ACC_W, SKY_MAP_PHI, SKY_MAP_YC};
        int inf = 0, nan = 0;
        for (int j = 0; j < 6; j++) {
            inf |= isinf(v[j]) != 0;
            nan |= (P->outputs & bit[j]) && isnan(v[j]);
        }
        /* NaN: 0 × ∞ on the way (a PSD that underflowed to 0 against a
         * response that overflowed, soak seed 1, case 1769), where
         * sky_rms_eval finds its integrand not finite and refuses */
        for (int j = 0; j < 6; j++)
            if ((P->outputs & bit[j]) && j != 2 && v[j] > 0 && v[j] < SKY_RMS_TINY)
                return sky_fail(err, SKY_ERANGE,
                                "grid point %zu: %s = %.3g %s is below %.3g, where its variance nears the end of "
                                "double precision and loses digits: the parameters are beyond what is computed "
                                "accurately", first + i, sky_map_output_name(bit[j]), v[j],
                                sky_map_output_unit(bit[j]), SKY_RMS_TINY);
        if (nan)
            return sky_fail(err, SKY_ERANGE,
                            "grid point %zu: the RMS response is not a number: the response or the spectrum leaves "
                            "the range of a double; narrow the band, or scale the data or the parameters", first + i);
        if (!inf) continue;
        size_t c[NDIM] = {0};   /* all set by decode; zeroed for gcc -O3's sake */
        decode(P, first + i, c);
        sky_params p;
        params_of(P, c, &p);
        coef k;
        class_coef(&p, &k);
        /* undamped with the periodic line: its inf is meant only when the
         * line itself is one (at its resonance); else the inf is the
         * integral's, which rms refuses too (soak seed 1, case 19523) */
        int line_inf = 0;
        if (p.damping == 0 && P->in.periodic != SKY_PERIODIC_NONE && P->builtin_model) {
            double tmp[NCH] = {0}, iv[NCH] = {0};
            (void)line_closed(P, &p, tmp);
            for (int j = 0; j < P->nch; j++) line_inf |= isinf(tmp[j]) != 0;
            if (line_inf && !diverges(P, &p, k.omega0) && !P->sg[c[0]].fb) {
                coef pk;   /* the spectrum part alone, as rms integrates it first */
                point_coef(&p, &pk);
                direct_integral(P, c[0], &p, &pk, iv);
                for (int j = 0; j < P->nch; j++) line_inf &= isfinite(iv[j]) != 0;
            }
        }
        if (p.damping > 0 ||
            (P->builtin_model && !diverges(P, &p, k.omega0) && (P->in.periodic == SKY_PERIODIC_NONE || !line_inf)))
            return sky_fail(err, SKY_ERANGE,
                            "grid point %zu: the RMS response's variance leaves the range of a double (the RMS "
                            "would exceed 1.3e154 in its unit): the excitation or the parameters are too large "
                            "for it", first + i);
    }
    return SKY_OK;
}

int sky_map_execute(const sky_map_plan *P, size_t first, size_t count, sky_map_result *out, sky_error *err)
{
    if (!P || (!out && count)) return sky_fail(err, SKY_EINVAL, "no plan or output block");
    if (first > P->total || count > P->total - first)
        return sky_fail(err, SKY_ERANGE, "block %zu..%zu reaches past the grid's %zu points", first,
                        first + count, P->total);
    if (count == 0) return SKY_OK;
    int nt = nthreads(P);
    if (P->path == SKY_MAP_STRUCTURED) {
        execute_structured(P, first, count, out);
        apply_fallback(P, first, count, out);
        return check_block(P, first, count, out, err);
    }
    if (P->path == SKY_MAP_DIRECT) {
        OMP(omp parallel for num_threads(nt) schedule(dynamic, 16))
        for (size_t i = 0; i < count; i++) point_direct(P, first + i, &out[i]);
        apply_fallback(P, first, count, out);
        return check_block(P, first, count, out, err);
    }
    int frc = SKY_OK;
    size_t fidx = SIZE_MAX;
    sky_error ferr;
    sky_error_clear(&ferr);
    /* the state-space paths: a workspace per thread; the model form by axis
     * point (the axis points the block touches, a0 .. a0 + na − 1 mod pps),
     * the fixed-input model by grid point */
    size_t pps = P->total / P->shape[0], a0 = count >= pps ? 0 : first % pps, na = count >= pps ? pps : count;
    size_t nwork = P->gen ? na : count;
    OMP(omp parallel num_threads(nt))
    {
        gen_point g;
        sky_error e;
        sky_error_clear(&e);
        int arc = gen_alloc(&g, P->model.n, gen_ninputs(P), P->npad_max, &e);
        OMP(omp for schedule(dynamic, P->gen ? 1 : 4))
        for (size_t i = 0; i < nwork; i++) {
            size_t fi = P->gen ? first + (a0 + i) % pps : first + i;   /* for an allocation failure */
            int rc = arc;
            if (!rc && P->gen) rc = combo_gen(P, (a0 + i) % pps, first, count, &g, out, &fi, &e);
            else if (!rc) rc = point_general(P, first + i, &g, &out[i], &e);
            if (rc) {
                OMP(omp critical(sky_map_fail))
                if (fi < fidx) {
                    fidx = fi;
                    frc = rc;
                    ferr = e;
                }
            }
        }
        gen_free(&g);
    }
    if (frc) return sky_fail(err, frc, "grid point %zu: %s", fidx, ferr.msg);
    apply_fallback(P, first, count, out);
    return check_block(P, first, count, out, err);
}

int sky_map_eval(const sky_map_spec *spec, sky_map_result *out, size_t capacity, size_t *npoints, sky_error *err)
{
    sky_map_plan *P;
    int rc = sky_map_plan_create(spec, &P, err);
    if (rc) return rc;
    size_t n = sky_map_plan_size(P);
    if (npoints) *npoints = n;
    if (capacity < n) {
        sky_map_plan_destroy(P);
        return sky_fail(err, SKY_ERANGE, "the grid has %zu points, the output only room for %zu", n, capacity);
    }
    rc = sky_map_execute(P, 0, n, out, err);
    sky_map_plan_destroy(P);
    return rc;
}

/* ------------------------------------------------------------------ outputs by name, best point */

static const struct {
    unsigned bit;
    const char *name, *brief, *unit;
} out_names[] = {
    {SKY_MAP_ACC, "rms_acc", "acc", "m/s^2"},      {SKY_MAP_ACC_WD, "rms_acc_wd", "acc_wd", "m/s^2"},
    {SKY_MAP_WZ, "wz", "wz", "-"},                  {SKY_MAP_ACC_W, "rms_acc_w", "acc_w", "m/s^2"},
    {SKY_MAP_PHI, "rms_phi", "phi", "rad"},         {SKY_MAP_YC, "rms_y", "y", "m"},
};
enum { NOUT = sizeof out_names / sizeof out_names[0] };

static int out_slot(unsigned bit)
{
    for (int i = 0; i < NOUT; i++)
        if (out_names[i].bit == bit) return i;
    return -1;
}

const char *sky_map_output_name(unsigned output)
{
    int i = out_slot(output);
    return i < 0 ? NULL : out_names[i].name;
}

const char *sky_map_output_unit(unsigned output)
{
    int i = out_slot(output);
    return i < 0 ? NULL : out_names[i].unit;
}

unsigned sky_map_output_parse(const char *name)
{
    for (int i = 0; name && i < NOUT; i++)
        if (strcmp(name, out_names[i].name) == 0 || strcmp(name, out_names[i].brief) == 0) return out_names[i].bit;
    return 0;
}

double sky_map_result_value(const sky_map_result *r, unsigned output)
{
    if (!r) return NAN;
    switch (output) {
    case SKY_MAP_ACC: return r->acc;
    case SKY_MAP_ACC_WD: return r->acc_wd;
    case SKY_MAP_WZ: return r->wz;
    case SKY_MAP_ACC_W: return r->acc_w;
    case SKY_MAP_PHI: return r->phi;
    case SKY_MAP_YC: return r->yc;
    default: return NAN;
    }
}

void sky_map_best_init(const sky_map_plan *P, sky_map_best *best)
{
    if (!P || !best) return;
    for (size_t s = 0; s < P->shape[0]; s++) {
        best[s].index = SIZE_MAX;
        best[s].figure = NAN;
        best[s].edge = 0;
        sky_map_result *r = &best[s].result;
        r->acc = r->acc_wd = r->wz = r->acc_w = r->phi = r->yc = r->periodic = NAN;
    }
}

int sky_map_best_update(const sky_map_plan *P, unsigned figure, const sky_map_limit *limits, size_t nlimits,
                        size_t first, size_t count, const sky_map_result *res, sky_map_best *best, sky_error *err)
{
    if (!P || !best || (count && !res) || (nlimits && !limits))
        return sky_fail(err, SKY_EINVAL, "no plan, results, limits or best");
    if (out_slot(figure) < 0 || !(P->outputs & figure))
        return sky_fail(err, SKY_EINVAL, "the figure 0x%x is not one output the plan computes", figure);
    for (size_t l = 0; l < nlimits; l++) {
        if (out_slot(limits[l].output) < 0 || !(P->outputs & limits[l].output))
            return sky_fail(err, SKY_EINVAL, "limit %zu: 0x%x is not one output the plan computes", l,
                            limits[l].output);
        if (isnan(limits[l].max)) return sky_fail(err, SKY_EINVAL, "limit %zu (%s): the maximum is NaN", l,
                                                  sky_map_output_name(limits[l].output));
    }
    if (first > P->total || count > P->total - first)
        return sky_fail(err, SKY_ERANGE, "points %zu..%zu are past the end (%zu points)", first, first + count,
                        P->total);
    size_t per_speed = P->total / P->shape[0];
    for (size_t k = 0; k < count; k++) {
        double v = sky_map_result_value(&res[k], figure);
        if (!isfinite(v)) continue;
        int ok = 1;
        for (size_t l = 0; ok && l < nlimits; l++) ok = sky_map_result_value(&res[k], limits[l].output) <= limits[l].max;
        if (!ok) continue;
        size_t idx = first + k;
        sky_map_best *b = &best[idx / per_speed];
        if (b->index != SIZE_MAX && !(v < b->figure || (v == b->figure && idx < b->index))) continue;
        b->index = idx;
        b->figure = v;
        b->result = res[k];
        size_t c[NDIM];
        decode(P, idx, c);
        b->edge = 0;
        for (size_t d = 1; d < P->ndim; d++)
            if (P->shape[d] > 1 && (c[d] == 0 || c[d] == P->shape[d] - 1)) b->edge |= 1u << (d - 1);
    }
    return SKY_OK;
}

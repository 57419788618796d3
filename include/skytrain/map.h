/* skytrain — comfort maps: the RMS ride figures of sky_rms_eval over a grid
 * of speeds × up to SKY_MAP_MAX_AXES varied model parameters, planned once
 * and executed block by block on several cores.
 *
 * Every grid point is the quantity sky_rms_eval computes for the same
 * sky_params and sky_track_input (acc, acc_wd, wz, and on request acc_w,
 * phi, yc), to the plan's quadrature tolerance (default 1e-12 relative;
 * tests/test_map.c checks 1e-9 against sky_rms_eval itself).
 *
 * The grid.  Dimension 0 is the speed list, dimensions 1..naxes the axes in
 * the order given; the flat index runs in C (row-major) order, speed slowest
 * and the last axis fastest:
 *     index = ((i_speed · N_1 + i_1) · N_2 + i_2) · … + i_naxes
 * so a block of consecutive indices is a slab of a [nspeeds][N_1]…[N_naxes]
 * array (the shape of a C-order .npy file).  Axis values are
 * sky_linspace(from, to, count): from + i·(to − from)/(count − 1), the last
 * exactly `to`; count 1 gives `from` alone (as numpy.linspace).
 *
 * The plan (sky_map_plan_create) checks every grid point before any work:
 * every axis value and speed against sky_params_validate's rules (the error
 * names the axis, the parameter, the value and its index), the derived
 * quantities at the grid's corners, and the track input as sky_rms_eval does.
 * Then it fixes, per speed, a composite Gauss–Legendre grid in n [cycles/m]
 * over the band (16 nodes per panel; panels log-spaced, 10 per decade; no
 * wider than 1/(L_a + L_b), the period of the axle/bogie filter; graded
 * around the cabin resonances of every (m, J_C, l_c, g, D) in the grid to a
 * width below the distance to the nearest pole of |H|²; then, for the
 * integrands at the grid's corners, bisected where the rule on a panel and
 * on its two halves differ until their summed difference is below rtol, and
 * where the node polynomial extrapolated to a panel's ends misses the
 * integrand there by more than 1e-6 of its size — the check that finds a
 * table spectrum's kink hidden between the outermost node and the end), with the
 * weights w_k · gain · G(n_k) · |H_geo(n_k)|² and the comfort weights |Wd|²,
 * B_y², |W|² at f = v n_k folded in.
 *
 * Paths (sky_map_path).  The closed form evaluates the built-in cabin's
 *     |H_aβ(jω)|² = ω⁴ ((n0 + n2 ω²)² + n1² ω²) / ((ω0² − ω²)² + c1² ω²)
 * in real arithmetic (sky_response_init's coefficients), eight frequencies a
 * lane, and sums it against the weights.  The b-structure: for fixed speed,
 * m, J_C, l_c, g and D the denominator is fixed and the numerator is
 *     b² (ω0² − r ω²)² + c1² (b + l_c)² ω²     (r = J_C/J_B),
 * so each output is b² P + c1² (b + l_c)² Q over two moments P, Q of the
 * denominator, a enters as 1/(2a)² and A, l only through the periodic line:
 * one pass over the frequencies per (speed, m, J_C, l_c, g, D) class, then
 * O(1) per point for any number of b, a, A, l values.  The general path
 * takes any n-state model (sky_map_model), diagonalises A with dgeev at each
 * point and sums H(jω) = Σ ρ_k/(jω − λ_k) + E0 + E1 jω + E2 (jω)²; where the
 * eigenvector matrix is ill-conditioned (reciprocal condition number below
 * 1e-5, e.g. D = 1) it falls back to a complex solve (zgesv) per frequency,
 * which is also the naive baseline path.  The model form (fill_at: inputs at
 * positions, the model's own parameters as axes, up to
 * SKY_MAP_MAX_MODEL_STATES states; sky_map_source_create makes one from a
 * model file) sums the same modal form per group of inputs at one position,
 * each group times e^(−j2π n x); A is diagonalised once per point of the
 * axes for all the block's speeds (unless the model is speed_dependent), and
 * an eigenvalue with Re λ >= 0 is refused (SKY_EPARAM: no finite RMS).
 *
 * Results do not depend on the number of threads or on how the index range
 * is split into blocks, bit for bit: each point (or, on the b-structure
 * path, each class's moments) is computed by one thread in a fixed order.
 * Memory: the plan holds O(nspeeds × frequencies); execute writes only
 * the caller's block, and allocates only a workspace per thread on the
 * general and naive paths (O(n² + n · inputs + frequencies)).
 *
 * Threads: OpenMP over points (classes on the b-structure path), the
 * spec's count or omp_get_max_threads().  With the pthreads build of
 * OpenBLAS, its own worker threads spin after start-up and after a call and
 * can take a core from these; a program that maps on all cores does best
 * with OPENBLAS_NUM_THREADS=1 (the general path calls LAPACK only on
 * n×n matrices, n ≤ 200, where BLAS threads rarely pay).
 */
#ifndef SKYTRAIN_MAP_H
#define SKYTRAIN_MAP_H

#include <stddef.h>
#include "params.h"
#include "parse.h"
#include "rms.h"
#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SKY_MAP_MAX_AXES 4     /* varied parameters besides the speed list */
#define SKY_MAP_MAX_STATES 16  /* states of a general model                */

/* One varied parameter: sky_linspace(from, to, count) of the parameter
 * sky_param_index() names: mass inertia lc a b wavelength amplitude damping
 * gravity (speed is the speed list, not an axis). */
typedef struct sky_map_axis {
    int param;
    double from, to;
    size_t count;             /* >= 1 */
    int is_list;              /* 0: count values evenly from `from` to `to`;
                               * 1: the values list[0..count) (count <=
                               * SKY_LIST_MAX; from, to: the first and last) */
    double list[SKY_LIST_MAX];
} sky_map_axis;

/* "NAME=FROM:TO:COUNT" or "NAME=V1,V2,..." (NAME as sky_param_index accepts
 * it, the values as sky_parse_range_count: COUNT a positive integer, 1 only
 * when FROM == TO; a list strictly increasing).  SKY_EPARSE quoting the
 * text; the values themselves are checked by sky_map_plan_create. */
int sky_map_axis_parse(const char *text, sky_map_axis *axis, sky_error *err);
/* The i-th value (i < count), exactly as sky_linspace gives it. */
double sky_map_axis_value(const sky_map_axis *axis, size_t i);

typedef enum sky_map_path {
    SKY_MAP_AUTO = 0,       /* closed form: b-structure when b, a, A or l vary, else direct */
    SKY_MAP_DIRECT = 1,     /* closed-form kernel point by point                          */
    SKY_MAP_STRUCTURED = 2, /* moments per (speed, m, J_C, l_c, g, D) class               */
    SKY_MAP_GENERAL = 3,    /* state-space model: dgeev + modal sum, zgesv fallback       */
    SKY_MAP_NAIVE = 4       /* state-space model: zgesv at every frequency (baseline)     */
} sky_map_path;

/* Outputs (a mask).  ACC_W is acc weighted with input.weighting.  PHI and YC
 * exist on the closed-form paths only. */
enum {
    SKY_MAP_ACC = 1u << 0,
    SKY_MAP_ACC_WD = 1u << 1,
    SKY_MAP_WZ = 1u << 2,
    SKY_MAP_ACC_W = 1u << 3,
    SKY_MAP_PHI = 1u << 4,
    SKY_MAP_YC = 1u << 5,
    SKY_MAP_COMFORT = SKY_MAP_ACC | SKY_MAP_ACC_WD | SKY_MAP_WZ
};

/* A general linear model with n states, driven by the bogie roll β and its
 * first two derivatives, whose output is the CG lateral acceleration:
 *     dx/dt = A x + B [β, β', β'']ᵀ,    a_CG = C x + D [β, β', β'']ᵀ
 * fill() writes A (n×n, column-major, leading dimension n), B (n×3,
 * column-major), C (n) and D (3) for the parameter set p.  It is called
 * from several threads at once and must be reentrant. */
typedef struct sky_map_model {
    size_t n;                 /* 1 .. SKY_MAP_MAX_STATES (fill), .. SKY_MAP_MAX_MODEL_STATES (fill_at) */
    int (*fill)(const sky_params *p, double *A, double *B, double *C, double *D, void *ctx,
                sky_error *err);
    void *ctx;
    /* The model form (fill NULL): a vehicle with its own parameters and
     * ninputs track inputs, input i the track quantity seen x_i >= 0 m behind
     * the first axle, its k_i-th time derivative (k_i = 0, 1, 2), one output:
     *     H(jω) = Σ_i e^(−jωx_i/v) (jω)^k_i (C (jωI − A)⁻¹ B_i + D_i)
     * (the axle and bogie filtering comes from the positions, so the plan's
     * axle/bogie spacings and the 1/(2a) of β are not applied).  Every axis
     * of such a map is a model parameter (SKY_MAP_MODEL_PARAM + k).
     * fill_at writes, for the speed v [m/s] and values[a] = the value of axis
     * a of the point (in axis order), A (n×n), B (n×ninputs), C (n), D
     * (ninputs), all column-major, x[ninputs] [m] and k[ninputs].  It is
     * called from several threads at once and must be reentrant. */
    size_t ninputs;           /* 1 .. SKY_MAP_MAX_MODEL_INPUTS */
    int (*fill_at)(double speed, const double *values, double *A, double *B, double *C, double *D, double *x,
                   int *k, void *ctx, sky_error *err);
    /* 0: what fill_at writes does not depend on the speed, so execute calls
     * it (and diagonalises A) once per point of the axes and sums every
     * speed of the block from that; 1: once per grid point. */
    int speed_dependent;
} sky_map_model;

#define SKY_MAP_MAX_MODEL_STATES 200
#define SKY_MAP_MAX_MODEL_INPUTS 1000
/* An axis on parameter k of a model-form map: sky_map_axis.param =
 * SKY_MAP_MODEL_PARAM + k (see sky_map_model_axis_parse). */
#define SKY_MAP_MODEL_PARAM 4096

/* The built-in cabin (sky_ss_cabin, its acceleration row) as a general model. */
sky_map_model sky_map_model_cabin(void);

/* --------------------------------------------------- maps of a model file */

/* A model file's model (include/skytrain/model.h) as a model-form map model:
 * the inputs that read quantity q (the others are not excited), the output
 * `output`.  The axes (the spec's, copied: naxes <= SKY_MAP_MAX_AXES) name
 * free model parameters (sky_map_model_axis_parse); at every grid point
 * they are set with sky_model_set, and a free parameter named "speed", if
 * the model has one, is set to the point's speed [m/s].  muparser handles
 * are not shareable across threads, so the source holds `copies` private
 * copies of the model (0: omp_get_max_threads()), each re-read from
 * sky_model_file(m) with m's free parameter values applied and checked to
 * give m's matrices (SKY_EINVAL when the file changed since); a fill takes a
 * free copy without a lock (an atomic flag per copy), so at most `copies`
 * fills may run at once (more: SKY_EINVAL).  The model is speed_dependent
 * when it has a free parameter "speed".  A copy keeps the values last
 * set, and only the parameters that differ from them are set again.
 * *out points into *src and lives as long as it.  Errors: SKY_EINVAL (no
 * input reads q, output out of range, more than SKY_MAP_MAX_MODEL_STATES
 * states, an axis that is not a free parameter), errors of sky_model_load /
 * sky_model_set, SKY_ENOMEM. */
typedef struct sky_map_source sky_map_source;
int sky_map_source_create(const sky_model *m, sky_model_quantity q, size_t output, const sky_map_axis *axes,
                          size_t naxes, int copies, sky_map_source **src, const sky_map_model **out,
                          sky_error *err);
void sky_map_source_destroy(sky_map_source *src);   /* NULL is a no-op */

/* "NAME=FROM:TO:COUNT" or "NAME=V1,V2,..." as sky_map_axis_parse, NAME a
 * free (not derived) parameter of m: param = SKY_MAP_MODEL_PARAM + its
 * index.  SKY_EPARSE for malformed values or an unknown name; SKY_EINVAL for
 * a derived parameter or "speed" (the message lists the free ones). */
int sky_map_model_axis_parse(const sky_model *m, const char *text, sky_map_axis *axis, sky_error *err);

typedef struct sky_map_spec {
    sky_params base;          /* every parameter that is not varied; base.speed is unused */
    const double *speeds;     /* [m/s], each >= 0 (copied by the plan) */
    size_t nspeeds;           /* >= 1 */
    sky_map_axis axes[SKY_MAP_MAX_AXES];
    size_t naxes;             /* 0 .. SKY_MAP_MAX_AXES, each parameter at most once */
    sky_track_input input;    /* as for sky_rms_eval; the spectrum is only read by create */
    unsigned outputs;         /* SKY_MAP_* mask; 0: SKY_MAP_COMFORT (+ ACC_W with a weighting) */
    sky_map_path path;
    const sky_map_model *model; /* GENERAL/NAIVE only; NULL: sky_map_model_cabin() (copied) */
    int threads;              /* 0: OpenMP's current default (omp_get_max_threads) */
    double rtol;              /* quadrature tolerance; 0: 1e-12; at least 1e-15 */
} sky_map_spec;

/* Defaults: sky_params_default(), no speeds, no axes, input from
 * sky_track_input_init(s) (s may be NULL: then set input yourself), outputs
 * 0, SKY_MAP_AUTO, threads 0, rtol 0. */
int sky_map_spec_init(sky_map_spec *spec, const sky_spectrum *s, sky_error *err);

/* One grid point.  Fields not requested are NaN.  An undamped point whose
 * resonance lies in the band is +INFINITY, as in sky_rms_eval. */
typedef struct sky_map_result {
    double acc;       /* RMS CG lateral acceleration                 [m/s²] */
    double acc_wd;    /* Wd-weighted (EN 12299)                      [m/s²] */
    double wz;        /* Sperling's Wz                               [-]    */
    double acc_w;     /* weighted with input.weighting               [m/s²] */
    double phi;       /* RMS cabin angle                             [rad]  */
    double yc;        /* RMS CG lateral displacement                 [m]    */
    double periodic;  /* with a periodic line: its CG acceleration amplitude
                         |H_aβ(jΩ)| |H_geo(1/l)| A/a [m/s²] (its RMS is this/√2,
                         already inside acc etc. with SKY_PERIODIC_ADD); else NaN */
} sky_map_result;

typedef struct sky_map_plan sky_map_plan;

/* Check the spec (every grid point, see above) and build the plan.
 * Errors: SKY_EINVAL (no speeds, too many or repeated axes, an axis on
 * speed or on an unknown parameter, count 0, a non-finite from/to, the
 * track input as sky_rms_eval, PHI/YC on a general path, a model with
 * n = 0 or > SKY_MAP_MAX_STATES (model form: SKY_MAP_MAX_MODEL_STATES, and
 * 1..SKY_MAP_MAX_MODEL_INPUTS inputs), a model-form map with a built-in
 * parameter axis or a periodic line; AUTO on a model form is GENERAL), SKY_EPARAM (a grid value is not
 * physical: the message names it), SKY_EDOMAIN (derived quantities
 * overflow), SKY_ERANGE (more than 2^62 points), SKY_EQUAD (the
 * quadrature grid would need more than 10^5 panels per speed), SKY_ENOMEM. */
int sky_map_plan_create(const sky_map_spec *spec, sky_map_plan **out, sky_error *err);
void sky_map_plan_destroy(sky_map_plan *plan);          /* NULL is a no-op */

/* Number of grid points, the product of the shape. */
size_t sky_map_plan_size(const sky_map_plan *plan);
/* The shape [nspeeds, N_1, …, N_naxes]; returns 1 + naxes. */
size_t sky_map_plan_shape(const sky_map_plan *plan, size_t shape[1 + SKY_MAP_MAX_AXES]);
/* The parameter set of grid point `index` (speed included) and, when coords
 * is not NULL, its coordinates [i_speed, i_1, …] (a model-form map's axes are
 * not sky_params fields: there p is the base with the speed, and the axis
 * values are sky_map_axis_value of the coordinates).  SKY_ERANGE past the end. */
int sky_map_plan_point(const sky_map_plan *plan, size_t index, sky_params *p, size_t *coords,
                       sky_error *err);
/* The path that execute takes (AUTO resolved) and the outputs it fills. */
sky_map_path sky_map_plan_path(const sky_map_plan *plan);
unsigned sky_map_plan_outputs(const sky_map_plan *plan);
/* Quadrature nodes at speed index s (0 if s is out of range or the plan has
 * no spectrum part: SKY_PERIODIC_ONLY).  With arrays not NULL (each of that
 * many elements): the nodes n_k [cycles/m], the weights w_k · gain · G(n_k) ·
 * |H_geo(n_k)|² [m²] (so that Σ_k weight_k |H_aβ(j2πv n_k)|² / (2a)² is the
 * acc variance without the periodic line), and |Wd|², B_y² at f = v n_k. */
size_t sky_map_plan_nodes(const sky_map_plan *plan, size_t s, double *n, double *weight,
                          double *wd2, double *by2);

/* Fill out[0..count) with grid points first … first+count−1.  The plan is
 * const and execute allocates only per-thread workspace (general paths):
 * several threads may execute one plan at once (a sky_map_source's model
 * allows as many concurrent fills as it has copies).  Uses plan's thread count (OpenMP).  Errors: SKY_EINVAL (NULL),
 * SKY_ERANGE (past the end); on the general paths a model or LAPACK failure
 * at a point (the lowest such index is reported; SKY_ENOCONV, SKY_ELAPACK,
 * SKY_EPARAM for an unstable model-form point, SKY_ENOMEM, or the model's
 * code). */
int sky_map_execute(const sky_map_plan *plan, size_t first, size_t count, sky_map_result *out,
                    sky_error *err);

/* One call: plan, execute the whole grid into out[sky_map_plan_size], destroy.
 * *npoints (may be NULL) receives the number of points. */
int sky_map_eval(const sky_map_spec *spec, sky_map_result *out, size_t capacity, size_t *npoints,
                 sky_error *err);

/* ------------------------------------------------------------ outputs by name */

/* The output's CSV column name (rms_acc rms_acc_wd wz rms_acc_w rms_phi
 * rms_y, those of skytrain rms) and its unit ("m/s^2", "-", "rad", "m");
 * NULL for anything but one SKY_MAP_* output bit. */
const char *sky_map_output_name(unsigned output);
const char *sky_map_output_unit(unsigned output);
/* The output bit a name gives: the column name or its short form without
 * "rms_" (acc acc_wd acc_w phi y); 0 for an unknown name. */
unsigned sky_map_output_parse(const char *name);
/* The value of one output in a result (NaN for anything but one bit). */
double sky_map_result_value(const sky_map_result *r, unsigned output);

/* ------------------------------------------------------------ the best point */

/* An upper limit: a point is admissible when value(output) <= max. */
typedef struct sky_map_limit {
    unsigned output;          /* one SKY_MAP_* bit */
    double max;               /* in the output's unit; not NaN */
} sky_map_limit;

/* The best admissible point at one speed. */
typedef struct sky_map_best {
    size_t index;             /* flat grid index; SIZE_MAX: no admissible point (yet) */
    sky_map_result result;    /* its outputs */
    double figure;            /* value(figure) there */
    unsigned edge;            /* bit a−1 set when axis a (1..naxes) has two or more values
                                 and the point lies on its first or last one: the
                                 optimum may lie outside the grid */
} sky_map_best;

/* best[0..plan's nspeeds) with no point yet. */
void sky_map_best_init(const sky_map_plan *plan, sky_map_best *best);
/* Fold the results res[0..count) of grid points first … first+count−1 into
 * best[] (one per speed, index = i_speed): per speed, among the points whose
 * figure is finite and that meet every limit, the one of smallest figure;
 * of equal ones the lowest index.  So the blocks may come in any order and
 * any split: the result is the same.  Errors: SKY_EINVAL (NULL, a figure or
 * limit output that is not one bit the plan computes, a NaN max),
 * SKY_ERANGE (past the end). */
int sky_map_best_update(const sky_map_plan *plan, unsigned figure, const sky_map_limit *limits, size_t nlimits,
                        size_t first, size_t count, const sky_map_result *res, sky_map_best *best,
                        sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

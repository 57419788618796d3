/* skytrain — linear vehicle models from model files (docs/models.md).
 *
 * A model is a continuous-time state-space system
 *     dx/dt = A x + B u,    y = C x + D u
 * with n states, named inputs u (track quantities seen at positions along the
 * vehicle, or their first or second time derivative), named outputs y with
 * units, and named parameters from which the matrices are evaluated.  The
 * matrices are column-major with leading dimension equal to their row count
 * (element (i,j), zero-based, at [i + j*rows]): A is n×n, B n×ni, C no×n,
 * D no×ni.  Expressions are evaluated by muparser (docs/models.md says why).
 */
#ifndef SKYTRAIN_MODEL_H
#define SKYTRAIN_MODEL_H

#include <complex.h>
#include <stddef.h>
#include "error.h"
#include "eigen.h"
#include "spectrum.h"
#include "profile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Limits of a model file: states, inputs, outputs, parameters. */
enum { SKY_MODEL_MAX_STATES = 1000, SKY_MODEL_MAX_IO = 1000, SKY_MODEL_MAX_PARAMS = 10000 };

/* The track quantity an input reads. */
typedef enum sky_model_quantity {
    SKY_MQ_CROSSLEVEL = 0,     /* Δz = z_L − z_R                  [m] */
    SKY_MQ_ALIGNMENT = 1,      /* lateral position of the guideway [m] */
    SKY_MQ_VERTICAL_LEFT = 2,  /* z_L                              [m] */
    SKY_MQ_VERTICAL_RIGHT = 3, /* z_R                              [m] */
    SKY_MQ_EXTERNAL = 4        /* not from the track: a force or torque (an actuator),
                                  in the model's unit; no track quantity excites it */
} sky_model_quantity;
/* The track quantities, 0 .. SKY_MODEL_QUANTITY_COUNT − 1 (not SKY_MQ_EXTERNAL). */
#define SKY_MODEL_QUANTITY_COUNT 4
/* "crosslevel", "alignment", "vertical-left", "vertical-right", and "external"
 * for SKY_MQ_EXTERNAL; NULL if out of range.  parse knows the track quantities only. */
const char *sky_model_quantity_name(int q);
/* Index of a quantity name, or -1. */
int sky_model_quantity_parse(const char *s);

typedef struct sky_model sky_model;

/* Read and evaluate a model file.  On success *m is a new model (destroy it
 * with sky_model_destroy); on failure *m is NULL and err says "FILE:LINE: what
 * is wrong" (SKY_EPARSE for the text, SKY_EPARAM for a value that is not
 * finite or a negative position, SKY_EIO when the file cannot be read,
 * SKY_ENOMEM). */
int sky_model_load(const char *path, sky_model **m, sky_error *err);
/* The same from text in memory; `name` stands for FILE in messages. */
int sky_model_parse(const char *text, size_t len, const char *name, sky_model **m, sky_error *err);
void sky_model_destroy(sky_model *m);

/* The [model] name (may be ""), and the file name given to load/parse. */
const char *sky_model_title(const sky_model *m);
const char *sky_model_file(const sky_model *m);

size_t sky_model_nstates(const sky_model *m);
size_t sky_model_ninputs(const sky_model *m);
size_t sky_model_noutputs(const sky_model *m);
size_t sky_model_nparams(const sky_model *m);

/* Names (NULL for an index out of range); the index of a name, or -1. */
const char *sky_model_state_name(const sky_model *m, size_t i);
const char *sky_model_input_name(const sky_model *m, size_t i);
const char *sky_model_output_name(const sky_model *m, size_t i);
const char *sky_model_output_unit(const sky_model *m, size_t i);
const char *sky_model_param_name(const sky_model *m, size_t i);
int sky_model_state_index(const sky_model *m, const char *name);
int sky_model_input_index(const sky_model *m, const char *name);
int sky_model_output_index(const sky_model *m, const char *name);
int sky_model_param_index(const sky_model *m, const char *name);

/* Input i: its quantity, derivative order (0, 1 or 2) and position x >= 0 [m]
 * behind the first axle.  SKY_EINVAL for i out of range. */
int sky_model_input(const sky_model *m, size_t i, sky_model_quantity *q, int *order, double *x);

/* Parameter i: its value (SI), its expression as written (or, after
 * sky_model_set, the value set, as text), and whether it is derived (its
 * expression names other parameters).  NaN / NULL / -1 out of range. */
double sky_model_param_value(const sky_model *m, size_t i);
const char *sky_model_param_expr(const sky_model *m, size_t i);
int sky_model_param_derived(const sky_model *m, size_t i);

/* Set a free (not derived) parameter and re-evaluate every derived
 * parameter, input position and matrix.  SKY_EINVAL for an unknown name or a
 * derived parameter, SKY_EPARAM for a non-finite value or when a derived
 * value, position or matrix entry becomes non-finite or a position negative
 * (the message names the file line; the model then keeps its previous
 * values). */
int sky_model_set(sky_model *m, const char *name, double value, sky_error *err);

/* The evaluated matrices (see the top of this file for the layout). */
const double *sky_model_A(const sky_model *m);
const double *sky_model_B(const sky_model *m);
const double *sky_model_C(const sky_model *m);
const double *sky_model_D(const sky_model *m);

/* The transfer function of one input column to one output,
 *     H(jω) = C_out (jωI − A)⁻¹ B_in + D_out,in
 * at circular frequency omega [rad/s] (LAPACK zgesv, partial pivoting).  The
 * input is the input signal itself: no delay e^(−jωx/v), no (jω)^k for its
 * derivative order.  Where jωI − A is exactly singular (ω on an undamped
 * eigenvalue) *H = CMPLX(+INFINITY, 0) and SKY_OK.  SKY_EINVAL for an index
 * out of range or a non-finite omega, SKY_ENOMEM. */
int sky_model_freqresp(const sky_model *m, size_t in, size_t out, double omega, double complex *H,
                       sky_error *err);

/* The same at count frequencies omega[k] into H[k], for many points: A is
 * reduced once to upper Hessenberg form, A = Q H Qᵀ (LAPACK dgehrd, dorghr),
 * and each point solves (jωI − H) y = Qᵀ B_in by Gaussian elimination with
 * partial pivoting on the Hessenberg matrix, O(n²) instead of zgesv's O(n³).
 * An exactly zero pivot gives CMPLX(+INFINITY, 0) as above.  Errors as
 * sky_model_freqresp (SKY_EINVAL for a non-finite omega[k]). */
int sky_model_freqresp_n(const sky_model *m, size_t in, size_t out, const double *omega, size_t count,
                         double complex *H, sky_error *err);

/* The vehicle's response to one track quantity q at speed v > 0 [m/s]:
 *     H_q(jω) = Σ_i e^(−jω x_i/v) (jω)^k_i H_i(jω)
 * over the inputs i that read q (position x_i, derivative order k_i, H_i as
 * sky_model_freqresp_n), with q seen at the first axle (x = 0) as the
 * reference: the axle and bogie filtering comes from the positions.  Inputs
 * of other quantities are not excited.  +INFINITY where an H_i is.
 * SKY_EINVAL when no input reads q, for v not finite and > 0, or as
 * sky_model_freqresp_n. */
int sky_model_freqresp_quantity(const sky_model *m, sky_model_quantity q, size_t out, double speed,
                                const double *omega, size_t count, double complex *H, sky_error *err);

/* Eigen-analysis of A: modes[n] (sorted as sky_eig sorts them), the right
 * eigenvectors into vecs (n×n column-major, column k for modes[k], unit
 * Euclidean norm, largest component real; may be NULL) and, per mode,
 * residual[k] = ‖A v − λ v‖∞ / (‖A‖₁ ‖v‖∞) (may be NULL).  Every residual is
 * checked against SKY_MODEL_RESIDUAL_BOUND(n) = 64 n ε: beyond it SKY_ENOCONV.
 * Other errors as sky_eig. */
#define SKY_MODEL_RESIDUAL_BOUND(n) (64.0 * (double)(n) * 2.220446049250313e-16)
int sky_model_modes(const sky_model *m, sky_mode *modes, double complex *vecs, double *residual,
                    sky_error *err);

/* ---- RMS response to random track irregularities (src/model_rms.c) ----
 *
 * The excitation: one spectrum per track quantity the model reads, the
 * quantities independent of each other (no coherence between them; in
 * particular vertical-left and vertical-right are independent, each with its
 * own spectrum, which may be the same one).  Within a quantity the inputs at
 * x_i and x_j are fully correlated through the delay: the one track, seen
 * at each position.  So output o has the variance
 *     σ_o² = Σ_q ∫_band_q G_q(n) |H_q,o(n)|² dn,
 *     H_q,o(n) = Σ_{i reads q} (jω)^k_i e^(−j2πn x_i) H_o,i(jω),  ω = 2π v n
 * (sky_model_freqresp_quantity), and the Wd-weighted one (EN 12299, for an
 * output in m/s²) has |Wd(v n)|² inside the integral. */
typedef struct sky_model_excitation {
    /* spectrum[q] excites quantity q (sky_model_quantity); NULL: none.  Its
     * quantity must fit: crosslevel for SKY_MQ_CROSSLEVEL, alignment for
     * SKY_MQ_ALIGNMENT, vertical for SKY_MQ_VERTICAL_LEFT/RIGHT; or a
     * vertical one for SKY_MQ_CROSSLEVEL: two independent tracks of that
     * spectrum, G_Δ = 2 G_v, as sky_quantity_gain. */
    const sky_spectrum *spectrum[SKY_MODEL_QUANTITY_COUNT];
    double nmin[SKY_MODEL_QUANTITY_COUNT];   /* band [cycles/m], inside the  */
    double nmax[SKY_MODEL_QUANTITY_COUNT];   /* spectrum's domain            */
} sky_model_excitation;

/* Every spectrum[q] NULL and every band 0. */
void sky_model_excitation_init(sky_model_excitation *x);

/* The RMS of every output at speed v >= 0 [m/s] into rms[noutputs] (in the
 * output's unit) and, if rms_wd is not NULL, the Wd-weighted RMS into
 * rms_wd[noutputs] (meaningful for outputs in m/s²).  The integral of each
 * quantity is adaptive Gauss–Kronrod 10/21 to 1e-12 relative for every
 * output at once, with breakpoints at 8 per decade, at each mode's
 * resonance n = Im λ/(2π v) and n (1 ± k max(ζ, 1e-3)), k = 1..3, and at
 * the spectrum's kinks.  At v = 0 the excitation is static: ω = 0, the
 * derivative inputs see nothing, and the delays e^(−j2πn x_i) remain (the
 * variance over standing positions).  A mode with Re λ = 0, Im λ ≠ 0 whose
 * resonance lies in a band (ends included) makes every output +INFINITY
 * (the integral diverges where the mode is seen; that it is unseen by an
 * output is not worked out).  Errors: SKY_EINVAL (a quantity the model
 * reads without a spectrum, a spectrum of the wrong quantity, a band not
 * 0 < nmin < nmax inside the spectrum's domain, v < 0 or not finite),
 * SKY_EDOMAIN (A has an eigenvalue with Re λ > 0: no stationary response;
 * or the integrand not finite), SKY_EQUAD (the tolerance not reached in
 * 40000 bisections, e.g. a very lightly damped mode), SKY_ENOMEM, and
 * sky_eig's errors. */
int sky_model_rms(const sky_model *m, const sky_model_excitation *x, double speed, double *rms, double *rms_wd,
                  sky_error *err);

/* ---- time response to a track profile (src/model_sim.c) ----
 *
 * The model driven by a profile at speed v, as sky_track_simulate drives the
 * built-in cabin (docs/model.md, "Resampling a measured profile"): each
 * profile column is band-limited (periodic extension after the end rule,
 * harmonics up to 1/(2Δx)); the input at x_i reads its quantity at
 * x_ref + X/2 − x_i, X = max x_i the axle span and x_ref the span's midpoint
 * on the fine grid x_0 + k P/M, exactly (each harmonic times e^(j2πn s)), and
 * its derivatives exactly (times (jω)^k).  The state equation is taken to
 * z = x − Σ_i (B_i s_i' + (A B_i) s_i) over the derivative inputs (B_i the
 * column of a first-derivative input with s_i its undifferentiated signal,
 * B_i s_i' + A B_i s_i for a second-derivative one; z' = A z + B̃ s with
 * B̃_i = A^k_i B_i), which has the undifferentiated signals alone as inputs
 * and is discretised exactly with first-order hold between the grid points
 * (sky_discretize); the derivatives enter the outputs directly.  Start at
 * rest (x = 0) at the first point whose axles all lie on the record.
 * Quantities from columns: crosslevel from 'crosslevel' or 'left' − 'right',
 * alignment from 'alignment', vertical-left from 'left', vertical-right from
 * 'right'. */
typedef struct sky_model_run {
    size_t rows, noutputs;
    double fs, dt;      /* fine sample rate [Hz] and step [s]                       */
    double x_first;     /* the axle span's midpoint at row 0 [m]                    */
    double t_first;     /* its time [s], from the profile's first sample            */
    double f_top;       /* the profile's band limit at this speed, v/(2Δx) [Hz]     */
    double f_low;       /* its lowest harmonic, v/(nΔx) [Hz]                        */
    double *y;          /* rows × noutputs, row k at y[k*noutputs ..]: the outputs  */
} sky_model_run;

/* Run the model over prof at speed v > 0 [m/s] and a rate of at least
 * fs_min [Hz].  SKY_EINVAL (speed, fs_min, a column the inputs need
 * missing, a profile not longer than the axle span, too many samples),
 * SKY_ENOMEM, sky_discretize's errors.  On error *run is empty; otherwise
 * free it with sky_model_run_free. */
int sky_model_simulate(const sky_model *m, const sky_profile *prof, double speed, double fs_min, sky_model_run *run,
                       sky_error *err);
void sky_model_run_free(sky_model_run *run);   /* NULL or an empty run: no-op */

#ifdef __cplusplus
}
#endif
#endif

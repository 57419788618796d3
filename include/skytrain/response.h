/* skytrain — frequency responses of the cabin (Meisinger 2006, eqs. 4–7 and
 * the damped model of docs/model.md).
 *
 * With κ = ω0²/g = m l_c/J_B and s = jω, the cabin angle driven by the bogie
 * roll β is
 *     H_ϕβ(s) = (2Dω0 s − κ b s²) / (s² + 2Dω0 s + ω0²)
 * the CG displacement y_c = b β + l_c ϕ and the CG acceleration s² y_c.  With
 * the joint displacement y = b β as input every response is divided by b
 * (so that input needs b > 0).  D = 0 gives the undamped paper form.
 */
#ifndef SKYTRAIN_RESPONSE_H
#define SKYTRAIN_RESPONSE_H

#include <complex.h>
#include <stddef.h>
#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Eq. (6): (d²y_c/dt²)/(Ω² A b/a) = (1 − r η²)/(1 − η²), signed, r = J_C/J_B.
 * r = 1 gives exactly 1 for every η (the removable singularity at η = 1);
 * otherwise η = 1 gives ±INFINITY (+ when 1 − r > 0). */
double sky_eq6(double ratio, double eta);
/* Eq. (7): the η → ∞ limit of eq. (6), i.e. r. */
double sky_eq7(double ratio);

typedef enum sky_input  { SKY_IN_Y = 0, SKY_IN_BETA = 1 } sky_input;
typedef enum sky_output { SKY_OUT_ACC = 0, SKY_OUT_PHI = 1, SKY_OUT_YC = 2 } sky_output;

/* Names "y", "beta" / "acc", "phi", "yc"; parse returns -1 if unknown. */
const char *sky_input_name(sky_input in);
const char *sky_output_name(sky_output out);
int sky_input_parse(const char *s);
int sky_output_parse(const char *s);
/* Unit of the response output/input, e.g. "(m/s^2)/m" for acc from y. */
const char *sky_response_unit(sky_input in, sky_output out);

/* A response prepared for repeated evaluation: all coefficients are fixed
 * here, so sky_response_eval is a handful of real multiply-adds. */
typedef struct sky_response {
    sky_input in;
    sky_output out;
    /* H(jω) = g(ω) · (n0 + n2 ω² + j n1 ω) / (ω0² − ω² + j c1 ω), with
     * g = −ω² for the acceleration output and 1 otherwise. */
    double w0sq;    /* ω0²   [1/s²] */
    double c1;      /* 2Dω0  [1/s]  */
    double n0, n1, n2;
    int acc;        /* nonzero: multiply by −ω² */
} sky_response;

/* SKY_EDOMAIN for input y with b = 0 (y ≡ 0 then), SKY_EINVAL for an unknown
 * input or output. */
int sky_response_init(sky_response *r, const sky_derived *d, sky_input in,
                      sky_output out, sky_error *err);

/* H(jω) at one circular frequency ω [rad/s].  At an undamped resonance
 * (D = 0, ω = ω0 exactly) the value is complex infinity, returned as
 * CMPLX(+INFINITY, 0) (never NaN), unless the numerator vanishes there too:
 * then the singularity is removable and the value is the limit (b = 0 with
 * input β: 0, the cabin is not excited; J_C/J_B = 1 to working precision:
 * y_c/y = 1).  Near a pole, where |den|² would underflow, the division is
 * scaled (Smith) instead of overflowing to ∞ or NaN; |ω| > 1e154 gives the
 * ω → ∞ limit; NaN ω gives NaN. */
double complex sky_response_eval(const sky_response *r, double omega);

/* H(jω_k) for k < n, and |H(jω_k)|² into mag2 (either output may be NULL). */
void sky_response_eval_n(const sky_response *r, const double *omega, size_t n,
                         double complex *H, double *mag2);

/* The steady-state CG acceleration amplitude of the damped model under the
 * paper's harmonic, |H_aβ(jΩ)| A/a  [m/s²]; +INFINITY at an undamped
 * resonance (D = 0, η = 1), 0 when A = 0 or v = 0. */
double sky_acc_damped(const sky_derived *d);
/* Eq. (6) applied to the paper's harmonic, |eq6(r, η)| Ω² A b/a  [m/s²];
 * +INFINITY at η = 1 exactly (r < 1), 0 when the joint does not move
 * (b = 0, A = 0 or v = 0), also at η = 1. */
double sky_acc_undamped(const sky_derived *d);

#ifdef __cplusplus
}
#endif
#endif

#include <float.h>
#include <math.h>
#include <string.h>
#include "internal.h"

double sky_eq6(double ratio, double eta)
{
    if (ratio == 1.0) return 1.0;
    if (fabs(eta) > 1e100) {   /* η² (or r η²) would overflow: the same ratio over η², exact to 1e-200 */
        double u = 1.0 / eta, u2 = u * u;
        return (ratio - u2) / (1.0 - u2);
    }
    double den = 1.0 - eta * eta;
    if (den == 0.0) return copysign(INFINITY, 1.0 - ratio);
    return (1.0 - ratio * eta * eta) / den;
}

double sky_eq7(double ratio) { return ratio; }

static const char *in_names[] = {"y", "beta"};
static const char *out_names[] = {"acc", "phi", "yc"};

const char *sky_input_name(sky_input in) { return (unsigned)in < 2 ? in_names[in] : "?"; }
const char *sky_output_name(sky_output out) { return (unsigned)out < 3 ? out_names[out] : "?"; }

int sky_input_parse(const char *s)
{
    for (int i = 0; s && i < 2; i++) if (strcmp(s, in_names[i]) == 0) return i;
    return -1;
}

int sky_output_parse(const char *s)
{
    for (int i = 0; s && i < 3; i++) if (strcmp(s, out_names[i]) == 0) return i;
    return -1;
}

const char *sky_response_unit(sky_input in, sky_output out)
{
    static const char *u[2][3] = {
        {"(m/s^2)/m", "rad/m", "m/m"},
        {"(m/s^2)/rad", "rad/rad", "m/rad"},
    };
    if ((unsigned)in > 1 || (unsigned)out > 2) return "?";
    return u[in][out];
}

int sky_response_init(sky_response *r, const sky_derived *d, sky_input in, sky_output out,
                      sky_error *err)
{
    if ((unsigned)in > 1) return sky_fail(err, SKY_EINVAL, "unknown response input %d", (int)in);
    if ((unsigned)out > 2) return sky_fail(err, SKY_EINVAL, "unknown response output %d", (int)out);
    if (in == SKY_IN_Y && !(d->b > 0))
        return sky_fail(err, SKY_EDOMAIN,
                        "input y (joint displacement) needs b > 0: with b = 0 the joint does not "
                        "move (use input beta)");
    memset(r, 0, sizeof *r);
    r->in = in;
    r->out = out;
    r->w0sq = d->omega0 * d->omega0;
    r->c1 = 2.0 * d->damping * d->omega0;
    double b = d->b, lc = d->lc;
    if (out == SKY_OUT_PHI) {
        /* H_phi,beta = (2Dw0 s − κ b s²)/den, s = jω  →  n2 = κ b, n1 = 2Dω0 */
        r->n0 = 0.0;
        r->n2 = d->kappa * b;
        r->n1 = r->c1;
    } else {
        /* y_c/β = b + l_c H_phi,beta = (b ω0² − b r ω² + j 2Dω0 (b + l_c) ω)/den,
         * using 1 − l_c κ = J_C/J_B = r. */
        r->n0 = b * r->w0sq;
        r->n2 = -b * d->ratio;
        r->n1 = r->c1 * (b + lc);
        r->acc = (out == SKY_OUT_ACC);
    }
    if (in == SKY_IN_Y) {
        r->n0 /= b;
        r->n1 /= b;
        r->n2 /= b;
        /* H_y = H_beta/b: with b near a double's lower end the response per
         * metre of joint motion leaves the range (its peak ~ |H_beta|max/b) */
        double peak = r->c1 > 0 ? (fabs(r->n0) + fabs(r->n1) * d->omega0 + fabs(r->n2) * r->w0sq) /
                                      (r->c1 * d->omega0) : 0;   /* undamped: the documented inf */
        if (!isfinite(r->n0) || !isfinite(r->n1) || !isfinite(r->n2) || !(peak * r->w0sq < DBL_MAX / 16))
            return sky_fail(err, SKY_EDOMAIN,
                            "input y with b = %g m: the response per metre of joint motion (H_beta/b) leaves the "
                            "range of a double; use input beta", b);
    }
    return SKY_OK;
}

/* The cases the fast formula cannot take: |den|² not a normal number (an
 * exact pole, or so close to one that it under- or overflows), or a
 * non-finite ω. */
static double complex eval_careful(const sky_response *r, double omega, double w2, double dr, double di,
                                   double nr, double ni)
{
    if (isnan(omega)) return CMPLX(NAN, NAN);
    double g = r->acc ? -w2 : 1.0;
    if (dr == 0.0 && di == 0.0) {
        /* An exact pole: D = 0 (c1 = 0, so n1 = 0 too) and ω² = ω0².  If the
         * numerator vanishes there as well, H = g (n0 + n2 ω²)/(ω0² − ω²) with
         * n0 = −n2 ω0² is −n2 g for every ω: the singularity is removable
         * (b = 0 with input β: H ≡ 0; J_C/J_B = 1 to working precision:
         * y_c/y ≡ 1).  Otherwise the undamped resonance: +∞. */
        if (nr == 0.0 && ni == 0.0) return CMPLX(-r->n2 * g + 0.0, 0.0);
        return CMPLX(INFINITY, 0.0);
    }
    if (isinf(w2)) {
        /* |ω| beyond 1e154 (ω² overflows): the limit ω → ∞, where
         * H/g → −n2 − j (n1 + n2 c1)/ω: −n2 for φ and y_c, and for the
         * acceleration (g = −ω²) n2 ω² + j (n1 + n2 c1) ω, infinite. */
        if (!r->acc) return CMPLX(-r->n2 + 0.0, 0.0);
        double im = (r->n1 + r->n2 * r->c1) * omega;
        return CMPLX(r->n2 == 0.0 ? 0.0 : copysign(INFINITY, r->n2), im == 0.0 ? 0.0 : copysign(INFINITY, im));
    }
    /* Smith's complex division, scaled so that nothing under- or overflows
     * before the result itself does. */
    double qr, qi;
    if (fabs(dr) >= fabs(di)) {
        double t = di / dr, den = dr + di * t;
        qr = (nr + ni * t) / den;
        qi = (ni - nr * t) / den;
    } else {
        double t = dr / di, den = dr * t + di;
        qr = (nr * t + ni) / den;
        qi = (ni * t - nr) / den;
    }
    return CMPLX(qr * g, qi * g);
}

double complex sky_response_eval(const sky_response *r, double omega)
{
    double w2 = omega * omega;
    double dr = r->w0sq - w2, di = r->c1 * omega;
    double nr = r->n0 + r->n2 * w2, ni = r->n1 * omega;
    double den2 = dr * dr + di * di;
    if (!(den2 >= DBL_MIN && den2 <= DBL_MAX)) return eval_careful(r, omega, w2, dr, di, nr, ni);
    double g = r->acc ? -w2 : 1.0;
    double s = g / den2;
    return CMPLX((nr * dr + ni * di) * s, (ni * dr - nr * di) * s);
}

void sky_response_eval_n(const sky_response *r, const double *omega, size_t n, double complex *H,
                         double *mag2)
{
    for (size_t k = 0; k < n; k++) {
        double complex h = sky_response_eval(r, omega[k]);
        if (H) H[k] = h;
        if (mag2) {
            double re = creal(h), im = cimag(h);
            mag2[k] = re * re + im * im;
        }
    }
}

double sky_acc_damped(const sky_derived *d)
{
    /* no excitation (A = 0): zero, also at an undamped resonance (not 0·∞) */
    if (d->beta0 == 0.0) return 0.0;
    sky_response r;
    sky_derived dd = *d;
    if (sky_response_init(&r, &dd, SKY_IN_BETA, SKY_OUT_ACC, NULL)) return NAN;
    return cabs(sky_response_eval(&r, d->Omega)) * d->beta0;
}

double sky_acc_undamped(const sky_derived *d)
{
    /* the joint does not move (b = 0 or A = 0): zero, also at η = 1 (not 0·∞) */
    if (d->joint_acc == 0.0) return 0.0;
    return fabs(sky_eq6(d->ratio, d->eta)) * d->joint_acc;
}

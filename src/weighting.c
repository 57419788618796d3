/* Ride-comfort frequency weightings (include/skytrain/weighting.h).
 *
 * Analog: W = H_h H_l H_t H_s exactly as ISO 8041-1 specifies them (constants
 * from Table 3 of the standard, listed in docs/comfort.md), each stage kept
 * as a real biquad N(s)/D(s) with D monic:
 *   high-pass   s² / (s² + ω1 s/Q1 + ω1²)
 *   low-pass    ω2² / (s² + ω2 s/Q2 + ω2²)
 *   transition  K ω4² (1 + s/ω3) / (s² + ω4 s/Q4 + ω4²)
 *   step        (s² + ω5 s/Q5 + ω5²) / (s² + ω6 s/Q6 + ω6²)   [= the ISO form times (ω5/ω6)²]
 *
 * Digital (docs/comfort.md, "Digital weighting filters"): one second-order
 * section per stage.  Every analog pole and finite zero r maps to z = e^{rT}
 * (T = 1/fs), so resonance frequencies and dampings are exact at every rate.
 * For real-coefficient factors the magnitude error of that mapping is even in
 * θ = 2πf/fs; its θ² coefficient per root is D(rT) = Re[E² + E − 1/u²],
 * E = 1/(e^u − 1), u = rT, ≈ −1/12 for |u| ≪ 1, so a stage with as many
 * zeros as poles (high-pass, step) is accurate to O(θ⁴) by itself, and a
 * stage with excess poles (transition: 1, low-pass: 2) gets that many extra
 * zeros chosen so that the θ² term of its error vanishes; the low-pass's
 * second degree of freedom makes the cascade's magnitude equal the analog one
 * at fs/2.  Gains match the analog in the low-frequency limit (DC, or the s²
 * asymptote of the high-pass).  Finally a one-sample delay: the mapping leads
 * the analog phase by about a sample.  sky_wfilter_create checks the result
 * against ISO 8041 Table 5 over 0 < f < fs/2.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include "internal.h"
#include "skytrain/weighting.h"

#define PI 3.14159265358979323846
#define SQRT1_2 0.70710678118654752440

/* ------------------------------------------------------------------ tables */

/* ISO 8041-1 Table 3 (comfort.md): f5 = f6 = 0 stands for ∞ (no step). */
typedef struct wdef {
    double f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K;
} wdef;

static const wdef TABLE[5] = {
    [SKY_W_B] = {0.4, 100, 16, 16, 0.55, 2.5, 0.9, 4, 0.95, 1.024},
    [SKY_W_C] = {0.4, 100, 8, 8, 0.63, 0, 0, 0, 0, 1},
    [SKY_W_D] = {0.4, 100, 2, 2, 0.63, 0, 0, 0, 0, 1},
    [SKY_W_K] = {0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1},
};

static const char *const NAMES[5] = {"none", "wb", "wc", "wd", "wk"};

const char *sky_weighting_name(sky_weighting w)
{
    return (unsigned)w < 5 ? NAMES[w] : "unknown";
}

int sky_weighting_parse(const char *s)
{
    if (!s) return -1;
    for (int i = 0; i < 5; i++) {
        const char *a = s, *b = NAMES[i];
        while (*a && *b && (*a == *b || *a - 'A' + 'a' == *b)) { a++; b++; }
        if (!*a && !*b) return i;
    }
    return -1;
}

/* ---------------------------------------------------------- analog stages */

enum { ST_HP, ST_LP, ST_TR, ST_STEP };

typedef struct astage {
    int kind;
    double n2, n1, n0;   /* numerator n2 s² + n1 s + n0     */
    double d1, d0;       /* denominator s² + d1 s + d0      */
} astage;

static int is_iso(sky_weighting w) { return w >= SKY_W_B && w <= SKY_W_K; }

/* The stages of an ISO weighting, in cascade order; returns their number. */
static size_t analog_stages(sky_weighting w, astage st[4])
{
    const wdef *t = &TABLE[w];
    double w1 = 2 * PI * t->f1, w2 = 2 * PI * t->f2, w3 = 2 * PI * t->f3, w4 = 2 * PI * t->f4;
    size_t n = 0;
    st[n++] = (astage){ST_HP, 1, 0, 0, w1 / SQRT1_2, w1 * w1};
    st[n++] = (astage){ST_TR, 0, t->K * w4 * w4 / w3, t->K * w4 * w4, w4 / t->Q4, w4 * w4};
    if (t->f5 > 0) {
        double w5 = 2 * PI * t->f5, w6 = 2 * PI * t->f6;
        st[n++] = (astage){ST_STEP, 1, w5 / t->Q5, w5 * w5, w6 / t->Q6, w6 * w6};
    }
    st[n++] = (astage){ST_LP, 0, 0, w2 * w2, w2 / SQRT1_2, w2 * w2};
    return n;
}

static double complex astage_eval(const astage *s, double om)
{
    double complex num = (s->n0 - s->n2 * om * om) + I * (s->n1 * om);
    double complex den = (s->d0 - om * om) + I * (s->d1 * om);
    return num / den;
}

double complex sky_weighting_eval(sky_weighting w, double f)
{
    if (!isfinite(f) || (unsigned)w > SKY_W_K) return NAN;
    if (w == SKY_W_NONE) return 1.0;
    astage st[4];
    size_t n = analog_stages(w, st);
    double om = 2 * PI * f;
    double complex h = 1.0;
    for (size_t k = 0; k < n; k++) h *= astage_eval(&st[k], om);
    return h;
}

double sky_weighting_mag2(sky_weighting w, double f)
{
    if (!isfinite(f) || (unsigned)w > SKY_W_K) return NAN;
    if (w == SKY_W_NONE) return 1.0;
    astage st[4];
    size_t n = analog_stages(w, st);
    double om = 2 * PI * f, m = 1.0;
    for (size_t k = 0; k < n; k++) {
        const astage *s = &st[k];
        double nr = s->n0 - s->n2 * om * om, ni = s->n1 * om;
        double dr = s->d0 - om * om, di = s->d1 * om;
        /* |num|²/|den|² from the squares (the hot path of every RMS
         * integral); hypot where a square would leave the range of a double */
        double n2 = nr * nr + ni * ni, d2 = dr * dr + di * di;
        if (isfinite(n2) && isfinite(d2) && n2 > 1e-290 && d2 > 1e-290) {
            m *= n2 / d2;
        } else {
            double r = hypot(nr, ni) / hypot(dr, di);
            m *= r * r;
        }
    }
    return m;
}

double sky_sperling_B(double f, int lateral)
{
    if (!isfinite(f)) return NAN;
    double f2 = f * f;
    double num = 1.911 * f2 + (0.25 * f2) * (0.25 * f2);
    double a = 1 - 0.277 * f2, b = 1.563 * f - 0.0368 * f2 * f;
    double bz = 0.588 * sqrt(num / (a * a + b * b));
    return lateral ? 1.25 * bz : bz;
}

/* -------------------------------------------------------------- tolerances */

/* ISO 8041-1 Table 4 transition frequencies of the whole-body weightings. */
#define FT1 0.25118864315095801   /* 10^-0.6 */
#define FT2 0.63095734448019325   /* 10^-0.2 */
#define FT3 63.095734448019325    /* 10^1.8  */
#define FT4 158.48931924611135    /* 10^2.2  */

void sky_weighting_tolerance(double f, double *lower, double *upper)
{
    double lo = -1.0, hi = 0.26;
    if (f >= FT2 && f <= FT3) { lo = -0.11; hi = 0.12; }
    else if ((f > FT1 && f < FT2) || (f > FT3 && f < FT4)) lo = -0.21;
    if (lower) *lower = lo;
    if (upper) *upper = hi;
}

/* -------------------------------------------------------- digital factors */

/* e^v − 1 for complex v, accurate for small |v|. */
static double complex cexpm1(double complex v)
{
    double x = creal(v), y = cimag(v), s = sin(0.5 * y);
    return (expm1(x) * cos(y) - 2 * s * s) + I * (exp(x) * sin(y));
}

/* θ² coefficient of ln|e^{jθ} − e^u|² − ln|jω − u/T|² (θ = ωT): the
 * magnitude error the mapping z = e^{rT} makes on one root r = u/T. */
static double root_c2(double complex u)
{
    if (cabs(u) < 0.1) {
        double complex u2 = u * u;
        return creal(-1.0 / 12 + u2 / 240 - u2 * u2 / 6048);   /* error O(|u|⁶/10⁵) */
    }
    double complex e = 1.0 / cexpm1(u);
    return creal(e * e + e - 1.0 / (u * u));
}

/* The roots of s² + d1 s + d0 (u = root·T). */
static void quad_roots(double d1, double d0, double T, double complex u[2])
{
    double disc = d1 * d1 - 4 * d0;
    if (disc < 0) {
        double re = -0.5 * d1, im = 0.5 * sqrt(-disc);
        u[0] = (re + I * im) * T;
        u[1] = (re - I * im) * T;
    } else {
        double q = -0.5 * (d1 + copysign(sqrt(disc), d1));
        double r1 = q, r2 = q != 0 ? d0 / q : 0;
        u[0] = r1 * T;
        u[1] = r2 * T;
    }
}

/* One second-order section: b, a for the recursion; for the response, the
 * gain, the poles e^{up}, and zeros either mapped (e^{uz}) or given directly
 * (zd: the extra zeros, far from z = 1). */
typedef struct section {
    double b[3], a[3];
    double gain;
    double complex up[2];
    double complex uz[2];
    size_t nuz;
    double complex zd[2];
    size_t nzd;
    double s1, s2;      /* transposed direct form II state */
    double dc;          /* steady-state gain for prime()   */
} section;

struct sky_wfilter {
    sky_weighting w;
    double fs;
    size_t ns;
    section sec[4];
    size_t delay;
    double dstate;
    double worst, worst_f;
};

/* 1 − z e^{−jθ} for z = e^u, accurate near z = 1. */
static double complex mapped_factor(double complex u, double th)
{
    return -cexpm1(u - I * th);
}

static double complex section_response(const section *s, double th)
{
    double complex h = s->gain;
    double complex ejt = cexp(-I * th);
    for (size_t i = 0; i < s->nuz; i++) h *= mapped_factor(s->uz[i], th);
    for (size_t i = 0; i < s->nzd; i++) h *= 1.0 - s->zd[i] * ejt;
    h /= mapped_factor(s->up[0], th) * mapped_factor(s->up[1], th);
    return h;
}

/* Monic polynomial in z⁻¹ from roots: mapped (e^u) then direct ones. */
static void roots_poly(const double complex *uz, size_t nuz, const double complex *zd, size_t nzd, double p[3])
{
    double complex c[3] = {1, 0, 0};
    size_t deg = 0;
    for (size_t i = 0; i < nuz + nzd; i++) {
        double complex z = i < nuz ? cexp(uz[i]) : zd[i - nuz];
        for (size_t k = deg + 1; k > 0; k--) c[k] -= z * c[k - 1];
        deg++;
    }
    for (int k = 0; k < 3; k++) p[k] = creal(c[k]);
}

/* |1 − e^u|² products, accurately. */
static double one_minus_mapped2(double complex u) { double complex e = cexpm1(u); return creal(e * conj(e)); }

/* Design one section from its analog stage; extra[] are the direct zeros. */
static void design_section(const astage *st, double T, const double complex *extra, size_t nextra, section *s)
{
    memset(s, 0, sizeof *s);
    quad_roots(st->d1, st->d0, T, s->up);
    if (st->n2 != 0) {                         /* HP: s², step: s² + n1 s + n0 */
        if (st->n1 == 0 && st->n0 == 0) { s->uz[0] = s->uz[1] = 0; }
        else quad_roots(st->n1 / st->n2, st->n0 / st->n2, T, s->uz);
        s->nuz = 2;
    } else if (st->n1 != 0) {                  /* transition: zero at −n0/n1 */
        s->uz[0] = -st->n0 / st->n1 * T;
        s->nuz = 1;
    }
    for (size_t i = 0; i < nextra; i++) s->zd[s->nzd++] = extra[i];
    roots_poly(s->up, 2, NULL, 0, s->a);
    double nb[3];
    roots_poly(s->uz, s->nuz, s->zd, s->nzd, nb);
    /* gain from the low-frequency limit */
    double pole1 = sqrt(one_minus_mapped2(s->up[0]) * one_minus_mapped2(s->up[1]));  /* Π(1 − p) > 0 */
    if (st->kind == ST_HP) {
        /* H_a → s²/d0, H_d → g (jθ)²/Π(1 − p) */
        s->gain = pole1 / (T * T * st->d0);
        s->dc = 0;
    } else {
        double zer = 1.0;
        for (size_t i = 0; i < s->nuz; i++) zer *= cabs(cexpm1(s->uz[i]));
        for (size_t i = 0; i < s->nzd; i++) zer *= cabs(1.0 - s->zd[i]);
        double hdc = st->n0 / st->d0;
        s->gain = hdc * pole1 / zer;
        s->dc = hdc;
    }
    for (int k = 0; k < 3; k++) s->b[k] = s->gain * nb[k];
    if (st->kind == ST_HP) { s->b[1] = -2 * s->b[0]; s->b[2] = s->b[0]; }   /* exact DC zero */
}

/* θ² coefficient of the stage's magnitude error from its mapped roots. */
static double stage_c2(const astage *st, double T)
{
    double complex up[2], uz[2];
    quad_roots(st->d1, st->d0, T, up);
    double c = -root_c2(up[0]) - root_c2(up[1]);
    if (st->n2 != 0) {
        if (st->n1 == 0 && st->n0 == 0) c += 2 * root_c2(0);
        else { quad_roots(st->n1 / st->n2, st->n0 / st->n2, T, uz); c += root_c2(uz[0]) + root_c2(uz[1]); }
    } else if (st->n1 != 0) {
        c += root_c2(-st->n0 / st->n1 * T);
    }
    return c;
}

double sky_wfilter_min_rate(sky_weighting w)
{
    if (is_iso(w)) return 2 * TABLE[w].f2;
    return w == SKY_W_NONE ? 0.0 : NAN;
}

/* Check against Table 5 on a dense grid over 0 < f < fs/2. */
static void check(sky_wfilter *f)
{
    double fn = 0.5 * f->fs, worst = 0, at = 0;
    const size_t NLOG = 2400, NLIN = 1200;
    for (size_t k = 0; k < NLOG + NLIN; k++) {
        double fr = k < NLOG ? 0.01 * pow(fn / 0.01, (double)k / (NLOG - 1))
                             : fn * (double)(k - NLOG + 1) / (double)NLIN;
        if (fr > fn) fr = fn;
        double r = cabs(sky_wfilter_response(f, fr)) / sqrt(sky_weighting_mag2(f->w, fr)) - 1;
        double lo, hi;
        sky_weighting_tolerance(fr, &lo, &hi);
        double use = r >= 0 ? r / hi : r / lo;
        if (!(use <= worst)) { worst = use; at = fr; }
    }
    f->worst = worst;
    f->worst_f = at;
}

int sky_wfilter_create(sky_weighting w, double fs, sky_wfilter **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "no place for the weighting filter");
    *out = NULL;
    if ((unsigned)w > SKY_W_K) return sky_fail(err, SKY_EINVAL, "unknown weighting %d", (int)w);
    if (!isfinite(fs) || !(fs > 0))
        return sky_fail(err, SKY_EINVAL, "sample rate must be a finite number > 0 Hz (got %g)", fs);
    if (is_iso(w)) {
        double fmin = sky_wfilter_min_rate(w);
        /* within 1e-9 of it is the rate: a rate read back from printed times
         * (comfort of simulate --track's 200 Hz record gave 199.99999999999997) */
        if (fs < fmin * (1 - 1e-9))
            return sky_fail(err, SKY_EINVAL,
                            "%s filter needs a sample rate of at least %g Hz (2 x its %g Hz band limit, so "
                            "that it stays within the ISO 8041 tolerances up to fs/2); got %g Hz",
                            sky_weighting_name(w), fmin, TABLE[w].f2, fs);
        if (fs > SKY_WFILTER_MAX_RATE)
            return sky_fail(err, SKY_EINVAL,
                            "%s filter: sample rate %g Hz is above %g Hz, where rounding in the "
                            "recursion grows too large (it grows as fs^2); resample the signal", sky_weighting_name(w), fs,
                            SKY_WFILTER_MAX_RATE);
    }
    sky_wfilter *f = sky_calloc(1, sizeof *f);
    if (!f) return sky_fail(err, SKY_ENOMEM, "out of memory for the %s filter", sky_weighting_name(w));
    f->w = w;
    f->fs = fs;
    if (w == SKY_W_NONE) { *out = f; return SKY_OK; }

    double T = 1.0 / fs, fn = 0.5 * fs;
    astage st[4];
    size_t n = analog_stages(w, st);
    size_t ilp = n - 1;
    /* every stage but the low-pass */
    for (size_t k = 0; k < ilp; k++) {
        double complex extra[1];
        size_t ne = 0;
        if (st[k].kind == ST_TR) {
            /* one extra zero −β: its θ² term −β/(1+β)² cancels the stage's c */
            double c = stage_c2(&st[k], T);
            double beta = c < 0.25 ? 2 * c / ((1 - 2 * c) + sqrt(1 - 4 * c)) : 1.0;
            extra[ne++] = -beta;
        }
        design_section(&st[k], T, extra, ne, &f->sec[k]);
    }
    /* the low-pass: numerator 1 + s z⁻¹ + p z⁻² with θ² term −[s(1+p)+4p]/(1+s+p)² = −c
     * and |N(−1)|/|N(1)| = ρ so that the cascade matches |W| at fs/2 */
    double c = stage_c2(&st[ilp], T);
    double complex others = 1.0;
    for (size_t k = 0; k < ilp; k++) others *= section_response(&f->sec[k], PI);
    double complex up[2];
    quad_roots(st[ilp].d1, st[ilp].d0, T, up);
    double aN = cabs((1.0 + cexp(up[0])) * (1.0 + cexp(up[1])));     /* |A(−1)| */
    double a1 = sqrt(one_minus_mapped2(up[0]) * one_minus_mapped2(up[1]));  /* |A(1)| */
    double rho = sqrt(sky_weighting_mag2(w, fn)) / cabs(others) * aN / a1;
    double qa = 0.25 * (1 - rho * rho) - c, disc = (1 + rho) * (1 + rho) + 4 * qa;
    if (!(disc >= 0) || !isfinite(rho)) {
        sky_free(f);
        return sky_fail(err, SKY_EDOMAIN, "%s filter at %g Hz: no low-pass section meets the design conditions",
                        sky_weighting_name(w), fs);
    }
    double q = 4 / ((1 + rho) + sqrt(disc));
    double p = q * (1 + rho) / 2 - 1, s = q * (1 - rho) / 2;
    /* its zeros, for the factored response */
    double complex zl[2];
    double dd = s * s - 4 * p;
    if (dd >= 0) {
        double qq = -0.5 * (s + copysign(sqrt(dd), s));
        zl[0] = qq;
        zl[1] = qq != 0 ? p / qq : 0;
    } else {
        zl[0] = -0.5 * s + I * 0.5 * sqrt(-dd);
        zl[1] = conj(zl[0]);
    }
    /* roots of z² + s z + p are the zeros of 1 + s z⁻¹ + p z⁻²; as factors (1 − z_i z⁻¹) */
    design_section(&st[ilp], T, zl, 2, &f->sec[ilp]);
    f->ns = n;
    f->delay = 1;
    check(f);
    if (!(f->worst <= 1)) {
        double wf = f->worst_f, r = cabs(sky_wfilter_response(f, wf)) / sqrt(sky_weighting_mag2(w, wf)) - 1;
        sky_free(f);
        return sky_fail(err, SKY_EDOMAIN, "%s filter at %g Hz deviates %+.1f %% from the analog weighting at "
                        "%.4g Hz, outside the ISO 8041 tolerance", sky_weighting_name(w), fs, 100 * r, wf);
    }
    *out = f;
    return SKY_OK;
}

void sky_wfilter_destroy(sky_wfilter *f) { sky_free(f); }

void sky_wfilter_reset(sky_wfilter *f)
{
    if (!f) return;
    for (size_t k = 0; k < f->ns; k++) f->sec[k].s1 = f->sec[k].s2 = 0;
    f->dstate = 0;
}

void sky_wfilter_prime(sky_wfilter *f, double x0)
{
    if (!f) return;
    double u = x0;
    for (size_t k = 0; k < f->ns; k++) {
        section *s = &f->sec[k];
        double y = s->dc * u;
        s->s2 = s->b[2] * u - s->a[2] * y;
        s->s1 = s->b[1] * u - s->a[1] * y + s->s2;
        u = y;
    }
    f->dstate = u;
}

void sky_wfilter_run(sky_wfilter *f, const double *x, double *y, size_t n)
{
    if (!f || n == 0) return;
    if (y != x) memmove(y, x, n * sizeof *y);
    for (size_t k = 0; k < f->ns; k++) {
        section *s = &f->sec[k];
        const double b0 = s->b[0], b1 = s->b[1], b2 = s->b[2], a1 = s->a[1], a2 = s->a[2];
        double s1 = s->s1, s2 = s->s2;
        for (size_t i = 0; i < n; i++) {
            double in = y[i], o = b0 * in + s1;
            s1 = b1 * in - a1 * o + s2;
            s2 = b2 * in - a2 * o;
            y[i] = o;
        }
        s->s1 = s1;
        s->s2 = s2;
    }
    if (f->delay) {
        double d = f->dstate;
        for (size_t i = 0; i < n; i++) { double t = y[i]; y[i] = d; d = t; }
        f->dstate = d;
    }
}

double complex sky_wfilter_response(const sky_wfilter *f, double freq)
{
    if (!f || !isfinite(freq)) return NAN;
    double th = 2 * PI * freq / f->fs;
    double complex h = 1.0;
    for (size_t k = 0; k < f->ns; k++) h *= section_response(&f->sec[k], th);
    if (f->delay) h *= cexp(-I * th * (double)f->delay);
    return h;
}

sky_weighting sky_wfilter_weighting(const sky_wfilter *f) { return f->w; }
double sky_wfilter_rate(const sky_wfilter *f) { return f->fs; }

double sky_wfilter_worst(const sky_wfilter *f, double *at_hz)
{
    if (at_hz) *at_hz = f->worst_f;
    return f->worst;
}

size_t sky_wfilter_nsections(const sky_wfilter *f) { return f->ns; }
size_t sky_wfilter_delay(const sky_wfilter *f) { return f->delay; }

int sky_wfilter_section(const sky_wfilter *f, size_t k, double b[3], double a[3])
{
    if (!f || k >= f->ns) return SKY_EINVAL;
    for (int i = 0; i < 3; i++) { b[i] = f->sec[k].b[i]; a[i] = f->sec[k].a[i]; }
    return SKY_OK;
}

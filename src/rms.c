#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define PI 3.14159265358979323846

int sky_quantity_gain(sky_quantity q, double *gain, sky_error *err)
{
    switch (q) {
    case SKY_Q_VERTICAL: *gain = 2.0; return SKY_OK;   /* two independent tracks: G_Δ = 2 G_v */
    case SKY_Q_CROSSLEVEL: *gain = 1.0; return SKY_OK;
    default:
        return sky_fail(err, SKY_EINVAL,
                        "%s %s spectrum does not roll the bogie: use a vertical or cross-level spectrum",
                        strchr("aeiou", sky_quantity_name(q)[0]) ? "an" : "a", sky_quantity_name(q));
    }
}

int sky_track_input_init(sky_track_input *in, const sky_spectrum *s, sky_error *err)
{
    memset(in, 0, sizeof *in);
    in->axle_spacing = 2.0;
    in->bogie_spacing = 6.0;
    in->periodic = SKY_PERIODIC_NONE;
    in->spectrum = s;
    if (!s) return SKY_OK;
    sky_spectrum_band(s, &in->nmin, &in->nmax);
    return sky_quantity_gain(sky_spectrum_quantity(s), &in->gain, err);
}

double sky_geo_filter2(double n, double La, double Lb)
{
    double f = 1.0;
    if (La > 0) { double c = cos(PI * n * La); f *= c * c; }
    if (Lb > 0) { double c = cos(PI * n * Lb); f *= c * c; }
    return f;
}

/* ---- the integrand: the NOUT output variances' densities ------------------ */

/* Outputs: acc, phi, yc, acc_wd, Sperling's ∫B_y²G_a, acc_w. */
enum { NOUT = 6 };

typedef struct integrand {
    sky_response r[3];          /* acc, phi, yc from β */
    double v;                   /* speed: f = v n      */
    const sky_spectrum *s;
    double scale;               /* gain / (2a)²        */
    double La, Lb;
    sky_weighting w;            /* for acc_w           */
    int precise;                /* light damping: see eval_f */
    double k, omega0;           /* 2π v, ω0            */
} integrand;

static double mag2(double complex h) { return creal(h) * creal(h) + cimag(h) * cimag(h); }

/* The comfort densities from the three |H|²·W in out[0..2], at f. */
static void weights(sky_weighting w, double f, double out[NOUT])
{
    double by = sky_sperling_B(f, 1);
    out[3] = out[0] * sky_weighting_mag2(SKY_W_D, f);
    out[4] = out[0] * by * by;
    out[5] = w == SKY_W_NONE ? out[0] : out[0] * sky_weighting_mag2(w, f);
}

/* The densities at temporal frequency f for an input power W (β² per unit). */
static void densities(const sky_response r[3], sky_weighting w, double f, double W, double out[NOUT])
{
    double om = 2 * PI * f;
    for (int c = 0; c < 3; c++) out[c] = mag2(sky_response_eval(&r[c], om)) * W;
    weights(w, f, out);
}

/* Below this damping ratio the resonance peak (relative width ~D) is
 * integrated with the denominator evaluated as a smooth function of n. */
#define LIGHT_DAMPING 1e-3

static void eval_f(const integrand *f, double n, double out[NOUT])
{
    double W = f->scale * sky_spectrum_eval(f->s, n) * sky_geo_filter2(n, f->La, f->Lb);
    if (!f->precise) {
        densities(f->r, f->w, f->v * n, W, out);
        return;
    }
    /* Light damping: ω = 2π v n rounded to a double jitters by ε ω, which
     * near the peak changes |H|² by ~ε/D relative; that noise, not the rule,
     * would stop the quadrature from reaching its tolerance.  Here
     * ω0 − ω = fma(−k, n, ω0) (one rounding, relative to itself) and
     * ω0² − ω² = (ω0 − ω)(ω0 + ω), so the integrand is smooth in n. */
    double om = f->k * n, x = om * om;
    double u = fma(-f->k, n, f->omega0) * (f->omega0 + om);
    for (int c = 0; c < 3; c++) {
        const sky_response *r = &f->r[c];
        double t = r->n0 + r->n2 * x, q = r->n1 * om, cd = r->c1 * om;
        double den = u * u + cd * cd;
        double h2 = den > 0 ? (t * t + q * q) / den : (t == 0 && q == 0 ? r->n2 * r->n2 : INFINITY);
        out[c] = (r->acc ? x * x : 1.0) * h2 * W;
    }
    weights(f->w, f->v * n, out);
}

/* The NOUT densities at each node, for sky_quad_adaptive. */
static int eval_nodes(void *ctx, const double *x, size_t count, double *out, sky_error *err)
{
    (void)err;
    for (size_t k = 0; k < count; k++) eval_f(ctx, x[k], out + k * NOUT);
    return SKY_OK;
}

/* Bisections beyond the initial panels (one per breakpoint interval). */
enum { MAX_PANELS = 40000 };

/* Globally adaptive Gauss–Kronrod (sky_quad_adaptive) until every output
 * meets rtol. */
static int integrate(const integrand *f, const double *brk, size_t nbrk, double rtol, double total[NOUT],
                     sky_error *err)
{
    return sky_quad_adaptive(eval_nodes, (void *)f, NOUT, brk, nbrk, rtol, MAX_PANELS, total, err);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int check_spacings(double La, double Lb, sky_error *err)
{
    if (!(La >= 0) || !isfinite(La)) return sky_fail(err, SKY_EINVAL, "axle spacing must be >= 0 m (got %g)", La);
    if (!(Lb >= 0) || !isfinite(Lb)) return sky_fail(err, SKY_EINVAL, "bogie spacing must be >= 0 m (got %g)", Lb);
    return SKY_OK;
}

static int responses(const sky_derived *d, sky_response r[3], sky_error *err)
{
    const sky_output outs[3] = {SKY_OUT_ACC, SKY_OUT_PHI, SKY_OUT_YC};
    for (int c = 0; c < 3; c++) {
        int rc = sky_response_init(&r[c], d, SKY_IN_BETA, outs[c], err);
        if (rc) return rc;
    }
    return SKY_OK;
}

static void add_line(const sky_derived *d, const sky_response r[3], sky_weighting w, double La,
                     double Lb, const sky_params *p, double var[NOUT])
{
    double g = sky_geo_filter2(1.0 / p->wavelength, La, Lb) * d->beta0 * d->beta0 / 2.0, v[NOUT];
    densities(r, w, d->f_exc, g, v);
    for (int c = 0; c < NOUT; c++) var[c] += v[c];
}

double sky_wz(double integral)
{
    double t = 2e4 * integral;
    return isfinite(t) || !isfinite(integral) ? pow(t, 0.15) : pow(2e4, 0.15) * pow(integral, 0.15);
}

/* An RMS below SKY_RMS_TINY has a variance near the subnormal doubles,
 * whose digits it loses (g = 1e308 made rms_phi 4.4e-158 rad, wrong from the
 * 8th digit in map and the 10th here: the soak's seed 1, case 2237): refused,
 * as map refuses it. */
static int tiny_check(const double var[NOUT], sky_error *err)
{
    static const char *const name[NOUT] = {"rms_acc", "rms_phi", "rms_y", "rms_acc_wd", "wz", "rms_acc_w"};
    static const char *const unit[NOUT] = {"m/s^2", "rad", "m", "m/s^2", "", "m/s^2"};
    for (int c = 0; c < NOUT; c++)
        if (c != 4 && var[c] > 0 && var[c] < SKY_RMS_TINY * SKY_RMS_TINY)
            return sky_fail(err, SKY_ERANGE, "%s = %.3g %s is below %.3g, where its variance nears the end of "
                            "double precision and loses digits: the parameters are beyond what is computed "
                            "accurately", name[c], sqrt(var[c]), unit[c], SKY_RMS_TINY);
    return SKY_OK;
}

static void finish(const double var[NOUT], sky_rms *out)
{
    out->acc = sqrt(var[0]);
    out->phi = sqrt(var[1]);
    out->yc = sqrt(var[2]);
    out->acc_wd = sqrt(var[3]);
    out->wz = sky_wz(var[4]);
    out->acc_w = sqrt(var[5]);
}

int sky_track_input_check(const sky_track_input *in, double *nlo, double *nhi, sky_error *err)
{
    double La = in->axle_spacing, Lb = in->bogie_spacing;
    if (!(La >= 0) || !isfinite(La)) return sky_fail(err, SKY_EINVAL, "axle spacing must be >= 0 m (got %g)", La);
    if (!(Lb >= 0) || !isfinite(Lb)) return sky_fail(err, SKY_EINVAL, "bogie spacing must be >= 0 m (got %g)", Lb);
    if ((unsigned)in->weighting > SKY_W_K) return sky_fail(err, SKY_EINVAL, "unknown weighting %d", (int)in->weighting);
    if ((unsigned)in->periodic > SKY_PERIODIC_ONLY)
        return sky_fail(err, SKY_EINVAL, "unknown periodic mode %d", (int)in->periodic);
    if (in->periodic == SKY_PERIODIC_ONLY) return SKY_OK;
    if (!in->spectrum) return sky_fail(err, SKY_EINVAL, "no spectrum given");
    if (!(in->nmin > 0) || !(in->nmax > in->nmin) || !isfinite(in->nmax))
        return sky_fail(err, SKY_EINVAL, "band %g..%g cycles/m must satisfy 0 < nmin < nmax", in->nmin, in->nmax);
    if (!(in->gain > 0) || !isfinite(in->gain))
        return sky_fail(err, SKY_EINVAL, "spectrum gain must be > 0 (got %g)", in->gain);
    double dlo, dhi;
    sky_spectrum_domain(in->spectrum, &dlo, &dhi);
    if (in->nmin < dlo * (1 - 1e-12) || in->nmax > dhi * (1 + 1e-12))
        return sky_fail(err, SKY_EINVAL,
                        "band %g..%g cycles/m (wavelengths %g..%g m) reaches outside spectrum '%s', "
                        "defined for %g..%g cycles/m only",
                        in->nmin, in->nmax, 1 / in->nmax, 1 / in->nmin, sky_spectrum_name(in->spectrum), dlo, dhi);
    *nlo = fmax(in->nmin, dlo);
    *nhi = fmin(in->nmax, dhi);
    return SKY_OK;
}

int sky_rms_eval(const sky_params *p, const sky_track_input *in, sky_rms *out, sky_error *err)
{
    sky_derived d;
    int rc = sky_derive(p, &d, err);
    if (rc) return rc;
    double nlo = 0, nhi = 0;
    if ((rc = sky_track_input_check(in, &nlo, &nhi, err))) return rc;
    integrand f;
    if ((rc = responses(&d, f.r, err))) return rc;
    f.w = in->weighting;
    double var[NOUT] = {0};
    if (in->periodic != SKY_PERIODIC_ONLY) {
        /* an undamped resonance inside the band: the integral diverges */
        double nres = d.omega0 / (2 * PI * p->speed);
        if (p->damping == 0 && p->speed > 0 && nres >= nlo && nres <= nhi) {
            out->acc = out->phi = out->yc = out->acc_wd = out->wz = out->acc_w = INFINITY;
            return SKY_OK;
        }
        /* a resonance narrower than the quadrature resolves in double
         * precision (the nodes' own rounding, ε n, against the peak's width
         * D n): refused rather than integrated to a wrong number */
        if (p->damping > 0 && p->damping < SKY_RMS_MIN_DAMPING && p->speed > 0 && nres >= nlo * (1 - 1e-3) &&
            nres <= nhi * (1 + 1e-3))
            return sky_fail(err, SKY_EDOMAIN,
                            "damping D = %g is too light for the RMS integral: the cabin resonance at n = %g "
                            "cycles/m (%g m) lies in the band and its width D n is below what the quadrature "
                            "resolves; use D >= %g, or D = 0 (an infinite RMS)",
                            p->damping, nres, 1 / nres, SKY_RMS_MIN_DAMPING);
        f.v = p->speed;
        f.s = in->spectrum;
        f.scale = in->gain / (4 * p->a * p->a);
        f.La = in->axle_spacing;
        f.Lb = in->bogie_spacing;
        f.precise = p->damping > 0 && p->damping < LIGHT_DAMPING;
        f.k = 2 * PI * p->speed;
        f.omega0 = d.omega0;
        /* breakpoints: 8 per decade, the resonance with its half-power
         * points, and the spectrum's kinks (a table's rows or bin edges), so
         * that every panel integrates a smooth function */
        size_t nk = sky_spectrum_kinks(in->spectrum, NULL, 0), nb = 0;
        double *brk = sky_malloc((256 + nk) * sizeof *brk);
        if (!brk) return sky_fail(err, SKY_ENOMEM, "out of memory for the quadrature");
        brk[nb++] = nlo;
        double step = pow(10.0, 1.0 / 8);
        for (double x = nlo * step; x < nhi && nb < 200; x *= step) brk[nb++] = x;
        if (p->speed > 0) {
            for (int k = -3; k <= 3; k++) {
                double x = nres * (1 + k * fmax(p->damping, 1e-3));
                if (x > nlo && x < nhi) brk[nb++] = x;
            }
            /* light damping: the peak's own scale, nres (1 ± 3^j D), j >= 0,
             * up to the fixed ones above */
            for (double h = p->damping; f.precise && h > 0 && h < 1e-3 && nb + 2 < 250; h *= 3)
                for (int sg = -1; sg <= 1; sg += 2) {
                    double x = nres * (1 + sg * h);
                    if (x > nlo && x < nhi) brk[nb++] = x;
                }
        }
        double *kink = brk + 256;   /* kept only where inside the band */
        sky_spectrum_kinks(in->spectrum, kink, nk);
        for (size_t k = 0; k < nk; k++)
            if (kink[k] > nlo && kink[k] < nhi) brk[nb++] = kink[k];
        brk[nb++] = nhi;
        qsort(brk, nb, sizeof *brk, cmp_double);
        rc = integrate(&f, brk, nb, 1e-12, var, err);
        sky_free(brk);
        if (rc) return rc;
    }
    if (in->periodic != SKY_PERIODIC_NONE)
        add_line(&d, f.r, f.w, in->axle_spacing, in->bogie_spacing, p, var);
    /* the only inf meant is an undamped resonance's (of the spectrum part,
     * returned above, or of the periodic line at D = 0) */
    for (int c = 0; c < NOUT && p->damping > 0; c++)
        if (!isfinite(var[c]))
            return sky_fail(err, SKY_ERANGE,
                            "the RMS response's variance leaves the range of a double (the RMS would exceed "
                            "1.3e154 in its unit): the excitation or the parameters are too large for it");
    if ((rc = tiny_check(var, err))) return rc;
    finish(var, out);
    return SKY_OK;
}

int sky_rms_discrete(const sky_params *p, const double *n, const double *G, size_t count, double dn,
                     double nmin, double nmax, double La, double Lb, sky_weighting w, sky_rms *out,
                     sky_error *err)
{
    sky_derived d;
    int rc = sky_derive(p, &d, err);
    if (rc) return rc;
    if ((rc = check_spacings(La, Lb, err))) return rc;
    if (!(dn > 0)) return sky_fail(err, SKY_EINVAL, "bin width must be > 0 (got %g)", dn);
    sky_response r[3];
    if ((rc = responses(&d, r, err))) return rc;
    if ((unsigned)w > SKY_W_K) return sky_fail(err, SKY_EINVAL, "unknown weighting %d", (int)w);
    double var[NOUT] = {0}, scale = dn / (4 * p->a * p->a), v[NOUT];
    for (size_t k = 0; k < count; k++) {
        if (!(n[k] > 0) || n[k] < nmin || n[k] > nmax) continue;
        densities(r, w, p->speed * n[k], scale * G[k] * sky_geo_filter2(n[k], La, Lb), v);
        for (int c = 0; c < NOUT; c++) var[c] += v[c];
    }
    finish(var, out);
    return SKY_OK;
}

void sky_rms_combine(const sky_rms *a, const sky_rms *b, sky_rms *sum)
{
    /* Wz back to its integral: (Wz / 2·10⁴^0.15)^(1/0.15), no overflow of Wz^(1/0.15) */
    const double w0 = pow(2e4, 0.15);
    double va[NOUT] = {a->acc * a->acc, a->phi * a->phi, a->yc * a->yc, a->acc_wd * a->acc_wd,
                       pow(a->wz / w0, 1 / 0.15), a->acc_w * a->acc_w};
    double vb[NOUT] = {b->acc * b->acc, b->phi * b->phi, b->yc * b->yc, b->acc_wd * b->acc_wd,
                       pow(b->wz / w0, 1 / 0.15), b->acc_w * b->acc_w};
    for (int c = 0; c < NOUT; c++) va[c] += vb[c];
    finish(va, sum);
}

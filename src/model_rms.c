/* skytrain — RMS response of a model to random track irregularities
 * (model.h, "RMS response"; docs/models.md).  For each track quantity the
 * model reads, the output variances' densities G_q(n) |H_q,o(n)|² (and with
 * |Wd(v n)|²) are integrated over the quantity's band by the library's
 * adaptive Gauss–Kronrod (sky_quad_adaptive, as rms.c), all outputs at once;
 * the quantities are independent, so their variances add. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "model_impl.h"

#define PI 3.14159265358979323846

/* Bisections beyond the initial panels, as rms.c. */
enum { MODEL_RMS_MAX_BISECT = 40000 };

void sky_model_excitation_init(sky_model_excitation *x)
{
    if (x) memset(x, 0, sizeof *x);
}

/* The spectrum quantity that fits a model quantity. */
static sky_quantity spectrum_quantity(int q)
{
    switch (q) {
    case SKY_MQ_CROSSLEVEL: return SKY_Q_CROSSLEVEL;
    case SKY_MQ_ALIGNMENT: return SKY_Q_ALIGNMENT;
    default: return SKY_Q_VERTICAL;
    }
}

typedef struct rms_ctx {
    const sky_model *m;
    int q;
    const sky_spectrum *s;
    double v;                 /* speed [m/s]                                 */
    double gain;              /* 2 for a vertical spectrum as crosslevel     */
    size_t no;                /* outputs; the integrand has 2 no values      */
    double *omega;            /* [21]                                        */
    double complex *H;        /* [no × 21]: H_q,o at the nodes, output-major */
    double complex *H0;       /* v = 0: [no × ni] H_o,i(0)                   */
} rms_ctx;

static double mag2(double complex h) { return creal(h) * creal(h) + cimag(h) * cimag(h); }

static int eval_nodes(void *vctx, const double *x, size_t count, double *out, sky_error *err)
{
    rms_ctx *c = vctx;
    const sky_model *m = c->m;
    const size_t no = c->no;
    if (c->v > 0) {
        for (size_t k = 0; k < count; k++) c->omega[k] = 2 * PI * c->v * x[k];
        for (size_t o = 0; o < no; o++) {
            int rc = sky_model_freqresp_quantity(m, (sky_model_quantity)c->q, o, c->v, c->omega, count,
                                                 c->H + o * count, err);
            if (rc) return rc;
        }
    } else {
        /* static: ω = 0, only the undifferentiated inputs, delays e^(−j2πn x_i) */
        for (size_t k = 0; k < count; k++)
            for (size_t o = 0; o < no; o++) {
                double complex h = 0;
                for (size_t i = 0; i < m->ni; i++) {
                    if (m->in[i].quantity != c->q || m->in[i].order != 0) continue;
                    double ph = -2 * PI * x[k] * m->xpos[i];
                    h += CMPLX(cos(ph), sin(ph)) * c->H0[o * m->ni + i];
                }
                c->H[o * count + k] = h;
            }
    }
    for (size_t k = 0; k < count; k++) {
        double G = c->gain * sky_spectrum_eval(c->s, x[k]), wd = sky_weighting_mag2(SKY_W_D, c->v * x[k]);
        for (size_t o = 0; o < no; o++) {
            double d = mag2(c->H[o * count + k]) * G;
            out[k * 2 * no + o] = d;
            out[k * 2 * no + no + o] = d * wd;
        }
    }
    return SKY_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The variances (2 no: plain, then Wd) of quantity q over its band, added to var. */
static int quantity_var(const sky_model *m, const sky_model_excitation *x, int q, double v, const sky_mode *md,
                        double *var, sky_error *err)
{
    const size_t n = m->n, no = m->no, ni = m->ni;
    const sky_spectrum *s = x->spectrum[q];
    double nlo = x->nmin[q], nhi = x->nmax[q];
    const char *qn = sky_model_quantity_name(q);
    if (!(nlo > 0) || !(nhi > nlo) || !isfinite(nhi))
        return sky_fail(err, SKY_EINVAL, "%s: band %g..%g cycles/m must satisfy 0 < nmin < nmax", qn, nlo, nhi);
    double dlo, dhi;
    sky_spectrum_domain(s, &dlo, &dhi);
    if (nlo < dlo * (1 - 1e-12) || nhi > dhi * (1 + 1e-12))
        return sky_fail(err, SKY_EINVAL,
                        "%s: band %g..%g cycles/m (wavelengths %g..%g m) reaches outside spectrum '%s', defined for "
                        "%g..%g cycles/m only", qn, nlo, nhi, 1 / nhi, 1 / nlo, sky_spectrum_name(s), dlo, dhi);
    nlo = fmax(nlo, dlo);
    nhi = fmin(nhi, dhi);
    /* an undamped mode seen in the band: the integral diverges */
    for (size_t k = 0; k < n && v > 0; k++) {
        double im = fabs(cimag(md[k].lambda)), nr = im / (2 * PI * v);
        if (creal(md[k].lambda) == 0 && im > 0 && nr >= nlo && nr <= nhi) {
            for (size_t o = 0; o < 2 * no; o++) var[o] = INFINITY;
            return SKY_OK;
        }
    }
    size_t nk = sky_spectrum_kinks(s, NULL, 0), nb = 0;
    double *brk = sky_malloc((210 + 7 * n + nk) * sizeof *brk);
    double *tot = sky_malloc(2 * no * sizeof *tot), *omega = sky_malloc(21 * sizeof *omega);
    double complex *H = sky_malloc((21 * no + no * ni) * sizeof *H);
    int rc = SKY_OK;
    if (!brk || !tot || !omega || !H) { rc = sky_fail(err, SKY_ENOMEM, "out of memory for the quadrature"); goto out; }
    rms_ctx c = {m, q, s, v, q == SKY_MQ_CROSSLEVEL && sky_spectrum_quantity(s) == SKY_Q_VERTICAL ? 2.0 : 1.0, no,
                 omega, H, H + 21 * no};
    if (v == 0)
        for (size_t o = 0; o < no && !rc; o++)
            for (size_t i = 0; i < ni && !rc; i++)
                if (m->in[i].quantity == q && m->in[i].order == 0) rc = sky_model_freqresp(m, i, o, 0.0, &c.H0[o * ni + i], err);
    if (rc) goto out;
    brk[nb++] = nlo;
    double step = pow(10.0, 1.0 / 8);
    for (double b = nlo * step; b < nhi && nb < 200; b *= step) brk[nb++] = b;
    for (size_t k = 0; k < n && v > 0; k++) {
        double im = cimag(md[k].lambda);
        if (!(im > 0)) continue;
        double nr = im / (2 * PI * v), z = isnan(md[k].zeta) ? 1e-3 : fmax(md[k].zeta, 1e-3);
        for (int j = -3; j <= 3; j++) {
            double b = nr * (1 + j * z);
            if (b > nlo && b < nhi) brk[nb++] = b;
        }
    }
    double *kink = brk + nb;
    sky_spectrum_kinks(s, kink, nk);
    for (size_t k = 0; k < nk; k++)
        if (kink[k] > nlo && kink[k] < nhi) brk[nb++] = kink[k];
    brk[nb++] = nhi;
    qsort(brk, nb, sizeof *brk, cmp_double);
    if ((rc = sky_quad_adaptive(eval_nodes, &c, 2 * no, brk, nb, 1e-12, MODEL_RMS_MAX_BISECT, tot, err))) goto out;
    for (size_t o = 0; o < 2 * no; o++) var[o] += tot[o];
out:
    sky_free(brk);
    sky_free(tot);
    sky_free(omega);
    sky_free(H);
    return rc;
}

int sky_model_rms(const sky_model *m, const sky_model_excitation *x, double speed, double *rms, double *rms_wd,
                  sky_error *err)
{
    if (!m || !x || !rms) return sky_fail(err, SKY_EINVAL, "sky_model_rms: NULL argument");
    if (!(speed >= 0) || !isfinite(speed))
        return sky_fail(err, SKY_EINVAL, "the speed must be finite and >= 0 m/s (got %g)", speed);
    const size_t n = m->n, no = m->no;
    int reads[SKY_MODEL_QUANTITY_COUNT] = {0}, first[SKY_MODEL_QUANTITY_COUNT];
    for (size_t i = m->ni; i-- > 0;)   /* an external input (an actuator) is not excited */
        if ((int)m->in[i].quantity < SKY_MODEL_QUANTITY_COUNT) { reads[m->in[i].quantity] = 1; first[m->in[i].quantity] = (int)i; }
    for (int q = 0; q < SKY_MODEL_QUANTITY_COUNT; q++) {
        const sky_spectrum *s = x->spectrum[q];
        if (reads[q] && !s)
            return sky_fail(err, SKY_EINVAL, "model %s reads %s (input %s) but no %s spectrum is given", m->file,
                            sky_model_quantity_name(q), m->in[first[q]].name, sky_model_quantity_name(q));
        if (s && sky_spectrum_quantity(s) != spectrum_quantity(q) &&
            !(q == SKY_MQ_CROSSLEVEL && sky_spectrum_quantity(s) == SKY_Q_VERTICAL))
            return sky_fail(err, SKY_EINVAL, "spectrum '%s' is %s %s spectrum; %s needs %s %s one", sky_spectrum_name(s),
                            strchr("aeiou", sky_quantity_name(sky_spectrum_quantity(s))[0]) ? "an" : "a",
                            sky_quantity_name(sky_spectrum_quantity(s)), sky_model_quantity_name(q),
                            strchr("aeiou", sky_quantity_name(spectrum_quantity(q))[0]) ? "an" : "a",
                            sky_quantity_name(spectrum_quantity(q)));
    }
    sky_mode *md = sky_malloc(n * sizeof *md);
    double *var = sky_calloc(2 * no, sizeof *var);
    int rc = SKY_OK;
    if (!md || !var) { rc = sky_fail(err, SKY_ENOMEM, "out of memory"); goto out; }
    if ((rc = sky_eig(n, m->A, n, md, NULL, err))) goto out;
    for (size_t k = 0; k < n; k++)
        if (creal(md[k].lambda) > 0) {
            rc = sky_fail(err, SKY_EDOMAIN, "model %s is unstable: eigenvalue %zu of A, %g%+gi 1/s, has a positive "
                          "real part, so it has no stationary RMS response (skytrain modes --model shows them)",
                          m->file, k + 1, creal(md[k].lambda), cimag(md[k].lambda));
            goto out;
        }
    for (int q = 0; q < SKY_MODEL_QUANTITY_COUNT; q++)
        if (reads[q] && (rc = quantity_var(m, x, q, speed, md, var, err))) goto out;
    for (size_t o = 0; o < no; o++) {
        if ((isnan(var[o]) || isnan(var[no + o]))) { rc = sky_fail(err, SKY_ERANGE, "the variance of output %s is not a number", m->out[o].name); goto out; }
        rms[o] = sqrt(var[o]);
        if (rms_wd) rms_wd[o] = sqrt(var[no + o]);
    }
out:
    sky_free(md);
    sky_free(var);
    return rc;
}

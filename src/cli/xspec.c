/* skytrain program — cross-spectra and system identification from measured
 * signals: csd (cross-spectral density and coherence, scipy.signal.csd /
 * coherence) and tfestimate (H1, H2 transfer-function estimates, MATLAB's
 * tfestimate), optionally against the model's transfer function.
 * docs/system-id.md explains them. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

/* ------------------------------------------------------------ shared part */

/* The pair read from FILE, and its Welch estimates (the shared pipeline
 * sky_measure_run through cli_measure: columns by name in any case, units,
 * gaps — the segmentation restarts at every long one —, fs from the step). */
typedef struct xspec {
    sky_measure *m;
    int time;                   /* first column a time: f in Hz, else n in cycles/m */
    size_t nf, nseg;
    const double *freq, *pxx, *pyy;
    const double complex *pxy;
    double *coh;
    const char *xunit, *yunit;  /* the columns' units after conversion ("" for none) */
} xspec;

static void xspec_free(xspec *s)
{
    sky_measure_destroy(s->m);
    free(s->coh);
}

static int xspec_read(const cli *c, const welch_opts *w, const char *path, const char *xname, const char *yname,
                      xspec *s)
{
    memset(s, 0, sizeof *s);
    const char *cols[2] = {xname, yname};
    int rc = cli_measure(c, w, path, SKY_MEASURE_PAIR, cols, 2, 1, &s->m);
    if (rc) return rc;
    s->time = sky_measure_axis(s->m) == SKY_AXIS_TIME;
    s->nf = sky_measure_nfreq(s->m);
    s->nseg = sky_measure_segments(s->m);
    s->freq = sky_measure_freq(s->m);
    s->pxx = sky_measure_psd(s->m, 0);
    s->pyy = sky_measure_psd(s->m, 1);
    s->pxy = sky_measure_csd(s->m);
    s->xunit = sky_measure_unit(s->m, 0);
    s->yunit = sky_measure_unit(s->m, 1);
    if (!(s->coh = malloc(s->nf * sizeof *s->coh))) {
        xspec_free(s);
        return cli_error(c, EXIT_RUNTIME, "out of memory");
    }
    sky_welch_coherence(s->pxx, s->pyy, s->pxy, s->nf, s->coh);
    /* a PSD of exactly 0 leaves the coherence (0/0) and H undefined: say why
     * rather than print nan (a column of zeros, or samples so small that
     * their squares underflow, below about 1e-150) */
    for (size_t k = 0; k < s->nf; k++)
        if (!(s->pxx[k] > 0) || !(s->pyy[k] > 0)) {
            const char *which = !(s->pxx[k] > 0) ? xname : yname;
            int rc0 = cli_error(c, EXIT_USAGE,
                                "%s: the PSD of column '%s' is 0 at %s %g %s: coherence and transfer function are "
                                "undefined there (a column of zeros, or samples so small that their squares "
                                "underflow a double, below about 1e-150: scale the column)",
                                path, which, s->time ? "f =" : "n =", s->freq[k], s->time ? "Hz" : "cycles/m");
            xspec_free(s);
            return rc0;
        }
    return 0;
}

/* The option loop shared by both commands: Welch options, --plot, the two
 * column options (codes a, b into *an, *bn) and, for tfestimate, --model. */
static int xspec_options(cli *c, int argc, char **argv, struct option *opts, welch_opts *w, int a, const char **an,
                         int b, const char **bn, const char **model)
{
    int rc;
    for (int opt; (opt = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {
        if (opt == OPT_PLOT) { c->plot = optarg; continue; }
        if (opt == a) { *an = optarg; continue; }
        if (opt == b) { *bn = optarg; continue; }
        if (opt == OPT_XS_MODEL && model) { *model = optarg; continue; }
        if ((rc = welch_option(c, opt, optarg, w)) >= 0) { if (rc) return rc; continue; }
        if ((rc = cli_common(c, opt, optarg, argv)) >= 0) return rc;
    }
    return -1;
}

/* A column's unit for an axis label: the unit, or "unit of NAME" when the
 * header gives none. */
static void unit_or_name(char *buf, size_t size, const char *unit, const char *name)
{
    if (unit && *unit) snprintf(buf, size, "%s", unit);
    else snprintf(buf, size, "unit of %s", name);
}

static double phase_deg(double complex h) { return atan2(cimag(h) + 0.0, creal(h) + 0.0) * 180.0 / PI; }

/* -------------------------------------------------------------------- csd */

static const char csd_help[] =
    "Usage: skytrain csd FILE --x NAME --y NAME [Welch options] [-o FILE] [--plot FILE]\n"
    "\n"
    "Cross-spectral density and coherence of two signals measured together\n"
    "(docs/system-id.md), equal to scipy.signal.csd and scipy.signal.coherence:\n"
    "  Pxy(f) = c_k avg_segments conj(X) Y / (fs sum w^2)   (scipy's convention),\n"
    "  coherence = |Pxy|^2 / (Pxx Pyy), 0..1 (1: y is x through a linear system).\n"
    "FILE is CSV: a header, then the first column either a distance (m, or a unit:\n"
    "'x [km]', 'x_mm', ...) or a time ('t_s', 'time [s]', 't' in s), uniformly\n"
    "sampled, then signal columns of any unit ('left_mm', 'beta_rad', 'ay').\n"
    "Columns are picked by name, without regard to case; FILE '-' is standard input.\n"
    "Short gaps are interpolated; at a long gap the Welch segments restart and the\n"
    "estimate averages the segments of every piece (docs/profiles.md).\n"
    "\n"
    "CSV out: n_cpm (spatial frequency, cycles/m; f_hz, Hz, when the first column is a\n"
    "time), csd_re, csd_im (one-sided cross-spectral density, [x unit][y unit] per\n"
    "cycle/m or per Hz; a length column is in m, so left/right profiles give\n"
    "m^2/(cycle/m)), coherence (magnitude-squared, dimensionless, 0..1).\n"
    "With --average median, Re and Im are medians taken separately, as scipy does, and\n"
    "the coherence is formed from the median estimates.\n"
    "\n"
    "  --x NAME           the first signal (the conjugated one)\n"
    "  --y NAME           the second signal\n"
    WELCH_HELP
    "  -o FILE            write the CSV there (atomically)       [standard output]\n"
    "  --plot FILE        |Pxy| and coherence over frequency: .png .svg .pdf\n"
    "\n"
    "Left/right coherence of a profile tells whether the 'two independent rails'\n"
    "assumption behind G_D = 2 G_v holds (coherence near 0).\n"
    "\n"
    "Example:  skytrain csd profile.csv --x left --y right --nperseg 1024 -o lr.csv\n\n";

int cmd_csd(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {WELCH_OPTIONS, {"plot", required_argument, NULL, OPT_PLOT},
                                 {"x", required_argument, NULL, OPT_XS_X}, {"y", required_argument, NULL, OPT_XS_Y},
                                 {0, 0, 0, 0}};
    cli_init(&c, "csd", csd_help, own, opts);
    welch_opts w = {0};
    w.cfg = sky_welch_default();
    const char *xn = NULL, *yn = NULL;
    int rc = xspec_options(&c, argc, argv, opts, &w, OPT_XS_X, &xn, OPT_XS_Y, &yn, NULL);
    if (rc >= 0) return rc;
    if (optind >= argc) return cli_error(&c, EXIT_USAGE, "needs a FILE.csv (see skytrain csd --help)");
    const char *path = argv[optind++];
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (!xn || !yn) return cli_error(&c, EXIT_USAGE, "needs --x NAME and --y NAME (the two signal columns)");
    if (c.plot && (rc = cli_check_plot_path(&c, c.plot))) return rc;
    xspec s;
    if ((rc = xspec_read(&c, &w, path, xn, yn, &s))) return rc;
    sky_atomic_file *f;
    if (!(rc = cli_open_output(&c, &f))) {
        FILE *o = sky_atomic_stream(f);
        fprintf(o, "%s,csd_re,csd_im,coherence\n", s.time ? "f_hz" : "n_cpm");
        for (size_t k = 0; k < s.nf; k++) {
            double row[4] = {s.freq[k], creal(s.pxy[k]) + 0.0, cimag(s.pxy[k]) + 0.0, s.coh[k]};
            for (int i = 0; i < 4; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
            fputc('\n', o);
        }
        rc = cli_commit_output(&c, f);
    }
    if (!rc && c.plot) {
        double *mag = malloc(s.nf * sizeof *mag);
        if (!mag) {
            rc = cli_error(&c, EXIT_RUNTIME, "out of memory");
        } else {
            for (size_t k = 0; k < s.nf; k++) mag[k] = cabs(s.pxy[k]);
            char xl[64], yl[200], title[160], ux[72], uy[72];
            unit_or_name(ux, sizeof ux, s.xunit, xn);
            unit_or_name(uy, sizeof uy, s.yunit, yn);
            snprintf(xl, sizeof xl, "%s", s.time ? "frequency f [Hz]" : "spatial frequency n [cycles/m]");
            snprintf(yl, sizeof yl, "|Pxy| [%s·%s/%s]", ux, uy, s.time ? "Hz" : "(cycle/m)");
            snprintf(title, sizeof title, "Cross-spectral density of %s and %s (%zu segments)", xn, yn, s.nseg);
            sky_plot_series sm = {s.freq + 1, mag + 1, s.nf - 1, NULL}, sc = {s.freq + 1, s.coh + 1, s.nf - 1, NULL};
            sky_plot_panel pan[2] = {
                {xl, yl, title, 1, 1, NAN, NAN, NAN, NAN, &sm, 1, 0, 0},
                {xl, "coherence [-]", NULL, 1, 0, NAN, NAN, 0, 1, &sc, 1, 0, 0},
            };
            rc = cli_plot(&c, c.plot, pan, 2);
            free(mag);
        }
    }
    xspec_free(&s);
    return rc;
}

/* ------------------------------------------------------------- tfestimate */

static const char tfestimate_help[] =
    "Usage: skytrain tfestimate FILE --input NAME --output NAME [Welch options]\n"
    "                           [--model IN:OUT] [-o FILE] [--plot FILE] [model options]\n"
    "\n"
    "Transfer-function estimates from a measured input/output pair (docs/system-id.md),\n"
    "as MATLAB's tfestimate, from Welch cross-spectra (skytrain csd):\n"
    "  H1 = Pxy / Pxx   (x = input, y = output; unbiased by noise on the output),\n"
    "  H2 = Pyy / Pyx   (Pyx = conj(Pxy); unbiased by noise on the input),\n"
    "H2/H1 = 1/coherence, so the two agree where the coherence is near 1.\n"
    "FILE is CSV as for skytrain csd: the first column a time (t_s, Hz out) or a\n"
    "distance (m, cycles/m out), then signal columns picked by name (any case).\n"
    "\n"
    "CSV out: f_hz (Hz; n_cpm, cycles/m, for a distance column), h1_re, h1_im, h1_mag\n"
    "([output unit]/[input unit]), h1_phase_deg (deg, -180..180), h2_re, h2_im (same\n"
    "unit as H1), coherence (dimensionless, 0..1); with --model also model_re,\n"
    "model_im: the model's H(j 2 pi f) in the same unit.\n"
    "\n"
    "  --input NAME       the input signal column (x)\n"
    "  --output NAME      the output signal column (y)\n"
    "  --model IN:OUT     add the model's transfer function, IN beta (rad) or y (m),\n"
    "                     OUT acc (m/s^2), phi (rad) or yc (m), as skytrain freqresp;\n"
    "                     over a distance axis at f = v n with v = --speed (km/h)\n"
    WELCH_HELP
    "  -o FILE            write the CSV there (atomically)       [standard output]\n"
    "  --plot FILE        Bode diagram of H1 (and the model): .png .svg .pdf\n"
    "\n"
    "Read H only where the input has power: beyond the band a profile excites, and at\n"
    "the notches of the axle/bogie average, the coherence can stay high on window\n"
    "leakage alone while H1 is off (docs/system-id.md).\n"
    "\n"
    "Example:  skytrain track --spectrum ore-low-crosslevel --length 20000 --dx 0.25 -o p.csv\n"
    "          skytrain simulate --track p.csv --axle-spacing 0 --bogie-spacing 0 -o sim.csv\n"
    "          skytrain tfestimate sim.csv --input beta --output ay --model beta:acc \\\n"
    "                  --nperseg 16384 --noverlap 12288 --plot bode.png\n\n";

int cmd_tfestimate(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {WELCH_OPTIONS, {"plot", required_argument, NULL, OPT_PLOT},
                                 {"input", required_argument, NULL, OPT_XS_INPUT},
                                 {"model", required_argument, NULL, OPT_XS_MODEL}, {0, 0, 0, 0}};
    cli_init(&c, "tfestimate", tfestimate_help, own, opts);
    /* Here --output names the output column (as in freqresp, --output names a
     * response); the output file is -o FILE only. */
    for (int i = 0; opts[i].name; i++)
        if (strcmp(opts[i].name, "output") == 0) opts[i].val = OPT_XS_OUTPUT;
    welch_opts w = {0};
    w.cfg = sky_welch_default();
    const char *in_name = NULL, *out_name = NULL, *model = NULL;
    int rc = xspec_options(&c, argc, argv, opts, &w, OPT_XS_INPUT, &in_name, OPT_XS_OUTPUT, &out_name, &model);
    if (rc >= 0) return rc;
    if (optind >= argc) return cli_error(&c, EXIT_USAGE, "needs a FILE.csv (see skytrain tfestimate --help)");
    const char *path = argv[optind++];
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (!in_name || !out_name)
        return cli_error(&c, EXIT_USAGE, "needs --input NAME and --output NAME (the two signal columns)");
    sky_response r;
    sky_derived d;
    if (model) {
        char in_s[16] = "", out_s[16] = "";
        const char *colon = strchr(model, ':');
        size_t li = colon ? (size_t)(colon - model) : 0;
        int in = -1, out = -1;
        if (colon && li < sizeof in_s && strlen(colon + 1) < sizeof out_s) {
            memcpy(in_s, model, li);
            strcpy(out_s, colon + 1);
            in = sky_input_parse(in_s);
            out = sky_output_parse(out_s);
        }
        if (in < 0 || out < 0)
            return cli_error(&c, EXIT_USAGE, "--model must be IN:OUT with IN beta or y and OUT acc, phi or yc (got '%s')",
                             model);
        sky_error e;
        if (sky_derive(&c.p, &d, &e) || sky_response_init(&r, &d, (sky_input)in, (sky_output)out, &e))
            return cli_lib_error(&c, &e);
    }
    if (c.plot && (rc = cli_check_plot_path(&c, c.plot))) return rc;
    xspec s;
    if ((rc = xspec_read(&c, &w, path, in_name, out_name, &s))) return rc;
    size_t nf = s.nf;
    double complex *h1 = malloc(nf * sizeof *h1), *h2 = malloc(nf * sizeof *h2), *hm = malloc(nf * sizeof *hm);
    double *fz = malloc(nf * sizeof *fz);
    if (!h1 || !h2 || !hm || !fz) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
    sky_tfestimate(s.pxx, s.pyy, s.pxy, nf, h1, h2);
    /* the model's frequency: f itself over time, f = v n over distance */
    for (size_t k = 0; k < nf; k++) fz[k] = s.time ? s.freq[k] : c.p.speed * s.freq[k];
    for (size_t k = 0; k < nf; k++) hm[k] = model ? sky_response_eval(&r, 2.0 * PI * fz[k]) : 0.0;
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    fprintf(o, "%s,h1_re,h1_im,h1_mag,h1_phase_deg,h2_re,h2_im,coherence%s\n", s.time ? "f_hz" : "n_cpm",
            model ? ",model_re,model_im" : "");
    /* H2 = Pyy/conj(Pxy) is undefined where Pxy is exactly 0 (a median over
     * segments that cancel: the DC bin with --window boxcar, K13): those
     * cells are left empty, with a warning; Pxx and Pyy are > 0 everywhere
     * (xspec_read), so H1 and the coherence are defined at every bin. */
    size_t undef = 0, first = 0;
    for (size_t k = 0; k < nf; k++)
        if (creal(s.pxy[k]) == 0.0 && cimag(s.pxy[k]) == 0.0 && !undef++) first = k;
    for (size_t k = 0; k < nf; k++) {
        double row[10] = {s.freq[k],      creal(h1[k]) + 0.0, cimag(h1[k]) + 0.0, cabs(h1[k]),
                          phase_deg(h1[k]), creal(h2[k]) + 0.0, cimag(h2[k]) + 0.0, s.coh[k],
                          creal(hm[k]) + 0.0, cimag(hm[k]) + 0.0};
        int blank = isnan(creal(h2[k]));   /* sky_tfestimate: NaN exactly where Pxy = 0 */
        for (int i = 0; i < (model ? 10 : 8); i++) {
            if (i) fputc(',', o);
            if (!(blank && (i == 5 || i == 6))) cli_csv_num(o, row[i]);
        }
        fputc('\n', o);
    }
    if (undef)
        fprintf(stderr, "skytrain: tfestimate: warning: Pxy is exactly 0 at %zu frequenc%s (the first at %s = %g %s): "
                "H2 = Pyy/conj(Pxy) is undefined there and its cells h2_re, h2_im are left empty\n",
                undef, undef == 1 ? "y" : "ies", s.time ? "f" : "n", s.freq[first], s.time ? "Hz" : "cycles/m");
    if ((rc = cli_commit_output(&c, f))) goto out;
    if (c.plot) {
        size_t n = nf - 1;   /* without the DC bin (log axis) */
        double *buf = malloc(4 * n * sizeof *buf);
        if (!buf) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
        double *m1 = buf, *p1 = buf + n, *mm = buf + 2 * n, *pm = buf + 3 * n;
        for (size_t k = 0; k < n; k++) {
            m1[k] = cabs(h1[k + 1]);
            p1[k] = phase_deg(h1[k + 1]);
            mm[k] = cabs(hm[k + 1]);
            pm[k] = phase_deg(hm[k + 1]);
        }
        /* the phases unwrapped: no jump where the principal value passes ±180° */
        fig_unwrap_deg(p1, n);
        fig_unwrap_deg(pm, n);
        char yl[200], title[200], ux[72], uy[72];
        unit_or_name(ux, sizeof ux, s.xunit, in_name);
        unit_or_name(uy, sizeof uy, s.yunit, out_name);
        snprintf(yl, sizeof yl, "|H| [%s/%s]", uy, ux);
        snprintf(title, sizeof title, "Transfer function %s → %s: H1 from %zu segments%s", in_name, out_name, s.nseg,
                 model ? " and the model" : "");
        const double *fx = (s.time || model) ? fz + 1 : s.freq + 1;
        const char *xl = (s.time || model) ? "frequency f [Hz]" : "spatial frequency n [cycles/m]";
        char ml[64];
        snprintf(ml, sizeof ml, "model %s", model ? model : "");
        sky_plot_series sm[2] = {{fx, m1, n, "H1 estimate"}, {fx, mm, n, ml}};
        sky_plot_series sp[2] = {{fx, p1, n, "H1 estimate"}, {fx, pm, n, ml}};
        sky_plot_panel pan[2] = {
            {xl, yl, title, 1, 1, NAN, NAN, NAN, NAN, sm, model ? 2 : 1, 0, 0},
            {xl, "phase [deg]", NULL, 1, 0, NAN, NAN, NAN, NAN, sp, model ? 2 : 1, 0,
             fmax(fig_phase_tick(p1, n), model ? fig_phase_tick(pm, n) : 0)},
        };
        rc = cli_plot(&c, c.plot, pan, 2);
        free(buf);
    }
out:
    free(h1);
    free(h2);
    free(hm);
    free(fz);
    xspec_free(&s);
    return rc;
}

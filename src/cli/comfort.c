/* skytrain program — ride comfort: the weighting curves and the EN 12299 /
 * Sperling figures of recorded accelerations. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "skytrain/comfort.h"

#ifndef PI
#define PI 3.14159265358979323846
#endif

enum { OPT_W_NAME = OPT_FIRST_OWN + 120, OPT_W_FMIN, OPT_W_FMAX, OPT_W_POINTS, OPT_W_LOG, OPT_C_FS };

/* Option loop: own options in `body` (each ending in `continue`), the rest to cli_common. */
#define COMFORT_LOOP(c, argc, argv, opts, body)                                       \
    for (int opt; (opt = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {       \
        switch (opt) { body }                                                         \
        int r_ = cli_common(c, opt, optarg, argv);                                     \
        if (r_ >= 0) return r_;                                                       \
    }

/* -------------------------------------------------------------- weighting */

static const char weighting_help[] =
    "Usage: skytrain weighting --name wb|wc|wd|wk [--fmin F] [--fmax F] [--points N] [--log]\n"
    "                          [--plot FILE]\n"
    "\n"
    "The analog frequency weighting W(j2 pi f) of ISO 2631-1 / EN 12299 exactly as\n"
    "ISO 8041 specifies it (docs/comfort.md): Wb vertical (rail vehicles), Wc seat\n"
    "back, Wd horizontal x and y, Wk vertical (ISO 2631-1).  W is dimensionless\n"
    "(weighted acceleration per acceleration).\n"
    "CSV: f_hz, re, im, mag, phase_deg (one continuous branch along the grid,\n"
    "starting from the principal value at the first frequency, as ISO 8041 Annex B\n"
    "prints it: near +180 at low frequency).\n"
    "\n"
    "  --name W           wb, wc, wd or wk (required)\n"
    "  --fmin F           first frequency, Hz (> 0)              [0.1]\n"
    "  --fmax F           last frequency, Hz                     [400]\n"
    "  --points N         number of points, both ends included   [500]\n"
    "  --log              space the points logarithmically\n"
    "  --plot FILE        magnitude and phase: .png .svg .pdf\n"
    "\n"
    "Example:  skytrain weighting --name wd --log --fmin 0.1 --fmax 400 --plot wd.png\n\n";

int cmd_weighting(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"name", required_argument, NULL, OPT_W_NAME}, {"fmin", required_argument, NULL, OPT_W_FMIN},
        {"fmax", required_argument, NULL, OPT_W_FMAX}, {"points", required_argument, NULL, OPT_W_POINTS},
        {"log", no_argument, NULL, OPT_W_LOG}, {"plot", required_argument, NULL, OPT_PLOT}, {0, 0, 0, 0}};
    cli_init(&c, "weighting", weighting_help, own, opts);
    double fmin = 0.1, fmax = 400;
    size_t npts = 500;
    int logsp = 0, w = -1, rc;
    COMFORT_LOOP(&c, argc, argv, opts,
        case OPT_W_NAME:
            w = sky_weighting_parse(optarg);
            if (w <= 0) return cli_error(&c, EXIT_USAGE, "--name must be wb, wc, wd or wk (got '%s')", optarg);
            continue;
        case OPT_W_FMIN: if ((rc = cli_double(&c, "--fmin", optarg, &fmin))) return rc; continue;
        case OPT_W_FMAX: if ((rc = cli_double(&c, "--fmax", optarg, &fmax))) return rc; continue;
        case OPT_W_POINTS: if ((rc = cli_count(&c, "--points", optarg, 10000000, &npts))) return rc; continue;
        case OPT_W_LOG: logsp = 1; continue;
        case OPT_PLOT: c.plot = optarg; continue;)
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (w < 0) return cli_error(&c, EXIT_USAGE, "needs --name wb, wc, wd or wk (see skytrain weighting --help)");
    if (!(fmin > 0)) return cli_error(&c, EXIT_USAGE, "--fmin must be > 0 Hz (got %g)", fmin);
    if (!(fmax > fmin)) return cli_error(&c, EXIT_USAGE, "--fmax (%g Hz) must exceed --fmin (%g Hz)", fmax, fmin);
    if (!(fmax <= 1e6)) return cli_error(&c, EXIT_USAGE, "--fmax must be <= 1e6 Hz (got %g)", fmax);
    if (npts < 2) return cli_error(&c, EXIT_USAGE, "--points must be >= 2");
    double *fz = malloc(npts * sizeof *fz), *mag = malloc(npts * sizeof *mag), *ph = malloc(npts * sizeof *ph);
    double complex *H = malloc(npts * sizeof *H);
    if (!fz || !mag || !ph || !H) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory for %zu points", npts); goto out; }
    (logsp ? sky_logspace : sky_linspace)(fmin, fmax, npts, fz);
    for (size_t k = 0; k < npts; k++) {
        H[k] = sky_weighting_eval((sky_weighting)w, fz[k]);
        mag[k] = cabs(H[k]);
        double p = carg(H[k]) * 180.0 / PI;
        if (k) p += 360.0 * round((ph[k - 1] - p) / 360.0);   /* the branch nearest the previous point */
        ph[k] = p;
    }
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    fputs("f_hz,re,im,mag,phase_deg\n", o);
    for (size_t k = 0; k < npts; k++) {
        double row[5] = {fz[k], creal(H[k]), cimag(H[k]), mag[k], ph[k]};
        for (int i = 0; i < 5; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
        fputc('\n', o);
    }
    if ((rc = cli_commit_output(&c, f))) goto out;
    if (c.plot) {
        char title[128], ylab[64], name[8];
        snprintf(name, sizeof name, "W%c", sky_weighting_name((sky_weighting)w)[1]);
        snprintf(title, sizeof title, "Frequency weighting %s (ISO 8041, analog)", name);
        snprintf(ylab, sizeof ylab, "|%s| [-]", name);
        sky_plot_series sm = {fz, mag, npts, NULL}, sp = {fz, ph, npts, NULL};
        sky_plot_panel pan[2] = {
            {"frequency f [Hz]", ylab, title, logsp, 1, NAN, NAN, NAN, NAN, &sm, 1, 0, 0},
            {"frequency f [Hz]", "phase [deg]", NULL, logsp, 0, NAN, NAN, NAN, NAN, &sp, 1, 0, 0},
        };
        rc = cli_plot(&c, c.plot, pan, 2);
    }
out:
    free(fz); free(mag); free(ph); free(H);
    return rc;
}

/* ---------------------------------------------------------------- comfort */

static const char comfort_help[] =
    "Usage: skytrain comfort ACCEL.csv [--fs HZ] [--json] [--plot FILE]\n"
    "\n"
    "Ride comfort of recorded accelerations (docs/comfort.md).  ACCEL.csv: a header\n"
    "t_s, then one or more of ax, ay, az; time in s, accelerations in m/s^2, a\n"
    "uniform time step ('#' lines and blank lines skipped); other columns whose names\n"
    "end in a unit that is not an acceleration's (_m, _mm, _s, _mps, _rad, _radps,\n"
    "_deg, ..., e.g. the phi_rad, y_cg_m of simulate --track) are skipped.  Irregular\n"
    "steps, gaps, NaN, non-numeric fields and files shorter than 5 s are errors naming\n"
    "the line.\n"
    "For every axis present:\n"
    "  rms_w   weighted RMS over the whole record [m/s^2]: Wd for x and y, Wb for z\n"
    "          (ISO 8041 digital filters, which need a sample rate >= 200 Hz)\n"
    "  a95     EN 12299: the 95th percentile of the RMS values of consecutive 5 s\n"
    "          windows of the weighted signal [m/s^2]\n"
    "  wz      Sperling's ride index from the Welch PSD of the acceleration (lateral\n"
    "          weighting B_y for x and y, vertical B_z for z) [-]\n"
    "and N_MV = 6 sqrt(a_X95^2 + a_Y95^2 + a_Z95^2) when all three are present, the\n"
    "lateral contribution 6 a_Y95 when ay is.  Text: a summary table, then the 5 s\n"
    "values (t_start_s and one column per axis); --json: flat keys rms_w_x, a95_x,\n"
    "wz_x, ..., nmv, lateral_6ay95 (null when not defined), series_x, ... .\n"
    "\n"
    "  --fs HZ            nominal sample rate; the time column must agree  [from t_s]\n"
    "  --json             JSON instead of text\n"
    "  --plot FILE        the 5 s weighted RMS values over time: .png .svg .pdf\n"
    "\n"
    "Example:  skytrain comfort ride.csv --plot ride-comfort.png\n\n";

static void write_text(FILE *o, const char *path, const sky_comfort_report *r)
{
    const sky_accel_info *in = &r->info;
    static const char *const col[3] = {"ax", "ay", "az"};
    fprintf(o, "file      %s\n", path);
    fprintf(o, "samples   %zu at %.10g Hz, t = %.10g .. %.10g s; %zu windows of %.10g s\n", in->n, in->fs, in->t0,
            in->t_last, r->nwin, r->window_s);
    fprintf(o, "Wz Welch  hann, nperseg %zu (%.4g Hz resolution), noverlap %zu, constant detrend, mean\n",
            r->welch.nperseg, in->fs / (double)r->welch.nperseg, r->welch.noverlap);
    fprintf(o, "\n%-4s  %-9s  %-14s  %-14s  %s\n", "axis", "weighting", "rms_w [m/s^2]", "a95 [m/s^2]",
            "Sperling wz [-]");
    for (int a = 0; a < 3; a++) {
        if (!in->has[a]) continue;
        fprintf(o, "%-4s  %-9s  %-14.6g  %-14.6g  %.4f (%s)\n", sky_axis_name((sky_axis)a),
                sky_weighting_name(sky_comfort_weighting((sky_axis)a)), r->rms[a], r->a95[a], r->wz[a],
                a == SKY_AXIS_Z ? "B_z vertical" : "B_y lateral");
    }
    fputc('\n', o);
    if (isfinite(r->nmv)) fprintf(o, "N_MV = 6 sqrt(a_X95^2 + a_Y95^2 + a_Z95^2) = %.6g\n", r->nmv);
    else fputs("N_MV: needs ax, ay and az\n", o);
    if (isfinite(r->lateral)) fprintf(o, "lateral contribution 6 a_Y95 = %.6g\n", r->lateral);
    fputs("\n5 s weighted RMS values [m/s^2]\nt_start_s", o);
    for (int a = 0; a < 3; a++)
        if (in->has[a]) fprintf(o, ",%s_w", col[a]);
    fputc('\n', o);
    for (size_t k = 0; k < r->nwin; k++) {
        cli_csv_num(o, in->t0 + (double)k * r->window_s);
        for (int a = 0; a < 3; a++)
            if (in->has[a]) { fputc(',', o); cli_csv_num(o, r->series[a][k]); }
        fputc('\n', o);
    }
}

static void write_json(FILE *o, const char *path, const sky_comfort_report *r)
{
    const sky_accel_info *in = &r->info;
    fputs("{\"file\": ", o);
    cli_json_str(o, path);
    fprintf(o, ", \"samples\": %zu, \"fs_hz\": ", in->n);
    cli_json_num(o, in->fs);
    fputs(", \"t0_s\": ", o);
    cli_json_num(o, in->t0);
    fputs(", \"t_last_s\": ", o);
    cli_json_num(o, in->t_last);
    fputs(", \"window_s\": ", o);
    cli_json_num(o, r->window_s);
    fprintf(o, ", \"windows\": %zu, \"welch_nperseg\": %zu, \"welch_noverlap\": %zu", r->nwin, r->welch.nperseg,
            r->welch.noverlap);
    for (int a = 0; a < 3; a++) {
        const char *n = sky_axis_name((sky_axis)a);
        fprintf(o, ", \"weighting_%s\": ", n);
        if (in->has[a]) cli_json_str(o, sky_weighting_name(sky_comfort_weighting((sky_axis)a)));
        else fputs("null", o);
        fprintf(o, ", \"rms_w_%s\": ", n);
        cli_json_num(o, r->rms[a]);
        fprintf(o, ", \"a95_%s\": ", n);
        cli_json_num(o, r->a95[a]);
        fprintf(o, ", \"wz_%s\": ", n);
        cli_json_num(o, r->wz[a]);
    }
    fputs(", \"nmv\": ", o);
    cli_json_num(o, r->nmv);
    fputs(", \"lateral_6ay95\": ", o);
    cli_json_num(o, r->lateral);
    for (int a = 0; a < 3; a++) {
        fprintf(o, ", \"series_%s\": ", sky_axis_name((sky_axis)a));
        if (!in->has[a]) { fputs("null", o); continue; }
        fputc('[', o);
        for (size_t k = 0; k < r->nwin; k++) { if (k) fputs(", ", o); cli_json_num(o, r->series[a][k]); }
        fputc(']', o);
    }
    fputs("}\n", o);
}

static int plot_series(const cli *c, const char *path, const sky_comfort_report *r)
{
    const sky_accel_info *in = &r->info;
    double *t = malloc(r->nwin * sizeof *t);
    if (!t) return cli_error(c, EXIT_RUNTIME, "out of memory for the figure");
    for (size_t k = 0; k < r->nwin; k++) t[k] = in->t0 + ((double)k + 0.5) * r->window_s;
    static const char *const lab[3] = {"x (Wd)", "y (Wd)", "z (Wb)"};
    sky_plot_series s[3];
    size_t ns = 0;
    for (int a = 0; a < 3; a++)
        if (in->has[a]) s[ns++] = (sky_plot_series){t, r->series[a], r->nwin, lab[a]};
    char title[256];
    if (isfinite(r->nmv))
        snprintf(title, sizeof title, "EN 12299: 5 s weighted RMS of %s (N_MV = %.3g)", path, r->nmv);
    else
        snprintf(title, sizeof title, "EN 12299: 5 s weighted RMS of %s", path);
    sky_plot_panel pan = {"time t (window centre) [s]", "weighted RMS over 5 s [m/s²]", title, 0, 0,
                          NAN, NAN, 0, NAN, s, ns, 0, 0};
    int rc = cli_plot(c, c->plot, &pan, 1);
    free(t);
    return rc;
}

int cmd_comfort(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"fs", required_argument, NULL, OPT_C_FS}, {"json", no_argument, NULL, OPT_JSON},
        {"plot", required_argument, NULL, OPT_PLOT}, {0, 0, 0, 0}};
    cli_init(&c, "comfort", comfort_help, own, opts);
    double fs = 0;
    int rc;
    COMFORT_LOOP(&c, argc, argv, opts,
        case OPT_C_FS:
            if ((rc = cli_double(&c, "--fs", optarg, &fs))) return rc;
            if (!(fs > 0)) return cli_error(&c, EXIT_USAGE, "--fs must be > 0 Hz (got %g)", fs);
            continue;
        case OPT_JSON: c.json = 1; continue;
        case OPT_PLOT: c.plot = optarg; continue;)
    if (optind >= argc) return cli_error(&c, EXIT_USAGE, "needs an ACCEL.csv (see skytrain comfort --help)");
    const char *path = argv[optind++];
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    sky_comfort_report *r;
    sky_error e;
    sky_error_clear(&e);
    if (sky_comfort_file(path, fs, &r, &e)) return cli_input_error(&c, &e);
    sky_atomic_file *f;
    if (!(rc = cli_open_output(&c, &f))) {
        FILE *o = sky_atomic_stream(f);
        if (c.json) write_json(o, path, r);
        else write_text(o, path, r);
        rc = cli_commit_output(&c, f);
    }
    if (!rc && c.plot) rc = plot_series(&c, path, r);
    sky_comfort_report_destroy(r);
    return rc;
}

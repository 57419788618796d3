/* skytrain program — random track irregularities: spectrum, psd, rms, track,
 * and simulate --track. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include "cli.h"
#include "skytrain/lyapunov.h"



/* ------------------------------------------------------------ shared pieces */

/* A spectrum by name (searched in the spectra directories), by path (.spec), or
 * a tabulated PSD as CSV (.csv) holding the given quantity. */
int cli_find_spectrum(const cli *c, const char *name, int quantity, int rule, sky_spectrum **s)
{
    sky_error e;
    sky_error_clear(&e);
    int rc;
    size_t len = strlen(name);
    if (len > 4 && strcmp(name + len - 4, ".csv") == 0) {
        rc = sky_spectrum_load_table(name, 0, (sky_quantity)quantity, (sky_table_rule)rule, s, &e);
    } else if (strchr(name, '/') || (len > 5 && strcmp(name + len - 5, ".spec") == 0)) {
        rc = sky_spectrum_load(name, s, &e);
    } else {
        sky_spectrum_path sp;
        sky_spectrum_search_path(&sp);
        rc = sky_spectrum_find(name, sp.dir, sp.count, s, &e);
        if (rc == SKY_EIO && !*s)   /* not found (a file found but broken is SKY_EPARSE) */
            return cli_error(c, EXIT_USAGE, "%s; `skytrain spectrum list` names the spectra found, SKYTRAIN_SPECTRA=DIR "
                             "adds a directory, and NAME may be the path of a .spec file", e.msg);
    }
    if (rc) return cli_input_error(c, &e);
    return 0;
}

/* --band LMIN:LMAX (wavelengths in m) into a band in cycles/m. */
static int parse_band(const cli *c, const char *arg, double *nmin, double *nmax)
{
    const char *colon = strchr(arg, ':');
    double lmin, lmax;
    char buf[128];
    if (!colon || (size_t)(colon - arg) >= sizeof buf)
        return cli_error(c, EXIT_USAGE, "--band must be LMIN:LMAX, wavelengths in m (got '%s')", arg);
    memcpy(buf, arg, (size_t)(colon - arg));
    buf[colon - arg] = '\0';
    sky_error e;
    if (sky_parse_double(buf, &lmin, &e) || sky_parse_double(colon + 1, &lmax, &e))
        return cli_error(c, EXIT_USAGE, "--band: %s", e.msg);
    if (!(lmin > 0) || !(lmax > lmin))
        return cli_error(c, EXIT_USAGE, "--band needs 0 < LMIN < LMAX (wavelengths in m; got %g:%g)", lmin, lmax);
    *nmin = 1.0 / lmax;
    *nmax = 1.0 / lmin;
    return 0;
}

static int parse_spacing(const cli *c, const char *opt, const char *arg, double *v)
{
    int rc = cli_double(c, opt, arg, v);
    if (rc) return rc;
    if (!(*v >= 0)) return cli_error(c, EXIT_USAGE, "%s must be >= 0 m (got %g)", opt, *v);
    return 0;
}

int welch_option(const cli *c, int opt, const char *arg, welch_opts *w)
{
    int v;
    switch (opt) {
    case OPT_NPERSEG:
        w->have_nperseg = 1;
        return cli_count(c, "--nperseg", arg, (size_t)1 << 30, &w->cfg.nperseg);
    case OPT_NOVERLAP: {
        sky_error e;
        if (strcmp(arg, "0") == 0) { w->cfg.noverlap = 0; w->have_noverlap = 1; return 0; }
        if (sky_parse_count(arg, (size_t)1 << 30, &w->cfg.noverlap, &e))
            return cli_error(c, EXIT_USAGE, "--noverlap: %s", e.msg);
        w->have_noverlap = 1;
        return 0;
    }
    case OPT_WINDOW:
        if ((v = sky_window_parse(arg)) < 0)
            return cli_error(c, EXIT_USAGE, "--window must be hann, hamming, blackman or boxcar (got '%s')", arg);
        w->cfg.window = (sky_window)v;
        return 0;
    case OPT_DETREND:
        if ((v = sky_detrend_parse(arg)) < 0)
            return cli_error(c, EXIT_USAGE, "--detrend must be none, constant or linear (got '%s')", arg);
        w->cfg.detrend = (sky_detrend)v;
        return 0;
    case OPT_AVERAGE:
        if ((v = sky_average_parse(arg)) < 0)
            return cli_error(c, EXIT_USAGE, "--average must be mean or median (got '%s')", arg);
        w->cfg.average = (sky_average)v;
        return 0;
    }
    return -1;
}


/* The running row count, on a terminal only. */
static void show_rows(size_t rows, void *ctx)
{
    const char *const *what = ctx;   /* command, path */
    fprintf(stderr, "\rskytrain %s: %.1f million rows of %s read", what[0], (double)rows / 1e6, what[1]);
}

int cli_file_column(const char *arg, char *path, size_t cap, const char **column)
{
    *column = NULL;
    const char *colon = strrchr(arg, ':');
    if (!colon || colon == arg || !colon[1] || access(arg, F_OK) == 0 || strlen(arg) >= cap) {
        snprintf(path, cap, "%s", arg);
        return 0;
    }
    memcpy(path, arg, (size_t)(colon - arg));
    path[colon - arg] = '\0';
    *column = colon + 1;
    return 1;
}

int cli_measure(const cli *c, const welch_opts *w, const char *path, sky_measure_kind kind,
                const char *const *columns, size_t ncolumns, int series, sky_measure **m)
{
    /* the window, plan arrays and each estimator's segment, spectrum and
     * sums: about 64 bytes a point per series, and one more set for the plan */
    char what[96];
    snprintf(what, sizeof what, "a Welch segment of %zu points", w->cfg.nperseg);
    /* a regular file too small for one segment makes no plan (sky_measure_run
     * says so after reading it): no memory to check for */
    struct stat st;
    int too_small = strcmp(path, "-") != 0 && stat(path, &st) == 0 && S_ISREG(st.st_mode) &&
                    (double)w->cfg.nperseg > (double)st.st_size / 2 + 1;
    int rc = too_small ? 0 : cli_check_memory(c, 64.0 * (double)w->cfg.nperseg *
                                                     (kind == SKY_MEASURE_COLUMNS ? 3.0 : 2.0), what);
    if (rc) return rc;
    sky_measure_request q = sky_measure_default();
    q.kind = kind;
    q.columns = columns;
    q.ncolumns = ncolumns;
    q.welch = w->cfg;
    if (!w->have_noverlap) q.welch.noverlap = q.welch.nperseg / 2;
    q.profile.series = series;
    const char *ctx[2] = {c->cmd, path};
    int tty = isatty(2);
    if (tty) { q.progress = show_rows; q.progress_ctx = ctx; }
    sky_error e;
    sky_error_clear(&e);
    int bad = sky_measure_run(path, &q, m, &e) != SKY_OK;
    if (tty) fputs("\r\033[K", stderr);   /* clear the count */
    if (bad) return e.code == SKY_ENOMEM ? cli_lib_error(c, &e) : cli_input_error(c, &e);
    const sky_profile_reader *r = sky_measure_reader(*m);
    for (size_t i = 0; i < sky_profile_reader_nnotes(r); i++)
        fprintf(stderr, "skytrain: %s: note: %s\n", c->cmd, sky_profile_reader_note(r, i));
    return 0;
}

/* --------------------------------------------------------------- spectrum */

static const char spectrum_help[] =
    "Usage: skytrain spectrum list\n"
    "       skytrain spectrum show NAME [--nmin N] [--nmax N] [--points K] [--plot FILE]\n"
    "\n"
    "The standard track-irregularity spectra (docs/spectra.md).  NAME is looked up as\n"
    "NAME.spec in $SKYTRAIN_SPECTRA, then ./spectra, then beside the program: the source\n"
    "tree's spectra/ (BIN/../../spectra, for build/bin/skytrain) and the installed\n"
    "BIN/../share/skytrain/spectra, then " SKYTRAIN_DATADIR "/spectra; the first\n"
    "found wins.  NAME may also be the path of a .spec file.\n"
    "\n"
    "list: name, quantity, band (wavelengths, m) and source of every spectrum found.\n"
    "show: CSV n_cpm (cycles/m), psd (one-sided, m^2/(cycle/m)), log-spaced.\n"
    "  --nmin N           first spatial frequency, cycles/m      [the spectrum's band]\n"
    "  --nmax N           last spatial frequency, cycles/m       [the spectrum's band]\n"
    "  --points K         number of points, both ends included   [200]\n"
    "  --plot FILE        log-log plot of the PSD: .png .svg .pdf\n"
    "\n"
    "Example:  skytrain spectrum show ore-high-vertical --plot ore.png\n\n";

static int spectrum_list(cli *c)
{
    sky_spectrum_path sp;
    sky_spectrum_search_path(&sp);
    const char *const *dirs = sp.dir;
    size_t nd = sp.count;
    char **all = NULL;
    size_t nall = 0;
    for (size_t i = 0; i < nd; i++) {
        char **names;
        size_t count;
        if (sky_spectrum_list(dirs[i], &names, &count, NULL)) continue; /* missing dir: skip */
        for (size_t k = 0; k < count; k++) {
            int seen = 0;
            for (size_t j = 0; j < nall && !seen; j++) seen = strcmp(all[j], names[k]) == 0;
            if (seen) { free(names[k]); continue; }
            all = realloc(all, (nall + 1) * sizeof *all);
            all[nall++] = names[k];
        }
        free(names);
    }
    if (nall == 0) {
        free(all);
        char list[4 * 4096 + 64] = "";
        for (size_t i = 0, k = 0; i < nd && k < sizeof list; i++)
            k += (size_t)snprintf(list + k, sizeof list - k, "%s%s", i ? ", " : "", dirs[i]);
        return cli_error(c, EXIT_USAGE, "no spectra found (looked for *.spec in: %s); set SKYTRAIN_SPECTRA to a "
                         "directory of .spec files", list);
    }
    sky_atomic_file *f;
    int rc = cli_open_output(c, &f);
    if (rc) goto out;
    FILE *o = sky_atomic_stream(f);
    fprintf(o, "%-22s %-11s %-18s %s\n", "name", "quantity", "band [m]", "source");
    for (size_t j = 0; j < nall; j++) {
        sky_spectrum *s;
        sky_error e;
        if (sky_spectrum_find(all[j], dirs, nd, &s, &e)) {
            fprintf(o, "%-22s (unreadable: %s)\n", all[j], e.msg);
            continue;
        }
        double lo, hi;
        char band[64];
        sky_spectrum_band(s, &lo, &hi);
        snprintf(band, sizeof band, "%.4g-%.4g", 1 / hi, 1 / lo);
        fprintf(o, "%-22s %-11s %-18s %s\n", all[j], sky_quantity_name(sky_spectrum_quantity(s)), band,
                sky_spectrum_source(s));
        sky_spectrum_destroy(s);
    }
    rc = cli_commit_output(c, f);
out:
    for (size_t j = 0; j < nall; j++) free(all[j]);
    free(all);
    return rc;
}

int cmd_spectrum(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"nmin", required_argument, NULL, OPT_NMIN}, {"nmax", required_argument, NULL, OPT_NMAX},
        {"points", required_argument, NULL, OPT_POINTS2}, {"plot", required_argument, NULL, OPT_PLOT},
        {0, 0, 0, 0}};
    cli_init(&c, "spectrum", spectrum_help, own, opts);
    double nmin = NAN, nmax = NAN;
    size_t npts = 200;
    int rc;
    CLI_LOOP(&c, argc, argv, opts,
          case OPT_NMIN: if ((rc = cli_double(&c, "--nmin", optarg, &nmin))) return rc; break;
          case OPT_NMAX: if ((rc = cli_double(&c, "--nmax", optarg, &nmax))) return rc; break;
          case OPT_POINTS2: if ((rc = cli_count(&c, "--points", optarg, 10000000, &npts))) return rc; break;
          case OPT_PLOT: c.plot = optarg; break;)
    if (optind >= argc)
        return cli_error(&c, EXIT_USAGE, "needs 'list' or 'show NAME' (see skytrain spectrum --help)");
    const char *verb = argv[optind++];
    if (strcmp(verb, "list") == 0) {
        if ((rc = cli_finish(&c, argc, argv))) return rc;
        return spectrum_list(&c);
    }
    if (strcmp(verb, "show") != 0)
        return cli_error(&c, EXIT_USAGE, "unknown verb '%s' (list or show)", verb);
    if (optind >= argc) return cli_error(&c, EXIT_USAGE, "show needs a spectrum NAME");
    const char *name = argv[optind++];
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    sky_spectrum *s;
    if ((rc = cli_find_spectrum(&c, name, SKY_Q_CROSSLEVEL, SKY_TABLE_AUTO, &s))) return rc;
    double lo, hi;
    sky_spectrum_band(s, &lo, &hi);
    if (isnan(nmin)) nmin = lo;
    if (isnan(nmax)) nmax = hi;
    double dlo, dhi;
    sky_spectrum_domain(s, &dlo, &dhi);
    if (!(nmin > 0) || !(nmax > nmin)) {
        rc = cli_error(&c, EXIT_USAGE, "need 0 < --nmin < --nmax (got %g, %g cycles/m)", nmin, nmax);
        goto out;
    }
    if (nmin < dlo * (1 - 1e-12) || nmax > dhi * (1 + 1e-12)) {
        rc = cli_error(&c, EXIT_USAGE, "%s is tabulated for %g..%g cycles/m only; it does not extrapolate",
                       name, dlo, dhi);
        goto out;
    }
    if (npts < 2) { rc = cli_error(&c, EXIT_USAGE, "--points must be >= 2"); goto out; }
    double *n = malloc(npts * sizeof *n), *g = malloc(npts * sizeof *g);
    if (!n || !g) { free(n); free(g); rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
    sky_logspace(nmin, nmax, npts, n);
    for (size_t k = 0; k < npts; k++) g[k] = sky_spectrum_eval(s, n[k]);
    sky_atomic_file *f;
    if (!(rc = cli_open_output(&c, &f))) {
        FILE *o = sky_atomic_stream(f);
        fputs("n_cpm,psd\n", o);
        for (size_t k = 0; k < npts; k++) {
            cli_csv_num(o, n[k]); fputc(',', o); cli_csv_num(o, g[k]); fputc('\n', o);
        }
        rc = cli_commit_output(&c, f);
    }
    if (!rc && c.plot) {
        char title[160];
        snprintf(title, sizeof title, "%s (%s)", sky_spectrum_name(s), sky_quantity_name(sky_spectrum_quantity(s)));
        sky_plot_series ser = {n, g, npts, NULL};
        sky_plot_panel pan = {"spatial frequency n [cycles/m]", "one-sided PSD G(n) [m²/(cycle/m)]", title,
                              1, 1, NAN, NAN, NAN, NAN, &ser, 1, 0, 0};
        rc = cli_plot(&c, c.plot, &pan, 1);
    }
    free(n);
    free(g);
out:
    sky_spectrum_destroy(s);
    return rc;
}

/* -------------------------------------------------------------------- psd */

static const char psd_help[] =
    "Usage: skytrain psd PROFILE.csv [Welch options] [--plot FILE] [-o FILE]\n"
    "\n"
    "Welch estimate of the one-sided PSD of every signal column of a measured (or\n"
    "synthesised) track profile, with FFTW; the numbers equal scipy.signal.welch with the\n"
    "same settings and fs = 1/dx.  The profile is CSV: a header row, distance in m in the\n"
    "first column, then signal columns whose header names the unit (left_mm, right [m], …).\n"
    "CSV out: n_cpm (cycles/m), then NAME_psd per signal column in m^2/(cycle/m).\n"
    "The file format (units, separators, gaps, jitter) is docs/profiles.md; notes on\n"
    "what the reader mended (gaps filled, jitter resampled) go to stderr.  Fed back to\n"
    "rms --psd, the table is integrated as bins (docs/spectra.md).\n"
    "\n"
    "  --column NAME      only this signal column (any case; repeat for more;\n"
    "                     or PROFILE.csv:NAME)                   [all]\n"
    WELCH_HELP
    "  --plot FILE        log-log plot of the PSDs: .png .svg .pdf\n"
    "\n"
    "Example:  skytrain psd track.csv --nperseg 4096 --plot psd.png\n\n";

int cmd_psd(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {WELCH_OPTIONS, {"plot", required_argument, NULL, OPT_PLOT},
                                 {"column", required_argument, NULL, OPT_COLUMN}, {0, 0, 0, 0}};
    cli_init(&c, "psd", psd_help, own, opts);
    welch_opts w = {sky_welch_default(), 0, 0};
    enum { MAXCOL = 64 };
    const char *cols[MAXCOL];
    size_t ncol = 0;
    int rc;
    for (int opt; (opt = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {
        if (opt == OPT_PLOT) { c.plot = optarg; continue; }
        if (opt == OPT_COLUMN) {
            if (ncol == MAXCOL) return cli_error(&c, EXIT_USAGE, "--column: at most %d columns", MAXCOL);
            cols[ncol++] = optarg;
            continue;
        }
        if ((rc = welch_option(&c, opt, optarg, &w)) >= 0) { if (rc) return rc; continue; }
        if ((rc = cli_common(&c, opt, optarg, argv)) >= 0) return rc;
    }
    if (optind >= argc) return cli_error(&c, EXIT_USAGE, "needs a PROFILE.csv (see skytrain psd --help)");
    const char *path = argv[optind++];
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    char file[4096];
    const char *fcol;
    if (cli_file_column(path, file, sizeof file, &fcol)) {
        if (ncol) return cli_error(&c, EXIT_USAGE, "give the columns as FILE:COLUMN or with --column, not both");
        cols[ncol++] = fcol;
    }
    sky_measure *m = NULL;
    if ((rc = cli_measure(&c, &w, file, SKY_MEASURE_COLUMNS, cols, ncol, 0, &m))) return rc;
    size_t nf = sky_measure_nfreq(m), nc = sky_measure_nseries(m);
    const double *freq = sky_measure_freq(m);
    sky_atomic_file *f;
    if (!(rc = cli_open_output(&c, &f))) {
        FILE *o = sky_atomic_stream(f);
        fputs("n_cpm", o);
        for (size_t j = 0; j < nc; j++) fprintf(o, ",%s_psd", sky_measure_name(m, j));
        fputc('\n', o);
        for (size_t k = 0; k < nf; k++) {
            cli_csv_num(o, freq[k]);
            for (size_t j = 0; j < nc; j++) { fputc(',', o); cli_csv_num(o, sky_measure_psd(m, j)[k]); }
            fputc('\n', o);
        }
        rc = cli_commit_output(&c, f);
    }
    if (!rc && c.plot) {
        sky_plot_series ser[8];
        size_t ns = nc < 8 ? nc : 8;
        for (size_t j = 0; j < ns; j++)
            ser[j] = (sky_plot_series){freq + 1, sky_measure_psd(m, j) + 1, nf - 1, sky_measure_name(m, j)};
        sky_plot_panel pan = {"spatial frequency n [cycles/m]", "one-sided PSD [m²/(cycle/m)]",
                              "Welch estimate of the profile PSD", 1, 1, NAN, NAN, NAN, NAN, ser, ns, 0, 0};
        rc = cli_plot(&c, c.plot, &pan, 1);
    }
    sky_measure_destroy(m);
    return rc;
}

/* -------------------------------------------------------------------- rms */

static const char rms_help[] =
    "Usage: skytrain rms (--spectrum NAME | --psd FILE | --profile FILE)\n"
    "                    [--band LMIN:LMAX] [--periodic] [--periodic-only]\n"
    "                    [--speeds SPEEDS] [--plot FILE] [--method M] [model options]\n"
    "\n"
    "RMS cabin response over speed to random track irregularities (docs/spectra.md):\n"
    "a cross-level spectrum G_D(n), or a vertical one on two independent support tracks\n"
    "(G_D = 2 G_v), becomes bogie roll beta = Dz/(2a), is averaged over the four axles\n"
    "(|H_geo|^2 = cos^2(pi n L_a) cos^2(pi n L_b)) and drives the damped cabin model;\n"
    "the integral over the band is adaptive Gauss-Kronrod to 1e-12 relative.\n"
    "CSV: speed_kmh, rms_acc (m/s^2, CG lateral acceleration), rms_phi (rad, cabin\n"
    "angle), rms_y (m, CG lateral displacement y_c), rms_acc_wd (m/s^2, Wd-weighted\n"
    "lateral acceleration, EN 12299), wz (Sperling's lateral ride index, -), and with\n"
    "--weighting rms_acc_w (m/s^2); one row per speed.  docs/comfort.md explains them.\n"
    "Undamped (--damping 0) with the resonance in the band, the values are inf: the\n"
    "integral diverges (docs/model.md, Edge cases).\n"
    "\n"
    "  --spectrum NAME    a standard spectrum (skytrain spectrum list), a .spec file,\n"
    "                     or a tabulated PSD (.csv, like --psd)\n"
    "  --psd FILE         a tabulated PSD, CSV n_cpm,psd (m^2/(cycle/m)) or n_radpm,psd\n"
    "  --psd-rule R       how a table is read between its rows: bins (an estimate:\n"
    "                     each row the density over its bin, so a line's power is\n"
    "                     kept), loglog (a published table), or auto: bins when n is\n"
    "                     uniform from a multiple of its step, as psd writes [auto]\n"
    "  --quantity Q       what a .csv PSD holds: crosslevel or vertical  [crosslevel]\n"
    "  --profile FILE     a measured profile (docs/profiles.md): Delta z from its\n"
    "                     crosslevel column, or left - right; its Welch PSD as bins\n"
    "                     (default band: the bins'); a warning names the speeds\n"
    "                     whose cabin resonance the bins do not resolve\n"
    "  --column C         with --profile: the cross-level column, or LEFT,RIGHT\n"
    "                     (also as FILE:C)\n"
    WELCH_HELP
    "                     (with --profile: --nperseg the longest power of two the\n"
    "                     record holds 16 times, --noverlap 3/4 of it)\n"
    "  --band LMIN:LMAX   wavelength band in m                   [the spectrum's own]\n"
    "  --periodic         add the paper's harmonic (--wavelength, --amplitude) as a line\n"
    "  --periodic-only    the harmonic alone: |H(Omega)| y0/sqrt(2)\n"
    "  --speeds SPEEDS    speeds in km/h: one (50), a list in increasing order\n"
    "                     (10,50,80), or F:T:S from F by S up to T (T included\n"
    "                     when it lies on the step, else a note says where the\n"
    "                     speeds end)                            [5:100:5]\n"
    "  --axle-spacing M   axle distance L_a in a bogie; 0 = off  [2]\n"
    "  --bogie-spacing M  bogie distance L_b; 0 = off            [6]\n"
    "  --weighting W      wb, wc, wd, wk or none: adds the column rms_acc_w\n"
    "  --plot FILE        rms_acc and rms_acc_wd over speed: .png .svg .pdf\n"
    "  --model FILE       every output of a model file instead, one --spectrum per\n"
    "                     track quantity (docs/models.md; skytrain rms --model FILE --help)\n"
    "  --method M         quadrature (over the band, every column) or lyapunov: exact\n"
    "                     whole-axis values (0 < n < inf) for a rational spectrum\n"
    "                     (ORE, FRA), from one Lyapunov solve of the cabin with the\n"
    "                     spectrum's shaping filter; CSV speed_kmh, rms_phi (rad),\n"
    "                     rms_y (m; inf for FRA, whose long waves never end), as the\n"
    "                     whole-axis rms_acc is infinite (docs/spectra.md, Exact\n"
    "                     variances)                             [quadrature]\n"
    "\n"
    "Example:  skytrain rms --spectrum ore-low-crosslevel --speeds 10:100:10 --periodic\n\n";

/* ---- the excitation options shared by rms and map ----------------------- */

void cli_excitation_init(cli_excitation *x)
{
    memset(x, 0, sizeof *x);
    x->nmin = x->nmax = NAN;
    x->La = 2.0;
    x->Lb = 6.0;
    x->periodic = SKY_PERIODIC_NONE;
    x->quantity = SKY_Q_CROSSLEVEL;
    x->weighting = SKY_W_NONE;
    x->welch.cfg = sky_welch_default();
}

int cli_excitation_option(const cli *c, int opt, const char *arg, cli_excitation *x)
{
    switch (opt) {
    case OPT_SPECTRUM:   /* repeatable only with --model (cli_model_rms) */
        if (x->spec) return cli_error(c, EXIT_USAGE, "--spectrum given twice ('%s' and '%s'): give it once", x->spec, arg);
        x->spec = arg;
        return 0;
    case OPT_PSD: x->psdfile = arg; return 0;
    case OPT_PROFILE: x->proffile = arg; return 0;
    case OPT_BAND: return parse_band(c, arg, &x->nmin, &x->nmax);
    case OPT_PERIODIC:
    case OPT_PERIODIC_ONLY:
        if (x->periodic != SKY_PERIODIC_NONE && x->periodic != (opt == OPT_PERIODIC ? SKY_PERIODIC_ADD : SKY_PERIODIC_ONLY))
            return cli_error(c, EXIT_USAGE, "give --periodic or --periodic-only, not both");
        x->periodic = opt == OPT_PERIODIC ? SKY_PERIODIC_ADD : SKY_PERIODIC_ONLY;
        return 0;
    case OPT_AXLE: return parse_spacing(c, "--axle-spacing", arg, &x->La);
    case OPT_BOGIE: return parse_spacing(c, "--bogie-spacing", arg, &x->Lb);
    case OPT_QUANTITY:
        if ((x->quantity = sky_quantity_parse(arg)) < 0)
            return cli_error(c, EXIT_USAGE, "--quantity must be crosslevel or vertical (got '%s')", arg);
        return 0;
    case OPT_COLUMN: x->column = arg; return 0;
    case OPT_PSD_RULE:
        if ((x->rule = sky_table_rule_parse(arg)) < 0)
            return cli_error(c, EXIT_USAGE, "--psd-rule must be auto, bins or loglog (got '%s')", arg);
        return 0;
    case OPT_WEIGHTING:
        if ((x->weighting = sky_weighting_parse(arg)) < 0)
            return cli_error(c, EXIT_USAGE, "--weighting must be wb, wc, wd, wk or none (got '%s')", arg);
        x->weighting_given = 1;
        return 0;
    }
    return welch_option(c, opt, arg, &x->welch);
}

/* Rows of a regular file, for the default segment length (lines with a
 * newline, less the header: an upper bound on the samples); 0 for a pipe or
 * an unreadable file, which then take the fixed default. */
static size_t count_rows(const char *path)
{
    FILE *f = strcmp(path, "-") == 0 ? NULL : fopen(path, "rb");
    if (!f) return 0;
    struct stat st;
    if (fstat(fileno(f), &st) || !S_ISREG(st.st_mode)) { fclose(f); return 0; }
    static char buf[1 << 16];
    size_t lines = 0, got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
        if (memchr(buf, '\0', got)) { lines = 0; break; }   /* binary: the reader refuses it at once */
        for (const char *p = buf, *end = buf + got; (p = memchr(p, '\n', (size_t)(end - p))); p++) lines++;
    }
    fclose(f);
    return lines > 0 ? lines - 1 : 0;
}

size_t cli_default_nperseg(size_t rows)
{
    if (rows == 0) return PROFILE_NPERSEG_PIPE;
    size_t cap = rows / PROFILE_SEGMENT_SHARE, n = 256;
    while (n * 2 <= cap && n < ((size_t)1 << 20)) n *= 2;
    return n;
}

/* A measured profile as a cross-level spectrum of bins: Δz (the crosslevel
 * column, or left − right), its Welch PSD (streamed, so of any length), the
 * bins above n = 0 as a table (sky_spectrum_from_table, SKY_TABLE_BINS unless
 * --psd-rule says otherwise).  Without --nperseg the segment comes from the
 * record's length (cli_default_nperseg), without --noverlap the overlap is
 * 3/4.  Sets x->prof_dx, prof_nperseg, prof_rows. */
static int profile_spectrum(const cli *c, cli_excitation *x, sky_spectrum **s)
{
    char file[4096];
    const char *fcol, *cols[2];
    size_t ncol = 0;
    if (cli_file_column(x->proffile, file, sizeof file, &fcol)) {
        if (x->column) return cli_error(c, EXIT_USAGE, "give the column as FILE:COLUMN or with --column, not both");
    } else {
        fcol = x->column;
    }
    /* COLUMN is the cross-level Δz, or LEFT,RIGHT two rails */
    char two[256];
    if (fcol) {
        const char *comma = strchr(fcol, ',');
        if (comma && (size_t)(comma - fcol) < sizeof two) {
            memcpy(two, fcol, (size_t)(comma - fcol));
            two[comma - fcol] = '\0';
            cols[ncol++] = two;
            cols[ncol++] = comma + 1;
        } else {
            cols[ncol++] = fcol;
        }
    }
    welch_opts w = x->welch;
    x->prof_rows = count_rows(file);
    if (!w.have_nperseg) w.cfg.nperseg = cli_default_nperseg(x->prof_rows);
    x->prof_nperseg = w.cfg.nperseg;
    /* 3/4 overlap: the squared Hann windows then sum to a constant, so every
     * stretch of the record weighs the same in the estimate (at 1/2 they
     * ripple by a third, and the figures move by ~2 % on a 20 km record) */
    if (!w.have_noverlap) { w.cfg.noverlap = 3 * w.cfg.nperseg / 4; w.have_noverlap = 1; }
    sky_measure *m = NULL;
    int rc = cli_measure(c, &w, file, SKY_MEASURE_CROSSLEVEL, cols, ncol, 0, &m);
    if (rc) return rc;
    x->prof_dx = sky_measure_step(m);
    size_t nb = sky_measure_nfreq(m);
    const double *bn0 = sky_measure_freq(m), *bg0 = sky_measure_psd(m, 0);
    sky_table_rule rule = x->rule == SKY_TABLE_AUTO ? SKY_TABLE_BINS : (sky_table_rule)x->rule;
    const char *base = strrchr(file, '/');
    base = base ? base + 1 : file;
    double *bn = malloc(nb * sizeof *bn), *bg = malloc(nb * sizeof *bg);
    if (!bn || !bg) { rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
    size_t k2 = 0;
    for (size_t k = 0; k < nb; k++)   /* log-log needs PSD > 0: then the positive bins only */
        if (rule != SKY_TABLE_LOGLOG || bg0[k] > 0) { bn[k2] = bn0[k]; bg[k2] = bg0[k]; k2++; }
    sky_error e;
    sky_error_clear(&e);
    if (sky_spectrum_from_table(base, bn, bg, k2, SKY_Q_CROSSLEVEL, rule, s, &e))
        rc = cli_error(c, e.code == SKY_ENOMEM ? EXIT_RUNTIME : EXIT_USAGE, "%s: its Welch PSD: %s", file, e.msg);
out:
    free(bn);
    free(bg);
    sky_measure_destroy(m);
    return rc;
}

/* Band coverage of an estimate from a profile of step dx with segment nseg:
 * the cabin resonance n_r = f0/v at each speed must lie PROFILE_RES_BINS bins
 * above the lowest bin and below the Nyquist n = 1/(2 dx); a warning (one
 * line on stderr, with the numbers and the segment length that would fix
 * it) for the speeds where it does not. */
void cli_check_coverage(const cli *c, const cli_excitation *x, const sky_params *p, const sky_range *sr)
{
    double dx = x->prof_dx;
    size_t nseg = x->prof_nperseg, rows = x->prof_rows;
    if (!x->proffile) return;
    sky_derived d;
    if (sky_derive(p, &d, NULL) || !(dx > 0)) return;
    double f0 = d.omega0 / (2 * PI), dn = 1.0 / ((double)nseg * dx), nyq = 0.5 / dx;
    double vlo = INFINITY, vhi = 0, wlo = INFINITY, whi = 0;
    for (size_t k = 0; k < sr->count; k++) {
        double kmh = sky_range_value(sr, k), v = kmh / 3.6;
        if (!(v > 0)) continue;
        double nr = f0 / v;
        if (nr < PROFILE_RES_BINS * dn) { vlo = fmin(vlo, kmh); vhi = fmax(vhi, kmh); }
        if (nr > nyq) { wlo = fmin(wlo, kmh); whi = fmax(whi, kmh); }
    }
    if (vhi > 0) {
        double need = PROFILE_RES_BINS * vhi / 3.6 / (f0 * dx);
        size_t fix = 256;
        while ((double)fix < need && fix < ((size_t)1 << 30)) fix *= 2;
        double lmax = (double)nseg * dx / PROFILE_RES_BINS;
        char fixit[160];
        if (rows && fix > rows)
            snprintf(fixit, sizeof fixit, "it needs --nperseg %zu, more than the record's %zu samples: these "
                     "figures are not reliable", fix, rows);
        else
            snprintf(fixit, sizeof fixit, "rms_y and rms_phi are too low there; use --nperseg %zu", fix);
        fprintf(stderr, "skytrain: %s: warning: at %g-%g km/h the cabin resonance (wavelength up to %.4g m) lies "
                "below %d bins of the %zu-sample Welch segment (%.4g m, wavelengths resolved well up to %.4g m): "
                "%s\n", c->cmd, vlo, vhi, vhi / 3.6 / f0, PROFILE_RES_BINS, nseg, (double)nseg * dx, lmax, fixit);
    }
    if (whi > 0)
        fprintf(stderr, "skytrain: %s: warning: at %g-%g km/h the cabin resonance (wavelength down to %.4g m) is "
                "shorter than the profile resolves (Nyquist wavelength 2 dx = %.4g m)\n", c->cmd, wlo, whi,
                wlo / 3.6 / f0, 2 * dx);
}

int cli_excitation_load(const cli *c, cli_excitation *x, sky_spectrum **s, sky_track_input *in)
{
    *s = NULL;
    int nsrc = !!x->spec + !!x->psdfile + !!x->proffile, rc;
    if (nsrc > 1) return cli_error(c, EXIT_USAGE, "give only one of --spectrum, --psd, --profile");
    if (nsrc && x->periodic == SKY_PERIODIC_ONLY)
        return cli_error(c, EXIT_USAGE, "--periodic-only uses the harmonic alone: drop --spectrum/--psd/--profile "
                                        "(or use --periodic to add it)");
    if (c->param_arg[sky_param_index("speed")])
        return cli_error(c, EXIT_USAGE, "takes its speeds from --speeds (50, 10,50,80 or FROM:TO:STEP), not --speed");
    if (nsrc == 0 && x->periodic != SKY_PERIODIC_ONLY)
        return cli_error(c, EXIT_USAGE, "needs --spectrum NAME, --psd FILE or --profile FILE (or --periodic-only)");
    sky_error e;
    sky_error_clear(&e);
    if (x->spec) {
        if ((rc = cli_find_spectrum(c, x->spec, x->quantity, x->rule, s))) return rc;
    } else if (x->psdfile) {
        if (sky_spectrum_load_table(x->psdfile, 0, (sky_quantity)x->quantity, (sky_table_rule)x->rule, s, &e))
            return cli_input_error(c, &e);
    } else if (x->proffile) {
        if ((rc = profile_spectrum(c, x, s))) return rc;
    }
    if (sky_track_input_init(in, *s, &e)) {
        sky_spectrum_destroy(*s);
        *s = NULL;
        return cli_lib_error(c, &e);
    }
    if (*s && !isnan(x->nmin)) { in->nmin = x->nmin; in->nmax = x->nmax; }
    if (*s && x->proffile && isnan(x->nmin)) sky_spectrum_domain(*s, &in->nmin, &in->nmax);
    in->axle_spacing = x->La;
    in->bogie_spacing = x->Lb;
    in->periodic = (sky_periodic)x->periodic;
    in->weighting = (sky_weighting)x->weighting;
    return 0;
}

int cli_speeds(const cli *c, const char *arg, sky_range *sr)
{
    sky_error e;
    sky_error_clear(&e);
    if (sky_parse_range(arg, sr, &e)) return cli_error(c, EXIT_USAGE, "--speeds: %s", e.msg);
    if (sr->from < 0) return cli_error(c, EXIT_USAGE, "--speeds must be >= 0 km/h (got %g)", sr->from);
    if (sr->count > 1000000) return cli_error(c, EXIT_USAGE, "--speeds gives %zu speeds; at most 1e6", sr->count);
    /* FROM:TO:STEP whose TO is not on the step ends before it: say so */
    const char *c1 = strchr(arg, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    char to_text[128];
    double to;
    if (sr->kind == SKY_RANGE_STEP && c2 && (size_t)(c2 - c1 - 1) < sizeof to_text) {
        snprintf(to_text, sizeof to_text, "%.*s", (int)(c2 - c1 - 1), c1 + 1);
        if (sky_parse_double(to_text, &to, &e) == SKY_OK && to != sr->to)
            fprintf(stderr, "skytrain: %s: note: --speeds %s ends at %g km/h: %g is not a whole number of steps "
                    "from %g\n", c->cmd, arg, sr->to, to, sr->from);
    }
    return 0;
}

/* rms --method lyapunov: speed_kmh, rms_phi, rms_y from sky_lyapunov_cabin_rms */
static int rms_lyapunov(const cli *c, const sky_spectrum *s, const sky_track_input *in, const sky_range *sr)
{
    size_t nf;
    int dz_ok;
    double Af[9], Bf[3], Cf[9], Df[3];
    sky_error e;
    if (sky_lyapunov_shaping(s, in->gain, 1.0, &nf, Af, Bf, Cf, Df, &dz_ok, &e))
        return cli_error(c, EXIT_USAGE, "--method lyapunov: %s; the ORE and FRA vertical and crosslevel spectra "
                         "qualify (skytrain spectrum list)", e.msg);
    double *res = malloc(3 * sr->count * sizeof *res);
    if (!res) return cli_error(c, EXIT_RUNTIME, "out of memory");
    int rc = 0;
    for (size_t k = 0; k < sr->count && !rc; k++) {
        sky_params p = c->p;
        p.speed = sky_range_value(sr, k) / 3.6;
        sky_lyapunov_rms r;
        if (sky_lyapunov_cabin_rms(&p, in, &r, &e)) { rc = cli_lib_error(c, &e); break; }
        res[3 * k] = sky_range_value(sr, k);
        res[3 * k + 1] = r.phi;
        res[3 * k + 2] = r.yc;
    }
    sky_atomic_file *f;
    if (!rc && !(rc = cli_open_output(c, &f))) {
        FILE *o = sky_atomic_stream(f);
        fputs("speed_kmh,rms_phi,rms_y\n", o);
        for (size_t k = 0; k < 3 * sr->count; k++) {
            cli_csv_num(o, res[k]);
            fputc(k % 3 == 2 ? '\n' : ',', o);
        }
        rc = cli_commit_output(c, f);
    }
    free(res);
    return rc;
}

enum { OPT_RMS_METHOD = OPT_FIRST_OWN + 100 };

int cmd_rms(int argc, char **argv)
{
    if (cli_model_wanted(argc, argv)) return cli_model_rms(argc, argv);
    cli c;
    struct option opts[64];
    const struct option own[] = {
        EXCITATION_OPTIONS, {"speeds", required_argument, NULL, OPT_SPEEDS},
        {"plot", required_argument, NULL, OPT_PLOT},
        {"method", required_argument, NULL, OPT_RMS_METHOD}, {0, 0, 0, 0}};
    cli_init(&c, "rms", rms_help, own, opts);
    const char *speeds = "5:100:5";
    int lyap = 0;
    cli_excitation x;
    cli_excitation_init(&x);
    int rc;
    for (int opt; (opt = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {
        if (opt == OPT_SPEEDS) { speeds = optarg; continue; }
        if (opt == OPT_PLOT) { c.plot = optarg; continue; }
        if (opt == OPT_RMS_METHOD) {
            if (strcmp(optarg, "lyapunov") && strcmp(optarg, "quadrature"))
                return cli_error(&c, EXIT_USAGE, "--method '%s': give quadrature or lyapunov", optarg);
            lyap = !strcmp(optarg, "lyapunov");
            continue;
        }
        if ((rc = cli_excitation_option(&c, opt, optarg, &x)) >= 0) { if (rc) return rc; continue; }
        if ((rc = cli_common(&c, opt, optarg, argv)) >= 0) return rc;
    }
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    sky_range sr;
    if ((rc = cli_speeds(&c, speeds, &sr))) return rc;
    if (lyap && (!x.spec || x.psdfile || x.proffile || !isnan(x.nmin) || x.periodic != SKY_PERIODIC_NONE ||
                 x.weighting_given || c.plot))
        return cli_error(&c, EXIT_USAGE,
                         "--method lyapunov: %s; it takes --spectrum with a rational spectrum (ORE, FRA) alone, "
                         "over the whole axis",
                         !x.spec ? "no --spectrum" : x.psdfile ? "not with --psd" : x.proffile ? "not with --profile"
                         : !isnan(x.nmin) ? "not with --band (the variance is the whole axis', 0 < n < inf)"
                         : x.periodic != SKY_PERIODIC_NONE ? "not with --periodic or --periodic-only"
                         : x.weighting_given ? "not with --weighting" : "not with --plot");
    sky_spectrum *s = NULL;
    sky_track_input in;
    if ((rc = cli_excitation_load(&c, &x, &s, &in))) return rc;
    if (lyap) { rc = rms_lyapunov(&c, s, &in, &sr); goto out; }
    cli_check_coverage(&c, &x, &c.p, &sr);
    enum { NCOL = 7 };
    double *res = malloc(sr.count * NCOL * sizeof *res);
    if (!res) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
    /* the speeds on all cores (each its own integral, so the bytes do not
     * depend on the threads); the first failing speed in order is reported */
    size_t bad = sr.count;
    sky_error e;
    sky_error_clear(&e);
#pragma omp parallel for schedule(dynamic, 1)
    for (size_t k = 0; k < sr.count; k++) {
        sky_params p = c.p;
        p.speed = sky_range_value(&sr, k) / 3.6;
        sky_rms r;
        sky_error ek;
        if (sky_rms_eval(&p, &in, &r, &ek)) {
#pragma omp critical
            if (k < bad) { bad = k; e = ek; }
            continue;
        }
        double row[NCOL] = {sky_range_value(&sr, k), r.acc, r.phi, r.yc, r.acc_wd, r.wz, r.acc_w};
        memcpy(res + NCOL * k, row, sizeof row);
    }
    if (bad < sr.count) rc = cli_lib_error(&c, &e);
    sky_atomic_file *f;
    if (!rc && !(rc = cli_open_output(&c, &f))) {
        FILE *o = sky_atomic_stream(f);
        /* rms_acc_w only when a weighting was asked for */
        int ncol = x.weighting_given ? NCOL : NCOL - 1;
        fputs("speed_kmh,rms_acc,rms_phi,rms_y,rms_acc_wd,wz", o);
        if (x.weighting_given) fputs(",rms_acc_w", o);
        fputc('\n', o);
        for (size_t k = 0; k < sr.count; k++)
            for (int j = 0; j < ncol; j++) {
                cli_csv_num(o, res[NCOL * k + j]);
                fputc(j == ncol - 1 ? '\n' : ',', o);
            }
        rc = cli_commit_output(&c, f);
    }
    if (!rc && c.plot) {
        double *v = malloc(3 * sr.count * sizeof *v);
        if (v) {
            double *a = v + sr.count, *aw = a + sr.count;
            for (size_t k = 0; k < sr.count; k++) {
                v[k] = res[NCOL * k];
                a[k] = res[NCOL * k + 1];
                aw[k] = res[NCOL * k + 4];
            }
            char title[200];
            snprintf(title, sizeof title, "RMS lateral CG acceleration: %s%s",
                     x.spec ? x.spec : x.psdfile ? x.psdfile : x.proffile ? x.proffile : "periodic only",
                     x.periodic == SKY_PERIODIC_ADD ? " + periodic line" : "");
            sky_plot_series ser[2] = {{v, a, sr.count, "unweighted"}, {v, aw, sr.count, "Wd-weighted (EN 12299)"}};
            sky_plot_panel pan = {"speed v [km/h]", "RMS a_CG [m/s²]", title, 0, 0, NAN, NAN, NAN, NAN, ser, 2, 0, 0};
            rc = cli_plot(&c, c.plot, &pan, 1);
        } else {
            rc = cli_error(&c, EXIT_RUNTIME, "out of memory");
        }
        free(v);
    }
    free(res);
out:
    sky_spectrum_destroy(s);
    return rc;
}

/* ------------------------------------------------------------------ track */

static const char track_help[] =
    "Usage: skytrain track --spectrum NAME --length L --dx DX [--seed S] [--band LMIN:LMAX]\n"
    "\n"
    "A random track profile with the given spectrum, by the spectral representation\n"
    "(harmonics at n_k = k/(N dx) with the spectrum's power in each cell and uniform\n"
    "random phases, summed by an FFTW inverse transform).  Its variance equals the\n"
    "spectrum's integral over the band the grid resolves; the same seed gives the same\n"
    "bytes.  CSV: x_m, then left_m and right_m (independent tracks) for a vertical\n"
    "spectrum, or crosslevel_m for a cross-level one.\n"
    "\n"
    "  --spectrum NAME    a standard spectrum, a .spec file, or a tabulated PSD (.csv)\n"
    "  --quantity Q       what a .csv PSD holds: crosslevel or vertical  [crosslevel]\n"
    "  --length L         profile length, m (rounded up to an even number of samples)\n"
    "  --dx DX            sample spacing, m\n"
    "  --seed S           random seed, a whole number             [1]\n"
    "  --band LMIN:LMAX   wavelength band in m                    [the spectrum's own]\n"
    "\n"
    "Example:  skytrain track --spectrum ore-low-vertical --length 2000 --dx 0.05 -o t.csv\n\n";

int cmd_track(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"spectrum", required_argument, NULL, OPT_SPECTRUM}, {"length", required_argument, NULL, OPT_LENGTH},
        {"dx", required_argument, NULL, OPT_DX}, {"seed", required_argument, NULL, OPT_SEED},
        {"band", required_argument, NULL, OPT_BAND}, {"quantity", required_argument, NULL, OPT_QUANTITY},
        {0, 0, 0, 0}};
    cli_init(&c, "track", track_help, own, opts);
    const char *spec = NULL;
    int quantity = SKY_Q_CROSSLEVEL;
    double length = NAN, dx = NAN, nmin = NAN, nmax = NAN;
    uint64_t seed = 1;
    int rc;
    CLI_LOOP(&c, argc, argv, opts,
          case OPT_SPECTRUM: spec = optarg; break;
          case OPT_LENGTH: if ((rc = cli_double(&c, "--length", optarg, &length))) return rc; break;
          case OPT_DX: if ((rc = cli_double(&c, "--dx", optarg, &dx))) return rc; break;
          case OPT_SEED: {
              char *end;
              errno = 0;
              seed = strtoull(optarg, &end, 10);
              if (*end || !*optarg || *optarg == '-' || errno == ERANGE)
                  return cli_error(&c, EXIT_USAGE, "--seed must be a whole number from 0 to 2^64-1 (got '%s')", optarg);
              break;
          }
          case OPT_BAND: if ((rc = parse_band(&c, optarg, &nmin, &nmax))) return rc; break;
          case OPT_QUANTITY:
              if ((quantity = sky_quantity_parse(optarg)) < 0)
                  return cli_error(&c, EXIT_USAGE, "--quantity must be crosslevel or vertical (got '%s')", optarg);
              break;)
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (!spec) return cli_error(&c, EXIT_USAGE, "needs --spectrum NAME");
    if (!(length > 0)) return cli_error(&c, EXIT_USAGE, "needs --length L > 0 m");
    if (!(dx > 0)) return cli_error(&c, EXIT_USAGE, "needs --dx DX > 0 m");
    double q = length / dx;
    if (q > 1e9) return cli_error(&c, EXIT_USAGE, "--length/--dx gives %.3g samples; at most 1e9", q);
    if (q < 4 - 1e-9) return cli_error(&c, EXIT_USAGE, "--length (%g m) must cover at least 4 samples of --dx (%g m)", length, dx);
    size_t N = (size_t)ceil(q - 1e-9);
    if (N % 2) N++;
    sky_spectrum *s;
    if ((rc = cli_find_spectrum(&c, spec, quantity, SKY_TABLE_AUTO, &s))) return rc;
    if (isnan(nmin)) sky_spectrum_band(s, &nmin, &nmax);
    sky_quantity qt = sky_spectrum_quantity(s);
    size_t ncols = qt == SKY_Q_VERTICAL ? 2 : 1;
    /* the profile, and the synthesis's half spectrum, complex spectrum and real
     * transform: (8 ncols + 28) bytes a sample */
    char what[64];
    snprintf(what, sizeof what, "a track of %zu samples", N);
    if ((rc = cli_check_memory(&c, (8.0 * (double)ncols + 28.0) * (double)N, what))) {
        sky_spectrum_destroy(s);
        return rc;
    }
    double *x = malloc(ncols * N * sizeof *x);
    sky_error e;
    sky_error_clear(&e);
    if (!x) rc = cli_error(&c, EXIT_RUNTIME, "out of memory for %zu samples", N);
    else if (sky_track_synthesize(s, 1.0, nmin, nmax, N, dx, seed, ncols, x, &e)) rc = cli_lib_error(&c, &e);
    sky_atomic_file *f;
    if (!rc && !(rc = cli_open_output(&c, &f))) {
        FILE *o = sky_atomic_stream(f);
        if (ncols == 2) fputs("x_m,left_m,right_m\n", o);
        else fprintf(o, "x_m,%s_m\n", sky_quantity_name(qt));
        for (size_t k = 0; k < N; k++) {
            fprintf(o, "%.10g", (double)k * dx);
            for (size_t j = 0; j < ncols; j++) fprintf(o, ",%.10e", x[j * N + k]);
            fputc('\n', o);
        }
        rc = cli_commit_output(&c, f);
    }
    free(x);
    sky_spectrum_destroy(s);
    return rc;
}

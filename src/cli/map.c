/* skytrain program — `map`: comfort maps over speeds × design parameters. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"

static const char map_help[] =
    "Usage: skytrain map --speeds SPEEDS [--vary NAME=VALUES]...\n"
    "                    (--spectrum NAME | --psd FILE | --profile FILE) [--periodic]\n"
    "                    [--threads N] [--format csv|npy] [-o FILE] [--plot FILE] [--quiet]\n"
    "                    [--outputs LIST] [--best [--limit NAME=MAX,...]]\n"
    "                    [every option of skytrain rms] [model options]\n"
    "       skytrain map --model FILE --speeds SPEEDS [--vary NAME=VALUES]... [--output NAME]\n"
    "                    [--set NAME=VALUE]... (--spectrum NAME | --psd FILE | --profile FILE) ...\n"
    "\n"
    "The comfort figures of skytrain rms over a whole grid of speeds and design\n"
    "parameters at once, on the batched multi-core engine (include/skytrain/map.h):\n"
    "every point equals what skytrain rms prints for the same parameters.\n"
    "CSV in long form, one row per grid point (speed slowest, the last --vary fastest):\n"
    "speed_kmh, each varied parameter (NAME with its unit), rms_acc (m/s^2), rms_acc_wd\n"
    "(m/s^2, Wd-weighted), wz (Sperling, -), with --weighting rms_acc_w (m/s^2), and with\n"
    "--periodic periodic_amp (m/s^2, the amplitude of the harmonic's CG acceleration).\n"
    "--outputs chooses the columns after the parameters, among them rms_phi (rad, RMS\n"
    "cabin angle) and rms_y (m, RMS CG displacement y_c): the swing that sets the\n"
    "clearance in the guideway.  An undamped point (damping 0) whose resonance lies\n"
    "in the band is inf.\n"
    "\n"
    "  --speeds SPEEDS    speeds in km/h: one (50), a list in increasing order (10,50,80),\n"
    "                     or F:T:S from F by S up to T (T included when on the step) (required)\n"
    "  --vary N=VALUES    vary parameter N (mass inertia lc a b damping wavelength amplitude\n"
    "                     gravity) over one value, a list in increasing order (b=0.1,0.3,0.6),\n"
    "                     or N=F:T:C, C values from F to T, both ends (C = 1 only when\n"
    "                     F = T); up to 4 times\n"
    "  --outputs LIST     the output columns, in this order, from rms_acc rms_acc_wd wz\n"
    "                     rms_acc_w (needs --weighting) rms_phi rms_y periodic_amp (needs\n"
    "                     --periodic)  [rms_acc,rms_acc_wd,wz (+rms_acc_w, +periodic_amp)]\n"
    "  --best             per speed, the grid point of least rms_acc_wd that meets the\n"
    "                     limits: one line per speed with its parameters and outputs, on\n"
    "                     standard output when -o FILE takes the map, else on standard\n"
    "                     error; a warning when it lies on an end of a --vary range (the\n"
    "                     optimum may lie outside the grid).  No admissible point at any\n"
    "                     speed: status 1 (the map is still written)\n"
    "  --limit N=MAX,...  with --best: admit only points with output N <= MAX (N as for\n"
    "                     --outputs, or without rms_: phi=0.05 is rms_phi <= 0.05 rad)\n"
    "  --threads N        worker threads (results are the same for any N)  [all cores]\n"
    "  --format csv|npy   npy: a NumPy .npy array of float64, shape (points, columns),\n"
    "                     the columns of the CSV in order (docs/comfort-maps.md)  [csv]\n"
    "  --plot FILE        two swept axes: heat map of rms_acc_wd with contours, the best\n"
    "                     design per speed (speed an axis; else the best point) marked and\n"
    "                     the fixed parameters in the caption; one swept axis: curves.\n"
    "                     .png .svg .pdf\n"
    "  --slice N=V[,N=V]  three or four swept axes: the plane of the figure, each named\n"
    "                     axis (speed or a --vary name) at its grid value V\n"
    "  --quiet            no progress bar (it is drawn only when stderr is a terminal)\n"
    "  --model FILE       map a model file instead (docs/models.md; a bare NAME is\n"
    "                     models/NAME.model, e.g. meisinger-cabin): --vary NAME=VALUES\n"
    "                     sweeps any free model parameter (SI units, column NAME), on\n"
    "                     the general path; the crosslevel inputs are excited, each\n"
    "                     with its delay x/v and derivative, so the axle spacings come\n"
    "                     from the file (--axle-spacing, --bogie-spacing unused); a\n"
    "                     parameter speed is set to each speed.  The columns are of\n"
    "                     one model output: for one in m/s^2 rms_acc, rms_acc_wd, wz;\n"
    "                     for any other rms_NAME alone, in its unit.  Not with --plot,\n"
    "                     --best, --periodic\n"
    "  --output NAME      with --model: the output mapped  [the first in m/s^2]\n"
    "  --set NAME=VALUE   with --model: a fixed model parameter (repeatable); the model\n"
    "                     options (--mass, --lc, ...) set the parameter of their name\n"
    "  (and --band --periodic --periodic-only --axle-spacing --bogie-spacing --weighting\n"
    "   --quantity and the Welch options exactly as for skytrain rms)\n"
    "\n"
    "Example:  skytrain map --speeds 10:100:10 --vary b=0.05:0.6:12 \\\n"
    "              --spectrum ore-low-crosslevel --periodic --plot map.png -o map.csv\n"
    "          skytrain map --speeds 30:90:30 --vary lc=1:6:11 --vary damping=0.05:0.3:6 \\\n"
    "              --spectrum ore-low-crosslevel --outputs rms_acc_wd,rms_phi,rms_y \\\n"
    "              --best --limit phi=0.0017,y=0.005 -o map.csv\n"
    "          skytrain map --model meisinger-cabin --speeds 30:90:30 --vary La=1:3:5 \\\n"
    "              --spectrum ore-low-crosslevel -o map.csv\n\n";

enum { OPT_VARY = OPT_FIRST_OWN + 120, OPT_THREADS, OPT_FORMAT, OPT_QUIET, OPT_MAPSPEEDS, OPT_OUTPUTS, OPT_BEST,
       OPT_LIMIT, OPT_SLICE, OPT_MMODEL, OPT_MSET, OPT_MOUTPUT };

static const char *param_unit_suffix(int i)
{
    static const char *u[SKY_PARAM_COUNT] = {"_kg", "_kgm2", "_m", "_m", "_m", "_mps", "_m", "_m", "", "_mps2"};
    return (i >= 0 && i < SKY_PARAM_COUNT) ? u[i] : "";
}

/* Units of the parameters, as the column suffixes say them. */
static const char *param_unit(int i)
{
    static const char *u[SKY_PARAM_COUNT] = {"kg", "kg m^2", "m", "m", "m", "m/s", "m", "m", "", "m/s^2"};
    return (i >= 0 && i < SKY_PARAM_COUNT) ? u[i] : "";
}

/* The outputs of the engine by name, in their canonical order; periodic_amp
 * (column id 0) is a column, not an output one may limit. */
static const unsigned map_outputs[] = {SKY_MAP_ACC, SKY_MAP_ACC_WD, SKY_MAP_WZ, SKY_MAP_ACC_W, SKY_MAP_PHI, SKY_MAP_YC};
enum { NMAPOUT = sizeof map_outputs / sizeof map_outputs[0], MAXCOL = NMAPOUT + 1 };

static const char *col_name(unsigned col) { return col ? sky_map_output_name(col) : "periodic_amp"; }

static double col_value(const sky_map_result *r, unsigned col)
{
    return col ? sky_map_result_value(r, col) : r->periodic;
}

/* "rms_acc rms_acc_wd ... [periodic_amp]" for the messages */
static const char *output_list(int with_periodic)
{
    static char buf[160];
    size_t n = 0;
    for (size_t i = 0; i < NMAPOUT; i++)
        n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%s", i ? " " : "", sky_map_output_name(map_outputs[i]));
    if (with_periodic) snprintf(buf + n, sizeof buf - n, " periodic_amp");
    return buf;
}

/* One output name of --outputs or --limit: its column id, or an exit status
 * (as a negative number) after the message. */
static int output_name(const cli *c, const char *opt, const char *name, int allow_periodic, int weighting,
                       int periodic, unsigned *col)
{
    if (allow_periodic && strcmp(name, "periodic_amp") == 0) {
        if (!periodic)
            return cli_error(c, EXIT_USAGE, "%s: periodic_amp needs --periodic or --periodic-only", opt);
        *col = 0;
        return 0;
    }
    unsigned bit = sky_map_output_parse(name);
    if (!bit)
        return cli_error(c, EXIT_USAGE, "%s: unknown output '%s' (one of %s)", opt, name, output_list(allow_periodic));
    if (bit == SKY_MAP_ACC_W && !weighting)
        return cli_error(c, EXIT_USAGE, "%s: rms_acc_w needs --weighting W (the weighting it is weighted with)", opt);
    *col = bit;
    return 0;
}

/* --outputs LIST: the columns in the order given. */
static int parse_outputs(const cli *c, const char *arg, int weighting, int periodic, unsigned *cols, size_t *ncols)
{
    char buf[256];
    if (strlen(arg) >= sizeof buf) return cli_error(c, EXIT_USAGE, "--outputs: the list is too long");
    strcpy(buf, arg);
    *ncols = 0;
    char *save = NULL;
    for (char *q = buf;; q = NULL) {
        char *t = strtok_r(q, ",", &save);
        if (!t) break;
        unsigned col = 0;
        int rc = output_name(c, "--outputs", t, 1, weighting, periodic, &col);
        if (rc) return rc;
        for (size_t j = 0; j < *ncols; j++)
            if (cols[j] == col) return cli_error(c, EXIT_USAGE, "--outputs: %s is given twice", col_name(col));
        cols[(*ncols)++] = col;
    }
    if (*ncols == 0)
        return cli_error(c, EXIT_USAGE, "--outputs: '%s' names no output (one of %s)", arg, output_list(1));
    return 0;
}

/* --limit NAME=MAX,... */
static int parse_limits(const cli *c, const char *arg, int weighting, sky_map_limit *lim, size_t *nlim)
{
    char buf[256];
    if (strlen(arg) >= sizeof buf) return cli_error(c, EXIT_USAGE, "--limit: the list is too long");
    strcpy(buf, arg);
    *nlim = 0;
    char *save = NULL;
    for (char *q = buf;; q = NULL) {
        char *t = strtok_r(q, ",", &save);
        if (!t) break;
        char *eq = strchr(t, '=');
        if (!eq)
            return cli_error(c, EXIT_USAGE, "--limit: '%s' is not NAME=MAX (e.g. rms_phi=0.05, in rad)", t);
        *eq = '\0';
        unsigned bit = 0;
        int rc = output_name(c, "--limit", t, 0, weighting, 0, &bit);
        if (rc) return rc;
        sky_error e;
        double max;
        if (sky_parse_double(eq + 1, &max, &e))
            return cli_error(c, EXIT_USAGE, "--limit %s=%s: %s", t, eq + 1, e.msg);
        if (!(max >= 0))
            return cli_error(c, EXIT_USAGE, "--limit %s=%s: MAX must be >= 0 (an RMS is never negative)", t, eq + 1);
        for (size_t j = 0; j < *nlim; j++)
            if (lim[j].output == bit)
                return cli_error(c, EXIT_USAGE, "--limit: %s is limited twice", sky_map_output_name(bit));
        lim[*nlim].output = bit;
        lim[*nlim].max = max;
        (*nlim)++;
    }
    if (*nlim == 0) return cli_error(c, EXIT_USAGE, "--limit: '%s' names no limit (NAME=MAX,...)", arg);
    return 0;
}

/* "rms_phi <= 0.05 rad, rms_y <= 0.01 m" */
static void print_limits(FILE *o, const sky_map_limit *lim, size_t nlim)
{
    for (size_t l = 0; l < nlim; l++) {
        fprintf(o, "%s%s <= ", l ? ", " : "", sky_map_output_name(lim[l].output));
        cli_csv_num(o, lim[l].max);
        if (strcmp(sky_map_output_unit(lim[l].output), "-")) fprintf(o, " %s", sky_map_output_unit(lim[l].output));
    }
}

/* The --best lines (one per speed) on o and the edge warnings on stderr;
 * EXIT_RUNTIME when no speed has an admissible point. */
static int report_best(const cli *c, FILE *o, const sky_map_spec *spec, const sky_range *sr,
                       const sky_map_best *best, const unsigned *cols, size_t ncols, const sky_map_limit *lim,
                       size_t nlim)
{
    size_t found = 0;
    for (size_t s = 0; s < spec->nspeeds; s++) found += best[s].index != SIZE_MAX;
    if (!found) {
        fprintf(stderr, "skytrain: %s: no grid point meets the limits (", c->cmd);
        print_limits(stderr, lim, nlim);
        /* with a figure, standard output is held and goes out only on success (main.c) */
        if (c->plot && (!c->output || strcmp(c->output, "-") == 0))
            fprintf(stderr, ") at any speed; the figure is written, the map on standard output is not (give -o FILE):"
                            " relax --limit or widen the grid\n");
        else
            fprintf(stderr, ") at any speed; the map is written: relax --limit or widen the grid\n");
        return EXIT_RUNTIME;
    }
    for (size_t s = 0; s < spec->nspeeds; s++) {
        const sky_map_best *b = &best[s];
        fputs("best at ", o);
        cli_csv_num(o, sky_range_value(sr, s));
        fputs(" km/h: ", o);
        if (b->index == SIZE_MAX) {
            fputs("no grid point meets the limits (", o);
            print_limits(o, lim, nlim);
            fputs(")\n", o);
            continue;
        }
        size_t per = 1, coord[SKY_MAP_MAX_AXES];
        for (size_t i = 0; i < spec->naxes; i++) per *= spec->axes[i].count;
        size_t rest = b->index % per;
        for (size_t i = spec->naxes; i-- > 0;) {
            coord[i] = rest % spec->axes[i].count;
            rest /= spec->axes[i].count;
        }
        for (size_t i = 0; i < spec->naxes; i++) {
            int pi = spec->axes[i].param;
            fprintf(o, "%s = ", sky_param_name(pi));
            cli_csv_num(o, sky_map_axis_value(&spec->axes[i], coord[i]));
            fprintf(o, "%s%s, ", *param_unit(pi) ? " " : "", param_unit(pi));
        }
        /* the figure first, then the other columns, then what only a limit asked for */
        unsigned shown[MAXCOL + NMAPOUT];
        size_t ns = 0;
        shown[ns++] = SKY_MAP_ACC_WD;
        for (size_t k = 0; k < ncols; k++) if (cols[k] != SKY_MAP_ACC_WD) shown[ns++] = cols[k];
        for (size_t l = 0; l < nlim; l++) {
            int have = 0;
            for (size_t k = 0; k < ns; k++) have |= shown[k] == lim[l].output;
            if (!have) shown[ns++] = lim[l].output;
        }
        for (size_t k = 0; k < ns; k++) {
            fprintf(o, "%s%s = ", k ? ", " : "", col_name(shown[k]));
            cli_csv_num(o, col_value(&b->result, shown[k]));
            const char *u = shown[k] ? sky_map_output_unit(shown[k]) : "m/s^2";
            if (strcmp(u, "-")) fprintf(o, " %s", u);
        }
        fputc('\n', o);
        fflush(o);   /* on standard output: its warning (held on stderr) follows it, not precedes it */
        if (b->edge) {
            fprintf(stderr, "skytrain: %s: warning: at ", c->cmd);
            cli_csv_num(stderr, sky_range_value(sr, s));
            fputs(" km/h the best point lies on the grid's edge (", stderr);
            int first = 1;
            for (size_t i = 0; i < spec->naxes; i++) {
                if (!(b->edge & (1u << i))) continue;
                int pi = spec->axes[i].param;
                fprintf(stderr, "%s%s = ", first ? "" : "; ", sky_param_name(pi));
                cli_csv_num(stderr, sky_map_axis_value(&spec->axes[i], coord[i]));
                fprintf(stderr, "%s%s is an end of its --vary range", *param_unit(pi) ? " " : "", param_unit(pi));
                first = 0;
            }
            fputs("): the optimum may lie outside it; widen the range\n", stderr);
        }
    }
    return EXIT_OK;
}

/* The .npy header (format 1.0): magic, version, little-endian header length,
 * a Python dict literal padded with spaces to a multiple of 64 bytes. */
static void npy_header(FILE *o, size_t rows, size_t cols)
{
    char dict[256];
    int n = snprintf(dict, sizeof dict, "{'descr': '<f8', 'fortran_order': False, 'shape': (%zu, %zu), }", rows, cols);
    size_t total = 10 + (size_t)n + 1;
    size_t pad = (64 - total % 64) % 64;
    unsigned short hl = (unsigned short)(n + 1 + pad);
    fwrite("\x93NUMPY\x01\x00", 1, 8, o);
    unsigned char le[2] = {(unsigned char)(hl & 0xff), (unsigned char)(hl >> 8)};
    fwrite(le, 1, 2, o);
    fwrite(dict, 1, (size_t)n, o);
    for (size_t k = 0; k < pad; k++) fputc(' ', o);
    fputc('\n', o);
}

static void progress(size_t done, size_t total, double t0)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double el = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec - t0, rate = el > 0 ? (double)done / el : 0;
    int w = 30, fill = total ? (int)((double)w * (double)done / (double)total) : w;
    char bar[40];
    for (int i = 0; i < w; i++) bar[i] = i < fill ? '#' : '.';
    bar[w] = '\0';
    double left = rate > 0 ? (double)(total - done) / rate : 0;
    fprintf(stderr, "\r[%s] %3.0f%%  %zu/%zu points  %.3g points/s  %.0f s left ", bar,
            total ? 100.0 * (double)done / (double)total : 100.0, done, total, rate, left);
    fflush(stderr);
}

static int cmd_map_run(cli *cp, sky_model *model, const char *model_arg, const char *model_out,
                       sky_map_source **msrc, const char *speeds, const char **vary, size_t nvary, size_t threads,
                       int npy, int quiet, int want_best, const char *outputs_arg, const char *limit_arg,
                       const char *slice, cli_excitation *xp);

int cmd_map(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        EXCITATION_OPTIONS, {"speeds", required_argument, NULL, OPT_MAPSPEEDS},
        {"vary", required_argument, NULL, OPT_VARY}, {"threads", required_argument, NULL, OPT_THREADS},
        {"format", required_argument, NULL, OPT_FORMAT}, {"quiet", no_argument, NULL, OPT_QUIET},
        {"plot", required_argument, NULL, OPT_PLOT}, {"outputs", required_argument, NULL, OPT_OUTPUTS},
        {"best", no_argument, NULL, OPT_BEST}, {"limit", required_argument, NULL, OPT_LIMIT},
        {"slice", required_argument, NULL, OPT_SLICE}, {"model", required_argument, NULL, OPT_MMODEL},
        {"set", required_argument, NULL, OPT_MSET}, {"output", required_argument, NULL, OPT_MOUTPUT}, {0, 0, 0, 0}};
    cli_init(&c, "map", map_help, own, opts);
    const char *slice = NULL;
    const char *speeds = NULL;
    const char *vary[SKY_MAP_MAX_AXES];
    size_t nvary = 0, threads = 0;
    int npy = 0, quiet = 0, want_best = 0, rc;
    const char *outputs_arg = NULL, *limit_arg = NULL;
    const char *model_arg = NULL, *model_out = NULL, *sets[64];   /* --model FILE (docs/models.md) */
    size_t nsets = 0;
    sky_model *model = NULL;
    sky_map_source *msrc = NULL;
    cli_excitation x;
    cli_excitation_init(&x);
    for (int opt; (opt = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {
        switch (opt) {
        case OPT_MAPSPEEDS: speeds = optarg; continue;
        case OPT_VARY:
            if (nvary == SKY_MAP_MAX_AXES)
                return cli_error(&c, EXIT_USAGE, "--vary given more than %d times", SKY_MAP_MAX_AXES);
            vary[nvary++] = optarg;
            continue;
        case OPT_THREADS:
            if ((rc = cli_count(&c, "--threads", optarg, 1024, &threads))) return rc;
            continue;
        case OPT_FORMAT:
            if (strcmp(optarg, "csv") == 0) npy = 0;
            else if (strcmp(optarg, "npy") == 0) npy = 1;
            else return cli_error(&c, EXIT_USAGE, "--format must be csv or npy (got '%s')", optarg);
            continue;
        case OPT_QUIET: quiet = 1; continue;
        case OPT_OUTPUTS: outputs_arg = optarg; continue;
        case OPT_BEST: want_best = 1; continue;
        case OPT_LIMIT: limit_arg = optarg; continue;
        case OPT_PLOT: c.plot = optarg; continue;
        case OPT_SLICE: slice = optarg; continue;
        case OPT_MMODEL: model_arg = optarg; continue;
        case OPT_MOUTPUT: model_out = optarg; continue;
        case OPT_MSET:
            if (nsets == sizeof sets / sizeof sets[0]) return cli_error(&c, EXIT_USAGE, "--set given more than 64 times");
            sets[nsets++] = optarg;
            continue;
        }
        if ((rc = cli_excitation_option(&c, opt, optarg, &x)) >= 0) { if (rc) return rc; continue; }
        if ((rc = cli_common(&c, opt, optarg, argv)) >= 0) return rc;
    }
    if (model_arg) {
        if ((rc = cli_model_finish(&c, model_arg, sets, nsets, argc, argv, &model))) {
            sky_model_destroy(model);
            return rc;
        }
        const char *no = c.plot ? "--plot" : want_best ? "--best" : x.periodic != SKY_PERIODIC_NONE ? "--periodic" : NULL;
        if (no) {
            sky_model_destroy(model);
            return cli_error(&c, EXIT_USAGE, "%s is for the built-in cabin; map --model takes the spectrum part, "
                             "CSV or npy (docs/comfort-maps.md)", no);
        }
    } else {
        if ((rc = cli_finish(&c, argc, argv))) return rc;
        if (nsets || model_out)
            return cli_error(&c, EXIT_USAGE, "%s needs --model FILE", nsets ? "--set" : "--output");
    }
    rc = cmd_map_run(&c, model, model_arg, model_out, &msrc, speeds, vary, nvary, threads, npy, quiet, want_best,
                     outputs_arg, limit_arg, slice, &x);
    sky_map_source_destroy(msrc);
    sky_model_destroy(model);
    return rc;
}

static int cmd_map_run(cli *cp, sky_model *model, const char *model_arg, const char *model_out,
                       sky_map_source **msrc, const char *speeds, const char **vary, size_t nvary, size_t threads,
                       int npy, int quiet, int want_best, const char *outputs_arg, const char *limit_arg,
                       const char *slice, cli_excitation *xp)
{
    cli c = *cp;
    cli_excitation x = *xp;
    int rc;
    if (!speeds) return cli_error(&c, EXIT_USAGE, "needs --speeds (km/h: 50, 10,50,80 or FROM:TO:STEP)");
    if (npy && !c.output) return cli_error(&c, EXIT_USAGE, "--format npy needs -o FILE (binary output)");
    if (limit_arg && !want_best) return cli_error(&c, EXIT_USAGE, "--limit needs --best (it limits the best point)");
    int periodic = x.periodic != SKY_PERIODIC_NONE;
    unsigned cols[MAXCOL];
    size_t ncols = 0;
    const char *model_rms_name = NULL;   /* a model output not in m/s^2: its column's name */
    if (outputs_arg) {
        if ((rc = parse_outputs(&c, outputs_arg, x.weighting_given, periodic, cols, &ncols))) return rc;
    } else {
        cols[ncols++] = SKY_MAP_ACC;
        cols[ncols++] = SKY_MAP_ACC_WD;
        cols[ncols++] = SKY_MAP_WZ;
        if (x.weighting_given) cols[ncols++] = SKY_MAP_ACC_W;
        if (periodic) cols[ncols++] = 0;
    }
    for (size_t k = 0; model && k < ncols; k++)
        if (cols[k] == SKY_MAP_PHI || cols[k] == SKY_MAP_YC)
            return cli_error(&c, EXIT_USAGE, "--outputs %s: with --model the columns are of one model output; map "
                             "the angle or displacement with --output NAME (skytrain params --model %s --json lists "
                             "the outputs)", col_name(cols[k]), model_arg);
    sky_map_limit lim[NMAPOUT];
    size_t nlim = 0;
    if (limit_arg && (rc = parse_limits(&c, limit_arg, x.weighting_given, lim, &nlim))) return rc;
    sky_range sr;
    if ((rc = cli_speeds(&c, speeds, &sr))) return rc;
    sky_error e;
    sky_error_clear(&e);
    sky_map_spec spec;
    sky_map_spec_init(&spec, NULL, NULL);
    spec.base = c.p;
    for (size_t i = 0; i < nvary; i++) {
        if (model) {
            if (sky_map_model_axis_parse(model, vary[i], &spec.axes[i], &e))
                return cli_error(&c, EXIT_USAGE, "--vary: %s", e.msg);
            for (size_t j = 0; j < i; j++)
                if (spec.axes[j].param == spec.axes[i].param)
                    return cli_error(&c, EXIT_USAGE, "--vary %s: already varied by --vary %s", vary[i], vary[j]);
            continue;
        }
        if (sky_map_axis_parse(vary[i], &spec.axes[i], &e)) return cli_error(&c, EXIT_USAGE, "--vary: %s", e.msg);
        if (spec.axes[i].param == sky_param_index("speed"))
            return cli_error(&c, EXIT_USAGE, "--vary %s: the speeds are --speeds FROM:TO:STEP, not a --vary axis",
                             vary[i]);
        for (size_t j = 0; j < i; j++)
            if (spec.axes[j].param == spec.axes[i].param)
                return cli_error(&c, EXIT_USAGE, "--vary %s: %s is already varied by --vary %s", vary[i],
                                 sky_param_name(spec.axes[i].param), vary[j]);
    }
    spec.naxes = nvary;
    /* a grid far too large for any run is a usage error, not an endless one */
    double points = (double)sr.count;
    for (size_t i = 0; i < nvary; i++) points *= (double)spec.axes[i].count;
    if (points > 1e10)
        return cli_error(&c, EXIT_USAGE, "the grid has %.3g points; at most 1e10", points);
    double *sp = malloc(sr.count * sizeof *sp);
    if (!sp) return cli_error(&c, EXIT_RUNTIME, "out of memory");
    for (size_t k = 0; k < sr.count; k++) sp[k] = sky_range_value(&sr, k) / 3.6;
    spec.speeds = sp;
    spec.nspeeds = sr.count;
    spec.threads = (int)threads;
    if (model) {   /* the model's output: --output NAME, else its first in m/s^2 */
        int oi = -1;
        if (model_out) {
            if ((oi = sky_model_output_index(model, model_out)) < 0) {
                free(sp);
                return cli_error(&c, EXIT_USAGE, "--output %s: model %s has no output '%s' (skytrain params --model "
                                 "%s --json lists them)", model_out, sky_model_file(model), model_out, model_arg);
            }
        } else {
            for (size_t i = 0; i < sky_model_noutputs(model) && oi < 0; i++)
                if (strcmp(sky_model_output_unit(model, i), "m/s^2") == 0) oi = (int)i;
            if (oi < 0) {
                free(sp);
                return cli_error(&c, EXIT_USAGE, "model %s has no output in m/s^2: name one with --output NAME",
                                 sky_model_file(model));
            }
        }
        /* an output not in m/s^2 (an angle, a displacement, a force): its RMS
         * alone, named for it; the Wd/Sperling/weighted figures are for
         * accelerations only (found in review: phi came out as rms_acc) */
        if (strcmp(sky_model_output_unit(model, (size_t)oi), "m/s^2") != 0) {
            for (size_t k = 0; k < ncols; k++)
                if (outputs_arg && cols[k] != SKY_MAP_ACC) {
                    free(sp);
                    return cli_error(&c, EXIT_USAGE, "--outputs %s: output %s is in %s, not m/s^2: only its RMS is "
                                     "mapped (--outputs rms_acc, or no --outputs)", col_name(cols[k]),
                                     sky_model_output_name(model, (size_t)oi), sky_model_output_unit(model, (size_t)oi));
                }
            ncols = 1;
            cols[0] = SKY_MAP_ACC;
            model_rms_name = sky_model_output_name(model, (size_t)oi);
        }
        const sky_map_model *mm;
        if (sky_map_source_create(model, SKY_MQ_CROSSLEVEL, (size_t)oi, spec.axes, nvary, (int)threads, msrc, &mm,
                                  &e)) {
            free(sp);
            return cli_error(&c, cli_status_for(e.code), "--model %s: %s", model_arg, e.msg);
        }
        spec.model = mm;
        spec.path = SKY_MAP_GENERAL;
    }
    sky_spectrum *s = NULL;
    sky_map_plan *plan = NULL;
    sky_map_result *blk = NULL;
    double *keep = NULL;
    sky_map_best *best = NULL;
    sky_atomic_file *f = NULL;
    if ((rc = cli_excitation_load(&c, &x, &s, &spec.input))) goto out;
    cli_check_coverage(&c, &x, &c.p, &sr);
    /* the columns, what the limits and the best point read, what the figure draws: only those */
    spec.outputs = 0;
    for (size_t k = 0; k < ncols; k++) spec.outputs |= cols[k];
    for (size_t l = 0; l < nlim; l++) spec.outputs |= lim[l].output;
    if (want_best) spec.outputs |= SKY_MAP_ACC_WD;
    if (c.plot) spec.outputs |= SKY_MAP_ACC | SKY_MAP_ACC_WD;
    if (!spec.outputs) spec.outputs = SKY_MAP_ACC;   /* periodic_amp alone: the cheapest integral beside it */
    if (sky_map_plan_create(&spec, &plan, &e)) { rc = cli_lib_error(&c, &e); goto out; }
    size_t total = sky_map_plan_size(plan);
    fig_slice sl;   /* the plane of the figure */
    if (slice && !c.plot) { rc = cli_error(&c, EXIT_USAGE, "--slice picks the plane of --plot FILE: give both"); goto out; }
    if (c.plot && (rc = fig_map_slice(&c, slice, plan, &spec, &sr, &sl))) goto out;
    if (c.plot && total > 4000000) {
        rc = cli_error(&c, EXIT_USAGE, "--plot: %zu points are too many for a figure (at most 4e6)", total);
        goto out;
    }
    size_t ncol = 1 + nvary + ncols;
    if (want_best && !(best = malloc(sr.count * sizeof *best))) {
        rc = cli_error(&c, EXIT_RUNTIME, "out of memory");
        goto out;
    }
    sky_map_best_init(plan, best);
    enum { BLOCK = 16384 };
    blk = malloc(BLOCK * sizeof *blk);
    keep = c.plot ? malloc(2 * total * sizeof *keep) : NULL;  /* acc, then acc_wd */
    if (!blk || (c.plot && !keep)) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
    if ((rc = cli_open_output(&c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    if (npy) {
        npy_header(o, total, ncol);
    } else {
        fputs("speed_kmh", o);
        for (size_t i = 0; i < nvary; i++)
            if (model)   /* in the model file's SI unit */
                fprintf(o, ",%s", sky_model_param_name(model, (size_t)(spec.axes[i].param - SKY_MAP_MODEL_PARAM)));
            else
                fprintf(o, ",%s%s", sky_param_name(spec.axes[i].param), param_unit_suffix(spec.axes[i].param));
        for (size_t k = 0; k < ncols; k++)
            if (model_rms_name) fprintf(o, ",rms_%s", model_rms_name);
            else fprintf(o, ",%s", col_name(cols[k]));
        fputc('\n', o);
    }
    int bar = !quiet && isatty(2);
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double t0 = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
    for (size_t first = 0; first < total; first += BLOCK) {
        size_t cnt = total - first < BLOCK ? total - first : BLOCK;
        if (sky_map_execute(plan, first, cnt, blk, &e)) {
            sky_atomic_abort(f);
            f = NULL;
            rc = cli_lib_error(&c, &e);
            goto out;
        }
        if (best && sky_map_best_update(plan, SKY_MAP_ACC_WD, lim, nlim, first, cnt, blk, best, &e)) {
            rc = cli_lib_error(&c, &e);
            goto out;
        }
        for (size_t k = 0; k < cnt; k++) {
            size_t coords[1 + SKY_MAP_MAX_AXES];
            sky_params p;
            sky_map_plan_point(plan, first + k, &p, coords, NULL);
            double row[1 + SKY_MAP_MAX_AXES + MAXCOL];
            size_t j = 0;
            row[j++] = sky_range_value(&sr, coords[0]);  /* km/h, as given */
            for (size_t i = 0; i < nvary; i++) row[j++] = sky_map_axis_value(&spec.axes[i], coords[1 + i]);
            for (size_t q = 0; q < ncols; q++) row[j++] = col_value(&blk[k], cols[q]);
            if (keep) { keep[first + k] = blk[k].acc; keep[total + first + k] = blk[k].acc_wd; }
            if (npy) {
                fwrite(row, sizeof row[0], j, o);
            } else {
                for (size_t q = 0; q < j; q++) { if (q) fputc(',', o); cli_csv_num(o, row[q]); }
                fputc('\n', o);
            }
        }
        if (bar) progress(first + cnt, total, t0);
    }
    if (bar) fputc('\n', stderr);
    /* no admissible point at any speed is status 1, yet the map is a result:
     * it is closed now and moved into place after the figure, here, rather
     * than by cli_outputs_finish (which drops the outputs of a failed run) */
    size_t none = 0;
    for (size_t s = 0; best && s < sr.count; s++) none += best[s].index == SIZE_MAX;
    int keep_anyway = best && none == sr.count;
    if (keep_anyway) {
        rc = sky_atomic_close(f, &e) ? cli_lib_error(&c, &e) : 0;
        if (rc) f = NULL;   /* freed */
    } else {
        rc = cli_commit_output(&c, f);
        f = NULL;
    }
    if (!rc && c.plot) {
        char src[300];
        snprintf(src, sizeof src, "%s%s%s", x.spec ? "spectrum " : x.psdfile ? "PSD " : x.proffile ? "profile " : "",
                 x.spec ? x.spec : x.psdfile ? x.psdfile : x.proffile ? x.proffile : "the paper's harmonic only",
                 x.periodic == SKY_PERIODIC_ADD ? " + the paper's harmonic" : "");
        rc = fig_map(&c, c.plot, plan, &spec, &sr, &sl, src, keep);
    }
    if (!rc && keep_anyway) {
        rc = sky_atomic_commit(f, &e) ? cli_lib_error(&c, &e) : 0;
        f = NULL;
        if (!rc) fflush(stdout);   /* the map on standard output is out before the status-1 return */
    }
    /* the best lines: on standard output when -o FILE holds the map, else beside the warnings */
    if (!rc && best)
        rc = report_best(&c, c.output && strcmp(c.output, "-") ? stdout : stderr, &spec, &sr, best, cols, ncols,
                         lim, nlim);
out:
    sky_atomic_abort(f);
    free(blk);
    free(keep);
    free(best);
    free(sp);
    sky_map_plan_destroy(plan);
    sky_spectrum_destroy(s);
    return rc;
}

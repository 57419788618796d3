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
    "Usage: skytrain map --speeds FROM:TO:STEP [--vary NAME=FROM:TO:COUNT]...\n"
    "                    (--spectrum NAME | --psd FILE | --profile FILE) [--periodic]\n"
    "                    [--threads N] [--format csv|npy] [-o FILE] [--plot FILE] [--quiet]\n"
    "                    [every option of skytrain rms] [model options]\n"
    "\n"
    "The comfort figures of skytrain rms over a whole grid of speeds and design\n"
    "parameters at once, on the batched multi-core engine (include/skytrain/map.h):\n"
    "every point equals what skytrain rms prints for the same parameters.\n"
    "CSV in long form, one row per grid point (speed slowest, the last --vary fastest):\n"
    "speed_kmh, each varied parameter (NAME with its unit), rms_acc (m/s^2), rms_acc_wd\n"
    "(m/s^2, Wd-weighted), wz (Sperling, -), with --weighting rms_acc_w (m/s^2), and with\n"
    "--periodic periodic_amp (m/s^2, the amplitude of the harmonic's CG acceleration).\n"
    "An undamped point (damping 0) whose resonance lies in the band is inf.\n"
    "\n"
    "  --speeds F:T:S     speeds in km/h from F by S up to T (T included when on the step) (required)\n"
    "  --vary N=F:T:C     vary parameter N (mass inertia lc a b damping wavelength amplitude\n"
    "                     gravity) over C values from F to T, both ends; up to 4 times\n"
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
    "  (and --band --periodic --periodic-only --axle-spacing --bogie-spacing --weighting\n"
    "   --quantity and the Welch options exactly as for skytrain rms)\n"
    "\n"
    "Example:  skytrain map --speeds 10:100:10 --vary b=0.05:0.6:12 \\\n"
    "              --spectrum ore-low-crosslevel --periodic --plot map.png -o map.csv\n\n";

enum { OPT_VARY = OPT_FIRST_OWN + 120, OPT_THREADS, OPT_FORMAT, OPT_QUIET, OPT_MAPSPEEDS, OPT_SLICE };

static const char *param_unit_suffix(int i)
{
    static const char *u[SKY_PARAM_COUNT] = {"_kg", "_kgm2", "_m", "_m", "_m", "_mps", "_m", "_m", "", "_mps2"};
    return (i >= 0 && i < SKY_PARAM_COUNT) ? u[i] : "";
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

int cmd_map(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        EXCITATION_OPTIONS, {"speeds", required_argument, NULL, OPT_MAPSPEEDS},
        {"vary", required_argument, NULL, OPT_VARY}, {"threads", required_argument, NULL, OPT_THREADS},
        {"format", required_argument, NULL, OPT_FORMAT}, {"quiet", no_argument, NULL, OPT_QUIET},
        {"plot", required_argument, NULL, OPT_PLOT}, {"slice", required_argument, NULL, OPT_SLICE}, {0, 0, 0, 0}};
    cli_init(&c, "map", map_help, own, opts);
    const char *slice = NULL;
    const char *speeds = NULL;
    const char *vary[SKY_MAP_MAX_AXES];
    size_t nvary = 0, threads = 0;
    int npy = 0, quiet = 0, rc;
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
        case OPT_PLOT: c.plot = optarg; continue;
        case OPT_SLICE: slice = optarg; continue;
        }
        if ((rc = cli_excitation_option(&c, opt, optarg, &x)) >= 0) { if (rc) return rc; continue; }
        if ((rc = cli_common(&c, opt, optarg, argv)) >= 0) return rc;
    }
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (!speeds) return cli_error(&c, EXIT_USAGE, "needs --speeds FROM:TO:STEP (km/h)");
    if (npy && !c.output) return cli_error(&c, EXIT_USAGE, "--format npy needs -o FILE (binary output)");
    sky_range sr;
    if ((rc = cli_speeds(&c, speeds, &sr))) return rc;
    sky_error e;
    sky_error_clear(&e);
    sky_map_spec spec;
    sky_map_spec_init(&spec, NULL, NULL);
    spec.base = c.p;
    for (size_t i = 0; i < nvary; i++) {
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
    sky_spectrum *s = NULL;
    sky_map_plan *plan = NULL;
    sky_map_result *blk = NULL;
    double *keep = NULL;
    sky_atomic_file *f = NULL;
    if ((rc = cli_excitation_load(&c, &x, &s, &spec.input))) goto out;
    cli_check_coverage(&c, &x, &c.p, &sr);
    spec.outputs = SKY_MAP_COMFORT | (x.weighting_given ? SKY_MAP_ACC_W : 0);
    if (sky_map_plan_create(&spec, &plan, &e)) { rc = cli_lib_error(&c, &e); goto out; }
    size_t total = sky_map_plan_size(plan);
    fig_slice sl;   /* the plane of the figure */
    if (slice && !c.plot) { rc = cli_error(&c, EXIT_USAGE, "--slice picks the plane of --plot FILE: give both"); goto out; }
    if (c.plot && (rc = fig_map_slice(&c, slice, plan, &spec, &sr, &sl))) goto out;
    if (c.plot && total > 4000000) {
        rc = cli_error(&c, EXIT_USAGE, "--plot: %zu points are too many for a figure (at most 4e6)", total);
        goto out;
    }
    int periodic = x.periodic != SKY_PERIODIC_NONE;
    size_t ncol = 1 + nvary + 3 + (x.weighting_given ? 1 : 0) + (periodic ? 1 : 0);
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
            fprintf(o, ",%s%s", sky_param_name(spec.axes[i].param), param_unit_suffix(spec.axes[i].param));
        fputs(",rms_acc,rms_acc_wd,wz", o);
        if (x.weighting_given) fputs(",rms_acc_w", o);
        if (periodic) fputs(",periodic_amp", o);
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
        for (size_t k = 0; k < cnt; k++) {
            size_t coords[1 + SKY_MAP_MAX_AXES];
            sky_params p;
            sky_map_plan_point(plan, first + k, &p, coords, NULL);
            double row[1 + SKY_MAP_MAX_AXES + 5];
            size_t j = 0;
            row[j++] = sky_range_value(&sr, coords[0]);  /* km/h, as given */
            for (size_t i = 0; i < nvary; i++) row[j++] = sky_map_axis_value(&spec.axes[i], coords[1 + i]);
            row[j++] = blk[k].acc;
            row[j++] = blk[k].acc_wd;
            row[j++] = blk[k].wz;
            if (x.weighting_given) row[j++] = blk[k].acc_w;
            if (periodic) row[j++] = blk[k].periodic;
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
    rc = cli_commit_output(&c, f);
    f = NULL;
    if (!rc && c.plot) {
        char src[300];
        snprintf(src, sizeof src, "%s%s%s", x.spec ? "spectrum " : x.psdfile ? "PSD " : x.proffile ? "profile " : "",
                 x.spec ? x.spec : x.psdfile ? x.psdfile : x.proffile ? x.proffile : "the paper's harmonic only",
                 x.periodic == SKY_PERIODIC_ADD ? " + the paper's harmonic" : "");
        rc = fig_map(&c, c.plot, plan, &spec, &sr, &sl, src, keep);
    }
out:
    sky_atomic_abort(f);
    free(blk);
    free(keep);
    free(sp);
    sky_map_plan_destroy(plan);
    sky_spectrum_destroy(s);
    return rc;
}

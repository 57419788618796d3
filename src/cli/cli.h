/* skytrain program — shared command-line machinery.  Uses only the public
 * headers of the library. */
#ifndef SKYTRAIN_CLI_H
#define SKYTRAIN_CLI_H

#include <getopt.h>
#include <stdio.h>
#include "skytrain.h"

#define PI 3.14159265358979323846

/* The option loop of a command: `body` holds `case OPT_X: …; break;` for the
 * command's own options; everything else goes to cli_common, and the command
 * returns if that says so (--help, a bad option). */
#define CLI_LOOP(c, argc, argv, opts, body)                                         \
    for (int opt_; (opt_ = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {   \
        int handled_ = 1;                                                           \
        switch (opt_) { body default: handled_ = 0; }                               \
        if (!handled_) {                                                            \
            int r_ = cli_common(c, opt_, optarg, argv);                              \
            if (r_ >= 0) return r_;                                                 \
        }                                                                           \
    }

/* Exit statuses: 0 success, 1 failure while computing or writing, 2 bad usage or input. */
enum { EXIT_OK = 0, EXIT_RUNTIME = 1, EXIT_USAGE = 2 };

typedef struct cli {
    const char *cmd;                           /* command name for messages    */
    const char *help;                          /* the command's --help text    */
    sky_params p;                              /* resolved model parameters    */
    const char *param_arg[SKY_PARAM_COUNT];    /* values given on the command line */
    const char *config;                        /* --config FILE                */
    const char *output;                        /* -o FILE ("-" = stdout)       */
    const char *plot;                          /* --plot FILE                  */
    int json;                                  /* --json                       */
    const struct option *opts;                 /* the option table (cli_init)  */
    const char *fig_title;                     /* --title TEXT ("": none)      */
} cli;

/* Option codes for the options every command shares. */
enum { OPT_PARAM0 = 1000, OPT_CONFIG = 1100, OPT_PLOT, OPT_JSON, OPT_FIRST_OWN = 1200 };
/* The figure options (src/cli/plotopts.c) of every command with --plot. */
enum { OPT_FIGSIZE = 1150, OPT_DPI, OPT_TITLE };
/* Append them to opts[k..] when own has "plot" (or "outdir": --figsize and
 * --dpi only); returns the new k. */
size_t cli_plot_options_add(const struct option *own, struct option *opts, size_t k);
/* Take one of them: -1 (taken, go on) or exit status 2 for a bad value. */
int cli_plot_option(cli *c, int opt, const char *arg);
/* Their --help block, which cli_common prints after the command's own text. */
extern const char cli_figure_help[];

/* Start a command: fills defaults, copies `own` options and the shared ones
 * into opts (capacity 64). */
void cli_init(cli *c, const char *cmd, const char *help, const struct option *own,
              struct option *opts);
/* Handle a shared option (or getopt's '?'/':'); returns -1 when handled and
 * the loop should go on, or an exit status (0 after --help). */
int cli_common(cli *c, int opt, const char *arg, char **argv);
/* After the option loop: no repeated value option (but those a command
 * documents as repeatable: map --vary, psd --column), no model parameter that
 * a sweep replaces (--vary NAME=..., --speeds beside --NAME, --speed), -o and
 * --plot not the same file, no stray operands, config then command-line
 * values, validation.  Returns 0 or an exit status. */
int cli_finish(cli *c, int argc, char **argv);
/* 1 when paths a and b name the same file: the same st_dev/st_ino when both
 * exist, else the same path after resolving links, "." and ".." (of the
 * directory, for a file not yet there). */
int cli_same_file(const char *a, const char *b);

/* "skytrain: CMD: message" on stderr; returns status. */
int cli_error(const cli *c, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* --plot FILE: a known extension and a writable directory; 0 or an exit status. */
int cli_check_plot_path(const cli *c, const char *path);
/* Report a library error: status 2 for input/parameter errors, 1 otherwise. */
/* An input file (profile, spectrum, acceleration record) that cannot be
 * opened, read or parsed is bad input: exit 2; only running out of memory is a
 * runtime failure: exit 1. */
int cli_input_error(const cli *c, const sky_error *e);
int cli_lib_error(const cli *c, const sky_error *e);
int cli_status_for(int code);

/* Refuse (status 1, "out of memory: WHAT needs about N GB, more than the M GB
 * available") a run that needs more memory than the machine has free, where
 * malloc would succeed (overcommit) and the kernel kill the process later. */
int cli_check_memory(const cli *c, double bytes, const char *what);
/* Signal handling for the whole program (main calls it first): SIGPIPE (a
 * reader downstream went away) is a normal end, as for the standard tools:
 * the temporary files removed, no message, the program ended by SIGPIPE;
 * SIGXFSZ is ignored (a write past `ulimit -f` fails with EFBIG: status 1 and
 * "writing 'FILE' failed: File too large"); every other signal that would end
 * the program (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1/2, SIGALRM, SIGXCPU,
 * SIGVTALRM, SIGPROF, the real-time ones, ...) removes the temporary files of
 * every output not yet in place (sky_atomic_remove_all), then ends it as
 * before.  A signal the parent ignores stays ignored. */
void cli_signals_init(const char *cmd);

/* Parse helpers that report through cli_error; return 0 or 2. */
int cli_double(const cli *c, const char *opt, const char *arg, double *out);
int cli_count(const cli *c, const char *opt, const char *arg, size_t max, size_t *out);

/* Output: open -o target (stdout by default) atomically.  Commit reports any
 * write error at once, but a regular file is moved into place only by
 * cli_outputs_finish at the end of the program, after the figures. */
int cli_open_output(const cli *c, sky_atomic_file **f);
int cli_commit_output(const cli *c, sky_atomic_file *f);
/* main, after the command: rc 0 moves the committed -o files into place (a
 * failure: the message and status 1); rc != 0 removes them.  Returns the
 * final status. */
int cli_outputs_finish(int rc);
/* Write a figure, reporting errors. */
int cli_plot(const cli *c, const char *path, const sky_plot_panel *panels, size_t n);

/* Figures shared by several commands (src/cli/figures.c).  fig_resonance draws
 * |eq. 6| for each ratio over eta[0..n); fig_time draws ns time series over t,
 * with a zoom panel on the last 0.5 s when the run is longer than 2 s. */
int fig_resonance(const cli *c, const char *path, const double *ratios, size_t nr, const double *eta,
                  size_t n, int logx);
/* The same with a vehicle's own ratio added as a curve, and its operating
 * point (eta at its speed) marked on it. */
typedef struct fig_vehicle { double ratio, eta, speed_kmh; } fig_vehicle;
int fig_resonance_vehicle(const cli *c, const char *path, const double *ratios, size_t nr, const double *eta,
                          size_t n, int logx, const fig_vehicle *v);
int fig_time(const cli *c, const char *path, const char *title, const double *t, size_t n,
             const double *const *acc, const char *const *labels, size_t ns);

/* A phase in degrees over a sweep made continuous: each finite value moved by
 * whole turns to within 180 degrees of the finite one before it (unwrapped). */
void fig_unwrap_deg(double *ph, size_t n);
/* Tick spacing for such a phase axis: 90 degrees over more than a turn, 45
 * over more than 135 degrees, else 0 (automatic: the range is narrow). */
double fig_phase_tick(const double *ph, size_t n);

/* map --slice NAME=VALUE[,NAME=VALUE]: grid dimensions (0: speed) fixed at
 * an index for the figure. */
typedef struct fig_slice { size_t n, dim[1 + SKY_MAP_MAX_AXES], at[1 + SKY_MAP_MAX_AXES]; } fig_slice;
/* Parse --slice (arg NULL: none) against the grid, and check that one or two
 * swept axes are left for the figure; 0 or exit status 2 (before computing). */
int fig_map_slice(const cli *c, const char *arg, const sky_map_plan *plan, const sky_map_spec *spec,
                  const sky_range *sr, fig_slice *sl);
/* The comfort map figure of the plane sl leaves: one swept axis, curves of
 * acc (vals[0..total)) and acc_wd (vals[total..2 total)); two, a heat map of
 * acc_wd with the best design per speed (speed an axis) or the best point,
 * captioned with source (the excitation), the band and the fixed parameters. */
int fig_map(const cli *c, const char *path, const sky_map_plan *plan, const sky_map_spec *spec,
            const sky_range *sr, const fig_slice *sl, const char *source, const double *vals);

/* Numbers: CSV writes inf/-inf/nan for non-finite values; JSON writes null. */
void cli_csv_num(FILE *f, double v);
/* s as a JSON string: quoted, with quotes, backslashes and control characters escaped. */
void cli_json_str(FILE *o, const char *s);
void cli_json_num(FILE *f, double v);

/* The help text block for the shared model options. */
extern const char cli_model_help[];

/* Commands. */
int cmd_params(int argc, char **argv);
int cmd_resonance(int argc, char **argv);
int cmd_freqresp(int argc, char **argv);
int cmd_modes(int argc, char **argv);
int cmd_simulate(int argc, char **argv);
int cmd_paper(int argc, char **argv);
int cmd_spectrum(int argc, char **argv);
int cmd_psd(int argc, char **argv);
int cmd_rms(int argc, char **argv);
int cmd_track(int argc, char **argv);
int cmd_map(int argc, char **argv);
int cmd_weighting(int argc, char **argv);
int cmd_comfort(int argc, char **argv);
int cmd_csd(int argc, char **argv);          /* src/cli/xspec.c */
int cmd_tfestimate(int argc, char **argv);
/* --model FILE (src/cli/model.c): params, modes and freqresp hand over to
 * these when cli_model_wanted finds --model among the arguments. */
int cli_model_wanted(int argc, char **argv);
int cli_model_params(int argc, char **argv);
int cli_model_modes(int argc, char **argv);
int cli_model_freqresp(int argc, char **argv);
int cli_model_rms(int argc, char **argv);
int cli_model_simulate(int argc, char **argv);
/* For map --model: the model of --model ARG (a path or a shipped NAME) with
 * the model options and --set NAME=VALUE applied, after cli_finish; *m
 * (destroy it) may be set on failure too. */
int cli_model_finish(cli *c, const char *model_arg, const char *const *sets, size_t nsets, int argc, char **argv,
                     sky_model **m);
/* Own options of csd and tfestimate (src/cli/xspec.c). */
enum { OPT_XS_X = OPT_FIRST_OWN + 160, OPT_XS_Y, OPT_XS_INPUT, OPT_XS_OUTPUT, OPT_XS_MODEL };

/* Random-excitation helpers (src/cli/random.c). */
enum {
    OPT_SPECTRUM = OPT_FIRST_OWN + 60, OPT_PSD, OPT_PROFILE, OPT_BAND, OPT_PERIODIC, OPT_PERIODIC_ONLY,
    OPT_SPEEDS, OPT_AXLE, OPT_BOGIE, OPT_QUANTITY, OPT_NMIN, OPT_NMAX, OPT_POINTS2, OPT_NPERSEG,
    OPT_NOVERLAP, OPT_WINDOW, OPT_DETREND, OPT_AVERAGE, OPT_LENGTH, OPT_DX, OPT_SEED, OPT_WEIGHTING,
    OPT_PSD_RULE, OPT_COLUMN
};

typedef struct welch_opts {
    sky_welch_config cfg;
    int have_noverlap;
    int have_nperseg;   /* --nperseg given (else rms/map choose it from the record) */
} welch_opts;

#define WELCH_OPTIONS                                                                   \
    {"nperseg", required_argument, NULL, OPT_NPERSEG},                                  \
    {"noverlap", required_argument, NULL, OPT_NOVERLAP},                                \
    {"window", required_argument, NULL, OPT_WINDOW},                                    \
    {"detrend", required_argument, NULL, OPT_DETREND},                                  \
    {"average", required_argument, NULL, OPT_AVERAGE}

#define WELCH_HELP                                                                      \
    "  --nperseg N        Welch segment length, samples          [256]\n"             \
    "  --noverlap N       overlap of segments, samples           [nperseg/2]\n"       \
    "  --window W         hann, hamming, blackman or boxcar      [hann]\n"            \
    "  --detrend D        none, constant or linear, per segment  [constant]\n"        \
    "  --average A        mean or median of the segments         [mean]\n"


/* Where the cabin's excitation comes from, as rms and map take it. */
typedef struct cli_excitation {
    const char *spec, *psdfile, *proffile;   /* one of them (or --periodic-only)      */
    double nmin, nmax;                       /* --band, cycles/m (NaN: the source's)  */
    double La, Lb;                           /* --axle-spacing, --bogie-spacing [m]   */
    int periodic, quantity, weighting, weighting_given;
    int rule;                                /* --psd-rule: sky_table_rule            */
    const char *column;                      /* --column: Δz, or LEFT,RIGHT           */
    welch_opts welch;                        /* for --profile                         */
    /* set by cli_excitation_load from --profile: */
    double prof_dx;                          /* the profile's step [m]                */
    size_t prof_nperseg, prof_rows;          /* segment used; rows counted (0: pipe)  */
} cli_excitation;

/* rms/map --profile without --nperseg: the longest power of two (256 to 2^20)
 * whose length the record holds PROFILE_SEGMENT_SHARE times over (with the
 * 3/4 overlap of --profile, at least 4·16 − 3 = 61 segments averaged);
 * PROFILE_NPERSEG_PIPE for a pipe (rows unknown, 0).  The coverage check
 * wants the cabin resonance PROFILE_RES_BINS bins above n = 0. */
enum { PROFILE_SEGMENT_SHARE = 16, PROFILE_NPERSEG_PIPE = 1024, PROFILE_RES_BINS = 8 };
size_t cli_default_nperseg(size_t rows);
/* After cli_excitation_load from a profile: warn (stderr) at the speeds of sr
 * where the Welch bins do not resolve the cabin resonance of p. */
void cli_check_coverage(const cli *c, const cli_excitation *x, const sky_params *p, const sky_range *sr);

#define EXCITATION_OPTIONS                                                              \
    {"spectrum", required_argument, NULL, OPT_SPECTRUM},                                \
    {"psd", required_argument, NULL, OPT_PSD},                                          \
    {"profile", required_argument, NULL, OPT_PROFILE},                                  \
    {"band", required_argument, NULL, OPT_BAND},                                        \
    {"periodic", no_argument, NULL, OPT_PERIODIC},                                      \
    {"periodic-only", no_argument, NULL, OPT_PERIODIC_ONLY},                            \
    {"axle-spacing", required_argument, NULL, OPT_AXLE},                                \
    {"bogie-spacing", required_argument, NULL, OPT_BOGIE},                              \
    {"quantity", required_argument, NULL, OPT_QUANTITY},                                \
    {"weighting", required_argument, NULL, OPT_WEIGHTING},                              \
    {"psd-rule", required_argument, NULL, OPT_PSD_RULE},                                \
    {"column", required_argument, NULL, OPT_COLUMN},                                    \
    WELCH_OPTIONS

void cli_excitation_init(cli_excitation *x);
/* -1: not an excitation option; 0: taken; > 0: exit status. */
int cli_excitation_option(const cli *c, int opt, const char *arg, cli_excitation *x);
/* Load the spectrum (by name, .spec, .csv, --psd or from --profile) and fill
 * the track input; 0 or an exit status.  The caller destroys *s. */
int cli_excitation_load(const cli *c, cli_excitation *x, sky_spectrum **s, sky_track_input *in);
/* --speeds FROM:TO:STEP in km/h; 0 or an exit status. */
int cli_speeds(const cli *c, const char *arg, sky_range *sr);
int welch_option(const cli *c, int opt, const char *arg, welch_opts *w);
/* FILE:COLUMN: when arg is not an existing file and has a ':' with text on
 * both sides, the file into path and *column at the text after the last ':'
 * (returns 1); else arg itself into path and *column NULL (returns 0). */
int cli_file_column(const char *arg, char *path, size_t cap, const char **column);
/* The measured-data pipeline (sky_measure_run) with the Welch options, a
 * memory check, the row count on a terminal, and the reader's notes on
 * stderr ("skytrain: CMD: note: …"); 0 or an exit status. */
int cli_measure(const cli *c, const welch_opts *w, const char *path, sky_measure_kind kind,
                const char *const *columns, size_t ncolumns, int series, sky_measure **m);
/* A spectrum by name, .spec path, or .csv table (read with the table rule). */
int cli_find_spectrum(const cli *c, const char *name, int quantity, int rule, sky_spectrum **s);
int cli_simulate_track(cli *c, const char *path, double La, double Lb);

#endif

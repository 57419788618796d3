/* skytrain — command-line program: dispatches to one command per word. */
#define _GNU_SOURCE   /* fopencookie */
#include <errno.h>
#include <stdio.h>
#include <stdio_ext.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"

static const struct {
    const char *name;
    int (*run)(int, char **);
    const char *what;
} commands[] = {
    {"params", cmd_params, "derived quantities and CG acceleration amplitudes"},
    {"resonance", cmd_resonance, "resonance diagram, eq. (6) (the paper's Fig. 4)"},
    {"freqresp", cmd_freqresp, "damped transfer function over frequency (Bode diagram)"},
    {"modes", cmd_modes, "eigenvalues of the eq. (10) and cabin-only state matrices"},
    {"simulate", cmd_simulate, "exact time simulation of eq. (10) (the paper's Fig. 5)"},
    {"paper", cmd_paper, "reproduce every number of the paper, with Figs. 4 and 5"},
    {"spectrum", cmd_spectrum, "list and show the standard track-irregularity spectra"},
    {"psd", cmd_psd, "Welch PSD of a measured track profile (FFTW)"},
    {"rms", cmd_rms, "RMS cabin response over speed on a random track"},
    {"track", cmd_track, "synthesise a random track profile from a spectrum"},
    {"map", cmd_map, "comfort maps over speeds and design parameters (multi-core)"},
    {"weighting", cmd_weighting, "ISO 2631 / EN 12299 frequency weightings Wb, Wc, Wd, Wk"},
    {"comfort", cmd_comfort, "EN 12299 mean comfort and Sperling Wz of recorded accelerations"},
    {"csd", cmd_csd, "cross-spectral density and coherence of two measured signals"},
    {"tfestimate", cmd_tfestimate, "transfer-function estimates H1, H2 from a measured pair"},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *f)
{
    fprintf(f,
            "skytrain %s — lateral ride dynamics of cabins suspended from a guideway\n"
            "\n"
            "Usage: skytrain COMMAND [options]      skytrain COMMAND --help\n"
            "       skytrain --help | --version\n"
            "\n"
            "Commands:\n",
            sky_version());
    for (size_t i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-10s  %s\n", commands[i].name, commands[i].what);
    fprintf(f,
            "\n"
            "Every command takes the model parameters --mass --inertia --lc --a --b --speed\n"
            "--wavelength --amplitude --damping --gravity (SI units, speed in km/h) and\n"
            "--config FILE.  Value sets (rms/map --speeds, map --vary) are one value, a list\n"
            "V1,V2,... in increasing order, or a range FROM:TO:STEP (--vary: FROM:TO:COUNT)\n"
            "that includes both ends.\n"
            "\n"
            "Examples:\n"
            "  skytrain params                      the paper's vehicle at 50 km/h\n"
            "  skytrain params --b 0.1 --lc 2.5     the paper's improved design\n"
            "  skytrain freqresp --log --fmin 0.01 --fmax 100 --plot bode.png\n"
            "  skytrain paper --outdir out          the paper's numbers and figures\n"
            "\n"
            "Exit status: 0 success, 1 failure while computing or writing, 2 bad usage or input.\n");
}

/* What went to standard output outside the commands' own outputs (--help,
 * --version) must have arrived too: status 1 and a message if not. */
static int finish_stdout(int rc, const char *cmd)
{
    errno = 0;
    int bad = fflush(stdout) != 0 || ferror(stdout);
    if (bad && rc == EXIT_OK) {
        fprintf(stderr, "skytrain: %s%swrite error on standard output: %s\n", cmd ? cmd : "", cmd ? ": " : "",
                errno ? strerror(errno) : "I/O error");
        return EXIT_RUNTIME;
    }
    return rc;
}

static int run(int argc, char **argv);

/* Warnings and notes ("skytrain: CMD: warning: …") belong to a run that
 * succeeds; a failure says one line, its error (docs/reliability.md).  So
 * standard error (unless a terminal, which shows progress) is held in a
 * buffer while the command runs.  It goes out before the first byte of
 * standard output (a command writes its result there once it has it, so
 * the notes keep their place before it), or at the end of a run that
 * succeeded; at a failure only the buffer's last line, the error, is
 * written.  glibc: the pending bytes are held[0, __fpending). */
static char held[1 << 18];

/* With a figure (--plot, or paper's), standard output is held too, in
 * memory, and goes out only when the run succeeded: a figure that fails
 * after the table was drawn must not leave the table on the streams (the
 * -o file waits for the figures the same way).  Such tables are small (a
 * map with --plot has at most 4e6 points); past HELD_OUT_MAX the write fails
 * with ENOMEM, as a full disk would. */
enum { HELD_OUT_MAX = 1 << 30 };
static char *held_out;
static size_t held_out_len, held_out_cap;
static int holding_out;

static ssize_t write_all(const char *buf, size_t n)
{
    size_t done = 0;
    while (done < n) {
        ssize_t w = write(1, buf + done, n - done);
        if (w < 0 && errno == EINTR) continue;
        if (w < 0) return done ? (ssize_t)done : -1;
        done += (size_t)w;
    }
    return (ssize_t)n;
}

static ssize_t stdout_write(void *cookie, const char *buf, size_t n)
{
    (void)cookie;
    if (holding_out) {
        if (held_out_len + n > held_out_cap) {
            size_t cap = held_out_cap ? held_out_cap : 1 << 16;
            while (cap < held_out_len + n) cap *= 2;
            char *t = cap <= HELD_OUT_MAX ? realloc(held_out, cap) : NULL;
            if (!t) { errno = ENOMEM; return -1; }
            held_out = t;
            held_out_cap = cap;
        }
        memcpy(held_out + held_out_len, buf, n);
        held_out_len += n;
        return (ssize_t)n;
    }
    fflush(stderr);
    return write_all(buf, n);
}

/* Does the command line ask for a figure? */
static int wants_figure(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "paper") == 0) return 1;
    for (int i = 2; i < argc; i++)
        if (strcmp(argv[i], "--plot") == 0 || strncmp(argv[i], "--plot=", 7) == 0) return 1;
    return 0;
}

/* At the end: the held table goes out after the held notes, on success only. */
static int release_stdout(int rc)
{
    if (!holding_out) return rc;
    fflush(stdout);
    holding_out = 0;
    if (rc == EXIT_OK && held_out_len) {
        fflush(stderr);
        if (write_all(held_out, held_out_len) < 0) {
            fprintf(stderr, "skytrain: write error on standard output: %s\n", strerror(errno));
            rc = EXIT_RUNTIME;
        }
    }
    free(held_out);
    return rc;
}

/* Hold standard error (unless a terminal) and, with a figure, standard
 * output; returns whether standard error is held. */
static int hold_stderr(int figure)
{
    holding_out = figure;
    int err_held = !isatty(2) && setvbuf(stderr, held, _IOFBF, sizeof held) == 0;
    if (!err_held && !figure) return 0;
    FILE *out = fopencookie(NULL, "w", (cookie_io_functions_t){.write = stdout_write});
    if (out) {
        setvbuf(out, NULL, _IOFBF, BUFSIZ);
        stdout = out;
    } else {
        holding_out = 0;
    }
    return err_held;
}

static int release_stderr(int holding, int rc)
{
    size_t n = holding ? __fpending(stderr) : 0;
    if (rc != EXIT_OK && n > 1 && n <= sizeof held) {
        static char last[sizeof held];
        size_t end = held[n - 1] == '\n' ? n - 1 : n, beg = end;
        while (beg > 0 && held[beg - 1] != '\n') beg--;
        memcpy(last, held + beg, n - beg);
        __fpurge(stderr);
        fwrite(last, 1, n - beg, stderr);
    }
    fflush(stderr);
    return rc;
}

int main(int argc, char **argv)
{
    const char *cmd = NULL;
    for (size_t i = 0; argc > 1 && i < NCOMMANDS; i++)
        if (strcmp(argv[1], commands[i].name) == 0) cmd = commands[i].name;
    cli_signals_init(cmd);
    int figure = wants_figure(argc, argv);
    int holding = hold_stderr(figure);
    /* -o FILE goes into place last, only when the command ended well */
    int rc = cli_outputs_finish(run(argc, argv));
    if (rc != EXIT_OK) __fpurge(stdout);   /* a failed run's unwritten output goes nowhere */
    rc = finish_stdout(rc, cmd);
    return release_stdout(release_stderr(holding, rc));
}

static int run(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "skytrain: missing COMMAND (see skytrain --help)\n");
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        if (argc > 2 && strcmp(cmd, "help") == 0) {
            char *hargv[] = {argv[2], "--help", NULL};
            for (size_t i = 0; i < NCOMMANDS; i++)
                if (strcmp(argv[2], commands[i].name) == 0) return commands[i].run(2, hargv);
        }
        usage(stdout);
        return EXIT_OK;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "-V") == 0) {
        printf("skytrain %s\n", sky_version());
        return EXIT_OK;
    }
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (strcmp(cmd, commands[i].name) == 0) return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "skytrain: unknown command '%s' (commands:", cmd);
    for (size_t i = 0; i < NCOMMANDS; i++) fprintf(stderr, " %s", commands[i].name);
    fprintf(stderr, "; see skytrain --help)\n");
    return EXIT_USAGE;
}

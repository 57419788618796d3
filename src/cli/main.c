/* skytrain — command-line program: dispatches to one command per word. */
#define _GNU_SOURCE   /* fopencookie */
#include <errno.h>
#include <stdio.h>
#include <stdio_ext.h>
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
            "--config FILE.  Ranges FROM:TO:STEP (rms --speeds) include both ends.\n"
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

static ssize_t stdout_write(void *cookie, const char *buf, size_t n)
{
    (void)cookie;
    fflush(stderr);
    size_t done = 0;
    while (done < n) {
        ssize_t w = write(1, buf + done, n - done);
        if (w < 0 && errno == EINTR) continue;
        if (w < 0) return done ? (ssize_t)done : -1;
        done += (size_t)w;
    }
    return (ssize_t)n;
}

static int hold_stderr(void)
{
    if (isatty(2) || setvbuf(stderr, held, _IOFBF, sizeof held) != 0) return 0;
    FILE *out = fopencookie(NULL, "w", (cookie_io_functions_t){.write = stdout_write});
    if (out) {
        setvbuf(out, NULL, _IOFBF, BUFSIZ);
        stdout = out;
    }
    return 1;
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
    int holding = hold_stderr();
    /* -o FILE goes into place last, only when the command ended well */
    return release_stderr(holding, finish_stdout(cli_outputs_finish(run(argc, argv)), cmd));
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

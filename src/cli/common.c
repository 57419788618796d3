#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

const char cli_model_help[] =
    "Model parameters (defaults: Meisinger 2006, section 6):\n"
    "  --mass KG          cabin mass m                          [5000]\n"
    "  --inertia KGM2     cabin roll inertia about CG, J_C      [10000]\n"
    "  --lc M             joint B to centre of gravity, l_c     [2]\n"
    "  --a M              half support-wheel distance, a        [0.2]\n"
    "  --b M              bogie roll centre to joint B, b       [0.6]\n"
    "  --speed V          speed in km/h, or with suffix m/s     [50]\n"
    "  --wavelength M     track irregularity wavelength, l      [2]\n"
    "  --amplitude M      track irregularity amplitude, A       [0.001]\n"
    "  --damping D        relative damping ratio, D             [0.2]\n"
    "  --gravity G        gravitational acceleration, m/s^2     [9.81]\n"
    "  --config FILE      read the same keys from an INI file (command line wins)\n"
    "  -o, --output FILE  write the result to FILE instead of standard output\n"
    "                     (written whole or not at all; freqresp: -o FILE only)\n"
    "  -h, --help         this text\n";

static const struct option shared[] = {
    {"mass", required_argument, NULL, OPT_PARAM0 + 0},
    {"inertia", required_argument, NULL, OPT_PARAM0 + 1},
    {"lc", required_argument, NULL, OPT_PARAM0 + 2},
    {"a", required_argument, NULL, OPT_PARAM0 + 3},
    {"b", required_argument, NULL, OPT_PARAM0 + 4},
    {"speed", required_argument, NULL, OPT_PARAM0 + 5},
    {"wavelength", required_argument, NULL, OPT_PARAM0 + 6},
    {"amplitude", required_argument, NULL, OPT_PARAM0 + 7},
    {"damping", required_argument, NULL, OPT_PARAM0 + 8},
    {"gravity", required_argument, NULL, OPT_PARAM0 + 9},
    {"config", required_argument, NULL, OPT_CONFIG},
    {"output", required_argument, NULL, 'o'},
    {"help", no_argument, NULL, 'h'},
};

void cli_init(cli *c, const char *cmd, const char *help, const struct option *own,
              struct option *opts)
{
    memset(c, 0, sizeof *c);
    c->cmd = cmd;
    c->help = help;
    c->p = sky_params_default();
    size_t k = 0;
    for (; own && own[k].name; k++) opts[k] = own[k];
    for (size_t i = 0; i < sizeof shared / sizeof shared[0]; i++) opts[k++] = shared[i];
    memset(&opts[k], 0, sizeof opts[k]);
    opterr = 0;
    optind = 1;
}

int cli_error(const cli *c, int status, const char *fmt, ...)
{
    fprintf(stderr, "skytrain: %s: ", c->cmd);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return status;
}

int cli_status_for(int code)
{
    switch (code) {
    case SKY_EINVAL: case SKY_EPARAM: case SKY_EDOMAIN: case SKY_EPARSE: case SKY_ERANGE:
        return EXIT_USAGE;
    default:
        return EXIT_RUNTIME;
    }
}

int cli_input_error(const cli *c, const sky_error *e)
{
    return cli_error(c, e->code == SKY_ENOMEM ? EXIT_RUNTIME : EXIT_USAGE, "%s", e->msg[0] ? e->msg : sky_strerror(e->code));
}

int cli_lib_error(const cli *c, const sky_error *e)
{
    return cli_error(c, cli_status_for(e->code), "%s", e->msg[0] ? e->msg : sky_strerror(e->code));
}

int cli_common(cli *c, int opt, const char *arg, char **argv)
{
    if (opt >= OPT_PARAM0 && opt < OPT_PARAM0 + SKY_PARAM_COUNT) {
        c->param_arg[opt - OPT_PARAM0] = arg;
        return -1;
    }
    switch (opt) {
    case OPT_CONFIG:
        if (c->config) return cli_error(c, EXIT_USAGE, "--config given twice ('%s' and '%s')", c->config, arg);
        c->config = arg;
        return -1;
    case 'o': c->output = arg; return -1;
    case 'h': fputs(c->help, stdout); fputs(cli_model_help, stdout); return EXIT_OK;
    case ':':
        return cli_error(c, EXIT_USAGE, "option '%s' needs a value (see skytrain %s --help)",
                         argv[optind - 1], c->cmd);
    default:
        return cli_error(c, EXIT_USAGE, "unknown option '%s' (see skytrain %s --help)",
                         argv[optind - 1], c->cmd);
    }
}

/* Temporary output files to remove if a signal ends the program (SIGINT, SIGTERM,
 * SIGHUP, SIGPIPE): copies of their names, and unlink is async-signal-safe. */
static char pending[4][4096];
static volatile sig_atomic_t pending_used[4];

static void remove_pending(void)
{
    for (int i = 0; i < 4; i++)
        if (pending_used[i]) unlink(pending[i]);
}

static void on_signal(int sig)
{
    remove_pending();
    signal(sig, SIG_DFL);
    raise(sig);
}

/* SIGPIPE (the reader of a pipe went away, e.g. `skytrain track … | head`) is a
 * write failure, not a reason to die by a signal: remove the temporary files,
 * say which output failed and exit with status 1 at once (instead of computing
 * on into a dead pipe).  The line is formatted in advance; write and _exit are
 * async-signal-safe. */
static char pipe_msg[4400];
static volatile sig_atomic_t pipe_len;

static void on_sigpipe(int sig)
{
    (void)sig;
    remove_pending();
    if (pipe_len > 0) {
        ssize_t w = write(STDERR_FILENO, pipe_msg, (size_t)pipe_len);
        (void)w;
    }
    _exit(EXIT_RUNTIME);
}

/* Which output a broken pipe would belong to (NULL: standard output). */
static void set_pipe_target(const char *cmd, const char *path)
{
    int n;
    if (path)
        n = snprintf(pipe_msg, sizeof pipe_msg, "skytrain: %s%swriting '%s' failed: %s\n", cmd ? cmd : "",
                     cmd ? ": " : "", path, strerror(EPIPE));
    else
        n = snprintf(pipe_msg, sizeof pipe_msg, "skytrain: %s%swrite error on standard output: %s\n",
                     cmd ? cmd : "", cmd ? ": " : "", strerror(EPIPE));
    if (n < 0) n = 0;
    if ((size_t)n >= sizeof pipe_msg) {   /* a very long path: keep the line ending */
        n = (int)sizeof pipe_msg - 1;
        pipe_msg[n - 1] = '\n';
    }
    pipe_len = n;
}

void cli_signals_init(const char *cmd)
{
    set_pipe_target(cmd, NULL);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigemptyset(&sa.sa_mask);
    sa.sa_handler = on_sigpipe;
    sigaction(SIGPIPE, &sa, NULL);
    /* a SIGPIPE blocked by the parent would never arrive: then the write fails
     * with EPIPE and the commit reports it */
    int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (int i = 0; i < 3; i++) {
        struct sigaction old;
        /* a signal the parent ignores (nohup, a background job) stays ignored */
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sa.sa_handler = on_signal;
        sigaction(sigs[i], &sa, NULL);
    }
}

static void track_temp(const char *temp, int add)
{
    for (int i = 0; i < 4; i++) {
        if (add && !pending_used[i]) {
            snprintf(pending[i], sizeof pending[i], "%s", temp);
            pending_used[i] = 1;
            return;
        }
        if (!add && pending_used[i] && strcmp(pending[i], temp) == 0) {
            pending_used[i] = 0;
            return;
        }
    }
}

/* The directory part of path must exist and be writable. */
static int check_writable_dir(const cli *c, const char *opt, const char *path)
{
    char dir[4096];
    if (!*path) return cli_error(c, EXIT_USAGE, "%s needs a file name (got '')", opt);
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (slash == path) snprintf(dir, sizeof dir, "/");
    else snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    struct stat st;
    if (stat(dir, &st) != 0)
        return cli_error(c, EXIT_RUNTIME, "%s %s: directory '%s' does not exist", opt, path, dir);
    if (!S_ISDIR(st.st_mode))
        return cli_error(c, EXIT_RUNTIME, "%s %s: '%s' is not a directory", opt, path, dir);
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return cli_error(c, EXIT_RUNTIME, "%s %s: it is a directory, not a file name", opt, path);
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) return 0; /* a device: written in place */
    if (access(dir, W_OK) != 0)
        return cli_error(c, EXIT_RUNTIME, "%s %s: directory '%s' is not writable", opt, path, dir);
    return 0;
}

int cli_check_plot_path(const cli *c, const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot || (strcasecmp(dot, ".png") && strcasecmp(dot, ".svg") && strcasecmp(dot, ".pdf")))
        return cli_error(c, EXIT_USAGE, "--plot %s: the name must end in .png, .svg or .pdf", path);
    return check_writable_dir(c, "--plot", path);
}

int cli_finish(cli *c, int argc, char **argv)
{
    /* output paths first, so that nothing is computed or written for a bad one */
    int prc;
    if (c->plot && (prc = cli_check_plot_path(c, c->plot))) return prc;
    if (c->output && strcmp(c->output, "-") != 0 && (prc = check_writable_dir(c, "-o", c->output)))
        return prc;
    if (c->plot && c->output && strcmp(c->plot, c->output) == 0)
        return cli_error(c, EXIT_USAGE, "-o and --plot name the same file '%s'", c->output);
    if (optind < argc)
        return cli_error(c, EXIT_USAGE, "unexpected argument '%s' (see skytrain %s --help)",
                         argv[optind], c->cmd);
    sky_error e;
    sky_error_clear(&e);
    int config_line[SKY_PARAM_COUNT] = {0};   /* where the file set each parameter */
    if (c->config && sky_config_load_lines(c->config, &c->p, config_line, &e))   /* a bad file is bad input; memory is not */
        return cli_error(c, e.code == SKY_ENOMEM ? EXIT_RUNTIME : EXIT_USAGE, "%s", e.msg);
    for (int i = 0; i < SKY_PARAM_COUNT; i++) {
        const char *a = c->param_arg[i];
        if (!a) continue;
        double *field = sky_param_field(&c->p, i);
        int rc = (i == sky_param_index("speed")) ? sky_parse_speed(a, field, &e)
                                                 : sky_parse_double(a, field, &e);
        if (rc) return cli_error(c, EXIT_USAGE, "--%s: %s", sky_param_name(i), e.msg);
    }
    if (sky_params_validate(&c->p, &e)) {
        /* name the source of the bad value: the option, or the config file and line
         * (the defaults are valid, and every parameter is checked on its own) */
        int bad = -1;
        for (int i = 0; i < SKY_PARAM_COUNT && bad < 0; i++) {
            sky_params one = sky_params_default();
            *sky_param_field(&one, i) = *sky_param_field(&c->p, i);
            sky_error e1;
            if (sky_params_validate(&one, &e1)) bad = i;
        }
        if (bad >= 0 && c->param_arg[bad])
            return cli_error(c, EXIT_USAGE, "--%s %s: %s", sky_param_name(bad), c->param_arg[bad], e.msg);
        if (bad >= 0 && c->config) {
            if (config_line[bad] > 0) return cli_error(c, EXIT_USAGE, "%s:%d: %s", c->config, config_line[bad], e.msg);
            return cli_error(c, EXIT_USAGE, "%s: %s", c->config, e.msg);
        }
        return cli_error(c, EXIT_USAGE, "%s", e.msg);
    }
    return 0;
}

/* Memory the program may still use: MemAvailable of /proc/meminfo (else the
 * physical memory), and no more than the address-space and data limits. */
static double memory_available(void)
{
    double avail = INFINITY;
    FILE *f = fopen("/proc/meminfo", "r");
    if (f) {
        char line[256];
        while (fgets(line, sizeof line, f)) {
            unsigned long long kb;
            if (sscanf(line, "MemAvailable: %llu kB", &kb) == 1) { avail = (double)kb * 1024.0; break; }
        }
        fclose(f);
    }
    if (isinf(avail)) {
        long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
        if (pages > 0 && size > 0) avail = (double)pages * (double)size;
    }
    int lims[] = {RLIMIT_AS, RLIMIT_DATA};
    for (int i = 0; i < 2; i++) {
        struct rlimit rl;
        if (getrlimit(lims[i], &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && (double)rl.rlim_cur < avail)
            avail = (double)rl.rlim_cur;
    }
    return avail;
}

int cli_check_memory(const cli *c, double bytes, const char *what)
{
    double avail = memory_available();
    if (bytes <= avail) return 0;
    /* malloc would succeed (overcommit) and the kernel kill the process later */
    return cli_error(c, EXIT_RUNTIME, "out of memory: %s needs about %.3g GB, more than the %.3g GB available", what,
                     bytes / 1e9, avail / 1e9);
}

int cli_double(const cli *c, const char *opt, const char *arg, double *out)
{
    sky_error e;
    if (sky_parse_double(arg, out, &e)) return cli_error(c, EXIT_USAGE, "%s: %s", opt, e.msg);
    return 0;
}

int cli_count(const cli *c, const char *opt, const char *arg, size_t max, size_t *out)
{
    sky_error e;
    if (sky_parse_count(arg, max, out, &e)) return cli_error(c, EXIT_USAGE, "%s: %s", opt, e.msg);
    return 0;
}

int cli_open_output(const cli *c, sky_atomic_file **f)
{
    sky_error e;
    if (sky_atomic_open(c->output ? c->output : "-", f, &e)) return cli_lib_error(c, &e);
    const char *t = sky_atomic_temp_path(*f);
    if (t && c->output && strcmp(t, c->output) != 0) track_temp(t, 1);
    /* a broken pipe names the output: standard output, or a FIFO written in place */
    set_pipe_target(c->cmd, t && c->output && strcmp(t, c->output) == 0 ? c->output : NULL);
    return 0;
}

int cli_commit_output(const cli *c, sky_atomic_file *f)
{
    sky_error e;
    const char *t = sky_atomic_temp_path(f);
    char keep[4096] = "";
    if (t) snprintf(keep, sizeof keep, "%s", t);
    int rc = sky_atomic_commit(f, &e);
    if (keep[0]) track_temp(keep, 0);
    if (rc) return cli_lib_error(c, &e);
    return 0;
}

int cli_plot(const cli *c, const char *path, const sky_plot_panel *panels, size_t n)
{
    sky_error e;
    sky_error_clear(&e);
    if (sky_plot_write(path, panels, n, &e)) return cli_lib_error(c, &e);
    return 0;
}

void cli_csv_num(FILE *f, double v)
{
    if (v == 0) v = 0.0;   /* no "-0" */
    if (isnan(v)) fputs("nan", f);
    else if (isinf(v)) fputs(v > 0 ? "inf" : "-inf", f);
    else fprintf(f, "%.12g", v);
}

void cli_json_num(FILE *f, double v)
{
    if (!isfinite(v)) fputs("null", f);
    else fprintf(f, "%.15g", v == 0 ? 0.0 : v);
}

#define _POSIX_C_SOURCE 200809L
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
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
    "                     (written whole or not at all, and put in place after any\n"
    "                     figure; freqresp: -o FILE only)\n"
    "  -h, --help         this text\n"
    "An option that takes a value is given once (map --vary and psd --column repeat);\n"
    "a model option that the command sweeps (--speed beside --speeds, --NAME beside\n"
    "map --vary NAME=...) is refused.\n";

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
    c->opts = opts;
    size_t k = 0;
    for (; own && own[k].name; k++) opts[k] = own[k];
    k = cli_plot_options_add(own, opts, k);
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

/* The option by its long name in c's table, or NULL. */
static const struct option *long_option(const cli *c, const char *name, size_t len)
{
    for (const struct option *o = c->opts; o->name; o++)
        if (strlen(o->name) == len && strncmp(o->name, name, len) == 0) return o;
    return NULL;
}

/* getopt_long said '?': name the token the user typed.  An unknown short
 * option (optopt, a character) sits in a cluster such as "-mass": getopt has
 * moved past the cluster when the character was its last (argv[optind - 1]),
 * not otherwise (argv[optind]).  A cluster that is a long option's name with
 * one dash gets the two-dash spelling as the remedy; "--flag=VALUE" for an
 * option without a value says so. */
static int unknown_option(const cli *c, char **argv)
{
    int argc = 0;
    while (argv[argc]) argc++;
    const char *tok = optind > 0 && optind - 1 < argc ? argv[optind - 1] : "?";
    const char *cur = optind < argc ? argv[optind] : NULL;
    size_t tl = strlen(tok);
    /* --help=1 sets optopt to 'h' too: a short option only in a "-..." cluster */
    int prev_ends = optopt > 0 && optopt < 128 && tok[0] == '-' && tok[1] != '-' && tl >= 2 && tok[tl - 1] == optopt;
    int in_cur = optopt > 0 && optopt < 128 && cur && cur[0] == '-' && cur[1] != '-' && strchr(cur + 1, optopt);
    if (prev_ends || in_cur) {
        if (!prev_ends) tok = cur;
        if (strlen(tok) > 2) {
            size_t nl = strcspn(tok + 1, "=");
            if (long_option(c, tok + 1, nl))
                return cli_error(c, EXIT_USAGE, "unknown option '-%c' in '%s': a long option takes two dashes, "
                                 "--%s (see skytrain %s --help)", optopt, tok, tok + 1, c->cmd);
            return cli_error(c, EXIT_USAGE, "unknown option '-%c' in '%s' (see skytrain %s --help)", optopt, tok,
                             c->cmd);
        }
        return cli_error(c, EXIT_USAGE, "unknown option '-%c' (see skytrain %s --help)", optopt, c->cmd);
    }
    const char *eq = strchr(tok, '=');
    if (tok[0] == '-' && tok[1] == '-' && eq) {
        const struct option *o = long_option(c, tok + 2, (size_t)(eq - tok - 2));
        if (o && o->has_arg == no_argument)
            return cli_error(c, EXIT_USAGE, "option '--%s' takes no value (got '%s'; see skytrain %s --help)",
                             o->name, tok, c->cmd);
    }
    return cli_error(c, EXIT_USAGE, "unknown option '%s' (see skytrain %s --help)", tok, c->cmd);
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
    case OPT_FIGSIZE: case OPT_DPI: case OPT_TITLE: return cli_plot_option(c, opt, arg);
    case 'h':
        fputs(c->help, stdout);
        for (const struct option *o = c->opts; o && o->name; o++)   /* a command that draws figures */
            if (o->val == OPT_FIGSIZE) { fputs(cli_figure_help, stdout); fputc('\n', stdout); break; }
        fputs(cli_model_help, stdout);
        return EXIT_OK;
    case ':':
        return cli_error(c, EXIT_USAGE, "option '%s' needs a value (see skytrain %s --help)",
                         argv[optind - 1], c->cmd);
    default:
        return unknown_option(c, argv);
    }
}

/* A signal that ends the program removes the temporary files of the outputs
 * not yet in place first (sky_atomic_remove_all: every atomic output of the
 * library, figures included, is registered there; unlink is async-signal-safe),
 * then ends the program by the same signal, as it would have ended. */
static void on_signal(int sig)
{
    sky_atomic_remove_all();
    signal(sig, SIG_DFL);
    raise(sig);
}

/* SIGPIPE: the reader of a pipe went away (`skytrain spectrum show X | head
 * -1`, or the reader of a FIFO given as -o).  That is a normal end, as it is
 * for cat or seq: no message; the temporary files are removed and the program
 * ends by SIGPIPE itself, at once (instead of computing on into a dead pipe),
 * so that a shell's pipefail sees it as it sees the standard tools'. */
static void on_sigpipe(int sig)
{
    sky_atomic_remove_all();
    signal(sig, SIG_DFL);
    raise(sig);   /* delivered when the handler returns (SIGPIPE is blocked in it) */
}

/* Every signal whose default action ends the process, but SIGPIPE (its own
 * handler) and SIGXFSZ (ignored: a write beyond `ulimit -f` then fails with
 * EFBIG and is reported like a full disk).  SIGKILL and SIGSTOP cannot be
 * caught: SIGKILL leaves the hidden temporary file (docs/reliability.md). */
static const int fatal_signals[] = {
    SIGHUP, SIGINT, SIGQUIT, SIGILL, SIGTRAP, SIGABRT, SIGBUS, SIGFPE, SIGUSR1, SIGSEGV, SIGUSR2,
    SIGALRM, SIGTERM, SIGXCPU, SIGVTALRM, SIGPROF, SIGIO, SIGSYS,
#ifdef SIGSTKFLT
    SIGSTKFLT,
#endif
#ifdef SIGPWR
    SIGPWR,
#endif
};

void cli_signals_init(const char *cmd)
{
    (void)cmd;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigemptyset(&sa.sa_mask);
    sa.sa_handler = on_sigpipe;
    sigaction(SIGPIPE, &sa, NULL);
    /* a SIGPIPE blocked by the parent would never arrive: then the write fails
     * with EPIPE and the commit reports it */
    signal(SIGXFSZ, SIG_IGN);
    /* a stack overflow (SIGSEGV) still gets its cleanup: the handler runs on a
     * stack of its own */
    static char altstack[65536];
    stack_t ss = {.ss_sp = altstack, .ss_size = sizeof altstack, .ss_flags = 0};
    int onstack = sigaltstack(&ss, NULL) == 0;
    sa.sa_handler = on_signal;
    sa.sa_flags = onstack ? SA_ONSTACK : 0;
    size_t nfixed = sizeof fatal_signals / sizeof fatal_signals[0];
    for (int i = 0; i < (int)nfixed + (SIGRTMAX - SIGRTMIN + 1); i++) {
        int sig = i < (int)nfixed ? fatal_signals[i] : SIGRTMIN + (i - (int)nfixed);
        struct sigaction old;
        /* a signal the parent ignores (nohup, a background job) stays ignored */
        if (sigaction(sig, NULL, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sigaction(sig, &sa, NULL);
    }
}

/* The directory part of path into dir ("." for a bare name, "/" at the root);
 * the last component, or NULL when dir was too small. */
static const char *split_dir(const char *path, char *dir, size_t cap)
{
    const char *slash = strrchr(path, '/');
    int n;
    if (!slash) n = snprintf(dir, cap, ".");
    else if (slash == path) n = snprintf(dir, cap, "/");
    else n = snprintf(dir, cap, "%.*s", (int)(slash - path), path);
    if (n < 0 || (size_t)n >= cap) return NULL;
    return slash ? slash + 1 : path;
}

/* The directory part of path must exist and be writable. */
static int check_writable_dir(const cli *c, const char *opt, const char *path)
{
    char dir[4096];
    if (!*path) return cli_error(c, EXIT_USAGE, "%s needs a file name (got '')", opt);
    split_dir(path, dir, sizeof dir);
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

/* The file path would write: realpath of the file when it exists (a link is
 * followed, as sky_atomic_open does), else realpath of its directory and the
 * last component.  0, or -1 when it cannot be resolved. */
static int canonical(const char *path, char *out, size_t cap)
{
    char *r = realpath(path, NULL);
    if (r) {
        int n = snprintf(out, cap, "%s", r);
        free(r);
        return n >= 0 && (size_t)n < cap ? 0 : -1;
    }
    char dir[4096];
    const char *base = split_dir(path, dir, sizeof dir);
    if (!base || !(r = realpath(dir, NULL))) return -1;
    int n = snprintf(out, cap, "%s/%s", r, base);
    free(r);
    return n >= 0 && (size_t)n < cap ? 0 : -1;
}

int cli_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (stat(a, &sa) == 0 && stat(b, &sb) == 0) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    static char ca[8200], cb[8200];
    if (canonical(a, ca, sizeof ca) || canonical(b, cb, sizeof cb)) return strcmp(a, b) == 0;
    return strcmp(ca, cb) == 0;
}

int cli_check_plot_path(const cli *c, const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot || (strcasecmp(dot, ".png") && strcasecmp(dot, ".svg") && strcasecmp(dot, ".pdf")))
        return cli_error(c, EXIT_USAGE, "--plot %s: the name must end in .png, .svg or .pdf", path);
    return check_writable_dir(c, "--plot", path);
}

/* Options that may be given more than once, as their --help says; any other
 * option that takes a value is refused when repeated (flags may repeat). */
static const struct { const char *cmd, *opt; } repeatable[] = {{"map", "vary"}, {"psd", "column"},
    {"params", "set"}, {"modes", "set"}, {"freqresp", "set"}, {"rms", "set"}, {"rms", "spectrum"}, {"simulate", "set"}};

static int may_repeat(const cli *c, const char *name)
{
    for (size_t i = 0; i < sizeof repeatable / sizeof repeatable[0]; i++)
        if (strcmp(c->cmd, repeatable[i].cmd) == 0 && strcmp(name, repeatable[i].opt) == 0) return 1;
    return 0;
}

/* Go over the options once more (getopt_long from the start, the same option
 * table): a value option given twice, and a model parameter that a sweep of
 * the command replaces (--vary NAME=..., --speeds), is an error, not a value
 * silently dropped.  One mechanism for every command. */
static int check_repeats(const cli *c, int argc, char **argv)
{
    enum { MAXOPT = 64 };
    const char *first[MAXOPT + 1] = {0};
    int save = optind, rc = 0;
    size_t nopt = 0;
    while (nopt < MAXOPT && c->opts[nopt].name) nopt++;
    size_t out_idx = nopt;
    for (size_t i = 0; i < nopt; i++)
        if (c->opts[i].val == 'o') out_idx = i;
    optind = 0;   /* glibc: start over */
    for (int opt, li; rc == 0 && (li = -1, opt = getopt_long(argc, argv, ":ho:", c->opts, &li)) != -1;) {
        if (opt == 'o' && li < 0) li = (int)out_idx;   /* nopt: the table has -o's long name for another option */
        if (li < 0 || (size_t)li > nopt || (li < (int)nopt && c->opts[li].has_arg == no_argument)) continue;
        const char *name = li < (int)nopt ? c->opts[li].name : "o";
        char shown[80];
        snprintf(shown, sizeof shown, "%s%s", opt != 'o' ? "--" : li < (int)nopt ? "-o/--" : "-", name);
        if (first[li] && !may_repeat(c, name))
            rc = cli_error(c, EXIT_USAGE, "%s given twice ('%s' and '%s'): give it once", shown, first[li], optarg);
        if (!first[li]) first[li] = optarg;
        const char *swept = NULL;
        int param = -1;
        char pname[64];
        if (strcmp(name, "vary") == 0) {
            size_t k = strcspn(optarg, "=");
            if (optarg[k] == '=' && k < sizeof pname) {
                snprintf(pname, sizeof pname, "%.*s", (int)k, optarg);
                param = sky_param_index(pname);
                swept = "--vary";
            }
        } else if (strcmp(name, "speeds") == 0) {
            param = sky_param_index("speed");
            swept = "--speeds";
        }
        if (rc == 0 && param >= 0 && c->param_arg[param])
            rc = cli_error(c, EXIT_USAGE, "--%s %s would be ignored: %s %s sets %s at every point; drop one of them",
                           sky_param_name(param), c->param_arg[param], swept, optarg, sky_param_name(param));
    }
    optind = save;
    return rc;
}

/* Does line `line` (from 1) of file path hold text?  (The unit a config
 * file wrote a value in; sky_parse_speed accepts "m/s" only as the suffix.) */
static int config_line_has(const char *path, int line, const char *text)
{
    FILE *f = path && line > 0 ? fopen(path, "r") : NULL;
    if (!f) return 0;
    char buf[4096];
    int n = 0, hit = 0;
    while (fgets(buf, sizeof buf, f)) {
        if (!strchr(buf, '\n') && !feof(f)) continue;   /* the rest of a long line */
        if (++n < line) continue;
        buf[strcspn(buf, ";#")] = '\0';                 /* not in a comment */
        hit = strstr(buf, text) != NULL;
        break;
    }
    fclose(f);
    return hit;
}

int cli_finish(cli *c, int argc, char **argv)
{
    int prc;
    if ((prc = check_repeats(c, argc, argv))) return prc;
    /* output paths first, so that nothing is computed or written for a bad one */
    if (c->plot && (prc = cli_check_plot_path(c, c->plot))) return prc;
    if (c->output && strcmp(c->output, "-") != 0 && (prc = check_writable_dir(c, "-o", c->output)))
        return prc;
    if (c->plot && c->output && strcmp(c->output, "-") != 0 && cli_same_file(c->plot, c->output))
        return cli_error(c, EXIT_USAGE, "-o %s and --plot %s name the same file", c->output, c->plot);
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
        if (bad == sky_param_index("speed")) {
            /* the speed in the unit it was typed in (km/h unless it ends in m/s),
             * not the m/s the model keeps */
            int mps = c->param_arg[bad] ? strstr(c->param_arg[bad], "m/s") != NULL
                                        : config_line_has(c->config, config_line[bad], "m/s");
            const char *unit = mps ? "m/s" : "km/h";
            double v = c->p.speed * (mps ? 1.0 : 3.6);
            snprintf(e.msg, sizeof e.msg, "the speed must be >= 0 %s (got %.6g %s)", unit, v, unit);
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
    return 0;
}

/* -o FILE is moved into place last, when the command has ended well
 * (cli_outputs_finish): after its figures, so that an interrupted or failed
 * run never leaves a new FILE beside an old figure.  Until then it is a
 * closed temporary file in the registry that a signal empties. */
enum { MAX_DEFERRED = 4 };
static sky_atomic_file *deferred[MAX_DEFERRED];
static const char *deferred_cmd[MAX_DEFERRED];

int cli_commit_output(const cli *c, sky_atomic_file *f)
{
    sky_error e;
    const char *t = sky_atomic_temp_path(f);
    int temp = t && strcmp(t, sky_atomic_path(f)) != 0;   /* not stdout, not in place */
    for (int i = 0; temp && i < MAX_DEFERRED; i++)
        if (!deferred[i]) {
            if (sky_atomic_close(f, &e)) return cli_lib_error(c, &e);   /* write errors now */
            deferred[i] = f;
            deferred_cmd[i] = c->cmd;
            return 0;
        }
    if (sky_atomic_commit(f, &e)) return cli_lib_error(c, &e);
    return 0;
}

int cli_outputs_finish(int rc)
{
    for (int i = 0; i < MAX_DEFERRED; i++) {
        if (!deferred[i]) continue;
        sky_error e;
        if (rc) {
            sky_atomic_abort(deferred[i]);
        } else if (sky_atomic_commit(deferred[i], &e)) {
            fprintf(stderr, "skytrain: %s: %s\n", deferred_cmd[i], e.msg);
            rc = EXIT_RUNTIME;
        }
        deferred[i] = NULL;
    }
    return rc;
}

int cli_plot(const cli *c, const char *path, const sky_plot_panel *panels, size_t n)
{
    sky_error e;
    sky_error_clear(&e);
    sky_plot_panel own[24];               /* --title: the first panel's, replaced (its caption, */
    char title[1600];                     /* the text after a newline, kept)                  */
    if (c->fig_title && n >= 1 && n <= sizeof own / sizeof own[0]) {
        memcpy(own, panels, n * sizeof *own);
        const char *cap = panels[0].title ? strchr(panels[0].title, '\n') : NULL;
        snprintf(title, sizeof title, "%s%s", c->fig_title, cap ? cap : "");
        own[0].title = *title ? title : NULL;
        panels = own;
    }
    if (sky_plot_write(path, panels, n, &e)) return cli_lib_error(c, &e);
    return 0;
}

/* v with `digits` significant digits, or with fewer kept digits cut
 * towards zero where the rounding would carry it past DBL_MAX (1.797...e308
 * printed with 12 digits reads back as inf). */
static void finite_num(FILE *f, double v, int digits)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (!isfinite(strtod(buf, NULL))) snprintf(buf, sizeof buf, "%.*g", digits, nextafter(v, 0) * (1 - 1e-15));
    fputs(buf, f);
}

/* s as a JSON string, quoted and escaped. */
void cli_json_str(FILE *o, const char *s)
{
    fputc('"', o);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\') { fputc('\\', o); fputc(ch, o); }
        else if (ch < 0x20) fprintf(o, "\\u%04x", ch);
        else fputc(ch, o);
    }
    fputc('"', o);
}

void cli_csv_num(FILE *f, double v)
{
    if (v == 0) v = 0.0;   /* no "-0" */
    if (isnan(v)) fputs("nan", f);
    else if (isinf(v)) fputs(v > 0 ? "inf" : "-inf", f);
    else finite_num(f, v, 12);
}

void cli_json_num(FILE *f, double v)
{
    if (!isfinite(v)) fputs("null", f);
    else finite_num(f, v == 0 ? 0.0 : v, 15);
}

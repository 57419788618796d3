/* Property test of the program (issue 11, "Done when"): random command lines
 * (every computing command, random valid and invalid options and values,
 * extremes such as 1e-300, 1e300, 0, negative, nan and huge counts) and random
 * input files (profiles with random columns, units, separators, decimal
 * commas, gaps, jitter, extreme amplitudes, damaged rows; acceleration
 * records), from a fixed seed.  For every run it asserts:
 *
 *   - no signal killed the program, and it ended within the time limit;
 *   - exit 0: every number printed (CSV, JSON or text, on standard output or
 *     in the -o file) is finite, or inf/null where docs/model.md "Edge cases"
 *     defines it (undamped: --damping 0); JSON null also for the keys that
 *     are documented as absent (comfort's missing axes, modes' zeta at
 *     lambda = 0); standard error holds only "skytrain: CMD: warning:" and
 *     "skytrain: CMD: note:" lines; the -o directory holds the output (and
 *     the --plot figure) and nothing else;
 *   - exit != 0: the status is 1 or 2, standard error is exactly one line
 *     starting "skytrain: ", and the -o directory is empty;
 *   - the same point from rms and map (one speed, the same options) agrees
 *     to 1e-9 relative in rms_acc, rms_acc_wd, wz, rms_phi, rms_y (and rms_acc_w), as
 *     tests/test_map.c allows (both quadratures aim at 1e-12 relative), and
 *     either both succeed or both fail.
 *
 * PROPERTY_COUNT (default 600 in `make test`, 11-30 s here depending on the
 * load; `make soak SOAK_COUNT=N` sets it) is the number of random cases,
 * PROPERTY_SEED the seed (default 20261219).  A failing case prints its
 * command line and keeps its files (PROPERTY_KEEP=1 keeps them after a clean
 * run too: the last case's profile).  Open findings in other engineers' files
 * (known(), docs/reliability.md) are matched narrowly, printed on every run
 * and not counted; a fixed one's matcher is removed (none is open now). */
#include "testutil.h"
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>

enum { MAXARG = 96, ARGLEN = 512, TIME_LIMIT_S = 60 };

/* snprintf into an array, the whole text or a failed test */
#define JOIN(buf, ...) assert_true(snprintf(buf, sizeof buf, __VA_ARGS__) < (int)sizeof buf)

/* ------------------------------------------------------------- random */
static uint64_t rng_state;
static uint64_t rnd(void)   /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double unif(void) { return (double)(rnd() >> 11) * 0x1p-53; }
static size_t pick(size_t n) { return (size_t)(rnd() % n); }
static int chance(double p) { return unif() < p; }
static double logu(double lo, double hi) { return exp(log(lo) + unif() * (log(hi) - log(lo))); }
#define PICK(a) ((a)[pick(sizeof(a) / sizeof *(a))])

/* ---------------------------------------------------------- argv build */
typedef struct {
    char a[MAXARG][ARGLEN];
    int n;
    int undamped;   /* --damping 0 given: inf (JSON null) is defined */
    int has_o;
    int has_plot;
    char plot_name[64];
} cmdline;

static void add(cmdline *c, const char *fmt, ...)
{
    if (c->n >= MAXARG - 1) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->a[c->n++], ARGLEN, fmt, ap);
    va_end(ap);
}

/* Values that break things: extremes, non-numbers, edge counts. */
static const char *const extreme[] = {"1e-300", "1e300", "0", "-0", "-1", "nan", "inf", "-inf", "1e308",
                                      "-1e300", "4.9e-324", "2.2250738585072014e-308", "1.7976931348623157e308",
                                      "abc", "", "1e400", "0x10", "1,5", "  3", "5e", "+2"};
static const char *const huge_count[] = {"0", "1", "2", "3", "-1", "1e9", "4294967297", "99999999999999999999",
                                         "100000", "1.5", "nan", "abc"};

static void num(cmdline *c, const char *opt, double lo, double hi, double p_bad)
{
    add(c, "%s", opt);
    if (chance(p_bad)) add(c, "%s", PICK(extreme));
    else add(c, "%.6g", lo > 0 ? logu(lo, hi) : lo + unif() * (hi - lo));
}

/* Model parameters: each with a chance, mostly valid, sometimes extreme. */
static void model(cmdline *c, double p_each, double p_bad)
{
    static const struct { const char *opt; double lo, hi; } P[] = {
        {"--mass", 100, 1e5},    {"--inertia", 10, 1e5}, {"--lc", 0.2, 5},     {"--a", 0.05, 1},
        {"--b", 0.01, 2},        {"--speed", 1, 200},    {"--wavelength", 0.5, 100},
        {"--amplitude", 1e-5, 0.05}, {"--damping", 0.01, 3}, {"--gravity", 1, 30}};
    for (size_t i = 0; i < sizeof P / sizeof *P; i++) {
        if (!chance(p_each)) continue;
        if (strcmp(P[i].opt, "--damping") == 0 && chance(0.15)) {
            add(c, "--damping");
            add(c, "0");
            c->undamped = 1;
            continue;
        }
        num(c, P[i].opt, P[i].lo, P[i].hi, p_bad);
        if (strcmp(P[i].opt, "--damping") == 0) {
            double d = strtod(c->a[c->n - 1], NULL);   /* "-0", "0", "4.9e-324": undamped or nearly */
            if (d == 0 || !isfinite(d)) c->undamped = 1;
        }
    }
}

static const char *const spectra[] = {"ore-low-crosslevel", "ore-high-crosslevel", "ore-low-vertical",
                                      "ore-high-alignment", "iso8608-a",           "iso8608-h",
                                      "fra-4-vertical",     "sncf-good",           "example-table",
                                      "no-such-spectrum"};

static void band(cmdline *c, double p_bad)
{
    add(c, "--band");
    if (chance(p_bad)) {
        static const char *const bad[] = {"1e-80:80", "1e-100:1e100", "80:0.5", "0:10", "-1:5", "nan:3", "1:1",
                                          "1e-300:1e300", "3", "a:b", "1e-5:1e-4", "0.5:1e300"};
        add(c, "%s", PICK(bad));
    } else {
        double lo = logu(0.1, 20);
        add(c, "%.4g:%.4g", lo, lo * logu(1.5, 100));
    }
}

static void speeds(cmdline *c, double p_bad, int one, double *v_out)
{
    add(c, "--speeds");
    if (chance(p_bad)) {
        static const char *const bad[] = {"0:0:1", "100:10:10", "5:100:0", "-5:5:1", "1e300:1e300:1", "nan:5:1",
                                          "1:1e9:1e-9", "5:5:-1", "1e-300:1e-300:1", "10", "1:2:3:4"};
        add(c, "%s", PICK(bad));
        return;
    }
    double v = chance(0.05) ? 0 : logu(1, 250);
    if (v_out) *v_out = v;
    if (one) add(c, "%.6g:%.6g:1", v, v);
    else add(c, "%.4g:%.4g:%.4g", v, v + logu(1, 100), logu(1, 30));
}

static void welch_opts(cmdline *c, double p_bad)
{
    if (chance(0.5)) {
        add(c, "--nperseg");
        if (chance(p_bad)) add(c, "%s", PICK(huge_count));
        else add(c, "%d", 1 << (4 + (int)pick(8)));
    }
    if (chance(0.2)) {
        add(c, "--noverlap");
        if (chance(p_bad)) add(c, "%s", PICK(huge_count));
        else add(c, "%d", (int)pick(64));
    }
    if (chance(0.3)) {
        static const char *const w[] = {"hann", "hamming", "blackman", "boxcar", "kaiser", ""};
        add(c, "--window");
        add(c, "%s", PICK(w));
    }
    if (chance(0.3)) {
        static const char *const d[] = {"none", "constant", "linear", "quadratic"};
        add(c, "--detrend");
        add(c, "%s", PICK(d));
    }
    if (chance(0.3)) {
        static const char *const a[] = {"mean", "median", "mode"};
        add(c, "--average");
        add(c, "%s", PICK(a));
    }
}

/* ---------------------------------------------------------- input files */
static char workdir[4096];
static double prof_len;   /* the current profile's length in m */

/* A random profile (docs/profiles.md): distance column in m, km or mm, then
 * left/right or a cross-level column in m or mm (sometimes a column more,
 * or none), ',' ';' (with decimal commas) or tab separated, CRLF, comments,
 * jitter, gaps, amplitudes from 1e-300 to 1e300 and a few damaged rows. */
static void write_profile(const char *path, int *rows_out)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    static const char *const xname[] = {"x_m", "x [m]", "x_km", "x_mm", "distance_m", "x", "t_s"};
    static const double xscale[] = {1, 1, 1e-3, 1e3, 1, 1, 1};
    size_t xi = pick(sizeof xname / sizeof *xname);
    static const char *const layout[][3] = {{"left_mm", "right_mm", NULL},
                                            {"left [m]", "right [m]", NULL},
                                            {"crosslevel_mm", NULL, NULL},
                                            {"left_mm", "right_mm", "crosslevel_mm"},
                                            {"crosslevel", NULL, NULL},
                                            {"left_m", "right_um", NULL},
                                            {"a_mm", "b_mm", NULL},
                                            {NULL, NULL, NULL}};
    size_t li = chance(0.85) ? pick(4) : pick(sizeof layout / sizeof *layout);
    int ncol = 0;
    while (ncol < 3 && layout[li][ncol]) ncol++;
    int semi = chance(0.2), tab = !semi && chance(0.1), dcomma = semi && chance(0.5), crlf = chance(0.1);
    char sep = semi ? ';' : tab ? '\t' : ',';
    const char *eol = crlf ? "\r\n" : "\n";
    double amp = chance(0.2) ? pow(10, -300 + 600 * unif()) : logu(1e-2, 1e2);
    double dx = chance(0.1) ? pow(10, -6 + 9 * unif()) : PICK(((double[]){0.25, 0.1, 0.5, 1, 0.05}));
    int rows = chance(0.05) ? (int)pick(20) : 200 + (int)pick(6000);
    double jitter = chance(0.2) ? 0.3 * unif() : 0;
    prof_len = rows * dx;
    int gaps = chance(0.2), damage = chance(0.1);
    if (chance(0.2)) fprintf(f, "# random profile, seed-driven%s", eol);
    fprintf(f, "%s", xname[xi]);
    for (int j = 0; j < ncol; j++) fprintf(f, "%c%s", sep, layout[li][j]);
    fprintf(f, "%s", eol);
    double w1 = 2 * M_PI * logu(0.005, 0.4), w2 = 2 * M_PI * logu(0.005, 0.4);
    for (int i = 0; i < rows; i++) {
        if (gaps && (i % 997) > 990) continue;           /* short gaps: interpolated */
        if (gaps && i > rows / 2 && i < rows / 2 + 40) continue;   /* a long gap: pieces */
        double x = ((double)i + jitter * (unif() - 0.5)) * dx;
        char buf[1024];
        int len = snprintf(buf, sizeof buf, "%.10g", x * xscale[xi]);
        for (int j = 0; j < ncol; j++) {
            double v = amp * (sin(w1 * x + j) + 0.5 * cos(w2 * x * (1 + j)) + 0.3 * (unif() - 0.5));
            len += snprintf(buf + len, sizeof buf - (size_t)len, "%c%.12g", sep, v);
        }
        if (dcomma)
            for (char *p = buf; *p; p++)
                if (*p == '.') *p = ',';
        if (damage && pick(rows) < 3) {
            static const char *const bad[] = {"nan", "", "abc", "1e400", "-inf", "1..2"};
            snprintf(buf + len, sizeof buf - (size_t)len, "%c%s", sep, PICK(bad));
        }
        fprintf(f, "%s%s", buf, eol);
    }
    fclose(f);
    if (rows_out) *rows_out = rows;
}

/* A random acceleration record for comfort: t_s and one to three of ax, ay,
 * az at 100 to 1000 Hz for 3 to 15 s, amplitudes up to 1e300. */
static void write_accel(const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    double fs = PICK(((double[]){100, 200, 250, 500, 1000}));
    double dur = 3 + 12 * unif();
    double amp = chance(0.25) ? pow(10, -300 + 600 * unif()) : logu(1e-2, 10);
    int axes = 1 + (int)pick(7);   /* bit mask over x, y, z */
    fprintf(f, "t_s");
    for (int a = 0; a < 3; a++)
        if (axes & (1 << a)) fprintf(f, ",a%c", "xyz"[a]);
    if (chance(0.2)) fprintf(f, ",phi_rad");
    fprintf(f, "\n");
    size_t n = (size_t)(dur * fs);
    double w = 2 * M_PI * logu(0.3, 30);
    int damage = chance(0.1);
    for (size_t i = 0; i < n; i++) {
        double t = (double)i / fs;
        fprintf(f, "%.9g", t);
        for (int a = 0; a < 3; a++)
            if (axes & (1 << a)) fprintf(f, ",%.12g", amp * (sin(w * t + a) + 0.2 * (unif() - 0.5)));
        if (damage && pick(n) < 2) fprintf(f, ",nan");
        fprintf(f, "\n");
    }
    fclose(f);
}

/* ------------------------------------------------------------- running */
typedef struct {
    int status;       /* exit status, or -1: signal, -2: time limit */
    int sig;
    char *out, *err;  /* stdout, stderr */
} result;

static void result_free(result *r)
{
    free(r->out);
    free(r->err);
}

static void run(const cmdline *c, const char *dir, result *r)
{
    char so[4200], se[4200];
    JOIN(so, "%s/stdout", dir);
    JOIN(se, "%s/stderr", dir);
    char *argv[MAXARG + 2];
    argv[0] = (char *)tu_bin();
    for (int i = 0; i < c->n; i++) argv[i + 1] = (char *)c->a[i];
    argv[c->n + 1] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int o = open(so, O_WRONLY | O_CREAT | O_TRUNC, 0644), e = open(se, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int in = open("/dev/null", O_RDONLY);
        if (o < 0 || e < 0 || in < 0) _exit(127);
        dup2(in, 0);
        dup2(o, 1);
        dup2(e, 2);
        setenv("OMP_NUM_THREADS", "1", 1);
        setenv("OPENBLAS_NUM_THREADS", "1", 1);
        setenv("SKYTRAIN_THREADS", "1", 1);
        execv(argv[0], argv);
        _exit(127);
    }
    int st = 0;
    struct timespec t0, now, nap = {0, 2000000};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    r->status = 0;
    r->sig = 0;
    for (;;) {
        pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid) break;
        clock_gettime(CLOCK_MONOTONIC, &now);
        if (now.tv_sec - t0.tv_sec > TIME_LIMIT_S) {
            kill(pid, SIGKILL);
            waitpid(pid, &st, 0);
            r->status = -2;
            break;
        }
        nanosleep(&nap, NULL);
    }
    if (r->status == 0) {
        if (WIFSIGNALED(st)) { r->status = -1; r->sig = WTERMSIG(st); }
        else r->status = WEXITSTATUS(st);
    }
    r->out = tu_read_file(so, NULL);
    r->err = tu_read_file(se, NULL);
    if (!r->out) r->out = strdup("");
    if (!r->err) r->err = strdup("");
    unlink(so);
    unlink(se);
}

/* ------------------------------------------------------------- checking */
static int failures;
static char why[2048];
static char failed_text[1 << 16];   /* the output whose numbers failed */

static int bad(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    return 1;
}

/* The JSON keys whose null is documented when not undamped. */
static int null_documented(const char *text, const char *at)
{
    static const char *const keys[] = {"weighting_", "rms_w_", "a95_", "wz_", "nmv", "lateral_6ay95", "series_",
                                       "zeta", "a_y95", "n_mv_lateral"};   /* simulate --track warns of these */
    const char *q = at;   /* back to the key: "key": null */
    while (q > text && *q != ':') q--;
    const char *kend = q;
    while (kend > text && kend[-1] == ' ') kend--;
    if (kend == text || kend[-1] != '"') return 0;
    const char *kbeg = kend - 1;
    while (kbeg > text && kbeg[-1] != '"') kbeg--;
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++)
        if (strncmp(kbeg, keys[i], strlen(keys[i])) == 0) return 1;
    return 0;
}

/* Every number in text is finite; inf and null only where defined. */
static int numbers_ok(const char *text, int undamped, const char *where)
{
    const char *p = text;
    while (*p) {
        while (*p && strchr(" \t\r\n,;:[]{}\"()=|", *p)) p++;
        if (!*p) break;
        const char *s = p;
        while (*p && !strchr(" \t\r\n,;:[]{}\"()=|", *p)) p++;
        size_t len = (size_t)(p - s);
        char tok[64];
        if (len >= sizeof tok) continue;
        memcpy(tok, s, len);
        tok[len] = '\0';
        const char *t = tok[0] == '-' || tok[0] == '+' ? tok + 1 : tok;
        if (strcasecmp(t, "nan") == 0) return bad("%s prints '%s'", where, tok);
        if (strcasecmp(t, "inf") == 0 || strcasecmp(t, "infinity") == 0) {
            if (!undamped) return bad("%s prints '%s' with damping > 0", where, tok);
            continue;
        }
        if (strcmp(tok, "null") == 0) {
            if (!undamped && !null_documented(text, s)) return bad("%s prints an undocumented null", where);
            continue;
        }
        char *end;
        errno = 0;
        double v = strtod(tok, &end);
        if (end != tok && *end == '\0' && (isdigit((unsigned char)*t) || *t == '.')) {
            if (!isfinite(v)) return bad("%s prints '%s', beyond a double", where, tok);
        }
    }
    return 0;
}

/* Files in dir other than the captured stdout/stderr; names into list. */
static int dir_entries(const char *dir, char *list, size_t cap)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    list[0] = '\0';
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        n++;
        size_t u = strlen(list);
        snprintf(list + u, cap - u, "%s%s", u ? " " : "", e->d_name);
    }
    closedir(d);
    return n;
}

static void remove_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    char p[4400];
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        JOIN(p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    closedir(d);
    rmdir(dir);
}

/* Each line of err starts "skytrain: CMD: warning:" or "… note:". */
static int only_notes(const char *err, const char *cmd)
{
    char pre[64];
    int pl = snprintf(pre, sizeof pre, "skytrain: %s: ", cmd);
    for (const char *l = err; *l;) {
        const char *nl = strchr(l, '\n');
        if (!nl) return bad("stderr does not end in a newline");
        if (strncmp(l, pre, (size_t)pl) != 0 ||
            (strncmp(l + pl, "warning:", 8) != 0 && strncmp(l + pl, "note:", 5) != 0))
            return bad("on success stderr has a line that is not a warning or note: %.*s", (int)(nl - l), l);
        l = nl + 1;
    }
    return 0;
}

static void print_cmd(const cmdline *c)
{
    fprintf(stderr, "  command: %s", tu_bin());
    for (int i = 0; i < c->n; i++) fprintf(stderr, " '%s'", c->a[i]);
    fprintf(stderr, "\n");
}

/* The properties for one run of c, whose -o (if any) is odir/out.csv. */
static int check(const cmdline *c, const char *odir, const result *r)
{
    if (r->status == -2) return bad("still running after %d s", TIME_LIMIT_S);
    if (r->status == -1) return bad("killed by signal %d (%s)", r->sig, strsignal(r->sig));
    char list[1024];
    int nfiles = dir_entries(odir, list, sizeof list);
    if (r->status == 0) {
        if (only_notes(r->err, c->a[0])) return 1;
        if (numbers_ok(r->out, c->undamped, "stdout")) {
            snprintf(failed_text, sizeof failed_text, "%s", r->out);
            return 1;
        }
        if (c->has_o) {
            char path[4400];
            JOIN(path, "%s/out.csv", odir);
            char *body = tu_read_file(path, NULL);
            if (!body) return bad("exit 0 but no -o file (directory: %s)", list);
            int rc = numbers_ok(body, c->undamped, "the -o file");
            if (rc) snprintf(failed_text, sizeof failed_text, "%s", body);
            free(body);
            if (rc) return 1;
        }
        int want = c->has_o + c->has_plot;
        if (nfiles != want) return bad("exit 0 and %d files beside the output, want %d: %s", nfiles, want, list);
        return 0;
    }
    if (r->status != 1 && r->status != 2) return bad("exit status %d (only 0, 1, 2 are defined)", r->status);
    const char *nl = strchr(r->err, '\n');
    if (strncmp(r->err, "skytrain: ", 10) != 0 || !nl || nl[1] != '\0')
        return bad("exit %d and stderr is not one 'skytrain: ' line: %.300s", r->status, r->err);
    if (nfiles != 0) return bad("exit %d and files left in the output directory: %s", r->status, list);
    return 0;
}

/* ------------------------------------------------------------ generators */
static char prof_path[4400], accel_path[4400];
static int prof_rows;

static void gen_command(cmdline *c, const char *odir)
{
    static const char *const cmds[] = {"rms", "map", "psd", "track", "params", "freqresp", "modes",
                                       "simulate", "comfort", "csd", "tfestimate"};
    const char *cmd = PICK(cmds);
    double p_bad = chance(0.5) ? 0.05 : 0.3;   /* half the runs mostly valid */
    memset(c, 0, sizeof *c);
    add(c, "%s", cmd);
    int json_ok = 0;
    if (!strcmp(cmd, "rms") || !strcmp(cmd, "map")) {
        int src = (int)pick(3);
        if (src == 0) { add(c, "--spectrum"); add(c, "%s", PICK(spectra)); }
        else if (src == 1) { add(c, "--profile"); add(c, "%s", prof_path); welch_opts(c, p_bad); }
        else if (chance(0.7)) { add(c, "--psd"); add(c, "%s/spectra/example-table.csv", tu_top()); }
        else { add(c, "--psd"); add(c, "%s", prof_path); }   /* a profile is no PSD table */
        if (chance(0.3)) band(c, p_bad);
        speeds(c, p_bad, 0, NULL);
        if (chance(0.2)) add(c, "--periodic");
        if (chance(0.1)) add(c, "--periodic-only");
        if (chance(0.2)) { static const char *const w[] = {"wb", "wc", "wd", "wk", "none", "wz"}; add(c, "--weighting"); add(c, "%s", PICK(w)); }
        if (chance(0.15)) num(c, "--axle-spacing", 0.5, 5, p_bad);
        if (chance(0.15)) num(c, "--bogie-spacing", 1, 20, p_bad);
        if (!strcmp(cmd, "map") && chance(0.5)) {
            static const char *const names[] = {"mass", "inertia", "lc", "a", "b", "damping", "wavelength",
                                                "amplitude", "gravity", "speed", "bogus"};
            const char *nm = PICK(names);
            add(c, "--vary");
            if (chance(p_bad)) add(c, "%s=%s:%s:%s", nm, PICK(extreme), PICK(extreme), PICK(huge_count));
            else add(c, "%s=%.4g:%.4g:%d", nm, logu(0.1, 2), logu(2, 10), 1 + (int)pick(4));
            if (!strcmp(nm, "damping")) c->undamped = 1;   /* the axis may reach 0 */
        }
        if (!strcmp(cmd, "map")) { add(c, "--threads"); add(c, "%s", chance(p_bad) ? PICK(huge_count) : "1"); }
    } else if (!strcmp(cmd, "psd")) {
        add(c, "%s", prof_path);
        welch_opts(c, p_bad);
        if (chance(0.2)) { add(c, "--column"); add(c, "%s", chance(0.7) ? "left" : "nope"); }
    } else if (!strcmp(cmd, "track")) {
        add(c, "--spectrum");
        add(c, "%s", PICK(spectra));
        num(c, "--length", 10, 5000, p_bad);
        num(c, "--dx", 0.05, 2, p_bad);
        if (chance(0.3)) { add(c, "--seed"); add(c, "%s", chance(p_bad) ? PICK(huge_count) : "7"); }
        if (chance(0.2)) band(c, p_bad);
    } else if (!strcmp(cmd, "params") || !strcmp(cmd, "modes")) {
        json_ok = 1;
    } else if (!strcmp(cmd, "freqresp")) {
        if (chance(0.5)) num(c, "--fmin", 1e-3, 1, p_bad);
        if (chance(0.5)) num(c, "--fmax", 1, 200, p_bad);
        if (chance(0.4)) { add(c, "--points"); add(c, "%s", chance(p_bad) ? PICK(huge_count) : "200"); }
        if (chance(0.4)) add(c, "--log");
        if (chance(0.3)) { static const char *const i[] = {"y", "beta", "z"}; add(c, "--input"); add(c, "%s", PICK(i)); }
        if (chance(0.3)) { static const char *const o[] = {"acc", "phi", "yc", "v"}; add(c, "--output"); add(c, "%s", PICK(o)); }
    } else if (!strcmp(cmd, "simulate")) {
        json_ok = 1;
        if (chance(0.3) && prof_len < 2e4) {   /* 2500 rows at 666 m: 25 M samples, 3 GB of CSV in 80 s */
            add(c, "--track");
            add(c, "%s", prof_path);
        } else {
            num(c, "--duration", 0.1, 20, p_bad);
            num(c, "--dt", 1e-3, 0.05, p_bad);
        }
    } else if (!strcmp(cmd, "comfort")) {
        json_ok = 1;
        add(c, "%s", accel_path);
        if (chance(0.2)) num(c, "--fs", 100, 1000, p_bad);
    } else if (!strcmp(cmd, "csd") || !strcmp(cmd, "tfestimate")) {
        int tf = !strcmp(cmd, "tfestimate");
        static const char *const cols[] = {"left", "right", "crosslevel", "x", "none"};
        add(c, "%s", prof_path);
        add(c, tf ? "--input" : "--x");
        add(c, "%s", chance(0.8) ? "left" : PICK(cols));
        add(c, tf ? "--output" : "--y");
        add(c, "%s", chance(0.8) ? "right" : PICK(cols));
        welch_opts(c, p_bad);
        if (tf && chance(0.3)) { static const char *const m[] = {"beta:acc", "y:phi", "beta:yc", "z:acc"}; add(c, "--model"); add(c, "%s", PICK(m)); }
    }
    if (json_ok && chance(0.4)) add(c, "--json");
    model(c, chance(0.5) ? 0.3 : 0.05, p_bad);
    if (chance(0.5)) { add(c, "-o"); add(c, "%s/out.csv", odir); c->has_o = 1; }
    if (chance(0.04) && strcmp(cmd, "params") && strcmp(cmd, "modes") && strcmp(cmd, "track")) {
        add(c, "--plot");
        add(c, "%s/fig.svg", odir);
        c->has_plot = 1;
    }
}

/* rms and map at one point with the same options. */
static void gen_pair(cmdline *r, cmdline *m)
{
    memset(r, 0, sizeof *r);
    add(r, "rms");
    if (chance(0.6)) { add(r, "--spectrum"); add(r, "%s", PICK(spectra)); }
    else { add(r, "--profile"); add(r, "%s", prof_path); }
    if (chance(0.3)) band(r, 0.1);
    speeds(r, 0.05, 1, NULL);
    if (chance(0.2)) add(r, "--periodic");
    int weighted = chance(0.2);
    if (weighted) { static const char *const w[] = {"wb", "wc", "wd", "wk"}; add(r, "--weighting"); add(r, "%s", PICK(w)); }
    model(r, 0.3, 0.05);
    *m = *r;
    snprintf(m->a[0], ARGLEN, "map");
    add(m, "--threads");
    add(m, "1");
    /* every column rms prints, so that the two compute the same things */
    add(m, "--outputs");
    add(m, weighted ? "rms_acc,rms_acc_wd,wz,rms_acc_w,rms_phi,rms_y" : "rms_acc,rms_acc_wd,wz,rms_phi,rms_y");
}

/* The value of column name in a header + one-row CSV; NAN when absent. */
static double csv_value(const char *csv, const char *name, int *found)
{
    *found = 0;
    const char *nl = strchr(csv, '\n');
    if (!nl) return NAN;
    int col = 0;
    const char *p = csv;
    size_t nlen = strlen(name);
    for (;;) {
        const char *e = p;
        while (e < nl && *e != ',') e++;
        if ((size_t)(e - p) == nlen && !strncmp(p, name, nlen)) break;
        if (e >= nl) return NAN;
        p = e + 1;
        col++;
    }
    p = nl + 1;
    for (int i = 0; i < col; i++) {
        p = strchr(p, ',');
        if (!p) return NAN;
        p++;
    }
    *found = 1;
    return strtod(p, NULL);
}

static int agree(const result *a, const result *b)
{
    if ((a->status == 0) != (b->status == 0))
        return bad("rms exits %d, map exits %d: rms: %.200s map: %.200s", a->status, b->status, a->err, b->err);
    if (a->status != 0) return 0;
    static const char *const cols[] = {"rms_acc", "rms_acc_wd", "wz", "rms_acc_w", "rms_phi", "rms_y"};
    for (size_t i = 0; i < sizeof cols / sizeof *cols; i++) {
        int fa, fb;
        double va = csv_value(a->out, cols[i], &fa), vb = csv_value(b->out, cols[i], &fb);
        if (fa != fb) return bad("column %s in one of rms and map only", cols[i]);
        if (!fa) continue;
        if (va == vb) continue;   /* inf = inf too */
        /* both quadratures aim at 1e-12 relative: 1e-9 as tests/test_map.c allows */
        if (!(fabs(va - vb) <= 1e-9 * fabs(va))) return bad("%s: rms %.17g, map %.17g", cols[i], va, vb);
    }
    return 0;
}

/* ------------------------------------------------------ open findings */
/* Findings of this test in files other engineers were editing when it was
 * written, each matched narrowly and listed in docs/reliability.md
 * ("Property test"): printed on every run, not counted as failures.  The
 * id, or NULL when the failure is new. */
static const char *known(const cmdline *c, const result *r, int pair, const result *r2)
{
    /* none open: K13 (H2 where Pxy = 0) and K14 (rms/map below 1e-150) were
     * the last, fixed on 2026-12-19 */
    (void)c;
    (void)r;
    (void)pair;
    (void)r2;
    return NULL;
}

static void property(void **state)
{
    (void)state;
    const char *cnt = getenv("PROPERTY_COUNT"), *sd = getenv("PROPERTY_SEED");
    long count = cnt && *cnt ? strtol(cnt, NULL, 10) : 600;
    uint64_t seed = sd && *sd ? strtoull(sd, NULL, 10) : 20261219u;
    rng_state = seed;
    const char *tmp = getenv("TMPDIR");
    snprintf(workdir, sizeof workdir, "%s/skytrain-property.XXXXXX", tmp && *tmp ? tmp : "/tmp");
    assert_non_null(mkdtemp(workdir));
    JOIN(prof_path, "%s/profile.csv", workdir);
    JOIN(accel_path, "%s/accel.csv", workdir);
    long runs = 0, ok = 0, pairs = 0, nknown = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long k = 0; k < count; k++) {
        if (k % 5 == 0) { write_profile(prof_path, &prof_rows); write_accel(accel_path); }
        char odir[4400];
        JOIN(odir, "%s/case%ld", workdir, k);
        assert_int_equal(mkdir(odir, 0755), 0);
        cmdline c[2];
        result r[2];
        int two = k % 6 == 5, bad_case = 0, nrun = 0;
        if (two) gen_pair(&c[0], &c[1]);
        else gen_command(&c[0], odir);
        for (int i = 0; i <= two && !bad_case; i++) {
            run(&c[i], odir, &r[i]);
            nrun++;
            runs++;
            ok += r[i].status == 0;
            if (check(&c[i], odir, &r[i])) bad_case = 1 + i;
        }
        int from_agree = 0;
        if (!bad_case && two && agree(&r[0], &r[1])) bad_case = from_agree = 1;
        const char *k_id = !bad_case ? NULL
                           : from_agree ? known(&c[0], &r[0], 1, &r[1])
                                        : known(&c[bad_case - 1], &r[bad_case - 1], 0, NULL);
        if (k_id) {
            nknown++;
            fprintf(stderr, "property case %ld: open finding %s\n", k, k_id);
            print_cmd(&c[0]);
            if (two) print_cmd(&c[1]);
            bad_case = 0;
        }
        if (bad_case) {
            failures++;
            fprintf(stderr, "property case %ld (seed %llu) fails: %s\n", k, (unsigned long long)seed, why);
            print_cmd(&c[two ? 0 : bad_case - 1]);
            if (two) print_cmd(&c[1]);
            char keep[16384];   /* its input files stay for the reproduction */
            JOIN(keep, "cp %s/profile.csv %s/accel.csv %s/ 2>/dev/null", workdir, workdir, odir);
            if (system(keep) != 0) fprintf(stderr, "  (could not copy the inputs)\n");
            fprintf(stderr, "  inputs kept in %s\n", odir);
        } else {
            remove_dir(odir);
        }
        for (int i = 0; i < nrun; i++) result_free(&r[i]);
        pairs += two;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    print_message("property: %ld cases, %ld runs (%ld exit 0), %ld rms/map pairs, %d failing, %ld open findings "
                  "(K1-K14 fixed), %.1f s (seed %llu)\n",
                  count, runs, ok, pairs, failures, nknown,
                  (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec),
                  (unsigned long long)seed);
    /* a sanity bound on the generator: a test that never succeeds (or never
     * fails) would assert little */
    if (count >= 50) {
        assert_true(ok >= runs / 10);
        assert_true(ok <= runs - runs / 10);
    }
    if (failures == 0 && !getenv("PROPERTY_KEEP")) {
        unlink(prof_path);
        unlink(accel_path);
        rmdir(workdir);
    }
    assert_int_equal(failures, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(property)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}

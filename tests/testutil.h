/* Shared helpers for the cmocka tests (header-only; each test is one program). */
#ifndef SKYTRAIN_TESTUTIL_H
#define SKYTRAIN_TESTUTIL_H

#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "skytrain.h"

#define EPS DBL_EPSILON

/* |actual − expected| <= rtol·|expected| + atol, with a readable failure. */
#define assert_close(actual, expected, rtol, atol)                               \
    do {                                                                         \
        double a_ = (actual), e_ = (expected);                                   \
        double tol_ = (rtol) * fabs(e_) + (atol);                                \
        if (!(fabs(a_ - e_) <= tol_))                                            \
            fail_msg("%s = %.17g, expected %.17g (|diff| %.3g > tol %.3g)",     \
                     #actual, a_, e_, fabs(a_ - e_), tol_);                      \
    } while (0)

/* Path of the skytrain program under test and the source tree. */
static inline const char *tu_bin(void)
{
    const char *b = getenv("SKYTRAIN_BIN");
    return b ? b : "build/bin/skytrain";
}
static inline const char *tu_top(void)
{
    const char *t = getenv("SKYTRAIN_TOP");
    return t ? t : ".";
}

/* Run `skytrain ARGS` through the shell; stdout into a malloc'd string
 * (caller frees), stderr into *err_out when non-NULL (caller frees); returns
 * the exit status, or -1 if it died by a signal. */
__attribute__((noinline, unused)) static int tu_run(const char *args, char **out, char **err_out)
{
    char errfile[] = "/tmp/skytrain-test-err.XXXXXX";
    int efd = mkstemp(errfile);
    if (efd < 0) return -2;
    size_t cl = strlen(tu_bin()) + strlen(args) + strlen(errfile) + 32;
    char *cmd = malloc(cl);
    snprintf(cmd, cl, "%s %s 2>%s", tu_bin(), args, errfile);
    FILE *p = popen(cmd, "r");
    free(cmd);
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    size_t got;
    while ((got = fread(buf + len, 1, cap - len - 1, p)) > 0) {
        len += got;
        if (cap - len < 2) { cap *= 2; buf = realloc(buf, cap); }
    }
    buf[len] = '\0';
    int st = pclose(p);
    if (out) *out = buf; else free(buf);
    if (err_out) {
        FILE *e = fdopen(efd, "r");
        char *eb = calloc(1, 65536);
        size_t n = fread(eb, 1, 65535, e);
        eb[n] = '\0';
        fclose(e);
        *err_out = eb;
    } else {
        close(efd);
    }
    unlink(errfile);
    if (WIFSIGNALED(st)) return -1;
    return WEXITSTATUS(st);
}

/* The value of "key": NUMBER in a flat JSON text (first occurrence). */
static inline double tu_json_number(const char *json, const char *key)
{
    char pat[128];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *p = strstr(json, pat);
    if (!p) fail_msg("key %s missing from JSON: %.200s", key, json);
    return strtod(p + strlen(pat), NULL);
}

/* The whole file as a NUL-terminated malloc'd string (it may hold NULs:
 * *len, when not NULL, is its length); NULL when it cannot be opened. */
__attribute__((unused)) static char *tu_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0, got;
    char *b = malloc(cap);
    while ((got = fread(b + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (cap - n < 2) b = realloc(b, cap *= 2);
    }
    b[n] = '\0';
    fclose(f);
    if (len) *len = n;
    return b;
}


/* A scratch directory for a group of tests: TU_SCRATCH_GROUP("name") defines
 * `dir` (/tmp/skytrain-name-XXXXXX, made by setup) and the group's setup and
 * teardown (rm -rf). */
#define TU_SCRATCH_GROUP(name)                                                   \
    static char dir[] = "/tmp/skytrain-" name "-XXXXXX";                         \
    static int setup(void **state)                                               \
    {                                                                            \
        (void)state;                                                             \
        return mkdtemp(dir) ? 0 : -1;                                            \
    }                                                                            \
    static int teardown(void **state)                                            \
    {                                                                            \
        (void)state;                                                             \
        char cmd_[128];                                                          \
        snprintf(cmd_, sizeof cmd_, "rm -rf %s", dir);                           \
        return system(cmd_);                                                     \
    }


/* A model file of the tree (path relative to the top), or fail. */
static inline sky_model *tu_model_load(const char *rel)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", tu_top(), rel);
    sky_model *m = NULL;
    sky_error e;
    if (sky_model_load(path, &m, &e)) fail_msg("%s: %s", path, e.msg);
    return m;
}

/* sky_model_set, or fail naming the parameter. */
static inline void tu_model_set(sky_model *m, const char *name, double v)
{
    sky_error e;
    if (sky_model_set(m, name, v, &e)) fail_msg("set %s: %s", name, e.msg);
}

#endif

/* ---- reference data files (tests/data/NAME.txt): '#' comments, whitespace tokens */
typedef struct tu_table {
    size_t nlines;
    char **line;      /* each a malloc'd copy */
} tu_table;

static inline tu_table tu_load(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/tests/data/%s", tu_top(), name);
    FILE *f = fopen(path, "r");
    if (!f) fail_msg("cannot open reference data %s", path);
    tu_table t = {0, NULL};
    char *buf = NULL;
    size_t cap = 0;
    ssize_t n;
    while ((n = getline(&buf, &cap, f)) > 0) {
        if (buf[0] == '#' || buf[0] == '\n') continue;
        t.line = realloc(t.line, (t.nlines + 1) * sizeof *t.line);
        t.line[t.nlines++] = strdup(buf);
    }
    free(buf);
    fclose(f);
    if (t.nlines == 0) fail_msg("reference data %s is empty", path);
    return t;
}

static inline void tu_table_free(tu_table *t)
{
    for (size_t i = 0; i < t->nlines; i++) free(t->line[i]);
    free(t->line);
}

/* Value of `key value` lines. */
static inline double tu_lookup(const tu_table *t, const char *key)
{
    size_t kl = strlen(key);
    for (size_t i = 0; i < t->nlines; i++)
        if (strncmp(t->line[i], key, kl) == 0 && (t->line[i][kl] == ' ' || t->line[i][kl] == '\t'))
            return strtod(t->line[i] + kl, NULL);
    fail_msg("key %s not in reference data", key);
    return NAN;
}

/* Run skytrain ARGS, require exit 0, return its stdout (caller frees). */
__attribute__((noinline, unused)) static char *tu_run_ok(const char *args)
{
    char *out = NULL, *err = NULL;
    int st = tu_run(args, &out, &err);
    if (st != 0) fail_msg("skytrain %s: exit %d, stderr: %s", args, st, err);
    free(err);
    return out;
}

/* Run skytrain ARGS; require exit status `want` and exactly one stderr line
 * "skytrain: …" containing `needle`. */
__attribute__((noinline, unused)) static void tu_run_fails(const char *args, int want, const char *needle)
{
    char *out = NULL, *err = NULL;
    int st = tu_run(args, &out, &err);
    if (st != want) fail_msg("skytrain %s: exit %d, want %d; stderr: %s", args, st, want, err);
    if (!strstr(err, needle)) fail_msg("skytrain %s: stderr lacks '%s': %s", args, needle, err);
    if (strncmp(err, "skytrain: ", 10) != 0) fail_msg("stderr does not start with 'skytrain: ': %s", err);
    const char *nl = strchr(err, '\n');
    if (!nl || nl[1] != '\0') fail_msg("stderr is not exactly one line: %s", err);
    free(out);
    free(err);
}

/* Field k (0-based) of CSV data row r (the header excluded) as a number. */
static inline double tu_csv_field(const char *csv, int row, int k)
{
    const char *p = strchr(csv, '\n');
    for (int r = 0; r < row && p; r++) p = strchr(p + 1, '\n');
    if (!p) fail_msg("CSV row %d missing", row);
    p++;
    for (int i = 0; i < k && p; i++) {
        p = strchr(p, ',');
        if (p) p++;
    }
    if (!p) fail_msg("CSV row %d has no field %d", row, k);
    return strtod(p, NULL);
}

/* A spectrum shipped in the source tree's spectra/ (caller destroys). */
static inline sky_spectrum *tu_spectrum(const char *name)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/spectra", tu_top());
    const char *dirs[1] = {dir};
    sky_spectrum *s = NULL;
    sky_error e;
    if (sky_spectrum_find(name, dirs, 1, &s, &e)) fail_msg("%s", e.msg);
    return s;
}

/* Write text to a fresh temporary file; returns its malloc'd path. */
static inline char *tu_write_temp(const char *text, const char *suffix)
{
    char tmpl[256];
    snprintf(tmpl, sizeof tmpl, "/tmp/skytrain-test-XXXXXX%s", suffix ? suffix : "");
    int fd = mkstemps(tmpl, suffix ? (int)strlen(suffix) : 0);
    if (fd < 0) fail_msg("mkstemps failed");
    FILE *f = fdopen(fd, "w");
    fputs(text, f);
    fclose(f);
    return strdup(tmpl);
}

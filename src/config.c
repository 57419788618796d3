#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <ini.h>
#include "internal.h"

typedef struct {
    sky_params *p;
    sky_error *err;
    const char *path;
    int failed;
    int fail_line;     /* the line of the handler's (first) error */
    int lines;         /* lines inih has read so far              */
    FILE *f;
    int stop;          /* the reader refused a line: STOP_*       */
    int stop_line;     /* its number                              */
    int limit;         /* inih's longest line                     */
    int seen[SKY_PARAM_COUNT];
} ctx;

enum { STOP_NONE, STOP_LONG, STOP_NUL };

/* inih's line source, one whole line per call (so inih's line numbers are
 * the file's), counting them so that the handler knows its line.  inih's
 * buffer holds num − 1 characters: a longer line would reach it in pieces,
 * the rest read as lines of their own, and a NUL byte would cut a line
 * short; both end the reading here (a read at EOF) and are reported. */
static char *reader(char *str, int num, void *stream)
{
    ctx *c = stream;
    if (c->stop) return NULL;
    int k = 0, ch = EOF;
    c->limit = num - 1;
    while (k < num - 1 && (ch = getc(c->f)) != EOF) {
        if (ch == '\0') {
            c->stop = STOP_NUL;
            c->stop_line = c->lines + 1;
            return NULL;
        }
        str[k++] = (char)ch;
        if (ch == '\n') break;
    }
    if (k == 0) return NULL;
    if (str[k - 1] != '\n' && k == num - 1) {   /* full: the line must end here */
        ch = getc(c->f);
        if (ch != '\n' && ch != EOF) {
            c->stop = STOP_LONG;
            c->stop_line = c->lines + 1;
            return NULL;
        }
    }
    str[k] = '\0';
    c->lines++;
    return str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    ctx *c = user;
    sky_error e;
    /* inih goes on after a handler error and returns the first error's line:
     * keep the first error's message and line (later calls are ignored) */
    if (c->failed) return 0;
    c->fail_line = c->lines;
    if (section[0] && strcmp(section, "cabin") != 0 && strcmp(section, "skytrain") != 0) {
        sky_fail(c->err, SKY_EPARSE, "unknown section [%s] (use [cabin] or none)", section);
        c->failed = 1;
        return 0;
    }
    int idx = sky_param_index(name);
    if (idx < 0) {
        sky_fail(c->err, SKY_EPARSE,
                 "unknown key '%s' (keys: mass inertia lc a b speed wavelength amplitude "
                 "damping gravity)", name);
        c->failed = 1;
        return 0;
    }
    if (c->seen[idx]) {
        sky_fail(c->err, SKY_EPARSE, "key '%s' given twice", name);
        c->failed = 1;
        return 0;
    }
    c->seen[idx] = c->lines;   /* >= 1: given, on this line */
    int rc = (idx == sky_param_index("speed"))
                 ? sky_parse_speed(value, sky_param_field(c->p, idx), &e)
                 : sky_parse_double(value, sky_param_field(c->p, idx), &e);
    if (rc) {
        sky_fail(c->err, SKY_EPARSE, "%s: %s", name, e.msg);
        c->failed = 1;
        return 0;
    }
    return 1;
}

int sky_config_load_lines(const char *path, sky_params *p, int line_of[SKY_PARAM_COUNT], sky_error *err)
{
    struct stat st;
    if (stat(path, &st) != 0) return sky_fail(err, SKY_EIO, "cannot open config file '%s': %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode)) return sky_fail(err, SKY_EIO, "config file '%s' is not a regular file", path);
    FILE *f = fopen(path, "r");
    if (!f) return sky_fail(err, SKY_EIO, "cannot open config file '%s': %s", path, strerror(errno));
    sky_params tmp = *p;
    sky_error local;
    if (!err) err = &local;
    ctx c = {&tmp, err, path, 0, 0, 0, f, STOP_NONE, 0, 0, {0}};
    int line = ini_parse_stream(reader, &c, handler, &c);
    fclose(f);
    if (c.stop && (line <= 0 || c.stop_line < line)) {   /* the reader's refusal came first */
        if (c.stop == STOP_NUL)
            return sky_fail(err, SKY_EPARSE, "%s:%d: line contains a NUL byte", path, c.stop_line);
        return sky_fail(err, SKY_EPARSE, "%s:%d: line longer than %d characters", path, c.stop_line,
                        c.limit);
    }
    /* inih returns the first error's line, a malformed line or a handler's */
    if (c.failed && c.fail_line == line) {
        /* the handler stopped at the offending line; inih returns its number */
        char what[sizeof err->msg];
        snprintf(what, sizeof what, "%s", err ? err->msg : "");
        return sky_fail(err, SKY_EPARSE, "%s:%d: %s", path, line, what);
    }
    if (line > 0) return sky_fail(err, SKY_EPARSE, "%s:%d: malformed line (expected key = value)", path, line);
    if (line < 0) return sky_fail(err, SKY_ENOMEM, "out of memory reading '%s'", path);
    *p = tmp;
    if (line_of) memcpy(line_of, c.seen, sizeof c.seen);
    return SKY_OK;
}

int sky_config_load(const char *path, sky_params *p, sky_error *err)
{
    return sky_config_load_lines(path, p, NULL, err);
}

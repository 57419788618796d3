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
    int seen[SKY_PARAM_COUNT];
} ctx;

static int handler(void *user, const char *section, const char *name, const char *value)
{
    ctx *c = user;
    sky_error e;
    /* inih goes on after a handler error and returns the first error's line:
     * keep the first error's message with it (later lines are not looked at) */
    if (c->failed) return 0;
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
    c->seen[idx] = 1;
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

int sky_config_load(const char *path, sky_params *p, sky_error *err)
{
    struct stat st;
    if (stat(path, &st) != 0) return sky_fail(err, SKY_EIO, "cannot open config file '%s': %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode)) return sky_fail(err, SKY_EIO, "config file '%s' is not a regular file", path);
    FILE *f = fopen(path, "r");
    if (!f) return sky_fail(err, SKY_EIO, "cannot open config file '%s': %s", path, strerror(errno));
    sky_params tmp = *p;
    sky_error local;
    if (!err) err = &local;
    ctx c = {&tmp, err, path, 0, {0}};
    int line = ini_parse_file(f, handler, &c);
    fclose(f);
    if (c.failed) {
        /* the handler stopped at the offending line; inih returns its number */
        char what[sizeof err->msg];
        snprintf(what, sizeof what, "%s", err ? err->msg : "");
        return sky_fail(err, SKY_EPARSE, "%s:%d: %s", path, line, what);
    }
    if (line > 0) return sky_fail(err, SKY_EPARSE, "%s:%d: malformed line (expected key = value)", path, line);
    if (line < 0) return sky_fail(err, SKY_ENOMEM, "out of memory reading '%s'", path);
    *p = tmp;
    return SKY_OK;
}

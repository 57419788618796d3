#define _DEFAULT_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/types.h>
#include "internal.h"

struct sky_atomic_file {
    FILE *stream;
    char *path;   /* final name (a symbolic link resolved to its target) */
    char *temp;   /* temporary name; NULL for stdout and for direct writes */
    int direct;   /* the target is not a regular file (a device, a FIFO): written in place */
};

static void release(sky_atomic_file *f);

int sky_atomic_open(const char *path, sky_atomic_file **out, sky_error *err)
{
    *out = NULL;
    if (!path || !*path)
        return sky_fail(err, SKY_EINVAL, "empty output file name");
    sky_atomic_file *f = sky_calloc(1, sizeof *f);
    if (!f) return sky_fail(err, SKY_ENOMEM, "out of memory opening '%s'", path);
    if (strcmp(path, "-") == 0) {
        f->path = sky_strdup(path);
        if (!f->path) { sky_free(f); return sky_fail(err, SKY_ENOMEM, "out of memory"); }
        f->stream = stdout;
        *out = f;
        return SKY_OK;
    }
    struct stat st;
    int exists = stat(path, &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
        sky_free(f);
        return sky_fail(err, SKY_EIO, "cannot write '%s': it is a directory", path);
    }
    if (exists && !S_ISREG(st.st_mode)) {
        /* /dev/null, /dev/stdout, a FIFO: nothing to replace atomically, write in place */
        f->path = sky_strdup(path);
        f->stream = f->path ? fopen(path, "w") : NULL;
        if (!f->stream) {
            int e = errno;
            release(f);
            return sky_fail(err, SKY_EIO, "cannot open output '%s': %s", path, strerror(e));
        }
        f->direct = 1;
        *out = f;
        return SKY_OK;
    }
    if (exists && access(path, W_OK) != 0) {
        int e = errno;
        sky_free(f);
        return sky_fail(err, SKY_EIO, "cannot write '%s': %s", path, strerror(e));
    }
    /* a symbolic link: replace what it points to, keep the link */
    char *real = exists ? realpath(path, NULL) : NULL;
    f->path = real ? real : sky_strdup(path);
    if (!f->path) { sky_free(f); return sky_fail(err, SKY_ENOMEM, "out of memory"); }
    /* Temporary beside the target, hidden, same directory so rename is atomic. */
    const char *slash = strrchr(f->path, '/');
    size_t dirlen = slash ? (size_t)(slash - f->path) + 1 : 0;
    size_t need = strlen(f->path) + 16;
    f->temp = sky_malloc(need);
    if (!f->temp) { release(f); return sky_fail(err, SKY_ENOMEM, "out of memory"); }
    snprintf(f->temp, need, "%.*s.%s.XXXXXX", (int)dirlen, f->path, f->path + dirlen);
    int fd = mkstemp(f->temp);
    if (fd < 0) {
        int e = errno;
        sky_fail(err, SKY_EIO, "cannot create output '%s': %s", path, strerror(e));
        sky_free(f->temp);
        f->temp = NULL;
        release(f);
        return SKY_EIO;
    }
    /* mkstemp makes the file 0600; give it the existing file's mode, or the mode a
     * plain fopen would (0666 & ~umask).  umask can only be read by setting it. */
    mode_t mode;
    if (exists) {
        mode = st.st_mode & 07777;
    } else {
        mode_t mask = umask(022);
        umask(mask);
        mode = 0666 & ~mask;
    }
    if (fchmod(fd, mode) != 0) { /* not fatal: the file is still ours */ }
    f->stream = fdopen(fd, "w");
    if (!f->stream) {
        int e = errno;
        close(fd);
        unlink(f->temp);
        release(f);
        return sky_fail(err, SKY_EIO, "cannot open output '%s': %s", path, strerror(e));
    }
    *out = f;
    return SKY_OK;
}

FILE *sky_atomic_stream(sky_atomic_file *f) { return f ? f->stream : NULL; }
const char *sky_atomic_temp_path(const sky_atomic_file *f)
{
    if (!f) return NULL;
    return f->direct ? f->path : f->temp;
}
const char *sky_atomic_path(const sky_atomic_file *f) { return f ? f->path : NULL; }

static void release(sky_atomic_file *f)
{
    if (!f) return;
    sky_free(f->temp);
    free(f->path);
    sky_free(f);
}

int sky_atomic_commit(sky_atomic_file *f, sky_error *err)
{
    if (!f) return sky_fail(err, SKY_EINVAL, "no output file");
    int rc = SKY_OK;
    if (!f->temp && !f->direct) { /* stdout */
        errno = 0;
        int bad = fflush(f->stream) != 0;
        int e = errno;
        if (bad || ferror(f->stream))   /* an earlier write failed: its errno is usually still there */
            rc = sky_fail(err, SKY_EIO, "write error on standard output: %s", e ? strerror(e) : "I/O error");
        release(f);
        return rc;
    }
    if (f->direct) {
        int bad = ferror(f->stream) || fflush(f->stream) != 0;
        int e = errno;
        if (fclose(f->stream) != 0) { bad = 1; e = errno; }
        if (bad) rc = sky_fail(err, SKY_EIO, "writing '%s' failed: %s", f->path, strerror(e));
        release(f);
        return rc;
    }
    int bad = ferror(f->stream);
    if (fflush(f->stream) != 0) bad = 1;
    int e = errno;
    if (fclose(f->stream) != 0) { bad = 1; e = errno; }
    if (bad) {
        unlink(f->temp);
        rc = sky_fail(err, SKY_EIO, "writing '%s' failed: %s", f->path, strerror(e));
    } else if (rename(f->temp, f->path) != 0) {
        e = errno;
        unlink(f->temp);
        rc = sky_fail(err, SKY_EIO, "cannot move output into place as '%s': %s", f->path, strerror(e));
    }
    release(f);
    return rc;
}

void sky_atomic_abort(sky_atomic_file *f)
{
    if (!f) return;
    if (f->temp) {
        fclose(f->stream);
        unlink(f->temp);
    } else if (f->direct) {
        fclose(f->stream);
    }
    release(f);
}

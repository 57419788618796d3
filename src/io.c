#define _DEFAULT_SOURCE
#include <errno.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/types.h>
#include "internal.h"

struct sky_atomic_file {
    FILE *stream; /* NULL once sky_atomic_close has closed it */
    char *path;   /* final name (a symbolic link resolved to its target) */
    char *temp;   /* temporary name; NULL for stdout and for direct writes */
    int direct;   /* the target is not a regular file (a device, a FIFO): written in place */
    int slot;     /* its entry in the registry of live temporary files, or -1 */
};

/* The registry of live temporary files, for sky_atomic_remove_all (called from
 * a signal handler): fixed slots claimed with an atomic compare-and-swap, the
 * name copied before the slot is marked live, so the handler only ever sees
 * whole names.  Lock-free: no mutex a signal could interrupt. */
enum { REG_SLOTS = 16, REG_NAME = PATH_MAX + 16, SLOT_FREE = 0, SLOT_FILLING = 1, SLOT_LIVE = 2 };
static char reg_name[REG_SLOTS][REG_NAME];
static atomic_int reg_state[REG_SLOTS];

static int reg_add(const char *temp)
{
    size_t len = strlen(temp);
    if (len >= REG_NAME) return -1;
    for (int i = 0; i < REG_SLOTS; i++) {
        int want = SLOT_FREE;
        if (atomic_compare_exchange_strong(&reg_state[i], &want, SLOT_FILLING)) {
            memcpy(reg_name[i], temp, len + 1);
            atomic_store(&reg_state[i], SLOT_LIVE);
            return i;
        }
    }
    return -1;   /* more than REG_SLOTS outputs at once: not removed by a signal */
}

static void reg_drop(sky_atomic_file *f)
{
    if (f->slot >= 0) atomic_store(&reg_state[f->slot], SLOT_FREE);
    f->slot = -1;
}

/* Creations under way (between mkstemp and the registry entry, with signals
 * blocked in the creating thread; a signal to the process then runs its
 * handler in another thread, which waits here until they are listed), and
 * whether the registry has been emptied for good (a creation after that
 * removes its own file). */
static atomic_int creating, emptied;

void sky_atomic_remove_all(void)
{
    atomic_store(&emptied, 1);
    for (long k = 0; atomic_load(&creating) > 0 && k < 200000000L; k++) { /* a few instructions each */ }
    for (int i = 0; i < REG_SLOTS; i++)
        if (atomic_load(&reg_state[i]) == SLOT_LIVE) unlink(reg_name[i]);   /* the slot stays its file's */
}

/* The temporary name: ".NAME.XXXXXX" beside the target, NAME cut so that the
 * whole stays within the directory's NAME_MAX (a legal 255-byte NAME would
 * otherwise give a 263-byte temporary name, which no file system takes). */
static char *temp_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    size_t base = strlen(path + dirlen);
    long name_max = NAME_MAX, m = -1;
    char dir[PATH_MAX];
    if (!dirlen) m = pathconf(".", _PC_NAME_MAX);
    else if (dirlen < sizeof dir) {
        memcpy(dir, path, dirlen);
        dir[dirlen] = '\0';
        m = pathconf(dir, _PC_NAME_MAX);
    }
    if (m > 0 && m < name_max) name_max = m;
    size_t keep = base, extra = 8;   /* "." and ".XXXXXX" */
    if (keep + extra > (size_t)name_max) keep = (size_t)name_max > extra ? (size_t)name_max - extra : 0;
    size_t need = dirlen + keep + extra + 1;
    char *t = sky_malloc(need);
    if (!t) return NULL;
    snprintf(t, need, "%.*s.%.*s.XXXXXX", (int)dirlen, path, (int)keep, path + dirlen);
    return t;
}

static void release(sky_atomic_file *f);

int sky_atomic_open(const char *path, sky_atomic_file **out, sky_error *err)
{
    *out = NULL;
    if (!path || !*path)
        return sky_fail(err, SKY_EINVAL, "empty output file name");
    sky_atomic_file *f = sky_calloc(1, sizeof *f);
    if (!f) return sky_fail(err, SKY_ENOMEM, "out of memory opening '%s'", path);
    f->slot = -1;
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
    f->temp = temp_name(f->path);
    if (!f->temp) { release(f); return sky_fail(err, SKY_ENOMEM, "out of memory"); }
    /* create and register with every signal blocked in this thread, and
     * counted in `creating` for a handler running in another: a signal between
     * the two would leave the file unlisted, so not removed */
    sigset_t all, old;
    sigfillset(&all);
    int masked = pthread_sigmask(SIG_BLOCK, &all, &old) == 0;
    atomic_fetch_add(&creating, 1);
    int fd = mkstemp(f->temp), mk_errno = errno;
    if (fd >= 0) f->slot = reg_add(f->temp);
    atomic_fetch_sub(&creating, 1);
    if (fd >= 0 && atomic_load(&emptied)) unlink(f->temp);   /* the program is ending by a signal */
    if (masked) pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (fd < 0) {
        int e = mk_errno;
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
    reg_drop(f);
    sky_free(f->temp);
    free(f->path);
    sky_free(f);
}

/* Flush and close the temporary file; on a write error remove it, free f and
 * fail. */
static int close_temp(sky_atomic_file *f, sky_error *err)
{
    int bad = ferror(f->stream), e = errno;   /* an earlier failed write: usually still its errno */
    if (fflush(f->stream) != 0) { bad = 1; e = errno; }
    if (fclose(f->stream) != 0) { bad = 1; e = errno; }
    f->stream = NULL;
    if (!bad) return SKY_OK;
    unlink(f->temp);
    sky_fail(err, SKY_EIO, "writing '%s' failed: %s", f->path, e ? strerror(e) : "I/O error");
    release(f);
    return SKY_EIO;
}

int sky_atomic_close(sky_atomic_file *f, sky_error *err)
{
    if (!f) return sky_fail(err, SKY_EINVAL, "no output file");
    if (!f->temp || !f->stream) return SKY_OK;   /* stdout or in place: at commit */
    return close_temp(f, err);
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
    if (f->stream && close_temp(f, err)) return SKY_EIO;
    if (rename(f->temp, f->path) != 0) {
        int e = errno;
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
        if (f->stream) fclose(f->stream);
        unlink(f->temp);
    } else if (f->direct) {
        fclose(f->stream);
    }
    release(f);
}

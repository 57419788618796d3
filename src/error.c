#include <fftw3.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

const char *sky_strerror(int code)
{
    switch (code) {
#define SKY_X_CASE(name, value, text) case value: return text;
        SKY_ERROR_LIST(SKY_X_CASE)
#undef SKY_X_CASE
    default: return "unknown error";
    }
}

void sky_error_clear(sky_error *err)
{
    if (!err) return;
    err->code = SKY_OK;
    err->msg[0] = '\0';
}

int sky_fail(sky_error *err, int code, const char *fmt, ...)
{
    if (err) {
        err->code = code;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        /* a message is one line, whatever it quotes (a figure's title with
         * its caption line, a field with a CR): line breaks become spaces */
        for (char *c = err->msg; *c; c++)
            if (*c == '\n' || *c == '\r') *c = ' ';
    }
    return code;
}

/* ------------------------------------------------------ fault injection */
static atomic_long fault_at;      /* k of the request to fail; 0: disarmed */
static atomic_long fault_seen;    /* requests since arming                 */
static atomic_int fault_done;

void sky_fault_arm(long k)
{
    atomic_store(&fault_seen, 0);
    atomic_store(&fault_done, 0);
    atomic_store(&fault_at, k > 0 ? k : 0);
}

int sky_fault_hit(void)
{
    long at = atomic_load_explicit(&fault_at, memory_order_relaxed);
    if (at == 0) return 0;
    if (atomic_fetch_add(&fault_seen, 1) + 1 != at) return 0;
    atomic_store(&fault_done, 1);
    return 1;
}

long sky_fault_count(void) { return atomic_load(&fault_seen); }
int sky_fault_fired(void) { return atomic_load(&fault_done); }

#ifdef SKY_FAULT_INJECTION
/* Test builds only: SKY_FAULT_ALLOC=k arms the hook at load time and, with
 * SKY_FAULT_LOG=FILE, "REQUESTS FIRED" is written to FILE at exit, so that
 * a sweep knows when k has passed the last request. */
__attribute__((constructor)) static void fault_from_environment(void)
{
    const char *k = getenv("SKY_FAULT_ALLOC");
    if (k && *k) sky_fault_arm(strtol(k, NULL, 10));
}

__attribute__((destructor)) static void fault_log(void)
{
    const char *path = getenv("SKY_FAULT_LOG");
    FILE *f = path && *path ? fopen(path, "w") : NULL;
    if (!f) return;
    fprintf(f, "%ld %d\n", sky_fault_count(), sky_fault_fired());
    fclose(f);
}
#endif

/* ------------------------------------------------------------ the door */
void *sky_malloc(size_t n) { return sky_fault_hit() ? NULL : malloc(n ? n : 1); }
void *sky_calloc(size_t count, size_t size)
{
    return sky_fault_hit() ? NULL : calloc(count ? count : 1, size ? size : 1);
}
void *sky_realloc(void *p, size_t n) { return sky_fault_hit() ? NULL : realloc(p, n ? n : 1); }
char *sky_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = sky_malloc(n);
    return d ? memcpy(d, s, n) : NULL;
}
void *sky_fftw_malloc(size_t n) { return sky_fault_hit() ? NULL : fftw_malloc(n ? n : 1); }
void sky_free(void *p) { free(p); }

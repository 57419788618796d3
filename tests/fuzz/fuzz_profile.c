/* libFuzzer target: track profile CSV (sky_profile_read, src/profile.c).
 * Invariants: on success n >= 2, ncols >= 1, x0 finite, dx finite and > 0,
 * every value finite, every column found by its (unique, non-empty) name; on
 * failure a non-empty message, a parse error names "PATH:LINE:" with a line
 * of the input, and reading the input cut after that line fails alike. */
#include "fuzz_common.h"
#include <math.h>
#include "skytrain/profile.h"

static int fuzz_profile_read(const uint8_t *data, size_t size, sky_profile **p, sky_error *e)
{
    const char *path = fuzz_write(data, size);
    sky_error_clear(e);
    *p = (sky_profile *)(uintptr_t)1;   /* must come back NULL on failure */
    return sky_profile_read(path, p, e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sky_profile *p;
    sky_error e;
    int rc = fuzz_profile_read(data, size, &p, &e);
    if (rc == SKY_OK) {
        FUZZ_CHECK(p != NULL);
        FUZZ_CHECK(p->n >= 2 && p->ncols >= 1);
        FUZZ_CHECK(isfinite(p->x0));
        FUZZ_CHECK(isfinite(p->dx) && p->dx > 0);
        FUZZ_CHECK(p->names != NULL && p->data != NULL);
        for (size_t c = 0; c < p->ncols; c++) {
            FUZZ_CHECK(p->names[c] != NULL && p->names[c][0] != '\0');
            FUZZ_CHECK(sky_profile_column(p, p->names[c]) == (int)c);
        }
        for (size_t k = 0; k < p->n * p->ncols; k++) FUZZ_CHECK(isfinite(p->data[k]));
        sky_profile_destroy(p);
        return 0;
    }
    FUZZ_CHECK(p == NULL);
    fuzz_check_error(rc, &e);
    if (rc == SKY_EPARSE) {
        size_t line = fuzz_check_parse_error(&e, fuzz_file_g.path, data, size);
        size_t cut = fuzz_prefix(data, size, line);
        if (cut < size) {   /* the error lies in the first `line` lines alone */
            sky_error e2;
            int rc2 = fuzz_profile_read(data, cut, &p, &e2);
            FUZZ_CHECK(rc2 == rc && p == NULL);
            FUZZ_CHECK(strcmp(e2.msg, e.msg) == 0);
        }
    }
    return 0;
}

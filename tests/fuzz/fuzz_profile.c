/* libFuzzer target: track profile CSV (sky_profile_read, src/profile.c).
 * Invariants: on success n >= 2, ncols >= 1, x0 finite, dx finite and > 0,
 * every value finite, every column found by its (unique, non-empty) name,
 * the stats agree (rows out = n, one piece), every note a non-empty line;
 * the streamed reader (blocks of 1–8 rows, by input length) gives the same
 * bits and the same notes, and series mode (sky_profile_open_series) the
 * same rows; on failure a non-empty message, a parse error names
 * "PATH:LINE:" with a line of the input, and reading the input cut after
 * that line fails alike. */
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
        FUZZ_CHECK(p->stats.rows_out == p->n && p->stats.pieces == 1 && p->stats.long_gaps == 0);
        FUZZ_CHECK(p->stats.rows_read >= 2 && p->stats.samples_filled <= p->n * p->ncols);
        for (size_t i = 0; i < p->nnotes; i++)
            FUZZ_CHECK(p->notes[i] && p->notes[i][0] && !strchr(p->notes[i], '\n'));
        for (int series = 0; series < 2; series++) {   /* the stream gives the same rows */
            sky_profile_reader *r;
            sky_error e2;
            int orc = series ? sky_profile_open_series(fuzz_file_g.path, &r, &e2)
                             : sky_profile_open(fuzz_file_g.path, &r, &e2);
            FUZZ_CHECK(orc == SKY_OK);
            FUZZ_CHECK(sky_profile_reader_ncols(r) == p->ncols);
            size_t block = size % 8 + 1, n = 0, got;
            double *buf = malloc(p->ncols * block * sizeof *buf), **cols = malloc(p->ncols * sizeof *cols);
            FUZZ_CHECK(buf && cols);
            for (size_t c = 0; c < p->ncols; c++) cols[c] = buf + c * block;
            for (;;) {
                FUZZ_CHECK(sky_profile_next(r, cols, block, &got, &e2) == SKY_OK);
                if (!got) break;
                FUZZ_CHECK(n + got <= p->n);
                for (size_t c = 0; c < p->ncols; c++)
                    FUZZ_CHECK(memcmp(cols[c], p->data + c * p->n + n, got * sizeof *buf) == 0);
                n += got;
            }
            FUZZ_CHECK(n == p->n);
            FUZZ_CHECK(sky_profile_reader_nnotes(r) == p->nnotes);
            for (size_t i = 0; !series && i < p->nnotes; i++)
                FUZZ_CHECK(strcmp(sky_profile_reader_note(r, i), p->notes[i]) == 0);
            free(buf);
            free(cols);
            sky_profile_close(r);
        }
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

/* libFuzzer target: recorded accelerations as CSV (sky_accel_open,
 * sky_accel_read in blocks until the end, sky_accel_close).  The nominal
 * rate is 0 (from the time column) or 100 Hz, by the input's length.
 * Invariants: on success n >= 2, t0 < t_last finite, fs finite and > 0, at
 * least one axis, the header and last data line inside the input; reading
 * gives exactly n rows of finite values, then 0; on failure a non-empty
 * message, parse errors name "PATH:LINE:" with a line of the input, and the
 * input cut after that line fails alike. */
#include "fuzz_common.h"
#include <math.h>

static int fuzz_accel_open(const uint8_t *data, size_t size, double fs, sky_accel_reader **r,
                           sky_error *e)
{
    const char *path = fuzz_write(data, size);
    sky_error_clear(e);
    *r = (sky_accel_reader *)(uintptr_t)1;
    return sky_accel_open(path, fs, r, e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    double fs = size % 3 == 0 ? 100.0 : 0.0;
    sky_accel_reader *r;
    sky_error e;
    int rc = fuzz_accel_open(data, size, fs, &r, &e);
    if (rc == SKY_OK) {
        FUZZ_CHECK(r != NULL);
        const sky_accel_info *in = sky_accel_reader_info(r);
        FUZZ_CHECK(in->n >= 2);
        FUZZ_CHECK(isfinite(in->t0) && isfinite(in->t_last) && in->t0 < in->t_last);
        FUZZ_CHECK(isfinite(in->fs) && in->fs > 0);
        if (fs > 0) FUZZ_CHECK(in->fs == fs);
        FUZZ_CHECK(in->has[0] || in->has[1] || in->has[2]);
        FUZZ_CHECK(in->last_line >= 2 && in->last_line <= fuzz_lines(data, size));
        enum { MAXB = 7 };
        double buf[3][MAXB];
        double *const x[3] = {buf[0], buf[1], buf[2]};
        size_t block = 1 + size % MAXB, total = 0, got;
        for (;;) {
            sky_error re;
            sky_error_clear(&re);
            int rrc = sky_accel_read(r, x, block, &got, &re);
            FUZZ_CHECK(rrc == SKY_OK);   /* the file was checked whole in pass 1 */
            FUZZ_CHECK(got <= block);
            if (!got) break;
            for (int a = 0; a < 3; a++)
                if (in->has[a])
                    for (size_t k = 0; k < got; k++) FUZZ_CHECK(isfinite(x[a][k]));
            total += got;
            FUZZ_CHECK(total <= in->n);
        }
        FUZZ_CHECK(total == in->n);
        FUZZ_CHECK(sky_accel_read(r, x, block, &got, &e) == SKY_OK && got == 0);
        sky_accel_close(r);
        return 0;
    }
    FUZZ_CHECK(r == NULL);
    fuzz_check_error(rc, &e);
    if (rc == SKY_EPARSE) {
        size_t line = fuzz_check_parse_error(&e, fuzz_file_g.path, data, size);
        size_t cut = fuzz_prefix(data, size, line);
        if (cut < size) {
            sky_error e2;
            int rc2 = fuzz_accel_open(data, cut, fs, &r, &e2);
            FUZZ_CHECK(rc2 == rc && r == NULL);
            FUZZ_CHECK(strcmp(e2.msg, e.msg) == 0);
        }
    }
    return 0;
}

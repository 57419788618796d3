/* libFuzzer target: INI configuration (sky_config_load, libinih), then
 * sky_params_validate on the result.
 * Invariants: on success every parameter finite, validate either passes or
 * fails with a message; on failure the parameters are untouched, a
 * non-empty message, a parse error names "PATH:LINE:" with a line of the
 * input, and the input cut after that line fails with the same message. */
#include "fuzz_common.h"
#include <math.h>

static int fuzz_config_load(const uint8_t *data, size_t size, sky_params *p, sky_error *e)
{
    const char *path = fuzz_write(data, size);
    sky_error_clear(e);
    *p = sky_params_default();
    return sky_config_load(path, p, e);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sky_params p, def = sky_params_default();
    sky_error e;
    int rc = fuzz_config_load(data, size, &p, &e);
    if (rc == SKY_OK) {
        for (int i = 0; i < SKY_PARAM_COUNT; i++) FUZZ_CHECK(isfinite(*sky_param_field(&p, i)));
        sky_error ve;
        sky_error_clear(&ve);
        int vrc = sky_params_validate(&p, &ve);
        if (vrc) fuzz_check_error(vrc, &ve);
        return 0;
    }
    FUZZ_CHECK(memcmp(&p, &def, sizeof p) == 0);
    fuzz_check_error(rc, &e);
    if (rc == SKY_EPARSE) {
        size_t line = fuzz_check_parse_error(&e, fuzz_file_g.path, data, size);
        size_t cut = fuzz_prefix(data, size, line);
        if (cut < size) {
            sky_error e2;
            int rc2 = fuzz_config_load(data, cut, &p, &e2);
            FUZZ_CHECK(rc2 == rc);
            FUZZ_CHECK(strcmp(e2.msg, e.msg) == 0);
        }
    }
    return 0;
}

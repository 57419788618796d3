/* libFuzzer target: the CLI's value parsers (include/skytrain/parse.h) and
 * sky_map_axis_parse.  The first byte chooses the parser (byte % 6: double,
 * speed, count, list, range, map axis; for count and list the byte / 6
 * also sets the maximum), the rest is the text (cut at a NUL byte).
 * Invariants: every success gives finite values within the documented
 * limits (count 1..max; list 1..max items; range: step > 0, from <= to,
 * count >= 1, values from sky_range_value non-decreasing from FROM to
 * exactly TO; a list: 1..SKY_LIST_MAX finite values, strictly increasing;
 * axis: a known parameter, count 1..2^40, from/to finite and
 * sky_map_axis_value exact at both ends); every failure a non-empty message
 * and code SKY_EPARSE or SKY_ERANGE (SKY_EINVAL never, the text is there). */
#include "fuzz_common.h"
#include <math.h>

static void fuzz_parse_fail(int rc, const sky_error *e)
{
    fuzz_check_error(rc, e);
    FUZZ_CHECK(rc == SKY_EPARSE || rc == SKY_ERANGE);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0) return 0;
    unsigned sel = data[0] % 6, arg = data[0] / 6;
    char *s = fuzz_strndup(data + 1, size - 1);
    sky_error e;
    sky_error_clear(&e);
    int rc;
    switch (sel) {
    case 0: {
        double v = NAN;
        rc = sky_parse_double(s, &v, &e);
        if (rc == SKY_OK) FUZZ_CHECK(isfinite(v));
        else fuzz_parse_fail(rc, &e);
        break;
    }
    case 1: {
        double v = NAN;
        rc = sky_parse_speed(s, &v, &e);
        if (rc == SKY_OK) FUZZ_CHECK(isfinite(v));
        else fuzz_parse_fail(rc, &e);
        break;
    }
    case 2: {
        size_t max = arg == 0 ? SIZE_MAX : arg == 1 ? 1 : (size_t)arg * 1000, v = 0;
        rc = sky_parse_count(s, max, &v, &e);
        if (rc == SKY_OK) FUZZ_CHECK(v >= 1 && v <= max);
        else fuzz_parse_fail(rc, &e);
        break;
    }
    case 3: {
        size_t max = 1 + arg % 16, n = 0;
        double vals[17];
        vals[max] = 42.0;   /* a guard after the last slot */
        rc = sky_parse_list(s, vals, max, &n, &e);
        FUZZ_CHECK(vals[max] == 42.0);
        if (rc == SKY_OK) {
            FUZZ_CHECK(n >= 1 && n <= max);
            for (size_t k = 0; k < n; k++) FUZZ_CHECK(isfinite(vals[k]));
        } else {
            fuzz_parse_fail(rc, &e);
        }
        break;
    }
    case 4: {
        sky_range r;
        rc = sky_parse_range(s, &r, &e);
        if (rc == SKY_OK && r.kind == SKY_RANGE_LIST) {
            /* a value or a list: 1..SKY_LIST_MAX finite values, strictly
             * increasing, from and to the first and the last, no step */
            FUZZ_CHECK(r.count >= 1 && r.count <= SKY_LIST_MAX && r.step == 0);
            FUZZ_CHECK(r.from == r.list[0] && r.to == r.list[r.count - 1]);
            for (size_t k = 0; k < r.count; k++) {
                FUZZ_CHECK(isfinite(r.list[k]) && sky_range_value(&r, k) == r.list[k]);
                if (k) FUZZ_CHECK(r.list[k] > r.list[k - 1]);
            }
        } else if (rc == SKY_OK) {
            FUZZ_CHECK(r.kind == SKY_RANGE_STEP);
            FUZZ_CHECK(isfinite(r.from) && isfinite(r.to) && isfinite(r.step));
            FUZZ_CHECK(r.step > 0 && r.from <= r.to && r.count >= 1);
            FUZZ_CHECK(sky_range_value(&r, r.count - 1) == r.to);
            if (r.count <= 100000) {
                double prev = sky_range_value(&r, 0);
                FUZZ_CHECK(r.count == 1 ? prev == r.to : prev == r.from);
                for (size_t k = 1; k < r.count; k++) {
                    double v = sky_range_value(&r, k);
                    FUZZ_CHECK(isfinite(v) && v >= prev && v <= r.to);
                    prev = v;
                }
            }
        } else {
            fuzz_parse_fail(rc, &e);
        }
        break;
    }
    default: {
        sky_map_axis ax;
        rc = sky_map_axis_parse(s, &ax, &e);
        if (rc == SKY_OK) {
            FUZZ_CHECK(ax.param >= 0 && ax.param < SKY_PARAM_COUNT);
            FUZZ_CHECK(sky_param_name(ax.param) != NULL);
            FUZZ_CHECK(ax.count >= 1 && ax.count <= ((size_t)1 << 40));
            FUZZ_CHECK(isfinite(ax.from) && isfinite(ax.to));
            /* the ends exact, every value finite and between them (also when
             * TO - FROM overflows a double) */
            FUZZ_CHECK(sky_map_axis_value(&ax, 0) == ax.from);
            if (ax.count > 1) FUZZ_CHECK(sky_map_axis_value(&ax, ax.count - 1) == ax.to);
            double lo = fmin(ax.from, ax.to), hi = fmax(ax.from, ax.to);
            for (size_t i = 0; i < ax.count && i < 64; i++) {
                double v = sky_map_axis_value(&ax, i);
                FUZZ_CHECK(isfinite(v) && v >= lo && v <= hi);
            }
        } else {
            fuzz_parse_fail(rc, &e);
        }
        break;
    }
    }
    free(s);
    return 0;
}

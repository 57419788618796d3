/* libFuzzer target: tabulated PSD as CSV (sky_spectrum_load_csv and
 * sky_spectrum_load_table).  Each input is loaded with column 0 (the
 * default), 1 (the same column, explicitly) and 2, the quantity taken from
 * the input's length, under the automatic rule, and with column 0 under the
 * explicit log-log and bins rules.
 * Invariants: on success a name, band == domain, 0 < nmin < nmax finite,
 * G finite and > 0 (>= 0 for bins) at both ends and inside, NaN outside the
 * table (n = 0, below, above, negative), eval_rad consistent; column 0 and 1
 * agree; on failure a non-empty message, parse errors name "PATH:LINE:" with
 * a line of the input, and — under an explicit rule, which does not depend
 * on the rows after the error as the automatic choice does — the input cut
 * after that line fails alike. */
#include "fuzz_common.h"
#include <math.h>

static int fuzz_psd_load(const uint8_t *data, size_t size, size_t column, sky_quantity q, sky_table_rule rule,
                         sky_spectrum **s, sky_error *e)
{
    const char *path = fuzz_write(data, size);
    sky_error_clear(e);
    *s = (sky_spectrum *)(uintptr_t)1;
    if (rule == SKY_TABLE_AUTO) return sky_spectrum_load_csv(path, column, q, s, e);
    return sky_spectrum_load_table(path, column, q, rule, s, e);
}

static void fuzz_psd_check_ok(const sky_spectrum *s, sky_quantity q)
{
    FUZZ_CHECK(s != NULL);
    FUZZ_CHECK(sky_spectrum_name(s) && sky_spectrum_name(s)[0]);
    FUZZ_CHECK(sky_spectrum_source(s) != NULL);
    FUZZ_CHECK(sky_spectrum_quantity(s) == q);
    double lo, hi, blo, bhi;
    sky_spectrum_domain(s, &lo, &hi);
    sky_spectrum_band(s, &blo, &bhi);
    FUZZ_CHECK(isfinite(lo) && isfinite(hi) && lo > 0 && lo < hi);
    FUZZ_CHECK(blo == lo && bhi == hi);
    double mid = sqrt(lo) * sqrt(hi);
    const double in[] = {lo, hi, mid, lo + (hi - lo) * 0.25, nextafter(hi, 0)};
    for (size_t i = 0; i < sizeof in / sizeof in[0]; i++) {
        if (!(in[i] >= lo && in[i] <= hi)) continue;
        double g = sky_spectrum_eval(s, in[i]);
        FUZZ_CHECK(isfinite(g) && (g > 0 || (g == 0 && sky_spectrum_rule(s) == SKY_TABLE_BINS)));
    }
    const double out[] = {0.0, -1.0, nextafter(lo, 0), nextafter(hi, INFINITY), INFINITY, NAN};
    for (size_t i = 0; i < sizeof out / sizeof out[0]; i++) FUZZ_CHECK(isnan(sky_spectrum_eval(s, out[i])));
    FUZZ_CHECK(isnan(sky_spectrum_eval_rad(s, 0.0)));
    double gr = sky_spectrum_eval_rad(s, 6.283185307179586 * mid);
    FUZZ_CHECK(isnan(gr) || (isfinite(gr) && gr >= 0));
}

static int fuzz_psd_one(const uint8_t *data, size_t size, size_t column, sky_quantity q, sky_table_rule rule,
                        double *probe)
{
    sky_spectrum *s;
    sky_error e;
    int rc = fuzz_psd_load(data, size, column, q, rule, &s, &e);
    if (rc == SKY_OK) {
        fuzz_psd_check_ok(s, q);
        double lo, hi;
        sky_spectrum_domain(s, &lo, &hi);
        probe[0] = lo;
        probe[1] = hi;
        probe[2] = sky_spectrum_eval(s, sqrt(lo) * sqrt(hi));
        sky_spectrum_destroy(s);
        return rc;
    }
    FUZZ_CHECK(s == NULL);
    fuzz_check_error(rc, &e);
    if (rc == SKY_EPARSE || rc == SKY_EINVAL) {
        size_t line = fuzz_check_parse_error(&e, fuzz_file_g.path, data, size);
        size_t cut = fuzz_prefix(data, size, line);
        if (cut < size && rule != SKY_TABLE_AUTO) {
            sky_error e2;
            int rc2 = fuzz_psd_load(data, cut, column, q, rule, &s, &e2);
            FUZZ_CHECK(rc2 == rc && s == NULL);
            FUZZ_CHECK(strcmp(e2.msg, e.msg) == 0);
        }
    }
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sky_quantity q = (sky_quantity)(size % 4);
    double p0[3], p1[3], p2[3];
    int rc0 = fuzz_psd_one(data, size, 0, q, SKY_TABLE_AUTO, p0);
    int rc1 = fuzz_psd_one(data, size, 1, q, SKY_TABLE_AUTO, p1);
    FUZZ_CHECK(rc0 == rc1);
    if (rc0 == SKY_OK) FUZZ_CHECK(memcmp(p0, p1, sizeof p0) == 0);
    (void)fuzz_psd_one(data, size, 2, q, SKY_TABLE_AUTO, p2);
    (void)fuzz_psd_one(data, size, 0, q, SKY_TABLE_LOGLOG, p2);
    (void)fuzz_psd_one(data, size, 0, q, SKY_TABLE_BINS, p2);
    return 0;
}

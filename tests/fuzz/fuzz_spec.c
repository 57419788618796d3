/* libFuzzer target: spectrum files (.spec, spectra/README.md; sky_spectrum_load).
 * After a successful load the spectrum is evaluated at n = 0, the band
 * edges, inside the band and outside the domain.
 * Invariants: on success a valid name (letters, digits, - _ .), a source,
 * a known quantity, 0 < band_lo < band_hi finite and inside the domain;
 * G finite and >= 0 at the band edges and inside; analytic spectra: domain
 * (0, inf), G(0) not NaN and >= 0 (a limit, possibly +inf); tables: NaN
 * outside [n_first, n_last] and at 0; NaN for n < 0 and NaN.  On failure a
 * non-empty message; a parse error names "PATH:LINE:" with a line of the
 * input. */
#include "fuzz_common.h"
#include <ctype.h>
#include <math.h>

static void fuzz_spec_check_ok(const sky_spectrum *s)
{
    FUZZ_CHECK(s != NULL);
    const char *name = sky_spectrum_name(s);
    FUZZ_CHECK(name && name[0]);
    for (const char *c = name; *c; c++)
        FUZZ_CHECK(isalnum((unsigned char)*c) || *c == '-' || *c == '_' || *c == '.');
    FUZZ_CHECK(sky_spectrum_source(s) && sky_spectrum_source(s)[0]);
    FUZZ_CHECK((unsigned)sky_spectrum_quantity(s) <= SKY_Q_GAUGE);
    double lo, hi, dlo, dhi;
    sky_spectrum_band(s, &lo, &hi);
    sky_spectrum_domain(s, &dlo, &dhi);
    FUZZ_CHECK(isfinite(lo) && isfinite(hi) && lo > 0 && lo < hi);
    FUZZ_CHECK(dlo <= lo && hi <= dhi);
    int table = isfinite(dhi);
    if (table) FUZZ_CHECK(dlo > 0 && dlo < dhi);
    else FUZZ_CHECK(dlo == 0 && dhi == INFINITY);
    const double in[] = {lo, hi, sqrt(lo) * sqrt(hi), lo + 0.5 * (hi - lo)};
    for (size_t i = 0; i < sizeof in / sizeof in[0]; i++) {
        double g = sky_spectrum_eval(s, in[i]);
        FUZZ_CHECK(isfinite(g) && g >= 0);
        double gr = sky_spectrum_eval_rad(s, 6.283185307179586 * in[i]);
        FUZZ_CHECK(isnan(gr) || gr >= 0);
    }
    double g0 = sky_spectrum_eval(s, 0.0);
    if (table) {
        FUZZ_CHECK(isnan(g0));
        FUZZ_CHECK(isnan(sky_spectrum_eval(s, nextafter(dlo, 0))));
        FUZZ_CHECK(isnan(sky_spectrum_eval(s, nextafter(dhi, INFINITY))));
        double gd = sky_spectrum_eval(s, dhi);
        FUZZ_CHECK(isfinite(gd) && gd > 0);
        gd = sky_spectrum_eval(s, dlo);
        FUZZ_CHECK(isfinite(gd) && gd > 0);
    } else {
        FUZZ_CHECK(!isnan(g0) && g0 >= 0);
        double gbig = sky_spectrum_eval(s, 1e6);
        FUZZ_CHECK(!isnan(gbig) && gbig >= 0);
    }
    FUZZ_CHECK(isnan(sky_spectrum_eval(s, -1.0)));
    FUZZ_CHECK(isnan(sky_spectrum_eval(s, NAN)));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write(data, size);
    sky_spectrum *s = (sky_spectrum *)(uintptr_t)1;
    sky_error e;
    sky_error_clear(&e);
    int rc = sky_spectrum_load(path, &s, &e);
    if (rc == SKY_OK) {
        fuzz_spec_check_ok(s);
        sky_spectrum_destroy(s);
        return 0;
    }
    FUZZ_CHECK(s == NULL);
    fuzz_check_error(rc, &e);
    if (rc == SKY_EPARSE) (void)fuzz_check_parse_error(&e, path, data, size);
    return 0;
}

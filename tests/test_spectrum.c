/* Track-irregularity spectra: published pinned values, every shipped spectrum
 * against the Python oracle (tests/oracle/gen_spectra.py →
 * tests/data/spectra_values.txt), conversions, limits, tables, CSV, the
 * spectrum-file parser's errors, find and list. */
#include "testutil.h"
#include "skytrain/spectrum.h"
#include <sys/stat.h>

#define TWO_PI 6.283185307179586476925286766559

/* ------------------------------------------------------------- helpers */
static sky_spectrum *load_shipped(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/spectra/%s.spec", tu_top(), name);
    sky_spectrum *s = NULL;
    sky_error e;
    if (sky_spectrum_load(path, &s, &e) != SKY_OK) fail_msg("loading %s: %s", path, e.msg);
    return s;
}

static sky_spectrum *load_text(const char *text)
{
    char *path = tu_write_temp(text, ".spec");
    sky_spectrum *s = NULL;
    sky_error e;
    int rc = sky_spectrum_load(path, &s, &e);
    unlink(path);
    free(path);
    if (rc != SKY_OK) fail_msg("spectrum text rejected: %s", e.msg);
    return s;
}

/* The text must be rejected with `code` and a message "PATH:LINE: …what…". */
static void expect_reject(const char *text, int code, size_t line, const char *what)
{
    char *path = tu_write_temp(text, ".spec");
    sky_spectrum *s = NULL;
    sky_error e;
    int rc = sky_spectrum_load(path, &s, &e);
    char prefix[512];
    snprintf(prefix, sizeof prefix, "%s:%zu: ", path, line);
    unlink(path);
    if (rc != code) fail_msg("expected code %d, got %d (%s) for:\n%s", code, rc, e.msg, text);
    assert_null(s);
    if (strncmp(e.msg, prefix, strlen(prefix)) != 0)
        fail_msg("message '%s' does not start with '%s'", e.msg, prefix);
    if (!strstr(e.msg, what)) fail_msg("message '%s' does not mention '%s'", e.msg, what);
    free(path);
}

static void expect_reject_csv(const char *text, size_t column, int code, size_t line, const char *what)
{
    char *path = tu_write_temp(text, ".csv");
    sky_spectrum *s = NULL;
    sky_error e;
    int rc = sky_spectrum_load_csv(path, column, SKY_Q_VERTICAL, &s, &e);
    char prefix[512];
    snprintf(prefix, sizeof prefix, "%s:%zu: ", path, line);
    unlink(path);
    if (rc != code) fail_msg("expected code %d, got %d (%s) for:\n%s", code, rc, e.msg, text);
    assert_null(s);
    if (strncmp(e.msg, prefix, strlen(prefix)) != 0)
        fail_msg("message '%s' does not start with '%s'", e.msg, prefix);
    if (!strstr(e.msg, what)) fail_msg("message '%s' does not mention '%s'", e.msg, what);
    free(path);
}

/* base with its line `line` (1-based) replaced by `repl` (which may hold
 * several lines); line 0 appends repl.  Returns a malloc'd text. */
static char *mutate(const char *base, size_t line, const char *repl)
{
    size_t cap = strlen(base) + strlen(repl) + 2;
    char *out = malloc(cap);
    out[0] = '\0';
    const char *p = base;
    size_t k = 1;
    while (*p) {
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) + 1 : strlen(p);
        if (k == line) { strcat(out, repl); strcat(out, "\n"); }
        else strncat(out, p, len);
        p += len;
        k++;
    }
    if (line == 0) { strcat(out, repl); strcat(out, "\n"); }
    return out;
}

/* All shipped spectra names (as listed from spectra/). */
static char **shipped(size_t *count)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/spectra", tu_top());
    char **names;
    sky_error e;
    if (sky_spectrum_list(dir, &names, count, &e) != SKY_OK) fail_msg("%s", e.msg);
    return names;
}

static void free_names(char **names, size_t n)
{
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
}

/* --------------------------------------------------- published values */
/* GENSYS's ORE B176 "high" table prints 5 significant digits: the tolerance
 * is half a unit of the 5th digit (the oracle asserts the same). */
static double half_unit5(double v) { return 0.5 * pow(10.0, floor(log10(v)) - 4); }

static void published_pinned(void **state)
{
    (void)state;
    struct { const char *name; double n, G; } pin[] = {
        {"ore-high-vertical", 0.02, 4.0897e-4}, {"ore-high-vertical", 0.1, 1.0863e-5},
        {"ore-high-alignment", 0.02, 2.3194e-4}, {"ore-high-alignment", 0.1, 6.1608e-6},
    };
    for (size_t i = 0; i < sizeof pin / sizeof pin[0]; i++) {
        sky_spectrum *s = load_shipped(pin[i].name);
        /* per cycle/m: G(n) */
        assert_close(sky_spectrum_eval(s, pin[i].n), pin[i].G, 0, half_unit5(pin[i].G));
        /* per rad/m: S(Ω) = G/2π at Ω = 2πn, the same digits scaled by 1/2π */
        double Om = TWO_PI * pin[i].n;
        assert_close(sky_spectrum_eval_rad(s, Om), pin[i].G / TWO_PI, 4 * EPS,
                     half_unit5(pin[i].G) / TWO_PI);
        sky_spectrum_destroy(s);
    }
}

/* ------------------------------------------------------- the oracle */
/* 1e-12 relative: the oracle and the library evaluate the same closed forms
 * in a few (≤ 15) floating operations each, with different but equivalent
 * arrangements (e.g. Ω²/(Ω²+Ωs²) as 1/(1+Ωs²/Ω²)), and tables interpolate
 * with exp/log vs pow; the differences are O(10 ε) ≈ 2e-15, so 1e-12 leaves
 * a wide margin while catching any wrong constant (≥ 1e-4 relative). */
#define ORACLE_RTOL 1e-12

static void shipped_vs_oracle(void **state)
{
    (void)state;
    tu_table t = tu_load("spectra_values.txt");
    size_t nn;
    char **names = shipped(&nn);
    size_t *seen = calloc(nn, sizeof *seen);
    sky_spectrum *s = NULL;
    char current[128] = "";
    for (size_t i = 0; i < t.nlines; i++) {
        char name[128];
        double n, G;
        if (sscanf(t.line[i], "%127s %lf %lf", name, &n, &G) != 3) fail_msg("bad line %s", t.line[i]);
        if (strcmp(name, current) != 0) {
            sky_spectrum_destroy(s);
            s = load_shipped(name);
            snprintf(current, sizeof current, "%s", name);
        }
        double got = sky_spectrum_eval(s, n);
        if (!(fabs(got - G) <= ORACLE_RTOL * fabs(G)))
            fail_msg("%s at n = %.17g: %.17g, oracle %.17g", name, n, got, G);
        for (size_t k = 0; k < nn; k++)
            if (strcmp(names[k], name) == 0) seen[k]++;
    }
    sky_spectrum_destroy(s);
    /* every shipped file is covered by the oracle (and each with ~10 points) */
    for (size_t k = 0; k < nn; k++)
        if (seen[k] < 10) fail_msg("shipped spectrum %s has %zu oracle points", names[k], seen[k]);
    free(seen);
    free_names(names, nn);
    tu_table_free(&t);
}

/* ----------------------------------------------- shipped set and metadata */
static void shipped_metadata(void **state)
{
    (void)state;
    static const struct { const char *name; sky_quantity q; double lambda_lo, lambda_hi; } want[] = {
        {"ore-low-vertical", SKY_Q_VERTICAL, 0.5, 80}, {"ore-low-alignment", SKY_Q_ALIGNMENT, 0.5, 80},
        {"ore-low-crosslevel", SKY_Q_CROSSLEVEL, 0.5, 80}, {"ore-low-gauge", SKY_Q_GAUGE, 0.5, 80},
        {"ore-high-vertical", SKY_Q_VERTICAL, 0.5, 80}, {"ore-high-alignment", SKY_Q_ALIGNMENT, 0.5, 80},
        {"ore-high-crosslevel", SKY_Q_CROSSLEVEL, 0.5, 80}, {"ore-high-gauge", SKY_Q_GAUGE, 0.5, 80},
        {"fra-1-vertical", SKY_Q_VERTICAL, 1.524, 304.8}, {"fra-2-vertical", SKY_Q_VERTICAL, 1.524, 304.8},
        {"fra-3-vertical", SKY_Q_VERTICAL, 1.524, 304.8}, {"fra-4-vertical", SKY_Q_VERTICAL, 1.524, 304.8},
        {"fra-5-vertical", SKY_Q_VERTICAL, 1.524, 304.8}, {"fra-6-vertical", SKY_Q_VERTICAL, 1.524, 304.8},
        {"iso8608-a", SKY_Q_VERTICAL, 0.25, 100}, {"iso8608-b", SKY_Q_VERTICAL, 0.25, 100},
        {"iso8608-c", SKY_Q_VERTICAL, 0.25, 100}, {"iso8608-d", SKY_Q_VERTICAL, 0.25, 100},
        {"iso8608-e", SKY_Q_VERTICAL, 0.25, 100}, {"iso8608-f", SKY_Q_VERTICAL, 0.25, 100},
        {"iso8608-g", SKY_Q_VERTICAL, 0.25, 100}, {"iso8608-h", SKY_Q_VERTICAL, 0.25, 100},
        {"sncf-good", SKY_Q_VERTICAL, 2, 40}, {"sncf-poor", SKY_Q_VERTICAL, 2, 40},
        {"example-table", SKY_Q_VERTICAL, 0.5, 80},
    };
    size_t nn;
    char **names = shipped(&nn);
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        int found = 0;
        for (size_t k = 0; k < nn; k++) found |= strcmp(names[k], want[i].name) == 0;
        if (!found) fail_msg("%s not shipped", want[i].name);
        sky_spectrum *s = load_shipped(want[i].name);
        assert_string_equal(sky_spectrum_name(s), want[i].name);
        assert_int_equal(sky_spectrum_quantity(s), want[i].q);
        const char *src = sky_spectrum_source(s);
        assert_non_null(src);
        assert_true(strlen(src) > 10);
        double lo, hi;
        sky_spectrum_band(s, &lo, &hi);
        assert_close(lo, 1.0 / want[i].lambda_hi, EPS, 0);
        assert_close(hi, 1.0 / want[i].lambda_lo, EPS, 0);
        sky_spectrum_destroy(s);
    }
    /* every shipped file loads and its name key matches its file name */
    for (size_t k = 0; k < nn; k++) {
        sky_spectrum *s = load_shipped(names[k]);
        assert_string_equal(sky_spectrum_name(s), names[k]);
        sky_spectrum_destroy(s);
    }
    free_names(names, nn);
}

/* ------------------------------------------- conventions and limits */
static void rad_conversion_all(void **state)
{
    (void)state;
    size_t nn;
    char **names = shipped(&nn);
    for (size_t k = 0; k < nn; k++) {
        sky_spectrum *s = load_shipped(names[k]);
        double lo, hi;
        sky_spectrum_band(s, &lo, &hi);
        for (int j = 0; j <= 8; j++) {
            double n = lo * pow(hi / lo, j / 8.0);
            /* S(Ω) = G(Ω/2π)/2π: Ω/2π recovers n to an ulp, so a few ε */
            double G = sky_spectrum_eval(s, n), S = sky_spectrum_eval_rad(s, TWO_PI * n);
            assert_true(isfinite(G) && G > 0);
            assert_close(S * TWO_PI, G, 16 * EPS, 0);
        }
        assert_true(isnan(sky_spectrum_eval(s, -1e-3)));
        assert_true(isnan(sky_spectrum_eval(s, NAN)));
        assert_true(isnan(sky_spectrum_eval_rad(s, -1.0)));
        sky_spectrum_destroy(s);
    }
    free_names(names, nn);
}

static void limits_analytic(void **state)
{
    (void)state;
    /* n = 0: the formula's limit */
    sky_spectrum *s = load_shipped("ore-high-vertical");
    assert_close(sky_spectrum_eval(s, 0.0), TWO_PI * 1.080e-6 / (0.0206 * 0.0206), 4 * EPS, 0);
    sky_spectrum_destroy(s);
    s = load_shipped("ore-low-alignment");
    assert_close(sky_spectrum_eval(s, 0.0), TWO_PI * 2.119e-7 / (0.0206 * 0.0206), 4 * EPS, 0);
    sky_spectrum_destroy(s);
    const char *zero_at_0[] = {"ore-high-crosslevel", "ore-low-crosslevel", "ore-high-gauge", "ore-low-gauge"};
    for (size_t i = 0; i < 4; i++) {
        s = load_shipped(zero_at_0[i]);
        assert_true(sky_spectrum_eval(s, 0.0) == 0.0);
        sky_spectrum_destroy(s);
    }
    const char *inf_at_0[] = {"fra-1-vertical", "fra-6-vertical", "iso8608-a", "iso8608-h"};
    for (size_t i = 0; i < 4; i++) {
        s = load_shipped(inf_at_0[i]);
        double g = sky_spectrum_eval(s, 0.0);
        assert_true(isinf(g) && g > 0);
        assert_true(isinf(sky_spectrum_eval_rad(s, 0.0)));
        sky_spectrum_destroy(s);
    }
    s = load_shipped("sncf-good");
    assert_true(sky_spectrum_eval(s, 0.0) == 0.509 * 308e-6);
    sky_spectrum_destroy(s);

    /* never NaN on [0, ∞] for the analytic forms, including the extremes */
    size_t nn;
    char **names = shipped(&nn);
    const double ns[] = {0.0, 4.9e-324, 1e-300, 1e-160, 1e-20, 1e-3, 1.0, 1e3, 1e20, 1e160, 1e300,
                         1.7e308, INFINITY};
    for (size_t k = 0; k < nn; k++) {
        s = load_shipped(names[k]);
        double lo, hi;
        sky_spectrum_domain(s, &lo, &hi);
        if (isinf(hi)) {
            assert_true(lo == 0.0);
            for (size_t j = 0; j < sizeof ns / sizeof ns[0]; j++) {
                double g = sky_spectrum_eval(s, ns[j]);
                if (isnan(g) || g < 0) fail_msg("%s at n = %g gives %g", names[k], ns[j], g);
            }
            assert_true(sky_spectrum_eval(s, INFINITY) == 0.0);
        }
        sky_spectrum_destroy(s);
    }
    free_names(names, nn);
}

/* ISO 8608: class values are the geometric centres of the class ranges. */
static void iso_classes(void **state)
{
    (void)state;
    const char cls[] = "abcdefgh";
    for (int k = 0; k < 8; k++) {
        char name[32];
        snprintf(name, sizeof name, "iso8608-%c", cls[k]);
        sky_spectrum *s = load_shipped(name);
        double centre = 16e-6 * pow(4.0, k);              /* 16, 64, …, 262144 × 1e-6 m³ */
        double lower = 32e-6 * pow(4.0, k - 1), upper = 32e-6 * pow(4.0, k);
        double g0 = sky_spectrum_eval(s, 0.1);
        assert_close(g0, centre, EPS, 0);                 /* (n/n0)^-w = 1 exactly */
        if (k > 0) assert_true(g0 > lower);               /* A has no lower bound */
        if (k < 7) assert_true(g0 < upper);               /* H has no upper bound */
        if (k > 0 && k < 7) assert_close(sqrt(lower * upper), g0, 4 * EPS, 0);
        if (k == 0) assert_close(g0, upper / 2, 4 * EPS, 0);    /* progression ×4 extended */
        if (k == 7) assert_close(g0, lower * 2, 4 * EPS, 0);
        /* w = 2: a factor 2 in n is a factor 4 in G */
        assert_close(sky_spectrum_eval(s, 0.2), g0 / 4, 4 * EPS, 0);
        assert_close(sky_spectrum_eval(s, 0.05), g0 * 4, 4 * EPS, 0);
        double lo, hi;
        sky_spectrum_band(s, &lo, &hi);
        assert_close(lo, 0.01, EPS, 0);
        assert_close(hi, 4.0, EPS, 0);
        sky_spectrum_destroy(s);
    }
}

/* Cross-level: the published angle spectrum times 4 b_r² (Δz = 2 b_r angle). */
static double ore_angle(double Av, double br, double W)
{
    const double Wc = 0.8246, Wr = 0.0206, Ws = 0.438;
    return (Av / (br * br)) * Wc * Wc * W * W / ((W * W + Wr * Wr) * (W * W + Wc * Wc) * (W * W + Ws * Ws));
}

static void crosslevel_factor(void **state)
{
    (void)state;
    sky_spectrum *s = load_shipped("ore-high-crosslevel");
    const double br = 0.75;
    for (double n = 0.005; n < 5; n *= 1.7) {
        double G_angle = TWO_PI * ore_angle(1.080e-6, br, TWO_PI * n);   /* rad²/(cycle/m) */
        double G = sky_spectrum_eval(s, n);                                /* m²/(cycle/m)   */
        assert_close(G / G_angle, 4 * br * br, 16 * EPS, 0);
    }
    sky_spectrum_destroy(s);
    /* With A_v as the height-difference constant, b_r cancels: the same file
     * with b_r = 0.5 m gives the same Δz spectrum (its angle spectrum differs). */
    char path[1024];
    snprintf(path, sizeof path, "%s/spectra/ore-high-crosslevel.spec", tu_top());
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char text[8192];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    char *p = strstr(text, "b_r      = 0.75 m");
    assert_non_null(p);
    memcpy(p, "b_r      = 0.50 m", 17);
    sky_spectrum *s2 = load_text(text);
    s = load_shipped("ore-high-crosslevel");
    for (double n = 0.005; n < 5; n *= 1.7) {
        assert_close(sky_spectrum_eval(s2, n), sky_spectrum_eval(s, n), 8 * EPS, 0);
        assert_close(sky_spectrum_eval(s2, n),
                     4 * 0.25 * TWO_PI * ore_angle(1.080e-6, 0.5, TWO_PI * n), 16 * EPS, 0);
    }
    sky_spectrum_destroy(s);
    sky_spectrum_destroy(s2);
}

/* FRA in cm²/(rad/m): G = 2π · 1e-4 · S(2πn). */
static void fra_units(void **state)
{
    (void)state;
    sky_spectrum *s = load_shipped("fra-4-vertical");
    for (double n = 0.004; n < 0.7; n *= 2.3) {
        double W = TWO_PI * n, Wc = 0.8245;
        double S_cm2 = 0.25 * 0.5376 * Wc * Wc / (W * W * (W * W + Wc * Wc));
        assert_close(sky_spectrum_eval(s, n), TWO_PI * 1e-4 * S_cm2, 16 * EPS, 0);
        assert_close(sky_spectrum_eval_rad(s, W), 1e-4 * S_cm2, 16 * EPS, 0);
    }
    sky_spectrum_destroy(s);
}

/* --------------------------------------------------------------- tables */
static const char table_head[] =
    "# a power law G = 3e-7 n^-2.5 tabulated per cycle/m\n"
    "name = pl\n"
    "quantity = alignment\n"
    "formula = table   # tabulated\n"
    "variable = cycle/m\n"
    "sided = one\n"
    "unit = m\n"
    "source = test power law\n"
    "table:\n";

static double powerlaw(double n) { return 3e-7 * pow(n, -2.5); }

static void table_spec(void **state)
{
    (void)state;
    const double nodes[] = {0.01, 0.03, 0.1, 0.5, 2.0};
    char text[4096];
    size_t k = (size_t)snprintf(text, sizeof text, "%s", table_head);
    for (size_t i = 0; i < 5; i++)
        k += (size_t)snprintf(text + k, sizeof text - k, "%.17g, %.17g\n", nodes[i], powerlaw(nodes[i]));
    sky_spectrum *s = load_text(text);
    assert_int_equal(sky_spectrum_quantity(s), SKY_Q_ALIGNMENT);
    double lo, hi;
    sky_spectrum_domain(s, &lo, &hi);
    assert_true(lo == 0.01 && hi == 2.0);
    sky_spectrum_band(s, &lo, &hi);               /* no band: the table's range */
    assert_true(lo == 0.01 && hi == 2.0);
    for (size_t i = 0; i < 5; i++)                /* exact at the nodes */
        assert_true(sky_spectrum_eval(s, nodes[i]) == powerlaw(nodes[i]));
    /* between nodes log-log interpolation reproduces a power law: the slope
     * and pow() cost O(10 ε) relative, far inside 1e-12 */
    for (double n = 0.0101; n < 2.0; n *= 1.137)
        assert_close(sky_spectrum_eval(s, n), powerlaw(n), 1e-12, 0);
    /* no extrapolation */
    assert_true(isnan(sky_spectrum_eval(s, 0.0099999)));
    assert_true(isnan(sky_spectrum_eval(s, 2.0000001)));
    assert_true(isnan(sky_spectrum_eval(s, 0.0)));
    assert_true(isnan(sky_spectrum_eval(s, INFINITY)));
    assert_true(isnan(sky_spectrum_eval_rad(s, TWO_PI * 3.0)));
    sky_spectrum_destroy(s);
}

/* Table per rad/m in cm², two-sided: G(Ω/2π) = 2 · 2π · 1e-4 · S. */
static void table_units(void **state)
{
    (void)state;
    const char *text =
        "name = u\nquantity = vertical\nformula = table\nvariable = rad/m\nsided = two\nunit = cm\n"
        "band = 1:100\nsource = test\ntable:\n"
        "0.05 2.0\n0.5 0.02\n7.0 1e-5\n";
    sky_spectrum *s = load_text(text);
    const double W[] = {0.05, 0.5, 7.0}, S[] = {2.0, 0.02, 1e-5};
    for (int i = 0; i < 3; i++) {
        assert_close(sky_spectrum_eval(s, W[i] / TWO_PI), 2 * TWO_PI * 1e-4 * S[i], 4 * EPS, 0);
        assert_close(sky_spectrum_eval_rad(s, W[i]), 2 * 1e-4 * S[i], 4 * EPS, 0);
    }
    double lo, hi;
    sky_spectrum_band(s, &lo, &hi);
    assert_close(lo, 0.01, EPS, 0);
    assert_close(hi, 1.0, EPS, 0);
    sky_spectrum_domain(s, &lo, &hi);
    assert_close(lo, 0.05 / TWO_PI, EPS, 0);
    assert_close(hi, 7.0 / TWO_PI, EPS, 0);
    sky_spectrum_destroy(s);
}

/* The shipped example table equals ore-high-vertical at its rows. */
static void example_table(void **state)
{
    (void)state;
    sky_spectrum *t = load_shipped("example-table");
    sky_spectrum *o = load_shipped("ore-high-vertical");
    const double W[] = {0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0};
    for (int i = 0; i < 9; i++)   /* rows printed to 17 digits; Ω/2π·2π costs an ulp or two */
        assert_close(sky_spectrum_eval(t, W[i] / TWO_PI), sky_spectrum_eval(o, W[i] / TWO_PI), 8 * EPS, 0);
    assert_true(isnan(sky_spectrum_eval(t, 0.049 / TWO_PI)));
    assert_true(isnan(sky_spectrum_eval(t, 15.1 / TWO_PI)));
    sky_spectrum_destroy(t);
    sky_spectrum_destroy(o);
}

/* Long rows (no fixed line buffer), many rows, CRLF line ends, comments. */
static void table_long_rows(void **state)
{
    (void)state;
    size_t rows = 5000, cap = 200000 + rows * 64;
    char *text = malloc(cap);
    size_t k = (size_t)snprintf(text, cap, "%s", table_head);
    for (size_t i = 0; i < rows; i++) {
        double n = 0.01 * pow(1.001, (double)i);
        if (i == 7) {   /* one row padded to ~100 kB */
            k += (size_t)snprintf(text + k, cap - k, "%.17g", n);
            memset(text + k, ' ', 100000);
            k += 100000;
            k += (size_t)snprintf(text + k, cap - k, "%.17g   # padded\r\n", powerlaw(n));
        } else {
            k += (size_t)snprintf(text + k, cap - k, "%.17g %.17g\r\n", n, powerlaw(n));
        }
    }
    sky_spectrum *s = load_text(text);
    free(text);
    double lo, hi;
    sky_spectrum_domain(s, &lo, &hi);
    assert_true(lo == 0.01);
    assert_close(hi, 0.01 * pow(1.001, 4999.0), EPS, 0);
    assert_close(sky_spectrum_eval(s, 0.0123456), powerlaw(0.0123456), 1e-12, 0);
    assert_true(sky_spectrum_eval(s, 0.01 * pow(1.001, 7.0)) == powerlaw(0.01 * pow(1.001, 7.0)));
    sky_spectrum_destroy(s);
}

/* ------------------------------------------------------------------- CSV */
static sky_spectrum *load_csv_text(const char *text, size_t column, char **path_out)
{
    char *path = tu_write_temp(text, ".csv");
    sky_spectrum *s = NULL;
    sky_error e;
    int rc = sky_spectrum_load_csv(path, column, SKY_Q_CROSSLEVEL, &s, &e);
    if (rc != SKY_OK) fail_msg("CSV rejected: %s", e.msg);
    if (path_out) *path_out = path;
    else { unlink(path); free(path); }
    return s;
}

static void csv_tables(void **state)
{
    (void)state;
    /* per cycle/m, one PSD column, comments and blank lines */
    char text[4096];
    const double nodes[] = {0.02, 0.05, 0.3, 1.5};
    size_t k = (size_t)snprintf(text, sizeof text, "# measured\n\nn_cpm, G_m2_per_cpm\n");
    for (int i = 0; i < 4; i++)
        k += (size_t)snprintf(text + k, sizeof text - k, "%.17g,%.17g\n", nodes[i], powerlaw(nodes[i]));
    char *path;
    sky_spectrum *s = load_csv_text(text, 0, &path);
    assert_int_equal(sky_spectrum_quantity(s), SKY_Q_CROSSLEVEL);
    const char *base = strrchr(path, '/') + 1;
    size_t bl = strlen(base) - 4;                       /* without ".csv" */
    assert_int_equal(strlen(sky_spectrum_name(s)), bl);
    assert_memory_equal(sky_spectrum_name(s), base, bl);
    assert_non_null(strstr(sky_spectrum_source(s), path));
    for (int i = 0; i < 4; i++) assert_true(sky_spectrum_eval(s, nodes[i]) == powerlaw(nodes[i]));
    for (double n = 0.021; n < 1.5; n *= 1.3) assert_close(sky_spectrum_eval(s, n), powerlaw(n), 1e-12, 0);
    assert_true(isnan(sky_spectrum_eval(s, 0.019)));
    assert_true(isnan(sky_spectrum_eval(s, 1.6)));
    double lo, hi;
    sky_spectrum_band(s, &lo, &hi);
    assert_true(lo == 0.02 && hi == 1.5);
    sky_spectrum_destroy(s);
    unlink(path);
    free(path);

    /* per rad/m in mm², several columns: column 2 selected, 0 means the first */
    const char *multi =
        "n_radpm,S_a_m2_per_radpm,S_b_mm2_per_radpm,extra\n"
        "0.1, 1e-4, 100, x\n"
        "1.0, 1e-6, 1, y\n"
        "10, 1e-8, 0.01, z\n";
    s = load_csv_text(multi, 2, &path);
    assert_close(sky_spectrum_eval(s, 1.0 / TWO_PI), TWO_PI * 1e-6 * 1.0, 4 * EPS, 0);
    assert_close(sky_spectrum_eval_rad(s, 0.1), 1e-6 * 100, 4 * EPS, 0);
    assert_non_null(strstr(sky_spectrum_name(s), ":S_b_mm2_per_radpm"));
    sky_spectrum_destroy(s);
    unlink(path);
    free(path);
    s = load_csv_text(multi, 0, NULL);
    assert_close(sky_spectrum_eval_rad(s, 1.0), 1e-6, 4 * EPS, 0);
    assert_close(sky_spectrum_eval(s, 10 / TWO_PI), TWO_PI * 1e-8, 4 * EPS, 0);
    sky_spectrum_destroy(s);
}

/* The PSD column's unit: mm or cm as a unit token scales (×1e-6, ×1e-4),
 * the same letters inside a word do not ("summer", "dummy"). */
static void csv_unit_tokens(void **state)
{
    (void)state;
    static const struct { const char *name; double scale; } cols[] = {
        {"psd", 1.0}, {"psd_mm2", 1e-6}, {"G [mm^2/(cycle/m)]", 1e-6}, {"psd_cm2", 1e-4},
        {"psd_summer", 1.0}, {"dummy", 1.0}, {"mm", 1e-6},
    };
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++) {
        char text[256];
        snprintf(text, sizeof text, "n_cpm,%s\n0.01,1e-5\n0.1,1e-6\n1,1e-7\n", cols[i].name);
        char *path = tu_write_temp(text, ".csv");
        sky_spectrum *s;
        sky_error e;
        if (sky_spectrum_load_csv(path, 0, SKY_Q_CROSSLEVEL, &s, &e)) fail_msg("%s: %s", cols[i].name, e.msg);
        /* at a table row the value is the row's, exactly scaled */
        assert_close(sky_spectrum_eval(s, 0.1), 1e-6 * cols[i].scale, 4 * EPS, 0);
        sky_spectrum_destroy(s);
        unlink(path);
        free(path);
    }
}

static void csv_errors(void **state)
{
    (void)state;
    const int P = SKY_EPARSE;
    expect_reject_csv("freq,G\n0.1,1\n0.2,2\n", 0, P, 1, "n_cpm");
    expect_reject_csv("# c\nn_cpm\n0.1\n", 0, P, 2, "no PSD column");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.1,1e-5\n", 0, P, 3, "not strictly increasing");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.05,1e-5\n", 0, P, 3, "not strictly increasing");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.2,-1e-5\n", 0, P, 3, "PSD must be >= 0");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.2,0\n", 0, P, 3, "PSD must be > 0");
    expect_reject_csv("n_cpm,G\n-0.1,1e-4\n0.2,1e-5\n", 0, P, 2, "n must be > 0");
    /* a leading n = 0 row (the DC bin of `skytrain psd`) is skipped, not an error */
    {
        char *dc = tu_write_temp("n_cpm,G\n0,5\n0.1,1e-4\n0.2,1e-5\n", ".csv");
        sky_spectrum *t = NULL;
        assert_int_equal(sky_spectrum_load_csv(dc, 0, SKY_Q_VERTICAL, &t, NULL), SKY_OK);
        double lo, hi;
        sky_spectrum_domain(t, &lo, &hi);
        assert_true(lo == 0.1 && hi == 0.2);
        sky_spectrum_destroy(t);
        unlink(dc);
        free(dc);
    }
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n\n# gap\n0.2,abc\n", 0, P, 5, "column G: 'abc' is not a number");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.2,nan\n", 0, P, 3, "column G: 'nan' is not finite");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.2,\n", 0, P, 3, "column G: '' is not a number");
    expect_reject_csv("n_cpm,G,H\n0.1,1e-4,1\n0.2\n", 2, P, 3, "field");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n", 0, P, 2, "at least 2 rows");
    expect_reject_csv("# only a comment\n", 0, P, 1, "no header");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.2,1e-5\n", 2, SKY_EINVAL, 1, "column 2");
    expect_reject_csv("n_cpm,G\n0.1,1e-4\n0.2,1e-5\n", 3, SKY_EINVAL, 1, "1 PSD column");
    sky_spectrum *s = NULL;
    sky_error e;
    assert_int_equal(sky_spectrum_load_csv("/nonexistent/x.csv", 0, SKY_Q_VERTICAL, &s, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "/nonexistent/x.csv"));
    assert_int_equal(sky_spectrum_load_csv("x.csv", 0, (sky_quantity)9, &s, &e), SKY_EINVAL);
}

/* ------------------------------------------------ malformed spectrum files */
static const char base_ore[] =
    "name = t\n"                       /* 1 */
    "quantity = vertical\n"            /* 2 */
    "formula = ore-vertical\n"         /* 3 */
    "variable = rad/m\n"               /* 4 */
    "sided = one\n"                    /* 5 */
    "unit = m\n"                       /* 6 */
    "A_v = 1.080e-6 m^2 rad/m\n"       /* 7 */
    "Omega_c = 0.8246 rad/m\n"         /* 8 */
    "Omega_r = 0.0206 rad/m\n"         /* 9 */
    "band = 0.5:80\n"                  /* 10 */
    "source = test\n";                 /* 11 */

static const char base_table[] =
    "name = t\n"                       /* 1 */
    "quantity = vertical\n"            /* 2 */
    "formula = table\n"                /* 3 */
    "variable = cycle/m\n"             /* 4 */
    "sided = one\n"                    /* 5 */
    "unit = m\n"                       /* 6 */
    "source = test\n"                  /* 7 */
    "table:\n"                         /* 8 */
    "0.01 1e-3\n"                      /* 9 */
    "0.1 1e-5\n"                       /* 10 */
    "1 1e-7\n";                        /* 11 */

static void malformed_files(void **state)
{
    (void)state;
    /* the bases themselves are fine, also with Unicode units and a product */
    sky_spectrum_destroy(load_text(base_ore));
    sky_spectrum_destroy(load_text(base_table));
    char *ok = mutate(base_ore, 7, "A_v = 1.2 * 0.9e-6 m² · rad/m   # product and Unicode");
    sky_spectrum *s = load_text(ok);
    free(ok);
    sky_spectrum *ref = load_text(base_ore);
    assert_close(sky_spectrum_eval(s, 0.1), sky_spectrum_eval(ref, 0.1), 4 * EPS, 0);
    sky_spectrum_destroy(s);
    sky_spectrum_destroy(ref);

    struct { const char *base; size_t line; const char *repl; size_t eline; const char *what; } c[] = {
        {base_ore, 9, "Omega_x = 0.0206 rad/m", 9, "unknown key 'Omega_x'"},
        {base_ore, 0, "colour = red", 12, "unknown key 'colour'"},
        {base_ore, 3, "formula = ore-wiggly", 3, "unknown formula 'ore-wiggly'"},
        {base_ore, 9, "# Omega_r left out", 3, "needs constant Omega_r"},
        {base_ore, 7, "A_v = 1.08x-6 m^2 rad/m", 7, "not a number"},
        {base_ore, 7, "A_v = nan m^2 rad/m", 7, "is not finite"},
        {base_ore, 7, "A_v = 0x1p-20 m^2 rad/m", 7, "not a number"},
        {base_ore, 7, "A_v = 1.080e-6 * m^2 rad/m", 7, "not a number"},
        {base_ore, 10, "band = 80:0.5", 10, "inverted band"},
        {base_ore, 10, "band = 0.5:0.5", 10, "inverted band"},
        {base_ore, 10, "band = 0:80", 10, "> 0"},
        {base_ore, 10, "band = 0.5-80", 10, "LO:HI"},
        {base_ore, 7, "A_v = 1.080e-6 cm^2 rad/m", 7, "expected m^2 rad/m"},
        {base_ore, 7, "A_v = 1.080e-6", 7, "unit"},
        {base_ore, 8, "Omega_c = 0.8246 cycle/m", 8, "expected rad/m"},
        {base_ore, 8, "Omega_c = -0.8246 rad/m", 8, "must be > 0"},
        {base_ore, 8, "Omega_c = 0 rad/m", 8, "must be > 0"},
        {base_ore, 0, "name = u", 12, "duplicate key 'name' (first at line 1)"},
        {base_ore, 11, "# no source", 11, "missing key 'source'"},
        {base_ore, 10, "", 11, "missing key 'band'"},
        {base_ore, 3, "", 11, "missing key 'formula'"},
        {base_ore, 2, "quantity = pitch", 2, "unknown quantity 'pitch'"},
        {base_ore, 2, "quantity = gauge", 2, "describes quantity vertical"},
        {base_ore, 4, "variable = cycle/m", 4, "published per rad/m"},
        {base_ore, 4, "variable = Hz", 4, "rad/m or cycle/m"},
        {base_ore, 5, "sided = both", 5, "one or two"},
        {base_ore, 6, "unit = inch", 6, "m, cm or mm"},
        {base_ore, 5, "sided one", 5, "key = value"},
        {base_ore, 5, "sided =", 5, "no value"},
        {base_ore, 5, "= one", 5, "missing key"},
        {base_ore, 1, "name = has space", 1, "name"},
        {base_ore, 0, "table:\n1 2\n2 1", 12, "only allowed with formula = table"},
        {base_table, 10, "0.01 1e-5", 10, "not strictly increasing"},
        {base_table, 10, "0.001 1e-5", 10, "not strictly increasing"},
        {base_table, 10, "0.1 -1e-5", 10, "PSD must be > 0"},
        {base_table, 10, "0.1 0", 10, "PSD must be > 0"},
        {base_table, 9, "0 1e-3", 9, "n must be > 0"},
        {base_table, 10, "0.1 abc", 10, "the PSD is not a number"},
        {base_table, 10, "0.1 1e-5 7", 10, "two numbers"},
        {base_table, 10, "0.1", 10, "the PSD is not a number"},
        {base_table, 10, "band = 1:2", 10, "n is not a number"},
        {base_table, 7, "source = test\nA_v = 1 m^2 rad/m", 8, "unknown key 'A_v'"},
        {base_table, 7, "source = t\nband = 0.5:80", 8, "beyond the table"},
    };
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        char *text = mutate(c[i].base, c[i].line, c[i].repl);
        expect_reject(text, SKY_EPARSE, c[i].eline, c[i].what);
        free(text);
    }
    /* one row only; no table section at all */
    char *one = mutate(base_table, 10, "# gone");
    char *one2 = mutate(one, 11, "# gone too");
    expect_reject(one2, SKY_EPARSE, 11, "at least 2 rows (has 1)");
    free(one);
    free(one2);
    char notable[sizeof base_table];
    memcpy(notable, base_table, sizeof base_table);
    *strstr(notable, "table:\n") = '\0';
    expect_reject(notable, SKY_EPARSE, 3, "no 'table:' section");

    sky_error e;
    assert_int_equal(sky_spectrum_load("/nonexistent/dir/x.spec", &s, &e), SKY_EIO);
    assert_null(s);
    assert_non_null(strstr(e.msg, "/nonexistent/dir/x.spec"));
    assert_int_equal(sky_spectrum_load(NULL, &s, &e), SKY_EINVAL);
    assert_int_equal(sky_spectrum_load("x", NULL, &e), SKY_EINVAL);
}

/* ----------------------------------------------------------- find / list */
static char *make_dir(void)
{
    char tmpl[] = "/tmp/skytrain-spec-XXXXXX";
    char *d = mkdtemp(tmpl);
    assert_non_null(d);
    return strdup(d);
}

static void write_in(const char *dir, const char *file, const char *text)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void remove_in(const char *dir, const char *file)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    unlink(path);
}

/* Issue 12: the program found its spectra only from the source tree's top.
 * The search path: $SKYTRAIN_SPECTRA, ./spectra, beside the running program
 * (this test is build/tests/test_spectrum, so DIR/../../spectra is the source
 * tree's spectra/), the installed layout beside it, the compiled-in PREFIX. */
static void search_path(void **state)
{
    (void)state;
    char *saved = getenv("SKYTRAIN_SPECTRA") ? strdup(getenv("SKYTRAIN_SPECTRA")) : NULL;
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    assert_true(len > 0);
    exe[len] = '\0';
    *strrchr(exe, '/') = '\0';   /* .../build/tests */
    *strrchr(exe, '/') = '\0';   /* .../build       */
    char src[4200], inst[4200], data[4200];
    snprintf(inst, sizeof inst, "%s/share/skytrain/spectra", exe);
    *strrchr(exe, '/') = '\0';   /* the source tree */
    snprintf(src, sizeof src, "%s/spectra", exe);
    snprintf(data, sizeof data, "%s/spectra", SKYTRAIN_DATADIR);
    assert_string_equal(sky_spectrum_datadir(), data);
    sky_spectrum_path p;
    unsetenv("SKYTRAIN_SPECTRA");
    sky_spectrum_search_path(&p);
    assert_int_equal(p.count, 4);
    assert_string_equal(p.dir[0], "./spectra");
    assert_string_equal(p.dir[1], src);
    assert_string_equal(p.dir[2], inst);
    assert_string_equal(p.dir[3], data);
    /* so a spectrum is found from any directory: the source tree's one */
    char *cwd = getcwd(NULL, 0), tmp[] = "/tmp/skytrain-path-XXXXXX";
    assert_non_null(mkdtemp(tmp));
    assert_int_equal(chdir(tmp), 0);
    sky_spectrum *s = NULL;
    sky_error e;
    int rc = sky_spectrum_find("ore-high-vertical", p.dir, p.count, &s, &e);
    assert_int_equal(chdir(cwd), 0);
    rmdir(tmp);
    free(cwd);
    if (rc) fail_msg("%s", e.msg);
    assert_close(sky_spectrum_eval(s, 0.02), 4.0897e-4, 0, half_unit5(4.0897e-4));
    sky_spectrum_destroy(s);
    /* the environment first; empty is unset; a repeated directory once */
    setenv("SKYTRAIN_SPECTRA", "/opt/my spectra", 1);
    sky_spectrum_search_path(&p);
    assert_int_equal(p.count, 5);
    assert_string_equal(p.dir[0], "/opt/my spectra");
    assert_string_equal(p.dir[1], "./spectra");
    setenv("SKYTRAIN_SPECTRA", "", 1);
    sky_spectrum_search_path(&p);
    assert_int_equal(p.count, 4);
    setenv("SKYTRAIN_SPECTRA", src, 1);
    sky_spectrum_search_path(&p);
    assert_int_equal(p.count, 4);
    assert_string_equal(p.dir[0], src);
    assert_string_equal(p.dir[2], inst);
    /* every one of them is named when the spectrum is nowhere */
    assert_int_equal(sky_spectrum_find("no-such-spectrum", p.dir, p.count, &s, &e), SKY_EIO);
    for (size_t i = 0; i < p.count; i++) assert_non_null(strstr(e.msg, p.dir[i]));
    if (saved) setenv("SKYTRAIN_SPECTRA", saved, 1);
    else unsetenv("SKYTRAIN_SPECTRA");
    free(saved);
}

static void find_and_list(void **state)
{
    (void)state;
    char *d1 = make_dir(), *d2 = make_dir();
    char *alpha1 = mutate(base_ore, 11, "source = first");
    char *alpha2 = mutate(base_ore, 11, "source = second");
    char *beta = mutate(base_ore, 11, "source = beta");
    char *broken = mutate(base_ore, 3, "formula = nonsense");
    write_in(d1, "alpha.spec", alpha1);
    write_in(d2, "alpha.spec", alpha2);
    write_in(d2, "beta.spec", beta);
    write_in(d1, "broken.spec", broken);
    write_in(d2, "broken.spec", beta);
    free(alpha1); free(alpha2); free(beta); free(broken);

    const char *dirs[] = {d1, d2};
    sky_spectrum *s = NULL;
    sky_error e;
    assert_int_equal(sky_spectrum_find("alpha", dirs, 2, &s, &e), SKY_OK);
    assert_string_equal(sky_spectrum_source(s), "first");          /* first match wins */
    sky_spectrum_destroy(s);
    const char *rev[] = {d2, d1};
    assert_int_equal(sky_spectrum_find("alpha", rev, 2, &s, &e), SKY_OK);
    assert_string_equal(sky_spectrum_source(s), "second");
    sky_spectrum_destroy(s);
    assert_int_equal(sky_spectrum_find("beta", dirs, 2, &s, &e), SKY_OK);
    assert_string_equal(sky_spectrum_source(s), "beta");
    sky_spectrum_destroy(s);
    /* a broken first match is an error, not skipped */
    assert_int_equal(sky_spectrum_find("broken", dirs, 2, &s, &e), SKY_EPARSE);
    assert_null(s);
    assert_non_null(strstr(e.msg, "broken.spec:3:"));
    /* missing: names the spectrum and every directory */
    assert_int_equal(sky_spectrum_find("gamma", dirs, 2, &s, &e), SKY_EIO);
    assert_null(s);
    assert_non_null(strstr(e.msg, "'gamma'"));
    assert_non_null(strstr(e.msg, d1));
    assert_non_null(strstr(e.msg, d2));
    assert_int_equal(sky_spectrum_find("gamma", dirs, 0, &s, &e), SKY_EIO);
    assert_int_equal(sky_spectrum_find("../alpha", dirs, 2, &s, &e), SKY_EINVAL);
    assert_int_equal(sky_spectrum_find("", dirs, 2, &s, &e), SKY_EINVAL);
    /* the shipped directory through find */
    char top[1024];
    snprintf(top, sizeof top, "%s/spectra", tu_top());
    const char *dirs3[] = {d1, top};
    assert_int_equal(sky_spectrum_find("ore-high-vertical", dirs3, 2, &s, &e), SKY_OK);
    assert_close(sky_spectrum_eval(s, 0.02), 4.0897e-4, 0, half_unit5(4.0897e-4));
    sky_spectrum_destroy(s);

    /* list: sorted, only NAME.spec, no hidden files */
    write_in(d1, "zeta.spec", "x");
    write_in(d1, "mid.spec", "x");
    write_in(d1, "notes.txt", "x");
    write_in(d1, ".hidden.spec", "x");
    write_in(d1, "old.spec.bak", "x");
    write_in(d1, ".spec", "x");
    char **names;
    size_t n;
    assert_int_equal(sky_spectrum_list(d1, &names, &n, &e), SKY_OK);
    assert_int_equal(n, 4);
    assert_string_equal(names[0], "alpha");
    assert_string_equal(names[1], "broken");
    assert_string_equal(names[2], "mid");
    assert_string_equal(names[3], "zeta");
    free_names(names, n);
    char *empty = make_dir();
    assert_int_equal(sky_spectrum_list(empty, &names, &n, &e), SKY_OK);
    assert_int_equal(n, 0);
    free(names);
    rmdir(empty);
    free(empty);
    assert_int_equal(sky_spectrum_list("/nonexistent/dir", &names, &n, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "/nonexistent/dir"));

    /* the shipped list is sorted */
    names = shipped(&n);
    assert_true(n >= 25);
    for (size_t i = 1; i < n; i++) assert_true(strcmp(names[i - 1], names[i]) < 0);
    free_names(names, n);

    const char *files[] = {"alpha.spec", "broken.spec", "zeta.spec", "mid.spec", "notes.txt",
                           ".hidden.spec", "old.spec.bak", ".spec"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) remove_in(d1, files[i]);
    remove_in(d2, "alpha.spec");
    remove_in(d2, "beta.spec");
    remove_in(d2, "broken.spec");
    assert_int_equal(rmdir(d1), 0);
    assert_int_equal(rmdir(d2), 0);
    free(d1);
    free(d2);
}

static void quantities_and_null(void **state)
{
    (void)state;
    const char *q[] = {"vertical", "alignment", "crosslevel", "gauge"};
    for (int i = 0; i < 4; i++) {
        assert_string_equal(sky_quantity_name((sky_quantity)i), q[i]);
        assert_int_equal(sky_quantity_parse(q[i]), i);
    }
    assert_int_equal(sky_quantity_parse("roll"), -1);
    assert_int_equal(sky_quantity_parse(NULL), -1);
    assert_string_equal(sky_quantity_name((sky_quantity)7), "unknown");
    sky_spectrum_destroy(NULL);
    assert_true(isnan(sky_spectrum_eval(NULL, 0.1)));
    assert_null(sky_spectrum_name(NULL));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(published_pinned),
        cmocka_unit_test(shipped_vs_oracle),
        cmocka_unit_test(shipped_metadata),
        cmocka_unit_test(rad_conversion_all),
        cmocka_unit_test(limits_analytic),
        cmocka_unit_test(iso_classes),
        cmocka_unit_test(crosslevel_factor),
        cmocka_unit_test(fra_units),
        cmocka_unit_test(table_spec),
        cmocka_unit_test(table_units),
        cmocka_unit_test(example_table),
        cmocka_unit_test(table_long_rows),
        cmocka_unit_test(csv_tables),
        cmocka_unit_test(csv_unit_tokens),
        cmocka_unit_test(csv_errors),
        cmocka_unit_test(malformed_files),
        cmocka_unit_test(search_path),
        cmocka_unit_test(find_and_list),
        cmocka_unit_test(quantities_and_null),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

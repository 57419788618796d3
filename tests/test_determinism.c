/* Determinism: the same command with the same inputs and seed writes the same
 * bytes whatever the thread count (OpenMP for map, C11 threads for Welch's
 * one-call path, OpenBLAS inside LAPACK), and run after run. */
#include "testutil.h"
#include <sys/stat.h>

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/skytrain-det-XXXXXX");
    if (!mkdtemp(tmpdir)) return -1;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static char *slurp(const char *path, size_t *len)
{
    char *b = tu_read_file(path, len);
    if (!b) fail_msg("cannot open %s", path);
    return b;
}

/* Every thread knob the program has, set to t. */
static void set_threads(int t)
{
    char v[16];
    snprintf(v, sizeof v, "%d", t);
    setenv("OMP_NUM_THREADS", v, 1);
    setenv("OPENBLAS_NUM_THREADS", v, 1);
    setenv("SKYTRAIN_THREADS", v, 1);
}

static void unset_threads(void)
{
    unsetenv("OMP_NUM_THREADS");
    unsetenv("OPENBLAS_NUM_THREADS");
    unsetenv("SKYTRAIN_THREADS");
}

/* Run `skytrain ARGS -o DIR/NAME.T` for thread counts 1, 2, 3 and once more
 * with 2 (a repeat), plus extra (a command-line variant, may be NULL), and
 * require every output file to hold the same bytes.  ARGS contains %s where
 * the output path goes. */
static void same_bytes(const char *name, const char *args_fmt, const char *extra_fmt)
{
    const int threads[] = {1, 2, 3, 2};
    char *ref = NULL;
    size_t reflen = 0;
    int nruns = 4 + (extra_fmt ? 3 : 0);
    for (int i = 0; i < nruns; i++) {
        char path[512], args[2048];
        snprintf(path, sizeof path, "%s/%s.%d", tmpdir, name, i);
        if (i < 4) {
            set_threads(threads[i]);
            snprintf(args, sizeof args, args_fmt, path);
        } else {
            unset_threads();
            snprintf(args, sizeof args, extra_fmt, path, i - 3);   /* --threads 1, 2, 3 */
        }
        char *out = tu_run_ok(args);
        free(out);
        size_t len;
        char *got = slurp(path, &len);
        if (len == 0) fail_msg("%s: empty output", args);
        if (!ref) {
            ref = got;
            reflen = len;
            continue;
        }
        if (len != reflen || memcmp(got, ref, len) != 0)
            fail_msg("%s: output differs from the 1-thread run (%zu vs %zu bytes)", args, len, reflen);
        free(got);
    }
    unset_threads();
    print_message("%s: %d runs, %zu bytes each, identical\n", name, nruns, reflen);
    free(ref);
}

static char spec[1024];

/* A track profile shared by the tests below (synthesised once, its own
 * determinism checked in track_synthesis). */
static char profile[600];

static void track_synthesis(void **state)
{
    (void)state;
    char fmt[2048];
    snprintf(fmt, sizeof fmt, "track --spectrum %s --length 5000 --dx 0.05 --seed 7 -o %%s", spec);
    same_bytes("track", fmt, NULL);
    snprintf(profile, sizeof profile, "%s/track.0", tmpdir);
    /* a different seed is a different profile (the comparison is not vacuous) */
    char path[512], args[2048];
    snprintf(path, sizeof path, "%s/track-seed8", tmpdir);
    snprintf(args, sizeof args, "track --spectrum %s --length 5000 --dx 0.05 --seed 8 -o %s", spec, path);
    free(tu_run_ok(args));
    size_t a, b;
    char *x = slurp(profile, &a), *y = slurp(path, &b);
    assert_true(a != b || memcmp(x, y, a) != 0);
    free(x);
    free(y);
}

static void map_threads(void **state)
{
    (void)state;
    char fmt[2048], extra[2048];
    /* the b-structure path (b, lc vary) and the direct path (damping, inertia) */
    snprintf(fmt, sizeof fmt,
             "map --speeds 5:100:5 --vary b=0.1:0.6:6 --vary lc=1.5:2.5:3 --spectrum %s --periodic --quiet -o %%s", spec);
    snprintf(extra, sizeof extra,
             "map --speeds 5:100:5 --vary b=0.1:0.6:6 --vary lc=1.5:2.5:3 --spectrum %s --periodic --quiet -o %%s "
             "--threads %%d", spec);
    same_bytes("map-structured", fmt, extra);
    snprintf(fmt, sizeof fmt,
             "map --speeds 5:100:19 --vary damping=0.05:1.5:7 --vary inertia=0:20000:5 --spectrum %s --weighting wb "
             "--quiet --format npy -o %%s", spec);
    snprintf(extra, sizeof extra,
             "map --speeds 5:100:19 --vary damping=0.05:1.5:7 --vary inertia=0:20000:5 --spectrum %s --weighting wb "
             "--quiet --format npy -o %%s --threads %%d", spec);
    same_bytes("map-direct-npy", fmt, extra);
}

static void psd_threads(void **state)
{
    (void)state;
    if (!profile[0]) skip();
    char fmt[2048];
    snprintf(fmt, sizeof fmt, "psd %s --nperseg 4096 -o %%s", profile);
    same_bytes("psd", fmt, NULL);
    snprintf(fmt, sizeof fmt, "psd %s --nperseg 1024 --average median --window blackman -o %%s", profile);
    same_bytes("psd-median", fmt, NULL);
}

/* The one-call Welch path splits segments over C11 threads (SKYTRAIN_THREADS);
 * its result must equal the streaming estimator's bit for bit for 1, 2, 3
 * and 7 threads. */
static void welch_library_threads(void **state)
{
    (void)state;
    size_t n = 1u << 20;
    double *x = malloc(n * sizeof *x);
    uint64_t s = 12345;
    for (size_t i = 0; i < n; i++) {   /* splitmix64 → uniform in [−1, 1) */
        uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        x[i] = (double)(z >> 11) * 0x1p-52 - 1.0;
    }
    sky_welch_config cfg = sky_welch_default();
    cfg.nperseg = 512;
    cfg.noverlap = 256;
    sky_welch_plan *plan;
    assert_int_equal(sky_welch_plan_create(&cfg, &plan, NULL), SKY_OK);
    size_t nf = sky_welch_nfreq(plan);
    double *ref = malloc(nf * sizeof *ref), *got = malloc(nf * sizeof *got);
    sky_welch *w;
    assert_int_equal(sky_welch_create(plan, &w, NULL), SKY_OK);
    for (size_t k = 0; k < n; k += 100003)   /* odd chunks */
        assert_int_equal(sky_welch_push(w, x + k, k + 100003 < n ? 100003 : n - k, NULL), SKY_OK);
    assert_int_equal(sky_welch_result(w, ref, NULL), SKY_OK);
    sky_welch_destroy(w);
    sky_welch_plan_destroy(plan);
    const char *tc[] = {"1", "2", "3", "7"};
    for (int i = 0; i < 4; i++) {
        setenv("SKYTRAIN_THREADS", tc[i], 1);
        assert_int_equal(sky_welch_estimate(&cfg, x, n, got, NULL), SKY_OK);
        if (memcmp(got, ref, nf * sizeof *got) != 0) fail_msg("sky_welch_estimate with %s threads differs", tc[i]);
    }
    unsetenv("SKYTRAIN_THREADS");
    free(x);
    free(ref);
    free(got);
}

static void rms_threads(void **state)
{
    (void)state;
    char fmt[2048];
    snprintf(fmt, sizeof fmt, "rms --spectrum %s --speeds 5:100:5 --periodic --weighting wd -o %%s", spec);
    same_bytes("rms-spectrum", fmt, NULL);
    if (!profile[0]) skip();
    snprintf(fmt, sizeof fmt, "rms --profile %s --nperseg 4096 --speeds 10:100:30 --band 0.5:80 -o %%s", profile);
    same_bytes("rms-profile", fmt, NULL);
}

static void simulate_threads(void **state)
{
    (void)state;
    if (!profile[0]) skip();
    char fmt[2048];
    snprintf(fmt, sizeof fmt, "simulate --track %s --speed 50 -o %%s", profile);
    same_bytes("simulate-track", fmt, NULL);
    snprintf(fmt, sizeof fmt, "simulate --track %s --speed 50 --json -o %%s", profile);
    same_bytes("simulate-track-json", fmt, NULL);
    /* a 1 m profile resampled to 200 Hz (36 x its native rate v/dx at 20 km/h) */
    snprintf(fmt, sizeof fmt, "simulate --track %s/tests/data/simtrack_p100.csv --speed 20 --json -o %%s", tu_top());
    same_bytes("simulate-track-1m-json", fmt, NULL);
    same_bytes("simulate-eq10", "simulate --duration 5 --dt 1e-4 -o %s", NULL);
}

int main(void)
{
    snprintf(spec, sizeof spec, "%s/spectra/ore-low-crosslevel.spec", tu_top());
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(track_synthesis),  /* first: the others use its profile */
        cmocka_unit_test(map_threads),
        cmocka_unit_test(psd_threads),
        cmocka_unit_test(welch_library_threads),
        cmocka_unit_test(rms_threads),
        cmocka_unit_test(simulate_threads),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

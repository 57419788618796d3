/* The random-excitation commands end to end: spectrum, psd, rms, track,
 * simulate --track. */
#include "testutil.h"
#include <sys/stat.h>



TU_SCRATCH_GROUP("rand")

static void spectrum_commands(void **state)
{
    (void)state;
    char *out = tu_run_ok("spectrum list");
    const char *names[] = {"ore-low-vertical", "ore-high-gauge", "fra-6-vertical", "iso8608-h", "sncf-good"};
    for (int i = 0; i < 5; i++) assert_non_null(strstr(out, names[i]));
    free(out);
    /* ORE B176 high vertical, pinned published values (spectra.md, GENSYS): 4.0897e-4 at
     * n = 0.02 and 1.0863e-5 at n = 0.1 m²/(cycle/m), to their 5 printed digits */
    out = tu_run_ok("spectrum show ore-high-vertical --nmin 0.02 --nmax 0.1 --points 2");
    assert_memory_equal(out, "n_cpm,psd\n", 10);
    assert_close(tu_csv_field(out, 0, 1), 4.0897e-4, 0, 0.00005e-4);
    assert_close(tu_csv_field(out, 1, 1), 1.0863e-5, 0, 0.00005e-5);
    free(out);
    tu_run_fails("spectrum show nosuch", 2, "nosuch");
    tu_run_fails("spectrum show example-table --nmin 1e-9", 2, "does not extrapolate");
    tu_run_fails("spectrum frobnicate", 2, "unknown verb");
}

static void rms_command(void **state)
{
    (void)state;
    /* --periodic-only is |H(Ω)| y0/√2: the damped amplitude of `params` over √2 */
    char *p = tu_run_ok("params --json --speed 30");
    char *r = tu_run_ok("rms --periodic-only --speeds 30:30:1");
    const char *hdr = "speed_kmh,rms_acc,rms_phi,rms_y,rms_acc_wd,wz\n";
    assert_memory_equal(r, hdr, strlen(hdr));
    assert_close(tu_csv_field(r, 0, 1), tu_json_number(p, "acc_damped") / sqrt(2.0), 1e-11, 0);
    free(p);
    free(r);
    /* a speed range includes both ends; the library value at each speed */
    r = tu_run_ok("rms --spectrum ore-low-crosslevel --speeds 10:30:10");
    int rows = 0;
    for (char *q = r; *q; q++) rows += *q == '\n';
    assert_int_equal(rows, 4);
    assert_true(tu_csv_field(r, 2, 0) == 30);
    char path[1024];
    snprintf(path, sizeof path, "%s/spectra", tu_top());
    const char *dirs[1] = {path};
    sky_spectrum *s;
    assert_int_equal(sky_spectrum_find("ore-low-crosslevel", dirs, 1, &s, NULL), SKY_OK);
    sky_track_input in;
    sky_track_input_init(&in, s, NULL);
    sky_params prm = sky_params_default();
    prm.speed = 20 / 3.6;
    sky_rms v;
    assert_int_equal(sky_rms_eval(&prm, &in, &v, NULL), SKY_OK);
    assert_close(tu_csv_field(r, 1, 1), v.acc, 1e-11, 0);
    assert_close(tu_csv_field(r, 1, 2), v.phi, 1e-11, 0);
    assert_close(tu_csv_field(r, 1, 3), v.yc, 1e-11, 0);
    sky_spectrum_destroy(s);
    free(r);
    tu_run_fails("rms --spectrum ore-low-alignment", 2, "alignment");
    tu_run_fails("rms", 2, "needs --spectrum");
    tu_run_fails("rms --spectrum ore-low-vertical --speeds 10:5:1", 2, "--speeds");
    tu_run_fails("rms --spectrum ore-low-vertical --speeds 1:10:0", 2, "STEP > 0");
    tu_run_fails("rms --spectrum ore-low-vertical --band 80:0.5", 2, "LMIN < LMAX");
    tu_run_fails("rms --spectrum ore-low-vertical --psd x.csv", 2, "only one of");
}

static void track_psd_simulate(void **state)
{
    (void)state;
    char args[2048], t1[256], t2[256], psd[256];
    snprintf(t1, sizeof t1, "%s/t1.csv", dir);
    snprintf(t2, sizeof t2, "%s/t2.csv", dir);
    snprintf(psd, sizeof psd, "%s/psd.csv", dir);
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 8000 --dx 0.05 --seed 5 -o %s", t1);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 8000 --dx 0.05 --seed 5 -o %s", t2);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "cmp -s %s %s", t1, t2);
    assert_int_equal(system(args), 0); /* same seed, same bytes */
    /* the profile's variance is the spectrum's integral over the resolved band */
    FILE *f = fopen(t1, "r");
    char line[256];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "x_m,crosslevel_m\n");
    double x, z, ss = 0;
    size_t n = 0;
    while (fscanf(f, "%lf,%lf", &x, &z) == 2) { ss += z * z; n++; }
    fclose(f);
    assert_int_equal(n, 160000);
    char path[1024];
    snprintf(path, sizeof path, "%s/spectra", tu_top());
    const char *dirs[1] = {path};
    sky_spectrum *s;
    assert_int_equal(sky_spectrum_find("ore-low-crosslevel", dirs, 1, &s, NULL), SKY_OK);
    double nmin, nmax, var;
    sky_spectrum_band(s, &nmin, &nmax);
    assert_int_equal(sky_track_variance(s, 1.0, nmin, nmax, n, 0.05, &var, NULL), SKY_OK);
    /* printed with 11 significant digits: relative 1e-10 per sample */
    assert_close(ss / (double)n, var, 1e-9, 0);
    /* psd then rms --psd, rms --profile and simulate --track agree with the spectrum */
    snprintf(args, sizeof args, "psd %s --nperseg 4096 -o %s", t1, psd);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "rms --spectrum ore-low-crosslevel --speeds 50:50:1");
    char *ref = tu_run_ok(args);
    double want = tu_csv_field(ref, 0, 1);
    free(ref);
    snprintf(args, sizeof args, "rms --psd %s --speeds 50:50:1 --band 0.5:80", psd);
    char *a = tu_run_ok(args);
    snprintf(args, sizeof args, "rms --profile %s --nperseg 4096 --speeds 50:50:1 --band 0.5:80", t1);
    char *b = tu_run_ok(args);
    snprintf(args, sizeof args, "simulate --track %s --speed 50 --json", t1);
    char *c = tu_run_ok(args);
    /* one 8 km realisation: the estimates scatter by a few per cent around the
     * spectrum (Welch with ~78 segments: ±1/√78 per bin, much less over the band) */
    assert_close(tu_csv_field(a, 0, 1), want, 0.05, 0);
    assert_close(tu_csv_field(b, 0, 1), want, 0.05, 0);
    assert_close(tu_json_number(c, "rms_acc"), want, 0.05, 0);
    free(a);
    free(b);
    free(c);
    sky_spectrum_destroy(s);
    snprintf(args, sizeof args, "simulate --track %s --speed 0", t1);
    tu_run_fails(args, 2, "--speed > 0");
    snprintf(args, sizeof args, "simulate --track %s --dt 0.1", t1);
    tu_run_fails(args, 2, "drop --dt");
}

static void bad_profiles(void **state)
{
    (void)state;
    const struct { const char *text, *needle; } cases[] = {
        {"x_m,crosslevel_m\n0,0.001\n0.05,abc\n", ":3:"},
        {"x_m,crosslevel_m\n0,0.001\n0.05,nan\n", ":3:"},
        {"x_m,crosslevel\n0,0.001\n0.05,0.002\n", "unit"},
        /* 0.17 m is 0.4 of the 0.05 m step off the grid (up to 0.25 is jitter, resampled) */
        {"x_m,crosslevel_m\n0,0.001\n0.05,0.002\n0.1,0.003\n0.17,0.003\n", ":5: non-uniform spacing"},
        {"x_m,crosslevel_m\n0,0.001\n0,0.002\n", ":3:"},
        {"", "empty"},
        {"x_m,crosslevel_m\n", ":1:"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char *p = tu_write_temp(cases[i].text, ".csv");
        char args[512];
        snprintf(args, sizeof args, "psd %s", p);
        tu_run_fails(args, 2, cases[i].needle);
        snprintf(args, sizeof args, "rms --profile %s", p);
        tu_run_fails(args, 2, cases[i].needle);
        unlink(p);
        free(p);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(spectrum_commands), cmocka_unit_test(rms_command),
        cmocka_unit_test(track_psd_simulate), cmocka_unit_test(bad_profiles),
    };
    return cmocka_run_group_tests_name("cli_random", tests, setup, teardown);
}

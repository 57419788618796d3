/* simulate --model (sky_model_simulate, docs/models.md "Driven by a
 * profile"): the shipped meisinger-cabin.model against the built-in
 * sky_track_simulate on the same profiles, a random model against
 * scipy.signal.lsim (tests/oracle/gen_model_sim.py), the bad cases, and the
 * program. */
#include "testutil.h"
#include "../src/internal.h"

static sky_profile *profile(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/tests/data/%s", tu_top(), name);
    sky_profile *p = NULL;
    sky_error e;
    if (sky_profile_read(path, &p, &e)) fail_msg("%s: %s", path, e.msg);
    return p;
}

static double max_abs(const double *x, size_t n, size_t stride)
{
    double m = 0;
    for (size_t k = 0; k < n; k++) m = fmax(m, fabs(x[k * stride]));
    return m;
}

/* The cabin model and the built-in on one profile: the same grid, rows and
 * start, and phi, yc, acc at every row to 1e-10 of each series' largest
 * value.  Both are the exact first-order-hold discretisation of the same
 * system on the same band-limited signals (the built-in's β from the axle
 * average cos·cos in the FFT, the model's from four shifted signals over
 * 8a; its derivative inputs taken out of the state equation as the
 * built-in's are): they differ by rounding (they agree to 1e-13 of each
 * series' size here); 1e-10 is the requirement. */
static void compare(const char *prof_name, double kmh, double damping)
{
    sky_model *m = tu_model_load("models/meisinger-cabin.model");
    sky_error e;
    if (sky_model_set(m, "damping", damping, &e)) fail_msg("%s", e.msg);
    sky_params p = sky_params_default();
    p.damping = damping;
    p.speed = kmh / 3.6;
    sky_profile *prof = profile(prof_name);
    const double fs_min = sky_wfilter_min_rate(SKY_W_D);
    sky_track_run ref;
    if (sky_track_simulate(&p, prof, 2.0, 6.0, fs_min, &ref, &e)) fail_msg("built-in: %s", e.msg);
    sky_model_run run;
    if (sky_model_simulate(m, prof, p.speed, fs_min, &run, &e)) fail_msg("model: %s", e.msg);
    assert_int_equal(run.rows, ref.rows);
    assert_int_equal(run.noutputs, 3);
    assert_close(run.dt, ref.dt, 0, 0);
    assert_close(run.t_first, ref.t_first, 0, 0);
    assert_close(run.x_first, ref.x_first, 0, 0);
    const double *series[3] = {ref.phi, ref.yc, ref.acc};
    const char *names[3] = {"phi", "yc", "acc"};
    for (int c = 0; c < 3; c++) {
        int o = sky_model_output_index(m, names[c]);
        assert_true(o >= 0);
        double scale = max_abs(series[c], ref.rows, 1);
        assert_true(scale > 0);
        for (size_t k = 0; k < ref.rows; k++) assert_close(run.y[k * 3 + (size_t)o], series[c][k], 0, 1e-10 * scale);
    }
    sky_model_run_free(&run);
    sky_track_run_free(&ref);
    sky_profile_destroy(prof);
    sky_model_destroy(m);
}

static void cabin_vs_builtin(void **state)
{
    (void)state;
    compare("simtrack_p025.csv", 50, 0.2);
    compare("simtrack_p025.csv", 120, 0.05);
    compare("simtrack_p100.csv", 80, 0.2);
    compare("simtrack_p100.csv", 20, 1.0);
}

/* A random model reading every quantity (derivatives up to 2, five
 * positions) on a profile of four harmonics, against the exact continuous-
 * time response (tests/oracle/gen_model_sim.py: steady state through
 * (jωI − A)⁻¹ plus the decaying transient from rest, e^(At) by
 * scipy.linalg.expm).  The program's grid must be the oracle's, and the
 * outputs agree to the first-order hold's own error: holding a sinusoid of
 * ω linearly between samples dt apart changes the response by at most
 * ~(ω dt)²/12 of its size; with the highest harmonic's ω dt = 0.007 that is
 * 4e-6, and the tolerance is (ω_max dt)² = 4.9e-5 of the largest output (a
 * wrong delay or a lost derivative moves the outputs by tens of percent). */
static void random_vs_exact(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("tests/data/model_sim_random.model");
    sky_profile *prof = profile("model_sim_profile.csv");
    tu_table t = tu_load("model_sim_ref.txt");
    sky_model_run run = {0};
    size_t checked = 0, runs = 0;
    double scale = 0, wdt2 = 0;
    for (size_t l = 0; l < t.nlines; l++) {
        double fs_min, v, dt, y0, y1;
        size_t M, i0, rows, row;
        if (sscanf(t.line[l], "grid %lf %lf %zu %zu %zu %lf", &fs_min, &v, &M, &i0, &rows, &dt) == 6) {
            sky_model_run_free(&run);
            sky_error e;
            if (sky_model_simulate(m, prof, v, fs_min, &run, &e)) fail_msg("%s", e.msg);
            assert_int_equal(run.rows, rows);
            assert_close(run.dt, dt, 1e-15, 0);
            assert_close(run.t_first, (double)i0 * dt, 1e-14, 0);
            /* the largest output over the run, and (ω_max dt)² for the highest harmonic, 40 cycles per 200 m */
            scale = fmax(max_abs(run.y, run.rows, 2), max_abs(run.y + 1, run.rows, 2));
            double wmax = 2 * 3.14159265358979323846 * 40 / 200.0 * v;
            wdt2 = (wmax * dt) * (wmax * dt);
            runs++;
        } else if (sscanf(t.line[l], "y %zu %lf %lf", &row, &y0, &y1) == 3) {
            assert_true(row < run.rows);
            assert_close(run.y[row * 2], y0, 0, wdt2 * scale);
            assert_close(run.y[row * 2 + 1], y1, 0, wdt2 * scale);
            checked++;
        }
    }
    assert_int_equal(runs, 2);
    assert_true(checked > 100);
    sky_model_run_free(&run);
    tu_table_free(&t);
    sky_profile_destroy(prof);
    sky_model_destroy(m);
}

static void bad_cases(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("tests/data/model_sim_random.model");
    sky_profile *p = profile("simtrack_p025.csv");   /* left and right, no alignment */
    sky_model_run run;
    sky_error e;
    assert_int_equal(sky_model_simulate(m, p, 10, 0, &run, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "the model reads alignment, so the profile needs an 'alignment' column"));
    assert_int_equal(run.rows, 0);
    assert_int_equal(sky_model_simulate(m, p, 0, 0, &run, &e), SKY_EINVAL);
    assert_int_equal(sky_model_simulate(m, p, 10, -1, &run, &e), SKY_EINVAL);
    sky_model_run_free(&run);
    sky_model_run_free(NULL);
    sky_profile_destroy(p);
    sky_model_destroy(m);
}

static void cli_simulate(void **state)
{
    (void)state;
    char a1[1024], a2[1024];
    snprintf(a1, sizeof a1, "simulate --model meisinger-cabin --track %s/tests/data/simtrack_p025.csv --speed 80 "
             "--damping 0.1", tu_top());
    snprintf(a2, sizeof a2, "simulate --track %s/tests/data/simtrack_p025.csv --speed 80 --damping 0.1", tu_top());
    char *mo = tu_run_ok(a1), *bi = tu_run_ok(a2);
    assert_true(strncmp(mo, "t_s,x_m,phi_rad,yc_m,acc_mps2\n", 30) == 0);
    /* built-in columns t_s, ay, phi_rad, ..., y_cg_m (6); printed to 12 digits */
    for (int row = 0; row < 200; row += 37) {
        assert_close(tu_csv_field(mo, row, 0), tu_csv_field(bi, row, 0), 1e-11, 0);
        assert_close(tu_csv_field(mo, row, 2), tu_csv_field(bi, row, 2), 1e-10, 1e-15);
        assert_close(tu_csv_field(mo, row, 3), tu_csv_field(bi, row, 6), 1e-10, 1e-15);
        assert_close(tu_csv_field(mo, row, 4), tu_csv_field(bi, row, 1), 1e-10, 1e-15);
    }
    size_t lm = 0, lb = 0;
    for (const char *p = mo; *p; p++) lm += *p == '\n';
    for (const char *p = bi; *p; p++) lb += *p == '\n';
    assert_int_equal(lm, lb);
    free(mo);
    free(bi);
    tu_run_fails("simulate --model meisinger-cabin --speed 50", 2, "--model needs --track PROFILE");
    snprintf(a1, sizeof a1, "simulate --model meisinger-cabin --track %s/tests/data/simtrack_p025.csv", tu_top());
    tu_run_fails(a1, 2, "--track needs --speed V (km/h)");
    snprintf(a1, sizeof a1, "simulate --model %s/tests/data/model_sim_random.model --track %s/tests/data/simtrack_p025.csv "
             "--speed 50", tu_top(), tu_top());
    tu_run_fails(a1, 2, "the model reads alignment, so the profile needs an 'alignment' column");
    /* a model without the parameter 'speed' still runs at --speed */
    snprintf(a1, sizeof a1, "simulate --model %s/tests/data/model_sim_random.model --track %s/tests/data/model_sim_profile.csv "
             "--speed 50", tu_top(), tu_top());
    char *r = tu_run_ok(a1);
    assert_true(strncmp(r, "t_s,x_m,acc_mps2,travel_m\n", 26) == 0);
    free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cabin_vs_builtin), cmocka_unit_test(random_vs_exact), cmocka_unit_test(bad_cases),
        cmocka_unit_test(cli_simulate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

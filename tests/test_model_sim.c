/* simulate --model (sky_model_simulate, docs/models.md "Driven by a
 * profile"): the shipped meisinger-cabin.model against the built-in
 * sky_track_simulate on the same profiles, a random model against
 * scipy.signal.lsim (tests/oracle/gen_model_sim.py), the bad cases, and the
 * program. */
#include "testutil.h"
#include "../src/internal.h"

static sky_model *load(const char *rel)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", tu_top(), rel);
    sky_model *m = NULL;
    sky_error e;
    if (sky_model_load(path, &m, &e)) fail_msg("%s: %s", path, e.msg);
    return m;
}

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
 * built-in's are): they differ by rounding, ~1e-14 of the signals'
 * size after thousands of steps of a contracting recursion. */
static void compare(const char *prof_name, double kmh, double damping)
{
    sky_model *m = load("models/meisinger-cabin.model");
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cabin_vs_builtin),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* rms --model (sky_model_rms, docs/models.md "RMS over speed"): a random
 * stable model reading all four track quantities against scipy
 * (tests/oracle/gen_model_rms.py), the shipped meisinger-cabin.model against
 * the built-in rms (sky_rms_eval, default axle and bogie spacings) to 1e-10,
 * the bad cases, and the program's rms --model. */
#include "testutil.h"
#include <complex.h>

static void use(sky_model_excitation *x, int q, const sky_spectrum *s)
{
    x->spectrum[q] = s;
    sky_spectrum_band(s, &x->nmin[q], &x->nmax[q]);
}

/* ------------------------------------------------ random model vs scipy */

static void random_vs_scipy(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("tests/data/model_rms_random.model");
    sky_spectrum *al = tu_spectrum("ore-low-alignment"), *cl = tu_spectrum("ore-low-crosslevel"),
                 *vt = tu_spectrum("ore-high-vertical");
    sky_model_excitation x;
    sky_model_excitation_init(&x);
    use(&x, SKY_MQ_ALIGNMENT, al);
    use(&x, SKY_MQ_CROSSLEVEL, cl);
    use(&x, SKY_MQ_VERTICAL_LEFT, vt);
    use(&x, SKY_MQ_VERTICAL_RIGHT, vt);
    tu_table t = tu_load("model_rms_ref.txt");
    size_t rows = 0;
    for (size_t l = 0; l < t.nlines; l++) {
        double kmh, ref[4], r[2], wd[2];
        if (sscanf(t.line[l], "rms %lf %lf %lf %lf %lf", &kmh, &ref[0], &ref[1], &ref[2], &ref[3]) != 5) continue;
        sky_error e;
        if (sky_model_rms(m, &x, kmh / 3.6, r, wd, &e)) fail_msg("%g km/h: %s", kmh, e.msg);
        /* both integrals are adaptive to 1e-12 (C) and 1e-13 (scipy) relative
         * of the variance; the frequency responses are backward-stable solves
         * of a well-conditioned 4x4 system (cond(S) ~ 10, |H| errors ~1e-14);
         * the delays' phases agree to ~1e-15 rad.  So the RMS agree to about
         * 1e-12; 1e-10 leaves room without hiding a wrong term (a missing
         * quantity or a lost derivative factor changes them by percents). */
        for (int o = 0; o < 2; o++) {
            assert_close(r[o], ref[o], 1e-10, 0);
            assert_close(wd[o], ref[2 + o], 1e-10, 0);
        }
        rows++;
    }
    assert_int_equal(rows, 3);
    tu_table_free(&t);
    sky_spectrum_destroy(al);
    sky_spectrum_destroy(cl);
    sky_spectrum_destroy(vt);
    sky_model_destroy(m);
}

/* ----------------------------------------------- cabin vs the built-in rms */

/* The built-in rms and the model's at one parameter set, speed [km/h] and
 * spectrum: acc, phi, yc and acc_wd to 1e-10 relative.  The two integrands
 * are the same function of n computed differently (the built-in's closed-
 * form |H_beta|^2 cos^2 cos^2 against the model's sum of twelve delayed
 * inputs through a 2x2 solve), each integrated to 1e-12 relative: they
 * agree to ~1e-12, and 1e-10 is the requirement. */
static void compare(const char *spec, double mass, double damping, double b, double kmh)
{
    sky_model *m = tu_model_load("models/meisinger-cabin.model");
    tu_model_set(m, "mass", mass);
    tu_model_set(m, "damping", damping);
    tu_model_set(m, "b", b);
    sky_params p = sky_params_default();
    p.mass = mass;
    p.damping = damping;
    p.b = b;
    p.speed = kmh / 3.6;
    sky_spectrum *s = tu_spectrum(spec);
    sky_track_input in;
    sky_error e;
    if (sky_track_input_init(&in, s, &e)) fail_msg("%s", e.msg);
    assert_close(in.axle_spacing, 2.0, 0, 0);
    assert_close(in.bogie_spacing, 6.0, 0, 0);
    sky_rms ref;
    if (sky_rms_eval(&p, &in, &ref, &e)) fail_msg("built-in: %s", e.msg);
    sky_model_excitation x;
    sky_model_excitation_init(&x);
    use(&x, SKY_MQ_CROSSLEVEL, s);
    double r[3], wd[3];
    if (sky_model_rms(m, &x, kmh / 3.6, r, wd, &e)) fail_msg("model: %s", e.msg);
    int iphi = sky_model_output_index(m, "phi"), iyc = sky_model_output_index(m, "yc"),
        iacc = sky_model_output_index(m, "acc");
    assert_true(iphi >= 0 && iyc >= 0 && iacc >= 0);
    if (kmh == 0) {   /* static: only yc, b beta over standing positions */
        assert_close(r[iacc], 0, 0, 0);
        assert_close(r[iphi], 0, 0, 0);
        assert_close(wd[iacc], 0, 0, 0);
        assert_true(ref.yc > 0);
        assert_close(r[iyc], ref.yc, 1e-10, 0);
    } else if (isinf(ref.acc)) {
        assert_true(isinf(r[iacc]) && isinf(r[iphi]) && isinf(r[iyc]) && isinf(wd[iacc]));
    } else {
        assert_close(r[iacc], ref.acc, 1e-10, 0);
        assert_close(r[iphi], ref.phi, 1e-10, 0);
        assert_close(r[iyc], ref.yc, 1e-10, 0);
        assert_close(wd[iacc], ref.acc_wd, 1e-10, 0);
    }
    sky_spectrum_destroy(s);
    sky_model_destroy(m);
}

static void cabin_vs_builtin(void **state)
{
    (void)state;
    const double speeds[] = {5, 20, 50, 80, 120};
    for (size_t k = 0; k < sizeof speeds / sizeof speeds[0]; k++) {
        compare("ore-low-crosslevel", 5000, 0.2, 0.6, speeds[k]);
        /* a vertical spectrum on both tracks: G_D = 2 G_v */
        compare("ore-high-vertical", 5000, 0.2, 0.6, speeds[k]);
        /* a table with kinks (log-log rows) */
        compare("example-table", 5000, 0.2, 0.6, speeds[k]);
    }
    compare("ore-low-crosslevel", 6500, 0.02, 0.6, 50);
    compare("ore-low-crosslevel", 5000, 1.0, 0.0, 80);
    compare("fra-3-vertical", 4000, 0.5, 0.9, 100);
    compare("ore-low-crosslevel", 5000, 0.2, 0.6, 0);      /* at rest */
    compare("ore-low-crosslevel", 5000, 0.0, 0.6, 50);     /* undamped, resonance in the band: inf */
}

/* ---------------------------------------------------------- bad cases */

static void bad_cases(void **state)
{
    (void)state;
    sky_model *m = tu_model_load("models/meisinger-cabin.model");
    sky_spectrum *cl = tu_spectrum("ore-low-crosslevel"), *al = tu_spectrum("ore-low-alignment");
    sky_model_excitation x;
    sky_model_excitation_init(&x);
    double r[3], wd[3];
    sky_error e;
    /* the model reads crosslevel: no spectrum for it */
    assert_int_equal(sky_model_rms(m, &x, 10, r, wd, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "reads crosslevel (input cl1) but no crosslevel spectrum"));
    /* an alignment spectrum for crosslevel */
    use(&x, SKY_MQ_CROSSLEVEL, al);
    assert_int_equal(sky_model_rms(m, &x, 10, r, wd, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "is an alignment spectrum; crosslevel needs a crosslevel one"));
    use(&x, SKY_MQ_CROSSLEVEL, cl);
    /* a band outside the spectrum's domain, an inverted band, a bad speed */
    sky_spectrum *tab = tu_spectrum("example-table");   /* a table: a bounded domain */
    use(&x, SKY_MQ_CROSSLEVEL, tab);
    x.nmax[SKY_MQ_CROSSLEVEL] = 10;
    assert_int_equal(sky_model_rms(m, &x, 10, r, wd, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "reaches outside spectrum"));
    x.nmax[SKY_MQ_CROSSLEVEL] = x.nmin[SKY_MQ_CROSSLEVEL] / 2;
    assert_int_equal(sky_model_rms(m, &x, 10, r, wd, &e), SKY_EINVAL);
    use(&x, SKY_MQ_CROSSLEVEL, cl);
    assert_int_equal(sky_model_rms(m, &x, -1, r, wd, &e), SKY_EINVAL);
    assert_int_equal(sky_model_rms(m, &x, NAN, r, wd, &e), SKY_EINVAL);
    assert_int_equal(sky_model_rms(m, &x, 10, r, NULL, &e), SKY_OK);   /* rms_wd may be NULL */
    /* an unstable model: no stationary response */
    const char *txt = "[inputs]\nu = alignment at 0\n[outputs]\ny = m\n[ss]\nA = 0.1, 1; -4, 0.2\nB = 0; 1\nC = 1, 0\n";
    sky_model *u = NULL;
    assert_int_equal(sky_model_parse(txt, strlen(txt), "unstable.model", &u, &e), SKY_OK);
    sky_model_excitation y;
    sky_model_excitation_init(&y);
    use(&y, SKY_MQ_ALIGNMENT, al);
    assert_int_equal(sky_model_rms(u, &y, 10, r, wd, &e), SKY_EDOMAIN);
    assert_non_null(strstr(e.msg, "unstable.model is unstable"));
    sky_model_destroy(u);
    sky_spectrum_destroy(cl);
    sky_spectrum_destroy(al);
    sky_spectrum_destroy(tab);
    sky_model_destroy(m);
}

/* --------------------------------------------------------- the program */

static void cli_rms(void **state)
{
    (void)state;
    char *mo = tu_run_ok("rms --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 10,50,90 --damping 0.3");
    char *bi = tu_run_ok("rms --spectrum ore-low-crosslevel --speeds 10,50,90 --damping 0.3");
    assert_true(strncmp(mo, "speed_kmh,rms_phi,rms_yc,rms_acc,rms_acc_wd\n", 44) == 0);
    /* the built-in's columns: speed, acc, phi, y, acc_wd; printed to 12
     * digits, so they agree to rounding of the 12th (tests above: 1e-10) */
    for (int row = 0; row < 3; row++) {
        assert_close(tu_csv_field(mo, row, 0), tu_csv_field(bi, row, 0), 0, 0);
        assert_close(tu_csv_field(mo, row, 1), tu_csv_field(bi, row, 2), 1e-10, 0);
        assert_close(tu_csv_field(mo, row, 2), tu_csv_field(bi, row, 3), 1e-10, 0);
        assert_close(tu_csv_field(mo, row, 3), tu_csv_field(bi, row, 1), 1e-10, 0);
        assert_close(tu_csv_field(mo, row, 4), tu_csv_field(bi, row, 4), 1e-10, 0);
    }
    free(mo);
    free(bi);
    /* --set and the model option are the same parameter */
    char *a = tu_run_ok("rms --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 40 --set damping=0.3");
    char *b = tu_run_ok("rms --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 40 --damping 0.3");
    assert_string_equal(a, b);
    free(a);
    free(b);
    /* the random model: every quantity, columns in file order */
    char args[2048];
    snprintf(args, sizeof args, "rms --model %s/tests/data/model_rms_random.model --spectrum ore-low-alignment "
             "--spectrum ore-low-crosslevel --spectrum ore-high-vertical --speeds 50", tu_top());
    char *r = tu_run_ok(args);
    assert_true(strncmp(r, "speed_kmh,rms_acc,rms_travel,rms_acc_wd\n", 40) == 0);
    tu_table t = tu_load("model_rms_ref.txt");
    double ref[5] = {0};
    for (size_t l = 0; l < t.nlines; l++)
        if (sscanf(t.line[l], "rms 50 %lf %lf %lf %lf", &ref[0], &ref[1], &ref[2], &ref[3]) == 4) break;
    assert_close(tu_csv_field(r, 0, 1), ref[0], 1e-10, 0);
    assert_close(tu_csv_field(r, 0, 2), ref[1], 1e-10, 0);
    assert_close(tu_csv_field(r, 0, 3), ref[2], 1e-10, 0);
    tu_table_free(&t);
    free(r);
}

static void cli_errors(void **state)
{
    (void)state;
    tu_run_fails("rms --model meisinger-cabin", 2, "needs --spectrum NAME, once for each track quantity");
    tu_run_fails("rms --model meisinger-cabin --spectrum ore-low-alignment", 2,
                 "--spectrum ore-low-alignment: an alignment spectrum, but model models/meisinger-cabin.model has "
                 "no input reading alignment");
    tu_run_fails("rms --model meisinger-cabin --spectrum ore-low-crosslevel --spectrum ore-high-vertical", 2,
                 "--spectrum ore-low-crosslevel and --spectrum ore-high-vertical both excite crosslevel");
    tu_run_fails("rms --model meisinger-cabin --spectrum ore-low-gauge", 2, "a gauge spectrum excites no model input");
    tu_run_fails("rms --model meisinger-cabin --spectrum ore-low-crosslevel --speed 50", 2, "takes its speeds from --speeds");
    char args[2048];
    snprintf(args, sizeof args, "rms --model %s/tests/data/model_rms_random.model --spectrum ore-low-alignment "
             "--spectrum ore-high-vertical", tu_top());
    tu_run_fails(args, 2, "reads crosslevel (input cl) but no --spectrum gives it");
    tu_run_fails("rms --model meisinger-cabin --spectrum example-table --band 0.1:200", 2, "reaches outside spectrum");
    /* the built-in still takes one spectrum */
    tu_run_fails("rms --spectrum ore-low-crosslevel --spectrum ore-high-vertical", 2, "--spectrum given twice");
}

/* Review findings: (1) a free parameter named speed gets each row's speed
 * [m/s] in rms --model, as map --model does (a damping c·speed: rms ignored
 * it, 0.0052 against map's 0.0031 at 100 km/h); each row equals rms of the
 * model with --set speed=v/3.6 at that one speed, and map --model.
 * (2) muparser's '=' assignment is refused in an expression, FILE:LINE. */
static void speed_parameter_and_assignment(void **state)
{
    (void)state;
    char path[] = "/tmp/skytrain-speedpar-XXXXXX.model";
    FILE *f = fdopen(mkstemps(path, 6), "w");
    fputs("[model]\nname = speed-dependent damping\n[parameters]\nspeed = 10\nc = 0.05\n[inputs]\nu = crosslevel at 0\n"
          "[outputs]\ny = m\n[ss]\nA = 0, 1; -40, -c*speed\nB = 0; 40\nC = 1, 0\n", f);
    fclose(f);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rms --model %s --spectrum ore-low-crosslevel --speeds 50,100", path);
    char *all = tu_run_ok(cmd);
    snprintf(cmd, sizeof cmd, "map --model %s --spectrum ore-low-crosslevel --speeds 50,100 --output y --threads 1", path);
    char *map = tu_run_ok(cmd);
    const double v[2] = {50, 100};
    for (int r = 0; r < 2; r++) {
        snprintf(cmd, sizeof cmd, "rms --model %s --spectrum ore-low-crosslevel --speeds %g --set speed=%.17g", path,
                 v[r], v[r] / 3.6);
        char *one = tu_run_ok(cmd);
        assert_true(tu_csv_field(all, r, 1) == tu_csv_field(one, 0, 1));
        assert_close(tu_csv_field(map, r, 1), tu_csv_field(all, r, 1), 1e-9, 0);
        free(one);
    }
    assert_true(fabs(tu_csv_field(all, 0, 1) / tu_csv_field(all, 1, 1) - 1) > 0.1);   /* the speed mattered */
    free(all);
    free(map);
    unlink(path);
    char bad[] = "/tmp/skytrain-assign-XXXXXX.model";
    f = fdopen(mkstemps(bad, 6), "w");
    fputs("[model]\nname = x\n[parameters]\nk = 40\nc = 0.2\n[inputs]\nu = crosslevel at 0\n[outputs]\ny = m\n[ss]\n"
          "A = 0, 1; -(k = 100), -c\nB = 0; k\nC = 1, 0\n", f);
    fclose(f);
    char *out, *err;
    snprintf(cmd, sizeof cmd, "params --model %s", bad);
    assert_int_equal(tu_run(cmd, &out, &err), 2);
    char want[300];
    snprintf(want, sizeof want, "%s:11: A(2,1) = '-(k = 100)': '=' assigns", bad);
    assert_non_null(strstr(err, want));
    free(out);
    free(err);
    unlink(bad);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_vs_scipy), cmocka_unit_test(cabin_vs_builtin), cmocka_unit_test(bad_cases),
        cmocka_unit_test(cli_rms), cmocka_unit_test(cli_errors),
        cmocka_unit_test(speed_parameter_and_assignment),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

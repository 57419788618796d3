/* `skytrain map` end to end: every grid point equals `skytrain rms`, thread-count
 * independence, the .npy file read back, bad ranges. */
#include "testutil.h"


static int rows(const char *csv)
{
    int n = -1;
    for (const char *p = csv; *p; p++) n += *p == '\n';
    return n;
}

static void points_equal_rms(void **state)
{
    (void)state;
    char *m = tu_run_ok("map --speeds 20:80:30 --vary b=0.1:0.6:3 --spectrum ore-low-crosslevel --periodic --quiet");
    const char *hdr = "speed_kmh,b_m,rms_acc,rms_acc_wd,wz,periodic_amp\n";
    assert_memory_equal(m, hdr, strlen(hdr));
    assert_int_equal(rows(m), 9);
    for (int r = 0; r < 9; r++) {
        double v = tu_csv_field(m, r, 0), b = tu_csv_field(m, r, 1);
        char args[256];
        snprintf(args, sizeof args, "rms --spectrum ore-low-crosslevel --periodic --speeds %g:%g:1 --b %.17g", v, v, b);
        char *ref = tu_run_ok(args);
        /* both printed to 12 digits: 1e-11; the engines agree to 1e-9 by design */
        assert_close(tu_csv_field(m, r, 2), tu_csv_field(ref, 0, 1), 1e-9, 0);
        assert_close(tu_csv_field(m, r, 3), tu_csv_field(ref, 0, 4), 1e-9, 0);
        assert_close(tu_csv_field(m, r, 4), tu_csv_field(ref, 0, 5), 1e-9, 0);
        /* the harmonic's amplitude is the `params` damped amplitude */
        snprintf(args, sizeof args, "params --json --speed %g --b %.17g", v, b);
        char *pj = tu_run_ok(args);
        assert_close(tu_csv_field(m, r, 5), tu_json_number(pj, "acc_damped"), 1e-9, 0);
        free(pj);
        free(ref);
    }
    free(m);
}

static void threads_and_npy(void **state)
{
    (void)state;
    char *a = tu_run_ok("map --speeds 10:100:10 --vary damping=0.05:0.4:8 --spectrum ore-high-vertical --threads 1 --quiet");
    char *b = tu_run_ok("map --speeds 10:100:10 --vary damping=0.05:0.4:8 --spectrum ore-high-vertical --threads 2 --quiet");
    assert_string_equal(a, b); /* bit for bit, whatever the thread count */
    char dir[] = "/tmp/skytrain-map-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[512], path[300];
    snprintf(path, sizeof path, "%s/m.npy", dir);
    snprintf(args, sizeof args,
             "map --speeds 10:100:10 --vary damping=0.05:0.4:8 --spectrum ore-high-vertical --format npy -o %s --quiet", path);
    free(tu_run_ok(args));
    FILE *f = fopen(path, "rb");
    unsigned char head[10];
    assert_int_equal(fread(head, 1, 10, f), 10);
    assert_memory_equal(head, "\x93NUMPY\x01\x00", 8);
    size_t hl = head[8] | (size_t)head[9] << 8;
    assert_int_equal((10 + hl) % 64, 0);
    char *dict = calloc(1, hl + 1);
    assert_int_equal(fread(dict, 1, hl, f), hl);
    assert_non_null(strstr(dict, "'descr': '<f8'"));
    assert_non_null(strstr(dict, "'shape': (80, 5)"));
    double v[5];
    for (int r = 0; r < 80; r++) {
        assert_int_equal(fread(v, sizeof v[0], 5, f), 5);
        for (int k = 0; k < 5; k++) assert_close(v[k], tu_csv_field(a, r, k), 1e-11, 0);
    }
    assert_int_equal(fgetc(f), EOF);
    fclose(f);
    free(dict);
    snprintf(args, sizeof args, "rm -rf %s", dir);
    assert_int_equal(system(args), 0);
    free(a);
    free(b);
}

/* The progress bar: on stderr only when it is a terminal, never with --quiet. */
static void progress_bar(void **state)
{
    (void)state;
    char *out = NULL, *err = NULL;
    assert_int_equal(tu_run("map --speeds 10:100:10 --vary b=0.1:0.6:5 --spectrum ore-low-crosslevel -o /dev/null",
                            &out, &err), 0);
    assert_string_equal(err, ""); /* stderr is a file here: silent */
    free(out);
    free(err);
    /* under a pseudo-terminal (util-linux script) the bar appears, and not with --quiet */
    char cmd[2048];
    snprintf(cmd, sizeof cmd,
             "script -qec \"%s map --speeds 10:100:10 --vary b=0.1:0.6:5 --spectrum %s/spectra/ore-low-crosslevel.spec"
             " -o /dev/null\" /dev/null", tu_bin(), tu_top());
    FILE *p = popen(cmd, "r");
    char buf[4096] = "";
    size_t n = fread(buf, 1, sizeof buf - 1, p);
    buf[n] = '\0';
    assert_int_equal(pclose(p), 0);
    assert_non_null(strstr(buf, "points/s"));
    assert_non_null(strstr(buf, "100%"));
    snprintf(cmd, sizeof cmd,
             "script -qec \"%s map --speeds 10:100:10 --spectrum %s/spectra/ore-low-crosslevel.spec -o /dev/null"
             " --quiet\" /dev/null", tu_bin(), tu_top());
    p = popen(cmd, "r");
    n = fread(buf, 1, sizeof buf - 1, p);
    buf[n] = '\0';
    assert_int_equal(pclose(p), 0);
    assert_null(strstr(buf, "points/s"));
}

static void bad_grids(void **state)
{
    (void)state;
    tu_run_fails("map --vary b=0:1:3 --spectrum ore-low-crosslevel", 2, "--speeds");
    tu_run_fails("map --speeds 10:20:10 --vary b=0.1:0.5:0 --spectrum ore-low-crosslevel", 2, "b");
    tu_run_fails("map --speeds 10:20:10 --vary b=-0.5:0.5:3 --spectrum ore-low-crosslevel", 2, "b");
    tu_run_fails("map --speeds 10:20:10 --vary mass=nan:1:3 --spectrum ore-low-crosslevel", 2, "nan");
    tu_run_fails("map --speeds 10:20:10 --vary frob=1:2:3 --spectrum ore-low-crosslevel", 2, "frob");
    tu_run_fails("map --speeds 10:20:0 --spectrum ore-low-crosslevel", 2, "STEP > 0");
    tu_run_fails("map --speeds 10:20:10 --spectrum ore-low-crosslevel --format npy", 2, "needs -o");
    tu_run_fails("map --speeds 10:20:10 --spectrum ore-low-crosslevel --format xml", 2, "--format");
}

/* --outputs: rms_phi and rms_y (and the others, in the order asked) equal
 * skytrain rms's columns for the same parameters. */
static void outputs_equal_rms(void **state)
{
    (void)state;
    char *m = tu_run_ok("map --speeds 20:80:30 --vary b=0.1:0.6:3 --spectrum ore-low-crosslevel --periodic --quiet"
                        " --outputs rms_phi,rms_y,rms_acc_wd,periodic_amp");
    const char *hdr = "speed_kmh,b_m,rms_phi,rms_y,rms_acc_wd,periodic_amp\n";
    assert_memory_equal(m, hdr, strlen(hdr));
    assert_int_equal(rows(m), 9);
    for (int r = 0; r < 9; r++) {
        double v = tu_csv_field(m, r, 0), b = tu_csv_field(m, r, 1);
        char args[256];
        snprintf(args, sizeof args, "rms --spectrum ore-low-crosslevel --periodic --speeds %g:%g:1 --b %.17g", v, v, b);
        char *ref = tu_run_ok(args);
        /* rms: speed_kmh,rms_acc,rms_phi,rms_y,rms_acc_wd,wz; 12 digits each, engines to 1e-9 */
        assert_close(tu_csv_field(m, r, 2), tu_csv_field(ref, 0, 2), 1e-9, 0);
        assert_close(tu_csv_field(m, r, 3), tu_csv_field(ref, 0, 3), 1e-9, 0);
        assert_close(tu_csv_field(m, r, 4), tu_csv_field(ref, 0, 4), 1e-9, 0);
        free(ref);
    }
    /* the short names and the npy file take the same columns */
    char *s = tu_run_ok("map --speeds 20:80:30 --vary b=0.1:0.6:3 --spectrum ore-low-crosslevel --periodic --quiet"
                        " --outputs phi,y,acc_wd,periodic_amp");
    assert_string_equal(s, m);
    free(s);
    free(m);
}

/* The --best lines of stdout: per speed, "best at V km/h: NAME = X UNIT, ...". */
static int best_line(const char *text, double v, double *lc, double *mass, double *wd, double *phi, double *y)
{
    char head[64];
    snprintf(head, sizeof head, "best at %g km/h: ", v);
    const char *p = strstr(text, head);
    if (!p) fail_msg("no '%s' in: %s", head, text);
    return sscanf(p + strlen(head), "lc = %lf m, mass = %lf kg, rms_acc_wd = %lf m/s^2, rms_phi = %lf rad, rms_y = %lf m",
                  lc, mass, wd, phi, y);
}

/* --best --limit against a brute force over skytrain rms at every grid point. */
static void best_vs_brute_force(void **state)
{
    (void)state;
    enum { NL = 11, NM = 5, NV = 3 };
    const double Y = 0.0058;   /* m: cuts the unconstrained best at 30 km/h (checked below) */
    double acc[NV][NL][NM], ys[NV][NL][NM], lcv[NL], mv[NM];
    for (int i = 0; i < NL; i++) lcv[i] = 1 + i * (6.0 - 1) / (NL - 1);
    for (int j = 0; j < NM; j++) mv[j] = 2000 + j * (6000.0 - 2000) / (NM - 1);
    for (int i = 0; i < NL; i++)
        for (int j = 0; j < NM; j++) {
            char args[256];
            snprintf(args, sizeof args, "rms --spectrum ore-low-crosslevel --speeds 30:90:30 --lc %.17g --mass %.17g",
                     lcv[i], mv[j]);
            char *ref = tu_run_ok(args);
            for (int k = 0; k < NV; k++) {
                acc[k][i][j] = tu_csv_field(ref, k, 4);
                ys[k][i][j] = tu_csv_field(ref, k, 3);
            }
            free(ref);
        }
    char dir[] = "/tmp/skytrain-map-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[512], *out = NULL, *err = NULL;
    snprintf(args, sizeof args,
             "map --speeds 30:90:30 --vary lc=1:6:11 --vary mass=2000:6000:5 --spectrum ore-low-crosslevel"
             " --outputs rms_acc_wd,rms_phi,rms_y --best --limit y=%g -o %s/m.csv", Y, dir);
    assert_int_equal(tu_run(args, &out, &err), 0);
    int moved = 0;
    for (int k = 0; k < NV; k++) {
        int bi = -1, bj = -1, fi = -1, fj = -1;
        for (int i = 0; i < NL; i++)
            for (int j = 0; j < NM; j++) {
                /* an admissible value within 1e-7 of the limit would make the answer ambiguous */
                assert_true(fabs(ys[k][i][j] / Y - 1) > 1e-7);
                if (fi < 0 || acc[k][i][j] < acc[k][fi][fj]) { fi = i; fj = j; }
                if (ys[k][i][j] <= Y && (bi < 0 || acc[k][i][j] < acc[k][bi][bj])) { bi = i; bj = j; }
            }
        assert_true(bi >= 0);
        moved += bi != fi || bj != fj;
        for (int i = 0; i < NL; i++)   /* no near tie for the best */
            for (int j = 0; j < NM; j++)
                if ((i != bi || j != bj) && ys[k][i][j] <= Y)
                    assert_true(fabs(acc[k][i][j] / acc[k][bi][bj] - 1) > 1e-7);
        double v = 30 + 30 * k, lc, mass, wd, phi, y;
        assert_int_equal(best_line(out, v, &lc, &mass, &wd, &phi, &y), 5);
        assert_close(lc, lcv[bi], 1e-12, 0);
        assert_close(mass, mv[bj], 1e-12, 0);
        assert_close(wd, acc[k][bi][bj], 1e-9, 0);   /* 12 digits printed, the engines agree to 1e-9 */
        assert_close(y, ys[k][bi][bj], 1e-9, 0);
        assert_true(y <= Y);
        /* the edge warning names exactly the axes at an end */
        char w[128];
        snprintf(w, sizeof w, "warning: at %g km/h the best point lies on the grid's edge", v);
        int edge_l = bi == 0 || bi == NL - 1, edge_m = bj == 0 || bj == NM - 1;
        const char *at = strstr(err, w);
        assert_true((at != NULL) == (edge_l || edge_m));
        if (at) {
            const char *eol = strchr(at, '\n');
            snprintf(w, sizeof w, "lc = %g m is an end", lcv[bi]);
            const char *f = strstr(at, w);
            assert_true((f && f < eol) == edge_l);
            snprintf(w, sizeof w, "mass = %g kg is an end", mv[bj]);
            f = strstr(at, w);
            assert_true((f && f < eol) == edge_m);
        }
    }
    assert_true(moved > 0);   /* the limit mattered */
    free(out);
    free(err);
    /* without -o the lines go to stderr and stdout is the map alone, the same bytes as without --best */
    char *plain = tu_run_ok("map --speeds 30:90:30 --vary lc=1:6:11 --spectrum ore-low-crosslevel --quiet");
    assert_int_equal(tu_run("map --speeds 30:90:30 --vary lc=1:6:11 --spectrum ore-low-crosslevel --quiet --best",
                            &out, &err), 0);
    assert_string_equal(out, plain);
    assert_non_null(strstr(err, "best at 30 km/h: lc = "));
    assert_non_null(strstr(err, "best at 90 km/h: lc = "));
    assert_null(strstr(err, "warning"));   /* the least rms_acc_wd lies inside 1..6 m at every speed */
    free(out);
    free(err);
    /* no admissible point at any speed: status 1, one line, the map written (file and stdout) */
    snprintf(args, sizeof args, "map --speeds 30:90:30 --vary lc=1:6:11 --spectrum ore-low-crosslevel --quiet --best"
             " --limit rms_phi=1e-6,y=1 -o %s/none.csv", dir);
    assert_int_equal(tu_run(args, &out, &err), 1);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "no grid point meets the limits (rms_phi <= 1e-06 rad, rms_y <= 1 m) at any speed"));
    assert_true(strchr(err, '\n') == err + strlen(err) - 1);
    free(out);
    free(err);
    snprintf(args, sizeof args, "%s/none.csv", dir);
    FILE *f = fopen(args, "r");
    assert_non_null(f);
    char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    assert_string_equal(buf, plain);
    assert_int_equal(tu_run("map --speeds 30:90:30 --vary lc=1:6:11 --spectrum ore-low-crosslevel --quiet --best"
                            " --limit phi=1e-6", &out, &err), 1);
    assert_string_equal(out, plain);
    assert_true(strchr(err, '\n') == err + strlen(err) - 1);
    free(out);
    free(err);
    /* a speed without an admissible point says so in its line; the others still answer: status 0 */
    assert_int_equal(tu_run("map --speeds 30:90:30 --vary lc=1:6:4 --vary damping=0.05:0.3:3 --spectrum ore-low-crosslevel"
                            " --quiet --outputs rms_phi,rms_y --best --limit phi=0.0017,y=0.005", &out, &err), 0);
    assert_int_equal(rows(out), 36);
    for (int r = 0; r < 36; r++) {   /* the map's own columns (equal to rms, above) agree: none at 30 km/h */
        int ok = tu_csv_field(out, r, 3) <= 0.0017 && tu_csv_field(out, r, 4) <= 0.005;
        if (r < 12) assert_false(ok);
        if (r == 12 + 9) assert_true(ok);   /* 60 km/h, lc 6, damping 0.05: the answer there */
    }
    assert_non_null(strstr(err, "best at 30 km/h: no grid point meets the limits (rms_phi <= 0.0017 rad, rms_y <= 0.005 m)\n"));
    assert_non_null(strstr(err, "best at 60 km/h: lc = 6 m, damping = 0.05, rms_acc_wd = "));
    free(out);
    free(err);
    /* with a figure, standard output goes out only on success: the message says so */
    snprintf(args, sizeof args, "map --speeds 30:90:30 --vary lc=1:6:11 --spectrum ore-low-crosslevel --quiet --best"
             " --limit phi=1e-6 --plot %s/m.png", dir);
    assert_int_equal(tu_run(args, &out, &err), 1);
    assert_string_equal(out, "");
    assert_non_null(strstr(err, "the map on standard output is not (give -o FILE)"));
    free(out);
    free(err);
    free(plain);
    snprintf(args, sizeof args, "rm -rf %s", dir);
    assert_int_equal(system(args), 0);
}

static void bad_outputs_and_limits(void **state)
{
    (void)state;
    const char *m = "map --speeds 10:20:10 --vary b=0.1:0.5:3 --spectrum ore-low-crosslevel";
    char a[512];
#define FAILS(extra, needle) (snprintf(a, sizeof a, "%s %s", m, extra), tu_run_fails(a, 2, needle))
    FAILS("--outputs rms_acc,swing", "unknown output 'swing' (one of rms_acc rms_acc_wd wz rms_acc_w rms_phi rms_y "
                                     "periodic_amp)");
    FAILS("--outputs ,", "names no output");
    FAILS("--outputs rms_phi,phi", "rms_phi is given twice");
    FAILS("--outputs rms_acc_w", "rms_acc_w needs --weighting");
    FAILS("--outputs periodic_amp", "periodic_amp needs --periodic");
    FAILS("--limit phi=0.05", "--limit needs --best");
    FAILS("--best --limit phi", "'phi' is not NAME=MAX");
    FAILS("--best --limit periodic_amp=1", "unknown output 'periodic_amp' (one of rms_acc rms_acc_wd wz rms_acc_w "
                                           "rms_phi rms_y)");
    FAILS("--best --limit phi=x", "--limit phi=x");
    FAILS("--best --limit phi=-1", "MAX must be >= 0");
    FAILS("--best --limit phi=1,rms_phi=2", "rms_phi is limited twice");
    FAILS("--best --limit acc_w=1", "rms_acc_w needs --weighting");
#undef FAILS
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(points_equal_rms),
        cmocka_unit_test(threads_and_npy),
        cmocka_unit_test(progress_bar),
        cmocka_unit_test(bad_grids),
        cmocka_unit_test(outputs_equal_rms),
        cmocka_unit_test(best_vs_brute_force),
        cmocka_unit_test(bad_outputs_and_limits),
    };
    return cmocka_run_group_tests_name("cli_map", tests, NULL, NULL);
}

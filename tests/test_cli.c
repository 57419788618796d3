/* The skytrain program end to end: run it, parse its CSV and JSON, check values
 * and exit statuses.  References: tests/data/core_paper.txt (scipy) and closed forms. */
#include "testutil.h"
#include <sys/stat.h>


static void params_json(void **state)
{
    (void)state;
    tu_table t = tu_load("core_paper.txt");
    const char *keys[] = {"J_B", "ratio", "omega0", "f0", "Omega", "f_exc", "eta", "y0",
                          "joint_acc", "acc_undamped", "acc_eq7", "acc_damped"};
    const char *runs[2][2] = {{"params --json", "default"}, {"params --json --b 0.1 --lc 2.5", "design"}};
    for (int r = 0; r < 2; r++) {
        char *out = tu_run_ok(runs[r][0]);
        /* exactly these keys: count the colons */
        int colons = 0;
        for (char *p = out; *p; p++) colons += *p == ':';
        assert_int_equal(colons, 12);
        for (size_t k = 0; k < 12; k++) {
            char key[64];
            snprintf(key, sizeof key, "%s.%s", runs[r][1], keys[k]);
            /* printed with 15 significant digits: 1e-14 relative; eq. (6) and the
             * damped amplitude carry ~1e3 ε of cancellation */
            assert_close(tu_json_number(out, keys[k]), tu_lookup(&t, key), 1e-14 + 1e3 * EPS, 0);
        }
        free(out);
    }
    tu_table_free(&t);
}

static void params_sources(void **state)
{
    (void)state;
    /* speed units, config file, command line over config */
    char *out = tu_run_ok("params --json --speed 13.888888888888889m/s");
    assert_close(tu_json_number(out, "Omega"), 2 * M_PI * 13.888888888888889 / 2, 1e-14, 0);
    free(out);
    char *ini = tu_write_temp("[cabin]\nb = 0.1\nlc = 2.5\nspeed = 36\n", ".ini");
    char args[512];
    snprintf(args, sizeof args, "params --json --config %s", ini);
    out = tu_run_ok(args);
    assert_close(tu_json_number(out, "ratio"), 10000.0 / 41250.0, 1e-14, 0);
    assert_close(tu_json_number(out, "f_exc"), 10.0 / 2.0, 1e-14, 0);
    free(out);
    snprintf(args, sizeof args, "params --json --config %s --lc 2 --speed 72", ini);
    out = tu_run_ok(args);
    assert_close(tu_json_number(out, "ratio"), 1.0 / 3.0, 1e-14, 0);
    assert_close(tu_json_number(out, "f_exc"), 20.0 / 2.0, 1e-14, 0);
    free(out);
    unlink(ini);
    free(ini);
    ini = tu_write_temp("mass = 5000\nwheels = 4\n", ".ini");
    snprintf(args, sizeof args, "params --config %s", ini);
    tu_run_fails(args, 2, ":2: unknown key 'wheels'");
    unlink(ini);
    free(ini);
    tu_run_fails("params --config /nonexistent.ini", 2, "/nonexistent.ini");
}

static void bad_usage(void **state)
{
    (void)state;
    const struct { const char *args, *needle; } cases[] = {
        {"params --mass -5", "mass"},        {"params --mass 0", "mass"},
        {"params --inertia -1", "inertia"},  {"params --lc 0", "lc"},
        {"params --a 0", "a (half"},         {"params --b -0.1", "b (roll"},
        {"params --speed -3", "speed"},      {"params --wavelength 0", "wavelength"},
        {"params --amplitude -1", "amplitude"}, {"params --damping -0.1", "damping"},
        {"params --gravity 0", "gravity"},   {"params --mass nan", "--mass"},
        {"params --mass 1e999", "--mass"},   {"params --speed 10mph", "--speed"},
        {"params --bogus", "unknown option '--bogus'"}, {"params --mass", "needs a value"},
        {"params extra", "unexpected argument 'extra'"},
        {"frobnicate", "unknown command 'frobnicate'"},
        {"resonance --points 0", "--points"}, {"resonance --ratios 0,2", "[0, 1]"},
        {"resonance --eta-min 5 --eta-max 1", "--eta-max"}, {"resonance --log", "--log needs"},
        {"freqresp --input z", "--input must be y or beta"}, {"freqresp --output speed", "--output"},
        {"freqresp --fmin 10 --fmax 1", "--fmax"}, {"freqresp --b 0", "b > 0"},
        {"simulate --dt 0", "--dt"}, {"simulate --dt -1", "--dt"}, {"simulate --duration 1e9 --dt 1e-3", "steps"},
        {"simulate --b 0", "b > 0"}, {"modes --b 0", "b > 0"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) tu_run_fails(cases[i].args, 2, cases[i].needle);
    tu_run_fails("", 2, "missing COMMAND");
    tu_run_fails("simulate --dt 1 --duration 0.5", 2, "at least one step");
    tu_run_fails("params --config /tmp", 2, "not a regular file");
    tu_run_fails("params --config a.ini --config b.ini", 2, "--config given twice");
    tu_run_fails("freqresp --fmax 1e308", 2, "--fmax must be <= 1e6");
}

static void help_and_version(void **state)
{
    (void)state;
    const char *cmds[] = {"params", "resonance", "freqresp", "modes", "simulate", "paper"};
    for (int i = 0; i < 6; i++) {
        char args[64];
        snprintf(args, sizeof args, "%s --help", cmds[i]);
        char *out = tu_run_ok(args);
        assert_non_null(strstr(out, "Usage: skytrain"));
        assert_non_null(strstr(out, "Example:"));
        assert_non_null(strstr(out, "--config FILE"));
        free(out);
    }
    char *out = tu_run_ok("--version");
    assert_non_null(strstr(out, sky_version()));
    free(out);
    out = tu_run_ok("--help");
    for (int i = 0; i < 6; i++) assert_non_null(strstr(out, cmds[i]));
    free(out);
}

static void resonance_csv(void **state)
{
    (void)state;
    char *out = tu_run_ok("resonance --ratios 0,1/3,1 --eta-min 0 --eta-max 3 --points 4");
    /* η = 0, 1, 2, 3: eq. (6) by hand; η = 1 is the undamped resonance */
    const char *want =
        "eta,ratio_0,ratio_0.3333333333,ratio_1\n"
        "0,1,1,1\n"
        "1,inf,inf,1\n";
    assert_memory_equal(out, want, strlen(want));
    double eta, r0, r3, r1;
    char *l3 = strstr(out, "\n2,") + 1;
    assert_int_equal(sscanf(l3, "%lf,%lf,%lf,%lf", &eta, &r0, &r3, &r1), 4);
    assert_close(r0, 1.0 / (1 - 4.0), 1e-11, 0);
    assert_close(r3, (1 - 4.0 / 3) / (1 - 4.0), 1e-11, 0);
    assert_true(r1 == 1.0);
    free(out);
}

static void freqresp_csv(void **state)
{
    (void)state;
    /* undamped, at the paper's Ω = 43.633 rad/s = 6.944 Hz: acc/y = −Ω² eq6 */
    char *out = tu_run_ok("freqresp --damping 0 --fmin 6.944444444444444 --fmax 7 --points 2");
    assert_memory_equal(out, "f_hz,omega,eta,re,im,mag,phase_deg\n", strlen("f_hz,omega,eta,re,im,mag,phase_deg\n"));
    double f, w, eta, re, im, mag, ph;
    assert_int_equal(sscanf(strchr(out, '\n') + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &f, &w, &eta, &re, &im, &mag, &ph), 7);
    double W = 2 * M_PI * 50 / 3.6 / 2, w0 = sqrt(5000 * 9.81 * 2 / 30000.0), e = W / w0;
    assert_close(w, W, 1e-11, 0);
    assert_close(eta, e, 1e-11, 0);
    assert_close(re, -W * W * (1 - e * e / 3) / (1 - e * e), 1e-10, 0);
    assert_close(im, 0, 0, 1e-12);
    assert_close(mag, fabs(re), 1e-11, 0);
    assert_close(fabs(ph), 180, 1e-11, 0);
    free(out);
    /* log spacing hits both ends; phi response from beta */
    out = tu_run_ok("freqresp --log --fmin 0.01 --fmax 100 --points 5 --input beta --output phi");
    int rows = 0;
    for (char *p = out; *p; p++) rows += *p == '\n';
    assert_int_equal(rows, 6);
    assert_non_null(strstr(out, "\n0.01,"));
    assert_non_null(strstr(out, "\n0.1,"));
    assert_non_null(strstr(out, "\n100,"));
    free(out);
}

static void modes_json(void **state)
{
    (void)state;
    char *out = tu_run_ok("modes --json");
    char *cab = strstr(out, "\"cabin_modes\"");
    assert_non_null(strstr(out, "{\"modes\": ["));
    assert_non_null(cab);
    int n1 = 0, n2 = 0;
    for (char *p = out; p < cab; p++) n1 += strncmp(p, "\"zeta\"", 6) == 0;
    for (char *p = cab; *p; p++) n2 += strncmp(p, "\"zeta\"", 6) == 0;
    assert_int_equal(n1, 4);
    assert_int_equal(n2, 2);
    double w0 = sqrt(5000 * 9.81 * 2 / 30000.0);
    assert_close(tu_json_number(out, "re"), -0.2 * w0, 1e-13, 0);
    assert_close(tu_json_number(out, "im"), w0 * sqrt(1 - 0.04), 1e-13, 0);
    assert_close(tu_json_number(out, "zeta"), 0.2, 1e-13, 0);
    assert_close(tu_json_number(cab, "omega_n"), w0, 1e-13, 0);
    free(out);
    /* D = 1e8: the slow cabin root −ω0/(D + √(D²−1)) = −9.04e-9 1/s (the form
     * without cancellation), first by |λ| in both lists; was printed as 0
     * (issue 11).  JSON has 15 digits: 1e-13 relative. */
    out = tu_run_ok("modes --damping 1e8 --json");
    double slow = -w0 / (1e8 + sqrt(1e16 - 1));
    assert_close(tu_json_number(out, "re"), slow, 1e-13, 0);
    cab = strstr(out, "\"cabin_modes\"");
    assert_non_null(cab);
    assert_close(tu_json_number(cab, "re"), slow, 1e-13, 0);
    free(out);
}

static void simulate_outputs(void **state)
{
    (void)state;
    char *out = tu_run_ok("simulate --duration 40 --dt 1e-4 --json");
    sky_params p = sky_params_default();
    sky_derived d;
    sky_derive(&p, &d, NULL);
    /* the last 10 % of 40 s is steady to 1e-5; sampling at 1e-4 s costs <= 2.4e-6 */
    assert_close(tu_json_number(out, "steady_amplitude"), sky_acc_damped(&d), 5e-6, 0);
    assert_true(tu_json_number(out, "peak") >= tu_json_number(out, "steady_amplitude"));
    assert_true(tu_json_number(out, "steps") == 400000);
    free(out);
    out = tu_run_ok("simulate --duration 0.01 --dt 0.001");
    const char *head = "t_s,phi_rad,phidot_radps,y_m,ydot_mps,ay\n0,0,0,0.003,0,";
    assert_memory_equal(out, head, strlen(head));
    int rows = 0;
    for (char *q = out; *q; q++) rows += *q == '\n';
    assert_int_equal(rows, 12);
    free(out);
}

static void outputs_are_atomic(void **state)
{
    (void)state;
    char dir[] = "/tmp/skytrain-cli-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[512], path[300];
    snprintf(path, sizeof path, "%s/p.json", dir);
    snprintf(args, sizeof args, "params --json -o %s", path);
    char *out = tu_run_ok(args);
    assert_string_equal(out, "");
    free(out);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_true(st.st_size > 100);
    snprintf(args, sizeof args, "params -o %s/missing/p.txt", dir);
    tu_run_fails(args, 1, "missing/p.txt");
    /* a bad --plot name is refused before anything is computed or written */
    snprintf(args, sizeof args, "resonance --points 3 -o %s/r.csv --plot %s/r.gif", dir, dir);
    tu_run_fails(args, 2, ".gif");
    snprintf(path, sizeof path, "%s/r.gif", dir);
    assert_int_equal(stat(path, &st), -1);
    snprintf(path, sizeof path, "%s/r.csv", dir);
    assert_int_equal(stat(path, &st), -1);
    snprintf(args, sizeof args, "resonance --points 3 -o %s/r.csv --plot %s/nodir/r.png", dir, dir);
    tu_run_fails(args, 1, "does not exist");
    assert_int_equal(stat(path, &st), -1);
    snprintf(args, sizeof args, "resonance --points 3 -o %s/same.png --plot %s/same.png", dir, dir);
    tu_run_fails(args, 2, "same file");
    /* two names of one file (a hard link, a symbolic link): the same file too,
     * found by st_dev/st_ino (the names differ as strings); both stay as they were */
    char ha[100], hb[100], hs[100];
    snprintf(ha, sizeof ha, "%s/h.png", dir);
    snprintf(hb, sizeof hb, "%s/hard.png", dir);
    snprintf(hs, sizeof hs, "%s/soft.png", dir);
    FILE *hf = fopen(ha, "w");
    fputs("old", hf);
    fclose(hf);
    assert_int_equal(link(ha, hb), 0);
    assert_int_equal(symlink(ha, hs), 0);
    snprintf(args, sizeof args, "resonance --points 3 -o %s --plot %s", hb, ha);
    tu_run_fails(args, 2, "name the same file");
    snprintf(args, sizeof args, "resonance --points 3 -o %s --plot %s", ha, hs);
    tu_run_fails(args, 2, "name the same file");
    char *old_h = tu_read_file(ha, NULL);
    assert_string_equal(old_h, "old");
    free(old_h);
    unlink(ha); unlink(hb); unlink(hs);
    /* a device is written in place, not replaced */
    out = tu_run_ok("params -o /dev/null");
    free(out);
    assert_int_equal(stat("/dev/null", &st), 0);
    assert_true(S_ISCHR(st.st_mode));
    /* a symbolic link: its target is replaced, the link kept */
    char target[300], link[300];
    snprintf(target, sizeof target, "%s/target.json", dir);
    snprintf(link, sizeof link, "%s/link.json", dir);
    FILE *tf = fopen(target, "w");
    fputs("old", tf);
    fclose(tf);
    assert_int_equal(symlink(target, link), 0);
    snprintf(args, sizeof args, "params --json -o %s", link);
    out = tu_run_ok(args);
    free(out);
    struct stat lst;
    assert_int_equal(lstat(link, &lst), 0);
    assert_true(S_ISLNK(lst.st_mode));
    assert_int_equal(stat(target, &st), 0);
    assert_true(st.st_size > 100);
    /* paper writes its figures */
    snprintf(args, sizeof args, "paper --outdir %s/fig", dir);
    out = tu_run_ok(args);
    assert_non_null(strstr(out, "acc_cg"));
    assert_non_null(strstr(out, "design_acc_cg"));
    free(out);
    const char *figs[] = {"fig4-resonance.png", "fig4-resonance.svg", "fig5-simulation.png", "fig5-simulation.svg"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/fig/%s", dir, figs[i]);
        FILE *f = fopen(path, "rb");
        if (!f) fail_msg("paper did not write %s", path);
        unsigned char head[8] = {0};
        assert_true(fread(head, 1, 8, f) == 8);
        fclose(f);
        if (i % 2 == 0) assert_memory_equal(head, "\x89PNG\r\n\x1a\n", 8);
        else assert_true(strstr((char *)head, "<") != NULL);
    }
    snprintf(args, sizeof args, "rm -rf %s", dir);
    assert_int_equal(system(args), 0);
}

static void paper_csv(void **state)
{
    (void)state;
    char *out = tu_run_ok("paper --csv --outdir /tmp/skytrain-paper-csv");
    const char *hdr = "quantity,unit,paper,undamped,damped,undamped_vs_paper_pct,damped_vs_undamped_pct\n";
    assert_memory_equal(out, hdr, strlen(hdr));
    /* the undamped CG acceleration is the paper's 1.9 to its printed digit */
    char *row = strstr(out, "\nacc_cg,m/s^2,");
    assert_non_null(row);
    double paper, und, dmp;
    assert_int_equal(sscanf(row + 14, "%lf,%lf,%lf", &paper, &und, &dmp), 3);
    assert_true(paper == 1.9);
    assert_close(und, 1.9, 0, 0.05);
    assert_true(dmp > und);
    free(out);
    assert_int_equal(system("rm -rf /tmp/skytrain-paper-csv"), 0);
}

/* Issue 12: --speeds took only FROM:TO:STEP, --vary only NAME=FROM:TO:COUNT.
 * A single value and a list give the same rows as a range through those
 * speeds (every speed is evaluated on its own, so the digits agree). */
static void speed_and_vary_lists(void **state)
{
    (void)state;
    char *range = tu_run_ok("rms --spectrum ore-low-crosslevel --speeds 10:80:10");
    char *one = tu_run_ok("rms --spectrum ore-low-crosslevel --speeds 50");
    char *list = tu_run_ok("rms --spectrum ore-low-crosslevel --speeds 10,50,80");
    /* rows 1, 5, 8 of the range are 10, 50 and 80 km/h */
    const char *rows[8];
    char *p = strchr(range, '\n') + 1;
    for (int i = 0; i < 8; i++) { rows[i] = p; p = strchr(p, '\n') + 1; }
    char want[4096];
    int hl = (int)(strchr(range, '\n') + 1 - range);
    snprintf(want, sizeof want, "%.*s%.*s", hl, range, (int)(rows[5] - rows[4]), rows[4]);
    assert_string_equal(one, want);
    snprintf(want, sizeof want, "%.*s%.*s%.*s%.*s", hl, range, (int)(rows[1] - rows[0]), rows[0],
             (int)(rows[5] - rows[4]), rows[4], (int)(p - rows[7]), rows[7]);
    assert_string_equal(list, want);
    free(range);
    free(one);
    free(list);
    /* map: a list of speeds and of lc equals the evenly spaced grid with the same values */
    char *grid = tu_run_ok("map --spectrum ore-low-crosslevel --speeds 50:60:10 --vary lc=2:3:3 --quiet");
    char *lists = tu_run_ok("map --spectrum ore-low-crosslevel --speeds 50,60 --vary lc=2,2.5,3 --quiet");
    assert_string_equal(lists, grid);
    assert_non_null(strstr(lists, "\n60,2.5,"));
    /* one value of a design parameter is a grid of one: the grid's row */
    char *single = tu_run_ok("map --spectrum ore-low-crosslevel --speeds 50 --vary lc=2.5 --quiet");
    const char *row = strstr(grid, "\n50,2.5,") + 1;
    snprintf(want, sizeof want, "%.*s%.*s", (int)(strchr(grid, '\n') + 1 - grid), grid,
             (int)(strchr(row, '\n') + 1 - row), row);
    assert_string_equal(single, want);
    free(single);
    free(grid);
    free(lists);
    /* a STEP that misses TO ends before it: a note says so; a range that lands says nothing */
    char *out, *err;
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --speeds 10:100:20", &out, &err), 0);
    assert_string_equal(err, "skytrain: rms: note: --speeds 10:100:20 ends at 90 km/h: 100 is not a whole number of "
                             "steps from 10\n");
    assert_non_null(strstr(out, "\n90,"));
    assert_null(strstr(out, "\n100,"));
    free(out);
    free(err);
    assert_int_equal(tu_run("rms --spectrum ore-low-crosslevel --speeds 0:0.3:0.1", &out, &err), 0);
    assert_string_equal(err, "");
    free(out);
    free(err);
    /* 2:3:1 would be lc = 2 alone: refused, saying so */
    tu_run_fails("map --spectrum ore-low-crosslevel --speeds 50 --vary lc=2:3:1", 2,
                 "COUNT 1 gives only FROM = 2, not TO = 3");
}

/* Issue 12: from any directory but the source tree's top, every spectrum
 * example failed ("spectrum 'ore-low-crosslevel' not found").  Run the built
 * program from a scratch directory, without SKYTRAIN_SPECTRA: it finds the
 * source tree's spectra/ beside build/bin; a name it cannot find lists every
 * place it looked. */
static void spectra_found_anywhere(void **state)
{
    (void)state;
    char *bin = realpath(tu_bin(), NULL), *top = realpath(tu_top(), NULL), *cwd = getcwd(NULL, 0);
    assert_non_null(bin);
    assert_non_null(top);
    char *here = tu_run_ok("spectrum show ore-low-crosslevel --points 5");
    char *saved_bin = getenv("SKYTRAIN_BIN") ? strdup(getenv("SKYTRAIN_BIN")) : NULL;
    char *saved_spectra = getenv("SKYTRAIN_SPECTRA") ? strdup(getenv("SKYTRAIN_SPECTRA")) : NULL;
    setenv("SKYTRAIN_BIN", bin, 1);
    unsetenv("SKYTRAIN_SPECTRA");
    char dir[] = "/tmp/skytrain-cwd-XXXXXX";
    assert_non_null(mkdtemp(dir));
    assert_int_equal(chdir(dir), 0);
    char *out, *err;
    int st = tu_run("spectrum show ore-low-crosslevel --points 5", &out, &err);
    int st_rms = tu_run("rms --spectrum ore-low-crosslevel --speeds 50", NULL, NULL);
    /* the shipped models too, beside the spectra (models/ for spectra/) */
    int st_model = tu_run("params --model meisinger-cabin", NULL, NULL);
    char *err4;
    int st_model_missing = tu_run("params --model no-such-model", NULL, &err4);
    char *err2;
    int st_missing = tu_run("spectrum show no-such-spectrum", NULL, &err2);
    setenv("SKYTRAIN_SPECTRA", "/nonexistent/spectra", 1);
    char *err3;
    int st_env = tu_run("spectrum show no-such-spectrum", NULL, &err3);
    assert_int_equal(chdir(cwd), 0);
    rmdir(dir);
    if (saved_bin) setenv("SKYTRAIN_BIN", saved_bin, 1); else unsetenv("SKYTRAIN_BIN");
    if (saved_spectra) setenv("SKYTRAIN_SPECTRA", saved_spectra, 1); else unsetenv("SKYTRAIN_SPECTRA");
    if (st != 0) fail_msg("spectrum show from %s: exit %d: %s", dir, st, err);
    assert_string_equal(out, here);
    assert_int_equal(st_rms, 0);
    assert_int_equal(st_model, 0);
    assert_int_equal(st_model_missing, 2);
    {
        char want[8192];
        snprintf(want, sizeof want, "in: models, %s/models, ", top);
        if (!strstr(err4, want)) fail_msg("the models looked in: %s", err4);
    }
    free(err4);
    /* the places, in order: ./spectra, the source tree beside build/bin, the
     * installed layout beside it, the compiled-in PREFIX */
    char want[8192], bindir[4096];
    snprintf(bindir, sizeof bindir, "%s", bin);
    *strrchr(bindir, '/') = '\0';          /* TOP/build/bin */
    *strrchr(bindir, '/') = '\0';          /* TOP/build     */
    snprintf(want, sizeof want,
             "skytrain: spectrum: spectrum 'no-such-spectrum' not found (looked for no-such-spectrum.spec in: "
             "./spectra, %s/spectra, %s/share/skytrain/spectra, %s/spectra); ", top, bindir, SKYTRAIN_DATADIR);
    assert_int_equal(st_missing, 2);
    if (strncmp(err2, want, strlen(want)) != 0) fail_msg("stderr\n  %s\nwanted it to begin\n  %s", err2, want);
    assert_int_equal(st_env, 2);
    assert_non_null(strstr(err3, "in: /nonexistent/spectra, ./spectra, "));
    free(out); free(err); free(err2); free(err3); free(here);
    free(saved_bin); free(saved_spectra); free(bin); free(top); free(cwd);
}

/* Issue 12: `params -mass 8000` said "unknown option 'params'". */
static void wrong_token_named(void **state)
{
    (void)state;
    tu_run_fails("params -mass 8000", 2, "unknown option '-m' in '-mass': a long option takes two dashes, --mass");
    tu_run_fails("params --b 0.1 -lc 3", 2, "unknown option '-l' in '-lc'");
    tu_run_fails("params -z", 2, "unknown option '-z' (see");
    tu_run_fails("params -xyz", 2, "unknown option '-x' in '-xyz' (see");
    tu_run_fails("rms -speeds 50", 2, "unknown option '-s' in '-speeds': a long option takes two dashes, --speeds");
    tu_run_fails("comfort -fs 200 x.csv", 2, "unknown option '-f' in '-fs'");
    tu_run_fails("params --json=yes", 2, "option '--json' takes no value (got '--json=yes'");
    tu_run_fails("params --help=1", 2, "option '--help' takes no value");
    tu_run_fails("params --bogus", 2, "unknown option '--bogus'");
}

/* Issue 12: comfort refused simulate's CSV ("the first column must be t_s"):
 * the program's own time series are valid inputs of comfort. */
static void comfort_reads_simulate(void **state)
{
    (void)state;
    char path[] = "/tmp/skytrain-sim-XXXXXX.csv", ypath[] = "/tmp/skytrain-simy-XXXXXX.csv";
    int fd = mkstemps(path, 4);
    assert_true(fd >= 0);
    close(fd);
    char args[600];
    snprintf(args, sizeof args, "simulate --duration 20 -o %s", path);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "comfort %s --json", path);
    char *rep = tu_run_ok(args);
    assert_non_null(strstr(rep, "\"weighting_y\": \"wd\""));
    assert_non_null(strstr(rep, "\"rms_w_x\": null"));
    /* it is the ay column that comfort read: the same figures from t_s and ay alone */
    char *csv = tu_read_file(path, NULL);
    fd = mkstemps(ypath, 4);
    FILE *f = fdopen(fd, "w");
    fputs("t_s,ay\n", f);
    for (char *line = strchr(csv, '\n') + 1; *line;) {
        char *nl = strchr(line, '\n');
        char *last = nl;
        while (last[-1] != ',') last--;
        fprintf(f, "%.*s,%.*s\n", (int)strcspn(line, ","), line, (int)(nl - last), last);
        line = nl + 1;
    }
    fclose(f);
    snprintf(args, sizeof args, "comfort %s --json", ypath);
    char *rep_y = tu_run_ok(args);
    double a = tu_json_number(rep, "rms_w_y"), b = tu_json_number(rep_y, "rms_w_y");
    assert_true(a > 0 && a == b);
    assert_true(tu_json_number(rep, "a95_y") == tu_json_number(rep_y, "a95_y"));
    free(rep);
    free(rep_y);
    free(csv);
    unlink(ypath);
    /* simulate --track writes t_s, ay first as well; at 36 km/h over 0.25 m
     * it samples at exactly 200 Hz, the Wd filter's least rate, which comfort
     * reads back from the printed times as 199.99999999999997 Hz (and refused) */
    char track[] = "/tmp/skytrain-trk-XXXXXX.csv";
    fd = mkstemps(track, 4);
    close(fd);
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 500 --dx 0.25 --seed 3 -o %s", track);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "simulate --track %s --speed 36 -o %s", track, path);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "comfort %s --json", path);
    rep = tu_run_ok(args);
    assert_true(tu_json_number(rep, "rms_w_y") > 0);
    free(rep);
    unlink(track);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(params_json),      cmocka_unit_test(params_sources),
        cmocka_unit_test(bad_usage),        cmocka_unit_test(help_and_version),
        cmocka_unit_test(resonance_csv),    cmocka_unit_test(freqresp_csv),
        cmocka_unit_test(modes_json),       cmocka_unit_test(simulate_outputs),
        cmocka_unit_test(outputs_are_atomic), cmocka_unit_test(paper_csv),
        cmocka_unit_test(speed_and_vary_lists), cmocka_unit_test(spectra_found_anywhere),
        cmocka_unit_test(wrong_token_named), cmocka_unit_test(comfort_reads_simulate),
    };
    return cmocka_run_group_tests_name("cli", tests, NULL, NULL);
}

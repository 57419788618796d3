/* The allocation-failure sweep (issue 6).  Every resource the library asks
 * for itself — memory through its one door (sky_malloc and friends, FFTW's
 * arrays through sky_fftw_malloc), FFTW plans, threads, getline's line
 * buffers — first consults a fault hook (src/error.c).  For each main path
 * this test arms the hook to fail the k-th request, for k = 1, 2, … until a
 * run completes without the failure being reached, and asserts for every k:
 *   - the call returns SKY_ENOMEM with a message, or (where the library
 *     degrades on purpose: a worker thread that cannot be started) SKY_OK
 *     with a result identical bit for bit to the unfailed run;
 *   - no output file and no temporary file is left when it failed;
 *   - everything it had is freed: under `make sanitize` (ASan + LSan) and
 *     `make valgrind` a leak on any of these error paths fails the run.
 * In a build with -DSKY_FAULT_INJECTION (make sanitize) the program itself
 * is swept too (psd, track, rms, map): SKY_FAULT_ALLOC=k makes its k-th
 * request fail, and each run must exit 1 with one "out of memory" line, or
 * succeed with the same bytes, and leave no output or temporary file.  The
 * comfort command reads its file twice, a request per line, so its sweep
 * (4046 requests) runs in process only.
 *
 * What it cannot reach: allocations inside FFTW's planner and LAPACK/OpenBLAS
 * (they abort or return their own codes), PLplot's, and libgomp's. */
#include "testutil.h"
#include "../src/internal.h"
#include <dirent.h>
#include <sys/stat.h>

typedef struct sweep_case {
    const char *name;
    int (*run)(void *ctx, sky_error *e);   /* the path, from scratch          */
    int (*same)(void *ctx);                /* result equals the reference?    */
    void (*reset)(void *ctx);              /* undo a successful run's effects */
    const char *outdir;                    /* must be empty after a failure   */
    void *ctx;
} sweep_case;

static size_t dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    size_t n = 0;
    for (struct dirent *de; (de = readdir(d));)
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* Sweep k = 1 … until the k-th request is never reached; returns the number
 * of requests of the clean run (every one of them was failed once). */
static long sweep(const sweep_case *c)
{
    /* memcheck runs ~50× slower: there every k up to 64, then every 61st
     * (the sanitizer build, make sanitize, sweeps every k) */
    long stride = getenv("SKYTRAIN_UNDER_VALGRIND") ? 61 : 1;
    long k = 1, degraded = 0, total = 0;
    for (;; k += k < 64 ? 1 : stride) {
        sky_error e;
        sky_error_clear(&e);
        sky_fault_arm(k);
        int rc = c->run(c->ctx, &e);
        int fired = sky_fault_fired();
        long seen = sky_fault_count();
        sky_fault_arm(0);
        if (!fired) {
            if (rc != SKY_OK) fail_msg("%s: fails without a fault (k=%ld): %s", c->name, k, e.msg);
            assert_true(seen < k);
            total = seen;
            if (c->same && !c->same(c->ctx)) fail_msg("%s: clean run differs from the reference", c->name);
            if (c->reset) c->reset(c->ctx);
            break;
        }
        if (rc == SKY_OK) {   /* degraded on purpose: must be the same result */
            degraded++;
            if (!c->same || !c->same(c->ctx))
                fail_msg("%s: request %ld failed, the call succeeded, but the result differs", c->name, k);
            if (c->reset) c->reset(c->ctx);
            continue;
        }
        if (rc != SKY_ENOMEM)
            fail_msg("%s: request %ld failed: code %d (%s) instead of SKY_ENOMEM: %s", c->name, k, rc,
                     sky_strerror(rc), e.msg);
        if (e.code != SKY_ENOMEM || e.msg[0] == '\0')
            fail_msg("%s: request %ld: error not recorded (code %d, '%s')", c->name, k, e.code, e.msg);
        if (c->outdir && dir_entries(c->outdir) != 0)
            fail_msg("%s: request %ld failed but %s is not empty", c->name, k, c->outdir);
    }
    print_message("  %-28s %5ld requests swept, %ld degraded gracefully\n", c->name, total, degraded);
    /* the path asked for something (libinih parses in a fixed stack buffer,
     * so loading an INI file asks for nothing at all: allowed by name) */
    if (strcmp(c->name, "INI config") != 0) assert_true(total > 0);
    return total;
}

/* ------------------------------------------------------------ fixtures */
static char tmpdir[64], outdir[96], profile_path[128], accel_path[128], ini_path[128], table_path[128];

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static int setup(void **state)
{
    (void)state;
    strcpy(tmpdir, "/tmp/skytrain-faults.XXXXXX");
    if (!mkdtemp(tmpdir)) return -1;
    snprintf(outdir, sizeof outdir, "%s/out", tmpdir);
    mkdir(outdir, 0755);
    /* a profile of 1500 rows (so the column arrays grow past 1024) */
    snprintf(profile_path, sizeof profile_path, "%s/profile.csv", tmpdir);
    FILE *f = fopen(profile_path, "w");
    fputs("# a test profile\nx_m,left_mm,right [m]\n", f);
    for (int i = 0; i < 1500; i++) fprintf(f, "%.2f,%.6f,%.9f\n", 0.25 * i, sin(0.1 * i), 1e-3 * cos(0.07 * i));
    fclose(f);
    /* 10 s of three-axis acceleration at 200 Hz */
    snprintf(accel_path, sizeof accel_path, "%s/accel.csv", tmpdir);
    f = fopen(accel_path, "w");
    fputs("t_s,ax,ay,az\n", f);
    for (int i = 0; i < 2000; i++)
        fprintf(f, "%.3f,%.6f,%.6f,%.6f\n", i / 200.0, 0.1 * sin(i * 0.05), 0.2 * sin(i * 0.11), 0.3 * cos(i * 0.03));
    fclose(f);
    snprintf(ini_path, sizeof ini_path, "%s/cabin.ini", tmpdir);
    write_file(ini_path, "[cabin]\nmass = 5000\ninertia = 6000 ; kg m^2\nb = 0.3\nspeed = 40 km/h\n");
    snprintf(table_path, sizeof table_path, "%s/table.csv", tmpdir);
    write_file(table_path, "n_cpm,crosslevel_psd_m2_per_cpm\n0.01,1e-5\n0.05,2e-6\n0.1,5e-7\n0.5,1e-8\n1,1e-9\n");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static sky_spectrum *load_spectrum(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/spectra/%s.spec", tu_top(), name);
    sky_spectrum *s;
    sky_error e;
    if (sky_spectrum_load(path, &s, &e)) fail_msg("%s", e.msg);
    return s;
}

/* -------------------------------------------------------------- parsers */
static int run_spec(void *ctx, sky_error *e)
{
    (void)ctx;
    char path[512];
    snprintf(path, sizeof path, "%s/spectra/ore-low-crosslevel.spec", tu_top());
    sky_spectrum *s;
    int rc = sky_spectrum_load(path, &s, e);
    if (!rc) sky_spectrum_destroy(s);
    return rc;
}

static int run_table(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_spectrum *s;
    int rc = sky_spectrum_load_csv(table_path, 1, SKY_Q_CROSSLEVEL, &s, e);
    if (!rc) sky_spectrum_destroy(s);
    return rc;
}

static int run_profile(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_profile *p;
    int rc = sky_profile_read(profile_path, &p, e);
    if (!rc) sky_profile_destroy(p);
    return rc;
}

static int run_profile_stream(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_profile_reader *r;
    int rc = sky_profile_open(profile_path, &r, e);
    if (rc) return rc;
    double a[100], b[100], *cols[2] = {a, b};
    for (size_t got = 1; got && !rc;) rc = sky_profile_next(r, cols, 100, &got, e);
    sky_profile_close(r);
    return rc;
}

static int run_config(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_params p = sky_params_default();
    return sky_config_load(ini_path, &p, e);
}

static int run_accel(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_comfort_report *r;
    int rc = sky_comfort_file(accel_path, 0, &r, e);
    if (!rc) sky_comfort_report_destroy(r);
    return rc;
}

static void test_parsers(void **state)
{
    (void)state;
    sweep_case cases[] = {
        {"spectrum file (.spec)", run_spec, NULL, NULL, NULL, NULL},
        {"tabulated PSD (CSV)", run_table, NULL, NULL, NULL, NULL},
        {"profile, whole", run_profile, NULL, NULL, NULL, NULL},
        {"profile, streamed", run_profile_stream, NULL, NULL, NULL, NULL},
        {"INI config", run_config, NULL, NULL, NULL, NULL},
        {"acceleration CSV + EN 12299", run_accel, NULL, NULL, NULL, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) sweep(&cases[i]);
}

/* ---------------------------------------------------------------- Welch */
typedef struct welch_ctx {
    double *x;
    size_t n;
    sky_welch_config cfg;
    double ref[513], psd[513];
} welch_ctx;

static int run_welch_plan(void *ctx, sky_error *e)
{
    welch_ctx *w = ctx;
    sky_welch_plan *p;
    int rc = sky_welch_plan_create(&w->cfg, &p, e);
    sky_welch_plan_destroy(p);
    return rc;
}

static int run_welch_stream(void *ctx, sky_error *e)
{
    welch_ctx *w = ctx;
    sky_welch_plan *p;
    sky_welch *est = NULL;
    int rc = sky_welch_plan_create(&w->cfg, &p, e);
    if (!rc) rc = sky_welch_create(p, &est, e);
    for (size_t i = 0; !rc && i < w->n; i += 7000)
        rc = sky_welch_push(est, w->x + i, w->n - i < 7000 ? w->n - i : 7000, e);
    if (!rc) rc = sky_welch_result(est, w->psd, e);
    sky_welch_destroy(est);
    sky_welch_plan_destroy(p);
    return rc;
}

static int run_welch_threads(void *ctx, sky_error *e)
{
    welch_ctx *w = ctx;
    return sky_welch_estimate(&w->cfg, w->x, w->n, w->psd, e);
}

static int welch_same(void *ctx)
{
    welch_ctx *w = ctx;
    return memcmp(w->psd, w->ref, sizeof w->ref) == 0;
}

static void test_welch(void **state)
{
    (void)state;
    static welch_ctx w;
    w.n = 300000;
    w.x = malloc(w.n * sizeof *w.x);
    for (size_t i = 0; i < w.n; i++) w.x[i] = sin(0.01 * (double)i) + 0.1 * cos(0.37 * (double)i);
    w.cfg = sky_welch_default();
    w.cfg.nperseg = 1024;
    w.cfg.noverlap = 512;
    w.cfg.fs = 4.0;
    sky_error e;
    /* reference: the serial path of the streaming estimator (same bits as
     * the threaded one, as tests/test_welch.c establishes) */
    assert_int_equal(run_welch_stream(&w, &e), SKY_OK);
    memcpy(w.ref, w.psd, sizeof w.ref);
    setenv("SKYTRAIN_THREADS", "2", 1);   /* threads even on a one-core machine */
    sweep_case cases[] = {
        {"Welch plan creation", run_welch_plan, NULL, NULL, NULL, &w},
        {"Welch, streamed", run_welch_stream, welch_same, NULL, NULL, &w},
        {"Welch, threaded", run_welch_threads, welch_same, NULL, NULL, &w},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) sweep(&cases[i]);
    unsetenv("SKYTRAIN_THREADS");
    free(w.x);
}

/* ------------------------------------------------------------ synthesis */
typedef struct synth_ctx {
    sky_spectrum *s;
    double ref[2 * 4096], out[2 * 4096];
} synth_ctx;

static int run_synth(void *ctx, sky_error *e)
{
    synth_ctx *c = ctx;
    return sky_track_synthesize(c->s, 1.0, 0.01, 1.0, 4096, 0.25, 42, 2, c->out, e);
}

static int synth_same(void *ctx)
{
    synth_ctx *c = ctx;
    return memcmp(c->ref, c->out, sizeof c->ref) == 0;
}

static int run_beta_sim(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_profile *prof;
    int rc = sky_profile_read(profile_path, &prof, e);
    if (rc) return rc;
    sky_params p = sky_params_default();
    double *beta = NULL, x0;
    size_t nb;
    rc = sky_track_beta(prof, p.a, 0, 0, &beta, &nb, &x0, e);
    sky_profile_destroy(prof);
    if (rc) return rc;
    double *acc = sky_malloc(nb * sizeof *acc);
    rc = acc ? sky_sim_track(&p, beta, nb, 0.25 / 10.0, NULL, acc, NULL, e)
             : sky_fail(e, SKY_ENOMEM, "out of memory in the test");
    sky_free(acc);
    free(beta);
    return rc;
}

/* The profile through the band-limited simulation (simulate --track). */
static int run_track_sim(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_profile *prof;
    int rc = sky_profile_read(profile_path, &prof, e);
    if (rc) return rc;
    sky_params p = sky_params_default();
    p.speed = 10;
    sky_track_run run;
    rc = sky_track_simulate(&p, prof, 2, 6, 200, &run, e);
    sky_profile_destroy(prof);
    if (!rc) sky_track_run_free(&run);
    return rc;
}

/* The measured-data pipeline: the cross-level of the profile into Welch,
 * and its bins as a spectrum into the RMS integral (rms --profile). */
static int run_measure_rms(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_measure_request q = sky_measure_default();
    q.kind = SKY_MEASURE_CROSSLEVEL;
    q.welch.nperseg = 256;
    q.welch.noverlap = 192;
    sky_measure *m;
    int rc = sky_measure_run(profile_path, &q, &m, e);
    if (rc) return rc;
    sky_spectrum *s;
    rc = sky_spectrum_from_table("faults", sky_measure_freq(m), sky_measure_psd(m, 0), sky_measure_nfreq(m),
                                 SKY_Q_CROSSLEVEL, SKY_TABLE_BINS, &s, e);
    sky_measure_destroy(m);
    if (rc) return rc;
    sky_track_input in;
    sky_params p = sky_params_default();
    p.speed = 30 / 3.6;
    sky_rms r;
    rc = sky_track_input_init(&in, s, e);
    if (!rc) rc = sky_rms_eval(&p, &in, &r, e);
    sky_spectrum_destroy(s);
    return rc;
}

static void test_synthesis(void **state)
{
    (void)state;
    static synth_ctx c;
    c.s = load_spectrum("ore-low-crosslevel");
    sky_error e;
    assert_int_equal(run_synth(&c, &e), SKY_OK);
    memcpy(c.ref, c.out, sizeof c.ref);
    sweep_case cases[] = {
        {"track synthesis", run_synth, synth_same, NULL, NULL, &c},
        {"profile -> beta -> sim", run_beta_sim, NULL, NULL, NULL, NULL},
        {"profile -> sky_track_simulate", run_track_sim, NULL, NULL, NULL, NULL},
        {"profile -> sky_measure_run -> bins -> rms", run_measure_rms, NULL, NULL, NULL, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) sweep(&cases[i]);
    sky_spectrum_destroy(c.s);
}

/* ----------------------------------------------------------------- grid */
typedef struct grid_ctx {
    sky_spectrum *s;
    sky_map_path path;
    double speeds[3];
    sky_map_result ref[3 * 4 * 2], out[3 * 4 * 2];
} grid_ctx;

static int run_grid(void *ctx, sky_error *e)
{
    grid_ctx *g = ctx;
    sky_map_spec S;
    int rc = sky_map_spec_init(&S, g->s, e);
    if (rc) return rc;
    S.speeds = g->speeds;
    S.nspeeds = 3;
    if ((rc = sky_map_axis_parse("b=0.1:0.4:4", &S.axes[0], e))) return rc;
    if ((rc = sky_map_axis_parse("damping=0.1:0.3:2", &S.axes[1], e))) return rc;
    S.naxes = 2;
    S.path = g->path;
    S.threads = 2;
    size_t np;
    return sky_map_eval(&S, g->out, 24, &np, e);
}

static int grid_same(void *ctx)
{
    grid_ctx *g = ctx;
    return memcmp(g->ref, g->out, sizeof g->ref) == 0;
}

static int run_rms(void *ctx, sky_error *e)
{
    grid_ctx *g = ctx;
    sky_track_input in;
    int rc = sky_track_input_init(&in, g->s, e);
    if (rc) return rc;
    sky_params p = sky_params_default();
    p.speed = 15.0;
    sky_rms r;
    return sky_rms_eval(&p, &in, &r, e);
}

/* map --model's library path from scratch: the model file, its map source
 * (two private copies), the plan and the map of the cabin file over l_c */
static int run_model_grid(void *ctx, sky_error *e)
{
    grid_ctx *g = ctx;
    char path[1024];
    snprintf(path, sizeof path, "%s/models/meisinger-cabin.model", tu_top());
    sky_model *m = NULL;
    sky_map_source *src = NULL;
    const sky_map_model *mm;
    sky_map_spec S;
    int rc = sky_model_load(path, &m, e);
    if (!rc) rc = sky_map_spec_init(&S, g->s, e);
    if (!rc) {
        S.speeds = g->speeds;
        S.nspeeds = 3;
        S.naxes = 1;
        S.threads = 2;
        rc = sky_map_model_axis_parse(m, "lc=1:4:8", &S.axes[0], e);
    }
    if (!rc) rc = sky_map_source_create(m, SKY_MQ_CROSSLEVEL, 2, S.axes, 1, 2, &src, &mm, e);
    if (!rc) {
        S.model = mm;
        size_t np;
        rc = sky_map_eval(&S, g->out, 24, &np, e);
    }
    sky_map_source_destroy(src);
    sky_model_destroy(m);
    return rc;
}

static void test_grid(void **state)
{
    (void)state;
    static grid_ctx g = {.speeds = {5.0, 10.0, 20.0}};
    g.s = load_spectrum("ore-low-crosslevel");
    sky_error e;
    static const sky_map_path paths[] = {SKY_MAP_DIRECT, SKY_MAP_STRUCTURED, SKY_MAP_GENERAL};
    static const char *names[] = {"grid, closed form", "grid, b-structure", "grid, general model"};
    for (size_t i = 0; i < 3; i++) {
        g.path = paths[i];
        if (run_grid(&g, &e)) fail_msg("%s", e.msg);
        memcpy(g.ref, g.out, sizeof g.ref);
        sweep_case c = {names[i], run_grid, grid_same, NULL, NULL, &g};
        sweep(&c);
    }
    if (run_model_grid(&g, &e)) fail_msg("%s", e.msg);
    memcpy(g.ref, g.out, sizeof g.ref);
    sweep_case mg = {"grid, model file (map --model)", run_model_grid, grid_same, NULL, NULL, &g};
    sweep(&mg);
    sweep_case r = {"rms (adaptive GK21)", run_rms, NULL, NULL, NULL, &g};
    sweep(&r);
    sky_spectrum_destroy(g.s);
}

/* -------------------------------------------------------------- outputs */
static char out_csv[160], out_png[160];

static int run_atomic(void *ctx, sky_error *e)
{
    (void)ctx;
    sky_atomic_file *f;
    int rc = sky_atomic_open(out_csv, &f, e);
    if (rc) return rc;
    fputs("n_cpm,psd_m2_per_cpm\n0.1,1e-6\n", sky_atomic_stream(f));
    return sky_atomic_commit(f, e);
}

static int run_plot(void *ctx, sky_error *e)
{
    (void)ctx;
    double x[50], y[50];
    for (int i = 0; i < 50; i++) { x[i] = i + 1; y[i] = 1.0 / (i + 1); }
    sky_plot_series s = {x, y, 50, "1/x"};
    sky_plot_panel pan = {"x [-]", "y [-]", "fault sweep", 1, 1, NAN, NAN, NAN, NAN, &s, 1, 0, 0};
    return sky_plot_write(out_png, &pan, 1, e);
}

static int exists(const char *path) { struct stat st; return stat(path, &st) == 0; }
static int out_written(void *ctx) { (void)ctx; return exists(out_csv) && dir_entries(outdir) == 1; }
static int png_written(void *ctx) { (void)ctx; return exists(out_png) && dir_entries(outdir) == 1; }
static void out_reset(void *ctx) { (void)ctx; unlink(out_csv); unlink(out_png); }

static void test_outputs(void **state)
{
    (void)state;
    snprintf(out_csv, sizeof out_csv, "%s/table.csv", outdir);
    snprintf(out_png, sizeof out_png, "%s/figure.png", outdir);
    sweep_case cases[] = {
        {"atomic output file", run_atomic, out_written, out_reset, outdir, NULL},
        {"plot (PNG)", run_plot, png_written, out_reset, outdir, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) sweep(&cases[i]);
}

/* ------------------------------------------------- the program itself */
#ifdef SKY_FAULT_INJECTION
/* Run the command with SKY_FAULT_ALLOC=k for k = 1, 2, … until the program
 * reports (SKY_FAULT_LOG) that its k-th request was never made; every run
 * where it was must exit 1 with one line saying "out of memory" and leave
 * the output directory empty, or exit 0 with the reference bytes. */
static void sweep_cli(const char *name, const char *args)
{
    char dir[128], out[192], log[192], cmd[4096];
    snprintf(dir, sizeof dir, "%s/cli", tmpdir);
    mkdir(dir, 0755);
    snprintf(out, sizeof out, "%s/result.csv", dir);
    snprintf(log, sizeof log, "%s/fault.log", tmpdir);
    snprintf(cmd, sizeof cmd, "%s -o %s", args, out);
    assert_int_equal(tu_run(cmd, NULL, NULL), 0);
    char *ref = tu_read_file(out, NULL);
    assert_non_null(ref);
    unlink(out);
    setenv("SKY_FAULT_LOG", log, 1);
    long k = 1, degraded = 0;
    for (;; k++) {
        char kk[32], *err = NULL;
        snprintf(kk, sizeof kk, "%ld", k);
        setenv("SKY_FAULT_ALLOC", kk, 1);
        unlink(log);
        int st = tu_run(cmd, NULL, &err);
        unsetenv("SKY_FAULT_ALLOC");
        long seen = -1;
        int fired = -1;
        FILE *lf = fopen(log, "r");
        if (!lf || fscanf(lf, "%ld %d", &seen, &fired) != 2) fired = -1;
        if (lf) fclose(lf);
        char msg[512];
        snprintf(msg, sizeof msg, "%s", err ? err : "");
        free(err);
        if (st == -1) { free(ref); fail_msg("%s: k=%ld: killed by a signal; stderr: %s", name, k, msg); }
        if (fired < 0) { free(ref); fail_msg("%s: k=%ld: no fault log (exit %d): %s", name, k, st, msg); }
        if (st == 0) {
            char *got = tu_read_file(out, NULL);
            int same = got && strcmp(got, ref) == 0;
            free(got);
            unlink(out);
            if (!same) { free(ref); fail_msg("%s: k=%ld: exit 0 but the output differs", name, k); }
            if (!fired) break;   /* past the last request: the sweep is complete */
            degraded++;
            continue;
        }
        int bad = st != 1 ? 1 : !strstr(msg, "out of memory") ? 2 : strchr(msg, '\n') != msg + strlen(msg) - 1 ? 3
                : dir_entries(dir) != 0 ? 4 : !fired ? 5 : 0;
        if (bad) {
            free(ref);
            fail_msg("%s: k=%ld: %s; exit %d, stderr: %s", name, k,
                     bad == 1 ? "exit status not 1" : bad == 2 ? "no 'out of memory' in the message"
                     : bad == 3 ? "not one line" : bad == 4 ? "output directory not empty" : "failed without a fault",
                     st, msg);
        }
    }
    unsetenv("SKY_FAULT_LOG");
    print_message("  %-22s %4ld requests swept: each failure exit 1, nothing written; %ld degraded\n", name,
                  k - 1, degraded);
    assert_true(k > 1);
    free(ref);
}

static void test_program(void **state)
{
    (void)state;
    /* a short profile: every line read is a request, and each run of the
     * sanitized program costs a few tenths of a second */
    char small[160], args[1024];
    snprintf(small, sizeof small, "%s/short.csv", tmpdir);
    FILE *f = fopen(small, "w");
    fputs("x_m,crosslevel_mm\n", f);
    for (int i = 0; i < 150; i++) fprintf(f, "%.2f,%.6f\n", 0.25 * i, sin(0.3 * i));
    fclose(f);
    snprintf(args, sizeof args, "psd %s --nperseg 64", small);
    sweep_cli("skytrain psd", args);
    sweep_cli("skytrain track", "track --spectrum ore-low-crosslevel --length 100 --dx 0.25 --seed 7");
    sweep_cli("skytrain rms", "rms --spectrum ore-low-crosslevel --speeds 10:40:10");
    snprintf(args, sizeof args, "rms --profile %s --nperseg 64 --speeds 10:40:10", small);
    sweep_cli("skytrain rms --profile", args);
    sweep_cli("skytrain map", "map --spectrum ore-low-crosslevel --speeds 10:40:10 --vary b=0.1:0.4:4 --quiet");
    sweep_cli("skytrain map --model", "map --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 10:40:10 "
              "--vary lc=1:3:3 --threads 1 --quiet");
}
#else
static void test_program(void **state)
{
    (void)state;
    skip();   /* needs the -DSKY_FAULT_INJECTION build: make sanitize */
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parsers),
        cmocka_unit_test(test_welch),
        cmocka_unit_test(test_synthesis),
        cmocka_unit_test(test_grid),
        cmocka_unit_test(test_outputs),
        cmocka_unit_test(test_program),
    };
    return cmocka_run_group_tests_name("faults", tests, setup, teardown);
}

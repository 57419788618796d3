/* skytrain benchmark: the general path of the comfort-map engine on a model
 * file (map --model): points/s on a 20-state random stable model beside a
 * vectorised NumPy map timed in the same run (numpy.linalg.solve of
 * (jωI − A) batched over the frequency nodes, one point at a time, on the
 * same grid, nodes and weights), and the cost per point as the number of
 * states grows (n = 2, 10, 20, 50, 100), for both.  One thread on both sides
 * (OPENBLAS_NUM_THREADS=1, re-executed as bench_map does; the map with
 * threads = 1), medians of REPS runs after a warm-up.
 *
 * The model: n/2 oscillators, ω from 2 to 60 rad/s (log-spaced), ζ from 0.1
 * to 0.3, coupled block upper triangularly (so the eigenvalues are the
 * oscillators' and the model is stable for any coupling kc), two crosslevel
 * inputs (at 0 m, and its rate at 3.5 m), an acceleration output; the map
 * sweeps kc.  Each NumPy point gets the matrices the model gives at that kc
 * (sky_model_set here), so both sides integrate the same functions.
 *   build/bench/bench_model_map [--quick]
 */
#define _POSIX_C_SOURCE 200809L
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "skytrain.h"
#include "bench.h"

#define PYTHON "/usr/bin/python3"

static int REPS = 7;

static void die(const char *what, const sky_error *e)
{
    fprintf(stderr, "bench_model_map: %s: %s\n", what, e ? e->msg : "");
    exit(1);
}

/* The model file text for n states (n even) into a fresh file; its path. */
static void write_model(size_t n, const char *path)
{
    unsigned long long st = 12345 + n;
    FILE *f = fopen(path, "w");
    if (!f) die(path, NULL);
    fprintf(f, "[model]\nname = random stable model, %zu states\n[parameters]\nkc = 1\n"
               "[inputs]\nu1 = crosslevel at 0\nu2 = crosslevel' at 3.5\n[outputs]\nacc = m/s^2\n[states]\n", n);
    for (size_t i = 0; i < n; i++) fprintf(f, "s%zu = -\n", i + 1);
    double *r = malloc(n * n * sizeof *r);
    for (size_t i = 0; i < n * n; i++) {
        st = st * 6364136223846793005ULL + 1442695040888963407ULL;
        r[i] = (double)(st >> 11) / 9007199254740992.0 - 0.5;
    }
    size_t no = n / 2;
    fprintf(f, "[ss]\nA = ");
    for (size_t i = 0; i < n; i++) {
        for (size_t j = 0; j < n; j++) {
            size_t bi = i / 2, bj = j / 2;
            double w = 2 * pow(30, no > 1 ? (double)bi / (double)(no - 1) : 0), z = 0.1 + 0.2 * (double)bi / (double)(no > 1 ? no - 1 : 1);
            if (j) fputs(", ", f);
            if (bi == bj) fprintf(f, "%.17g", (i % 2 == 0) ? (j % 2 == 0 ? -z * w : w) : (j % 2 == 0 ? -w : -z * w));
            else if (bj > bi) fprintf(f, "kc*%.17g", 2 * r[i * n + j]);
            else fputs("0", f);
        }
        fputs(i + 1 < n ? ";\n    " : "\n", f);
    }
    fputs("B = ", f);
    for (size_t i = 0; i < n; i++) fprintf(f, "%s%.17g, %.17g", i ? "; " : "", 2 * r[i], r[n + i]);
    fputs("\nC = ", f);
    for (size_t j = 0; j < n; j++) fprintf(f, "%s%.17g", j ? ", " : "", 4 * r[2 * n + j]);
    fputs("\nD = 0.1, 0.01\n", f);
    fclose(f);
    free(r);
}

/* The engine alone: a model-form sky_map_model whose fill_at copies the
 * matrices of each kc from a table made beforehand (what NumPy is given). */
typedef struct table {
    size_t n, na;
    const sky_map_axis *ax;
    double *A, *B, *C, *D, x[2];
    int k[2];
} table;

static int table_fill(double speed, const double *values, double *A, double *B, double *C, double *D, double *x,
                      int *k, void *ctx, sky_error *err)
{
    (void)speed;
    (void)err;
    const table *t = ctx;
    size_t a = 0, n = t->n;
    while (a + 1 < t->na && sky_map_axis_value(t->ax, a) != values[0]) a++;
    memcpy(A, t->A + a * n * n, n * n * sizeof *A);
    memcpy(B, t->B + a * 2 * n, 2 * n * sizeof *B);
    memcpy(C, t->C + a * n, n * sizeof *C);
    memcpy(D, t->D + a * 2, 2 * sizeof *D);
    memcpy(x, t->x, sizeof t->x);
    memcpy(k, t->k, sizeof t->k);
    return SKY_OK;
}

static void table_make(table *t, sky_model *m, const sky_map_axis *ax)
{
    sky_error e;
    t->n = sky_model_nstates(m);
    t->na = ax->count;
    t->ax = ax;
    size_t n = t->n;
    t->A = malloc(t->na * n * n * sizeof *t->A);
    t->B = malloc(t->na * 2 * n * sizeof *t->B);
    t->C = malloc(t->na * n * sizeof *t->C);
    t->D = malloc(t->na * 2 * sizeof *t->D);
    for (size_t a = 0; a < t->na; a++) {
        if (sky_model_set(m, "kc", sky_map_axis_value(ax, a), &e)) die("set", &e);
        memcpy(t->A + a * n * n, sky_model_A(m), n * n * sizeof *t->A);
        memcpy(t->B + a * 2 * n, sky_model_B(m), 2 * n * sizeof *t->B);
        memcpy(t->C + a * n, sky_model_C(m), n * sizeof *t->C);
        memcpy(t->D + a * 2, sky_model_D(m), 2 * sizeof *t->D);
    }
    for (int i = 0; i < 2; i++) {
        sky_model_quantity q;
        sky_model_input(m, (size_t)i, &q, &t->k[i], &t->x[i]);
    }
}

typedef struct run {
    double exec, setup;     /* median s */
    size_t points, nodes;   /* per execute; nodes per point (mean) */
    sky_map_result *R;
} run;

static run time_map(const sky_map_spec *S, int reps)
{
    run t = {0, 0, 0, 0, NULL};
    double te[32], ts[32];
    for (int k = 0; k <= reps; k++) {
        sky_map_plan *P;
        sky_error e;
        double t0 = bench_now();
        if (sky_map_plan_create(S, &P, &e)) die("plan", &e);
        double t1 = bench_now();
        size_t N = sky_map_plan_size(P);
        if (!t.R) t.R = malloc(N * sizeof *t.R);
        double t2 = bench_now();
        if (sky_map_execute(P, 0, N, t.R, &e)) die("execute", &e);
        double t3 = bench_now();
        if (k) { te[k - 1] = t3 - t2; ts[k - 1] = t1 - t0; }
        size_t tot = 0;
        for (size_t s = 0; s < S->nspeeds; s++) tot += sky_map_plan_nodes(P, s, NULL, NULL, NULL, NULL);
        t.points = N;
        t.nodes = tot / S->nspeeds;
        sky_map_plan_destroy(P);
    }
    t.exec = bench_median(te, reps);
    t.setup = bench_median(ts, reps);
    return t;
}

/* The NumPy map of the same points: out = {median s, max rel. dev. of acc}. */
static int numpy_map(sky_model *m, const sky_map_spec *S, const run *t, int reps, double out[2])
{
    if (access(PYTHON, X_OK) != 0) {
        printf("baseline: %s not found — NumPy baseline skipped\n", PYTHON);
        return -1;
    }
    sky_map_plan *P;
    sky_error e;
    if (sky_map_plan_create(S, &P, &e)) die("plan", &e);
    char path[] = "/tmp/skytrain-bench-mmap-XXXXXX";
    int fd = mkstemp(path);
    FILE *f = fdopen(fd, "wb");
    size_t n = sky_model_nstates(m), ns = S->nspeeds, na = S->axes[0].count;
    double hdr[3] = {(double)n, (double)ns, (double)na};
    fwrite(hdr, sizeof hdr, 1, f);
    fwrite(S->speeds, sizeof(double), ns, f);
    for (size_t i = 0; i < t->points; i++) fwrite(&t->R[i].acc, sizeof(double), 1, f);
    for (size_t a = 0; a < na; a++) {   /* per kc: A, B (n×2), C, D (2), column-major */
        if (sky_model_set(m, "kc", sky_map_axis_value(&S->axes[0], a), &e)) die("set", &e);
        fwrite(sky_model_A(m), sizeof(double), n * n, f);
        fwrite(sky_model_B(m), sizeof(double), 2 * n, f);
        fwrite(sky_model_C(m), sizeof(double), n, f);
        fwrite(sky_model_D(m), sizeof(double), 2, f);
    }
    bench_write_nodes(f, P, ns);
    fclose(f);
    sky_map_plan_destroy(P);
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "OPENBLAS_NUM_THREADS=1 %s -c \"\n"
             "import sys, time\n"
             "try:\n"
             "    import numpy as np\n"
             "except ImportError as e:\n"
             "    print('missing', e); sys.exit(0)\n"
             "z = np.fromfile('%s', dtype=np.float64)\n"
             "n, ns, na = int(z[0]), int(z[1]), int(z[2]); o = 3\n"
             "v = z[o:o+ns]; o += ns; ref = z[o:o+ns*na]; o += ns*na\n"
             "mats = []\n"
             "for a in range(na):\n"
             "    A = z[o:o+n*n].reshape(n, n, order='F'); o += n*n\n"
             "    B = z[o:o+2*n].reshape(n, 2, order='F'); o += 2*n\n"
             "    C = z[o:o+n]; o += n; D = z[o:o+2]; o += 2\n"
             "    mats.append((A, B, C, D))\n"
             "grids = []\n"
             "for s in range(ns):\n"
             "    nf = int(z[o]); o += 1\n"
             "    nn, w, wd2, by2 = (z[o+k*nf:o+(k+1)*nf] for k in range(4)); o += 4*nf\n"
             "    sj = 1j*2*np.pi*v[s]*nn; ph = np.exp(-2j*np.pi*nn*3.5)\n"
             "    grids.append((sj, ph, np.stack([w, w*wd2, w*by2], axis=1)))\n"
             "I = np.eye(n)\n"
             "def run():\n"
             "    out = np.empty((ns, na, 3))\n"
             "    for s in range(ns):\n"
             "        sj, ph, W = grids[s]\n"
             "        for a in range(na):\n"
             "            A, B, C, D = mats[a]\n"
             "            M = sj[:, None, None]*I - A\n"
             "            rhs = B[:, 0][None, :] + (ph*sj)[:, None]*B[:, 1][None, :]\n"
             "            X = np.linalg.solve(M, rhs[..., None])[..., 0]\n"
             "            H = X @ C + D[0] + ph*sj*D[1]\n"
             "            out[s, a] = (H.real**2 + H.imag**2) @ W\n"
             "    return np.sqrt(out[..., 0])\n"
             "res = run()\n"
             "ts = []\n"
             "for _ in range(%d):\n"
             "    t0 = time.perf_counter(); res = run(); ts.append(time.perf_counter() - t0)\n"
             "ts.sort()\n"
             "print(ts[len(ts)//2], np.max(np.abs(res.ravel()/ref - 1)))\n"
             "\"",
             PYTHON, path, reps);
    FILE *p = popen(cmd, "r");
    int rc = -1;
    if (p) {
        char line[512] = "";
        if (fgets(line, sizeof line, p) && sscanf(line, "%lf %lf", &out[0], &out[1]) == 2) rc = 0;
        else printf("baseline: NumPy not usable (%s) — skipped\n", line[0] ? line : "no output");
        pclose(p);
    }
    unlink(path);
    return rc;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    if (!getenv("OPENBLAS_NUM_THREADS")) {
        setenv("OPENBLAS_NUM_THREADS", "1", 1);
        execv("/proc/self/exe", argv);
    }
    REPS = quick ? 3 : 7;
    const char *dirs[2] = {"spectra", SKYTRAIN_DATADIR "/spectra"};
    sky_spectrum *sp = NULL;
    sky_error e;
    if (sky_spectrum_find("ore-low-crosslevel", dirs, 2, &sp, &e)) die("spectrum", &e);
    double speeds[5] = {20 / 3.6, 40 / 3.6, 60 / 3.6, 80 / 3.6, 100 / 3.6};
    printf("skytrain model-file map benchmark (general path, 1 thread both sides; median of %d runs)\n", REPS);
    printf("engine: the map with the matrices of each point from a table (as NumPy gets them);\n"
           "file: through the model file (sky_map_source: muparser evaluation at each axis point)\n");
    printf("%-4s %7s %6s %12s %11s %11s %12s %11s %8s %8s %9s\n", "n", "points", "nodes", "engine pt/s",
           "engine us", "file us", "numpy pt/s", "numpy us", "eng/np", "file/np", "max dev");
    const size_t ns_list[5] = {2, 10, 20, 50, 100};
    for (int q = 0; q < 5; q++) {
        size_t n = ns_list[q];
        char path[] = "/tmp/skytrain-bench-model-XXXXXX";
        int fd = mkstemp(path);
        close(fd);
        write_model(n, path);
        sky_model *m;
        if (sky_model_load(path, &m, &e)) die(path, &e);
        size_t count = n <= 20 ? (quick ? 20 : 40) : n <= 50 ? 8 : 4;
        sky_map_spec S;
        sky_map_spec_init(&S, sp, NULL);
        S.speeds = speeds;
        S.nspeeds = 5;
        char ax[64];
        snprintf(ax, sizeof ax, "kc=0.5:1.5:%zu", count);
        if (sky_map_model_axis_parse(m, ax, &S.axes[0], &e)) die(ax, &e);
        S.naxes = 1;
        sky_map_source *src;
        const sky_map_model *mm;
        if (sky_map_source_create(m, SKY_MQ_CROSSLEVEL, 0, S.axes, 1, 1, &src, &mm, &e)) die("source", &e);
        S.model = mm;
        S.path = SKY_MAP_GENERAL;
        S.threads = 1;
        int reps = n >= 50 ? 3 : REPS;
        run tf = time_map(&S, reps);   /* through the file */
        table tb;
        table_make(&tb, m, &S.axes[0]);
        sky_map_model tm = {n, NULL, &tb, 2, table_fill, 0};
        S.model = &tm;
        run t = time_map(&S, reps);
        double dev = 0;
        for (size_t i = 0; i < t.points; i++) dev = fmax(dev, fabs(t.R[i].acc / tf.R[i].acc - 1));
        if (dev != 0) printf("engine and file maps differ by %.3g\n", dev);
        double np_t[2];
        int have = numpy_map(m, &S, &t, n >= 50 ? 3 : (quick ? 3 : 5), np_t) == 0;
        double pps = (double)t.points / t.exec, fpps = (double)tf.points / tf.exec;
        printf("%-4zu %7zu %6zu %12.4g %11.4g %11.4g", n, t.points, t.nodes, pps, 1e6 / pps, 1e6 / fpps);
        if (have) {
            double npps = (double)t.points / np_t[0];
            printf(" %12.4g %11.4g %7.1fx %7.1fx %9.2g\n", npps, 1e6 / npps, pps / npps, fpps / npps, np_t[1]);
        } else {
            printf(" %12s %11s %8s %8s %9s\n", "-", "-", "-", "-", "-");
        }
        if (n == 20) printf("     (n = 20: the target is >= 20x; plan %.3g s)\n", t.setup);
        free(tf.R);
        free(tb.A); free(tb.B); free(tb.C); free(tb.D);
        free(t.R);
        sky_map_source_destroy(src);
        sky_model_destroy(m);
        if (getenv("KEEP")) printf("kept %s\n", path); else unlink(path);
    }
    sky_spectrum_destroy(sp);
    return 0;
}

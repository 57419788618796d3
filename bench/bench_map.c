/* skytrain comfort-map benchmark: points/s and transfer-function
 * evaluations/s (each |H|² evaluation including its PSD-weighted
 * accumulation into acc, acc_wd and wz) for the closed-form kernel, the
 * b-structure and the general (dgeev + modal) path, plan (setup) time apart;
 * baselines timed in the same run: the naive path (a complex zgesv solve per
 * frequency and point) and, when /usr/bin/python3 has numpy, a vectorised
 * NumPy map over the same grid and the same frequency nodes and weights.
 * Also 1 vs 2 threads and the cost against grid size and node count.
 * Medians of REPS runs after a warm-up.
 *
 * The program re-executes itself with OPENBLAS_NUM_THREADS=1 unless that is
 * set: OpenBLAS's own worker threads spin after a call (and after start-up)
 * and, on two cores, take a core from the map's OpenMP threads, which then
 * wait a scheduler time slice (~8 ms) at the region's end.  The map calls
 * LAPACK only on the general path, on 2×2 to 16×16 matrices where BLAS
 * threads never pay.  The NumPy baseline runs with its own default.
 *   build/bench/bench_map [--quick]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "skytrain.h"
#include "bench.h"
#ifdef _OPENMP
#include <omp.h>
#endif

#define PYTHON "/usr/bin/python3"

static int REPS = 7;

static sky_spectrum *load(const char *name)
{
    const char *dirs[2] = {"spectra", SKYTRAIN_DATADIR "/spectra"};
    sky_spectrum *s = NULL;
    sky_error e;
    if (sky_spectrum_find(name, dirs, 2, &s, &e)) {
        fprintf(stderr, "bench_map: %s\n", e.msg);
        exit(1);
    }
    return s;
}

static void axis(sky_map_spec *S, const char *text)
{
    sky_error e;
    if (sky_map_axis_parse(text, &S->axes[S->naxes++], &e)) {
        fprintf(stderr, "bench_map: %s\n", e.msg);
        exit(1);
    }
}

typedef struct timing {
    double setup, exec, spread;   /* median seconds; (max − min)/median of exec */
    size_t points, evals;         /* per execute */
} timing;

static size_t total_nodes(const sky_map_plan *P)
{
    size_t shape[1 + SKY_MAP_MAX_AXES], n = 0;
    sky_map_plan_shape(P, shape);
    size_t per = sky_map_plan_size(P) / shape[0];
    for (size_t s = 0; s < shape[0]; s++) n += sky_map_plan_nodes(P, s, NULL, NULL, NULL, NULL) * per;
    return n;
}

/* plan + execute REPS times; the last results stay in *keep if asked */
static timing time_map(const sky_map_spec *S, int reps, sky_map_result **keep)
{
    timing t = {0, 0, 0, 0, 0};
    double ts[32] = {0}, te[32] = {0};
    sky_map_result *R = NULL;
    for (int k = 0; k <= reps; k++) {   /* k = 0: warm-up */
        sky_map_plan *P;
        sky_error e;
        double t0 = bench_now();
        if (sky_map_plan_create(S, &P, &e)) {
            fprintf(stderr, "bench_map: %s\n", e.msg);
            exit(1);
        }
        double t1 = bench_now();
        size_t N = sky_map_plan_size(P);
        if (!R) R = malloc(N * sizeof *R);
        double t2 = bench_now();
        if (sky_map_execute(P, 0, N, R, &e)) {
            fprintf(stderr, "bench_map: %s\n", e.msg);
            exit(1);
        }
        double t3 = bench_now();
        if (k) { ts[k - 1] = t1 - t0; te[k - 1] = t3 - t2; }
        t.points = N;
        t.evals = total_nodes(P);
        sky_map_plan_destroy(P);
    }
    double lo = te[0], hi = te[0];
    for (int k = 1; k < reps; k++) { lo = fmin(lo, te[k]); hi = fmax(hi, te[k]); }
    t.setup = bench_median(ts, reps);
    t.exec = bench_median(te, reps);
    t.spread = (hi - lo) / t.exec;
    if (keep) *keep = R;
    else free(R);
    return t;
}

/* a fixed amount of independent arithmetic split over nt threads */
static volatile double control_sink;
static double control(int nt)
{
    double t0 = bench_now(), tot = 0;
#ifdef _OPENMP
#pragma omp parallel for num_threads(nt) reduction(+ : tot) schedule(static)
#endif
    for (int i = 0; i < 2; i++) {
        double x = 1.0, s = 0;
        for (long k = 0; k < 20000000; k++) { x = x * 0.9999999 + 1e-9; s += 1.0 / (x + (double)k); }
        tot += s;
    }
    (void)nt;
    control_sink = tot;
    return bench_now() - t0;
}

static void row(const char *what, const timing *t, double base_exec_per_point, const char *note)
{
    double pps = (double)t->points / t->exec, eps = (double)t->evals / t->exec;
    printf("%-44s %10.3g %10.3g %9.3g %6.0f%%", what, pps, eps, t->setup, 100 * t->spread);
    if (base_exec_per_point > 0) printf(" %8.1fx", base_exec_per_point * pps);
    else printf(" %9s", "");
    printf("  %s\n", note ? note : "");
}

/* The NumPy baseline: the same grid, nodes and weights, written to a file;
 * prints "median min max maxrel" (maxrel: its acc against skytrain's). */
static int numpy_map(const sky_map_spec *S, const sky_map_result *R, int reps, double out[4])
{
    if (access(PYTHON, X_OK) != 0) {
        printf("baseline: %s not found — NumPy baseline skipped\n", PYTHON);
        return -1;
    }
    sky_map_plan *P;
    sky_error e;
    if (sky_map_plan_create(S, &P, &e)) return -1;
    char path[] = "/tmp/skytrain-bench-map-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) { sky_map_plan_destroy(P); return -1; }
    FILE *f = fdopen(fd, "wb");
    size_t shape[1 + SKY_MAP_MAX_AXES];
    sky_map_plan_shape(P, shape);
    /* header: ns n1 n2 a m J g, then the axis values (lc, damping), speeds,
     * skytrain's acc per point, then per speed Nf and n, weight, |Wd|², B_y² */
    const sky_params *b = &S->base;
    double hdr[8] = {(double)shape[0], (double)shape[1], (double)shape[2], b->a, b->b, b->mass, b->inertia,
                     b->gravity};
    fwrite(hdr, sizeof hdr, 1, f);
    for (int a = 0; a < 2; a++)
        for (size_t i = 0; i < shape[a + 1]; i++) {
            double v = sky_map_axis_value(&S->axes[a], i);
            fwrite(&v, sizeof v, 1, f);
        }
    fwrite(S->speeds, sizeof(double), S->nspeeds, f);
    size_t N = sky_map_plan_size(P);
    for (size_t i = 0; i < N; i++) fwrite(&R[i].acc, sizeof(double), 1, f);
    bench_write_nodes(f, P, shape[0]);
    fclose(f);
    sky_map_plan_destroy(P);
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "env -u OPENBLAS_NUM_THREADS %s -c \"\n"
             "import sys, time\n"
             "try:\n"
             "    import numpy as np\n"
             "except ImportError as e:\n"
             "    print('missing', e); sys.exit(0)\n"
             "z = np.fromfile('%s', dtype=np.float64)\n"
             "ns, n1, n2 = int(z[0]), int(z[1]), int(z[2]); a, b, m, J, g = z[3:8]; o = 8\n"
             "lc = z[o:o+n1]; o += n1; D = z[o:o+n2]; o += n2; v = z[o:o+ns]; o += ns\n"
             "ref = z[o:o+ns*n1*n2]; o += ns*n1*n2\n"
             "grids = []\n"
             "for s in range(ns):\n"
             "    nf = int(z[o]); o += 1\n"
             "    n, w, wd2, by2 = (z[o+k*nf:o+(k+1)*nf] for k in range(4)); o += 4*nf\n"
             "    x = (2*np.pi*v[s]*n)**2\n"
             "    wa = w*x*x\n"
             "    grids.append((x, np.stack([wa, wa*wd2, wa*by2], axis=1)))\n"
             "L, DD = np.meshgrid(lc, D, indexing='ij'); L = L.ravel(); DD = DD.ravel()\n"
             "def run():\n"
             "    out = np.empty((ns, n1*n2, 3))\n"
             "    JB = J + m*L*L; r = J/JB; k = m*L/JB; w0 = np.sqrt(k*g); c1 = 2*DD*w0\n"
             "    n0 = (b*w0*w0)[:, None]; n2c = (-b*r)[:, None]; n1s = ((c1*(b+L))**2)[:, None]\n"
             "    w0s = (w0*w0)[:, None]; c1s = (c1*c1)[:, None]\n"
             "    for s in range(ns):\n"
             "        x, W = grids[s]\n"
             "        for i in range(0, n1*n2, 512):\n"
             "            sl = slice(i, i+512)\n"
             "            t = n0[sl] + n2c[sl]*x; u = w0s[sl] - x\n"
             "            R = (t*t + n1s[sl]*x)/(u*u + c1s[sl]*x)\n"
             "            out[s, sl] = R @ W\n"
             "    out /= 4*a*a\n"
             "    return np.sqrt(out[..., 0]), np.sqrt(out[..., 1]), (2e4*out[..., 2])**0.15\n"
             "res = run()\n"
             "ts = []\n"
             "for _ in range(%d):\n"
             "    t0 = time.perf_counter(); res = run(); ts.append(time.perf_counter() - t0)\n"
             "ts.sort()\n"
             "dev = np.max(np.abs(res[0].ravel()/ref - 1))\n"
             "print(ts[len(ts)//2], ts[0], ts[-1], dev)\n"
             "\"",
             PYTHON, path, reps);
    FILE *p = popen(cmd, "r");
    int rc = -1;
    if (p) {
        char line[512] = "";
        if (fgets(line, sizeof line, p) && sscanf(line, "%lf %lf %lf %lf", &out[0], &out[1], &out[2], &out[3]) == 4)
            rc = 0;
        else
            printf("baseline: NumPy not usable (%s) — skipped\n", line[0] ? line : "no output");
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
        execv("/proc/self/exe", argv);   /* on failure, go on as we are */
    }
    REPS = quick ? 3 : 7;
    sky_spectrum *s = load("ore-low-crosslevel");
    double speeds[20];
    for (int k = 0; k < 20; k++) speeds[k] = (5.0 + 5.0 * k) / 3.6;   /* 5..100 km/h */

    int nthr = 1;
#ifdef _OPENMP
    nthr = omp_get_max_threads();
#endif
    printf("skytrain comfort-map benchmark (median of %d runs; %d threads unless stated)\n", REPS, nthr);
    printf("evaluation = one |H|^2 at one node, summed into acc, acc_wd and wz\n");
    printf("%-44s %10s %10s %9s %7s %9s\n", "path / grid", "points/s", "evals/s", "setup s", "spread", "vs base");

    /* closed form, direct kernel: speed × l_c × D (no cheap axis) */
    sky_map_spec S;
    sky_map_spec_init(&S, s, NULL);
    S.speeds = speeds;
    S.nspeeds = 20;
    axis(&S, quick ? "lc=1.5:3:20" : "lc=1.5:3:50");
    axis(&S, quick ? "damping=0.05:0.5:20" : "damping=0.05:0.5:50");
    S.path = SKY_MAP_DIRECT;
    sky_map_result *Rd;
    timing td = time_map(&S, REPS, &Rd);

    /* NumPy on the same grid and nodes */
    double np_t[4];
    int have_np = numpy_map(&S, Rd, quick ? 3 : 5, np_t) == 0;
    double np_pp = have_np ? np_t[0] / (double)td.points : 0;   /* seconds per point */

    /* naive: zgesv per frequency, on a sub-grid (same speeds and nodes),
     * and the general path (dgeev + modal) on a larger one; both at 1 and
     * at 2 threads */
    sky_map_spec Sn = S;
    Sn.naxes = 0;
    axis(&Sn, "lc=1.5:3:3");
    axis(&Sn, "damping=0.05:0.5:2");
    Sn.path = SKY_MAP_NAIVE;
    sky_map_spec Sg = Sn;
    Sg.path = SKY_MAP_GENERAL;
    Sg.naxes = 0;
    axis(&Sg, quick ? "lc=1.5:3:10" : "lc=1.5:3:20");
    axis(&Sg, quick ? "damping=0.05:0.5:10" : "damping=0.05:0.5:20");
    timing tn[2], tg[2];
    for (int k = 0; k < 2; k++) {
        Sn.threads = Sg.threads = k + 1;
        tn[k] = time_map(&Sn, quick ? 2 : 3, NULL);
        tg[k] = time_map(&Sg, REPS, NULL);
    }
    Sg.threads = 0;

    /* b-structure: + b axis */
    sky_map_spec Sb = S;
    Sb.naxes = 0;
    axis(&Sb, "lc=1.5:3:20");
    axis(&Sb, "damping=0.05:0.5:10");
    axis(&Sb, quick ? "b=0:1:50" : "b=0:1:200");
    Sb.path = SKY_MAP_AUTO;
    timing tb = time_map(&Sb, REPS, NULL);
    Sb.path = SKY_MAP_DIRECT;
    timing tbd = time_map(&Sb, quick ? 2 : 3, NULL);

    char note[200];
    row("closed form, direct: speed x lc x D", &td, have_np ? np_pp : 0, have_np ? "vs NumPy" : "");
    if (have_np) {
        timing tp = td;
        tp.exec = np_t[0];
        tp.setup = NAN;
        tp.spread = (np_t[2] - np_t[1]) / np_t[0];
        snprintf(note, sizeof note, "(its acc vs skytrain: max rel %.1e)", np_t[3]);
        row("  baseline: NumPy, same grid and nodes", &tp, 0, note);
    }
    row("b-structure: speed x lc x D x b (AUTO)", &tb, tbd.exec / (double)tbd.points, "vs direct kernel, same grid");
    row("  direct kernel on that grid", &tbd, 0, "");
    for (int k = 0; k < 2; k++) {
        char what[80];
        snprintf(what, sizeof what, "general: dgeev + modal, %d thread%s", k + 1, k ? "s" : "");
        row(what, &tg[k], tn[k].exec / (double)tn[k].points, "vs naive, same threads");
        snprintf(what, sizeof what, "  baseline: naive, zgesv per node, %d thr.", k + 1);
        row(what, &tn[k], 0, "");
    }
    printf("(b-structure evals/s counts the evaluations the direct kernel would make)\n");

    /* thread scaling */
    sky_map_spec Sx = S;
    Sx.naxes = 0;
    axis(&Sx, quick ? "lc=1.5:3:40" : "lc=1.5:3:100");
    axis(&Sx, quick ? "damping=0.05:0.5:40" : "damping=0.05:0.5:100");
    printf("\nthreads (direct kernel, %zu points x %.0f nodes):\n", Sx.nspeeds * Sx.axes[0].count * Sx.axes[1].count,
           (double)td.evals / td.points);
    /* 1 and 2 threads interleaved, beside a control loop of independent
     * arithmetic: on a shared 2-core machine the second core is not always
     * free, and the control shows how much of it was */
    {
        double a1[32], a2[32], c1[32], c2[32];
        size_t pts = 0, ev = 0;
        for (int k = 0; k < REPS; k++) {
            for (int nt = 1; nt <= 2; nt++) {
                sky_map_spec St = Sx;
                St.threads = nt;
                timing tt = time_map(&St, 1, NULL);
                (nt == 1 ? a1 : a2)[k] = tt.exec;
                pts = tt.points;
                ev = tt.evals;
                (nt == 1 ? c1 : c2)[k] = control(nt);
            }
        }
        double m1 = bench_median(a1, REPS), m2 = bench_median(a2, REPS);
        double q1 = bench_median(c1, REPS), q2 = bench_median(c2, REPS);
        printf("  1 thread :   %.3g points/s   %.3g evals/s\n", pts / m1, ev / m1);
        printf("  2 threads:   %.3g points/s   %.3g evals/s   speed-up %.2f (best run %.2f); "
               "control loop speed-up %.2f (best %.2f)\n",
               pts / m2, ev / m2, m1 / m2, a1[0] / a2[0], q1 / q2, c1[0] / c2[0]);
    }
    printf("  general, 1 -> 2 threads: speed-up %.2f; naive: %.2f\n", tg[0].exec / tg[1].exec,
           tn[0].exec / tn[1].exec);

    /* cost against grid size and node count */
    printf("\ncost vs grid size (direct kernel, ore-low-crosslevel, speeds 5..100 km/h):\n");
    printf("  %10s %8s %12s %12s %12s\n", "points", "nodes", "execute s", "ns/eval", "setup s");
    const char *sizes[3][2] = {{"lc=1.5:3:5", "damping=0.05:0.5:10"},
                               {"lc=1.5:3:20", "damping=0.05:0.5:25"},
                               {"lc=1.5:3:50", "damping=0.05:0.5:100"}};
    for (int k = 0; k < (quick ? 2 : 3); k++) {
        sky_map_spec Sz = S;
        Sz.naxes = 0;
        axis(&Sz, sizes[k][0]);
        axis(&Sz, sizes[k][1]);
        timing tz = time_map(&Sz, REPS, NULL);
        printf("  %10zu %8.0f %12.4g %12.3g %12.3g\n", tz.points, (double)tz.evals / tz.points, tz.exec,
               1e9 * tz.exec / tz.evals, tz.setup);
    }
    printf("cost vs node count (direct kernel, iso8608-c, 20 speeds x 400 points, band 0.01 cycles/m .. nmax):\n");
    printf("  %10s %8s %12s %12s %12s\n", "nmax", "nodes", "execute s", "ns/eval", "setup s");
    sky_spectrum *iso = load("iso8608-c");
    const double nmax[4] = {0.5, 2, 10, 50};
    for (int k = 0; k < 4; k++) {
        sky_map_spec Sz;
        sky_map_spec_init(&Sz, iso, NULL);
        Sz.speeds = speeds;
        Sz.nspeeds = 20;
        Sz.input.nmin = 0.01;
        Sz.input.nmax = nmax[k];
        axis(&Sz, "lc=1.5:3:20");
        axis(&Sz, "damping=0.05:0.5:20");
        Sz.path = SKY_MAP_DIRECT;
        timing tz = time_map(&Sz, REPS, NULL);
        printf("  %10g %8.0f %12.4g %12.3g %12.3g\n", nmax[k], (double)tz.evals / tz.points, tz.exec,
               1e9 * tz.exec / tz.evals, tz.setup);
    }
    double gain = fmin(tn[0].exec / tn[0].points * tg[0].points / tg[0].exec,
                       tn[1].exec / tn[1].points * tg[1].points / tg[1].exec);
    printf("\ntargets: closed form >= 50x NumPy: %s (%.0fx); >= 1e9 evals/s: %s (%.3g); general >= 10x naive: %s "
           "(%.0fx); 1 -> 2 threads near-linear: see above\n",
           have_np ? (np_pp * td.points / td.exec >= 50 ? "met" : "NOT met") : "n/a",
           have_np ? np_pp * td.points / td.exec : 0, td.evals / td.exec >= 1e9 ? "met" : "NOT met",
           td.evals / td.exec, gain >= 10 ? "met" : "NOT met", gain);
    free(Rd);
    sky_spectrum_destroy(iso);
    sky_spectrum_destroy(s);
    return 0;
}

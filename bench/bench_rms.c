/* skytrain RMS from measured PSD tables: sky_rms_eval over 20 speeds (5 to
 * 100 km/h) on a noisy Welch-like table of 16385 and of 131073 bins, under
 * the bins rule and, as the baseline in the same run, the log-log rule of
 * before on the same rows; one thread, and the bins rule again on every core
 * as `skytrain rms` runs it.  Reports medians of REPS runs.
 *   build/bench/bench_rms [--quick]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <omp.h>
#include "skytrain.h"
#include "bench.h"

/* ORE-low cross-level-like density times a chi-square(2)/2 factor (the
 * scatter of one periodogram bin), from a fixed splitmix64 stream. */
static void table(size_t nbins, double dn, double *n, double *G)
{
    uint64_t z = 12345;
    const double Av = 4.032e-7, Oc = 0.8246, Or = 0.0206, Os = 0.438, br = 0.75;
    for (size_t k = 0; k < nbins; k++) {
        z += 0x9e3779b97f4a7c15ULL;
        uint64_t x = z;
        x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
        x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
        x ^= x >> 31;
        double u = ((double)(x >> 11) + 0.5) / 9007199254740992.0;
        n[k] = (double)(k + 1) * dn;
        double O = 2 * 3.14159265358979 * n[k], O2 = O * O;
        double S = (Av / (br * br)) * Oc * Oc * O2 / ((O2 + Or * Or) * (O2 + Oc * Oc) * (O2 + Os * Os));
        G[k] = 2 * 3.14159265358979 * 4 * br * br * S * (-log(u));
    }
}

/* 20 speeds on `threads` threads (1: in order; more: as skytrain rms
 * spreads them, OpenMP dynamic). */
static double run(const sky_spectrum *s, int threads, double *check)
{
    sky_track_input in;
    sky_track_input_init(&in, s, NULL);
    double t0 = bench_now(), acc[20];
    int bad = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < 20; k++) {
        sky_params p = sky_params_default();
        p.speed = 5.0 * (k + 1) / 3.6;
        sky_rms r;
        if (sky_rms_eval(&p, &in, &r, NULL)) bad = 1;
        acc[k] = r.acc;
    }
    double t = bench_now() - t0, sum = 0;
    if (bad) { fprintf(stderr, "bench_rms: sky_rms_eval failed\n"); exit(1); }
    for (int k = 0; k < 20; k++) sum += acc[k];
    *check = sum;
    return t;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    const int REPS = quick ? 3 : 5;
    const size_t sizes[2] = {16384, 131072};
    printf("rms from a measured PSD table, 20 speeds 5-100 km/h, one thread (median of %d)\n", REPS);
    printf("%-8s %-7s %10s %12s %14s\n", "bins", "rule", "time [s]", "speeds/s", "sum rms_acc");
    for (int i = 0; i < 2; i++) {
        size_t nb = sizes[i] + 1;   /* the bins above n = 0 of nperseg = 2·sizes[i] */
        double dn = 1.0 / (2.0 * (double)sizes[i] * 0.25);
        double *n = malloc(nb * sizeof *n), *G = malloc(nb * sizeof *G);
        table(nb, dn, n, G);
        double tb = 0, tl = 0;
        for (int rule = 0; rule < 2; rule++) {
            sky_spectrum *s;
            sky_error e;
            if (sky_spectrum_from_table("bench", n, G, nb, SKY_Q_CROSSLEVEL, rule ? SKY_TABLE_LOGLOG : SKY_TABLE_BINS,
                                        &s, &e)) {
                fprintf(stderr, "bench_rms: %s\n", e.msg);
                return 1;
            }
            double t[16], check = 0;
            for (int k = 0; k < REPS; k++) t[k] = run(s, 1, &check);
            double med = bench_median(t, REPS);
            if (rule) tl = med; else tb = med;
            printf("%-8zu %-7s %10.3f %12.1f %14.9g\n", nb, rule ? "loglog" : "bins", med, 20 / med, check);
            if (!rule) {   /* the program's way: the speeds over every core */
                int nt = omp_get_max_threads();
                for (int k = 0; k < REPS; k++) t[k] = run(s, nt, &check);
                med = bench_median(t, REPS);
                printf("%-8zu %-7s %10.3f %12.1f %14.9g  (%d threads)\n", nb, "bins", med, 20 / med, check, nt);
            }
            sky_spectrum_destroy(s);
        }
        printf("%-8zu bins/loglog time ratio %.2f\n", nb, tb / tl);
        free(n);
        free(G);
    }
    return 0;
}

/* Shared timing helpers for the benchmarks (header-only). */
#ifndef SKYTRAIN_BENCH_H
#define SKYTRAIN_BENCH_H

#include <stdlib.h>
#include <time.h>

/* Monotonic wall-clock seconds. */
static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline int bench_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of v[0..n) (sorts v). */
static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#ifdef SKYTRAIN_MAP_H
#include <stdio.h>
/* For a NumPy baseline on the same grid and nodes: per speed, the node
 * count (as a double) and the plan's nodes n, weights w, |Wd|², B_y²
 * (sky_map_plan_nodes), raw doubles. */
static inline void bench_write_nodes(FILE *f, const sky_map_plan *P, size_t nspeeds)
{
    for (size_t s = 0; s < nspeeds; s++) {
        size_t nf = sky_map_plan_nodes(P, s, NULL, NULL, NULL, NULL);
        double *buf = malloc(4 * nf * sizeof *buf), d = (double)nf;
        if (!buf) return;
        sky_map_plan_nodes(P, s, buf, buf + nf, buf + 2 * nf, buf + 3 * nf);
        fwrite(&d, sizeof d, 1, f);
        fwrite(buf, sizeof *buf, 4 * nf, f);
        free(buf);
    }
}
#endif

#endif

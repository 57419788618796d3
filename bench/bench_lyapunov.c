/* skytrain exact variances: sky_lyapunov_cabin_rms (one Lyapunov solve and
 * five matrix exponentials per speed) against, as the baseline in the same
 * run, the quadrature sky_rms_eval over the wide band n = 1e-12 to 500
 * cycles/m that reproduces it to 1e-10, at 20 speeds (5 to 100 km/h) on
 * ore-low-crosslevel, one thread.  Medians of REPS runs.
 *   build/bench/bench_lyapunov [--quick]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skytrain.h"
#include "bench.h"

int main(int argc, char **argv)
{
    int reps = argc > 1 && strcmp(argv[1], "--quick") == 0 ? 3 : 7;
    const char *dirs[1] = {"spectra"};
    sky_spectrum *s = NULL;
    sky_error e;
    if (sky_spectrum_find("ore-low-crosslevel", dirs, 1, &s, &e)) { fprintf(stderr, "%s\n", e.msg); return 1; }
    sky_track_input in;
    if (sky_track_input_init(&in, s, &e)) { fprintf(stderr, "%s\n", e.msg); return 1; }
    double tl[16], tq[16], worst = 0, sum_l = 0, sum_q = 0;
    for (int r = 0; r < reps; r++) {
        sum_l = sum_q = 0;
        double t0 = bench_now();
        for (int k = 1; k <= 20; k++) {
            sky_params p = sky_params_default();
            p.speed = 5.0 * k / 3.6;
            sky_lyapunov_rms L;
            if (sky_lyapunov_cabin_rms(&p, &in, &L, &e)) { fprintf(stderr, "%s\n", e.msg); return 1; }
            sum_l += L.phi;
        }
        double t1 = bench_now();
        sky_track_input wide = in;
        wide.nmin = 1e-12;
        wide.nmax = 500;
        for (int k = 1; k <= 20; k++) {
            sky_params p = sky_params_default();
            p.speed = 5.0 * k / 3.6;
            sky_rms Q;
            if (sky_rms_eval(&p, &wide, &Q, &e)) { fprintf(stderr, "%s\n", e.msg); return 1; }
            sum_q += Q.phi;
        }
        double t2 = bench_now();
        tl[r] = t1 - t0;
        tq[r] = t2 - t1;
    }
    worst = fabs(sum_l - sum_q) / sum_q;
    double ml = bench_median(tl, reps), mq = bench_median(tq, reps);
    printf("bench_lyapunov: 20 speeds, ore-low-crosslevel, rms_phi and rms_y, median of %d runs\n", reps);
    printf("  lyapunov (SB03MD + expm)      %10.3f ms   (sum rms_phi %.12g rad)\n", 1e3 * ml, sum_l);
    printf("  quadrature 1e-12..500 (base)  %10.3f ms   (sum rms_phi %.12g rad)\n", 1e3 * mq, sum_q);
    printf("  ratio quadrature/lyapunov     %10.1f      relative difference of the sums %.2g\n", mq / ml, worst);
    sky_spectrum_destroy(s);
    return 0;
}

/* skytrain program — simulate --track: the cabin driven in time by a measured
 * or synthesised profile. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

/* Read a profile and report errors. */
static int read_profile(const cli *c, const char *path, sky_profile **prof)
{
    sky_error e;
    sky_error_clear(&e);
    if (sky_profile_read(path, prof, &e)) return cli_input_error(c, &e);
    return 0;
}

/* ------------------------------------------------------- simulate --track */

int cli_simulate_track(cli *c, const char *path, double La, double Lb)
{
    if (!(c->p.speed > 0)) return cli_error(c, EXIT_USAGE, "--track needs --speed > 0");
    double *series = NULL;
    sky_profile *prof;
    int rc = read_profile(c, path, &prof);
    if (rc) return rc;
    double *beta = NULL, x0;
    size_t nb;
    sky_error e;
    sky_error_clear(&e);
    if (sky_track_beta(prof, c->p.a, La, Lb, &beta, &nb, &x0, &e)) {
        rc = cli_error(c, EXIT_USAGE, "%s: %s", path, e.msg);
        sky_profile_destroy(prof);
        return rc;
    }
    double dt = prof->dx / c->p.speed;
    sky_profile_destroy(prof);
    if (nb < 5) { free(beta); return cli_error(c, EXIT_USAGE, "%s: too short for the vehicle", path); }
    size_t m = nb - 4;
    double *X = malloc(4 * m * sizeof *X), *acc = malloc(m * sizeof *acc), *yc = malloc(m * sizeof *yc);
    double *t = malloc(m * sizeof *t);
    if (!X || !acc || !yc || !t) { rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
    if (sky_sim_track(&c->p, beta, nb, dt, X, acc, yc, &e)) { rc = cli_lib_error(c, &e); goto out; }
    for (size_t k = 0; k < m; k++) t[k] = (double)(k + 2) * dt;
    size_t from = m - m * 9 / 10;   /* RMS over the last 90 %: the start-up transient excluded */
    double s2[3] = {0, 0, 0};
    for (size_t k = from; k < m; k++) {
        s2[0] += acc[k] * acc[k];
        s2[1] += X[4 * k] * X[4 * k];
        s2[2] += yc[k] * yc[k];
    }
    double cnt = (double)(m - from);
    /* EN 12299 lateral figures of the settled part: Wd-weighted RMS, the 5 s RMS
     * series, its 95th percentile a_Y95 and the lateral contribution 6 a_Y95 */
    sky_comfort_axis_result cr = {NAN, NAN, 0};
    if (c->json) {
        size_t wlen = sky_comfort_window_samples(1.0 / dt);
        series = malloc(((m - from) / wlen + 1) * sizeof *series);
        if (!series) { rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
        if (sky_comfort_signal(SKY_W_D, 1.0 / dt, acc + from, m - from, series, &cr, &e)) {
            rc = cli_error(c, cli_status_for(e.code), "%s (the time step dx/v = %g s sets the rate)", e.msg, dt);
            goto out;
        }
    }
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    if (c->json) {
        fputs("{\"steady_amplitude\": ", o);
        cli_json_num(o, sky_max_abs(acc, m - m / 10, m));
        fputs(", \"peak\": ", o);
        cli_json_num(o, sky_max_abs(acc, 0, m));
        fprintf(o, ", \"steps\": %zu, \"dt\": ", m);
        cli_json_num(o, dt);
        fputs(", \"steady_from\": ", o);
        cli_json_num(o, (double)(m - m / 10 + 2) * dt);
        fputs(", \"rms_acc\": ", o);
        cli_json_num(o, sqrt(s2[0] / cnt));
        fputs(", \"rms_phi\": ", o);
        cli_json_num(o, sqrt(s2[1] / cnt));
        fputs(", \"rms_y\": ", o);
        cli_json_num(o, sqrt(s2[2] / cnt));
        fputs(", \"rms_acc_wd\": ", o);
        cli_json_num(o, cr.rms);
        fputs(", \"a_y95\": ", o);
        cli_json_num(o, cr.a95);
        fputs(", \"n_mv_lateral\": ", o);
        cli_json_num(o, 6 * cr.a95);
        fputs(", \"rms_5s\": [", o);
        for (size_t k = 0; k < cr.nwin; k++) { if (k) fputs(", ", o); cli_json_num(o, series[k]); }
        fputs("]}\n", o);
    } else {
        fputs("t,phi,phidot,y,ydot,acc_cg\n", o);
        for (size_t k = 0; k < m; k++) {
            double row[6] = {t[k], X[4 * k], X[4 * k + 1], X[4 * k + 2], X[4 * k + 3], acc[k]};
            for (int i = 0; i < 6; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
            fputc('\n', o);
        }
    }
    if ((rc = cli_commit_output(c, f))) goto out;
    if (c->plot) {
        char title[160], label[48];
        snprintf(title, sizeof title, "Lateral CG acceleration on %s at %g km/h", path, c->p.speed * 3.6);
        snprintf(label, sizeof label, "D = %g", c->p.damping);
        const double *plotted[1] = {acc};
        const char *labels[1] = {label};
        rc = fig_time(c, c->plot, title, t, m, plotted, labels, 1);
    }
out:
    free(beta); free(X); free(acc); free(yc); free(t); free(series);
    return rc;
}

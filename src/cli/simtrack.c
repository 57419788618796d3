/* skytrain program — simulate --track: the cabin driven in time by a measured
 * or synthesised profile, band-limited and resampled to the rate the model
 * and the EN 12299 Wd filter need (sky_track_simulate; docs/model.md,
 * "Resampling a measured profile"). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

/* One line on stderr for each thing the profile cannot resolve at this speed. */
static void warn_band(const cli *c, const char *path, const sky_track_run *r, double dx)
{
    sky_derived d;
    if (sky_derive(&c->p, &d, NULL)) return;
    const double v = c->p.speed, kmh = v * 3.6;
    /* the Wd plateau ends at f3 = 2 Hz (EN 12299 / ISO 2631-1); above it the
     * weighting falls as 1/f, below it the comfort figures need the profile */
    const double wd_f3 = 2.0;
    if (d.f0 > r->f_top)
        fprintf(stderr, "skytrain: %s: warning: %s: at %g km/h the %g m samples carry frequencies up to %.4g Hz "
                "only, below the cabin resonance %.4g Hz: the response is missing; use a finer profile (dx < %.4g m)\n",
                c->cmd, path, kmh, dx, r->f_top, d.f0, v / (2 * d.f0));
    else if (r->f_top < wd_f3)
        fprintf(stderr, "skytrain: %s: warning: %s: at %g km/h the %g m samples carry frequencies up to %.4g Hz "
                "only, below the end of the Wd plateau (%g Hz): the EN 12299 figures miss the track's shorter "
                "waves; use a finer profile (dx < %.4g m)\n", c->cmd, path, kmh, dx, r->f_top, wd_f3, v / (2 * wd_f3));
    if (2 * r->f_low > d.f0)
        fprintf(stderr, "skytrain: %s: warning: %s: at %g km/h the record (%.6g m, %.4g s) is shorter than two "
                "periods of the cabin resonance (%.4g Hz, %.4g m): the run never settles; use a record longer than "
                "%.4g m\n", c->cmd, path, kmh, v / r->f_low, 1 / r->f_low, d.f0, v / d.f0, 2 * v / d.f0);
}

/* ------------------------------------------------------- simulate --track */

int cli_simulate_track(cli *c, const char *path, double La, double Lb)
{
    if (!(c->p.speed > 0)) return cli_error(c, EXIT_USAGE, "--track needs --speed > 0");
    sky_profile *prof;
    sky_error e;
    sky_error_clear(&e);
    if (sky_profile_read(path, &prof, &e)) return cli_input_error(c, &e);
    if (sky_profile_column(prof, "crosslevel") < 0 &&
        (sky_profile_column(prof, "left") < 0 || sky_profile_column(prof, "right") < 0)) {
        size_t line = 1;   /* the header's line, from the reader that looks at it */
        sky_profile_reader *pr;
        if (sky_profile_open(path, &pr, NULL) == SKY_OK) {
            line = sky_profile_reader_header_line(pr);
            sky_profile_close(pr);
        }
        sky_profile_destroy(prof);
        return cli_error(c, EXIT_USAGE, "%s:%zu: needs a 'crosslevel' column or 'left' and 'right' columns", path, line);
    }
    const double v = c->p.speed, dx = prof->dx;
    /* the fine grid: the Wd filter's minimum rate, and the rate rule of the library */
    const double fs_min = sky_wfilter_min_rate(SKY_W_D);
    const double fs_rule = sky_track_rate(v, dx, fs_min);
    if (c->json && fs_rule > SKY_WFILTER_MAX_RATE) {
        sky_profile_destroy(prof);
        return cli_error(c, EXIT_USAGE, "%s: at %g km/h its %g m samples need %g Hz (%g per period of their band "
                         "limit %g Hz), above the %g Hz the Wd filter takes: use samples of at least %g m for "
                         "--json (the CSV has no such limit)", path, v * 3.6, dx, fs_rule, SKY_TRACK_OVERSAMPLE,
                         v / (2 * dx), SKY_WFILTER_MAX_RATE, SKY_TRACK_OVERSAMPLE * v / (2 * SKY_WFILTER_MAX_RATE));
    }
    double rows_est = fs_rule * (double)prof->n * dx / v;
    int rc = cli_check_memory(c, rows_est * 12 * sizeof(double), "the resampled simulation");
    if (rc) { sky_profile_destroy(prof); return rc; }
    sky_track_run r;
    rc = sky_track_simulate(&c->p, prof, La, Lb, fs_min, &r, &e);
    /* what the reader mended, once the run is under way (a refusal stays one line) */
    for (size_t i = 0; !rc && i < prof->nnotes; i++)
        fprintf(stderr, "skytrain: %s: note: %s\n", c->cmd, prof->notes[i]);
    sky_profile_destroy(prof);
    if (rc) {
        if (e.code == SKY_ENOMEM) return cli_lib_error(c, &e);
        return cli_error(c, cli_status_for(e.code), "%s: %s", path, e.msg);
    }
    warn_band(c, path, &r, dx);
    const size_t m = r.rows;
    double *t = malloc(m * sizeof *t), *series = NULL, *wd = NULL;
    if (!t) { rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
    for (size_t k = 0; k < m; k++) t[k] = r.t_first + (double)k * r.dt;
    /* the settled part: the last 90 % of the run's time span (start-up transient excluded) */
    const double t_from = t[0] + 0.1 * (t[m - 1] - t[0]);
    size_t from = 0;
    while (from < m && t[from] < t_from) from++;
    /* RMS of each series over the settled part, the samples taken over a power
     * of two near their largest so that the squares neither overflow nor
     * underflow (the same bits as the plain sums where those would not) */
    double cnt = (double)(m - from), rms[3];
    const double *ser[3] = {r.acc, r.phi, r.yc};
    for (int c2 = 0; c2 < 3; c2++) {
        double mx = sky_max_abs(ser[c2], from, m), sc = mx > 0 && isfinite(mx) ? ldexp(1.0, -ilogb(mx)) : 1.0, sum = 0;
        for (size_t k = from; k < m; k++) sum += (ser[c2][k] * sc) * (ser[c2][k] * sc);
        rms[c2] = sqrt(sum / cnt) / sc;
    }
    /* EN 12299 lateral figures of the settled part: Wd-weighted RMS, the 5 s RMS
     * series, its 95th percentile a_Y95 and the lateral contribution 6 a_Y95 */
    sky_comfort_axis_result cr = {NAN, NAN, 0};
    if (c->json) {
        /* the Wd filter runs over the whole run (primed with its first sample), so
         * that its own start-up falls before the settled part too; the figures are
         * then those of the weighted signal's settled part (comfort's windows and
         * percentile, unweighted there) */
        sky_wfilter *wf;
        if (sky_wfilter_create(SKY_W_D, r.fs, &wf, &e)) {
            rc = cli_error(c, cli_status_for(e.code), "%s (the resampled rate is %g Hz)", e.msg, r.fs);
            goto out;
        }
        size_t wlen = sky_comfort_window_samples(r.fs);
        series = malloc(((m - from) / wlen + 1) * sizeof *series);
        wd = malloc(m * sizeof *wd);
        if (!series || !wd) { sky_wfilter_destroy(wf); rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
        sky_wfilter_prime(wf, r.acc[0]);
        sky_wfilter_run(wf, r.acc, wd, m);
        sky_wfilter_destroy(wf);
        if (sky_comfort_signal(SKY_W_NONE, r.fs, wd + from, m - from, series, &cr, &e)) {
            rc = cli_lib_error(c, &e);
            goto out;
        }
        if (cr.nwin == 0)
            fprintf(stderr, "skytrain: %s: warning: %s: the settled part is %.4g s, shorter than one EN 12299 window "
                    "(5 s): a_y95, n_mv_lateral are null\n", c->cmd, path, t[m - 1] - t[from]);
    }
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    if (c->json) {
        fputs("{\"steady_amplitude\": ", o);
        cli_json_num(o, sky_max_abs(r.acc, m - m / 10, m));
        fputs(", \"peak\": ", o);
        cli_json_num(o, sky_max_abs(r.acc, 0, m));
        fprintf(o, ", \"steps\": %zu, \"dt\": ", m);
        cli_json_num(o, r.dt);
        fputs(", \"fs\": ", o);
        cli_json_num(o, r.fs);
        fputs(", \"f_top\": ", o);
        cli_json_num(o, r.f_top);
        fputs(", \"settled_from\": ", o);
        cli_json_num(o, t[from]);
        fputs(", \"steady_from\": ", o);
        cli_json_num(o, t[m - m / 10]);
        fputs(", \"rms_acc\": ", o);
        cli_json_num(o, rms[0]);
        fputs(", \"rms_phi\": ", o);
        cli_json_num(o, rms[1]);
        fputs(", \"rms_y_cg\": ", o);
        cli_json_num(o, rms[2]);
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
        /* columns comfort reads (t_s, ay: the CG's acceleration) and ones it skips
         * (a unit suffix); each displacement says whose it is, the joint's or the CG's */
        fputs("t_s,ay,phi_rad,phidot_radps,y_joint_m,ydot_joint_mps,y_cg_m,beta_rad\n", o);
        const double b = c->p.b;
        for (size_t k = 0; k < m; k++) {
            double row[8] = {t[k], r.acc[k], r.phi[k], r.dphi[k], b * r.beta[k], b * r.dbeta[k], r.yc[k], r.beta[k]};
            for (int i = 0; i < 8; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
            fputc('\n', o);
        }
    }
    if ((rc = cli_commit_output(c, f))) goto out;
    if (c->plot) {
        char title[160], label[48];
        const char *base = strrchr(path, '/');     /* the file's name: the title stays short */
        snprintf(title, sizeof title, "Lateral CG acceleration on %s at %g km/h", base ? base + 1 : path, v * 3.6);
        snprintf(label, sizeof label, "D = %g", c->p.damping);
        const double *plotted[1] = {r.acc};
        const char *labels[1] = {label};
        rc = fig_time(c, c->plot, title, t, m, plotted, labels, 1);
    }
out:
    sky_track_run_free(&r);
    free(t);
    free(series);
    free(wd);
    return rc;
}

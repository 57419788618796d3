/* skytrain program — the figures several commands draw. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

void fig_unwrap_deg(double *ph, size_t n)
{
    double prev = NAN;
    for (size_t k = 0; k < n; k++) {
        if (!isfinite(ph[k])) continue;
        if (isfinite(prev)) ph[k] += 360.0 * nearbyint((prev - ph[k]) / 360.0);
        prev = ph[k];
    }
}

double fig_phase_tick(const double *ph, size_t n)
{
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < n; k++)
        if (isfinite(ph[k])) { lo = fmin(lo, ph[k]); hi = fmax(hi, ph[k]); }
    return hi - lo > 360 ? 90 : hi - lo > 135 ? 45 : 0;
}

int fig_resonance(const cli *c, const char *path, const double *ratios, size_t nr, const double *eta,
                  size_t n, int logx)
{
    return fig_resonance_vehicle(c, path, ratios, nr, eta, n, logx, NULL);
}

int fig_resonance_vehicle(const cli *c, const char *path, const double *ratios, size_t nr, const double *eta,
                          size_t n, int logx, const fig_vehicle *v)
{
    size_t ns = nr + (v ? 3 : 0);       /* the vehicle: its curve, the operating line and point */
    double *mag = malloc((nr + 1) * n * sizeof *mag);
    sky_plot_series *s = malloc(ns * sizeof *s);
    char (*labels)[80] = malloc(ns * sizeof *labels);
    int rc;
    if (!mag || !s || !labels) {
        rc = cli_error(c, EXIT_RUNTIME, "out of memory for the figure");
        goto out;
    }
    for (size_t j = 0; j < nr + (v ? 1 : 0); j++) {
        double r = j < nr ? ratios[j] : v->ratio;
        for (size_t k = 0; k < n; k++) mag[j * n + k] = fabs(sky_eq6(r, eta[k]));
        snprintf(labels[j], sizeof labels[j], j < nr ? "J_C/J_B = %.3g" : "vehicle: %.3g", r);
        s[j] = (sky_plot_series){eta, mag + j * n, n, labels[j]};
    }
    static const double yrange[2] = {1e-3, 1e2};
    double opx[2], opy[1];
    if (v) {
        /* the operating point: a vertical line at its η and a dot on the vehicle's curve */
        opx[0] = opx[1] = v->eta;
        opy[0] = fabs(sky_eq6(v->ratio, v->eta));
        snprintf(labels[nr + 1], sizeof labels[nr + 1], "η = %.3g (%.4g km/h)", v->eta,
                 v->speed_kmh);
        s[nr + 1] = (sky_plot_series){opx, yrange, 2, labels[nr + 1]};
        s[nr + 2] = (sky_plot_series){opx, opy, 1, NULL};
    }
    sky_plot_panel pan = {"frequency ratio η = Ω/ω₀ [-]", "|a_CG| / (Ω² A b/a) [-]",
                          "Resonance diagram of the lateral CG acceleration, undamped (eq. 6)",
                          logx, 1, eta[0], eta[n - 1], yrange[0], yrange[1], s, ns, 0, 0};
    rc = cli_plot(c, path, &pan, 1);
out:
    free(mag);
    free(s);
    free(labels);
    return rc;
}

int fig_time(const cli *c, const char *path, const char *title, const double *t, size_t n,
             const double *const *acc, const char *const *labels, size_t ns)
{
    sky_plot_series s[8];
    if (ns > 8) ns = 8;
    for (size_t j = 0; j < ns; j++) s[j] = (sky_plot_series){t, acc[j], n, labels[j]};
    /* A long run hides the waveform: then the first panel shows the start (2 s, the
     * transient) and a second one the last 0.5 s (the steady state). */
    size_t npan = (t[n - 1] - t[0] > 2.0) ? 2 : 1;
    double t1 = npan == 2 ? t[0] + 2.0 : t[n - 1];
    size_t n1 = n;
    while (n1 > 1 && t[n1 - 1] > t1) n1--;
    sky_plot_series s1[8];
    for (size_t j = 0; j < ns; j++) s1[j] = (sky_plot_series){t, acc[j], n1, labels[j]};
    char top[160];
    snprintf(top, sizeof top, "%s%s", title, npan == 2 ? ": the first 2 s" : "");
    sky_plot_panel pan[2] = {
        {"time t [s]", "lateral CG acceleration a_CG [m/s²]", top, 0, 0, t[0], t1, NAN, NAN, s1, ns, 0, 0},
        {"time t [s]", "a_CG [m/s²]", "the last 0.5 s", 0, 0, t[n - 1] - 0.5, t[n - 1], NAN, NAN, s, ns, 0, 0},
    };
    if (npan == 2) {
        /* the zoom panel plots only its window, so its y range fits the steady state */
        size_t from = n;
        while (from > 0 && t[from - 1] >= t[n - 1] - 0.5) from--;
        static sky_plot_series z[8];
        for (size_t j = 0; j < ns; j++) z[j] = (sky_plot_series){t + from, acc[j] + from, n - from, labels[j]};
        pan[1].series = z;
    }
    return cli_plot(c, path, pan, npan);
}

/* The values along grid dimension d: speeds in km/h, or an axis' values. */
static double *dim_values(const sky_map_spec *spec, const sky_range *sr, size_t d, size_t n)
{
    double *v = malloc(n * sizeof *v);
    if (!v) return NULL;
    for (size_t i = 0; i < n; i++)
        v[i] = d == 0 ? sky_range_value(sr, i) : sky_map_axis_value(&spec->axes[d - 1], i);
    return v;
}

static void dim_label(const sky_map_spec *spec, size_t d, char *buf, size_t len)
{
    if (d == 0) { snprintf(buf, len, "speed v [km/h]"); return; }
    int p = spec->axes[d - 1].param;
    const char *u = sky_param_unit(p);
    if (strcmp(u, "-") == 0) snprintf(buf, len, "%s [-]", sky_param_name(p));
    else snprintf(buf, len, "%s [%s]", sky_param_name(p), u);
}

/* The grid dimension NAME names (0: speed), or -1. */
static int dim_named(const sky_map_spec *spec, const char *name, size_t len)
{
    if (len == 5 && strncmp(name, "speed", 5) == 0) return 0;
    for (size_t a = 0; a < spec->naxes; a++) {
        const char *pn = sky_param_name(spec->axes[a].param);
        if (strlen(pn) == len && strncmp(pn, name, len) == 0) return (int)a + 1;
    }
    return -1;
}

int fig_map_slice(const cli *c, const char *arg, const sky_map_plan *plan, const sky_map_spec *spec,
                  const sky_range *sr, fig_slice *sl)
{
    size_t shape[1 + SKY_MAP_MAX_AXES], ndim = sky_map_plan_shape(plan, shape), nsw = 0;
    memset(sl, 0, sizeof *sl);
    for (const char *p = arg; p && *p;) {
        size_t len = strcspn(p, ","), eq = strcspn(p, "=");
        char item[128];
        snprintf(item, sizeof item, "%.*s", (int)len, p);
        if (eq >= len || eq == 0)
            return cli_error(c, EXIT_USAGE, "--slice %s: give NAME=VALUE[,NAME=VALUE], NAME an axis of the grid "
                             "(speed or a --vary name), e.g. --slice speed=50", arg);
        int d = dim_named(spec, p, eq);
        if (d < 0 || shape[d] < 2)
            return cli_error(c, EXIT_USAGE, "--slice %s: %.*s is not a swept axis of this grid (a --speeds or "
                             "--vary axis with more than one value)", item, (int)eq, p);
        for (size_t k = 0; k < sl->n; k++)
            if (sl->dim[k] == (size_t)d)
                return cli_error(c, EXIT_USAGE, "--slice %s: %.*s is sliced twice", arg, (int)eq, p);
        char *end;
        double v = strtod(p + eq + 1, &end);
        if (end != p + len || end == p + eq + 1 || !isfinite(v))
            return cli_error(c, EXIT_USAGE, "--slice %s: the value is not a number", item);
        size_t best = 0;
        double bd = INFINITY, bv = 0;
        for (size_t i = 0; i < shape[d]; i++) {
            double g = d == 0 ? sky_range_value(sr, i) : sky_map_axis_value(&spec->axes[d - 1], i);
            if (fabs(g - v) < bd) { bd = fabs(g - v); best = i; bv = g; }
        }
        if (!(bd <= 1e-9 * fmax(fabs(v), fabs(bv)) + 1e-12))
            return cli_error(c, EXIT_USAGE, "--slice %s: %g is not a value of the grid's %.*s axis (nearest: %.10g)",
                             item, v, (int)eq, p, bv);
        sl->dim[sl->n] = (size_t)d;
        sl->at[sl->n++] = best;
        p += len;
        if (*p == ',') p++;
    }
    for (size_t d = 0; d < ndim; d++) {
        int cut = 0;
        for (size_t k = 0; k < sl->n; k++) cut |= sl->dim[k] == d;
        if (shape[d] > 1 && !cut) nsw++;
    }
    if (nsw > 2)
        return cli_error(c, EXIT_USAGE, "--plot: the grid has %zu swept axes and a figure shows two: pick the "
                         "plane with --slice NAME=VALUE[,NAME=VALUE] (e.g. --slice speed=%g)", nsw,
                         sky_range_value(sr, 0));
    if (nsw < 1)
        return cli_error(c, EXIT_USAGE, "--plot needs one or two swept axes (this grid has %zu%s)", nsw,
                         sl->n ? " left after --slice" : "");
    return 0;
}

/* The figure's caption: the excitation, the band, the fixed parameters (and
 * the sliced ones at their values). */
static void map_caption(const sky_map_spec *spec, const sky_range *sr, const size_t *shape, size_t ndim,
                        const fig_slice *sl, const char *source, char *buf, size_t len)
{
    size_t n = 0;
#define ADD(...) do { int k_ = snprintf(buf + n, n < len ? len - n : 0, __VA_ARGS__); \
                      if (k_ > 0) n = n + (size_t)k_ < len ? n + (size_t)k_ : len - 1; } while (0)
    ADD("%s, %.3g–%.3g cycles/m; ", source, spec->input.nmin, spec->input.nmax);
    int first = 1;
    for (int i = 0; i < SKY_PARAM_COUNT; i++) {
        int d = -1;                                      /* the grid dimension of parameter i */
        if (i == sky_param_index("speed")) d = 0;
        for (size_t a = 0; a < spec->naxes; a++) if (spec->axes[a].param == i) d = (int)a + 1;
        double v;
        if (d >= 0 && (size_t)d < ndim) {
            size_t at = 0;
            int fixed = shape[d] == 1;
            for (size_t k = 0; k < sl->n; k++) if (sl->dim[k] == (size_t)d) { fixed = 1; at = sl->at[k]; }
            if (!fixed) continue;
            v = d == 0 ? sky_range_value(sr, at) / 3.6 : sky_map_axis_value(&spec->axes[d - 1], at);
        } else {
            sky_params p = spec->base;
            v = *sky_param_field(&p, i);
        }
        /* the paper's symbols, in the order of the parameters (params.h) */
        static const char *sym[SKY_PARAM_COUNT] = {"m", "J_C", "l_c", "a", "b", "v", "l", "A", "D", "g"};
        static const char *unit[SKY_PARAM_COUNT] = {" kg", " kg m²", " m", " m", " m", " km/h", " m", " m", "", " m/s²"};
        ADD("%s%s = %.6g%s", first ? "" : ", ", sym[i], i == sky_param_index("speed") ? v * 3.6 : v, unit[i]);
        first = 0;
    }
#undef ADD
}

int fig_map(const cli *c, const char *path, const sky_map_plan *plan, const sky_map_spec *spec,
            const sky_range *sr, const fig_slice *sl, const char *source, const double *vals)
{
    size_t shape[1 + SKY_MAP_MAX_AXES], total = sky_map_plan_size(plan);
    size_t ndim = sky_map_plan_shape(plan, shape);
    size_t stride[1 + SKY_MAP_MAX_AXES], base = 0, swept[2], nsw = 0;
    for (size_t d = ndim; d-- > 0;) stride[d] = d + 1 < ndim ? stride[d + 1] * shape[d + 1] : 1;
    for (size_t d = 0; d < ndim; d++) {
        int cut = 0;
        for (size_t k = 0; k < sl->n; k++)
            if (sl->dim[k] == d) { cut = 1; base += sl->at[k] * stride[d]; }
        if (shape[d] > 1 && !cut && nsw < 2) swept[nsw++] = d;
    }
    char xl[96], yl[96], cap[1024], title[1200];
    map_caption(spec, sr, shape, ndim, sl, source, cap, sizeof cap);
    dim_label(spec, swept[0], xl, sizeof xl);
    size_t nx = shape[swept[0]], ny = nsw == 2 ? shape[swept[1]] : 1;
    double *xv = dim_values(spec, sr, swept[0], nx);
    double *z = malloc(2 * nx * ny * sizeof *z);     /* the plane: acc, then acc_wd */
    if (!xv || !z) { free(xv); free(z); return cli_error(c, EXIT_RUNTIME, "out of memory"); }
    for (size_t i = 0; i < nx; i++)
        for (size_t j = 0; j < ny; j++) {
            size_t k = base + i * stride[swept[0]] + (nsw == 2 ? j * stride[swept[1]] : 0);
            z[i * ny + j] = vals[k];
            z[nx * ny + i * ny + j] = vals[total + k];
        }
    int rc;
    if (nsw == 1) {
        sky_plot_series ser[2] = {{xv, z, nx, "RMS a_CG, unweighted"},
                                  {xv, z + nx, nx, "Wd-weighted (EN 12299)"}};
        snprintf(title, sizeof title, "Comfort map\n%s", cap);
        sky_plot_panel pan = {xl, "RMS a_CG [m/s²]", title, 0, 0, NAN, NAN, NAN, NAN, ser, 2, 0, 0};
        rc = cli_plot(c, path, &pan, 1);
    } else {
        dim_label(spec, swept[1], yl, sizeof yl);
        double *yv = dim_values(spec, sr, swept[1], ny);
        if (!yv) { free(xv); free(z); return cli_error(c, EXIT_RUNTIME, "out of memory"); }
        /* with speed on an axis the best design per speed (a line); else the best point */
        int best = swept[0] == 0 ? 'x' : swept[1] == 0 ? 'y' : 0;
        if (best) {
            size_t n = strlen(cap);
            snprintf(cap + n, sizeof cap - n, "; line: best per speed");
        }
        const char *t = c->fig_title ? (*c->fig_title ? c->fig_title : NULL)
                                     : "Comfort map: Wd-weighted lateral RMS a_w";
        sky_plot_map m = {xv, nx, yv, ny, z + nx * ny, xl, yl, "a_w [m/s²]",
                          t, 0, 8, !best, "a_w", cap, best};
        sky_error e;
        sky_error_clear(&e);
        rc = sky_plot_map_write(path, &m, &e) ? cli_lib_error(c, &e) : 0;
        free(yv);
    }
    free(xv);
    free(z);
    return rc;
}

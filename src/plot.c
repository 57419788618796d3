/* skytrain — publication-style line plots and heat maps with PLplot (see skytrain/plot.h).
 *
 * How a figure is made:
 *   1. Everything that can be checked without PLplot is checked first
 *      (extension, panels, series, limits, label encoding, axis ranges), so
 *      an SKY_EINVAL never leaves a file or touches PLplot.
 *   2. A fresh PLplot stream is made with plmkstrm (so no state leaks from or
 *      into other figures or the application's own streams), the device is
 *      checked to be available, and only then the output is opened with
 *      sky_atomic_open.  PLplot writes to the temporary file by name
 *      (plsfnam); our own FILE* on it is never written to, so commit's
 *      flush/close adds nothing.  plend1 ends and frees the stream, the
 *      previously current stream is restored, and the file is committed
 *      (renamed) or aborted (removed).
 *   3. PLplot's error paths: plabort messages are captured with plsError and
 *      an abort handler (nothing printed, the call fails with SKY_EPLOT);
 *      plexit would print and call exit(), so an exit handler longjmps back
 *      here instead and the call fails with SKY_EPLOT.  The handlers are
 *      process-wide in PLplot; they are installed for the duration of the
 *      call and reset to PLplot's defaults (NULL) afterwards.
 *
 * PLplot keeps global state and is not thread-safe; neither is this module.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include <plplot.h>
#include "internal.h"

/* ------------------------------------------------------------ look & feel */

/* Page geometry in design units ("px" below): the layout is planned in
 * these, a character of the tick labels being CHR_PX of them; on the page
 * that character is CHR_PT points (sky_plot_set_page), so a design unit is
 * CHR_PT / CHR_PX pt, and fig_g device units (cairo: px for PNG, pt for
 * SVG/PDF) while a figure is drawn. */
#define CHR_PT            9.0   /* tick label size on the page [pt]        */
#define MAX_PANELS         24
#define MARGIN_LEFT       108   /* room for y tick labels and the y label  */
#define MARGIN_RIGHT       32
#define MARGIN_TOP         22   /* without a title                         */
#define MARGIN_TOP_TITLE   48
#define MARGIN_BOTTOM      70
#define MARGIN_BOTTOM_BARE 44   /* tick labels only, no x label            */

#define CHR_MM            5.6   /* base character height [mm] (~16 px)     */
#define LABEL_SCALE       1.08  /* axis labels relative to tick labels     */
#define TITLE_SCALE       1.15
#define LEGEND_SCALE      0.92
#define LEGEND_SPACING    2.0   /* legend row pitch [character heights]    */
#define LEGEND_SPACING_BELOW 1.5   /* the same, a legend below the frame    */
#define LEGEND_LINE_FRAC  0.07  /* legend line sample [viewport widths]    */
#define LEGEND_OFFSET     0.018 /* legend inset from the frame [viewport]  */
#define LEGEND_LINE_PX     50   /* legend line sample [px]                 */
#define LEGEND_GAP_PX      14   /* frame to a legend right of it [px]      */
#define LEGEND_BELOW_PX   ((XLABEL_DISP + 1.2) * CHR_PX * LABEL_SCALE)   /* frame to a legend below it */

#define DATA_WIDTH        2.6
#define FRAME_WIDTH       1.1
#define GRID_WIDTH        0.8
#define MAX_LABEL_CHARS   200   /* cairo refuses (and prints) >= 500       */
#define AUTO_MARGIN       0.04  /* auto range margin, fraction of span     */
#define MAX_TICKS         500   /* major ticks on an axis with a given spacing */
#define PX_PER_MM   (72.0 / 25.4)  /* cairo devices: 72 device units per inch */
#define CHR_PX      (CHR_MM * PX_PER_MM)
#define FONT_RATIO  (4.0 / 3.0)  /* cairo: font size / PLplot character height (measured) */
#define DU_PER_PT   (CHR_PX * FONT_RATIO / CHR_PT)  /* design units per point of the page */

/* Device units per design unit of the figure being drawn (render sets it). */
static double fig_g = 1.0;

/* The page of the next figures (sky_plot_set_page); zeros: the defaults. */
static sky_plot_page page_set;

int sky_plot_set_page(const sky_plot_page *pg, sky_error *err)
{
    sky_error_clear(err);
    if (!pg) { memset(&page_set, 0, sizeof page_set); return SKY_OK; }
    double w = pg->width_in, h = pg->height_in, dpi = pg->dpi;
    if (w != 0 || h != 0) {
        if (!(w >= SKY_PLOT_MIN_WIDTH_IN && w <= SKY_PLOT_MAX_IN))
            return sky_fail(err, SKY_EINVAL, "figure width %g in is outside [%g, %g] in", w,
                            SKY_PLOT_MIN_WIDTH_IN, SKY_PLOT_MAX_IN);
        if (!(h >= SKY_PLOT_MIN_HEIGHT_IN && h <= SKY_PLOT_MAX_IN))
            return sky_fail(err, SKY_EINVAL, "figure height %g in is outside [%g, %g] in", h,
                            SKY_PLOT_MIN_HEIGHT_IN, SKY_PLOT_MAX_IN);
    }
    if (dpi != 0 && !(dpi >= SKY_PLOT_MIN_DPI && isfinite(dpi)))
        return sky_fail(err, SKY_EINVAL, "figure resolution %g dpi: it must be at least %g",
                        dpi, SKY_PLOT_MIN_DPI);
    double d = dpi != 0 ? dpi : SKY_PLOT_DEFAULT_DPI;
    double side = w != 0 ? fmax(w, h) : SKY_PLOT_DEFAULT_WIDTH_IN;
    if (!(floor(side * d + 0.5) <= SKY_PLOT_MAX_PIXELS))
        return sky_fail(err, SKY_EINVAL, "a figure of %g in at %g dpi is %.0f pixels wide or tall "
                        "(at most %d)", side, d, floor(side * d + 0.5), SKY_PLOT_MAX_PIXELS);
    page_set = *pg;
    return SKY_OK;
}

sky_plot_page sky_plot_get_page(size_t npanels)
{
    sky_plot_page pg = page_set;
    if (pg.width_in == 0) {
        pg.width_in = SKY_PLOT_DEFAULT_WIDTH_IN;
        pg.height_in = npanels > 1 ? SKY_PLOT_PANEL_HEIGHT_IN * (double)npanels : SKY_PLOT_DEFAULT_HEIGHT_IN;
    }
    if (pg.dpi == 0) pg.dpi = SKY_PLOT_DEFAULT_DPI;
    return pg;
}
#define YLABEL_DISP       4.6   /* y label centre from the frame [char heights], at least */
#define XLABEL_DISP       2.9
#define TICK_LABEL_GAP    1.0   /* between neighbouring x tick labels [char heights] */
#define LOG_MINOR_MIN_PX   40   /* decade length below which log minor ticks are left out */

/* Colour map 0 */
enum {
    COL_BG = 0, COL_FG = 1, COL_GRID = 2, COL_GRID_MINOR = 3, COL_LEGEND_BOX = 4,
    COL_SERIES0 = 5, N_SERIES_COLOURS = 7,
    COL_BLANK = COL_SERIES0 + N_SERIES_COLOURS,   /* heat map: cell without a value */
    COL_CONTOUR, COL_CONTOUR_LIGHT, COL_LABEL_BG, /* heat map: contours, text box (alpha) */
    N_COLOURS
};
static const PLINT cmap_r[N_COLOURS] = {255, 0, 214, 236, 170,   0, 213,   0, 204, 230,  86,  90, 200,  20, 255, 255};
static const PLINT cmap_g[N_COLOURS] = {255, 0, 214, 236, 170, 114,  94, 158, 121, 159, 180,  90, 200,  20, 255, 255};
static const PLINT cmap_b[N_COLOURS] = {255, 0, 214, 236, 170, 178,   0, 115, 167,   0, 233,  90, 200,  20, 255, 255};
/* Series colours (Okabe & Ito, colour-blind safe; yellow replaced by dark
 * grey, which reads on white): blue, vermillion, bluish green, reddish
 * purple, orange, sky blue, grey.  After seven series the colours repeat
 * with dashed line styles. */

/* ------------------------------------------------------ PLplot error trap */

static jmp_buf plot_jmp;
static volatile int plot_trap_active;
static volatile int plot_aborted;
static char plot_msg[256];

static void copy_msg(const char *m)
{
    if (plot_msg[0]) return;               /* keep the first one */
    if (!m) m = "";
    size_t n = strlen(m);
    while (n > 0 && (m[n - 1] == '\n' || m[n - 1] == ' ')) n--;
    while (n > 0 && (*m == '\n' || *m == ' ')) { m++; n--; }
    if (n >= sizeof plot_msg) n = sizeof plot_msg - 1;
    memcpy(plot_msg, m, n);
    plot_msg[n] = '\0';
}

/* plexit(): PLplot would print, plend() and exit().  Jump back instead. */
static int on_plexit(const char *msg)
{
    if (plot_trap_active) {
        copy_msg(msg);
        longjmp(plot_jmp, 1);
    }
    return 1;
}

/* plabort(): the operation is skipped; remember that it happened. */
static void on_plabort(const char *msg)
{
    if (plot_trap_active) {
        plot_aborted = 1;
        copy_msg(msg);
    }
}

/* ------------------------------------------------------------- utilities */

static const char *device_for(const char *path)
{
    static const struct { const char *ext, *dev; } map[] = {
        {".png", "pngcairo"}, {".svg", "svgcairo"}, {".pdf", "pdfcairo"},
    };
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    const char *dot = strrchr(base, '.');
    if (!dot || strlen(dot) != 4) return NULL;
    char low[5];
    for (int i = 0; i < 4; i++) {
        char c = dot[i];
        low[i] = (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
    }
    low[4] = '\0';
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (strcmp(low, map[i].ext) == 0) return map[i].dev;
    return NULL;
}

static int utf8_valid(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    while (*p) {
        unsigned c = *p;
        int n;
        if (c < 0x80) { p++; continue; }
        else if (c >= 0xC2 && c <= 0xDF) n = 1;
        else if (c >= 0xE0 && c <= 0xEF) n = 2;
        else if (c >= 0xF0 && c <= 0xF4) n = 3;
        else return 0;
        unsigned cp = c & (0x3Fu >> n);
        for (int i = 1; i <= n; i++) {
            if ((p[i] & 0xC0) != 0x80) return 0;
            cp = (cp << 6) | (p[i] & 0x3Fu);
        }
        if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10FFFF)) ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return 0;
        p += n + 1;
    }
    return 1;
}

/* Data value -> plotting coordinate; 0 if it cannot be drawn. */
static int axis_tr(double v, int logax, double *out)
{
    if (!isfinite(v)) return 0;
    if (logax) {
        if (v <= 0) return 0;
        v = log10(v);
    }
    *out = v;
    return 1;
}

/* --------------------------------------------------------------- ranges */

typedef struct axis_range { double lo, hi; int log; } axis_range;

/* How one axis is ticked and labelled (see "ticks" below). */
typedef struct tick_plan {
    int log;        /* ticks at decades (PLplot's own spacing)               */
    double step;    /* linear: major tick spacing; ticks at k * step         */
    int nsub;       /* linear: minor intervals per major one                 */
    int sci;        /* linear: m×10^e labels instead of plain ones           */
    int prec;       /* decimals of the plain label, or of the mantissa       */
    double every;   /* only ticks k with k % every == 0 are labelled         */
    int minor;      /* draw minor ticks (and, on a log axis, minor grid)     */
    unsigned mant;  /* log: also label m×10^e for each bit m (2..9) set      */
} tick_plan;

/* The lines above a panel: its title wrapped to the page width, then the
 * caption (the title's text after a newline, a heat map's caption) in
 * smaller lines; height: the room they take above the frame [px]. */
enum { HEAD_MAX = 8, HEAD_BYTES = 240 };
typedef struct heading {
    int n;
    char line[HEAD_MAX][HEAD_BYTES];
    double scale[HEAD_MAX];
    double height;
    double skip;           /* room under it for a y label above the frame [px] */
    double bottom;         /* margin under the frame [px]: tick labels and x label */
    int no_xlabel;         /* the x label is left to the panel below (the same text) */
} heading;

typedef struct panel_plan {
    const sky_plot_panel *p;
    axis_range x, y;
    tick_plan tx, ty;
    const char *caption;   /* heat map: m->caption */
    const char *note;      /* heat map: the best point lies on the grid's edge */
    heading head;
    double head0;          /* the first panel's heading height [px] (the top of the page) */
    int head_done;         /* head planned already (heat map: on the whole page width) */
    int no_legend;         /* the same legend as the panel above's: not repeated */
    int legend_out;        /* every corner of the frame would cover data: the legend goes */
                           /* 1: right of the frame, 2: below the x label               */
    double legend_room;    /* the room it takes there [px] */
} panel_plan;

/* Width used to widen a degenerate range around v. */
static double widen_by(double v, int logax)
{
    if (logax) return 0.5;                 /* half a decade */
    return v != 0 ? 0.1 * fabs(v) : 1.0;
}

static int finish_range(axis_range *a, double dlo, double dhi, double glo, double ghi,
                        size_t ip, char axis, sky_error *err)
{
    int alo = isnan(glo), ahi = isnan(ghi);
    double lo = dlo, hi = dhi;
    if (!alo && !axis_tr(glo, a->log, &lo))
        return sky_fail(err, SKY_EINVAL, "panel %zu: %cmin = %g is not a valid limit%s",
                        ip, axis, glo, a->log ? " for a logarithmic axis (must be > 0)" : "");
    if (!ahi && !axis_tr(ghi, a->log, &hi))
        return sky_fail(err, SKY_EINVAL, "panel %zu: %cmax = %g is not a valid limit%s",
                        ip, axis, ghi, a->log ? " for a logarithmic axis (must be > 0)" : "");
    if (alo || ahi) {
        double scale = fmax(fabs(lo), fabs(hi));
        if (!(hi - lo > 1e-12 * scale)) {          /* degenerate or inverted */
            if (alo && ahi) {
                double c = 0.5 * lo + 0.5 * hi, w = widen_by(c, a->log);
                lo = c - w; hi = c + w;
            } else if (ahi) {
                hi = lo + 2 * widen_by(lo, a->log);
            } else {
                lo = hi - 2 * widen_by(hi, a->log);
            }
        } else if (!a->log || axis == 'y') {
            /* a small margin; none on a logarithmic x axis, where the data
             * are usually a sweep whose ends are the natural limits */
            double m = AUTO_MARGIN * hi - AUTO_MARGIN * lo;
            if (alo) lo -= m;
            if (ahi) hi += m;
        }
        /* a logarithmic axis is labelled at decades: show at least two */
        if (a->log && floor(hi + 1e-9) - ceil(lo - 1e-9) < 1) {
            if (alo) lo = floor(lo + 1e-9);
            if (ahi) hi = ceil(hi - 1e-9);
            if (floor(hi + 1e-9) - ceil(lo - 1e-9) < 1) {
                if (ahi) hi = floor(hi + 1e-9) + 1;
                else lo = ceil(lo - 1e-9) - 1;
            }
        }
    }
    if (!isfinite(lo) || !isfinite(hi) || !isfinite(hi - lo) || !(lo < hi))
        return sky_fail(err, SKY_EINVAL, "panel %zu: empty or unusable %c range [%g, %g]%s",
                        ip, axis, a->log ? pow(10, lo) : lo, a->log ? pow(10, hi) : hi,
                        a->log ? " (logarithmic)" : "");
    a->lo = lo;
    a->hi = hi;
    return SKY_OK;
}

static int check_text(const char *s, size_t ip, const char *what, sky_error *err)
{
    if (s && !utf8_valid(s))
        return sky_fail(err, SKY_EINVAL, "panel %zu: %s is not valid UTF-8", ip, what);
    return SKY_OK;
}

/* A requested tick spacing: 0 (or NaN) is automatic, and it is ignored on a
 * logarithmic axis; otherwise it must be finite, positive and not give
 * more than MAX_TICKS ticks. */
static int check_tick(double t, const axis_range *a, size_t ip, char axis, sky_error *err)
{
    if (isnan(t) || t == 0) return SKY_OK;
    if (!(t > 0) || !isfinite(t))
        return sky_fail(err, SKY_EINVAL, "panel %zu: %ctick = %g is not a valid tick spacing "
                        "(must be > 0; 0: automatic)", ip, axis, t);
    if (a->log) return SKY_OK;
    double n = (a->hi - a->lo) / t;
    if (!(n <= MAX_TICKS))
        return sky_fail(err, SKY_EINVAL, "panel %zu: %ctick = %g gives %.3g ticks on [%g, %g] "
                        "(at most %d)", ip, axis, t, n, a->lo, a->hi, MAX_TICKS);
    return SKY_OK;
}

static int plan_panel(const sky_plot_panel *p, size_t ip, panel_plan *out, sky_error *err)
{
    int rc;
    out->p = p;
    out->x.log = p->logx != 0;
    out->y.log = p->logy != 0;
    if ((rc = check_text(p->xlabel, ip, "xlabel", err)) ||
        (rc = check_text(p->ylabel, ip, "ylabel", err)) ||
        (rc = check_text(p->title, ip, "title", err)))
        return rc;
    if (p->nseries > 0 && !p->series)
        return sky_fail(err, SKY_EINVAL, "panel %zu: %zu series but no series array", ip, p->nseries);
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    size_t npts = 0;
    for (size_t k = 0; k < p->nseries; k++) {
        const sky_plot_series *s = &p->series[k];
        if (s->n > 0 && (!s->x || !s->y))
            return sky_fail(err, SKY_EINVAL, "panel %zu, series %zu: %zu points but no %s array",
                            ip, k, s->n, !s->x ? "x" : "y");
        if (s->label && !utf8_valid(s->label))
            return sky_fail(err, SKY_EINVAL, "panel %zu, series %zu: label is not valid UTF-8", ip, k);
        for (size_t i = 0; i < s->n; i++) {
            double u, v;
            if (!axis_tr(s->x[i], out->x.log, &u) || !axis_tr(s->y[i], out->y.log, &v)) continue;
            npts++;
            if (u < xlo) xlo = u;
            if (u > xhi) xhi = u;
            if (v < ylo) ylo = v;
            if (v > yhi) yhi = v;
        }
    }
    if (npts == 0)
        return sky_fail(err, SKY_EINVAL, "panel %zu%s%s%s: no finite point to draw%s", ip,
                        p->title ? " (\"" : "", p->title ? p->title : "", p->title ? "\")" : "",
                        (p->logx || p->logy) ? " (values <= 0 cannot be shown on a logarithmic axis)" : "");
    if ((rc = finish_range(&out->x, xlo, xhi, p->xmin, p->xmax, ip, 'x', err))) return rc;
    if ((rc = finish_range(&out->y, ylo, yhi, p->ymin, p->ymax, ip, 'y', err))) return rc;
    if ((rc = check_tick(p->xtick, &out->x, ip, 'x', err))) return rc;
    if ((rc = check_tick(p->ytick, &out->y, ip, 'y', err))) return rc;
    return SKY_OK;
}

/* ----------------------------------------------------------------- ticks
 *
 * PLplot's own labels have a fixed number of significant digits, so on a
 * narrow range (0.99995 .. 1.00005) neighbours read the same, and it moves
 * the common power of ten into a separate "(x10^-5)" that can fall off the
 * page.  So the ticks are planned here and PLplot only draws them: the
 * spacing is given to plbox, and the labels come from a label function
 * ("o" option), which also suppresses the separate scale factor.
 *
 * Linear axis: ticks at k * step (k integer); the step is the requested one
 * or the finest 1-2-5 step whose labels fit.  Labels are plain numbers with
 * just enough decimals to be exact to 1/1000 of the step (so neighbours
 * always differ), or m×10^e when that is shorter and the plain form is long
 * (huge or tiny magnitudes).  Logarithmic axis: PLplot's decades, labelled
 * 10^e, and with fewer than two decades in the limits also m×10^e between
 * them (drawn here; PLplot labels decades only).  Minor log ticks are left
 * out where decades are too close for them.  Where labels would still
 * collide, only every 2nd, 5th, 10th, ...
 * tick is labelled.  Label widths are estimated from the sans font's
 * advances (DejaVu Sans, the widest common one, measured through cairo). */

/* Estimated width of label text s in character heights. */
static double label_width(const char *s)
{
    double w = 0;
    int sup = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (p[0] == '#' && (p[1] == 'u' || p[1] == 'd')) {
            sup += p[1] == 'u' ? 1 : -1;
            p++;
            continue;
        }
        double cw;
        if (*p >= '0' && *p <= '9') cw = 0.82;
        else if (*p == '.') cw = 0.45;
        else if (*p == '-') cw = 0.51;
        else if (p[0] == 0xC3 && p[1] == 0x97) { cw = 1.14; p++; }      /* × */
        else if ((*p & 0xC0) == 0x80) cw = 0;
        else cw = 0.82;
        w += sup > 0 ? 0.77 * cw : cw;
    }
    return w;
}

/* Index range [k0, k1] of the ticks inside the axis (k1 < k0: none).  PLplot
 * widens the window by 1e-5 of its span when it decides what is inside. */
static void tick_span(const tick_plan *t, const axis_range *a, double *k0, double *k1)
{
    double step = t->log ? 1.0 : t->step, tol = 1e-5 * (a->hi - a->lo) / step + 1e-9;
    *k0 = ceil(a->lo / step - tol);
    *k1 = floor(a->hi / step + tol);
}

/* The number at tick k without any decoration: "%.*f" or "%.*e". */
static void tick_number(const tick_plan *t, int sci, int prec, double k, char *buf, size_t n)
{
    double v = k == 0 ? 0.0 : k * t->step;
    snprintf(buf, n, sci ? "%.*e" : "%.*f", prec, v);
    if (buf[0] == '-' && strspn(buf + 1, "0.") == strlen(buf + 1))   /* no "-0.00" */
        memmove(buf, buf + 1, strlen(buf));
}

/* Label text of tick k ("" if it is not labelled). */
static void tick_text(const tick_plan *t, double k, char *s, size_t n)
{
    if (fmod(k, t->every) != 0) { s[0] = '\0'; return; }
    if (t->log) { snprintf(s, n, "10#u%.0f#d", k); return; }
    if (t->sci && k != 0) {
        char num[64], *e;
        tick_number(t, 1, t->prec, k, num, sizeof num);
        e = strchr(num, 'e');
        if (e) {
            *e = '\0';
            snprintf(s, n, "%s×10#u%d#d", num, atoi(e + 1));
            return;
        }
    }
    tick_number(t, 0, t->prec, k, s, n);
}

/* PLplot's label callback: value is a tick position (a decade exponent on
 * a logarithmic axis), accumulated in steps, so snap it to its index. */
static void tick_label_cb(PLINT axis, PLFLT value, char *label, PLINT length, PLPointer data)
{
    const panel_plan *pp = data;
    const tick_plan *t = axis == PL_X_AXIS ? &pp->tx : &pp->ty;
    double k = nearbyint(t->log ? value : value / t->step);
    if (length <= 0) return;
    tick_text(t, k, label, (size_t)length);
}

/* Fewest decimals (plain or mantissa) that state every tick to 1/1000 of
 * the step; -1 if even the most precise form does not. */
static int tick_precision(const tick_plan *t, int sci, double k0, double k1)
{
    char buf[400];
    for (int prec = 0; prec <= (sci ? 16 : 20); prec++) {
        int ok = 1;
        for (double k = k0; ok && k <= k1; k++) {
            tick_number(t, sci, prec, k, buf, sizeof buf);
            ok = fabs(strtod(buf, NULL) - k * t->step) <= 1e-3 * t->step;
        }
        if (ok) return prec;
    }
    return -1;
}

/* Widest label [char heights] of the labelled ticks in [k0, k1]. */
static double widest_label(const tick_plan *t, double k0, double k1)
{
    char s[400];
    double w = 0;
    for (double k = k0; k <= k1; k++) {
        tick_text(t, k, s, sizeof s);
        w = fmax(w, label_width(s));
    }
    return w;
}

/* Plain or scientific labels, and their precision, for t->step. */
static void choose_format(tick_plan *t, const axis_range *a)
{
    double k0, k1;
    tick_span(t, a, &k0, &k1);
    t->sci = 0;
    t->prec = 0;
    if (k1 < k0) return;
    int pf = tick_precision(t, 0, k0, k1), ps = tick_precision(t, 1, k0, k1);
    if (pf < 0) pf = 20;
    if (ps < 0) ps = 16;
    t->prec = pf;
    double wf = widest_label(t, k0, k1);
    char s[400];
    size_t nf = 0;
    for (double k = k0; k <= k1; k++) {
        tick_text(t, k, s, sizeof s);
        if (strlen(s) > nf) nf = strlen(s);
    }
    t->sci = 1;
    t->prec = ps;
    double ws = widest_label(t, k0, k1);
    if (!(nf > 7 && ws < wf)) { t->sci = 0; t->prec = pf; }
}

/* Labels between the decades of a logarithmic axis that shows fewer than
 * two of them (explicit limits), e.g. 2, 3, 5 on 1.5 .. 6, which PLplot
 * cannot label itself: positions (log10) and texts of those inside. */
enum { MAX_EXTRA = 40 };
typedef struct extra_labels { int n; double at[MAX_EXTRA]; char text[MAX_EXTRA][48]; } extra_labels;

static void log_extras(const tick_plan *t, const axis_range *a, unsigned mant, extra_labels *x)
{
    x->n = 0;
    if (!t->log || !mant) return;
    double tol = 1e-5 * (a->hi - a->lo);
    for (double e = floor(a->lo); e <= ceil(a->hi) && x->n < MAX_EXTRA; e++)
        for (int m = 2; m <= 9 && x->n < MAX_EXTRA; m++) {
            double at = e + log10((double)m);
            if (!(mant & (1u << m)) || at < a->lo - tol || at > a->hi + tol) continue;
            if (e >= -4 && e <= 5)
                snprintf(x->text[x->n], sizeof x->text[0], "%.*f", e < 0 ? (int)-e : 0, m * pow(10.0, e));
            else
                snprintf(x->text[x->n], sizeof x->text[0], "%d×10#u%.0f#d", m, e);
            x->at[x->n++] = at;
        }
}

/* Widest tick label of t [char heights], the extra log labels included. */
static double axis_widest(const tick_plan *t, const axis_range *a)
{
    double k0, k1;
    extra_labels x;
    tick_span(t, a, &k0, &k1);
    double w = widest_label(t, k0, k1);
    log_extras(t, a, t->mant, &x);
    for (int i = 0; i < x.n; i++) w = fmax(w, label_width(x.text[i]));
    return w;
}

/* Which extra labels a logarithmic axis with fewer than two labelled
 * decades gets: the densest of 2..9, {2, 3, 5}, {2, 5}, {3} that fits. */
static unsigned choose_extras(const tick_plan *t, const axis_range *a, double len_px, int horizontal)
{
    static const unsigned sets[] = {0x3FC, (1u << 2) | (1u << 3) | (1u << 5), (1u << 2) | (1u << 5), 1u << 3};
    double k0, k1;
    tick_span(t, a, &k0, &k1);
    if (k1 - k0 >= 1) return 0;
    for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) {
        extra_labels x;
        log_extras(t, a, sets[i], &x);
        /* all labels in order: the extras and the (at most one) decade */
        double at[MAX_EXTRA + 1], w[MAX_EXTRA + 1];
        int n = 0, fits = 1;
        for (int j = 0; j < x.n; j++) { at[n] = x.at[j]; w[n++] = label_width(x.text[j]); }
        if (k1 == k0) {
            char s[64];
            tick_text(t, k0, s, sizeof s);
            at[n] = k0;
            w[n++] = label_width(s);
            for (int j = n - 1; j > 0 && at[j - 1] > at[j]; j--) {    /* into place */
                double ta = at[j], tw = w[j];
                at[j] = at[j - 1]; w[j] = w[j - 1];
                at[j - 1] = ta; w[j - 1] = tw;
            }
        }
        for (int j = 1; j < n && fits; j++) {
            double pitch = (at[j] - at[j - 1]) / (a->hi - a->lo) * len_px;
            double need = horizontal ? 0.5 * (w[j] + w[j - 1]) + TICK_LABEL_GAP : 1.8;
            fits = pitch >= need * CHR_PX;
        }
        if (fits) return sets[i];
    }
    return 0;
}

/* Do the labels of t fit along an axis len_px long? */
static int labels_fit(const tick_plan *t, const axis_range *a, double len_px, int horizontal)
{
    double k0, k1;
    tick_span(t, a, &k0, &k1);
    if (k1 <= k0) return 1;
    double pitch = t->every * (t->log ? 1.0 : t->step) / (a->hi - a->lo) * len_px;
    double need = horizontal ? widest_label(t, k0, k1) + TICK_LABEL_GAP : (t->log ? 2.0 : 1.8);
    return pitch >= need * CHR_PX;
}

/* The 1-2-5 number >= x (x > 0). */
static double nice_ceil(double x)
{
    double p = pow(10.0, floor(log10(x)));
    static const double m[] = {1, 2, 5, 10};
    for (int i = 0; i < 4; i++)
        if (m[i] * p >= x * (1 - 1e-9)) return m[i] * p;
    return 10 * p;
}

/* Is x (> 0) 1, 2, 2.5, 3 or 5 times a power of ten? */
static int is_round(double x)
{
    double m = x / pow(10.0, floor(log10(x) + 1e-9));
    static const double ok[] = {1, 2, 2.5, 3, 5, 10};
    for (int i = 0; i < 6; i++)
        if (fabs(m - ok[i]) < 1e-6 * ok[i]) return 1;
    return 0;
}

/* Minor intervals per major step: round minor ticks at least 5 px apart. */
static int minor_count(double step, double step_px)
{
    static const int cand[] = {5, 4, 2, 3, 10, 6, 8, 9};
    for (int i = 0; i < 8; i++)
        if (step_px / cand[i] >= 5 && is_round(step / cand[i])) return cand[i];
    return 1;
}

static void plan_axis(tick_plan *t, const axis_range *a, double want, double len_px, int horizontal)
{
    double range = a->hi - a->lo;
    memset(t, 0, sizeof *t);
    t->every = 1;
    t->log = a->log;
    if (t->log) {
        while (!labels_fit(t, a, len_px, horizontal) && t->every < 1e4) t->every = nice_ceil(1.5 * t->every);
        /* 2..9 in every decade: a smear when decades are close together */
        t->minor = len_px / range >= LOG_MINOR_MIN_PX;
        t->mant = choose_extras(t, a, len_px, horizontal);
        return;
    }
    if (want > 0 && isfinite(want)) {
        t->step = want;
        choose_format(t, a);
        while (!labels_fit(t, a, len_px, horizontal) && t->every < MAX_TICKS)
            t->every = nice_ceil(1.5 * t->every);
    } else {
        double maxn = horizontal ? len_px / (5.5 * CHR_PX) : len_px / (3.2 * CHR_PX);
        maxn = fmin(fmax(floor(maxn), 2), horizontal ? 10 : 8);
        t->step = nice_ceil(range / maxn);
        for (int i = 0; i < 100; i++) {
            choose_format(t, a);
            double next = nice_ceil(1.5 * t->step);
            if (labels_fit(t, a, len_px, horizontal) || t->step > range || !isfinite(next)) break;
            t->step = next;
        }
    }
    t->nsub = minor_count(t->step, t->step / range * len_px);
    t->minor = t->nsub > 1;
}

/* Horizontal extent [char heights] beyond the axis ends of the x labels of
 * t on an axis len_px long: *before (left of it) and *after (right). */
static void label_overhang(const tick_plan *t, const axis_range *a, double len_px,
                           double *before, double *after)
{
    double k0, k1;
    char s[400];
    extra_labels x;
    tick_span(t, a, &k0, &k1);
    log_extras(t, a, t->mant, &x);
    *before = *after = 0;
    for (double k = k0; k <= k1 + x.n; k++) {
        double at;
        if (k <= k1) {
            tick_text(t, k, s, sizeof s);
            at = t->log ? k : k * t->step;
        } else {
            int j = (int)(k - k1) - 1;
            snprintf(s, sizeof s, "%s", x.text[j]);
            at = x.at[j];
        }
        if (!*s) continue;
        double pos = (at - a->lo) / (a->hi - a->lo) * len_px / CHR_PX;
        double w = label_width(s);
        *before = fmax(*before, 0.5 * w - pos);
        *after = fmax(*after, pos + 0.5 * w - len_px / CHR_PX);
    }
}

/* Page layout shared by all panels */
typedef struct fig_layout {
    double left, right;    /* margins [px] */
    double ylabel_disp;    /* y label centre from the frame [char heights] */
} fig_layout;

/* Rows of panel ip of np: the first panel's heading (head0) at the top of
 * the page, the rest shared out equally; a later panel's own heading within
 * its share. */
static void panel_rows(double H, size_t ip, size_t np, const heading *h, double head0, double *top, double *bot)
{
    double slot = (H - head0) / (double)np;
    *top = head0 + slot * (double)ip + (ip > 0 ? h->height : 0);
    *bot = head0 + slot * (double)(ip + 1) - h->bottom;
}

/* The same for a planned panel: a legend below it takes room at the bottom. */
static void plan_rows(const struct panel_plan *pp, double H, size_t ip, size_t np, double *top, double *bot);

/* Width of prose at scale 1 per character [char heights]: DejaVu Sans
 * averages about 0.6 em, and the em is FONT_RATIO character heights. */
#define TEXT_EM_CHR 0.72
#define CAPTION_SCALE 0.92
#define HEAD_PITCH   1.35   /* line pitch [char heights of the line above] */
#define HEAD_FIRST   1.4    /* the frame to the lowest line [its char heights] */

/* Append s[0..len) to h as lines of at most avail px, broken at spaces. */
static void head_wrap(heading *h, const char *s, size_t len, double scale, double avail)
{
    size_t maxc = (size_t)fmax(8.0, floor(avail / (TEXT_EM_CHR * CHR_PX * scale)));
    size_t i = 0;
    while (i < len && h->n < HEAD_MAX) {
        while (i < len && s[i] == ' ') i++;
        if (i >= len) break;
        size_t j = i, cps = 0, brk = 0;
        while (j < len && (cps < maxc || (s[j] & 0xC0) == 0x80)) {
            if ((s[j] & 0xC0) != 0x80) cps++;
            j++;
            if (j < len && s[j] == ' ') brk = j;
        }
        if (j < len && brk > i) j = brk;                     /* break at the last space */
        while (j < len && j > i && (s[j] & 0xC0) == 0x80) j--; /* never inside a character */
        size_t n = j - i;
        if (n >= HEAD_BYTES) n = HEAD_BYTES - 1;
        while (n > 0 && ((unsigned char)s[i + n] & 0xC0) == 0x80 && i + n < len) n--;
        memcpy(h->line[h->n], s + i, n);
        h->line[h->n][n] = '\0';
        h->scale[h->n++] = scale;
        i += n;
    }
}

#define YLABEL_ABOVE_PX (1.5 * CHR_PX * LABEL_SCALE)
#define YLABEL_OVER_PX   60   /* a y label may reach this far beyond the frame (both ends together) */

/* Characters (code points) of s, at most MAX_LABEL_CHARS. */
static double label_chars(const char *s)
{
    size_t cps = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++)
        if ((*p & 0xC0) != 0x80) cps++;
    return (double)(cps > MAX_LABEL_CHARS ? MAX_LABEL_CHARS : cps);
}

/* Plan the heading of a panel with title t and caption cap on a page W px wide. */
#define HEAD_SHARE 0.36   /* the heading's most of the page height */

static void plan_heading(heading *h, const char *t, const char *cap, const char *note, double W, double H, int sub)
{
    h->n = 0;
    h->skip = 0;
    h->bottom = MARGIN_BOTTOM;
    h->no_xlabel = 0;
    double avail = W - 16;
    int nt = 0;                        /* lines of the title proper */
    if (t) {
        size_t nl = strcspn(t, "\n");
        head_wrap(h, t, nl, sub ? CAPTION_SCALE : TITLE_SCALE, avail);   /* a lower panel's: smaller */
        nt = h->n;
        if (t[nl]) head_wrap(h, t + nl + 1, strlen(t + nl + 1), CAPTION_SCALE, avail);
    }
    if (cap) head_wrap(h, cap, strlen(cap), CAPTION_SCALE, avail);
    int nc = h->n;                     /* title and caption lines; the note's follow */
    if (note) head_wrap(h, note, strlen(note), CAPTION_SCALE, avail);
    if (h->n == 0) { h->height = MARGIN_TOP; return; }
    for (;;) {
        double off = HEAD_FIRST * CHR_PX * h->scale[h->n - 1];
        for (int i = h->n - 2; i >= 0; i--) off += HEAD_PITCH * CHR_PX * h->scale[i];
        h->height = off + CHR_PX * h->scale[0] + (sub ? 4 : 12);
        /* at most HEAD_SHARE of the page: the caption loses its last lines
         * (the one left ends in an ellipsis); the title and the note stay */
        if (h->height <= HEAD_SHARE * H || nc - 1 < nt + 1) break;
        memmove(h->line[nc - 1], h->line[nc], (size_t)(h->n - nc) * sizeof h->line[0]);
        memmove(&h->scale[nc - 1], &h->scale[nc], (size_t)(h->n - nc) * sizeof h->scale[0]);
        h->n--;
        nc--;
        size_t len = strlen(h->line[nc - 1]);
        if (len + 4 < HEAD_BYTES && nc - 1 >= nt) {
            while (len > 0 && h->line[nc - 1][len - 1] == ' ') len--;
            if (len >= 4 && strcmp(h->line[nc - 1] + len - 3, "…") == 0) len -= 3;
            memcpy(h->line[nc - 1] + len, " …", 5);
        }
    }
}

/* The legend's estimated size in px, rows and columns (see draw_legend). */
typedef struct legend_est { size_t n, nrow, ncol, maxcp; double w, h; } legend_est;

/* Frame to a legend below it: under the x label, or the tick labels alone. */
static double legend_below_px(const heading *h)
{
    return h->no_xlabel ? 2.0 * CHR_PX : LEGEND_BELOW_PX;
}

/* Do panels a and b have the same legend (the same labels in order)? */
static int same_legend(const sky_plot_panel *a, const sky_plot_panel *b)
{
    size_t i = 0, j = 0;
    for (;;) {
        while (i < a->nseries && !(a->series[i].label && *a->series[i].label)) i++;
        while (j < b->nseries && !(b->series[j].label && *b->series[j].label)) j++;
        if (i == a->nseries || j == b->nseries) return i == a->nseries && j == b->nseries;
        if (strcmp(a->series[i].label, b->series[j].label) != 0 || i != j) return 0;
        i++;
        j++;
    }
}

static void legend_estimate(const sky_plot_panel *p, double vp_h, double W, int outside, legend_est *le)
{
    memset(le, 0, sizeof *le);
    for (size_t k = 0; k < p->nseries; k++) {
        const char *l = p->series[k].label;
        if (!l || !*l) continue;
        le->n++;
        size_t cp = 0;
        for (const unsigned char *q = (const unsigned char *)l; *q; q++) if ((*q & 0xC0) != 0x80) cp++;
        if (cp > MAX_LABEL_CHARS) cp = MAX_LABEL_CHARS;
        if (cp > le->maxcp) le->maxcp = cp;
    }
    if (le->n == 0) return;
    if (le->n > 1000) le->n = 1000;
    double pitch = outside == 2 ? LEGEND_SPACING_BELOW : LEGEND_SPACING;
    double tch = CHR_PX * LEGEND_SCALE, row_h = pitch * tch;
    size_t rows_max = (size_t)fmax(1.0, floor((outside ? 0.95 : 0.5) * vp_h / row_h));
    double colw = LEGEND_LINE_PX + 2.4 * tch + TEXT_EM_CHR * tch * (double)le->maxcp;
    le->ncol = (le->n + rows_max - 1) / rows_max;
    if (outside == 2) le->ncol = (size_t)fmin((double)le->n, fmax(1.0, floor((W - 24) / colw)));
    le->nrow = (le->n + le->ncol - 1) / le->ncol;
    le->w = (double)le->ncol * colw;
    le->h = ((double)le->nrow * pitch + 0.4) * tch;
}

static double overlap(const panel_plan *pp, const double r[4]);
static const PLINT legend_corner[4] = {
    PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
    PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT,
};

/* The corner (0..3) whose legend box covers the least data; *hits: how much. */
static int legend_best_corner(const panel_plan *pp, const legend_est *le, double vp_w, double vp_h,
                              double *hits_out)
{
    double w = le->w / vp_w, h = le->h / vp_h;
    double ox = LEGEND_OFFSET, oy = LEGEND_OFFSET * vp_w / vp_h;
    int best = 0;
    double best_hits = INFINITY;
    for (int q = 0; q < 4; q++) {
        int right = (legend_corner[q] & PL_POSITION_RIGHT) != 0, top = (legend_corner[q] & PL_POSITION_TOP) != 0;
        double r[4];
        r[0] = right ? 1 - ox - w : ox;
        r[1] = right ? 1 - ox : ox + w;
        r[2] = top ? 1 - oy - h : oy;
        r[3] = top ? 1 - oy : oy + h;
        double hits = overlap(pp, r);
        if (hits < best_hits) { best_hits = hits; best = q; }
        if (hits == 0) break;
    }
    *hits_out = best_hits;
    return best;
}

/* Plans the ticks of every panel and the margins they need: the left one
 * wide enough for the widest y labels next to the y axis label, the right
 * one for an x label centred on the right end of the axis. */
static void plan_layout(panel_plan *plans, size_t np, double W, double H, fig_layout *L)
{
    double disp = YLABEL_DISP, bare = 0;   /* bare: y labels without an axis label */
    for (size_t i = 0; i < np; i++) {
        panel_plan *pp = &plans[i];
        double top, bot;
        if (!pp->head_done) plan_heading(&pp->head, pp->p->title, pp->caption, pp->note, W, H, i > 0);
        /* stacked panels with the same x label: only the lowest shows it */
        if (i + 1 < np && pp->p->xlabel && plans[i + 1].p->xlabel &&
            strcmp(pp->p->xlabel, plans[i + 1].p->xlabel) == 0) {
            pp->head.no_xlabel = 1;
            pp->head.bottom = MARGIN_BOTTOM_BARE;
        }
        pp->head0 = plans[0].head.height;
        panel_rows(H, i, np, &pp->head, pp->head0, &top, &bot);
        /* a y label longer than the frame is high, even at 8 pt: a line above it */
        if (pp->p->ylabel && pp->head.skip == 0 &&
            label_chars(pp->p->ylabel) * TEXT_EM_CHR * CHR_PX * 8.0 / CHR_PT > bot - top + YLABEL_OVER_PX) {
            pp->head.skip = YLABEL_ABOVE_PX;
            pp->head.height += YLABEL_ABOVE_PX;
            pp->head0 = plans[0].head.height;
            panel_rows(H, i, np, &pp->head, pp->head0, &top, &bot);
        }
        plan_axis(&pp->ty, &pp->y, pp->p->ytick, bot - top, 0);
        double w = axis_widest(&pp->ty, &pp->y) + 0.5;        /* labels sit 0.5 off the frame */
        if (pp->p->ylabel) disp = fmax(disp, w + 0.9 + 0.5 * LABEL_SCALE);
        else bare = fmax(bare, w);
    }
    double left = fmax(disp * CHR_PX + 0.5 * LABEL_SCALE * CHR_PX + 20, bare * CHR_PX + 12);
    left = fmin(fmax(left, MARGIN_LEFT), 0.4 * W);
    /* a legend that would cover data in every corner goes right of the frame */
    double room = 0;
    for (size_t i = 0; i < np; i++) {
        panel_plan *pp = &plans[i];
        double top, bot, hits;
        legend_est le;
        panel_rows(H, i, np, &pp->head, pp->head0, &top, &bot);
        legend_estimate(pp->p, bot - top, W, 0, &le);
        if (i > 0 && le.n > 0 && same_legend(pp->p, plans[i - 1].p)) pp->no_legend = 1;
        if (le.n == 0 || pp->no_legend) continue;
        legend_best_corner(pp, &le, W - left - MARGIN_RIGHT - 16, bot - top, &hits);
        if (hits > 0) {
            /* right of the frame if that leaves it 2/3 of the page width, else
             * below if that leaves the panel 3/4 of its height, or on a small
             * page (the legend will not fit inside either) more than half;
             * else inside after all, where it covers least */
            legend_estimate(pp->p, bot - top, W, 1, &le);
            legend_est lb;
            legend_estimate(pp->p, bot - top, W, 2, &lb);
            if (le.w + LEGEND_GAP_PX <= W / 3) {
                pp->legend_out = 1;
                pp->legend_room = le.w + LEGEND_GAP_PX;
                room = fmax(room, pp->legend_room);
            } else if ((lb.h + 4 <= 0.25 * H / (double)np ||
                        ((le.h > 0.5 * (bot - top) || le.w > 0.5 * (W - left)) && lb.h + 4 <= 0.45 * H / (double)np)) &&
                       bot - top - (lb.h + 4) >= 3 * CHR_PX) {
                pp->legend_out = 2;
                pp->legend_room = legend_below_px(&pp->head) + lb.h + 10 - pp->head.bottom;
                plan_rows(pp, H, i, np, &top, &bot);
                plan_axis(&pp->ty, &pp->y, pp->p->ytick, bot - top, 0);
            }
        }
    }
    double right = MARGIN_RIGHT, extra_left = 0;
    for (size_t i = 0; i < np; i++) {
        panel_plan *pp = &plans[i];
        double len = W - left - MARGIN_RIGHT - room, before, after;
        plan_axis(&pp->tx, &pp->x, pp->p->xtick, len - 16, 1);   /* 16: room for a wider right margin */
        label_overhang(&pp->tx, &pp->x, len, &before, &after);
        right = fmax(right, after * CHR_PX + 8);
        extra_left = fmax(extra_left, before * CHR_PX + 8 - left);
    }
    L->left = fmin(left + fmax(extra_left, 0), 0.4 * W);
    L->right = fmin(right, 0.25 * W) + room;
    L->ylabel_disp = disp;
}

static void plan_rows(const panel_plan *pp, double H, size_t ip, size_t np, double *top, double *bot)
{
    panel_rows(H, ip, np, &pp->head, pp->head0, top, bot);
    if (pp->legend_out == 2) *bot -= pp->legend_room;
}

/* ------------------------------------------------------------ rendering */

#define POLY_CHUNK 4096

struct map_plan;
struct plot_ctx;
static int draw_map(struct plot_ctx *c, const struct map_plan *mp, sky_error *err);

typedef struct plot_ctx {
    sky_atomic_file *af;
    PLINT old_strm, strm;
    int strm_made, strm_ended;
    PLINT pl_errcode;
    char pl_errmsg[1024];          /* plsError target: plabort sprintf()s here */
    PLFLT bx[POLY_CHUNK], by[POLY_CHUNK];
    PLINT nb;
    void *owned[8];                /* per-panel buffers; freed after each panel
                                    * and, after a longjmp, by the caller */
    int nowned;
    double width, height;          /* page [design units] */
    int dev_w, dev_h;              /* page [device units: PNG px, PDF/SVG pt] */
    double g;                      /* device units per design unit */
    fig_layout layout;
    const struct map_plan *map;    /* a heat map instead of panels */
} plot_ctx;

static void *ctx_alloc(plot_ctx *c, size_t n)
{
    if (c->nowned == (int)(sizeof c->owned / sizeof c->owned[0])) return NULL;
    void *p = sky_malloc(n);
    if (p) c->owned[c->nowned++] = p;
    return p;
}

static void ctx_release(plot_ctx *c)
{
    while (c->nowned > 0) sky_free(c->owned[--c->nowned]);
}

/* PLplot text: '#' is its escape character, so double it; keep at most
 * MAX_LABEL_CHARS characters.  escaped_size() is what escape_into() needs. */
static size_t escaped_size(const char *s)
{
    size_t n = 1, cps = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if ((*p & 0xC0) != 0x80 && ++cps > MAX_LABEL_CHARS) break;
        n += (*p == '#') ? 2 : 1;
    }
    return n;
}

/* Writes the escaped s at dst; returns the byte after its terminator. */
static char *escape_into(char *dst, const char *s)
{
    size_t cps = 0;
    char *d = dst;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if ((*p & 0xC0) != 0x80 && ++cps > MAX_LABEL_CHARS) break;
        if (*p == '#') *d++ = '#';
        *d++ = (char)*p;
    }
    *d = '\0';
    return d + 1;
}

/* Character scale for text s so that it fits in avail_px (estimated at
 * 0.68 em per character; never below 55 % of the wanted scale). */
static double fit_scale(const char *s, double want, double chr_px, double avail_px)
{
    size_t cps = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++)
        if ((*p & 0xC0) != 0x80) cps++;
    if (cps > MAX_LABEL_CHARS) cps = MAX_LABEL_CHARS;
    double est = TEXT_EM_CHR * chr_px * want * (double)cps;
    if (est <= avail_px) return want;
    return fmax(8.0 / CHR_PT, want * avail_px / est);     /* never below 8 pt */
}

static int pl_failed(plot_ctx *c)
{
    return plot_aborted || c->pl_errcode != 0;
}

static int plot_failure(plot_ctx *c, sky_error *err, const char *path, const char *stage)
{
    const char *m = plot_msg[0] ? plot_msg : c->pl_errmsg;
    char clean[300];
    size_t n = 0;
    for (const char *p = m; *p && n + 1 < sizeof clean; p++)
        if (*p != '\n') clean[n++] = *p;
        else if (n > 0 && clean[n - 1] != ' ') clean[n++] = ' ';
    while (n > 0 && clean[n - 1] == ' ') n--;
    clean[n] = '\0';
    return sky_fail(err, SKY_EPLOT, "PLplot failed %s '%s'%s%s", stage, path,
                    n ? ": " : "", clean);
}

static void flush_poly(plot_ctx *c)
{
    if (c->nb >= 2) plline(c->nb, c->bx, c->by);
    c->nb = 0;
}

static void push_point(plot_ctx *c, double x, double y)
{
    if (c->nb == POLY_CHUNK) {             /* continue in a new chunk */
        PLFLT lx = c->bx[c->nb - 1], ly = c->by[c->nb - 1];
        flush_poly(c);
        c->bx[0] = lx; c->by[0] = ly; c->nb = 1;
    }
    c->bx[c->nb] = x;
    c->by[c->nb] = y;
    c->nb++;
}

/* Liang–Barsky: clip segment p0->p1 to the window; [t0, t1] is the kept
 * part and e0/e1 the window edge (0..3: xlo, xhi, ylo, yhi; -1: none) it
 * was cut at.  Works on halved differences so that ±1e308 cannot overflow. */
static int clip_segment(const panel_plan *pp, double x0, double y0, double x1, double y1,
                        double *t0, int *e0, double *t1, int *e1)
{
    double dx = 0.5 * x1 - 0.5 * x0, dy = 0.5 * y1 - 0.5 * y0;
    double p[4] = {-dx, dx, -dy, dy};
    double q[4] = {0.5 * x0 - 0.5 * pp->x.lo, 0.5 * pp->x.hi - 0.5 * x0,
                   0.5 * y0 - 0.5 * pp->y.lo, 0.5 * pp->y.hi - 0.5 * y0};
    double a = 0, b = 1;
    int ea = -1, eb = -1;
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0) {
            if (q[i] < 0) return 0;
        } else {
            double r = q[i] / p[i];
            if (p[i] < 0) { if (r > b) return 0; if (r > a) { a = r; ea = i; } }
            else          { if (r < a) return 0; if (r < b) { b = r; eb = i; } }
        }
    }
    *t0 = a; *e0 = ea;
    *t1 = b; *e1 = eb;
    return 1;
}

/* The point at t on p0->p1, put exactly on edge e if it was cut there. */
static void clip_point(const panel_plan *pp, double x0, double y0, double x1, double y1,
                       double t, int e, double *x, double *y)
{
    if (e < 0) {                       /* not cut: t is exactly 0 or 1 */
        *x = t < 0.5 ? x0 : x1;
        *y = t < 0.5 ? y0 : y1;
    } else {
        *x = (1 - t) * x0 + t * x1;
        *y = (1 - t) * y0 + t * y1;
    }
    switch (e) {
    case 0: *x = pp->x.lo; break;
    case 1: *x = pp->x.hi; break;
    case 2: *y = pp->y.lo; break;
    case 3: *y = pp->y.hi; break;
    default: break;
    }
    *x = fmin(fmax(*x, pp->x.lo), pp->x.hi);
    *y = fmin(fmax(*y, pp->y.lo), pp->y.hi);
}

/* A lone finite point between breaks: a small filled dot. */
static void draw_dot(const panel_plan *pp, double x, double y, double px_w, double px_h)
{
    if (x < pp->x.lo || x > pp->x.hi || y < pp->y.lo || y > pp->y.hi) return;
    PLFLT vx[12], vy[12];
    double rx = 3.0 * (pp->x.hi - pp->x.lo) / px_w, ry = 3.0 * (pp->y.hi - pp->y.lo) / px_h;
    for (int k = 0; k < 12; k++) {
        double a = 6.283185307179586 * k / 12;
        vx[k] = x + rx * cos(a);
        vy[k] = y + ry * sin(a);
    }
    plfill(12, vx, vy);
}

static void draw_series(plot_ctx *c, const panel_plan *pp, const sky_plot_series *s,
                        double px_w, double px_h)
{
    double px = 0, py = 0;
    int have_prev = 0;     /* previous point drawable */
    size_t run = 0;        /* length of the current drawable run */
    c->nb = 0;
    for (size_t i = 0; i <= s->n; i++) {
        double u = 0, v = 0;
        int ok = i < s->n && axis_tr(s->x[i], pp->x.log, &u) && axis_tr(s->y[i], pp->y.log, &v);
        if (!ok) {
            flush_poly(c);
            if (run == 1) draw_dot(pp, px, py, px_w, px_h);
            run = 0;
            have_prev = 0;
            continue;
        }
        if (have_prev) {
            double t0, t1, qx, qy;
            int e0, e1;
            if (!clip_segment(pp, px, py, u, v, &t0, &e0, &t1, &e1)) {
                flush_poly(c);
            } else {
                if (e0 >= 0 || c->nb == 0) {
                    flush_poly(c);
                    clip_point(pp, px, py, u, v, t0, e0, &qx, &qy);
                    push_point(c, qx, qy);
                }
                clip_point(pp, px, py, u, v, t1, e1, &qx, &qy);
                push_point(c, qx, qy);
                if (e1 >= 0) flush_poly(c);
            }
        }
        px = u; py = v;
        have_prev = 1;
        run++;
    }
    flush_poly(c);
}

/* How much of the panel's data (points, and samples along the segments
 * between them) falls inside rectangle r {x0, x1, y0, y1} in normalised
 * viewport coordinates. */
static double overlap(const panel_plan *pp, const double r[4])
{
    const sky_plot_panel *p = pp->p;
    double hits = 0;
    for (size_t k = 0; k < p->nseries; k++) {
        const sky_plot_series *s = &p->series[k];
        double pu = 0, pv = 0;
        int have = 0;
        for (size_t i = 0; i < s->n; i++) {
            double u, v;
            if (!axis_tr(s->x[i], pp->x.log, &u) || !axis_tr(s->y[i], pp->y.log, &v)) { have = 0; continue; }
            u = (u - pp->x.lo) / (pp->x.hi - pp->x.lo);
            v = (v - pp->y.lo) / (pp->y.hi - pp->y.lo);
            int m = 1;
            if (have) {
                double len = fabs(u - pu) + fabs(v - pv);
                m = (int)fmin(60.0, ceil(len / 0.005));
                if (m < 1) m = 1;
            }
            for (int j = 1; j <= m; j++) {
                double t = have ? (double)j / m : 1.0;
                double a = pu + t * (u - pu), b = pv + t * (v - pv);
                if (a >= r[0] && a <= r[1] && b >= r[2] && b <= r[3]) hits += 1;
            }
            pu = u; pv = v; have = 1;
        }
    }
    return hits;
}

static void draw_legend(plot_ctx *c, const panel_plan *pp, double vp_w_px, double vp_h_px,
                        sky_error *err, int *rc)
{
    const sky_plot_panel *p = pp->p;
    legend_est le;
    legend_estimate(p, vp_h_px, c->width, pp->legend_out, &le);
    size_t nleg = le.n, textbytes = 0;
    if (nleg == 0 || pp->no_legend) return;
    for (size_t k = 0; k < p->nseries; k++)
        if (p->series[k].label && *p->series[k].label) textbytes += escaped_size(p->series[k].label);
    size_t per = sizeof(PLINT) * 4 + sizeof(PLFLT) + sizeof(char *);
    char *mem = ctx_alloc(c, nleg * per + textbytes + 16);
    if (!mem) { *rc = sky_fail(err, SKY_ENOMEM, "out of memory drawing the legend"); return; }
    PLINT *opts = (PLINT *)(void *)mem, *tcol = opts + nleg, *lcol = tcol + nleg, *lsty = lcol + nleg;
    PLFLT *lwid = (PLFLT *)(void *)(mem + nleg * sizeof(PLINT) * 4);
    const char **text = (const char **)(void *)(mem + nleg * (sizeof(PLINT) * 4 + sizeof(PLFLT)));
    char *tp = mem + nleg * per;
    size_t j = 0;
    for (size_t k = 0; k < p->nseries && j < nleg; k++) {
        const char *l = p->series[k].label;
        if (!l || !*l) continue;
        opts[j] = PL_LEGEND_LINE;
        tcol[j] = COL_FG;
        lcol[j] = COL_SERIES0 + (PLINT)(k % N_SERIES_COLOURS);
        lsty[j] = 1 + (PLINT)((k / N_SERIES_COLOURS) % 3);
        lwid[j] = fig_g * DATA_WIDTH;
        text[j] = tp;
        tp = escape_into(tp, l);
        j++;
    }

    /* Inside the frame, in the corner that covers the least of the data
     * (top-right, top-left, bottom-right, bottom-left in that order of
     * preference on a tie), or, when every corner covers some (plan_layout
     * made room), right of the frame, level with its top.  A legend taller
     * than about half the panel (inside; the panel outside) is split into
     * columns. */
    PLINT pos;
    double ox, oy;
    if (pp->legend_out == 1) {
        pos = PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT;
        ox = LEGEND_GAP_PX / vp_w_px;
        oy = 0;
    } else if (pp->legend_out == 2) {    /* below the x label, centred on the page */
        pos = PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT;
        ox = (0.5 * c->width - c->layout.left) / vp_w_px - 0.5;
        oy = legend_below_px(&pp->head) / vp_h_px;
    } else {
        double hits;
        int best = legend_best_corner(pp, &le, vp_w_px, vp_h_px, &hits);
        pos = legend_corner[best] | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
        ox = LEGEND_OFFSET;
        oy = LEGEND_OFFSET * vp_w_px / vp_h_px;
    }
    PLFLT lw, lh;
    plschr(CHR_MM * fig_g, 1.0);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, pos, ox, oy,
             LEGEND_LINE_PX / vp_w_px, COL_BG, COL_LEGEND_BOX, 1, (PLINT)le.nrow, (PLINT)le.ncol,
             (PLINT)nleg, opts, 0.9, LEGEND_SCALE, pp->legend_out == 2 ? LEGEND_SPACING_BELOW : LEGEND_SPACING,
             0.0, tcol, (const char *const *)text,
             NULL, NULL, NULL, NULL, lcol, lsty, lwid, NULL, NULL, NULL, NULL);
}

/* Frame, ticks, tick labels, axis labels and title of the panel in the
 * current viewport/window (on top of whatever was drawn inside);
 * outward: ticks point out of the frame (over a heat map). */
static int draw_axes(plot_ctx *c, const panel_plan *pp, size_t ip, double left, double right,
                     double vp_h, int outward, sky_error *err)
{
    const sky_plot_panel *p = pp->p;
    double W = c->width, chr_px = CHR_PX;
    PLFLT xt = pp->tx.log ? 0 : pp->tx.step, yt = pp->ty.log ? 0 : pp->ty.step;
    PLINT xs = pp->tx.log ? 0 : pp->tx.nsub, ys = pp->ty.log ? 0 : pp->ty.nsub;
    char xo[16], yo[16];
    pllsty(1);
    plwidth(fig_g * FRAME_WIDTH);
    plcol0(COL_FG);
    plschr(CHR_MM * fig_g, 1.0);
    snprintf(xo, sizeof xo, "bcnto%s%s%s", pp->tx.minor ? "s" : "", pp->x.log ? "l" : "", outward ? "i" : "");
    snprintf(yo, sizeof yo, "bcntvo%s%s%s", pp->ty.minor ? "s" : "", pp->y.log ? "l" : "", outward ? "i" : "");
    plslabelfunc(tick_label_cb, (PLPointer)pp);
    plbox(xo, xt, xs, yo, yt, ys);
    plslabelfunc(NULL, NULL);
    extra_labels ex;               /* where PLplot's plbox puts its labels */
    log_extras(&pp->tx, &pp->x, pp->tx.mant, &ex);
    for (int i = 0; i < ex.n; i++)
        plmtex("b", 1.5, (ex.at[i] - pp->x.lo) / (pp->x.hi - pp->x.lo), 0.5, ex.text[i]);
    log_extras(&pp->ty, &pp->y, pp->ty.mant, &ex);
    for (int i = 0; i < ex.n; i++)
        plmtex("lv", 0.5, (ex.at[i] - pp->y.lo) / (pp->y.hi - pp->y.lo), 1.0, ex.text[i]);

    /* axis labels and title */
    const char *texts[2] = {p->xlabel, p->ylabel};
    size_t need = 0;
    for (int i = 0; i < 2; i++) if (texts[i]) need += escaped_size(texts[i]);
    char *buf = need ? ctx_alloc(c, need) : NULL;
    if (need && !buf) return sky_fail(err, SKY_ENOMEM, "out of memory drawing panel %zu", ip);
    char *bp = buf;
    double cx = 0.5 * (left + right), wide = 2.0 * fmin(cx, W - cx) - 16;
    if (p->xlabel && !pp->head.no_xlabel) {
        char *t = bp; bp = escape_into(bp, p->xlabel);
        plschr(CHR_MM * fig_g, fit_scale(p->xlabel, LABEL_SCALE, chr_px, wide));
        plmtex("b", XLABEL_DISP, 0.5, 0.5, t);
    }
    if (p->ylabel && pp->head.skip > 0) {       /* too long for the side: above the frame */
        char *t = bp; bp = escape_into(bp, p->ylabel);
        plschr(CHR_MM * fig_g, fit_scale(p->ylabel, LABEL_SCALE, chr_px, W - left - 8));
        plmtex("t", 0.75, 0.0, 0.0, t);
    } else if (p->ylabel) {
        char *t = bp; bp = escape_into(bp, p->ylabel);
        plschr(CHR_MM * fig_g, fit_scale(p->ylabel, LABEL_SCALE, chr_px, vp_h + YLABEL_OVER_PX));
        plmtex("l", c->layout.ylabel_disp, 0.5, 0.5, t);
    }
    /* the heading, centred on the page, its last line nearest the frame */
    const heading *h = &pp->head;
    double off = h->skip, at = (0.5 * W - left) / (right - left);
    for (int i = h->n - 1; i >= 0; i--) {
        char esc[2 * HEAD_BYTES + 1];
        escape_into(esc, h->line[i]);
        off += i == h->n - 1 ? HEAD_FIRST * CHR_PX * h->scale[i] : HEAD_PITCH * CHR_PX * h->scale[i];
        plschr(CHR_MM * fig_g, h->scale[i]);
        plmtex("t", off / (CHR_PX * h->scale[i]), at, 0.5, esc);
    }
    plschr(CHR_MM * fig_g, 1.0);
    return SKY_OK;
}

static int draw_panel(plot_ctx *c, const panel_plan *pp, size_t ip, size_t np, sky_error *err)
{
    const sky_plot_panel *p = pp->p;
    double W = c->width, H = c->height, top, bot;
    plan_rows(pp, H, ip, np, &top, &bot);
    double left = c->layout.left, right = W - c->layout.right;
    plvpor(left / W, right / W, 1 - bot / H, 1 - top / H);
    plwind(pp->x.lo, pp->x.hi, pp->y.lo, pp->y.hi);
    plschr(CHR_MM * fig_g, 1.0);
    double vp_w = right - left, vp_h = bot - top;
    /* tick spacing for plbox: PLplot's decades on a logarithmic axis */
    PLFLT xt = pp->tx.log ? 0 : pp->tx.step, yt = pp->ty.log ? 0 : pp->ty.step;
    PLINT xs = pp->tx.log ? 0 : pp->tx.nsub, ys = pp->ty.log ? 0 : pp->ty.nsub;

    /* grid: minor lines on logarithmic axes, then major lines */
    pllsty(1);
    plwidth(fig_g * GRID_WIDTH);
    int xminor_grid = pp->x.log && pp->tx.minor, yminor_grid = pp->y.log && pp->ty.minor;
    if (xminor_grid || yminor_grid) {
        plcol0(COL_GRID_MINOR);
        plbox(xminor_grid ? "hl" : "", xt, xs, yminor_grid ? "hl" : "", yt, ys);
    }
    plcol0(COL_GRID);
    plbox(pp->x.log ? "gl" : "g", xt, xs, pp->y.log ? "gl" : "g", yt, ys);

    for (size_t k = 0; k < p->nseries; k++) {
        plcol0(COL_SERIES0 + (PLINT)(k % N_SERIES_COLOURS));
        pllsty(1 + (PLINT)((k / N_SERIES_COLOURS) % 3));
        plwidth(fig_g * DATA_WIDTH);
        draw_series(c, pp, &p->series[k], vp_w, vp_h);
    }

    int rc = draw_axes(c, pp, ip, left, right, vp_h, 0, err);
    if (rc) return rc;
    draw_legend(c, pp, vp_w, vp_h, err, &rc);
    return rc;
}

/* -------------------------------------------------------------- heat map
 *
 * Layout: the plot frame as for a single panel, narrowed on the right for
 * the colour bar (a gap, the bar, its tick labels and its label).  The
 * axes span the cells exactly (no margin, no grid; ticks point outwards so
 * that they read on dark cells).  Drawing order: the frame area in
 * COL_BLANK, the cells (plimagefr, which skips NaN: blank cells show the
 * grey beneath), contour lines (plcont; on a copy of z whose blank cells
 * are filled from their neighbours, since PLplot's tracer has no notion of
 * missing values), the blank cells again over any contour through them,
 * the min marker and its label, the frame and ticks, the colour bar. */

#define MAP_MAX_CELLS     4000000
#define MAP_MAX_CONTOURS  100
#define CB_GAP            26    /* frame to colour bar [px]               */
#define CB_WIDTH          22    /* colour bar width [px]                  */
#define CONTOUR_WIDTH     1.0
#define CONTOUR_LABEL_SCALE 0.92  /* 8.3 pt */
#define CONTOUR_LIGHT_BELOW 0.5   /* colour-map position below which contours are light */
#define MARKER_R_PX       7.0
#define MIN_LABEL_SCALE   0.95

/* viridis (matplotlib; van der Walt & Smith), 10 samples, interpolated in RGB */
static const PLFLT viridis_pos[10] = {0, 1.0 / 9, 2.0 / 9, 3.0 / 9, 4.0 / 9, 5.0 / 9, 6.0 / 9, 7.0 / 9, 8.0 / 9, 1};
static const unsigned char viridis_rgb[10][3] = {
    {0x44, 0x01, 0x54}, {0x48, 0x28, 0x78}, {0x3E, 0x4A, 0x89}, {0x31, 0x68, 0x8E}, {0x26, 0x82, 0x8E},
    {0x1F, 0x9E, 0x89}, {0x35, 0xB7, 0x79}, {0x6D, 0xCD, 0x59}, {0xB4, 0xDE, 0x2C}, {0xFD, 0xE7, 0x25},
};

typedef struct map_plan {
    const sky_plot_map *m;
    sky_plot_panel panel;     /* labels and title, for the shared axis code */
    panel_plan pp;            /* the plot axes (pp.p = &panel)              */
    panel_plan cb;            /* the colour bar: cb.ty (= cb.tx) is z       */
    double zlo, zhi;          /* colour range (log10 z on a log scale)      */
    size_t imin;              /* index of the smallest drawable z           */
    size_t nblank;            /* cells without a colour                     */
    size_t nlev;
    double lev[MAP_MAX_CONTOURS];
    int sigdig;               /* significant digits of the contour labels   */
    double cb_room;           /* right margin taken by the colour bar [px]  */
} map_plan;

/* The value of cell k on the colour scale, or NaN if it has none. */
static double map_value(const sky_plot_map *m, size_t k)
{
    double v = m->z[k];
    if (!isfinite(v)) return NAN;
    if (m->logz) return v > 0 ? log10(v) : NAN;
    return v;
}

/* Cell edge e (0..n) of coordinates v[0..n-1]: half-way between them, and
 * half a spacing beyond the ends. */
static double cell_edge(const double *v, size_t n, size_t e)
{
    if (e == 0) return v[0] - (0.5 * v[1] - 0.5 * v[0]);
    if (e == n) return v[n - 1] + (0.5 * v[n - 1] - 0.5 * v[n - 2]);
    return 0.5 * v[e - 1] + 0.5 * v[e];
}

/* Fewest significant digits (1..6) that state every level to 1e-9. */
static int level_digits(const double *lev, size_t n)
{
    for (int d = 1; d < 6; d++) {
        int ok = 1;
        char buf[64];
        for (size_t i = 0; ok && i < n; i++) {
            snprintf(buf, sizeof buf, "%.*e", d - 1, lev[i]);
            ok = fabs(strtod(buf, NULL) - lev[i]) <= 1e-9 * fabs(lev[i]);
        }
        if (ok) return d;
    }
    return 6;
}

/* Contour levels (in z units) strictly inside the colour range: the finest
 * round set with at most m->ncontours levels. */
static void plan_levels(map_plan *mp)
{
    const sky_plot_map *m = mp->m;
    size_t want = m->ncontours;
    mp->nlev = 0;
    if (want == 0) return;
    double lo = mp->zlo, hi = mp->zhi, span = hi - lo;
    double tol = 1e-9 * span;
    if (!m->logz) {
        double step = nice_ceil(span / (double)(want + 1));
        for (int it = 0; it < 50 && isfinite(step) && step > 0; it++) {
            double k0 = ceil((lo + tol) / step), k1 = floor((hi - tol) / step);
            if (k1 - k0 + 1 <= (double)want) {
                for (double k = k0; k <= k1 && mp->nlev < MAP_MAX_CONTOURS; k++)
                    mp->lev[mp->nlev++] = k == 0 ? 0.0 : k * step;
                break;
            }
            step = nice_ceil(1.01 * step);
        }
    } else {
        /* per decade mantissas, finest first; then every 1, 2, 5, ... decades */
        static const unsigned sets[] = {0x3FE, (1u << 1) | (1u << 2) | (1u << 3) | (1u << 5),
                                        (1u << 1) | (1u << 2) | (1u << 5), (1u << 1) | (1u << 3), 1u << 1};
        for (size_t si = 0; si < sizeof sets / sizeof sets[0]; si++) {
            size_t n = 0;
            for (double e = floor(lo); e <= ceil(hi); e++)
                for (int d = 1; d <= 9; d++) {
                    double at = e + log10((double)d);
                    if ((sets[si] & (1u << d)) && at > lo + tol && at < hi - tol) n++;
                }
            if (n > want) continue;
            if (n == 0 && si + 1 < sizeof sets / sizeof sets[0]) continue;
            for (double e = floor(lo); e <= ceil(hi); e++)
                for (int d = 1; d <= 9 && mp->nlev < MAP_MAX_CONTOURS; d++) {
                    double at = e + log10((double)d);
                    if ((sets[si] & (1u << d)) && at > lo + tol && at < hi - tol)
                        mp->lev[mp->nlev++] = d * pow(10.0, e);
                }
            if (mp->nlev > 0) goto done;
            break;
        }
        for (double every = 2; every < 1e4; every = nice_ceil(1.5 * every)) {
            double k0 = ceil((lo + tol) / every), k1 = floor((hi - tol) / every);
            if (k1 - k0 + 1 <= (double)want) {
                for (double k = k0; k <= k1 && mp->nlev < MAP_MAX_CONTOURS; k++)
                    mp->lev[mp->nlev++] = pow(10.0, k * every);
                break;
            }
        }
    }
done:
    mp->sigdig = level_digits(mp->lev, mp->nlev);
}

static void fill_circle(double x, double y, double r_px, double wx_px, double wy_px);

/* best_per: the index across line a (a column for 'x', a row for 'y') of
 * its smallest drawable z; SIZE_MAX if it has none. */
static size_t best_across(const map_plan *mp, size_t a)
{
    const sky_plot_map *m = mp->m;
    int perx = m->best_per == 'x';
    size_t nacross = perx ? m->ny : m->nx, best = SIZE_MAX;
    double bv = INFINITY;
    for (size_t b = 0; b < nacross; b++) {
        double v = map_value(m, perx ? a * m->ny + b : b * m->ny + a);
        if (!isnan(v) && (best == SIZE_MAX || v < bv)) { bv = v; best = b; }
    }
    return best;
}

/* best_per: the best point of every column (row) as a white-edged dark line
 * with dots, breaking where a line has no value. */
static void draw_best_line(const map_plan *mp, double vp_w, double vp_h)
{
    const sky_plot_map *m = mp->m;
    const panel_plan *pp = &mp->pp;
    double wx = (pp->x.hi - pp->x.lo) / vp_w, wy = (pp->y.hi - pp->y.lo) / vp_h;
    int perx = m->best_per == 'x';
    size_t nline = perx ? m->nx : m->ny;
    for (int pass = 0; pass < 2; pass++) {
        plcol0(pass ? COL_FG : COL_BG);
        plwidth(fig_g * (pass ? 1.6 : 4.2));
        pllsty(1);
        PLFLT lx[2], ly[2];
        int have = 0;
        for (size_t a = 0; a < nline; a++) {
            size_t b = best_across(mp, a);
            if (b == SIZE_MAX) { have = 0; continue; }
            double x = perx ? m->x[a] : m->x[b], y = perx ? m->y[b] : m->y[a];
            if (have) { lx[1] = x; ly[1] = y; plline(2, lx, ly); }
            lx[0] = x; ly[0] = y; have = 1;
            fill_circle(x, y, pass ? 2.6 : 4.4, wx, wy);
        }
    }
}

static int plan_map(const sky_plot_map *m, map_plan *mp, sky_error *err)
{
    mp->m = m;
    if (!m->x || !m->y || !m->z)
        return sky_fail(err, SKY_EINVAL, "heat map: no %s array", !m->x ? "x" : !m->y ? "y" : "z");
    if (m->nx < 2 || m->ny < 2)
        return sky_fail(err, SKY_EINVAL, "heat map: a %zu x %zu grid (at least 2 x 2 is needed)",
                        m->nx, m->ny);
    if (m->nx > MAP_MAX_CELLS / m->ny)
        return sky_fail(err, SKY_EINVAL, "heat map: a %zu x %zu grid has too many cells (at most %d)",
                        m->nx, m->ny, MAP_MAX_CELLS);
    for (int a = 0; a < 2; a++) {
        const double *v = a ? m->y : m->x;
        size_t n = a ? m->ny : m->nx;
        for (size_t i = 0; i < n; i++) {
            if (!isfinite(v[i]))
                return sky_fail(err, SKY_EINVAL, "heat map: %c[%zu] = %g is not finite", "xy"[a], i, v[i]);
            if (i > 0 && !(v[i] > v[i - 1]))
                return sky_fail(err, SKY_EINVAL, "heat map: %c is not strictly increasing "
                                "(%c[%zu] = %g, %c[%zu] = %g)", "xy"[a], "xy"[a], i - 1, v[i - 1],
                                "xy"[a], i, v[i]);
        }
        if (!isfinite(cell_edge(v, n, 0)) || !isfinite(cell_edge(v, n, n)) ||
            !(cell_edge(v, n, n) - cell_edge(v, n, 0) < INFINITY))
            return sky_fail(err, SKY_EINVAL, "heat map: the %c coordinates span too wide a range", "xy"[a]);
    }
    if (m->best_per != 0 && m->best_per != 'x' && m->best_per != 'y')
        return sky_fail(err, SKY_EINVAL, "heat map: best_per is %d (0, 'x' or 'y')", m->best_per);
    if (m->ncontours > MAP_MAX_CONTOURS)
        return sky_fail(err, SKY_EINVAL, "heat map: %zu contour lines asked for (at most %d)",
                        m->ncontours, MAP_MAX_CONTOURS);
    const char *texts[5] = {m->xlabel, m->ylabel, m->zlabel, m->title, m->zname};
    static const char *names[5] = {"xlabel", "ylabel", "zlabel", "title", "zname"};
    for (int i = 0; i < 5; i++)
        if (texts[i] && !utf8_valid(texts[i]))
            return sky_fail(err, SKY_EINVAL, "heat map: %s is not valid UTF-8", names[i]);

    size_t n = m->nx * m->ny, nfin = 0;
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < n; k++) {
        double v = map_value(m, k);
        if (isnan(v)) { mp->nblank++; continue; }
        if (nfin == 0 || v < lo) { lo = v; mp->imin = k; }
        if (v > hi) hi = v;
        nfin++;
    }
    if (nfin == 0)
        return sky_fail(err, SKY_EINVAL, "heat map: no finite z value to draw%s",
                        m->logz ? " (values <= 0 cannot be shown on a logarithmic scale)" : "");
    if (!(hi - lo > 1e-12 * fmax(fabs(lo), fabs(hi)))) {     /* constant: widen */
        double c = 0.5 * lo + 0.5 * hi, w = widen_by(c, m->logz);
        lo = c - w; hi = c + w;
    }
    if (!isfinite(hi - lo))
        return sky_fail(err, SKY_EINVAL, "heat map: the z range [%g, %g] is too wide to draw", lo, hi);
    mp->zlo = lo;
    mp->zhi = hi;
    plan_levels(mp);
    /* a best point on the edge of the grid: the optimum may lie beyond it */
    int edge = 0;
    if (m->mark_min) {
        size_t i = mp->imin / m->ny, j = mp->imin % m->ny;
        edge = i == 0 || i == m->nx - 1 || j == 0 || j == m->ny - 1;
    }
    if (m->best_per) {
        size_t nline = m->best_per == 'x' ? m->nx : m->ny, nacross = m->best_per == 'x' ? m->ny : m->nx;
        for (size_t a = 0; a < nline; a++) {
            size_t b = best_across(mp, a);
            if (b != SIZE_MAX && (b == 0 || b == nacross - 1)) edge = 1;
        }
    }
    if (edge) mp->pp.note = "Best on the grid's edge: the optimum may lie outside it.";

    sky_plot_panel *p = &mp->panel;
    memset(p, 0, sizeof *p);
    p->xlabel = m->xlabel;
    p->ylabel = m->ylabel;
    p->title = m->title;
    mp->pp.p = p;
    mp->pp.x = (axis_range){cell_edge(m->x, m->nx, 0), cell_edge(m->x, m->nx, m->nx), 0};
    mp->pp.y = (axis_range){cell_edge(m->y, m->ny, 0), cell_edge(m->y, m->ny, m->ny), 0};
    mp->cb.p = p;
    mp->cb.x = mp->cb.y = (axis_range){lo, hi, m->logz != 0};
    return SKY_OK;
}

/* Ticks of the colour bar and the room it takes; then the axes in what is
 * left of the page. */
static void plan_map_layout(map_plan *mp, double W, double H, fig_layout *L)
{
    double top, bot;
    mp->pp.caption = mp->m->caption;
    plan_heading(&mp->pp.head, mp->m->title, mp->m->caption, mp->pp.note, W, H, 0);
    mp->pp.head_done = 1;
    mp->pp.head0 = mp->pp.head.height;
    panel_rows(H, 0, 1, &mp->pp.head, mp->pp.head0, &top, &bot);
    plan_axis(&mp->cb.ty, &mp->cb.y, 0, bot - top, 0);
    mp->cb.tx = mp->cb.ty;
    double w = axis_widest(&mp->cb.ty, &mp->cb.y) + 0.6;
    mp->cb_room = CB_GAP + CB_WIDTH + w * CHR_PX + (mp->m->zlabel ? (0.6 + 1.3 * LABEL_SCALE) * CHR_PX : 0) + 10;
    plan_layout(&mp->pp, 1, W - mp->cb_room, H, L);
    L->right += mp->cb_room;
}

/* "<number>" to 3 significant digits, m×10^e for very large or small ones. */
static void fmt_value(double v, char *s, size_t n)
{
    char buf[32];
    snprintf(buf, sizeof buf, "%.3g", v);
    char *e = strchr(buf, 'e');
    if (!e) { snprintf(s, n, "%s", buf); return; }
    *e = '\0';
    snprintf(s, n, "%s×10#u%d#d", buf, atoi(e + 1));
}

/* The unit of a label "name [unit]", or NULL. */
static const char *label_unit(const char *l, size_t *len)
{
    if (!l) return NULL;
    size_t n = strlen(l);
    while (n > 0 && l[n - 1] == ' ') n--;
    if (n < 3 || l[n - 1] != ']') return NULL;
    const char *open = NULL;
    for (size_t i = n - 1; i-- > 0;)
        if (l[i] == '[') { open = l + i; break; }
    if (!open || open + 1 == l + n - 1) return NULL;
    *len = (size_t)(l + n - 1 - (open + 1));
    return open + 1;
}

/* Filled circle of radius r_px at world (x, y). */
static void fill_circle(double x, double y, double r_px, double wx_px, double wy_px)
{
    PLFLT vx[24], vy[24];
    for (int k = 0; k < 24; k++) {
        double a = 6.283185307179586 * k / 24;
        vx[k] = x + r_px * wx_px * cos(a);
        vy[k] = y + r_px * wy_px * sin(a);
    }
    plfill(24, vx, vy);
}

static void fill_rect(double x0, double x1, double y0, double y1)
{
    PLFLT vx[4] = {x0, x1, x1, x0}, vy[4] = {y0, y0, y1, y1};
    plfill(4, vx, vy);
}

static void draw_min_marker(plot_ctx *c, const map_plan *mp, double vp_w, double vp_h)
{
    const sky_plot_map *m = mp->m;
    const panel_plan *pp = &mp->pp;
    double wx = (pp->x.hi - pp->x.lo) / vp_w, wy = (pp->y.hi - pp->y.lo) / vp_h;  /* per px */
    double x = m->x[mp->imin / m->ny], y = m->y[mp->imin % m->ny];
    plcol0(COL_FG);
    fill_circle(x, y, MARKER_R_PX, wx, wy);
    plcol0(COL_BG);
    fill_circle(x, y, MARKER_R_PX - 2.0, wx, wy);
    plcol0(COL_FG);
    fill_circle(x, y, 2.2, wx, wy);

    /* "min z = v unit": right of the marker, or left where it does not fit */
    char num[128];
    fmt_value(m->z[mp->imin], num, sizeof num);
    size_t ulen = 0;
    const char *unit = label_unit(m->zlabel, &ulen);
    const char *name = m->zname && *m->zname ? m->zname : "z";
    size_t need = escaped_size(name) + (unit ? 2 * ulen + 2 : 0) + sizeof num + 16;
    char *text = ctx_alloc(c, need);
    if (!text) return;          /* no label, just the marker */
    char *tp = text + sprintf(text, "min ");
    tp = escape_into(tp, name) - 1;
    tp += sprintf(tp, " = %s", num);
    if (unit) {
        *tp++ = ' ';
        for (size_t i = 0; i < ulen; i++) {   /* (the unit is within zlabel: valid UTF-8) */
            if (unit[i] == '#') *tp++ = '#';
            *tp++ = unit[i];
        }
        *tp = '\0';
    }

    /* The label's box: right of the marker, else left of it, else (a frame
     * too narrow for either) above or below it, moved sideways into the
     * frame; never cut at the frame (a frame too narrow for the whole label
     * even at 8 pt gets the value alone, or the number alone). */
    double scale = MIN_LABEL_SCALE, ch = CHR_PX * scale;
    double tw = label_width(text) * 0.88 * ch;       /* label_width: digits' advance; text is narrower */
    double gap = MARKER_R_PX + 6, pad = 5, edge = 3;
    double s8 = 8.0 / CHR_PT, fits = (vp_w - 2 * edge - 2 * pad) / (s8 / scale);
    if (tw > fits) {                                 /* even at 8 pt wider than the frame: the value alone */
        char *val = strstr(text, " = ") + 3;
        memmove(text, val, strlen(val) + 1);
        tw = label_width(text) * 0.88 * ch;
        if (tw > fits && unit) {                     /* and without its unit */
            *strchr(text, ' ') = '\0';
            tw = label_width(text) * 0.88 * ch;
        }
    }
    if (tw + 2 * pad > vp_w - 2 * edge) {            /* wider than the frame: smaller, down to 8 pt */
        scale = fmax(s8, scale * (vp_w - 2 * edge - 2 * pad) / (tw + 2 * pad));
        tw *= scale / MIN_LABEL_SCALE;
        ch = CHR_PX * scale;
    }
    double bw = tw + 2 * pad, bh = 1.5 * ch;
    double px = (x - pp->x.lo) / wx, py = (y - pp->y.lo) / wy;
    double bx0, by0;                                 /* the box's lower left corner [px] */
    if (px + gap + bw <= vp_w - edge) {
        bx0 = px + gap;
        by0 = py - 0.5 * bh;
    } else if (px - gap - bw >= edge) {
        bx0 = px - gap - bw;
        by0 = py - 0.5 * bh;
    } else {
        bx0 = px - 0.5 * bw;
        by0 = py + gap + bh <= vp_h - edge ? py + gap : py - gap - bh;
    }
    bx0 = fmax(edge, fmin(bx0, vp_w - edge - bw));
    by0 = fmax(edge, fmin(by0, vp_h - edge - bh));
    plcol0(COL_LABEL_BG);
    fill_rect(pp->x.lo + bx0 * wx, pp->x.lo + (bx0 + bw) * wx, pp->y.lo + by0 * wy, pp->y.lo + (by0 + bh) * wy);
    plcol0(COL_FG);
    plschr(CHR_MM * fig_g, scale);
    plptex(pp->x.lo + (bx0 + pad) * wx, pp->y.lo + (by0 + 0.5 * bh) * wy, 1.0, 0.0, 0.0, text);
    plschr(CHR_MM * fig_g, 1.0);
}

/* PLcGrid for pltr1 from PLplot's non-const pointer members. */
static PLcGrid make_grid(PLFLT *xg, PLINT nx, PLFLT *yg, PLINT ny)
{
    PLcGrid g;
    memset(&g, 0, sizeof g);
    g.xg = xg; g.yg = yg; g.nx = nx; g.ny = ny;
    return g;
}

/* The contour labels, drawn here rather than by plcont, whose labels can
 * fall on the frame and be cut there: for each level the crossing of a
 * contour with a line between neighbouring cell centres (z linear between
 * them, in log z on a logarithmic scale) whose label box keeps furthest
 * from the frame and from the labels already placed, all of it at least
 * 3 px inside the frame and off blank cells; the box is filled with the
 * colour of the cell beneath, so the line stops at the text. */
static void draw_contour_labels(const map_plan *mp, const double *zc, const double *zi, double vp_w, double vp_h)
{
    const sky_plot_map *m = mp->m;
    const panel_plan *pp = &mp->pp;
    size_t nx = m->nx, ny = m->ny;
    double wx = (pp->x.hi - pp->x.lo) / vp_w, wy = (pp->y.hi - pp->y.lo) / vp_h;
    double ch = CHR_PX * CONTOUR_LABEL_SCALE;
    enum { MAXL = MAP_MAX_CONTOURS };
    double placed[MAXL][4];          /* boxes [px]: x0, x1, y0, y1 */
    size_t np = 0;
    for (size_t k = 0; k < mp->nlev; k++) {
        double lev = mp->lev[k], tl = m->logz ? log10(lev) : lev;
        char text[64];
        snprintf(text, sizeof text, "%.*g", mp->sigdig, lev);
        double hw = 0.5 * label_width(text) * 0.88 * ch + 2, hh = 0.62 * ch;
        double best = -1, bx = 0, by = 0, bz = 0;
        for (size_t i = 0; i < nx; i++)
            for (size_t j = 0; j < ny; j++)
                for (int dir = 0; dir < 2; dir++) {
                    size_t i2 = i + (dir == 0), j2 = j + (dir == 1);
                    if (i2 >= nx || j2 >= ny) continue;
                    double a = zc[i * ny + j], b = zc[i2 * ny + j2];
                    if (m->logz) { if (!(a > 0 && b > 0)) continue; a = log10(a); b = log10(b); }
                    if (!((a - tl) * (b - tl) < 0)) continue;
                    double t = (tl - a) / (b - a);
                    double x = m->x[i] + t * (m->x[i2] - m->x[i]), y = m->y[j] + t * (m->y[j2] - m->y[j]);
                    size_t ci = t < 0.5 ? i : i2, cj = t < 0.5 ? j : j2;
                    if (isnan(zi[ci * ny + cj])) continue;
                    double px = (x - pp->x.lo) / wx, py = (y - pp->y.lo) / wy;
                    double d = fmin(fmin(px - hw, vp_w - px - hw), fmin(py - hh, vp_h - py - hh));
                    if (d < 3) continue;
                    d = fmin(d, 3 * ch);               /* far enough from the frame */
                    for (size_t q = 0; q < np; q++) {
                        double dx = fmax(placed[q][0] - (px + hw), (px - hw) - placed[q][1]);
                        double dy = fmax(placed[q][2] - (py + hh), (py - hh) - placed[q][3]);
                        d = fmin(d, fmax(dx, dy));
                    }
                    if (d > best) { best = d; bx = px; by = py; bz = zi[ci * ny + cj]; }
                }
        if (best < 0) continue;               /* no room for this level's label */
        placed[np][0] = bx - hw; placed[np][1] = bx + hw;
        placed[np][2] = by - hh; placed[np][3] = by + hh;
        np++;
        plcol1((bz - mp->zlo) / (mp->zhi - mp->zlo));
        fill_rect(pp->x.lo + (bx - hw) * wx, pp->x.lo + (bx + hw) * wx,
                  pp->y.lo + (by - hh) * wy, pp->y.lo + (by + hh) * wy);
        double at = (tl - mp->zlo) / (mp->zhi - mp->zlo);
        plcol0(at < CONTOUR_LIGHT_BELOW ? COL_CONTOUR_LIGHT : COL_CONTOUR);
        plschr(CHR_MM * fig_g, CONTOUR_LABEL_SCALE);
        plptex(pp->x.lo + bx * wx, pp->y.lo + by * wy, 1.0, 0.0, 0.5, text);
    }
    plschr(CHR_MM * fig_g, 1.0);
}

static int draw_map(plot_ctx *c, const map_plan *mp, sky_error *err)
{
    const sky_plot_map *m = mp->m;
    const panel_plan *pp = &mp->pp;
    size_t nx = m->nx, ny = m->ny, n = nx * ny;
    double W = c->width, H = c->height, top, bot;
    panel_rows(H, 0, 1, &pp->head, pp->head0, &top, &bot);
    double left = c->layout.left, right = W - c->layout.right;
    double vp_w = right - left, vp_h = bot - top;

    /* one block: image values, contour copy, row pointers (2x), edges, centres, BFS queue */
    size_t need = sizeof(PLFLT) * (2 * n + (nx + 1) + (ny + 1) + nx + ny) + sizeof(PLFLT *) * 2 * nx
                  + (m->ncontours ? sizeof(size_t) * n + n : 0);
    char *mem = ctx_alloc(c, need);
    if (!mem) return sky_fail(err, SKY_ENOMEM, "out of memory drawing the heat map");
    PLFLT *zi = (PLFLT *)(void *)mem, *zc = zi + n, *xe = zc + n, *ye = xe + nx + 1,
          *xc = ye + ny + 1, *yc = xc + nx;
    PLFLT **ri = (PLFLT **)(void *)(yc + ny), **rc2 = ri + nx;
    size_t *queue = (size_t *)(void *)(rc2 + nx);
    unsigned char *done = (unsigned char *)(queue + (m->ncontours ? n : 0));
    for (size_t i = 0; i <= nx; i++) xe[i] = cell_edge(m->x, nx, i);
    for (size_t j = 0; j <= ny; j++) ye[j] = cell_edge(m->y, ny, j);
    for (size_t i = 0; i < nx; i++) { xc[i] = m->x[i]; ri[i] = zi + i * ny; rc2[i] = zc + i * ny; }
    for (size_t j = 0; j < ny; j++) yc[j] = m->y[j];
    for (size_t k = 0; k < n; k++) zi[k] = map_value(m, k);

    /* colours */
    PLFLT r[10], g[10], b[10];
    for (int k = 0; k < 10; k++) {
        r[k] = viridis_rgb[k][0] / 255.0;
        g[k] = viridis_rgb[k][1] / 255.0;
        b[k] = viridis_rgb[k][2] / 255.0;
    }
    plscmap1n(256);
    plscmap1l(1, 10, viridis_pos, r, g, b, NULL);
    plscol0a(COL_CONTOUR, cmap_r[COL_CONTOUR], cmap_g[COL_CONTOUR], cmap_b[COL_CONTOUR], 0.8);
    plscol0a(COL_CONTOUR_LIGHT, cmap_r[COL_CONTOUR_LIGHT], cmap_g[COL_CONTOUR_LIGHT],
             cmap_b[COL_CONTOUR_LIGHT], 0.85);
    plscol0a(COL_LABEL_BG, 255, 255, 255, 0.82);

    plvpor(left / W, right / W, 1 - bot / H, 1 - top / H);
    plwind(pp->x.lo, pp->x.hi, pp->y.lo, pp->y.hi);
    plschr(CHR_MM * fig_g, 1.0);
    plcol0(COL_BLANK);
    fill_rect(pp->x.lo, pp->x.hi, pp->y.lo, pp->y.hi);

    PLcGrid edges = make_grid(xe, (PLINT)nx + 1, ye, (PLINT)ny + 1);
    plimagefr((PLFLT_MATRIX)ri, (PLINT)nx, (PLINT)ny, pp->x.lo, pp->x.hi, pp->y.lo, pp->y.hi,
              mp->zlo, mp->zhi, mp->zlo, mp->zhi, pltr1, &edges);

    if (mp->nlev > 0) {
        /* contour copy in z units; blank cells take the mean of their
         * already-known neighbours, breadth first from the known ones */
        size_t qh = 0, qt = 0;
        for (size_t k = 0; k < n; k++) {
            done[k] = !isnan(zi[k]);
            zc[k] = done[k] ? (m->logz ? pow(10.0, zi[k]) : zi[k]) : 0;
            if (m->logz && done[k]) zc[k] = m->z[k];
        }
        for (size_t k = 0; k < n; k++) {
            if (done[k]) continue;
            size_t i = k / ny, j = k % ny;
            if ((i > 0 && done[k - ny]) || (i + 1 < nx && done[k + ny]) ||
                (j > 0 && done[k - 1]) || (j + 1 < ny && done[k + 1])) {
                queue[qt++] = k;
                done[k] = 2;                                  /* queued */
            }
        }
        while (qh < qt) {
            size_t k = queue[qh++], i = k / ny, j = k % ny;
            size_t nb[4];
            int nn = 0;
            if (i > 0) nb[nn++] = k - ny;
            if (i + 1 < nx) nb[nn++] = k + ny;
            if (j > 0) nb[nn++] = k - 1;
            if (j + 1 < ny) nb[nn++] = k + 1;
            double sum = 0;
            int cnt = 0;
            for (int q = 0; q < nn; q++) {
                if (done[nb[q]] == 1) { sum += zc[nb[q]]; cnt++; }
                else if (done[nb[q]] == 0) { queue[qt++] = nb[q]; done[nb[q]] = 2; }
            }
            zc[k] = cnt ? sum / cnt : zc[k];
            done[k] = 1;
        }
        /* one level at a time: light lines over the dark half of the
         * colour map, dark ones over the bright half */
        PLcGrid centres = make_grid(xc, (PLINT)nx, yc, (PLINT)ny);
        pllsty(1);
        plwidth(fig_g * CONTOUR_WIDTH);
        plschr(CHR_MM * fig_g, 1.0);
        for (size_t k = 0; k < mp->nlev; k++) {
            PLFLT lev = mp->lev[k];
            double at = ((m->logz ? log10(lev) : lev) - mp->zlo) / (mp->zhi - mp->zlo);
            plcol0(at < CONTOUR_LIGHT_BELOW ? COL_CONTOUR_LIGHT : COL_CONTOUR);
            plcont((PLFLT_MATRIX)rc2, (PLINT)nx, (PLINT)ny, 1, (PLINT)nx, 1, (PLINT)ny, &lev, 1,
                   pltr1, &centres);
        }
        plschr(CHR_MM * fig_g, 1.0);
        if (mp->nblank > 0) {                          /* contours do not cross blanks */
            plcol0(COL_BLANK);
            for (size_t k = 0; k < n; k++)
                if (isnan(zi[k])) {
                    size_t i = k / ny, j = k % ny;
                    fill_rect(xe[i], xe[i + 1], ye[j], ye[j + 1]);
                }
        }
        draw_contour_labels(mp, zc, zi, vp_w, vp_h);
    }
    if (m->best_per) draw_best_line(mp, vp_w, vp_h);
    if (m->mark_min) draw_min_marker(c, mp, vp_w, vp_h);

    int rc = draw_axes(c, pp, 0, left, right, vp_h, 1, err);
    if (rc) return rc;

    /* colour bar: a viewport of its own, which the bar fills */
    double cx0 = right + CB_GAP, cx1 = cx0 + CB_WIDTH;
    plvpor(cx0 / W, cx1 / W, 1 - bot / H, 1 - top / H);
    plwind(0, 1, mp->zlo, mp->zhi);
    const tick_plan *t = &mp->cb.ty;
    char axopt[16];
    snprintf(axopt, sizeof axopt, "bcmtvo%s%s", t->minor ? "s" : "", t->log ? "l" : "");
    const char *axis_opts[1] = {axopt};
    PLFLT ticks[1] = {t->log ? 0 : t->step};
    PLINT sub[1] = {t->log ? 0 : t->nsub};
    PLINT nval[1] = {2};
    PLFLT vals0[2] = {mp->zlo, mp->zhi};
    const PLFLT *vals[1] = {vals0};
    PLFLT cw, chh;
    plcol0(COL_FG);
    plwidth(fig_g * FRAME_WIDTH);
    plschr(CHR_MM * fig_g, 1.0);
    plslabelfunc(tick_label_cb, (PLPointer)&mp->cb);
    plcolorbar(&cw, &chh, PL_COLORBAR_GRADIENT | PL_COLORBAR_ORIENT_TOP,
               PL_POSITION_INSIDE | PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_VIEWPORT,
               0, 0, 1, 1, COL_BG, COL_FG, 1, 0, 0, COL_FG, 0,
               0, NULL, NULL, 1, axis_opts, ticks, sub, nval, vals);
    plslabelfunc(NULL, NULL);
    plvpor(cx0 / W, cx1 / W, 1 - bot / H, 1 - top / H);
    plwind(0, 1, mp->zlo, mp->zhi);
    extra_labels ex;
    log_extras(t, &mp->cb.y, t->mant, &ex);
    for (int i = 0; i < ex.n; i++)
        plmtex("rv", 0.7, (ex.at[i] - mp->zlo) / (mp->zhi - mp->zlo), 0.0, ex.text[i]);
    if (m->zlabel) {
        size_t zn = escaped_size(m->zlabel);
        char *zl = ctx_alloc(c, zn);
        if (!zl) return sky_fail(err, SKY_ENOMEM, "out of memory drawing the colour bar");
        escape_into(zl, m->zlabel);
        double wlab = axis_widest(t, &mp->cb.y) + 0.6;
        plschr(CHR_MM * fig_g, fit_scale(m->zlabel, LABEL_SCALE, CHR_PX, vp_h + 40));
        plmtex("r", wlab + 0.6 + 0.5 * LABEL_SCALE, 0.5, 0.5, zl);
        plschr(CHR_MM * fig_g, 1.0);
    }
    return SKY_OK;
}

static int device_available(const char *dev)
{
    enum { NDEV = 256 };
    static const char *menu[NDEV], *names[NDEV];
    const char **pm = menu, **pn = names;
    int n = NDEV;
    plgFileDevs(&pm, &pn, &n);
    for (int i = 0; i < n && i < NDEV; i++)
        if (names[i] && strcmp(names[i], dev) == 0) return 1;
    return 0;
}

/* PLplot ignores write errors (a full disk, a file size limit), so check
 * that the file ends the way a complete PNG/SVG/PDF does.  A target that is
 * not a regular file (/dev/null, a FIFO: sky_atomic_* writes those in
 * place) cannot be read back and is not checked. */
static int verify_output(int fd, const char *dev, const char *path, sky_error *err)
{
    struct stat sb;
    if (fstat(fd, &sb) != 0)
        return sky_fail(err, SKY_EIO, "cannot check '%s': %s", path, strerror(errno));
    if (!S_ISREG(sb.st_mode)) return SKY_OK;
    if (sb.st_size == 0)
        return sky_fail(err, SKY_EPLOT, "PLplot wrote nothing for '%s'", path);
    char tail[33];
    off_t off = sb.st_size > 32 ? sb.st_size - 32 : 0;
    ssize_t n = pread(fd, tail, 32, off);
    if (n < 0)
        return sky_fail(err, SKY_EIO, "cannot check '%s': %s", path, strerror(errno));
    tail[n] = '\0';
    int ok;
    if (strcmp(dev, "pngcairo") == 0) {
        static const unsigned char iend[8] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
        ok = n >= 8 && memcmp(tail + n - 8, iend, 8) == 0;
    } else {
        const char *mark = strcmp(dev, "svgcairo") == 0 ? "</svg>" : "%%EOF";
        ok = 0;   /* the mark near the end (binary-safe search) */
        for (ssize_t i = 0; !ok && i + (ssize_t)strlen(mark) <= n; i++)
            ok = memcmp(tail + i, mark, strlen(mark)) == 0;
    }
    if (!ok)
        return sky_fail(err, SKY_EIO, "writing '%s' failed: the %s output is incomplete "
                        "(disk full or file size limit?)", path, dev);
    return SKY_OK;
}

/* The page of the figure: device size from sky_plot_get_page, the layout's
 * size in design units, and the scale between them. */
static void set_page(plot_ctx *c, const char *dev, size_t npanels)
{
    sky_plot_page pg = sky_plot_get_page(npanels);
    double per_in = strcmp(dev, "pngcairo") == 0 ? pg.dpi : 72.0;   /* device units per inch */
    c->dev_w = (int)floor(pg.width_in * per_in + 0.5);
    c->dev_h = (int)floor(pg.height_in * per_in + 0.5);
    c->g = per_in / 72.0 / DU_PER_PT;
    c->width = c->dev_w / c->g;
    c->height = c->dev_h / c->g;
}

static int render(plot_ctx *c, const char *path, const char *dev, const panel_plan *plans,
                  size_t np, sky_error *err)
{
    plmkstrm(&c->strm);
    if (c->strm < 0)
        return sky_fail(err, SKY_EPLOT, "PLplot has no free stream for '%s'", path);
    c->strm_made = 1;
    plsError(&c->pl_errcode, c->pl_errmsg);

    if (!device_available(dev))
        return sky_fail(err, SKY_EPLOT,
                        "PLplot device '%s' for '%s' is not available (is plplot-driver-cairo installed?)",
                        dev, path);

    int rc = sky_atomic_open(path, &c->af, err);
    if (rc) return rc;
    FILE *fs = sky_atomic_stream(c->af);
    const char *tmp = sky_atomic_temp_path(c->af);
    if (!fs || !tmp)
        return sky_fail(err, SKY_EINVAL, "cannot plot to '%s': a file name is needed", path);
    int fd = fileno(fs);   /* (sky_atomic_open already gave it mode 0666 & ~umask) */
    /* PLplot treats "%n" in a file name as a family-number placeholder; in
     * that (odd) case hand it the descriptor's name instead. */
    char fdname[64];
    const char *plname = tmp;
    if (strstr(tmp, "%n")) {
        snprintf(fdname, sizeof fdname, "/proc/self/fd/%d", fd);
        plname = fdname;
    }

    plsdev(dev);
    plsfnam(plname);
    plspage(0.0, 0.0, c->dev_w, c->dev_h, 0, 0);
    fig_g = c->g;
    plscmap0(cmap_r, cmap_g, cmap_b, N_COLOURS);
    plscolbg(255, 255, 255);
    plinit();
    if (pl_failed(c)) return plot_failure(c, err, path, "to start the figure");
    plsfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_MEDIUM);
    pladv(0);
    if (c->map) {
        rc = draw_map(c, c->map, err);
        ctx_release(c);
        if (rc) return rc;
        if (pl_failed(c)) return plot_failure(c, err, path, "drawing");
    }
    for (size_t i = 0; i < np; i++) {
        rc = draw_panel(c, &plans[i], i, np, err);
        ctx_release(c);
        if (rc) return rc;
        if (pl_failed(c)) return plot_failure(c, err, path, "drawing");
    }
    c->strm_ended = 1;
    plend1();
    if (pl_failed(c)) return plot_failure(c, err, path, "writing");

    return verify_output(fd, dev, path, err);
}

/* Runs render() with PLplot's exit/abort handlers pointing here.  (setjmp
 * lives in its own function so no caller's locals are exposed to longjmp.) */
static int run_trapped(plot_ctx *c, const char *path, const char *dev,
                       const panel_plan *plans, size_t np, sky_error *err)
{
    volatile int rc = SKY_OK;
    plgstrm(&c->old_strm);
    plot_msg[0] = '\0';
    plot_aborted = 0;
    plsexit(on_plexit);
    plsabort(on_plabort);
    plot_trap_active = 1;
    if (setjmp(plot_jmp) == 0) {
        rc = render(c, path, dev, plans, np, err);
        if (rc && c->strm_made && !c->strm_ended) {
            c->strm_ended = 1;
            plend1();
        }
    } else {
        rc = plot_failure(c, err, path, "fatally for");
        if (c->strm_made && !c->strm_ended) {
            c->strm_ended = 1;
            if (setjmp(plot_jmp) == 0) plend1();   /* best effort; a second fatal error lands here too */
        }
    }
    plot_trap_active = 0;
    plsexit(NULL);
    plsabort(NULL);
    plsstrm(c->old_strm);
    return rc;
}

/* Commit the figure's file on success (or remove it), release the context. */
static int finish_figure(plot_ctx *c, int rc, sky_error *err)
{
    if (c->af) {
        if (rc == SKY_OK) rc = sky_atomic_commit(c->af, err);
        else sky_atomic_abort(c->af);
        c->af = NULL;
    }
    ctx_release(c);
    sky_free(c);
    return rc;
}

int sky_plot_write(const char *path, const sky_plot_panel *panels, size_t npanels, sky_error *err)
{
    sky_error_clear(err);
    if (!path || !*path)
        return sky_fail(err, SKY_EINVAL, "empty output file name for the figure");
    const char *dev = device_for(path);
    if (!dev)
        return sky_fail(err, SKY_EINVAL,
                        "cannot tell the figure format of '%s': use a .png, .svg or .pdf file name",
                        path);
    if (!panels || npanels == 0)
        return sky_fail(err, SKY_EINVAL, "figure '%s' has no panels", path);
    if (npanels > MAX_PANELS)
        return sky_fail(err, SKY_EINVAL, "figure '%s' has %zu panels (at most %d)", path,
                        npanels, MAX_PANELS);

    panel_plan *plans = sky_calloc(npanels, sizeof *plans);
    if (!plans) return sky_fail(err, SKY_ENOMEM, "out of memory planning '%s'", path);
    for (size_t i = 0; i < npanels; i++) {
        int rc = plan_panel(&panels[i], i, &plans[i], err);
        if (rc) { sky_free(plans); return rc; }
    }

    plot_ctx *c = sky_calloc(1, sizeof *c);
    if (!c) { sky_free(plans); return sky_fail(err, SKY_ENOMEM, "out of memory plotting '%s'", path); }
    set_page(c, dev, npanels);
    plan_layout(plans, npanels, c->width, c->height, &c->layout);
    for (size_t i = 0; i < npanels; i++) {      /* a page too short for its panels */
        double top, bot;
        plan_rows(&plans[i], c->height, i, npanels, &top, &bot);
        if (!(bot - top >= 2 * CHR_PX)) {
            sky_plot_page pg = sky_plot_get_page(npanels);
            sky_free(c);
            sky_free(plans);
            return sky_fail(err, SKY_EINVAL, "figure '%s': %zu panels do not fit on a page %g in high "
                            "(give it a taller page)", path, npanels, pg.height_in);
        }
    }

    int rc = finish_figure(c, run_trapped(c, path, dev, plans, npanels, err), err);
    sky_free(plans);
    return rc;
}

int sky_plot_map_write(const char *path, const sky_plot_map *m, sky_error *err)
{
    sky_error_clear(err);
    if (!path || !*path)
        return sky_fail(err, SKY_EINVAL, "empty output file name for the heat map");
    const char *dev = device_for(path);
    if (!dev)
        return sky_fail(err, SKY_EINVAL,
                        "cannot tell the figure format of '%s': use a .png, .svg or .pdf file name",
                        path);
    if (!m) return sky_fail(err, SKY_EINVAL, "heat map '%s': no map given", path);
    map_plan *mp = sky_calloc(1, sizeof *mp);
    if (!mp) return sky_fail(err, SKY_ENOMEM, "out of memory planning '%s'", path);
    int rc = plan_map(m, mp, err);
    if (rc) { sky_free(mp); return rc; }

    plot_ctx *c = sky_calloc(1, sizeof *c);
    if (!c) { sky_free(mp); return sky_fail(err, SKY_ENOMEM, "out of memory plotting '%s'", path); }
    set_page(c, dev, 1);
    plan_map_layout(mp, c->width, c->height, &c->layout);
    c->map = mp;

    rc = run_trapped(c, path, dev, NULL, 0, err);
    pl_setcontlabelparam(0.006, 0.3, 0.1, 0);   /* even after a fatal error mid-contour */
    pl_setcontlabelformat(4, 2);

    rc = finish_figure(c, rc, err);
    sky_free(mp);
    return rc;
}

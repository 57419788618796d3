/* skytrain program — the options of every command that draws a figure:
 * --figsize W,H (inches), --dpi N (PNG) and --title TEXT.  cli_init adds them
 * to the option table of a command with --plot (paper, which writes its
 * figures into --outdir, gets --figsize and --dpi); cli_common hands them
 * here.  The size goes to the library's page (sky_plot_set_page), which
 * checks it, so a bad value is refused before anything is computed. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

const char cli_figure_help[] =
    "Figure options (with --plot FILE; paper: --figsize and --dpi for its figures):\n"
    "  --figsize W,H      figure size in inches: a PNG of W*dpi x H*dpi pixels, a PDF or\n"
    "                     SVG page of W*72 x H*72 pt; text 8 to 11 pt at that size\n"
    "                     (2.5 <= W <= 50, 2 <= H <= 50)  [6.4,4.8; stacked panels 3 in each]\n"
    "  --dpi N            PNG pixels per inch, a whole number (at least 30)   [150]\n"
    "  --title TEXT       the title instead of the command's ('': none; a caption stays)\n";

static const struct option figure_opts[] = {
    {"figsize", required_argument, NULL, OPT_FIGSIZE},
    {"dpi", required_argument, NULL, OPT_DPI},
    {"title", required_argument, NULL, OPT_TITLE},
};

size_t cli_plot_options_add(const struct option *own, struct option *opts, size_t k)
{
    int plot = 0, outdir = 0;
    for (size_t i = 0; own && own[i].name; i++) {
        if (strcmp(own[i].name, "plot") == 0) plot = 1;
        if (strcmp(own[i].name, "outdir") == 0) outdir = 1;
    }
    if (!plot && !outdir) return k;
    for (size_t i = 0; i < sizeof figure_opts / sizeof figure_opts[0]; i++)
        if (plot || figure_opts[i].val != OPT_TITLE) opts[k++] = figure_opts[i];
    return k;
}

/* A finite number that is all of text [s, end). */
static int number(const char *s, const char *end, double *v)
{
    if (s == end) return 0;
    char buf[64];
    size_t n = (size_t)(end - s);
    if (n >= sizeof buf) return 0;
    memcpy(buf, s, n);
    buf[n] = '\0';
    char *e;
    errno = 0;
    *v = strtod(buf, &e);
    return *e == '\0' && errno == 0 && isfinite(*v);
}

static sky_plot_page page;

int cli_plot_option(cli *c, int opt, const char *arg)
{
    sky_plot_page pg = page;
    sky_error e;
    const char *shown = opt == OPT_FIGSIZE ? "--figsize" : "--dpi";
    if (opt == OPT_TITLE) {
        c->fig_title = arg;
        return -1;
    }
    if (opt == OPT_FIGSIZE) {
        const char *comma = strchr(arg, ',');
        if (!comma || !number(arg, comma, &pg.width_in) || !number(comma + 1, comma + strlen(comma), &pg.height_in))
            return cli_error(c, EXIT_USAGE, "--figsize %s: give WIDTH,HEIGHT in inches, e.g. 6.4,4.8 "
                             "(one column) or 3.5,2.6", arg);
        if (pg.width_in == 0 || pg.height_in == 0) pg.width_in = -1;   /* 0 is not "default" here */
    } else {
        double d;
        if (!number(arg, arg + strlen(arg), &d) || d != floor(d))
            return cli_error(c, EXIT_USAGE, "--dpi %s: give the PNG resolution in pixels per inch, "
                             "a whole number such as 150 or 300", arg);
        pg.dpi = d == 0 ? -1 : d;
    }
    if (sky_plot_set_page(&pg, &e)) {
        if (opt == OPT_FIGSIZE && pg.width_in == -1)
            snprintf(e.msg, sizeof e.msg, "figure width and height must both be given and not 0");
        return cli_error(c, EXIT_USAGE, "%s %s: %s", shown, arg, e.msg);
    }
    page = pg;
    return -1;
}

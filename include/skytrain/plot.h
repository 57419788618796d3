/* skytrain — publication-style line plots and heat maps with PLplot.
 *
 * One figure = one or more panels stacked vertically, each with its own axes
 * (linear or logarithmic), axis labels with units, and a legend.  The device
 * is chosen by the file extension: .png (pngcairo), .svg (svgcairo), .pdf
 * (pdfcairo).  White background, black axes, distinguishable colours.  The
 * file is written through sky_atomic_* so it appears whole or not at all.
 */
#ifndef SKYTRAIN_PLOT_H
#define SKYTRAIN_PLOT_H

#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sky_plot_series {
    const double *x;      /* n abscissae                                   */
    const double *y;      /* n ordinates; a non-finite value (or, on a log */
                          /* axis, a value <= 0) breaks the line there     */
    size_t n;
    const char *label;    /* legend text; NULL: not in the legend          */
} sky_plot_series;

typedef struct sky_plot_panel {
    const char *xlabel;   /* with unit, e.g. "frequency f [Hz]"            */
    const char *ylabel;
    const char *title;    /* NULL: none                                    */
    int logx, logy;       /* nonzero: logarithmic axis                     */
    double xmin, xmax;    /* axis range; NaN (either): from the data       */
    double ymin, ymax;
    const sky_plot_series *series;
    size_t nseries;
    double xtick, ytick;  /* major tick spacing on linear axes; 0: automatic */
} sky_plot_panel;
/* A title is wrapped at spaces onto as many lines as the page width needs;
 * the text after a newline in it is a caption: smaller lines under it (the
 * heading takes at most about a third of the page: a caption too long for
 * that ends in an ellipsis).  The legend goes in the corner of the frame
 * where it covers no data; where every corner would cover some, right of
 * the frame, or below it when that would take more than a third of the
 * width (inside after all, where it covers least, on a page too small for
 * either).  A panel whose legend is the one of the panel above (the same
 * labels) shows none; stacked panels with the same x label show it under
 * the lowest only.  A y label longer than its frame is high goes above the
 * frame. */

/* ------------------------------------------------------------ page size
 *
 * Every figure is drawn on a page of width_in x height_in inches: a PNG of
 * width_in*dpi x height_in*dpi pixels (rounded), a PDF or SVG page of
 * width_in*72 x height_in*72 pt (both rounded to whole units: PLplot's page
 * is in whole device units).  Text is set at 8 to 11 pt of that page
 * (tick labels 9 pt, axis labels 9.7 pt, titles 10.4 pt, legends and notes
 * 8.3 pt), lines and margins in proportion, so that a figure placed at its
 * size reads like the document around it; a title too long for the width
 * is wrapped onto more lines, not shrunk.  The default is a one-column
 * figure, 6.4 x 4.8 in (two or more stacked panels: 6.4 x 3 in per panel),
 * at 150 dpi. */
typedef struct sky_plot_page {
    double width_in, height_in;  /* page size [in]; both 0: the default size   */
    double dpi;                  /* PNG pixels per inch; 0: 150                */
} sky_plot_page;

#define SKY_PLOT_DEFAULT_WIDTH_IN   6.4
#define SKY_PLOT_DEFAULT_HEIGHT_IN  4.8
#define SKY_PLOT_PANEL_HEIGHT_IN    3.0   /* per panel, two or more stacked */
#define SKY_PLOT_DEFAULT_DPI        150.0
#define SKY_PLOT_MIN_WIDTH_IN       2.5
#define SKY_PLOT_MIN_HEIGHT_IN      2.0
#define SKY_PLOT_MAX_IN             50.0
#define SKY_PLOT_MIN_DPI            30.0
#define SKY_PLOT_MAX_PIXELS         16384   /* PNG pixels along either side */

/* Check pg and make it the page of the figures written after it (NULL: back
 * to the defaults).  SKY_EINVAL, leaving the page as it was, for a width
 * outside [2.5, 50] in, a height outside [2, 50] in (only one of them 0 is
 * not allowed either), a dpi outside [30, ...] that is not finite, or a
 * PNG side of more than 16384 pixels.  Process-wide state, like PLplot's. */
int sky_plot_set_page(const sky_plot_page *pg, sky_error *err);
/* The page the next figure of npanels stacked panels (a heat map: 1) gets,
 * the defaults filled in. */
sky_plot_page sky_plot_get_page(size_t npanels);


/* Tick labels: on a linear axis the ticks are at multiples of the spacing
 * (xtick/ytick, or a 1-2-5 step chosen to fit), labelled in plain notation
 * with as many decimals as the spacing needs, so that neighbouring labels
 * always differ; very large or small magnitudes use m×10^e.  xtick/ytick
 * NaN is automatic too.  A logarithmic axis is labelled 10^e at decades
 * (xtick/ytick are ignored there), plus 2, 3, 5, ... between them when the
 * limits hold fewer than two decades.  If labels would overlap, only every
 * 2nd/5th/10th... tick is labelled.
 *
 * Write the figure to path.  SKY_EINVAL for an unknown extension, an empty
 * panel list, a panel with no finite point, or a tick spacing that is
 * negative, not finite, or gives more than 500 ticks; SKY_EPLOT if PLplot
 * fails; SKY_EIO if the file cannot be written. */
int sky_plot_write(const char *path, const sky_plot_panel *panels,
                   size_t npanels, sky_error *err);

/* ------------------------------------------------------------- heat maps
 *
 * A comfort map: z over a rectangular (x, y) grid as coloured cells.  Each
 * value fills the cell centred on its grid point; cell edges lie half-way
 * between neighbouring coordinates, and the outer cells extend half a
 * spacing beyond the first and last coordinate, so the axes span exactly
 * the cells.  Colours run through a perceptually uniform, colour-blind
 * safe map (viridis: dark blue-purple = smallest, yellow = largest) over
 * the finite z range, shown by a colour bar to the right, labelled zlabel,
 * with ticks chosen like those of sky_plot_write (decades on a logarithmic
 * scale).  Cells with no value are light grey.  Contour lines (dark, thin,
 * labelled with their level) are drawn at round levels: multiples of a
 * 1-2-5 step, or on a logarithmic scale 1, 2, 3, 5 x 10^e or decades; at
 * most ncontours of them, as many as that allows.  The smallest value is
 * marked with a ringed dot and the text "min <zname> = <value> <unit>",
 * the unit being the last [...] of zlabel, if any. */
typedef struct sky_plot_map {
    const double *x; size_t nx;   /* column coordinates, strictly increasing (nx >= 2)        */
    const double *y; size_t ny;   /* row coordinates, strictly increasing (ny >= 2)           */
    const double *z;              /* nx*ny values, z[i*ny + j] at (x[i], y[j]): x slowest;   */
                                  /* a non-finite value is drawn as a blank (grey) cell       */
    const char *xlabel, *ylabel;  /* with units                                               */
    const char *zlabel;           /* colour-bar label with unit                               */
    const char *title;            /* NULL: none                                               */
    int logz;                     /* nonzero: logarithmic colour scale (values <= 0 blank)    */
    size_t ncontours;             /* contour lines at "nice" levels; 0: none                  */
    int mark_min;                 /* nonzero: mark the smallest finite z with a marker and a  */
                                  /* short label "min z = …" (the best point of a comfort map)*/
    /* added fields (zero/NULL in a designated initialiser: the default) */
    const char *zname;            /* the symbol in the min label, e.g. "a_w"; NULL: "z"         */
    const char *caption;          /* a smaller line (wrapped) under the title, e.g. the fixed   */
                                  /* parameters; NULL: none                                    */
    int best_per;                 /* 'x': for each x the y of the smallest z is marked and the */
                                  /* marks joined by a line (the best point per column, e.g.  */
                                  /* per speed); 'y': the same per row; 0: not drawn           */
                                  /* mark_min and best_per note on the figure when the best   */
                                  /* lies on the edge of the grid (the optimum may be outside) */
} sky_plot_map;

/* Write the heat map to path (.png, .svg or .pdf, as sky_plot_write; the
 * page as sky_plot_set_page says).  SKY_EINVAL, before any file is touched, for a NULL
 * map or array, nx or ny < 2, more than 4,000,000 cells, coordinates that
 * are not finite and strictly increasing, no finite z (on a logarithmic
 * scale: none > 0), ncontours > 100, best_per not 0, 'x' or 'y', or text that is not UTF-8; SKY_EPLOT
 * if PLplot fails; SKY_EIO if the file cannot be written. */
int sky_plot_map_write(const char *path, const sky_plot_map *m, sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

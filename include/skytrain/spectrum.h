/* skytrain — track-irregularity spectra: analytic families and tables.
 *
 * One internal convention (docs/spectra.md): the one-sided PSD G(n) in
 * m²/(cycle/m) of the spatial frequency n [cycles/m]; a spectrum published per
 * rad/m, S(Ω), converts as G(n) = 2π S(2πn).  Cross-level spectra are spectra
 * of the height difference Δz = z_L − z_R in m (an angle spectrum is
 * converted with its source railway's half gauge when loaded).
 *
 * Spectrum files (spectra/NAME.spec) are described in spectra/README.md.
 */
#ifndef SKYTRAIN_SPECTRUM_H
#define SKYTRAIN_SPECTRUM_H

#include <stddef.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sky_quantity {
    SKY_Q_VERTICAL = 0,   /* vertical profile of one support track, m      */
    SKY_Q_ALIGNMENT = 1,  /* lateral alignment of one track, m             */
    SKY_Q_CROSSLEVEL = 2, /* height difference of the two tracks Δz, m     */
    SKY_Q_GAUGE = 3       /* gauge variation, m                            */
} sky_quantity;

/* "vertical", "alignment", "crosslevel", "gauge"; parse returns -1 if unknown. */
const char *sky_quantity_name(sky_quantity q);
int sky_quantity_parse(const char *s);

typedef struct sky_spectrum sky_spectrum;

/* Load a spectrum file (.spec: analytic or tabulated).  Errors name the file
 * and line: SKY_EIO (cannot open), SKY_EPARSE (unknown key or formula,
 * missing constant, bad number, inverted band, table not increasing …). */
int sky_spectrum_load(const char *path, sky_spectrum **out, sky_error *err);

/* Load a tabulated PSD as CSV (e.g. from a measurement report or from
 * `skytrain psd`): a header row whose first field is n_cpm (cycles/m) or
 * n_radpm (rad/m) and whose second names the PSD column, one-sided, in
 * m²/(cycle/m) resp. m²/(rad/m), or in mm² (cm²) units when the header
 * field carries "mm" ("cm") as a unit, not inside a word ("psd_mm2",
 * "G [mm^2/(cycle/m)]"; "summer" is no unit); then rows of two numbers (n > 0, PSD > 0; >= 0 for bins) with n strictly
 * increasing (a first row with n = 0, the DC bin of a Welch estimate, is
 * skipped) (further columns are ignored unless `column` > 0 selects one:
 * column 1 is the first PSD column).  `quantity` is the quantity the
 * caller declares.  The rule between rows is chosen automatically (see
 * sky_table_rule below: bins for an estimate, log-log otherwise); a table
 * refuses to extrapolate. */
int sky_spectrum_load_csv(const char *path, size_t column, sky_quantity quantity,
                          sky_spectrum **out, sky_error *err);

/* How a table is read between its rows (docs/spectra.md, "Tables: two rules").
 *   SKY_TABLE_LOGLOG: a published table of a few points per decade: straight
 *     lines in log G over log n between the rows; PSD > 0.
 *   SKY_TABLE_BINS: an estimate (Welch, FFT): row k is the density averaged
 *     over its bin [n_k − Δn/2, n_k + Δn/2] of the uniform step Δn, so
 *     G is piecewise constant and ∫ G |H|² is Σ_k G_k ∫_bin |H|² — a spectral
 *     line's power, wherever the window spread it, is kept.  n uniform to
 *     1e-6 of Δn; PSD >= 0; the domain is the bins' extent.
 *   SKY_TABLE_AUTO: bins when the table has at least 8 rows, uniform, from a
 *     whole multiple of its step (what `skytrain psd`, scipy.signal.welch and
 *     MATLAB pwelch write), log-log otherwise. */
typedef enum sky_table_rule { SKY_TABLE_AUTO = 0, SKY_TABLE_LOGLOG = 1, SKY_TABLE_BINS = 2 } sky_table_rule;
/* "auto", "loglog", "bins"; parse: -1 if unknown. */
const char *sky_table_rule_name(sky_table_rule r);
int sky_table_rule_parse(const char *s);
/* sky_spectrum_load_csv with a rule (load_csv is SKY_TABLE_AUTO). */
int sky_spectrum_load_table(const char *path, size_t column, sky_quantity quantity, sky_table_rule rule,
                            sky_spectrum **out, sky_error *err);
/* Tables whose PSD peaks below this [m²/(cycle/m)] are refused (SKY_ERANGE):
 * their integrals would reach the subnormal doubles and lose digits. */
#define SKY_TABLE_PSD_MIN 1e-200
/* A table from arrays n[count] [cycles/m], G[count] [m²/(cycle/m)], one-sided
 * (a first row at n = 0, an estimate's DC bin, is dropped): no file round
 * trip.  The arrays are copied.  Errors as for CSV tables, "NAME:ROW: what". */
int sky_spectrum_from_table(const char *name, const double *n, const double *G, size_t count,
                            sky_quantity quantity, sky_table_rule rule, sky_spectrum **out, sky_error *err);
/* The rule of a table (SKY_TABLE_LOGLOG or SKY_TABLE_BINS); SKY_TABLE_AUTO for
 * an analytic spectrum. */
sky_table_rule sky_spectrum_rule(const sky_spectrum *s);
/* A table of bins: the number of bins, the lower edge of the first and the
 * width Δn [cycles/m] (bin k is [edge0 + kΔn, edge0 + (k+1)Δn]); 0 (and NaN)
 * for anything else. */
size_t sky_spectrum_bins(const sky_spectrum *s, double *edge0, double *width);
/* Where G(n) is not smooth, increasing: a log-log table's rows, a bin
 * table's edges (edge0 + kΔn, computed so); none for an analytic spectrum.
 * Writes up to cap of them into out (may be NULL) and returns how many there
 * are.  Quadratures break their panels there, so that each panel integrates
 * a smooth function (sky_rms_eval, the comfort map's grid). */
size_t sky_spectrum_kinks(const sky_spectrum *s, double *out, size_t cap);

/* Find NAME in the directories dirs[0..ndirs) (as dirs[i]/NAME.spec), first
 * match wins; SKY_EIO naming NAME and the directories searched if none has it. */
int sky_spectrum_find(const char *name, const char *const *dirs, size_t ndirs,
                      sky_spectrum **out, sky_error *err);

/* The spectra installed with the library: PREFIX/share/skytrain/spectra of
 * the PREFIX it was built for (make install copies spectra/ there). */
const char *sky_spectrum_datadir(void);

/* Where skytrain looks for a spectrum by name (NAME.spec), in this order,
 * first match winning (a name with '/' or ending in .spec is a path and
 * not searched):
 *   1. $SKYTRAIN_SPECTRA, when set and not empty;
 *   2. spectra/ in the current directory;
 *   3. the source tree beside the running program: DIR/../../spectra for
 *      the program DIR/skytrain (build/bin/skytrain of a build tree);
 *   4. an installed tree beside the running program, moved or not:
 *      DIR/../share/skytrain/spectra;
 *   5. sky_spectrum_datadir().
 * 3 and 4 come from /proc/self/exe, absolute, without "..".  A directory
 * that appears twice is kept once (an installed program's 4 is 5).  The
 * strings live in *path; give dir and count to sky_spectrum_find, whose
 * error lists them all. */
#define SKY_SPECTRUM_PATH_MAX 5
typedef struct sky_spectrum_path {
    size_t count;
    const char *dir[SKY_SPECTRUM_PATH_MAX];
    char text[4 * 4096];      /* storage of the directories 1, 3, 4 */
} sky_spectrum_path;
void sky_spectrum_search_path(sky_spectrum_path *path);

/* Names (without .spec) of the spectra in dir, sorted; the caller frees each
 * string and the array with free(). */
int sky_spectrum_list(const char *dir, char ***names, size_t *count, sky_error *err);

/* A spectrum rational in n²: G(n) = g Ω^(2e) / Π_k (Ω² + p_k²), Ω = 2πn [rad/m],
 * with *np poles p_k >= 0 [rad/m] (up to SKY_SPECTRUM_RATIONAL_MAX), e = 0
 * or 1, and g [m² (rad/m)^(2np − 2e) per cycle/m]: the ORE families (e = 1
 * for cross-level and gauge) and FRA (a pole p = 0, its 1/Ω²).  SKY_EINVAL
 * for the others (tables, ISO 8608, SNCF), naming the spectrum. */
#define SKY_SPECTRUM_RATIONAL_MAX 3
int sky_spectrum_rational(const sky_spectrum *s, double *g, int *e, double *p, size_t *np,
                          sky_error *err);

void sky_spectrum_destroy(sky_spectrum *s);   /* NULL is a no-op */

const char *sky_spectrum_name(const sky_spectrum *s);
const char *sky_spectrum_source(const sky_spectrum *s);  /* citation text */
sky_quantity sky_spectrum_quantity(const sky_spectrum *s);
/* The default band in cycles/m (from the file's wavelength band). */
void sky_spectrum_band(const sky_spectrum *s, double *nmin, double *nmax);
/* Where the spectrum is defined: (0, ∞) for analytic ones, the table's first
 * and last n for log-log tables, the outer bin edges for bins. */
void sky_spectrum_domain(const sky_spectrum *s, double *nmin, double *nmax);

/* G(n) [m²/(cycle/m)], one-sided.  NaN outside the domain (a table does not
 * extrapolate); +INFINITY where the formula diverges (e.g. n = 0 for 1/n²). */
double sky_spectrum_eval(const sky_spectrum *s, double n);
/* S(Ω) [m²/(rad/m)] = G(Ω/2π)/(2π), the same spectrum per rad/m. */
double sky_spectrum_eval_rad(const sky_spectrum *s, double Omega);

#ifdef __cplusplus
}
#endif
#endif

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
 * "G [mm^2/(cycle/m)]"; "summer" is no unit); then rows of two positive numbers with n strictly
 * increasing (a first row with n = 0, the DC bin of a Welch estimate, is
 * skipped) (further columns are ignored unless `column` > 0 selects one:
 * column 1 is the first PSD column).  `quantity` is the quantity the
 * caller declares.  The table interpolates log-log and refuses to
 * extrapolate. */
int sky_spectrum_load_csv(const char *path, size_t column, sky_quantity quantity,
                          sky_spectrum **out, sky_error *err);

/* Find NAME in the directories dirs[0..ndirs) (as dirs[i]/NAME.spec), first
 * match wins; SKY_EIO naming NAME and the directories searched if none has it. */
int sky_spectrum_find(const char *name, const char *const *dirs, size_t ndirs,
                      sky_spectrum **out, sky_error *err);

/* Names (without .spec) of the spectra in dir, sorted; the caller frees each
 * string and the array with free(). */
int sky_spectrum_list(const char *dir, char ***names, size_t *count, sky_error *err);

void sky_spectrum_destroy(sky_spectrum *s);   /* NULL is a no-op */

const char *sky_spectrum_name(const sky_spectrum *s);
const char *sky_spectrum_source(const sky_spectrum *s);  /* citation text */
sky_quantity sky_spectrum_quantity(const sky_spectrum *s);
/* The default band in cycles/m (from the file's wavelength band). */
void sky_spectrum_band(const sky_spectrum *s, double *nmin, double *nmax);
/* Where the spectrum is defined: (0, ∞) for analytic ones, the table's first
 * and last n for tables. */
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

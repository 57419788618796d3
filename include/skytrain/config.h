/* skytrain — model parameters from an INI file (libinih).
 *
 * Keys are the parameter names (mass, inertia, lc, a, b, speed, wavelength,
 * amplitude, damping, gravity), at top level or in a [cabin] / [skytrain]
 * section; speed takes the same units as the command line (km/h, or the
 * suffix m/s).  Lines starting with '#' or ';' are comments, and ';' also
 * starts a comment after a value.  A key may appear once. */
#ifndef SKYTRAIN_CONFIG_H
#define SKYTRAIN_CONFIG_H

#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Update p from the keys present in the file (others keep their value).
 * Errors: SKY_EIO (cannot open), SKY_EPARSE with "FILE:LINE: what" for an
 * unknown key or section, a malformed line or a bad value.  Physical
 * validity is left to sky_params_validate. */
int sky_config_load(const char *path, sky_params *p, sky_error *err);
/* The same, and line_of[i] receives the line that set parameter i (its
 * sky_param_index), 0 where the file does not set it: for saying where a
 * value that sky_params_validate refuses came from. */
int sky_config_load_lines(const char *path, sky_params *p, int line_of[SKY_PARAM_COUNT], sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

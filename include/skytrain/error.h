/* skytrain — error codes and per-call error detail.
 *
 * Every fallible library function returns an int status: 0 (SKY_OK) on
 * success, one of the codes below otherwise.  Functions that can say more
 * take a `sky_error *err` (may be NULL) and fill it with the code and a
 * one-line message naming what was wrong and where.  The library never
 * prints, aborts or exits.
 */
#ifndef SKYTRAIN_ERROR_H
#define SKYTRAIN_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

/* The one list of error codes: X(name, value, description).  One code per
 * cause: SKY_ENOCONV is an eigenvalue (QR) iteration, SKY_EQUAD a quadrature
 * (the RMS integral over the spectrum, the comfort map's grid).  Expanded into
 * the enum, sky_strerror() and SKY_ERR_COUNT so the three cannot drift. */
#define SKY_ERROR_LIST(X)                                                     \
    X(SKY_OK,        0, "success")                                            \
    X(SKY_EINVAL,    1, "invalid argument")                                   \
    X(SKY_EPARAM,    2, "non-physical or non-finite model parameter")         \
    X(SKY_EDOMAIN,   3, "quantity undefined for these parameters")            \
    X(SKY_ENOMEM,    4, "out of memory")                                      \
    X(SKY_ELAPACK,   5, "LAPACK reported an illegal argument")                \
    X(SKY_ENOCONV,   6, "eigenvalue iteration did not converge")              \
    X(SKY_ESINGULAR, 7, "matrix is singular to working precision")            \
    X(SKY_EPARSE,    8, "malformed input text")                               \
    X(SKY_EIO,       9, "input/output failure")                               \
    X(SKY_EPLOT,    10, "plotting failed")                                    \
    X(SKY_ERANGE,   11, "value out of range")                                 \
    X(SKY_EQUAD,    12, "numerical integration did not reach its tolerance")

typedef enum sky_status {
#define SKY_X_ENUM(name, value, text) name = value,
    SKY_ERROR_LIST(SKY_X_ENUM)
#undef SKY_X_ENUM
    SKY_ERR_COUNT
} sky_status;

/* Static description of a code; "unknown error" for a value outside the list. */
const char *sky_strerror(int code);

/* Error detail for one call.  `msg` is a complete sentence fragment such as
 * "mass must be > 0 kg (got -1)"; it is empty when the code says it all. */
typedef struct sky_error {
    int code;
    char msg[512];
} sky_error;

/* Reset an error record to SKY_OK with an empty message (NULL is a no-op). */
void sky_error_clear(sky_error *err);

#ifdef __cplusplus
}
#endif
#endif

/* Track-irregularity spectra: the analytic families of spectra/README.md,
 * tabulated spectra (.spec tables and CSV), and their evaluation as the
 * one-sided G(n) in m²/(cycle/m).
 *
 * A spectrum keeps its constants exactly as published (units and variable of
 * the source) and one conversion factor to the internal convention:
 *     G(n) = factor · S(x),   x = 2πn (published per rad/m) or n (per cycle/m),
 *     factor = (2π if per rad/m) · L² (L = 1, 1e-2, 1e-3 for m, cm, mm)
 *              · (2 if two-sided) · (4 b_r² for an angle cross-level spectrum).
 * Tables are converted to (n, G) once at load time; evaluation interpolates
 * log-log with slopes computed at load time and never extrapolates.
 */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include "internal.h"
#include "skytrain/spectrum.h"

#define TWO_PI 6.283185307179586476925286766559

/* ------------------------------------------------------------ quantities */
static const char *const quantity_names[] = {"vertical", "alignment", "crosslevel", "gauge"};
#define NQUANTITY (sizeof quantity_names / sizeof quantity_names[0])

const char *sky_quantity_name(sky_quantity q)
{
    return ((unsigned)q < NQUANTITY) ? quantity_names[q] : "unknown";
}

int sky_quantity_parse(const char *s)
{
    if (!s) return -1;
    for (size_t i = 0; i < NQUANTITY; i++)
        if (strcmp(s, quantity_names[i]) == 0) return (int)i;
    return -1;
}

/* -------------------------------------------------------------- families */
enum var { VAR_RAD, VAR_CYCLE };
enum kind {
    K_NONE,      /* dimensionless: no unit written                    */
    K_FREQ,      /* rad/m or cycle/m (the family's variable)          */
    K_AREAFREQ,  /* L² · variable, e.g. m² rad/m                      */
    K_PSD,       /* L² / variable, e.g. m²/(cycle/m) = m³             */
    K_LENGTH     /* L                                                 */
};
enum fam {
    F_ORE_VERTICAL, F_ORE_ALIGNMENT, F_ORE_CROSSLEVEL, F_ORE_GAUGE,
    F_FRA_VERTICAL, F_ISO8608, F_SNCF, F_TABLE
};
#define MAXC 5

typedef struct family {
    const char *name;
    int var;           /* the variable the family is published in       */
    int quantity;      /* the quantity it describes, -1 for any         */
    size_t nc;
    const char *cname[MAXC];
    int ckind[MAXC];
} family;

static const family families[] = {
    [F_ORE_VERTICAL] = {"ore-vertical", VAR_RAD, SKY_Q_VERTICAL, 3,
                        {"A_v", "Omega_c", "Omega_r"}, {K_AREAFREQ, K_FREQ, K_FREQ}},
    [F_ORE_ALIGNMENT] = {"ore-alignment", VAR_RAD, SKY_Q_ALIGNMENT, 3,
                         {"A_a", "Omega_c", "Omega_r"}, {K_AREAFREQ, K_FREQ, K_FREQ}},
    [F_ORE_CROSSLEVEL] = {"ore-crosslevel", VAR_RAD, SKY_Q_CROSSLEVEL, 5,
                          {"A_v", "b_r", "Omega_c", "Omega_r", "Omega_s"},
                          {K_AREAFREQ, K_LENGTH, K_FREQ, K_FREQ, K_FREQ}},
    [F_ORE_GAUGE] = {"ore-gauge", VAR_RAD, SKY_Q_GAUGE, 4,
                     {"A_g", "Omega_c", "Omega_r", "Omega_s"}, {K_AREAFREQ, K_FREQ, K_FREQ, K_FREQ}},
    [F_FRA_VERTICAL] = {"fra-vertical", VAR_RAD, SKY_Q_VERTICAL, 3,
                        {"k", "A_v", "Omega_c"}, {K_NONE, K_AREAFREQ, K_FREQ}},
    [F_ISO8608] = {"iso8608", VAR_CYCLE, -1, 3, {"G0", "n0", "w"}, {K_PSD, K_FREQ, K_NONE}},
    [F_SNCF] = {"sncf", VAR_CYCLE, -1, 2, {"A", "n0"}, {K_PSD, K_FREQ}},
    [F_TABLE] = {"table", -1, -1, 0, {0}, {0}},
};
#define NFAMILY (sizeof families / sizeof families[0])

static int family_parse(const char *s)
{
    for (size_t i = 0; i < NFAMILY; i++)
        if (strcmp(s, families[i].name) == 0) return (int)i;
    return -1;
}

struct sky_spectrum {
    char *name;
    char *source;
    sky_quantity quantity;
    int family;
    double c[MAXC];          /* constants as published, in the family's order */
    double factor;           /* G(n) = factor · S(x)                          */
    int var;                 /* x = 2πn (VAR_RAD) or n (VAR_CYCLE)             */
    double band_lo, band_hi; /* default band [cycles/m]                       */
    size_t m;                /* table rows (0 for analytic spectra)           */
    double *n, *G, *slope;   /* table in cycles/m, m²/(cycle/m); m−1 slopes   */
    int bins;                /* a table of bins (SKY_TABLE_BINS): G[k] on     */
    double edge0, dn;        /* [edge0 + k dn, edge0 + (k+1) dn); no slopes   */
};

/* ------------------------------------------------------------ evaluation */
static double analytic(const sky_spectrum *s, double n)
{
    const double *c = s->c;
    double x = (s->var == VAR_RAD) ? TWO_PI * n : n;
    double x2 = x * x, S;
    switch (s->family) {
    case F_ORE_VERTICAL:
    case F_ORE_ALIGNMENT:   /* A Ωc²/((Ω²+Ωr²)(Ω²+Ωc²)) */
        S = c[0] * c[1] * c[1] / ((x2 + c[2] * c[2]) * (x2 + c[1] * c[1]));
        break;
    case F_ORE_CROSSLEVEL:  /* (A/b²) Ωc² Ω²/((Ω²+Ωr²)(Ω²+Ωc²)(Ω²+Ωs²)) */
        /* Ω²/(Ω²+Ωs²) written as 1/(1+Ωs²/Ω²): the limit 0 at Ω = 0 and no ∞/∞ */
        S = (c[0] / (c[1] * c[1])) * c[2] * c[2]
            / ((x2 + c[3] * c[3]) * (x2 + c[2] * c[2]) * (1.0 + c[4] * c[4] / x2));
        break;
    case F_ORE_GAUGE:       /* A Ωc² Ω²/((Ω²+Ωr²)(Ω²+Ωc²)(Ω²+Ωs²)) */
        S = c[0] * c[1] * c[1]
            / ((x2 + c[2] * c[2]) * (x2 + c[1] * c[1]) * (1.0 + c[3] * c[3] / x2));
        break;
    case F_FRA_VERTICAL:    /* k A Ωc²/(Ω²(Ω²+Ωc²)): +∞ at Ω = 0 */
        S = c[0] * c[1] * c[2] * c[2] / (x2 * (x2 + c[2] * c[2]));
        break;
    case F_ISO8608:         /* G0 (n/n0)^−w: +∞ at n = 0 */
        S = c[0] * pow(x / c[1], -c[2]);
        break;
    case F_SNCF: {          /* A/(1+n/n0)³ */
        double t = 1.0 + x / c[1];
        S = c[0] / (t * t * t);
        break;
    }
    default:
        return NAN;
    }
    return s->factor * S;
}

int sky_spectrum_rational(const sky_spectrum *s, double *g, int *e, double *p, size_t *np,
                          sky_error *err)
{
    if (!s || !g || !e || !p || !np) return sky_fail(err, SKY_EINVAL, "sky_spectrum_rational: NULL argument");
    const double *c = s->c;
    switch (s->m ? -1 : s->family) {   /* the constants as analytic() reads them */
    case F_ORE_VERTICAL:
    case F_ORE_ALIGNMENT:
        *g = s->factor * c[0] * c[1] * c[1]; *e = 0; *np = 2; p[0] = c[2]; p[1] = c[1];
        return SKY_OK;
    case F_ORE_CROSSLEVEL:
        *g = s->factor * (c[0] / (c[1] * c[1])) * c[2] * c[2]; *e = 1; *np = 3;
        p[0] = c[3]; p[1] = c[2]; p[2] = c[4];
        return SKY_OK;
    case F_ORE_GAUGE:
        *g = s->factor * c[0] * c[1] * c[1]; *e = 1; *np = 3; p[0] = c[2]; p[1] = c[1]; p[2] = c[3];
        return SKY_OK;
    case F_FRA_VERTICAL:
        *g = s->factor * c[0] * c[1] * c[2] * c[2]; *e = 0; *np = 2; p[0] = 0.0; p[1] = c[2];
        return SKY_OK;
    default:
        return sky_fail(err, SKY_EINVAL, "spectrum %s is not rational in n^2 (only the ORE and FRA formulas are)",
                        s->name);
    }
}

/* A table of bins: piecewise constant, G[k] on [edge0 + k dn, edge0 + (k+1) dn),
 * the last bin closed at its upper edge. */
static double bins_eval(const sky_spectrum *s, double n)
{
    if (!(n >= s->edge0 && n <= s->edge0 + (double)s->m * s->dn)) return NAN;   /* the domain, as reported */
    double u = (n - s->edge0) / s->dn;
    size_t k = u > 0 ? (size_t)u : 0;
    return s->G[k < s->m ? k : s->m - 1];
}

static double table_eval(const sky_spectrum *s, double n)
{
    size_t m = s->m;
    if (s->bins) return bins_eval(s, n);
    if (!(n >= s->n[0] && n <= s->n[m - 1])) return NAN;
    if (n == s->n[m - 1]) return s->G[m - 1];
    size_t lo = 0, hi = m - 1;          /* n[lo] <= n < n[hi] */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->n[mid] <= n) lo = mid; else hi = mid;
    }
    if (n == s->n[lo]) return s->G[lo];
    double g = s->G[lo] * pow(n / s->n[lo], s->slope[lo]);
    if (isfinite(g) && g > 0) return g;
    /* n/n[lo] or the power beyond a double (a table spanning hundreds of
     * decades): the same interpolant in logarithms, within its two rows */
    g = exp(log(s->G[lo]) + s->slope[lo] * (log(n) - log(s->n[lo])));
    double a = s->G[lo], b = s->G[lo + 1], gmin = a < b ? a : b, gmax = a < b ? b : a;
    return g < gmin ? gmin : g > gmax ? gmax : g;
}

double sky_spectrum_eval(const sky_spectrum *s, double n)
{
    if (!s || !(n >= 0.0)) return NAN;   /* negative or NaN */
    return s->m ? table_eval(s, n) : analytic(s, n);
}

double sky_spectrum_eval_rad(const sky_spectrum *s, double Omega)
{
    if (!s || !(Omega >= 0.0)) return NAN;
    return sky_spectrum_eval(s, Omega / TWO_PI) / TWO_PI;
}

/* --------------------------------------------------------------- getters */
const char *sky_spectrum_name(const sky_spectrum *s) { return s ? s->name : NULL; }
const char *sky_spectrum_source(const sky_spectrum *s) { return s ? s->source : NULL; }
sky_quantity sky_spectrum_quantity(const sky_spectrum *s) { return s ? s->quantity : SKY_Q_VERTICAL; }

void sky_spectrum_band(const sky_spectrum *s, double *nmin, double *nmax)
{
    if (nmin) *nmin = s ? s->band_lo : NAN;
    if (nmax) *nmax = s ? s->band_hi : NAN;
}

void sky_spectrum_domain(const sky_spectrum *s, double *nmin, double *nmax)
{
    double lo = NAN, hi = NAN;
    if (s && s->bins) { lo = s->edge0; hi = s->edge0 + (double)s->m * s->dn; }
    else if (s && s->m) { lo = s->n[0]; hi = s->n[s->m - 1]; }
    else if (s) { lo = 0.0; hi = INFINITY; }
    if (nmin) *nmin = lo;
    if (nmax) *nmax = hi;
}

sky_table_rule sky_spectrum_rule(const sky_spectrum *s)
{
    if (!s || !s->m) return SKY_TABLE_AUTO;
    return s->bins ? SKY_TABLE_BINS : SKY_TABLE_LOGLOG;
}

size_t sky_spectrum_bins(const sky_spectrum *s, double *edge0, double *width)
{
    int b = s && s->bins;
    if (edge0) *edge0 = b ? s->edge0 : NAN;
    if (width) *width = b ? s->dn : NAN;
    return b ? s->m : 0;
}

size_t sky_spectrum_kinks(const sky_spectrum *s, double *out, size_t cap)
{
    if (!s || !s->m) return 0;
    size_t count = s->bins ? s->m + 1 : s->m;
    for (size_t k = 0; out && k < count && k < cap; k++)
        out[k] = s->bins ? s->edge0 + (double)k * s->dn : s->n[k];
    return count;
}

static const char *const rule_names[] = {"auto", "loglog", "bins"};

const char *sky_table_rule_name(sky_table_rule r)
{
    return (unsigned)r < 3 ? rule_names[r] : "unknown";
}

int sky_table_rule_parse(const char *str)
{
    for (int i = 0; str && i < 3; i++)
        if (strcmp(str, rule_names[i]) == 0) return i;
    return -1;
}

void sky_spectrum_destroy(sky_spectrum *s)
{
    if (!s) return;
    sky_free(s->name);
    sky_free(s->source);
    sky_free(s->n);
    sky_free(s->G);
    sky_free(s->slope);
    sky_free(s);
}

/* ------------------------------------------------------- parsing helpers */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
    size_t len = strlen(s);
    while (len && (s[len - 1] == ' ' || s[len - 1] == '\t' || s[len - 1] == '\r' || s[len - 1] == '\n'))
        s[--len] = '\0';
    return s;
}

/* One finite decimal number at *p (after blanks): no hex, inf or nan.  On
 * success *p points past it; a letter, digit or '.' right after it (as in
 * "0.75m" or "1.2.3") makes it not a number.  Returns SKY_CSV_NUMBER (0),
 * SKY_CSV_NOT_FINITE (nan, inf), SKY_CSV_OVERFLOW (1e400) or
 * SKY_CSV_NOT_NUMBER, as the CSV readers' sky_csv_number; an underflow is
 * strtod's zero or subnormal. */
static int number(const char **p, double *out)
{
    const char *s = *p;
    while (*s == ' ' || *s == '\t') s++;
    const char *t = s;
    if (*t == '+' || *t == '-') t++;
    if (strncasecmp(t, "nan", 3) == 0 || strncasecmp(t, "inf", 3) == 0) return SKY_CSV_NOT_FINITE;
    if (!(isdigit((unsigned char)*t) || (*t == '.' && isdigit((unsigned char)t[1])))) return SKY_CSV_NOT_NUMBER;
    if (t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) return SKY_CSV_NOT_NUMBER;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s) return SKY_CSV_NOT_NUMBER;
    if (isalnum((unsigned char)*end) || *end == '.' || *end == '_') return SKY_CSV_NOT_NUMBER;
    if (!isfinite(v)) return SKY_CSV_OVERFLOW;   /* digits only, so ERANGE */
    *out = v;
    *p = end;
    return SKY_CSV_NUMBER;
}

/* What is wrong with a value number() refused, for messages. */
static const char *number_problem(int code)
{
    return code == SKY_CSV_NOT_FINITE ? "is not finite" : code == SKY_CSV_OVERFLOW ? "overflows a double"
                                                                                   : "is not a number";
}

/* Canonical spelling of a unit: blanks, '*' and '·' dropped, '²'/'³' as ^2/^3,
 * "cycles" as "cycle".  Returns 0, or -1 if it does not fit in out. */
static int unit_canon(const char *u, char *out, size_t cap)
{
    size_t k = 0;
    for (const unsigned char *p = (const unsigned char *)u; *p;) {
        const char *rep = NULL;
        size_t adv = 1;
        if (*p == ' ' || *p == '\t' || *p == '*') rep = "";
        else if (p[0] == 0xC2 && p[1] == 0xB7) { rep = ""; adv = 2; }        /* · */
        else if (p[0] == 0xC2 && p[1] == 0xB2) { rep = "^2"; adv = 2; }      /* ² */
        else if (p[0] == 0xC2 && p[1] == 0xB3) { rep = "^3"; adv = 2; }      /* ³ */
        else if (strncmp((const char *)p, "cycles", 6) == 0) { rep = "cycle"; adv = 6; }
        if (rep) {
            size_t rl = strlen(rep);
            if (k + rl >= cap) return -1;
            memcpy(out + k, rep, rl);
            k += rl;
        } else {
            if (k + 1 >= cap) return -1;
            out[k++] = (char)*p;
        }
        p += adv;
    }
    out[k] = '\0';
    return 0;
}

/* Does the canonical unit u fit a constant of this kind?  expect receives
 * the preferred spelling for the error message. */
static int unit_ok(int kind, const char *L, int var, const char *u, char *expect, size_t cap)
{
    const char *V = (var == VAR_RAD) ? "rad/m" : "cycle/m";
    char c[4][64];
    size_t nc = 0;
    switch (kind) {
    case K_NONE:
        snprintf(expect, cap, "no unit (dimensionless)");
        return u[0] == '\0';
    case K_FREQ:
        snprintf(expect, cap, "%s", V);
        snprintf(c[nc++], sizeof c[0], "%s", V);
        if (var == VAR_CYCLE) snprintf(c[nc++], sizeof c[0], "1/m");
        break;
    case K_AREAFREQ:
        snprintf(expect, cap, "%s^2 %s", L, V);
        snprintf(c[nc++], sizeof c[0], "%s^2%s", L, V);
        break;
    case K_PSD:
        snprintf(expect, cap, "%s^2/(%s)", L, V);
        snprintf(c[nc++], sizeof c[0], "%s^2/(%s)", L, V);
        if (var == VAR_CYCLE) {
            snprintf(c[nc++], sizeof c[0], "%s^2/(1/m)", L);
            if (strcmp(L, "m") == 0) snprintf(c[nc++], sizeof c[0], "m^3");
        }
        break;
    case K_LENGTH:
        snprintf(expect, cap, "%s", L);
        snprintf(c[nc++], sizeof c[0], "%s", L);
        break;
    default:
        return 0;
    }
    for (size_t i = 0; i < nc; i++)
        if (strcmp(u, c[i]) == 0) return 1;
    return 0;
}

/* ------------------------------------------------------- the .spec parser */
typedef struct entry {
    char *key, *value;
    size_t line;
} entry;

typedef struct parser {
    const char *path;
    sky_error *err;
    entry *e;
    size_t ne, cap;
    double *n, *S;       /* table rows as written */
    size_t *row_line;    /* the line of each row */
    int arrays;          /* sky_spectrum_from_table: rows are array elements */
    size_t m, mcap;
    size_t table_line;   /* line of "table:", 0 if none */
    size_t lines;        /* lines read */
} parser;

/* "PATH:LINE: what" through the funnel. */
static int perr(parser *P, size_t line, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int perr(parser *P, size_t line, int code, const char *fmt, ...)
{
    char what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return sky_fail(P->err, code, "%s:%zu: %s", P->path, line, what);
}

static void parser_free(parser *P)
{
    for (size_t i = 0; i < P->ne; i++) { sky_free(P->e[i].key); sky_free(P->e[i].value); }
    sky_free(P->e);
    sky_free(P->n);
    sky_free(P->S);
    sky_free(P->row_line);
}

/* Append a table row (and its line), growing the arrays geometrically. */
static int push_row(parser *P, double x, double y, size_t line)
{
    if (P->m == P->mcap) {
        size_t nc = P->mcap ? 2 * P->mcap : 64;
        double *na = sky_malloc(nc * sizeof *na), *nb = sky_malloc(nc * sizeof *nb);
        size_t *nl = sky_malloc(nc * sizeof *nl);
        if (!na || !nb || !nl) { sky_free(na); sky_free(nb); sky_free(nl); return -1; }
        if (P->m) {
            memcpy(na, P->n, P->m * sizeof *na);
            memcpy(nb, P->S, P->m * sizeof *nb);
            memcpy(nl, P->row_line, P->m * sizeof *nl);
        }
        sky_free(P->n);
        sky_free(P->S);
        sky_free(P->row_line);
        P->n = na;
        P->S = nb;
        P->row_line = nl;
        P->mcap = nc;
    }
    P->n[P->m] = x;
    P->S[P->m] = y;
    P->row_line[P->m] = line;
    P->m++;
    return 0;
}

/* The log-log slope between (n0, G0) and (n1, G1), all > 0 and finite. */
static double log_slope(double n0, double G0, double n1, double G1)
{
    double q = log(G1 / G0) / log(n1 / n0);
    if (!isfinite(q))   /* a ratio beyond a double: the logarithms apart */
        q = (log(G1) - log(G0)) / (log(n1) - log(n0));
    return q;
}

/* Check what the conversion n = x/ndiv [cycles/m], G = gscale·y
 * [m²/(cycle/m)] can break in a row that passed check_row as written (after
 * the row xp, yp when has_prev): n or G beyond a double, two x that give the
 * same n, a log-log slope that is not finite.  0 or the error, naming line. */
static int check_converted(parser *P, size_t line, int has_prev, double xp, double yp, double x, double y,
                           double ndiv, double gscale)
{
    double n = x / ndiv, G = y * gscale;
    if (!(n > 0)) return perr(P, line, SKY_EPARSE, "n %g is too small: %g cycle/m after conversion", x, n);
    if (!(isfinite(G) && G > 0))
        return perr(P, line, SKY_EPARSE,
                    "PSD %g is beyond the range of a double after conversion to m^2/(cycle/m) (%g)", y, G);
    if (!has_prev) return SKY_OK;
    double np = xp / ndiv, Gp = yp * gscale;
    if (!(n > np))
        return perr(P, line, SKY_EPARSE,
                    "n %.17g gives the same %.17g cycle/m as the previous row after conversion", x, n);
    if (!isfinite(log_slope(np, Gp, n, G)))
        return perr(P, line, SKY_EPARSE,
                    "log-log slope from the previous row is not finite (n %.17g to %.17g cycle/m, PSD %g to %g)",
                    np, n, Gp, G);
    return SKY_OK;
}

/* Move the m >= 2 table rows into s, converted, with the log-log slopes
 * between them (check_converted on every row first). */
static int table_convert(parser *P, sky_spectrum *s, double ndiv, double gscale)
{
    for (size_t i = 0; i < P->m; i++) {
        int rc = check_converted(P, P->row_line[i], i > 0, i ? P->n[i - 1] : 0, i ? P->S[i - 1] : 0, P->n[i],
                                 P->S[i], ndiv, gscale);
        if (rc) return rc;
    }
    for (size_t i = 0; i < P->m; i++) {
        P->n[i] /= ndiv;
        P->S[i] *= gscale;
    }
    s->m = P->m;
    s->n = P->n;
    s->G = P->S;
    P->n = P->S = NULL;
    s->slope = sky_malloc((s->m - 1) * sizeof *s->slope);
    if (!s->slope) return perr(P, P->row_line[s->m - 1], SKY_ENOMEM, "out of memory");
    for (size_t i = 0; i + 1 < s->m; i++) s->slope[i] = log_slope(s->n[i], s->G[i], s->n[i + 1], s->G[i + 1]);
    return SKY_OK;
}

/* Check a row (n, PSD) against the previous one; 0 or an error. */
static int check_row(parser *P, size_t line, const double *n, size_t m, double x, double y,
                     const char *nname)
{
    if (!(x > 0.0)) return perr(P, line, SKY_EPARSE, "%s must be > 0 (got %g)", nname, x);
    if (!(y > 0.0))
        return perr(P, line, SKY_EPARSE, "PSD must be > 0 for log-log interpolation (got %g)", y);
    if (m && !(x > n[m - 1]))
        return perr(P, line, SKY_EPARSE, "%s not strictly increasing (%.15g after %.15g)", nname, x,
                    n[m - 1]);
    return SKY_OK;
}

static int table_row(parser *P, char *s)
{
    const char *p = s;
    double x, y;
    int bad = number(&p, &x);
    if (bad) return perr(P, P->lines, SKY_EPARSE, "table row '%.80s': n %s", s, number_problem(bad));
    while (*p == ' ' || *p == '\t') p++;
    if (*p == ',') p++;
    if ((bad = number(&p, &y)))
        return perr(P, P->lines, SKY_EPARSE, "table row '%.80s': the PSD %s", s, number_problem(bad));
    while (*p == ' ' || *p == '\t') p++;
    if (*p) return perr(P, P->lines, SKY_EPARSE, "table row must be two numbers (n PSD): '%.80s'", s);
    int rc = check_row(P, P->lines, P->n, P->m, x, y, "n");
    if (rc) return rc;
    if (push_row(P, x, y, P->lines))
        return perr(P, P->lines, SKY_ENOMEM, "out of memory");
    return SKY_OK;
}

static int key_line(parser *P, char *s)
{
    char *eq = strchr(s, '=');
    if (!eq) return perr(P, P->lines, SKY_EPARSE, "expected 'key = value' or 'table:', got '%.80s'", s);
    *eq = '\0';
    char *key = trim(s), *value = trim(eq + 1);
    if (!*key) return perr(P, P->lines, SKY_EPARSE, "missing key before '='");
    for (const char *k = key; *k; k++)
        if (!(isalnum((unsigned char)*k) || *k == '_'))
            return perr(P, P->lines, SKY_EPARSE, "bad key '%.60s' (letters, digits and '_')", key);
    if (!*value) return perr(P, P->lines, SKY_EPARSE, "key '%s' has no value", key);
    if (strcmp(key, "note") != 0)
        for (size_t i = 0; i < P->ne; i++)
            if (strcmp(P->e[i].key, key) == 0)
                return perr(P, P->lines, SKY_EPARSE, "duplicate key '%s' (first at line %zu)", key,
                            P->e[i].line);
    if (P->ne == P->cap) {
        size_t nc = P->cap ? 2 * P->cap : 16;
        entry *ne = sky_malloc(nc * sizeof *ne);
        if (!ne) return perr(P, P->lines, SKY_ENOMEM, "out of memory");
        if (P->ne) memcpy(ne, P->e, P->ne * sizeof *ne);
        sky_free(P->e);
        P->e = ne;
        P->cap = nc;
    }
    entry *e = &P->e[P->ne];
    e->key = sky_strdup(key);
    e->value = sky_strdup(value);
    e->line = P->lines;
    if (!e->key || !e->value) {
        sky_free(e->key);
        sky_free(e->value);
        return perr(P, P->lines, SKY_ENOMEM, "out of memory");
    }
    P->ne++;
    return SKY_OK;
}

/* Read the whole file into entries and table rows. */
static int read_spec(parser *P, sky_csv_reader *r)
{
    int rc = SKY_OK;
    long len;
    while ((len = sky_csv_next(r)) >= 0) {   /* the CSV readers' lines: any length, CRLF, BOM */
        P->lines = r->lineno;
        char *hash = strchr(r->line, '#');
        if (hash) *hash = '\0';
        char *s = trim(r->line);
        if (!*s) continue;
        if (P->table_line) rc = table_row(P, s);
        else if (strcmp(s, "table:") == 0) P->table_line = P->lines;
        else rc = key_line(P, s);
        if (rc) return rc;
    }
    return len == -2 ? sky_csv_read_error(r, P->err) : SKY_OK;
}

static const entry *find_key(const parser *P, const char *key)
{
    for (size_t i = 0; i < P->ne; i++)
        if (strcmp(P->e[i].key, key) == 0) return &P->e[i];
    return NULL;
}

static const char *const general_keys[] = {"name", "quantity", "formula", "variable", "sided",
                                           "unit", "band", "source", "note"};

static int is_general(const char *key)
{
    for (size_t i = 0; i < sizeof general_keys / sizeof general_keys[0]; i++)
        if (strcmp(key, general_keys[i]) == 0) return 1;
    return 0;
}

static int need(parser *P, const char *key, const entry **out)
{
    *out = find_key(P, key);
    if (!*out)
        return perr(P, P->lines, SKY_EPARSE, "end of file: missing key '%s' (required)", key);
    return SKY_OK;
}

/* band = LO:HI wavelengths in m (optionally followed by "m"). */
static int parse_band(parser *P, const entry *e, double *nlo, double *nhi)
{
    const char *p = e->value;
    double lo, hi;
    if (number(&p, &lo)) goto bad;
    while (*p == ' ' || *p == '\t') p++;
    if (*p != ':') goto bad;
    p++;
    if (number(&p, &hi)) goto bad;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == 'm') p++;
    while (*p == ' ' || *p == '\t') p++;
    if (*p) goto bad;
    if (!(lo > 0.0 && hi > 0.0))
        return perr(P, e->line, SKY_EPARSE, "band wavelengths must be > 0 m (got %g:%g)", lo, hi);
    if (!(lo < hi))
        return perr(P, e->line, SKY_EPARSE,
                    "inverted band %g:%g (write the shorter wavelength first, in m)", lo, hi);
    *nlo = 1.0 / hi;
    *nhi = 1.0 / lo;
    return SKY_OK;
bad:
    return perr(P, e->line, SKY_EPARSE, "band must be LO:HI wavelengths in m, got '%.60s'", e->value);
}

/* A constant: NUMBER [* NUMBER ...] [UNIT]. */
static int parse_constant(parser *P, const entry *e, int kind, const char *L, int var, double *out)
{
    const char *p = e->value;
    double v, f;
    int bad = number(&p, &v);
    if (bad) return perr(P, e->line, SKY_EPARSE, "%s: '%.60s' %s", e->key, e->value, number_problem(bad));
    if (*p == ',' && isdigit((unsigned char)p[1]))
        return perr(P, e->line, SKY_EPARSE, "%s: '%.60s': a decimal comma? numbers take a point", e->key, e->value);
    for (;;) {
        while (*p == ' ' || *p == '\t') p++;
        if (*p != '*') break;
        p++;
        if ((bad = number(&p, &f)))
            return perr(P, e->line, SKY_EPARSE, "%s: '%.60s' %s", e->key, e->value,
                        bad == SKY_CSV_NOT_NUMBER ? "is not a number or product of numbers" : number_problem(bad));
        v *= f;
    }
    if (!isfinite(v) || !(v > 0.0))
        return perr(P, e->line, SKY_EPARSE, "%s must be > 0 (got %g)", e->key, v);
    char canon[64], expect[64];
    if (unit_canon(p, canon, sizeof canon) || !unit_ok(kind, L, var, canon, expect, sizeof expect)) {
        while (*p == ' ' || *p == '\t') p++;
        if (!*p) return perr(P, e->line, SKY_EPARSE, "%s: no unit; expected %s", e->key, expect);
        return perr(P, e->line, SKY_EPARSE, "%s: unit '%.40s' does not fit; expected %s", e->key, p,
                    expect);
    }
    *out = v;
    return SKY_OK;
}

/* Convert the parsed entries (and table) into a spectrum. */
static int build(parser *P, sky_spectrum *s)
{
    const entry *ename, *equant, *eform, *evar, *eside, *eunit, *esrc;
    int rc;
    if (P->lines == 0) return perr(P, 1, SKY_EPARSE, "empty file");   /* no line 0 to name */
    if ((rc = need(P, "formula", &eform))) return rc;
    int fam = family_parse(eform->value);
    if (fam < 0)
        return perr(P, eform->line, SKY_EPARSE,
                    "unknown formula '%.40s' (ore-vertical ore-alignment ore-crosslevel ore-gauge "
                    "fra-vertical iso8608 sncf table)", eform->value);
    const family *F = &families[fam];
    /* every key known? (in line order, so the first offender is named) */
    for (size_t i = 0; i < P->ne; i++) {
        const char *k = P->e[i].key;
        if (is_general(k)) continue;
        int known = 0;
        for (size_t j = 0; j < F->nc; j++)
            if (strcmp(k, F->cname[j]) == 0) known = 1;
        if (!known)
            return perr(P, P->e[i].line, SKY_EPARSE, "unknown key '%s' for formula %s", k, F->name);
    }
    if ((rc = need(P, "name", &ename)) || (rc = need(P, "quantity", &equant)) ||
        (rc = need(P, "variable", &evar)) || (rc = need(P, "sided", &eside)) ||
        (rc = need(P, "unit", &eunit)) || (rc = need(P, "source", &esrc)))
        return rc;
    for (const char *c = ename->value; *c; c++)
        if (!(isalnum((unsigned char)*c) || *c == '-' || *c == '_' || *c == '.'))
            return perr(P, ename->line, SKY_EPARSE,
                        "name '%.60s' may hold only letters, digits, '-', '_' and '.'", ename->value);
    int q = sky_quantity_parse(equant->value);
    if (q < 0)
        return perr(P, equant->line, SKY_EPARSE,
                    "unknown quantity '%.40s' (vertical alignment crosslevel gauge)", equant->value);
    if (F->quantity >= 0 && q != F->quantity)
        return perr(P, equant->line, SKY_EPARSE, "formula %s describes quantity %s, not %s", F->name,
                    quantity_names[F->quantity], equant->value);
    int var;
    if (strcmp(evar->value, "rad/m") == 0) var = VAR_RAD;
    else if (strcmp(evar->value, "cycle/m") == 0 || strcmp(evar->value, "cycles/m") == 0) var = VAR_CYCLE;
    else
        return perr(P, evar->line, SKY_EPARSE, "variable must be rad/m or cycle/m, got '%.40s'",
                    evar->value);
    if (F->var >= 0 && var != F->var)
        return perr(P, evar->line, SKY_EPARSE, "formula %s is published per %s, not per %s", F->name,
                    F->var == VAR_RAD ? "rad/m" : "cycle/m", evar->value);
    double sides;
    if (strcmp(eside->value, "one") == 0) sides = 1.0;
    else if (strcmp(eside->value, "two") == 0) sides = 2.0;
    else return perr(P, eside->line, SKY_EPARSE, "sided must be one or two, got '%.40s'", eside->value);
    double L;
    const char *Lname = eunit->value;
    if (strcmp(Lname, "m") == 0) L = 1.0;
    else if (strcmp(Lname, "cm") == 0) L = 1e-2;
    else if (strcmp(Lname, "mm") == 0) L = 1e-3;
    else return perr(P, eunit->line, SKY_EPARSE, "unit must be m, cm or mm, got '%.40s'", Lname);

    s->family = fam;
    s->quantity = (sky_quantity)q;
    s->var = var;
    s->factor = (var == VAR_RAD ? TWO_PI : 1.0) * L * L * sides;
    for (size_t j = 0; j < F->nc; j++) {
        const entry *ec = find_key(P, F->cname[j]);
        if (!ec)
            return perr(P, eform->line, SKY_EPARSE, "formula %s needs constant %s (missing)", F->name,
                        F->cname[j]);
        if ((rc = parse_constant(P, ec, F->ckind[j], Lname, var, &s->c[j]))) return rc;
    }
    if (fam == F_ORE_CROSSLEVEL) s->factor *= 4.0 * s->c[1] * s->c[1];   /* angle → Δz = 2 b_r angle */

    if (fam == F_TABLE) {
        if (!P->table_line)
            return perr(P, eform->line, SKY_EPARSE, "formula = table but no 'table:' section");
        if (P->m < 2)
            return perr(P, P->lines, SKY_EPARSE, "table needs at least 2 rows (has %zu)", P->m);
        double ndiv = (var == VAR_RAD) ? TWO_PI : 1.0;   /* n = Ω/2π */
        if ((rc = table_convert(P, s, ndiv, s->factor))) return rc;
    } else if (P->table_line) {
        return perr(P, P->table_line, SKY_EPARSE, "'table:' is only allowed with formula = table");
    }

    const entry *eband = find_key(P, "band");
    if (eband) {
        if ((rc = parse_band(P, eband, &s->band_lo, &s->band_hi))) return rc;
        if (s->m) {
            /* 4 ulp of slack for the 1/λ and 1/2π roundings, then clamp */
            double lo = s->n[0], hi = s->n[s->m - 1], slack = 4 * 2.220446049250313e-16;
            if (s->band_lo < lo * (1 - slack) || s->band_hi > hi * (1 + slack))
                return perr(P, eband->line, SKY_EPARSE,
                            "band %s (n %.6g to %.6g cycle/m) reaches beyond the table (n %.6g to "
                            "%.6g cycle/m)", eband->value, s->band_lo, s->band_hi, lo, hi);
            if (s->band_lo < lo) s->band_lo = lo;
            if (s->band_hi > hi) s->band_hi = hi;
        }
    } else if (s->m) {
        s->band_lo = s->n[0];
        s->band_hi = s->n[s->m - 1];
    } else {
        return perr(P, P->lines, SKY_EPARSE, "end of file: missing key 'band' (required)");
    }
    if (!s->m) {
        /* constants at the ends of a double's range can overflow or cancel in
         * the formula (inf/inf, 0/0): refuse what is not a number in the band
         * or at its n = 0 limit */
        double lo = s->band_lo, hi = s->band_hi;
        const double at[] = {lo, hi, sqrt(lo) * sqrt(hi), lo + 0.5 * (hi - lo), 0.0};
        for (size_t i = 0; i < sizeof at / sizeof at[0]; i++) {
            double g = analytic(s, at[i]);
            if (isnan(g) || (i < 4 && !isfinite(g)))
                return perr(P, eform->line, SKY_EPARSE,
                            "formula %s with these constants gives G = %s at n = %g cycle/m (a constant is "
                            "too large or too small)", F->name, isnan(g) ? "NaN" : "inf", at[i]);
        }
    }
    s->name = sky_strdup(ename->value);
    s->source = sky_strdup(esrc->value);
    if (!s->name || !s->source) return perr(P, P->lines, SKY_ENOMEM, "out of memory");
    return SKY_OK;
}

int sky_spectrum_load(const char *path, sky_spectrum **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "NULL output pointer");
    *out = NULL;
    if (!path) return sky_fail(err, SKY_EINVAL, "NULL spectrum file name");
    sky_csv_reader r;
    if (sky_csv_open(&r, path)) {
        int e = errno;
        sky_csv_close(&r);
        return sky_fail(err, SKY_EIO, "cannot open spectrum file '%s': %s", path, strerror(e));
    }
    parser P = {0};
    P.path = path;
    P.err = err;
    int rc = read_spec(&P, &r);
    sky_csv_close(&r);
    sky_spectrum *s = NULL;
    if (!rc) {
        s = sky_calloc(1, sizeof *s);
        if (!s) rc = sky_fail(err, SKY_ENOMEM, "out of memory loading '%s'", path);
    }
    if (!rc) rc = build(&P, s);
    parser_free(&P);
    if (rc) { sky_spectrum_destroy(s); return rc; }
    *out = s;
    return SKY_OK;
}

/* ------------------------------------------------- tables: log-log or bins */
/* Rows off a uniform step by more than this fraction of it are not bins
 * (print rounding of n in a CSV is far below it). */
#define BIN_RTOL 1e-6
/* The fewest rows the automatic rule takes for an estimate's bins. */
#define AUTO_MIN_BINS 8

/* Is row k (k >= 2) on the uniform step of the rows before it: within
 * BIN_RTOL of the step n[1] − n[0] of n[0] + k (n[1] − n[0]), plus 1e-11 k of
 * the step for that step's own print rounding carried k times?  (A rule of
 * the first two rows, so that a row is judged by what precedes it.) */
static int on_step(const double *n, size_t k, double x)
{
    double d = n[1] - n[0];
    return fabs(x - (n[0] + (double)k * d)) <= d * (BIN_RTOL + 1e-11 * (double)k);
}

/* Is n[0..m) uniform?  The mean step (n[m−1] − n[0])/(m − 1) into *dn. */
static int uniform_rows(const double *n, size_t m, double *dn)
{
    *dn = (n[m - 1] - n[0]) / (double)(m - 1);
    for (size_t k = 2; k < m; k++)
        if (!on_step(n, k, n[k])) return 0;
    return 1;
}

/* A row of a CSV or array table as read, before the next is: n > 0,
 * increasing, the PSD >= 0 (zeros are legal bins; the automatic rule, which
 * decides on the whole table, refuses them at the end if it picks log-log)
 * or, for an explicit log-log rule, > 0 at once; and what the conversion
 * n = x/ndiv, G = gscale·y can break.  So with a fixed rule the first bad
 * row is reported whatever follows it. */
static int table_row_check(parser *P, size_t line, double x, double y, sky_table_rule rule, double ndiv,
                           double gscale)
{
    if (rule == SKY_TABLE_LOGLOG) {
        int rc = check_row(P, line, P->n, P->m, x, y, "n");
        if (!rc)
            rc = check_converted(P, line, P->m > 0, P->m ? P->n[P->m - 1] : 0, P->m ? P->S[P->m - 1] : 0, x, y,
                                 ndiv, gscale);
        return rc;
    }
    if (!(x > 0.0)) return perr(P, line, SKY_EPARSE, "n must be > 0 (got %g)", x);
    if (!(y >= 0.0)) return perr(P, line, SKY_EPARSE, "PSD must be >= 0 (got %g)", y);
    if (P->m && !(x > P->n[P->m - 1]))
        return perr(P, line, SKY_EPARSE, "n not strictly increasing (%.15g after %.15g)", x, P->n[P->m - 1]);
    double n = x / ndiv, G = y * gscale;
    if (!(n > 0)) return perr(P, line, SKY_EPARSE, "n %g is too small: %g cycle/m after conversion", x, n);
    if (!isfinite(G))
        return perr(P, line, SKY_EPARSE,
                    "PSD %g is beyond the range of a double after conversion to m^2/(cycle/m) (%g)", y, G);
    if (P->m && !(n > P->n[P->m - 1] / ndiv))
        return perr(P, line, SKY_EPARSE,
                    "n %.17g gives the same %.17g cycle/m as the previous row after conversion", x, n);
    if (rule == SKY_TABLE_BINS && P->m == 1 && !(P->n[0] - 0.5 * (x - P->n[0]) > 0))
        return perr(P, line, SKY_EPARSE,
                    "the first bin, centred at n = %.15g with the step %.15g to this row, reaches below n = 0",
                    P->n[0], x - P->n[0]);
    if (rule == SKY_TABLE_BINS && P->m >= 2 && !on_step(P->n, P->m, x))
        return perr(P, line, SKY_EPARSE,
                    "n %.15g is off the uniform step %.15g of the bins (expected %.15g): bins need uniformly "
                    "spaced n; use the loglog rule for a table",
                    x, P->n[1] - P->n[0], P->n[0] + (double)P->m * (P->n[1] - P->n[0]));
    return SKY_OK;
}

/* The automatic rule: bins when the table is an estimate's bins — at least
 * AUTO_MIN_BINS rows, uniform, starting at a whole multiple of the step (a
 * Welch or FFT estimate, its DC bin dropped) — else log-log. */
static sky_table_rule auto_rule(const double *n, size_t m)
{
    double dn, r;
    if (m < AUTO_MIN_BINS || !uniform_rows(n, m, &dn)) return SKY_TABLE_LOGLOG;
    r = n[0] / dn;
    return r >= 1 - BIN_RTOL && fabs(r - nearbyint(r)) <= BIN_RTOL * fmax(1.0, r) ? SKY_TABLE_BINS
                                                                                    : SKY_TABLE_LOGLOG;
}

/* The rows read into P (m >= 2, checked by table_row_check) into the table of
 * s under the rule, converted by n = x/ndiv [cycles/m], G = gscale·y. */
static int table_finish(parser *P, sky_spectrum *s, sky_table_rule rule, sky_quantity quantity, double ndiv,
                        double gscale)
{
    s->family = F_TABLE;
    s->quantity = quantity;
    s->factor = gscale;
    /* The smallest PSD a table may peak at: below it the products G·|H|²·Δn of
     * the RMS integrals, and a profile's squared samples before them, come
     * near or into the subnormal doubles (< 2.2e-308), which hold fewer
     * digits, and rms and map could differ (docs/reliability.md, K14).  A
     * table peaking at 1e-200 keeps every term that matters normal with 100
     * decades to spare; the RMS scales with the square root of the PSD, so
     * scaled data lose nothing. */
    double peak = 0.0;
    size_t at = 0;
    for (size_t i = 0; i < P->m; i++)
        if (P->S[i] * gscale > peak) {
            peak = P->S[i] * gscale;
            at = i;
        }
#define TINY_PSD "the PSD peaks at %g m²/(cycle/m)%s, below %g where double precision underflows; " \
                 "scale the data (the RMS scales with the square root of the PSD)"
    if (peak > 0.0 && peak < SKY_TABLE_PSD_MIN) {
        if (P->arrays)   /* rows of arrays are bins, not lines: say where in n */
            return sky_fail(P->err, SKY_ERANGE, "%s: " TINY_PSD, P->path, peak, " at its largest", SKY_TABLE_PSD_MIN);
        return perr(P, P->row_line[at], SKY_ERANGE, TINY_PSD, peak, " here", SKY_TABLE_PSD_MIN);
    }
#undef TINY_PSD
    if (rule == SKY_TABLE_AUTO) rule = auto_rule(P->n, P->m);
    if (rule == SKY_TABLE_LOGLOG) {
        for (size_t i = 0; i < P->m; i++)
            if (!(P->S[i] > 0))
                return perr(P, P->row_line[i], SKY_EPARSE, "PSD must be > 0 for log-log interpolation (got %g)",
                            P->S[i]);
        int rc = table_convert(P, s, ndiv, gscale);
        if (rc) return rc;
        s->band_lo = s->n[0];
        s->band_hi = s->n[s->m - 1];
        return SKY_OK;
    }
    for (size_t i = 0; i < P->m; i++) {   /* checked row by row as read */
        P->n[i] /= ndiv;
        P->S[i] *= gscale;
    }
    double dn;
    uniform_rows(P->n, P->m, &dn);   /* checked row by row as read */
    s->bins = 1;
    s->dn = dn;
    s->edge0 = P->n[0] - 0.5 * dn;
    s->m = P->m;
    s->n = P->n;
    s->G = P->S;
    P->n = P->S = NULL;
    s->band_lo = s->edge0;
    s->band_hi = s->edge0 + (double)s->m * dn;
    return SKY_OK;
}

int sky_spectrum_from_table(const char *name, const double *n, const double *G, size_t count,
                            sky_quantity quantity, sky_table_rule rule, sky_spectrum **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "NULL output pointer");
    *out = NULL;
    if (!n || !G) return sky_fail(err, SKY_EINVAL, "NULL table arrays");
    if ((unsigned)quantity >= NQUANTITY) return sky_fail(err, SKY_EINVAL, "unknown quantity %d", (int)quantity);
    if ((unsigned)rule > SKY_TABLE_BINS) return sky_fail(err, SKY_EINVAL, "unknown table rule %d", (int)rule);
    if (!name || !*name) name = "table";
    parser P = {0};
    P.path = name;   /* messages "NAME:ROW: …", rows counted from 1 */
    P.err = err;
    P.arrays = 1;
    sky_spectrum *s = sky_calloc(1, sizeof *s);
    int rc = s ? SKY_OK : sky_fail(err, SKY_ENOMEM, "out of memory for table '%s'", name);
    size_t k0 = count && n[0] == 0.0;   /* the DC bin of an estimate */
    for (size_t k = k0; !rc && k < count; k++) {
        if (!isfinite(n[k]) || !isfinite(G[k]))
            rc = perr(&P, k + 1, SKY_EPARSE, "%s is not finite", isfinite(n[k]) ? "the PSD" : "n");
        else if (!(rc = table_row_check(&P, k + 1, n[k], G[k], rule, 1.0, 1.0)) && push_row(&P, n[k], G[k], k + 1))
            rc = sky_fail(err, SKY_ENOMEM, "out of memory for table '%s'", name);
    }
    if (!rc && P.m < 2) rc = sky_fail(err, SKY_EINVAL, "%s: a table needs at least 2 rows above n = 0 (has %zu)", name, P.m);
    if (!rc) rc = table_finish(&P, s, rule, quantity, 1.0, 1.0);
    if (!rc) {
        size_t sl = strlen(name) + 32;
        s->name = sky_strdup(name);
        s->source = sky_malloc(sl);
        if (!s->name || !s->source) rc = sky_fail(err, SKY_ENOMEM, "out of memory for table '%s'", name);
        else snprintf(s->source, sl, "table %s (%s)", name, s->bins ? "bins" : "log-log");
    }
    parser_free(&P);
    if (rc) { sky_spectrum_destroy(s); return rc; }
    *out = s;
    return SKY_OK;
}

/* ------------------------------------------------------------------- CSV */
/* Does the column name carry the unit token tok ("mm", "cm"): tok not
 * inside a word (psd_mm2, G [mm^2/(cycle/m)], but not "summer")? */
static int unit_token(const char *name, const char *tok)
{
    size_t tl = strlen(tok);
    for (const char *at = strstr(name, tok); at; at = strstr(at + 1, tok)) {
        int before = at > name && isalpha((unsigned char)at[-1]);
        int after = isalpha((unsigned char)at[tl]);
        if (!before && !after) return 1;
    }
    return 0;
}

/* A whole CSV field as one number. */
static int field_number(const char *f, double *v)
{
    const char *p = f;
    int bad = number(&p, v);
    if (bad) return bad;
    while (*p == ' ' || *p == '\t') p++;
    return *p ? SKY_CSV_NOT_NUMBER : SKY_CSV_NUMBER;
}

int sky_spectrum_load_csv(const char *path, size_t column, sky_quantity quantity,
                          sky_spectrum **out, sky_error *err)
{
    return sky_spectrum_load_table(path, column, quantity, SKY_TABLE_AUTO, out, err);
}

int sky_spectrum_load_table(const char *path, size_t column, sky_quantity quantity, sky_table_rule rule,
                            sky_spectrum **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "NULL output pointer");
    if ((unsigned)rule > SKY_TABLE_BINS) return sky_fail(err, SKY_EINVAL, "unknown table rule %d", (int)rule);
    *out = NULL;
    if (!path) return sky_fail(err, SKY_EINVAL, "NULL CSV file name");
    if ((unsigned)quantity >= NQUANTITY)
        return sky_fail(err, SKY_EINVAL, "unknown quantity %d", (int)quantity);
    sky_csv_reader r;
    if (sky_csv_open(&r, path)) return sky_fail(err, SKY_EIO, "cannot open CSV file '%s': %s", path, strerror(errno));
    parser P = {0};
    P.path = path;
    P.err = err;
    sky_spectrum *s = sky_calloc(1, sizeof *s);
    char **field = NULL, *colname = NULL;
    size_t fcap = 0, col = column ? column : 1, npsd = 0;
    double ndiv = 1.0, gscale = 1.0;
    int rc = s ? SKY_OK : sky_fail(err, SKY_ENOMEM, "out of memory loading '%s'", path);
    int have_header = 0;
    long len = 0;
    while (!rc && (len = sky_csv_next(&r)) >= 0) {
        char *line = trim(r.line);   /* also CR and LF, as in .spec files */
        if (sky_csv_skipped(line)) continue;
        /* fields: count first so the array fits */
        size_t need_f = sky_csv_count_fields(line);
        if (need_f > fcap) {
            sky_free(field);
            fcap = need_f;
            field = sky_malloc(fcap * sizeof *field);
            if (!field) { rc = perr(&P, r.lineno, SKY_ENOMEM, "out of memory"); break; }
        }
        size_t nf = sky_csv_split(line, field, fcap);
        for (size_t i = 0; i < nf; i++) field[i] = trim(field[i]);   /* CR, LF too */
        if (!have_header) {
            have_header = 1;
            if (strcmp(field[0], "n_cpm") == 0) ndiv = 1.0;
            else if (strcmp(field[0], "n_radpm") == 0) ndiv = TWO_PI;
            else {
                rc = perr(&P, r.lineno, SKY_EPARSE,
                          "header must start with n_cpm (cycles/m) or n_radpm (rad/m), got '%.40s'",
                          field[0]);
                break;
            }
            npsd = nf - 1;
            if (npsd == 0) { rc = perr(&P, r.lineno, SKY_EPARSE, "header names no PSD column"); break; }
            if (col > npsd) {
                rc = perr(&P, r.lineno, SKY_EINVAL, "column %zu requested but the header has %zu PSD "
                          "column%s", col, npsd, npsd == 1 ? "" : "s");
                break;
            }
            if (!*field[col]) { rc = perr(&P, r.lineno, SKY_EPARSE, "PSD column %zu has no name", col); break; }
            colname = sky_strdup(field[col]);
            if (!colname) { rc = perr(&P, r.lineno, SKY_ENOMEM, "out of memory"); break; }
            /* per cycle/m or per rad/m: G = 2π S for rad/m; mm² → m², cm² → m² */
            gscale = ndiv * (unit_token(colname, "mm") ? 1e-6 : unit_token(colname, "cm") ? 1e-4 : 1.0);
            continue;
        }
        if (nf <= col) {
            rc = perr(&P, r.lineno, SKY_EPARSE, "row has %zu field%s, column %zu needs %zu", nf,
                      nf == 1 ? "" : "s", col, col + 1);
            break;
        }
        double x, y;
        int bad;
        if ((bad = field_number(field[0], &x))) {
            rc = perr(&P, r.lineno, SKY_EPARSE, "n: '%.40s' %s", field[0], number_problem(bad));
            break;
        }
        if ((bad = field_number(field[col], &y))) {
            rc = perr(&P, r.lineno, SKY_EPARSE, "column %s: '%.40s' %s", colname, field[col], number_problem(bad));
            break;
        }
        if (P.m == 0 && x == 0.0) continue; /* the DC bin of a Welch estimate (skytrain psd) */
        if ((rc = table_row_check(&P, r.lineno, x, y, rule, ndiv, gscale))) break;
        if (push_row(&P, x, y, r.lineno)) rc = perr(&P, r.lineno, SKY_ENOMEM, "out of memory");
    }
    if (!rc && len == -2) rc = sky_csv_read_error(&r, P.err);
    sky_csv_close(&r);
    sky_free(field);
    if (!rc && !have_header)   /* an empty file has no line 0: name line 1, as csv.c does */
        rc = perr(&P, r.lineno ? r.lineno : 1, SKY_EPARSE, "%s",
                  r.lineno ? "no header row (only blank or comment lines)" : "empty file");
    if (!rc && P.m < 2) rc = perr(&P, r.lineno, SKY_EPARSE, "table needs at least 2 rows (has %zu)", P.m);
    if (!rc) rc = table_finish(&P, s, rule, quantity, ndiv, gscale);
    if (!rc) {
        /* name: the file's base name without extension (":COLUMN" when several) */
        const char *base = strrchr(path, '/');
        base = base ? base + 1 : path;
        size_t bl = strlen(base);
        const char *dot = strrchr(base, '.');
        if (dot && dot != base) bl = (size_t)(dot - base);
        size_t nl = bl + 1 + strlen(colname) + 1;
        s->name = sky_malloc(nl);
        size_t sl = strlen(path) + strlen(colname) + 64;
        s->source = sky_malloc(sl);
        if (!s->name || !s->source) rc = sky_fail(err, SKY_ENOMEM, "out of memory loading '%s'", path);
        else {
            if (npsd > 1) snprintf(s->name, nl, "%.*s:%s", (int)bl, base, colname);
            else snprintf(s->name, nl, "%.*s", (int)bl, base);
            snprintf(s->source, sl, "CSV table %s, column %s", path, colname);
        }
    }
    sky_free(colname);
    parser_free(&P);
    if (rc) { sky_spectrum_destroy(s); return rc; }
    *out = s;
    return SKY_OK;
}

/* ----------------------------------------------------------- find / list */
#ifndef SKYTRAIN_DATADIR
#define SKYTRAIN_DATADIR "/usr/local/share/skytrain"
#endif

const char *sky_spectrum_datadir(void) { return SKYTRAIN_DATADIR "/spectra"; }

/* dir into path's text at *used (NUL-terminated) and its list, once. */
static void add_dir(sky_spectrum_path *path, size_t *used, const char *fmt, const char *a, const char *b)
{
    if (path->count == SKY_SPECTRUM_PATH_MAX) return;
    char *at = path->text + *used;
    size_t room = sizeof path->text - *used;
    int n = snprintf(at, room, fmt, a, b);
    if (n < 0 || (size_t)n >= room) return;   /* does not fit: left out rather than cut */
    for (size_t i = 0; i < path->count; i++)
        if (strcmp(path->dir[i], at) == 0) return;
    path->dir[path->count++] = at;
    *used += (size_t)n + 1;
}

void sky_spectrum_search_path(sky_spectrum_path *path)
{
    size_t used = 0;
    path->count = 0;
    const char *env = getenv("SKYTRAIN_SPECTRA");
    if (env && *env) add_dir(path, &used, "%s%s", env, "");
    add_dir(path, &used, "%s%s", "./spectra", "");
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0) {
        exe[len] = '\0';
        /* DIR, then its parent: /x/build/bin/skytrain -> /x/build/bin, /x/build */
        char *s1 = strrchr(exe, '/');
        if (s1) *s1 = '\0';
        char *s2 = s1 ? strrchr(exe, '/') : NULL;
        if (s2) {
            *s2 = '\0';
            char *s3 = strrchr(exe, '/');
            if (s3) {   /* the grandparent: the source tree of build/bin */
                *s3 = '\0';
                add_dir(path, &used, "%s%s", *exe ? exe : "", "/spectra");
                *s3 = '/';
            }
            add_dir(path, &used, "%s%s", exe, "/share/skytrain/spectra");
        }
    }
    add_dir(path, &used, "%s%s", sky_spectrum_datadir(), "");
}

int sky_spectrum_find(const char *name, const char *const *dirs, size_t ndirs,
                      sky_spectrum **out, sky_error *err)
{
    if (!out) return sky_fail(err, SKY_EINVAL, "NULL output pointer");
    *out = NULL;
    if (!name || !*name || strchr(name, '/'))
        return sky_fail(err, SKY_EINVAL, "spectrum name '%s' must be non-empty without '/' (load a "
                        "path with sky_spectrum_load)", name ? name : "(null)");
    if (ndirs && !dirs) return sky_fail(err, SKY_EINVAL, "NULL directory list");
    for (size_t i = 0; i < ndirs; i++) {
        if (!dirs[i]) return sky_fail(err, SKY_EINVAL, "NULL directory %zu in the list", i);
        size_t len = strlen(dirs[i]) + strlen(name) + 7;
        char *path = sky_malloc(len);
        if (!path) return sky_fail(err, SKY_ENOMEM, "out of memory");
        snprintf(path, len, "%s/%s.spec", dirs[i], name);
        struct stat st;
        int rc = SKY_EIO;
        int found = stat(path, &st) == 0 && S_ISREG(st.st_mode);
        if (found) rc = sky_spectrum_load(path, out, err);
        sky_free(path);
        if (found) return rc;
    }
    /* not found: name every directory searched */
    char list[480];
    size_t k = 0;
    list[0] = '\0';
    for (size_t i = 0; i < ndirs && k < sizeof list; i++) {
        int w = snprintf(list + k, sizeof list - k, "%s%s", i ? ", " : "", dirs[i]);
        if (w < 0) break;
        k += (size_t)w;
    }
    return sky_fail(err, SKY_EIO, "spectrum '%s' not found (looked for %s.spec in: %s)", name, name,
                    ndirs ? list : "no directories");
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int sky_spectrum_list(const char *dir, char ***names, size_t *count, sky_error *err)
{
    if (!names || !count || !dir) return sky_fail(err, SKY_EINVAL, "NULL argument");
    *names = NULL;
    *count = 0;
    DIR *d = opendir(dir);
    if (!d) return sky_fail(err, SKY_EIO, "cannot open spectra directory '%s': %s", dir, strerror(errno));
    char **v = NULL;
    size_t n = 0, cap = 0;
    struct dirent *de;
    int rc = SKY_OK;
    while ((de = readdir(d))) {
        const char *fn = de->d_name;
        size_t len = strlen(fn);
        if (fn[0] == '.' || len <= 5 || strcmp(fn + len - 5, ".spec") != 0) continue;
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 32;
            char **nv = sky_malloc(nc * sizeof *nv);
            if (!nv) { rc = SKY_ENOMEM; break; }
            if (n) memcpy(nv, v, n * sizeof *nv);
            sky_free(v);
            v = nv;
            cap = nc;
        }
        char *s = sky_malloc(len - 4);
        if (!s) { rc = SKY_ENOMEM; break; }
        memcpy(s, fn, len - 5);
        s[len - 5] = '\0';
        v[n++] = s;
    }
    closedir(d);
    if (rc) {
        for (size_t i = 0; i < n; i++) sky_free(v[i]);
        sky_free(v);
        return sky_fail(err, SKY_ENOMEM, "out of memory listing '%s'", dir);
    }
    if (n) qsort(v, n, sizeof *v, cmp_str);
    *names = v;
    *count = n;
    return SKY_OK;
}

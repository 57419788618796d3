#include <math.h>
#include <string.h>
#include "internal.h"

sky_params sky_params_default(void)
{
    sky_params p = {
        .mass = 5000.0, .inertia = 10000.0, .lc = 2.0, .a = 0.2, .b = 0.6,
        .speed = 50.0 / 3.6, .wavelength = 2.0, .amplitude = 0.001,
        .damping = 0.2, .gravity = 9.81,
    };
    return p;
}

/* Name, unit, and the physical lower bound: strict (> lo) or not (>= lo). */
static const struct {
    const char *name, *alias, *unit, *what;
    double lo;
    int strict;
} table[SKY_PARAM_COUNT] = {
    {"mass",       "m",   "kg",     "cabin mass m",                      0.0, 1},
    {"inertia",    "J_C", "kg m^2", "cabin inertia J_C",                 0.0, 0},
    {"lc",         "l_c", "m",      "joint-to-CG distance l_c",          0.0, 1},
    {"a",          "a",   "m",      "half support-wheel distance a",     0.0, 1},
    {"b",          "b",   "m",      "roll-centre-to-joint distance b",   0.0, 0},
    {"speed",      "v",   "m/s",    "speed v",                           0.0, 0},
    {"wavelength", "l",   "m",      "wavelength l",                      0.0, 1},
    {"amplitude",  "A",   "m",      "amplitude A",                       0.0, 0},
    {"damping",    "D",   "-",      "damping ratio D",                   0.0, 0},
    {"gravity",    "g",   "m/s^2",  "gravity g",                         0.0, 1},
};

const char *sky_param_name(int i) { return (i >= 0 && i < SKY_PARAM_COUNT) ? table[i].name : NULL; }
const char *sky_param_unit(int i) { return (i >= 0 && i < SKY_PARAM_COUNT) ? table[i].unit : NULL; }

int sky_param_index(const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < SKY_PARAM_COUNT; i++)
        if (strcmp(name, table[i].name) == 0 || strcmp(name, table[i].alias) == 0) return i;
    return -1;
}

double *sky_param_field(sky_params *p, int i)
{
    double *f[SKY_PARAM_COUNT] = {&p->mass, &p->inertia, &p->lc, &p->a, &p->b, &p->speed,
                                  &p->wavelength, &p->amplitude, &p->damping, &p->gravity};
    return (i >= 0 && i < SKY_PARAM_COUNT) ? f[i] : NULL;
}

int sky_params_validate(const sky_params *p, sky_error *err)
{
    if (!p) return sky_fail(err, SKY_EINVAL, "no parameter set");
    sky_params tmp = *p;
    for (int i = 0; i < SKY_PARAM_COUNT; i++) {
        double v = *sky_param_field(&tmp, i);
        if (!isfinite(v))
            return sky_fail(err, SKY_EPARAM, "%s (%s) must be finite (got %g)", table[i].name,
                            table[i].what, v);
        if (table[i].strict ? !(v > table[i].lo) : !(v >= table[i].lo))
            return sky_fail(err, SKY_EPARAM, "%s (%s) must be %s 0%s%s (got %g)", table[i].name,
                            table[i].what, table[i].strict ? ">" : ">=",
                            strcmp(table[i].unit, "-") ? " " : "", strcmp(table[i].unit, "-") ? table[i].unit : "", v);
    }
    return SKY_OK;
}

int sky_derive(const sky_params *p, sky_derived *d, sky_error *err)
{
    int rc = sky_params_validate(p, err);
    if (rc) return rc;
    const double pi = 3.14159265358979323846;
    d->JB = p->inertia + p->mass * p->lc * p->lc;
    d->ratio = p->inertia / d->JB;
    d->kappa = p->mass * p->lc / d->JB;
    d->omega0 = sqrt(d->kappa * p->gravity);
    d->f0 = d->omega0 / (2.0 * pi);
    d->f_exc = p->speed / p->wavelength;
    d->Omega = 2.0 * pi * d->f_exc;
    d->eta = d->Omega / d->omega0;
    d->beta0 = p->amplitude / p->a;
    d->y0 = d->beta0 * p->b;
    d->joint_acc = d->Omega * d->Omega * d->y0;
    d->lc = p->lc;
    d->b = p->b;
    d->damping = p->damping;
    if (isfinite(d->omega0) && !(d->omega0 > 0)) {
        /* name the step that left a double's range: J_B's overflow, or the
         * factor of m g l_c/J_B farthest from 1 in the direction that shrinks it */
        const char *why = "J_B = J_C + m l_c^2 overflows: l_c or m is too large";
        if (isfinite(d->JB)) {
            const double score[4] = {-log10(p->lc), -log10(p->mass), log10(p->inertia), -log10(p->gravity)};
            static const char *const name[4] = {"l_c is too small", "m is too small", "J_C is too large",
                                                "g is too small"};
            int w = 0;
            for (int i = 1; i < 4; i++) if (score[i] > score[w]) w = i;
            why = name[w];
        }
        return sky_fail(err, SKY_EDOMAIN,
                        "the natural frequency omega0 = sqrt(m g l_c/J_B) underflows to 0 for these parameters "
                        "(l_c = %g m, m = %g kg, J_C = %g kg m^2, g = %g m/s^2): %s",
                        p->lc, p->mass, p->inertia, p->gravity, why);
    }
    if (isfinite(d->omega0) && !isfinite(2.0 * p->damping * d->omega0))
        return sky_fail(err, SKY_EDOMAIN,
                        "damping D = %g makes the damper rate 2 D omega0 overflow a double (omega0 = %g 1/s): at "
                        "such damping the cabin is locked to the bogie; use D <= %g",
                        p->damping, d->omega0, 1e300 / d->omega0);
    if (!isfinite(d->omega0) || !isfinite(d->eta) || !isfinite(d->joint_acc) || d->omega0 <= 0)
        return sky_fail(err, SKY_EDOMAIN,
                        "derived quantities overflow for these parameters (omega0 = %g 1/s, eta = %g)",
                        d->omega0, d->eta);
    return SKY_OK;
}

const char *sky_version(void) { return SKYTRAIN_VERSION_STRING; }

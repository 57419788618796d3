/* skytrain program — the core analysis commands. */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"


/* ------------------------------------------------------------------ params */

static const char params_help[] =
    "Usage: skytrain params [--json] [model options]\n"
    "\n"
    "The quantities derived from the model parameters (Meisinger 2006, sections 2-6)\n"
    "and the lateral CG acceleration amplitude under the paper's harmonic track\n"
    "irregularity: undamped (eq. 6), its high-frequency limit (eq. 7), and the\n"
    "steady state of the damped model at the excitation frequency.\n"
    "\n"
    "  --json             one JSON object with keys J_B ratio omega0 f0 Omega f_exc eta\n"
    "                     y0 joint_acc acc_undamped acc_eq7 acc_damped (SI units)\n"
    "  --model FILE       the parameters of a model file instead (docs/models.md;\n"
    "                     skytrain params --model FILE --help)\n"
    "\n"
    "Example:  skytrain params --b 0.1 --lc 2.5\n\n";

int cmd_params(int argc, char **argv)
{
    if (cli_model_wanted(argc, argv)) return cli_model_params(argc, argv);
    cli c;
    struct option opts[64];
    const struct option own[] = {{"json", no_argument, NULL, OPT_JSON}, {0, 0, 0, 0}};
    cli_init(&c, "params", params_help, own, opts);
    CLI_LOOP(&c, argc, argv, opts, case OPT_JSON: c.json = 1; break;)
    int rc = cli_finish(&c, argc, argv);
    if (rc) return rc;
    sky_derived d;
    sky_error e;
    if (sky_derive(&c.p, &d, &e)) return cli_lib_error(&c, &e);
    const struct { const char *key, *unit, *what; double v; } rows[] = {
        {"J_B", "kg m^2", "cabin inertia about the joint B, J_C + m l_c^2", d.JB},
        {"ratio", "-", "inertia ratio J_C/J_B", d.ratio},
        {"omega0", "1/s", "natural circular frequency, sqrt(m g l_c/J_B)", d.omega0},
        {"f0", "Hz", "natural frequency", d.f0},
        {"Omega", "1/s", "circular excitation frequency, 2 pi v/l", d.Omega},
        {"f_exc", "Hz", "excitation frequency, v/l", d.f_exc},
        {"eta", "-", "frequency ratio Omega/omega0", d.eta},
        {"y0", "m", "joint displacement amplitude, A b/a", d.y0},
        {"joint_acc", "m/s^2", "joint acceleration amplitude, Omega^2 A b/a", d.joint_acc},
        {"acc_undamped", "m/s^2", "CG acceleration, undamped, eq. (6)", sky_acc_undamped(&d)},
        {"acc_eq7", "m/s^2", "CG acceleration, eq. (7) limit", sky_eq7(d.ratio) * d.joint_acc},
        {"acc_damped", "m/s^2", "CG acceleration, damped steady state at Omega", sky_acc_damped(&d)},
    };
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) return rc;
    FILE *o = sky_atomic_stream(f);
    size_t n = sizeof rows / sizeof rows[0];
    /* Only the two amplitudes can be infinite (sky_derive refuses an infinite
     * derived quantity): at an undamped resonance, D = 0 and eta = 1 exactly.
     * Text: "inf" and the reason; JSON: null, and the key listed with the
     * reason in "infinite" (present only then), so that it stays valid JSON. */
    static const char why_inf[] = "undamped resonance";
    if (c.json) {
        fputc('{', o);
        for (size_t i = 0; i < n; i++) {
            fprintf(o, "%s\"%s\": ", i ? ", " : "", rows[i].key);
            cli_json_num(o, rows[i].v);
        }
        int ninf = 0;
        for (size_t i = 0; i < n; i++)
            if (isinf(rows[i].v))
                fprintf(o, "%s\"%s\": \"%s\"", ninf++ ? ", " : ", \"infinite\": {", rows[i].key, why_inf);
        if (ninf) fputc('}', o);
        fputs("}\n", o);
    } else {
        for (size_t i = 0; i < n; i++) {
            if (isinf(rows[i].v))
                fprintf(o, "%-13s %14s %-7s %s: infinite (%s)\n", rows[i].key, rows[i].v > 0 ? "inf" : "-inf",
                        rows[i].unit, rows[i].what, why_inf);
            else
                fprintf(o, "%-13s %14.6g %-7s %s\n", rows[i].key, rows[i].v, rows[i].unit, rows[i].what);
        }
    }
    return cli_commit_output(&c, f);
}

/* --------------------------------------------------------------- resonance */

static const char resonance_help[] =
    "Usage: skytrain resonance [--ratios LIST] [--eta-min X] [--eta-max X]\n"
    "                          [--points N] [--log] [--plot FILE] [-o FILE]\n"
    "\n"
    "The undamped resonance diagram, eq. (6): the CG acceleration relative to the joint\n"
    "acceleration, (1 - r eta^2)/(1 - eta^2), for inertia ratios r = J_C/J_B.\n"
    "CSV: eta, then one column ratio_R per ratio, in the order given (signed values;\n"
    "'inf' where eta = 1 exactly).  With model options (or --config) the vehicle they\n"
    "describe adds its own ratio J_C/J_B = J_C/(J_C + m l_c^2) as a last column\n"
    "vehicle_ratio_R, and --plot marks its curve and its operating point, eta at --speed.\n"
    "\n"
    "  --ratios LIST      comma-separated J_C/J_B values in [0, 1]; fractions allowed\n"
    "                     [0,0.1,0.242,1/3,0.5,0.75,1]\n"
    "  --eta-min X        first frequency ratio                  [0]\n"
    "  --eta-max X        last frequency ratio                   [30]\n"
    "  --points N         number of points, both ends included   [1000]\n"
    "  --log              space the points logarithmically (eta-min > 0)\n"
    "  --plot FILE        the paper's Fig. 4 (|eq. 6|, logarithmic axis): .png .svg .pdf\n"
    "\n"
    "Example:  skytrain resonance --ratios 0,1/3,1 --eta-max 5 --points 501\n\n";

enum { OPT_RATIOS = OPT_FIRST_OWN, OPT_ETAMIN, OPT_ETAMAX, OPT_POINTS, OPT_LOG };

int cmd_resonance(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"ratios", required_argument, NULL, OPT_RATIOS}, {"eta-min", required_argument, NULL, OPT_ETAMIN},
        {"eta-max", required_argument, NULL, OPT_ETAMAX}, {"points", required_argument, NULL, OPT_POINTS},
        {"log", no_argument, NULL, OPT_LOG}, {"plot", required_argument, NULL, OPT_PLOT}, {0, 0, 0, 0}};
    cli_init(&c, "resonance", resonance_help, own, opts);
    const char *ratios_arg = "0,0.1,0.242,1/3,0.5,0.75,1";
    double etamin = 0.0, etamax = 30.0;
    size_t npts = 1000;
    int logsp = 0, rc = 0;
    CLI_LOOP(&c, argc, argv, opts,
             case OPT_RATIOS: ratios_arg = optarg; break;
             case OPT_ETAMIN: if ((rc = cli_double(&c, "--eta-min", optarg, &etamin))) return rc; break;
             case OPT_ETAMAX: if ((rc = cli_double(&c, "--eta-max", optarg, &etamax))) return rc; break;
             case OPT_POINTS: if ((rc = cli_count(&c, "--points", optarg, 100000000, &npts))) return rc; break;
             case OPT_LOG: logsp = 1; break;
             case OPT_PLOT: c.plot = optarg; break;)
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    double ratios[65];
    size_t nr;
    sky_error e;
    if (sky_parse_list(ratios_arg, ratios, 64, &nr, &e))
        return cli_error(&c, EXIT_USAGE, "--ratios: %s", e.msg);
    for (size_t i = 0; i < nr; i++)
        if (!(ratios[i] >= 0 && ratios[i] <= 1))
            return cli_error(&c, EXIT_USAGE, "--ratios: J_C/J_B must lie in [0, 1] (item %zu is %g)",
                             i + 1, ratios[i]);
    if (!(etamin >= 0)) return cli_error(&c, EXIT_USAGE, "--eta-min must be >= 0 (got %g)", etamin);
    if (!(etamax <= 1e6)) return cli_error(&c, EXIT_USAGE, "--eta-max must be <= 1e6 (got %g)", etamax);
    if (!(etamax > etamin))
        return cli_error(&c, EXIT_USAGE, "--eta-max (%g) must be greater than --eta-min (%g)", etamax, etamin);
    if (logsp && !(etamin > 0)) return cli_error(&c, EXIT_USAGE, "--log needs --eta-min > 0");
    if (npts < 2) return cli_error(&c, EXIT_USAGE, "--points must be >= 2");
    /* a vehicle described on the command line or in --config: its own ratio too */
    int vehicle = c.config != NULL;
    for (int i = 0; i < SKY_PARAM_COUNT; i++) vehicle |= c.param_arg[i] != NULL;
    fig_vehicle veh = {0, 0, 0};
    if (vehicle) {
        sky_derived d;
        if (sky_derive(&c.p, &d, &e)) return cli_lib_error(&c, &e);
        veh = (fig_vehicle){d.ratio, d.eta, c.p.speed * 3.6};
        ratios[nr++] = d.ratio;      /* (room: sky_parse_list took at most 64 of 65) */
    }
    double *eta = malloc(npts * sizeof *eta), *val = malloc(npts * nr * sizeof *val);
    if (!eta || !val) { free(eta); free(val); return cli_error(&c, EXIT_RUNTIME, "out of memory"); }
    (logsp ? sky_logspace : sky_linspace)(etamin, etamax, npts, eta);
    /* a point within 64 ε of η = 1 is the resonance itself (log spacing lands there
     * only to rounding): report it as infinite, not as a huge finite value */
    for (size_t k = 0; k < npts; k++)
        if (fabs(eta[k] - 1.0) <= 64 * DBL_EPSILON) eta[k] = 1.0;
    for (size_t j = 0; j < nr; j++)
        for (size_t k = 0; k < npts; k++) val[j * npts + k] = sky_eq6(ratios[j], eta[k]);
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    fputs("eta", o);
    for (size_t j = 0; j < nr; j++) fprintf(o, ",%sratio_%.10g", vehicle && j == nr - 1 ? "vehicle_" : "", ratios[j]);
    fputc('\n', o);
    for (size_t k = 0; k < npts; k++) {
        cli_csv_num(o, eta[k]);
        for (size_t j = 0; j < nr; j++) { fputc(',', o); cli_csv_num(o, val[j * npts + k]); }
        fputc('\n', o);
    }
    if ((rc = cli_commit_output(&c, f))) goto out;
    if (c.plot) rc = fig_resonance_vehicle(&c, c.plot, ratios, nr - (vehicle ? 1 : 0), eta, npts, logsp,
                                           vehicle ? &veh : NULL);
out:
    free(eta);
    free(val);
    return rc;
}

/* ---------------------------------------------------------------- freqresp */

static const char freqresp_help[] =
    "Usage: skytrain freqresp [--fmin F] [--fmax F] [--points N] [--log]\n"
    "                         [--input y|beta] [--output acc|phi|yc] [--plot FILE]\n"
    "\n"
    "The damped transfer function of the cabin, H(j omega), from the joint\n"
    "displacement y [m] or the bogie roll beta [rad] to the CG acceleration [m/s^2],\n"
    "the cabin angle phi [rad] or the CG displacement y_c [m] (docs/model.md).\n"
    "CSV: f_hz, omega (rad/s), eta (-), re, im, mag (units of output per input),\n"
    "phase_deg (principal value, -180..180).  At an exact undamped resonance (D = 0,\n"
    "omega = omega0) re and mag are 'inf', im 0 and phase_deg the limit D -> 0+ there\n"
    "(-90 for phi and yc, +90 for acc).\n"
    "\n"
    "  --fmin F           first frequency, Hz                    [0.01]\n"
    "  --fmax F           last frequency, Hz                     [20]\n"
    "  --points N         number of points, both ends included   [1000]\n"
    "  --log              space the points logarithmically\n"
    "  --input y|beta     excitation                             [y]\n"
    "  --output acc|phi|yc  response (the output file is -o FILE)  [acc]\n"
    "  --plot FILE        Bode diagram (magnitude and phase): .png .svg .pdf\n"
    "  --model FILE       a model file's --input NAME to --output NAME instead\n"
    "                     (docs/models.md; skytrain freqresp --model FILE --help)\n"
    "\n"
    "Example:  skytrain freqresp --log --fmin 0.01 --fmax 100 --damping 0.05\n\n";

enum { OPT_FMIN = OPT_FIRST_OWN + 10, OPT_FMAX, OPT_INPUT, OPT_OUTPUT };

int cmd_freqresp(int argc, char **argv)
{
    if (cli_model_wanted(argc, argv)) return cli_model_freqresp(argc, argv);
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"fmin", required_argument, NULL, OPT_FMIN}, {"fmax", required_argument, NULL, OPT_FMAX},
        {"points", required_argument, NULL, OPT_POINTS}, {"log", no_argument, NULL, OPT_LOG},
        {"input", required_argument, NULL, OPT_INPUT},
        {"plot", required_argument, NULL, OPT_PLOT}, {0, 0, 0, 0}};
    cli_init(&c, "freqresp", freqresp_help, own, opts);
    /* Here --output names the response (as the issue and the paper's terms have it);
     * the output file is -o FILE only. */
    for (int i = 0; opts[i].name; i++)
        if (strcmp(opts[i].name, "output") == 0) opts[i].val = OPT_OUTPUT;
    double fmin = 0.01, fmax = 20.0;
    size_t npts = 1000;
    int logsp = 0, rc = 0, in = SKY_IN_Y, out = SKY_OUT_ACC;
    CLI_LOOP(&c, argc, argv, opts,
             case OPT_FMIN: if ((rc = cli_double(&c, "--fmin", optarg, &fmin))) return rc; break;
             case OPT_FMAX: if ((rc = cli_double(&c, "--fmax", optarg, &fmax))) return rc; break;
             case OPT_POINTS: if ((rc = cli_count(&c, "--points", optarg, 100000000, &npts))) return rc; break;
             case OPT_LOG: logsp = 1; break;
             case OPT_INPUT:
                 if ((in = sky_input_parse(optarg)) < 0)
                     return cli_error(&c, EXIT_USAGE, "--input must be y or beta (got '%s')", optarg);
                 break;
             case OPT_OUTPUT:
                 if ((out = sky_output_parse(optarg)) < 0)
                     return cli_error(&c, EXIT_USAGE, "--output must be acc, phi or yc (got '%s')", optarg);
                 break;
             case OPT_PLOT: c.plot = optarg; break;)
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (!(fmin >= 0)) return cli_error(&c, EXIT_USAGE, "--fmin must be >= 0 Hz (got %g)", fmin);
    if (!(fmax > fmin)) return cli_error(&c, EXIT_USAGE, "--fmax (%g Hz) must exceed --fmin (%g Hz)", fmax, fmin);
    if (!(fmax <= 1e6)) return cli_error(&c, EXIT_USAGE, "--fmax must be <= 1e6 Hz (got %g)", fmax);
    if (logsp && !(fmin > 0)) return cli_error(&c, EXIT_USAGE, "--log needs --fmin > 0");
    if (npts < 2) return cli_error(&c, EXIT_USAGE, "--points must be >= 2");
    sky_derived d;
    sky_response r;
    sky_error e;
    if (sky_derive(&c.p, &d, &e) || sky_response_init(&r, &d, in, out, &e)) return cli_lib_error(&c, &e);
    double *fz = malloc(npts * sizeof *fz), *w = malloc(npts * sizeof *w);
    double *mag = malloc(npts * sizeof *mag), *ph = malloc(npts * sizeof *ph);
    double complex *H = malloc(npts * sizeof *H);
    if (!fz || !w || !mag || !ph || !H) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
    (logsp ? sky_logspace : sky_linspace)(fmin, fmax, npts, fz);
    for (size_t k = 0; k < npts; k++) w[k] = 2.0 * PI * fz[k];
    sky_response_eval_n(&r, w, npts, H, NULL);
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    fprintf(o, "f_hz,omega,eta,re,im,mag,phase_deg\n");
    for (size_t k = 0; k < npts; k++) {
        /* + 0.0 turns a negative zero into +0: no "-0" in the CSV, and a zero
         * response (at omega = 0) gets phase 0, not atan2(-0, -0) = -180 */
        double re = creal(H[k]) + 0.0, im = cimag(H[k]) + 0.0;
        mag[k] = cabs(H[k]);
        if (isfinite(mag[k])) {
            ph[k] = atan2(im, re) * 180.0 / PI;
        } else {
            /* an exact undamped resonance (D = 0, omega = omega0): the library
             * returns +inf; the phase there is the limit D -> 0+ at omega =
             * omega0, the midpoint of the 180 degree jump: -90 for phi and
             * y_c, +90 for the acceleration (the numerator is real and of the
             * sign of n0 + n2 omega0^2, times -omega^2 for acc) */
            double nr = r.n0 + r.n2 * w[k] * w[k], g = r.acc ? -w[k] * w[k] : 1.0;
            ph[k] = g * nr > 0 ? -90.0 : 90.0;
        }
        double row[7] = {fz[k], w[k], w[k] / d.omega0, re, im, mag[k], ph[k]};
        for (int i = 0; i < 7; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
        fputc('\n', o);
    }
    if ((rc = cli_commit_output(&c, f))) goto out;
    if (c.plot) {
        char ylab[96], title[128];
        static const char *outname[] = {"|a_CG/", "|φ/", "|y_c/"};
        static const char *outunit[][2] = {{"(m/s²)/m", "(m/s²)/rad"}, {"rad/m", "rad/rad"}, {"m/m", "m/rad"}};
        snprintf(ylab, sizeof ylab, "%s%s| [%s]", outname[out], in == SKY_IN_Y ? "y" : "β",
                 outunit[out][in]);
        snprintf(title, sizeof title, "Frequency response %s → %s\nD = %g, f₀ = %.3g Hz, f_exc = %.3g Hz",
                 in == SKY_IN_Y ? "y" : "β", out == SKY_OUT_ACC ? "a_CG" : out == SKY_OUT_PHI ? "φ" : "y_c",
                 c.p.damping, d.f0, d.f_exc);
        /* the phase unwrapped: no jump where the principal value passes ±180° */
        fig_unwrap_deg(ph, npts);
        sky_plot_series sm = {fz, mag, npts, NULL}, sp = {fz, ph, npts, NULL};
        sky_plot_panel pan[2] = {
            {"frequency f [Hz]", ylab, title, logsp, 1, NAN, NAN, NAN, NAN, &sm, 1, 0, 0},
            {"frequency f [Hz]", "phase [deg]", NULL, logsp, 0, NAN, NAN, NAN, NAN, &sp, 1, 0,
             fig_phase_tick(ph, npts)},
        };
        rc = cli_plot(&c, c.plot, pan, 2);
    }
out:
    free(fz); free(w); free(mag); free(ph); free(H);
    return rc;
}

/* ------------------------------------------------------------------- modes */

static const char modes_help[] =
    "Usage: skytrain modes [--json] [model options]\n"
    "\n"
    "Eigen-analysis of the state matrices: the 4x4 matrix of eq. (10) (cabin\n"
    "pendulum plus the harmonic track excitation, whose eigenvalues are +-j Omega)\n"
    "and the 2x2 cabin-only matrix (eigenvalues -D omega0 +- j omega0 sqrt(1-D^2);\n"
    "for D > 1 the real pair -D omega0 -+ omega0 sqrt(D^2-1)).  Both matrices are\n"
    "block triangular, so each 2x2 block is solved in closed form (the stable\n"
    "quadratic formula: right at any D, e.g. the slow root -9.04e-9 1/s at D = 1e8);\n"
    "a general matrix would go to LAPACK dgeev with a residual check (docs/model.md).\n"
    "For every eigenvalue: re, im [1/s], omega_n = |lambda| [1/s], f_n [Hz],\n"
    "zeta = -re/|lambda| [-].\n"
    "\n"
    "  --json             {\"modes\": [...], \"cabin_modes\": [...]}, objects with keys\n"
    "                     re im omega_n f_n zeta (zeta null for lambda = 0)\n"
    "  --model FILE       the state matrix of a model file instead, with mode shapes\n"
    "                     (docs/models.md; skytrain modes --model FILE --help)\n"
    "\n"
    "Example:  skytrain modes --damping 0.05 --json\n\n";

static void print_modes(FILE *o, const char *title, const sky_mode *m, size_t n, int json)
{
    if (json) {
        fprintf(o, "\"%s\": [", title);
        for (size_t k = 0; k < n; k++) {
            fprintf(o, "%s{\"re\": ", k ? ", " : "");
            cli_json_num(o, creal(m[k].lambda));
            fputs(", \"im\": ", o); cli_json_num(o, cimag(m[k].lambda));
            fputs(", \"omega_n\": ", o); cli_json_num(o, m[k].omega_n);
            fputs(", \"f_n\": ", o); cli_json_num(o, m[k].f_n);
            fputs(", \"zeta\": ", o); cli_json_num(o, m[k].zeta);
            fputc('}', o);
        }
        fputc(']', o);
        return;
    }
    fprintf(o, "%s\n  %14s %14s %14s %12s %10s\n", title, "re [1/s]", "im [1/s]", "omega_n [1/s]",
            "f_n [Hz]", "zeta [-]");
    for (size_t k = 0; k < n; k++) {
        char z[32];
        if (isnan(m[k].zeta)) snprintf(z, sizeof z, "-");
        else snprintf(z, sizeof z, "%.6g", m[k].zeta);
        fprintf(o, "  %14.8g %14.8g %14.8g %12.6g %10s\n", creal(m[k].lambda), cimag(m[k].lambda),
                m[k].omega_n, m[k].f_n, z);
    }
}

int cmd_modes(int argc, char **argv)
{
    if (cli_model_wanted(argc, argv)) return cli_model_modes(argc, argv);
    cli c;
    struct option opts[64];
    const struct option own[] = {{"json", no_argument, NULL, OPT_JSON}, {0, 0, 0, 0}};
    cli_init(&c, "modes", modes_help, own, opts);
    CLI_LOOP(&c, argc, argv, opts, case OPT_JSON: c.json = 1; break;)
    int rc = cli_finish(&c, argc, argv);
    if (rc) return rc;
    double A[16], C[4], Ac[4], Bc[6], Cc[6], Dc[9];
    sky_mode m[4], mc[2];
    sky_error e;
    if (sky_ss_eq10(&c.p, A, C, NULL, &e) || sky_eig(4, A, 4, m, NULL, &e) ||
        sky_ss_cabin(&c.p, Ac, Bc, Cc, Dc, &e) || sky_eig(2, Ac, 2, mc, NULL, &e))
        return cli_lib_error(&c, &e);
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) return rc;
    FILE *o = sky_atomic_stream(f);
    if (c.json) fputc('{', o);
    print_modes(o, c.json ? "modes" : "eq. (10) state matrix, x = [phi, phi', y, y']", m, 4, c.json);
    fputs(c.json ? ", " : "\n", o);
    print_modes(o, c.json ? "cabin_modes" : "cabin-only state matrix, x = [phi, phi']", mc, 2, c.json);
    fputs(c.json ? "}\n" : "", o);
    return cli_commit_output(&c, f);
}

/* ---------------------------------------------------------------- simulate */

static const char simulate_help[] =
    "Usage: skytrain simulate [--duration S] [--dt S] [--json] [--plot FILE]\n"
    "       skytrain simulate --track FILE [--axle-spacing M] [--bogie-spacing M] [--json] [--plot FILE]\n"
    "\n"
    "Time simulation of eq. (10) from y(0) = y0 = A b/a, by exact discretisation\n"
    "x[k+1] = expm(A dt) x[k] (the matrix exponential by scaling and squaring with\n"
    "a Pade approximant; no Euler or Runge-Kutta error).  CSV columns: t_s, phi_rad,\n"
    "phidot_radps, y_m (the joint, b beta), ydot_mps, ay (m/s^2, the lateral CG\n"
    "acceleration acc_cg); `skytrain comfort` reads it (t_s, ay), as --track's.\n"
    "\n"
    "  --duration S       simulated time, s                      [10]\n"
    "  --dt S             output/time step, s                    [0.001]\n"
    "  --json             summary instead of the series: steady_amplitude (max |acc_cg|\n"
    "                     over the last 10 % of the run, at least one excitation period),\n"
    "                     steady_from (s, where that window starts), peak (max |acc_cg|),\n"
    "                     steps (floor(duration/dt)), dt\n"
    "  --plot FILE        the paper's Fig. 5 (acc_cg over t): .png .svg .pdf\n"
    "\n"
    "With --track FILE the cabin runs at --speed over a track profile instead (CSV with\n"
    "x in m and a crosslevel column, or left and right columns; e.g. from skytrain\n"
    "track).  The profile is taken as band-limited (its periodic extension, harmonics up\n"
    "to 1/(2 dx) cycles/m; when the step from its last sample to its first is unlike\n"
    "its own steps, a trend or cant change, a line is taken out first and added back\n"
    "exactly) and resampled by FFT to a rate of at least 200 Hz (the EN 12299 Wd\n"
    "filter's) and 4 samples per period of its highest frequency v/(2 dx); the bogie roll\n"
    "beta = Dz/(2a), averaged over the four axles (x cos(pi n La) cos(pi n Lb) per\n"
    "harmonic), and beta', beta'' come from the FFT exactly; the cabin-only model is\n"
    "then discretised exactly with first-order hold at that step, from rest where the\n"
    "four axles first lie on the profile.  So the result is right at any sampling that\n"
    "resolves the profile: within 0.2 % of the exact steady-state RMS on a 3 km test\n"
    "profile at 0.25 m and 1 m, 20-120 km/h (docs/model.md, \"Resampling a measured\n"
    "profile\").  A warning (stderr) says, with the numbers, when the samples cannot\n"
    "carry the cabin resonance or the Wd plateau (up to 2 Hz) at this speed, or the\n"
    "record is shorter than two resonance periods.\n"
    "CSV columns: t_s (s), ay (lateral CG acceleration, m/s^2), phi_rad,\n"
    "phidot_radps, y_joint_m (the joint's lateral displacement b beta), ydot_joint_mps,\n"
    "y_cg_m (the CG's, b beta + l_c phi), beta_rad;\n"
    "`skytrain comfort` reads it (t_s, ay; it skips the unit-suffixed columns).  --json:\n"
    "steps, dt (s), fs (Hz), f_top (Hz, v/(2 dx)), settled_from (s), and over the settled\n"
    "part (the last 90 % of the run's time): rms_acc (m/s^2), rms_phi (rad), rms_y_cg (m,\n"
    "the CG's lateral displacement y_c), and the EN 12299 lateral figures rms_acc_wd (Wd-weighted RMS,\n"
    "m/s^2; the filter runs over the whole run), rms_5s (the RMS of consecutive 5 s\n"
    "windows, m/s^2), a_y95 (their 95th percentile, m/s^2) and n_mv_lateral (6 a_y95,\n"
    "the lateral part of N_MV); steady_amplitude, peak (max |ay|, m/s^2) as above.\n"
    "  --track FILE       the profile to drive the cabin with\n"
    "  --axle-spacing M   axle distance L_a in a bogie; 0 = off  [2]\n"
    "  --bogie-spacing M  bogie distance L_b; 0 = off            [6]\n"
    "  --model FILE       a model file driven by the --track profile instead, every\n"
    "                     input delayed exactly (docs/models.md; skytrain simulate\n"
    "                     --model FILE --help)\n"
    "\n"
    "Example:  skytrain simulate --duration 5 --plot fig5.png -o run.csv\n"
    "          skytrain simulate --track t.csv --speed 50 --json\n\n";

enum { OPT_DURATION = OPT_FIRST_OWN + 20, OPT_DT, OPT_TRACK, OPT_AXLE_S, OPT_BOGIE_S };

int cmd_simulate(int argc, char **argv)
{
    if (cli_model_wanted(argc, argv)) return cli_model_simulate(argc, argv);
    cli c;
    struct option opts[64];
    const struct option own[] = {
        {"duration", required_argument, NULL, OPT_DURATION}, {"dt", required_argument, NULL, OPT_DT},
        {"json", no_argument, NULL, OPT_JSON}, {"plot", required_argument, NULL, OPT_PLOT},
        {"track", required_argument, NULL, OPT_TRACK}, {"axle-spacing", required_argument, NULL, OPT_AXLE_S},
        {"bogie-spacing", required_argument, NULL, OPT_BOGIE_S}, {0, 0, 0, 0}};
    cli_init(&c, "simulate", simulate_help, own, opts);
    double duration = 10.0, dt = 0.001, La = 2.0, Lb = 6.0;
    const char *track = NULL;
    int rc = 0, timing = 0;
    CLI_LOOP(&c, argc, argv, opts,
             case OPT_DURATION: timing = 1; if ((rc = cli_double(&c, "--duration", optarg, &duration))) return rc; break;
             case OPT_DT: timing = 1; if ((rc = cli_double(&c, "--dt", optarg, &dt))) return rc; break;
             case OPT_JSON: c.json = 1; break;
             case OPT_PLOT: c.plot = optarg; break;
             case OPT_TRACK: track = optarg; break;
             case OPT_AXLE_S: if ((rc = cli_double(&c, "--axle-spacing", optarg, &La))) return rc; break;
             case OPT_BOGIE_S: if ((rc = cli_double(&c, "--bogie-spacing", optarg, &Lb))) return rc; break;)
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    if (!(La >= 0) || !(Lb >= 0)) return cli_error(&c, EXIT_USAGE, "--axle-spacing and --bogie-spacing must be >= 0 m");
    if (track) {
        if (timing) return cli_error(&c, EXIT_USAGE, "--track sets the time step (resampled, see --help) and duration itself: drop --dt/--duration");
        return cli_simulate_track(&c, track, La, Lb);
    }
    if (!(dt > 0)) return cli_error(&c, EXIT_USAGE, "--dt must be > 0 s (got %g)", dt);
    if (!(duration >= dt))
        return cli_error(&c, EXIT_USAGE, "--duration (%g s) must be at least one step --dt (%g s)", duration, dt);
    double q = duration / dt;
    if (q > 1e9) return cli_error(&c, EXIT_USAGE, "--duration/--dt gives %.3g steps; at most 1e9", q);
    /* steps of dt not beyond the duration (a step within 1e-9 of it counts) */
    size_t nsteps = (size_t)floor(q * (1 + 1e-9));
    size_t n = nsteps + 1;
    sky_error e;
    sky_derived d;
    double C[4], x0[4], Phi[16];
    int ys;   /* y, y' in units of 2^ys (sky_eq10_discrete) */
    if (sky_derive(&c.p, &d, &e) || sky_eq10_discrete(&c.p, dt, Phi, C, x0, &ys, &e)) return cli_lib_error(&c, &e);
    /* stream in chunks: memory does not grow with the run; a figure keeps at most
     * ~2e5 points (every `every`-th sample) */
    enum { CHUNK = 65536 };
    size_t every = n > 200000 ? (n + 199999) / 200000 : 1, nfig = 0;
    size_t from = sky_steady_from(n, dt, d.Omega);
    double *X = malloc(4 * CHUNK * sizeof *X), *acc = malloc(CHUNK * sizeof *acc);
    double *tf = c.plot ? malloc((n / every + 2) * sizeof *tf) : NULL;
    double *af = c.plot ? malloc((n / every + 2) * sizeof *af) : NULL;
    sky_atomic_file *f = NULL;
    if (!X || !acc || (c.plot && (!tf || !af))) { rc = cli_error(&c, EXIT_RUNTIME, "out of memory"); goto out; }
    if ((rc = cli_open_output(&c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    if (!c.json) fputs("t_s,phi_rad,phidot_radps,y_m,ydot_mps,ay\n", o);
    double steady = 0, peak = 0, x[4];
    memcpy(x, x0, sizeof x);
    for (size_t k0 = 0; k0 < n; k0 += CHUNK) {
        size_t m = n - k0 < CHUNK ? n - k0 : CHUNK;
        if (sky_sim_free(4, Phi, C, x, m - 1, X, acc, &e)) { sky_atomic_abort(f); rc = cli_lib_error(&c, &e); goto out; }
        for (size_t j = 0; j < m; j++) {
            size_t k = k0 + j;
            double a = fabs(acc[j]);
            if (a > peak) peak = a;
            if (k >= from && a > steady) steady = a;
            if (tf && k % every == 0) { tf[nfig] = (double)k * dt; af[nfig++] = acc[j]; }
            if (!c.json) {
                double row[6] = {(double)k * dt, X[4 * j], X[4 * j + 1], ldexp(X[4 * j + 2], ys),
                                 ldexp(X[4 * j + 3], ys), acc[j]};
                for (int i = 0; i < 6; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
                fputc('\n', o);
            }
        }
        /* the next chunk starts one step after this one's last state */
        double *last = X + 4 * (m - 1);
        for (int i = 0; i < 4; i++) {
            double sum = 0;
            for (int jj = 0; jj < 4; jj++) sum += Phi[i + 4 * jj] * last[jj];
            x[i] = sum;
        }
    }
    if (c.json) {
        fputs("{\"steady_amplitude\": ", o);
        cli_json_num(o, steady);
        fputs(", \"peak\": ", o);
        cli_json_num(o, peak);
        fprintf(o, ", \"steps\": %zu, \"dt\": ", nsteps);
        cli_json_num(o, dt);
        fputs(", \"steady_from\": ", o);
        cli_json_num(o, (double)from * dt);
        fputs("}\n", o);
    }
    if ((rc = cli_commit_output(&c, f))) goto out;
    if (c.plot) {
        char title[128], label[32];
        snprintf(title, sizeof title, "Lateral CG acceleration, eq. (10), v = %g km/h", c.p.speed * 3.6);
        snprintf(label, sizeof label, "D = %g", c.p.damping);
        const double *series[1] = {af};
        const char *labels[1] = {label};
        rc = fig_time(&c, c.plot, title, tf, nfig, series, labels, 1);
    }
out:
    free(X); free(acc); free(tf); free(af);
    return rc;
}

/* skytrain program — `paper`: every figure Meisinger (2006) states, recomputed. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cli.h"

static const char paper_help[] =
    "Usage: skytrain paper [--outdir DIR] [--csv] [-o FILE] [model options]\n"
    "\n"
    "Reproduces every number R. Meisinger states in sections 6 and 7 of \"Dynamic\n"
    "Analysis of the Dortmund University Campus Sky Train\" (2006): for each, the\n"
    "paper's value, the value computed with the undamped model (D = 0, eqs. 1-7), the\n"
    "value computed with the damped model (eq. 10: eigen-analysis, transfer function,\n"
    "exact time simulation), the deviation of the undamped value from the paper's\n"
    "and of the damped from the undamped, in percent.  Writes the paper's Fig. 4\n"
    "(resonance diagram) and Fig. 5 (time history) as PNG and SVG into DIR.\n"
    "The model options change the base case (default: the paper's section 6).\n"
    "\n"
    "  --outdir DIR       where the figures go (created if missing)  [paper]\n"
    "  --csv              the table as CSV: quantity,unit,paper,undamped,damped,\n"
    "                     undamped_vs_paper_pct,damped_vs_undamped_pct\n"
    "\n"
    "Example:  skytrain paper --outdir build/paper\n\n";

typedef struct row {
    const char *key, *unit, *what;
    double paper, undamped, damped;
} row;

/* Steady amplitude (max |a| over the last 10 % of a 20 s run at dt = 1e-4 s) and
 * the whole run, every 10th sample (Δt = 1 ms, 7 % of a period), for the figure. */
enum { SIM_STEPS = 200000, FIG_EVERY = 10, NFIG = SIM_STEPS / FIG_EVERY + 1 };

static int simulate(const sky_params *p, double *steady, double *tfig, double *afig, sky_error *e)
{
    double *acc = malloc((SIM_STEPS + 1) * sizeof *acc);
    if (!acc) return SKY_ENOMEM;
    int rc = sky_sim_eq10(p, 1e-4, SIM_STEPS, NULL, acc, e);
    sky_derived d;
    if (!rc) rc = sky_derive(p, &d, e);
    if (!rc) {
        *steady = sky_max_abs(acc, sky_steady_from(SIM_STEPS + 1, 1e-4, d.Omega), SIM_STEPS + 1);
        if (tfig)
            for (size_t k = 0; k < NFIG; k++) {
                tfig[k] = (double)(k * FIG_EVERY) * 1e-4;
                afig[k] = acc[k * FIG_EVERY];
            }
    }
    free(acc);
    return rc;
}

/* |λ| of the cabin pair and of the excitation pair of eq. (10). */
static int eig_freqs(const sky_params *p, double *w_cabin, double *wd_cabin, double *w_exc, sky_error *e)
{
    double A[16], C[4];
    sky_mode m[4];
    sky_derived d;
    int rc = sky_ss_eq10(p, A, C, NULL, e);
    if (!rc) rc = sky_eig(4, A, 4, m, NULL, e);
    if (!rc) rc = sky_derive(p, &d, e);
    if (rc) return rc;
    /* The excitation's eigenvalue is +jΩ: take the one nearest to it (whatever the
     * damping or speed); the cabin's is the nearest of the rest to +jω0√(1−D²). */
    int ex = 0;
    for (int k = 1; k < 4; k++)
        if (cabs(m[k].lambda - CMPLX(0, d.Omega)) < cabs(m[ex].lambda - CMPLX(0, d.Omega))) ex = k;
    double D = p->damping;
    double complex want = D < 1 ? CMPLX(-D * d.omega0, d.omega0 * sqrt(1 - D * D)) : -D * d.omega0;
    int cb = ex == 0 ? 1 : 0;
    for (int k = 0; k < 4; k++)
        if (k != ex && cabs(m[k].lambda - want) < cabs(m[cb].lambda - want)) cb = k;
    *w_exc = m[ex].omega_n;
    *w_cabin = m[cb].omega_n;
    *wd_cabin = fabs(cimag(m[cb].lambda));
    return SKY_OK;
}

static double pct(double a, double b) { return (isfinite(a) && isfinite(b) && b != 0) ? 100.0 * (a - b) / b : NAN; }

int cmd_paper(int argc, char **argv)
{
    cli c;
    struct option opts[64];
    enum { OPT_OUTDIR = OPT_FIRST_OWN + 40, OPT_CSV };
    const struct option own[] = {{"outdir", required_argument, NULL, OPT_OUTDIR},
                                 {"csv", no_argument, NULL, OPT_CSV}, {0, 0, 0, 0}};
    cli_init(&c, "paper", paper_help, own, opts);
    const char *outdir = "paper";
    int csv = 0, rc = 0;
    for (int opt; (opt = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1;) {
        if (opt == OPT_OUTDIR) outdir = optarg;
        else if (opt == OPT_CSV) csv = 1;
        else if ((rc = cli_common(&c, opt, optarg, argv)) >= 0) return rc;
    }
    if ((rc = cli_finish(&c, argc, argv))) return rc;
    /* create the directory and its parents, as mkdir -p */
    char made[4096];
    snprintf(made, sizeof made, "%s", outdir);
    for (char *q = made + 1;; q++) {
        char ch = *q;
        if (ch == '/' || ch == '\0') {
            *q = '\0';
            if (mkdir(made, 0777) != 0 && errno != EEXIST)
                return cli_error(&c, EXIT_RUNTIME, "cannot create --outdir '%s': %s", made, strerror(errno));
            *q = ch;
        }
        if (ch == '\0') break;
    }
    struct stat st;
    if (stat(outdir, &st) != 0 || !S_ISDIR(st.st_mode))
        return cli_error(&c, EXIT_RUNTIME, "--outdir '%s' is not a directory", outdir);
    if (access(outdir, W_OK) != 0)
        return cli_error(&c, EXIT_RUNTIME, "--outdir '%s' is not writable", outdir);
    /* -o must not be one of the figures (compared as files, not as strings) */
    static const char *const figs[] = {"fig4-resonance.png", "fig4-resonance.svg", "fig5-simulation.png",
                                       "fig5-simulation.svg"};
    for (size_t k = 0; c.output && strcmp(c.output, "-") != 0 && k < sizeof figs / sizeof figs[0]; k++) {
        char fig[4200];
        snprintf(fig, sizeof fig, "%s/%s", outdir, figs[k]);
        if (cli_same_file(c.output, fig))
            return cli_error(&c, EXIT_USAGE, "-o %s is the figure %s that --outdir %s receives; name another file",
                             c.output, fig, outdir);
    }

    sky_error e;
    sky_params pd = c.p, pu = c.p;            /* damped base case, undamped twin */
    pu.damping = 0.0;
    sky_params qd = pd, qu = pu;              /* the paper's improved design (§7) */
    qd.b = qu.b = 0.1;
    qd.lc = qu.lc = 2.5;
    sky_derived du, dd, eu, ed;
    if (sky_derive(&pu, &du, &e) || sky_derive(&pd, &dd, &e) || sky_derive(&qu, &eu, &e) ||
        sky_derive(&qd, &ed, &e))
        return cli_lib_error(&c, &e);
    double wc_u, wdc_u, wx_u, wc_d, wdc_d, wx_d;
    if (eig_freqs(&pu, &wc_u, &wdc_u, &wx_u, &e) || eig_freqs(&pd, &wc_d, &wdc_d, &wx_d, &e))
        return cli_lib_error(&c, &e);
    static double tfig[NFIG], afig[NFIG], tfu[NFIG], afu[NFIG];
    double sim_u, sim_d, simq_u, simq_d;
    if (simulate(&pd, &sim_d, tfig, afig, &e) || simulate(&pu, &sim_u, tfu, afu, &e) ||
        simulate(&qd, &simq_d, NULL, NULL, &e) || simulate(&qu, &simq_u, NULL, NULL, &e))
        return cli_lib_error(&c, &e);

    const row rows[] = {
        {"omega0", "1/s", "natural circular frequency (damped: |lambda| of eq. 10)", 1.80, du.omega0, wc_d},
        {"omega_d", "1/s", "cabin eigenfrequency |Im lambda| (not in the paper)", NAN, wdc_u, wdc_d},
        {"Omega", "1/s", "circular excitation frequency (damped: |lambda| of eq. 10)", 43.63, du.Omega, wx_d},
        {"eta", "-", "frequency ratio Omega/omega0", 24.22, du.eta, wx_d / wc_d},
        {"J_B", "kg m^2", "cabin inertia about joint B", 30000, du.JB, dd.JB},
        {"ratio", "-", "inertia ratio J_C/J_B", 1.0 / 3.0, du.ratio, dd.ratio},
        {"y0", "m", "initial joint displacement A b/a", 0.003, du.y0, dd.y0},
        {"joint_acc", "m/s^2", "joint acceleration amplitude Omega^2 A b/a", 5.71, du.joint_acc, dd.joint_acc},
        {"acc_cg", "m/s^2", "CG acceleration: eq. (6) | damped |H(j Omega)| A/a", 1.9, sky_acc_undamped(&du), sky_acc_damped(&dd)},
        {"acc_cg_eq7", "m/s^2", "CG acceleration, eq. (7) limit (undamped only)", 1.9, sky_eq7(du.ratio) * du.joint_acc, NAN},
        {"acc_cg_sim", "m/s^2", "CG acceleration, simulated eq. (10), steady max (last 2 s)", 1.9, sim_u, sim_d},
        {"design_ratio", "-", "J_C/J_B with b = 0.1 m, l_c = 2.5 m", 0.242, eu.ratio, ed.ratio},
        {"design_acc_cg", "m/s^2", "design CG acceleration: eq. (6) | damped |H|", 0.23, sky_acc_undamped(&eu), sky_acc_damped(&ed)},
        {"design_acc_cg_sim", "m/s^2", "design CG acceleration, simulated eq. (10)", 0.23, simq_u, simq_d},
    };
    size_t n = sizeof rows / sizeof rows[0];
    sky_atomic_file *f;
    if ((rc = cli_open_output(&c, &f))) return rc;
    FILE *o = sky_atomic_stream(f);
    if (csv) {
        fputs("quantity,unit,paper,undamped,damped,undamped_vs_paper_pct,damped_vs_undamped_pct\n", o);
        for (size_t i = 0; i < n; i++) {
            fprintf(o, "%s,%s,", rows[i].key, rows[i].unit);
            double v[5] = {rows[i].paper, rows[i].undamped, rows[i].damped,
                           pct(rows[i].undamped, rows[i].paper), pct(rows[i].damped, rows[i].undamped)};
            for (int k = 0; k < 5; k++) { if (k) fputc(',', o); cli_csv_num(o, v[k]); }
            fputc('\n', o);
        }
    } else {
        fprintf(o, "Meisinger (2006), sections 6-7, recomputed (damped model: D = %g)\n\n", pd.damping);
        fprintf(o, "%-18s %-7s %10s %12s %12s %9s %9s  %s\n", "quantity", "unit", "paper", "undamped",
                "damped", "und/pap%", "dmp/und%", "what");
        for (size_t i = 0; i < n; i++) {
            char cell[5][32];
            double v[5] = {rows[i].paper, rows[i].undamped, rows[i].damped,
                           pct(rows[i].undamped, rows[i].paper), pct(rows[i].damped, rows[i].undamped)};
            for (int k = 0; k < 5; k++) {
                if (!isfinite(v[k])) snprintf(cell[k], sizeof cell[k], "-");
                else if (k >= 3) snprintf(cell[k], sizeof cell[k], "%+.2f", fabs(v[k]) < 0.005 ? 0.0 : v[k]);   /* no "-0.00" */
                else snprintf(cell[k], sizeof cell[k], "%.6g", v[k]);
            }
            fprintf(o, "%-18s %-7s %10s %12s %12s %9s %9s  %s\n", rows[i].key, rows[i].unit, cell[0],
                    cell[1], cell[2], cell[3], cell[4], rows[i].what);
        }
        fprintf(o, "\nfigures: %s/fig4-resonance.{png,svg}, %s/fig5-simulation.{png,svg}\n", outdir, outdir);
    }
    if ((rc = cli_commit_output(&c, f))) return rc;

    /* Fig. 4: the resonance diagram for the paper's limiting cases and designs */
    enum { NETA = 1500 };
    static const double ratios[] = {0.0, 0.1, 0.242, 1.0 / 3.0, 0.5, 0.75, 1.0};
    static double eta[NETA];
    sky_linspace(0.0, 30.0, NETA, eta);
    /* Fig. 5: time history with damping, the undamped run beside it */
    char l5d[48], t5[128];
    snprintf(l5d, sizeof l5d, "D = %g (eq. 10)", pd.damping);
    snprintf(t5, sizeof t5, "Fig. 5: lateral CG acceleration at %g km/h, y(0) = y₀", pd.speed * 3.6);
    const double *s5[2] = {afu, afig};
    const char *l5[2] = {"D = 0", l5d};
    const char *ext[] = {"png", "svg"};
    for (int k = 0; k < 2; k++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/fig4-resonance.%s", outdir, ext[k]);
        if ((rc = fig_resonance(&c, path, ratios, sizeof ratios / sizeof ratios[0], eta, NETA, 0))) return rc;
        snprintf(path, sizeof path, "%s/fig5-simulation.%s", outdir, ext[k]);
        if ((rc = fig_time(&c, path, t5, tfig, NFIG, s5, l5, 2))) return rc;
    }
    return 0;
}

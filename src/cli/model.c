/* skytrain program — params, modes and freqresp of a model file (--model
 * FILE; docs/models.md).  The built-in cabin's versions are in commands.c,
 * which hands over here when --model is on the command line. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"

enum { OPT_M_MODEL = OPT_FIRST_OWN + 200, OPT_M_SET, OPT_M_FMIN, OPT_M_FMAX, OPT_M_POINTS, OPT_M_LOG,
       OPT_M_INPUT, OPT_M_OUTPUT };

#define MODEL_HELP_COMMON                                                                     \
    "  --model FILE       the model file (docs/models.md); a bare NAME is looked up as\n"    \
    "                     NAME.model in $SKYTRAIN_MODELS, ./models, then beside the\n"     \
    "                     spectra the program finds (its tree's models/, the installed\n"   \
    "                     share/skytrain/models), e.g. meisinger-cabin\n"                  \
    "  --set NAME=VALUE   set the model parameter NAME (a free one, not derived) to\n"       \
    "                     VALUE in SI units, as in the file; repeatable.  Derived\n"         \
    "                     parameters and the matrices follow.\n"                             \
    "A model option below (--mass, --inertia, --lc, --a, --b, --speed (km/h, or m/s\n"     \
    "with the suffix), --wavelength, --amplitude, --damping, --gravity) sets the model\n"   \
    "parameter of that name; a model without it refuses the option.  --config is for\n"    \
    "the built-in cabin only.\n"                                                          \
    "\n"

static const char params_model_help[] =
    "Usage: skytrain params --model FILE [--set NAME=VALUE]... [--json]\n"
    "\n"
    "The parameters of a model file, in file order: name, value (SI units) and the\n"
    "expression it comes from; a derived parameter (one whose expression names\n"
    "others) is marked with '='.\n"
    "\n"
    MODEL_HELP_COMMON
    "  --json             {\"model\", \"file\", \"states\", \"inputs\", \"outputs\",\n"
    "                     \"parameters\": [{\"name\", \"value\", \"expression\", \"derived\"}]}\n"
    "\n"
    "Example:  skytrain params --model meisinger-cabin --set damping=0.1\n\n";

static const char modes_model_help[] =
    "Usage: skytrain modes --model FILE [--set NAME=VALUE]... [--json]\n"
    "\n"
    "Eigen-analysis of the model's state matrix A (closed form for a block\n"
    "triangular A of 1x1 and 2x2 blocks, else LAPACK dgeev): for every eigenvalue\n"
    "re, im [1/s], omega_n = |lambda| [1/s], f_n [Hz], zeta = -re/|lambda| [-], the\n"
    "relative residual |A v - lambda v|/(|A|_1 |v|) of its eigenvector (refused above\n"
    "64 n eps) and the mode shape: the right eigenvector by state name, unit norm,\n"
    "largest component real.\n"
    "\n"
    MODEL_HELP_COMMON
    "  --json             {\"modes\": [{re, im, omega_n, f_n, zeta, residual,\n"
    "                     \"shape\": {STATE: [re, im], ...}}], \"residual_bound\"}\n"
    "\n"
    "Example:  skytrain modes --model meisinger-cabin --damping 0.05\n\n";

static const char freqresp_model_help[] =
    "Usage: skytrain freqresp --model FILE --input NAME --output NAME [--set NAME=VALUE]...\n"
    "                         [--fmin F] [--fmax F] [--points N] [--log]\n"
    "\n"
    "The transfer function of one model input to one model output,\n"
    "H(j omega) = C (j omega I - A)^-1 B + D for that input column and output row\n"
    "(A reduced to Hessenberg form once, then O(n^2) per point).  The input is the\n"
    "input signal itself, as the model names it: no delay for its position and no\n"
    "factor (j omega)^k for a derivative input.\n"
    "CSV: f_hz, omega (rad/s), re, im, mag (output unit per input unit), phase_deg\n"
    "(principal value, -180..180); 'inf' where j omega is exactly an eigenvalue of A.\n"
    "\n"
    MODEL_HELP_COMMON
    "  --input NAME       the model input (required), or a track quantity\n"
    "                     (crosslevel, alignment, vertical-left, vertical-right): the\n"
    "                     whole vehicle, sum of e^(-j omega x/v) (j omega)^k H over the\n"
    "                     inputs reading it, v the model parameter speed, the quantity\n"
    "                     taken at x = 0\n"
    "  --output NAME      the model output (required; the output file is -o FILE)\n"
    "  --fmin F           first frequency, Hz                    [0.01]\n"
    "  --fmax F           last frequency, Hz                     [20]\n"
    "  --points N         number of points, both ends included   [1000]\n"
    "  --log              space the points logarithmically\n"
    "\n"
    "Example:  skytrain freqresp --model meisinger-cabin --input cl1_dd --output acc\n\n";

int cli_model_wanted(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0) return 0;
        if (strcmp(argv[i], "--model") == 0 || strncmp(argv[i], "--model=", 8) == 0) return 1;
    }
    return 0;
}

/* --model ARG: a path (with a '/' or ending in .model), else NAME.model in the
 * model directories. */
static int load_model(const cli *c, const char *arg, sky_model **m)
{
    sky_error e;
    sky_error_clear(&e);
    size_t len = strlen(arg);
    if (!*arg) return cli_error(c, EXIT_USAGE, "--model needs a file name (got '')");
    if (strchr(arg, '/') || (len > 6 && strcmp(arg + len - 6, ".model") == 0) || access(arg, F_OK) == 0) {
        if (sky_model_load(arg, m, &e)) return cli_input_error(c, &e);
        return 0;
    }
    /* the places of the spectra (sky_spectrum_search_path: ./spectra, the
     * source tree and the installed tree beside the program, the PREFIX
     * built for), each with models/ for spectra/, after $SKYTRAIN_MODELS */
    sky_spectrum_path sp;
    sky_spectrum_search_path(&sp);
    static char dir[SKY_SPECTRUM_PATH_MAX][4200];
    const char *dirs[SKY_SPECTRUM_PATH_MAX + 1];
    size_t nd = 0, nb = 0;
    const char *env = getenv("SKYTRAIN_MODELS"), *senv = getenv("SKYTRAIN_SPECTRA");
    if (env && *env) dirs[nd++] = env;
    for (size_t i = 0; i < sp.count; i++) {
        const char *d = sp.dir[i];
        size_t dl = strlen(d);
        if ((senv && *senv && strcmp(d, senv) == 0) || dl < 7 || strcmp(d + dl - 7, "spectra") != 0) continue;
        if (strcmp(d, "./spectra") == 0) snprintf(dir[nb], sizeof dir[nb], "models");   /* paths read models/X */
        else snprintf(dir[nb], sizeof dir[nb], "%.*smodels", (int)(dl - 7), d);
        dirs[nd++] = dir[nb++];
    }
    char looked[8192] = "";
    for (size_t i = 0; i < nd; i++) {
        char path[8192];
        int k = snprintf(path, sizeof path, "%s/%s.model", dirs[i], arg);
        size_t ll = strlen(looked);
        snprintf(looked + ll, sizeof looked - ll, "%s%s", i ? ", " : "", dirs[i]);
        if (k < 0 || (size_t)k >= sizeof path || access(path, F_OK) != 0) continue;
        if (sky_model_load(path, m, &e)) return cli_input_error(c, &e);
        return 0;
    }
    return cli_error(c, EXIT_USAGE, "--model %s: no such file, and no %s.model in: %s (give a path, or a shipped "
                     "model such as meisinger-cabin; $SKYTRAIN_MODELS names a directory searched first)", arg, arg,
                     looked);
}

typedef struct model_run {
    cli c;
    const char *model_arg;
    const char *sets[256];
    size_t nsets;
    const char *param_arg[SKY_PARAM_COUNT];
    sky_model *m;
} model_run;

static int add_set(model_run *r, const char *arg)
{
    if (r->nsets >= sizeof r->sets / sizeof r->sets[0])
        return cli_error(&r->c, EXIT_USAGE, "--set given more than %zu times", sizeof r->sets / sizeof r->sets[0]);
    r->sets[r->nsets++] = arg;
    return 0;
}

/* After the option loop: the shared checks (cli_finish, without the built-in
 * parameters), then the model, then its parameters from the command line. */
static int model_finish(model_run *r, int argc, char **argv)
{
    cli *c = &r->c;
    if (c->config)
        return cli_error(c, EXIT_USAGE, "--config sets the built-in cabin's parameters; with --model use --set "
                         "NAME=VALUE or the model options");
    memcpy(r->param_arg, c->param_arg, sizeof r->param_arg);
    memset(c->param_arg, 0, sizeof c->param_arg);
    int rc = cli_finish(c, argc, argv);
    if (rc) return rc;
    if (!r->model_arg) return cli_error(c, EXIT_USAGE, "--model needs a file");
    if ((rc = load_model(c, r->model_arg, &r->m))) return rc;
    sky_error e;
    for (int i = 0; i < SKY_PARAM_COUNT; i++) {
        const char *a = r->param_arg[i];
        if (!a) continue;
        const char *name = sky_param_name(i);
        double v;
        int prc = (i == sky_param_index("speed")) ? sky_parse_speed(a, &v, &e) : sky_parse_double(a, &v, &e);
        if (prc) return cli_error(c, EXIT_USAGE, "--%s: %s", name, e.msg);
        if (sky_model_param_index(r->m, name) < 0)
            return cli_error(c, EXIT_USAGE, "--%s %s: model %s has no parameter '%s' (skytrain params --model %s "
                             "lists them)", name, a, sky_model_file(r->m), name, r->model_arg);
        for (size_t k = 0; k < r->nsets; k++) {
            size_t nl = strcspn(r->sets[k], "=");
            if (nl == strlen(name) && strncmp(r->sets[k], name, nl) == 0)
                return cli_error(c, EXIT_USAGE, "--%s %s and --set %s both set '%s': give one", name, a, r->sets[k],
                                 name);
        }
        if (sky_model_set(r->m, name, v, &e)) return cli_error(c, EXIT_USAGE, "--%s %s: %s", name, a, e.msg);
    }
    for (size_t k = 0; k < r->nsets; k++) {
        const char *s = r->sets[k], *eq = strchr(s, '=');
        char name[128];
        if (!eq || eq == s || (size_t)(eq - s) >= sizeof name)
            return cli_error(c, EXIT_USAGE, "--set must be NAME=VALUE (got '%s')", s);
        memcpy(name, s, (size_t)(eq - s));
        name[eq - s] = '\0';
        for (size_t j = 0; j < k; j++)
            if (strncmp(r->sets[j], s, (size_t)(eq - s) + 1) == 0)
                return cli_error(c, EXIT_USAGE, "--set %s and --set %s both set '%s': give one", r->sets[j], s, name);
        double v;
        if (sky_parse_double(eq + 1, &v, &e)) return cli_error(c, EXIT_USAGE, "--set %s: %s", s, e.msg);
        if (sky_model_param_index(r->m, name) < 0)
            return cli_error(c, EXIT_USAGE, "--set %s: model %s has no parameter '%s' (skytrain params --model %s "
                             "lists them)", s, sky_model_file(r->m), name, r->model_arg);
        if (sky_model_set(r->m, name, v, &e)) return cli_error(c, EXIT_USAGE, "--set %s: %s", s, e.msg);
    }
    return 0;
}

/* map --model (src/cli/map.c): model_finish for another command's cli. */
int cli_model_finish(cli *c, const char *model_arg, const char *const *sets, size_t nsets, int argc, char **argv,
                     sky_model **m)
{
    model_run r;
    memset(&r, 0, sizeof r);
    r.c = *c;
    r.model_arg = model_arg;
    int rc = 0;
    for (size_t k = 0; k < nsets && !rc; k++) rc = add_set(&r, sets[k]);
    if (!rc) rc = model_finish(&r, argc, argv);
    *c = r.c;
    *m = r.m;
    return rc;
}

/* ------------------------------------------------------------------ params */

int cli_model_params(int argc, char **argv)
{
    model_run r;
    memset(&r, 0, sizeof r);
    cli *c = &r.c;
    struct option opts[64];
    const struct option own[] = {{"json", no_argument, NULL, OPT_JSON},
                                 {"model", required_argument, NULL, OPT_M_MODEL},
                                 {"set", required_argument, NULL, OPT_M_SET}, {0, 0, 0, 0}};
    cli_init(c, "params", params_model_help, own, opts);
    int rc;
    CLI_LOOP(c, argc, argv, opts,
             case OPT_JSON: c->json = 1; break;
             case OPT_M_MODEL: r.model_arg = optarg; break;
             case OPT_M_SET: if ((rc = add_set(&r, optarg))) return rc; break;)
    if ((rc = model_finish(&r, argc, argv))) goto out;
    sky_model *m = r.m;
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    size_t np = sky_model_nparams(m);
    if (c->json) {
        fputs("{\"model\": ", o); cli_json_str(o, sky_model_title(m));
        fputs(", \"file\": ", o); cli_json_str(o, sky_model_file(m));
        fprintf(o, ", \"states\": %zu, \"inputs\": %zu, \"outputs\": %zu, \"parameters\": [", sky_model_nstates(m),
                sky_model_ninputs(m), sky_model_noutputs(m));
        for (size_t i = 0; i < np; i++) {
            fputs(i ? ", {\"name\": " : "{\"name\": ", o); cli_json_str(o, sky_model_param_name(m, i));
            fputs(", \"value\": ", o); cli_json_num(o, sky_model_param_value(m, i));
            fputs(", \"expression\": ", o); cli_json_str(o, sky_model_param_expr(m, i));
            fprintf(o, ", \"derived\": %s}", sky_model_param_derived(m, i) ? "true" : "false");
        }
        fputs("]}\n", o);
    } else {
        fprintf(o, "%s (%s): %zu states, %zu inputs, %zu outputs\n", *sky_model_title(m) ? sky_model_title(m) : "model",
                sky_model_file(m), sky_model_nstates(m), sky_model_ninputs(m), sky_model_noutputs(m));
        size_t w = 4;
        for (size_t i = 0; i < np; i++)
            if (strlen(sky_model_param_name(m, i)) > w) w = strlen(sky_model_param_name(m, i));
        fprintf(o, "%-*s %17s   %s\n", (int)w, "name", "value (SI)", "expression ('=': derived)");
        for (size_t i = 0; i < np; i++) {
            fprintf(o, "%-*s ", (int)w, sky_model_param_name(m, i));
            char v[40];
            snprintf(v, sizeof v, "%.12g", sky_model_param_value(m, i));
            fprintf(o, "%17s %s %s\n", v, sky_model_param_derived(m, i) ? "=" : " ", sky_model_param_expr(m, i));
        }
    }
    rc = cli_commit_output(c, f);
out:
    sky_model_destroy(r.m);
    return rc;
}

/* ------------------------------------------------------------------- modes */

int cli_model_modes(int argc, char **argv)
{
    model_run r;
    memset(&r, 0, sizeof r);
    cli *c = &r.c;
    struct option opts[64];
    const struct option own[] = {{"json", no_argument, NULL, OPT_JSON},
                                 {"model", required_argument, NULL, OPT_M_MODEL},
                                 {"set", required_argument, NULL, OPT_M_SET}, {0, 0, 0, 0}};
    cli_init(c, "modes", modes_model_help, own, opts);
    int rc;
    sky_mode *md = NULL;
    double complex *V = NULL;
    double *res = NULL;
    CLI_LOOP(c, argc, argv, opts,
             case OPT_JSON: c->json = 1; break;
             case OPT_M_MODEL: r.model_arg = optarg; break;
             case OPT_M_SET: if ((rc = add_set(&r, optarg))) return rc; break;)
    if ((rc = model_finish(&r, argc, argv))) goto out;
    sky_model *m = r.m;
    size_t n = sky_model_nstates(m);
    md = malloc(n * sizeof *md);
    V = malloc(n * n * sizeof *V);
    res = malloc(n * sizeof *res);
    if (!md || !V || !res) { rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
    sky_error e;
    if (sky_model_modes(m, md, V, res, &e)) { rc = cli_lib_error(c, &e); goto out; }
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    const double bound = SKY_MODEL_RESIDUAL_BOUND(n);
    if (c->json) {
        fputs("{\"modes\": [", o);
        for (size_t k = 0; k < n; k++) {
            fprintf(o, "%s{\"re\": ", k ? ", " : "");
            cli_json_num(o, creal(md[k].lambda));
            fputs(", \"im\": ", o); cli_json_num(o, cimag(md[k].lambda));
            fputs(", \"omega_n\": ", o); cli_json_num(o, md[k].omega_n);
            fputs(", \"f_n\": ", o); cli_json_num(o, md[k].f_n);
            fputs(", \"zeta\": ", o); cli_json_num(o, md[k].zeta);
            fputs(", \"residual\": ", o); cli_json_num(o, res[k]);
            fputs(", \"shape\": {", o);
            for (size_t i = 0; i < n; i++) {
                if (i) fputs(", ", o);
                cli_json_str(o, sky_model_state_name(m, i));
                fputs(": [", o); cli_json_num(o, creal(V[i + k * n]) + 0.0);
                fputs(", ", o); cli_json_num(o, cimag(V[i + k * n]) + 0.0);
                fputc(']', o);
            }
            fputs("}}", o);
        }
        fputs("], \"residual_bound\": ", o);
        cli_json_num(o, bound);
        fputs("}\n", o);
    } else {
        fprintf(o, "state matrix A of %s (%s), %zu states\n", *sky_model_title(m) ? sky_model_title(m) : "the model",
                sky_model_file(m), n);
        fprintf(o, "  %4s %14s %14s %14s %12s %10s %11s\n", "mode", "re [1/s]", "im [1/s]", "omega_n [1/s]",
                "f_n [Hz]", "zeta [-]", "residual");
        for (size_t k = 0; k < n; k++) {
            char z[32];
            if (isnan(md[k].zeta)) snprintf(z, sizeof z, "-");
            else snprintf(z, sizeof z, "%.6g", md[k].zeta);
            fprintf(o, "  %4zu %14.8g %14.8g %14.8g %12.6g %10s %11.3g\n", k + 1, creal(md[k].lambda),
                    cimag(md[k].lambda), md[k].omega_n, md[k].f_n, z, res[k]);
        }
        fprintf(o, "residual: |A v - lambda v|/(|A|_1 |v|), bound 64 n eps = %.3g\n", bound);
        fputs("mode shapes (right eigenvectors, unit norm, largest component real):\n", o);
        size_t w = 5;
        for (size_t i = 0; i < n; i++)
            if (strlen(sky_model_state_name(m, i)) > w) w = strlen(sky_model_state_name(m, i));
        fprintf(o, "  %-*s", (int)w, "state");
        for (size_t k = 0; k < n; k++) fprintf(o, " %25zu", k + 1);
        fputc('\n', o);
        for (size_t i = 0; i < n; i++) {
            fprintf(o, "  %-*s", (int)w, sky_model_state_name(m, i));
            for (size_t k = 0; k < n; k++) {
                char z[40];
                snprintf(z, sizeof z, "%.5g%+.5gi", creal(V[i + k * n]) + 0.0, cimag(V[i + k * n]) + 0.0);
                fprintf(o, " %25s", z);
            }
            fputc('\n', o);
        }
    }
    rc = cli_commit_output(c, f);
out:
    free(md); free(V); free(res);
    sky_model_destroy(r.m);
    return rc;
}

/* ---------------------------------------------------------------- freqresp */

int cli_model_freqresp(int argc, char **argv)
{
    model_run r;
    memset(&r, 0, sizeof r);
    cli *c = &r.c;
    struct option opts[64];
    const struct option own[] = {
        {"model", required_argument, NULL, OPT_M_MODEL}, {"set", required_argument, NULL, OPT_M_SET},
        {"fmin", required_argument, NULL, OPT_M_FMIN}, {"fmax", required_argument, NULL, OPT_M_FMAX},
        {"points", required_argument, NULL, OPT_M_POINTS}, {"log", no_argument, NULL, OPT_M_LOG},
        {"input", required_argument, NULL, OPT_M_INPUT}, {0, 0, 0, 0}};
    cli_init(c, "freqresp", freqresp_model_help, own, opts);
    /* --output names the response, as in the built-in freqresp; the file is -o */
    for (int i = 0; opts[i].name; i++)
        if (strcmp(opts[i].name, "output") == 0) opts[i].val = OPT_M_OUTPUT;
    double fmin = 0.01, fmax = 20.0;
    size_t npts = 1000;
    int logsp = 0, rc;
    const char *in_name = NULL, *out_name = NULL;
    double *fz = NULL;
    CLI_LOOP(c, argc, argv, opts,
             case OPT_M_MODEL: r.model_arg = optarg; break;
             case OPT_M_SET: if ((rc = add_set(&r, optarg))) return rc; break;
             case OPT_M_FMIN: if ((rc = cli_double(c, "--fmin", optarg, &fmin))) return rc; break;
             case OPT_M_FMAX: if ((rc = cli_double(c, "--fmax", optarg, &fmax))) return rc; break;
             case OPT_M_POINTS: if ((rc = cli_count(c, "--points", optarg, 100000000, &npts))) return rc; break;
             case OPT_M_LOG: logsp = 1; break;
             case OPT_M_INPUT: in_name = optarg; break;
             case OPT_M_OUTPUT: out_name = optarg; break;)
    if ((rc = model_finish(&r, argc, argv))) goto out;
    if (!(fmin >= 0)) { rc = cli_error(c, EXIT_USAGE, "--fmin must be >= 0 Hz (got %g)", fmin); goto out; }
    if (!(fmax > fmin)) { rc = cli_error(c, EXIT_USAGE, "--fmax (%g Hz) must exceed --fmin (%g Hz)", fmax, fmin); goto out; }
    if (!(fmax <= 1e6)) { rc = cli_error(c, EXIT_USAGE, "--fmax must be <= 1e6 Hz (got %g)", fmax); goto out; }
    if (logsp && !(fmin > 0)) { rc = cli_error(c, EXIT_USAGE, "--log needs --fmin > 0"); goto out; }
    if (npts < 2) { rc = cli_error(c, EXIT_USAGE, "--points must be >= 2"); goto out; }
    sky_model *m = r.m;
    char list[1024];
    int in = -1, out_i = -1;
    /* a track quantity instead of an input: the whole vehicle, at the speed the
     * model's parameter 'speed' holds */
    int quantity = -1;
    double speed = NAN;
    if (in_name && sky_model_input_index(m, in_name) < 0 && (quantity = sky_model_quantity_parse(in_name)) >= 0) {
        int si = sky_model_param_index(m, "speed");
        if (si < 0) {
            rc = cli_error(c, EXIT_USAGE, "--input %s: the response to a track quantity needs the vehicle speed, the "
                           "model parameter 'speed' (m/s), which %s does not have", in_name, sky_model_file(m));
            goto out;
        }
        speed = sky_model_param_value(m, (size_t)si);
        in = 0;
    }
    if (quantity < 0 && (!in_name || (in = sky_model_input_index(m, in_name)) < 0)) {
        size_t k = 0;
        list[0] = '\0';
        for (size_t i = 0; i < sky_model_ninputs(m) && k + 40 < sizeof list; i++)
            k += (size_t)snprintf(list + k, sizeof list - k, "%s%s", i ? ", " : "", sky_model_input_name(m, i));
        rc = in_name ? cli_error(c, EXIT_USAGE, "--input %s: model %s has no such input (its inputs: %s)", in_name,
                                 sky_model_file(m), list)
                     : cli_error(c, EXIT_USAGE, "--input NAME is required with --model (its inputs: %s)", list);
        goto out;
    }
    if (!out_name || (out_i = sky_model_output_index(m, out_name)) < 0) {
        size_t k = 0;
        list[0] = '\0';
        for (size_t i = 0; i < sky_model_noutputs(m) && k + 40 < sizeof list; i++)
            k += (size_t)snprintf(list + k, sizeof list - k, "%s%s", i ? ", " : "", sky_model_output_name(m, i));
        rc = out_name ? cli_error(c, EXIT_USAGE, "--output %s: model %s has no such output (its outputs: %s)",
                                  out_name, sky_model_file(m), list)
                      : cli_error(c, EXIT_USAGE, "--output NAME is required with --model (its outputs: %s)", list);
        goto out;
    }
    double *w = NULL;
    double complex *H = NULL;
    if (!(fz = malloc(npts * sizeof *fz)) || !(w = malloc(npts * sizeof *w)) || !(H = malloc(npts * sizeof *H))) {
        free(w);
        free(H);
        rc = cli_error(c, EXIT_RUNTIME, "out of memory");
        goto out;
    }
    (logsp ? sky_logspace : sky_linspace)(fmin, fmax, npts, fz);
    for (size_t k = 0; k < npts; k++) w[k] = 2.0 * PI * fz[k];
    sky_error e;
    if (quantity >= 0 && !(speed > 0 && isfinite(speed))) {
        free(w);
        free(H);
        rc = cli_error(c, EXIT_USAGE, "--input %s: a track quantity is seen at a speed, and model %s's parameter "
                       "speed is %g m/s: give --speed V (km/h) or --set speed=V (m/s) > 0", in_name ? in_name : "",
                       sky_model_file(m), speed);
        goto out;
    }
    if (quantity >= 0 ? sky_model_freqresp_quantity(m, (sky_model_quantity)quantity, (size_t)out_i, speed, w, npts, H, &e)
                      : sky_model_freqresp_n(m, (size_t)in, (size_t)out_i, w, npts, H, &e)) {
        free(w);
        free(H);
        rc = cli_lib_error(c, &e);
        goto out;
    }
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) { free(w); free(H); goto out; }
    FILE *o = sky_atomic_stream(f);
    fputs("f_hz,omega,re,im,mag,phase_deg\n", o);
    for (size_t k = 0; k < npts; k++) {
        double re = creal(H[k]) + 0.0, im = cimag(H[k]) + 0.0, mag = cabs(H[k]);
        double ph = isfinite(mag) ? atan2(im, re) * 180.0 / PI : NAN;
        double row[6] = {fz[k], w[k], re, im, mag, ph};
        for (int i = 0; i < 6; i++) { if (i) fputc(',', o); cli_csv_num(o, row[i]); }
        fputc('\n', o);
    }
    free(w);
    free(H);
    rc = cli_commit_output(c, f);
out:
    free(fz);
    sky_model_destroy(r.m);
    return rc;
}

/* --------------------------------------------------------------------- rms */

static const char rms_model_help[] =
    "Usage: skytrain rms --model FILE --spectrum NAME [--spectrum NAME]...\n"
    "                    [--band LMIN:LMAX] [--speeds SPEEDS] [--set NAME=VALUE]...\n"
    "\n"
    "RMS response of every model output over speed to random track irregularities\n"
    "(docs/models.md, \"RMS over speed\").  Each track quantity the model reads needs\n"
    "a spectrum, given once: a crosslevel spectrum excites the crosslevel inputs, an\n"
    "alignment one the alignment inputs, a vertical one vertical-left and\n"
    "vertical-right as two independent tracks of that spectrum (no coherence between\n"
    "them, nor between quantities); for a model without vertical inputs a vertical\n"
    "spectrum excites crosslevel as G_D = 2 G_v, as the built-in rms.  One quantity\n"
    "at x_i and x_j is one track, delayed:\n"
    "sigma^2 = sum_q int G_q(n) |sum_i (j w)^k_i e^(-j 2 pi n x_i) H_i(j w)|^2 dn,\n"
    "w = 2 pi v n, so the axle and bogie filtering comes from the input positions;\n"
    "adaptive Gauss-Kronrod to 1e-12 relative.  An undamped mode (Re lambda = 0)\n"
    "with its resonance in the band gives inf; an unstable model is refused.\n"
    "CSV: speed_kmh, then rms_NAME for every output in file order (in its unit), then\n"
    "rms_NAME_wd (m/s^2, Wd-weighted, EN 12299) for every output in m/s^2.\n"
    "\n"
    MODEL_HELP_COMMON
    "  --spectrum NAME    a standard spectrum (skytrain spectrum list), a .spec file,\n"
    "                     or a tabulated PSD (.csv); once per quantity\n"
    "  --quantity Q       what a .csv PSD holds: crosslevel, vertical or alignment\n"
    "                                                            [crosslevel]\n"
    "  --psd-rule R       how a .csv table is read: bins, loglog or auto   [auto]\n"
    "  --band LMIN:LMAX   wavelength band in m, for every spectrum [each its own]\n"
    "  --speeds SPEEDS    speeds in km/h: one (50), a list in increasing order\n"
    "                     (10,50,80), or F:T:S from F by S up to T    [5:100:5]\n"
    "\n"
    "Example:  skytrain rms --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 10:100:10\n\n";

int cli_model_rms(int argc, char **argv)
{
    model_run r;
    memset(&r, 0, sizeof r);
    cli *c = &r.c;
    struct option opts[64];
    const struct option own[] = {
        {"model", required_argument, NULL, OPT_M_MODEL}, {"set", required_argument, NULL, OPT_M_SET},
        {"spectrum", required_argument, NULL, OPT_SPECTRUM}, {"band", required_argument, NULL, OPT_BAND},
        {"quantity", required_argument, NULL, OPT_QUANTITY}, {"psd-rule", required_argument, NULL, OPT_PSD_RULE},
        {"speeds", required_argument, NULL, OPT_SPEEDS}, {0, 0, 0, 0}};
    cli_init(c, "rms", rms_model_help, own, opts);
    const char *speeds = "5:100:5", *spec[8];
    size_t nspec = 0;
    cli_excitation x;
    cli_excitation_init(&x);
    int rc;
    sky_spectrum *sp[8] = {0};
    double *res = NULL;
    CLI_LOOP(c, argc, argv, opts,
             case OPT_M_MODEL: r.model_arg = optarg; break;
             case OPT_M_SET: if ((rc = add_set(&r, optarg))) return rc; break;
             case OPT_SPEEDS: speeds = optarg; break;
             case OPT_SPECTRUM:
                 if (nspec == 8) return cli_error(c, EXIT_USAGE, "--spectrum given more than 8 times: once per quantity");
                 spec[nspec++] = optarg;
                 break;
             case OPT_BAND: case OPT_QUANTITY: case OPT_PSD_RULE:
                 if ((rc = cli_excitation_option(c, opt_, optarg, &x))) return rc;
                 break;)
    if (c->param_arg[sky_param_index("speed")])
        return cli_error(c, EXIT_USAGE, "takes its speeds from --speeds (50, 10,50,80 or FROM:TO:STEP), not --speed");
    if ((rc = model_finish(&r, argc, argv))) goto out;
    sky_range sr;
    if ((rc = cli_speeds(c, speeds, &sr))) goto out;
    sky_model *m = r.m;
    if (nspec == 0) {
        rc = cli_error(c, EXIT_USAGE, "needs --spectrum NAME, once for each track quantity the model reads");
        goto out;
    }
    sky_model_excitation ex;
    sky_model_excitation_init(&ex);
    const char *given[SKY_MODEL_QUANTITY_COUNT] = {0};
    int reads[SKY_MODEL_QUANTITY_COUNT] = {0};
    for (size_t i = 0; i < sky_model_ninputs(m); i++) {
        sky_model_quantity q;
        int order;
        double xi;
        sky_model_input(m, i, &q, &order, &xi);
        if ((int)q < SKY_MODEL_QUANTITY_COUNT) reads[q] = 1;   /* an external input (an actuator) is not excited */
    }
    for (size_t k = 0; k < nspec; k++) {
        if ((rc = cli_find_spectrum(c, spec[k], x.quantity, x.rule, &sp[k]))) goto out;
        sky_quantity sq = sky_spectrum_quantity(sp[k]);
        int q0, q1;   /* the model quantities this spectrum excites */
        if (sq == SKY_Q_CROSSLEVEL) q0 = q1 = SKY_MQ_CROSSLEVEL;
        else if (sq == SKY_Q_ALIGNMENT) q0 = q1 = SKY_MQ_ALIGNMENT;
        else if (sq == SKY_Q_VERTICAL && !reads[SKY_MQ_VERTICAL_LEFT] && !reads[SKY_MQ_VERTICAL_RIGHT])
            q0 = q1 = SKY_MQ_CROSSLEVEL;   /* two independent tracks: G_D = 2 G_v, as the built-in rms */
        else if (sq == SKY_Q_VERTICAL) { q0 = SKY_MQ_VERTICAL_LEFT; q1 = SKY_MQ_VERTICAL_RIGHT; }
        else {
            rc = cli_error(c, EXIT_USAGE, "--spectrum %s: %s %s spectrum excites no model input (use crosslevel, "
                           "alignment or vertical)", spec[k], strchr("aeiou", sky_quantity_name(sq)[0]) ? "an" : "a",
                           sky_quantity_name(sq));
            goto out;
        }
        if (!reads[q0] && !reads[q1]) {
            rc = cli_error(c, EXIT_USAGE, "--spectrum %s: %s %s spectrum, but model %s has no input reading %s; drop it",
                           spec[k], strchr("aeiou", sky_quantity_name(sq)[0]) ? "an" : "a", sky_quantity_name(sq),
                           sky_model_file(m),
                           q0 == q1 ? sky_model_quantity_name(q0) : "vertical-left or vertical-right");
            goto out;
        }
        for (int q = q0; q <= q1; q++) {
            if (given[q]) {
                rc = cli_error(c, EXIT_USAGE, "--spectrum %s and --spectrum %s both excite %s: give one spectrum per "
                               "quantity", given[q], spec[k], sky_model_quantity_name(q));
                goto out;
            }
            given[q] = spec[k];
            ex.spectrum[q] = sp[k];
            if (isnan(x.nmin)) sky_spectrum_band(sp[k], &ex.nmin[q], &ex.nmax[q]);
            else { ex.nmin[q] = x.nmin; ex.nmax[q] = x.nmax; }
        }
    }
    for (int q = 0; q < SKY_MODEL_QUANTITY_COUNT; q++)
        if (reads[q] && !given[q]) {
            size_t i = 0;
            for (sky_model_quantity qi; i < sky_model_ninputs(m); i++) {
                int order;
                double xi;
                sky_model_input(m, i, &qi, &order, &xi);
                if ((int)qi == q) break;
            }
            rc = cli_error(c, EXIT_USAGE, "model %s reads %s (input %s) but no --spectrum gives it: add %s spectrum",
                           sky_model_file(m), sky_model_quantity_name(q), sky_model_input_name(m, i),
                           q == SKY_MQ_CROSSLEVEL ? "a crosslevel" : q == SKY_MQ_ALIGNMENT ? "an alignment" : "a vertical");
            goto out;
        }
    const size_t no = sky_model_noutputs(m), ncol = 1 + 2 * no;
    if (!(res = malloc(sr.count * ncol * sizeof *res))) { rc = cli_error(c, EXIT_RUNTIME, "out of memory"); goto out; }
    /* the speeds on all cores, each its own integral (the bytes do not depend
     * on the threads); the first failing speed in order is reported */
    size_t bad = sr.count;
    sky_error e;
    sky_error_clear(&e);
    /* a model with a free parameter 'speed' gets each row's speed [m/s] in it
     * (as map --model does), one row after the other: the model changes */
    int ispeed = sky_model_param_index(m, "speed");
    int set_speed = ispeed >= 0 && !sky_model_param_derived(m, (size_t)ispeed);
#pragma omp parallel for schedule(dynamic, 1) if (!set_speed)
    for (size_t k = 0; k < sr.count; k++) {
        double *row = res + ncol * k;
        sky_error ek;
        row[0] = sky_range_value(&sr, k);
        if ((set_speed && sky_model_set(m, "speed", row[0] / 3.6, &ek)) ||
            sky_model_rms(m, &ex, row[0] / 3.6, row + 1, row + 1 + no, &ek)) {
#pragma omp critical
            if (k < bad) { bad = k; e = ek; }
        }
    }
    if (bad < sr.count) { rc = cli_lib_error(c, &e); goto out; }
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    fputs("speed_kmh", o);
    for (size_t i = 0; i < no; i++) fprintf(o, ",rms_%s", sky_model_output_name(m, i));
    for (size_t i = 0; i < no; i++)
        if (strcmp(sky_model_output_unit(m, i), "m/s^2") == 0) fprintf(o, ",rms_%s_wd", sky_model_output_name(m, i));
    fputc('\n', o);
    for (size_t k = 0; k < sr.count; k++) {
        const double *row = res + ncol * k;
        cli_csv_num(o, row[0]);
        for (size_t i = 0; i < no; i++) { fputc(',', o); cli_csv_num(o, row[1 + i]); }
        for (size_t i = 0; i < no; i++)
            if (strcmp(sky_model_output_unit(m, i), "m/s^2") == 0) { fputc(',', o); cli_csv_num(o, row[1 + no + i]); }
        fputc('\n', o);
    }
    rc = cli_commit_output(c, f);
out:
    free(res);
    for (size_t k = 0; k < nspec; k++) sky_spectrum_destroy(sp[k]);
    sky_model_destroy(r.m);
    return rc;
}

/* ---------------------------------------------------------------- simulate */

static const char simulate_model_help[] =
    "Usage: skytrain simulate --model FILE --track PROFILE --speed V [--set NAME=VALUE]...\n"
    "\n"
    "The model driven by a track profile at speed V (docs/models.md, \"Driven by a\n"
    "profile\"): each profile column is taken as band-limited (its periodic extension,\n"
    "harmonics up to 1/(2 dx); a trend across the join is taken out and added back),\n"
    "resampled by FFT to at least 200 Hz (the Wd filter's) and 4 samples per period of\n"
    "v/(2 dx), as simulate --track.  Every input reads its quantity at its own position,\n"
    "delayed exactly (each harmonic times e^(j 2 pi n s)), and its derivatives exactly\n"
    "(times (j w)^k).  The derivative inputs are taken out of the state equation, which\n"
    "is discretised exactly with first-order hold between the samples; from rest where\n"
    "every axle first lies on the profile.  Columns the inputs read: crosslevel from\n"
    "'crosslevel' (or left - right), alignment from 'alignment', vertical-left from\n"
    "'left', vertical-right from 'right'.\n"
    "CSV: t_s (from the profile's first sample), x_m (the middle of the axle span), then\n"
    "every output in file order as NAME_UNIT (the unit with / as p and ^ dropped:\n"
    "m/s^2 -> mps2).\n"
    "\n"
    MODEL_HELP_COMMON
    "  --track FILE       the profile (CSV, x in m; docs/profiles.md)\n"
    "  --speed V          vehicle speed, km/h (or m/s with the suffix); also sets the\n"
    "                     model parameter speed where the model has one\n"
    "\n"
    "Example:  skytrain simulate --model meisinger-cabin --track t.csv --speed 50 -o run.csv\n\n";

int cli_model_simulate(int argc, char **argv)
{
    model_run r;
    memset(&r, 0, sizeof r);
    cli *c = &r.c;
    struct option opts[64];
    enum { OPT_M_TRACK = OPT_M_OUTPUT + 1 };
    const struct option own[] = {{"model", required_argument, NULL, OPT_M_MODEL},
                                 {"set", required_argument, NULL, OPT_M_SET},
                                 {"track", required_argument, NULL, OPT_M_TRACK}, {0, 0, 0, 0}};
    cli_init(c, "simulate", simulate_model_help, own, opts);
    const char *track = NULL;
    int rc;
    sky_profile *prof = NULL;
    sky_model_run run = {0};
    CLI_LOOP(c, argc, argv, opts,
             case OPT_M_MODEL: r.model_arg = optarg; break;
             case OPT_M_SET: if ((rc = add_set(&r, optarg))) return rc; break;
             case OPT_M_TRACK: track = optarg; break;)
    /* the speed drives the run whether or not the model has a parameter 'speed' */
    const int isp = sky_param_index("speed");
    const char *speed_arg = c->param_arg[isp];
    double v = NAN;
    sky_error e;
    sky_error_clear(&e);
    if (speed_arg && sky_parse_speed(speed_arg, &v, &e)) return cli_error(c, EXIT_USAGE, "--speed: %s", e.msg);
    c->param_arg[isp] = NULL;
    if ((rc = model_finish(&r, argc, argv))) goto out;
    sky_model *m = r.m;
    if (!track) { rc = cli_error(c, EXIT_USAGE, "--model needs --track PROFILE (the profile to drive the model with)"); goto out; }
    if (!speed_arg) { rc = cli_error(c, EXIT_USAGE, "--track needs --speed V (km/h)"); goto out; }
    if (!(v > 0)) { rc = cli_error(c, EXIT_USAGE, "--track needs --speed > 0 (got %s)", speed_arg); goto out; }
    if (sky_model_param_index(m, "speed") >= 0 && sky_model_set(m, "speed", v, &e)) {
        rc = cli_error(c, EXIT_USAGE, "--speed %s: %s", speed_arg, e.msg);
        goto out;
    }
    if (sky_profile_read(track, &prof, &e)) { rc = cli_input_error(c, &e); goto out; }
    if (sky_model_simulate(m, prof, v, sky_wfilter_min_rate(SKY_W_D), &run, &e)) {
        rc = e.code == SKY_ENOMEM ? cli_lib_error(c, &e) : cli_error(c, cli_status_for(e.code), "%s: %s", track, e.msg);
        goto out;
    }
    sky_atomic_file *f;
    if ((rc = cli_open_output(c, &f))) goto out;
    FILE *o = sky_atomic_stream(f);
    const size_t no = run.noutputs;
    fputs("t_s,x_m", o);
    for (size_t i = 0; i < no; i++) {
        fprintf(o, ",%s_", sky_model_output_name(m, i));
        for (const char *u = sky_model_output_unit(m, i); *u; u++) {
            if (*u == '/') fputc('p', o);
            else if (*u == '^' || *u == ' ' || *u == '*' || *u == ',') continue;
            else fputc(*u, o);
        }
    }
    fputc('\n', o);
    for (size_t k = 0; k < run.rows; k++) {
        cli_csv_num(o, run.t_first + (double)k * run.dt);
        fputc(',', o);
        cli_csv_num(o, run.x_first + (double)k * run.dt * v);
        for (size_t i = 0; i < no; i++) { fputc(',', o); cli_csv_num(o, run.y[k * no + i]); }
        fputc('\n', o);
    }
    rc = cli_commit_output(c, f);
out:
    sky_model_run_free(&run);
    sky_profile_destroy(prof);
    sky_model_destroy(r.m);
    return rc;
}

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
    "                     NAME.model in models/, $SKYTRAIN_MODELS and the installed\n"      \
    "                     share/skytrain/models (e.g. meisinger-cabin)\n"                   \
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
    static char beside[4096];
    const char *dirs[4];
    size_t nd = 0;
    dirs[nd++] = "models";
    const char *env = getenv("SKYTRAIN_MODELS");
    if (env && *env) dirs[nd++] = env;
    ssize_t bl = readlink("/proc/self/exe", beside, sizeof beside - 40);
    if (bl > 0) {
        beside[bl] = '\0';
        char *slash = strrchr(beside, '/');
        if (slash) { strcpy(slash, "/../share/skytrain/models"); dirs[nd++] = beside; }
    }
    dirs[nd++] = SKYTRAIN_DATADIR "/models";
    for (size_t i = 0; i < nd; i++) {
        char path[8192];
        int k = snprintf(path, sizeof path, "%s/%s.model", dirs[i], arg);
        if (k < 0 || (size_t)k >= sizeof path || access(path, F_OK) != 0) continue;
        if (sky_model_load(path, m, &e)) return cli_input_error(c, &e);
        return 0;
    }
    return cli_error(c, EXIT_USAGE, "--model %s: no such file, and no %s.model in models/, $SKYTRAIN_MODELS or %s "
                     "(give a path, or a shipped model such as meisinger-cabin)", arg, arg, SKYTRAIN_DATADIR "/models");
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

static void json_str(FILE *o, const char *s)
{
    fputc('"', o);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\') { fputc('\\', o); fputc(ch, o); }
        else if (ch < 0x20) fprintf(o, "\\u%04x", ch);
        else fputc(ch, o);
    }
    fputc('"', o);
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
        fputs("{\"model\": ", o); json_str(o, sky_model_title(m));
        fputs(", \"file\": ", o); json_str(o, sky_model_file(m));
        fprintf(o, ", \"states\": %zu, \"inputs\": %zu, \"outputs\": %zu, \"parameters\": [", sky_model_nstates(m),
                sky_model_ninputs(m), sky_model_noutputs(m));
        for (size_t i = 0; i < np; i++) {
            fputs(i ? ", {\"name\": " : "{\"name\": ", o); json_str(o, sky_model_param_name(m, i));
            fputs(", \"value\": ", o); cli_json_num(o, sky_model_param_value(m, i));
            fputs(", \"expression\": ", o); json_str(o, sky_model_param_expr(m, i));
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
                json_str(o, sky_model_state_name(m, i));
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

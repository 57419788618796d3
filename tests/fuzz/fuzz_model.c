/* libFuzzer target: model files (sky_model_parse, src/model_file.c with
 * muparser expressions, docs/models.md).
 * Invariants: on success n >= 1, every entry of A, B, C, D finite, every
 * input position finite and >= 0, a name for every state, input, output and
 * parameter, every parameter value finite; freqresp at omega = 1 succeeds (a
 * number or +inf), and for n <= 40 modes either succeed with residuals within
 * the bound or fail with a message.  On failure: a message that starts with
 * the file name, and a "FILE:LINE: " it names lies inside the input.  (A
 * shape error can depend on a later section, so the cut-after-LINE check of
 * the other targets does not apply here.) */
#include "fuzz_common.h"
#include <complex.h>
#include <math.h>

static const char fuzz_model_name[] = "fuzz.model";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sky_model *m = NULL;
    sky_error e;
    int rc = sky_model_parse((const char *)data, size, fuzz_model_name, &m, &e);
    if (rc) {
        FUZZ_CHECK(m == NULL);
        fuzz_check_error(rc, &e);
        size_t nl = strlen(fuzz_model_name);
        if (rc != SKY_ENOMEM) {
            FUZZ_CHECK(strncmp(e.msg, fuzz_model_name, nl) == 0 && e.msg[nl] == ':');
            if (e.msg[nl + 1] >= '0' && e.msg[nl + 1] <= '9') fuzz_check_parse_error(&e, fuzz_model_name, data, size);
        }
        return 0;
    }
    size_t n = sky_model_nstates(m), ni = sky_model_ninputs(m), no = sky_model_noutputs(m);
    FUZZ_CHECK(n >= 1);
    const double *A = sky_model_A(m), *B = sky_model_B(m), *C = sky_model_C(m), *D = sky_model_D(m);
    for (size_t i = 0; i < n * n; i++) FUZZ_CHECK(isfinite(A[i]));
    for (size_t i = 0; i < n * ni; i++) FUZZ_CHECK(isfinite(B[i]));
    for (size_t i = 0; i < no * n; i++) FUZZ_CHECK(isfinite(C[i]));
    for (size_t i = 0; i < no * ni; i++) FUZZ_CHECK(isfinite(D[i]));
    for (size_t i = 0; i < n; i++) FUZZ_CHECK(sky_model_state_name(m, i) != NULL);
    for (size_t i = 0; i < ni; i++) {
        double x;
        int order;
        sky_model_quantity q;
        FUZZ_CHECK(sky_model_input(m, i, &q, &order, &x) == SKY_OK);
        FUZZ_CHECK(isfinite(x) && x >= 0 && order >= 0 && order <= 2 && sky_model_quantity_name((int)q));
        FUZZ_CHECK(sky_model_input_name(m, i) != NULL);
    }
    for (size_t i = 0; i < no; i++) FUZZ_CHECK(sky_model_output_name(m, i) && *sky_model_output_unit(m, i));
    for (size_t i = 0; i < sky_model_nparams(m); i++)
        FUZZ_CHECK(isfinite(sky_model_param_value(m, i)) && sky_model_param_expr(m, i));
    if (ni && no) {
        double complex H;
        FUZZ_CHECK(sky_model_freqresp(m, 0, 0, 1.0, &H, &e) == SKY_OK);
        FUZZ_CHECK(!isnan(creal(H)) || !isfinite(cabs(H)));
    }
    if (n <= 40) {
        sky_mode md[40];
        double res[40];
        int mrc = sky_model_modes(m, md, NULL, res, &e);
        if (mrc) fuzz_check_error(mrc, &e);
        else
            for (size_t k = 0; k < n; k++) FUZZ_CHECK(res[k] <= SKY_MODEL_RESIDUAL_BOUND(n));
    }
    sky_model_destroy(m);
    return 0;
}

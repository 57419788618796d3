/* Quadrature rules shared by the library's modules. */
#include <math.h>
#include "internal.h"

/* Gauss–Kronrod 10/21 (QUADPACK qk21 nodes and weights). */
const double sky_gk21_x[11] = {
    0.995657163025808080735527280689003, 0.973906528517171720077964012084452,
    0.930157491355708226001207180059508, 0.865063366688984510732096688423493,
    0.780817726586416897063717578345042, 0.679409568299024406234327365114874,
    0.562757134668604683339000099272694, 0.433395394129247190799265943165784,
    0.294392862701460198131126603103866, 0.148874338981631210884826001129720, 0.0};
const double sky_gk21_wk[11] = {
    0.011694638867371874278064396062192, 0.032558162307964727478818972459390,
    0.054755896574351996031381300244580, 0.075039674810919952767043140916190,
    0.093125454583697605535065465083366, 0.109387158802297641899210590325805,
    0.123491976262065851077208745829787, 0.134709217311473325928054001771707,
    0.142775938577060080797094273138717, 0.147739104901338491374841515972068,
    0.149445554002916905664936468389821};
const double sky_gk21_wg[5] = {
    0.066671344308688137593568809893332, 0.149451349150580593145776339657697,
    0.219086362515982043995534934228163, 0.269266719309996355091226921569469,
    0.295524224714752870173892994651338};


/* ---- globally adaptive Gauss–Kronrod over breakpoints, many outputs ------- */

/* One 21-point panel [P.a, P.b]: its nout values and error estimates. */
static int gk21_panel(sky_quad_fn fn, void *ctx, size_t nout, double a, double b, double *fx, double *val,
                      double *er, sky_error *err)
{
    double c = 0.5 * (a + b), h = 0.5 * (b - a), x[21];
    x[0] = c;
    for (int j = 0; j < 10; j++) { x[1 + 2 * j] = c - h * sky_gk21_x[j]; x[2 + 2 * j] = c + h * sky_gk21_x[j]; }
    int rc = fn(ctx, x, 21, fx, err);
    if (rc) return rc;
    for (size_t q = 0; q < nout; q++) {
        double k = sky_gk21_wk[10] * fx[q], g = 0;
        for (int j = 0; j < 10; j++) {
            double s = fx[(size_t)(1 + 2 * j) * nout + q] + fx[(size_t)(2 + 2 * j) * nout + q];
            k += sky_gk21_wk[j] * s;
            if (j % 2 == 1) g += sky_gk21_wg[j / 2] * s;
        }
        val[q] = k * h;
        er[q] = fabs((k - g) * h);
    }
    return SKY_OK;
}

static double quad_key(const double *er, const double *tv, size_t nout)
{
    double e = 0;
    for (size_t q = 0; q < nout; q++)
        if (tv[q] != 0) e = fmax(e, er[q] / fabs(tv[q]));
    return isnan(e) ? INFINITY : e;
}

static void quad_heap_down(size_t *h, size_t n, const double *key, size_t i)
{
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, m = i;
        if (l < n && key[h[l]] > key[h[m]]) m = l;
        if (r < n && key[h[r]] > key[h[m]]) m = r;
        if (m == i) return;
        size_t t = h[i]; h[i] = h[m]; h[m] = t;
        i = m;
    }
}

static void quad_heap_up(size_t *h, const double *key, size_t i)
{
    while (i > 0) {
        size_t up = (i - 1) / 2;
        if (!(key[h[i]] > key[h[up]])) return;
        size_t t = h[i]; h[i] = h[up]; h[up] = t;
        i = up;
    }
}

static void quad_sums(const double *val, const double *er, size_t np, size_t nout, double *tv, double *te)
{
    for (size_t q = 0; q < nout; q++) tv[q] = te[q] = 0;
    for (size_t i = 0; i < np; i++)
        for (size_t q = 0; q < nout; q++) { tv[q] += val[i * nout + q]; te[q] += er[i * nout + q]; }
}

int sky_quad_adaptive(sky_quad_fn fn, void *ctx, size_t nout, const double *brk, size_t nbrk, double rtol,
                      size_t max_bisect, double *total, sky_error *err)
{
    const size_t max_panels = nbrk + max_bisect;
    double *ab = sky_malloc(2 * max_panels * sizeof *ab);
    double *val = sky_malloc(max_panels * nout * sizeof *val), *er = sky_malloc(max_panels * nout * sizeof *er);
    double *tv = sky_malloc(4 * nout * sizeof *tv), *fx = sky_malloc(21 * nout * sizeof *fx);
    size_t *heap = sky_malloc(max_panels * sizeof *heap);
    double *key = sky_malloc(max_panels * sizeof *key);
    int rc = SKY_OK;
    if (!ab || !val || !er || !tv || !fx || !heap || !key) {
        rc = sky_fail(err, SKY_ENOMEM, "out of memory for the quadrature");
        goto out;
    }
    double *te = tv + nout, *fe = tv + 2 * nout;
    size_t np = 0;
    for (size_t i = 0; i + 1 < nbrk; i++) {
        if (!(brk[i + 1] > brk[i])) continue;
        ab[2 * np] = brk[i];
        ab[2 * np + 1] = brk[i + 1];
        if ((rc = gk21_panel(fn, ctx, nout, brk[i], brk[i + 1], fx, val + np * nout, er + np * nout, err))) goto out;
        np++;
    }
    quad_sums(val, er, np, nout, tv, te);
    for (size_t i = 0; i < np; i++) { key[i] = quad_key(er + i * nout, tv, nout); heap[i] = i; }
    for (size_t i = np / 2; i-- > 0;) quad_heap_down(heap, np, key, i);
    for (size_t it = 1;; it++) {
        if (it % 4096 == 0) quad_sums(val, er, np, nout, tv, te);   /* no drift of the running sums */
        int done = 1, finite = 1;   /* each output on its own: their sum may overflow when none does */
        for (size_t q = 0; q < nout; q++) {
            if (!(te[q] <= rtol * fabs(tv[q])) && tv[q] != 0) done = 0;
            finite &= isfinite(tv[q]) != 0;
        }
        if (!finite) {
            size_t at = 0;
            for (size_t i = 0, hit = 0; i < np && !hit; i++)
                for (size_t q = 0; q < nout && !hit; q++)
                    if (!isfinite(val[i * nout + q])) { at = i; hit = 1; }
            rc = sky_fail(err, SKY_EDOMAIN,
                          "the RMS integrand is not finite between n = %g and %g cycles/m (wavelengths %g to %g m): "
                          "the response or the spectrum leaves the range of a double there; narrow the band",
                          ab[2 * at], ab[2 * at + 1], 1 / ab[2 * at + 1], 1 / ab[2 * at]);
            break;
        }
        if (done || np == 0) break;
        if (np == max_panels) {
            rc = sky_fail(err, SKY_EQUAD,
                          "quadrature did not reach %.0e relative in %zu panels over n = %g to %g cycles/m "
                          "(wavelengths %g to %g m); a narrower band may converge",
                          rtol, max_panels, brk[0], brk[nbrk - 1], 1 / brk[nbrk - 1], 1 / brk[0]);
            break;
        }
        size_t w = heap[0];
        double a = ab[2 * w], b = ab[2 * w + 1], mid = 0.5 * (a + b);
        if (!(mid > a && mid < b)) break;   /* cannot split further */
        for (size_t q = 0; q < nout; q++) { tv[q] -= val[w * nout + q]; te[q] -= er[w * nout + q]; }
        ab[2 * np] = mid;
        ab[2 * np + 1] = b;
        ab[2 * w + 1] = mid;
        if ((rc = gk21_panel(fn, ctx, nout, a, mid, fx, val + w * nout, er + w * nout, err))) goto out;
        if ((rc = gk21_panel(fn, ctx, nout, mid, b, fx, val + np * nout, er + np * nout, err))) goto out;
        for (size_t q = 0; q < nout; q++) {
            tv[q] += val[w * nout + q] + val[np * nout + q];
            te[q] += er[w * nout + q] + er[np * nout + q];
        }
        key[w] = quad_key(er + w * nout, tv, nout);
        quad_heap_down(heap, np, key, 0);
        key[np] = quad_key(er + np * nout, tv, nout);
        heap[np] = np;
        quad_heap_up(heap, key, np);
        np++;
    }
    if (rc == SKY_OK || rc == SKY_EDOMAIN || rc == SKY_EQUAD) quad_sums(val, er, np, nout, total, fe);
out:
    sky_free(ab); sky_free(val); sky_free(er); sky_free(tv); sky_free(fx); sky_free(heap); sky_free(key);
    return rc;
}

/* skytrain — the model type's private layout, shared by src/model.c (the
 * object, evaluation, frequency response, modes) and src/model_file.c (the
 * model file parser). */
#ifndef SKYTRAIN_MODEL_IMPL_H
#define SKYTRAIN_MODEL_IMPL_H

#include "internal.h"
#include "skytrain/model.h"

typedef struct sky_mparam {
    char *name, *expr;   /* expr as written; after sky_model_set, the value as text */
    int line;            /* file line (0: none)                                     */
    int derived;         /* the expression names another parameter                  */
} sky_mparam;

typedef struct sky_minput {
    char *name, *xexpr;  /* position expression [m] */
    int quantity, order, line;
} sky_minput;

typedef struct sky_mnamed {
    char *name, *text;   /* output: its unit; state: its description (may be "") */
    int line;
} sky_mnamed;

/* One matrix of [ss] as written: rows × cols entries, row-major here, each
 * with the line it is on; zero = the shorthand "M = 0" (any shape). */
typedef struct sky_mmatrix {
    int given, zero, line;
    size_t rows, cols, nent;
    char **ent;
    int *ent_line;
} sky_mmatrix;

/* The matrices a file may give: [ss] A B C D, [mck] M C K F Cq Cv Ca D. */
enum { SKY_MAT_A, SKY_MAT_B, SKY_MAT_C, SKY_MAT_D, SKY_MAT_M, SKY_MAT_CD, SKY_MAT_K, SKY_MAT_F, SKY_MAT_CQ,
       SKY_MAT_CV, SKY_MAT_CA, SKY_MAT_DM, SKY_MAT_COUNT };
extern const char *const sky_mat_names[SKY_MAT_COUNT];

struct sky_model {
    char *file, *title;
    size_t n, ni, no, np, nst;  /* nst: entries of st (n once parsed) */
    size_t ndof, ndof_cap;       /* [mck] form: degrees of freedom (0: [ss])   */
    sky_mparam *par;
    sky_minput *in;
    sky_mnamed *out, *st, *dof;
    sky_mmatrix mat[SKY_MAT_COUNT];
    double *pval;                /* parameter values (the parser's variables)  */
    double *xpos;                /* input positions [m]                         */
    double *A, *B, *C, *D;       /* evaluated, column-major                     */
    void *parser;                /* muparser handle, variables bound to pval    */
};

/* Evaluate every parameter (in file order), position and matrix entry into
 * the model's arrays; on failure the arrays are left as they were. */
int sky_model_eval(sky_model *m, sky_error *err);
/* Free everything the model holds (NULL is a no-op). */
void sky_model_free_parts(sky_model *m);

#endif

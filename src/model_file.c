/* skytrain — the model file parser (format: docs/models.md).  It checks the
 * structure (sections, names, shapes); the values are evaluated by
 * sky_model_eval in src/model.c. */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model_impl.h"

enum { SEC_NONE, SEC_MODEL, SEC_PARAMS, SEC_INPUTS, SEC_OUTPUTS, SEC_STATES, SEC_SS, SEC_DOFS, SEC_MCK, NSEC };
static const char *const sec_names[NSEC] = {"", "model", "parameters", "inputs", "outputs", "states", "ss", "dofs",
                                            "mck"};
const char *const sky_mat_names[SKY_MAT_COUNT] = {"A", "B", "C", "D", "M", "C", "K", "F", "Cq", "Cv", "Ca", "D"};

/* The names muparser knows itself (functions and constants) and "pi": no
 * parameter may take them. */
static const char *const reserved[] = {
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
    "log2", "log10", "log", "ln", "exp", "sqrt", "sign", "rint", "abs", "min", "max", "sum", "avg",
    "_pi", "_e", "pi"};

typedef struct pstate {
    const char *file;
    sky_model *m;
    sky_error *err;
    size_t cap_par, cap_in, cap_out, cap_st;
} pstate;

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t k = strlen(s);
    while (k > 0 && (s[k - 1] == ' ' || s[k - 1] == '\t')) s[--k] = '\0';
    return s;
}

/* A name: a letter or _, then letters, digits and _, at most NAME_MAX_LEN
 * bytes (the derived names, NAME_d for a rate, are formed in fixed buffers:
 * a longer name was cut and two names could clash; found in review). */
#define NAME_MAX_LEN 64   /* below muparser's own limit on identifiers */
static int is_ident(const char *s)
{
    if (strlen(s) > NAME_MAX_LEN) return 0;
    if (!(isalpha((unsigned char)*s) || *s == '_')) return 0;
    for (s++; *s; s++)
        if (!(isalnum((unsigned char)*s) || *s == '_')) return 0;
    return 1;
}

static int grow(void **p, size_t *cap, size_t n, size_t size)
{
    if (n < *cap) return 0;
    size_t nc = *cap ? 2 * *cap : 16;
    void *q = sky_realloc(*p, nc * size);
    if (!q) return -1;
    *p = q;
    *cap = nc;
    return 0;
}

#define NOMEM(ps) sky_fail((ps)->err, SKY_ENOMEM, "%s: out of memory reading the model", (ps)->file)

/* Name i of a list of structs whose first member is the name. */
static int find_name(char *const *names, size_t n, size_t stride, const char *name)
{
    for (size_t i = 0; i < n; i++) {
        const char *s = *(char *const *)((const char *)names + i * stride);
        if (strcmp(s, name) == 0) return (int)i;
    }
    return -1;
}

static int add_param(pstate *ps, int line, const char *name, const char *expr)
{
    sky_model *m = ps->m;
    if (!is_ident(name))
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: '%s' is not a parameter name (letters, digits and _, "
                        "starting with a letter or _, at most 64)", ps->file, line, name);
    for (size_t i = 0; i < sizeof reserved / sizeof reserved[0]; i++)
        if (strcmp(name, reserved[i]) == 0)
            return sky_fail(ps->err, SKY_EPARSE, "%s:%d: '%s' is a built-in name of the expressions; call the "
                            "parameter otherwise", ps->file, line, name);
    int k = m->np ? find_name(&m->par[0].name, m->np, sizeof m->par[0], name) : -1;
    if (k >= 0)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: parameter '%s' defined twice (first at line %d); "
                        "give it once", ps->file, line, name, m->par[k].line);
    if (!*expr) return sky_fail(ps->err, SKY_EPARSE, "%s:%d: parameter '%s' has no value (NAME = EXPRESSION)",
                                ps->file, line, name);
    if (m->np >= SKY_MODEL_MAX_PARAMS)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: more than %d parameters", ps->file, line, SKY_MODEL_MAX_PARAMS);
    if (grow((void **)&m->par, &ps->cap_par, m->np, sizeof *m->par)) return NOMEM(ps);
    sky_mparam *p = &m->par[m->np];
    memset(p, 0, sizeof *p);
    p->line = line;
    if (!(p->name = sky_strdup(name)) || !(p->expr = sky_strdup(expr))) {
        sky_free(p->name);
        sky_free(p->expr);
        return NOMEM(ps);
    }
    m->np++;
    return 0;
}

/* NAME = QUANTITY['|''] at X */
static int add_input(pstate *ps, int line, const char *name, char *val)
{
    sky_model *m = ps->m;
    if (!is_ident(name))
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: '%s' is not an input name (letters, digits and _, at most 64)", ps->file,
                        line, name);
    if (m->ni && find_name(&m->in[0].name, m->ni, sizeof m->in[0], name) >= 0)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: input '%s' defined twice", ps->file, line, name);
    if (m->ni >= SKY_MODEL_MAX_IO)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: more than %d inputs", ps->file, line, SKY_MODEL_MAX_IO);
    char *s = val;
    size_t qlen = 0;
    while (isalpha((unsigned char)s[qlen]) || s[qlen] == '-') qlen++;
    /* NAME = external [UNIT]: an actuator's force or torque, not from the track */
    if (qlen == 8 && strncmp(s, "external", 8) == 0 && (s[8] == '\0' || s[8] == ' ' || s[8] == '\t')) {
        const char *rest = s + 8 + strspn(s + 8, " \t");
        if (strncmp(rest, "at", 2) == 0 && (rest[2] == '\0' || rest[2] == ' ' || rest[2] == '\t'))
            return sky_fail(ps->err, SKY_EPARSE, "%s:%d: input '%s': an external input (an actuator) has no "
                            "position on the track: drop 'at ...'", ps->file, line, name);
        if (grow((void **)&m->in, &ps->cap_in, m->ni, sizeof *m->in)) return NOMEM(ps);
        sky_minput *in = &m->in[m->ni];
        memset(in, 0, sizeof *in);
        in->quantity = SKY_MQ_EXTERNAL;
        in->line = line;
        if (!(in->name = sky_strdup(name)) || !(in->xexpr = sky_strdup("0"))) {
            sky_free(in->name);
            sky_free(in->xexpr);
            return NOMEM(ps);
        }
        m->ni++;
        return 0;
    }
    char q[32];
    snprintf(q, sizeof q, "%.*s", (int)(qlen < sizeof q ? qlen : sizeof q - 1), s);
    int quantity = qlen < sizeof q ? sky_model_quantity_parse(q) : -1;
    if (quantity < 0)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: input '%s': '%.*s' is not a track quantity (crosslevel, "
                        "alignment, vertical-left or vertical-right, then ' or '' for a derivative, then at X)",
                        ps->file, line, name, (int)(qlen ? qlen : strcspn(s, " \t")), s);
    s += qlen;
    int order = 0;
    while (*s == '\'') { order++; s++; }
    if (order > 2)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: input '%s': at most the second derivative ('') of %s",
                        ps->file, line, name, q);
    if (!(*s == ' ' || *s == '\t') || (s = trim(s), strncmp(s, "at", 2) != 0) ||
        !(s[2] == ' ' || s[2] == '\t' || s[2] == '\0'))
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: input '%s': expected 'QUANTITY at X' (X: position in m "
                        "behind the first axle), got '%s'", ps->file, line, name, val);
    s = trim(s + 2);
    if (!*s)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: input '%s': no position after 'at' (X in m)", ps->file,
                        line, name);
    if (grow((void **)&m->in, &ps->cap_in, m->ni, sizeof *m->in)) return NOMEM(ps);
    sky_minput *in = &m->in[m->ni];
    memset(in, 0, sizeof *in);
    in->quantity = quantity;
    in->order = order;
    in->line = line;
    if (!(in->name = sky_strdup(name)) || !(in->xexpr = sky_strdup(s))) {
        sky_free(in->name);
        sky_free(in->xexpr);
        return NOMEM(ps);
    }
    m->ni++;
    return 0;
}

static int add_named(pstate *ps, int line, const char *what, sky_mnamed **list, size_t *n, size_t *cap,
                     const char *name, const char *text, int need_text)
{
    if (!is_ident(name))
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: '%s' is not %s name (letters, digits and _, at most 64)", ps->file, line,
                        name, what);
    if (*n && find_name(&(*list)[0].name, *n, sizeof **list, name) >= 0)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: '%s' defined twice in this section", ps->file, line, name);
    if (need_text && !*text)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: output '%s' has no unit (NAME = UNIT, e.g. m/s^2, rad, m, "
                        "N; - for none)", ps->file, line, name);
    if (*n >= SKY_MODEL_MAX_STATES)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: more than %d entries", ps->file, line, SKY_MODEL_MAX_STATES);
    if (grow((void **)list, cap, *n, sizeof **list)) return NOMEM(ps);
    sky_mnamed *e = &(*list)[*n];
    memset(e, 0, sizeof *e);
    e->line = line;
    if (!(e->name = sky_strdup(name)) || !(e->text = sky_strdup(text))) {
        sky_free(e->name);
        sky_free(e->text);
        return NOMEM(ps);
    }
    (*n)++;
    return 0;
}

/* Split the text of a matrix (lines joined by '\n', the first at line0) into
 * rows at ';' and entries at ',' (outside parentheses). */
static int split_matrix(pstate *ps, sky_mmatrix *mx, const char *name, char *text, int line0)
{
    size_t cap = 0, count = 0, rows = 0, cols = 0, rowlen = 0;
    int line = line0, depth = 0;
    char *start = text;
    int start_line = line0;
    for (char *s = text;; s++) {
        char c = *s;
        if (c == '(') depth++;
        if (c == ')') depth--;
        if (c == '\0' || (depth == 0 && (c == ',' || c == ';'))) {
            *s = '\0';
            /* the line of the entry: where its first non-blank character is */
            int eline = start_line;
            char *e = start;
            while (*e == ' ' || *e == '\t' || *e == '\n') { if (*e == '\n') eline++; e++; }
            for (char *t = e; *t; t++) if (*t == '\n') *t = ' ';
            e = trim(e);
            int last_of_row = (c == ';' || c == '\0');
            if (!*e) {
                /* an empty row after a final ';', or an empty matrix */
                if (last_of_row && rowlen == 0) { if (c == '\0') break; start = s + 1; start_line = line; continue; }
                return sky_fail(ps->err, SKY_EPARSE, "%s:%d: %s: empty entry in row %zu (entries are separated by "
                                "',', rows by ';')", ps->file, eline, name, rows + 1);
            }
            if (count == cap) {
                size_t nc = cap ? 2 * cap : 16;
                char **ne = sky_realloc(mx->ent, nc * sizeof *ne);
                if (!ne) return NOMEM(ps);
                mx->ent = ne;
                int *nl = sky_realloc(mx->ent_line, nc * sizeof *nl);
                if (!nl) return NOMEM(ps);
                mx->ent_line = nl;
                cap = nc;
            }
            if (!(mx->ent[count] = sky_strdup(e))) return NOMEM(ps);
            mx->ent_line[count++] = eline;
            mx->nent = count;
            rowlen++;
            if (last_of_row) {
                if (rows == 0) cols = rowlen;
                else if (rowlen != cols)
                    return sky_fail(ps->err, SKY_EPARSE, "%s:%d: %s: row %zu has %zu entries, row 1 has %zu; every "
                                    "row needs the same number", ps->file, eline, name, rows + 1, rowlen, cols);
                rows++;
                rowlen = 0;
            }
            if (c == '\0') break;
            start = s + 1;
            start_line = line;
            continue;
        }
        if (c == '\n') line++;
    }
    if (depth != 0)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: %s: unbalanced parentheses", ps->file, line0, name);
    mx->rows = rows;
    mx->cols = cols;
    mx->given = 1;
    mx->line = line0;
    mx->zero = (count == 1 && strcmp(mx->ent[0], "0") == 0);
    return 0;
}

static int check_one(pstate *ps, int k, size_t r, size_t c, const char *why, int required)
{
    sky_model *m = ps->m;
    sky_mmatrix *x = &m->mat[k];
    const char *sec = k >= SKY_MAT_M ? "[mck]" : "[ss]";
    if (!x->given) {
        if (!required || r * c == 0) return 0;
        return sky_fail(ps->err, SKY_EPARSE, "%s: %s has no %s; it must be %zu×%zu (%s)", ps->file, sec,
                        sky_mat_names[k], r, c, why);
    }
    if (x->zero || (x->rows == r && x->cols == c)) return 0;
    return sky_fail(ps->err, SKY_EPARSE, "%s:%d: %s is %zu×%zu; it must be %zu×%zu (%s: %zu %s, %zu inputs, "
                    "%zu outputs)", ps->file, x->line, sky_mat_names[k], x->rows, x->cols, r, c, why,
                    k >= SKY_MAT_M ? m->ndof : m->n, k >= SKY_MAT_M ? "degrees of freedom" : "states", m->ni, m->no);
}

/* Shapes.  [ss]: A square (n×n), B n×ni, C no×n, D no×ni (D absent: zero).
 * [mck]: M, C, K ndof×ndof (M required), F ndof×ni, Cq Cv Ca no×ndof, D
 * no×ni (the others absent: zero). */
static int check_shapes(pstate *ps, int mck)
{
    sky_model *m = ps->m;
    int rc;
    if (mck) {
        if (m->ndof == 0)
            return sky_fail(ps->err, SKY_EPARSE, "%s: [mck] needs the degrees of freedom in [dofs] (NAME = UNIT)",
                            ps->file);
        if (!m->mat[SKY_MAT_M].given || m->mat[SKY_MAT_M].zero)
            return sky_fail(ps->err, SKY_EPARSE, "%s: [mck] needs the mass matrix M (%zu×%zu, not 0)", ps->file,
                            m->ndof, m->ndof);
        const size_t f = m->ndof;
        static const char *const what[8] = {"mass", "damping", "stiffness", "dofs × inputs", "outputs × dofs",
                                            "outputs × dofs", "outputs × dofs", "outputs × inputs"};
        const size_t rr[8] = {f, f, f, f, m->no, m->no, m->no, m->no};
        const size_t cc[8] = {f, f, f, m->ni, f, f, f, m->ni};
        for (int k = 0; k < 8; k++)
            if ((rc = check_one(ps, SKY_MAT_M + k, rr[k], cc[k], what[k], k == 0))) return rc;
        if (2 * f > SKY_MODEL_MAX_STATES)
            return sky_fail(ps->err, SKY_EPARSE, "%s: %zu degrees of freedom give %zu states; at most %d", ps->file, f,
                            2 * f, SKY_MODEL_MAX_STATES);
        m->n = 2 * f;
        return 0;
    }
    sky_mmatrix *A = &m->mat[0];
    if (!A->given || A->rows == 0)
        return sky_fail(ps->err, SKY_EPARSE, "%s: no state matrix: [ss] needs A = a11, a12, ...; a21, ...", ps->file);
    if (A->zero)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: A = 0 does not say how many states; write A out", ps->file,
                        A->line);
    if (A->rows != A->cols)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: A is %zu×%zu; it must be square (n×n)", ps->file, A->line,
                        A->rows, A->cols);
    if (A->rows > SKY_MODEL_MAX_STATES)
        return sky_fail(ps->err, SKY_EPARSE, "%s:%d: A has %zu states; at most %d", ps->file, A->line, A->rows,
                        SKY_MODEL_MAX_STATES);
    m->n = A->rows;
    if ((rc = check_one(ps, SKY_MAT_B, m->n, m->ni, "states × inputs", 1))) return rc;
    if ((rc = check_one(ps, SKY_MAT_C, m->no, m->n, "outputs × states", 1))) return rc;
    return check_one(ps, SKY_MAT_D, m->no, m->ni, "outputs × inputs", 0);
}

/* Parse the whole text into m (structure only). */
static int parse_text(pstate *ps, char *text, size_t len)
{
    sky_model *m = ps->m;
    int sec = SEC_NONE, line = 0, seen_states = 0;
    int seen[NSEC] = {0};
    /* the text of the matrix being read (continuation lines appended) */
    char *mtext = NULL;
    size_t mlen = 0, mcap = 0;
    int mkey = -1, mline = 0, rc = 0;
    char *p = text, *end = text + len;
    if (len >= 3 && (unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF) p += 3;
    while (p < end || mkey >= 0) {
        char *raw = NULL;
        int at_end = p >= end;
        if (!at_end) {
            char *nl = memchr(p, '\n', (size_t)(end - p));
            char *le = nl ? nl : end;
            *le = '\0';
            if (le > p && le[-1] == '\r') le[-1] = '\0';
            raw = p;
            p = nl ? nl + 1 : end;
            line++;
        }
        /* comments: '#' anywhere; a line starting with ';'; in the sections
         * but [ss], where ';' separates rows, ';' after a blank too */
        char *s = raw;
        if (s) {
            char *h = strchr(s, '#');
            if (h) *h = '\0';
            char *t = s;
            while (*t == ' ' || *t == '\t') t++;
            if (*t == ';') *t = '\0';
            if (sec != SEC_SS && sec != SEC_MCK)
                for (char *u = s; *u; u++)
                    if (*u == ';' && u > s && (u[-1] == ' ' || u[-1] == '\t')) { *u = '\0'; break; }
        }
        int continuation = s && (sec == SEC_SS || sec == SEC_MCK) && mkey >= 0 && (*s == ' ' || *s == '\t') && *trim(s);
        if (mkey >= 0 && (at_end || !continuation)) {
            if (s && !*trim(s)) continue;   /* blank line inside: keep going */
            if (!mtext) { mtext = sky_strdup(""); if (!mtext) { rc = NOMEM(ps); goto out; } }
            if ((rc = split_matrix(ps, &m->mat[mkey], sky_mat_names[mkey], mtext, mline))) goto out;
            mkey = -1;
            mlen = 0;
            if (mtext) mtext[0] = '\0';
            if (at_end) break;
        }
        if (continuation) {
            size_t k = strlen(s);
            if (mlen + k + 2 > mcap) {
                size_t nc = (mlen + k + 2) * 2;
                char *q = sky_realloc(mtext, nc);
                if (!q) { rc = NOMEM(ps); goto out; }
                mtext = q;
                mcap = nc;
            }
            mtext[mlen++] = '\n';
            memcpy(mtext + mlen, s, k + 1);
            mlen += k;
            continue;
        }
        s = trim(s);
        if (!*s) continue;
        if (*s == '[') {
            char *close = strchr(s, ']');
            if (!close || *trim(close + 1))
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: a section header is [NAME] alone on its line", ps->file, line); goto out; }
            *close = '\0';
            char *name = trim(s + 1);
            sec = -1;
            for (int k = 1; k < NSEC; k++)
                if (strcmp(name, sec_names[k]) == 0) sec = k;
            if (sec < 0)
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: unknown section [%s]; the sections are [model], "
                                "[parameters], [inputs], [outputs], [states], [ss], [dofs] and [mck]", ps->file, line,
                                name); goto out; }
            if (seen[sec])
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: section [%s] given twice (first at line %d)", ps->file,
                                line, name, seen[sec]); goto out; }
            seen[sec] = line;
            if (sec == SEC_STATES) seen_states = 1;
            continue;
        }
        char *eq = strchr(s, '=');
        if (sec == SEC_NONE)
            { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: text before the first section ([model], [parameters], ...)",
                            ps->file, line); goto out; }
        if (!eq)
            { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: expected NAME = VALUE in [%s], got '%s'", ps->file, line,
                            sec_names[sec], s); goto out; }
        *eq = '\0';
        char *key = trim(s), *val = trim(eq + 1);
        switch (sec) {
        case SEC_MODEL:
            if (strcmp(key, "name") != 0)
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: [model] knows only 'name', not '%s'", ps->file, line, key); goto out; }
            sky_free(m->title);
            if (!(m->title = sky_strdup(val))) { rc = NOMEM(ps); goto out; }
            break;
        case SEC_PARAMS: if ((rc = add_param(ps, line, key, val))) goto out; break;
        case SEC_INPUTS: if ((rc = add_input(ps, line, key, val))) goto out; break;
        case SEC_OUTPUTS:
            if ((rc = add_named(ps, line, "an output", &m->out, &m->no, &ps->cap_out, key, val, 1))) goto out;
            break;
        case SEC_STATES:
            if ((rc = add_named(ps, line, "a state", &m->st, &m->nst, &ps->cap_st, key, val, 0))) goto out;
            break;
        case SEC_DOFS:
            if ((rc = add_named(ps, line, "a degree of freedom", &m->dof, &m->ndof, &m->ndof_cap, key, val, 0)))
                goto out;
            break;
        case SEC_SS:
        case SEC_MCK: {
            int k = -1, k0 = sec == SEC_SS ? SKY_MAT_A : SKY_MAT_M, k1 = sec == SEC_SS ? SKY_MAT_M : SKY_MAT_COUNT;
            for (int j = k0; j < k1; j++)
                if (strcmp(key, sky_mat_names[j]) == 0) k = j;
            if (k < 0)
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: %s, not '%s'", ps->file, line, sec == SEC_SS ?
                                "[ss] holds A, B, C and D" : "[mck] holds M, C, K, F, Cq, Cv, Ca and D", key); goto out; }
            if (m->mat[k].given || (mkey == k))
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: %s given twice (first at line %d)", ps->file, line,
                                sky_mat_names[k], m->mat[k].line); goto out; }
            m->mat[k].given = 1;
            m->mat[k].line = line;
            mkey = k;
            mline = line;
            size_t vl = strlen(val);
            if (vl + 1 > mcap) {
                char *q = sky_realloc(mtext, vl + 1);
                if (!q) { rc = NOMEM(ps); goto out; }
                mtext = q;
                mcap = vl + 1;
            }
            memcpy(mtext, val, vl + 1);
            mlen = vl;
            break;
        }
        }
    }
    if (seen[SEC_SS] && seen[SEC_MCK])
        { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: [mck] and [ss] (line %d) both given; a model is written in one "
                        "form", ps->file, seen[SEC_MCK], seen[SEC_SS]); goto out; }
    if (!seen[SEC_SS] && !seen[SEC_MCK])
        { rc = sky_fail(ps->err, SKY_EPARSE, "%s: no [ss] section: the model needs A, B, C, D (or M, C, K in [mck]; "
                        "docs/models.md)", ps->file); goto out; }
    if (seen[SEC_MCK] && seen_states)
        { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: [states] with [mck]: the states are the [dofs] and their "
                        "rates; drop [states]", ps->file, seen[SEC_STATES]); goto out; }
    if (seen[SEC_DOFS] && !seen[SEC_MCK])
        { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: [dofs] belongs to the [mck] form; with [ss] name the states in "
                        "[states]", ps->file, seen[SEC_DOFS]); goto out; }
    if ((rc = check_shapes(ps, seen[SEC_MCK] != 0))) goto out;
    if (seen_states && m->nst != m->n)
        { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: [states] names %zu states, but A is %zu×%zu", ps->file,
                        seen[SEC_STATES], m->nst, m->n, m->n); goto out; }
    if (seen[SEC_MCK]) {
        /* x = [q; q']: NAME, then NAME_d for the rates */
        for (size_t i = 0; i < 2 * m->ndof; i++) {
            const sky_mnamed *d = &m->dof[i % m->ndof];
            char nm[160], unit[160];
            snprintf(nm, sizeof nm, "%s%s", d->name, i < m->ndof ? "" : "_d");
            snprintf(unit, sizeof unit, "%s%s", d->text, i < m->ndof || !*d->text ? "" : "/s");
            if (m->nst && find_name(&m->st[0].name, m->nst, sizeof m->st[0], nm) >= 0)
                { rc = sky_fail(ps->err, SKY_EPARSE, "%s:%d: the rate of '%s' is the state '%s', which is a degree "
                                "of freedom too; rename one", ps->file, d->line, d->name, nm); goto out; }
            if ((rc = add_named(ps, d->line, "a state", &m->st, &m->nst, &ps->cap_st, nm, unit, 0))) goto out;
        }
    } else if (!seen_states) {
        /* x1 .. xn */
        for (size_t i = 0; i < m->n; i++) {
            char nm[32];
            snprintf(nm, sizeof nm, "x%zu", i + 1);
            if ((rc = add_named(ps, 0, "a state", &m->st, &m->nst, &ps->cap_st, nm, "", 0))) goto out;
        }
    }
out:
    sky_free(mtext);
    return rc;
}

static int read_file(const char *path, char **text, size_t *len, sky_error *err)
{
    enum { MAX_BYTES = 64 << 20 };
    FILE *f = fopen(path, "rb");
    if (!f) return sky_fail(err, SKY_EIO, "cannot open model file '%s': %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = sky_malloc(cap + 1);
    if (!buf) { fclose(f); return sky_fail(err, SKY_ENOMEM, "%s: out of memory reading the model", path); }
    for (;;) {
        if (n == cap) {
            if (cap >= MAX_BYTES) {
                fclose(f);
                sky_free(buf);
                return sky_fail(err, SKY_EPARSE, "%s: more than %d MiB; not a model file", path, MAX_BYTES >> 20);
            }
            char *q = sky_realloc(buf, 2 * cap + 1);
            if (!q) { fclose(f); sky_free(buf); return sky_fail(err, SKY_ENOMEM, "%s: out of memory reading the model", path); }
            buf = q;
            cap *= 2;
        }
        size_t k = fread(buf + n, 1, cap - n, f);
        n += k;
        if (k == 0) break;
    }
    int bad = ferror(f);
    int e = errno;
    fclose(f);
    if (bad) { sky_free(buf); return sky_fail(err, SKY_EIO, "cannot read model file '%s': %s", path, strerror(e)); }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return 0;
}

int sky_model_parse(const char *text, size_t len, const char *name, sky_model **out, sky_error *err)
{
    sky_error_clear(err);
    if (!out) return sky_fail(err, SKY_EINVAL, "sky_model_parse: NULL output");
    *out = NULL;
    if (!text || !name) return sky_fail(err, SKY_EINVAL, "sky_model_parse: NULL text or name");
    const char *nul = memchr(text, '\0', len);
    if (nul) {
        int line = 1;
        for (const char *q = text; q < nul; q++) line += *q == '\n';
        return sky_fail(err, SKY_EPARSE, "%s:%d: a NUL byte; a model file is text", name, line);
    }
    sky_model *m = sky_calloc(1, sizeof *m);
    char *copy = sky_malloc(len + 1);
    if (!m || !copy) {
        sky_free(m);
        sky_free(copy);
        return sky_fail(err, SKY_ENOMEM, "%s: out of memory reading the model", name);
    }
    memcpy(copy, text, len);
    copy[len] = '\0';
    pstate ps = {name, m, err, 0, 0, 0, 0};
    int rc = 0;
    if (!(m->file = sky_strdup(name)) || (!m->title && !(m->title = sky_strdup("")))) rc = NOMEM(&ps);
    if (!rc) rc = parse_text(&ps, copy, len);
    sky_free(copy);
    if (!rc) rc = sky_model_eval(m, err);
    if (rc) {
        sky_model_destroy(m);
        return rc;
    }
    *out = m;
    return SKY_OK;
}

int sky_model_load(const char *path, sky_model **m, sky_error *err)
{
    sky_error_clear(err);
    if (m) *m = NULL;
    if (!path || !m) return sky_fail(err, SKY_EINVAL, "sky_model_load: NULL path or output");
    char *text = NULL;
    size_t len = 0;
    int rc = read_file(path, &text, &len, err);
    if (rc) return rc;
    rc = sky_model_parse(text, len, path, m, err);
    sky_free(text);
    return rc;
}

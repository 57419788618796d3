/* The reference documents against what they describe:
 *  - docs/api.md has every sky_ function that include/skytrain/ declares,
 *    with the header's declaration (whitespace collapsed), and none that the
 *    headers no longer declare, each with a description;
 *  - no file a user reads (README.md, docs/, include/, src/, spectra/) points
 *    outside the repository: every relative link or ../ path names a file or
 *    directory of the tree;
 *  - the man page lists, in the paragraph of rms and of simulate --track,
 *    every option their --help lists (the --track options described in the
 *    paragraph's text, not only in its synopsis), and map's periodic_amp only
 *    together with --periodic, as map writes it. */
#include "testutil.h"
#include <ctype.h>
#include <dirent.h>
#include <limits.h>
#include <sys/stat.h>

/* ------------------------------------------------------------ small text tools */

typedef struct strlist {
    char **s;
    size_t n, cap;
} strlist;

static void sl_add(strlist *l, const char *s, size_t len)
{
    if (l->n == l->cap) l->s = realloc(l->s, (l->cap = l->cap ? 2 * l->cap : 64) * sizeof *l->s);
    l->s[l->n] = malloc(len + 1);
    memcpy(l->s[l->n], s, len);
    l->s[l->n++][len] = '\0';
}

static void sl_free(strlist *l)
{
    for (size_t i = 0; i < l->n; i++) free(l->s[i]);
    free(l->s);
    *l = (strlist){0};
}

static long sl_find_name(const strlist *l, const char *name)
{
    for (size_t i = 0; i < l->n; i++) {
        const char *p = strstr(l->s[i], name);
        while (p) {
            size_t k = strlen(name);
            int start = p == l->s[i] || !(isalnum((unsigned char)p[-1]) || p[-1] == '_');
            const char *q = p + k;
            while (*q == ' ') q++;
            if (start && *q == '(') return (long)i;
            p = strstr(p + 1, name);
        }
    }
    return -1;
}

/* The function name of a declaration: the identifier before its first '('. */
static void decl_name(const char *d, char *name, size_t cap)
{
    const char *par = strchr(d, '(');
    const char *e = par;
    while (e > d && e[-1] == ' ') e--;
    const char *b = e;
    while (b > d && (isalnum((unsigned char)b[-1]) || b[-1] == '_')) b--;
    snprintf(name, cap, "%.*s", (int)(e - b), b);
}

/* Collapse runs of whitespace into one space, trimmed. */
static char *collapse(const char *s, size_t len)
{
    char *o = malloc(len + 1);
    size_t k = 0;
    for (size_t i = 0; i < len; i++) {
        if (isspace((unsigned char)s[i])) {
            if (k && o[k - 1] != ' ') o[k++] = ' ';
        } else {
            o[k++] = s[i];
        }
    }
    while (k && o[k - 1] == ' ') k--;
    o[k] = '\0';
    return o;
}

static char *slurp_top(const char *rel)
{
    char path[PATH_MAX];
    if (rel[0] == '/') snprintf(path, sizeof path, "%s", rel);
    else snprintf(path, sizeof path, "%s/%s", tu_top(), rel);
    char *b = tu_read_file(path, NULL);
    if (!b) fail_msg("cannot read %s", path);
    return b;
}

/* The names in DIR (relative to the top) ending in one of the suffixes, sorted. */
static void list_dir(const char *rel, const char *const *suffixes, strlist *out)
{
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/%s", tu_top(), rel);
    DIR *d = opendir(path);
    if (!d) fail_msg("cannot open directory %s", path);
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        for (const char *const *s = suffixes; *s; s++) {
            size_t k = strlen(*s);
            if (n > k && strcmp(e->d_name + n - k, *s) == 0) {
                char full[PATH_MAX];
                int len = snprintf(full, sizeof full, "%s/%s", rel, e->d_name);
                sl_add(out, full, (size_t)len);
                break;
            }
        }
    }
    closedir(d);
}

/* --------------------------------------------------------------- the API */

/* Every function declaration of a header: comments and preprocessor lines
 * removed, extern "C" braces too, then each statement (up to ';') that holds
 * "sky_NAME(" as a declarator (not inside a struct, not a function pointer). */
static void header_decls(const char *rel, strlist *out)
{
    char *src = slurp_top(rel);
    size_t n = strlen(src), k = 0;
    char *t = malloc(n + 1);
    for (size_t i = 0; i < n;) {
        if (src[i] == '/' && src[i + 1] == '*') {
            const char *e = strstr(src + i + 2, "*/");
            if (!e) fail_msg("%s: unterminated comment", rel);
            i = (size_t)(e - src) + 2;
            t[k++] = ' ';
        } else if (src[i] == '/' && src[i + 1] == '/') {
            while (i < n && src[i] != '\n') i++;
        } else if (src[i] == '#' && (k == 0 || t[k - 1] == '\n' || t[k - 1] == ' ')) {
            /* a preprocessor line, with its continuations */
            while (i < n && src[i] != '\n') i += src[i] == '\\' && src[i + 1] == '\n' ? 2 : 1;
        } else {
            t[k++] = src[i++];
        }
    }
    t[k] = '\0';
    free(src);
    for (char *p; (p = strstr(t, "extern \"C\" {"));) memset(p, ' ', strlen("extern \"C\" {"));
    int depth = 0;   /* braces of struct / enum bodies */
    size_t start = 0;
    for (size_t i = 0; i < k; i++) {
        char c = t[i];
        if (c == '{') depth++;
        else if (c == '}') { depth--; if (depth == 0) start = i + 1; }
        else if (c == ';' && depth == 0) {
            char *stmt = collapse(t + start, i + 1 - start);
            start = i + 1;
            const char *p = strstr(stmt, "sky_"), *par = strchr(stmt, '(');
            if (par && p && p < par && strncmp(stmt, "typedef", 7) != 0) {
                /* the declarator: sky_ followed by identifier chars up to '(' */
                const char *q = par;
                while (q > stmt && q[-1] == ' ') q--;
                const char *b = q;
                while (b > stmt && (isalnum((unsigned char)b[-1]) || b[-1] == '_')) b--;
                if (strncmp(b, "sky_", 4) == 0) {
                    /* a line of its own: "TYPE name(...);" with the spaces collapsed */
                    const char *s0 = stmt;
                    while (*s0 == ' ') s0++;
                    sl_add(out, s0, strlen(s0));
                }
            }
            free(stmt);
        }
    }
    free(t);
}

static void api_md_matches_headers(void **state)
{
    (void)state;
    static const char *const h[] = {".h", NULL};
    strlist headers = {0}, decls = {0}, doc = {0};
    list_dir("include/skytrain", h, &headers);
    assert_true(headers.n >= 20);
    for (size_t i = 0; i < headers.n; i++) header_decls(headers.s[i], &decls);
    print_message("%zu functions declared in %zu headers\n", decls.n, headers.n);
    assert_true(decls.n >= 200);
    /* docs/api.md: the lines of its ```c blocks, each one declaration; every
     * block followed by a description before the next heading */
    char *md = slurp_top("docs/api.md");
    int in_c = 0, lineno = 0, blocks = 0, awaiting_text = 0, awaiting_line = 0;
    for (char *p = md; *p;) {
        char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        lineno++;
        if (in_c) {
            if (len >= 3 && strncmp(p, "```", 3) == 0) { in_c = 0; awaiting_text = 1; }
            else if (len) {
                char *d = collapse(p, len);
                if (d[strlen(d) - 1] != ';' || !strstr(d, "sky_"))
                    fail_msg("docs/api.md:%d: a ```c block holds declarations only, one a line: '%s'", lineno, d);
                sl_add(&doc, d, strlen(d));
                free(d);
            }
        } else if (len == 4 && strncmp(p, "```c", 4) == 0) {
            in_c = 1;
            blocks++;
        } else if (awaiting_text && len) {
            if (strncmp(p, "#", 1) == 0 || strncmp(p, "Errors", 6) == 0)
                fail_msg("docs/api.md:%d: the declarations above (line %d) have no description", lineno,
                         awaiting_line);
            awaiting_text = 0;
        }
        if (!in_c && !awaiting_text) awaiting_line = lineno + 1;
        p = nl ? nl + 1 : p + len;
    }
    free(md);
    int missing = 0, stale = 0, differ = 0;
    for (size_t i = 0; i < decls.n; i++) {
        char name[128];
        decl_name(decls.s[i], name, sizeof name);
        long j = sl_find_name(&doc, name);
        if (j < 0) { print_error("docs/api.md lacks %s: %s\n", name, decls.s[i]); missing++; }
        else if (strcmp(doc.s[j], decls.s[i]) != 0) {
            print_error("docs/api.md's %s differs from the header's:\n  api.md: %s\n  header: %s\n", name, doc.s[j],
                        decls.s[i]);
            differ++;
        }
    }
    for (size_t j = 0; j < doc.n; j++) {
        char name[128];
        decl_name(doc.s[j], name, sizeof name);
        if (sl_find_name(&decls, name) < 0) { print_error("docs/api.md has %s, which no header declares\n", name); stale++; }
    }
    print_message("docs/api.md: %zu declarations in %d blocks\n", doc.n, blocks);
    assert_int_equal(missing, 0);
    assert_int_equal(differ, 0);
    assert_int_equal(stale, 0);
    assert_int_equal(doc.n, decls.n);   /* none twice */
    sl_free(&headers);
    sl_free(&decls);
    sl_free(&doc);
}

/* The parser itself, on a header written here: a declaration over two lines,
 * a function-pointer member, a typedef of a function type and a macro are
 * told apart. */
static void header_parser(void **state)
{
    (void)state;
    char path[] = "/tmp/skytrain-reference-XXXXXX.h";
    int fd = mkstemps(path, 2);
    assert_true(fd >= 0);
    const char *text = "/* c */\n#ifndef X\n#define sky_mac(a) (a)\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n"
                       "typedef struct sky_t { int (*fill)(int);\n double x; /* m */ } sky_t;\n"
                       "typedef int (*sky_cb)(int);\n"
                       "int sky_one(int a,\n            double b);   /* trailing */\n"
                       "const char *sky_two(void);\n#ifdef __cplusplus\n}\n#endif\n#endif\n";
    assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
    close(fd);
    strlist d = {0};
    header_decls(path, &d);
    unlink(path);
    assert_int_equal(d.n, 2);
    assert_string_equal(d.s[0], "int sky_one(int a, double b);");
    assert_string_equal(d.s[1], "const char *sky_two(void);");
    sl_free(&d);
}

/* --------------------------------------------------------- inside the tree */

/* The path a reference in file REL names, if it is one: relative, resolved
 * against REL's directory; it must exist and lie inside the top directory. */
static int check_target(const char *rel, int line, const char *target, size_t len, const char *topreal)
{
    char t[PATH_MAX], dirpart[PATH_MAX], full[3 * PATH_MAX], real[PATH_MAX];
    snprintf(t, sizeof t, "%.*s", (int)len, target);
    char *hash = strchr(t, '#');
    if (hash) *hash = '\0';
    if (!*t) return 0;
    snprintf(dirpart, sizeof dirpart, "%s", rel);
    char *slash = strrchr(dirpart, '/');
    if (slash) *slash = '\0'; else strcpy(dirpart, ".");
    snprintf(full, sizeof full, "%s/%s/%s", topreal, dirpart, t);
    if (!realpath(full, real)) {
        print_error("%s:%d: '%s' names nothing in the repository\n", rel, line, t);
        return 1;
    }
    size_t tl = strlen(topreal);
    if (strncmp(real, topreal, tl) != 0 || (real[tl] != '/' && real[tl] != '\0')) {
        print_error("%s:%d: '%s' points outside the repository (%s)\n", rel, line, t, real);
        return 1;
    }
    return 0;
}

static int is_path_char(char c) { return isalnum((unsigned char)c) || strchr("._/-+~", c); }

/* Markdown links [text](target) that are not URLs or anchors, and every path
 * token that starts with ../ (after a space, quote, bracket or line start). */
static int check_file_refs(const char *rel, const char *topreal)
{
    char *b = slurp_top(rel);
    int bad = 0, line = 1;
    for (char *p = b; *p; p++) {
        if (*p == '\n') { line++; continue; }
        if (p[0] == ']' && p[1] == '(') {
            char *q = p + 2, *e = strchr(q, ')');
            if (e && !memchr(q, '\n', (size_t)(e - q)) && strncmp(q, "http://", 7) && strncmp(q, "https://", 8) &&
                strncmp(q, "mailto:", 7) && *q != '#')
                bad += check_target(rel, line, q, (size_t)(e - q), topreal);
        }
        if (strncmp(p, "../", 3) == 0 && (p == b || !is_path_char(p[-1]))) {
            char *e = p;
            while (*e && is_path_char(*e)) e++;
            while (e > p && strchr(".,", e[-1])) e--;   /* the sentence's full stop */
            bad += check_target(rel, line, p, (size_t)(e - p), topreal);
        }
        if (strncmp(p, "shared/reference", 16) == 0) {
            print_error("%s:%d: cites shared/reference, which a user does not have\n", rel, line);
            bad++;
        }
    }
    free(b);
    return bad;
}

static void docs_stay_in_the_repository(void **state)
{
    (void)state;
    char topreal[PATH_MAX];
    assert_non_null(realpath(tu_top(), topreal));
    static const char *const md[] = {".md", ".1", NULL}, *const c[] = {".c", ".h", NULL},
                             *const spec[] = {".md", ".spec", NULL};
    strlist files = {0};
    sl_add(&files, "README.md", 9);
    sl_add(&files, "include/skytrain.h", 18);
    list_dir("docs", md, &files);
    list_dir("include/skytrain", c, &files);
    list_dir("src", c, &files);
    list_dir("src/cli", c, &files);
    list_dir("spectra", spec, &files);
    assert_true(files.n > 60);
    int bad = 0;
    for (size_t i = 0; i < files.n; i++) bad += check_file_refs(files.s[i], topreal);
    print_message("%zu files, %d references outside the repository\n", files.n, bad);
    assert_int_equal(bad, 0);
    sl_free(&files);
}

/* The checker finds what it is for: a file citing ../shared/reference and a
 * link to a file that is not there; a link into the tree passes. */
static void stray_reference_found(void **state)
{
    (void)state;
    char topreal[PATH_MAX], path[PATH_MAX + 64];
    assert_non_null(realpath(tu_top(), topreal));
    const char *rel = "docs/.test-reference.md";
    snprintf(path, sizeof path, "%s/%s", topreal, rel);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("as in [the model](model.md) and [the header](../include/skytrain/map.h#L3).\n", f);
    fclose(f);
    assert_int_equal(check_file_refs(rel, topreal), 0);
    f = fopen(path, "w");
    fputs("see ../shared/reference/meisinger2006.pdf, p. 3\nand [this](nowhere.md).\n", f);
    fclose(f);
    int bad = check_file_refs(rel, topreal);
    unlink(path);
    assert_int_equal(bad, 3);   /* the ../ path, its shared/reference, the dead link */
}

/* ---------------------------------------------------------------- man page */

/* De-roffed text of the man page's paragraph whose ".B" line starts with
 * HEAD (roff escapes as written), up to the next command's ".TP\n.B ". */
static char *man_paragraph(const char *head, size_t *synopsis_len)
{
    char *man = slurp_top("docs/skytrain.1");
    char *p = strstr(man, head);
    if (!p) fail_msg("docs/skytrain.1 has no paragraph '%s'", head);
    char *e = strstr(p + 1, "\n.TP\n.B ");
    if (!e) e = strstr(p + 1, "\n.SH ");
    size_t len = e ? (size_t)(e - p) : strlen(p);
    char *o = malloc(len + 1);
    size_t k = 0;
    *synopsis_len = 0;
    for (size_t i = 0; i < len; i++) {
        if (p[i] == '\\' && p[i + 1] == 'f') { i += 2; continue; }         /* \fB \fR \fI */
        if (p[i] == '\\' && p[i + 1] == '-') { o[k++] = '-'; i++; continue; }
        if (p[i] == '\\' && p[i + 1] == '&') { i++; continue; }
        if (p[i] == '\n' && !*synopsis_len) *synopsis_len = k;
        o[k++] = p[i];
    }
    o[k] = '\0';
    free(man);
    return o;
}

/* Each "  --option" that starts a line of `skytrain ARGS` (from the line that
 * starts with FROM, if given, to the "Model parameters" block). */
static void help_options(const char *args, const char *from, strlist *out)
{
    char *h = tu_run_ok(args);
    char *p = from ? strstr(h, from) : h;
    assert_non_null(p);
    char *end = strstr(p, "Model parameters");
    if (end) *end = '\0';
    for (; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
        if (strncmp(p, "  --", 4) != 0) continue;
        char *q = p + 2;
        size_t n = 0;
        while (q[n] == '-' || isalnum((unsigned char)q[n])) n++;
        sl_add(out, q, n);
    }
    free(h);
}

static int has_option(const char *text, const char *opt)
{
    size_t n = strlen(opt);
    for (const char *p = strstr(text, opt); p; p = strstr(p + 1, opt))
        if (!(p[n] == '-' || isalnum((unsigned char)p[n]))) return 1;
    return 0;
}

static void man_page_options(void **state)
{
    (void)state;
    int missing = 0;
    size_t syn;
    /* rms: every option of its --help, in the synopsis or the text */
    char *rms = man_paragraph(".B rms ", &syn);
    strlist o = {0};
    help_options("rms --help", NULL, &o);
    assert_true(o.n >= 15);
    for (size_t i = 0; i < o.n; i++)
        if (!has_option(rms, o.s[i])) { print_error("docs/skytrain.1: rms lacks %s\n", o.s[i]); missing++; }
    sl_free(&o);
    free(rms);
    /* simulate --track: the options of its part of --help, described in the
     * paragraph's text (below the synopsis line) */
    char *sim = man_paragraph(".B simulate \\-\\-track", &syn);
    help_options("simulate --help", "  --track FILE", &o);
    assert_true(o.n >= 3);
    for (size_t i = 0; i < o.n; i++)
        if (strcmp(o.s[i], "--track") != 0 && !has_option(sim + syn, o.s[i])) {
            print_error("docs/skytrain.1: simulate --track does not describe %s\n", o.s[i]);
            missing++;
        }
    /* and its columns and keys by the names the program writes */
    char *json = tu_run_ok("simulate --help");
    const char *names[] = {"y_joint_m", "ydot_joint_mps", "y_cg_m", "rms_y_cg"};
    for (int i = 0; i < 4; i++) {
        if (!strstr(sim + syn, names[i])) { print_error("docs/skytrain.1: simulate --track lacks %s\n", names[i]); missing++; }
        if (!strstr(json, names[i])) { print_error("simulate --help lacks %s\n", names[i]); missing++; }
    }
    free(json);
    sl_free(&o);
    free(sim);
    assert_int_equal(missing, 0);
}

/* map writes periodic_amp with --periodic only, and the man page says so:
 * each periodic_amp of map's paragraph has --periodic just before it. */
static void man_page_map_periodic_amp(void **state)
{
    (void)state;
    char args[512];
    snprintf(args, sizeof args, "map --speeds 40:50:10 --spectrum %s/spectra/ore-low-crosslevel.spec --quiet",
             tu_top());
    char *plain = tu_run_ok(args);
    strcat(args, " --periodic");
    char *per = tu_run_ok(args);
    assert_null(strstr(strtok(plain, "\n"), "periodic_amp"));
    assert_non_null(strstr(strtok(per, "\n"), "periodic_amp"));
    free(plain);
    free(per);
    size_t syn;
    char *map = man_paragraph(".B map ", &syn);
    int n = 0;
    for (char *p = strstr(map, "periodic_amp"); p; p = strstr(p + 1, "periodic_amp"), n++) {
        char *w = p - 1;
        while (w > map && isspace((unsigned char)*w)) w--;
        int ok = w - map >= 9 && strncmp(w - 9, "--periodic", 10) == 0;
        if (!ok) fail_msg("docs/skytrain.1: map's periodic_amp without --periodic before it: ...%.60s", p - 40);
    }
    assert_true(n >= 1);
    free(map);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(header_parser),
        cmocka_unit_test(api_md_matches_headers),
        cmocka_unit_test(stray_reference_found),
        cmocka_unit_test(docs_stay_in_the_repository),
        cmocka_unit_test(man_page_options),
        cmocka_unit_test(man_page_map_periodic_amp),
    };
    return cmocka_run_group_tests_name("reference", tests, NULL, NULL);
}

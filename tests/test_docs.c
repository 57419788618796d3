/* The examples in README.md, docs/paper-reproduction.md, comfort.md, comfort-maps.md, spectra.md and
 * spectra/README.md run and print what the documents say.
 *
 * In every ``` block, a line "$ COMMAND" is run with sh in a scratch directory
 * (with build/bin on PATH and a copy of spectra/), the lines after it up to the
 * next "$ " line or the end of the block are its expected output, compared
 * exactly.  A "# …" comment after the command is not part of it.  Blocks run in
 * order, so files written by one example are there for the next. */
#include "testutil.h"
#include <sys/stat.h>

static char scratch[] = "/tmp/skytrain-docs-XXXXXX";

static char *slurp(const char *path)
{
    char *b = tu_read_file(path, NULL);
    if (!b) fail_msg("cannot open %s", path);
    return b;
}

static char *run_sh(const char *cmd)
{
    char bin[1024], full[8192];
    snprintf(bin, sizeof bin, "%s", tu_bin());
    char *slash = strrchr(bin, '/');
    if (slash) *slash = '\0';
    snprintf(full, sizeof full, "cd %s && PATH='%s':\"$PATH\" sh -c '%s' 2>&1", scratch, bin, cmd);
    FILE *p = popen(full, "r");
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    size_t got;
    while ((got = fread(buf + len, 1, cap - len - 1, p)) > 0) {
        len += got;
        if (cap - len < 2) { cap *= 2; buf = realloc(buf, cap); }
    }
    buf[len] = '\0';
    pclose(p);
    return buf;
}

static int check_file(const char *doc)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", tu_top(), doc);
    char *text = slurp(path);
    int examples = 0;
    char *p = text, *cmd = NULL;
    char expect[1 << 16];
    size_t elen = 0;
    int in_block = 0, lineno = 0, cmdline = 0;
    for (;;) {
        char *nl = strchr(p, '\n');
        if (!nl) break;
        *nl = '\0';
        lineno++;
        int fence = strncmp(p, "```", 3) == 0;
        int is_cmd = in_block && strncmp(p, "$ ", 2) == 0;
        if (cmd && (fence || is_cmd)) {
            expect[elen] = '\0';
            char *got = run_sh(cmd);
            if (strcmp(got, expect) != 0)
                fail_msg("%s:%d: `%s` printed\n%s\n--- but the document says ---\n%s", doc, cmdline, cmd, got,
                         expect);
            free(got);
            examples++;
            cmd = NULL;
        }
        if (fence) in_block = !in_block;
        else if (is_cmd) {
            cmd = p + 2;
            char *hash = strstr(cmd, "  #");
            if (hash) { *hash = '\0'; while (hash > cmd && hash[-1] == ' ') *--hash = '\0'; }
            if (strchr(cmd, '\'')) fail_msg("%s:%d: example contains a single quote", doc, lineno);
            cmdline = lineno;
            elen = 0;
        } else if (cmd) {
            size_t l = strlen(p);
            if (elen + l + 2 > sizeof expect) fail_msg("%s:%d: expected output too long", doc, lineno);
            memcpy(expect + elen, p, l);
            elen += l;
            expect[elen++] = '\n';
        }
        p = nl + 1;
    }
    free(text);
    return examples;
}

static void readme_examples(void **state)
{
    (void)state;
    assert_true(check_file("README.md") >= 10);
}

static void doc_examples(void **state)
{
    (void)state;
    assert_true(check_file("docs/paper-reproduction.md") >= 1);
    assert_true(check_file("docs/comfort.md") >= 5);
    assert_true(check_file("docs/comfort-maps.md") >= 1);
    assert_true(check_file("docs/spectra.md") >= 8);
    assert_true(check_file("spectra/README.md") >= 4);
    assert_true(check_file("docs/models.md") >= 6);
}

static int setup(void **state)
{
    (void)state;
    if (!mkdtemp(scratch)) return -1;
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "cp -R %s/spectra %s/models %s/", tu_top(), tu_top(), scratch);
    return system(cmd);
}

static int teardown(void **state)
{
    (void)state;
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf %s", scratch);
    return system(cmd);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(readme_examples),
        cmocka_unit_test(doc_examples),
    };
    return cmocka_run_group_tests_name("docs", tests, setup, teardown);
}

/* The fuzz targets (tests/fuzz/fuzz_*.c) without libFuzzer: every file of
 * tests/fuzz/corpus/NAME/ and tests/fuzz/regress/NAME/ (reproducers of the
 * bugs fuzzing found) through the target's LLVMFuzzerTestOneInput, included
 * here under another name.  A reproducer named open-* is of a bug not fixed
 * yet (in a file the fuzzing work does not own): it is counted, not run,
 * until the fix renames it.  An invariant violation traps (the targets'
 * FUZZ_CHECK) and fails the suite; the signal handler names the input. */
#include "testutil.h"
#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>

#define LLVMFuzzerTestOneInput fuzz_profile_one
#include "fuzz/fuzz_profile.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_psd_csv_one
#include "fuzz/fuzz_psd_csv.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_spec_one
#include "fuzz/fuzz_spec.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_config_one
#include "fuzz/fuzz_config.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_accel_one
#include "fuzz/fuzz_accel.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_parse_one
#include "fuzz/fuzz_parse.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_model_one
#include "fuzz/fuzz_model.c"
#undef LLVMFuzzerTestOneInput

typedef int (*fuzz_entry)(const uint8_t *, size_t);

/* The input running now, for the signal handler. */
static char current[1024];

static void on_crash(int sig)
{
    static const char pre[] = "test_fuzz_corpus: input ";
    ssize_t w = write(2, pre, sizeof pre - 1);
    w = write(2, current, strlen(current));
    w = write(2, " crashed\n", 9);
    (void)w;
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Feed every regular file of DIR (missing: none) to f; returns the count
 * (and of the open-* files skipped in *open). */
static size_t run_dir(const char *dir, fuzz_entry f, size_t *open)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    size_t n = 0;
    struct dirent *de;
    while ((de = readdir(d))) {
        if (de->d_name[0] == '.') continue;
        if (strncmp(de->d_name, "open-", 5) == 0) { (*open)++; continue; }
        snprintf(current, sizeof current, "%s/%s", dir, de->d_name);
        struct stat st;
        if (stat(current, &st) != 0 || !S_ISREG(st.st_mode)) continue;
        FILE *fp = fopen(current, "rb");
        if (!fp) fail_msg("cannot open %s", current);
        size_t size = (size_t)st.st_size;
        uint8_t *buf = malloc(size ? size : 1);
        assert_non_null(buf);
        if (fread(buf, 1, size, fp) != size) fail_msg("cannot read %s", current);
        fclose(fp);
        assert_int_equal(f(buf, size), 0);
        free(buf);
        n++;
    }
    closedir(d);
    return n;
}

static void run_target(const char *name, fuzz_entry f)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/tests/fuzz/corpus/%s", tu_top(), name);
    size_t open = 0, seeds = run_dir(dir, f, &open);
    snprintf(dir, sizeof dir, "%s/tests/fuzz/regress/%s", tu_top(), name);
    size_t regress = run_dir(dir, f, &open);
    print_message("fuzz corpus %-8s %zu seed(s), %zu regression input(s)", name, seeds, regress);
    if (open) print_message(", %zu open bug(s) not run (open-*)", open);
    print_message("\n");
    assert_true(seeds > 0);
}

static void profile(void **state) { (void)state; run_target("profile", fuzz_profile_one); }
static void psd_csv(void **state) { (void)state; run_target("psd_csv", fuzz_psd_csv_one); }
static void spec(void **state) { (void)state; run_target("spec", fuzz_spec_one); }
static void config(void **state) { (void)state; run_target("config", fuzz_config_one); }
static void accel(void **state) { (void)state; run_target("accel", fuzz_accel_one); }
static void parse(void **state) { (void)state; run_target("parse", fuzz_parse_one); }
static void model(void **state) { (void)state; run_target("model", fuzz_model_one); }

int main(void)
{
    signal(SIGILL, on_crash);
    signal(SIGTRAP, on_crash);
    signal(SIGSEGV, on_crash);
    signal(SIGABRT, on_crash);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(profile), cmocka_unit_test(psd_csv), cmocka_unit_test(spec),
        cmocka_unit_test(config),  cmocka_unit_test(accel),   cmocka_unit_test(parse),
        cmocka_unit_test(model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

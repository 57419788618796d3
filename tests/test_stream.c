/* Streamed profiles (sky_profile_open/next) and `skytrain psd` on inputs of
 * any length: the blocks give exactly what the whole-file reader gives,
 * errors come at the same line with the same message, a plan whose fs is
 * set after the pushes gives the same bits as one made with it, and the
 * program's memory does not grow with the profile (measured on a pipe, so
 * no file is ever held). */
#include "testutil.h"
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <time.h>

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif
#ifndef UNDER_ASAN
#define UNDER_ASAN 0
#endif

static char dir[64];

static int setup(void **state)
{
    (void)state;
    strcpy(dir, "/tmp/skytrain-stream.XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void row(FILE *f, long i)
{
    fprintf(f, "%.3f,%.6f,%.6f\n", 0.125 * (double)i, sin(0.01 * (double)i) + 0.3 * sin(0.31 * (double)i),
            cos(0.013 * (double)i));
}

static void write_profile(const char *path, long n, const char *extra)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("# streamed\nx_m,left_mm,right [mm]\n", f);
    for (long i = 0; i < n; i++) row(f, i);
    if (extra) fputs(extra, f);
    fclose(f);
}

/* Every block size gives the whole-file reader's columns, bit for bit. */
static void test_blocks_equal_whole(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/p.csv", dir);
    write_profile(path, 5003, NULL);
    sky_profile *whole;
    sky_error e;
    assert_int_equal(sky_profile_read(path, &whole, &e), SKY_OK);
    assert_int_equal(whole->n, 5003);
    static const size_t blocks[] = {1, 2, 7, 1000, 5003, 100000};
    for (size_t b = 0; b < sizeof blocks / sizeof blocks[0]; b++) {
        sky_profile_reader *r;
        assert_int_equal(sky_profile_open(path, &r, &e), SKY_OK);
        assert_int_equal(sky_profile_reader_ncols(r), 2);
        assert_string_equal(sky_profile_reader_name(r, 0), "left");
        assert_string_equal(sky_profile_reader_name(r, 1), "right");
        assert_null(sky_profile_reader_name(r, 2));
        double *c0 = malloc(blocks[b] * sizeof *c0), *c1 = malloc(blocks[b] * sizeof *c1), *cols[2] = {c0, c1};
        size_t n = 0, got;
        do {
            assert_int_equal(sky_profile_next(r, cols, blocks[b], &got, &e), SKY_OK);
            assert_true(n + got <= whole->n);
            assert_memory_equal(c0, whole->data + n, got * sizeof *c0);
            assert_memory_equal(c1, whole->data + whole->n + n, got * sizeof *c1);
            n += got;
        } while (got);
        assert_int_equal(n, whole->n);
        double x0, dx;
        size_t rows;
        sky_profile_reader_step(r, &x0, &dx, &rows);
        assert_int_equal(rows, whole->n);
        assert_true(x0 == whole->x0 && dx == whole->dx);   /* the same arithmetic */
        /* after the end it stays at the end */
        assert_int_equal(sky_profile_next(r, cols, blocks[b], &got, &e), SKY_OK);
        assert_int_equal(got, 0);
        sky_profile_close(r);
        free(c0);
        free(c1);
    }
    sky_profile_destroy(whole);
}

/* An error late in the file: the same message from both readers, the rows
 * before it delivered by the stream. */
static void test_errors_same(void **state)
{
    (void)state;
    static const char *tails[] = {"625.200,1,2\n", "625.125,inf,1\n", "625.125,1\n", "624.000,1,1\n"};
    for (size_t t = 0; t < 4; t++) {
        char path[128];
        snprintf(path, sizeof path, "%s/bad%zu.csv", dir, t);
        write_profile(path, 5001, tails[t]);
        sky_profile *p = NULL;
        sky_error e1, e2;
        int rc1 = sky_profile_read(path, &p, &e1);
        assert_int_equal(rc1, SKY_EPARSE);
        assert_null(p);
        /* the bad row is line 5004: two header lines, 5001 good rows */
        char want[160];
        snprintf(want, sizeof want, "%s:5004: ", path);
        if (strncmp(e1.msg, want, strlen(want)) != 0) fail_msg("message '%s' does not start '%s'", e1.msg, want);
        sky_profile_reader *r;
        assert_int_equal(sky_profile_open(path, &r, &e2), SKY_OK);
        double a[64], b[64], *cols[2] = {a, b};
        size_t n = 0, got;
        int rc2;
        while (!(rc2 = sky_profile_next(r, cols, 64, &got, &e2)) && got) n += got;
        assert_int_equal(rc2, SKY_EPARSE);
        assert_string_equal(e1.msg, e2.msg);
        assert_true(n <= 5001 && n >= 5001 - 64);
        assert_int_equal(sky_profile_next(r, cols, 64, &got, &e2), SKY_OK);   /* then only the end */
        assert_int_equal(got, 0);
        sky_profile_close(r);
    }
}

/* A record in three pieces: 1000 rows; left missing for 20 rows (a long
 * gap; right's values there are dropped); 980 rows with jitter and short
 * gaps; 50 rows missing and the grid 0.4 of a step off (a new grid); 950
 * rows.  Every block size gives the same rows, bit for bit, and the same
 * piece ends; the whole-file reader refuses the first long gap with the line
 * where the record resumes. */
static void write_pieces(const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("# pieces\nx_m,left_mm,right [mm]\n", f);
    for (long i = 0; i < 3000; i++) {
        if (i >= 2000 && i < 2050) continue;
        double x = 0.25 * (double)i + (i >= 2050 ? 0.1 : 0.0);
        if (i > 1030 && i < 1990) x += 0.05 * sin(1.7 * (double)i);   /* jitter up to 0.2 of the step */
        double l = sin(0.01 * (double)i), rr = cos(0.013 * (double)i);
        if (i >= 1000 && i < 1020) fprintf(f, "%.6f,nan,%.6f\n", x, rr);
        else if (i > 1030 && i < 1990 && i % 97 == 0) fprintf(f, "%.6f,,%.6f\n", x, rr);   /* short gaps */
        else if (i > 2060 && i % 89 == 0) fprintf(f, "%.6f,%.6f,NA\n", x, l);
        else fprintf(f, "%.6f,%.6f,%.6f\n", x, l, rr);
    }
    fclose(f);
}

static void test_pieces_blocks(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "%s/pieces.csv", dir);
    write_pieces(path);
    static const size_t blocks[] = {100000, 1, 7, 64, 1000, 980};
    const size_t total = 1000 + 980 + 950;
    double *ref = NULL;
    sky_profile_stats st0;
    for (size_t b = 0; b < sizeof blocks / sizeof blocks[0]; b++) {
        sky_profile_reader *r;
        sky_error e;
        assert_int_equal(sky_profile_open(path, &r, &e), SKY_OK);
        double *out = malloc(2 * (total + 1) * sizeof *out), *c0 = malloc(blocks[b] * sizeof *c0),
               *c1 = malloc(blocks[b] * sizeof *c1), *cols[2] = {c0, c1};
        size_t n = 0, got, ends[4], nends = 0;
        for (;;) {
            assert_int_equal(sky_profile_next(r, cols, blocks[b], &got, &e), SKY_OK);
            if (!got) break;
            assert_true(n + got <= total);
            memcpy(out + n, c0, got * sizeof *c0);
            memcpy(out + total + 1 + n, c1, got * sizeof *c1);
            n += got;
            if (sky_profile_reader_piece_end(r)) {
                assert_true(nends < 4);
                ends[nends++] = n;
            }
        }
        assert_int_equal(n, total);
        assert_int_equal(nends, 2);
        assert_int_equal(ends[0], 1000);
        assert_int_equal(ends[1], 1980);
        sky_profile_stats st;
        sky_profile_reader_stats(r, &st);
        assert_int_equal(st.rows_read, 2950);
        assert_int_equal(st.rows_out, total);
        assert_int_equal(st.pieces, 3);
        assert_int_equal(st.long_gaps, 2);
        assert_int_equal(st.rows_trimmed, 20);
        assert_true(st.dx == 0.25);
        assert_true(st.max_jitter > 0.04 && st.max_jitter <= 0.05 + 1e-9);
        assert_true(sky_profile_reader_nnotes(r) >= 3);
        if (b == 0) {
            ref = out;
            st0 = st;
        } else {
            assert_memory_equal(out, ref, total * sizeof *out);
            assert_memory_equal(out + total + 1, ref + total + 1, total * sizeof *out);
            assert_memory_equal(&st, &st0, sizeof st);
            free(out);
        }
        sky_profile_close(r);
        free(c0);
        free(c1);
    }
    /* a row written on the grid comes out as written */
    char want[32];
    snprintf(want, sizeof want, "%.6f", sin(0.01 * 5.0));
    assert_true(ref[5] == strtod(want, NULL) / 1000);
    free(ref);
    sky_profile *p = (sky_profile *)&p;
    sky_error e;
    assert_int_equal(sky_profile_read(path, &p, &e), SKY_EPARSE);
    assert_null(p);
    char msg[400];
    /* the resuming row (line 1023) is among the 1025 rows of the step estimate: named at its last, line 1027 */
    snprintf(msg, sizeof msg, "%s:1027: the record resumes at line 1023 after a gap longer than the 8 samples", path);
    if (strncmp(e.msg, msg, strlen(msg)) != 0) fail_msg("'%s' does not start '%s'", e.msg, msg);
}

/* `skytrain psd` of a file as a German spreadsheet writes it (';', decimal
 * commas, x in cm, quoted names in other case, CRLF) gives the numbers of the
 * plain file, byte for byte: 25·k cm / 100 is 0.25·k m exactly, "0,123456" is read as "0.123456". */
static void test_psd_formats_equal(void **state)
{
    (void)state;
    char plain[128], local[128];
    snprintf(plain, sizeof plain, "%s/plain.csv", dir);
    snprintf(local, sizeof local, "%s/local.csv", dir);
    FILE *f = fopen(plain, "w"), *g = fopen(local, "w");
    assert_non_null(f);
    assert_non_null(g);
    fputs("x_m,left_mm,right_mm\n", f);
    fputs("\"Distance [cm]\";\"Left (mm)\";RIGHT_MM\r\n", g);
    for (long i = 0; i < 3000; i++) {
        char l[32], r[32];
        snprintf(l, sizeof l, "%.6f", sin(0.01 * (double)i) + 0.3 * sin(0.31 * (double)i));
        snprintf(r, sizeof r, "%.6f", cos(0.013 * (double)i));
        fprintf(f, "%.2f,%s,%s\n", 0.25 * (double)i, l, r);
        *strchr(l, '.') = ',';
        *strchr(r, '.') = ',';
        fprintf(g, "%ld;%s;%s\r\n", 25 * i, l, r);
    }
    fclose(f);
    fclose(g);
    char args[400], *o1, *o2, *e1, *e2;
    snprintf(args, sizeof args, "psd %s --nperseg 512", plain);
    assert_int_equal(tu_run(args, &o1, &e1), 0);
    snprintf(args, sizeof args, "psd %s --nperseg 512", local);
    assert_int_equal(tu_run(args, &o2, &e2), 0);
    assert_true(strlen(o1) > 1000);
    /* the numbers alike (the header keeps the names as written: Left, RIGHT) */
    assert_non_null(strchr(o1, '\n'));
    assert_non_null(strchr(o2, '\n'));
    assert_string_equal(strchr(o1, '\n'), strchr(o2, '\n'));
    free(o1);
    free(o2);
    free(e1);
    free(e2);
}

/* sky_welch_plan_set_fs after the pushes = a plan made with that fs. */
static void test_set_fs(void **state)
{
    (void)state;
    size_t n = 20000;
    double *x = malloc(n * sizeof *x), a[129], b[129], fa[129], fb[129];
    for (size_t i = 0; i < n; i++) x[i] = sin(0.05 * (double)i) + 0.01 * (double)(i % 17);
    sky_welch_config cfg = sky_welch_default();
    sky_error e;
    for (int avg = 0; avg < 2; avg++) {
        cfg.average = avg ? SKY_AVG_MEDIAN : SKY_AVG_MEAN;
        cfg.fs = 1.0 / 0.125;
        assert_int_equal(sky_welch_estimate(&cfg, x, n, a, &e), SKY_OK);
        sky_welch_plan *p;
        assert_int_equal(sky_welch_plan_create(&cfg, &p, &e), SKY_OK);
        sky_welch_freqs(p, fa);
        sky_welch_plan_destroy(p);
        cfg.fs = 1.0;
        sky_welch *w;
        assert_int_equal(sky_welch_plan_create(&cfg, &p, &e), SKY_OK);
        assert_int_equal(sky_welch_create(p, &w, &e), SKY_OK);
        assert_int_equal(sky_welch_push(w, x, n, &e), SKY_OK);
        assert_int_equal(sky_welch_plan_set_fs(p, 8.0, &e), SKY_OK);
        assert_int_equal(sky_welch_result(w, b, &e), SKY_OK);
        sky_welch_freqs(p, fb);
        assert_memory_equal(a, b, sizeof a);
        assert_memory_equal(fa, fb, sizeof fa);
        assert_int_equal(sky_welch_plan_set_fs(p, 0.0, &e), SKY_EINVAL);
        assert_int_equal(sky_welch_plan_set_fs(p, NAN, &e), SKY_EINVAL);
        sky_welch_destroy(w);
        sky_welch_plan_destroy(p);
    }
    free(x);
}

/* Run skytrain with argv (argv[0] "skytrain") with n rows written into its
 * stdin by this process; returns the exit status, its peak RSS in KiB in
 * *rss_kb. */
static int run_from_pipe(char *const argv[], long n, long *rss_kb)
{
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        dup2(fd[0], 0);
        close(fd[0]);
        close(fd[1]);
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 2);
        execv(tu_bin(), argv);
        _exit(127);
    }
    close(fd[0]);
    FILE *f = fdopen(fd[1], "w");
    fputs("x_m,left_mm,right [mm]\n", f);
    for (long i = 0; i < n; i++) row(f, i);
    fclose(f);
    int st;
    struct rusage ru;
    assert_int_equal(wait4(pid, &st, 0, &ru), pid);
    *rss_kb = ru.ru_maxrss;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int psd_from_pipe(long n, const char *out, long *rss_kb)
{
    char *argv[] = {"skytrain", "psd", "/dev/stdin", "--nperseg", "1024", "-o", (char *)out, NULL};
    return run_from_pipe(argv, n, rss_kb);
}

/* The same bytes through a pipe as from a file; memory independent of the
 * length. */
static void test_psd_pipe(void **state)
{
    (void)state;
    char path[128], out1[128], out2[128], cmd[512];
    snprintf(path, sizeof path, "%s/q.csv", dir);
    snprintf(out1, sizeof out1, "%s/file.csv", dir);
    snprintf(out2, sizeof out2, "%s/pipe.csv", dir);
    long n = 200000;
    FILE *f = fopen(path, "w");
    fputs("x_m,left_mm,right [mm]\n", f);
    for (long i = 0; i < n; i++) row(f, i);
    fclose(f);
    snprintf(cmd, sizeof cmd, "psd %s --nperseg 1024 -o %s", path, out1);
    assert_int_equal(tu_run(cmd, NULL, NULL), 0);
    long rss_small, rss_big;
    assert_int_equal(psd_from_pipe(n, out2, &rss_small), 0);
    snprintf(cmd, sizeof cmd, "cmp -s %s %s", out1, out2);
    assert_int_equal(system(cmd), 0);
    if (getenv("SKYTRAIN_UNDER_VALGRIND")) return;   /* 4e6 rows take minutes there */
    /* 4·10⁶ rows: held whole, the two columns alone would be 64 MB */
    long big = 4000000;
    assert_int_equal(psd_from_pipe(big, out2, &rss_big), 0);
    print_message("  psd peak RSS: %ld KiB for %ld rows, %ld KiB for %ld rows\n", rss_small, n, rss_big, big);
    if (UNDER_ASAN) return;   /* ASan's shadow and quarantine are not the program's */
    assert_true(rss_big < 32 * 1024);          /* half of what holding it would take */
    assert_true(rss_big < rss_small + 8 * 1024);  /* 20× the rows, (almost) the same memory */
}

/* rms --profile streams too: the cross-level PSD of a pipe, the same bytes
 * as from the file, in memory independent of the length. */
static void test_rms_profile_pipe(void **state)
{
    (void)state;
    char path[128], out1[128], out2[128], cmd[512];
    snprintf(path, sizeof path, "%s/r.csv", dir);
    snprintf(out1, sizeof out1, "%s/rms-file.csv", dir);
    snprintf(out2, sizeof out2, "%s/rms-pipe.csv", dir);
    long n = 200000;
    FILE *f = fopen(path, "w");
    fputs("x_m,left_mm,right [mm]\n", f);
    for (long i = 0; i < n; i++) row(f, i);
    fclose(f);
    snprintf(cmd, sizeof cmd, "rms --profile %s --nperseg 1024 --speeds 20:60:20 -o %s", path, out1);
    assert_int_equal(tu_run(cmd, NULL, NULL), 0);
    char *argv[] = {"skytrain", "rms", "--profile", "/dev/stdin", "--nperseg", "1024", "--speeds", "20:60:20",
                    "-o", out2, NULL};
    long rss_small, rss_big;
    assert_int_equal(run_from_pipe(argv, n, &rss_small), 0);
    snprintf(cmd, sizeof cmd, "cmp -s %s %s", out1, out2);
    assert_int_equal(system(cmd), 0);
    if (getenv("SKYTRAIN_UNDER_VALGRIND")) return;
    assert_int_equal(run_from_pipe(argv, 4000000, &rss_big), 0);
    print_message("  rms --profile peak RSS: %ld KiB for %ld rows, %ld KiB for 4e6 rows\n", rss_small, n, rss_big);
    if (UNDER_ASAN) return;
    assert_true(rss_big < 32 * 1024);
    assert_true(rss_big < rss_small + 8 * 1024);
}

/* ---- cost before the first byte (issue 11): the program's time and memory */

/* Run skytrain with argv (argv[0] "skytrain"), stdin from /dev/null, stderr
 * into *err (caller frees); its exit status (-1: a signal), peak RSS in KiB
 * and wall time in s. */
static int run_costs(char *const argv[], long *rss_kb, double *secs, char **err)
{
    char errpath[128];
    snprintf(errpath, sizeof errpath, "%s/costs.err", dir);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int in = open("/dev/null", O_RDONLY), e = open(errpath, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        dup2(in, 0);
        dup2(e, 2);
        execv(tu_bin(), argv);
        _exit(127);
    }
    int st;
    struct rusage ru;
    assert_int_equal(wait4(pid, &st, 0, &ru), pid);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    *secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    *rss_kb = ru.ru_maxrss;
    *err = tu_read_file(errpath, NULL);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* psd of one column of a 10^5-column file: the header check was quadratic
 * (10.6 s) and the block 10^5 × 65536 doubles (52 GB: "out of memory"). */
static void cli_wide_file(void **state)
{
    (void)state;
    char path[128], out[128];
    snprintf(path, sizeof path, "%s/wide.csv", dir);
    snprintf(out, sizeof out, "%s/wide-psd.csv", dir);
    FILE *f = fopen(path, "w");
    fputs("x_m", f);
    for (int c = 0; c < 100000; c++) fprintf(f, ",c%d_mm", c);
    fputc('\n', f);
    for (int r = 0; r < 20; r++) {
        fprintf(f, "%d", r);
        for (int c = 0; c < 100000; c++) fprintf(f, ",%d", (r * 3 + c) % 10);
        fputc('\n', f);
    }
    fclose(f);
    char *argv[] = {"skytrain", "psd", path, "--column", "c5", "--nperseg", "8", "-o", out, NULL};
    long rss;
    double t;
    char *err;
    int rc = run_costs(argv, &rss, &t, &err);
    print_message("  psd of 1 of 10^5 columns: exit %d, %.2f s, peak RSS %ld KiB\n", rc, t, rss);
    if (rc != 0) fail_msg("exit %d: %s", rc, err);
    free(err);
    char *psd = tu_read_file(out, NULL);
    assert_non_null(psd);
    assert_true(strncmp(psd, "n_cpm,c5_psd\n", 13) == 0);
    free(psd);
    assert_true(t < 5.0);               /* measured 0.15-0.4 s (a loaded machine); it took 10.6 s */
    if (UNDER_ASAN) return;
    assert_true(rss < 256 * 1024);      /* measured 33 MB (the reader's 10^5 names and step window) */
}

/* A segment longer than the file can hold: refused from the file's size
 * without the Welch plan (10^8 points took 1.97 GB and 7.8 s); a file of
 * NUL bytes and a line without an end cost the first buffer and at most the
 * 16 MiB line limit (they cost their size: 1.5 GB, 2.1 GB). */
static void cli_costs_before_reading(void **state)
{
    (void)state;
    char path[128], out[128];
    snprintf(path, sizeof path, "%s/short.csv", dir);
    snprintf(out, sizeof out, "%s/short-psd.csv", dir);
    FILE *f = fopen(path, "w");
    fputs("x_m,left_mm,right [mm]\n", f);
    for (long i = 0; i < 40000; i++) row(f, i);
    fclose(f);
    char *argv[] = {"skytrain", "psd", path, "--nperseg", "4000000", "-o", out, NULL};
    long rss;
    double t;
    char *err, want[300];
    int rc = run_costs(argv, &rss, &t, &err);
    print_message("  psd --nperseg 4e6 on 40000 rows: exit %d, %.2f s, peak RSS %ld KiB\n", rc, t, rss);
    snprintf(want, sizeof want, "skytrain: psd: %s: 40000 samples, fewer than one segment (--nperseg 4000000)\n",
             path);
    assert_int_equal(rc, 2);
    assert_string_equal(err, want);
    free(err);
    assert_int_equal(access(out, F_OK), -1);
    assert_true(t < 2.0);               /* measured 0.05 s */
    if (!UNDER_ASAN) assert_true(rss < 64 * 1024);   /* measured 8 MB; the plan alone is 100 MB */
    /* the same through a pipe, whose size is unknown: the first block (a segment's worth, within 64 MB)
       holds the whole record, so no plan is made either */
    char *argvp[] = {"skytrain", "psd", "/dev/stdin", "--nperseg", "4000000", "-o", out, NULL};
    rc = run_from_pipe(argvp, 40000, &rss);
    print_message("  the same through a pipe: exit %d, peak RSS %ld KiB\n", rc, rss);
    assert_int_equal(rc, 2);
    assert_int_equal(access(out, F_OK), -1);
    if (!UNDER_ASAN) assert_true(rss < 64 * 1024);   /* measured 10 MB; it was 135 MB */
    /* 2 GB of NUL bytes (sparse) */
    snprintf(path, sizeof path, "%s/nul.csv", dir);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_int_equal(ftruncate(fd, (off_t)2 << 30), 0);
    close(fd);
    char *argv2[] = {"skytrain", "psd", path, "-o", out, NULL};
    rc = run_costs(argv2, &rss, &t, &err);
    print_message("  psd of 2 GB of NUL bytes: exit %d, %.3f s, peak RSS %ld KiB\n", rc, t, rss);
    snprintf(want, sizeof want, "skytrain: psd: %s:1: line contains a NUL byte (byte 1 of the line): a binary file, "
             "not CSV text\n", path);
    assert_int_equal(rc, 2);
    assert_string_equal(err, want);
    free(err);
    assert_true(t < 2.0);               /* measured 0.01 s */
    if (!UNDER_ASAN) assert_true(rss < 64 * 1024);   /* measured 7 MB */
    unlink(path);
    /* a 100 MB line without a line end, after a header */
    snprintf(path, sizeof path, "%s/longline.csv", dir);
    f = fopen(path, "w");
    fputs("x_m,left_mm\n0,1\n", f);
    static char chunk[1 << 20];
    memset(chunk, '7', sizeof chunk);
    for (int k = 0; k < 100; k++) fwrite(chunk, 1, sizeof chunk, f);
    fclose(f);
    rc = run_costs(argv2 /* path is the same buffer */, &rss, &t, &err);
    print_message("  psd of a 100 MB line: exit %d, %.3f s, peak RSS %ld KiB\n", rc, t, rss);
    snprintf(want, sizeof want, "skytrain: psd: %s:3: line longer than 16777216 bytes (the limit of a CSV line; a "
             "file without line ends?)\n", path);
    assert_int_equal(rc, 2);
    assert_string_equal(err, want);
    free(err);
    assert_true(t < 2.0);               /* measured 0.02 s */
    if (!UNDER_ASAN) assert_true(rss < 64 * 1024);   /* the 16 MiB limit and the program: measured 24 MB */
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blocks_equal_whole),
        cmocka_unit_test(test_errors_same),
        cmocka_unit_test(test_pieces_blocks),
        cmocka_unit_test(test_psd_formats_equal),
        cmocka_unit_test(test_set_fs),
        cmocka_unit_test(test_psd_pipe),
        cmocka_unit_test(test_rms_profile_pipe),
        cmocka_unit_test(cli_wide_file),
        cmocka_unit_test(cli_costs_before_reading),
    };
    return cmocka_run_group_tests_name("stream", tests, setup, teardown);
}

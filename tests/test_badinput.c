/* The bad-input catalogue: every reader and value option of the skytrain
 * program fed the inputs that break programs (empty files, a header only, CRLF
 * line ends, a UTF-8 byte-order mark, thousands of columns, lines of
 * megabytes, 1e400 and -nan, repeated or decreasing distances, uneven steps,
 * missing units, an inverted band, a zero step, grids that overflow size_t)
 * and the outputs that fail (a missing or read-only directory, a full disk, a
 * pipe that closes).  For each: the exit status (2 bad input, 1 a failure
 * while computing or writing, never a signal but the SIGPIPE of a reader that
 * went away, which ends the program quietly), the exact one-line message,
 * and that nothing is left in the output directory, neither the output nor
 * its hidden temporary ".NAME.XXXXXX".  Inputs that are accepted (CRLF, a BOM,
 * wide files, long comment lines) must give the same output as the plain
 * input.  docs/error-catalogue.md is this table as text.
 *
 * The read-only and full-disk cases mount small tmpfs file systems (root on
 * Linux); where mounting is not permitted they are skipped.  Every mount is
 * undone in the test's teardown, which cmocka runs even when the test fails. */
#include "testutil.h"
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>

static char g_dir[256];   /* /tmp/skytrain-badinput-XXXXXX       */
static char g_in[300];    /* its in/: the input files            */
static char g_out[300];   /* its out/: the output directory      */

/* ---------------------------------------------------------------- helpers */

/* s with every @IN@, @OUT@, @OUTFILE@ and @TOP@ replaced (malloc'd). */
static char *subst(const char *s, const char *in, const char *outfile)
{
    const char *keys[4] = {"@IN@", "@OUTFILE@", "@OUT@", "@TOP@"};
    const char *vals[4] = {in ? in : "", outfile ? outfile : "", g_out, tu_top()};
    size_t cap = strlen(s) + 1;
    for (const char *p = s; *p; p++)
        if (*p == '@') cap += 1024;
    char *r = malloc(cap), *w = r;
    while (*s) {
        int hit = 0;
        for (int k = 0; k < 4 && !hit; k++) {
            size_t kl = strlen(keys[k]);
            if (strncmp(s, keys[k], kl) == 0) {
                w += sprintf(w, "%s", vals[k]);
                s += kl;
                hit = 1;
            }
        }
        if (!hit) *w++ = *s++;
    }
    *w = '\0';
    return r;
}

/* The entries of a directory other than . and .., joined by spaces (malloc'd). */
static char *dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) fail_msg("cannot open directory %s", dir);
    char *r = calloc(1, 1);
    size_t len = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        size_t l = strlen(e->d_name);
        r = realloc(r, len + l + 2);
        if (len) r[len++] = ' ';
        memcpy(r + len, e->d_name, l + 1);
        len += l;
    }
    closedir(d);
    return r;
}

static void empty_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    char p[1024];
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    closedir(d);
}

/* Run a shell command line (with @BIN@ for the program); stderr into *err
 * (malloc'd); returns the exit status, or -1 - signal when killed by one. */
static int run_sh(const char *line, char **err)
{
    char errfile[512];
    snprintf(errfile, sizeof errfile, "%s/stderr.txt", g_dir);
    size_t cl = strlen(line) + strlen(tu_bin()) + strlen(errfile) + 64;
    char *cmd = malloc(cl), *w = cmd;
    for (const char *p = line; *p;) {
        if (strncmp(p, "@BIN@", 5) == 0) { w += sprintf(w, "%s", tu_bin()); p += 5; }
        else *w++ = *p++;
    }
    sprintf(w, " >/dev/null 2>%s", errfile);
    int st = system(cmd);
    free(cmd);
    *err = tu_read_file(errfile, NULL);
    if (!*err) *err = strdup("");
    unlink(errfile);
    if (st == -1) fail_msg("system() failed");
    if (WIFSIGNALED(st)) return -1 - WTERMSIG(st);
    /* the shell reports a child killed by signal N as 128 + N */
    if (WEXITSTATUS(st) > 128) return -1 - (WEXITSTATUS(st) - 128);
    return WEXITSTATUS(st);
}

/* stderr must be exactly the line want (newline-terminated). */
static void expect_line(const char *what, const char *err, const char *want)
{
    size_t wl = strlen(want);
    if (strncmp(err, want, wl) != 0 || err[wl] != '\n' || err[wl + 1] != '\0')
        fail_msg("%s:\n  stderr   '%s'\n  expected '%s\\n'", what, err, want);
}

/* ------------------------------------------------------- generated inputs */

enum { WIDE = 5000, MEGA = 4 << 20 };

static void put_n(FILE *f, int ch, size_t n)
{
    for (size_t i = 0; i < n; i++) putc(ch, f);
}

/* a profile with WIDE signal columns, all the same signal */
static void gen_profile_wide(FILE *f)
{
    fputs("x_m", f);
    for (int j = 1; j <= WIDE; j++) fprintf(f, ",c%d_mm", j);
    fputc('\n', f);
    for (int r = 0; r < 8; r++) {
        fprintf(f, "%g", 0.1 * r);
        for (int j = 1; j <= WIDE; j++) fprintf(f, ",%d", (r * 5) % 7);
        fputc('\n', f);
    }
}

static void gen_profile_megaline(FILE *f)   /* a 4 MB field of digits */
{
    fputs("x_m,left_mm\n0,1\n0.1,", f);
    put_n(f, '1', MEGA);
    fputs("\n0.2,3\n0.3,1\n", f);
}

static const char profile_plain[] = "x_m,left_mm\n0,1\n0.1,2\n0.2,3\n0.3,1\n0.4,0\n0.5,2\n";

static void gen_profile_megacomment(FILE *f)
{
    fputs("x_m,left_mm\n0,1\n0.1,2\n#", f);
    put_n(f, 'c', MEGA);
    fputs("\n0.2,3\n0.3,1\n0.4,0\n0.5,2\n", f);
}

static void gen_profile_meganumber(FILE *f)   /* 0.000…0002: 4 MB of zeros, a valid number */
{
    fputs("x_m,left_mm\n0,1\n0.1,0.", f);
    put_n(f, '0', MEGA);
    fputs("2\n0.2,3\n0.3,1\n0.4,0\n0.5,2\n", f);
}

static const char psd_plain[] = "n_cpm,psd\n0.01,1e-5\n0.1,1e-6\n1,1e-7\n";

static void gen_psd_wide(FILE *f)   /* the first PSD column is psd_plain's */
{
    fputs("n_cpm,psd", f);
    for (int j = 2; j <= WIDE; j++) fprintf(f, ",psd%d", j);
    fputc('\n', f);
    const char *rows[3][2] = {{"0.01", "1e-5"}, {"0.1", "1e-6"}, {"1", "1e-7"}};
    for (int r = 0; r < 3; r++) {
        fprintf(f, "%s,%s", rows[r][0], rows[r][1]);
        for (int j = 2; j <= WIDE; j++) fprintf(f, ",%d", j);
        fputc('\n', f);
    }
}

static void gen_psd_megaline(FILE *f)
{
    fputs("n_cpm,psd\n0.01,1e-5\n0.1,", f);
    put_n(f, '1', MEGA);
    fputs("\n1,1e-7\n", f);
}

static void gen_psd_megacomment(FILE *f)
{
    fputs("n_cpm,psd\n0.01,1e-5\n#", f);
    put_n(f, 'c', MEGA);
    fputs("\n0.1,1e-6\n1,1e-7\n", f);
}

static const char spec_plain[] =
    "name     = bad-sncf\n"
    "quantity = crosslevel\n"
    "formula  = sncf\n"
    "variable = cycle/m\n"
    "sided    = one\n"
    "unit     = m\n"
    "A        = 1.5e-4 m^2/(cycle/m)\n"
    "n0       = 0.0489 1/m\n"
    "band     = 2:40\n"
    "source   = test input\n";

static void gen_spec_meganote(FILE *f)
{
    fputs(spec_plain, f);
    fputs("note     = ", f);
    put_n(f, 'n', MEGA);
    fputc('\n', f);
}

static void gen_spec_megacomment(FILE *f)
{
    fputs(spec_plain, f);
    fputc('#', f);
    put_n(f, 'c', MEGA);
    fputc('\n', f);
}

static const char table_plain[] =
    "name     = bad-table\n"
    "quantity = crosslevel\n"
    "formula  = table\n"
    "variable = cycle/m\n"
    "sided    = one\n"
    "unit     = m\n"
    "source   = test input\n"
    "table:\n"
    "0.01  1e-5\n"
    "0.1   1e-6\n"
    "1     1e-7\n";

static void gen_ini_megacomment(FILE *f)
{
    fputs("[cabin]\nb = 0.1\n#", f);
    put_n(f, 'c', MEGA);
    fputs("\nlc = 2.5\n", f);
}

static void gen_ini_megavalue(FILE *f)
{
    fputs("[cabin]\nmass = ", f);
    put_n(f, '5', MEGA);
    fputc('\n', f);
}

/* accelerations: 6 s at 200 Hz; variant picks the defect */
enum { A_PLAIN, A_CRLF, A_BOM, A_BIG, A_NAN, A_DUP, A_DEC, A_UNEVEN, A_WIDE, A_MEGA, A_MEGACOMMENT };

static void gen_accel(FILE *f, int v)
{
    const char *eol = v == A_CRLF ? "\r\n" : "\n";
    if (v == A_BOM) fputs("\xEF\xBB\xBF", f);
    fprintf(f, "t_s,ay");
    if (v == A_WIDE)
        for (int j = 0; j < WIDE; j++) fputs(j == 0 ? ",ax,az" : j == 1 ? ",ay" : ",ay", f);
    fputs(eol, f);
    for (int i = 0; i < 1200; i++) {
        double t = i / 200.0;
        if (v == A_UNEVEN && i == 99) t += 0.0001;
        if (v == A_DEC && i == 99) t = 0.1;
        if (v == A_DUP && i == 99) t = 98 / 200.0;
        if (v == A_BIG && i == 99) { fprintf(f, "%.6f,1e400%s", t, eol); continue; }
        if (v == A_NAN && i == 99) { fprintf(f, "%.6f,-nan%s", t, eol); continue; }
        if (v == A_MEGA && i == 99) {
            fprintf(f, "%.6f,", t);
            put_n(f, '1', MEGA);
            fputs(eol, f);
            continue;
        }
        if (v == A_MEGACOMMENT && i == 99) {
            fputc('#', f);
            put_n(f, 'c', MEGA);
            fputs(eol, f);
        }
        fprintf(f, "%.6f,%.6f%s", t, sin(i / 10.0), eol);
    }
}
#define GEN_ACCEL(V, fn) static void fn(FILE *f) { gen_accel(f, V); }
GEN_ACCEL(A_PLAIN, gen_accel_plain)
GEN_ACCEL(A_CRLF, gen_accel_crlf)
GEN_ACCEL(A_BOM, gen_accel_bom)
GEN_ACCEL(A_BIG, gen_accel_big)
GEN_ACCEL(A_NAN, gen_accel_nan)
GEN_ACCEL(A_DUP, gen_accel_dup)
GEN_ACCEL(A_DEC, gen_accel_dec)
GEN_ACCEL(A_UNEVEN, gen_accel_uneven)
GEN_ACCEL(A_WIDE, gen_accel_wide)
GEN_ACCEL(A_MEGA, gen_accel_mega)
GEN_ACCEL(A_MEGACOMMENT, gen_accel_megacomment)

/* ---------------------------------------------------------------- checks */

/* psd of the wide profile: WIDE PSD columns, all equal in every row */
static void check_wide_psd(const char *out)
{
    char *b = tu_read_file(out, NULL);
    assert_non_null(b);
    size_t rows = 0;
    for (char *line = b; *line; rows++) {
        char *nl = strchr(line, '\n');
        assert_non_null(nl);
        *nl = '\0';
        size_t nf = 1;
        for (char *p = line; *p; p++) nf += *p == ',';
        assert_int_equal(nf, WIDE + 1);
        if (rows > 0) {
            char *first = strchr(line, ',') + 1;
            size_t fl = strcspn(first, ",");
            for (char *p = first; (p = strchr(p, ',')); p++)
                if (strncmp(p + 1, first, fl) != 0) fail_msg("row %zu: PSD columns differ", rows);
        }
        line = nl + 1;
    }
    assert_int_equal(rows, 1 + 4 / 2 + 1);   /* header, nperseg/2 + 1 bins */
    free(b);
}

/* Issue 11, cost before the first byte: a file of NUL bytes, a line past
 * the 16 MiB limit, 10^5 columns of which one is asked for. */
static void gen_profile_nul(FILE *f) { put_n(f, '\0', 1 << 20); }

static void gen_profile_overlong(FILE *f)
{
    fputs("x_m,left_mm\n0,1\n0.1,", f);
    put_n(f, '7', (16 << 20) + 1);
}

static void gen_profile_100k(FILE *f)   /* column c5 holds profile_plain's values */
{
    static const char *const c5[6] = {"1", "2", "3", "1", "0", "2"};
    fputs("x_m", f);
    for (int j = 0; j < 100000; j++) fprintf(f, ",c%d_mm", j);
    fputc('\n', f);
    for (int r = 0; r < 6; r++) {
        fprintf(f, "%g", 0.1 * r);
        for (int j = 0; j < 100000; j++) fprintf(f, ",%s", j == 5 ? c5[r] : "9");
        fputc('\n', f);
    }
}

/* ----------------------------------------------------------- the catalogue */

typedef struct bcase {
    const char *name;    /* the case, also the input file's name         */
    const char *ext;     /* the input's extension; NULL: no input file   */
    const char *input;   /* its content, or NULL and gen writes it       */
    void (*gen)(FILE *);
    const char *args;    /* @IN@ input, @OUTFILE@ output, @OUT@ its dir  */
    int status;          /* exit status                                  */
    const char *msg;     /* the exact stderr line; NULL: none (accepted) */
    /* accepted inputs: the same data written plainly (content or gen); the
     * two outputs must be equal byte for byte.  check: more on the output. */
    const char *plain;
    void (*plain_gen)(FILE *);
    void (*check)(const char *out);
} bcase;

#define PSD "psd @IN@ --nperseg 4 -o @OUTFILE@"
#define RMS "rms --psd @IN@ --speeds 10:20:10 -o @OUTFILE@"
#define SPEC "spectrum show @IN@ --points 3 -o @OUTFILE@"
#define INI "params --json --config @IN@ -o @OUTFILE@"
#define ACC "comfort @IN@ --json -o @OUTFILE@"
#define MODEL "freqresp --model @IN@ --input u --output y --points 3 -o @OUTFILE@"
#define MODEL_HEAD "[parameters]\nk = 2\nj = 2*k\n[inputs]\nu = crosslevel at 0\n[outputs]\ny = m\n[ss]\n"
#define MODEL_PLAIN MODEL_HEAD "A = -k\nB = 1\nC = 1\n"
#define TRACK "track --spectrum ore-low-vertical --length 100 --dx 0.1"

static const bcase cases[] = {
    /* ---- track profiles (psd; rms --profile and simulate --track read them the same way) */
    {"profile-empty", ".csv", "", NULL, PSD, 2, "skytrain: psd: @IN@:1: empty file", 0, 0, 0},
    {"profile-blank-lines", ".csv", "\n# only a comment\n\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: no header row (only blank or comment lines)", 0, 0, 0},
    {"profile-header-only", ".csv", "x_m,left_mm\n", NULL, PSD, 2, "skytrain: psd: @IN@:1: header only: no data rows", 0, 0, 0},
    {"profile-one-row", ".csv", "x_m,left_mm\n0,1\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:2: only one data row; need at least 2 to define the step", 0, 0, 0},
    {"profile-crlf", ".csv", "x_m,left_mm\r\n0,1\r\n0.1,2\r\n0.2,3\r\n0.3,1\r\n0.4,0\r\n0.5,2\r\n", NULL, PSD, 0, NULL,
     profile_plain, 0, 0},
    {"profile-bom", ".csv", "\xEF\xBB\xBFx_m,left_mm\n0,1\n0.1,2\n0.2,3\n0.3,1\n0.4,0\n0.5,2\n", NULL, PSD, 0, NULL,
     profile_plain, 0, 0},
    {"profile-5000-columns", ".csv", NULL, gen_profile_wide, PSD, 0, NULL, 0, 0, check_wide_psd},
    {"profile-4MB-field", ".csv", NULL, gen_profile_megaline, PSD, 2,
     "skytrain: psd: @IN@:3: column 2 (left): '1111111111111111111111111111111111111111' overflows a double", 0, 0, 0},
    {"profile-4MB-comment", ".csv", NULL, gen_profile_megacomment, PSD, 0, NULL, profile_plain, 0, 0},
    {"profile-4MB-number", ".csv", NULL, gen_profile_meganumber, PSD, 0, NULL,
     "x_m,left_mm\n0,1\n0.1,0\n0.2,3\n0.3,1\n0.4,0\n0.5,2\n", 0, 0},
    {"profile-1e400", ".csv", "x_m,left_mm\n0,1\n0.1,1e400\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: column 2 (left): '1e400' overflows a double", 0, 0, 0},
    {"profile-cr-only", ".csv", "x_m,left_mm\r0,1\r0.1,2\r0.2,3\r", NULL, PSD, 2,
     "skytrain: psd: @IN@:1: CR-only line ends (old Mac format); save the file with LF or CRLF line ends", 0, 0, 0},
    {"profile-rms-no-right", ".csv", "x_m,left_mm\n0,1\n0.1,2\n0.2,3\n", NULL,
     "rms --profile @IN@ --speeds 10:20:10 -o @OUTFILE@", 2,
     "skytrain: rms: @IN@:1: needs a 'crosslevel' column or 'left' and 'right' columns", 0, 0, 0},
    {"profile-nan", ".csv", "x_m,left_mm\n0,1\n0.1,-nan\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: only one row with a value in every column (2 data rows; gaps at the ends are "
     "dropped); need at least 2", 0, 0, 0},
    {"profile-inf", ".csv", "x_m,left_mm\n0,1\n0.1,-inf\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: column 2 (left): '-inf' is not finite", 0, 0, 0},
    {"profile-inf-distance", ".csv", "x_m,left_mm\n0,1\ninf,2\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: column 1 (distance): 'inf' is not finite", 0, 0, 0},
    {"profile-not-a-number", ".csv", "x_m,left_mm\n0,1\n0.1,0x1p3\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: column 2 (left): '0x1p3' is not a number", 0, 0, 0},
    {"profile-repeated-distance", ".csv", "x_m,left_mm\n0,1\n0.1,2\n0.1,3\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:4: distance 0.1 m repeats the previous row's", 0, 0, 0},
    {"profile-decreasing-distance", ".csv", "x_m,left_mm\n0,1\n0.1,2\n0.05,3\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:4: distance decreases (0.05 m after 0.1 m)", 0, 0, 0},
    {"profile-uneven-step", ".csv", "x_m,left_mm\n0,1\n0.1,2\n0.2,3\n0.34,3\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:5: non-uniform spacing: 0.34 m is 0.4 of the step 0.1 m off the uniform grid (next "
     "grid point 0.3 m); up to 0.25 of a step is taken as jitter and resampled", 0, 0, 0},
    {"profile-no-unit", ".csv", "x_m,left\n0,1\n0.1,2\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:1: column 2 'left' has no unit (end the name in _m or _mm, or add [m], [mm], (m) or (mm))",
     0, 0, 0},
    {"profile-short-row", ".csv", "x_m,left_mm,right_mm\n0,1,2\n0.1,2\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: row has 2 fields, the header (line 1) has 3", 0, 0, 0},
    {"profile-semicolons", ".csv", "x_m;left_mm\n0;1\n0,1;2\n0,2;3\n0,3;1\n0,4;0\n0,5;2\n", NULL, PSD, 0, NULL,
     profile_plain, 0, 0},
    {"profile-time-column", ".csv", "t_s,left_mm\n0,1\n0.1,2\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:1: column 1 't_s' is a time, not a distance; a profile runs over the distance x (m, km, "
     "cm, mm, ft): convert with x = v\xC2\xB7t for the speed v", 0, 0, 0},
    {"profile-separator-mismatch", ".csv", "x_m;left_mm\n0;1\n0.1,2\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: row is separated by ',' but the header (line 1) by ';'", 0, 0, 0},
    {"profile-decimal-comma", ".csv", "x_m,left_mm\n0,1\n0,1,2,5\n", NULL, PSD, 2,
     "skytrain: psd: @IN@:3: row has 4 fields, the header (line 1) has 2; if these are decimal commas ('0,1,...'), "
     "they cannot be told from the separator: separate the fields with ';' or tabs", 0, 0, 0},
    {"profile-simulate-long-gap", ".csv",
     "x_m,crosslevel_m\n0,0\n1,0\n2,nan\n3,nan\n4,nan\n5,nan\n6,nan\n7,nan\n8,nan\n9,nan\n10,nan\n11,nan\n12,0\n13,0\n",
     NULL, "simulate --track @IN@ -o @OUTFILE@", 2,
     "skytrain: simulate: @IN@:15: the record resumes at line 14 after a gap longer than the 8 samples that are "
     "filled by interpolation (the last row before it: line 3); this command needs one unbroken record: cut the "
     "file at the gap, or fill it", 0, 0, 0},
    {"profile-simulate-track", ".csv", "x_m,left_mm\n0,1\n0.1,2\n0.1,3\n", NULL,
     "simulate --track @IN@ -o @OUTFILE@", 2, "skytrain: simulate: @IN@:4: distance 0.1 m repeats the previous row's",
     0, 0, 0},
    {"profile-simulate-no-crosslevel", ".csv", "x_m,height_m\n0,1\n1,2\n2,3\n", NULL, "simulate --track @IN@ -o @OUTFILE@", 2,
     "skytrain: simulate: @IN@:1: needs a 'crosslevel' column or 'left' and 'right' columns", 0, 0, 0},
    {"profile-simulate-short", ".csv", "x_m,crosslevel_m\n0,1\n1,2\n2,3\n", NULL, "simulate --track @IN@ -o @OUTFILE@", 2,
     "skytrain: simulate: @IN@: the profile (2 m) is not longer than the vehicle's axle span (8 m)", 0, 0, 0},
    {"profile-rms-profile", ".csv", "x_m,left_mm,right_mm\n0,1,1\n0.1,-inf,1\n", NULL,
     "rms --profile @IN@ --speeds 10:20:10 -o @OUTFILE@", 2, "skytrain: rms: @IN@:3: column 2 (left): '-inf' is not finite",
     0, 0, 0},
    {"profile-missing", NULL, NULL, NULL, "psd @OUT@/missing.csv -o @OUTFILE@", 2,
     "skytrain: psd: @OUT@/missing.csv: cannot open: No such file or directory", 0, 0, 0},

    /* ---- tabulated PSDs as CSV (rms --psd, spectrum show X.csv, map --psd, track --spectrum X.csv) */
    {"psd-empty", ".csv", "", NULL, RMS, 2, "skytrain: rms: @IN@:1: empty file", 0, 0, 0},
    {"psd-header-only", ".csv", "n_cpm,psd\n", NULL, RMS, 2, "skytrain: rms: @IN@:1: table needs at least 2 rows (has 0)",
     0, 0, 0},
    {"psd-crlf", ".csv", "n_cpm,psd\r\n0.01,1e-5\r\n0.1,1e-6\r\n1,1e-7\r\n", NULL, RMS, 0, NULL, psd_plain, 0, 0},
    {"psd-bom", ".csv", "\xEF\xBB\xBFn_cpm,psd\n0.01,1e-5\n0.1,1e-6\n1,1e-7\n", NULL, RMS, 0, NULL, psd_plain, 0, 0},
    {"psd-5000-columns", ".csv", NULL, gen_psd_wide, RMS, 0, NULL, psd_plain, 0, 0},
    {"psd-4MB-field", ".csv", NULL, gen_psd_megaline, RMS, 2,
     "skytrain: rms: @IN@:3: column psd: '1111111111111111111111111111111111111111' overflows a double", 0, 0, 0},
    {"psd-4MB-comment", ".csv", NULL, gen_psd_megacomment, RMS, 0, NULL, psd_plain, 0, 0},
    {"psd-1e400", ".csv", "n_cpm,psd\n0.01,1e-5\n0.1,1e400\n", NULL, RMS, 2,
     "skytrain: rms: @IN@:3: column psd: '1e400' overflows a double", 0, 0, 0},
    {"psd-nan", ".csv", "n_cpm,psd\n0.01,1e-5\n0.1,-nan\n", NULL, RMS, 2,
     "skytrain: rms: @IN@:3: column psd: '-nan' is not finite", 0, 0, 0},
    {"psd-repeated-n", ".csv", "n_cpm,psd\n0.01,1e-5\n0.01,1e-6\n", NULL, RMS, 2,
     "skytrain: rms: @IN@:3: n not strictly increasing (0.01 after 0.01)", 0, 0, 0},
    {"psd-decreasing-n", ".csv", "n_cpm,psd\n0.01,1e-5\n0.1,1e-6\n0.05,1e-6\n", NULL, RMS, 2,
     "skytrain: rms: @IN@:4: n not strictly increasing (0.05 after 0.1)", 0, 0, 0},
    {"psd-no-unit", ".csv", "freq,psd\n0.01,1e-5\n0.1,1e-6\n", NULL, RMS, 2,
     "skytrain: rms: @IN@:1: header must start with n_cpm (cycles/m) or n_radpm (rad/m), got 'freq'", 0, 0, 0},
    {"psd-zero", ".csv", "n_cpm,psd\n0.01,0\n0.1,1e-6\n", NULL, RMS, 2,
     "skytrain: rms: @IN@:2: PSD must be > 0 for log-log interpolation (got 0)", 0, 0, 0},
    {"psd-spectrum-show", ".csv", "n_cpm,psd\n0.01,1e-5\n0.1,-nan\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:3: column psd: '-nan' is not finite", 0, 0, 0},

    /* ---- .spec spectrum files (spectrum show, rms/map/track --spectrum FILE.spec) */
    {"spec-empty", ".spec", "", NULL, SPEC, 2, "skytrain: spectrum: @IN@:1: empty file",
     0, 0, 0},
    {"spec-header-only", ".spec",
     "name = t\nquantity = crosslevel\nformula = table\nvariable = cycle/m\nsided = one\nunit = m\nsource = s\ntable:\n",
     NULL, SPEC, 2, "skytrain: spectrum: @IN@:8: table needs at least 2 rows (has 0)", 0, 0, 0},
    {"spec-crlf", ".spec",
     "name     = bad-sncf\r\nquantity = crosslevel\r\nformula  = sncf\r\nvariable = cycle/m\r\nsided    = one\r\n"
     "unit     = m\r\nA        = 1.5e-4 m^2/(cycle/m)\r\nn0       = 0.0489 1/m\r\nband     = 2:40\r\n"
     "source   = test input\r\n", NULL, SPEC, 0, NULL, spec_plain, 0, 0},
    {"spec-bom", ".spec",
     "\xEF\xBB\xBFname     = bad-sncf\nquantity = crosslevel\nformula  = sncf\nvariable = cycle/m\nsided    = one\n"
     "unit     = m\nA        = 1.5e-4 m^2/(cycle/m)\nn0       = 0.0489 1/m\nband     = 2:40\n"
     "source   = test input\n", NULL, SPEC, 0, NULL, spec_plain, 0, 0},
    {"spec-4MB-note", ".spec", NULL, gen_spec_meganote, SPEC, 0, NULL, spec_plain, 0, 0},
    {"spec-4MB-comment", ".spec", NULL, gen_spec_megacomment, SPEC, 0, NULL, spec_plain, 0, 0},
    {"spec-1e400", ".spec",
     "name = t\nquantity = crosslevel\nformula = sncf\nvariable = cycle/m\nsided = one\nunit = m\n"
     "A = 1e400 m^2/(cycle/m)\nn0 = 0.0489 1/m\nband = 2:40\nsource = s\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:7: A: '1e400 m^2/(cycle/m)' overflows a double", 0, 0, 0},
    {"spec-nan", ".spec",
     "name = t\nquantity = crosslevel\nformula = sncf\nvariable = cycle/m\nsided = one\nunit = m\n"
     "A = -nan m^2/(cycle/m)\nn0 = 0.0489 1/m\nband = 2:40\nsource = s\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:7: A: '-nan m^2/(cycle/m)' is not finite", 0, 0, 0},
    {"spec-unit-missing", ".spec",
     "name = t\nquantity = crosslevel\nformula = sncf\nvariable = cycle/m\nsided = one\nunit = m\n"
     "A = 1.5e-4\nn0 = 0.0489 1/m\nband = 2:40\nsource = s\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:7: A: no unit; expected m^2/(cycle/m)", 0, 0, 0},
    {"spec-decimal-comma", ".spec",
     "name = t\nquantity = crosslevel\nformula = sncf\nvariable = cycle/m\nsided = one\nunit = m\n"
     "A = 1.5e-4 m^2/(cycle/m)\nn0 = 0,0489 1/m\nband = 2:40\nsource = s\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:8: n0: '0,0489 1/m': a decimal comma? numbers take a point", 0, 0, 0},
    {"spec-band-inverted", ".spec",
     "name = t\nquantity = crosslevel\nformula = sncf\nvariable = cycle/m\nsided = one\nunit = m\n"
     "A = 1.5e-4 m^2/(cycle/m)\nn0 = 0.0489 1/m\nband = 40:2\nsource = s\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:9: inverted band 40:2 (write the shorter wavelength first, in m)", 0, 0, 0},
    {"spec-table-repeated-n", ".spec",
     "name = t\nquantity = crosslevel\nformula = table\nvariable = cycle/m\nsided = one\nunit = m\nsource = s\n"
     "table:\n0.01 1e-5\n0.01 1e-6\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:10: n not strictly increasing (0.01 after 0.01)", 0, 0, 0},
    {"spec-table-decreasing-n", ".spec",
     "name = t\nquantity = crosslevel\nformula = table\nvariable = cycle/m\nsided = one\nunit = m\nsource = s\n"
     "table:\n0.5 1e-5\n0.25 1e-6\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:10: n not strictly increasing (0.25 after 0.5)", 0, 0, 0},
    {"spec-table-1e400", ".spec",
     "name = t\nquantity = crosslevel\nformula = table\nvariable = cycle/m\nsided = one\nunit = m\nsource = s\n"
     "table:\n0.01 1e-5\n0.1 1e400\n", NULL, SPEC, 2,
     "skytrain: spectrum: @IN@:10: table row '0.1 1e400': the PSD overflows a double", 0, 0, 0},
    {"spec-table-crlf", ".spec",
     "name     = bad-table\r\nquantity = crosslevel\r\nformula  = table\r\nvariable = cycle/m\r\nsided    = one\r\n"
     "unit     = m\r\nsource   = test input\r\ntable:\r\n0.01  1e-5\r\n0.1   1e-6\r\n1     1e-7\r\n", NULL, SPEC, 0,
     NULL, table_plain, 0, 0},
    {"spec-rms", ".spec",
     "name = t\nquantity = crosslevel\nformula = sncf\nvariable = cycle/m\nsided = one\nunit = m\n"
     "A = 1.5e-4 m^2/(cycle/m)\nn0 = 0.0489 1/m\nband = 40:2\nsource = s\n", NULL,
     "rms --spectrum @IN@ --speeds 10:20:10 -o @OUTFILE@", 2,
     "skytrain: rms: @IN@:9: inverted band 40:2 (write the shorter wavelength first, in m)", 0, 0, 0},

    /* ---- INI configuration (--config, every command) */
    {"ini-empty", ".ini", "", NULL, INI, 0, NULL, "mass = 5000\n", 0, 0},
    {"ini-section-only", ".ini", "[cabin]\n", NULL, INI, 0, NULL, "", 0, 0},
    {"ini-crlf", ".ini", "[cabin]\r\nb = 0.1\r\nlc = 2.5\r\n", NULL, INI, 0, NULL, "[cabin]\nb = 0.1\nlc = 2.5\n", 0, 0},
    {"ini-bom", ".ini", "\xEF\xBB\xBF[cabin]\nb = 0.1\nlc = 2.5\n", NULL, INI, 0, NULL, "[cabin]\nb = 0.1\nlc = 2.5\n", 0,
     0},
    {"ini-4MB-comment", ".ini", NULL, gen_ini_megacomment, INI, 2, "skytrain: params: @IN@:3: line longer than 199 characters",
     0, 0, 0},
    {"ini-4MB-value", ".ini", NULL, gen_ini_megavalue, INI, 2, "skytrain: params: @IN@:2: line longer than 199 characters",
     0, 0, 0},
    {"ini-1e400", ".ini", "mass = 1e400\n", NULL, INI, 2, "skytrain: params: @IN@:1: mass: '1e400' is not a finite number",
     0, 0, 0},
    {"ini-nan", ".ini", "[cabin]\nmass = -nan\n", NULL, INI, 2,
     "skytrain: params: @IN@:2: mass: '-nan' is not a finite number", 0, 0, 0},
    {"ini-repeated-key", ".ini", "mass = 5000\nmass = 6000\n", NULL, INI, 2, "skytrain: params: @IN@:2: key 'mass' given twice",
     0, 0, 0},
    {"ini-unit", ".ini", "mass = 5000 kg\n", NULL, INI, 2, "skytrain: params: @IN@:1: mass: '5000 kg' is not a finite number",
     0, 0, 0},
    {"ini-speed-unit", ".ini", "speed = 50 mph\n", NULL, INI, 2,
     "skytrain: params: @IN@:1: speed: '50 mph' is not a speed (km/h, or a number with suffix m/s)", 0, 0, 0},
    {"ini-out-of-range", ".ini", "[cabin]\n; heavier\nmass = -5\n", NULL, INI, 2,
     "skytrain: params: @IN@:3: mass (cabin mass m) must be > 0 kg (got -5)", 0, 0, 0},
    {"ini-malformed", ".ini", "mass\n", NULL, INI, 2, "skytrain: params: @IN@:1: malformed line (expected key = value)", 0, 0,
     0},
    {"ini-section", ".ini", "[other]\nmass = 1\n", NULL, INI, 2,
     "skytrain: params: @IN@:2: unknown section [other] (use [cabin] or none)", 0, 0, 0},
    {"ini-directory", NULL, NULL, NULL, "params --config @OUT@ -o @OUTFILE@", 2,
     "skytrain: params: config file '@OUT@' is not a regular file", 0, 0, 0},
    /* ---- model files (--model, docs/models.md; more in tests/test_model_file.c) */
    {"model-empty", ".model", "", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@: no [ss] section: the model needs A, B, C, D (or M, C, K in [mck]; docs/models.md)", 0,
     0, 0},
    {"model-mck-singular-mass", ".model", "[inputs]\nu = crosslevel at 0\n[outputs]\ny = m\n[dofs]\nq = m\np = rad\n[mck]\n"
     "M = 1, 1; 1, 1\nK = 1, 0; 0, 1\nF = 1; 0\nCq = 1, 0\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:9: the mass matrix M is singular (pivot 2 is 0): every degree of freedom needs inertia",
     0, 0, 0},
    {"model-crlf", ".model", "[parameters]\r\nk = 2\r\nj = 2*k\r\n[inputs]\r\nu = crosslevel at 0\r\n[outputs]\r\n"
     "y = m\r\n[ss]\r\nA = -k\r\nB = 1\r\nC = 1\r\n", NULL, MODEL, 0, NULL, MODEL_PLAIN, 0, 0},
    {"model-bom", ".model", "\xEF\xBB\xBF" MODEL_PLAIN, NULL, MODEL, 0, NULL, MODEL_PLAIN, 0, 0},
    {"model-unknown-name", ".model", MODEL_HEAD "A = -k*foo\nB = 1\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:9: A(1,1) = '-k*foo': unknown name 'foo' (names: the parameters, pi, and functions such "
     "as sqrt exp sin cos)", 0, 0, 0},
    {"model-used-before-defined", ".model", "[parameters]\nj = 2*k\nk = 2\n[ss]\nA = -1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:2: parameter 'j' = '2*k' uses 'k' before it is defined (line 3); define it above", 0, 0, 0},
    {"model-row-length", ".model", MODEL_HEAD "A = 0, 1;\n  -k\nB = 1\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:10: A: row 2 has 1 entries, row 1 has 2; every row needs the same number", 0, 0, 0},
    {"model-shape", ".model", MODEL_HEAD "A = -k\nB = 1, 2\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:10: B is 1×2; it must be 1×1 (states × inputs: 1 states, 1 inputs, 1 outputs)", 0, 0, 0},
    {"model-no-C", ".model", MODEL_HEAD "A = -k\nB = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@: [ss] has no C; it must be 1×1 (outputs × states)", 0, 0, 0},
    {"model-quantity", ".model", "[inputs]\nu = roll at 0\n[outputs]\ny = m\n[ss]\nA = -1\nB = 1\nC = 1\n", NULL, MODEL,
     2, "skytrain: freqresp: @IN@:2: input 'u': 'roll' is not a track quantity (crosslevel, alignment, vertical-left or "
     "vertical-right, then ' or '' for a derivative, then at X)", 0, 0, 0},
    {"model-negative-position", ".model", "[parameters]\nj = 4\n[inputs]\nu = alignment'' at 1 - j\n[outputs]\ny = m\n"
     "[ss]\nA = -1\nB = 1\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:4: input 'u' at -3 m: a position is >= 0 m (behind the first axle)", 0, 0, 0},
    {"model-inf", ".model", MODEL_HEAD "A = -k/0\nB = 1\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:9: A(1,1) = '-k/0' is -inf, not a finite number (check the values it uses)", 0, 0, 0},
    {"model-nan", ".model", MODEL_HEAD "A = sqrt(-k)\nB = 1\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:9: A(1,1) = 'sqrt(-k)' is nan, not a finite number (check the values it uses)", 0, 0, 0},
    {"model-malformed-expression", ".model", MODEL_HEAD "A = -k +\nB = 1\nC = 1\n", NULL, MODEL, 2,
     "skytrain: freqresp: @IN@:9: A(1,1) = '-k +': malformed expression (muparser: Unexpected end of expression at "
     "position 5)", 0, 0, 0},
    {"model-no-unit", ".model", "[inputs]\nu = crosslevel at 0\n[outputs]\ny =\n[ss]\nA = -1\nB = 1\nC = 1\n", NULL, MODEL,
     2, "skytrain: freqresp: @IN@:4: output 'y' has no unit (NAME = UNIT, e.g. m/s^2, rad, m, N; - for none)", 0, 0, 0},
    {"model-directory", NULL, NULL, NULL, "params --model @OUT@ -o @OUTFILE@", 2,
     "skytrain: params: cannot read model file '@OUT@': Is a directory", 0, 0, 0},

    /* ---- recorded accelerations (comfort) */
    {"accel-empty", ".csv", "", NULL, ACC, 2, "skytrain: comfort: @IN@:1: empty file", 0, 0, 0},
    {"accel-header-only", ".csv", "t_s,ay\n", NULL, ACC, 2,
     "skytrain: comfort: @IN@:1: header only, no data rows; need at least 2 rows", 0, 0, 0},
    {"accel-crlf", ".csv", NULL, gen_accel_crlf, ACC, 0, NULL, NULL, gen_accel_plain, 0},
    {"accel-bom", ".csv", NULL, gen_accel_bom, ACC, 0, NULL, NULL, gen_accel_plain, 0},
    {"accel-5000-columns", ".csv", NULL, gen_accel_wide, ACC, 2,
     "skytrain: comfort: @IN@:1: column ay appears twice (columns 2 and 5)", 0, 0, 0},
    {"accel-4MB-field", ".csv", NULL, gen_accel_mega, ACC, 2,
     "skytrain: comfort: @IN@:101: column 2 (ay): '1111111111111111111111111111111111111111' overflows a double", 0, 0, 0},
    {"accel-4MB-comment", ".csv", NULL, gen_accel_megacomment, ACC, 0, NULL, NULL, gen_accel_plain, 0},
    {"accel-1e400", ".csv", NULL, gen_accel_big, ACC, 2, "skytrain: comfort: @IN@:101: column 2 (ay): '1e400' overflows a double",
     0, 0, 0},
    {"accel-nan", ".csv", NULL, gen_accel_nan, ACC, 2,
     "skytrain: comfort: @IN@:101: column 2 (ay): '-nan' is not finite (NaN or infinite)", 0, 0, 0},
    {"accel-repeated-time", ".csv", NULL, gen_accel_dup, ACC, 2,
     "skytrain: comfort: @IN@:101: time 0.49 s repeats the previous row's 0.49 s", 0, 0, 0},
    {"accel-decreasing-time", ".csv", NULL, gen_accel_dec, ACC, 2,
     "skytrain: comfort: @IN@:101: time 0.1 s is before the previous row's 0.49 s", 0, 0, 0},
    {"accel-uneven-step", ".csv", NULL, gen_accel_uneven, ACC, 2,
     "skytrain: comfort: @IN@:101: irregular time step 0.0051 s: differs from the first step 0.005 s by 0.0001 s, "
     "more than the print rounding allows (2e-06 s)", 0, 0, 0},
    {"accel-no-unit", ".csv", "t_s,lateral\n0,1\n0.005,2\n", NULL, ACC, 2,
     "skytrain: comfort: @IN@:1: column 2 'lateral' is not ax, ay or az (accelerations in m/s^2)", 0, 0, 0},
    {"accel-too-short", ".csv", "t_s,ay\n0,1\n0.005,2\n", NULL, ACC, 2,
     "skytrain: comfort: @IN@:3: only 0.01 s of data (2 samples at 200 Hz); EN 12299 needs at least one complete 5 s "
     "window (1000 samples)", 0, 0, 0},
    {"accel-fs-1e400", ".csv", NULL, gen_accel_plain, "comfort @IN@ --fs 1e400 -o @OUTFILE@", 2,
     "skytrain: comfort: --fs: '1e400' is not a finite number", 0, 0, 0},
    {"accel-missing", NULL, NULL, NULL, "comfort @OUT@/missing.csv -o @OUTFILE@", 2,
     "skytrain: comfort: @OUT@/missing.csv: cannot open: No such file or directory", 0, 0, 0},
    {"accel-not-regular", NULL, NULL, NULL, "comfort /dev/null -o @OUTFILE@", 2,
     "skytrain: comfort: /dev/null: not a regular file (a pipe?): the record is read twice, so save it to a file "
     "first", 0, 0, 0},

    /* ---- values on the command line */
    {"speeds-zero-step", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 10:20:0 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: range '10:20:0' needs STEP > 0 (got 0)", 0, 0, 0},
    {"speeds-negative-step", NULL, NULL, NULL, "map --spectrum ore-low-crosslevel --speeds 10:20:-5 -o @OUTFILE@", 2,
     "skytrain: map: --speeds: range '10:20:-5' needs STEP > 0 (got -5)", 0, 0, 0},
    {"speeds-reversed", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 20:10:1 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: range '20:10:1' ends (10) before it starts (20)", 0, 0, 0},
    {"speeds-no-step", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 10:20 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: range '10:20' needs a STEP (FROM:TO:STEP), or list the values (10,20)", 0, 0, 0},
    {"speeds-1e400", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 1e400:2:1 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: range '1e400:2:1': FROM '1e400' is not a finite number", 0, 0, 0},
    {"speeds-nan", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds -nan:2:1 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: range '-nan:2:1': FROM '-nan' is not a finite number", 0, 0, 0},
    {"speeds-negative", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds -10:10:5 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds must be >= 0 km/h (got -10)", 0, 0, 0},
    {"speeds-too-many", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 0:1e300:1e-300 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: range '0:1e300:1e-300' has too many points (inf)", 0, 0, 0},
    {"speeds-list-decreasing", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 50,10 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds: list '50,10' must increase: item 2 (10) is not above item 1 (50)", 0, 0, 0},
    {"speeds-list-item", NULL, NULL, NULL, "map --spectrum ore-low-crosslevel --speeds 10,x,30 -o @OUTFILE@", 2,
     "skytrain: map: --speeds: item 2 of list '10,x,30' ('x') is not a finite number (give a value, a list "
     "V1,V2,... or a range FROM:TO:STEP)", 0, 0, 0},
    {"speeds-list-negative", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds -5,10 -o @OUTFILE@", 2,
     "skytrain: rms: --speeds must be >= 0 km/h (got -5)", 0, 0, 0},
    {"spectrum-alignment", NULL, NULL, NULL, "rms --spectrum ore-low-alignment -o @OUTFILE@", 2,
     "skytrain: rms: an alignment spectrum does not roll the bogie: use a vertical or cross-level spectrum", 0, 0, 0},
    {"option-one-dash", NULL, NULL, NULL, "params -mass 8000 -o @OUTFILE@", 2,
     "skytrain: params: unknown option '-m' in '-mass': a long option takes two dashes, --mass (see skytrain params "
     "--help)", 0, 0, 0},
    {"flag-with-value", NULL, NULL, NULL, "params --json=1 -o @OUTFILE@", 2,
     "skytrain: params: option '--json' takes no value (got '--json=1'; see skytrain params --help)", 0, 0, 0},
    {"speed-negative", NULL, NULL, NULL, "params --speed -50 -o @OUTFILE@", 2,
     "skytrain: params: --speed -50: the speed must be >= 0 km/h (got -50 km/h)", 0, 0, 0},
    {"speed-negative-mps", NULL, NULL, NULL, "params --speed -5m/s -o @OUTFILE@", 2,
     "skytrain: params: --speed -5m/s: the speed must be >= 0 m/s (got -5 m/s)", 0, 0, 0},
    {"band-inverted", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --band 40:2 -o @OUTFILE@", 2,
     "skytrain: rms: --band needs 0 < LMIN < LMAX (wavelengths in m; got 40:2)", 0, 0, 0},
    {"band-1e400", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --band 1e400:2 -o @OUTFILE@", 2,
     "skytrain: rms: --band: '1e400' is not a finite number", 0, 0, 0},
    {"nmin-above-nmax", NULL, NULL, NULL, "spectrum show ore-low-vertical --nmin 1 --nmax 0.5 -o @OUTFILE@", 2,
     "skytrain: spectrum: need 0 < --nmin < --nmax (got 1, 0.5 cycles/m)", 0, 0, 0},
    {"mass-1e400", NULL, NULL, NULL, "params --mass 1e400 -o @OUTFILE@", 2,
     "skytrain: params: --mass: '1e400' is not a finite number", 0, 0, 0},
    {"mass-nan", NULL, NULL, NULL, "params --mass -nan -o @OUTFILE@", 2, "skytrain: params: --mass: '-nan' is not a finite number",
     0, 0, 0},
    {"mass-negative", NULL, NULL, NULL, "params --mass -5 -o @OUTFILE@", 2,
     "skytrain: params: --mass -5: mass (cabin mass m) must be > 0 kg (got -5)", 0, 0, 0},
    {"speed-unit", NULL, NULL, NULL, "params --speed 50mph -o @OUTFILE@", 2,
     "skytrain: params: --speed: '50mph' is not a speed (km/h, or a number with suffix m/s)", 0, 0, 0},
    {"vary-count-zero", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:0 -o @OUTFILE@", 2,
     "skytrain: map: --vary: 'b=0.1:0.5:0': COUNT '0' must be between 1 and 1099511627776", 0, 0, 0},
    {"vary-1e400", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=1e400:0.5:3 -o @OUTFILE@", 2,
     "skytrain: map: --vary: 'b=1e400:0.5:3': FROM '1e400' is not a finite number", 0, 0, 0},
    {"vary-count-one", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary lc=2:3:1 -o @OUTFILE@", 2,
     "skytrain: map: --vary: 'lc=2:3:1': COUNT 1 gives only FROM = 2, not TO = 3: give COUNT >= 2 (2:3:2 gives both "
     "ends), or the one value alone", 0, 0, 0},
    {"vary-list-decreasing", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.5,0.1 -o @OUTFILE@", 2,
     "skytrain: map: --vary: 'b=0.5,0.1': list '0.5,0.1' must increase: item 2 (0.1) is not above item 1 (0.5)", 0,
     0, 0},
    {"vary-list-unphysical", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=-0.1,0.2 -o @OUTFILE@", 2,
     "skytrain: map: axis 1 (b, a list of 2 values), value 1 (-0.1): b (roll-centre-to-joint distance b) must be >= "
     "0 m (got -0.1)", 0, 0, 0},
    {"vary-speed", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary speed=1:2:3 -o @OUTFILE@", 2,
     "skytrain: map: --vary speed=1:2:3: the speeds are --speeds FROM:TO:STEP, not a --vary axis", 0, 0, 0},
    {"vary-twice", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:3 --vary b=0.2:0.3:2 -o @OUTFILE@", 2,
     "skytrain: map: --vary b=0.2:0.3:2: b is already varied by --vary b=0.1:0.5:3", 0, 0, 0},
    {"map-model-vary-derived", NULL, NULL, NULL,
     "map --model meisinger-cabin --spectrum ore-low-crosslevel --speeds 10 --vary J_B=1:2:2 "
     "-o @OUTFILE@", 2,
     "skytrain: map: --vary: 'J_B=1:2:2': 'J_B' is derived (J_B = inertia + mass*lc^2); vary a free parameter: mass "
     "inertia lc a b wavelength amplitude damping gravity La Lb", 0, 0, 0},
    {"map-model-no-crosslevel", ".model",
     "[inputs]\nu = alignment at 0\n[outputs]\ny = m/s^2\n[ss]\nA = -1\nB = 1\nC = 1\nD = 0\n", NULL,
     "map --model @IN@ --spectrum ore-low-crosslevel --speeds 10 -o @OUTFILE@", 2,
     "skytrain: map: --model @IN@: model @IN@ has no input that reads crosslevel, the excited quantity: add one (e.g. "
     "'u = crosslevel at 0' in [inputs])", 0, 0, 0},
    {"grid-overflows-size_t", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 0:100:1 --vary b=0.1:0.5:1099511627776 --vary a=0.1:0.5:1099511627776 "
     "--vary lc=1:2:1099511627776 --vary mass=1000:2000:1099511627776 -o @OUTFILE@", 2,
     "skytrain: map: the grid has 1.48e+50 points; at most 1e10", 0, 0, 0},
    {"vary-count-2^64", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:10:1 --vary b=0.1:0.5:18446744073709551616 -o @OUTFILE@", 2,
     "skytrain: map: --vary: 'b=0.1:0.5:18446744073709551616': COUNT '18446744073709551616' is not a positive whole number",
     0, 0, 0},
    {"track-samples-overflow", NULL, NULL, NULL,
     "track --spectrum ore-low-vertical --length 1e300 --dx 1e-300 -o @OUTFILE@", 2,
     "skytrain: track: --length/--dx gives inf samples; at most 1e9", 0, 0, 0},
    {"simulate-steps-overflow", NULL, NULL, NULL, "simulate --duration 1e300 --dt 1e-300 -o @OUTFILE@", 2,
     "skytrain: simulate: --duration/--dt gives inf steps; at most 1e9", 0, 0, 0},
    {"points-2^64", NULL, NULL, NULL, "spectrum show ore-low-vertical --points 18446744073709551617 -o @OUTFILE@", 2,
     "skytrain: spectrum: --points: '18446744073709551617' is not a positive whole number", 0, 0, 0},
    {"track-length-1e400", NULL, NULL, NULL, "track --spectrum ore-low-vertical --length 1e400 --dx 0.1 -o @OUTFILE@", 2,
     "skytrain: track: --length: '1e400' is not a finite number", 0, 0, 0},

    /* ---- outputs */
    {"output-dir-missing", NULL, NULL, NULL, TRACK " -o @OUT@/no/such/t.csv", 1,
     "skytrain: track: -o @OUT@/no/such/t.csv: directory '@OUT@/no/such' does not exist", 0, 0, 0},
    {"output-parent-is-a-file", ".txt", "a file\n", NULL, TRACK " -o @IN@/t.csv", 1,
     "skytrain: track: -o @IN@/t.csv: '@IN@' is not a directory", 0, 0, 0},
    {"output-is-directory", NULL, NULL, NULL, TRACK " -o @OUT@", 1, "skytrain: track: -o @OUT@: it is a directory, not a file name",
     0, 0, 0},
    {"output-empty-name", NULL, NULL, NULL, TRACK " -o ''", 2, "skytrain: track: -o needs a file name (got '')", 0, 0, 0},
    {"plot-dir-missing", NULL, NULL, NULL, "spectrum show ore-low-vertical --plot @OUT@/no/p.png -o @OUTFILE@", 1,
     "skytrain: spectrum: --plot @OUT@/no/p.png: directory '@OUT@/no' does not exist", 0, 0, 0},
    {"output-dev-full", NULL, NULL, NULL, TRACK " -o /dev/full", 1,
     "skytrain: track: writing '/dev/full' failed: No space left on device", 0, 0, 0},
    {"stdout-dev-full", NULL, NULL, NULL, TRACK " >/dev/full", 1,
     "skytrain: track: write error on standard output: No space left on device", 0, 0, 0},
    {"help-dev-full", NULL, NULL, NULL, "track --help >/dev/full", 1,
     "skytrain: track: write error on standard output: No space left on device", 0, 0, 0},
    /* a legal name of 255 bytes (the output's is this case's name and ".out"): the
     * temporary name must stay within NAME_MAX too (it was NAME + 8 bytes) */
    {"output-name-of-255-bytes-xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx", NULL, NULL, NULL, "params --json -o @OUTFILE@", 0, NULL, 0, 0, 0},
    /* -o and --plot, -o and paper's figures: compared as files, not as strings */
    {"output-is-the-plot", NULL, NULL, NULL, "resonance --points 3 -o @OUT@/./a.png --plot @OUT@/a.png", 2,
     "skytrain: resonance: -o @OUT@/./a.png and --plot @OUT@/a.png name the same file", 0, 0, 0},
    {"output-is-the-plot-dotdot", NULL, NULL, NULL, "resonance --points 3 -o @OUT@/../out/a.png --plot @OUT@/a.png", 2,
     "skytrain: resonance: -o @OUT@/../out/a.png and --plot @OUT@/a.png name the same file", 0, 0, 0},
    {"output-is-a-paper-figure", NULL, NULL, NULL, "paper --outdir @OUT@ -o @OUT@/./fig4-resonance.png", 2,
     "skytrain: paper: -o @OUT@/./fig4-resonance.png is the figure @OUT@/fig4-resonance.png that --outdir @OUT@ "
     "receives; name another file", 0, 0, 0},
    /* the figure options (--figsize, --dpi, --title; map --slice): refused before anything is computed */
    {"figsize-too-narrow", NULL, NULL, NULL, "resonance --points 3 --figsize 1,2 --plot @OUT@/r.png -o @OUTFILE@", 2,
     "skytrain: resonance: --figsize 1,2: figure width 1 in is outside [2.5, 50] in", 0, 0, 0},
    {"figsize-too-tall", NULL, NULL, NULL, "resonance --points 3 --figsize 6,60 --plot @OUT@/r.png -o @OUTFILE@", 2,
     "skytrain: resonance: --figsize 6,60: figure height 60 in is outside [2, 50] in", 0, 0, 0},
    {"figsize-one-number", NULL, NULL, NULL, "freqresp --figsize 6.4 --plot @OUT@/f.png -o @OUTFILE@", 2,
     "skytrain: freqresp: --figsize 6.4: give WIDTH,HEIGHT in inches, e.g. 6.4,4.8 (one column) or 3.5,2.6", 0, 0, 0},
    {"figsize-zero", NULL, NULL, NULL, "simulate --figsize 0,4 --plot @OUT@/s.png -o @OUTFILE@", 2,
     "skytrain: simulate: --figsize 0,4: figure width and height must both be given and not 0", 0, 0, 0},
    {"figsize-nan", NULL, NULL, NULL, "resonance --figsize nan,3 --plot @OUT@/r.png -o @OUTFILE@", 2,
     "skytrain: resonance: --figsize nan,3: give WIDTH,HEIGHT in inches, e.g. 6.4,4.8 (one column) or 3.5,2.6", 0, 0, 0},
    {"dpi-fraction", NULL, NULL, NULL, "spectrum show ore-low-vertical --dpi 2.5 --plot @OUT@/s.png -o @OUTFILE@", 2,
     "skytrain: spectrum: --dpi 2.5: give the PNG resolution in pixels per inch, a whole number such as 150 or 300",
     0, 0, 0},
    {"dpi-too-low", NULL, NULL, NULL, "resonance --dpi 10 --plot @OUT@/r.png -o @OUTFILE@", 2,
     "skytrain: resonance: --dpi 10: figure resolution 10 dpi: it must be at least 30", 0, 0, 0},
    {"dpi-too-many-pixels", NULL, NULL, NULL, "resonance --figsize 40,40 --dpi 600 --plot @OUT@/r.png -o @OUTFILE@", 2,
     "skytrain: resonance: --dpi 600: a figure of 40 in at 600 dpi is 24000 pixels wide or tall (at most 16384)",
     0, 0, 0},
    {"dpi-without-a-figure", NULL, NULL, NULL, "params --dpi 300 -o @OUTFILE@", 2,
     "skytrain: params: unknown option '--dpi' (see skytrain params --help)", 0, 0, 0},
    {"title-on-paper", NULL, NULL, NULL, "paper --outdir @OUT@ --title x -o @OUTFILE@", 2,
     "skytrain: paper: unknown option '--title' (see skytrain paper --help)", 0, 0, 0},
    {"map-three-axes-no-slice", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:3 --vary damping=0.1:0.3:2 --quiet "
     "--plot @OUT@/m.png -o @OUTFILE@", 2,
     "skytrain: map: --plot: the grid has 3 swept axes and a figure shows two: pick the plane with --slice "
     "NAME=VALUE[,NAME=VALUE] (e.g. --slice speed=10)", 0, 0, 0},
    {"map-slice-off-grid", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:3 --vary damping=0.1:0.3:2 --quiet "
     "--slice b=0.25 --plot @OUT@/m.png -o @OUTFILE@", 2,
     "skytrain: map: --slice b=0.25: 0.25 is not a value of the grid's b axis (nearest: 0.3)", 0, 0, 0},
    {"map-slice-not-swept", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:3 --quiet --slice mass=5000 "
     "--plot @OUT@/m.png -o @OUTFILE@", 2,
     "skytrain: map: --slice mass=5000: mass is not a swept axis of this grid (a --speeds or --vary axis with more "
     "than one value)", 0, 0, 0},
    {"map-slice-form", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:3 --quiet --slice speed "
     "--plot @OUT@/m.png -o @OUTFILE@", 2,
     "skytrain: map: --slice speed: give NAME=VALUE[,NAME=VALUE], NAME an axis of the grid (speed or a --vary "
     "name), e.g. --slice speed=50", 0, 0, 0},
    {"map-slice-without-plot", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --vary b=0.1:0.5:3 --quiet --slice speed=10 -o @OUTFILE@", 2,
     "skytrain: map: --slice picks the plane of --plot FILE: give both", 0, 0, 0},
    {"map-slice-leaves-none", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:20:10 --quiet --slice speed=10 --plot @OUT@/m.png -o @OUTFILE@", 2,
     "skytrain: map: --plot needs one or two swept axes (this grid has 0 left after --slice)", 0, 0, 0},
    /* options given twice, and a model parameter that a sweep replaces */
    {"option-given-twice", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --spectrum iso8608-a --speeds 10:20:10 -o @OUTFILE@", 2,
     "skytrain: rms: --spectrum given twice ('ore-low-crosslevel' and 'iso8608-a'): give it once", 0, 0, 0},
    {"output-given-twice", NULL, NULL, NULL, "params -o @OUTFILE@ --output @OUT@/other.txt", 2,
     "skytrain: params: -o/--output given twice ('@OUTFILE@' and '@OUT@/other.txt'): give it once", 0, 0, 0},
    {"tfestimate-o-given-twice", NULL, NULL, NULL,   /* its --output is the response column, not -o */
     "tfestimate @OUT@/pair.csv --input a --output b -o @OUTFILE@ -o @OUT@/other.csv", 2,
     "skytrain: tfestimate: -o given twice ('@OUTFILE@' and '@OUT@/other.csv'): give it once", 0, 0, 0},
    {"parameter-given-twice", NULL, NULL, NULL, "params --b 0.5 --b=0.6 -o @OUTFILE@", 2,
     "skytrain: params: --b given twice ('0.5' and '0.6'): give it once", 0, 0, 0},
    {"map-vary-and-parameter", NULL, NULL, NULL,
     "map --spectrum ore-low-crosslevel --speeds 10:10:1 --vary b=0.1:0.5:3 --b 0.5 -o @OUTFILE@", 2,
     "skytrain: map: --b 0.5 would be ignored: --vary b=0.1:0.5:3 sets b at every point; drop one of them", 0, 0, 0},
    {"rms-speeds-and-speed", NULL, NULL, NULL, "rms --spectrum ore-low-crosslevel --speeds 10:20:10 --speed 30 -o @OUTFILE@", 2,
     "skytrain: rms: --speed 30 would be ignored: --speeds 10:20:10 sets speed at every point; drop one of them", 0, 0, 0},
    /* issue 11, cost before the first byte: refused at once, not after reading (or allocating) the file's size */
    {"profile-nul-bytes", ".csv", NULL, gen_profile_nul, PSD, 2,
     "skytrain: psd: @IN@:1: line contains a NUL byte (byte 1 of the line): a binary file, not CSV text", 0, 0, 0},
    {"profile-line-over-16MiB", ".csv", NULL, gen_profile_overlong, PSD, 2,
     "skytrain: psd: @IN@:3: line longer than 16777216 bytes (the limit of a CSV line; a file without line ends?)",
     0, 0, 0},
    {"profile-segment-beyond-file", ".csv", "x_m,left_mm\n0,1\n0.1,2\n0.2,3\n", NULL,
     "psd @IN@ --nperseg 4000000 -o @OUTFILE@", 2,
     "skytrain: psd: @IN@: 3 samples, fewer than one segment (--nperseg 4000000)", 0, 0, 0},
    {"profile-100000-columns", ".csv", NULL, gen_profile_100k, "psd @IN@ --column c5 --nperseg 4 -o @OUTFILE@", 0,
     NULL, "x_m,c5_mm\n0,1\n0.1,2\n0.2,3\n0.3,1\n0.4,0\n0.5,2\n", 0, 0},
};
#define NCASES (sizeof cases / sizeof cases[0])

static void write_input(const char *path, const char *content, void (*gen)(FILE *))
{
    FILE *f = fopen(path, "wb");
    if (!f) fail_msg("cannot write %s", path);
    if (gen) gen(f);
    else fputs(content, f);
    if (fclose(f) != 0) fail_msg("cannot write %s", path);
}

/* One case; 0 when it behaves as catalogued, else 1 (the problem printed). */
#define CFAIL(...)                                                         \
    do {                                                                   \
        fprintf(stderr, "[  CASE   ] %s: ", k->name);                      \
        fprintf(stderr, __VA_ARGS__);                                      \
        fputc('\n', stderr);                                               \
        bad = 1;                                                           \
        goto done;                                                         \
    } while (0)

static int run_case(const bcase *k)
{
    char in[512] = "", plain_in[512] = "", outfile[512], plain_out[512];
    snprintf(outfile, sizeof outfile, "%s/%s.out", g_out, k->name);
    snprintf(plain_out, sizeof plain_out, "%s/%s.plain.out", g_out, k->name);
    if (k->ext) {
        snprintf(in, sizeof in, "%s/%s%s", g_in, k->name, k->ext);
        write_input(in, k->input, k->gen);
    }
    int bad = 0;
    char *args = subst(k->args, in, outfile), *err = NULL, *out = NULL, *left = NULL, *want = NULL;
    char *pargs = NULL, *perr = NULL, *a = NULL, *b = NULL;
    int st = tu_run(args, &out, &err);
    left = dir_entries(g_out);
    if (st < 0) CFAIL("skytrain %s was killed by a signal; stderr: %s", args, err);
    if (st != k->status) CFAIL("skytrain %s: exit %d, want %d; stderr: %s", args, st, k->status, err);
    if (k->msg) {
        want = subst(k->msg, in, outfile);
        size_t wl = strlen(want);
        if (strncmp(err, want, wl) != 0 || err[wl] != '\n' || err[wl + 1] != '\0')
            CFAIL("skytrain %s:\n    stderr   '%s'\n    expected '%s\\n'", args, err, want);
        if (*left) CFAIL("left in the output directory: %s", left);
    } else {
        if (*err) CFAIL("accepted, but stderr says: %s", err);
        char want_left[1100];
        snprintf(want_left, sizeof want_left, "%s.out", k->name);
        if (strcmp(left, want_left) != 0) CFAIL("the output directory holds '%s', not '%s'", left, want_left);
        if (k->check) k->check(outfile);
        if (k->plain || k->plain_gen) {
            snprintf(plain_in, sizeof plain_in, "%s/%s.plain%s", g_in, k->name, k->ext);
            write_input(plain_in, k->plain, k->plain_gen);
            pargs = subst(k->args, plain_in, plain_out);
            if (tu_run(pargs, NULL, &perr) != 0) CFAIL("the plain input failed: %s", perr);
            a = tu_read_file(outfile, NULL);
            b = tu_read_file(plain_out, NULL);
            /* comfort names the file in its output: compare what follows */
            const char *pa = a, *pb = b;
            if (a && b && strncmp(a, "{\"file\": ", 9) == 0) { pa = strchr(a, ','); pb = strchr(b, ','); }
            if (!pa || !pb || strcmp(pa, pb) != 0)
                CFAIL("output differs from the plain input's:\n%.300s\n---\n%.300s", a ? a : "", b ? b : "");
        }
    }
done:
    free(out); free(err); free(left); free(want); free(args);
    free(pargs); free(perr); free(a); free(b);
    empty_dir(g_out);
    if (*in) unlink(in);
    if (*plain_in) unlink(plain_in);
    return bad;
}

static void catalogue(void **state)
{
    (void)state;
    int failed = 0;
    for (size_t i = 0; i < NCASES; i++) failed += run_case(&cases[i]);
    if (failed) fail_msg("%d of %zu catalogue cases differ (above)", failed, NCASES);
    printf("bad-input catalogue: %zu cases as catalogued\n", NCASES);
}

/* What a generated input holds, for the table. */
static const char *gen_about(void (*gen)(FILE *))
{
    static const struct { void (*gen)(FILE *); const char *about; } a[] = {
        {gen_profile_wide, "x_m and 5000 signal columns c1_mm..c5000_mm, 8 rows"},
        {gen_profile_megaline, "row 3 holds a field of 4 MB of digits"},
        {gen_profile_megacomment, "a comment line of 4 MB between rows"},
        {gen_profile_meganumber, "0.000...0002 with 4 MB of zeros (underflows to 0)"},
        {gen_psd_wide, "n_cpm and 5000 PSD columns"},
        {gen_psd_megaline, "row 3 holds a field of 4 MB of digits"},
        {gen_psd_megacomment, "a comment line of 4 MB between rows"},
        {gen_spec_meganote, "a note of 4 MB"},
        {gen_spec_megacomment, "a comment line of 4 MB"},
        {gen_ini_megacomment, "a comment line of 4 MB (line 3)"},
        {gen_ini_megavalue, "mass = 4 MB of digits (line 2)"},
        {gen_accel_plain, "6 s of ay at 200 Hz"},
        {gen_accel_crlf, "6 s of ay at 200 Hz, CRLF line ends"},
        {gen_accel_bom, "6 s of ay at 200 Hz after a UTF-8 BOM"},
        {gen_accel_big, "6 s at 200 Hz, ay = 1e400 on line 101"},
        {gen_accel_nan, "6 s at 200 Hz, ay = -nan on line 101"},
        {gen_accel_dup, "6 s at 200 Hz, line 101 repeats the time of line 100"},
        {gen_accel_dec, "6 s at 200 Hz, line 101 goes back to t = 0.1 s"},
        {gen_accel_uneven, "6 s at 200 Hz, line 101 is 0.1 ms late"},
        {gen_accel_wide, "header t_s,ay,ax,az,ay,ay,... (5002 columns)"},
        {gen_accel_mega, "6 s at 200 Hz, line 101 holds a field of 4 MB of digits"},
        {gen_accel_megacomment, "6 s at 200 Hz with a comment line of 4 MB"},
        {gen_profile_nul, "1 MiB of NUL bytes"},
        {gen_profile_overlong, "row 3 holds 16 MiB + 1 digits and no line end"},
        {gen_profile_100k, "x_m and 100000 signal columns c0_mm..c99999_mm, 6 rows"},
    };
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
        if (a[i].gen == gen) return a[i].about;
    return "generated";
}

static void md_code(const char *s, size_t max)
{
    putchar('`');
    size_t n = 0;
    for (const char *p = s; *p && n < max; p++, n++) {
        if (*p == '|') fputs("\\|", stdout);
        else if (*p == '\n') fputs("\\n", stdout);
        else if (*p == '\r') fputs("\\r", stdout);
        else if (*p == '`') fputs("'", stdout);
        else if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF) {
            fputs("<BOM>", stdout);
            p += 2;
        } else putchar(*p);
    }
    if (*s && n >= max && strlen(s) > max) fputs("...", stdout);
    putchar('`');
}

/* The catalogue as the markdown table of docs/error-catalogue.md: run
 * build/tests/test_badinput --markdown (any build tree). */
static void print_markdown(void)
{
    snprintf(g_out, sizeof g_out, "out");
    printf("| case | input | command | exit | message |\n|---|---|---|---|---|\n");
    for (size_t i = 0; i < NCASES; i++) {
        const bcase *k = &cases[i];
        char in[300] = "", outfile[300];
        if (k->ext) snprintf(in, sizeof in, "in/%s%s", k->name, k->ext);
        snprintf(outfile, sizeof outfile, "out/%s.out", k->name);
        char *args = subst(k->args, in, outfile);
        char *msg = k->msg ? subst(k->msg, in, outfile) : NULL;
        printf("| %s | ", k->name);
        if (!k->ext) fputs("-", stdout);
        else if (k->gen) fputs(gen_about(k->gen), stdout);
        else if (!*k->input) fputs("(empty file)", stdout);
        else md_code(k->input, 70);
        fputs(" | ", stdout);
        char cmd[2048];
        snprintf(cmd, sizeof cmd, "skytrain %s", args);
        md_code(cmd, 400);
        printf(" | %d | ", k->status);
        if (msg) md_code(msg, 400);
        else if (k->check == check_wide_psd) fputs("accepted: 5000 PSD columns, all equal", stdout);
        else fputs("accepted: the same output as the plain input", stdout);
        printf(" |\n");
        free(args);
        free(msg);
    }
}

/* ----------------------------------------------------- pipes that close */

/* Run argv with stdout into a pipe (or, with fifo, writing FIFO itself);
 * read `keep` bytes, close the reading end, wait.  Returns the wait status;
 * stderr into *err. */
static int run_pipe_closing(char *const argv[], const char *fifo, size_t keep, char **err)
{
    char errfile[512];
    snprintf(errfile, sizeof errfile, "%s/pipe-stderr.txt", g_dir);
    int p[2] = {-1, -1};
    if (!fifo && pipe(p) != 0) fail_msg("pipe: %s", strerror(errno));
    int rfd = -1;
    if (fifo) {
        if (mkfifo(fifo, 0600) != 0) fail_msg("mkfifo: %s", strerror(errno));
        rfd = open(fifo, O_RDONLY | O_NONBLOCK);   /* so that the writer's open does not block */
        if (rfd < 0) fail_msg("open fifo: %s", strerror(errno));
    }
    pid_t pid = fork();
    if (pid < 0) fail_msg("fork: %s", strerror(errno));
    if (pid == 0) {
        int efd = open(errfile, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        dup2(efd, 2);
        if (!fifo) { dup2(p[1], 1); close(p[0]); close(p[1]); }
        else close(rfd);
        signal(SIGPIPE, SIG_DFL);   /* as a shell starts it */
        execv(argv[0], argv);
        _exit(127);
    }
    if (!fifo) { close(p[1]); rfd = p[0]; }
    size_t got = 0;
    char buf[4096];
    time_t deadline = time(NULL) + 30;
    while (got < keep && time(NULL) < deadline) {
        struct pollfd pf = {rfd, POLLIN, 0};
        if (poll(&pf, 1, 100) <= 0) continue;
        ssize_t n = read(rfd, buf, keep - got < sizeof buf ? keep - got : sizeof buf);
        if (n > 0) got += (size_t)n;
        else if (n == 0 && !fifo) break;   /* the writer is gone */
    }
    close(rfd);
    int st = 0;
    waitpid(pid, &st, 0);
    if (fifo) unlink(fifo);
    *err = tu_read_file(errfile, NULL);
    if (!*err) *err = strdup("");
    unlink(errfile);
    if (got < keep) fail_msg("read only %zu of %zu bytes from the pipe; stderr: %s", got, keep, *err);
    return st;
}

/* A reader downstream that goes away is a normal end (issue 12: `spectrum
 * show X | head -1` said "write error on standard output: Broken pipe"): no
 * message, the program ended by SIGPIPE as cat or seq would be, at once, and
 * nothing left behind. */
static void expect_quiet_sigpipe(const char *what, int st, const char *err)
{
    if (!WIFSIGNALED(st) || WTERMSIG(st) != SIGPIPE)
        fail_msg("%s: expected the end by SIGPIPE, got %s %d; stderr '%s'", what,
                 WIFSIGNALED(st) ? "signal" : "exit status", WIFSIGNALED(st) ? WTERMSIG(st) : WEXITSTATUS(st), err);
    if (*err) fail_msg("%s: expected no message, stderr '%s'", what, err);
}

static void pipe_closes(void **state)
{
    (void)state;
    char *bin = strdup(tu_bin()), *err;
    /* the issue's case: the first line of a long table */
    char *show[] = {bin, "spectrum", "show", "ore-low-crosslevel", "--points", "100000", NULL};
    int st = run_pipe_closing(show, NULL, 10, &err);
    expect_quiet_sigpipe("spectrum show | head -1", st, err);
    free(err);
    /* stdout into `head -c 100` */
    char *track[] = {bin, "track", "--spectrum", "ore-low-vertical", "--length", "100000", "--dx", "0.1", NULL};
    st = run_pipe_closing(track, NULL, 100, &err);
    expect_quiet_sigpipe("track | head", st, err);
    free(err);
    /* a long simulation stops at once instead of computing into the dead pipe */
    char *sim[] = {bin, "simulate", "--duration", "1000", "--dt", "0.001", NULL};
    time_t t0 = time(NULL);
    st = run_pipe_closing(sim, NULL, 100, &err);
    expect_quiet_sigpipe("simulate | head", st, err);
    assert_true(time(NULL) - t0 < 20);
    free(err);
    /* -o FIFO, written in place: the same, and nothing else left */
    char fifo[512];
    snprintf(fifo, sizeof fifo, "%s/fifo", g_out);
    char *tf[] = {bin, "track", "--spectrum", "ore-low-vertical", "--length", "100000", "--dx", "0.1", "-o", fifo, NULL};
    st = run_pipe_closing(tf, fifo, 100, &err);
    expect_quiet_sigpipe("track -o FIFO", st, err);
    free(err);
    char *left = dir_entries(g_out);
    assert_string_equal(left, "");
    free(left);
    free(bin);
}

/* ------------------------------------- out of memory: a runtime failure */

static void memory_refused(void **state)
{
    (void)state;
    /* 1e9 samples need ~44 GB: refused up front (status 1) instead of being
     * killed by the kernel later; the address-space limit makes the message
     * the same on every machine */
    char line[1024], *err;
    /* a sanitizer build reserves terabytes of address space: it cannot run so */
    if (run_sh("ulimit -v 500000 && @BIN@ --version", &err) != 0) {
        fprintf(stderr, "the program does not start under ulimit -v 500000 (a sanitizer build?): skipped\n");
        free(err);
        skip();
    }
    free(err);
    snprintf(line, sizeof line, "ulimit -v 500000 && @BIN@ track --spectrum ore-low-vertical --length 1e8 --dx 0.1 -o %s/t.csv",
             g_out);
    int st = run_sh(line, &err);
    assert_int_equal(st, 1);
    expect_line("track 1e9 samples", err,
                "skytrain: track: out of memory: a track of 1000000000 samples needs about 44 GB, more than the 0.512 GB "
                "available");
    free(err);
    char *left = dir_entries(g_out);
    assert_string_equal(left, "");
    free(left);
}

/* ----------------------------------------------------- mounted file systems */

static char g_mnt[400];
static int g_mounted;

static int mnt_teardown(void **state)
{
    (void)state;
    if (g_mounted) {
        if (umount2(g_mnt, MNT_DETACH) != 0) fprintf(stderr, "umount %s: %s\n", g_mnt, strerror(errno));
        g_mounted = 0;
    }
    rmdir(g_mnt);
    empty_dir(g_out);
    return 0;
}

/* A tmpfs at g_mnt with the given options; skips the test when mounting is
 * not permitted (not root, a container without CAP_SYS_ADMIN). */
static void mount_tmpfs(const char *name, unsigned long flags, const char *opts)
{
    snprintf(g_mnt, sizeof g_mnt, "%s/%s", g_dir, name);
    if (mkdir(g_mnt, 0755) != 0 && errno != EEXIST) fail_msg("mkdir %s: %s", g_mnt, strerror(errno));
    if (mount("tmpfs", g_mnt, "tmpfs", flags, opts) != 0) {
        fprintf(stderr, "mount -t tmpfs -o %s%s %s: %s: skipped (mounting is not permitted here)\n",
                flags & MS_RDONLY ? "ro," : "", opts, g_mnt, strerror(errno));
        skip();
    }
    g_mounted = 1;
}

static void read_only_directory(void **state)
{
    (void)state;
    mount_tmpfs("ro", MS_RDONLY, "size=64k");
    char args[1024], want[1024], *err = NULL;
    snprintf(args, sizeof args, TRACK " -o %s/t.csv", g_mnt);
    int st = tu_run(args, NULL, &err);
    assert_int_equal(st, 1);
    snprintf(want, sizeof want, "skytrain: track: -o %s/t.csv: directory '%s' is not writable", g_mnt, g_mnt);
    expect_line("read-only -o", err, want);
    free(err);
    snprintf(args, sizeof args, "spectrum show ore-low-vertical --plot %s/p.png -o %s/s.csv", g_mnt, g_out);
    st = tu_run(args, NULL, &err);
    assert_int_equal(st, 1);
    snprintf(want, sizeof want, "skytrain: spectrum: --plot %s/p.png: directory '%s' is not writable", g_mnt, g_mnt);
    expect_line("read-only --plot", err, want);
    free(err);
    char *left = dir_entries(g_mnt), *left2 = dir_entries(g_out);
    assert_string_equal(left, "");
    assert_string_equal(left2, "");   /* checked before anything is computed or written */
    free(left);
    free(left2);
}

static void disk_fills(void **state)
{
    (void)state;
    mount_tmpfs("small", 0, "size=64k");
    char args[1024], want[1024], path[600], *err = NULL;
    /* a new file: nothing left */
    snprintf(args, sizeof args, "track --spectrum ore-low-vertical --length 1000 --dx 0.1 -o %s/t.csv", g_mnt);
    int st = tu_run(args, NULL, &err);
    assert_int_equal(st, 1);
    snprintf(want, sizeof want, "skytrain: track: writing '%s/t.csv' failed: No space left on device", g_mnt);
    expect_line("tmpfs full", err, want);
    free(err);
    char *left = dir_entries(g_mnt);
    assert_string_equal(left, "");
    free(left);
    /* an existing file is kept as it was */
    snprintf(path, sizeof path, "%s/t.csv", g_mnt);
    write_input(path, "old contents\n", NULL);
    st = tu_run(args, NULL, &err);
    assert_int_equal(st, 1);
    expect_line("tmpfs full, old file", err, want);
    free(err);
    left = dir_entries(g_mnt);
    assert_string_equal(left, "t.csv");
    free(left);
    char *old = tu_read_file(path, NULL);
    assert_string_equal(old, "old contents\n");
    free(old);
    unlink(path);
    /* a figure (PLplot writes the temporary file by name) */
    snprintf(path, sizeof path, "%s/filler", g_mnt);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    put_n(f, 'x', 48 << 10);
    assert_int_equal(fclose(f), 0);
    snprintf(args, sizeof args, "spectrum show ore-low-vertical --points 50 --plot %s/p.png -o %s/s.csv", g_mnt, g_out);
    st = tu_run(args, NULL, &err);
    assert_int_equal(st, 1);
    snprintf(want, sizeof want,
             "skytrain: spectrum: writing '%s/p.png' failed: the pngcairo output is incomplete (disk full or file size "
             "limit?)", g_mnt);
    expect_line("tmpfs full, figure", err, want);
    free(err);
    left = dir_entries(g_mnt);
    assert_string_equal(left, "filler");
    free(left);
    unlink(path);
    /* the table is moved into place only after the figure: none beside no figure */
    left = dir_entries(g_out);
    assert_string_equal(left, "");
    free(left);
}

/* ------------------------------------------------------ signals, file size */

/* Start skytrain with argv (stderr into g_dir/stderr.txt), in dir; with
 * fsize > 0 under `ulimit -f` of fsize bytes.  Returns the pid. */
static pid_t start(char *const argv[], off_t fsize)
{
    char errfile[512];
    snprintf(errfile, sizeof errfile, "%s/stderr.txt", g_dir);
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(errfile, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) dup2(fd, 2);
        int nul = open("/dev/null", O_WRONLY);
        if (nul >= 0) dup2(nul, 1);
        /* as a shell starts it: nothing ignored, nothing blocked */
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, NULL);
        for (int sig = 1; sig < NSIG; sig++) signal(sig, SIG_DFL);
        if (fsize > 0) {
            struct rlimit rl = {(rlim_t)fsize, (rlim_t)fsize};
            setrlimit(RLIMIT_FSIZE, &rl);
        }
        execv(tu_bin(), argv);
        _exit(127);
    }
    return pid;
}

/* 1 when dir holds an entry whose name starts with prefix. */
static int has_entry(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    struct dirent *e;
    int hit = 0;
    while (!hit && (e = readdir(d))) hit = strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return hit;
}

/* A signal that ends the program while it writes the table or its figure
 * leaves the old table and figure as they were and no temporary file: every
 * fatal catchable signal, not only SIGINT/SIGTERM/SIGHUP (issue 11: SIGQUIT,
 * SIGUSR1, SIGALRM, SIGXCPU left the temporary file; the figure's temporary
 * file was not removed even on SIGINT, and the new table stood beside the old
 * figure).  The signal is sent as soon as the temporary file it aims at
 * appears (polled every 0.2 ms); the program dies by that very signal. */
static void signals_leave_nothing(void **state)
{
    (void)state;
    /* the last two: the issue's `map … -o m.csv --plot m.png` */
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGXCPU, SIGVTALRM,
                               SIGPROF, SIGINT, SIGINT};
    enum { NSIG_RES = 10 };
    char csv[600], png[600];
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        int map = i >= NSIG_RES;
        snprintf(csv, sizeof csv, "%s/%s.csv", g_out, map ? "m" : "r");
        snprintf(png, sizeof png, "%s/%s.png", g_out, map ? "m" : "r");
        write_input(csv, "old table\n", NULL);
        write_input(png, "old figure\n", NULL);
        /* resonance, 200 000 points: about 0.1 s for the table and as much for the
         * figure here; map, 181 x 400 points: 0.3 s */
        char *rargv[] = {"skytrain", "resonance", "--ratios", "0,1", "--points", "200000", "-o", csv, "--plot", png, NULL};
        char *margv[] = {"skytrain", "map", "--spectrum", "ore-low-crosslevel", "--speeds", "10:100:0.5", "--vary",
                         "b=0.05:0.6:400", "-o", csv, "--plot", png, NULL};
        char *const *argv = map ? margv : rargv;
        const char *aim = map ? (i % 2 ? ".m.csv." : ".m.png.") : i % 2 ? ".r.csv." : ".r.png.";
        pid_t pid = start(argv, 0);
        assert_true(pid > 0);
        int st = 0, seen = 0;
        for (int k = 0; k < 100000 && !seen; k++) {   /* at most 20 s */
            if (has_entry(g_out, aim)) seen = 1;
            else if (waitpid(pid, &st, WNOHANG) == pid) break;
            else usleep(200);
        }
        if (!seen) fail_msg("signal %d: the run ended before %s... appeared (status %d)", sigs[i], aim, st);
        assert_int_equal(kill(pid, sigs[i]), 0);
        assert_int_equal(waitpid(pid, &st, 0), pid);
        if (!WIFSIGNALED(st) || WTERMSIG(st) != sigs[i])
            fail_msg("signal %d during %s: wait status %#x, not killed by it", sigs[i], aim, (unsigned)st);
        char *left = dir_entries(g_out), want1[16], want2[16];
        snprintf(want1, sizeof want1, "%s.csv %s.png", map ? "m" : "r", map ? "m" : "r");
        snprintf(want2, sizeof want2, "%s.png %s.csv", map ? "m" : "r", map ? "m" : "r");
        if (strcmp(left, want1) != 0 && strcmp(left, want2) != 0)
            fail_msg("signal %d during %s: the output directory holds '%s'", sigs[i], aim, left);
        free(left);
        char *a = tu_read_file(csv, NULL), *b = tu_read_file(png, NULL);
        assert_string_equal(a, "old table\n");
        assert_string_equal(b, "old figure\n");
        free(a);
        free(b);
        empty_dir(g_out);
    }
    empty_dir(g_out);
}

/* `ulimit -f`: SIGXFSZ is ignored, the write fails with EFBIG and is reported
 * like a full disk (exit 1, one line), the temporary file removed (issue 11:
 * killed by SIGXFSZ without a word, a 100 KB temporary file left). */
static void file_size_limit(void **state)
{
    (void)state;
    char out[600], want[700];
    snprintf(out, sizeof out, "%s/s.csv", g_out);
    char *argv[] = {"skytrain", "simulate", "--duration", "100", "-o", out, NULL};
    pid_t pid = start(argv, 100 << 10);
    assert_true(pid > 0);
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    if (WIFSIGNALED(st)) fail_msg("killed by signal %d", WTERMSIG(st));
    assert_int_equal(WEXITSTATUS(st), 1);
    char errfile[512];
    snprintf(errfile, sizeof errfile, "%s/stderr.txt", g_dir);
    char *err = tu_read_file(errfile, NULL);
    unlink(errfile);
    snprintf(want, sizeof want, "skytrain: simulate: writing '%s' failed: File too large", out);
    expect_line("ulimit -f 100", err, want);
    free(err);
    char *left = dir_entries(g_out);
    assert_string_equal(left, "");
    free(left);
}

/* ---------------------------------------------------------------- driver */

static int group_setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/skytrain-badinput-XXXXXX");
    if (!mkdtemp(g_dir)) return -1;
    snprintf(g_in, sizeof g_in, "%s/in", g_dir);
    snprintf(g_out, sizeof g_out, "%s/out", g_dir);
    if (mkdir(g_in, 0755) || mkdir(g_out, 0755)) return -1;
    char spectra[1024];
    snprintf(spectra, sizeof spectra, "%s/spectra", tu_top());
    setenv("SKYTRAIN_SPECTRA", spectra, 1);
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    if (g_mounted) umount2(g_mnt, MNT_DETACH);
    empty_dir(g_in);
    empty_dir(g_out);
    rmdir(g_in);
    rmdir(g_out);
    rmdir(g_mnt);
    rmdir(g_dir);
    return 0;
}

/* docs/error-catalogue.md carries the table as this program prints it, so
 * the catalogue in the docs cannot drift from what is tested. */
static void doc_matches(void **state)
{
    (void)state;
    char self[1024], cmd[1100];
    ssize_t sl = readlink("/proc/self/exe", self, sizeof self - 1);
    assert_true(sl > 0);
    self[sl] = '\0';
    snprintf(cmd, sizeof cmd, "'%s' --markdown", self);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t cap = 1 << 20, len = 0, got;
    char *table = malloc(cap);
    while ((got = fread(table + len, 1, cap - len - 1, p)) > 0) {
        len += got;
        if (cap - len < 2) table = realloc(table, cap *= 2);
    }
    table[len] = '\0';
    assert_int_equal(pclose(p), 0);
    char path[1024];
    snprintf(path, sizeof path, "%s/docs/error-catalogue.md", tu_top());
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char *doc = malloc(cap);
    size_t dl = fread(doc, 1, cap - 1, f);
    doc[dl] = '\0';
    fclose(f);
    if (!strstr(doc, table))
        fail_msg("docs/error-catalogue.md does not hold the catalogue as `test_badinput --markdown` prints it; "
                 "paste that output into its table");
    free(table);
    free(doc);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--markdown") == 0) {
        print_markdown();
        return 0;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(catalogue),
        cmocka_unit_test(doc_matches),
        cmocka_unit_test(pipe_closes),
        cmocka_unit_test(memory_refused),
        cmocka_unit_test_teardown(read_only_directory, mnt_teardown),
        cmocka_unit_test_teardown(disk_fills, mnt_teardown),
        cmocka_unit_test(signals_leave_nothing),
        cmocka_unit_test(file_size_limit),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}

/* Tests for sky_plot_write and sky_plot_map_write (src/plot.c): formats, atomic output, error
 * codes, awkward data, silence.  Outputs go to a fresh mkdtemp directory. */
#include "testutil.h"
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <plplot.h>

static char g_dir[64];

/* Most tests read the figures at a page of 1000 x 700 (px at 72 dpi, pt):
 * their bands and distances are in those units.  Tests of the page itself
 * set their own and restore this one. */
/* The library's design unit is CHR_PT / (CHR_PX * 4/3) pt (src/plot.c:
 * 9 pt characters, 5.6 mm = 15.87 units, cairo's font 4/3 of PLplot's
 * character height): a page of 1000 x 700 units is 5.906 x 4.134 in; the
 * PNG at 169.3 dpi is 1000 x 700 px, and SVG/PDF coordinates are U units
 * per design unit. */
#define DU_PER_PT (5.6 * 72.0 / 25.4 * 4.0 / 3.0 / 9.0)
#define U(px) ((px) / DU_PER_PT)
static const sky_plot_page legacy_page = {1000.0 / 72 / DU_PER_PT, 700.0 / 72 / DU_PER_PT, 72 * DU_PER_PT};

static int setup_dir(void **state)
{
    (void)state;
    if (sky_plot_set_page(&legacy_page, NULL)) return -1;
    strcpy(g_dir, "/tmp/skytrain-plot-test.XXXXXX");
    if (!mkdtemp(g_dir)) return -1;
    umask(022);
    return 0;
}

/* SKY_PLOT_TEST_KEEP=1 keeps the output directory for inspection. */
static int teardown_dir(void **state)
{
    (void)state;
    if (getenv("SKY_PLOT_TEST_KEEP")) {
        fprintf(stderr, "test figures kept in %s\n", g_dir);
        return 0;
    }
    DIR *d = opendir(g_dir);
    if (d) {
        struct dirent *e;
        char p[512];
        while ((e = readdir(d)))
            if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
                snprintf(p, sizeof p, "%s/%s", g_dir, e->d_name);
                unlink(p);
            }
        closedir(d);
    }
    rmdir(g_dir);
    return 0;
}

static const char *out_path(const char *name)
{
    static char buf[4][256];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", g_dir, name);
    return buf[k];
}

/* Entries in the output directory: total, and hidden ones (temporaries
 * are ".name.XXXXXX"). */
static void count_entries(int *total, int *hidden)
{
    *total = *hidden = 0;
    DIR *d = opendir(g_dir);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        (*total)++;
        if (e->d_name[0] == '.') {
            (*hidden)++;
            print_error("left-over temporary: %s\n", e->d_name);
        }
    }
    closedir(d);
}

static void assert_no_temporaries(void)
{
    int total, hidden;
    count_entries(&total, &hidden);
    assert_int_equal(hidden, 0);
}

static int file_exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0;
}

/* Whole file into memory (caller frees); *len its size. */
static unsigned char *slurp(const char *p, size_t *len)
{
    FILE *f = fopen(p, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)n + 1);
    size_t got = fread(b, 1, (size_t)n, f);
    fclose(f);
    b[got] = '\0';
    *len = got;
    return b;
}

static void assert_png(const char *p)
{
    size_t n = 0;
    unsigned char *b = slurp(p, &n);
    assert_non_null(b);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    assert_true(n > 2000);
    assert_memory_equal(b, sig, 8);
    /* IHDR: width 1000 */
    assert_memory_equal(b + 12, "IHDR", 4);
    unsigned w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    assert_int_equal(w, 1000);
    free(b);
}

static unsigned png_height(const char *p)
{
    size_t n = 0;
    unsigned char *b = slurp(p, &n);
    assert_non_null(b);
    assert_true(n > 24);
    unsigned h = (unsigned)b[20] << 24 | (unsigned)b[21] << 16 | (unsigned)b[22] << 8 | b[23];
    free(b);
    return h;
}


/* ------------------------------------------------- reading cairo's SVG */

/* cairo writes every stroked PLplot line as <path style="...stroke:rgb(..)
 * ..." d="M x y L x y ..."/>.  Series 0 is drawn in Okabe-Ito blue. */
#define SERIES0_STROKE "stroke:rgb(0%,44.705882%,69.803922%)"
#define FRAME_STROKE "stroke:rgb(0%,0%,0%)"

typedef struct svg_paths { int n; double x0, x1, y0, y1; } svg_paths;

/* Count the stroked paths whose style contains `stroke` and take the
 * bounding box of their points. */
static svg_paths svg_scan(const char *svg, const char *stroke)
{
    svg_paths r = {0, INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (const char *p = strstr(svg, "<path "); p; p = strstr(p + 1, "<path ")) {
        const char *end = strchr(p, '>');
        const char *d = strstr(p, " d=\"");
        if (!end || !d || d > end) continue;
        const char *st = strstr(p, stroke);
        if (!st || st > d) continue;
        r.n++;
        const char *q = d + 4;
        int k = 0;
        while (q < end && *q != '"') {
            if ((*q >= '0' && *q <= '9') || *q == '-' || *q == '.') {
                char *e;
                double v = strtod(q, &e);
                if (k++ % 2 == 0) { if (v < r.x0) r.x0 = v; if (v > r.x1) r.x1 = v; }
                else              { if (v < r.y0) r.y0 = v; if (v > r.y1) r.y1 = v; }
                q = e;
            } else {
                q++;
            }
        }
    }
    return r;
}

/* cairo writes each string PLplot draws as <g style="fill:..."> holding one
 * <use xlink:href="#glyphA-B" x=".." y=".."/> per glyph; equal glyph ids
 * are equal characters.  A horizontal run has all its glyphs on one
 * baseline (rotated text shares x instead); a raised group right after a
 * run is its superscript (10^-5) and is appended to it after a '^'.  xl is
 * the last glyph's origin, x1 that plus a digit's advance (13 px at the
 * tick label size, an upper bound for the characters of tick labels). */
typedef struct svg_run { char glyphs[400]; int n; double x0, xl, x1, y; } svg_run;

static int svg_runs(const char *svg, svg_run *out, int max)
{
    int nr = 0;
    for (const char *g = strstr(svg, "<g style=\"fill:"); g && nr < max;
         g = strstr(g + 1, "<g style=\"fill:")) {
        const char *end = strstr(g, "</g>");
        if (!end) break;
        svg_run r = {"", 0, 0, 0, 0, 0};
        int flat = 1;
        for (const char *u = strstr(g, "<use xlink:href=\"#"); u && u < end;
             u = strstr(u + 1, "<use xlink:href=\"#")) {
            const char *id = u + strlen("<use xlink:href=\"#"), *q = strchr(id, '"');
            const char *xs = strstr(u, " x=\""), *ys = strstr(u, " y=\"");
            if (!q || !xs || !ys) break;
            double x = strtod(xs + 4, NULL), y = strtod(ys + 4, NULL);
            if (r.n == 0) { r.x0 = x; r.y = y; }
            else if (fabs(y - r.y) > 0.5) flat = 0;
            r.xl = x;
            r.x1 = x + U(13);
            size_t len = strlen(r.glyphs);
            snprintf(r.glyphs + len, sizeof r.glyphs - len, "%.*s,", (int)(q - id), id);
            r.n++;
        }
        if (r.n == 0 || !flat) continue;
        svg_run *prev = nr > 0 ? &out[nr - 1] : NULL;
        if (prev && r.y < prev->y - U(3) && r.y > prev->y - U(20) && r.x0 > prev->xl &&
            r.x0 < prev->xl + U(20)) {
            size_t len = strlen(prev->glyphs);
            snprintf(prev->glyphs + len, sizeof prev->glyphs - len, "^%s", r.glyphs);
            prev->n += r.n;
            prev->xl = r.xl;
            prev->x1 = r.x1;
        } else {
            out[nr++] = r;
        }
    }
    return nr;
}

/* Tick label runs: left of the frame (y axis; sorted top to bottom), or in
 * the band just below it (x axis; sorted left to right).  cairo draws the
 * paths flipped (transform="matrix(1,0,0,-1,0,height)") but not the glyphs,
 * so the frame is turned into page coordinates first. */
static int tick_runs(const char *svg, int yaxis, svg_run *out, int max)
{
    svg_paths f = svg_scan(svg, FRAME_STROKE);
    const char *vb = strstr(svg, "viewBox=\"0 0 ");
    assert_non_null(vb);
    char *e;
    strtod(vb + strlen("viewBox=\"0 0 "), &e);
    double height = strtod(e, NULL), top = height - f.y1, bottom = height - f.y0;
    assert_non_null(strstr(svg, "transform=\"matrix(1,0,0,-1,0,"));
    f.y0 = top;
    f.y1 = bottom;
    static svg_run all[2000];
    int na = svg_runs(svg, all, 2000), n = 0;
    for (int i = 0; i < na && n < max; i++) {
        const svg_run *r = &all[i];
        int hit = yaxis ? r->xl < f.x0 - U(5) && r->y > f.y0 - U(20) && r->y < f.y1 + U(20)
                        : r->y > f.y1 + U(15) && r->y < f.y1 + U(40);
        if (hit) out[n++] = *r;
    }
    for (int i = 1; i < n; i++)          /* insertion sort */
        for (int j = i; j > 0; j--) {
            double a = yaxis ? out[j - 1].y : out[j - 1].x0, b = yaxis ? out[j].y : out[j].x0;
            if (a <= b) break;
            svg_run t = out[j]; out[j] = out[j - 1]; out[j - 1] = t;
        }
    return n;
}

static void assert_all_different(const svg_run *r, int n)
{
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (strcmp(r[i].glyphs, r[j].glyphs) == 0)
                fail_msg("tick labels %d and %d read the same (%s)", i, j, r[i].glyphs);
}

/* No glyph starts left of the page or ends beyond its right edge. */
static void assert_text_on_page(const char *svg, double width)
{
    static svg_run all[2000];
    int na = svg_runs(svg, all, 2000);
    for (int i = 0; i < na; i++)
        if (all[i].x0 < 0 || all[i].x1 > width)
            fail_msg("text %s at x %g..%g is cut off the page", all[i].glyphs, all[i].x0, all[i].x1);
}

static char *write_svg(const char *name, const sky_plot_panel *p, size_t np)
{
    const char *path = out_path(name);
    sky_error e;
    int rc = sky_plot_write(path, p, np, &e);
    if (rc) fail_msg("sky_plot_write(%s) = %d: %s", name, rc, e.msg);
    size_t n = 0;
    return (char *)slurp(path, &n);
}

/* ------------------------------------------------------------ fixtures */

enum { N = 200 };
static double fx[N], fy1[N], fy2[N], fy3[N];

static void fill_data(void)
{
    for (int i = 0; i < N; i++) {
        fx[i] = pow(10.0, -1.0 + 3.0 * i / (N - 1));
        fy1[i] = 1.0 / (1.0 + fx[i] * fx[i]);
        fy2[i] = 2.0 / (1.0 + fx[i]);
        fy3[i] = -90.0 * atan(fx[i]) / atan(1.0) / 2.0;
    }
}

static sky_plot_panel simple_panel(const sky_plot_series *s, size_t ns)
{
    sky_plot_panel p = {"time t [s]", "displacement y [m]", "a title", 0, 0,
                        NAN, NAN, NAN, NAN, s, ns, 0, 0};
    return p;
}

/* --------------------------------------------------------------- tests */

static void test_png_written(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[2] = {{fx, fy1, N, "first"}, {fx, fy2, N, "second"}};
    sky_plot_panel p = simple_panel(s, 2);
    const char *path = out_path("one.png");
    sky_error e;
    int rc = sky_plot_write(path, &p, 1, &e);
    assert_int_equal(rc, SKY_OK);
    assert_int_equal(e.code, SKY_OK);
    assert_png(path);
    assert_int_equal(png_height(path), 700);
    assert_no_temporaries();
}

static void test_svg_written(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "only # one"}};
    sky_plot_panel p = simple_panel(s, 1);
    p.logx = p.logy = 1;
    const char *path = out_path("fig.svg");
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_OK);
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    assert_non_null(b);
    assert_true(n > 1000);
    assert_non_null(strstr((char *)b, "<svg"));
    assert_non_null(strstr((char *)b, "</svg>"));
    free(b);
    assert_no_temporaries();
}

static void test_pdf_written(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy3, N, "phase"}};
    sky_plot_panel p = simple_panel(s, 1);
    p.logx = 1;
    const char *path = out_path("fig.pdf");
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_OK);
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    assert_non_null(b);
    assert_true(n > 1000);
    assert_memory_equal(b, "%PDF", 4);
    assert_non_null(strstr((char *)b + n - 64 > (char *)b ? (char *)b + n - 64 : (char *)b, "%%EOF"));
    free(b);
    assert_no_temporaries();
}

static void test_extension_case_insensitive(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, NULL}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *path = out_path("UPPER.PNG");
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_OK);
    assert_png(path);
}

static void test_file_mode_normal(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *path = out_path("mode.png");
    mode_t old = umask(022);
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_OK);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    assert_int_equal(sb.st_mode & 0777, 0644);
    /* a new file follows the umask; a replaced one keeps its mode */
    umask(027);
    const char *path2 = out_path("mode2.png");
    assert_int_equal(sky_plot_write(path2, &p, 1, NULL), SKY_OK);
    assert_int_equal(stat(path2, &sb), 0);
    assert_int_equal(sb.st_mode & 0777, 0640);
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_OK);
    assert_int_equal(stat(path, &sb), 0);
    assert_int_equal(sb.st_mode & 0777, 0644);
    umask(old);
}

/* Several figures in one process, in different formats, interleaved with
 * failures: each is complete, and PLplot's current stream is left alone. */
static void test_figures_in_sequence(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s1[2] = {{fx, fy1, N, "a"}, {fx, fy2, N, "b"}};
    sky_plot_series s2[1] = {{fx, fy3, N, "phase"}};
    sky_plot_panel two[2] = {simple_panel(s1, 2), simple_panel(s2, 1)};
    two[0].logx = two[0].logy = 1;
    two[1].logx = 1;
    two[1].title = NULL;
    PLINT before, after;
    plgstrm(&before);
    const char *a = out_path("seq-a.png"), *b = out_path("seq-b.png"), *c = out_path("seq-c.svg");
    assert_int_equal(sky_plot_write(a, two, 2, NULL), SKY_OK);
    assert_int_equal(sky_plot_write(out_path("bad.gif"), two, 2, NULL), SKY_EINVAL);
    assert_int_equal(sky_plot_write(b, two, 1, NULL), SKY_OK);
    assert_int_equal(sky_plot_write(c, two, 2, NULL), SKY_OK);
    plgstrm(&after);
    assert_int_equal(before, after);
    assert_png(a);
    assert_png(b);
    assert_int_equal(png_height(a), 700);   /* the page: the whole figure, however many panels */
    assert_int_equal(png_height(b), 700);
    size_t n = 0;
    unsigned char *t = slurp(c, &n);
    assert_non_null(strstr((char *)t, "<svg"));
    free(t);
    /* many figures: no stream or descriptor exhaustion */
    for (int i = 0; i < 120; i++)
        assert_int_equal(sky_plot_write(a, two, 2, NULL), SKY_OK);
    assert_png(a);
    assert_no_temporaries();
}

static void test_unknown_extension(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *bad[] = {"fig.gif", "fig", "fig.png.txt", "fig.pn", "png", ".png.x"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *path = out_path(bad[i]);
        sky_error e;
        assert_int_equal(sky_plot_write(path, &p, 1, &e), SKY_EINVAL);
        assert_int_equal(e.code, SKY_EINVAL);
        assert_non_null(strstr(e.msg, bad[i]));
        assert_non_null(strstr(e.msg, ".png"));
        assert_non_null(strstr(e.msg, ".svg"));
        assert_non_null(strstr(e.msg, ".pdf"));
        assert_false(file_exists(path));
    }
    assert_int_equal(sky_plot_write(NULL, &p, 1, NULL), SKY_EINVAL);
    assert_int_equal(sky_plot_write("", &p, 1, NULL), SKY_EINVAL);
    assert_no_temporaries();
}

static void test_missing_directory(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    char path[300];
    snprintf(path, sizeof path, "%s/no/such/dir/fig.png", g_dir);
    sky_error e;
    assert_int_equal(sky_plot_write(path, &p, 1, &e), SKY_EIO);
    assert_int_equal(e.code, SKY_EIO);
    assert_non_null(strstr(e.msg, "fig.png"));
    assert_false(file_exists(path));
    int total, hidden;
    count_entries(&total, &hidden);
    assert_int_equal(hidden, 0);
}

static void test_nan_and_nonpositive_render(void **state)
{
    (void)state;
    enum { M = 100 };
    double x[M], y[M], y2[M];
    for (int i = 0; i < M; i++) {
        x[i] = 0.1 * (i + 1);
        y[i] = sin(x[i]) + 1.2;
        y2[i] = cos(x[i]);          /* crosses zero: gaps on a log axis */
    }
    x[10] = NAN; y[20] = NAN; y[21] = INFINITY; x[50] = -INFINITY;
    y[60] = -1.0;                    /* skipped on a log y axis */
    x[70] = 0.0;                     /* skipped on a log x axis */
    y2[5] = NAN;
    y[40] = NAN; y[42] = NAN;        /* y[41] is an isolated point */
    sky_plot_series s[2] = {{x, y, M, "with gaps"}, {x, y2, M, "cos"}};
    sky_plot_panel p[3] = {simple_panel(s, 2), simple_panel(s, 2), simple_panel(s, 2)};
    p[1].logy = 1;
    p[2].logx = p[2].logy = 1;
    const char *path = out_path("gaps.png");
    sky_error e;
    assert_int_equal(sky_plot_write(path, p, 3, &e), SKY_OK);
    assert_png(path);
    assert_int_equal(png_height(path), 700);   /* the page holds all three panels */
    assert_int_equal(sky_plot_write(out_path("gaps.svg"), p, 3, &e), SKY_OK);
    assert_no_temporaries();
}

static void test_no_finite_point(void **state)
{
    (void)state;
    double x[3] = {1, 2, 3}, ynan[3] = {NAN, INFINITY, -INFINITY}, yneg[3] = {-1, 0, -2};
    double good[3] = {1, 2, 3};
    sky_plot_series sn[1] = {{x, ynan, 3, "nan"}};
    sky_plot_series sg[1] = {{x, good, 3, "good"}};
    sky_plot_series sneg[1] = {{x, yneg, 3, "neg"}};
    sky_plot_panel p[2] = {simple_panel(sg, 1), simple_panel(sn, 1)};
    const char *path = out_path("nofinite.png");
    sky_error e;
    assert_int_equal(sky_plot_write(path, p, 2, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "panel 1"));
    assert_false(file_exists(path));
    /* all values non-positive on a logarithmic axis */
    p[1] = simple_panel(sneg, 1);
    p[1].logy = 1;
    assert_int_equal(sky_plot_write(path, p, 2, &e), SKY_EINVAL);
    assert_false(file_exists(path));
    /* a panel without series, or with only empty series */
    p[1] = simple_panel(NULL, 0);
    assert_int_equal(sky_plot_write(path, p, 2, &e), SKY_EINVAL);
    sky_plot_series empty[1] = {{NULL, NULL, 0, "empty"}};
    p[1] = simple_panel(empty, 1);
    assert_int_equal(sky_plot_write(path, p, 2, &e), SKY_EINVAL);
    assert_false(file_exists(path));
    assert_no_temporaries();
}

static void test_invalid_arguments(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *path = out_path("invalid.png");
    sky_error e;
    assert_int_equal(sky_plot_write(path, NULL, 1, &e), SKY_EINVAL);
    assert_int_equal(sky_plot_write(path, &p, 0, &e), SKY_EINVAL);
    sky_plot_panel q = p;
    q.series = NULL;                 /* nseries 1 but no array */
    assert_int_equal(sky_plot_write(path, &q, 1, &e), SKY_EINVAL);
    sky_plot_series sx[1] = {{NULL, fy1, N, "x"}};
    q = simple_panel(sx, 1);
    assert_int_equal(sky_plot_write(path, &q, 1, &e), SKY_EINVAL);
    q = p;
    q.logx = 1;
    q.xmin = -1;                     /* not a limit for a log axis */
    q.xmax = 10;
    assert_int_equal(sky_plot_write(path, &q, 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "xmin"));
    q = p;
    q.ymin = 2;
    q.ymax = 1;                      /* inverted */
    assert_int_equal(sky_plot_write(path, &q, 1, &e), SKY_EINVAL);
    q = p;
    q.ymax = INFINITY;
    q.ymin = 0;
    assert_int_equal(sky_plot_write(path, &q, 1, &e), SKY_EINVAL);
    q = p;
    q.xlabel = "bad \xff\xfe utf-8";
    assert_int_equal(sky_plot_write(path, &q, 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "UTF-8"));
    assert_false(file_exists(path));
    assert_no_temporaries();
}

/* A failed write leaves an existing file as it was; a good one replaces it. */
static void test_existing_file_kept_on_failure(void **state)
{
    (void)state;
    const char *path = out_path("keep.png");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("old content", f);
    fclose(f);
    double x[2] = {1, 2}, y[2] = {NAN, NAN};
    sky_plot_series s[1] = {{x, y, 2, "nothing"}};
    sky_plot_panel p = simple_panel(s, 1);
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_EINVAL);
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    assert_string_equal((char *)b, "old content");
    free(b);
    y[0] = 1; y[1] = 2;
    assert_int_equal(sky_plot_write(path, &p, 1, NULL), SKY_OK);
    assert_png(path);
    assert_no_temporaries();
}

/* Limits that cut the data, far-out and constant values, single points,
 * more series than colours, odd labels: all render. */
static void test_awkward_data_renders(void **state)
{
    (void)state;
    fill_data();
    double big[N], flat[N], one_x[1] = {0.5}, one_y[1] = {0.5};
    for (int i = 0; i < N; i++) {
        big[i] = (i % 2) ? 1e300 : -1e300;
        flat[i] = 3.0;
    }
    sky_plot_series many[10];
    static double ys[10][N];
    for (int k = 0; k < 10; k++) {
        for (int i = 0; i < N; i++) ys[k][i] = (k + 1) * fy1[i];
        many[k] = (sky_plot_series){fx, ys[k], N, "series #k ∑ <&>"};
    }
    sky_plot_series clip[2] = {{fx, big, N, "huge values, clipped"}, {fx, fy2, N, NULL}};
    sky_plot_series flats[1] = {{fx, flat, N, "constant"}};
    sky_plot_series single[1] = {{one_x, one_y, 1, "one point"}};
    sky_plot_panel p[4] = {simple_panel(clip, 2), simple_panel(flats, 1),
                           simple_panel(single, 1), simple_panel(many, 10)};
    p[0].xmin = 0.5; p[0].xmax = 5; p[0].ymin = -1; p[0].ymax = 2;
    p[1].logy = 1;
    p[3].logx = 1; p[3].logy = 1; p[3].ymin = 1e-3; p[3].ymax = NAN;
    p[3].title = "title with ## hashes #u and a long tail ……………………………………………………………";
    const char *path = out_path("awkward.png");
    sky_error e;
    sky_plot_set_page(NULL, NULL);            /* the default page: 3 in per panel */
    assert_int_equal(sky_plot_write(path, p, 4, &e), SKY_OK);
    assert_int_equal(png_height(path), 4 * 3 * 150);
    assert_int_equal(sky_plot_write(out_path("awkward.pdf"), p, 4, &e), SKY_OK);
    sky_plot_set_page(&legacy_page, NULL);
    assert_no_temporaries();
}


/* Non-finite values, and non-positive ones on a log axis, break the line:
 * each contiguous drawable run is its own stroked path. */
static void test_breaks_split_the_line(void **state)
{
    (void)state;
    enum { M = 100 };
    double x[M], y[M];
    for (int i = 0; i < M; i++) { x[i] = i + 1; y[i] = 2.0 + sin(0.1 * i); }
    sky_plot_series s[1] = {{x, y, M, NULL}};
    sky_plot_panel p = simple_panel(s, 1);
    char *svg = write_svg("runs0.svg", &p, 1);
    assert_int_equal(svg_scan(svg, SERIES0_STROKE).n, 1);
    free(svg);

    y[20] = NAN; y[50] = INFINITY; x[80] = NAN;       /* three breaks */
    svg = write_svg("runs1.svg", &p, 1);
    assert_int_equal(svg_scan(svg, SERIES0_STROKE).n, 4);
    free(svg);

    y[30] = 0.0; y[60] = -1.0;                          /* two more, on log y only */
    svg = write_svg("runs2.svg", &p, 1);
    assert_int_equal(svg_scan(svg, SERIES0_STROKE).n, 4);
    free(svg);
    p.logy = 1;
    svg = write_svg("runs3.svg", &p, 1);
    assert_int_equal(svg_scan(svg, SERIES0_STROKE).n, 6);
    free(svg);
    assert_no_temporaries();
}

/* Given limits clip: nothing of the data is drawn outside the frame, and
 * the clipped curve reaches the frame edges. */
static void test_limits_clip(void **state)
{
    (void)state;
    enum { M = 400 };
    double x[M], y[M];
    for (int i = 0; i < M; i++) { x[i] = 10.0 * i / (M - 1); y[i] = 10.0 * sin(x[i]); }
    y[200] = 1e300; y[201] = -1e300;                    /* far out, still clipped */
    sky_plot_series s[1] = {{x, y, M, NULL}};
    sky_plot_panel p = simple_panel(s, 1);
    p.xmin = 3; p.xmax = 9; p.ymin = -5; p.ymax = 5;
    char *svg = write_svg("clip.svg", &p, 1);
    svg_paths frame = svg_scan(svg, FRAME_STROKE), data = svg_scan(svg, SERIES0_STROKE);
    free(svg);
    assert_true(frame.n > 0);
    assert_true(data.n > 1);                           /* cut into pieces by the y limits */
    const double tol = 1.5;
    assert_true(data.x0 >= frame.x0 - tol && data.x1 <= frame.x1 + tol);
    assert_true(data.y0 >= frame.y0 - tol && data.y1 <= frame.y1 + tol);
    assert_true(fabs(data.x0 - frame.x0) < tol && fabs(data.x1 - frame.x1) < tol);
    assert_true(fabs(data.y0 - frame.y0) < tol && fabs(data.y1 - frame.y1) < tol);
}



/* Narrow linear ranges: neighbouring tick labels differ, and nothing (such
 * as PLplot's separate "(x10^-5)" scale factor) is cut off the page. */
static void test_narrow_range_labels_differ(void **state)
{
    (void)state;
    enum { M = 200 };
    double x[M], y[M], x2[M], y2[M];
    for (int i = 0; i < M; i++) {
        x[i] = 19.5 + 0.5 * i / (M - 1);
        y[i] = 1.0 + 4e-5 * sin(0.1 * i);
        x2[i] = 1.000001 + 2e-6 * i / (M - 1);
        y2[i] = 1.000001 + 1e-6 * cos(0.05 * i);
    }
    sky_plot_series s[1] = {{x, y, M, "narrow y"}}, s2[1] = {{x2, y2, M, "narrow x and y"}};
    sky_plot_panel p = simple_panel(s, 1);
    p.ymin = 0.99995;
    p.ymax = 1.00005;
    svg_run r[64];
    int n;
    char *svg = write_svg("narrow1.svg", &p, 1);
    n = tick_runs(svg, 1, r, 64);
    assert_true(n >= 3);
    assert_all_different(r, n);
    n = tick_runs(svg, 0, r, 64);
    assert_true(n >= 3);
    assert_all_different(r, n);
    assert_text_on_page(svg, 1000);
    free(svg);

    p = simple_panel(s2, 1);
    p.title = NULL;
    svg = write_svg("narrow2.svg", &p, 1);
    n = tick_runs(svg, 1, r, 64);
    assert_true(n >= 3);
    assert_all_different(r, n);
    n = tick_runs(svg, 0, r, 64);
    assert_true(n >= 3);
    assert_all_different(r, n);
    for (int i = 1; i < n; i++) assert_true(r[i].x0 > r[i - 1].x1);   /* no overlap */
    assert_text_on_page(svg, 1000);
    free(svg);
    assert_no_temporaries();
}

/* Huge and tiny magnitudes: labels differ and stay on the page. */
static void test_extreme_magnitudes_labelled(void **state)
{
    (void)state;
    enum { M = 100 };
    double x[M], big[M], tiny[M];
    for (int i = 0; i < M; i++) {
        x[i] = i;
        big[i] = 1e12 + 3e11 * sin(0.07 * i);
        tiny[i] = 2e-11 * cos(0.05 * i);
    }
    sky_plot_series sb[1] = {{x, big, M, "big"}}, st[1] = {{big, tiny, M, "tiny"}};
    sky_plot_panel p[2] = {simple_panel(sb, 1), simple_panel(st, 1)};
    for (int k = 0; k < 2; k++) {
        svg_run r[64];
        char *svg = write_svg(k ? "tiny.svg" : "big.svg", &p[k], 1);
        int n = tick_runs(svg, 1, r, 64);
        assert_true(n >= 3);
        assert_all_different(r, n);
        assert_text_on_page(svg, 1000);
        free(svg);
    }
}

/* xtick/ytick: a phase axis from -180 to 180 every 90 reads
 * 180, 90, 0, -90, -180 from the top; x every 2.5 gives 0.0 .. 10.0. */
static void test_tick_spacing_honoured(void **state)
{
    (void)state;
    enum { M = 101 };
    double x[M], y[M];
    for (int i = 0; i < M; i++) { x[i] = 0.1 * i; y[i] = 170.0 * cos(0.3 * i); }
    sky_plot_series s[1] = {{x, y, M, "phase"}};
    sky_plot_panel p = {"time t [s]", "phase [deg]", NULL, 0, 0, NAN, NAN, -180, 180, s, 1,
                        2.5, 90};
    char *svg = write_svg("phase.svg", &p, 1);
    svg_run r[64];
    int n = tick_runs(svg, 1, r, 64);
    assert_int_equal(n, 5);
    static const int len[5] = {3, 2, 1, 3, 4};      /* 180 90 0 -90 -180 */
    for (int i = 0; i < 5; i++) assert_int_equal(r[i].n, len[i]);
    assert_all_different(r, n);
    /* "-90" ends like "90", "-180" like "180", and "0" is 90's last glyph */
    assert_string_equal(strchr(r[3].glyphs, ',') + 1, r[1].glyphs);
    assert_string_equal(strchr(r[4].glyphs, ',') + 1, r[0].glyphs);
    assert_string_equal(strchr(r[1].glyphs, ',') + 1, r[2].glyphs);
    n = tick_runs(svg, 0, r, 64);
    assert_int_equal(n, 5);                             /* 0.0 2.5 5.0 7.5 10.0 */
    for (int i = 0; i < 4; i++) assert_int_equal(r[i].n, 3);
    assert_int_equal(r[4].n, 4);
    assert_all_different(r, n);
    free(svg);

    /* 0 (and NaN) is automatic; the spacing is ignored on a log axis */
    p.ytick = 0;
    p.xtick = NAN;
    assert_int_equal(sky_plot_write(out_path("phase-auto.png"), &p, 1, NULL), SKY_OK);
    double ypos[M];
    for (int i = 0; i < M; i++) { ypos[i] = 1.0 + i; }
    sky_plot_series sl[1] = {{ypos, ypos, M, "log"}};
    sky_plot_panel q = simple_panel(sl, 1);
    q.logx = q.logy = 1;
    q.xtick = 0.001;
    q.ytick = 7;
    assert_int_equal(sky_plot_write(out_path("log-tick.png"), &q, 1, NULL), SKY_OK);
    assert_no_temporaries();
}

static void test_tick_spacing_invalid(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    const char *path = out_path("badtick.png");
    sky_error e;
    sky_plot_panel p = simple_panel(s, 1);
    p.xtick = -1;
    assert_int_equal(sky_plot_write(path, &p, 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "xtick"));
    p = simple_panel(s, 1);
    p.ytick = INFINITY;
    assert_int_equal(sky_plot_write(path, &p, 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "ytick"));
    p = simple_panel(s, 1);
    p.xtick = 1e-3;                                     /* ~1000 ticks on 0.1 .. 100 */
    assert_int_equal(sky_plot_write(path, &p, 1, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "ticks"));
    assert_false(file_exists(path));
    assert_no_temporaries();
}

/* Logarithmic axes: one 10^e label per decade when there is room, only
 * every few decades (no overlap) over a very wide range, and plain labels
 * between decades when the limits hold fewer than two. */
static void test_log_axes_decade_labels(void **state)
{
    (void)state;
    fill_data();                                        /* x: 0.1 .. 100 */
    sky_plot_series s[1] = {{fx, fy1, N, "a"}};
    sky_plot_panel p = simple_panel(s, 1);
    p.logx = p.logy = 1;
    char *svg = write_svg("loglog.svg", &p, 1);
    svg_run r[128];
    int n = tick_runs(svg, 0, r, 128);
    assert_int_equal(n, 4);                             /* 10^-1 10^0 10^1 10^2 */
    size_t base = strcspn(r[0].glyphs, "^");
    for (int i = 0; i < n; i++) {
        assert_int_equal(strcspn(r[i].glyphs, "^"), base);   /* "10" and an exponent */
        assert_memory_equal(r[i].glyphs, r[0].glyphs, base);
        assert_non_null(strchr(r[i].glyphs, '^'));
    }
    assert_all_different(r, n);
    n = tick_runs(svg, 1, r, 128);
    assert_true(n >= 3);
    for (int i = 0; i < n; i++) assert_non_null(strchr(r[i].glyphs, '^'));
    assert_all_different(r, n);
    free(svg);

    enum { M = 121 };
    double x[M], y[M];
    for (int i = 0; i < M; i++) { x[i] = pow(10.0, -30.0 + 0.5 * i); y[i] = sqrt(x[i]); }
    sky_plot_series w[1] = {{x, y, M, "60 decades"}};
    p = simple_panel(w, 1);
    p.logx = p.logy = 1;
    svg = write_svg("decades.svg", &p, 1);
    n = tick_runs(svg, 0, r, 128);
    assert_true(n >= 6 && n <= 30);
    for (int i = 1; i < n; i++)                         /* no overlap */
        if (r[i].x0 < r[i - 1].x1 - 1)
            fail_msg("x labels %d and %d overlap: %g..%g, %g..%g", i - 1, i,
                     r[i - 1].x0, r[i - 1].x1, r[i].x0, r[i].x1);
    assert_text_on_page(svg, 1000);
    free(svg);

    /* limits inside one decade: PLplot has no decade to label, so 2, 3,
     * 4, 5, 6 are */
    p = simple_panel(s, 1);
    p.logy = 1;
    p.ymin = 1.5;
    p.ymax = 6;
    svg = write_svg("subdecade.svg", &p, 1);
    n = tick_runs(svg, 1, r, 128);
    assert_int_equal(n, 5);
    for (int i = 0; i < n; i++) assert_int_equal(r[i].n, 1);
    assert_all_different(r, n);
    free(svg);
    assert_no_temporaries();
}

/* The legend goes to a corner with less data: with the top right full, it
 * is not there. */
static void test_legend_avoids_data(void **state)
{
    (void)state;
    enum { M = 200 };
    double x[M], y[M], y2[M];
    for (int i = 0; i < M; i++) {
        x[i] = (double)i / (M - 1);
        y[i] = x[i] < 0.5 ? 0.05 + 1.8 * x[i] : 0.95;  /* along the top on the right */
        y2[i] = 0.9 - 0.8 * x[i];
    }
    sky_plot_series s[2] = {{x, y, M, "top right"}, {x, y2, M, "falling"}};
    sky_plot_panel p = simple_panel(s, 2);
    char *svg = write_svg("legend.svg", &p, 1);
    svg_paths frame = svg_scan(svg, FRAME_STROKE);
    svg_paths box = svg_scan(svg, "stroke:rgb(66.666667%,66.666667%,66.666667%)");
    free(svg);
    assert_true(box.n >= 1);
    /* every corner holds data here: the legend goes right of the frame */
    assert_true(box.x0 > frame.x1);

    /* with the bottom left free it goes there, inside */
    for (int i = 0; i < M; i++) y2[i] = 0.9 - 0.3 * x[i];
    for (int i = 0; i < M; i++) y[i] = x[i] < 0.5 ? 0.5 + 0.9 * x[i] : 0.95;
    svg = write_svg("legend2.svg", &p, 1);
    frame = svg_scan(svg, FRAME_STROKE);
    box = svg_scan(svg, "stroke:rgb(66.666667%,66.666667%,66.666667%)");
    free(svg);
    assert_true(box.n >= 1);
    assert_true(box.x1 < 0.5 * (frame.x0 + frame.x1) && box.x0 > frame.x0);
}

/* Stacked panels with the same legend show it once; different ones each. */
static void test_legend_not_repeated(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series a[2] = {{fx, fy1, N, "one"}, {fx, fy2, N, "two"}}, b[2] = {{fx, fy2, N, "one"}, {fx, fy1, N, "three"}};
    sky_plot_panel p[2] = {simple_panel(a, 2), simple_panel(a, 2)};
    p[0].logx = p[1].logx = 1;
    char *svg = write_svg("legend-once.svg", p, 2);
    svg_paths box = svg_scan(svg, "stroke:rgb(66.666667%,66.666667%,66.666667%)");
    free(svg);
    assert_int_equal(box.n, 1);
    p[1] = simple_panel(b, 2);
    p[1].logx = 1;
    svg = write_svg("legend-twice.svg", p, 2);
    box = svg_scan(svg, "stroke:rgb(66.666667%,66.666667%,66.666667%)");
    free(svg);
    assert_int_equal(box.n, 2);
}

/* A target that is not a regular file (sky_atomic_* writes it in place):
 * a link to /dev/null, and a FIFO whose reader gets the whole figure. */
static void test_target_not_regular_file(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *link = out_path("null.svg");
    assert_int_equal(symlink("/dev/null", link), 0);
    sky_error e;
    int rc = sky_plot_write(link, &p, 1, &e);
    if (rc) fail_msg("/dev/null: %d %s", rc, e.msg);
    unlink(link);

    const char *fifo = out_path("pipe.svg"), *copy = out_path("pipe-copy.txt");
    assert_int_equal(mkfifo(fifo, 0600), 0);
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {                                     /* reader: fifo -> copy */
        alarm(30);
        int in = open(fifo, O_RDONLY), out = open(copy, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        char buf[65536];
        ssize_t k;
        while (in >= 0 && out >= 0 && (k = read(in, buf, sizeof buf)) > 0)
            if (write(out, buf, (size_t)k) != k) _exit(2);
        _exit(in >= 0 && out >= 0 ? 0 : 1);
    }
    rc = sky_plot_write(fifo, &p, 1, &e);
    if (rc) kill(pid, SIGKILL);
    int st = 0;
    waitpid(pid, &st, 0);
    if (rc) fail_msg("FIFO: %d %s", rc, e.msg);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    size_t n = 0;
    char *b = (char *)slurp(copy, &n);
    assert_non_null(b);
    assert_non_null(strstr(b, "<svg"));
    assert_non_null(strstr(b, "</svg>"));
    free(b);
    unlink(fifo);
    unlink(copy);
    assert_no_temporaries();
}

/* File names PLplot could misread: "%n" is its family-number placeholder. */
static void test_odd_file_names(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *names[] = {"odd%name.png", "with space ü.png", "%n%n.svg", "dots.in.name.pdf"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        const char *path = out_path(names[i]);
        sky_error e;
        int rc = sky_plot_write(path, &p, 1, &e);
        if (rc) fail_msg("%s: %d %s", names[i], rc, e.msg);
        assert_true(file_exists(path));
    }
    assert_png(out_path("odd%name.png"));
    int total, hidden;
    count_entries(&total, &hidden);
    assert_int_equal(hidden, 0);
}


/* Many stacked panels, each with labels, title and legend. */
static void test_many_panels(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[2] = {{fx, fy1, N, "first"}, {fx, fy2, N, "second"}};
    sky_plot_panel p[25];
    for (int i = 0; i < 25; i++) {
        p[i] = simple_panel(s, 2);
        p[i].logx = i % 2;
    }
    const char *path = out_path("many.png");
    sky_error e;
    /* a page of 4.134 in cannot hold 12 panels: refused, nothing written */
    assert_int_equal(sky_plot_write(path, p, 12, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "taller"));
    assert_false(file_exists(path));
    sky_plot_set_page(NULL, NULL);            /* the default page grows by 3 in per panel */
    int rc = sky_plot_write(path, p, 12, &e);
    if (rc) fail_msg("%d %s", rc, e.msg);
    assert_int_equal(png_height(path), 12 * 3 * 150);
    assert_int_equal(sky_plot_write(out_path("many.pdf"), p, 24, &e), SKY_OK);
    assert_int_equal(sky_plot_write(out_path("toomany.png"), p, 25, &e), SKY_EINVAL);
    assert_false(file_exists(out_path("toomany.png")));
    sky_plot_set_page(&legacy_page, NULL);
}

/* The target is a directory: the rename fails -> SKY_EIO, temporary gone. */
static void test_target_is_directory(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    const char *path = out_path("adir.png");
    assert_int_equal(mkdir(path, 0755), 0);
    sky_error e;
    assert_int_equal(sky_plot_write(path, &p, 1, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "adir.png"));
    assert_no_temporaries();
    rmdir(path);
}

/* A write error PLplot does not report (here: a file size limit) is still
 * caught: SKY_EIO, no output, no temporary. */
static void test_write_error_detected(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[2] = {{fx, fy1, N, "a"}, {fx, fy2, N, "b"}};
    sky_plot_panel p = simple_panel(s, 2);
    const char *names[3] = {"limited.png", "limited.svg", "limited.pdf"};
    struct rlimit old, small;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    for (int i = 0; i < 3; i++) {
        const char *path = out_path(names[i]);
        small = old;
        small.rlim_cur = 3000;
        assert_int_equal(setrlimit(RLIMIT_FSIZE, &small), 0);
        sky_error e;
        int rc = sky_plot_write(path, &p, 1, &e);
        setrlimit(RLIMIT_FSIZE, &old);
        assert_int_equal(rc, SKY_EIO);
        assert_false(file_exists(path));
        assert_no_temporaries();
    }
    signal(SIGXFSZ, prev);
    /* and the next figure is fine again */
    assert_int_equal(sky_plot_write(out_path("limited.png"), &p, 1, NULL), SKY_OK);
    assert_png(out_path("limited.png"));
}


/* ---------------------------------------------- PLplot's fatal errors
 * PLplot's plexit() prints and calls exit(); the library must turn it into
 * SKY_EPLOT instead.  PLplot reads its driver directory once per process,
 * so this runs in a fresh copy of this program (SKY_PLOT_TEST_CHILD=output)
 * with PLPLOT_DRV_DIR pointing at a broken driver directory. */
static int child_main(const char *out)
{
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "x"}};
    sky_plot_panel p = simple_panel(s, 1);
    sky_error e;
    int rc = sky_plot_write(out, &p, 1, &e);
    /* the process is still alive and the library still answers */
    int rc2 = sky_plot_write(out, &p, 1, NULL);
    return rc == rc2 ? rc : 100 + rc;
}

/* Exit status of the child; its stdout+stderr in *printed (caller frees). */
static int run_child(const char *drvdir, const char *out, char **printed)
{
    char cap[] = "/tmp/skytrain-plot-child.XXXXXX";
    int fd = mkstemp(cap);
    assert_true(fd >= 0);
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        setenv("PLPLOT_DRV_DIR", drvdir, 1);
        setenv("SKY_PLOT_TEST_CHILD", out, 1);
        execl("/proc/self/exe", "test_plot", (char *)NULL);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    close(fd);
    size_t n = 0;
    *printed = (char *)slurp(cap, &n);
    unlink(cap);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_plplot_fatal_error_is_eplot(void **state)
{
    (void)state;
    /* the child's stderr must stay empty, which valgrind's own reports break */
    if (getenv("SKYTRAIN_UNDER_VALGRIND")) skip();
    char drv[300], file[400];
    /* (a) no drivers at all: PLplot's dispatch table setup calls plexit() */
    snprintf(drv, sizeof drv, "%s/drv-empty", g_dir);
    assert_int_equal(mkdir(drv, 0755), 0);
    char *printed = NULL;
    const char *out = out_path("fatal-a.png");
    int st = run_child(drv, out, &printed);
    if (printed && *printed) print_error("child printed: %s\n", printed);
    assert_int_equal(st, SKY_EPLOT);
    assert_string_equal(printed, "");
    free(printed);
    assert_false(file_exists(out));

    /* (b) the device is listed but its module cannot be loaded: plexit()
     * during plinit(), after the output was opened. (PLplot itself prints
     * "Unable to load driver" on stderr before plexit; that one message
     * cannot be suppressed, so only the status and the files are checked.) */
    snprintf(drv, sizeof drv, "%s/drv-broken", g_dir);
    assert_int_equal(mkdir(drv, 0755), 0);
    snprintf(file, sizeof file, "%s/cairo.driver_info", drv);
    write_text(file, "pngcairo:Cairo PNG Driver:0:cairo:105:pngcairo\n");
    snprintf(file, sizeof file, "%s/cairo.so", drv);
    write_text(file, "not a shared object\n");
    out = out_path("fatal-b.png");
    st = run_child(drv, out, &printed);
    free(printed);
    assert_int_equal(st, SKY_EPLOT);
    assert_false(file_exists(out));
    assert_no_temporaries();
    snprintf(file, sizeof file, "%s/drv-broken/cairo.driver_info", g_dir); unlink(file);
    snprintf(file, sizeof file, "%s/drv-broken/cairo.so", g_dir); unlink(file);
    snprintf(file, sizeof file, "%s/drv-broken", g_dir); rmdir(file);
    snprintf(file, sizeof file, "%s/drv-empty", g_dir); rmdir(file);
}

/* The library never prints: not on success, not on failure. */
static void test_silent(void **state)
{
    (void)state;
    fill_data();
    char cap[] = "/tmp/skytrain-plot-out.XXXXXX";
    int fd = mkstemp(cap);
    assert_true(fd >= 0);
    fflush(stdout);
    fflush(stderr);
    int o1 = dup(1), o2 = dup(2);
    dup2(fd, 1);
    dup2(fd, 2);

    sky_plot_series s[2] = {{fx, fy1, N, "a"}, {fx, fy3, N, "b"}};
    sky_plot_panel p[2] = {simple_panel(s, 2), simple_panel(s, 1)};
    p[0].logx = 1;
    int r1 = sky_plot_write(out_path("quiet.png"), p, 2, NULL);
    int r2 = sky_plot_write(out_path("quiet.svg"), p, 2, NULL);
    int r3 = sky_plot_write(out_path("quiet.pdf"), p, 2, NULL);
    int r4 = sky_plot_write(out_path("quiet.bmp"), p, 2, NULL);
    int r5 = sky_plot_write("/nonexistent-dir-skytrain/x.png", p, 2, NULL);

    fflush(stdout);
    fflush(stderr);
    dup2(o1, 1);
    dup2(o2, 2);
    close(o1);
    close(o2);
    struct stat sb;
    fstat(fd, &sb);
    close(fd);
    size_t n = 0;
    unsigned char *b = slurp(cap, &n);
    unlink(cap);
    if (sb.st_size != 0) print_error("library printed: %s\n", (char *)b);
    free(b);
    assert_int_equal(r1, SKY_OK);
    assert_int_equal(r2, SKY_OK);
    assert_int_equal(r3, SKY_OK);
    assert_int_equal(r4, SKY_EINVAL);
    assert_int_equal(r5, SKY_EIO);
    assert_int_equal((long)sb.st_size, 0L);
}

/* No descriptor is left open by a figure. */
static void test_no_fd_leak(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "a"}};
    sky_plot_panel p = simple_panel(s, 1);
    assert_int_equal(sky_plot_write(out_path("fd.png"), &p, 1, NULL), SKY_OK);  /* warm-up */
    int probe1 = open("/dev/null", O_RDONLY);
    close(probe1);
    for (int i = 0; i < 5; i++) {
        assert_int_equal(sky_plot_write(out_path("fd.png"), &p, 1, NULL), SKY_OK);
        assert_int_equal(sky_plot_write(out_path("fd.pdf"), &p, 1, NULL), SKY_OK);
        assert_int_equal(sky_plot_write(out_path("fd.gif"), &p, 1, NULL), SKY_EINVAL);
    }
    int probe2 = open("/dev/null", O_RDONLY);
    close(probe2);
    assert_int_equal(probe1, probe2);
}

/* ------------------------------------------------------------ heat maps */

/* A comfort-map-like surface over speed 10..100 km/h × b 0.05..0.6 m with
 * its minimum inside, at grid point (MAP_IMIN, MAP_JMIN). */
enum { MAP_NX = 19, MAP_NY = 12, MAP_IMIN = 7, MAP_JMIN = 4 };
static double map_x[MAP_NX], map_y[MAP_NY], map_z[MAP_NX * MAP_NY];

static sky_plot_map sample_map(void)
{
    for (int i = 0; i < MAP_NX; i++) map_x[i] = 10 + 5.0 * i;
    for (int j = 0; j < MAP_NY; j++) map_y[j] = 0.05 + 0.05 * j;
    double x0 = map_x[MAP_IMIN], y0 = map_y[MAP_JMIN];
    for (int i = 0; i < MAP_NX; i++)
        for (int j = 0; j < MAP_NY; j++)
            map_z[i * MAP_NY + j] = 0.2 + 0.3 * pow((map_x[i] - x0) / 40, 2)
                                    + 2.0 * pow(map_y[j] - y0, 2);
    sky_plot_map m = {map_x, MAP_NX, map_y, MAP_NY, map_z, "speed v [km/h]", "offset b [m]",
                      "RMS acceleration [m/s²]", "comfort", 0, 6, 1, NULL, NULL, 0};
    return m;
}

static int dir_entries(void)
{
    int total, hidden;
    count_entries(&total, &hidden);
    assert_int_equal(hidden, 0);
    return total;
}

/* Bounding boxes of the filled paths whose style contains `fill`. */
typedef struct svg_box { double x0, x1, y0, y1; } svg_box;

/* (in SVG page coordinates, y down) */
static int svg_fills(const char *svg, const char *fill, svg_box *out, int max)
{
    int n = 0;
    for (const char *p = strstr(svg, "<path "); p && n < max; p = strstr(p + 1, "<path ")) {
        const char *end = strchr(p, '>'), *d = strstr(p, " d=\""), *f = strstr(p, fill);
        if (!end || !d || d > end || !f || f > d) continue;
        svg_box b = {INFINITY, -INFINITY, INFINITY, -INFINITY};
        int k = 0;
        for (const char *q = d + 4; q < end && *q != '"';) {
            if ((*q >= '0' && *q <= '9') || *q == '-' || *q == '.') {
                char *e;
                double v = strtod(q, &e);
                if (k++ % 2 == 0) { b.x0 = fmin(b.x0, v); b.x1 = fmax(b.x1, v); }
                else              { b.y0 = fmin(b.y0, v); b.y1 = fmax(b.y1, v); }
                q = e;
            } else {
                q++;
            }
        }
        /* cairo may draw in PLplot's y-up coordinates, flipped by a transform */
        const char *t = strstr(d, "transform=\"matrix(1,0,0,-1,0,"), *pend = strstr(d, "/>");
        if (t && pend && t < pend) {
            double h = strtod(t + strlen("transform=\"matrix(1,0,0,-1,0,"), NULL), y0 = b.y0;
            b.y0 = h - b.y1;
            b.y1 = h - y0;
        }
        out[n++] = b;
    }
    return n;
}

#define BLANK_FILL  "fill:rgb(78.431373%,78.431373%,78.431373%)"
#define WHITE_FILL  "fill:rgb(100%,100%,100%);fill-opacity:1;"

/* The plot area: the largest grey (blank-cell) fill, laid first. */
static svg_box plot_area(const char *svg, int *ngrey)
{
    static svg_box b[4000];
    int n = svg_fills(svg, BLANK_FILL, b, 4000), best = -1;
    assert_true(n >= 1);
    for (int i = 0; i < n; i++)
        if (best < 0 || (b[i].x1 - b[i].x0) * (b[i].y1 - b[i].y0) >
                        (b[best].x1 - b[best].x0) * (b[best].y1 - b[best].y0)) best = i;
    if (ngrey) *ngrey = n;
    return b[best];
}

static char *write_map_svg(const char *name, const sky_plot_map *m)
{
    sky_error e;
    const char *path = out_path(name);
    assert_int_equal(sky_plot_map_write(path, m, &e), SKY_OK);
    size_t n;
    return (char *)slurp(path, &n);
}

static void test_map_png_svg_written(void **state)
{
    (void)state;
    sky_plot_map m = sample_map();
    sky_error e;
    const char *png = out_path("map.png");
    assert_int_equal(sky_plot_map_write(png, &m, &e), SKY_OK);
    assert_png(png);
    assert_int_equal(png_height(png), 700);
    char *svg = write_map_svg("map.svg", &m);
    assert_non_null(svg);
    assert_non_null(strstr(svg, "<svg"));
    assert_non_null(strstr(svg, "</svg>"));
    /* the axes span the cells: half a spacing beyond the first and last coordinate */
    svg_box a = plot_area(svg, NULL);
    assert_true(a.x1 - a.x0 > U(500) && a.y1 - a.y0 > U(400));
    free(svg);
    const char *pdf = out_path("map.pdf");
    assert_int_equal(sky_plot_map_write(pdf, &m, &e), SKY_OK);
    assert_true(file_exists(pdf));
    assert_no_temporaries();
    unlink(png); unlink(out_path("map.svg")); unlink(pdf);
}

static void test_map_bad_input_refused(void **state)
{
    (void)state;
    int before = dir_entries();
    sky_error e;
    const char *path = out_path("bad.png");
    sky_plot_map m = sample_map();
    assert_int_equal(sky_plot_map_write(path, NULL, &e), SKY_EINVAL);
    assert_int_equal(sky_plot_map_write(NULL, &m, &e), SKY_EINVAL);
    assert_int_equal(sky_plot_map_write(out_path("bad.gif"), &m, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, ".svg"));

    double xs[MAP_NX];
    for (int c = 0; c < 13; c++) {
        m = sample_map();
        memcpy(xs, map_x, sizeof xs);
        m.x = xs;
        const char *want = NULL;
        switch (c) {
        case 0: m.nx = 1; want = "grid"; break;
        case 1: m.ny = 0; want = "grid"; break;
        case 2: m.x = NULL; want = "x"; break;
        case 3: m.z = NULL; want = "z"; break;
        case 4: xs[3] = xs[2]; want = "increasing"; break;
        case 5: xs[5] = xs[4] - 1; want = "increasing"; break;
        case 6: xs[0] = NAN; want = "finite"; break;
        case 7: for (int k = 0; k < MAP_NX * MAP_NY; k++) map_z[k] = NAN; want = "finite z"; break;
        case 8: for (int k = 0; k < MAP_NX * MAP_NY; k++) map_z[k] = -fabs(map_z[k]);
                m.logz = 1; want = "logarithmic"; break;
        case 9: m.ncontours = 101; want = "contour"; break;
        case 10: m.zlabel = "bad \xff label"; want = "UTF-8"; break;
        case 11: m.nx = (size_t)1 << 40; m.ny = (size_t)1 << 40; want = "too many"; break;
        case 12: m.y = NULL; want = "y"; break;
        }
        sky_error_clear(&e);
        assert_int_equal(sky_plot_map_write(path, &m, &e), SKY_EINVAL);
        if (!strstr(e.msg, want)) fail_msg("case %d: '%s' lacks '%s'", c, e.msg, want);
        assert_false(file_exists(path));
        assert_int_equal(dir_entries(), before);
    }
    /* an existing file is left alone */
    FILE *f = fopen(path, "w");
    fputs("keep", f);
    fclose(f);
    m = sample_map();
    m.ny = 1;
    assert_int_equal(sky_plot_map_write(path, &m, &e), SKY_EINVAL);
    size_t n;
    char *b = (char *)slurp(path, &n);
    assert_string_equal(b, "keep");
    free(b);
    unlink(path);
    assert_int_equal(dir_entries(), before);
}

static void test_map_nan_cells(void **state)
{
    (void)state;
    sky_plot_map m = sample_map();
    int nblank = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++) { map_z[(MAP_NX - 1 - i) * MAP_NY + j] = NAN; nblank++; }
    map_z[2 * MAP_NY + 9] = INFINITY;
    nblank++;
    char *svg = write_map_svg("nan.svg", &m);
    int ngrey;
    plot_area(svg, &ngrey);
    /* the area beneath, and each blank cell again over the contours */
    assert_int_equal(ngrey, 1 + nblank);
    free(svg);
    /* mostly blank, and without contours */
    for (int k = 0; k < MAP_NX * MAP_NY; k++) if (k != 17) map_z[k] = NAN;
    m.ncontours = 0;
    svg = write_map_svg("nan2.svg", &m);
    plot_area(svg, &ngrey);
    assert_int_equal(ngrey, 1);
    free(svg);
    /* a single finite value: a constant map */
    assert_int_equal(sky_plot_map_write(out_path("nan3.png"), &m, NULL), SKY_OK);
    m.ncontours = 5;
    assert_int_equal(sky_plot_map_write(out_path("nan4.png"), &m, NULL), SKY_OK);
    assert_no_temporaries();
}

static void test_map_logz(void **state)
{
    (void)state;
    sky_plot_map m = sample_map();
    for (int k = 0; k < MAP_NX * MAP_NY; k++) map_z[k] = pow(10.0, 4 * map_z[k]);  /* ~3 decades */
    map_z[0] = 0;            /* blank on a logarithmic scale */
    map_z[1] = -3;
    m.logz = 1;
    m.ncontours = 8;
    char *svg = write_map_svg("log.svg", &m);
    int ngrey;
    plot_area(svg, &ngrey);
    assert_int_equal(ngrey, 1 + 2);
    free(svg);
    assert_int_equal(sky_plot_map_write(out_path("log.png"), &m, NULL), SKY_OK);
    assert_png(out_path("log.png"));
    /* narrow: less than a decade, and a single contour allowed */
    m = sample_map();
    m.logz = 1;
    m.ncontours = 1;
    assert_int_equal(sky_plot_map_write(out_path("log2.png"), &m, NULL), SKY_OK);
    assert_no_temporaries();
}

/* The marker (its white inner disc) sits on the grid point of the smallest
 * value, and a text run (the "min ..." label) starts just beside it. */
static void assert_marker_at(const char *svg, double xv, double yv, double xlo, double xhi,
                             double ylo, double yhi)
{
    svg_box a = plot_area(svg, NULL), w[64];
    int n = svg_fills(svg, WHITE_FILL, w, 64), found = -1;
    for (int i = 0; i < n; i++) {
        double bw = w[i].x1 - w[i].x0, bh = w[i].y1 - w[i].y0;
        if (bw > U(6) && bw < U(16) && bh > U(6) && bh < U(16)) { assert_int_equal(found, -1); found = i; }
    }
    assert_true(found >= 0);
    double mx = 0.5 * (w[found].x0 + w[found].x1), my = 0.5 * (w[found].y0 + w[found].y1);
    double ex = a.x0 + (xv - xlo) / (xhi - xlo) * (a.x1 - a.x0);
    double ey = a.y1 - (yv - ylo) / (yhi - ylo) * (a.y1 - a.y0);       /* SVG y points down */
    assert_close(mx, ex, 0, 1.5);
    assert_close(my, ey, 0, 1.5);
    static svg_run runs[2000];
    int nr = svg_runs(svg, runs, 2000), label = 0;
    for (int i = 0; i < nr; i++)
        if (runs[i].n >= 10 && fabs(runs[i].y - my) < 14 &&
            ((runs[i].x0 > mx && runs[i].x0 < mx + 30) || (runs[i].xl < mx && runs[i].xl > mx - 45)))
            label = 1;
    assert_true(label);
}

static void test_map_min_marker(void **state)
{
    (void)state;
    sky_plot_map m = sample_map();
    char *svg = write_map_svg("min.svg", &m);
    double xlo = map_x[0] - 2.5, xhi = map_x[MAP_NX - 1] + 2.5;
    double ylo = map_y[0] - 0.025, yhi = map_y[MAP_NY - 1] + 0.025;
    assert_marker_at(svg, map_x[MAP_IMIN], map_y[MAP_JMIN], xlo, xhi, ylo, yhi);
    free(svg);
    /* near the right edge the label goes to the left; a NaN is not the minimum */
    m = sample_map();
    map_z[(MAP_NX - 1) * MAP_NY + 9] = -1;
    map_z[(MAP_NX - 2) * MAP_NY + 9] = NAN;
    m.zname = "a_w";
    svg = write_map_svg("min2.svg", &m);
    assert_marker_at(svg, map_x[MAP_NX - 1], map_y[9], xlo, xhi, ylo, yhi);
    free(svg);
    /* on a logarithmic scale values <= 0 do not count */
    m.logz = 1;
    svg = write_map_svg("min3.svg", &m);
    assert_marker_at(svg, map_x[MAP_IMIN], map_y[MAP_JMIN], xlo, xhi, ylo, yhi);
    free(svg);
    /* no marker asked for */
    m.mark_min = 0;
    svg = write_map_svg("min4.svg", &m);
    svg_box w[64];
    int n = svg_fills(svg, WHITE_FILL, w, 64);
    for (int i = 0; i < n; i++) assert_true(w[i].x1 - w[i].x0 > 16 || w[i].y1 - w[i].y0 > 16);
    free(svg);
}

#define LABEL_BOX_FILL "fill:rgb(100%,100%,100%);fill-opacity:0.8"   /* the min label's box (alpha 0.82) */

/* The min label's box lies wholly inside the frame wherever the minimum is:
 * at each corner of the grid and in its middle, on a wide page and on the
 * smallest (2.5 x 2 in), whose frame is too narrow for the label on either
 * side of the marker. */
static void test_map_min_label_inside(void **state)
{
    (void)state;
    const int corner[5][2] = {{0, 0}, {MAP_NX - 1, 0}, {0, MAP_NY - 1}, {MAP_NX - 1, MAP_NY - 1}, {MAP_NX / 2, MAP_NY / 2}};
    for (int q = 0; q < 10; q++) {
        sky_plot_map m = sample_map();
        map_z[corner[q % 5][0] * MAP_NY + corner[q % 5][1]] = 0.01;
        m.zname = "a_w";
        if (q >= 5) {
            sky_plot_page small = {2.5, 2.0, 150};
            assert_int_equal(sky_plot_set_page(&small, NULL), SKY_OK);
        }
        char name[32];
        snprintf(name, sizeof name, "corner%d.svg", q);
        char *svg = write_map_svg(name, &m);
        sky_plot_set_page(&legacy_page, NULL);
        svg_box a = plot_area(svg, NULL), b[8];
        int n = svg_fills(svg, LABEL_BOX_FILL, b, 8);
        assert_int_equal(n, 1);
        if (b[0].x0 < a.x0 - 0.01 || b[0].x1 > a.x1 + 0.01 || b[0].y0 < a.y0 - 0.01 || b[0].y1 > a.y1 + 0.01)
            fail_msg("case %d: the label box %g..%g x %g..%g leaves the frame %g..%g x %g..%g", q, b[0].x0,
                     b[0].x1, b[0].y0, b[0].y1, a.x0, a.x1, a.y0, a.y1);
        free(svg);
    }
}

/* Contour labels are whole inside the frame: no glyph run that starts in
 * the plot area reaches out of it (cut at the frame), also with contours
 * close along the top edge. */
static void test_map_contour_labels_inside(void **state)
{
    (void)state;
    for (int q = 0; q < 2; q++) {
        sky_plot_map m = sample_map();
        if (q == 1)   /* levels nearly parallel to the top edge, crowded there */
            for (int i = 0; i < MAP_NX; i++)
                for (int j = 0; j < MAP_NY; j++) map_z[i * MAP_NY + j] = exp(0.5 * j) + 0.01 * i;
        m.ncontours = 12;
        char *svg = write_map_svg(q ? "cl1.svg" : "cl0.svg", &m);
        svg_box a = plot_area(svg, NULL);
        static svg_run r[2000];
        int n = svg_runs(svg, r, 2000), inside = 0;
        for (int i = 0; i < n; i++) {
            if (!(r[i].x0 > a.x0 && r[i].x0 < a.x1 && r[i].y > a.y0 && r[i].y < a.y1)) continue;
            inside++;
            /* the glyphs: about 0.72 of 8.3 pt above the baseline, the last one's advance after it */
            if (r[i].y - 6 < a.y0 || r[i].xl + 5 > a.x1)
                fail_msg("case %d: text %s at %g..%g, baseline %g, is cut at the frame %g..%g x %g..%g", q,
                         r[i].glyphs, r[i].x0, r[i].xl, r[i].y, a.x0, a.x1, a.y0, a.y1);
        }
        assert_true(inside >= 3);          /* contour labels and the min label were found */
        free(svg);
    }
}

/* best_per 'x': the best y of each column, joined by a white-edged line
 * (here y = map_y[MAP_JMIN] in every column: a horizontal line from the
 * first column to the last); a best point on the grid's edge adds the note
 * line above the frame, which is then lower. */
static void test_map_best_per_column(void **state)
{
    (void)state;
    sky_plot_map m = sample_map();
    m.mark_min = 0;
    m.best_per = 'x';
    char *svg = write_map_svg("best.svg", &m);
    svg_box a = plot_area(svg, NULL);
    double xlo = map_x[0] - 2.5, xhi = map_x[MAP_NX - 1] + 2.5;
    double ylo = map_y[0] - 0.025, yhi = map_y[MAP_NY - 1] + 0.025;
    double ex0 = a.x0 + (map_x[0] - xlo) / (xhi - xlo) * (a.x1 - a.x0);
    double ex1 = a.x0 + (map_x[MAP_NX - 1] - xlo) / (xhi - xlo) * (a.x1 - a.x0);
    double ey = a.y1 - (map_y[MAP_JMIN] - ylo) / (yhi - ylo) * (a.y1 - a.y0);
    static svg_box w[4000];
    int n = svg_fills(svg, "stroke:rgb(100%,100%,100%)", w, 4000), found = 0;
    /* (svg_fills matches any style: here the white strokes) */
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < n; i++)
        if (fabs(w[i].y0 - ey) < 0.5 && fabs(w[i].y1 - ey) < 0.5) { found++; lo = fmin(lo, w[i].x0); hi = fmax(hi, w[i].x1); }
    assert_true(found >= 1);
    assert_close(lo, ex0, 0, 0.5);
    assert_close(hi, ex1, 0, 0.5);
    free(svg);
    double h_inner = a.y1 - a.y0;
    /* the best of every column on the bottom row: the note */
    for (int i = 0; i < MAP_NX; i++)
        for (int j = 0; j < MAP_NY; j++) map_z[i * MAP_NY + j] = 1 + j + 0.1 * i;
    svg = write_map_svg("best-edge.svg", &m);
    a = plot_area(svg, NULL);
    assert_true(a.y1 - a.y0 < h_inner - 5);
    free(svg);
    /* bad best_per */
    m.best_per = 'z';
    sky_error e;
    assert_int_equal(sky_plot_map_write(out_path("bad-best.png"), &m, &e), SKY_EINVAL);
    assert_non_null(strstr(e.msg, "best_per"));
}

/* sky_plot_set_page: the PNG is width*dpi x height*dpi pixels, a PDF page
 * width*72 x height*72 pt (MediaBox, rounded to whole points: PLplot's page
 * is in whole device units); the defaults are 6.4 x 4.8 in (stacked panels
 * 3 in each) at 150 dpi; bad values are refused and change nothing. */
static void test_page_size(void **state)
{
    (void)state;
    fill_data();
    sky_plot_series s[1] = {{fx, fy1, N, "a"}};
    sky_plot_panel p[2] = {simple_panel(s, 1), simple_panel(s, 1)};
    sky_error e;
    sky_plot_page pg = {3.5, 2.6, 300};
    assert_int_equal(sky_plot_set_page(&pg, &e), SKY_OK);
    const char *png = out_path("page.png"), *pdf = out_path("page.pdf");
    assert_int_equal(sky_plot_write(png, p, 1, &e), SKY_OK);
    size_t n = 0;
    unsigned char *b = slurp(png, &n);
    unsigned w = (unsigned)b[16] << 24 | (unsigned)b[17] << 16 | (unsigned)b[18] << 8 | b[19];
    free(b);
    assert_int_equal(w, 1050);
    assert_int_equal(png_height(png), 780);
    assert_int_equal(sky_plot_write(pdf, p, 2, &e), SKY_OK);   /* the page holds both panels */
    b = slurp(pdf, &n);
    assert_non_null(memmem(b, n, "/MediaBox [ 0 0 252 187 ]", 25));
    free(b);
    /* the defaults */
    assert_int_equal(sky_plot_set_page(NULL, &e), SKY_OK);
    sky_plot_page d1 = sky_plot_get_page(1), d2 = sky_plot_get_page(2);
    assert_true(d1.width_in == 6.4 && d1.height_in == 4.8 && d1.dpi == 150);
    assert_true(d2.width_in == 6.4 && d2.height_in == 6.0);
    assert_int_equal(sky_plot_write(png, p, 2, &e), SKY_OK);
    assert_int_equal(png_height(png), 900);
    assert_int_equal(sky_plot_write(pdf, p, 1, &e), SKY_OK);
    b = slurp(pdf, &n);
    assert_non_null(memmem(b, n, "/MediaBox [ 0 0 461 346 ]", 25));
    free(b);
    /* refused: nothing changes */
    const sky_plot_page bad[] = {{2.4, 3, 150}, {6, 1.9, 150}, {51, 3, 150}, {6, 3, 29}, {6, 3, NAN},
                                 {NAN, 3, 150}, {6, INFINITY, 150}, {0, 3, 150}, {40, 40, 600}, {-6, 3, 150}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(sky_plot_set_page(&bad[i], &e), SKY_EINVAL);
        assert_true(strlen(e.msg) > 10);
        sky_plot_page now = sky_plot_get_page(1);
        assert_true(now.width_in == 6.4 && now.height_in == 4.8 && now.dpi == 150);
    }
    assert_int_equal(sky_plot_set_page(&legacy_page, &e), SKY_OK);
}

static void test_map_twice(void **state)
{
    (void)state;
    sky_plot_map m = sample_map();
    const char *a = out_path("twice.png"), *b = out_path("twice.svg");
    for (int k = 0; k < 2; k++) {
        assert_int_equal(sky_plot_map_write(a, &m, NULL), SKY_OK);
        assert_int_equal(sky_plot_map_write(b, &m, NULL), SKY_OK);
        assert_png(a);
    }
    size_t n1, n2;
    unsigned char *s1 = slurp(a, &n1);
    assert_int_equal(sky_plot_map_write(a, &m, NULL), SKY_OK);
    unsigned char *s2 = slurp(a, &n2);
    assert_int_equal(n1, n2);                 /* the same figure each time */
    assert_memory_equal(s1, s2, n1);
    free(s1); free(s2);
    /* a line plot after a map is unaffected (colour maps, contour labels) */
    double x[3] = {1, 2, 3}, y[3] = {1, 4, 9};
    sky_plot_series s = {x, y, 3, "y"};
    sky_plot_panel p = {"x [m]", "y [m]", NULL, 0, 0, NAN, NAN, NAN, NAN, &s, 1, 0, 0};
    assert_int_equal(sky_plot_write(out_path("after.png"), &p, 1, NULL), SKY_OK);
    assert_png(out_path("after.png"));
    assert_no_temporaries();
}

int main(void)
{
    const char *child = getenv("SKY_PLOT_TEST_CHILD");
    if (child) return child_main(child);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_written),
        cmocka_unit_test(test_svg_written),
        cmocka_unit_test(test_pdf_written),
        cmocka_unit_test(test_extension_case_insensitive),
        cmocka_unit_test(test_file_mode_normal),
        cmocka_unit_test(test_figures_in_sequence),
        cmocka_unit_test(test_unknown_extension),
        cmocka_unit_test(test_missing_directory),
        cmocka_unit_test(test_nan_and_nonpositive_render),
        cmocka_unit_test(test_no_finite_point),
        cmocka_unit_test(test_invalid_arguments),
        cmocka_unit_test(test_existing_file_kept_on_failure),
        cmocka_unit_test(test_awkward_data_renders),
        cmocka_unit_test(test_breaks_split_the_line),
        cmocka_unit_test(test_limits_clip),
        cmocka_unit_test(test_narrow_range_labels_differ),
        cmocka_unit_test(test_extreme_magnitudes_labelled),
        cmocka_unit_test(test_tick_spacing_honoured),
        cmocka_unit_test(test_tick_spacing_invalid),
        cmocka_unit_test(test_log_axes_decade_labels),
        cmocka_unit_test(test_legend_avoids_data),
        cmocka_unit_test(test_target_not_regular_file),
        cmocka_unit_test(test_odd_file_names),
        cmocka_unit_test(test_many_panels),
        cmocka_unit_test(test_target_is_directory),
        cmocka_unit_test(test_write_error_detected),
        cmocka_unit_test(test_plplot_fatal_error_is_eplot),
        cmocka_unit_test(test_silent),
        cmocka_unit_test(test_no_fd_leak),
        cmocka_unit_test(test_map_png_svg_written),
        cmocka_unit_test(test_map_bad_input_refused),
        cmocka_unit_test(test_map_nan_cells),
        cmocka_unit_test(test_map_logz),
        cmocka_unit_test(test_map_min_marker),
        cmocka_unit_test(test_map_min_label_inside),
        cmocka_unit_test(test_map_contour_labels_inside),
        cmocka_unit_test(test_map_best_per_column),
        cmocka_unit_test(test_page_size),
        cmocka_unit_test(test_legend_not_repeated),
        cmocka_unit_test(test_map_twice),
    };
    return cmocka_run_group_tests(tests, setup_dir, teardown_dir);
}

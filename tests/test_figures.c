/* Tests of the figures the program draws (every command with --plot, and
 * paper): the page size that --figsize and --dpi ask for (PNG pixels, PDF
 * MediaBox), the text sizes on a PDF page, and that nothing is cut off at
 * the page's edges (the PNG read back with libpng: the pixels of a band
 * along the border are all background), at the default size and at a
 * 3.5 x 2.6 in journal column. */
#include "testutil.h"
#include <png.h>
#include <zlib.h>

TU_SCRATCH_GROUP("figures")

/* The PNG at path as 8-bit RGB (caller frees *px); 0 on success. */
static int read_png(const char *path, unsigned *w, unsigned *h, unsigned char **px)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) return -1;
    img.format = PNG_FORMAT_RGB;
    *px = malloc(PNG_IMAGE_SIZE(img));
    if (!*px || !png_image_finish_read(&img, NULL, *px, 0, NULL)) {
        free(*px);
        png_image_free(&img);
        return -1;
    }
    *w = img.width;
    *h = img.height;
    return 0;
}

/* Pixels that are not the white background in the band of `band` pixels
 * along the four edges; the first one's position into *fx, *fy. */
static size_t edge_ink(const unsigned char *px, unsigned w, unsigned h, unsigned band, unsigned *fx, unsigned *fy)
{
    size_t n = 0;
    for (unsigned y = 0; y < h; y++)
        for (unsigned x = 0; x < w; x++) {
            if (x >= band && x < w - band && y >= band && y < h - band) continue;
            const unsigned char *p = px + 3 * ((size_t)y * w + x);
            if (p[0] < 250 || p[1] < 250 || p[2] < 250) {   /* antialiasing of white on white: 255 */
                if (n++ == 0) { *fx = x; *fy = y; }
            }
        }
    return n;
}

/* Non-background pixels anywhere: the figure is not empty. */
static size_t ink(const unsigned char *px, unsigned w, unsigned h)
{
    size_t n = 0;
    for (size_t k = 0; k < (size_t)w * h; k++)
        n += px[3 * k] < 250 || px[3 * k + 1] < 250 || px[3 * k + 2] < 250;
    return n;
}

static void check_png(const char *path, unsigned want_w, unsigned want_h, unsigned band)
{
    unsigned w = 0, h = 0, fx = 0, fy = 0;
    unsigned char *px = NULL;
    if (read_png(path, &w, &h, &px)) fail_msg("cannot read the PNG %s", path);
    if (w != want_w || h != want_h) fail_msg("%s is %u x %u px, expected %u x %u", path, w, h, want_w, want_h);
    assert_true(ink(px, w, h) > (size_t)w * h / 100);
    size_t n = edge_ink(px, w, h, band, &fx, &fy);
    if (n) fail_msg("%s: %zu drawn pixels within %u px of the page's edge (first at x %u, y %u): "
                    "something is cut off", path, n, band, fx, fy);
    free(px);
}

static char p_csv[300], sim_csv[300];
static char *run_svg(const char *args, const char *name);

/* Inputs for the commands that read files: a profile and a simulated ride. */
static void make_inputs(void)
{
    char args[800];
    snprintf(p_csv, sizeof p_csv, "%s/p.csv", dir);
    snprintf(sim_csv, sizeof sim_csv, "%s/sim.csv", dir);
    snprintf(args, sizeof args, "track --spectrum ore-low-crosslevel --length 2000 --dx 0.25 --seed 3 -o %s", p_csv);
    free(tu_run_ok(args));
    snprintf(args, sizeof args, "simulate --track %s --axle-spacing 0 --bogie-spacing 0 -o %s", p_csv, sim_csv);
    free(tu_run_ok(args));
}

/* Every figure: the command (FILE: its --plot file), and its panels. */
typedef struct figure { const char *name, *args; int panels; } figure;

static const figure figures[] = {
    {"resonance", "resonance --points 400 --plot FILE", 1},
    {"resonance-vehicle", "resonance --points 400 --mass 8000 --inertia 15000 --lc 2.4 --plot FILE", 1},
    {"freqresp", "freqresp --log --fmin 0.01 --fmax 100 --points 400 --plot FILE", 2},
    {"simulate", "simulate --duration 5 --plot FILE", 2},
    {"simtrack", "simulate --track P --axle-spacing 0 --bogie-spacing 0 --plot FILE", 2},
    {"spectrum", "spectrum show ore-low-crosslevel --plot FILE", 1},
    {"psd", "psd P --nperseg 1024 --plot FILE", 1},
    {"rms", "rms --spectrum ore-low-crosslevel --speeds 10:100:10 --periodic --plot FILE", 1},
    {"map1", "map --speeds 10:100:10 --spectrum ore-low-crosslevel --quiet --plot FILE", 1},
    {"map-speed", "map --speeds 10:100:10 --vary b=0.05:0.6:12 --spectrum ore-low-crosslevel --periodic --quiet --plot FILE", 1},
    {"map-design", "map --speeds 50:50:1 --vary b=0.05:0.6:12 --vary damping=0.05:0.5:10 --spectrum ore-low-crosslevel --quiet --plot FILE", 1},
    {"map-slice", "map --speeds 10:100:30 --vary b=0.05:0.6:6 --vary damping=0.05:0.5:4 --spectrum ore-low-crosslevel --quiet --slice speed=40 --plot FILE", 1},
    {"weighting", "weighting --name wd --log --fmin 0.1 --fmax 400 --points 400 --plot FILE", 2},
    {"comfort", "comfort S --plot FILE", 1},
    {"csd", "csd S --x beta --y ay --nperseg 1024 --plot FILE", 2},
    {"tfestimate", "tfestimate S --input beta --output ay --model beta:acc --nperseg 4096 --plot FILE", 2},
};

/* args with FILE, P and S replaced by out, the profile and the ride. */
static void expand(const char *args, const char *out, const char *extra, char *buf, size_t cap)
{
    size_t n = 0;
    for (const char *a = args; *a && n + 1 < cap;) {
        const char *rep = NULL;
        size_t skip = 1;
        if (strncmp(a, "FILE", 4) == 0) { rep = out; skip = 4; }
        else if (a[0] == 'P' && (a[1] == ' ' || !a[1]) && a[-1] == ' ') rep = p_csv;
        else if (a[0] == 'S' && (a[1] == ' ' || !a[1]) && a[-1] == ' ') rep = sim_csv;
        if (rep) { n += (size_t)snprintf(buf + n, cap - n, "%s", rep); a += skip; }
        else buf[n++] = *a++;
    }
    buf[n] = '\0';
    snprintf(buf + n, cap - n, " -o /dev/null %s", extra);
}

/* Every figure at the default size (6.4 x 4.8 in, two panels 6.4 x 6 in)
 * and at 3.5 x 2.6 in, 150 dpi: W*150 x H*150 px, nothing within 0.02 in
 * (3 px) of the page's edge. */
static void every_figure_fits_its_page(void **state)
{
    (void)state;
    make_inputs();
    char out[400], args[2000];
    for (size_t i = 0; i < sizeof figures / sizeof figures[0]; i++) {
        const figure *f = &figures[i];
        snprintf(out, sizeof out, "%s/%s.png", dir, f->name);
        expand(f->args, out, "", args, sizeof args);
        free(tu_run_ok(args));
        check_png(out, 960, f->panels == 1 ? 720 : 900, 3);
        snprintf(out, sizeof out, "%s/%s-small.png", dir, f->name);
        expand(f->args, out, "--figsize 3.5,2.6", args, sizeof args);
        free(tu_run_ok(args));
        check_png(out, 525, 390, 3);
    }
    /* paper's two figures, in its --outdir, take the size too */
    snprintf(args, sizeof args, "paper --outdir %s/paper --figsize 3.5,2.6 --dpi 200", dir);
    free(tu_run_ok(args));
    snprintf(out, sizeof out, "%s/paper/fig4-resonance.png", dir);
    check_png(out, 700, 520, 4);
    snprintf(out, sizeof out, "%s/paper/fig5-simulation.png", dir);
    check_png(out, 700, 520, 4);
}

/* --dpi N: W*N x H*N pixels, rounded; the same drawing (the border band
 * scaled). */
static void dpi_sets_the_pixels(void **state)
{
    (void)state;
    char out[400], args[800];
    snprintf(out, sizeof out, "%s/r300.png", dir);
    snprintf(args, sizeof args, "resonance --points 200 --plot %s --figsize 3.3,2.5 --dpi 300 -o /dev/null", out);
    free(tu_run_ok(args));
    check_png(out, 990, 750, 6);
    snprintf(args, sizeof args, "resonance --points 200 --plot %s --figsize 7.1,3 --dpi 96 -o /dev/null", out);
    free(tu_run_ok(args));
    check_png(out, 682, 288, 2);      /* 7.1 * 96 = 681.6 */
    /* an SVG page of W*72 x H*72 pt, whatever --dpi says */
    char *svg = run_svg("resonance --points 200 --figsize 3.5,2.6 --dpi 300", "page.svg");
    assert_non_null(strstr(svg, "width=\"252pt\" height=\"187pt\" viewBox=\"0 0 252 187\""));
    free(svg);
}

/* The decompressed content streams of a PDF, concatenated (caller frees). */
static char *pdf_text(const unsigned char *pdf, size_t n)
{
    size_t cap = 1 << 22, len = 0;
    char *all = calloc(1, cap);
    for (size_t i = 0; i + 7 < n; i++) {
        if (memcmp(pdf + i, "stream", 6) != 0 || (i > 2 && memcmp(pdf + i - 3, "end", 3) == 0)) continue;
        size_t s = i + 6;
        if (pdf[s] == '\r') s++;
        if (pdf[s] == '\n') s++;
        uLongf got = (uLongf)(cap - len - 1);
        size_t e = s;
        while (e + 9 < n && memcmp(pdf + e, "endstream", 9) != 0) e++;
        if (uncompress((Bytef *)all + len, &got, pdf + s, (uLong)(e - s)) == Z_OK) len += got;
        i = e;
    }
    all[len] = '\0';
    return all;
}

/* --figsize W,H on a PDF: a MediaBox of W*72 x H*72 pt (rounded), and every
 * text run at 8 to 11 pt (cairo: "S 0 0 -S x y Tm" per run, rotated "0 S S 0";
 * superscripts are
 * 3/4 of their line's size). */
static void pdf_page_and_text_sizes(void **state)
{
    (void)state;
    const char *cmds[] = {"resonance --points 300", "freqresp --log --fmin 0.01 --fmax 100 --points 300",
                          "map --speeds 10:100:10 --vary b=0.05:0.6:8 --spectrum ore-low-crosslevel --quiet"};
    const char *sizes[] = {"", "--figsize 3.5,2.6"};
    const int mw[] = {461, 252}, mh1[] = {346, 187}, mh2[] = {432, 187};
    for (int c = 0; c < 3; c++)
        for (int z = 0; z < 2; z++) {
            char out[400], args[800];
            snprintf(out, sizeof out, "%s/t%d%d.pdf", dir, c, z);
            snprintf(args, sizeof args, "%s --plot %s -o /dev/null %s", cmds[c], out, sizes[z]);
            free(tu_run_ok(args));
            size_t n = 0;
            FILE *f = fopen(out, "rb");
            assert_non_null(f);
            unsigned char *b = malloc(1 << 22);
            n = fread(b, 1, (1 << 22) - 1, f);
            fclose(f);
            b[n] = '\0';
            char want[64];
            snprintf(want, sizeof want, "/MediaBox [ 0 0 %d %d ]", mw[z], c == 1 ? mh2[z] : mh1[z]);
            if (!memmem(b, n, want, strlen(want))) fail_msg("%s: no %s", out, want);
            char *t = pdf_text(b, n);
            int runs = 0;
            for (char *q = strstr(t, " Tm"); q; q = strstr(q + 1, " Tm")) {
                char *s = q;            /* back over "a b c d x y" to a */
                for (int k = 0; k < 6 && s > t; k++) {
                    while (s > t && s[-1] == ' ') s--;
                    while (s > t && s[-1] != ' ' && s[-1] != '\n') s--;
                }
                char *e;
                double a0 = strtod(s, &e), b0 = strtod(e, NULL);
                double a = sqrt(a0 * a0 + b0 * b0);      /* rotated text: 0 -S S 0 */
                runs++;
                if (!((a >= 8 - 1e-6 && a <= 11 + 1e-6) || (a / 0.75 >= 8 - 1e-6 && a / 0.75 <= 11 + 1e-6)))
                    fail_msg("%s: text at %g pt (wanted 8 to 11 pt)", out, a);
            }
            if (runs < 6) fail_msg("%s: only %d text runs found", out, runs);
            free(t);
            free(b);
        }
}

/* ---------------------------------------------------- reading cairo's SVG */

/* The stroked paths of a colour (cairo: style="...stroke:rgb(R%,G%,B%)...")
 * and their points' bounding boxes; n paths, at most max. */
typedef struct svg_box { double x0, x1, y0, y1; int npts; double fx, fy, lx, ly; } svg_box;

static int svg_paths(const char *svg, const char *stroke, svg_box *out, int max)
{
    int n = 0;
    for (const char *p = strstr(svg, "<path "); p && n < max; p = strstr(p + 1, "<path ")) {
        const char *end = strchr(p, '>'), *d = strstr(p, " d=\""), *st = strstr(p, stroke);
        if (!end || !d || d > end || !st || st > end) continue;
        svg_box b = {INFINITY, -INFINITY, INFINITY, -INFINITY, 0, 0, 0, 0, 0};
        int k = 0;
        for (const char *q = d + 4; q < end && *q != '"';) {
            if ((*q >= '0' && *q <= '9') || *q == '-' || *q == '.') {
                char *e;
                double v = strtod(q, &e);
                if (k++ % 2 == 0) { b.x0 = fmin(b.x0, v); b.x1 = fmax(b.x1, v); b.npts++; b.lx = v; if (k == 1) b.fx = v; }
                else { b.y0 = fmin(b.y0, v); b.y1 = fmax(b.y1, v); b.ly = v; if (k == 2) b.fy = v; }
                q = e;
            } else {
                q++;
            }
        }
        out[n++] = b;
    }
    return n;
}

#define BLUE "stroke:rgb(0%,44.705882%,69.803922%)"        /* series 0 (Okabe-Ito blue) */
#define VERMILLION "stroke:rgb(83.529412%,36.862745%,0%)"  /* series 1 */
#define BLACK "stroke:rgb(0%,0%,0%)"                       /* frame and ticks */

static char *run_svg(const char *args, const char *name)
{
    char out[400], cmd[1200];
    snprintf(out, sizeof out, "%s/%s", dir, name);
    snprintf(cmd, sizeof cmd, "%s --plot %s -o /dev/null", args, out);
    free(tu_run_ok(cmd));
    FILE *f = fopen(out, "rb");
    assert_non_null(f);
    char *b = calloc(1, 1 << 24);
    size_t n = fread(b, 1, (1 << 24) - 1, f);
    b[n] = '\0';
    fclose(f);
    return b;
}

/* The frame: the bounding box of the black strokes. */
static svg_box frame_of(const char *svg)
{
    static svg_box b[4000];
    svg_box f = {INFINITY, -INFINITY, INFINITY, -INFINITY, 0, 0, 0, 0, 0};
    int n = svg_paths(svg, BLACK, b, 4000);
    for (int i = 0; i < n; i++) {
        f.x0 = fmin(f.x0, b[i].x0); f.x1 = fmax(f.x1, b[i].x1);
        f.y0 = fmin(f.y0, b[i].y0); f.y1 = fmax(f.y1, b[i].y1);
    }
    return f;
}

/* resonance with vehicle options: the vehicle's own ratio J_C/(J_C + m l_c^2)
 * as a last column vehicle_ratio_R of eq. (6), (1 - r eta^2)/(1 - eta^2);
 * without them (nor --config) the columns of the default diagram only. */
static void resonance_vehicle_column(void **state)
{
    (void)state;
    char *plain = tu_run_ok("resonance --points 5 --eta-max 4");
    assert_null(strstr(plain, "vehicle"));
    assert_memory_equal(plain, "eta,ratio_0,ratio_0.1,ratio_0.242,ratio_0.3333333333,ratio_0.5,ratio_0.75,ratio_1\n", 82);
    char *veh = tu_run_ok("resonance --points 5 --eta-max 4 --mass 8000 --inertia 15000 --lc 2.4");
    double r = 15000.0 / (15000.0 + 8000.0 * 2.4 * 2.4);
    char head[200];
    snprintf(head, sizeof head, "%.*s,vehicle_ratio_%.10g\n", (int)strcspn(plain, "\n"), plain, r);
    assert_memory_equal(veh, head, strlen(head));
    /* the other columns as before; the new one is eq. (6) at r */
    const char *pl = strchr(plain, '\n') + 1, *vl = strchr(veh, '\n') + 1;
    for (int row = 0; row < 5; row++) {
        size_t n = strcspn(pl, "\n");
        assert_memory_equal(vl, pl, n);
        assert_int_equal(vl[n], ',');
        double eta = row, want = eta == 1 ? INFINITY : (1 - r * eta * eta) / (1 - eta * eta);
        double got = strtod(vl + n + 1, NULL);
        if (isinf(want)) assert_true(isinf(got));
        else assert_close(got, want, 1e-11, 0);   /* 12 significant digits printed */
        pl += n + 1;
        vl = strchr(vl, '\n') + 1;
    }
    free(plain);
    free(veh);
    /* a --config file describes a vehicle too */
    char cfg[300], args[600];
    snprintf(cfg, sizeof cfg, "%s/v.ini", dir);
    FILE *f = fopen(cfg, "w");
    fputs("mass = 8000\ninertia = 15000\nlc = 2.4\n", f);
    fclose(f);
    snprintf(args, sizeof args, "resonance --points 3 --config %s", cfg);
    char *c = tu_run_ok(args);
    assert_non_null(strstr(c, ",vehicle_ratio_0.2455795678\n"));
    free(c);
}

/* --plot with a vehicle: a vertical line at its operating eta = Omega/omega0,
 * Omega = 2 pi v / l, omega0^2 = m g l_c / J_B (docs/model.md), at --speed. */
static void resonance_vehicle_marked(void **state)
{
    (void)state;
    char *svg = run_svg("resonance --points 400 --mass 8000 --inertia 15000 --lc 2.4 --speed 40", "rv.svg");
    double JB = 15000.0 + 8000.0 * 2.4 * 2.4, w0 = sqrt(8000.0 * 9.81 * 2.4 / JB);
    double eta = 2 * M_PI * (40 / 3.6) / 2.0 / w0;          /* ~19.8, inside 0..30 */
    /* PLplot draws the (dashed) line as short vertical segments, all at one x */
    static svg_box b[4000];
    svg_box f = frame_of(svg);
    int n = svg_paths(svg, VERMILLION, b, 4000);
    double along = 0, want = f.x0 + eta / 30.0 * (f.x1 - f.x0);
    for (int i = 0; i < n; i++)
        if (b[i].npts == 2 && b[i].x1 - b[i].x0 < 0.01 && b[i].y1 - b[i].y0 > 0.5 && fabs(b[i].x0 - want) < 0.5)
            along += b[i].y1 - b[i].y0;                     /* within half a point of eta */
    assert_true(along > 0.4 * (f.y1 - f.y0));             /* dashes: about half the frame's height */
    free(svg);
    svg = run_svg("resonance --points 400", "r.svg");       /* no vehicle: no such line */
    f = frame_of(svg);
    n = svg_paths(svg, VERMILLION, b, 4000);
    along = 0;
    for (int i = 0; i < n; i++)
        if (b[i].npts == 2 && b[i].x1 - b[i].x0 < 0.01 && fabs(b[i].x0 - want) < 0.5) along += b[i].y1 - b[i].y0;
    assert_true(along < 0.05 * (f.y1 - f.y0));
    free(svg);
}

/* The Bode phase is unwrapped: one unbroken line, no jump from -180 to 180
 * degrees (freqresp's acceleration passes the resonance near 0.29 Hz). */
static void bode_phase_unwrapped(void **state)
{
    (void)state;
    char *svg = run_svg("freqresp --points 1000", "f.svg");
    static svg_box b[400];
    int n = svg_paths(svg, BLUE, b, 400), breaks = 0;
    /* cairo writes a long line as several paths, each starting where the
     * last ended; a break in the line is a path that starts elsewhere */
    for (int i = 1; i < n; i++) breaks += hypot(b[i].fx - b[i - 1].lx, b[i].fy - b[i - 1].ly) > 0.01;
    assert_true(n >= 2);
    assert_int_equal(breaks, 1);            /* only from the magnitude's line to the phase's */
    free(svg);
    char *csv = tu_run_ok("freqresp --points 1000");   /* the CSV keeps the principal value */
    assert_non_null(strstr(csv, ",180\n") ? csv : strstr(csv, ",-1"));
    free(csv);
}

/* --title TEXT replaces the title ("" removes it; the frame grows), and a
 * title too long for one line is wrapped (the frame shrinks), not shrunk. */
static void title_option(void **state)
{
    (void)state;
    char *a = run_svg("resonance --points 200", "t0.svg");
    char *b = run_svg("resonance --points 200 --title ''", "t1.svg");
    char *c = run_svg("resonance --points 200 --title 'A title that is long enough to need three lines on a "
                      "page of three and a half inches, as a caption would be in a journal'", "t2.svg");
    char *d = run_svg("resonance --points 200 --figsize 3.5,2.6 --title 'A title that is long enough to need "
                      "three lines on a page of three and a half inches, as a caption would be in a journal'", "t3.svg");
    svg_box fa = frame_of(a), fb = frame_of(b), fc = frame_of(c), fd = frame_of(d);
    assert_true(fb.y1 - fb.y0 > fa.y1 - fa.y0 + 10);       /* no title line: ~ 2 lines of room more */
    assert_true(fc.y1 - fc.y0 < fa.y1 - fa.y0 + 1);
    assert_true(fd.y1 - fd.y0 < 0.6 * 187);                 /* several lines above it at 3.5 x 2.6 */
    free(a); free(b); free(c); free(d);
}

/* map --slice NAME=VALUE: the figure of a 3-axis grid's plane is the figure
 * of the 2-axis grid of that plane (the same file, byte for byte: caption,
 * values, marks). */
static void map_slice_is_the_plane(void **state)
{
    (void)state;
    const char *grid = "map --speeds 10:100:30 --vary b=0.05:0.6:6 --spectrum ore-low-crosslevel --quiet";
    char a[600], b[600];
    snprintf(a, sizeof a, "%s --vary damping=0.05:0.5:4 --slice damping=0.35", grid);
    snprintf(b, sizeof b, "%s --damping 0.35", grid);
    char *sa = run_svg(a, "sa.svg"), *sb = run_svg(b, "sb.svg");
    assert_true(strlen(sa) > 10000);
    assert_string_equal(sa, sb);
    free(sa); free(sb);
    snprintf(a, sizeof a, "%s --vary damping=0.05:0.5:4 --slice speed=70", grid);
    snprintf(b, sizeof b, "map --speeds 70:70:1 --vary b=0.05:0.6:6 --vary damping=0.05:0.5:4 "
             "--spectrum ore-low-crosslevel --quiet");
    sa = run_svg(a, "sc.svg");
    sb = run_svg(b, "sd.svg");
    assert_string_equal(sa, sb);
    free(sa); free(sb);
    /* two slices of a 4-axis grid */
    snprintf(a, sizeof a, "%s --vary damping=0.05:0.5:4 --vary mass=4000:6000:2 --slice damping=0.2,mass=6000", grid);
    snprintf(b, sizeof b, "%s --damping 0.2 --mass 6000", grid);
    sa = run_svg(a, "se.svg");
    sb = run_svg(b, "sf.svg");
    assert_string_equal(sa, sb);
    free(sa); free(sb);
}

/* With speed on an axis the heat map marks the best design per speed (a
 * white-edged line), not one best point; without, the best point (a ringed
 * dot: a small white disc) and no line. */
static void map_best_marks(void **state)
{
    (void)state;
    static svg_box b[4000];
    char *sv = run_svg("map --speeds 10:100:10 --vary b=0.05:0.6:8 --spectrum ore-low-crosslevel --quiet", "bs.svg");
    int n = svg_paths(sv, "stroke:rgb(100%,100%,100%);stroke-opacity:1;", b, 4000), lines = 0;
    for (int i = 0; i < n; i++) lines += b[i].npts >= 2 && b[i].x1 - b[i].x0 > 20;
    assert_true(lines >= 1);
    free(sv);
    char *sd = run_svg("map --speeds 50:50:1 --vary b=0.05:0.6:8 --vary damping=0.1:0.5:5 --spectrum "
                       "ore-low-crosslevel --quiet", "bd.svg");
    n = svg_paths(sd, "stroke:rgb(100%,100%,100%);stroke-opacity:1;", b, 4000);
    lines = 0;
    for (int i = 0; i < n; i++) lines += b[i].npts >= 2 && b[i].x1 - b[i].x0 > 20;
    assert_int_equal(lines, 0);
    assert_non_null(strstr(sd, "fill:rgb(100%,100%,100%);fill-opacity:0.8"));   /* the min label's box */
    free(sd);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_figure_fits_its_page),
        cmocka_unit_test(dpi_sets_the_pixels),
        cmocka_unit_test(pdf_page_and_text_sizes),
        cmocka_unit_test(resonance_vehicle_column),
        cmocka_unit_test(resonance_vehicle_marked),
        cmocka_unit_test(bode_phase_unwrapped),
        cmocka_unit_test(title_option),
        cmocka_unit_test(map_slice_is_the_plane),
        cmocka_unit_test(map_best_marks),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

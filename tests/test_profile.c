/* Track profile CSV reader: good files (units, CRLF, BOM, comments, long
 * lines) and every malformed case, each with its code, file and line. */
#include "testutil.h"
#include "../src/internal.h"   /* sky_fault_arm: the allocation-failure hook */
#include "skytrain/profile.h"
#include <fcntl.h>
#include <time.h>

static sky_profile *read_ok(const char *text)
{
    char *path = tu_write_temp(text, ".csv");
    sky_profile *p = NULL;
    sky_error e;
    sky_error_clear(&e);
    int rc = sky_profile_read(path, &p, &e);
    if (rc != SKY_OK) fail_msg("read failed (%d): %s", rc, e.msg);
    unlink(path);
    free(path);
    assert_non_null(p);
    return p;
}

/* Reading `text` fails with `code`; the message names the file and line
 * (as "FILE:LINE:") and contains `what` (if not NULL). */
static void expect_error(const char *text, int code, size_t line, const char *what)
{
    char *path = tu_write_temp(text, ".csv");
    sky_profile *p = (sky_profile *)&p;   /* must come back NULL */
    sky_error e;
    sky_error_clear(&e);
    int rc = sky_profile_read(path, &p, &e);
    if (rc != code) fail_msg("expected code %d, got %d (%s) for:\n%s", code, rc, e.msg, text);
    assert_null(p);
    assert_int_equal(e.code, code);
    char want[600];
    snprintf(want, sizeof want, "%s:%zu:", path, line);
    if (!strstr(e.msg, want)) fail_msg("message '%s' does not name '%s'", e.msg, want);
    if (what && !strstr(e.msg, what)) fail_msg("message '%s' does not contain '%s'", e.msg, what);
    unlink(path);
    free(path);
}

/* Values are decimal text converted once (v or v/1000): compare to that
 * conversion exactly. */
static void units_m_mm(void **state)
{
    (void)state;
    sky_profile *p = read_ok("x_m,left_m,right_mm\n"
                             "0,0.001,1\n"
                             "0.25,0.002,2.5\n"
                             "0.5,-0.003,-3\n");
    assert_int_equal(p->n, 3);
    assert_int_equal(p->ncols, 2);
    assert_string_equal(p->names[0], "left");
    assert_string_equal(p->names[1], "right");
    assert_true(p->x0 == 0.0);
    assert_true(p->dx == 0.25);
    assert_true(p->data[0] == 0.001 && p->data[1] == 0.002 && p->data[2] == -0.003);
    assert_true(p->data[3] == 1.0 / 1000 && p->data[4] == 2.5 / 1000 && p->data[5] == -3.0 / 1000);
    assert_int_equal(sky_profile_column(p, "left"), 0);
    assert_int_equal(sky_profile_column(p, "right"), 1);
    assert_int_equal(sky_profile_column(p, "right_mm"), -1);
    assert_int_equal(sky_profile_column(p, "centre"), -1);
    assert_int_equal(sky_profile_column(p, NULL), -1);
    assert_int_equal(sky_profile_column(NULL, "left"), -1);
    sky_profile_destroy(p);
    sky_profile_destroy(NULL);

    /* bracketed units, spaces, quotes; distance given in mm */
    p = read_ok("\"distance (mm)\", crosslevel [m] ,gauge (mm),align(m),\"vert [mm]\",twist [mm] left\n"
                "1000, 1e-3 ,  2 ,3,4,5\n"
                "1250,2e-3,3,4,5,6\n");
    assert_int_equal(p->ncols, 5);
    assert_string_equal(p->names[0], "crosslevel");
    assert_string_equal(p->names[1], "gauge");
    assert_string_equal(p->names[2], "align");
    assert_string_equal(p->names[3], "vert");
    assert_string_equal(p->names[4], "twist left");
    assert_true(p->x0 == 1.0 && p->dx == 0.25);
    assert_true(p->data[0 * 2] == 1e-3 && p->data[1 * 2] == 2.0 / 1000 && p->data[2 * 2] == 3.0);
    assert_true(p->data[3 * 2 + 1] == 5.0 / 1000);
    sky_profile_destroy(p);
}

static void crlf_bom_comments(void **state)
{
    (void)state;
    sky_profile *p = read_ok("\xEF\xBB\xBF# measured 2024-05-01, trolley 3\r\n"
                             "\r\n"
                             "x [m],left_mm,right_mm\r\n"
                             "# first row\r\n"
                             "10.0,1,2\r\n"
                             "   \r\n"
                             "10.5 , 1.5 , 2.5\r\n"
                             "  # indented comment\r\n"
                             "11.0,\t2,3\r\n"
                             "# end\r\n");
    assert_int_equal(p->n, 3);
    assert_int_equal(p->ncols, 2);
    assert_string_equal(p->names[0], "left");
    assert_true(p->x0 == 10.0 && p->dx == 0.5);
    assert_true(p->data[2] == 2.0 / 1000 && p->data[5] == 3.0 / 1000);
    sky_profile_destroy(p);

    /* BOM directly before the header, no final newline, underflow is zero */
    p = read_ok("\xEF\xBB\xBFx_m,a_m\n0,1e-400\n1,2");
    assert_int_equal(p->n, 2);
    assert_string_equal(p->names[0], "a");
    assert_true(p->data[0] == 0.0 && p->data[1] == 2.0);
    sky_profile_destroy(p);
}

/* Lines far longer than any fixed buffer: 3000 columns, and one field
 * padded with 100000 blanks. */
static void long_lines(void **state)
{
    (void)state;
    const int ncol = 3000, nrow = 4;
    size_t cap = 64 * (size_t)ncol * (nrow + 1) + 200000;
    char *text = malloc(cap), *q = text;
    q += sprintf(q, "x_m");
    for (int c = 0; c < ncol; c++) q += sprintf(q, ",c%d_mm", c);
    *q++ = '\n';
    for (int r = 0; r < nrow; r++) {
        q += sprintf(q, "%d", r);
        for (int c = 0; c < ncol; c++) q += sprintf(q, ",%d", r * ncol + c);
        *q++ = '\n';
    }
    q += sprintf(q, "%d", nrow);
    memset(q, ' ', 100000);
    q += 100000;
    for (int c = 0; c < ncol; c++) q += sprintf(q, ",%d", c);
    *q++ = '\n';
    *q = '\0';
    sky_profile *p = read_ok(text);
    assert_int_equal(p->n, nrow + 1);
    assert_int_equal(p->ncols, ncol);
    assert_string_equal(p->names[ncol - 1], "c2999");
    assert_true(p->data[(size_t)(ncol - 1) * p->n + 2] == (2.0 * ncol + ncol - 1) / 1000);
    assert_true(p->dx == 1.0);
    sky_profile_destroy(p);
    free(text);
}

/* Print rounding: x = k·0.1 written with %.17g or with 6 decimals is uniform
 * to far better than 1e-6 of the step; a row 1e-7 of a step off the grid is
 * on it (taken as written); further off is jitter, resampled
 * (jitter_resampled), beyond a quarter step an error (malformed). */
static void spacing_tolerance(void **state)
{
    (void)state;
    char text[8192], *q = text;
    q += sprintf(q, "x_m,z_mm\n");
    for (int k = 0; k < 200; k++) q += sprintf(q, "%.17g,%d\n", 1e3 + k * 0.1, k);
    sky_profile *p = read_ok(text);
    assert_int_equal(p->n, 200);
    assert_close(p->dx, 0.1, 1e-10, 0);   /* (x_last − x_0)/199: rounding of 1e3 ± 2e-13 */
    sky_profile_destroy(p);
    p = read_ok("x_m,z_m\n0,0\n1,0\n2.0000001,0\n3.0000001,0\n");
    assert_int_equal(p->n, 4);
    sky_profile_destroy(p);

    /* many rows (the row table grows several times); x = k/4 exactly */
    const int rows = 5000;
    char *big = malloc((size_t)rows * 40 + 64), *b = big;
    b += sprintf(b, "x_m,left_mm,right [m]\n");
    for (int k = 0; k < rows; k++) b += sprintf(b, "%.2f,%d,%d\n", k * 0.25, k, -k);
    p = read_ok(big);
    assert_int_equal(p->n, rows);
    assert_true(p->dx == 0.25 && p->x0 == 0.0);
    for (int k = 0; k < rows; k += 499) {
        assert_true(p->data[k] == (double)k / 1000);
        assert_true(p->data[rows + k] == -(double)k);
    }
    sky_profile_destroy(p);
    free(big);
}

/* Open `text` as a reader (series mode or not) or fail the test. */
static sky_profile_reader *open_ok(const char *text, int series, char **path_out)
{
    char *path = tu_write_temp(text, ".csv");
    sky_profile_reader *r = NULL;
    sky_error e;
    sky_error_clear(&e);
    int rc = series ? sky_profile_open_series(path, &r, &e) : sky_profile_open(path, &r, &e);
    if (rc != SKY_OK) fail_msg("open failed (%d): %s", rc, e.msg);
    if (path_out) *path_out = path;
    else { unlink(path); free(path); }
    return r;
}

/* Distance units: the factors are exact (km ×1000, cm /100, mm /1000, ft
 * ×0.3048 exactly by definition of the international foot), applied once
 * to the decimal value, so the comparison is exact. */
static void distance_units(void **state)
{
    (void)state;
    static const struct { const char *hdr; double mul, div; } cases[] = {
        {"x [km],a_m", 1000, 1}, {"x (km),a_m", 1000, 1}, {"x_km,a_m", 1000, 1}, {"distance_m,a_m", 1, 1},
        {"x,a_m", 1, 1},         {"x [cm],a_m", 1, 100},  {"X_MM,a_m", 1, 1000},  {"x [ft],a_m", 0.3048, 1},
        {"x_ft,a_m", 0.3048, 1}, {"x [KM],a_m", 1000, 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[256];
        snprintf(text, sizeof text, "%s\n0.5,1\n0.75,2\n1,3\n", cases[i].hdr);
        sky_profile *p = read_ok(text);
        double m = cases[i].mul, d = cases[i].div;
        double x0 = d != 1 ? 0.5 / d : 0.5 * m, x2 = d != 1 ? 1.0 / d : 1.0 * m;
        if (!(p->x0 == x0)) fail_msg("%s: x0 %.17g, expected %.17g", cases[i].hdr, p->x0, x0);
        assert_true(p->dx == (x2 - x0) / 2);   /* the stored step (x_last − x_0)/(n − 1) */
        assert_string_equal(p->names[0], "a");
        sky_profile_destroy(p);
    }
    /* signal columns in every length unit, converted to m */
    sky_profile *p = read_ok("x_m,a_km,b [cm],c (ft),d_mm,e [m]\n0,1.5,2.5,3.5,4.5,5.5\n1,1,1,1,1,1\n");
    assert_int_equal(p->ncols, 5);
    assert_true(p->data[0] == 1.5 * 1000 && p->data[2] == 2.5 / 100 && p->data[4] == 3.5 * 0.3048);
    assert_true(p->data[6] == 4.5 / 1000 && p->data[8] == 5.5);
    assert_string_equal(p->names[1], "b");
    assert_string_equal(p->names[2], "c");
    sky_profile_destroy(p);
    sky_profile_reader *r = open_ok("x [km],a_cm,b [mm]\n0,1\n1,2\n", 0, NULL);
    assert_int_equal(sky_profile_reader_axis(r), SKY_AXIS_DISTANCE);
    assert_string_equal(sky_profile_reader_unit(r, 0), "m");
    assert_string_equal(sky_profile_reader_unit(r, 1), "m");
    assert_null(sky_profile_reader_unit(r, 2));
    sky_profile_close(r);
}

/* A time column: refused as a distance, read (in s) in series mode, where
 * signal columns of any unit are kept as written. */
static void time_and_series(void **state)
{
    (void)state;
    expect_error("t_s,a_mm\n0,1\n1,2\n", SKY_EPARSE, 1, "column 1 't_s' is a time, not a distance");
    expect_error("# c\ntime [s],a_mm\n0,1\n1,2\n", SKY_EPARSE, 2, "column 1 'time [s]' is a time, not a distance");
    expect_error("t,a_mm\n0,1\n1,2\n", SKY_EPARSE, 1, "'t' is a time");
    expect_error("Time_ms,a_mm\n0,1\n1,2\n", SKY_EPARSE, 1, "'Time_ms' is a time");
    expect_error("x [deg],a_mm\n0,1\n1,2\n", SKY_EPARSE, 1, "column 1 'x [deg]': 'deg' is not a unit of distance");
    expect_error("x_m,a [m/s^2]\n0,1\n1,2\n", SKY_EPARSE, 1, "column 2 'a [m/s^2]': 'm/s^2' is not a unit of length");
    expect_error("x_m,beta_rad\n0,1\n1,2\n", SKY_EPARSE, 1, "'beta_rad': 'rad' is not a unit of length");

    /* time in ms, converted to s (/1000 exactly once) */
    sky_profile_reader *r = open_ok("time_ms,acc [m/s^2],ay,beta_rad,left_mm,Right [km]\n"
                                    "10,0.5,1,2,3,4\n20,1.5,2,3,4,5\n30,2.5,3,4,5,6\n", 1, NULL);
    assert_int_equal(sky_profile_reader_axis(r), SKY_AXIS_TIME);
    assert_int_equal(sky_profile_reader_ncols(r), 5);
    static const char *names[] = {"acc", "ay", "beta", "left", "Right"};
    static const char *units[] = {"m/s^2", "", "rad", "m", "m"};
    for (size_t c = 0; c < 5; c++) {
        assert_string_equal(sky_profile_reader_name(r, c), names[c]);
        assert_string_equal(sky_profile_reader_unit(r, c), units[c]);
    }
    double v[5][4], *cols[5] = {v[0], v[1], v[2], v[3], v[4]};
    size_t got;
    sky_error e;
    assert_int_equal(sky_profile_next(r, cols, 4, &got, &e), SKY_OK);
    assert_int_equal(got, 3);
    assert_true(v[0][0] == 0.5 && v[1][1] == 2 && v[2][2] == 4);   /* unconverted */
    assert_true(v[3][0] == 3.0 / 1000 && v[4][2] == 6.0 * 1000);   /* lengths in m */
    double x0, dx;
    sky_profile_reader_step(r, &x0, &dx, NULL);
    assert_true(x0 == 10.0 / 1000 && dx == (30.0 / 1000 - 10.0 / 1000) / 2);
    sky_profile_close(r);

    /* "t" alone is seconds; a distance first column works in series mode too */
    r = open_ok("t,ay\n0,1\n0.5,2\n", 1, NULL);
    assert_int_equal(sky_profile_reader_axis(r), SKY_AXIS_TIME);
    sky_profile_close(r);
    r = open_ok("x [km],ay\n0,1\n0.5,2\n", 1, NULL);
    assert_int_equal(sky_profile_reader_axis(r), SKY_AXIS_DISTANCE);
    assert_string_equal(sky_profile_reader_unit(r, 0), "");
    sky_profile_close(r);

    /* series-mode refusals name the file and line, in the time's words */
    char *path = tu_write_temp("t_s,ay\n0,1\n1,2\n0.5,3\n", ".csv");
    sky_error_clear(&e);
    assert_int_equal(sky_profile_open_series(path, &r, &e), SKY_OK);
    assert_int_equal(sky_profile_next(r, cols, 4, &got, &e), SKY_EPARSE);
    char want[300];
    snprintf(want, sizeof want, "%s:4: time decreases (0.5 s after 1 s)", path);
    assert_string_equal(e.msg, want);
    sky_profile_close(r);
    unlink(path);
    free(path);
    path = tu_write_temp("t [h],ay\n0,1\n", ".csv");
    assert_int_equal(sky_profile_open_series(path, &r, &e), SKY_EPARSE);
    assert_null(r);
    snprintf(want, sizeof want, "%s:1: column 1 't [h]': 'h' is not a unit of distance (m, km, cm, mm, ft) or "
             "time (s, ms)", path);
    assert_string_equal(e.msg, want);
    unlink(path);
    free(path);
}

/* Read `text` whole with options (NULL: defaults) or fail the test. */
static sky_profile *read_opts_ok(const char *text, const sky_profile_options *o)
{
    char *path = tu_write_temp(text, ".csv");
    sky_profile *p = NULL;
    sky_error e;
    sky_error_clear(&e);
    int rc = sky_profile_read_opts(path, o, &p, &e);
    if (rc != SKY_OK) fail_msg("read failed (%d): %s", rc, e.msg);
    unlink(path);
    free(path);
    return p;
}

/* Does some note of p contain `what`? */
static int has_note(const sky_profile *p, const char *what)
{
    for (size_t i = 0; i < p->nnotes; i++)
        if (strstr(p->notes[i], what)) return 1;
    return 0;
}

/* Names match without regard to case, '_', '-' and blanks; the stored name
 * stays as written. */
static void names_case_aliases(void **state)
{
    (void)state;
    sky_profile_reader *r = open_ok("x_m,CrossLevel_mm,Left [mm],right_m\n0,1,2,3\n1,1,2,3\n", 0, NULL);
    assert_string_equal(sky_profile_reader_name(r, 0), "CrossLevel");
    static const char *cl[] = {"crosslevel", "cross_level", "cross-level", "CrossLevel", "CROSS LEVEL"};
    for (size_t i = 0; i < 5; i++) assert_int_equal(sky_profile_reader_find(r, cl[i]), 0);
    assert_int_equal(sky_profile_reader_find(r, "left"), 1);
    assert_int_equal(sky_profile_reader_find(r, "RIGHT"), 2);
    assert_int_equal(sky_profile_reader_find(r, "right_mm"), -1);   /* a unit is not part of the name */
    assert_int_equal(sky_profile_reader_find(r, "cross"), -1);
    assert_int_equal(sky_profile_reader_find(r, NULL), -1);
    sky_profile_close(r);
    sky_profile *p = read_ok("x_m,cross_level_mm\n0,1\n1,2\n");
    assert_string_equal(p->names[0], "cross_level");
    assert_int_equal(sky_profile_column(p, "crosslevel"), 0);
    assert_int_equal(sky_profile_column(p, "Cross-Level"), 0);
    sky_profile_destroy(p);
    expect_error("x_m,Left_mm,left [m]\n0,1,2\n1,2,3\n", SKY_EPARSE, 1,
                 "column names 'Left' (column 2) and 'left' (column 3) are the same name");
}

/* Separators from the header; decimal commas with ';' and tabs. */
static void separators(void **state)
{
    (void)state;
    static const char *texts[] = {
        "x_m;left_mm;right_mm\n0;0.25;1.5\n0.5;-1;2e-1\n1;3;4\n",
        "x_m;left_mm;right_mm\n0;0,25;1,5\n0,5;-1;2e-1\n1;3;4\n",
        "x_m\tleft_mm\tright_mm\n0\t0.25\t1.5\n0.5\t-1\t2e-1\n1\t3\t4\n",
        "x_m\tleft_mm\tright_mm\r\n0\t0,25\t 1,5 \r\n0,5\t-1\t2e-1\r\n1\t3\t4\r\n",
        "\"x [m]\" ; \"left (mm)\" ; right_mm\n0 ; 0,25 ; 1.5\n0.5;-1;0,2\n1;3;4\n",
    };
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        sky_profile *p = read_ok(texts[i]);
        assert_int_equal(p->n, 3);
        assert_int_equal(p->ncols, 2);
        assert_string_equal(p->names[1], "right");
        assert_true(p->x0 == 0 && p->dx == 0.5);
        /* "0,25" is read as "0.25": the same double, divided by 1000 once */
        assert_true(p->data[0] == 0.25 / 1000 && p->data[1] == -1.0 / 1000 && p->data[2] == 3.0 / 1000);
        assert_true(p->data[3] == 1.5 / 1000 && p->data[4] == 0.2 / 1000);
        sky_profile_destroy(p);
    }
    expect_error("x_m;a_mm;b_mm\n0;1;2\n1,2,3\n", SKY_EPARSE, 3, "row is separated by ',' but the header (line 1) by ';'");
    expect_error("x_m,a_mm,b_mm\n0,1,2\n1\t2\t3\n", SKY_EPARSE, 3, "row is separated by tab but the header (line 1) by ','");
    expect_error("x_m\ta_mm\n0\t1\n1;2\n", SKY_EPARSE, 3, "row is separated by ';' but the header (line 1) by tab");
    expect_error("x_m,a_mm\n0,1\n0,25,1,5\n", SKY_EPARSE, 3,
                 "row has 4 fields, the header (line 1) has 2; if these are decimal commas ('0,25,...'), they cannot "
                 "be told from the separator: separate the fields with ';' or tabs");
    expect_error("x_m;a_mm\n0;1\n1;1,000,5\n", SKY_EPARSE, 3, "column 2 (a): '1,000,5' is not a number");
    expect_error("x_m;a_mm\n0;1\n1;1.000,5\n", SKY_EPARSE, 3, "column 2 (a): '1.000,5' is not a number");
}

/* A line a + b·x is reproduced by linear interpolation: a gap filled from
 * its neighbours differs from the line by rounding only (a few ε of the
 * values, |v| <= 10 here, so 1e-14). */
static void gaps_filled(void **state)
{
    (void)state;
    /* left: NaN, NA, empty and a 3-sample run; right: full; rows 7 and 8 missing (x 1.75, 2.0) */
    const char *text = "x_m,left_mm,right_mm\n"
                       "0,1,0\n0.25,nan,1\n0.5,2,2\n0.75,NA,3\n1,3,4\n1.25,,5\n1.5,4,6\n"
                       "2.25,5.5,9\n2.5,NaN,10\n2.75,-nan,11\n3,N/A,12\n3.25,7.5,13\n";
    char *path;
    sky_profile_reader *r = open_ok(text, 0, &path);
    (void)r;
    sky_profile_close(r);
    unlink(path);
    free(path);
    /* N/A is not a missing value: refused with its line */
    expect_error(text, SKY_EPARSE, 12, "column 2 (left): 'N/A' is not a number");
    char fixed[512];
    snprintf(fixed, sizeof fixed, "%s", text);
    char *na = strstr(fixed, "N/A");
    memcpy(na, "na ", 3);
    sky_profile *p = read_ok(fixed);
    assert_int_equal(p->n, 14);   /* x = 0 .. 3.25 by 0.25 */
    assert_true(p->x0 == 0 && p->dx == 0.25);
    for (size_t k = 0; k < p->n; k++) {
        double x = 0.25 * (double)k;
        assert_close(p->data[k], (1 + 2 * x) / 1000, 8 * EPS, 0);   /* left = 1 + 2x [mm] */
        assert_close(p->data[p->n + k], 4 * x / 1000, 8 * EPS, 1e-30);   /* right = 4x [mm] */
    }
    /* left: gaps of 1, 1, 1, 2 (the missing rows) and 3 (NaN, -nan, na); right: 2 (the missing rows) */
    assert_int_equal(p->stats.rows_read, 12);
    assert_int_equal(p->stats.rows_out, 14);
    assert_int_equal(p->stats.gaps_filled, 6);
    assert_int_equal(p->stats.samples_filled, 3 + 2 + 3 + 2);
    assert_int_equal(p->stats.long_gaps, 0);
    assert_int_equal(p->stats.pieces, 1);
    assert_int_equal(p->stats.rows_resampled, 0);
    assert_true(has_note(p, ": 6 short gaps (10 samples) filled by linear interpolation"));
    sky_profile_destroy(p);

    /* the limit: a gap of 3 is long with max_gap 2, short with 3 */
    sky_profile_options o = SKY_PROFILE_OPTIONS_INIT;
    assert_int_equal(o.max_gap, SKY_PROFILE_MAX_GAP);
    o.max_gap = 3;
    p = read_opts_ok("x_m,a_mm\n0,0\n1,1\n2,nan\n3,nan\n4,nan\n5,5\n6,6\n", &o);
    assert_int_equal(p->n, 7);
    assert_close(p->data[3], 3.0 / 1000, 4 * EPS, 0);
    sky_profile_destroy(p);
    o.max_gap = 2;
    char *bad = tu_write_temp("x_m,a_mm\n0,0\n1,1\n2,nan\n3,nan\n4,nan\n5,5\n6,6\n", ".csv");
    sky_error e;
    assert_int_equal(sky_profile_read_opts(bad, &o, &p, &e), SKY_EPARSE);
    char want[600];
    /* named at line 8, the last row: the step estimate used every row (a file cut after line 7 has
       another estimate, so line 7 alone does not decide it) */
    snprintf(want, sizeof want, "%s:8: the record resumes at line 7 after a gap longer than the 2 samples that "
             "are filled by interpolation (the last row before it: line 3); this command needs one unbroken "
             "record: cut the file at the gap, or fill it", bad);
    assert_string_equal(e.msg, want);
    unlink(bad);
    free(bad);
    /* missing rows: x jumps 10 steps (9 missing > 8) */
    expect_error("x_m,a_mm\n0,0\n1,1\n2,2\n12,3\n13,4\n", SKY_EPARSE, 6, "the record resumes at line 5 after a gap");
}

/* Gaps at the very start or end are dropped, not interpolated. */
static void ends_trimmed(void **state)
{
    (void)state;
    sky_profile *p = read_ok("x_m,a_mm,b_mm\n0,nan,1\n1,,2\n2,2,3\n3,3,4\n4,4,nan\n5,5,NA\n");
    assert_int_equal(p->n, 2);
    assert_true(p->x0 == 2 && p->dx == 1);
    assert_true(p->data[0] == 2.0 / 1000 && p->data[1] == 3.0 / 1000 && p->data[3] == 4.0 / 1000);
    assert_int_equal(p->stats.rows_trimmed, 4);
    assert_int_equal(p->stats.samples_filled, 0);
    assert_true(has_note(p, ": 4 rows dropped at the ends"));
    sky_profile_destroy(p);
}

/* A slow sinusoid f = A sin(2πx/λ) sampled at x_k = k·dx + j_k, |j_k| <=
 * 0.2 dx, resampled onto k·dx: linear interpolation between neighbours
 * h <= 1.4 dx apart errs by at most h²/8·max|f''| = (1.4 dx)²/8 · A(2π/λ)²
 * (the remainder of linear interpolation), plus the print rounding of the
 * values (%.12g of |f| <= 1: 1e-12). */
static void jitter_resampled(void **state)
{
    (void)state;
    const double dx = 0.25, A = 2.0, lam = 40.0;
    const int n = 3000;
    size_t cap = (size_t)n * 64 + 64;
    char *text = malloc(cap), *q = text;
    q += sprintf(q, "x_m,z_mm\n");
    double jmax = 0;
    unsigned s = 12345;
    for (int k = 0; k < n; k++) {
        s = s * 1103515245u + 12345u;   /* a fixed LCG: jitter in [−0.2, 0.2]·dx */
        double j = k == 0 ? 0 : (((double)(s >> 8) / 16777216.0) * 0.4 - 0.2) * dx;
        double x = k * dx + j;
        char xs[40];
        snprintf(xs, sizeof xs, "%.17g", x);
        double xr = strtod(xs, NULL);
        if (fabs(xr - k * dx) > jmax) jmax = fabs(xr - k * dx);
        q += sprintf(q, "%s,%.12g\n", xs, A * sin(2 * M_PI * xr / lam));
    }
    sky_profile *p = read_ok(text);
    assert_int_equal(p->n, n);
    assert_true(p->x0 == 0);
    assert_close(p->dx, dx, 1e-12, 0);   /* the estimate rounded to 0.25; the stored step (x_last − x0)/(n−1) */
    double bound = (1.4 * dx) * (1.4 * dx) / 8 * A * pow(2 * M_PI / lam, 2) + 1e-12, worst = 0;
    for (int k = 0; k < n; k++) {
        double err = fabs(p->data[k] * 1000 - A * sin(2 * M_PI * k * dx / lam));
        if (err > worst) worst = err;
    }
    print_message("  jitter ±0.2 dx: worst resampling error %.3g mm, bound %.3g mm\n", worst, bound);
    if (!(worst <= bound)) fail_msg("worst resampling error %.3g mm > bound %.3g mm", worst, bound);
    assert_true(worst > 0.01 * bound);   /* it did interpolate */
    assert_close(p->stats.max_jitter, jmax, 0, 1e-13);   /* |x − k·dx| of the rows, as written */
    assert_close(p->stats.max_jitter_frac, jmax / dx, 0, 1e-12);
    assert_true(p->stats.rows_resampled >= (size_t)n - 10);
    assert_true(p->stats.dx == dx);
    char want[200];
    snprintf(want, sizeof want, "x jitter up to %.3g m (%.0f %% of the 0.25 m step)", jmax, 100 * jmax / dx);
    assert_true(has_note(p, want));
    sky_profile_destroy(p);
    free(text);

    /* exactly uniform input: no note, the values as written */
    p = read_ok("x_m,z_mm\n0,1\n0.1,2\n0.2,3\n0.30000001,4\n");
    assert_int_equal(p->nnotes, 0);
    assert_int_equal(p->stats.rows_resampled, 0);
    assert_true(p->data[3] == 4.0 / 1000);
    sky_profile_destroy(p);
}

/* Millimetres labelled m: a note above 0.05 m standard deviation (sample
 * standard deviation of 0, 2, 4 is 2). */
static void mm_labelled_m(void **state)
{
    (void)state;
    sky_profile *p = read_ok("x_m,left_m,right_mm,cl [cm]\n0,0,0,0\n1,2,2000,200\n2,4,4000,400\n");
    assert_int_equal(p->nnotes, 1);
    assert_non_null(strstr(p->notes[0], ": column 'left' is labelled m but its standard deviation is 2 m: "
                                        "millimetres labelled m?"));
    sky_profile_destroy(p);
    p = read_ok("x_m,left_m\n0,0\n1,0.02\n2,0.04\n");   /* 0.02 m: plausible */
    assert_int_equal(p->nnotes, 0);
    sky_profile_destroy(p);
}

/* A refusal names a line that the rows up to it decide alone: reading the
 * file cut after that line fails with the very same message.  Files whose
 * step estimate (the first rows) or interpolation needs rows after the bad
 * one: steps 1 then 1.2 (the median moves), a long gap among the first rows,
 * a jittered row resuming a record. */
static void refusals_decided_by_their_line(void **state)
{
    (void)state;
    static const char *texts[] = {
        "x_m,a_mm\n0,1\n1,1\n2,1\n3,1\n4.3,1\n5.5,1\n6.7,1\n7.9,1\n9.1,1\n10.3,1\n11.5,1\n",
        "x_m,a_mm\n0,1\n1,1\n2,1\n3.35,1\n4,1\n5,1\n6,1\n",
        "x_m,a_mm\n0,0\n1,1\n2,2\n12,3\n13,4\n",
        "x_m,a_mm\n0,0\n0.05,0\n0.1,0\n0.15,0\n0.2,0\n1.4,0\n5.955,0\n",
        "x_m,a_mm\n0,0\n1,1\n2,nan\n3,nan\n4,nan\n5,nan\n6,nan\n7,nan\n8,nan\n9,nan\n10,nan\n11.1,3\n12.1,4\n",
    };
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        char *path = tu_write_temp(texts[i], ".csv");
        sky_profile *p = NULL;
        sky_error e, e2;
        assert_int_equal(sky_profile_read(path, &p, &e), SKY_EPARSE);
        size_t pl = strlen(path), line = strtoul(e.msg + pl + 1, NULL, 10);
        assert_true(strncmp(e.msg, path, pl) == 0 && line >= 2);
        /* the text up to and including that line */
        const char *t = texts[i];
        size_t cut = 0, n = 0;
        while (t[cut] && n < line) n += t[cut++] == '\n';
        char *part = strndup(t, cut);
        FILE *f = fopen(path, "w");
        fputs(part, f);
        fclose(f);
        assert_int_equal(sky_profile_read(path, &p, &e2), SKY_EPARSE);
        if (strcmp(e.msg, e2.msg) != 0) fail_msg("file %zu: '%s' but cut after line %zu: '%s'", i, e.msg, line, e2.msg);
        free(part);
        unlink(path);
        free(path);
    }
}

/* Every allocation of a read with notes, gaps, jitter and decimal commas
 * failed in turn (the k-th request, k = 1, 2, …): SKY_ENOMEM with a message
 * and no profile, until k is never reached; then the very result of a clean
 * read.  (Leaks show under make sanitize / valgrind.) */
static void allocation_failures(void **state)
{
    (void)state;
    char text[4096], *q = text;
    q += sprintf(q, "x [km];left_m;right (mm)\n");
    for (int k = 0; k < 60; k++) {
        double x = (k * 0.25 + (k % 3 == 1 ? 0.03 : 0)) / 1000;
        if (k == 7 || k == 20) q += sprintf(q, "%.9f;NaN;%d\n", x, k);
        else q += sprintf(q, "%.9f;%d,5;%d\n", x, k % 5, k);
    }
    char *path = tu_write_temp(text, ".csv");
    sky_profile *ref = NULL, *p;
    sky_error e;
    assert_int_equal(sky_profile_read(path, &ref, &e), SKY_OK);
    assert_true(ref->nnotes >= 3);   /* gaps, jitter, 'left' labelled m */
    long k = 1;
    for (;; k++) {
        sky_error_clear(&e);
        p = (sky_profile *)&p;
        sky_fault_arm(k);
        int rc = sky_profile_read(path, &p, &e);
        int fired = sky_fault_fired();
        sky_fault_arm(0);
        if (!fired) {
            assert_int_equal(rc, SKY_OK);
            assert_int_equal(p->n, ref->n);
            assert_memory_equal(p->data, ref->data, p->n * p->ncols * sizeof *p->data);
            assert_int_equal(p->nnotes, ref->nnotes);
            for (size_t i = 0; i < p->nnotes; i++) assert_string_equal(p->notes[i], ref->notes[i]);
            sky_profile_destroy(p);
            break;
        }
        if (rc != SKY_ENOMEM) fail_msg("request %ld failed: code %d (%s)", k, rc, e.msg);
        assert_null(p);
        assert_true(e.msg[0] != '\0');
    }
    print_message("  profile read with notes: %ld allocation requests swept\n", k - 1);
    assert_true(k > 10);
    sky_profile_destroy(ref);
    unlink(path);
    free(path);
}

static void malformed(void **state)
{
    (void)state;
    sky_error e;
    sky_profile *p = (sky_profile *)&p;
    assert_int_equal(sky_profile_read("/nonexistent/dir/track.csv", &p, &e), SKY_EIO);
    assert_null(p);
    assert_non_null(strstr(e.msg, "/nonexistent/dir/track.csv"));
    assert_non_null(strstr(e.msg, "cannot open"));
    assert_int_equal(sky_profile_read(NULL, &p, &e), SKY_EINVAL);
    /* a directory is refused at open (fopen would take it, every read fail) */
    assert_int_equal(sky_profile_read("/", &p, &e), SKY_EIO);
    assert_null(p);
    assert_string_equal(e.msg, "/: cannot open: Is a directory");
    /* a NUL byte inside a row */
    char path[] = "/tmp/skytrain-test-nulXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    static const char nul[] = "x_m,a_mm\n0,1\n1,2\0junk\n";
    assert_int_equal(write(fd, nul, sizeof nul - 1), (ssize_t)(sizeof nul - 1));
    close(fd);
    assert_int_equal(sky_profile_read(path, &p, &e), SKY_EPARSE);
    char want[160];
    snprintf(want, sizeof want, "%s:3: line contains a NUL byte (byte 4 of the line): a binary file, not CSV text",
             path);
    assert_string_equal(e.msg, want);
    unlink(path);

    expect_error("", SKY_EPARSE, 1, "empty file");
    expect_error("# only\n\n# comments\n", SKY_EPARSE, 3, "no header");
    expect_error("x_m,left_mm\n", SKY_EPARSE, 1, "no data rows");
    expect_error("# c\nx_m,left_mm\r\n# trailing\r\n\r\n", SKY_EPARSE, 2, "no data rows");
    expect_error("x_m,left,right_mm\n0,1,2\n1,2,3\n", SKY_EPARSE, 1, "'left' has no unit");
    expect_error("\xEF\xBB\xBFx_m,left_mm,right [in]\n0,1,2\n", SKY_EPARSE, 1, "'right [in]': 'in' is not a unit of length");
    expect_error("x_m,_mm\n0,1\n1,1\n", SKY_EPARSE, 1, "no name");
    expect_error("x_m,left_mm,left [m]\n0,1,2\n1,2,3\n", SKY_EPARSE, 1, "'left' appears twice");
    expect_error("x_m\n0\n1\n", SKY_EPARSE, 1, "no signal column");
    expect_error("x_m|left_mm\n0|1\n", SKY_EPARSE, 1, "no signal column");
    expect_error("x_m,a_mm,b_mm\n0,1,2\n1,2\n2,3,4\n", SKY_EPARSE, 3, "row has 2 fields");
    expect_error("x_m,a_mm,b_mm\r\n0,1,2\r\n1,2,3,\r\n", SKY_EPARSE, 3, "row has 4 fields");
    expect_error("x_m,a_mm,b_mm\n0,1,2\n# c\n\n1,2,abc\n", SKY_EPARSE, 5, "column 3 (b): 'abc' is not a number");
    /* a missing value at the end is dropped (not interpolated): one row is left */
    expect_error("x_m,a_mm\n0,1\n1,\n", SKY_EPARSE, 3, "only one row with a value in every column (2 data rows");
    expect_error("x_m,a_mm\n0,\n1,NA\n", SKY_EPARSE, 3, "no row has a value in every column (2 data rows");
    expect_error("x_m,a_mm\n0,1\n,1\n", SKY_EPARSE, 3, "column 1 (distance): '' is not a number");
    expect_error("x_m,a_mm\n0,1\nnan,1\n", SKY_EPARSE, 3, "column 1 (distance): 'nan' is not finite");
    expect_error("x_m,a_mm\n0,1\n1,1.5.2\n", SKY_EPARSE, 3, "'1.5.2' is not a number");
    expect_error("x_m,a_mm\n0,1\n1,1 2\n", SKY_EPARSE, 3, "'1 2' is not a number");
    expect_error("x_m,a_mm\n0,1\n1,0x10\n", SKY_EPARSE, 3, "'0x10' is not a number");
    expect_error("x_m,a_mm\n0,1\nabc,1\n", SKY_EPARSE, 3, "column 1 (distance): 'abc' is not a number");
    expect_error("x_m,a_mm\n0,1\n1,-inf\n", SKY_EPARSE, 3, "'-inf' is not finite");
    expect_error("x_m,a_mm\n0,1\n1,Infinity\n", SKY_EPARSE, 3, "'Infinity' is not finite");
    expect_error("x_m,a_mm\n0,1\n1,1e400\n", SKY_EPARSE, 3, "'1e400' overflows");
    expect_error("x_m,a_mm\n0,1\n1e400,1\n", SKY_EPARSE, 3, "column 1 (distance): '1e400' overflows");
    expect_error("x_m,a_mm\n0,1\n1,1\n0.5,1\n", SKY_EPARSE, 4, "distance decreases");
    expect_error("x_m,a_mm\n0,1\n1,1\n1,1\n", SKY_EPARSE, 4, "repeats");
    expect_error("x_m,a_mm\n0,1\n0,1\n", SKY_EPARSE, 3, "repeats");
    /* more than a quarter of the step off the grid: not jitter */
    expect_error("x_m,a_mm\n0,1\n1,1\n2,1\n3.4,1\n", SKY_EPARSE, 5,
                 "non-uniform spacing: 3.4 m is 0.4 of the step 1 m off the uniform grid (next grid point 3 m)");
    expect_error("x_m,a_mm\r\n0,1\r\n0.25,1\r\n0.5,1\r\n0.85,1\r\n", SKY_EPARSE, 5, "non-uniform spacing");
    /* two rows in one step of the grid */
    expect_error("x_m,a_mm\n0,1\n1,1\n2,1\n3,1\n3.2,1\n4,1\n5,1\n", SKY_EPARSE, 6,
                 "3.2 m falls in the same step of 1 m as the row before");
    expect_error("x_m,a_mm\n# c\n5,1\n", SKY_EPARSE, 3, "only one data row");
    expect_error("\xEF\xBB\xBFx_m,a_mm\r\n5,1\r\n\r\n", SKY_EPARSE, 2, "only one data row");
    /* the first error only: line 3 is reported, not line 5 */
    expect_error("x_m,a_mm\n0,1\n1,x\n2,1\n3,1,2\n", SKY_EPARSE, 3, "'x' is not a number");
    expect_error("x_m,a_mm\n0,1\n1,1\n2,1\n3,1,2\n4,q\n", SKY_EPARSE, 5, "row has 3 fields");
}

/* ---- cost before the first byte (issue 11) ------------------------------ */

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A header of n signal columns c0_mm..c(n-1)_mm, then `last` as column n + 2
 * (if not NULL), then three rows of ones: in a temporary file. */
static char *wide_file(size_t n, const char *last)
{
    char path[] = "/tmp/skytrain-test-wideXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs("x_m", f);
    for (size_t c = 0; c < n; c++) fprintf(f, ",c%zu_mm", c);
    if (last) fprintf(f, ",%s", last);
    fputc('\n', f);
    for (int r = 0; r < 3; r++) {
        fprintf(f, "%d", r);
        for (size_t c = 0; c < n + (last != NULL); c++) fputs(",1", f);
        fputc('\n', f);
    }
    assert_int_equal(fclose(f), 0);
    return strdup(path);
}

/* The header check is linear: 10^5 columns read in under 5 s (0.4 s here; it
 * compared every pair: 10.6 s), and a clash is still found with the
 * columns it names, at the end of the header too. */
static void wide_header_linear(void **state)
{
    (void)state;
    sky_error e;
    char *path = wide_file(100000, NULL);
    double t0 = now_s();
    sky_profile *p = NULL;
    assert_int_equal(sky_profile_read(path, &p, &e), SKY_OK);
    double t = now_s() - t0;
    print_message("  10^5 columns read whole in %.3f s\n", t);
    if (!getenv("SKYTRAIN_UNDER_VALGRIND"))   /* memcheck runs some 50 times slower */
        assert_true(t < 5.0);   /* measured 0.1-0.4 s here (over 10x for a shared machine); it took 10.6 s */
    assert_int_equal(p->ncols, 100000);
    assert_int_equal(p->n, 3);
    assert_int_equal(sky_profile_column(p, "C99999"), 99999);
    sky_profile_destroy(p);
    unlink(path);
    free(path);
    /* clashes: the same name, and the same name by name_eq's rules, each named with both columns */
    const char *clash[][2] = {{"c7_mm", "column name 'c7' appears twice (columns 9 and 100002)"},
                              {"C_70-0 [mm]", "column names 'c700' (column 702) and 'C_70-0' (column 100002) are the "
                                              "same name (case, '_', '-' and blanks do not count)"}};
    for (int i = 0; i < 2; i++) {
        path = wide_file(100000, clash[i][0]);
        p = (sky_profile *)&p;
        assert_int_equal(sky_profile_read(path, &p, &e), SKY_EPARSE);
        assert_null(p);
        char want[400];
        snprintf(want, sizeof want, "%s:1: %s", path, clash[i][1]);
        assert_string_equal(e.msg, want);
        unlink(path);
        free(path);
    }
}

/* Write `head`, then n bytes of c, then `tail` into a temporary file. */
static char *fill_file(const char *head, int c, size_t n, const char *tail)
{
    char path[] = "/tmp/skytrain-test-fillXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs(head, f);
    char chunk[65536];
    memset(chunk, c, sizeof chunk);
    for (size_t k = 0; k < n; k += sizeof chunk) fwrite(chunk, 1, n - k < sizeof chunk ? n - k : sizeof chunk, f);
    fputs(tail, f);
    assert_int_equal(fclose(f), 0);
    return strdup(path);
}

static void expect_file_error(const char *path, const char *what)
{
    sky_error e;
    sky_profile *p = (sky_profile *)&p;
    assert_int_equal(sky_profile_read(path, &p, &e), SKY_EPARSE);
    assert_null(p);
    char want[400];
    snprintf(want, sizeof want, "%s:%s", path, what);
    assert_string_equal(e.msg, want);
}

/* Lines of at most SKY_CSV_LINE_MAX bytes (16 MiB) are read, a longer one is
 * refused at its line, a CR-only file is told as such, and a NUL byte
 * anywhere (a comment too, which used to pass as blank) is refused. */
static void line_limits(void **state)
{
    (void)state;
    const size_t max = SKY_CSV_LINE_MAX;
    assert_int_equal(max, 16777216);   /* the documented limit */
    /* a comment of exactly the limit (the '#' and max − 1 more bytes) is fine */
    char *path = fill_file("x_m,a_mm\n0,1\n#", 'c', max - 1, "\n1,2\n2,3\n");
    sky_error e;
    sky_profile *p = NULL;
    assert_int_equal(sky_profile_read(path, &p, &e), SKY_OK);
    assert_int_equal(p->n, 3);
    sky_profile_destroy(p);
    unlink(path);
    free(path);
    /* one byte more is refused, at its line */
    path = fill_file("x_m,a_mm\n0,1\n#", 'c', max, "\n1,2\n2,3\n");
    expect_file_error(path, "3: line longer than 16777216 bytes (the limit of a CSV line; a file without line ends?)");
    unlink(path);
    free(path);
    /* so is a file without line ends, after the limit and not its size */
    path = fill_file("", 'x', max + 4096, "");
    expect_file_error(path, "1: line longer than 16777216 bytes (the limit of a CSV line; a file without line ends?)");
    unlink(path);
    free(path);
    /* a long CR-only file says so */
    path = fill_file("x_m,a_mm\r0,1\r1,2\r", '\r', max, "");
    expect_file_error(path, "1: line longer than 16777216 bytes: it holds CR characters, so CR-only line ends (old "
                            "Mac format)? save the file with LF or CRLF line ends");
    unlink(path);
    free(path);
    /* NUL bytes: in a comment, before the header, and a file of nothing else */
    char nul[] = "/tmp/skytrain-test-nul2XXXXXX";
    int fd = mkstemp(nul);
    assert_true(fd >= 0);
    static const char text[] = "x_m,a_mm\n0,1\n# a\0b\n1,2\n2,3\n";
    assert_int_equal(write(fd, text, sizeof text - 1), (ssize_t)(sizeof text - 1));
    close(fd);
    expect_file_error(nul, "3: line contains a NUL byte (byte 4 of the line): a binary file, not CSV text");
    /* 1 GB of NUL bytes (a sparse file): refused at the first buffer, in no time */
    fd = open(nul, O_WRONLY | O_TRUNC);
    assert_true(fd >= 0);
    assert_int_equal(ftruncate(fd, (off_t)1 << 30), 0);
    close(fd);
    double t0 = now_s();
    expect_file_error(nul, "1: line contains a NUL byte (byte 1 of the line): a binary file, not CSV text");
    double t = now_s() - t0;
    print_message("  1 GB of NUL bytes refused in %.4f s\n", t);
    if (!getenv("SKYTRAIN_UNDER_VALGRIND")) assert_true(t < 1.0);   /* measured 0.0001 s; reading 1.5 GB took 6 s */
    unlink(nul);
}

/* The size bound: a row takes at least width + 1 bytes, a piece gives at
 * most (rows − 1)(max_gap + 1) + 1 samples; a pipe has none. */
static void size_bound(void **state)
{
    (void)state;
    sky_error e;
    /* header "x_m,a_mm,b_mm\n" (14 bytes), then 32 bytes: width 3, rows <= (32 + 1)/4 = 8 */
    char *path = tu_write_temp("x_m,a_mm,b_mm\n0,1,2\n1,2,3\n2,3,4\n3,4,5\n4.5,5,6\n", ".csv");
    sky_profile_reader *r;
    assert_int_equal(sky_profile_open(path, &r, &e), SKY_OK);
    size_t bytes, rows, samples;
    assert_int_equal(sky_profile_reader_bound(r, &bytes, &rows, &samples), 1);
    assert_int_equal(bytes, 32);
    assert_int_equal(rows, 8);
    assert_int_equal(samples, (rows - 1) * (SKY_PROFILE_MAX_GAP + 1) + 1);
    sky_profile_close(r);
    unlink(path);
    free(path);
    /* the bound is reached: rows of the fewest bytes ("k,", the signal missing), the gaps the most */
    char text[4096], *q = text;
    q += sprintf(q, "x_m,a_mm\n0,0\n");
    for (int k = 1; k <= 8; k++) q += sprintf(q, "%d,\n", k);   /* 8 missing values: a short gap */
    q += sprintf(q, "9,0");                                   /* the last row without its LF */
    path = tu_write_temp(text, ".csv");
    assert_int_equal(sky_profile_open(path, &r, &e), SKY_OK);
    assert_int_equal(sky_profile_reader_bound(r, NULL, &rows, &samples), 1);
    double a[64];
    double *cols[1] = {a};
    size_t got, n = 0;
    do {
        assert_int_equal(sky_profile_next(r, cols, 64, &got, &e), SKY_OK);
        n += got;
    } while (got);
    assert_int_equal(n, 10);
    assert_int_equal(rows, 10);   /* (3·10 − 1 + 1)/3 */
    assert_true(samples >= n);
    sky_profile_close(r);
    unlink(path);
    free(path);
    /* a pipe: no bound */
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    assert_true(write(fd[1], "x_m,a_mm\n0,1\n1,2\n", 17) == 17);
    close(fd[1]);
    char dev[64];
    snprintf(dev, sizeof dev, "/dev/fd/%d", fd[0]);
    assert_int_equal(sky_profile_open(dev, &r, &e), SKY_OK);
    assert_int_equal(sky_profile_reader_bound(r, &bytes, &rows, &samples), 0);
    assert_true(bytes == SIZE_MAX && rows == SIZE_MAX && samples == SIZE_MAX);
    sky_profile_close(r);
    close(fd[0]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(units_m_mm),
        cmocka_unit_test(crlf_bom_comments),
        cmocka_unit_test(long_lines),
        cmocka_unit_test(spacing_tolerance),
        cmocka_unit_test(distance_units),
        cmocka_unit_test(time_and_series),
        cmocka_unit_test(names_case_aliases),
        cmocka_unit_test(separators),
        cmocka_unit_test(gaps_filled),
        cmocka_unit_test(ends_trimmed),
        cmocka_unit_test(jitter_resampled),
        cmocka_unit_test(mm_labelled_m),
        cmocka_unit_test(refusals_decided_by_their_line),
        cmocka_unit_test(allocation_failures),
        cmocka_unit_test(malformed),
        cmocka_unit_test(wide_header_linear),
        cmocka_unit_test(line_limits),
        cmocka_unit_test(size_bound),
    };
    return cmocka_run_group_tests_name("profile", tests, NULL, NULL);
}

/* Track profile CSV reader: good files (units, CRLF, BOM, comments, long
 * lines) and every malformed case, each with its code, file and line. */
#include "testutil.h"
#include "skytrain/profile.h"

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
 * to far better than 1e-6 of the step; a step 1e-7 off (relative) is
 * accepted, 1e-5 is not (see malformed). */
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
    char want[64];
    snprintf(want, sizeof want, "%s:3: line contains a NUL byte", path);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(units_m_mm),
        cmocka_unit_test(crlf_bom_comments),
        cmocka_unit_test(long_lines),
        cmocka_unit_test(spacing_tolerance),
        cmocka_unit_test(distance_units),
        cmocka_unit_test(time_and_series),
        cmocka_unit_test(malformed),
    };
    return cmocka_run_group_tests_name("profile", tests, NULL, NULL);
}

/* Value parsers, the INI config reader and atomic output files. */
#include "testutil.h"
#include <dirent.h>
#include <sys/stat.h>

static void numbers(void **state)
{
    (void)state;
    double v;
    assert_int_equal(sky_parse_double("2.5", &v, NULL), SKY_OK);
    assert_true(v == 2.5);
    assert_int_equal(sky_parse_double(" -1e-3 ", &v, NULL), SKY_OK);
    assert_true(v == -1e-3);
    assert_int_equal(sky_parse_double("1/3", &v, NULL), SKY_OK);
    assert_true(v == 1.0 / 3.0);
    const char *bad[] = {"", "abc", "1.2.3", "nan", "inf", "-inf", "1e400", "0x10", "1/0", "2,5", "1 2", NULL};
    for (int i = 0; bad[i]; i++) {
        sky_error e;
        if (sky_parse_double(bad[i], &v, &e) != SKY_EPARSE) fail_msg("'%s' accepted", bad[i]);
        assert_non_null(strstr(e.msg, bad[i]));
    }
    assert_int_equal(sky_parse_double("1e-400", &v, NULL), SKY_OK); /* underflow is zero */
    assert_true(v == 0.0);
}

static void speeds(void **state)
{
    (void)state;
    double v;
    assert_int_equal(sky_parse_speed("50", &v, NULL), SKY_OK);
    assert_close(v, 50 / 3.6, EPS, 0);
    assert_int_equal(sky_parse_speed("36km/h", &v, NULL), SKY_OK);
    assert_close(v, 10.0, EPS, 0);
    assert_int_equal(sky_parse_speed("13.5m/s", &v, NULL), SKY_OK);
    assert_true(v == 13.5);
    assert_int_equal(sky_parse_speed("13.5 m/s", &v, NULL), SKY_OK);
    assert_true(v == 13.5);
    assert_int_equal(sky_parse_speed("fast", &v, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_speed("10mph", &v, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_speed("m/s", &v, NULL), SKY_EPARSE);
}

static void counts_lists(void **state)
{
    (void)state;
    size_t n;
    assert_int_equal(sky_parse_count("1000", 10000, &n, NULL), SKY_OK);
    assert_int_equal(n, 1000);
    assert_int_equal(sky_parse_count("0", 10, &n, NULL), SKY_ERANGE);
    assert_int_equal(sky_parse_count("11", 10, &n, NULL), SKY_ERANGE);
    assert_int_equal(sky_parse_count("-3", 10, &n, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_count("3.5", 10, &n, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_count("99999999999999999999999", 10, &n, NULL), SKY_EPARSE);
    double v[4];
    assert_int_equal(sky_parse_list("0, 1/3,1", v, 4, &n, NULL), SKY_OK);
    assert_int_equal(n, 3);
    assert_true(v[1] == 1.0 / 3.0 && v[2] == 1.0);
    sky_error e;
    assert_int_equal(sky_parse_list("1,,2", v, 4, &n, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "item 2"));
    assert_int_equal(sky_parse_list("1,2,3,4,5", v, 4, &n, NULL), SKY_ERANGE);
}

static void ranges(void **state)
{
    (void)state;
    sky_range r;
    assert_int_equal(sky_parse_range("10:100:10", &r, NULL), SKY_OK);
    assert_int_equal(r.count, 10);
    assert_true(sky_range_value(&r, 0) == 10 && sky_range_value(&r, 9) == 100);
    /* 0.1 steps: the end is hit although 0.3/0.1 is not exact in binary */
    assert_int_equal(sky_parse_range("0:0.3:0.1", &r, NULL), SKY_OK);
    assert_int_equal(r.count, 4);
    assert_true(sky_range_value(&r, 3) == 0.3);
    /* not a whole number of steps: ends on the last point not beyond TO */
    assert_int_equal(sky_parse_range("0:1:0.3", &r, NULL), SKY_OK);
    assert_int_equal(r.count, 4);
    assert_close(sky_range_value(&r, 3), 0.9, 4 * EPS, 0);
    assert_int_equal(sky_parse_range("5:5", &r, NULL), SKY_OK);
    assert_int_equal(r.count, 1);
    sky_error e;
    assert_int_equal(sky_parse_range("1:10:0", &r, &e), SKY_ERANGE);
    assert_non_null(strstr(e.msg, "STEP > 0"));
    assert_int_equal(sky_parse_range("10:1:1", &r, NULL), SKY_ERANGE);
    assert_int_equal(sky_parse_range("1:10:-1", &r, NULL), SKY_ERANGE);
    assert_int_equal(sky_parse_range("1:10", &r, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_range("a:b:c", &r, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_range("1:2:3:4", &r, NULL), SKY_EPARSE);
    assert_int_equal(sky_parse_range("0:1e300:1e-300", &r, NULL), SKY_ERANGE);
    double x[5];
    sky_linspace(1, 2, 5, x);
    assert_true(x[0] == 1 && x[4] == 2 && x[2] == 1.5);
    sky_logspace(0.01, 100, 5, x);
    assert_true(x[0] == 0.01 && x[4] == 100);
    assert_close(x[2], 1.0, 4 * EPS, 0);
}

/* Issue 12: --speeds 50 and --speeds 10,50,80 were refused ("must be
 * FROM:TO:STEP"); --vary lc=2:3:1 silently gave lc = 2 alone. */
static void value_lists(void **state)
{
    (void)state;
    sky_range r;
    sky_error e;
    /* one value, a list: the values exactly as typed, first and last as from/to */
    assert_int_equal(sky_parse_range("50", &r, &e), SKY_OK);
    assert_int_equal(r.count, 1);
    assert_true(r.kind == SKY_RANGE_LIST && sky_range_value(&r, 0) == 50 && r.from == 50 && r.to == 50);
    assert_int_equal(sky_parse_range("10,50,80", &r, &e), SKY_OK);
    assert_int_equal(r.count, 3);
    assert_true(sky_range_value(&r, 0) == 10 && sky_range_value(&r, 1) == 50 && sky_range_value(&r, 2) == 80);
    assert_true(r.from == 10 && r.to == 80);
    assert_int_equal(sky_parse_range(" 0.1 , 1/3 ", &r, &e), SKY_OK);
    assert_true(sky_range_value(&r, 0) == 0.1 && sky_range_value(&r, 1) == 1.0 / 3.0);
    /* the list must increase, name the item, stay within SKY_LIST_MAX */
    assert_int_equal(sky_parse_range("10,50,50", &r, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "item 3 (50) is not above item 2 (50)"));
    assert_int_equal(sky_parse_range("10,x", &r, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "item 2"));
    assert_non_null(strstr(e.msg, "FROM:TO:STEP"));
    assert_int_equal(sky_parse_range("", &r, &e), SKY_EPARSE);
    char big[8 * (SKY_LIST_MAX + 1) + 8];
    size_t k = 0;
    for (int i = 0; i < SKY_LIST_MAX; i++) k += (size_t)sprintf(big + k, "%s%d", i ? "," : "", i);
    assert_int_equal(sky_parse_range(big, &r, &e), SKY_OK);
    assert_int_equal(r.count, SKY_LIST_MAX);
    assert_true(sky_range_value(&r, SKY_LIST_MAX - 1) == SKY_LIST_MAX - 1);
    sprintf(big + k, ",%d", SKY_LIST_MAX);
    assert_int_equal(sky_parse_range(big, &r, &e), SKY_ERANGE);
    assert_non_null(strstr(e.msg, "more than 256 values"));
    /* the range forms are unchanged: a list never takes a ':' */
    assert_int_equal(sky_parse_range("10:100:10", &r, &e), SKY_OK);
    assert_true(r.kind == SKY_RANGE_STEP && r.count == 10);
    assert_int_equal(sky_parse_range("1,2:3", &r, &e), SKY_EPARSE);
    /* FROM:TO:COUNT: sky_linspace's values, both ends exact, downwards too */
    assert_int_equal(sky_parse_range_count("0.05:0.6:12", 1000, &r, &e), SKY_OK);
    double x[12];
    sky_linspace(0.05, 0.6, 12, x);
    assert_int_equal(r.count, 12);
    for (size_t i = 0; i < 12; i++) assert_true(sky_range_value(&r, i) == x[i]);
    assert_int_equal(sky_parse_range_count("3:2:2", 1000, &r, &e), SKY_OK);
    assert_true(sky_range_value(&r, 0) == 3 && sky_range_value(&r, 1) == 2);
    assert_int_equal(sky_parse_range_count("2,2.5,3", 1000, &r, &e), SKY_OK);
    assert_true(r.count == 3 && sky_range_value(&r, 1) == 2.5);
    /* COUNT 1 is one value: only when FROM == TO, else it says what it would drop */
    assert_int_equal(sky_parse_range_count("2:2:1", 1000, &r, &e), SKY_OK);
    assert_true(r.count == 1 && sky_range_value(&r, 0) == 2);
    assert_int_equal(sky_parse_range_count("2:3:1", 1000, &r, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "COUNT 1 gives only FROM = 2, not TO = 3"));
    assert_int_equal(sky_parse_range_count("2:3:0", 1000, &r, &e), SKY_ERANGE);
    assert_int_equal(sky_parse_range_count("2:3:1001", 1000, &r, &e), SKY_ERANGE);
    assert_int_equal(sky_parse_range_count("2:3", 1000, &r, &e), SKY_EPARSE);
    assert_int_equal(sky_parse_range_count("2:y:3", 1000, &r, &e), SKY_EPARSE);
    assert_non_null(strstr(e.msg, "TO 'y' is not a finite number"));
    /* the map axis takes both forms through the same parser */
    sky_map_axis ax;
    assert_int_equal(sky_map_axis_parse("lc=2,2.5,3", &ax, &e), SKY_OK);
    assert_true(ax.param == sky_param_index("lc") && ax.count == 3 && ax.is_list);
    assert_true(sky_map_axis_value(&ax, 0) == 2 && sky_map_axis_value(&ax, 1) == 2.5 && sky_map_axis_value(&ax, 2) == 3);
    assert_true(ax.from == 2 && ax.to == 3);
    assert_int_equal(sky_map_axis_parse("lc=2:3:3", &ax, &e), SKY_OK);
    assert_true(!ax.is_list && sky_map_axis_value(&ax, 1) == 2.5);
    assert_int_equal(sky_map_axis_parse("lc=2:3:1", &ax, &e), SKY_EPARSE);
    assert_string_equal(e.msg, "'lc=2:3:1': COUNT 1 gives only FROM = 2, not TO = 3: give COUNT >= 2 (2:3:2 gives "
                               "both ends), or the one value alone");
    assert_int_equal(sky_map_axis_parse("b=0.3", &ax, &e), SKY_OK);
    assert_true(ax.count == 1 && sky_map_axis_value(&ax, 0) == 0.3);
}

static void config_file(void **state)
{
    (void)state;
    char *path = tu_write_temp("# the paper's improved design\n[cabin]\nb = 0.1\nlc = 2.5 ; moved up\n"
                               "speed = 10 m/s\n", ".ini");
    sky_params p = sky_params_default();
    assert_int_equal(sky_config_load(path, &p, NULL), SKY_OK);
    assert_true(p.b == 0.1 && p.lc == 2.5 && p.speed == 10.0 && p.mass == 5000);
    /* the lines that set each parameter (b on 3, lc on 4, speed on 5), 0 for the rest */
    int line_of[SKY_PARAM_COUNT];
    sky_params q = sky_params_default();
    assert_int_equal(sky_config_load_lines(path, &q, line_of, NULL), SKY_OK);
    for (int i = 0; i < SKY_PARAM_COUNT; i++) {
        int want = i == sky_param_index("b") ? 3 : i == sky_param_index("lc") ? 4 : i == sky_param_index("speed") ? 5 : 0;
        assert_int_equal(line_of[i], want);
    }
    unlink(path);
    free(path);
    const struct { const char *text; const char *want; } bad[] = {
        {"mass = 5000\nbogus = 1\n", ":2: unknown key 'bogus'"},
        {"mass = 5000\n\nlc = two\n", ":3: lc: 'two' is not a finite number"},
        {"[engine]\nmass = 1\n", ":2: unknown section [engine]"},
        {"mass 5000\n", ":1: malformed line"},
        {"speed = 50 mph\n", ":1: speed:"},
        {"b = 0.1\nlc = 2\nb = 0.2\n", ":3: key 'b' given twice"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        path = tu_write_temp(bad[i].text, ".ini");
        sky_params q = sky_params_default(), before = q;
        sky_error e;
        assert_int_equal(sky_config_load(path, &q, &e), SKY_EPARSE);
        if (!strstr(e.msg, bad[i].want) || !strstr(e.msg, path))
            fail_msg("config case %zu: message '%s' lacks '%s'", i, e.msg, bad[i].want);
        assert_memory_equal(&q, &before, sizeof q); /* nothing half-applied */
        unlink(path);
        free(path);
    }
    sky_error e;
    assert_int_equal(sky_config_load("/nonexistent/x.ini", &p, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "/nonexistent/x.ini"));
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *de;
    while ((de = readdir(d)))
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..")) n++;
    closedir(d);
    return n;
}

static void atomic_files(void **state)
{
    (void)state;
    char dir[] = "/tmp/skytrain-io-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/out.csv", dir);
    sky_atomic_file *f;
    assert_int_equal(sky_atomic_open(path, &f, NULL), SKY_OK);
    fputs("a,b\n1,2\n", sky_atomic_stream(f));
    struct stat st;
    assert_int_equal(stat(path, &st), -1); /* not there until committed */
    assert_int_equal(sky_atomic_commit(f, NULL), SKY_OK);
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_size, 8);
    mode_t mask = umask(022);
    umask(mask);
    assert_int_equal(st.st_mode & 0777, 0666 & ~mask);
    assert_int_equal(count_entries(dir), 1);
    /* abort leaves the old file untouched and no temporary */
    assert_int_equal(sky_atomic_open(path, &f, NULL), SKY_OK);
    fputs("garbage", sky_atomic_stream(f));
    sky_atomic_abort(f);
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_size, 8);
    assert_int_equal(count_entries(dir), 1);
    sky_atomic_abort(NULL);
    /* a directory that does not exist */
    sky_error e;
    assert_int_equal(sky_atomic_open("/nonexistent-dir/x.csv", &f, &e), SKY_EIO);
    assert_non_null(strstr(e.msg, "/nonexistent-dir/x.csv"));
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(numbers), cmocka_unit_test(speeds), cmocka_unit_test(counts_lists),
        cmocka_unit_test(ranges), cmocka_unit_test(value_lists), cmocka_unit_test(config_file), cmocka_unit_test(atomic_files),
    };
    return cmocka_run_group_tests_name("parse", tests, NULL, NULL);
}

/* The line machinery of the CSV readers (declared in internal.h): reading
 * lines of any length, skipping blank and comment lines, splitting at commas
 * and strict numbers, with the "PATH:LINE: what" messages they share. */
#define _POSIX_C_SOURCE 200809L   /* getline */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "internal.h"

int sky_csv_open(sky_csv_reader *r, const char *path)
{
    *r = (sky_csv_reader){0};
    r->path = path;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {   /* fopen would succeed, every read fail */
        errno = EISDIR;
        return -1;
    }
    r->f = fopen(path, "r");
    return r->f ? 0 : -1;
}

void sky_csv_close(sky_csv_reader *r)
{
    if (r->f) fclose(r->f);
    free(r->line);   /* getline's buffer is the C library's */
    r->f = NULL;
    r->line = NULL;
    r->cap = 0;
}

int sky_csv_rewind(sky_csv_reader *r)
{
    if (fseek(r->f, 0, SEEK_SET) != 0) return -1;
    clearerr(r->f);
    r->lineno = 0;
    return 0;
}

long sky_csv_next(sky_csv_reader *r)
{
    if (sky_fault_hit()) { errno = ENOMEM; return -2; }
    errno = 0;
    ssize_t n = getline(&r->line, &r->cap, r->f);
    /* getline fails with ENOMEM without setting the stream's error flag */
    if (n < 0) return ferror(r->f) || errno == ENOMEM ? -2 : -1;
    r->lineno++;
    if (n > 0 && r->line[n - 1] == '\n') r->line[--n] = '\0';
    if (n > 0 && r->line[n - 1] == '\r') r->line[--n] = '\0';
    if (r->lineno == 1 && n >= 3 && memcmp(r->line, "\xEF\xBB\xBF", 3) == 0) {
        memmove(r->line, r->line + 3, (size_t)n - 2);   /* UTF-8 byte-order mark */
        n -= 3;
    }
    return (long)n;
}

long sky_csv_next_record(sky_csv_reader *r)
{
    long len;
    while ((len = sky_csv_next(r)) >= 0 && sky_csv_skipped(r->line)) {}
    return len;
}

int sky_csv_read_error(const sky_csv_reader *r, sky_error *err)
{
    if (errno == ENOMEM)
        return sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory reading the line", r->path, r->lineno + 1);
    return sky_fail(err, SKY_EIO, "%s:%zu: read error: %s", r->path, r->lineno + 1, strerror(errno));
}

int sky_csv_header(sky_csv_reader *r, sky_error *err)
{
    long len = sky_csv_next_record(r);
    if (len == -2) return sky_csv_read_error(r, err);
    if (len == -1)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: %s", r->path, r->lineno ? r->lineno : 1,
                        r->lineno ? "no header row (only blank or comment lines)" : "empty file");
    if (strlen(r->line) != (size_t)len)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: header contains a NUL byte", r->path, r->lineno);
    if (strchr(r->line, '\r'))
        return sky_fail(err, SKY_EPARSE, "%s:%zu: CR-only line ends (old Mac format); save the file with LF or "
                        "CRLF line ends", r->path, r->lineno);
    r->header_line = r->lineno;
    return SKY_OK;
}

int sky_csv_row(sky_csv_reader *r, char **fields, size_t width, sky_error *err)
{
    long len = sky_csv_next_record(r);
    if (len == -2) return -sky_csv_read_error(r, err);
    if (len == -1) return 1;
    if (strlen(r->line) != (size_t)len)
        return -sky_fail(err, SKY_EPARSE, "%s:%zu: line contains a NUL byte", r->path, r->lineno);
    size_t nf = sky_csv_split(r->line, fields, width);
    if (nf != width)
        return -sky_fail(err, SKY_EPARSE, "%s:%zu: row has %zu field%s, the header (line %zu) has %zu", r->path,
                         r->lineno, nf, nf == 1 ? "" : "s", r->header_line, width);
    return 0;
}

static int is_blank(char c) { return c == ' ' || c == '\t'; }

int sky_csv_skipped(const char *s)
{
    while (is_blank(*s)) s++;
    return *s == '\0' || *s == '#';
}

size_t sky_csv_count_fields(const char *s)
{
    size_t k = 1;
    for (; *s; s++) k += *s == ',';
    return k;
}

char *sky_csv_trim(char *s, size_t len, size_t *out_len)
{
    while (len && is_blank(*s)) { s++; len--; }
    while (len && is_blank(s[len - 1])) len--;
    *out_len = len;
    return s;
}

size_t sky_csv_split_at(char *s, char sep, char **fields, size_t max)
{
    size_t k = 0;
    for (;;) {
        char *at = strchr(s, sep);
        size_t len = at ? (size_t)(at - s) : strlen(s), tl;
        char *t = sky_csv_trim(s, len, &tl);
        t[tl] = '\0';
        if (k < max) fields[k] = t;
        k++;
        if (!at) return k;
        s = at + 1;
    }
}

size_t sky_csv_split(char *s, char **fields, size_t max) { return sky_csv_split_at(s, ',', fields, max); }

char *sky_csv_unquote(char *s)
{
    size_t len = strlen(s);
    if (len >= 2 && s[0] == '"' && s[len - 1] == '"') {
        s[len - 1] = '\0';
        size_t tl;
        char *t = sky_csv_trim(s + 1, len - 2, &tl);
        t[tl] = '\0';
        return t;
    }
    return s;
}

int sky_csv_number(const char *s, double *out)
{
    if (*s == '\0') return SKY_CSV_NOT_NUMBER;
    for (const char *c = s; *c; c++)   /* decimal notation only: no hex */
        if (*c == 'x' || *c == 'X') return SKY_CSV_NOT_NUMBER;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0') return SKY_CSV_NOT_NUMBER;
    if (isnan(v) || (isinf(v) && errno != ERANGE)) return SKY_CSV_NOT_FINITE;
    if (errno == ERANGE && isinf(v)) return SKY_CSV_OVERFLOW;
    *out = v;   /* underflow: strtod's zero or subnormal */
    return SKY_CSV_NUMBER;
}

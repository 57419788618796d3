/* The line machinery of the CSV readers (declared in internal.h): reading
 * lines (up to 16 MiB, no NUL byte), skipping blank and comment lines,
 * splitting at commas and strict numbers, with the "PATH:LINE: what"
 * messages they share. */
#define _POSIX_C_SOURCE 200809L   /* fileno, read */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "internal.h"

int sky_csv_open(sky_csv_reader *r, const char *path)
{
    *r = (sky_csv_reader){0};
    r->path = path;
    r->size = -1;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {   /* fopen would succeed, every read fail */
        errno = EISDIR;
        return -1;
    }
    r->f = fopen(path, "r");
    if (!r->f) return -1;
    if (fstat(fileno(r->f), &st) == 0 && S_ISREG(st.st_mode)) r->size = (long long)st.st_size;
    return 0;
}

void sky_csv_close(sky_csv_reader *r)
{
    if (r->f) fclose(r->f);
    sky_free(r->line);
    sky_free(r->buf);
    r->f = NULL;
    r->line = r->buf = NULL;
    r->cap = 0;
}

int sky_csv_rewind(sky_csv_reader *r)
{
    if (lseek(fileno(r->f), 0, SEEK_SET) < 0) return -1;
    r->bpos = r->blen = 0;
    r->eof = 0;
    r->offset = 0;
    r->lineno = 0;
    return 0;
}

/* A failed line: why (errno, SKY_CSV_NUL or SKY_CSV_LONG) for sky_csv_read_error. */
static long line_fails(sky_csv_reader *r, int why, int errnum)
{
    r->bad = why;
    errno = errnum;
    return -2;
}

/* The bytes of the next line go straight from the file (read(2), so a pipe
 * delivers what it has) through a 64 KiB buffer into r->line, checked for
 * NUL bytes and the length limit as they come: a binary file or a file
 * without line ends costs one buffer and at most the limit, not its size. */
long sky_csv_next(sky_csv_reader *r)
{
    if (sky_fault_hit()) return line_fails(r, 0, ENOMEM);
    if (!r->buf && !(r->buf = sky_malloc(SKY_CSV_BUF))) return line_fails(r, 0, ENOMEM);
    size_t n = 0;
    int any = 0;
    for (;;) {
        if (r->bpos == r->blen) {
            if (r->eof) break;
            ssize_t got;
            do got = read(fileno(r->f), r->buf, SKY_CSV_BUF); while (got < 0 && errno == EINTR);
            if (got < 0) return line_fails(r, 0, errno);
            r->bpos = 0;
            r->blen = (size_t)got;
            if (got == 0) { r->eof = 1; break; }
        }
        any = 1;
        const char *at = r->buf + r->bpos, *nl = memchr(at, '\n', r->blen - r->bpos);
        size_t chunk = nl ? (size_t)(nl - at) : r->blen - r->bpos;
        const char *nul = memchr(at, '\0', chunk);
        if (nul) {
            r->bad_at = n + (size_t)(nul - at) + 1;
            return line_fails(r, SKY_CSV_NUL, 0);
        }
        if (chunk > SKY_CSV_LINE_MAX - n) {
            /* bad_at: 1 if it holds a CR (CR-only line ends), else 0 */
            r->bad_at = (n && memchr(r->line, '\r', n)) || memchr(at, '\r', chunk);
            return line_fails(r, SKY_CSV_LONG, 0);
        }
        if (n + chunk + 1 > r->cap) {   /* grow by doubling, to the limit */
            size_t cap = r->cap ? r->cap : 256;
            while (cap < n + chunk + 1) cap *= 2;
            if (cap > SKY_CSV_LINE_MAX + 1) cap = SKY_CSV_LINE_MAX + 1;
            char *grown = sky_realloc(r->line, cap);
            if (!grown) return line_fails(r, 0, ENOMEM);
            r->line = grown;
            r->cap = cap;
        }
        memcpy(r->line + n, at, chunk);
        n += chunk;
        r->bpos += chunk + (nl != NULL);
        r->offset += chunk + (nl != NULL);
        if (nl) break;
    }
    if (!any) return -1;
    r->line[n] = '\0';
    r->lineno++;
    if (n > 0 && r->line[n - 1] == '\r') r->line[--n] = '\0';
    if (r->lineno == 1 && n >= 3 && memcmp(r->line, "\xEF\xBB\xBF", 3) == 0) {
        memmove(r->line, r->line + 3, n - 2);   /* UTF-8 byte-order mark */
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
    size_t line = r->lineno + 1;
    if (r->bad == SKY_CSV_NUL)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: line contains a NUL byte (byte %zu of the line): a binary file, "
                        "not CSV text", r->path, line, r->bad_at);
    if (r->bad == SKY_CSV_LONG)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: line longer than %u bytes%s", r->path, line, SKY_CSV_LINE_MAX,
                        r->bad_at ? ": it holds CR characters, so CR-only line ends (old Mac format)? save the "
                                    "file with LF or CRLF line ends"
                                  : " (the limit of a CSV line; a file without line ends?)");
    if (errno == ENOMEM)
        return sky_fail(err, SKY_ENOMEM, "%s:%zu: out of memory reading the line", r->path, line);
    return sky_fail(err, SKY_EIO, "%s:%zu: read error: %s", r->path, line, strerror(errno));
}

int sky_csv_header(sky_csv_reader *r, sky_error *err)
{
    long len = sky_csv_next_record(r);
    if (len == -2) return sky_csv_read_error(r, err);
    if (len == -1)
        return sky_fail(err, SKY_EPARSE, "%s:%zu: %s", r->path, r->lineno ? r->lineno : 1,
                        r->lineno ? "no header row (only blank or comment lines)" : "empty file");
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

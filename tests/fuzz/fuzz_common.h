/* Shared helpers of the libFuzzer targets (tests/fuzz/fuzz_*.c) and of their
 * regression runner (tests/test_fuzz_corpus.c, which #includes the targets).
 *
 * The file-based parsers take a path: each input is written to one memfd per
 * process (rewritten for every input) and handed over as /proc/self/fd/N, so
 * no file system is touched.  Invariant violations call FUZZ_CHECK, which is
 * __builtin_trap(): libFuzzer reports it as a crash, the runner dies. */
#ifndef SKYTRAIN_FUZZ_COMMON_H
#define SKYTRAIN_FUZZ_COMMON_H

#ifndef _GNU_SOURCE
#define _GNU_SOURCE   /* memfd_create */
#endif
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include "skytrain.h"

#define FUZZ_CHECK(cond)                                                                           \
    do {                                                                                           \
        if (!(cond)) __builtin_trap();                                                             \
    } while (0)

/* The per-process input file: its path and descriptor. */
typedef struct fuzz_file {
    int fd;
    char path[64];
} fuzz_file;

static fuzz_file fuzz_file_g = {-1, ""};

/* Write data[0..size) as the whole content of the input file; returns its
 * path (valid for the process's lifetime). */
__attribute__((unused)) static const char *fuzz_write(const uint8_t *data, size_t size)
{
    if (fuzz_file_g.fd < 0) {
        fuzz_file_g.fd = memfd_create("skytrain-fuzz", 0);
        FUZZ_CHECK(fuzz_file_g.fd >= 0);
        snprintf(fuzz_file_g.path, sizeof fuzz_file_g.path, "/proc/self/fd/%d", fuzz_file_g.fd);
    }
    FUZZ_CHECK(ftruncate(fuzz_file_g.fd, 0) == 0);
    size_t off = 0;
    while (off < size) {
        ssize_t w = pwrite(fuzz_file_g.fd, data + off, size - off, (off_t)off);
        FUZZ_CHECK(w > 0);
        off += (size_t)w;
    }
    return fuzz_file_g.path;
}

/* Lines in data as a line reader counts them (LF-terminated, plus a last
 * unterminated one); at least 1. */
__attribute__((unused)) static size_t fuzz_lines(const uint8_t *data, size_t size)
{
    size_t n = 0;
    for (size_t i = 0; i < size; i++) n += data[i] == '\n';
    if (size && data[size - 1] != '\n') n++;
    return n ? n : 1;
}

/* Bytes of data up to and including the line-th LF (or all of it). */
__attribute__((unused)) static size_t fuzz_prefix(const uint8_t *data, size_t size, size_t line)
{
    size_t n = 0;
    for (size_t i = 0; i < size; i++)
        if (data[i] == '\n' && ++n == line) return i + 1;
    return size;
}

/* A failed call: rc != 0, err.code == rc, a non-empty NUL-terminated message. */
__attribute__((unused)) static void fuzz_check_error(int rc, const sky_error *e)
{
    FUZZ_CHECK(rc != 0);
    FUZZ_CHECK(e->code == rc);
    FUZZ_CHECK(memchr(e->msg, '\0', sizeof e->msg) != NULL);
    FUZZ_CHECK(e->msg[0] != '\0');
}

/* The line a "PATH:LINE: what" message names, or 0 if it does not start so. */
__attribute__((unused)) static size_t fuzz_msg_line(const char *msg, const char *path)
{
    size_t pl = strlen(path);
    if (strncmp(msg, path, pl) != 0 || msg[pl] != ':') return 0;
    const char *p = msg + pl + 1;
    size_t line = 0;
    if (*p < '0' || *p > '9') return 0;
    while (*p >= '0' && *p <= '9') {
        line = line * 10 + (size_t)(*p - '0');
        if (line > ((size_t)1 << 40)) return 0;
        p++;
    }
    if (p[0] != ':' || p[1] != ' ' || p[2] == '\0') return 0;
    return line;
}

/* A parse error names the input file and a line that exists in it; returns
 * that line. */
__attribute__((unused)) static size_t fuzz_check_parse_error(const sky_error *e, const char *path,
                                                             const uint8_t *data, size_t size)
{
    size_t line = fuzz_msg_line(e->msg, path);
    FUZZ_CHECK(line >= 1);
    FUZZ_CHECK(line <= fuzz_lines(data, size));
    return line;
}

/* A NUL-terminated copy of data (the caller frees). */
__attribute__((unused)) static char *fuzz_strndup(const uint8_t *data, size_t size)
{
    char *s = malloc(size + 1);
    FUZZ_CHECK(s != NULL);
    if (size) memcpy(s, data, size);
    s[size] = '\0';
    return s;
}

#endif

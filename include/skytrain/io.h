/* skytrain — output files that appear whole or not at all.
 *
 * sky_atomic_open creates a temporary file beside PATH; the caller writes to
 * its stream (or lets another library write to its temporary path);
 * sky_atomic_commit flushes, closes and renames it onto PATH; any failure, or
 * sky_atomic_abort, removes the temporary file, so a reader never sees a
 * half-written output.  PATH "-" means standard output: the stream is stdout
 * and commit only flushes it.  A PATH that exists but is not a regular file
 * (/dev/null, a FIFO, /dev/stdout) is written in place; a symbolic link is
 * followed (its target is replaced, the link kept); an existing file keeps
 * its permissions, and one the caller may not write is refused.
 *
 * The temporary file is ".NAME.XXXXXX" in PATH's directory, NAME cut so that
 * it stays within the directory's NAME_MAX (a 255-byte NAME works).  Every
 * temporary file not yet committed or aborted is listed in a registry (up to
 * 16 at once) that sky_atomic_remove_all empties, from a signal handler too.
 */
#ifndef SKYTRAIN_IO_H
#define SKYTRAIN_IO_H

#include <stdio.h>
#include "error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sky_atomic_file sky_atomic_file;

/* SKY_EIO (directory missing, not writable, ...) with the path in err. */
int sky_atomic_open(const char *path, sky_atomic_file **out, sky_error *err);
FILE *sky_atomic_stream(sky_atomic_file *f);
/* The name to write to for writers that take a file name: the temporary
 * file, or PATH itself when it is written in place; NULL for "-". */
const char *sky_atomic_temp_path(const sky_atomic_file *f);
/* The final path as given to sky_atomic_open. */
const char *sky_atomic_path(const sky_atomic_file *f);
/* Flush, close, rename.  Frees f in every case; on failure the temporary
 * file is removed and SKY_EIO returned.  After sky_atomic_close only the
 * rename is left to do. */
int sky_atomic_commit(sky_atomic_file *f, sky_error *err);
/* Flush and close the temporary file, reporting any write error (e.g. EFBIG,
 * ENOSPC), but do not move it into place yet: a later sky_atomic_commit does
 * (or sky_atomic_abort removes it).  On failure the temporary file is
 * removed, f freed and SKY_EIO returned.  For stdout and files written in
 * place it does nothing (their commit flushes). */
int sky_atomic_close(sky_atomic_file *f, sky_error *err);
/* Remove every temporary file of an atomic output not yet committed or
 * aborted (the outputs themselves are untouched).  Async-signal-safe: meant
 * for a signal handler that ends the program.  The sky_atomic_file objects
 * stay valid: sky_atomic_abort frees them, sky_atomic_commit fails (SKY_EIO,
 * nothing to move into place); a file opened afterwards removes its own
 * temporary file at once, so that its commit fails too. */
void sky_atomic_remove_all(void);
/* Close and remove the temporary file, free f.  NULL is a no-op. */
void sky_atomic_abort(sky_atomic_file *f);

#ifdef __cplusplus
}
#endif
#endif

/* sweep: the resumable output file. Rows go to OUT.part under an advisory lock; its first line
 * carries the command's identity; a rerun of the same command checks every row already there
 * (against the grid) and continues after the last one; OUT appears, by rename, only complete. */
/* lockf is XSI, beyond POSIX 2008 base; sync_file_range is Linux's (used only where defined) */
#define _GNU_SOURCE 1

#include "sweep_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void sweep_header_line(const MoleGrid* g, const MoleSweepOptions* opt, uint64_t id, long lo,
                       long hi, char* buf, size_t size)
{
    char grid[2048], run[128] = "";
    mole_grid_describe(g, grid, sizeof grid);
    /* engine options only when given, so the common header stays short */
    if (opt->run.dt > 0 || opt->run.rtol > 0 || opt->run.atol > 0)
        snprintf(run, sizeof run, " dt_s=%g rtol=%g atol=%g", opt->run.dt, opt->run.rtol,
                 opt->run.atol);
    int n = snprintf(buf, size,
                     "# molesim %s sweep scene=%s engine=%s%s grid=%s groups=%ld "
                     "id=%016" PRIx64,
                     MOLE_VERSION, opt->scene ? opt->scene : "paper", mole_engine_name(opt->engine),
                     run, grid[0] ? grid : "none", g->groups, id);
    if (g->drive && n > 0 && (size_t)n < size) {
        char d[512];
        mole_drive_describe(g->drive, d, sizeof d);
        n += snprintf(buf + n, size - (size_t)n, " drive: %s", d);
    }
    if (opt->shard_count > 0 && n > 0 && (size_t)n < size)
        snprintf(buf + n, size - (size_t)n, " shard=%d/%d rows=%ld:%ld", opt->shard_index,
                 opt->shard_count, lo, hi);
}

bool sweep_header_token(const char* line, const char* name, char* out, size_t size)
{
    char pat[32];
    snprintf(pat, sizeof pat, " %s=", name);
    const char* p = strstr(line, pat);
    if (!p)
        return false;
    p += strlen(pat);
    size_t n = strcspn(p, " \r\n");
    if (n >= size)
        return false;
    memcpy(out, p, n);
    out[n] = '\0';
    return true;
}

MoleStatus sweep_read_header(MoleCsv* r, char* header, size_t size, const char* columns,
                             MoleError* err)
{
    MoleStatus st;
    r->max_line = SWEEP_HEADER_MAX;
    if (!mole_csv_next(r, &st, err) || strncmp(r->text, "# molesim ", 10) != 0 || !r->complete ||
        r->len > size) {
        if (st == MOLE_OK)
            st = mole_error(err, MOLE_ERR_INVALID, "%s: not a molesim sweep file", r->name);
        return st;
    }
    memcpy(header, r->text, r->len - 1);
    header[r->len - 1] = '\0';
    if (!mole_csv_next(r, &st, err) || !r->complete || r->cr ||
        r->len - 1 != strlen(columns) || strncmp(r->text, columns, r->len - 1) != 0) {
        if (st == MOLE_OK)
            st = mole_error(err, MOLE_ERR_INVALID, "%s:%ld: its columns are not this molesim's",
                            r->name, r->line);
        return st;
    }
    return MOLE_OK;
}

/* reads the rows after the header from group lo on, each checked against the grid, into h;
 * *end gets the offset just after the last good row. A last line cut by the end of the file
 * (an interrupted write) ends the rows; any other bad line is refused with its line number. */
static MoleStatus scan_rows(MoleCsv* r, const MoleGrid* g, uint32_t seed, long lo, long hi,
                            ChunkHead* h, long* end, MoleError* err)
{
    r->max_line = 4 * SWEEP_ROW_MAX;
    *end = r->offset;
    sweep_head_init(h);
    RowCache cache = {.valid = {false}};
    MoleStatus st = MOLE_OK;
    while (mole_csv_next(r, &st, err)) {
        long want = lo + (long)h->rows;
        if (!r->complete)
            break;
        if (want >= hi) {
            st =
                mole_error(err, MOLE_ERR_INVALID, "%s:%ld: a row beyond the %ld rows of this sweep",
                           r->name, r->line, hi - lo);
            break;
        }
        if ((st = sweep_row_read(r, g, seed, want, &cache, h, err)) != MOLE_OK)
            break;
        *end = r->offset;
    }
    if (st != MOLE_OK) {
        MoleError e2 = err ? *err : (MoleError){{0}};
        st = mole_error(err, st, "%s: remove the file to recompute", e2.msg);
    }
    return st;
}

typedef enum FileCheck { FILE_MATCH, FILE_OTHER, FILE_FOREIGN } FileCheck;

/* compares the header of an existing sweep file (read by r) with this command's */
static FileCheck check_header(MoleCsv* r, const char* header, const char* columns)
{
    char line[SWEEP_HEADER_MAX], a[64], b[64];
    if (sweep_read_header(r, line, sizeof line, columns, NULL) != MOLE_OK ||
        !sweep_header_token(line, "id", a, sizeof a))
        return FILE_FOREIGN;
    if (!sweep_header_token(header, "id", b, sizeof b) || strcmp(a, b) != 0)
        return FILE_OTHER;
    /* a shard's place is part of what it computes */
    bool sa = sweep_header_token(line, "shard", a, sizeof a),
         sb = sweep_header_token(header, "shard", b, sizeof b);
    if (sa != sb || (sa && strcmp(a, b) != 0))
        return FILE_OTHER;
    return FILE_MATCH;
}

static MoleStatus refuse(MoleError* err, const char* path, FileCheck c, const char* header)
{
    char id[64] = "?";
    sweep_header_token(header, "id", id, sizeof id);
    if (c == FILE_FOREIGN)
        return mole_error(err, MOLE_ERR_INVALID,
                          "%s exists and is not a molesim sweep file; "
                          "remove it or choose another --out",
                          path);
    return mole_error(err, MOLE_ERR_INVALID,
                      "%s holds a different sweep (this command is "
                      "id=%s); remove it or choose another --out",
                      path, id);
}

/* closes o's stream (when open) and frees its buffer */
static void output_drop(SweepOutput* o)
{
    if (o->f)
        fclose(o->f);
    o->f = NULL;
    free(o->buf);
    o->buf = NULL;
}

int sweep_output_open(const char* path, const char* header, const MoleGrid* g, long lo, long hi,
                      SweepOutput* o, long* resume_at, MoleSweepSummary* sum, MoleError* err)
{
    memset(o, 0, sizeof *o);
    o->fd = -1;
    *resume_at = lo;
    uint32_t seed = 0;
    bool seeded = sweep_header_seed(header, &seed); /* this command's header has its id */
    MOLE_ASSERT(seeded);
    /* a device or fifo is neither read (a fifo blocks) nor replaced (issue 13 item 4) */
    MoleStatus target = mole_atomic_check_target(path, err);
    if (target != MOLE_OK)
        return target;
    MoleCsv done;
    if (mole_csv_open(&done, path, NULL) == MOLE_OK) {
        FileCheck c = check_header(&done, header, sweep_columns(g));
        if (c != FILE_MATCH) {
            mole_csv_close(&done);
            return refuse(err, path, c, header);
        }
        ChunkHead h;
        long end;
        struct stat stt;
        MoleStatus st = scan_rows(&done, g, seed, lo, hi, &h, &end, err);
        bool extra = fstat(fileno(done.f), &stt) != 0 || stt.st_size != end;
        mole_csv_close(&done);
        if (st != MOLE_OK)
            return st;
        if ((long)h.rows != hi - lo || extra)
            return mole_error(err, MOLE_ERR_INVALID,
                              "%s holds this sweep but is damaged "
                              "(%u of %ld rows readable); remove it to recompute",
                              path, h.rows, hi - lo);
        sweep_fold(sum, &h);
        sum->resumed = h.rows;
        return 1;
    }
    if (snprintf(o->part, sizeof o->part, "%s.part", path) >= (int)sizeof o->part)
        return mole_error(err, MOLE_ERR_IO, "%s: path too long", path);
    o->fd = open(o->part, O_RDWR | O_CREAT, 0666);
    if (o->fd < 0)
        return mole_error(err, MOLE_ERR_IO, "%s: cannot write: %s", o->part, strerror(errno));
    /* one writer per file: a second run of the same command must not interleave rows */
    if (lockf(o->fd, F_TLOCK, 0) != 0) {
        close(o->fd);
        o->fd = -1;
        return mole_error(err, MOLE_ERR_INVALID,
                          "%s is being written by another molesim "
                          "(locked); wait for it or choose another --out",
                          o->part);
    }
    o->f = fdopen(o->fd, "r+");
    if (!o->f) {
        close(o->fd);
        o->fd = -1;
        return mole_error(err, MOLE_ERR_IO, "%s: %s", o->part, strerror(errno));
    }
    /* rows go out in SWEEP_OUT_BUFFER writes, not stdio's 4 kB ones (700 write calls for the
     * paper grid, in the process that also reads the workers' pipes) */
    o->buf = malloc(SWEEP_OUT_BUFFER);
    if (o->buf && setvbuf(o->f, o->buf, _IOFBF, SWEEP_OUT_BUFFER) != 0) {
        free(o->buf);
        o->buf = NULL;
    }
    struct stat stt;
    long off = 0;
    char expect[8192];
    int elen = snprintf(expect, sizeof expect, "%s\n%s\n", header, sweep_columns(g));
    bool has_header = fstat(o->fd, &stt) == 0 && stt.st_size > 0;
    if (has_header && stt.st_size < elen) {
        /* cut inside its own header (killed while creating it): start afresh */
        char got[8192];
        size_t n = fread(got, 1, (size_t)stt.st_size, o->f);
        if (n == (size_t)stt.st_size && memcmp(got, expect, n) == 0)
            has_header = false;
        rewind(o->f);
    }
    if (has_header) {
        MoleCsv r;
        mole_csv_init(&r, o->f, o->part);
        FileCheck c = check_header(&r, header, sweep_columns(g));
        ChunkHead h;
        MoleStatus st = c == FILE_MATCH ? scan_rows(&r, g, seed, lo, hi, &h, &off, err) : MOLE_OK;
        mole_csv_close(&r);
        if (c != FILE_MATCH) {
            output_drop(o);
            return refuse(err, o->part, c, header);
        }
        if (st != MOLE_OK) {
            output_drop(o);
            return st;
        }
        sweep_fold(sum, &h);
        sum->resumed = h.rows;
        *resume_at = lo + h.rows;
    } else {
        if (ftruncate(o->fd, 0) != 0 || fseek(o->f, 0, SEEK_SET) != 0) {
            output_drop(o);
            return mole_error(err, MOLE_ERR_IO, "%s: %s", o->part, strerror(errno));
        }
        fputs(expect, o->f);
        fflush(o->f);
        off = ftell(o->f);
    }
    /* drop a row cut by the interruption; writing continues right after the last good row */
    if (fflush(o->f) != 0 || ftruncate(o->fd, off) != 0 || fseek(o->f, off, SEEK_SET) != 0) {
        output_drop(o);
        return mole_error(err, MOLE_ERR_IO, "%s: cannot resume: %s", o->part, strerror(errno));
    }
    return 0;
}

void sweep_output_wrote(SweepOutput* o, size_t bytes)
{
#ifdef SYNC_FILE_RANGE_WRITE
    /* start the disk on what stdio has handed the kernel, every SWEEP_WRITEBACK bytes, so
     * the fsync at the end waits for the last part only instead of the whole file (a
     * failure here is the fsync's to report) */
    o->unsynced += bytes;
    if (o->unsynced >= SWEEP_WRITEBACK) {
        sync_file_range(o->fd, 0, 0, SYNC_FILE_RANGE_WRITE);
        o->unsynced = 0;
    }
#else
    (void)o, (void)bytes;
#endif
}

MoleStatus sweep_output_commit(SweepOutput* o, const char* path, MoleError* err)
{
    bool ok = fflush(o->f) == 0 && !ferror(o->f) && fsync(o->fd) == 0;
    if (ok && mole_atomic_check_target(path, err) != MOLE_OK) {
        output_drop(o);
        return MOLE_ERR_IO;
    }
    /* rename while the lock is held, so no second writer opens the .part in between */
    ok = ok && rename(o->part, path) == 0;
    int e = errno;
    output_drop(o);
    if (!ok)
        return mole_error(err, MOLE_ERR_IO, "%s: cannot finish: %s", path, strerror(e));
    return MOLE_OK;
}

void sweep_output_close(SweepOutput* o)
{
    if (o->f)
        fflush(o->f);
    output_drop(o);
}

/* ---- the check of a row ------------------------------------------------------------------- */

uint32_t sweep_seed(uint64_t id)
{
    char text[24];
    int n = snprintf(text, sizeof text, "%016" PRIx64 ",", id);
    return mole_crc32c(0, text, (size_t)n);
}

bool sweep_header_seed(const char* header, uint32_t* seed)
{
    char id[64];
    char* end = NULL;
    if (!sweep_header_token(header, "id", id, sizeof id) || strlen(id) != 16)
        return false;
    uint64_t v = strtoull(id, &end, 16);
    if (*end != '\0')
        return false;
    /* the seed hashes the id's text: a spelling that sweep_seed would not print is no id */
    char again[24];
    snprintf(again, sizeof again, "%016" PRIx64, v);
    if (strcmp(again, id) != 0)
        return false;
    *seed = sweep_seed(v);
    return true;
}

/* crc as 8 lowercase hex digits at out (what "%08x" prints, without its cost: printf was 90%
 * of sealing a row) */
static void put_hex8(char* out, uint32_t crc)
{
    for (int i = 7; i >= 0; i--, crc >>= 4)
        out[i] = "0123456789abcdef"[crc & 0xfu];
}

char* sweep_row_seal(uint32_t seed, char* row, char* end)
{
    /* the row without its newline, then ",xxxxxxxx\n" */
    end[-1] = ',';
    put_hex8(end, mole_crc32c(seed, row, (size_t)(end - row)));
    end[8] = '\n';
    end[9] = '\0'; /* as format_row leaves it */
    return end + 9;
}

MoleStatus sweep_row_read(const MoleCsv* r, const MoleGrid* g, uint32_t seed, long want,
                          RowCache* cache, ChunkHead* h, MoleError* err)
{
    MoleStatus st = sweep_row_check(r, g, want, cache, h, err);
    if (st != MOLE_OK)
        return st;
    /* the check covers the line up to its last field; sweep_row_check refused a CR line end */
    const char* got = r->field[r->count - 1]; /* the last field, in every row kind */
    size_t covered = r->len - 1 - strlen(got);
    char want_text[9] = {0};
    put_hex8(want_text, mole_crc32c(seed, r->text, covered));
    if (strcmp(got, want_text) != 0)
        return mole_error(err, MOLE_ERR_INVALID,
                          "%s:%ld: the row of group %ld does not match its check (crc32c is "
                          "'%s', its bytes give '%s'): it was edited or damaged",
                          r->name, r->line, want, mole_text_shown(got, (char[24]){0}, 24),
                          want_text);
    return MOLE_OK;
}

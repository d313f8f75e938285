/* sweep internals shared by its files: rows.c (a group's row, checking a row read back),
 * file.c (the resumable output file), workers.c (in-process and forked workers), mpi.c (the
 * MPI backend), driver.c (mole_sweep_run), merge.c (shards joined, Figure 6 sorted) */
#ifndef MOLE_SWEEP_INTERNAL_H
#define MOLE_SWEEP_INTERNAL_H

#include <stdint.h>
#include <stdio.h>

#include "io/io.h"
#include "molesim/sweep.h"

/* longest CSV row: 21 fields of at most 24 characters, the end name and the check */
#define SWEEP_ROW_MAX 768

/* the parameter columns of a row (after `group`, in mole_sweep_columns order) */
#define SWEEP_PARAM_COUNT MOLE_PARAM_COUNT

/* column positions in a row */
enum {
    SWEEP_COL_GROUP = 0,
    SWEEP_COL_FINISHED = 1 + SWEEP_PARAM_COUNT,
    SWEEP_COL_END,
    SWEEP_COL_S,
    SWEEP_COL_BACK,
    SWEEP_COL_IMPACT,
    SWEEP_COL_VMAX,
    SWEEP_COL_IMPACTS,
    SWEEP_COL_CHECK, /* crc32c: the row's check (file.c) */
    SWEEP_COL_COUNT
};

/* ---- rows (rows.c) ------------------------------------------------------------------------ */

/* the column line of g's rows: mole_sweep_columns(), or mole_sweep_drive_columns() for a
 * sweep of drives */
const char* sweep_columns(const MoleGrid* g);

/* what a worker reports with each chunk of rows; status < 0 means it stopped on a
 * configuration error (unsupported engine option, invalid group) and the payload is the
 * message instead of rows */
typedef struct ChunkHead {
    uint32_t bytes; /* payload length */
    uint32_t rows;
    int32_t status;
    uint32_t finished;
    uint32_t failed;
    int32_t pad;
    int64_t max_group, min_group; /* -1: no finished group in the chunk */
    double max_S, min_S;          /* m, as printed (parsed back from the row's text) */
    int64_t chunk;                /* its index (forked workers: set by the worker) */
} ChunkHead;

/* everything a worker needs to compute rows; read-only after setup, so forked processes
 * and MPI ranks compute the same bytes */
typedef struct SweepCtx {
    const MoleGrid* grid;
    const MoleSweepOptions* opt;
    long lo, hi;  /* group range of this run: [lo, hi) */
    long chunk;   /* groups per chunk */
    long nchunks; /* chunks covering [lo, hi) */
    uint32_t seed; /* the check of every row starts from it (sweep_seed of the run's id) */
} SweepCtx;

/* per-worker formatting state (a cache of the printed parameter columns) */
typedef struct RowCache {
    double si[SWEEP_PARAM_COUNT];      /* the SI value last printed */
    char text[SWEEP_PARAM_COUNT][28];  /* and its text in the column's edge unit */
    unsigned char len[SWEEP_PARAM_COUNT];
    bool valid[SWEEP_PARAM_COUNT];
} RowCache;

void sweep_head_init(ChunkHead* h);

/* computes chunk c into buf (capacity >= chunk * SWEEP_ROW_MAX) and fills head */
void sweep_compute_chunk(const SweepCtx* ctx, RowCache* cache, long c, char* buf, ChunkHead* head);

/* folds a chunk's statistics into the summary, in grid order (earliest wins ties) */
void sweep_fold(MoleSweepSummary* sum, const ChunkHead* h);

/* checks the current line of r as row `want` of grid g (g NULL: the parameter columns are
 * only parsed, not compared with the grid) and adds it to h. MOLE_OK, or MOLE_ERR_INVALID with
 * "name:line: ..." saying what is wrong with it */
MoleStatus sweep_row_check(const MoleCsv* r, const MoleGrid* g, long want, RowCache* cache,
                           ChunkHead* h, MoleError* err);

/* the parameter columns of the current line of r set on the paper preset, as `--set` would
 * set them: MOLE_ERR_INVALID "name:line: ..." when one is not a valid value */
MoleStatus sweep_row_params(const MoleCsv* r, MoleParams* p, MoleError* err);

/* ---- the output file (file.c) ------------------------------------------------------------ */

/* A row's last field, crc32c, is 8 lowercase hex digits: the CRC-32C of the sweep's
 * id as its header prints it, a comma, then the row's bytes up to and including the comma
 * before the check. A row is checkable on its own (the .part of an interrupted run), cannot
 * move between sweeps (the id), and a well-formed edit of a result is seen. */

/* the CRC of "ID," for the id a header prints */
uint32_t sweep_seed(uint64_t id);
/* the seed of a header line's id=; false when it has none */
bool sweep_header_seed(const char* header, uint32_t* seed);
/* row..end is a formatted row ending in '\n' (end just after it): its check is inserted
 * before the newline; returns the new end (9 bytes further) */
char* sweep_row_seal(uint32_t seed, char* row, char* end);
/* sweep_row_check, then the row's check against seed: MOLE_ERR_INVALID "name:line: the row
 * of group N does not match its check ..." for a row edited or damaged */
MoleStatus sweep_row_read(const MoleCsv* r, const MoleGrid* g, uint32_t seed, long want,
                          RowCache* cache, ChunkHead* h, MoleError* err);

/* longest header line of a sweep file (16 axes of at most ~100 characters and the rest) */
#define SWEEP_HEADER_MAX 4096

/* reads a sweep file's two header lines with r: the first (without its newline) into header
 * (size bytes), then the column line, checked against columns (sweep_columns). MOLE_ERR_INVALID "name: not a molesim sweep
 * file" or "name:2: its columns are not this molesim's", or r's read error */
MoleStatus sweep_read_header(MoleCsv* r, char* header, size_t size, const char* columns,
                             MoleError* err);

/* the value of ` name=` in a header line (up to the next space) into out; false if absent
 * or longer than size */
bool sweep_header_token(const char* line, const char* name, char* out, size_t size);

/* the first line: human-readable command and its identity; a shard adds its place */
void sweep_header_line(const MoleGrid* g, const MoleSweepOptions* opt, uint64_t id, long lo,
                       long hi, char* buf, size_t size);

/* an open output: the .part file under lock, positioned after its last good row */
typedef struct SweepOutput {
    FILE* f;
    int fd;
    char* buf; /* f's buffer, SWEEP_OUT_BUFFER bytes (NULL: stdio's own) */
    size_t unsynced; /* bytes written since the last writeback was started */
    char part[4096];
} SweepOutput;

/* the output stream's buffer */
#define SWEEP_OUT_BUFFER (256 * 1024)

/* opens OUT for this command: 1 when OUT is already complete (summary filled), 0 when rows
 * from *resume_at on are to be written to o->f, < 0 (a MoleStatus) on refusal or error */
int sweep_output_open(const char* path, const char* header, const MoleGrid* g, long lo, long hi,
                      SweepOutput* o, long* resume_at, MoleSweepSummary* sum, MoleError* err);
/* after `bytes` more of rows went to o->f: every SWEEP_WRITEBACK bytes, starts the disk
 * writing them (where the system can; the commit's fsync still waits for all) */
#define SWEEP_WRITEBACK (1024 * 1024)
void sweep_output_wrote(SweepOutput* o, size_t bytes);
/* makes the complete file appear under its name */
MoleStatus sweep_output_commit(SweepOutput* o, const char* path, MoleError* err);
/* closes without committing (the .part stays for a rerun) */
void sweep_output_close(SweepOutput* o);

/* ---- where rows go (driver.c) ------------------------------------------------------------ */

/* the writing process's end: the sink writes payloads, folds statistics and reports progress */
typedef struct SweepSink {
    FILE* f; /* NULL: rows are dropped (summary only) */
    SweepOutput* out; /* f's output file; NULL when f is a stream or NULL */
    MoleSweepSummary* sum;
    const MoleSweepOptions* opt;
    long total, done; /* groups of the run, groups written (this call + resumed) */
    double t0;
} SweepSink;

/* writes a chunk; MOLE_ERR_IO on a write error, MOLE_ERR_CANCELLED once *opt->cancel is set */
MoleStatus sweep_sink_emit(SweepSink* s, const char* bytes, const ChunkHead* h, MoleError* err);

/* true once the caller's cancel flag is set */
bool sweep_cancelled(const MoleSweepOptions* opt);

/* ---- workers (workers.c, mpi.c) ---------------------------------------------------------- */

/* the chunks computed in this process, in order */
MoleStatus sweep_run_inprocess(const SweepCtx* ctx, SweepSink* sink, MoleError* err);
/* the chunks over `jobs` processes (this one and jobs - 1 forked), written in grid order */
MoleStatus sweep_run_forked(const SweepCtx* ctx, int jobs, SweepSink* sink, MoleError* err);

/* MPI backend: splits the chunks over the ranks; rank 0 writes through the sink (NULL on other
 * ranks). Defined in mpi.c when built with MOLE_MPI. */
MoleStatus sweep_mpi_drive(const SweepCtx* ctx, SweepSink* sink, MoleError* err);
/* broadcasts a value from rank 0 (used for the resume point and for refusals) */
long sweep_mpi_bcast_long(long v);
int sweep_mpi_rank(void);
int sweep_mpi_size(void);

#endif

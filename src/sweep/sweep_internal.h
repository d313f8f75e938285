/* sweep internals shared by the process backend (sweep.c) and the MPI backend (mpi.c) */
#ifndef MOLE_SWEEP_INTERNAL_H
#define MOLE_SWEEP_INTERNAL_H

#include <stdint.h>
#include <stdio.h>

#include "sweep.h"

/* longest CSV row: 21 fields of at most 24 characters plus the end name */
#define SWEEP_ROW_MAX 768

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
} ChunkHead;

/* everything a worker needs to compute rows; read-only after setup, so forked processes
 * and MPI ranks compute the same bytes */
typedef struct SweepCtx {
    const MoleGrid* grid;
    const MoleSweepOptions* opt;
    long lo, hi;  /* group range of this run: [lo, hi) */
    long chunk;   /* groups per chunk */
    long nchunks; /* chunks covering [lo, hi) */
} SweepCtx;

/* per-worker formatting state (a cache of the printed parameter columns) */
typedef struct RowCache {
    double value[16];
    char text[16][28];
    bool valid[16];
} RowCache;

/* computes chunk c into buf (capacity >= chunk * SWEEP_ROW_MAX) and fills head */
void sweep_compute_chunk(const SweepCtx* ctx, RowCache* cache, long c, char* buf, ChunkHead* head);

/* folds a chunk's statistics into the summary, in grid order (earliest wins ties) */
void sweep_fold(MoleSweepSummary* sum, const ChunkHead* h);

/* the value of ` name=` in a header line (up to the next space) into out; false if absent
 * or longer than size */
bool sweep_header_token(const char* line, const char* name, char* out, size_t size);

/* where rows go in the writing process: the sink writes payloads, folds statistics and draws
 * progress */
typedef struct SweepSink {
    FILE* f; /* NULL: rows are dropped (summary only) */
    MoleSweepSummary* sum;
    long total, done; /* groups of the run, groups written (this call + resumed) */
    bool progress;
    double t0, last_draw;
} SweepSink;

MoleStatus sweep_sink_emit(SweepSink* s, const char* bytes, const ChunkHead* h, MoleError* err);

/* MPI backend: splits the chunks over the ranks; rank 0 writes through the sink (NULL on other
 * ranks). Defined in mpi.c when built with MOLE_MPI. */
MoleStatus sweep_mpi_drive(const SweepCtx* ctx, SweepSink* sink, MoleError* err);
/* broadcasts a value from rank 0 (used for the resume point and for refusals) */
long sweep_mpi_bcast_long(long v);
int sweep_mpi_rank(void);
int sweep_mpi_size(void);

#endif

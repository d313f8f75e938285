/* sweep: mole_sweep_run, the driver: the run's range (whole grid or shard), the output file,
 * the backend (in-process, forked or MPI) and the sink every backend writes through */
#include "sweep_internal.h"

#include <errno.h>
#include <string.h>

bool sweep_cancelled(const MoleSweepOptions* opt)
{
    return opt->cancel && *opt->cancel != 0;
}

static void report_progress(const SweepSink* s, bool last)
{
    MoleSweepProgress p = {.done = s->done,
                           .total = s->total,
                           .resumed = s->sum->resumed,
                           .elapsed = mole_wall_seconds() - s->t0,
                           .last = last};
    s->opt->progress(s->opt->data, &p);
}

MoleStatus sweep_sink_emit(SweepSink* s, const char* bytes, const ChunkHead* h, MoleError* err)
{
    if (s->f && h->bytes > 0 && fwrite(bytes, 1, h->bytes, s->f) != h->bytes)
        return mole_error(err, MOLE_ERR_IO, "cannot write the sweep's rows: %s", strerror(errno));
    if (s->out)
        sweep_output_wrote(s->out, h->bytes);
    sweep_fold(s->sum, h);
    s->done += h->rows;
    if (s->opt->progress)
        report_progress(s, false);
    if (sweep_cancelled(s->opt))
        return mole_error(err, MOLE_ERR_CANCELLED,
                          "cancelled after %ld of %ld rows; the rows so far are kept: rerun the "
                          "same command to continue",
                          s->done, s->total);
    return MOLE_OK;
}

static long chunk_size(long groups, int jobs)
{
    /* small enough that J workers stay busy to the end and a pipe holds a few chunks, large
     * enough that the per-chunk cost (a read, a write, a fold) is nothing beside the rows */
    long c = groups / ((long)jobs * 16);
    if (c > 64)
        c = 64;
    return c < 1 ? 1 : c;
}

MoleStatus mole_sweep_run(const MoleGrid* g, const MoleSweepOptions* opt, MoleSweepSummary* sum,
                          MoleError* err)
{
    double t0 = mole_wall_seconds();
    memset(sum, 0, sizeof *sum);
    sum->max_group = sum->min_group = -1;
    sum->is_root = true;
    sum->id = mole_grid_identity(g, opt->engine, &opt->run);
    MOLE_ASSERT(opt->engine_fn && !opt->run.traj);
    bool mpi = opt->use_mpi && sweep_mpi_size() > 1;
    int rank = mpi ? sweep_mpi_rank() : 0;
    sum->is_root = rank == 0;

    /* the range of this run: the whole grid or shard I of N (contiguous, so shards join by
     * concatenation) */
    long lo = 0, hi = g->groups;
    if (opt->shard_count > 0) {
        if (opt->shard_index < 1 || opt->shard_index > opt->shard_count)
            return mole_error(err, MOLE_ERR_INVALID, "--shard %d/%d: I must be 1 to N",
                              opt->shard_index, opt->shard_count);
        lo = (long)((double)g->groups * (opt->shard_index - 1) / opt->shard_count);
        hi = (long)((double)g->groups * opt->shard_index / opt->shard_count);
    }
    sum->first_group = lo;
    sum->groups = hi - lo;

    char header[4096];
    sweep_header_line(g, opt, sum->id, lo, hi, header, sizeof header);
    SweepOutput o = {.f = NULL, .fd = -1};
    long start = lo;
    int opened = 0;
    MoleStatus st = MOLE_OK;
    if (rank == 0) {
        if (opt->out) {
            opened = sweep_output_open(opt->out, header, g, lo, hi, &o, &start, sum, err);
            if (opened < 0)
                st = (MoleStatus)opened; /* refusals are MOLE_ERR_INVALID, files MOLE_ERR_IO */
        } else if (opt->stream) {
            fprintf(opt->stream, "%s\n%s\n", header, sweep_columns(g));
        }
    }
    if (mpi) {
        /* every rank learns where to start, or that rank 0 refused (-1) or found it done */
        long v = sweep_mpi_bcast_long(st != MOLE_OK ? -1 : opened == 1 ? -2 : start);
        if (v == -1) {
            if (rank != 0)
                mole_error(err, MOLE_ERR_INVALID, "rank 0 refused the sweep");
            return rank == 0 ? st : MOLE_ERR_INVALID;
        }
        opened = v == -2 ? 1 : 0;
        start = v >= 0 ? v : start;
    } else if (st != MOLE_OK) {
        return st;
    }
    if (opened == 1) {
        sum->already_done = true;
        sum->wall_s = mole_wall_seconds() - t0;
        return MOLE_OK;
    }

    int jobs = mpi ? sweep_mpi_size() : (opt->jobs > 0 ? opt->jobs : mole_sweep_cores());
    if (jobs > 1024)
        jobs = 1024;
    SweepCtx ctx = {.grid = g, .opt = opt, .lo = start, .hi = hi, .seed = sweep_seed(sum->id)};
    ctx.chunk = chunk_size(hi - start, jobs);
    /* MPI: chunks of at most 16 rows (about 3.5 kB) stay below OpenMPI's shared-memory eager
     * limit (4 kB), so they go out without a rendezvous; the rendezvous path was 2-10x slower
     * here (measured: 0.25-0.98 s for the paper grid on 2 ranks against 0.07 s) */
    if (mpi && ctx.chunk > 16)
        ctx.chunk = 16;
    ctx.nchunks = (hi - start + ctx.chunk - 1) / ctx.chunk;
    if (!mpi && jobs > ctx.nchunks)
        jobs = ctx.nchunks > 0 ? (int)ctx.nchunks : 1;
    sum->jobs = jobs;

    SweepSink sink = {.f = opt->out ? o.f : opt->stream,
                      .out = opt->out && rank == 0 ? &o : NULL,
                      .sum = sum,
                      .opt = opt,
                      .total = hi - lo,
                      .done = sum->resumed,
                      .t0 = t0};
    bool progress = opt->progress && rank == 0;
    if (ctx.nchunks == 0)
        st = MOLE_OK;
    else if (mpi)
        st = sweep_mpi_drive(&ctx, rank == 0 ? &sink : NULL, err);
    else if (jobs == 1)
        st = sweep_run_inprocess(&ctx, &sink, err);
    else
        st = sweep_run_forked(&ctx, jobs, &sink, err);
    if (progress)
        report_progress(&sink, true);

    if (rank == 0 && opt->out) {
        if (st == MOLE_OK) {
            st = sweep_output_commit(&o, opt->out, err);
        } else {
            /* a configuration error before any row: leave nothing behind */
            bool empty = sum->resumed == 0 && sink.done == 0;
            sweep_output_close(&o);
            if (empty)
                remove(o.part);
        }
    } else if (rank == 0 && opt->stream) {
        fflush(opt->stream);
    }
    sum->wall_s = mole_wall_seconds() - t0;
    return st;
}


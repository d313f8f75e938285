/* sweep: the process backends. In-process: the chunks in order. Forked: J processes (this one
 * and J - 1 children) take chunks from a shared counter as each becomes free; this process
 * writes them in grid order, so the bytes do not depend on J or on who computed what; the
 * pipes' capacity bounds how far a child runs ahead, AHEAD_MAX how far this process does. */

/* sysconf(_SC_NPROCESSORS_ONLN) is a glibc extension beyond POSIX 2008; F_SETPIPE_SZ is
 * Linux's (used only where defined) */
#define _GNU_SOURCE 1

#include "sweep_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* how a forked worker ends when it cannot go on */
enum { WORKER_NOMEM = 3, WORKER_PIPE = 4, WORKER_CANCELLED = 5 };

int mole_sweep_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (int)(n > 1024 ? 1024 : n) : 1;
}

/* a chunk's rows, with room for its head in front (a forked worker writes both at once) */
static char* chunk_buffer(const SweepCtx* ctx)
{
    return malloc(sizeof(ChunkHead) + (size_t)ctx->chunk * SWEEP_ROW_MAX + SWEEP_ROW_MAX);
}

static MoleStatus fatal_from_worker(const ChunkHead* h, const char* payload, MoleError* err)
{
    return mole_error(err, (MoleStatus)h->status, "%.*s", (int)h->bytes, payload);
}

/* a computed chunk to the sink, or the worker's configuration error */
static MoleStatus deliver(SweepSink* sink, const char* buf, const ChunkHead* h, MoleError* err)
{
    return h->status < 0 ? fatal_from_worker(h, buf, err) : sweep_sink_emit(sink, buf, h, err);
}

MoleStatus sweep_run_inprocess(const SweepCtx* ctx, SweepSink* sink, MoleError* err)
{
    char* buf = chunk_buffer(ctx);
    if (!buf)
        return mole_error(err, MOLE_ERR_NOMEM, "out of memory for a chunk of rows");
    RowCache cache = {.valid = {false}};
    MoleStatus st = MOLE_OK;
    for (long c = 0; c < ctx->nchunks && st == MOLE_OK; c++) {
        ChunkHead h;
        sweep_compute_chunk(ctx, &cache, c, buf, &h);
        st = deliver(sink, buf, &h, err);
    }
    free(buf);
    return st;
}

static bool write_all(int fd, const void* data, size_t n)
{
    const char* p = data;
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return false;
        p += w, n -= (size_t)w;
    }
    return true;
}

/* 1 complete, 0 end of file before n bytes, -1 error, -2 interrupted with the cancel flag set */
static int read_all(int fd, void* data, size_t n, const MoleSweepOptions* opt)
{
    char* p = data;
    while (n > 0) {
        ssize_t r = read(fd, p, n);
        if (r < 0 && errno == EINTR) {
            if (sweep_cancelled(opt))
                return -2;
            continue;
        }
        if (r < 0)
            return -1;
        if (r == 0)
            return 0;
        p += r, n -= (size_t)r;
    }
    return 1;
}

/* the forked run's chunk counter, in memory every process shares: each process takes the
 * next chunk when it is free, so the writing process, busy with the sink as well, takes
 * fewer, and no process idles while another has several chunks left */
typedef struct Claims {
    atomic_long next;
} Claims;
/* a counter that needs a lock would not be shared by fork */
_Static_assert(ATOMIC_LONG_LOCK_FREE == 2, "the chunk counter must be lock-free");

static long claim(Claims* k)
{
    return atomic_fetch_add_explicit(&k->next, 1, memory_order_relaxed);
}

/* a forked worker: the chunks it claims, each as head + payload in one write on its pipe
 * (in increasing order). It inherits the caller's cancel flag (and whatever signal handler
 * sets it): set, it stops. */
static _Noreturn void worker_main(const SweepCtx* ctx, Claims* k, int fd)
{
    char* buf = chunk_buffer(ctx);
    if (!buf)
        _exit(WORKER_NOMEM);
    RowCache cache = {.valid = {false}};
    for (;;) {
        if (sweep_cancelled(ctx->opt))
            _exit(WORKER_CANCELLED);
        long c = claim(k);
        if (c >= ctx->nchunks)
            break;
        ChunkHead h;
        sweep_compute_chunk(ctx, &cache, c, buf + sizeof h, &h);
        h.chunk = c;
        memcpy(buf, &h, sizeof h);
        if (!write_all(fd, buf, sizeof h + h.bytes))
            _exit(WORKER_PIPE); /* the parent is gone or stopped reading */
        if (h.status < 0)
            break;
    }
    _exit(0);
}

/* the writing process's view of one forked worker */
typedef struct Worker {
    pid_t pid;   /* -1: none, or ended and waited for */
    int fd;      /* its pipe's read end; -1 once closed */
    bool peeked; /* head is its next chunk's; that chunk's rows are still in the pipe */
    ChunkHead head;
} Worker;

/* a chunk this process computed before its turn to be written */
typedef struct Ahead {
    long chunk; /* -1: a free slot */
    ChunkHead head;
    char* buf;
} Ahead;

/* how many chunks this process may compute ahead of the one it writes next (16 x 8 kB of
 * rows on the paper grid): enough to stay busy while a worker finishes that one, few enough
 * that memory stays flat in the grid */
enum { AHEAD_MAX = 16 };

static void stop_workers(Worker* wk, int jobs)
{
    for (int w = 1; w < jobs; w++) {
        if (wk[w].fd >= 0)
            close(wk[w].fd);
        wk[w].fd = -1;
        if (wk[w].pid > 0) {
            kill(wk[w].pid, SIGKILL);
            waitpid(wk[w].pid, NULL, 0);
        }
        wk[w].pid = -1;
    }
}

/* the cancel flag seen while chunk c was the next to write */
static MoleStatus cancelled_at(const SweepCtx* ctx, long c, MoleError* err)
{
    return mole_error(err, MOLE_ERR_CANCELLED,
                      "cancelled at group %ld; the rows before it are kept: rerun the same "
                      "command to continue",
                      ctx->lo + c * ctx->chunk);
}

/* why worker w's pipe ended (or broke) while chunk c was the next to write: it died, stopped
 * or was cancelled. MOLE_OK when it simply finished: its pipe ended after its last chunk. */
static MoleStatus worker_ended(const SweepCtx* ctx, Worker* wk, int w, long c, bool eof,
                               MoleError* err)
{
    long g = ctx->lo + c * ctx->chunk;
    /* cancelled: the workers are stopped by the caller, not waited for */
    if (sweep_cancelled(ctx->opt))
        return cancelled_at(ctx, c, err);
    int status = 0;
    close(wk[w].fd);
    wk[w].fd = -1;
    waitpid(wk[w].pid, &status, 0);
    wk[w].pid = -1;
    if (eof && WIFEXITED(status) && WEXITSTATUS(status) == 0)
        return MOLE_OK;
    if (WIFSIGNALED(status))
        return mole_error(err, MOLE_ERR_WORKER,
                          "worker %d died of signal %d at group %ld; the rows before it are "
                          "kept: rerun the same command to continue",
                          w, WTERMSIG(status), g);
    if (WIFEXITED(status) && WEXITSTATUS(status) == WORKER_CANCELLED)
        return mole_error(err, MOLE_ERR_WORKER,
                          "worker %d was interrupted at group %ld (its cancel flag was set); "
                          "rerun the same command to continue",
                          w, g);
    if (WIFEXITED(status) && WEXITSTATUS(status) == WORKER_NOMEM)
        return mole_error(err, MOLE_ERR_NOMEM,
                          "worker %d ran out of memory at group %ld; rerun the same command "
                          "to continue",
                          w, g);
    return mole_error(err, MOLE_ERR_WORKER,
                      "worker %d stopped (exit %d) at group %ld; rerun the same command to "
                      "continue",
                      w, WIFEXITED(status) ? WEXITSTATUS(status) : -1, g);
}

/* reads the head of the next chunk of every worker that has one ready and none read yet,
 * waiting for one when `wait` (else only looking); next is the chunk to write next. A worker
 * whose pipe ends is waited for: an error unless it finished. */
static MoleStatus read_heads(const SweepCtx* ctx, Worker* wk, struct pollfd* pf, int jobs,
                             long next, bool wait, MoleError* err)
{
    int polled = 0;
    for (int w = 1; w < jobs; w++) {
        pf[w].fd = wk[w].fd >= 0 && !wk[w].peeked ? wk[w].fd : -1;
        pf[w].events = POLLIN;
        pf[w].revents = 0;
        polled += pf[w].fd >= 0;
    }
    if (polled == 0) {
        if (!wait)
            return MOLE_OK;
        /* nothing left to wait for, yet chunk next is not here: no worker sent it */
        return mole_error(err, MOLE_ERR_WORKER,
                          "no worker sent the rows from group %ld on; rerun the same command "
                          "to continue",
                          ctx->lo + next * ctx->chunk);
    }
    if (poll(pf + 1, (nfds_t)(jobs - 1), wait ? -1 : 0) < 0) {
        if (errno != EINTR)
            return mole_error(err, MOLE_ERR_IO, "cannot wait for the workers: %s", strerror(errno));
        return sweep_cancelled(ctx->opt) ? cancelled_at(ctx, next, err) : MOLE_OK;
    }
    size_t cap = (size_t)ctx->chunk * SWEEP_ROW_MAX;
    for (int w = 1; w < jobs; w++) {
        if (pf[w].fd < 0 || pf[w].revents == 0)
            continue;
        ChunkHead* h = &wk[w].head;
        int r = read_all(wk[w].fd, h, sizeof *h, ctx->opt);
        /* a worker's chunks come in increasing order, all before next already written */
        if (r == 1 && (h->bytes > cap || h->chunk < next || h->chunk >= ctx->nchunks))
            r = -1;
        if (r == 1) {
            wk[w].peeked = true;
            continue;
        }
        MoleStatus st = worker_ended(ctx, wk, w, next, r == 0, err);
        if (st != MOLE_OK)
            return st;
    }
    return MOLE_OK;
}

MoleStatus sweep_run_forked(const SweepCtx* ctx, int jobs, SweepSink* sink, MoleError* err)
{
    Claims* k = mmap(NULL, sizeof *k, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (k == MAP_FAILED)
        return mole_error(err, MOLE_ERR_NOMEM, "cannot map the workers' chunk counter: %s",
                          strerror(errno));
    atomic_init(&k->next, 0);
    Worker* wk = calloc((size_t)jobs, sizeof *wk);
    struct pollfd* pf = calloc((size_t)jobs, sizeof *pf);
    Ahead ahead[AHEAD_MAX];
    char* buf = chunk_buffer(ctx);
    bool ok = wk && pf && buf;
    for (int a = 0; a < AHEAD_MAX; a++) {
        ahead[a].chunk = -1;
        ahead[a].buf = chunk_buffer(ctx);
        ok = ok && ahead[a].buf;
    }
    MoleStatus st = ok ? MOLE_OK : mole_error(err, MOLE_ERR_NOMEM, "out of memory for the workers");
    for (int w = 0; ok && w < jobs; w++)
        wk[w].pid = -1, wk[w].fd = -1;
    /* nothing of ours buffered may be inherited (the children end with _exit, which flushes
     * nothing, but a stream is the caller's to reuse) */
    if (ok && sink->f)
        fflush(sink->f);
    /* the parent is worker 0 itself: on J cores, J computing processes plus a parent that
     * only copies rows would leave one core shared */
    for (int w = 1; st == MOLE_OK && w < jobs; w++) {
        int p[2];
        if (pipe(p) != 0) {
            st = mole_error(err, MOLE_ERR_IO, "cannot create a pipe: %s", strerror(errno));
            break;
        }
#ifdef F_SETPIPE_SZ
        /* room for ~120 chunks of the paper grid instead of 7, so a worker runs on while this
         * process is held up by the disk (a writeback or a full page cache); where refused,
         * the default works, only with shorter runs ahead */
        fcntl(p[1], F_SETPIPE_SZ, 1024 * 1024);
#endif
        pid_t child = fork();
        if (child < 0) {
            close(p[0]), close(p[1]);
            st = mole_error(err, errno == ENOMEM ? MOLE_ERR_NOMEM : MOLE_ERR_WORKER,
                            "cannot fork a worker: %s", strerror(errno));
            break;
        }
        if (child == 0) {
            /* the child keeps only its own write end, so every pipe sees EOF when its one
             * writer ends */
            for (int v = 1; v < w; v++)
                close(wk[v].fd);
            close(p[0]);
            worker_main(ctx, k, p[1]);
        }
        close(p[1]);
        wk[w].pid = child;
        wk[w].fd = p[0];
    }
    /* rows in grid order: chunk next is written as soon as it is here, whoever computed it;
     * meanwhile this process computes chunks of its own (up to AHEAD_MAX ahead) */
    RowCache cache = {.valid = {false}};
    bool left = true; /* chunks not yet claimed */
    long next = 0;
    while (st == MOLE_OK && next < ctx->nchunks) {
        Ahead* mine = NULL;
        Ahead* room = NULL;
        for (int a = 0; a < AHEAD_MAX; a++) {
            if (ahead[a].chunk == next)
                mine = &ahead[a];
            else if (ahead[a].chunk < 0)
                room = &ahead[a];
        }
        if (mine) {
            st = deliver(sink, mine->buf, &mine->head, err);
            mine->chunk = -1;
            next++;
            continue;
        }
        int from = 0;
        for (int w = 1; w < jobs && !from; w++)
            if (wk[w].peeked && wk[w].head.chunk == next)
                from = w;
        if (from) {
            ChunkHead h = wk[from].head;
            wk[from].peeked = false;
            int r = read_all(wk[from].fd, buf, h.bytes, ctx->opt);
            st = r == 1 ? deliver(sink, buf, &h, err)
                        : worker_ended(ctx, wk, from, next, false, err);
            next++;
            continue;
        }
        /* look for arrived chunks; wait for one only when there is nothing to compute */
        bool compute = left && room;
        st = read_heads(ctx, wk, pf, jobs, next, !compute, err);
        if (st != MOLE_OK || !compute)
            continue;
        long c = claim(k);
        if (c >= ctx->nchunks) {
            left = false;
            continue;
        }
        sweep_compute_chunk(ctx, &cache, c, room->buf, &room->head);
        room->chunk = c;
    }
    if (st == MOLE_OK) {
        for (int w = 1; w < jobs; w++) {
            if (wk[w].fd >= 0)
                close(wk[w].fd);
            wk[w].fd = -1;
            if (wk[w].pid > 0)
                waitpid(wk[w].pid, NULL, 0);
            wk[w].pid = -1;
        }
    }
    if (wk)
        stop_workers(wk, jobs);
    for (int a = 0; a < AHEAD_MAX; a++)
        free(ahead[a].buf);
    free(buf);
    free(pf);
    free(wk);
    munmap(k, sizeof *k);
    return st;
}

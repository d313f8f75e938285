/* sweep: rows, forked workers, the resumable output file */

/* sysconf(_SC_NPROCESSORS_ONLN) is a glibc extension beyond POSIX 2008 */
#define _DEFAULT_SOURCE 1

#include "sweep_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* ---- rows ------------------------------------------------------------------------------- */

/* the parameter columns, in MOLE_PARAM_KEYS order without `stop` (always the paper rule in
 * the engines that sweep) */
static const char* const PARAM_KEYS[] = {"M0", "M1",   "M2", "k0", "k1", "preload", "gap",
                                         "mu", "mu_s", "N",  "g",  "e",  "t_max"};
#define PARAM_COUNT 13

/* column positions in a row */
enum {
    COL_GROUP = 0,
    COL_FINISHED = 1 + PARAM_COUNT,
    COL_END,
    COL_S,
    COL_BACK,
    COL_IMPACT,
    COL_VMAX,
    COL_IMPACTS,
    COL_COUNT
};

const char* mole_sweep_columns(void)
{
    return "group,M0_kg,M1_kg,M2_kg,k0_N_mm,k1_N_mm,preload_mm,gap_mm,mu,mu_s,N_N,g_m_s2,e,"
           "t_max_s,finished,end,S_mm,max_backward_mm,first_impact_s,housing_vmax_m_s,impacts";
}

int mole_sweep_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (int)(n > 1024 ? 1024 : n) : 1;
}

/* appends a number: 'nan' for non-finite values so every row has the same field count */
static char* put_num(char* p, double v, int digits)
{
    if (!isfinite(v))
        return p + sprintf(p, "nan");
    return p + sprintf(p, "%.*g", digits, v);
}

/* an engine status that stops the whole sweep: the same failure would repeat in every group */
static bool fatal_status(MoleStatus st)
{
    return st == MOLE_ERR_UNSUPPORTED || st == MOLE_ERR_INVALID || st == MOLE_ERR_PARSE ||
           st == MOLE_ERR_IO;
}

/* the end column of a row whose engine returned st */
static const char* end_text(MoleStatus st, const MoleStroke* s)
{
    if (st == MOLE_OK || st == MOLE_ERR_LIMIT)
        return mole_end_name(s->end);
    return mole_status_name(st);
}

/* a finished-in-rule end (not a failure) */
static bool end_ok(const char* end, size_t n)
{
    return (n == 7 && strncmp(end, "stopped", 7) == 0) ||
           (n == 21 && strncmp(end, "stopped_before_impact", 21) == 0) ||
           (n == 4 && strncmp(end, "rest", 4) == 0);
}

static void head_init(ChunkHead* h)
{
    memset(h, 0, sizeof *h);
    h->max_group = h->min_group = -1;
}

/* statistics of one row, from its printed S so that a resumed run sees the same numbers */
static void head_add(ChunkHead* h, long group, bool finished, bool failed, double S_m)
{
    h->rows++;
    h->failed += failed;
    if (!finished)
        return;
    h->finished++;
    if (!isfinite(S_m))
        return;
    if (h->max_group < 0 || S_m > h->max_S)
        h->max_group = group, h->max_S = S_m;
    if (h->min_group < 0 || S_m < h->min_S)
        h->min_group = group, h->min_S = S_m;
}

void sweep_fold(MoleSweepSummary* sum, const ChunkHead* h)
{
    sum->finished += h->finished;
    sum->failed += h->failed;
    if (h->max_group >= 0 && (sum->max_group < 0 || h->max_S > sum->max_S))
        sum->max_group = h->max_group, sum->max_S = h->max_S;
    if (h->min_group >= 0 && (sum->min_group < 0 || h->min_S < sum->min_S))
        sum->min_group = h->min_group, sum->min_S = h->min_S;
}

/* formats one row into p; returns the end */
static char* format_row(RowCache* cache, char* p, long group, const MoleParams* prm, MoleStatus st,
                        const MoleStroke* s, char** s_field)
{
    p += sprintf(p, "%ld", group);
    for (int k = 0; k < PARAM_COUNT; k++) {
        double v = 0;
        mole_params_get(prm, PARAM_KEYS[k], &v);
        /* most columns repeat from row to row: print each value once */
        if (!cache->valid[k] || memcmp(&cache->value[k], &v, sizeof v) != 0) {
            put_num(cache->text[k], v, 15);
            cache->value[k] = v;
            cache->valid[k] = true;
        }
        *p++ = ',';
        size_t n = strlen(cache->text[k]);
        memcpy(p, cache->text[k], n);
        p += n;
    }
    bool numbers = st == MOLE_OK || st == MOLE_ERR_LIMIT;
    p += sprintf(p, ",%d,%s,", s->finished && st == MOLE_OK ? 1 : 0, end_text(st, s));
    *s_field = p;
    p = put_num(p, numbers ? s->displacement / MOLE_MM : NAN, 12);
    *p++ = ',';
    p = put_num(p, numbers ? s->max_backward / MOLE_MM : NAN, 12);
    *p++ = ',';
    p = put_num(p, numbers ? s->first_impact : NAN, 12);
    *p++ = ',';
    p = put_num(p, numbers ? s->housing_vmax : NAN, 12);
    p += sprintf(p, ",%d\n", numbers ? s->impacts : 0);
    return p;
}

void sweep_compute_chunk(const SweepCtx* ctx, RowCache* cache, long c, char* buf, ChunkHead* head)
{
    head_init(head);
    long g0 = ctx->lo + c * ctx->chunk;
    long g1 = g0 + ctx->chunk < ctx->hi ? g0 + ctx->chunk : ctx->hi;
    char* p = buf;
    for (long g = g0; g < g1; g++) {
        MoleParams prm;
        MoleError err = {{0}};
        MoleStroke s;
        MoleStatus st = mole_grid_point(ctx->grid, g, &prm, &err);
        if (st == MOLE_OK) {
            st = ctx->opt->engine_fn(&prm, &ctx->opt->run, &s, &err);
        } else {
            mole_stroke_init(&s, ctx->opt->engine);
        }
        if (fatal_status(st)) {
            /* the payload becomes the message; the rows before it are dropped (the parent
             * stops at this chunk and the rows of earlier chunks are already written) */
            head_init(head);
            head->status = st;
            head->bytes = (uint32_t)snprintf(buf, SWEEP_ROW_MAX, "group %ld: %s", g,
                                             err.msg[0] ? err.msg : mole_status_name(st));
            return;
        }
        char* s_field;
        p = format_row(cache, p, g, &prm, st, &s, &s_field);
        bool finished = st == MOLE_OK && s.finished;
        head_add(head, g, finished, st != MOLE_OK, strtod(s_field, NULL) * MOLE_MM);
    }
    head->bytes = (uint32_t)(p - buf);
}

/* ---- the sink (the writing process) ----------------------------------------------------- */

static void draw_progress(SweepSink* s, bool last)
{
    double now = mole_wall_seconds();
    if (!last && now - s->last_draw < 0.2)
        return;
    s->last_draw = now;
    long fresh = s->done - s->sum->resumed;
    double rate = fresh > 0 ? (double)fresh / (now - s->t0) : 0.0;
    double left = rate > 0 ? (double)(s->total - s->done) / rate : 0.0;
    fprintf(stderr, "\rsweep: %ld/%ld groups, %.0f groups/s, %.1f s left   %s", s->done, s->total,
            rate, left, last ? "\n" : "");
    fflush(stderr);
}

MoleStatus sweep_sink_emit(SweepSink* s, const char* bytes, const ChunkHead* h, MoleError* err)
{
    if (s->f && h->bytes > 0 && fwrite(bytes, 1, h->bytes, s->f) != h->bytes)
        return mole_error(err, MOLE_ERR_IO, "cannot write the sweep's rows: %s", strerror(errno));
    sweep_fold(s->sum, h);
    s->done += h->rows;
    if (s->progress)
        draw_progress(s, false);
    return MOLE_OK;
}

/* ---- the worker backends ---------------------------------------------------------------- */

static char* chunk_buffer(const SweepCtx* ctx)
{
    return malloc((size_t)ctx->chunk * SWEEP_ROW_MAX + SWEEP_ROW_MAX);
}

static MoleStatus fatal_from_worker(const ChunkHead* h, const char* payload, MoleError* err)
{
    return mole_error(err, (MoleStatus)h->status, "%.*s", (int)h->bytes, payload);
}

static MoleStatus run_inprocess(const SweepCtx* ctx, SweepSink* sink, MoleError* err)
{
    char* buf = chunk_buffer(ctx);
    if (!buf)
        return mole_error(err, MOLE_ERR_IO, "out of memory for a chunk of rows");
    RowCache cache = {.valid = {false}};
    MoleStatus st = MOLE_OK;
    for (long c = 0; c < ctx->nchunks && st == MOLE_OK; c++) {
        ChunkHead h;
        sweep_compute_chunk(ctx, &cache, c, buf, &h);
        st = h.status < 0 ? fatal_from_worker(&h, buf, err) : sweep_sink_emit(sink, buf, &h, err);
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

/* 1 complete, 0 end of file before n bytes, -1 error */
static int read_all(int fd, void* data, size_t n)
{
    char* p = data;
    while (n > 0) {
        ssize_t r = read(fd, p, n);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0)
            return -1;
        if (r == 0)
            return 0;
        p += r, n -= (size_t)r;
    }
    return 1;
}

/* a forked worker: chunks w, w + J, w + 2J, ... each as head + payload on its pipe */
static _Noreturn void worker_main(const SweepCtx* ctx, int w, int jobs, int fd)
{
    char* buf = chunk_buffer(ctx);
    if (!buf)
        _exit(3);
    RowCache cache = {.valid = {false}};
    for (long c = w; c < ctx->nchunks; c += jobs) {
        ChunkHead h;
        sweep_compute_chunk(ctx, &cache, c, buf, &h);
        if (!write_all(fd, &h, sizeof h) || !write_all(fd, buf, h.bytes))
            _exit(4); /* the parent is gone: nothing to report to */
        if (h.status < 0)
            break;
    }
    _exit(0);
}

static void stop_workers(pid_t* pid, int* fd, int jobs)
{
    for (int w = 0; w < jobs; w++) {
        if (fd[w] >= 0)
            close(fd[w]);
        if (pid[w] > 0) {
            kill(pid[w], SIGKILL);
            waitpid(pid[w], NULL, 0);
        }
    }
}

static MoleStatus run_forked(const SweepCtx* ctx, int jobs, SweepSink* sink, MoleError* err)
{
    pid_t pid[1024];
    int fd[1024];
    for (int w = 0; w < jobs; w++)
        pid[w] = -1, fd[w] = -1;
    /* nothing buffered may be inherited: a child flushing it would duplicate rows */
    if (sink->f)
        fflush(sink->f);
    fflush(stdout);
    fflush(stderr);
    /* the parent is worker 0 itself: on J cores, J computing processes plus a parent that
     * only copies rows would leave one core shared */
    for (int w = 1; w < jobs; w++) {
        int p[2];
        if (pipe(p) != 0) {
            stop_workers(pid, fd, jobs);
            return mole_error(err, MOLE_ERR_IO, "cannot create a pipe: %s", strerror(errno));
        }
        pid_t child = fork();
        if (child < 0) {
            close(p[0]), close(p[1]);
            stop_workers(pid, fd, jobs);
            return mole_error(err, MOLE_ERR_IO, "cannot fork a worker: %s", strerror(errno));
        }
        if (child == 0) {
            /* only the parent explains an interruption */
            signal(SIGINT, SIG_DFL);
            signal(SIGTERM, SIG_DFL);
            /* the child keeps only its own write end, so every pipe sees EOF when its one
             * writer ends */
            for (int v = 1; v < w; v++)
                close(fd[v]);
            close(p[0]);
            worker_main(ctx, w, jobs, p[1]);
        }
        close(p[1]);
        pid[w] = child;
        fd[w] = p[0];
    }
    char* buf = chunk_buffer(ctx);
    MoleStatus st = buf ? MOLE_OK : mole_error(err, MOLE_ERR_IO, "out of memory");
    /* rows in grid order: chunk c comes from worker c mod J; the pipes' capacity bounds how
     * far a worker runs ahead, so memory stays flat */
    RowCache cache = {.valid = {false}};
    for (long c = 0; c < ctx->nchunks && st == MOLE_OK; c++) {
        int w = (int)(c % jobs);
        ChunkHead h;
        if (w == 0) {
            sweep_compute_chunk(ctx, &cache, c, buf, &h);
            st = h.status < 0 ? fatal_from_worker(&h, buf, err)
                              : sweep_sink_emit(sink, buf, &h, err);
            continue;
        }
        int r = read_all(fd[w], &h, sizeof h);
        if (r == 1 && h.bytes > (size_t)ctx->chunk * SWEEP_ROW_MAX)
            r = -1;
        if (r == 1)
            r = read_all(fd[w], buf, h.bytes);
        if (r != 1) {
            int status = 0;
            close(fd[w]);
            fd[w] = -1;
            waitpid(pid[w], &status, 0);
            pid[w] = -1;
            long g = ctx->lo + c * ctx->chunk;
            if (WIFSIGNALED(status))
                st = mole_error(err, MOLE_ERR_DIVERGED,
                                "worker %d died of signal %d at group %ld; the rows before it "
                                "are kept: rerun the same command to continue",
                                w, WTERMSIG(status), g);
            else
                st = mole_error(err, MOLE_ERR_DIVERGED,
                                "worker %d stopped (exit %d) at group %ld; rerun the same "
                                "command to continue",
                                w, WIFEXITED(status) ? WEXITSTATUS(status) : -1, g);
            break;
        }
        st = h.status < 0 ? fatal_from_worker(&h, buf, err) : sweep_sink_emit(sink, buf, &h, err);
    }
    free(buf);
    if (st == MOLE_OK) {
        for (int w = 1; w < jobs; w++) {
            int status = 0;
            close(fd[w]);
            fd[w] = -1;
            waitpid(pid[w], &status, 0);
            pid[w] = -1;
        }
    }
    stop_workers(pid, fd, jobs);
    return st;
}

/* ---- the output file -------------------------------------------------------------------- */

/* the first line: human-readable command and its identity; a shard adds its place */
static void header_line(const MoleGrid* g, const MoleSweepOptions* opt, uint64_t id, long lo,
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
    if (opt->shard_count > 0 && n > 0 && (size_t)n < size)
        snprintf(buf + n, size - (size_t)n, " shard=%d/%d rows=%ld:%ld", opt->shard_index,
                 opt->shard_count, lo, hi);
}

/* the value of ` name=` in a header line (up to the next space) into out */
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

/* splits a row (without its newline) into fields; returns the count */
static int split_row(char* line, char** field, int max)
{
    int n = 0;
    for (char *p = line, *comma;; p = comma + 1) {
        if (n == max)
            return max + 1;
        field[n++] = p;
        if (!(comma = strchr(p, ',')))
            return n;
        *comma = '\0';
    }
}

/* checks a row of an existing file and adds it to the statistics; false when it is not the
 * row `want` of this schema */
static bool scan_row(const char* text, long want, ChunkHead* h)
{
    char line[SWEEP_ROW_MAX];
    size_t n = strcspn(text, "\n");
    if (n >= sizeof line)
        return false;
    memcpy(line, text, n);
    line[n] = '\0';
    char* f[COL_COUNT + 1];
    long group;
    if (split_row(line, f, COL_COUNT) != COL_COUNT || !mole_parse_long(f[COL_GROUP], &group) ||
        group != want)
        return false;
    bool finished = strcmp(f[COL_FINISHED], "1") == 0;
    bool failed = !end_ok(f[COL_END], strlen(f[COL_END]));
    head_add(h, group, finished, failed, strtod(f[COL_S], NULL) * MOLE_MM);
    return true;
}

/* reads the rows after the two header lines of f from group lo on; returns the offset just
 * after the last good row and the rows in h. Stops at the first incomplete or foreign line. */
static long scan_rows(FILE* f, long lo, long hi, ChunkHead* h, bool* clean)
{
    char line[SWEEP_ROW_MAX + 2];
    long off = ftell(f);
    *clean = true;
    head_init(h);
    while (fgets(line, sizeof line, f)) {
        size_t n = strlen(line);
        if (n == 0 || line[n - 1] != '\n' || lo + (long)h->rows >= hi ||
            !scan_row(line, lo + (long)h->rows, h)) {
            *clean = false; /* a row cut by the interruption, or not ours */
            break;
        }
        off = ftell(f);
    }
    return off;
}

typedef enum FileCheck { FILE_MATCH, FILE_OTHER, FILE_FOREIGN } FileCheck;

/* compares the header of an existing sweep file with this command's */
static FileCheck check_header(FILE* f, const char* header)
{
    char line[4096], col[1024], a[64], b[64];
    if (!fgets(line, sizeof line, f) || strncmp(line, "# molesim ", 10) != 0 ||
        !sweep_header_token(line, "id", a, sizeof a))
        return FILE_FOREIGN;
    if (!sweep_header_token(header, "id", b, sizeof b) || strcmp(a, b) != 0)
        return FILE_OTHER;
    /* a shard's place is part of what it computes */
    bool sa = sweep_header_token(line, "shard", a, sizeof a),
         sb = sweep_header_token(header, "shard", b, sizeof b);
    if (sa != sb || (sa && strcmp(a, b) != 0))
        return FILE_OTHER;
    if (!fgets(col, sizeof col, f) ||
        strncmp(col, mole_sweep_columns(), strlen(mole_sweep_columns())) != 0)
        return FILE_FOREIGN;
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

/* an open output: the .part file under lock, positioned after its last good row */
typedef struct Output {
    FILE* f;
    int fd;
    char part[4096];
} Output;

/* opens OUT for this command: 1 when OUT is already complete (summary filled), 0 when rows
 * from *resume_at on are to be written to o->f, < 0 on refusal or error */
static int output_open(const char* path, const char* header, long lo, long hi, Output* o,
                       long* resume_at, MoleSweepSummary* sum, MoleError* err)
{
    memset(o, 0, sizeof *o);
    o->fd = -1;
    *resume_at = lo;
    FILE* done = fopen(path, "r");
    if (done) {
        FileCheck c = check_header(done, header);
        if (c != FILE_MATCH) {
            fclose(done);
            return refuse(err, path, c, header);
        }
        ChunkHead h;
        bool clean;
        scan_rows(done, lo, hi, &h, &clean);
        int extra = fgetc(done);
        fclose(done);
        if ((long)h.rows != hi - lo || extra != EOF)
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
    struct stat stt;
    long off = 0;
    char expect[8192];
    int elen = snprintf(expect, sizeof expect, "%s\n%s\n", header, mole_sweep_columns());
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
        FileCheck c = check_header(o->f, header);
        if (c != FILE_MATCH) {
            fclose(o->f);
            o->f = NULL;
            return refuse(err, o->part, c, header);
        }
        ChunkHead h;
        bool clean;
        off = scan_rows(o->f, lo, hi, &h, &clean);
        sweep_fold(sum, &h);
        sum->resumed = h.rows;
        *resume_at = lo + h.rows;
    } else {
        if (ftruncate(o->fd, 0) != 0 || fseek(o->f, 0, SEEK_SET) != 0) {
            fclose(o->f);
            o->f = NULL;
            return mole_error(err, MOLE_ERR_IO, "%s: %s", o->part, strerror(errno));
        }
        fputs(expect, o->f);
        fflush(o->f);
        off = ftell(o->f);
    }
    /* drop a row cut by the interruption; writing continues right after the last good row */
    if (fflush(o->f) != 0 || ftruncate(o->fd, off) != 0 || fseek(o->f, off, SEEK_SET) != 0) {
        fclose(o->f);
        o->f = NULL;
        return mole_error(err, MOLE_ERR_IO, "%s: cannot resume: %s", o->part, strerror(errno));
    }
    return 0;
}

/* makes the complete file appear under its name */
static MoleStatus output_commit(Output* o, const char* path, MoleError* err)
{
    bool ok = fflush(o->f) == 0 && !ferror(o->f) && fsync(o->fd) == 0;
    /* rename while the lock is held, so no second writer opens the .part in between */
    ok = ok && rename(o->part, path) == 0;
    int e = errno;
    fclose(o->f);
    o->f = NULL;
    if (!ok)
        return mole_error(err, MOLE_ERR_IO, "%s: cannot finish: %s", path, strerror(e));
    return MOLE_OK;
}

static void output_close(Output* o)
{
    if (o->f) {
        fflush(o->f);
        fclose(o->f);
    }
    o->f = NULL;
}

/* ---- interruption ------------------------------------------------------------------------ */

/* Ctrl-C or kill: say how to continue, then die of the same signal (the rows written so far are
 * in the .part file; a row cut short is dropped by the rerun). Async-signal-safe: write, signal,
 * raise only. */
static void on_interrupt(int sig)
{
    static const char msg[] = "\nmolesim: interrupted; the rows so far are kept: rerun the same "
                              "command to continue\n";
    ssize_t w = write(STDERR_FILENO, msg, sizeof msg - 1);
    (void)w;
    signal(sig, SIG_DFL);
    raise(sig);
}

typedef struct Handlers {
    struct sigaction old_int, old_term;
} Handlers;

static void handlers_install(Handlers* h)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &h->old_int);
    sigaction(SIGTERM, &sa, &h->old_term);
}

static void handlers_restore(const Handlers* h)
{
    sigaction(SIGINT, &h->old_int, NULL);
    sigaction(SIGTERM, &h->old_term, NULL);
}

/* ---- the driver ------------------------------------------------------------------------- */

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
    header_line(g, opt, sum->id, lo, hi, header, sizeof header);
    Output o = {.f = NULL, .fd = -1};
    long start = lo;
    int opened = 0;
    MoleStatus st = MOLE_OK;
    if (rank == 0) {
        if (opt->out) {
            opened = output_open(opt->out, header, lo, hi, &o, &start, sum, err);
            if (opened < 0)
                st = (MoleStatus)opened; /* refusals are MOLE_ERR_INVALID, files MOLE_ERR_IO */
        } else if (opt->stream) {
            fprintf(opt->stream, "%s\n%s\n", header, mole_sweep_columns());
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
    SweepCtx ctx = {.grid = g, .opt = opt, .lo = start, .hi = hi};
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
                      .sum = sum,
                      .total = hi - lo,
                      .done = sum->resumed,
                      .progress = opt->progress && rank == 0,
                      .t0 = t0,
                      .last_draw = 0};
    Handlers handlers;
    bool explain = rank == 0 && opt->out;
    if (explain)
        handlers_install(&handlers);
    if (ctx.nchunks == 0)
        st = MOLE_OK;
    else if (mpi)
        st = sweep_mpi_drive(&ctx, rank == 0 ? &sink : NULL, err);
    else if (jobs == 1)
        st = run_inprocess(&ctx, &sink, err);
    else
        st = run_forked(&ctx, jobs, &sink, err);
    if (explain)
        handlers_restore(&handlers);
    if (sink.progress)
        draw_progress(&sink, true);

    if (rank == 0 && opt->out) {
        if (st == MOLE_OK) {
            st = output_commit(&o, opt->out, err);
        } else {
            /* a configuration error before any row: leave nothing behind */
            bool empty = sum->resumed == 0 && sink.done == 0;
            output_close(&o);
            if (empty)
                remove(o.part);
        }
    } else if (rank == 0 && opt->stream) {
        fflush(opt->stream);
    }
    sum->wall_s = mole_wall_seconds() - t0;
    return st;
}

/* ---- without MPI ------------------------------------------------------------------------ */
#ifndef MOLE_HAVE_MPI
MoleStatus sweep_mpi_drive(const SweepCtx* ctx, SweepSink* sink, MoleError* err)
{
    (void)ctx, (void)sink;
    return mole_error(err, MOLE_ERR_UNSUPPORTED, "this molesim is built without MPI");
}
long sweep_mpi_bcast_long(long v)
{
    return v;
}
int sweep_mpi_rank(void)
{
    return 0;
}
int sweep_mpi_size(void)
{
    return 1;
}
int mole_sweep_mpi_init(int* argc, char*** argv, int* rank)
{
    (void)argc, (void)argv;
    *rank = 0;
    return 1;
}
void mole_sweep_mpi_finalize(void) {}
bool mole_sweep_mpi_built(void)
{
    return false;
}
#endif

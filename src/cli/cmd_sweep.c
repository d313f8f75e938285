/* cli: `molesim sweep`, `molesim merge`, `molesim reproduce` and the sweep section of bench */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "sweep/sweep.h"

static const char SWEEP_HELP[] =
    "usage: molesim sweep [SCENE] [--grid paper] [--vary KEY=START:STOP:STEP]...\n"
    "                     [--engine analytic|rk45|ode] [--set KEY=VALUE]...\n"
    "                     [--jobs N] [--shard I/N] [--out FILE.csv] [--sort S] [--json]\n"
    "                     [--dt SECONDS] [--rtol R] [--atol A]\n"
    "\n"
    "Runs every group of a grid and writes one CSV row per group, in grid order.\n"
    "SCENE (default: the paper preset) and --set give the fixed parameters.\n"
    "  --grid paper   the paper's Table 2: M0, M1, M2 = 0.1:1.1:0.2 kg, k0, k1 = 0.5:9.5:1 N/mm\n"
    "                 (21600 groups); more --vary axes multiply it\n"
    "  --vary K=A:B:S one axis over any --set key in its --set unit, from A to B by S; the first\n"
    "                 axis is the outermost loop. Repeat for a cartesian product.\n"
    "  --jobs N       forked worker processes (default: every core); the file is the same\n"
    "                 bytes for any N. Under mpirun the ranks share the grid instead.\n"
    "  --shard I/N    only the I-th of N contiguous pieces (I = 1..N), for job arrays;\n"
    "                 join the pieces with `molesim merge`\n"
    "  --out FILE.csv the rows (default: stdout). Written to FILE.csv.part and renamed when\n"
    "                 complete. Interrupted, the same command continues where it stopped;\n"
    "                 a different command on the same file is refused.\n"
    "  --sort S       Figure 6: FILE.csv gets the finished groups sorted by S with a rank\n"
    "                 column n; the full grid is kept in FILE-grid.csv (resumable as above)\n"
    "  --json         one JSON object: groups, finished, max and min (parameters and S),\n"
    "                 wall_s, csv\n"
    "Progress is drawn on stderr when it is a terminal.\n"
    "Examples: molesim sweep --grid paper --out grid.csv\n"
    "          molesim sweep --vary N=0:600:5 --out fig10.csv     (Figure 10)\n";

static const char MERGE_HELP[] =
    "usage: molesim merge SHARD.csv... --out FILE.csv\n"
    "\n"
    "Joins the files of `molesim sweep --shard I/N` (in any order) into the file one run of\n"
    "the sweep writes, byte for byte. Refuses shards of different sweeps, different N, a\n"
    "missing, repeated or unfinished shard.\n";

static const char REPRODUCE_HELP[] =
    "usage: molesim reproduce --out DIR [--jobs N]\n"
    "\n"
    "Runs every comparison with the paper and writes DIR/report.md: the named scenes against\n"
    "Tables 3-5, the paper grid's statistics against \"16650 of 21600 finished\", 124.2 and\n"
    "-5.3 mm (with the readings tried for each miss), Figure 6 (DIR/fig6.csv) and Figure 10\n"
    "(DIR/fig10.csv). DIR/grid.csv holds the whole paper grid.\n";

static bool wants_help(int argc, char** argv)
{
    for (int i = 2; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0)
            return true;
    return false;
}

/* ---- option parsing --------------------------------------------------------------------- */

typedef struct SweepArgs {
    CliRunArgs run;         /* scene, --set, --engine, --dt, --rtol, --atol, --out, --json */
    const char* vary[MOLE_GRID_AXES_MAX + 1];
    int vary_count;
    bool paper_grid;
    int jobs;
    int shard_index, shard_count;
    bool sort;
    bool bench;
} SweepArgs;

static int parse_count(const char* flag, const char* text, long lo, long hi, long* out)
{
    if (!mole_parse_long(text, out) || *out < lo || *out > hi)
        return cli_usage_error("%s must be a whole number from %ld to %ld (got '%s')", flag, lo,
                               hi, text);
    return 0;
}

static int parse_sweep_args(int argc, char** argv, SweepArgs* s)
{
    memset(s, 0, sizeof *s);
    /* the options run, compare and sweep share go through the common parser: collect them
     * and hand them over in one piece */
    char** shared = calloc((size_t)argc + 1, sizeof *shared);
    if (!shared)
        return cli_usage_error("out of memory");
    int n = 0;
    shared[n++] = argv[0];
    shared[n++] = argv[1];
    int rc = 0;
    for (int i = 2; i < argc && !rc; i++) {
        const char* a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : NULL;
        bool takes = strcmp(a, "--grid") == 0 || strcmp(a, "--vary") == 0 ||
                     strcmp(a, "--jobs") == 0 || strcmp(a, "--shard") == 0 ||
                     strcmp(a, "--sort") == 0;
        if (takes && !v) {
            rc = cli_usage_error("%s needs a value", a);
            break;
        }
        if (strcmp(a, "--grid") == 0) {
            if (strcmp(v, "paper") != 0)
                rc = cli_usage_error("--grid must be 'paper' (got '%s'); use --vary for others",
                                     v);
            s->paper_grid = true;
        } else if (strcmp(a, "--vary") == 0) {
            if (s->vary_count >= MOLE_GRID_AXES_MAX)
                rc = cli_usage_error("at most %d --vary", MOLE_GRID_AXES_MAX);
            else
                s->vary[s->vary_count++] = v;
        } else if (strcmp(a, "--jobs") == 0) {
            long j;
            rc = parse_count("--jobs", v, 1, 1024, &j);
            s->jobs = (int)j;
        } else if (strcmp(a, "--shard") == 0) {
            char extra;
            if (sscanf(v, "%d/%d%c", &s->shard_index, &s->shard_count, &extra) != 2 ||
                s->shard_count < 1 || s->shard_count > 100000 || s->shard_index < 1 ||
                s->shard_index > s->shard_count)
                rc = cli_usage_error("--shard must be I/N with 1 <= I <= N (got '%s')", v);
        } else if (strcmp(a, "--sort") == 0) {
            if (strcmp(v, "S") != 0 && strcmp(v, "S_mm") != 0)
                rc = cli_usage_error("--sort takes S (got '%s')", v);
            s->sort = true;
        } else if (strcmp(a, "--bench") == 0) {
            s->bench = true;
            continue;
        } else {
            shared[n++] = argv[i];
            continue;
        }
        i++;
    }
    if (!rc)
        rc = cli_parse_run_args(n, shared, 2, "--engine --set --dt --rtol --atol --out --json",
                                &s->run);
    free(shared);
    if (!rc && s->run.scene_count > 1)
        rc = cli_usage_error("sweep takes at most one SCENE (got %d)", s->run.scene_count);
    if (!rc && s->sort && !s->run.out)
        rc = cli_usage_error("--sort S needs --out FILE.csv");
    if (!rc && s->sort && s->shard_count)
        rc = cli_usage_error("--sort S sorts a whole grid: not with --shard (merge first)");
    return rc;
}

/* ---- summaries -------------------------------------------------------------------------- */

/* "M0=0.1 M1=1.1 ..." for the varied keys of a group */
static void group_desc(const MoleGrid* g, long group, char* buf, size_t size)
{
    MoleParams p;
    buf[0] = '\0';
    if (group < 0 || mole_grid_point(g, group, &p, NULL) != MOLE_OK)
        return;
    size_t n = 0;
    for (int a = 0; a < g->axis_count && n < size; a++) {
        double v = 0;
        mole_params_get(&p, g->axes[a].key, &v);
        int w = snprintf(buf + n, size - n, "%s%s=%.15g", a ? " " : "", g->axes[a].key, v);
        if (w < 0)
            break;
        n += (size_t)w;
    }
}

static void json_extreme(FILE* f, const char* name, const MoleGrid* g, long group, double S)
{
    fprintf(f, "\"%s\": ", name);
    MoleParams p;
    if (group < 0 || mole_grid_point(g, group, &p, NULL) != MOLE_OK) {
        fputs("null", f);
        return;
    }
    fprintf(f, "{\"group\": %ld, \"S_mm\": ", group);
    mole_json_number(f, S / MOLE_MM);
    fputs(", \"params\": ", f);
    mole_json_params(f, &p);
    fputc('}', f);
}

static void print_json(FILE* f, const MoleGrid* g, const MoleSweepSummary* s, MoleEngine engine,
                       const char* csv, const char* grid_csv)
{
    fprintf(f, "{\"engine\": \"%s\", \"groups\": %ld, \"first_group\": %ld, \"finished\": %ld, "
            "\"failed\": %ld, ", mole_engine_name(engine), s->groups, s->first_group,
            s->finished, s->failed);
    json_extreme(f, "max", g, s->max_group, s->max_S);
    fputs(", ", f);
    json_extreme(f, "min", g, s->min_group, s->min_S);
    fprintf(f, ", \"wall_s\": ");
    mole_json_number(f, s->wall_s);
    fprintf(f, ", \"jobs\": %d, \"resumed\": %ld, \"already_done\": %s, \"id\": \"%016llx\", "
            "\"csv\": ", s->jobs, s->resumed, s->already_done ? "true" : "false",
            (unsigned long long)s->id);
    if (csv)
        mole_json_string(f, csv);
    else
        fputs("null", f);
    if (grid_csv) {
        fputs(", \"grid_csv\": ", f);
        mole_json_string(f, grid_csv);
    }
    fputs("}\n", f);
}

static void print_text(FILE* f, const MoleGrid* g, const MoleSweepSummary* s, MoleEngine engine,
                       const char* csv, bool mpi)
{
    char d[512];
    long fresh = s->groups - s->resumed;
    fprintf(f, "sweep     %ld groups on %s, %d %s%s, %.3f s", s->groups,
            mole_engine_name(engine), s->jobs, mpi ? "MPI rank" : "worker",
            s->jobs == 1 ? "" : "s", s->wall_s);
    if (fresh > 0 && s->wall_s > 0)
        fprintf(f, ", %.0f groups/s", (double)fresh / s->wall_s);
    if (s->already_done)
        fprintf(f, " (already complete: nothing recomputed)");
    else if (s->resumed > 0)
        fprintf(f, " (resumed after %ld rows)", s->resumed);
    fprintf(f, "\nfinished  %ld of %ld", s->finished, s->groups);
    if (s->failed)
        fprintf(f, " (%ld failed: see the end column)", s->failed);
    fputc('\n', f);
    if (s->max_group >= 0) {
        group_desc(g, s->max_group, d, sizeof d);
        fprintf(f, "max S     %.4f mm at %s\n", s->max_S / MOLE_MM, d);
        group_desc(g, s->min_group, d, sizeof d);
        fprintf(f, "min S     %.4f mm at %s\n", s->min_S / MOLE_MM, d);
    }
    if (csv)
        fprintf(f, "csv       %s\n", csv);
}

/* ---- sweep ------------------------------------------------------------------------------ */

/* FILE.csv -> FILE-grid.csv: where --sort keeps the whole grid */
static void grid_path(const char* out, char* buf, size_t size)
{
    size_t n = strlen(out);
    if (n > 4 && strcmp(out + n - 4, ".csv") == 0)
        n -= 4;
    snprintf(buf, size, "%.*s-grid.csv", (int)n, out);
}

static int build_grid(const SweepArgs* s, const MoleParams* base, MoleGrid* g)
{
    MoleError err = {{0}};
    mole_grid_init(g, base);
    MoleStatus st = MOLE_OK;
    if (s->paper_grid)
        st = mole_grid_add_paper(g, &err);
    for (int i = 0; st == MOLE_OK && i < s->vary_count; i++)
        st = mole_grid_add_vary(g, s->vary[i], &err);
    if (st != MOLE_OK) {
        mole_grid_deinit(g);
        return cli_fail(st, &err);
    }
    return 0;
}

static int sweep_main(int argc, char** argv, int rank, int ranks)
{
    SweepArgs s;
    int rc = parse_sweep_args(argc, argv, &s);
    if (rc)
        return rc;
    if (s.bench) {
        cli_bench_sweep(stdout);
        return CLI_EXIT_OK;
    }
    const char* scene = s.run.scene_count ? s.run.scenes[0] : NULL;
    MoleParams base;
    if ((rc = cli_load_params(&s.run, scene, &base)))
        return rc;
    MoleEngineFn fn = cli_engine_fn(s.run.engine);
    if (!fn)
        return cli_usage_error("engine '%s' is not built into this molesim",
                               mole_engine_name(s.run.engine));
    MoleGrid g;
    if ((rc = build_grid(&s, &base, &g)))
        return rc;

    char gridcsv[4096];
    if (s.sort)
        grid_path(s.run.out, gridcsv, sizeof gridcsv);
    const char* csv = s.sort ? gridcsv : s.run.out;
    MoleSweepOptions opt = {
        .engine_fn = fn,
        .engine = s.run.engine,
        .run = {.dt = s.run.dt, .rtol = s.run.rtol, .atol = s.run.atol},
        .jobs = s.jobs,
        .shard_index = s.shard_index,
        .shard_count = s.shard_count,
        .out = csv,
        .stream = csv || s.run.json ? NULL : stdout,
        .scene = scene ? scene : "paper",
        .progress = isatty(STDERR_FILENO) == 1,
        .use_mpi = ranks > 1,
    };
    MoleSweepSummary sum;
    MoleError err = {{0}};
    MoleStatus st = mole_sweep_run(&g, &opt, &sum, &err);
    long sorted = 0;
    if (st == MOLE_OK && s.sort && rank == 0)
        st = mole_sweep_sort(gridcsv, s.run.out, &sorted, &err);
    if (st != MOLE_OK) {
        mole_grid_deinit(&g);
        return rank == 0 ? cli_fail(st, &err) : mole_status_exit_code(st);
    }
    if (rank == 0) {
        if (s.run.json)
            print_json(stdout, &g, &sum, s.run.engine, s.run.out, s.sort ? gridcsv : NULL);
        else if (csv)
            print_text(stdout, &g, &sum, s.run.engine, s.run.out, ranks > 1);
        else if (isatty(STDERR_FILENO))
            print_text(stderr, &g, &sum, s.run.engine, NULL, ranks > 1); /* rows: stdout */
        if (s.sort && !s.run.json)
            printf("sorted    %ld finished groups by S into %s (grid in %s)\n", sorted,
                   s.run.out, gridcsv);
    }
    mole_grid_deinit(&g);
    return CLI_EXIT_OK;
}

int cmd_sweep(int argc, char** argv)
{
    if (wants_help(argc, argv)) {
        fputs(SWEEP_HELP, stdout);
        return CLI_EXIT_OK;
    }
    int rank = 0;
    int ranks = mole_sweep_mpi_init(&argc, &argv, &rank);
    /* under mpirun only rank 0 speaks: the other ranks would repeat every message */
    if (rank != 0 && !freopen("/dev/null", "w", stderr))
        return CLI_EXIT_FAILED;
    int rc = sweep_main(argc, argv, rank, ranks);
    mole_sweep_mpi_finalize();
    return rc;
}

/* ---- merge ------------------------------------------------------------------------------ */

int cmd_merge(int argc, char** argv)
{
    if (wants_help(argc, argv)) {
        fputs(MERGE_HELP, stdout);
        return CLI_EXIT_OK;
    }
    const char* out = NULL;
    const char** shards = calloc((size_t)argc, sizeof *shards);
    if (!shards)
        return cli_usage_error("out of memory");
    int n = 0, rc = 0;
    for (int i = 2; i < argc && !rc; i++) {
        if (strcmp(argv[i], "--out") == 0) {
            if (i + 1 >= argc)
                rc = cli_usage_error("--out needs a value");
            else
                out = argv[++i];
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            rc = cli_usage_error("unknown option '%s' (see molesim merge --help)", argv[i]);
        } else {
            shards[n++] = argv[i];
        }
    }
    if (!rc && !out)
        rc = cli_usage_error("merge needs --out FILE.csv (see molesim merge --help)");
    if (!rc && n == 0)
        rc = cli_usage_error("merge needs the shard files (see molesim merge --help)");
    if (!rc) {
        MoleError err = {{0}};
        MoleStatus st = mole_sweep_merge(shards, n, out, &err);
        if (st != MOLE_OK)
            rc = cli_fail(st, &err);
        else
            printf("merged    %d shard%s into %s\n", n, n == 1 ? "" : "s", out);
    }
    free(shards);
    return rc;
}

/* ---- bench ------------------------------------------------------------------------------ */

/* the paper grid on one engine with `jobs` workers, rows written to /dev/null so that the
 * formatting and the pipes are measured too; returns wall seconds or NAN */
static double time_grid(MoleEngine engine, int jobs, long* groups)
{
    MoleParams base = mole_params_paper();
    MoleGrid g;
    mole_grid_init(&g, &base);
    MoleError err = {{0}};
    double wall = NAN;
    FILE* sink = fopen("/dev/null", "w");
    if (sink && mole_grid_add_paper(&g, &err) == MOLE_OK) {
        MoleSweepOptions opt = {.engine_fn = cli_engine_fn(engine), .engine = engine,
                                .jobs = jobs, .stream = sink, .scene = "paper"};
        MoleSweepSummary sum;
        if (opt.engine_fn && mole_sweep_run(&g, &opt, &sum, &err) == MOLE_OK) {
            wall = sum.wall_s;
            *groups = sum.groups;
        }
    }
    if (sink)
        fclose(sink);
    mole_grid_deinit(&g);
    return wall;
}

void cli_bench_sweep(FILE* out)
{
    enum { RUNS = 7 };
    long groups = 0;
    double w[3][RUNS];
    MoleSpread sp[3];
    /* warm-up: page in the binary and the allocator */
    time_grid(MOLE_ENGINE_ANALYTIC, 1, &groups);
    /* interleaved, so a drift of the machine's load hits both worker counts alike */
    for (int r = 0; r < RUNS; r++) {
        w[0][r] = time_grid(MOLE_ENGINE_ANALYTIC, 1, &groups);
        w[1][r] = time_grid(MOLE_ENGINE_ANALYTIC, 2, &groups);
    }
    for (int r = 0; r < 3; r++)
        w[2][r] = time_grid(MOLE_ENGINE_RK45, 2, &groups);
    sp[0] = mole_spread(w[0], RUNS);
    sp[1] = mole_spread(w[1], RUNS);
    sp[2] = mole_spread(w[2], 3);
    fprintf(out, "sweep: the paper grid (%ld groups), rows formatted and written to /dev/null, "
            "this machine has %d cores\n", groups, mole_sweep_cores());
    fprintf(out, "  %-22s %10s %10s %10s %12s\n", "", "median s", "p10 s", "p90 s", "groups/s");
    const char* name[3] = {"analytic, 1 worker", "analytic, 2 workers", "rk45, 2 workers"};
    int runs[3] = {RUNS, RUNS, 3};
    for (int i = 0; i < 3; i++)
        fprintf(out, "  %-22s %10.4f %10.4f %10.4f %12.0f   (%d runs)\n", name[i], sp[i].median,
                sp[i].p10, sp[i].p90, (double)groups / sp[i].median, runs[i]);
    fprintf(out, "  scaling 1 -> 2 workers: %.2fx (goal > 1.7x); grid on 2 workers %.3f s (goal "
            "< 0.5 s): %s\n", sp[0].median / sp[1].median, sp[1].median,
            sp[1].median < 0.5 && sp[0].median / sp[1].median > 1.7 ? "met" : "NOT met");
    fprintf(out, "  rk45 / analytic on 2 workers: %.1fx slower\n", sp[2].median / sp[1].median);
}

/* ---- reproduce -------------------------------------------------------------------------- */

int cmd_reproduce(int argc, char** argv)
{
    if (wants_help(argc, argv)) {
        fputs(REPRODUCE_HELP, stdout);
        return CLI_EXIT_OK;
    }
    return cli_usage_error("reproduce: not built yet");
}

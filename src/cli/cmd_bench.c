/* cli: `molesim bench`: speed of the engines, measured in one run so ratios are fair.
 * Each figure is the median of several timed batches after a warm-up, with the 10th-90th
 * percentile spread. Figures depend on the machine; design.md 5 has the targets. */
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "molesim/cases.h"

extern char** environ;

static const char HELP[] =
    "usage: molesim bench [--only analytic,rk45,ode,sweep,render,startup,python,design,rest,\n"
    "                      drive] [--against BIN]\n"
    "\n"
    "Times one stroke of the Table 3 maximum on each engine (median and spread of several\n"
    "batches after a warm-up) and prints their ratios; the sweep, ODE and render parts add\n"
    "their own figures; startup times whole `molesim run` processes against /bin/true;\n"
    "rest times a full stroke (--stop rest) of point B (c = G = 14 mm, it comes to rest at\n"
    "1.7 s) on analytic and rk45, undamped and with dashpots (zeta0 = zeta1 = 0.05: the\n"
    "damped closed form, at rest at 0.72 s); drive times many strokes (design.md 5's drive\n"
    "goals). --only limits the sections.\n"
    "--against BIN prints issue 14's before/after rows instead: the same work by another molesim\n"
    "(the build before a change) and by this one, interleaved, their ratios and the load.\n";

/* seconds per stroke of engine on p: median and spread over `batches` batches of `per` */
static MoleSpread time_strokes(MoleEngine engine, const MoleParams* p, int batches, int per)
{
    MoleEngineFn fn = mole_engine_fn(engine);
    MoleStroke s;
    MoleError err;
    double samples[64];
    for (int i = 0; i < per; i++) /* warm-up: caches, branch predictors, page faults */
        fn(p, NULL, &s, &err);
    for (int b = 0; b < batches && b < 64; b++) {
        double t0 = mole_wall_seconds();
        for (int i = 0; i < per; i++)
            fn(p, NULL, &s, &err);
        samples[b] = (mole_wall_seconds() - t0) / per;
    }
    return mole_spread(samples, (size_t)(batches < 64 ? batches : 64));
}

/* the Python package's figure (src/python/bench.py: 10,000 strokes from a Python loop), run
 * by the build's interpreter on the build's library */
static void bench_python(FILE* out)
{
#ifdef MOLE_PYTHON
    fflush(out);
    pid_t child = fork();
    if (child == 0) {
        setenv("MOLESIM_LIBRARY", MOLE_PYTHON_LIBRARY, 1);
        setenv("PYTHONPATH", MOLE_PYTHON_PATH, 1);
        execl(MOLE_PYTHON, MOLE_PYTHON, MOLE_PYTHON_PATH "/bench.py", "--cli", MOLE_PYTHON_CLI,
              (char*)NULL);
        _exit(127);
    }
    int status = 0;
    if (child < 0 || waitpid(child, &status, 0) < 0 || !WIFEXITED(status) ||
        WEXITSTATUS(status) != 0)
        fprintf(out, "python            failed (%s " MOLE_PYTHON_PATH "/bench.py)\n", MOLE_PYTHON);
#else
    fprintf(out, "python            not built (no /usr/bin/python3 at configure time)\n");
#endif
}

/* wall seconds of one whole process argv (stdout to `out`, stderr with it); < 0 when it
 * could not be started or did not exit 0 */
static double time_process_to(char* const* argv, const char* out)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    double t0 = mole_wall_seconds();
    pid_t pid;
    int status = 0;
    bool ok = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ) == 0 &&
              waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    double t = mole_wall_seconds() - t0;
    posix_spawn_file_actions_destroy(&fa);
    return ok ? t : -1.0;
}

static double time_process(char* const* argv)
{
    return time_process_to(argv, "/dev/null");
}

/* the 1-minute load average, -1 if unknown */
static double load_average(void)
{
    double load = -1;
    FILE* la = fopen("/proc/loadavg", "r");
    if (la) {
        if (fscanf(la, "%lf", &load) != 1)
            load = -1;
        fclose(la);
    }
    return load;
}

/* the Table 3 maximum's analytic median (s) from a `bench --only analytic` listing; < 0 if
 * the listing has none */
static double parse_stroke_median(const char* path)
{
    FILE* f = fopen(path, "r");
    char line[512];
    bool in_case = false;
    double us = -1;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] != ' ')
            in_case = strncmp(line, "table3-max ", 11) == 0;
        else if (in_case && sscanf(line, " analytic stroke median %lf", &us) == 1)
            break;
    }
    if (f)
        fclose(f);
    return us > 0 ? us * 1e-6 : -1.0;
}

static void print_pair(const char* what, const double* before, const double* after, int n,
                       double unit, const char* unit_name, const char* goal)
{
    double b[16], a[16];
    memcpy(b, before, sizeof(double) * (size_t)n);
    memcpy(a, after, sizeof(double) * (size_t)n);
    MoleSpread sb = mole_spread(b, (size_t)n), sa = mole_spread(a, (size_t)n);
    printf("  %-34s before %9.3f %s  after %9.3f %s  (p10-p90 %.3f-%.3f)  %5.2fx  %s\n", what,
           sb.median * unit, unit_name, sa.median * unit, unit_name, sa.p10 * unit,
           sa.p90 * unit, sb.median / sa.median, goal);
}

/* issue 14's goals as before/after rows: the same work by `before` (another molesim binary,
 * e.g. the build before the change) and by this one, alternating, so a change in the
 * machine's load hits both alike. Whole processes for the sweep, the ODE stroke and the PNG
 * frames; the stroke from each binary's own `bench --only analytic`. */
static int bench_against(const char* before)
{
    char exe[4096], scene[4200], dir[] = "/tmp/molesim-bench-XXXXXX", csv[4300], listing[4300],
                                       png[4300];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0 || (size_t)n >= sizeof exe - 1 || !mkdtemp(dir))
        return cli_usage_error("bench --against: cannot read /proc/self/exe or make a folder");
    exe[n] = '\0';
    snprintf(scene, sizeof scene, "%s/table3-max.yaml", cli_scenes_dir());
    snprintf(csv, sizeof csv, "%s/grid.csv", dir);
    snprintf(listing, sizeof listing, "%s/bench.txt", dir);
    snprintf(png, sizeof png, "%s/frames", dir);
    const char* bins[2] = {before, exe};
    enum { ROUNDS = 5 };
    double stroke[2][ROUNDS], grid[2][ROUNDS], ode[2][ROUNDS], frames[2][ROUNDS];
    /* the 1 -> 2 worker ratio: [0] onto the scratch folder's disk, [1] onto /dev/shm (no
     * disk: the final fsync is free), when it exists */
    double scale1[2][ROUNDS], scale2[2][ROUNDS];
    char shm[] = "/dev/shm/molesim-bench-XXXXXX", shm_csv[64];
    bool have_shm = mkdtemp(shm) != NULL;
    snprintf(shm_csv, sizeof shm_csv, "%s/grid.csv", shm);
    double load0 = load_average();
    int nr = 0;
    for (int r = 0; r < ROUNDS; r++, nr++) {
        for (int b = 0; b < 2; b++) {
            char* bin = (char*)bins[b];
            char* cmd_stroke[] = {bin, "bench", "--only", "analytic", NULL};
            char* cmd_grid[] = {bin, "sweep", "--grid", "paper", "--jobs", "1", "--out", csv, NULL};
            char* cmd_ode[] = {bin, "run", scene, "--engine", "ode", "--json", NULL};
            /* twelve frames over the stroke, each rendered and written as a PNG */
            char* cmd_png[] = {bin, "render", scene, "--out", png, "--times",
                               "0,0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08,0.09,0.1,0.11", NULL};
            bool ok = time_process_to(cmd_stroke, listing) >= 0 &&
                      (stroke[b][r] = parse_stroke_median(listing)) > 0;
            unlink(csv); /* a sweep onto an existing file would resume it */
            ok = ok && (grid[b][r] = time_process(cmd_grid)) >= 0;
            unlink(csv);
            ok = ok && (ode[b][r] = time_process(cmd_ode)) >= 0;
            ok = ok && (frames[b][r] = time_process(cmd_png)) >= 0;
            if (!ok) {
                fprintf(stderr, "molesim: bench --against: %s failed a run\n", bin);
                return CLI_EXIT_FAILED;
            }
        }
        /* 1 and 2 workers side by side, in turn first: a sweep's fsync also waits for what
         * the runs before it left to the disk, so the two must follow the same work */
        for (int where = 0; where < 1 + have_shm; where++) {
            char* out = where ? shm_csv : csv;
            char* cmd_j1[] = {exe, "sweep", "--grid", "paper", "--jobs", "1", "--out", out, NULL};
            char* cmd_j2[] = {exe, "sweep", "--grid", "paper", "--jobs", "2", "--out", out, NULL};
            for (int k = 0; k < 2; k++) {
                bool two = (k == 0) == (r % 2 == 1);
                unlink(out);
                double t = time_process(two ? cmd_j2 : cmd_j1);
                if (t < 0) {
                    fprintf(stderr, "molesim: bench --against: the sweep on %d worker(s) failed\n",
                            two ? 2 : 1);
                    return CLI_EXIT_FAILED;
                }
                (two ? scale2 : scale1)[where][r] = t;
            }
            unlink(out);
        }
    }
    printf("against %s (before) -- median of %d alternating rounds, %ld cores, load average %.1f "
           "-> %.1f\n",
           before, nr, sysconf(_SC_NPROCESSORS_ONLN), load0, load_average());
    print_pair("exact stroke, Table 3 maximum", stroke[0], stroke[1], nr, 1e6, "us",
               "(goal: after <= 2.0 us)");
    print_pair("paper grid, 1 worker", grid[0], grid[1], nr, 1.0, "s ", "(goal >= 1.8x)");
    print_pair("paper grid, 1 -> 2 workers (after)", scale1[0], scale2[0], nr, 1.0, "s ",
               "(goal >= 1.85x, quiet machine)");
    if (have_shm)
        print_pair("1 -> 2 workers, CSV in /dev/shm", scale1[1], scale2[1], nr, 1.0, "s ",
                   "(the workers' scaling without the fsync)");
    print_pair("ode stroke, run --json process", ode[0], ode[1], nr, 1e3, "ms",
               "(includes start-up)");
    print_pair("12 frames 1280x720 as PNG files", frames[0], frames[1], nr, 1.0, "s ",
               "(goal >= 1.25x: 20% less time)");
    /* the scratch folder: the frames, their index and the listings */
    char rm[4400];
    snprintf(rm, sizeof rm, "%s", dir);
    char* cmd_rm[] = {"/bin/rm", "-rf", rm, NULL};
    time_process(cmd_rm);
    if (have_shm)
        rmdir(shm);
    return CLI_EXIT_OK;
}

/* design.md 5: `molesim run` starts like a small C program. The whole-process median of
 * `run scenes/table3-max.yaml --json` on analytic and ode, against /bin/true measured in
 * the same rounds (the three interleaved, so a load change hits all of them alike). */
static void bench_startup(FILE* out)
{
    char exe[4096], scene[4200];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0 || (size_t)n >= sizeof exe - 1) {
        fprintf(out, "startup: skipped (cannot read /proc/self/exe)\n");
        return;
    }
    exe[n] = '\0';
    snprintf(scene, sizeof scene, "%s/table3-max.yaml", cli_scenes_dir());
    char* cmds[3][8] = {{"/bin/true", NULL},
                        {exe, "run", scene, "--json", NULL},
                        {exe, "run", scene, "--json", "--engine", "ode", NULL}};
    static const char* const NAMES[3] = {"/bin/true", "run --json (analytic)",
                                         "run --json --engine ode"};
    static const double GOAL[3] = {0, 3, 4};
    enum { WARM = 3, RUNS = 31 };
    double t[3][RUNS];
    int have = mole_engine_fn(MOLE_ENGINE_ODE) ? 3 : 2;
    for (int r = 0; r < WARM + RUNS; r++)
        for (int c = 0; c < have; c++) {
            double s = time_process(cmds[c]);
            if (s < 0) {
                fprintf(out, "startup: %s failed to run\n", NAMES[c]);
                return;
            }
            if (r >= WARM)
                t[c][r - WARM] = s;
        }
    /* the ratio means little on a busy machine (/bin/true itself slows): say how busy */
    double load = load_average();
    fprintf(out,
            "startup (whole process, median of %d after %d warm-up, %ld cores, load average "
            "%.1f)\n",
            RUNS, WARM, sysconf(_SC_NPROCESSORS_ONLN), load);
    double base = 0;
    for (int c = 0; c < have; c++) {
        MoleSpread sp = mole_spread(t[c], RUNS);
        if (c == 0) {
            base = sp.median;
            fprintf(out, "  %-26s %8.2f ms  (p10 %.2f, p90 %.2f)\n", NAMES[c], sp.median * 1e3,
                    sp.p10 * 1e3, sp.p90 * 1e3);
        } else {
            fprintf(out, "  %-26s %8.2f ms  (p10 %.2f, p90 %.2f)  %5.1fx /bin/true (goal < %gx)\n",
                    NAMES[c], sp.median * 1e3, sp.p10 * 1e3, sp.p90 * 1e3, sp.median / base,
                    GOAL[c]);
        }
    }
}

static bool wanted(const char* only, const char* section)
{
    if (!only)
        return true;
    size_t n = strlen(section);
    for (const char* p = strstr(only, section); p; p = strstr(p + 1, section))
        if ((p == only || p[-1] == ',') && (p[n] == ',' || p[n] == '\0'))
            return true;
    return false;
}

int cmd_bench(int argc, char** argv)
{
    const char* only = NULL;
    const char* against = NULL;
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(HELP, stdout);
            return CLI_EXIT_OK;
        }
        if (strcmp(argv[i], "--only") == 0 && i + 1 < argc)
            only = argv[++i];
        else if (strcmp(argv[i], "--against") == 0 && i + 1 < argc)
            against = argv[++i];
        else
            return cli_usage_error("bench: unknown option '%s' (see --help)", argv[i]);
    }
    if (against && access(against, X_OK) != 0)
        return cli_usage_error("bench --against: '%s' is not a program to run", against);
    printf("molesim %s bench\n", MOLE_VERSION);
    if (against)
        return bench_against(against);
    /* the named strokes (molesim/cases.h: the tests check the same table) on the exact and
     * rk45 engines; the ode engine has its own section below */
    int ncases;
    const MoleStrokeCase* cases = mole_stroke_cases(&ncases);
    for (int c = 0; c < ncases; c++) {
        bool full = cases[c].stop == MOLE_STOP_REST;
        if (!wanted(only, full ? "rest" : "analytic") && !wanted(only, full ? "rest" : "rk45"))
            continue;
        MoleParams p;
        MoleError err = {{0}};
        MoleStatus st = mole_stroke_case_params(&cases[c], cli_scenes_dir(), &p, &err);
        if (st != MOLE_OK)
            return cli_fail(st, &err);
        printf("%s (%s)\n", cases[c].name, cases[c].what);
        MoleSpread sp[MOLE_ENGINE_COUNT] = {{0}};
        /* the full stroke on every engine that has it (the ode section times the paper's) */
        int last = full ? MOLE_ENGINE_ODE : MOLE_ENGINE_RK45;
        for (int e = MOLE_ENGINE_ANALYTIC; e <= last; e++) {
            if (!full && !wanted(only, mole_engine_name((MoleEngine)e)))
                continue;
            if (cases[c].per_batch[e] == 0 || !mole_engine_fn((MoleEngine)e))
                continue;
            sp[e] = time_strokes((MoleEngine)e, &p, e == MOLE_ENGINE_ODE ? 5 : full ? 11 : 21,
                                 cases[c].per_batch[e]);
            double unit = full ? 1e3 : 1e6;
            printf("  %-8s stroke median %9.3f %s   p10 %9.3f   p90 %9.3f%s\n",
                   mole_engine_name((MoleEngine)e), sp[e].median * unit, full ? "ms" : "us",
                   sp[e].p10 * unit, sp[e].p90 * unit,
                   e == MOLE_ENGINE_RK45  ? "   (rtol 1e-10)"
                   : e == MOLE_ENGINE_ODE ? "   (default step, checked at its half)"
                   : full                 ? ""
                                          : "   (goal < 5 us)");
        }
        if (sp[0].median > 0 && sp[1].median > 0)
            printf("  ratio rk45 / analytic  %.1fx\n", sp[1].median / sp[0].median);
        if (sp[0].median > 0 && sp[2].median > 0)
            printf("  ratio ode / analytic   %.0fx\n", sp[2].median / sp[0].median);
    }
    fflush(stdout);
    if (wanted(only, "ode"))
        cli_bench_ode(stdout);
    if (wanted(only, "sweep"))
        cli_bench_sweep(stdout);
    if (wanted(only, "render"))
        cli_bench_render(stdout);
    if (wanted(only, "python"))
        bench_python(stdout);
    if (wanted(only, "startup"))
        bench_startup(stdout);
    if (wanted(only, "drive"))
        cli_bench_drive(stdout);
    if (wanted(only, "design")) {
        cli_bench_design(stdout);
        cli_bench_fit(stdout);
    }
    return CLI_EXIT_OK;
}

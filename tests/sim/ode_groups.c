/* the ODE engine against the exact one over random groups drawn log-uniformly across the
 * documented sanity ranges (issue 13): each group either agrees with analytic within
 * 1% |S| + 0.01 mm (same end), or exits 1 naming why. Groups where analytic and rk45 disagree
 * are the exact engine's (issue 13 item 1) and are counted apart.
 *
 * usage: [MOLE_GROUPS=,i,j,] ode_groups [N [SEED [full]]]   prints one line per class, then every disagreeing group as
 * `--set` arguments; exit 0 when no group disagrees. Each group runs in a forked child with a
 * wall-clock limit, so a hang is counted, not suffered. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analytic/analytic.h"
#include "harness.h"
#include "sim/sim.h"

#define GROUP_WALL_S 120 /* a group still running after this counts as a hang (wall clock) */
/* the checker's step budget: 1e6 steps (3-20 s), a tenth of the engine's default, so a few
 * thousand groups finish in well under an hour; groups beyond it count as exit 1 (step
 * budget) */
#define GROUP_MAX_STEPS 1000000L

/* one sampled key: log-uniform over [hi / 10^decades, hi]. The default draw spans 6 decades
 * below each range's top (far below any real mole); `full` spans each documented range
 * (src/include/molesim/params.h): the masses down to 1e-11 kg, the springs to 1e-6 N/mm, the
 * ranges that open at 0 over 12 decades, and mu, N and g exactly 0 in one draw of ten. */
typedef struct Range {
    const char* key;
    double hi;           /* edge units */
    double decades;      /* 0: uniform over [0, hi] */
    double full_decades; /* the `full` draw's */
    bool zero_allowed;   /* 0 is in the range (closed at 0) */
} Range;

static const Range RANGES[] = {
    {"M0", 1000, 6, 14, false},      {"M1", 1000, 6, 14, false}, {"M2", 1000, 6, 14, false},
    {"k0", 1e5, 6, 11, false},       {"k1", 1e5, 6, 11, false},  {"preload", 1e4, 6, 12, false},
    {"gap", 1e4, 6, 12, false},      {"mu", 10, 6, 12, true},    {"N", 1e7, 6, 12, true},
    {"g", 1000, 6, 12, true},        {"e", 1, 0, 0, false},      {"t_max", 1e4, 6, 12, false},
};
#define RANGE_COUNT (sizeof RANGES / sizeof RANGES[0])

/* splitmix64: a fixed, portable stream (groups are the same on every machine) */
static uint64_t next_u64(uint64_t* s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t* s)
{
    return (double)(next_u64(s) >> 11) * 0x1p-53;
}

/* the group's values as text, so the report reproduces it with `molesim run --set` */
static void draw_group(uint64_t* seed, bool full, char text[RANGE_COUNT][32])
{
    for (size_t i = 0; i < RANGE_COUNT; i++) {
        const Range* r = &RANGES[i];
        double decades = full ? r->full_decades : r->decades;
        double u = uniform01(seed);
        double v = decades > 0 ? r->hi * pow(10.0, -decades * u) : r->hi * u;
        if (full && r->zero_allowed && uniform01(seed) < 0.1)
            v = 0;
        snprintf(text[i], sizeof text[i], "%.6g", v);
    }
}

/* outcome of one group, written by the child through a pipe */
typedef struct Outcome {
    int cls; /* Class */
    char why[700];
} Outcome;

enum Class {
    C_AGREE,
    C_EXIT1_LIMIT,    /* MOLE_ERR_LIMIT from ode: t_max, and analytic finished */
    C_EXIT1_BUDGET,   /* MOLE_ERR_LIMIT from ode: the step budget */
    C_EXIT1_DIVERGED, /* MOLE_ERR_DIVERGED from ode (guards) */
    C_EXIT1_REFUSED,  /* ode refused up front (MOLE_ERR_LIMIT/INVALID naming the step) */
    C_EXIT1_UNSETTLED, /* ode: the answer does not settle as its step is halved */
    C_BOTH_TMAX,      /* analytic and ode both reach t_max: agree */
    C_EXACT_SPLIT,    /* analytic and rk45 disagree: the exact engine's (issue 13 item 1) */
    C_EXACT_FAILED,   /* analytic or rk45 did not finish: nothing to compare with */
    C_REFUSED_INPUT,  /* outside the sanity range's joint rules (mass ratio, friction floor):
                         every engine refuses it with exit 2 before running */
    C_DISAGREE,
    C_HANG,
    C_CRASH,
    C_COUNT
};

static const char* const CLASS_NAME[C_COUNT] = {
    "agree (1% |S| + 0.01 mm, same end)",
    "ode exit 1: t_max (analytic finished)",
    "ode exit 1: step budget",
    "ode exit 1: diverged (guard)",
    "ode exit 1: refused up front",
    "ode exit 1: the answer does not settle as the step halves",
    "analytic and ode both reach t_max",
    "analytic and rk45 disagree (exact engine's)",
    "analytic or rk45 failed (no reference)",
    "refused as input (exit 2: a joint rule of the sanity range)",
    "DISAGREE",
    "HANG",
    "CRASH",
};

static bool same_answer(const MoleStroke* a, const MoleStroke* b, double rel, double abs_m)
{
    return a->end == b->end &&
           fabs(a->displacement - b->displacement) <= rel * fabs(a->displacement) + abs_m;
}

/* the child's outcome on a watchdog: which engine was still running (written by the signal
 * handler with write(2) alone, so it is async-signal-safe) */
static Outcome hang_outcome;
static int hang_fd = -1;

static void on_alarm(int sig)
{
    (void)sig;
    ssize_t n = write(hang_fd, &hang_outcome, sizeof hang_outcome);
    _exit(n == (ssize_t)sizeof hang_outcome ? 0 : 1);
}

static void stage(const char* engine)
{
    snprintf(hang_outcome.why, sizeof hang_outcome.why, "still in %s after %d s", engine,
             GROUP_WALL_S);
}

static Outcome judge(const MoleParams* p)
{
    Outcome o = {C_DISAGREE, ""};
    MoleStroke a, r, d;
    MoleError ea = {{0}}, er = {{0}}, ed = {{0}};
    stage("analytic");
    MoleStatus sa = mole_analytic_run(p, NULL, &a, &ea);
    stage("rk45");
    MoleStatus sr = mole_rk45_run(p, NULL, &r, &er);
    stage("ode");
    MoleOdeConfig cfg = {.max_steps = GROUP_MAX_STEPS};
    MoleStatus sd = mole_ode_run_config(p, NULL, &cfg, &d, NULL, &ed);
    if (sa != MOLE_OK && sa != MOLE_ERR_LIMIT) {
        o.cls = C_EXACT_FAILED;
        snprintf(o.why, sizeof o.why, "analytic: %s", ea.msg);
        return o;
    }
    if (sr != sa || (sa == MOLE_OK && !same_answer(&a, &r, 1e-6, 1e-9))) {
        /* rk45 out of steps is no reference, not a split */
        bool rk45_budget = sr == MOLE_ERR_LIMIT && strstr(er.msg, "steps") != NULL;
        o.cls = (sr == MOLE_OK || sr == MOLE_ERR_LIMIT) && !rk45_budget ? C_EXACT_SPLIT
                                                                        : C_EXACT_FAILED;
        snprintf(o.why, sizeof o.why, "analytic %s S %.6g mm, rk45 %s S %.6g mm %s",
                 mole_end_name(a.end), a.displacement / MOLE_MM, mole_end_name(r.end),
                 r.displacement / MOLE_MM, er.msg);
        return o;
    }
    if (sd == MOLE_ERR_DIVERGED) {
        o.cls = C_EXIT1_DIVERGED;
    } else if (sd == MOLE_ERR_LIMIT) {
        o.cls = strstr(ed.msg, "cannot resolve")    ? C_EXIT1_REFUSED
                : strstr(ed.msg, "does not settle") ? C_EXIT1_UNSETTLED
                : strstr(ed.msg, "step budget")     ? C_EXIT1_BUDGET
                : sa == MOLE_ERR_LIMIT           ? C_BOTH_TMAX
                                                 : C_EXIT1_LIMIT;
    } else if (sd == MOLE_OK && sa == MOLE_OK && same_answer(&a, &d, 0.01, 0.01 * MOLE_MM)) {
        o.cls = C_AGREE;
    } else {
        o.cls = C_DISAGREE;
        snprintf(ed.msg + strlen(ed.msg), sizeof ed.msg - strlen(ed.msg),
                 " [analytic %s S %.6g mm; ode %s S %.6g mm, %ld steps]", mole_end_name(a.end),
                 a.displacement / MOLE_MM, mole_end_name(d.end), d.displacement / MOLE_MM,
                 d.steps);
    }
    snprintf(o.why, sizeof o.why, "%s", ed.msg);
    return o;
}

static void print_counts(const long count[C_COUNT], long groups, const char* label)
{
    printf("%ld groups, log-uniform (%s)\n", groups, label);
    for (int c = 0; c < C_COUNT; c++)
        printf("  %6ld  %s\n", count[c], CLASS_NAME[c]);
    fflush(stdout);
}

int main(int argc, char** argv)
{
    long n = argc > 1 ? atol(argv[1]) : 200;
    uint64_t seed = argc > 2 ? strtoull(argv[2], NULL, 10) : 13;
    bool full = argc > 3 && strcmp(argv[3], "full") == 0;
    char label[64];
    snprintf(label, sizeof label, "seed %s, %s", argc > 2 ? argv[2] : "13",
             full ? "each documented range whole" : "6 decades below each range's top");
    long count[C_COUNT] = {0};
    /* MOLE_GROUPS=",19,47,": judge only those groups of the stream (a rerun of a report's) */
    const char* only = getenv("MOLE_GROUPS");
    for (long g = 0; g < n; g++) {
        char text[RANGE_COUNT][32];
        draw_group(&seed, full, text);
        char mark[32];
        snprintf(mark, sizeof mark, ",%ld,", g);
        if (only && !strstr(only, mark))
            continue;
        MoleParams p = mole_params_paper();
        MoleError err = {{0}};
        for (size_t i = 0; i < RANGE_COUNT; i++)
            CHECK(mole_params_set(&p, RANGES[i].key, text[i], &err) == MOLE_OK);
        p.mu_s = p.mu;
        if (mole_params_validate(&p, &err) != MOLE_OK) {
            count[C_REFUSED_INPUT]++; /* each key is in range, their combination is not */
            continue;
        }
        int fd[2];
        if (pipe(fd) != 0)
            return 1;
        fflush(stdout);
        pid_t pid = fork();
        if (pid == 0) {
            close(fd[0]);
            hang_outcome.cls = C_HANG;
            hang_fd = fd[1];
            signal(SIGALRM, on_alarm);
            alarm(GROUP_WALL_S);
            Outcome o = judge(&p);
            _exit(write(fd[1], &o, sizeof o) == (ssize_t)sizeof o ? 0 : 1);
        }
        close(fd[1]);
        Outcome o;
        ssize_t got = read(fd[0], &o, sizeof o);
        close(fd[0]);
        int status = 0;
        waitpid(pid, &status, 0);
        if (got != (ssize_t)sizeof o) {
            o.cls = C_CRASH;
            snprintf(o.why, sizeof o.why, "signal %d",
                     WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        }
        count[o.cls]++;
        if ((g + 1) % 250 == 0 && g + 1 < n)
            print_counts(count, g + 1, label); /* so far */
        if (o.cls >= C_EXIT1_LIMIT && o.cls != C_BOTH_TMAX && o.cls != C_AGREE) {
            printf("group %ld %s:", g, CLASS_NAME[o.cls]);
            for (size_t i = 0; i < RANGE_COUNT; i++)
                printf(" --set %s=%s", RANGES[i].key, text[i]);
            printf("\n    %s\n", o.why);
        }
    }
    print_counts(count, n, label);
    CHECK(count[C_DISAGREE] == 0 && count[C_HANG] == 0 && count[C_CRASH] == 0);
    return mole_test_exit();
}

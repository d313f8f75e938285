/* regression: the ode engine is deterministic. The same stroke twice in one process, in two
 * threads at once (each world has its own threading implementation;
 * design.md 6), in two forked workers at once, and through the molesim executable twice at
 * once give identical bytes (dWorldStep uses no random numbers; QuickStep would). */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "sim/sim.h"

/* one stroke and its trajectory as bytes: the stroke record, then every column */
typedef struct Bytes {
    size_t len;
    unsigned char data[1 << 22];
} Bytes;

static void append(Bytes* b, const void* p, size_t n)
{
    if (b->len + n <= sizeof b->data) {
        memcpy(b->data + b->len, p, n);
        b->len += n;
    }
}

static void stroke_bytes(Bytes* b)
{
    MoleParams p = mole_params_paper();
    p.M0 = 0.3, p.M2 = 0.1, p.k0 = 9.5e3, p.k1 = 4.5e3; /* Table 3 minimum: recoil and slip */
    MoleTrajectory* tr = mole_traj_create(1e-4, p.t_max);
    MoleRunOptions opt = {.traj = tr};
    MoleStroke s;
    MoleError err = {{0}};
    memset(&s, 0, sizeof s);
    MoleStatus st = mole_ode_run(&p, &opt, &s, &err);
    b->len = 0;
    append(b, &st, sizeof st);
    append(b, &s, sizeof s);
    append(b, tr->t, tr->count * sizeof(double));
    for (int i = 0; i < 3; i++) {
        append(b, tr->x[i], tr->count * sizeof(double));
        append(b, tr->v[i], tr->count * sizeof(double));
    }
    for (int c = 0; c < tr->extra_count; c++)
        append(b, tr->extra[c], tr->count * sizeof(double));
    mole_traj_destroy(tr);
}

static Bytes first, second, child[2];

static void read_all(int fd, Bytes* b)
{
    b->len = 0;
    ssize_t n;
    while ((n = read(fd, b->data + b->len, sizeof b->data - b->len)) > 0)
        b->len += (size_t)n;
}

static void test_in_process(void)
{
    stroke_bytes(&first);
    stroke_bytes(&second);
    CHECK(first.len > 1000);
    CHECK(first.len == second.len && memcmp(first.data, second.data, first.len) == 0);
}

static void* thread_stroke(void* b)
{
    stroke_bytes(b);
    return NULL;
}

static void test_threads(void)
{
    pthread_t t[2];
    bool started[2];
    for (int w = 0; w < 2; w++)
        started[w] = pthread_create(&t[w], NULL, thread_stroke, &child[w]) == 0;
    for (int w = 0; w < 2; w++) {
        CHECK(started[w]);
        if (!started[w])
            continue;
        pthread_join(t[w], NULL);
        CHECK(child[w].len == first.len && memcmp(child[w].data, first.data, first.len) == 0);
    }
}

static void test_forked_workers(void)
{
    int fds[2][2];
    pid_t pid[2];
    for (int w = 0; w < 2; w++) {
        CHECK(pipe(fds[w]) == 0);
        pid[w] = fork();
        if (pid[w] == 0) {
            close(fds[w][0]);
            stroke_bytes(&second);
            size_t off = 0;
            while (off < second.len) {
                ssize_t n = write(fds[w][1], second.data + off, second.len - off);
                if (n <= 0)
                    _exit(1);
                off += (size_t)n;
            }
            _exit(0);
        }
        close(fds[w][1]);
    }
    /* both run at once; read both pipes to the end (each child blocks until read) */
    for (int w = 0; w < 2; w++) {
        read_all(fds[w][0], &child[w]);
        close(fds[w][0]);
        int status = 0;
        waitpid(pid[w], &status, 0);
        CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        CHECK(child[w].len == first.len && memcmp(child[w].data, first.data, first.len) == 0);
    }
}

/* the executable: two `molesim run --engine ode --json` at once print the same bytes */
static void test_executable(void)
{
    const char* exe = getenv("MOLESIM");
    const char* scenes = getenv("MOLE_SCENES_DIR");
    if (!exe || !scenes)
        return;
    char cmd[2][8192];
    FILE* f[2];
    for (int w = 0; w < 2; w++) {
        snprintf(cmd[w], sizeof cmd[w], "'%s' run '%s/table3-min.yaml' --engine ode --json", exe,
                 scenes);
        f[w] = popen(cmd[w], "r");
        CHECK(f[w] != NULL);
    }
    for (int w = 0; w < 2; w++) {
        child[w].len = f[w] ? fread(child[w].data, 1, sizeof child[w].data, f[w]) : 0;
        CHECK(f[w] && pclose(f[w]) == 0);
    }
    CHECK(child[0].len > 100);
    CHECK(child[0].len == child[1].len && memcmp(child[0].data, child[1].data, child[0].len) == 0);
    child[0].data[child[0].len < 200 ? child[0].len : 200] = 0;
    CHECK_CONTAINS((const char*)child[0].data, "\"engine\": \"ode\"");
}

int main(int argc, char** argv)
{
    MOLE_RUN(test_in_process);
    MOLE_RUN(test_threads);
    MOLE_RUN(test_forked_workers);
    MOLE_RUN(test_executable);
    return mole_test_exit();
}

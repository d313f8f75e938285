/* sim: ODE's process-wide state. Its init and close (a reference count that is not
 * thread-safe: two threads starting strokes at once tripped "m_defaultThreadingImpl == NULL" in
 * initializeDefaultThreading under ASan, test_ode_determinism), taken under one lock; and its
 * internal errors as a failed step instead of abort().
 *
 * ODE reports a broken invariant (e.g. "!bSafeNormalize4Fault" in dxNormalize4 when a
 * body's quaternion has become NaN inside dWorldStep) through dDebug, which calls the debug
 * handler and then abort()s; dError does the same. ODE's own error.cpp names longjmp out of
 * the handler as the way to recover. Only that step is abandoned: the caller reports the
 * stroke as diverged (exit 1) and destroys its world, which is never stepped again. What the
 * abandoned frames held is lost: ODE's job record for the step, 80 bytes a failure (LSan sees
 * it: tests/sim/lsan-ode-trap.supp). The jump target is per thread, so strokes in several
 * threads each catch their own. */
#include "sim_internal.h"

#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

static _Thread_local jmp_buf* trap_target;
static _Thread_local char trap_why[200];

static void on_ode_failure(int num, const char* msg, va_list ap)
{
    if (!trap_target) { /* outside a trapped call: ODE's own behaviour, abort after it */
        fprintf(stderr, "ODE error %d: ", num);
        vfprintf(stderr, msg, ap);
        fputc('\n', stderr);
        abort();
    }
    int n = snprintf(trap_why, sizeof trap_why, "ODE internal error %d: ", num);
    if (n > 0 && (size_t)n < sizeof trap_why)
        vsnprintf(trap_why + n, sizeof trap_why - (size_t)n, msg, ap);
    longjmp(*trap_target, 1);
}

bool ode_trap_call(void (*fn)(void*), void* arg, char* why, size_t why_size)
{
    jmp_buf target;
    if (setjmp(target) != 0) {
        trap_target = NULL;
        snprintf(why, why_size, "%s", trap_why);
        return false;
    }
    trap_target = &target;
    fn(arg);
    trap_target = NULL;
    return true;
}

/* at most this many abandoned implementations are kept reachable; a process that fails more
 * strokes than that inside ODE leaks the rest (a few hundred bytes each) */
#define KEPT_MAX 64
static dThreadingImplementationID kept[KEPT_MAX];
static int kept_count;
/* one lock for ODE's process-wide state: its init count, its handlers, the kept list */
static pthread_mutex_t ode_lock = PTHREAD_MUTEX_INITIALIZER;

void ode_trap_keep(dThreadingImplementationID threading)
{
    pthread_mutex_lock(&ode_lock);
    if (kept_count < KEPT_MAX)
        kept[kept_count++] = threading;
    pthread_mutex_unlock(&ode_lock);
}

void ode_open(void)
{
    pthread_mutex_lock(&ode_lock);
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
    /* once for the process would do; here it is on the path every stroke takes, off the
     * step's */
    dSetErrorHandler(on_ode_failure);
    dSetDebugHandler(on_ode_failure);
    pthread_mutex_unlock(&ode_lock);
}

void ode_close(void)
{
    pthread_mutex_lock(&ode_lock);
    dCloseODE();
    pthread_mutex_unlock(&ode_lock);
}

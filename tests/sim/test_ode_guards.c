/* unit: the engine's guards and refusals (a blow-up is MOLE_ERR_DIVERGED with time, step and
 * reason, t_max is MOLE_ERR_LIMIT), the
 * trajectory's audit columns, and the collider probe. */
#include "harness.h"
#include "sim/sim_internal.h"

/* an explicit spring far beyond leapfrog's stability limit omega h < 2 must be caught as
 * divergence, never returned as a stroke */
static void test_blow_up(void)
{
    MoleParams p = mole_params_paper();
    p.k1 = 1e7; /* N/m: omega = sqrt(k1 / M0) = 1e4 rad/s, omega h = 10 at h = 1e-3 */
    MoleRunOptions opt = {.dt = 1e-3};
    MoleStroke s;
    MoleError err = {{0}};
    MoleStatus st = mole_ode_run(&p, &opt, &s, &err);
    CHECK(st == MOLE_ERR_DIVERGED);
    CHECK_CONTAINS(err.msg, "diverged at t = ");
    CHECK_CONTAINS(err.msg, "step ");
    CHECK(s.end == MOLE_END_NONE);
}

/* ODE's internal errors (dDebug, dError) abort() by default; inside a step they are a failed
 * step (src/sim/trap.c) */
static void raise_ode_debug(void* arg)
{
    dDebug(1, "raised by the test, %d", *(int*)arg);
}

static void test_internal_error(void)
{
    int seven = 7;
    char why[200] = "";
    ode_open(); /* sets the handlers */
    CHECK(!ode_trap_call(raise_ode_debug, &seven, why, sizeof why));
    ode_close();
    CHECK_CONTAINS(why, "ODE internal error 1: raised by the test, 7");
    /* a 0.94 ug housing under a 1.7 kg hammer (ratio 1.8e9, inside the 2e9 the engine takes):
     * at dt 4e-7 s dWorldStep's quaternion normalisation fails (it aborted the process before);
     * now a diverged stroke naming ODE's error (ode_groups' full draw, seed 2026, group 19; at
     * the default step the refinement goes past it to the exact engine's -70.4442 mm, 18 s of
     * CPU, too long for ctest) */
    MoleParams p = mole_params_paper();
    p.M0 = 0.000431029, p.M1 = 1.71971, p.M2 = 9.42159e-10;
    p.k0 = 7.16062 * MOLE_N_PER_MM, p.k1 = 28.26 * MOLE_N_PER_MM;
    p.preload = 4.81943 * MOLE_MM, p.gap = 70.4664 * MOLE_MM;
    p.mu = p.mu_s = 1.58046e-08, p.N = 10.3697, p.g = 495.939, p.e = 0.55688;
    p.t_max = 0.00416833;
    MoleRunOptions opt = {.dt = 4e-7};
    MoleStroke s;
    MoleError err = {{0}};
    CHECK(mole_ode_run(&p, &opt, &s, &err) == MOLE_ERR_DIVERGED);
    CHECK_CONTAINS(err.msg, "ODE internal error");
    CHECK(s.end == MOLE_END_NONE);
}

static void test_limits(void)
{
    MoleParams p = mole_params_paper();
    p.t_max = 0.01; /* before the impact at 0.017 s */
    MoleStroke s;
    MoleError err = {{0}};
    CHECK(mole_ode_run(&p, NULL, &s, &err) == MOLE_ERR_LIMIT);
    CHECK_CONTAINS(err.msg, "t_max");
    CHECK(s.end == MOLE_END_TMAX);
    CHECK(!s.finished);

}

/* the energy budget balances: kinetic + springs + friction work stays at the preload's
 * energy to the guard's tolerance, and the impulse column carries the impact */
static void test_audit_columns(void)
{
    MoleParams p = mole_params_paper();
    MoleTrajectory* tr = mole_traj_create(1e-4, p.t_max);
    MoleRunOptions opt = {.traj = tr};
    MoleStroke s;
    MoleError err = {{0}};
    CHECK(mole_ode_run(&p, &opt, &s, &err) == MOLE_OK);
    CHECK(tr->extra_count == 6);
    double e0 = 0.5 * p.k1 * p.preload * p.preload, worst = 0, impulse = 0;
    for (size_t i = 0; i < tr->count; i++) {
        worst = fmax(worst, fabs(tr->extra[5][i]));
        impulse += tr->extra[0][i];
        /* the balance column is the sum of the others minus E0 */
        CHECK_NEAR(tr->extra[1][i] + tr->extra[2][i] + tr->extra[3][i] + tr->extra[4][i] - e0,
                   tr->extra[5][i], 1e-9);
    }
    CHECK(worst < 1e-3 * e0);
    /* the anvil's impulse on the housing: M2 (v2+ - v2-) of eq. (4) at the impact */
    CHECK(impulse > 0.5 && impulse < 2.0);
    CHECK_NEAR(tr->extra[3][tr->count - 1], 0.33, 0.05); /* J dissipated (measured 0.330) */
    mole_traj_destroy(tr);
}

static void test_probe(void)
{
    MoleColliderProbe e[MOLE_PROBE_MAX];
    int n = mole_ode_probe_colliders(e, MOLE_PROBE_MAX);
    CHECK(n >= 4);
    /* the engine's two pairs run ODE's own colliders, without libccd */
    CHECK(strstr(e[0].pair, "coaxial") && e[0].contacts > 0 && e[0].ccd_calls == 0);
    CHECK(strstr(e[1].pair, "box") && e[1].contacts == 2 && e[1].ccd_calls == 0);
    /* a tilted cylinder pair falls back to libccd's MPR: the counter sees it */
    CHECK(strstr(e[2].pair, "tilted") && e[2].contacts > 0 && e[2].ccd_calls > 0);
    /* a whole stroke makes no libccd call (the counter read around it, as bench does) */
    MoleParams p = mole_params_paper();
    MoleStroke s;
    MoleOdeStats st;
    MoleError err = {{0}};
    long ccd0 = mole_ode_ccd_calls();
    CHECK(mole_ode_run_config(&p, NULL, NULL, &s, &st, &err) == MOLE_OK);
    CHECK(mole_ode_ccd_calls() == ccd0);
    CHECK(st.max_depth < 2 * SIM_SURFACE_LAYER); /* resting contacts sit in the layer */
}

int main(int argc, char** argv)
{
    MOLE_RUN(test_blow_up);
    MOLE_RUN(test_internal_error);
    MOLE_RUN(test_limits);
    MOLE_RUN(test_audit_columns);
    MOLE_RUN(test_probe);
    return mole_test_exit();
}

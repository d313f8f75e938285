/* physics: each part of the ODE scene against its closed form (spring period and energy,
 * elastic impact, stick below f and slip above, slide-and-stop distance) and the engine's
 * convergence order against the exact stroke. */
#include "analytic/analytic.h"
#include "harness.h"
#include "sim/sim_testing.h"

#define H 5e-5 /* s, a step of the order of the default */

/* a scene with nothing loaded: no preload (the force spring at its free length) */
/* one step that ODE must not fail */
static void step(OdeSim* s, double h, OdeStepInfo* info)
{
    char why[200];
    bool ok = ode_sim_step(s, h, info, why, sizeof why);
    if (!ok)
        fprintf(stderr, "step failed: %s\n", why);
    CHECK(ok);
}

static MoleParams quiet_params(void)
{
    MoleParams p = mole_params_paper();
    p.preload = 0;
    return p;
}

/* suppressor on the brake spring, housing held by a large regolith force: the suppressor
 * leaves backwards at v0 and returns to x0 = 0 after half a period pi sqrt(M0 / k0). The
 * explicit spring force keeps the energy to second order over many periods (a joint-stop
 * spring would lose it at first order, design.md 6). */
static void test_spring_period(void)
{
    MoleParams p = quiet_params();
    p.M0 = 0.3;
    p.k0 = 2.0 * MOLE_N_PER_MM;
    p.N = 1000; /* mu N = 150 N holds the housing against k0 A = 2.4 N */
    OdeSim s;
    MoleError err;
    CHECK(ode_sim_init(&s, &p, false, &err) == MOLE_OK);
    double v0 = -0.1, omega = sqrt(p.k0 / p.M0);
    ode_sim_set_velocity(&s, B_SUPP, v0);
    OdeStepInfo info;
    double x[3], prev = 0, t_half = NAN, xmin = 0, e_err = 0;
    for (int i = 0; i < 20000; i++) {
        double t0 = s.t;
        step(&s, H, &info);
        ode_sim_positions(&s, x);
        xmin = fmin(xmin, x[B_SUPP]);
        if (isnan(t_half) && prev < 0 && x[B_SUPP] >= 0)
            t_half = t0 + info.h * (-prev) / (x[B_SUPP] - prev); /* crossing back to 0 */
        if (!isnan(t_half))
            break;
        prev = x[B_SUPP];
    }
    CHECK_NEAR(t_half, M_PI / omega, 1e-6 * M_PI / omega);
    CHECK_NEAR(xmin, v0 / omega, 1e-5 * fabs(v0 / omega));
    ode_sim_deinit(&s);

    /* energy over 10 periods with the suppressor swinging through the brake spring only
     * (a force spring of 1e-3 N/m: the hammer stays out of it) */
    p.k1 = 1e-3;
    CHECK(ode_sim_init(&s, &p, false, &err) == MOLE_OK);
    ode_sim_set_velocity(&s, B_SUPP, v0);
    double e0 = 0.5 * p.M0 * v0 * v0;
    double t_end = 10 * 2 * M_PI / omega;
    double u[3], u_prev[3] = {v0, 0, 0};
    while (s.t < t_end) {
        double xs[3];
        ode_sim_positions(&s, xs);
        step(&s, H, &info);
        ode_sim_velocities(&s, u);
        /* energy at the step start: velocity there is the mean of the two half steps */
        double v = 0.5 * (u_prev[B_SUPP] + u[B_SUPP]);
        e_err =
            fmax(e_err, fabs(0.5 * p.M0 * v * v + 0.5 * p.k0 * xs[B_SUPP] * xs[B_SUPP] - e0) / e0);
        memcpy(u_prev, u, sizeof u);
    }
    /* leapfrog's energy error (omega h)^2 / 8 = 1.7e-6, bounded: not growing, not lost */
    CHECK(e_err < 1e-5);
    if (!(e_err < 1e-5))
        fprintf(stderr, "relative energy error over 10 periods %.3g\n", e_err);
    ode_sim_deinit(&s);
}

/* seed eq. (4) with restitution e: the hammer strikes the free housing (no friction, no
 * preload, near-zero springs); the impulse sub-step gives momentum and energy exactly */
static void test_elastic_impact(void)
{
    double es[2] = {1.0, 0.5};
    for (int k = 0; k < 2; k++) {
        MoleParams p = quiet_params();
        p.mu = p.mu_s = 0;
        p.k0 = 1e-3;
        p.k1 = 1e-3;
        p.e = es[k];
        OdeSim s;
        MoleError err;
        CHECK(ode_sim_init(&s, &p, false, &err) == MOLE_OK);
        double v = 3.0;
        ode_sim_set_velocity(&s, B_HAMMER, v);
        OdeStepInfo info;
        double u[3];
        bool hit = false;
        for (int i = 0; i < 4000 && !hit; i++) {
            step(&s, H, &info);
            hit = info.anvil_contact;
        }
        CHECK(hit);
        ode_sim_velocities(&s, u);
        double v1, v2;
        mole_impact_velocities(p.M1, p.M2, p.e, v, 0, &v1, &v2);
        CHECK_NEAR(u[B_HAMMER], v1, 1e-6 * v);
        CHECK_NEAR(u[B_HOUSING], v2, 1e-6 * v);
        CHECK_NEAR(p.M1 * u[B_HAMMER] + p.M2 * u[B_HOUSING], p.M1 * v, 1e-6 * p.M1 * v);
        CHECK_NEAR(info.anvil_impulse, p.M2 * v2, 1e-6 * p.M1 * v);
        if (p.e == 1.0)
            CHECK_NEAR(0.5 * p.M1 * u[1] * u[1] + 0.5 * p.M2 * u[2] * u[2], 0.5 * p.M1 * v * v,
                       1e-6 * 0.5 * p.M1 * v * v);
        ode_sim_deinit(&s);
    }
}

/* a horizontal push M2 a on the housing alone (springs off, so the suppressor and the hammer
 * ride free on their sliders but their weight rests on the housing): it sticks while
 * M2 a < f_s and slides with a - f / M2 above, f = mu (g (M0 + M1 + M2) + N) (seed eq. 1) */
static double push_run(const MoleParams* p, double a, double t_end)
{
    OdeSim s;
    MoleError err;
    CHECK(ode_sim_init(&s, p, false, &err) == MOLE_OK);
    ode_sim_test_springs_off(&s);
    ode_sim_test_push(&s, a);
    OdeStepInfo info;
    while (s.t < t_end - 1e-12)
        step(&s, fmin(H, t_end - s.t), &info);
    double x[3];
    ode_sim_positions(&s, x);
    ode_sim_deinit(&s);
    return x[B_HOUSING];
}

static void test_stick_slip(void)
{
    double T = 0.05;
    /* bar friction alone, then with the regolith motor (N = 20 N), then mu_s > mu */
    for (int k = 0; k < 3; k++) {
        MoleParams p = quiet_params();
        if (k == 1)
            p.N = 20;
        if (k == 2)
            p.mu_s = 0.3;
        double W = p.g * (p.M0 + p.M1 + p.M2) + p.N;
        double f_k = p.mu * W, f_s = p.mu_s * W;
        double below = 0.95 * f_s / p.M2, above = 1.2 * f_s / p.M2;
        double x_below = push_run(&p, below, T);
        double x_above = push_run(&p, above, T);
        /* the stick rows hold to the contact CFM: a micrometre would be a failure */
        CHECK_NEAR(x_below, 0.0, 1e-9);
        double want = 0.5 * (above - f_k / p.M2) * T * T;
        /* leapfrog is exact for constant acceleration; the tolerance covers the first step's
         * static-to-kinetic switch (one step of f_s - f_k) */
        CHECK_NEAR(x_above, want, 1e-6 * want + (f_s - f_k) / p.M2 * H * T);
    }
}

/* the housing launched forward at v0 (springs off): friction stops it after M2 v0^2 / (2 f),
 * with f carrying the weight of all three bodies (seed eq. 1) and the regolith's mu N */
static void test_slide_and_stop(void)
{
    MoleParams p = quiet_params();
    p.N = 5;
    OdeSim s;
    MoleError err;
    CHECK(ode_sim_init(&s, &p, false, &err) == MOLE_OK);
    ode_sim_test_springs_off(&s);
    double v0 = 0.5, f = p.mu * (p.g * (p.M0 + p.M1 + p.M2) + p.N);
    ode_sim_set_velocity(&s, B_HOUSING, v0);
    OdeStepInfo info;
    double u[3] = {0, 0, v0}, x[3];
    for (int i = 0; i < 100000 && u[B_HOUSING] > SIM_V_STUCK; i++) {
        step(&s, H, &info);
        ode_sim_velocities(&s, u);
    }
    ode_sim_positions(&s, x);
    double want = p.M2 * v0 * v0 / (2 * f);
    /* the stop falls inside the last step: its drift resolves it to a h^2 */
    CHECK_NEAR(x[B_HOUSING], want, f / p.M2 * H * H);
    CHECK_NEAR(u[B_HOUSING], 0.0, SIM_V_STUCK);
    ode_sim_deinit(&s);
}

/* the stroke converges to the exact one at second order as dt shrinks. The Table 3 maximum
 * is already at round-off (|dS| ~ 1e-5 mm at every step), so a group with a clean error is
 * used: measured |dS| 6.0e-4, 1.3e-4, 4.0e-5 mm (orders 2.2, 1.7) */
static void test_convergence(void)
{
    MoleParams p = mole_params_paper();
    p.M0 = 0.112, p.M1 = 0.886, p.M2 = 0.164;
    p.k0 = 2.72 * MOLE_N_PER_MM, p.k1 = 5.63 * MOLE_N_PER_MM;
    MoleStroke a, o;
    MoleError err;
    CHECK(mole_analytic_run(&p, NULL, &a, &err) == MOLE_OK);
    double e[3];
    double dts[3] = {1e-4, 5e-5, 2.5e-5};
    for (int k = 0; k < 3; k++) {
        MoleRunOptions opt = {.dt = dts[k]};
        CHECK(mole_ode_run(&p, &opt, &o, &err) == MOLE_OK);
        e[k] = fabs(o.displacement - a.displacement);
        printf("dt %g: |dS| %.3e mm\n", dts[k], e[k] / MOLE_MM);
    }
    /* better than first order at each halving (order > 1.3) */
    CHECK(e[1] < 0.4 * e[0]);
    CHECK(e[2] < 0.4 * e[1]);
    CHECK(e[0] < 0.1 * (0.01 * fabs(a.displacement) + 1e-5)); /* a tenth of the goal */
}

int main(int argc, char** argv)
{
    MOLE_RUN(test_spring_period);
    MOLE_RUN(test_elastic_impact);
    MOLE_RUN(test_stick_slip);
    MOLE_RUN(test_slide_and_stop);
    MOLE_RUN(test_convergence);
    return mole_test_exit();
}

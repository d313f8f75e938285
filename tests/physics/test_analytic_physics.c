/* physics: the closed-form and RK45 segment solvers and the stroke against answers derived
 * by hand. Tolerances: the closed form is exact up to rounding and the event locator's noise
 * floor (1e-12 relative), so 1e-9 relative is a generous bound; RK45 at rtol 1e-10 is held to
 * 1e-7 relative. */
#include "analytic/analytic_internal.h"
#include "harness.h"

typedef MoleStatus (*Solver)(void*, const Dynamics*, const EventFn*, int, double,
                             const double*, double, MoleTrajectory*, SegmentResult*,
                             MoleError*);

static MoleStatus solve(Solver s, const Dynamics* d, const EventFn* ev, int nev,
                        const double y0[Y_N], double t_limit, SegmentResult* r)
{
    MoleError err;
    ExactCache cache = {.next = 0}; /* every entry invalid */
    Rk45Options o = {.rtol = 1e-10, .atol = 1e-13, .max_steps = 1000000};
    void* ctx = s == mole_exact_segment ? (void*)&cache : (void*)&o;
    return s(ctx, d, ev, nev, 0.0, y0, t_limit, NULL, r, &err);
}

/* a body on a spring to a fixed housing: x = A cos(w t); crosses zero at T/4 */
static void spring_period(Solver s, double rel)
{
    Dynamics d = {.mass = {0.3, 1, 1}, .active = {true, false, false}};
    d.K[0][0] = 2000;
    double A = 0.01, w = sqrt(2000 / 0.3);
    double y0[Y_N] = {A};
    EventFn ev = {.a = {1}}; /* g = x0 */
    SegmentResult r;
    CHECK(solve(s, &d, &ev, 1, y0, 1.0, &r) == MOLE_OK);
    CHECK(r.fired == 0);
    CHECK_NEAR(r.t, 0.5 * MOLE_PI / w, rel * r.t);
    CHECK_NEAR(r.y[Y_V0], -A * w, rel * A * w); /* all the energy is kinetic there */
}

/* a dip below zero of 1e-9 m lasting about 9 us must be found; a near miss by 1e-9 m
 * must not be reported (the minimum of x0 = A cos(w t) is -A at T/2) */
static void dip_and_near_miss(Solver s)
{
    Dynamics d = {.mass = {0.3, 1, 1}, .active = {true, false, false}};
    d.K[0][0] = 3000; /* w = 100 rad/s */
    double A = 0.01, w = 100.0, T = 2 * MOLE_PI / w;
    double y0[Y_N] = {A};
    for (int miss = 0; miss < 2; miss++) {
        double delta = miss ? -1e-9 : 1e-9;
        EventFn ev = {.a = {1}, .c = A - delta}; /* min of g = -delta */
        SegmentResult r;
        CHECK(solve(s, &d, &ev, 1, y0, 0.9 * T, &r) == MOLE_OK);
        if (miss) {
            CHECK(r.fired == -1);
        } else {
            /* root where A cos(w t) = delta - A, just before T/2 */
            double want = acos((delta - A) / A) / w;
            CHECK(r.fired == 0);
            CHECK_NEAR(r.t, want, 1e-7);
        }
    }
}

/* a housing sliding from v0 against f stops after M2 v0^2 / (2 f), at t = M2 v0 / f */
static void slide_and_stop(Solver s, double rel)
{
    double M2 = 0.7, f = 2.5, v0 = 1.3;
    Dynamics d = {.mass = {1, 1, M2}, .active = {false, false, true}, .F = {0, 0, -f}};
    double y0[Y_N] = {0, 0, 0, 0, 0, v0};
    EventFn ev = {.a = {0, 0, 0, 0, 0, 1}}; /* g = v2 */
    SegmentResult r;
    CHECK(solve(s, &d, &ev, 1, y0, 10.0, &r) == MOLE_OK);
    CHECK(r.fired == 0);
    CHECK_NEAR(r.y[Y_X2], M2 * v0 * v0 / (2 * f), rel * M2 * v0 * v0 / (2 * f));
    CHECK_NEAR(r.t, M2 * v0 / f, rel * M2 * v0 / f);
}

/* release with the housing held and a negligible brake spring (k0 = 1e-3 N/m, a relative
 * effect of k0/k1 = 1e-7): two masses pushed apart by k1 from compression c. Momentum
 * M0 v0 + M1 v1 = 0 and energy k1 c^2 / 2 = (M0 v0^2 + M1 v1^2) / 2 give
 * v1 = c sqrt(k1 M0 / (M1 (M0 + M1))); the release comes after a quarter period of
 * w = sqrt(k1 (M0 + M1) / (M0 M1)). */
static void two_mass_release(Solver s)
{
    double M0 = 0.4, M1 = 0.9, k1 = 6000, k0 = 1e-3, c = 0.02;
    Dynamics d = {.mass = {M0, M1, 1}, .active = {true, true, false}};
    d.K[0][0] = k0 + k1, d.K[0][1] = d.K[1][0] = -k1, d.K[1][1] = k1;
    d.F[0] = -k1 * c, d.F[1] = k1 * c;
    double y0[Y_N] = {0};
    EventFn ev = {.a = {1, -1}, .c = c}; /* g = c - (x1 - x0) */
    SegmentResult r;
    CHECK(solve(s, &d, &ev, 1, y0, 1.0, &r) == MOLE_OK);
    double v1 = c * sqrt(k1 * M0 / (M1 * (M0 + M1)));
    double w = sqrt(k1 * (M0 + M1) / (M0 * M1));
    CHECK(r.fired == 0);
    CHECK_NEAR(r.y[Y_V1], v1, 1e-6 * v1);
    CHECK_NEAR(r.y[Y_V0], -M1 * v1 / M0, 1e-6 * M1 * v1 / M0);
    CHECK_NEAR(r.t, 0.5 * MOLE_PI / w, 1e-6 * r.t);
}

/* stick below f and slip above: the housing starts to slide exactly when the brake
 * spring's force reaches f, and never when f exceeds the energy bound
 * k0 |x0| <= c sqrt(k0 k1) (all of k1 c^2 / 2 stored in k0) */
static void stick_and_slip(Solver s)
{
    double M0 = 0.3, M1 = 0.7, k0 = 2000, k1 = 5000, c = 0.02;
    Dynamics d = {.mass = {M0, M1, 1}, .active = {true, true, false}};
    d.K[0][0] = k0 + k1, d.K[0][1] = d.K[1][0] = -k1, d.K[1][1] = k1;
    d.F[0] = -k1 * c, d.F[1] = k1 * c;
    double y0[Y_N] = {0};
    double bound = c * sqrt(k0 * k1);
    for (int slips = 0; slips < 2; slips++) {
        double f = slips ? 0.5 * bound : 1.001 * bound;
        EventFn ev[2] = {{.a = {-k0, 0, k0}, .c = f}, {.a = {k0, 0, -k0}, .c = f}};
        SegmentResult r;
        CHECK(solve(s, &d, ev, 2, y0, 0.5, &r) == MOLE_OK);
        if (!slips) {
            CHECK(r.fired == -1);
        } else {
            CHECK(r.fired == 1); /* backward: the suppressor recoils into the brake spring */
            CHECK_NEAR(k0 * (r.y[Y_X2] - r.y[Y_X0]), f, 1e-9 * f);
        }
    }
}

/* eq. (4): elastic impact keeps momentum and energy; restitution e scales the relative
 * velocity */
static void impact(void)
{
    double M1 = 0.9, M2 = 0.4, v1 = 2.0, v2 = -0.3, a, b;
    mole_impact_velocities(M1, M2, 1.0, v1, v2, &a, &b);
    CHECK_NEAR(M1 * a + M2 * b, M1 * v1 + M2 * v2, 1e-15);
    CHECK_NEAR(M1 * a * a + M2 * b * b, M1 * v1 * v1 + M2 * v2 * v2, 1e-14);
    CHECK_NEAR(b - a, v1 - v2, 1e-15);
    mole_impact_velocities(M1, M2, 0.5, v1, v2, &a, &b);
    CHECK_NEAR(M1 * a + M2 * b, M1 * v1 + M2 * v2, 1e-15);
    CHECK_NEAR(b - a, 0.5 * (v1 - v2), 1e-15);
}

/* issue 13 item 1: a housing that starts to slip begins at v2 = 0, with a located slip state
 * whose force is f only to within the slip event's noise floor; that zero must be stepped
 * off, never taken as the stop. This group (random, from the sanity range) used to end with
 * `stopped_before_impact` at the slip's instant, S ~ 0; rk45 finds the impact and
 * S = 1.238 mm. The two engines must agree to the 1e-6 mm of design.md section 5. */
static void slip_start_is_not_a_stop(void)
{
    MoleParams p = mole_params_paper();
    p.M0 = 0.0272715, p.M1 = 0.584773, p.M2 = 0.0381729;
    p.k0 = 46.3329 * MOLE_N_PER_MM, p.k1 = 11.2751 * MOLE_N_PER_MM;
    p.preload = 6793.42 * MOLE_MM, p.gap = 0.160552 * MOLE_MM;
    p.mu = p.mu_s = 0.00325467, p.N = 0.316427, p.g = 0.0205172, p.e = 0.19544;
    p.t_max = 0.52504;
    MoleStroke a, r;
    MoleError err;
    CHECK(mole_analytic_run(&p, NULL, &a, &err) == MOLE_OK);
    CHECK(mole_rk45_run(&p, NULL, &r, &err) == MOLE_OK);
    CHECK(a.end == MOLE_END_STOPPED && a.impacts == 1);
    CHECK(r.end == MOLE_END_STOPPED && r.impacts == 1);
    CHECK_NEAR(a.displacement, r.displacement, 1e-9);
    CHECK_NEAR(a.first_impact, r.first_impact, 1e-9);
    CHECK(a.displacement > 1e-3); /* 1.238 mm, not the slip's S ~ 0 */
}

/* issue 13 item 1: M0 = 1e-300 kg overflowed the closed form (a mode of 1e152 rad/s) and
 * printed an impact at t = 0 with S = 0 and exit 0; the engine must refuse with a reason */
static void unresolvable_mode_is_refused(void)
{
    MoleParams p = mole_params_paper();
    p.M0 = 1e-300;
    MoleStroke a;
    MoleError err = {0};
    CHECK(mole_analytic_run(&p, NULL, &a, &err) == MOLE_ERR_DIVERGED);
    CHECK_CONTAINS(err.msg, "cannot be resolved");
}

/* every segment test on one solver, to its tolerance (exact 1e-9 relative, rk45 1e-7) */
static void segments(Solver s, double rel)
{
    spring_period(s, rel);
    dip_and_near_miss(s);
    slide_and_stop(s, rel);
    two_mass_release(s);
    stick_and_slip(s);
}

static void exact_segments(void)
{
    segments(mole_exact_segment, 1e-9);
}

static void rk45_segments(void)
{
    segments(mole_rk45_segment, 1e-7);
}

int main(int argc, char** argv)
{
    MOLE_RUN(exact_segments);
    MOLE_RUN(rk45_segments);
    MOLE_RUN(impact);
    MOLE_RUN(slip_start_is_not_a_stop);
    MOLE_RUN(unresolvable_mode_is_refused);
    return mole_test_exit();
}

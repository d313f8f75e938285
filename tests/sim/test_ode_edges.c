/* regression: the ODE engine on the edges of the sanity ranges (issue 13 items 2, 3, 9 and the
 * classes the random-groups check found). Each group either agrees with the exact engine
 * within the design's tolerance, 1% |S| + 0.01 mm with the same end (design.md 5), or is
 * refused with exit 1 (MOLE_ERR_LIMIT) and a reason. Every group here gave a wrong answer with
 * exit 0, an abort or an hour-long run before. */
#include "analytic/analytic.h"
#include "harness.h"
#include "sim/sim.h"

/* a group as `--set` values in the edge units (the reproducers are written that way) */
typedef struct Set {
    const char* key;
    const char* value;
} Set;

static MoleParams group(const Set* set, int n)
{
    MoleParams p = mole_params_paper();
    MoleError err = {{0}};
    for (int i = 0; i < n; i++)
        CHECK(mole_params_set(&p, set[i].key, set[i].value, &err) == MOLE_OK);
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    return p;
}

/* ode at its default step agrees with analytic: same end, |dS| <= 1% |S| + 0.01 mm */
static void check_agrees(const char* name, MoleParams params)
{
    const MoleParams* p = &params;
    MoleStroke a, o;
    MoleError ea = {{0}}, eo = {{0}};
    CHECK(mole_analytic_run(p, NULL, &a, &ea) == MOLE_OK);
    MoleStatus st = mole_ode_run(p, NULL, &o, &eo);
    printf("%s: analytic %s S %.6g mm, ode %s S %.6g mm (%ld steps) %s\n", name,
           mole_end_name(a.end), a.displacement / MOLE_MM, mole_end_name(o.end),
           o.displacement / MOLE_MM, o.steps, eo.msg);
    CHECK(st == MOLE_OK);
    CHECK(o.end == a.end);
    CHECK_NEAR(o.displacement, a.displacement, 0.01 * fabs(a.displacement) + 0.01 * MOLE_MM);
}

/* issue 13 item 2: stiff and light (w dt at its 0.062 bound, the impact after 3 us): the
 * housing's creep in the contacts' compliance (1e-10 m) read as a slip and its reversal as
 * the stop, S = 0 stopped_before_impact; analytic, rk45 and ode at dt 1e-9 give 71.18 mm */
static void test_stiff_light(void)
{
    static const Set set[] = {
        {"M0", "0.0229655"}, {"M1", "0.0151439"}, {"M2", "0.016836"},   {"k0", "233.596"},
        {"k1", "20052.0"},   {"preload", "1103.1"}, {"gap", "7.53079"},  {"mu", "0.995907"},
        {"mu_s", "0.995907"}, {"N", "1252480.0"},  {"g", "31.6842"},    {"e", "0.478033"},
        {"t_max", "0.0177686"},
    };
    check_agrees("stiff, light (issue 13 item 2)", group(set, 13));
}

/* found by the random groups: a heavy suppressor (978 kg) on a 6.8 kg housing creeps forward
 * in the first steps while the push is backward; that creep was taken for a forward slip and
 * the real backward slip for its stop (S 0 against 7.01 mm) */
static void test_creep_against_push(void)
{
    static const Set set[] = {
        {"M0", "978.254"},   {"M1", "16.563"},     {"M2", "6.76159"},    {"k0", "57294"},
        {"k1", "20603.6"},   {"preload", "36.9579"}, {"gap", "6.47158"},  {"mu", "1.3561e-05"},
        {"mu_s", "1.3561e-05"}, {"N", "18.1751"},   {"g", "409.601"},    {"e", "0.269342"},
        {"t_max", "1133.31"},
    };
    check_agrees("creep against the push", group(set, 13));
}

/* found by the random groups: a hammer of 3.8 kg closing at 0.3 mm/s on a housing held by
 * 2e5 N of regolith. The landing overlap (0.2 um) took it 0.7 ms, longer than the step, and
 * the time-of-impact correction carried friction over that time: energy grew by 542 J over
 * 8e-7 J (exit 1 for a stroke analytic ends 0.2 us after the impact, S 3e-11 mm) */
static void test_slow_impact_held_housing(void)
{
    static const Set set[] = {
        {"M0", "0.0093847"}, {"M1", "3.78817"},     {"M2", "0.150953"},   {"k0", "1.80549"},
        {"k1", "0.171831"},  {"preload", "0.0966775"}, {"gap", "0.0107086"}, {"mu", "0.129507"},
        {"mu_s", "0.129507"}, {"N", "1.56947e+06"},  {"g", "0.0107137"},   {"e", "0.0313252"},
        {"t_max", "21.8024"},
    };
    check_agrees("slow impact, held housing", group(set, 13));
}

/* found by the random groups: a 94 kg suppressor on a 13 g housing that slides 1.2 m. The
 * suppressor's weight hung on its endless slider far behind the tube and levered the housing:
 * S 1237.1 mm against 1172.5 mm (+5.5%, converged in dt, so not the step) */
static void test_heavy_suppressor_far_travel(void)
{
    static const Set set[] = {
        {"M0", "94.1283"},   {"M1", "0.0370879"},  {"M2", "0.0134175"},  {"k0", "1.25621"},
        {"k1", "70606.4"},   {"preload", "11.7582"}, {"gap", "5.78449"},  {"mu", "0.43998"},
        {"mu_s", "0.43998"}, {"N", "123.321"},     {"g", "2.64228"},     {"e", "0.222657"},
        {"t_max", "74.834"},
    };
    check_agrees("heavy suppressor, far travel", group(set, 13));
}

/* found by the random groups: a 950 kg suppressor at g = 338 m/s^2 puts 3.2e5 N on the bar;
 * with the bar's CFM of a 20 N mole the housing sank 0.3 mm in the first step and its
 * vertical jiggle tripped the energy guard (exit 1 at t = 0, "energy grew") */
static void test_heavy_on_bar(void)
{
    static const Set set[] = {
        {"M0", "949.94"},   {"M1", "0.243903"},    {"M2", "0.00688625"}, {"k0", "0.170594"},
        {"k1", "7.10595"},  {"preload", "0.217142"}, {"gap", "1.74274"},  {"mu", "6.32836"},
        {"mu_s", "6.32836"}, {"N", "2.80906e+06"},  {"g", "338.022"},    {"e", "0.016766"},
        {"t_max", "636.935"},
    };
    check_agrees("heavy mole on the bar", group(set, 13));
}

/* found by the random groups: a housing launched by the impact against a friction that stops
 * it within one step (here 1.3 us at dt 7e-6 s: 3e6 N of regolith on 41 g; and 34 us at dt
 * 4.7e-5 s: a 6 g housing under a 650 kg suppressor's weight). The stop fell inside the step:
 * S 1.2e-5 mm against 0.0637 mm, and 0.211 against 0.250 mm */
static void test_stop_within_a_step(void)
{
    static const Set regolith[] = {
        {"M0", "0.0103542"}, {"M1", "0.00184908"}, {"M2", "0.0410555"}, {"k0", "6.54399"},
        {"k1", "70.5967"},   {"preload", "290.513"}, {"gap", "891.901"},  {"mu", "0.534306"},
        {"mu_s", "0.534306"}, {"N", "5.79153e+06"},  {"g", "3.52288"},    {"e", "0.374858"},
        {"t_max", "4.74726"},
    };
    check_agrees("stop within a step: regolith", group(regolith, 13));
    static const Set weight[] = {
        {"M0", "649.148"},   {"M1", "1.47237"},    {"M2", "0.00630512"}, {"k0", "5.43051"},
        {"k1", "4.75684"},   {"preload", "137.691"}, {"gap", "6653.06"},  {"mu", "0.0050001"},
        {"mu_s", "0.0050001"}, {"N", "8170.62"},    {"g", "838.336"},     {"e", "0.911877"},
        {"t_max", "8376.06"},
    };
    check_agrees("stop within a step: weight", group(weight, 13));
}

/* issue 13 item 9: gaps beyond the 160 mm the 400 mm tube holds were refused as "the layout
 * does not fit" (exit 2) although the sanity range allows 10 m; the tube now fits the gap.
 * Soft springs so the stroke is long (S 3.94 m: the bar follows the housing too). */
static void test_long_gap(void)
{
    static const Set set[] = {
        {"gap", "380"}, {"preload", "380"}, {"k0", "0.1"}, {"k1", "0.2"},
    };
    check_agrees("gap 380 mm", group(set, 4));
    static const Set longest[] = {
        {"gap", "10000"}, {"preload", "20"}, {"t_max", "0.2"},
    };
    MoleParams p = group(longest, 3);
    MoleStroke a, o;
    MoleError err = {{0}};
    CHECK(mole_analytic_run(&p, NULL, &a, &err) == MOLE_OK);
    CHECK(mole_ode_run(&p, NULL, &o, &err) == MOLE_OK); /* slides back and stops: no impact */
    CHECK(o.end == a.end && a.end == MOLE_END_STOPPED_EARLY);
    CHECK_NEAR(o.displacement, a.displacement, 0.01 * fabs(a.displacement) + 0.01 * MOLE_MM);
}

/* issue 13 item 3: M2 = 1e-300 aborted in ODE's quaternion normalisation (exit 134), M0 =
 * 1e-300 ran for more than 20 s printing "LCP internal error". Masses ODE cannot carry are
 * refused up front with the reason; the limits themselves still give the right answer. */
static void test_tiny_masses(void)
{
    /* these groups are outside the sanity range now (masses below 1e-11 kg, a ratio beyond
     * 1e10, a friction below 1e-9 of k1 c: src/model/params.c); the engine's own refusal
     * still holds for a caller who skips mole_params_validate, so they are set directly */
    for (int i = 0; i < 3; i++) {
        MoleParams p = mole_params_paper();
        double* mass[] = {&p.M0, &p.M1, &p.M2};
        *mass[i] = 1e-300;
        MoleStroke o;
        MoleError err = {{0}};
        CHECK(mole_ode_run(&p, NULL, &o, &err) == MOLE_ERR_LIMIT);
        CHECK_CONTAINS(err.msg, "cannot resolve");
        CHECK(o.steps == 0);
    }
    MoleParams p = mole_params_paper();
    p.M2 = 1e-10; /* ratio 1.1e10: ended before the impact, S 0.01 mm */
    MoleStroke o;
    MoleError err = {{0}};
    CHECK(mole_ode_run(&p, NULL, &o, &err) == MOLE_ERR_LIMIT);
    CHECK_CONTAINS(err.msg, "mass ratio");
    static const Set ratio9[] = {{"M2", "1e-9"}}; /* ratio 1.1e9: still within tolerance */
    check_agrees("mass ratio 1.1e9", group(ratio9, 1));
    /* a hammer travel below the contacts' surface layer (1e-6 m) is refused; at the layer
     * itself the stroke agrees (S 0.0446 against 0.0448 mm) */
    p = mole_params_paper();
    p.gap = 0.999e-6;
    CHECK(mole_ode_run(&p, NULL, &o, &err) == MOLE_ERR_LIMIT);
    CHECK_CONTAINS(err.msg, "surface layer");
    static const Set gap_floor[] = {{"gap", "0.001"}};
    check_agrees("gap 0.001 mm", group(gap_floor, 1));
    /* all three masses at the floor, 1e-11 kg: friction (mu g M) shrinks with the masses
     * while the springs' accelerations grow, so below 1e-6 kg S tends to its frictionless
     * limit (friction's share is 1e-5 at 1e-6 kg): the reference is analytic at 1e-6 kg
     * (analytic is not used at 1e-11 kg: it ends that group before the impact, S 0, issue 13
     * item 1) */
    static const Set ref[] = {{"M0", "1e-6"}, {"M1", "1e-6"}, {"M2", "1e-6"}};
    MoleParams pu = group(ref, 3), pf = mole_params_paper();
    pf.M0 = pf.M1 = pf.M2 = 1e-11;
    MoleStroke a;
    CHECK(mole_analytic_run(&pu, NULL, &a, &err) == MOLE_OK);
    CHECK(mole_ode_run(&pf, NULL, &o, &err) == MOLE_OK);
    printf("masses 1e-11 kg: ode S %.6g mm, analytic at 1e-6 kg %.6g mm\n", o.displacement / MOLE_MM,
           a.displacement / MOLE_MM);
    CHECK(o.end == a.end);
    CHECK_NEAR(o.displacement, a.displacement, 0.01 * fabs(a.displacement) + 0.01 * MOLE_MM);
    MoleParams pb = mole_params_paper();
    pb.M0 = pb.M1 = pb.M2 = 1e-12;
    CHECK(mole_ode_run(&pb, NULL, &o, &err) == MOLE_ERR_LIMIT);
    CHECK_CONTAINS(err.msg, "lightest mass");
}

/* issue 13 item 2, second half: a full stroke (--stop rest) ignored t_max in its events (a
 * stop at 2444 s for t_max 0.036 s: a housing slowing through the stuck threshold at nearly
 * constant speed had its stop extrapolated from that tiny deceleration). Its events now stay
 * within the stroke: point A with mu 0.1 and e 0.8 put its last stop 37 us after the rest,
 * and a t_max before the rest bounds every event */
static void test_rest_events_within_stroke(void)
{
    static const Set set[] = {
        {"M0", "0.801"}, {"M1", "0.355"}, {"M2", "0.846"}, {"k0", "4.9"}, {"k1", "1.0"},
        {"preload", "14"}, {"gap", "14"}, {"mu", "0.1"}, {"e", "0.8"}, {"stop", "rest"},
        {"t_max", "5"},
    };
    const double t_max[2] = {5.0, 0.3};
    for (int k = 0; k < 2; k++) {
        MoleParams p = group(set, 11);
        p.t_max = t_max[k];
        MoleStroke o;
        MoleError err = {{0}};
        MoleStatus st = mole_ode_run(&p, NULL, &o, &err);
        CHECK(st == (k == 0 ? MOLE_OK : MOLE_ERR_LIMIT));
        CHECK(o.end == (k == 0 ? MOLE_END_REST : MOLE_END_TMAX));
        CHECK(o.t_end <= p.t_max);
        double last = 0;
        for (int i = 0; i < o.event_count; i++)
            last = fmax(last, o.events[i].t);
        printf("rest run, t_max %g s: end %s at %.9g s, last event %.9g s\n", p.t_max,
               mole_end_name(o.end), o.t_end, last);
        CHECK(last <= o.t_end);
    }
}

/* a stroke longer than the step budget exits 1 naming it (found by the random groups: a
 * hammer crawling 65 mm at 0.7 mm/s at dt 7.7e-6 s needs 1.2e7 steps, ran for minutes) */
static void test_step_budget(void)
{
    MoleParams p = mole_params_paper();
    MoleOdeConfig cfg = {.max_steps = 100};
    MoleStroke o;
    MoleError err = {{0}};
    CHECK(mole_ode_run_config(&p, NULL, &cfg, &o, NULL, &err) == MOLE_ERR_LIMIT);
    CHECK_CONTAINS(err.msg, "step budget of 100 steps");
    CHECK(o.steps == 100);
}

int main(int argc, char** argv)
{
    MOLE_RUN(test_stiff_light);
    MOLE_RUN(test_creep_against_push);
    MOLE_RUN(test_slow_impact_held_housing);
    MOLE_RUN(test_heavy_suppressor_far_travel);
    MOLE_RUN(test_heavy_on_bar);
    MOLE_RUN(test_stop_within_a_step);
    MOLE_RUN(test_long_gap);
    MOLE_RUN(test_tiny_masses);
    MOLE_RUN(test_rest_events_within_stroke);
    MOLE_RUN(test_step_budget);
    return mole_test_exit();
}

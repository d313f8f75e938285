/* physics: the corners of every sanity range (molesim/params.h) and of the rules
 * mole_params_validate adds (mass ratio, friction against k1 c). At each corner, the other
 * keys at the paper preset, the exact engine and rk45 must agree: both the same failure
 * (exit 1, e.g. t_max reached) or the same end with S within 1e-6 relative + 1e-6 mm (rk45 at
 * its default tolerance is within 1.2e-8 relative at these corners; the wrong answers these
 * bounds keep out were 0.1% to 100% off). Just beyond a corner the value is refused with its
 * key named. */
#include <float.h>
#include <stdio.h>
#include <string.h>

#include "analytic/analytic.h"
#include "analytic/analytic_internal.h"
#include "harness.h"

typedef struct Corner {
    const char* key;
    double lo, hi;
    bool open;
} Corner;

#define CORNER(field, unit, si, lo, hi, open, column, doc) {#field, lo, hi, open},
static const Corner CORNERS[] = {MOLE_PARAM_FIELDS(CORNER)};
#undef CORNER

static MoleStatus set_value(MoleParams* p, const char* key, double v, MoleError* err)
{
    char text[64];
    snprintf(text, sizeof text, "%.17g", v);
    return mole_params_set(p, key, text, err);
}

/* the exact engine and rk45 on p agree; prints both when not */
static bool engines_agree(const MoleParams* p, const char* what)
{
    MoleStroke a, r;
    MoleError ea = {{0}}, er = {{0}};
    MoleStatus sa = mole_analytic_run(p, NULL, &a, &ea);
    MoleStatus sr = mole_rk45_run(p, NULL, &r, &er);
    bool ok = sa == sr;
    if (ok && sa == MOLE_OK)
        ok = a.end == r.end &&
             fabs(a.displacement - r.displacement) <= 1e-6 * fabs(r.displacement) + 1e-9;
    if (!ok)
        fprintf(stderr, "%s: analytic %s S %.12g mm (%s), rk45 %s S %.12g mm (%s)\n", what,
                mole_status_name(sa), a.displacement / MOLE_MM, ea.msg, mole_status_name(sr),
                r.displacement / MOLE_MM, er.msg);
    return ok;
}

static void range_corners(void)
{
    int ran = 0, refused = 0;
    for (size_t i = 0; i < sizeof CORNERS / sizeof CORNERS[0]; i++) {
        const Corner* c = &CORNERS[i];
        /* an open lower bound (0 excluded) is approached by 1e-300 */
        double lo = c->open ? 1e-300 : c->lo;
        for (int side = 0; side < 2; side++) {
            double v = side ? c->hi : lo;
            MoleParams p = mole_params_paper();
            MoleError err = {{0}};
            char what[96];
            snprintf(what, sizeof what, "%s = %g", c->key, v);
            CHECK(set_value(&p, c->key, v, &err) == MOLE_OK);
            if (mole_params_validate(&p, &err) != MOLE_OK) {
                /* a corner a cross-key rule refuses (mu_s below mu, a mass ratio, a friction
                 * against k1 c): refused with its reason on one line, never run */
                CHECK(err.msg[0] && !strchr(err.msg, '\n'));
                refused++;
                continue;
            }
            CHECK(engines_agree(&p, what));
            ran++;
        }
        /* just beyond: refused, naming the key */
        MoleParams p = mole_params_paper();
        MoleError err = {{0}};
        double below = c->open ? 0.0 : c->lo > 0 ? c->lo * (1 - 1e-9) : -DBL_TRUE_MIN;
        CHECK(set_value(&p, c->key, below, &err) == MOLE_ERR_INVALID);
        CHECK_CONTAINS(err.msg, c->key);
        CHECK(set_value(&p, c->key, c->hi * (1 + 1e-9), &err) == MOLE_ERR_INVALID);
        CHECK_CONTAINS(err.msg, c->key);
    }
    printf("  %d corners run on both engines, %d refused by a cross-key rule\n", ran, refused);
    CHECK(ran >= 20);
}

/* the masses' and springs' bounds say why */
static void mass_floor_says_why(void)
{
    MoleParams p = mole_params_paper();
    MoleError err = {{0}};
    CHECK(set_value(&p, "M2", 9.99e-12, &err) == MOLE_ERR_INVALID);
    CHECK_CONTAINS(err.msg, "M2 must be at least 1e-11");
    CHECK_CONTAINS(err.msg, "beyond what the engines resolve");
    CHECK(set_value(&p, "k0", 9.99e-7, &err) == MOLE_ERR_INVALID);
    CHECK_CONTAINS(err.msg, "beyond what the exact engine resolves");
}

static void mass_ratio_corner(void)
{
    /* every mass at the floor: a valid group, the stroke of 1e-11 kg bodies */
    MoleParams p = mole_params_paper();
    MoleError err = {{0}};
    p.M0 = p.M1 = p.M2 = 1e-11;
    p.g = 0, p.N = 3; /* a friction the springs do not dwarf */
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    CHECK(engines_agree(&p, "every mass 1e-11 kg"));
    /* the housing 1e10 lighter than the hammer: at the bound, run; beyond it, refused */
    p = mole_params_paper();
    p.M2 = p.M1 / 1e10;
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    CHECK(engines_agree(&p, "M1 / M2 = 1e10"));
    p.M2 = p.M1 / 1.001e10;
    CHECK(mole_params_validate(&p, &err) == MOLE_ERR_INVALID);
    CHECK_CONTAINS(err.msg, "M1 (1.1 kg) is 1e+10 times M2");
}

static void friction_corner(void)
{
    /* k1 c = 170 N, friction mu (M0 + M1 + M2) g = 14.7 mu N */
    MoleParams p = mole_params_paper();
    MoleError err = {{0}};
    const double drive = p.k1 * p.preload, weight = 9.8 * 1.5;
    p.mu = p.mu_s = 1.001e-9 * drive / weight;
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    CHECK(engines_agree(&p, "friction 1.001e-9 k1 c"));
    p.mu = p.mu_s = 0.999e-9 * drive / weight;
    CHECK(mole_params_validate(&p, &err) == MOLE_ERR_INVALID);
    CHECK_CONTAINS(err.msg, "the housing's static friction at release");
    /* the band the rule keeps out: the exact engine took the slip's start for the stop
     * there (exit 0, S = 0); rk45 runs to t_max */
    p.mu = p.mu_s = 5e-12;
    CHECK(mole_params_validate(&p, &err) == MOLE_ERR_INVALID);
    /* no friction at all is a valid, resolvable system */
    p.mu = p.mu_s = 0;
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    CHECK(engines_agree(&p, "mu = 0"));
}

/* strokes of nanometres inside the ranges (ode_groups' full draw, seed 2026, groups 47, 131,
 * 159): with an atol of 1e-12 m, m/s the housing's speed after its slip began (1e-12 m/s)
 * lay below the tolerance and rk45 stopped the stroke at the slip's start (exit 0, "stopped
 * before the impact"); the default atol is now capped at 1e-9 min(c, G) and rk45 agrees with
 * the exact engine: an impact and a stop at S = 6.85e-12 m, t_max twice */
static void micro_strokes(void)
{
    static const char* const groups[][13] = {
        {"M0=4.17047", "M1=1.11893e-05", "M2=6.8536e-09", "k0=4.64406", "k1=0.000487362",
         "preload=9.25227e-05", "gap=1.27095e-06", "mu=2.27299e-10", "mu_s=2.27299e-10",
         "N=1.08477e-05", "g=1.09508e-06", "e=0.76976", "t_max=0.0134717"},
        {"M0=272.226", "M1=4.26559e-06", "M2=6.53361e-06", "k0=4.23263", "k1=0.00161359",
         "preload=3.62044e-07", "gap=0.0489851", "mu=2.60388e-10", "mu_s=2.60388e-10",
         "N=0.00366969", "g=0.00774705", "e=0.911302", "t_max=7.71324"},
        {"M0=289.992", "M1=49.2047", "M2=1.82924e-06", "k0=6.35066e-05", "k1=0.0419858",
         "preload=1.32521e-05", "gap=0.688364", "mu=3.4194e-09", "mu_s=3.4194e-09",
         "N=0.00015495", "g=9.6137e-05", "e=0.428611", "t_max=15.0613"},
    };
    for (size_t i = 0; i < sizeof groups / sizeof groups[0]; i++) {
        MoleParams p = mole_params_paper();
        MoleError err = {{0}};
        for (int k = 0; k < 13; k++) {
            char key[16];
            const char* eq = strchr(groups[i][k], '=');
            snprintf(key, sizeof key, "%.*s", (int)(eq - groups[i][k]), groups[i][k]);
            CHECK(mole_params_set(&p, key, eq + 1, &err) == MOLE_OK);
        }
        CHECK(mole_params_validate(&p, &err) == MOLE_OK);
        char what[32];
        snprintf(what, sizeof what, "micro stroke %zu", i);
        CHECK(engines_agree(&p, what));
    }
}

/* rk45's step budget is the stroke's, not each regime's: ode_groups' full draw, seed 2026,
 * group 359 (a 1.4 ug suppressor on a 6.3 N/mm brake spring, 5 s) changes regime thousands of
 * times and ran 300 s of CPU without an end when every segment had 1e7 steps of its own */
static void rk45_budget_per_stroke(void)
{
    MoleParams p = mole_params_paper();
    p.M0 = 1.38233e-09, p.M1 = 0.00818529, p.M2 = 6.72425;
    p.k0 = 6334.4 * MOLE_N_PER_MM, p.k1 = 8.86598e-05 * MOLE_N_PER_MM;
    p.preload = 0.121587 * MOLE_MM, p.gap = 5.30349e-06 * MOLE_MM;
    p.mu = p.mu_s = 3.62333e-11, p.N = 169.359, p.g = 1.26194e-06, p.e = 0.639945;
    p.t_max = 4.92927;
    MoleError err = {{0}};
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    MoleRunOptions used = mole_engine_options(MOLE_ENGINE_RK45, &p, NULL);
    Rk45Options o = {.rtol = used.rtol, .atol = used.atol, .max_steps = 100000};
    MoleStroke s;
    mole_stroke_init(&s, MOLE_ENGINE_RK45);
    CHECK(mole_hybrid_run(&p, mole_rk45_segment, &o, NULL, &s, &err) == MOLE_ERR_LIMIT);
    CHECK_CONTAINS(err.msg, "more than 100000 steps");
    CHECK(o.spent <= o.max_steps + 1);
}

int main(int argc, char** argv)
{
    MOLE_RUN(range_corners);
    MOLE_RUN(mass_floor_says_why);
    MOLE_RUN(mass_ratio_corner);
    MOLE_RUN(friction_corner);
    MOLE_RUN(micro_strokes);
    MOLE_RUN(rk45_budget_per_stroke);
    return mole_test_exit();
}

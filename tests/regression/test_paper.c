/* regression: the named scenes against the paper's published numbers, and the RK45 engine
 * against the exact one on random groups from Table 2's ranges and on the grazing groups of
 * the paper grid.
 *
 * Paper tolerance: 2% (the paper prints 3-4 digits and ran ode45 at rtol 1e-3, which moves
 * S by up to ~1% on these scenes). The one published number we do not reproduce (Table 3
 * min, -5.3 mm against our -5.50 mm) is pinned to our exact value instead, so a change of
 * either shows here; README "Reproduction" explains the miss. */
#include <stdlib.h>

#include "analytic/analytic.h"
#include "harness.h"
#include "io/io.h"

static MoleStroke run_scene(const char* name, MoleEngineFn fn)
{
    char path[1024];
    const char* dir = getenv("MOLE_SCENES_DIR");
    snprintf(path, sizeof path, "%s/%s.yaml", dir ? dir : "scenes", name);
    MoleParams p = mole_params_paper();
    MoleError err = {{0}};
    MoleStroke s;
    mole_stroke_init(&s, MOLE_ENGINE_ANALYTIC);
    if (mole_scene_load(path, &p, &err) != MOLE_OK || mole_params_validate(&p, &err) != MOLE_OK ||
        fn(&p, NULL, &s, &err) != MOLE_OK)
        fprintf(stderr, "%s: %s\n", path, err.msg);
    return s;
}

typedef struct Published {
    const char* scene;
    double S_mm, impact_s, vmax_m_s; /* NAN where the paper gives none */
} Published;

static void paper_tables(void)
{
    /* seed Tables 3, 4 and 5 */
    const Published pub[] = {
        {"table3-max", 124.2, NAN, NAN},
        {"point-a", 1.09, 0.0293, 0.3151},
        {"point-b", 8.156, 0.01, 1.106},
        {"point-c", 37.76, 0.01, 1.141},
    };
    for (size_t i = 0; i < sizeof pub / sizeof pub[0]; i++) {
        MoleStroke s = run_scene(pub[i].scene, mole_analytic_run);
        CHECK(s.finished);
        CHECK_NEAR(s.displacement / MOLE_MM, pub[i].S_mm, 0.02 * fabs(pub[i].S_mm));
        if (isfinite(pub[i].impact_s))
            CHECK_NEAR(s.first_impact, pub[i].impact_s, 0.02 * pub[i].impact_s);
        if (isfinite(pub[i].vmax_m_s))
            CHECK_NEAR(s.housing_vmax, pub[i].vmax_m_s, 0.02 * pub[i].vmax_m_s);
    }
    /* the known miss, pinned to the exact answer (paper: -5.3 mm) */
    MoleStroke s = run_scene("table3-min", mole_analytic_run);
    CHECK(s.finished);
    CHECK_NEAR(s.displacement / MOLE_MM, -5.49852, 1e-5);
    /* the paper preset is the Table 3 maximum */
    MoleStroke a = run_scene("paper", mole_analytic_run);
    MoleStroke b = run_scene("table3-max", mole_analytic_run);
    CHECK_NEAR(a.displacement, b.displacement, 0);
}

/* the same outcome and |dS| < 1e-6 mm at rtol 1e-10 (design.md 5) */
static void agree(const MoleParams* p)
{
    MoleStroke e, r;
    MoleError err;
    MoleStatus se = mole_analytic_run(p, NULL, &e, &err);
    MoleStatus sr = mole_rk45_run(p, NULL, &r, &err);
    CHECK(se == sr);
    CHECK(e.end == r.end);
    if (e.end != r.end)
        fprintf(stderr, "  outcome differs: M0 %g M1 %g M2 %g k0 %g k1 %g: %s / %s\n", p->M0,
                p->M1, p->M2, p->k0, p->k1, mole_end_name(e.end), mole_end_name(r.end));
    CHECK_NEAR(r.displacement / MOLE_MM, e.displacement / MOLE_MM, 1e-6);
    if (e.impacts > 0) {
        CHECK_NEAR(r.first_impact, e.first_impact, 1e-10);
        CHECK_NEAR(r.housing_vmax, e.housing_vmax, 1e-8);
    }
}

static void rk45_against_exact(void)
{
    /* deterministic random groups over Table 2's ranges */
    unsigned long long state = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < 300; i++) {
        double u[5];
        for (int j = 0; j < 5; j++) {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            u[j] = (double)(state >> 11) / 9007199254740992.0;
        }
        MoleParams p = mole_params_paper();
        p.M0 = 0.1 + u[0], p.M1 = 0.1 + u[1], p.M2 = 0.1 + u[2];
        p.k0 = (0.5 + 9 * u[3]) * MOLE_N_PER_MM, p.k1 = (0.5 + 9 * u[4]) * MOLE_N_PER_MM;
        agree(&p);
    }
    /* grazing groups of the paper grid: the housing's velocity after the impact comes close
     * to zero, so the paper's end rule is fragile there: rk45 at ode45's default tolerances
     * gets S wrong by 2.5-21 mm in the last five, and at rtol 1e-5 by 7.7 mm in the first */
    const double graze[][5] = {
        {0.1, 0.5, 0.5, 8.5, 9.5}, {0.1, 0.5, 0.5, 3.5, 9.5}, {0.1, 0.5, 0.5, 4.5, 0.5},
        {0.1, 0.5, 0.5, 2.5, 1.5}, {0.1, 0.5, 0.3, 8.5, 7.5}, {0.1, 0.5, 0.5, 7.5, 2.5},
    };
    for (size_t i = 0; i < sizeof graze / sizeof graze[0]; i++) {
        MoleParams p = mole_params_paper();
        p.M0 = graze[i][0], p.M1 = graze[i][1], p.M2 = graze[i][2];
        p.k0 = graze[i][3] * MOLE_N_PER_MM, p.k1 = graze[i][4] * MOLE_N_PER_MM;
        agree(&p);
    }
}

int main(void)
{
    paper_tables();
    rk45_against_exact();
    return mole_test_exit();
}

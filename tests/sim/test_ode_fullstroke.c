/* the ODE engine's full stroke (--stop rest) against the exact engine (issue 9).
 *
 * cross_check: groups drawn from Table 2's ranges as tests/physics/test_fullstroke.c draws
 * them (M 0.1-1.1 kg, k 0.5-9.5 N/mm, c = G = 20 mm, mu 0.15, one simulated second) at
 * e = 1, 0.8, 0.6. A group the exact engine's sensitivity calls chaotic (S spread over G +-2 nm
 * beyond 1e-3 mm) is skipped: no engine can agree there. On the others ode at its default step
 * must give S within 1% of |S| + 0.01 mm (design.md 5) and the same impacts faster than
 * 1 cm/s (count and bodies, in order) on at least 95% of them (issue 9). Measured on all 300:
 * 243 and 236 of 245 (242 and 236 before the inner contacts' rest fixes; before this work, on
 * the first 20 draws: 5 and 0 of 49). ctest runs
 * the first 20 draws (60 strokes, 49 compared: 49 and 47); MOLE_FULL=1 runs all 100 draws
 * (300 strokes, about 2.5 min on the loaded machine: the full stroke refines its step).
 *
 * point_b: issue 9's named check, point B with c = G = 14 mm, --stop rest (exact 35.8216 mm,
 * 75 impacts, 66 faster than 1 cm/s) at the default step: S within 1% |S| + 0.01 mm and the
 * same fast impacts (measured 35.8215 mm, 66). Before this work: 37.298 mm at dt 1e-4,
 * 36.503, 36.200, 36.019 at its halvings (first order), no fast impact counted.
 * The ladder: point B for its first second (t_max 1 s, 51 impacts; exact S 22.7911 mm) at
 * dt 1e-4, 5e-5, 2.5e-5 s: |dS| 1.09e-3, 2.72e-4, 5.85e-5 mm, each halving at least threefold
 * (second order). Below that the error is at the 1e-4 mm level of the engine's thresholds
 * (2.9e-6 mm at 1.25e-5, 1.0e-4 at 6.25e-6) and no longer falls regularly. */
#include "analytic/analytic.h"
#include "harness.h"
#include "stroke_draws.h"
#include "molesim/ode.h"


static MoleStroke sa, so; /* large: static */

/* the impacts faster than 1 cm/s, in order, as a string of contact indices */
static void fast_impacts(const MoleStroke* s, char* buf, size_t n)
{
    size_t k = 0;
    for (int i = 0; i < s->impact_records && k + 1 < n; i++)
        if (s->impact_list[i].closing > 1e-2)
            buf[k++] = (char)('0' + s->impact_list[i].contact);
    buf[k] = 0;
}

static void cross_check_groups(int groups)
{
    draw_rng = 12345; /* test_fullstroke's cross-check draws, whatever ran before */
    const double es[3] = {1.0, 0.8, 0.6};
    int total = 0, chaotic = 0, compared = 0, s_ok = 0, imp_ok = 0, ode_fail = 0, inner = 0;
    int wrong = 0; /* a disagreeing answer with exit 0 (issue 13): t_max is exit 1 */
    double worst_rel = 0;
    for (int i = 0; i < groups; i++) {
        MoleParams p = draw_table2();
        for (int k = 0; k < 3; k++) {
            p.e = es[k];
            MoleError err;
            MoleStatus st_a = mole_analytic_run(&p, NULL, &sa, &err);
            total++;
            CHECK(st_a == MOLE_OK || st_a == MOLE_ERR_LIMIT);
            if (exact_chaotic(&p, sa.displacement)) {
                chaotic++;
                continue;
            }
            compared++;
            /* the exact engine's inner contacts (none fire on these ranges, measured) */
            bool has_inner = false;
            for (int j = 0; j < sa.impact_records; j++)
                has_inner = has_inner || sa.impact_list[j].contact != MOLE_CONTACT_ANVIL;
            inner += has_inner;
            MoleStatus st_o = mole_ode_run(&p, NULL, &so, &err);
            if (st_o != MOLE_OK && st_o != MOLE_ERR_LIMIT) {
                ode_fail++;
                fprintf(stderr, "group %d e=%.1f: ode failed: %s\n", i, p.e, err.msg);
                continue;
            }
            double dS = fabs(so.displacement - sa.displacement);
            double tol = 0.01 * fabs(sa.displacement) + 0.01 * MOLE_MM;
            bool s_same = dS <= tol && so.end == sa.end;
            char fa[MOLE_IMPACTS_MAX + 1], fo[MOLE_IMPACTS_MAX + 1];
            fast_impacts(&sa, fa, sizeof fa);
            fast_impacts(&so, fo, sizeof fo);
            /* impact_list keeps the first MOLE_IMPACTS_MAX: the fast ones listed in both
             * must be the same contacts in the same order */
            size_t nf = strlen(fa) < strlen(fo) ? strlen(fa) : strlen(fo);
            bool imp_same = sa.impacts_fast == so.impacts_fast && strncmp(fa, fo, nf) == 0;
            s_ok += s_same;
            imp_ok += imp_same;
            wrong += st_o == MOLE_OK && !s_same;
            worst_rel = fmax(worst_rel, dS / tol);
            if (!s_same || !imp_same)
                fprintf(stderr,
                        "group %d e=%.1f: S %.6g / %.6g mm (ends %s / %s), fast impacts %d / %d "
                        "(%s): --set M0=%.17g --set M1=%.17g --set M2=%.17g --set k0=%.17g "
                        "--set k1=%.17g --set e=%g\n",
                        i, p.e, so.displacement / MOLE_MM, sa.displacement / MOLE_MM,
                        mole_end_name(so.end), mole_end_name(sa.end), so.impacts_fast,
                        sa.impacts_fast, imp_same ? "same" : "differ", p.M0, p.M1, p.M2,
                        p.k0 / MOLE_N_PER_MM, p.k1 / MOLE_N_PER_MM, p.e);
        }
    }
    printf("ode full stroke: %d strokes, %d chaotic, %d compared: S within 1%% + 0.01 mm in %d, "
           "same fast impacts in %d, ode failed in %d, a wrong answer with exit 0 in %d; worst "
           "|dS| / tolerance %.3g; exact strokes with a hammer-suppressor or suppressor-plug "
           "impact: %d\n",
           total, chaotic, compared, s_ok, imp_ok, ode_fail, wrong, worst_rel, inner);
    CHECK(compared > 0);
    CHECK(s_ok >= 0.95 * compared);
    CHECK(imp_ok >= 0.95 * compared);
    CHECK(wrong == 0); /* measured on all 300: the 2 misses in S reach t_max (exit 1) */
}

static void cross_check(void)
{
    cross_check_groups(getenv("MOLE_FULL") ? 100 : 20);
}


/* the inner contacts: strokes far beyond Table 2 (tests/physics/test_fullstroke.c's wide
 * ranges: masses 0.01-10 kg, k 0.1-100 N/mm, c, G and the contact travels 1-200 mm, every
 * restitution random, mu_s up to 2 mu, 0.5 s) in which the exact engine has a
 * hammer-suppressor or suppressor-plug impact faster than 1 cm/s and is not chaotic. Issue 13:
 * ode either agrees (S within 1% + 0.01 mm, the same end) or exits 1 with the reason; a wrong
 * answer with exit 0 is a failure, each one. Exit 1 is either no answer (the step does not
 * settle, impacts on two contacts within one step, a guard) or t_max reached, whose state so
 * far is written (run_at, cmd_run.c), counted apart when it disagrees. Measured: on the first
 * 15 such strokes 12 agree (11 with the same fast impacts), 2 exit 1 with no answer, 1 at t_max
 * where the exact engine rests; on 60 (MOLE_FULL=1) 38 agree (32), 20 exit 1 with no answer,
 * 2 at t_max (one where the exact engine rests, one with S 4% off); none wrong with exit 0.
 * Before this check (issue 13's work): 11 and 31 agreed, 3 and 19 did neither, of them 1 and 2
 * with exit 0 (a rest where the exact engine reaches t_max, S 5% off). The floor on agreement
 * only guards against an engine that refuses everything. */
static void inner_contacts(void)
{
    int found = 0, s_ok = 0, imp_ok = 0, refused = 0, tmax_off = 0, wrong = 0;
    draw_rng = 12345; /* the same strokes whatever ran before */
    for (int i = 0; i < 400 && found < (getenv("MOLE_FULL") ? 60 : 15); i++) {
        MoleParams p = draw_wide();
        MoleError err;
        MoleStatus st_a = mole_analytic_run(&p, NULL, &sa, &err);
        if (st_a != MOLE_OK && st_a != MOLE_ERR_LIMIT)
            continue;
        bool inner = false;
        for (int j = 0; j < sa.impact_records; j++)
            inner = inner || (sa.impact_list[j].contact != MOLE_CONTACT_ANVIL &&
                              sa.impact_list[j].closing > MOLE_FAST_IMPACT);
        MoleSensitivity sens;
        if (!inner || mole_rest_sensitivity(&p, sa.displacement, &sens, &err) != MOLE_OK ||
            sens.chaotic)
            continue;
        found++;
        MoleStatus st_o = mole_ode_run(&p, NULL, &so, &err);
        char fa[MOLE_IMPACTS_MAX + 1], fo[MOLE_IMPACTS_MAX + 1];
        fast_impacts(&sa, fa, sizeof fa);
        fast_impacts(&so, fo, sizeof fo);
        size_t nf = strlen(fa) < strlen(fo) ? strlen(fa) : strlen(fo);
        double tol = 0.01 * fabs(sa.displacement) + 0.01 * MOLE_MM;
        /* t_max reached is exit 1 with the state so far: an answer when the exact engine
         * reaches it too with the same S */
        bool at_tmax = st_o == MOLE_ERR_LIMIT && so.end == MOLE_END_TMAX;
        bool s_same = (st_o == MOLE_OK || at_tmax) && so.end == sa.end &&
                      fabs(so.displacement - sa.displacement) <= tol;
        bool imp_same = s_same && so.impacts_fast == sa.impacts_fast && strncmp(fa, fo, nf) == 0;
        bool no_answer = st_o != MOLE_OK && !at_tmax;
        s_ok += s_same;
        imp_ok += imp_same;
        refused += no_answer;
        tmax_off += at_tmax && !s_same;
        wrong += st_o == MOLE_OK && !s_same;
        if (!s_same || !imp_same)
            fprintf(stderr, "inner group %d: S %.6g / %.6g mm (%s / %s), fast %d / %d%s%s%s\n",
                    i, so.displacement / MOLE_MM, sa.displacement / MOLE_MM,
                    mole_end_name(so.end), mole_end_name(sa.end), so.impacts_fast,
                    sa.impacts_fast, st_o == MOLE_OK && !s_same ? ": WRONG WITH EXIT 0" : "",
                    no_answer ? ": " : "", no_answer ? err.msg : "");
    }
    printf("inner contacts: %d strokes with a fast hammer-suppressor or suppressor-plug impact "
           "(not chaotic): S within 1%% + 0.01 mm and the same end in %d (the same fast "
           "impacts in %d), exit 1 with no answer in %d, exit 1 at t_max disagreeing in %d, "
           "a wrong answer with exit 0 in %d\n",
           found, s_ok, imp_ok, refused, tmax_off, wrong);
    CHECK(found > 0);
    CHECK(s_ok + refused + tmax_off == found); /* nothing else */
    CHECK(wrong == 0);
    CHECK(s_ok > found / 2); /* a floor against refusing everything */
}

static MoleParams point_b_params(void)
{
    MoleParams p = mole_params_paper(); /* scenes/point-b.yaml */
    p.M0 = 0.801, p.M1 = 0.355, p.M2 = 0.846;
    p.k0 = 4.9 * MOLE_N_PER_MM, p.k1 = 9.8 * MOLE_N_PER_MM;
    p.preload = p.gap = 14 * MOLE_MM;
    p.stop = MOLE_STOP_REST;
    return p;
}

/* the ledger's bounds (molesim/stroke.h): point B with a brake dashpot (zeta0 0.05) closes to
 * 1.4e-3 at dt 1e-4, no warning; at dt 1e-3, ten times coarser and second order, it drifts to
 * 2e-2: warned, not failed (the failure bound is 5e-2) */
static void ledger_bounds(void)
{
    MoleParams p = point_b_params();
    p.zeta0 = 0.05;
    MoleError err;
    CHECK(mole_params_validate(&p, &err) == MOLE_OK);
    MoleRunOptions fine = {.dt = 1e-4}, coarse = {.dt = 1e-3};
    CHECK(mole_ode_run(&p, &fine, &so, &err) == MOLE_OK);
    CHECK(so.energy.residual < MOLE_LEDGER_WARN_REL && !so.energy.warning);
    CHECK(mole_ode_run(&p, &coarse, &so, &err) == MOLE_OK);
    CHECK(so.energy.residual > MOLE_LEDGER_WARN_REL && so.energy.residual < MOLE_LEDGER_FAIL_REL);
    CHECK(so.energy.warning);
}

static void point_b(void)
{
    MoleParams p = point_b_params();
    MoleError err;
    CHECK(mole_analytic_run(&p, NULL, &sa, &err) == MOLE_OK);
    CHECK_NEAR(sa.displacement / MOLE_MM, 35.82, 0.005); /* issue 9's exact value */
    CHECK(mole_ode_run(&p, NULL, &so, &err) == MOLE_OK);
    printf("point B --stop rest: ode S %.6f mm, %d impacts (%d > 1 cm/s); exact %.6f mm, %d "
           "(%d)\n",
           so.displacement / MOLE_MM, so.impacts, so.impacts_fast, sa.displacement / MOLE_MM,
           sa.impacts, sa.impacts_fast);
    CHECK(so.end == MOLE_END_REST);
    CHECK_NEAR(so.displacement, sa.displacement, 0.01 * fabs(sa.displacement) + 0.01 * MOLE_MM);
    CHECK(so.impacts_fast == sa.impacts_fast);
}

static void ladder(void)
{
    MoleParams p = point_b_params();
    p.t_max = 1.0;
    MoleError err;
    CHECK(mole_analytic_run(&p, NULL, &sa, &err) == MOLE_ERR_LIMIT);
    double dS[3];
    for (int i = 0; i < 3; i++) {
        MoleOdeConfig cfg = {.dt = 1e-4 / (1 << i)};
        CHECK(mole_ode_run_config(&p, NULL, &cfg, &so, NULL, &err) == MOLE_ERR_LIMIT);
        dS[i] = fabs(so.displacement - sa.displacement);
        printf("point B, first second: dt %.4g s: S %.7f mm (exact %.7f), |dS| %.3g mm\n",
               cfg.dt, so.displacement / MOLE_MM, sa.displacement / MOLE_MM, dS[i] / MOLE_MM);
        CHECK(so.end == MOLE_END_TMAX && so.impacts_fast == sa.impacts_fast);
    }
    CHECK(dS[0] <= 0.01 * fabs(sa.displacement) + 0.01 * MOLE_MM);
    CHECK(dS[1] <= dS[0] / 3 && dS[2] <= dS[1] / 3);
}

int main(int argc, char** argv)
{
    MOLE_RUN(point_b);
    MOLE_RUN(ledger_bounds);
    MOLE_RUN(ladder);
    MOLE_RUN(inner_contacts);
    MOLE_RUN(cross_check);
    return mole_test_exit();
}

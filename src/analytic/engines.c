/* analytic: the two public engines, each the hybrid driver with its segment solver */
#include "analytic_internal.h"

#include <math.h>

MoleStatus mole_analytic_run(const MoleParams* p, const MoleRunOptions* opt, MoleStroke* out,
                             MoleError* err)
{
    mole_stroke_init(out, MOLE_ENGINE_ANALYTIC);
    if (p->soil.on && p->soil.J_smith && p->soil.J_tip > 0)
        return mole_error(err, MOLE_ERR_UNSUPPORTED,
                          "soil J_form: smith (the tip's R (1 + J v)) is nonlinear: the analytic "
                          "engine has the linear form only; use --engine rk45 or ode");
    /* only the flags are cleared: the 5 KiB of damped decompositions are written before
     * they are read, and an undamped stroke (a few microseconds) never touches them */
    ExactCache cache;
    cache.next = 0;
    for (int e = 0; e < MOLE_EIGEN_CACHE; e++)
        cache.valid[e] = false;
    cache.damped.next = 0;
    for (int e = 0; e < MOLE_DAMPED_CACHE; e++)
        cache.damped.valid[e] = false;
    return mole_hybrid_run(p, mole_exact_segment, &cache, opt, out, err);
}

MoleStatus mole_rest_sensitivity(const MoleParams* p, double S, MoleSensitivity* out,
                                 MoleError* err)
{
    *out = (MoleSensitivity){.gap_step = 1e-9, .strokes = 5, .S_min = S, .S_max = S};
    static const int steps[4] = {-2, -1, 1, 2};
    for (int i = 0; i < 4; i++) {
        MoleParams q = *p;
        q.gap += steps[i] * out->gap_step;
        MoleStroke s; /* about 12 KiB */
        MoleStatus st = mole_analytic_run(&q, NULL, &s, err);
        if (st != MOLE_OK && st != MOLE_ERR_LIMIT)
            return st;
        out->S_min = fmin(out->S_min, s.displacement);
        out->S_max = fmax(out->S_max, s.displacement);
    }
    out->spread = out->S_max - out->S_min;
    out->chaotic = out->spread > MOLE_CHAOS_SPREAD;
    return MOLE_OK;
}

MoleStatus mole_rk45_run(const MoleParams* p, const MoleRunOptions* opt, MoleStroke* out,
                         MoleError* err)
{
    mole_stroke_init(out, MOLE_ENGINE_RK45);
    /* the tolerances given, or the defaults (one rule: mole_engine_options) */
    MoleRunOptions used = mole_engine_options(MOLE_ENGINE_RK45, p, opt);
    Rk45Options o = {.rtol = used.rtol, .atol = used.atol, .h = 0, .max_steps = 10000000};
    return mole_hybrid_run(p, mole_rk45_segment, &o, opt, out, err);
}

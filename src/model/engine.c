/* model: the engine table. The library user picks an engine the way the CLI does; an engine
 * this build lacks is refused, not guessed. */
#include "model.h"

#include <math.h>

MoleEngineFn mole_engine_fn(MoleEngine engine)
{
    switch (engine) {
    case MOLE_ENGINE_ANALYTIC: return mole_analytic_run;
    case MOLE_ENGINE_RK45: return mole_rk45_run;
#if MOLE_HAS_ODE
    case MOLE_ENGINE_ODE: return mole_ode_run;
#endif
    default: return NULL;
    }
}

MoleStatus mole_engine_run(MoleEngine engine, const MoleParams* p, const MoleRunOptions* opt,
                           MoleStroke* out, MoleError* err)
{
    MoleEngineFn fn = mole_engine_fn(engine);
    if (!fn) {
        mole_stroke_init(out, engine);
        return mole_error(err, MOLE_ERR_UNSUPPORTED, "engine '%s' is not built in",
                          mole_engine_name(engine));
    }
    return fn(p, opt, out, err);
}

MoleRunOptions mole_engine_options(MoleEngine engine, const MoleParams* p,
                                   const MoleRunOptions* given)
{
    MoleRunOptions o = {0};
    if (given)
        o.traj = given->traj;
    if (engine == MOLE_ENGINE_RK45) {
        o.rtol = given && given->rtol > 0 ? given->rtol : MOLE_RK45_RTOL;
        /* the default atol is absolute (m, m/s) and at most MOLE_RK45_ATOL_REL of the
         * stroke's shortest travel min(c, G), so a stroke of nanometres is resolved as one of
         * centimetres is; it binds only below c, G = 1 mm (every paper and Table 2 stroke
         * keeps 1e-12). At c = 9e-8 m, G = 1.3e-9 m with 1e-12 the housing's speed, 2.6e-12
         * m/s after its slip began, lay below the tolerance and rk45 took the slip's start for
         * its stop (ode_groups' full draw; test_corners micro_strokes). A given atol (compare's
         * ode45 row) is taken as given. */
        o.atol = given && given->atol > 0
                     ? given->atol
                     : fmin(MOLE_RK45_ATOL, MOLE_RK45_ATOL_REL * fmin(p->preload, p->gap));
    }
#if MOLE_HAS_ODE
    if (engine == MOLE_ENGINE_ODE)
        o.dt = given && given->dt > 0 ? given->dt : mole_ode_default_dt(p);
#else
    (void)p;
#endif
    return o;
}

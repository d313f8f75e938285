/* molesim/engine.h: the three ways to compute a stroke (design.md 2), one set of inputs and
 * outputs, and the engine table a library user picks them from:
 *
 *   MoleParams p = mole_params_paper();
 *   p.M1 = 0.7;                                  // kg
 *   MoleError err;
 *   MoleStroke s;
 *   if (mole_params_validate(&p, &err) != MOLE_OK ||
 *       mole_engine_run(MOLE_ENGINE_ANALYTIC, &p, NULL, &s, &err) != MOLE_OK)
 *       fprintf(stderr, "%s\n", err.msg);
 *   else
 *       printf("S = %.3f mm\n", s.displacement * 1e3);
 *
 * Engines are reentrant: strokes may run in several threads at once, each with its own
 * MoleStroke, MoleTrajectory and MoleError. */
#ifndef MOLESIM_ENGINE_H
#define MOLESIM_ENGINE_H

#include "molesim/params.h"
#include "molesim/stroke.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the rk45 engine's tolerances when none is given */
#define MOLE_RK45_RTOL 1e-10
#define MOLE_RK45_ATOL 1e-12 /* m */
/* the default atol's cap, a fraction of the stroke's shortest travel min(c, G)
 * (src/model/engine.c) */
#define MOLE_RK45_ATOL_REL 1e-9

typedef struct MoleRunOptions {
    double dt;            /* s, fixed step of the ODE engine; 0 = the engine's default */
    double rtol, atol;    /* rk45 tolerances; 0 = defaults (MOLE_RK45_RTOL, MOLE_RK45_ATOL);
                             the default atol is capped at MOLE_RK45_ATOL_REL min(c, G) */
    MoleTrajectory* traj; /* nullable recorder, not owned; receives samples of the stroke */
    /* nullable, not owned: where the stroke starts (a drive's next stroke); NULL is the paper's
     * release at rest with the soil's state {0, 0} */
    const MoleStrokeStart* start;
    /* the full stroke only: do not end at the proven rest but run on to t_max (a periodic
     * drive's stroke, cut at its period: the internal bodies may still move); the stroke then
     * ends at t_max with MOLE_ERR_LIMIT as any stroke cut there */
    bool run_to_tmax;
} MoleRunOptions;

/* every engine has this shape: runs one stroke of p (already validated) into out.
 * Returns MOLE_OK when the stroke ended by its rule (finished or not), MOLE_ERR_LIMIT when
 * t_max was reached, MOLE_ERR_DIVERGED on numerical failure, MOLE_ERR_UNSUPPORTED for a
 * stop rule the engine does not have, MOLE_ERR_INVALID for parameters the engine cannot
 * represent; err says why. out is always initialised. Nullable: opt (defaults), err. */
typedef MoleStatus (*MoleEngineFn)(const MoleParams* p, const MoleRunOptions* opt,
                                   MoleStroke* out, MoleError* err);

/* the engine table: the function of engine, or NULL when this build lacks it */
MOLE_API MoleEngineFn mole_engine_fn(MoleEngine engine);

/* the options engine uses for p: given's (nullable: all defaults) with each default filled in
 * (ode: dt = mole_ode_default_dt(p); rk45: MOLE_RK45_RTOL, MOLE_RK45_ATOL) and the options
 * the engine does not use set to 0; traj is given's. What outputs record as "what ran". */
MOLE_API MoleRunOptions mole_engine_options(MoleEngine engine, const MoleParams* p,
                                            const MoleRunOptions* given);

/* runs one stroke on engine (the MoleEngineFn contract above); an engine this build lacks is
 * MOLE_ERR_UNSUPPORTED. Nullable: opt, err. */
MOLE_API MoleStatus mole_engine_run(MoleEngine engine, const MoleParams* p,
                                    const MoleRunOptions* opt, MoleStroke* out, MoleError* err);

/* the engines themselves (also reachable through the table) */

/* exact: the seed paper's equation sets 1-5 in closed form per regime, events located by a
 * certified root finder; the oracle of the other engines. Paper rule, constant N only. */
MOLE_API MoleStatus mole_analytic_run(const MoleParams* p, const MoleRunOptions* opt,
                                      MoleStroke* out, MoleError* err);
/* the same model integrated by Dormand-Prince 5(4) with dense output and event location */
MOLE_API MoleStatus mole_rk45_run(const MoleParams* p, const MoleRunOptions* opt,
                                  MoleStroke* out, MoleError* err);
/* contact-detailed rigid bodies in ODE (README "The ODE engine"): both stop rules, a
 * resistance table; opt->dt overrides mole_ode_default_dt(p) */
MOLE_API MoleStatus mole_ode_run(const MoleParams* p, const MoleRunOptions* opt,
                                 MoleStroke* out, MoleError* err);
/* s, the ODE engine's step when none is given: 1e-4 s, shortened for systems stiffer or
 * lighter than Table 2's so that w dt stays at most 0.062 */
MOLE_API double mole_ode_default_dt(const MoleParams* p);

#ifdef __cplusplus
}
#endif

#endif

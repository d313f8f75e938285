/* sim: the stroke driver. Steps the scene, reads the paper's events off the state (with
 * sub-step interpolation for their times), applies the end rules, guards against numerical
 * failure, records the trajectory and the energy budget.
 *
 * Reading the state of a symplectic Euler step: after the step from t_n to t_n+1 the body
 * velocity u_n is the mean velocity over that step (x_n+1 = x_n + h_n u_n), so positions are
 * known at the step times and velocities at the half steps. The velocity at t_n is
 * interpolated between u_n-1 and u_n (exact for constant acceleration). */
#include "sim_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* guards */
#define GUARD_ENERGY_REL 0.02 /* the budget may exceed its start by 2% of E0 ... */
#define GUARD_ENERGY_ABS 1e-6 /* ... plus 1 uJ (a spring of 1 N/mm at 0.045 mm) */
#define GUARD_DEPTH 1e-3      /* m: a contact 1 mm deep means the solver lost it */

enum { COL_IMPULSE, COL_KINETIC, COL_SPRING, COL_FRICTION, COL_LOSS, COL_BALANCE, COL_COUNT };

/* the state at one step time: positions, velocities (interpolated), energy budget */
typedef struct Sample {
    double t;
    double y[6];
    double extra[COL_COUNT];
} Sample;

/* the driver's memory of the last steps */
typedef struct Driver {
    OdeSim* s;
    MoleStroke* out;
    MoleTrajectory* traj;
    int col[COL_COUNT];
    double e0;          /* J */
    double dissipated;  /* J, work of friction on the housing and of the dashpots, >= 0 */
    double damped;      /* J, the dashpots' part of it (issue 9) */
    double dropped;     /* J, taken out at impacts: by e < 1, and the force-spring energy the
                           paper's rule drops with the hammer */
    double impulse_acc; /* N s, anvil impulse since the last sample */
    double t_n;         /* s, time of x_n */
    double x_n[3], x_nm1[3];
    double u_nm1[3], u_nm2[3]; /* mean velocities of the last two steps */
    bool exact_n;              /* the step to t_n landed on a stop: v_n is known exactly */
    double v_n[3];             /* m/s, the velocities at t_n then */
    bool pending_stop;         /* full stroke: a stop at t_n, stick or slip decided next */
    bool hammer_on;            /* full stroke: the hammer rests on the anvil in this step */
    double h_nm1, h_nm2;
    double h;    /* s, the stroke's step (the landings shorten some) */
    int dir; /* housing: 0 stuck, +1/-1 sliding */
    bool paper;        /* p->stop is the paper's rule */
    bool free_housing; /* f = 0: nothing holds the housing before the impact */
    bool soil;         /* a soil: a stop before the impact does not end the stroke */
    bool released, post_impact, prev_contact, impulse_nm1, pending_vmax;
    double max_backward, vmax;
    double g_prev;  /* N, the slip function |k0 (x0 - x2)| - f at x_n-1 */
    double t_cross; /* s, when it last crossed zero while stuck (NAN: below) */
    Sample prev;    /* the last complete sample (state at t_n-1) */
    Sample last;    /* the newest sample (state at t_n) */
    double residual; /* J, the largest |energy balance| so far */
    /* full stroke: the first fast impact a closed contact took without its bounce (t NAN:
     * none) */
    struct {
        double t, closing; /* s; m/s, its approach or the speed its impulse gave */
        MoleContact contact;
        bool shared; /* inside another contact's impulse sub-step */
    } missed;
    MoleSettleHistory settle; /* full stroke: the housing's stops and impacts */
    MoleOdeStats stats;
} Driver;

static int sign_of(double v)
{
    return (v > 0) - (v < 0);
}

/* the energy budget at a state: kinetic, springs, dissipated by friction, balance */
static void budget(const Driver* d, const double y[6], double extra[COL_COUNT])
{
    const MoleParams* p = &d->s->p;
    double m[3] = {p->M0, p->M1, p->M2};
    double k = 0;
    for (int i = 0; i < 3; i++) {
        const dReal* v = dBodyGetLinearVel(d->s->body[i]);
        double vside = i == B_HAMMER && d->s->hammer_out ? 0.0 : v[1] * v[1] + v[2] * v[2];
        k += 0.5 * m[i] * (y[3 + i] * y[3 + i] + vside);
    }
    double u = ode_sim_spring_energy(d->s, y) + ode_sim_soil_energy(d->s, y);
    extra[COL_KINETIC] = k;
    extra[COL_SPRING] = u;
    extra[COL_FRICTION] = d->dissipated;
    extra[COL_LOSS] = d->dropped;
    extra[COL_BALANCE] = k + u + d->dissipated + d->dropped - d->e0;
    extra[COL_IMPULSE] = d->impulse_acc;
}

/* pushes the samples due in (prev.t, cur.t], interpolated between the two states */
static void record(Driver* d, const Sample* cur)
{
    MoleTrajectory* tr = d->traj;
    if (!tr)
        return;
    bool first = true;
    for (double ts = mole_traj_next_time(tr); ts <= cur->t && tr->count < tr->capacity;
         ts = mole_traj_next_time(tr)) {
        double w = cur->t > d->prev.t ? (ts - d->prev.t) / (cur->t - d->prev.t) : 1.0;
        if (ts <= d->prev.t)
            w = 0;
        double y[6], ex[MOLE_TRAJ_MAX_EXTRA] = {0};
        for (int i = 0; i < 6; i++)
            y[i] = d->prev.y[i] + w * (cur->y[i] - d->prev.y[i]);
        for (int c = 0; c < COL_COUNT; c++)
            if (d->col[c] >= 0)
                ex[d->col[c]] = d->prev.extra[c] + w * (cur->extra[c] - d->prev.extra[c]);
        /* the impulse is a sum over the interval, not a level */
        if (d->col[COL_IMPULSE] >= 0)
            ex[d->col[COL_IMPULSE]] = first ? cur->extra[COL_IMPULSE] : 0.0;
        if (first)
            d->impulse_acc = 0;
        first = false;
        mole_traj_push(tr, ts, y, ex);
    }
}

/* sub-step location of the housing's stop: the mean velocities u_nm2, u_nm1 of the two
 * sliding steps give the deceleration a; velocity zero and position there follow from
 * constant a (the friction and the slowly varying spring force) */
static void locate_stop(const Driver* d, double u_n, double h, double* t_stop, double* x_stop)
{
    double u1 = d->u_nm1[B_HOUSING], a = 0;
    bool have2 = sign_of(d->u_nm2[B_HOUSING]) == sign_of(u1) && !d->impulse_nm1 && d->h_nm2 > 0;
    if (have2)
        a = (u1 - d->u_nm2[B_HOUSING]) / (0.5 * (d->h_nm2 + d->h_nm1));
    double mid = d->t_n - 0.5 * d->h_nm1; /* time of the mean velocity u_nm1 */
    double x_mid = 0.5 * (d->x_nm1[B_HOUSING] + d->x_n[B_HOUSING]) - a * d->h_nm1 * d->h_nm1 / 8;
    if (!(a * u1 < 0)) {
        /* no usable deceleration (a single sliding step): stop at the end of that step */
        *t_stop = d->t_n;
        *x_stop = d->x_n[B_HOUSING];
        return;
    }
    double tau = -u1 / a;
    /* the zero lies between the times of the two means u_nm1 and u_n, which have opposite
     * signs: an estimate beyond (the deceleration changed within the steps) takes the zero of
     * the line through the two means instead, never a time after the step */
    double span = 0.5 * (d->h_nm1 + h);
    if (tau > span) {
        a = (u_n - u1) / span;
        tau = -u1 / a;
    }
    *t_stop = mid + tau;
    *x_stop = x_mid + u1 * tau + 0.5 * a * tau * tau;
}

static MoleStatus fail(Driver* d, MoleError* err, const char* what)
{
    return mole_error(err, MOLE_ERR_DIVERGED,
                      "ode engine diverged at t = %.6g s, step %ld (dt %g s): %s; try a smaller "
                      "--dt",
                      d->t_n, d->stats.steps, d->s->h_prev, what);
}

/* the square of a bound on the fastest frequency of the three bodies on their springs
 * (rad/s)^2: each row's stiffness over its mass, twice (Gershgorin) */
static double fastest_w2(const MoleParams* p)
{
    return fmax(2.0 * (p->k0 + p->k1) / p->M0, fmax(2.0 * p->k1 / p->M1, 2.0 * p->k0 / p->M2));
}

/* the suppressor rests on the rear plug: at it (within the contacts' surface layer), moving
 * with the housing, and pressed onto it by the springs (the brake spring pulls it forward
 * by k0 plug_gap, the force spring pushes it back by k1 c; a soil's weight along the axis) */
static bool supp_on_plug(const Driver* d, const Sample* cur, const OdeStepInfo* info)
{
    const MoleParams* p = &d->s->p;
    const double* y = cur->y;
    if (info->impulse || y[B_SUPP] - y[B_HOUSING] + p->plug_gap > SIM_SURFACE_LAYER ||
        fabs(y[3 + B_SUPP] - y[3 + B_HOUSING]) >= MOLE_REST_SPEED)
        return false;
    double c = ode_sim_compression(d->s, y);
    double push = -p->k0 * (y[B_SUPP] - y[B_HOUSING]) - p->k1 * fmax(c, 0.0) +
                  (d->s->soil_on ? p->M0 * d->s->g_axis : 0.0);
    return push < 0;
}

/* the full stroke's rest: the housing is stuck and provably cannot slip again, by the exact
 * engine's proof (mole_rest_proven: energy barriers against every contact that could strike
 * it, the largest force on it below the static limit, a soil's gravity and tip included),
 * with the hammer counted as resting on the anvil and the suppressor on the plug while their
 * contacts persist. The state is a leapfrog's: its energy read at a step time swings by up to
 * (w h)^2 / 4 of the oscillation's about the one leapfrog keeps, which lies as far from the
 * true one, so the proof must hold for that much more (a barrier passed by less is decided by
 * the step, not the physics: a suppressor bouncing on the plug at 2 mm/s seen at rest) */
static bool at_rest(const Driver* d, const Sample* cur, const OdeStepInfo* info)
{
    const MoleParams* p = &d->s->p;
    if (d->dir != 0 || d->pending_stop)
        return false;
    const OdeSim* s = d->s;
    double wh2 = fastest_w2(p) * d->h * d->h;
    /* a hammer at the anvil that nothing presses on it (the force spring let go) rests only
     * when it moves with the housing as the contact rows hold it (SIM_V_STUCK): one drifting
     * off at 1e-4 m/s flies to the spring and comes back to strike again */
    bool pressed = ode_sim_compression(s, cur->y) > 0 || (s->soil_on && s->g_axis > 0);
    bool hammer_on = d->hammer_on &&
                     (pressed || fabs(cur->y[3 + B_HAMMER] - cur->y[3 + B_HOUSING]) < SIM_V_STUCK);
    MoleRestLoads r = {.hammer_on = hammer_on,
                       .supp_on = supp_on_plug(d, cur, info),
                       .fs = mole_params_static_friction(p, cur->y[B_HOUSING]) + s->soil.R_shaft,
                       .g_axis = s->soil_on ? s->g_axis : 0.0,
                       .F_group = ode_sim_group_load(s, cur->y, hammer_on),
                       .e_rel = 0.5 * wh2};
    return mole_rest_proven(p, cur->y, &r);
}

static void finish(Driver* d, MoleEnd end, double t, double x2)
{
    MoleStroke* out = d->out;
    out->end = end;
    out->t_end = t;
    out->displacement = x2;
    if (!d->post_impact)
        d->max_backward = fmin(d->max_backward, x2);
    out->max_backward = d->max_backward;
    out->housing_vmax = d->post_impact ? d->vmax : 0.0;
    out->finished = (end == MOLE_END_STOPPED) || (end == MOLE_END_REST && out->impacts > 0);
}

/* the default step resolves the flight to the impact in at least this many steps */
#define IMPACT_STEPS 20

double mole_ode_default_dt(const MoleParams* p)
{
    double w2 = fastest_w2(p);
    double w_table2 = sqrt(2.0 * (9.5 + 9.5) * MOLE_N_PER_MM / 0.1); /* 616 rad/s */
    double w = sqrt(w2);
    double h = w > w_table2 ? MOLE_ODE_DEFAULT_DT * w_table2 / w : MOLE_ODE_DEFAULT_DT;
    /* at least IMPACT_STEPS steps before the earliest the hammer can reach the anvil: its
     * acceleration relative to the stuck housing is at most k1 c / M1 and its speed at most
     * c sqrt(k1 / M1) (all the preload's energy), so it needs at least the larger of
     * sqrt(2 G M1 / (k1 c)) and G / (c sqrt(k1 / M1)). Table 2's groups take 0.005 s or more
     * (50 steps of 1e-4 s); a stiff spring and a short gap can take microseconds. */
    double t_hit = fmax(sqrt(2.0 * p->gap * p->M1 / (p->k1 * p->preload)),
                        p->gap / (p->preload * sqrt(p->k1 / p->M1)));
    return fmin(h, t_hit / IMPACT_STEPS);
}

/* ---- the stroke, step by step ------------------------------------------------------------ */

/* the step: the run options' dt, else the configuration's, else the default for p */
static double pick_step(const MoleParams* p, const MoleRunOptions* opt, const MoleOdeConfig* cfg)
{
    double h = mole_ode_default_dt(p);
    if (cfg && cfg->dt > 0)
        h = cfg->dt;
    if (opt && opt->dt > 0)
        h = opt->dt;
    return h;
}

/* what ODE's rigid bodies can carry, measured on the paper preset: with all three masses
 * scaled down to 1e-11 kg the stroke keeps its S (the model is invariant under that scaling
 * with N = 0) to 1e-6 mm; at 1e-12 kg the anvil contact goes 1 mm deep, at 1e-20 ODE's LCP
 * fails (and prints so), at 1e-40 or 1e-300 kg it aborts in an assertion (quaternion
 * normalisation). With one mass lowered the stroke agrees with analytic up to a mass ratio
 * of 1.1e9 and ends before the impact at 1.1e10. Refused up front with exit 1 (issue 13
 * item 3), never guessed. */
#define ODE_MASS_MIN 1e-11     /* kg */
#define ODE_MASS_RATIO_MAX 2e9 /* heaviest / lightest */
/* the hammer's travel G is a gap between two geoms; ODE keeps contacts within its surface
 * layer (SIM_SURFACE_LAYER) and the landed impact aims inside it, so a gap below the layer is
 * not resolved: measured on ode_groups' full draw, G = 2.4e-8 and 1.1e-9 m ended "stopped"
 * at S = 4.5e-15 and 2.2e-18 m in 23 steps where the exact engine reaches t_max (exit 0) */
#define ODE_GAP_MIN SIM_SURFACE_LAYER

static MoleStatus check_resolvable(const MoleParams* p, MoleError* err)
{
    double lo = fmin(p->M0, fmin(p->M1, p->M2)), hi = fmax(p->M0, fmax(p->M1, p->M2));
    if (!(lo >= ODE_MASS_MIN))
        return mole_error(err, MOLE_ERR_LIMIT,
                          "ode engine cannot resolve this system: its lightest mass %g kg is "
                          "below the %g kg its rigid bodies carry (use --engine analytic)",
                          lo, ODE_MASS_MIN);
    if (!(hi / lo <= ODE_MASS_RATIO_MAX))
        return mole_error(err, MOLE_ERR_LIMIT,
                          "ode engine cannot resolve this system: mass ratio %.3g beyond the "
                          "%g its constraint solver handles (use --engine analytic)",
                          hi / lo, ODE_MASS_RATIO_MAX);
    if (!(p->gap >= ODE_GAP_MIN))
        return mole_error(err, MOLE_ERR_LIMIT,
                          "ode engine cannot resolve this system: the hammer's travel G = %g mm "
                          "is below the %g mm surface layer of its contacts (use --engine "
                          "analytic)",
                          p->gap / MOLE_MM, ODE_GAP_MIN / MOLE_MM);
    /* measured against the exact engine: a full stroke in a soil came out 5.7% deep in loose
     * sand with its dt and dt/2 runs agreeing, so the step check cannot catch it; until the
     * two agree, refuse rather than print it (the paper rule in a soil agrees to 2e-3 mm) */
    if (p->stop == MOLE_STOP_REST && p->soil.on)
        return mole_error(err, MOLE_ERR_LIMIT,
                          "ode engine: a full stroke (--stop rest) in a soil is not yet checked "
                          "against the exact engine (it was 5.7%% off in loose sand); use "
                          "--engine analytic or rk45, or the paper rule");
    return MOLE_OK;
}

/* the driver at release: everything at rest, the force spring at its preload, the first
 * sample (t = 0) recorded, the trajectory's audit columns named */
static void start_driver(Driver* d, OdeSim* sim, const MoleRunOptions* opt, MoleStroke* out)
{
    const MoleParams* p = &sim->p;
    memset(d, 0, sizeof *d);
    d->s = sim;
    d->out = out;
    d->traj = opt ? opt->traj : NULL;
    d->e0 = 0.5 * p->k1 * p->preload * p->preload; /* everything at rest, force spring at c */
    d->stats.e0 = d->e0;
    for (int c = 0; c < COL_COUNT; c++)
        d->col[c] = -1;
    if (d->traj && d->traj->count == 0) {
        static const char* const names[COL_COUNT] = {"anvil_impulse_N_s", "kinetic_J",
                                                     "spring_J",          "friction_work_J",
                                                     "impact_loss_J",     "energy_balance_J"};
        for (int c = 0; c < COL_COUNT; c++)
            d->col[c] = mole_traj_add_column(d->traj, names[c], 1.0);
    }
    d->max_backward = 0;
    d->t_cross = NAN;
    d->missed.t = NAN;
    d->g_prev = -1;
    d->prev.t = 0;
    if (opt && opt->start) {
        /* a drive's start: its state, and the budget's start is its energy */
        ode_sim_positions(sim, d->prev.y);
        ode_sim_velocities(sim, d->prev.y + 3);
        memcpy(d->x_n, d->prev.y, sizeof d->x_n);
        d->e0 = 0.0;
        budget(d, d->prev.y, d->prev.extra);
        d->e0 = d->prev.extra[COL_KINETIC] + d->prev.extra[COL_SPRING];
        d->stats.e0 = d->e0;
        int v2 = sign_of(d->prev.y[3 + B_HOUSING]);
        d->dir = fabs(d->prev.y[3 + B_HOUSING]) < SIM_V_STUCK ? 0 : v2;
    }
    budget(d, d->prev.y, d->prev.extra);
    d->prev.extra[COL_BALANCE] = 0;
    if (d->traj && d->traj->count == 0 && mole_traj_next_time(d->traj) <= 0) {
        double ex[MOLE_TRAJ_MAX_EXTRA] = {0};
        for (int c = 0; c < COL_COUNT; c++)
            if (d->col[c] >= 0)
                ex[d->col[c]] = d->prev.extra[c];
        mole_traj_push(d->traj, 0, d->prev.y, ex);
    }
    d->free_housing = !(mole_friction_law(p, p->mu_s, 0) + sim->soil.R_shaft > 0);
    d->soil = p->soil.on;
    d->paper = p->stop == MOLE_STOP_PAPER;
}

/* guards on the state after a step: NaN or inf, a contact too deep. No bound on the travel:
 * the bar follows the housing, and a body that runs away gains energy, which the energy
 * guard sees. */
static MoleStatus check_state(Driver* d, const OdeStepInfo* info, const double u_n[3],
                              const double x_np1[3], MoleError* err)
{
    bool finite = true;
    for (int i = 0; i < 3; i++)
        finite = finite && isfinite(u_n[i]) && isfinite(x_np1[i]);
    if (!finite)
        return fail(d, err, "a body's position or velocity is not finite");
    double depth = fmax(info->anvil_depth, info->bar_depth);
    d->stats.max_depth = fmax(d->stats.max_depth, depth);
    if (depth > GUARD_DEPTH) {
        char why[160];
        snprintf(why, sizeof why, "%s contact %.3g mm deep (bound %.3g mm)",
                 info->anvil_depth > info->bar_depth ? "hammer-anvil" : "housing-bar",
                 depth / MOLE_MM, GUARD_DEPTH / MOLE_MM);
        return fail(d, err, why);
    }
    return MOLE_OK;
}

/* the state at t_n: positions of the step's start, velocity interpolated between the step
 * means (the impact step's velocity is the one after the impulse), and its energy budget */
static void sample_state(Driver* d, const OdeStepInfo* info, const double u_n[3], Sample* cur)
{
    cur->t = d->t_n;
    double wgt = d->h_nm1 / (d->h_nm1 + info->h);
    /* the velocity jumps at t_n in an impulse sub-step (the paper's only contact step): the
     * state is the one after it; a persistent contact's step is read like any other */
    bool jump = d->paper ? info->anvil_contact : info->impulse;
    for (int i = 0; i < 3; i++) {
        cur->y[i] = d->x_n[i];
        cur->y[3 + i] = jump ? u_n[i]
                        : d->exact_n ? d->v_n[i]
                                     : d->u_nm1[i] + (u_n[i] - d->u_nm1[i]) * wgt;
    }
    /* the drive's extremes of x2 (issue 10), at the step times */
    d->out->x2_max = fmax(d->out->x2_max, cur->y[2]);
    d->out->x2_min = fmin(d->out->x2_min, cur->y[2]);
    d->impulse_acc += info->anvil_impulse;
    d->dropped += info->impact_loss;
    budget(d, cur->y, cur->extra);
    /* the friction work of the step just taken belongs to the state at t_n+1 */
    d->dissipated -= info->friction_work;
    d->dissipated += info->damping_work; /* the dashpots' work (issue 9) */
    d->damped += info->damping_work;
}

/* guard on the energy budget: it may not grow beyond its start (leapfrog keeps it bounded) */
static MoleStatus check_energy(Driver* d, const Sample* cur, MoleError* err)
{
    d->stats.energy_growth = fmax(d->stats.energy_growth, cur->extra[COL_BALANCE]);
    d->residual = fmax(d->residual, fabs(cur->extra[COL_BALANCE]));
    if (cur->extra[COL_BALANCE] > GUARD_ENERGY_REL * d->e0 + GUARD_ENERGY_ABS) {
        char why[160];
        snprintf(why, sizeof why, "energy grew by %.3g J over its start %.3g J (bound %g%%)",
                 cur->extra[COL_BALANCE], d->e0, 100 * GUARD_ENERGY_REL);
        return fail(d, err, why);
    }
    return MOLE_OK;
}

/* vmax: the housing's speed right after the impact, extrapolated back from the first two
 * post-impact step means, then its largest value at the step times */
static void track_vmax(Driver* d, const OdeStepInfo* info, const double u_n[3], const Sample* cur)
{
    if (d->pending_vmax) {
        double v_plus = d->u_nm1[2] - (u_n[2] - d->u_nm1[2]) * d->h_nm1 / (d->h_nm1 + info->h);
        d->vmax = fmax(d->vmax, fabs(v_plus));
        d->out->impact_ke = 0.5 * d->s->p.M2 * v_plus * v_plus;
        d->pending_vmax = false;
    } else if (d->post_impact && !info->anvil_contact) {
        d->vmax = fmax(d->vmax, fabs(cur->y[5]));
    }
}

/* release: the force spring reaches its free length between t_n and t_n+1 (seed eq. 1 -> 2) */
static void watch_release(Driver* d, const OdeStepInfo* info, const double x_np1[3])
{
    double c_n = ode_sim_compression(d->s, d->x_n), c_np1 = ode_sim_compression(d->s, x_np1);
    if (!d->paper && d->released && c_n <= 0 && c_np1 > 0) {
        /* the full stroke: the hammer comes back within the spring's free length */
        mole_stroke_add_event(d->out, d->t_n + info->h * c_n / (c_n - c_np1), MOLE_EV_ENGAGE);
        d->released = false;
        return;
    }
    if (d->released || c_np1 > 0)
        return;
    double tr = d->t_n + info->h * (c_n > c_np1 ? c_n / (c_n - c_np1) : 1.0);
    mole_stroke_add_event(d->out, tr, MOLE_EV_RELEASE);
    d->released = true;
    if (d->paper)
        d->s->force_spring_dropped = true; /* the paper's rule: never re-engages */
}

/* the full stroke's impacts: each impulse sub-step is one contact event; it is an impact when
 * it bounces or, plastic, closes at MOLE_REST_SPEED or more (as the exact engine counts them,
 * src/analytic/fullstroke.c), and a plastic one makes the contact resting. The touch was
 * depth / (closing speed) before t_n. Persistent contact steps are no events. */
static void watch_impact_full(Driver* d, const OdeStepInfo* info)
{
    MoleStroke* out = d->out;
    if (!info->impulse || info->impulse_contact != MOLE_CONTACT_ANVIL) {
        /* the most negative housing position before the first blow on the anvil */
        if (isnan(out->first_impact))
            d->max_backward = fmin(d->max_backward, d->x_n[B_HOUSING]);
        return;
    }
    double u = info->closing;
    double ti = u > 0 ? d->t_n - info->anvil_depth / u : d->t_n;
    if (!info->resting || u >= MOLE_REST_SPEED) {
        if (isnan(out->first_impact)) {
            out->first_impact = ti;
            double x2_touch = d->x_n[B_HOUSING] - (d->t_n - ti) * d->u_nm1[B_HOUSING];
            d->max_backward = fmin(d->max_backward, x2_touch);
            d->pending_vmax = true;
        }
        mole_stroke_add_impact(out, ti, MOLE_CONTACT_ANVIL, u, fabs(info->anvil_impulse));
        mole_settle_note(&d->settle, ti, d->x_n[B_HOUSING]);
        d->post_impact = true;
    }
    if (info->resting)
        mole_stroke_add_event(out, ti, MOLE_EV_RESTING);
}

/* the inner contacts' impacts (hammer-suppressor, suppressor-plug), counted as the anvil's */
static void watch_inner_impacts(Driver* d, const OdeStepInfo* info)
{
    static const MoleContact which[2] = {MOLE_CONTACT_SUPPRESSOR, MOLE_CONTACT_PLUG};
    for (int c = 0; c < 2; c++) {
        if (!info->inner_impact[c])
            continue;
        double u = info->inner_closing[c];
        double ti = info->impulse_contact == (int)which[c] ? d->t_n - info->tau : d->t_n;
        if (!info->inner_resting[c] || u >= MOLE_REST_SPEED) {
            mole_stroke_add_impact(d->out, ti, which[c], u, info->inner_impulse[c]);
            mole_settle_note(&d->settle, ti, d->x_n[B_HOUSING]);
        }
        if (info->inner_resting[c])
            mole_stroke_add_event(d->out, ti, MOLE_EV_RESTING);
    }
}

/* impact: a new hammer-anvil contact at t_n; the touch was depth / (closing speed) earlier.
 * On the paper's rule the hammer then leaves the model (seed eq. 5). */
static void watch_impact(Driver* d, const OdeStepInfo* info, const double x_np1[3])
{
    MoleStroke* out = d->out;
    if (!d->paper) {
        watch_impact_full(d, info);
        watch_inner_impacts(d, info);
        return;
    }
    if (info->anvil_contact && !d->prev_contact) {
        double w = d->u_nm1[B_HAMMER] - d->u_nm1[B_HOUSING];
        double ti = w > 0 ? d->t_n - info->anvil_depth / w : d->t_n;
        mole_stroke_add_event(out, ti, MOLE_EV_IMPACT);
        if (out->impacts == 0) {
            out->first_impact = ti;
            out->impact_speed = w;
            /* the housing at the touch, not at the landing's overlap */
            double x2_touch = d->x_n[B_HOUSING] - (d->t_n - ti) * d->u_nm1[B_HOUSING];
            d->max_backward = fmin(d->max_backward, x2_touch);
        }
        out->impacts++;
        if (!d->post_impact)
            d->pending_vmax = true;
        d->post_impact = true;
        if (d->paper) {
            /* eq. (5) drops k1 with the hammer: a spring still compressed at the impact
             * takes its energy out of the model, and out of the balance */
            const MoleParams* p = &d->s->p;
            double c_imp = ode_sim_compression(d->s, x_np1);
            if (c_imp > 0 && !d->s->force_spring_dropped)
                d->dropped += 0.5 * p->k1 * c_imp * c_imp;
            ode_sim_drop_hammer(d->s);
        }
    }
    d->prev_contact = info->anvil_contact;
    if (!d->post_impact && !info->anvil_contact)
        d->max_backward = fmin(d->max_backward, d->x_n[B_HOUSING]);
}

/* while stuck, the slip condition of seed eq. (1) (heaviside terms): the push |k0 (x0 - x2)|
 * reaches f. Its crossing time is kept, because the housing's speed may need a few steps to
 * clear SIM_V_STUCK after it. Returns the slip function at x_n (N, >= 0: the push wins). */
/* the push on the stuck housing at x: the brake spring's k0 (x0 - x2) and a soil's weight
 * and tip (ode_sim_housing_push), and while the hammer rests on the anvil what it passes
 * on, the force spring's k1 (c - (x1 - x0))_+ and its own weight along the axis */
static double push_on_housing(const Driver* d, const double x[3])
{
    const MoleParams* p = &d->s->p;
    double push = ode_sim_housing_push(d->s, x);
    if (d->hammer_on)
        push += p->k1 * fmax(ode_sim_compression(d->s, x), 0.0) +
                (d->s->soil_on ? p->M1 * d->s->g_axis : 0.0);
    return push;
}

static double track_slip(Driver* d)
{
    const MoleParams* p = &d->s->p;
    double g_slip = fabs(push_on_housing(d, d->x_n)) -
                    (mole_friction_law(p, p->mu_s, d->x_n[2]) + d->s->soil.R_shaft);
    if (d->dir == 0) {
        if (g_slip < 0)
            d->t_cross = NAN;
        else if (isnan(d->t_cross))
            d->t_cross = d->g_prev < 0 && d->stats.steps > 1
                             ? d->t_n - d->h_nm1 * g_slip / (g_slip - d->g_prev)
                             : d->t_n;
    }
    d->g_prev = g_slip;
    return g_slip;
}

/* a stuck housing that the push cannot move (g < 0 at both ends of the step) or that moves
 * against the push k0 (x0 - x2) is creeping in the contacts' compliance (CFM), not slipping
 * (seed eq. 1: it slides only once the push exceeds f, and then with it): on stiff, light
 * systems the steps are so short that a creep of 1e-10 m reads as more than SIM_V_STUCK, and
 * its reversal would end the stroke (issue 13 item 2) */
static bool creeping(const Driver* d, double g_slip, const double x_np1[3], int new_dir)
{
    const MoleParams* p = &d->s->p;
    double push = push_on_housing(d, x_np1);
    double g_next = fabs(push) - (mole_friction_law(p, p->mu_s, x_np1[2]) + d->s->soil.R_shaft);
    return (g_slip < 0 && g_next < 0) || new_dir * push <= 0;
}

/* the sliding housing's velocity reached zero within the last step, or at its end when the
 * step was cut to land on that stop: the stop event, and on the paper's rule the stroke's
 * end (returns true then) */
static bool note_stop(Driver* d, const OdeStepInfo* info, const double u_n[3],
                      const double x_np1[3], int new_dir)
{
    const MoleParams* p = &d->s->p;
    double ts = d->t_n + info->h, xs = x_np1[B_HOUSING];
    if (!info->housing_stopped)
        locate_stop(d, u_n[B_HOUSING], info->h, &ts, &xs);
    mole_stroke_add_event(d->out, ts, MOLE_EV_STOP);
    if (!d->paper)
        mole_settle_note(&d->settle, ts, xs);
    if (d->paper && ts > p->t_max) {
        /* the stop falls in the half step beyond t_max: t_max came first */
        finish(d, MOLE_END_TMAX, d->t_n, d->x_n[B_HOUSING]);
        return true;
    }
    if (d->paper && (d->post_impact || !d->soil)) {
        finish(d, d->post_impact ? MOLE_END_STOPPED : MOLE_END_STOPPED_EARLY, ts, xs);
        return true;
    }
    if (info->housing_stopped)
        d->pending_stop = true; /* stuck or sliding back: the next step shows which */
    else if (new_dir == 0)
        mole_stroke_add_event(d->out, ts, MOLE_EV_STICK);
    else
        mole_stroke_add_event(d->out, ts,
                              new_dir > 0 ? MOLE_EV_SLIP_FORWARD : MOLE_EV_SLIP_BACKWARD);
    return false;
}

/* the housing: stuck, or sliding in direction dir. Reports slips and stops; on the paper's
 * rule a stop ends the stroke (returns true when it did). */
static bool watch_housing(Driver* d, const OdeStepInfo* info, const double u_n[3],
                          const double x_np1[3])
{
    int new_dir = fabs(u_n[B_HOUSING]) < SIM_V_STUCK ? 0 : sign_of(u_n[B_HOUSING]);
    /* the paper's rule reads the housing off contact steps only (there is one); the full
     * stroke watches it while the hammer rests on the anvil too */
    bool watch = !(d->paper && info->anvil_contact) && !(d->free_housing && !d->post_impact);
    /* the hammer resting on the anvil: at it (within the contacts' surface layer, where ODE's
     * contact comes and goes from step to step) and moving with the housing */
    d->hammer_on = !d->paper && !info->impulse &&
                   (info->anvil_contact ||
                    (d->s->p.gap - (d->x_n[B_HAMMER] - d->x_n[B_HOUSING]) < SIM_SURFACE_LAYER &&
                     fabs(u_n[B_HAMMER] - u_n[B_HOUSING]) < MOLE_REST_SPEED));
    double g_slip = track_slip(d);
    /* the full stroke: faster than the contacts' correction speed is no creep (a bouncing
     * hammer drives the housing through impulses the spring push does not show) */
    bool can_creep = d->paper || fabs(u_n[B_HOUSING]) < SIM_MAX_CORRECT_VEL;
    if (d->dir == 0 && watch && can_creep && creeping(d, g_slip, x_np1, new_dir))
        new_dir = 0;
    if (!d->paper && info->impulse) {
        /* an impact turns the housing round or launches it: a jump, not a stop or a slip */
        d->dir = new_dir;
        d->t_cross = NAN;
        return false;
    }
    if (d->pending_stop) {
        /* the step after a landed stop: friction held the housing or it slides back */
        mole_stroke_add_event(d->out, d->t_n,
                              new_dir == 0  ? MOLE_EV_STICK
                              : new_dir > 0 ? MOLE_EV_SLIP_FORWARD
                                            : MOLE_EV_SLIP_BACKWARD);
        d->pending_stop = false;
        d->dir = new_dir;
        d->t_cross = NAN;
        return false;
    }
    if (info->housing_stopped)
        new_dir = 0;
    bool stopped = false;
    if (d->dir == 0 && new_dir != 0 && watch) {
        double ts = isnan(d->t_cross) ? d->t_n : d->t_cross;
        mole_stroke_add_event(d->out, ts,
                              new_dir > 0 ? MOLE_EV_SLIP_FORWARD : MOLE_EV_SLIP_BACKWARD);
        d->t_cross = NAN;
    } else if (d->paper && d->post_impact && d->dir == 0 && new_dir == 0 && watch) {
        /* an impact too weak to move the housing past the friction: its speed is zero at
         * the first step after it, which is the paper's end (section 2.4) */
        mole_stroke_add_event(d->out, d->t_n, MOLE_EV_STOP);
        finish(d, MOLE_END_STOPPED, d->t_n, d->x_n[B_HOUSING]);
        stopped = true;
    } else if (d->dir != 0 && new_dir != d->dir && watch) {
        stopped = note_stop(d, info, u_n, x_np1, new_dir);
    }
    d->dir = new_dir;
    return stopped;
}

/* the full stroke's end: everything at rest (returns true when it ended the stroke) */
static bool watch_rest(Driver* d, const Sample* cur, const OdeStepInfo* info)
{
    if (d->paper || !at_rest(d, cur, info) || d->stats.steps <= 1)
        return false;
    /* the rest is seen in the state at t_n, but the housing's stop found in the same pass
     * may lie up to half a step later: everything rests once that stop is past */
    double t_rest = cur->t;
    for (int i = 0; i < d->out->event_count; i++)
        t_rest = fmax(t_rest, d->out->events[i].t);
    mole_stroke_add_event(d->out, t_rest, MOLE_EV_REST);
    finish(d, MOLE_END_REST, t_rest, cur->y[2]);
    return true;
}

/* the step just read becomes the history the next one is read against */
static void shift_history(Driver* d, const OdeStepInfo* info, const Sample* cur,
                          const double u_n[3], const double x_np1[3])
{
    d->prev = *cur;
    memcpy(d->x_nm1, d->x_n, sizeof d->x_n);
    memcpy(d->x_n, x_np1, sizeof d->x_n);
    memcpy(d->u_nm2, d->u_nm1, sizeof d->u_nm1);
    memcpy(d->u_nm1, u_n, sizeof d->u_nm1);
    d->h_nm2 = d->h_nm1;
    d->h_nm1 = info->h;
    d->impulse_nm1 = info->anvil_contact;
    d->exact_n = info->v_end_exact;
    ode_sim_velocities(d->s, d->v_n);
    d->t_n += info->h;
}

/* the full stroke's contacts take their bounce only in an impulse sub-step, on the step that
 * closes them, one at a time; one that was closed already stays plastic (a resting contact
 * must not chatter). When a closed contact is struck again within a step of an impact on
 * another (the housing squeezed between the hammer on the anvil and the suppressor on the
 * plug, which the exact engine resolves as impacts in turn, src/analytic/fullstroke.c), it
 * takes a fast approach plastically where the model bounces it: in a later step, or inside
 * the other's impulse sub-step, whose constraint solve shares the impulse with it. A missed
 * impact, and a wrong stroke from there (measured: S 4.65 mm against an exact 1.47, with the
 * same S at dt and dt/2). The first one faster than MOLE_FAST_IMPACT whose rebound would not
 * be resting is kept; the stroke is then no answer (run_at). u: the velocities at the step's
 * start (the last step's means, or those after an impulse sub-step). */
static void watch_missed(Driver* d, const OdeStepInfo* info)
{
    const MoleParams* p = &d->s->p;
    if (d->paper || !isnan(d->missed.t) || d->stats.steps <= 1)
        return;
    const double* u = d->u_nm1;
    double w[MOLE_CONTACT_COUNT] = {0}, e[MOLE_CONTACT_COUNT] = {p->e, p->e_hs, p->e_plug};
    static const int pos[MOLE_CONTACT_COUNT] = {B_HAMMER, B_HAMMER, B_SUPP},
                     neg[MOLE_CONTACT_COUNT] = {B_HOUSING, B_SUPP, B_HOUSING};
    const double m[3] = {p->M0, p->M1, p->M2};
    bool closed[MOLE_CONTACT_COUNT] = {info->anvil_contact, info->inner_closed[INNER_HS],
                                       info->inner_closed[INNER_PLUG]};
    double J[MOLE_CONTACT_COUNT] = {info->anvil_impulse, info->inner_impulse[INNER_HS],
                                    info->inner_impulse[INNER_PLUG]};
    if (info->impulse) {
        /* another closed contact whose bodies were not moving together: the speed its share
         * of the impulse gave them, J over their reduced mass */
        for (int c = 0; c < MOLE_CONTACT_COUNT; c++)
            if (c != info->impulse_contact && closed[c] &&
                !(c > 0 && info->inner_impact[c - 1]) && fabs(u[pos[c]] - u[neg[c]]) >= MOLE_REST_SPEED)
                w[c] = fabs(J[c]) * (1.0 / m[pos[c]] + 1.0 / m[neg[c]]);
    } else {
        /* the anvil closed in this step and the last; the inner ones (gap
         * x_pos - x_neg + G <= 0) at t_n and t_n-1: their approach now */
        if (info->anvil_contact && d->impulse_nm1)
            w[MOLE_CONTACT_ANVIL] = u[B_HAMMER] - u[B_HOUSING];
        for (int c = 1; c < MOLE_CONTACT_COUNT; c++) {
            double G = c == MOLE_CONTACT_SUPPRESSOR ? p->hs_gap : p->plug_gap;
            if (!info->inner_impact[c - 1] && d->x_n[pos[c]] - d->x_n[neg[c]] + G <= 0 &&
                d->x_nm1[pos[c]] - d->x_nm1[neg[c]] + G <= 0)
                w[c] = u[neg[c]] - u[pos[c]];
        }
    }
    for (int c = 0; c < MOLE_CONTACT_COUNT; c++)
        if (w[c] > MOLE_FAST_IMPACT && e[c] * w[c] >= MOLE_REST_SPEED) {
            d->missed.t = d->t_n;
            d->missed.closing = w[c];
            d->missed.contact = (MoleContact)c;
            d->missed.shared = info->impulse;
            return;
        }
}

/* one pass of the stroke loop: a step of the scene, then every event it may have crossed.
 * Returns MOLE_OK to go on (the stroke's end is in out->end), or a guard's failure. */
static MoleStatus advance(Driver* d, double h, MoleError* err)
{
    OdeStepInfo info;
    char why[200];
    if (!ode_sim_step(d->s, h, &info, why, sizeof why))
        return fail(d, err, why);
    d->stats.steps++;
    double u_n[3], x_np1[3];
    ode_sim_velocities(d->s, u_n);
    if (info.v_end_exact)
        memcpy(u_n, info.u_mean, sizeof u_n);
    ode_sim_positions(d->s, x_np1);
    MoleStatus st = check_state(d, &info, u_n, x_np1, err);
    if (st != MOLE_OK)
        return st;
    Sample cur;
    sample_state(d, &info, u_n, &cur);
    d->last = cur;
    st = check_energy(d, &cur, err);
    if (st != MOLE_OK)
        return st;
    if (cur.t > 0)
        record(d, &cur);
    track_vmax(d, &info, u_n, &cur);
    watch_missed(d, &info);
    watch_release(d, &info, x_np1);
    watch_impact(d, &info, x_np1);
    if (watch_housing(d, &info, u_n, x_np1) || watch_rest(d, &cur, &info))
        return MOLE_OK;
    shift_history(d, &info, &cur, u_n, x_np1);
    return MOLE_OK;
}

/* the state at the stroke's end, for a drive's next stroke: the last sample's positions and
 * velocities with the housing at its end (a stop located inside the last step), the soil's
 * depth and plastic surface */
static void end_state(const Driver* d, MoleStroke* out)
{
    const OdeSim* s = d->s;
    double x[3], u[3];
    ode_sim_positions(s, x);
    ode_sim_velocities(s, u);
    for (int i = 0; i < 3; i++) {
        out->x_end[i] = x[i];
        out->v_end[i] = u[i];
    }
    if (out->end == MOLE_END_STOPPED || out->end == MOLE_END_STOPPED_EARLY) {
        out->x_end[B_HOUSING] = out->displacement;
        out->v_end[B_HOUSING] = 0.0;
    }
    double depth = s->soil_z0 + out->x_end[B_HOUSING];
    out->soil_end.depth = depth;
    out->soil_end.tip_set = s->soil_on ? s->soil_z0 + s->tip_surface : depth;
}

/* the full stroke's ledger (stored = kinetic + springs + friction + impact losses + the
 * dashpots' work + the soil's terms, its worst mismatch relative to stored) and settle time,
 * from the last sample */
static void full_stroke_summary(Driver* d)
{
    MoleStroke* out = d->out;
    const double* ex = d->last.extra;
    out->energy = (MoleEnergy){.stored = d->e0,
                               .kinetic = ex[COL_KINETIC],
                               .spring = ode_sim_spring_energy(d->s, d->last.y),
                               .friction = ex[COL_FRICTION] - d->damped,
                               .impact = ex[COL_LOSS],
                               .damping = d->damped,
                               .residual = d->e0 > 0 ? d->residual / d->e0 : 0.0};
    ode_sim_soil_ledger(d->s, d->last.y, &out->energy); /* the soil's share of ex[COL_SPRING] */
    mole_settle_finish(&d->settle, out->displacement, out);
}

/* one stroke at step h; a stroke reaching t_max returns MOLE_OK with end t_max */
static MoleStatus run_at(const MoleParams* p, const MoleRunOptions* opt, bool naive, double h,
                         long max_steps, MoleStroke* out, MoleOdeStats* stats, MoleError* err)
{
    mole_stroke_init(out, MOLE_ENGINE_ODE);
    OdeSim sim;
    MoleStatus st = ode_sim_init(&sim, p, naive, err);
    if (st != MOLE_OK) {
        ode_sim_deinit(&sim);
        return st;
    }
    ode_sim_set_start(&sim, opt ? opt->start : NULL);
    Driver d;
    start_driver(&d, &sim, opt, out);
    d.h = h;
    while (st == MOLE_OK && out->end == MOLE_END_NONE) {
        /* the last step ends on t_max (a rounding's remainder of it counts as reached) */
        double left = p->t_max - d.t_n;
        if (left <= 1e-9 * h)
            finish(&d, MOLE_END_TMAX, d.t_n, d.x_n[B_HOUSING]);
        else if (d.stats.steps >= max_steps)
            st = mole_error(err, MOLE_ERR_LIMIT,
                            "ode engine: step budget of %ld steps (dt %g s) spent at t = %.6g s "
                            "before the stroke ended (t_max %g s); use --engine analytic or a "
                            "larger --dt",
                            max_steps, h, d.t_n, p->t_max);
        else
            st = advance(&d, fmin(h, left), err);
    }
    if (st == MOLE_OK && !isnan(d.missed.t)) {
        st = mole_error(err, MOLE_ERR_LIMIT,
                        "ode engine: at t = %.6g s the %s contact, still closed, %s %.3g m/s "
                        "(dt %g s): impacts on two contacts within one step, which this engine "
                        "resolves at once and not in turn; use --engine analytic",
                        d.missed.t, mole_contact_name(d.missed.contact),
                        d.missed.shared ? "took a share of another's impact worth"
                                        : "was struck at",
                        d.missed.closing, h);
        out->end = MOLE_END_NONE; /* no answer: nothing to write */
    }
    if (st == MOLE_OK && !d.paper) {
        full_stroke_summary(&d);
        /* the ledger's drift: a warning, then a failure (molesim/stroke.h) */
        out->energy.warning = out->energy.residual > MOLE_LEDGER_WARN_REL;
        if (out->energy.residual > MOLE_LEDGER_FAIL_REL) {
            char why[160];
            snprintf(why, sizeof why, "the energy ledger is off by %.3g of the stored energy "
                     "(bound %g)", out->energy.residual, MOLE_LEDGER_FAIL_REL);
            st = fail(&d, err, why);
        }
    }
    d.stats.short_steps = sim.short_steps;
    d.stats.contacts = sim.contacts;
    out->steps = d.stats.steps;
    end_state(&d, out);
    ode_sim_deinit(&sim);
    if (stats)
        *stats = d.stats;
    return st;
}

/* a stroke at the default step checks its own step (issue 13: refine or refuse, never guess).
 * The default step resolves the paper's stroke of Table 2, but a stroke of many periods, or of
 * many impacts and reversals (the full stroke), carries its error through each of them
 * (measured: a 12 g suppressor swinging 260 periods, S 5.267 mm at dt, 5.382 at dt/2, 5.406 at
 * dt/4 against 5.428 exact; a 1 s full stroke of 29 impacts |dS| 0.175, 0.035, 0.0085 mm at
 * dt 1e-4, 5e-5, 2.5e-5). So the stroke also runs at dt/2, and halves on until two successive
 * answers have the same end and S within half the tolerance (1% |S| + 0.01 mm, design.md 5;
 * at second order the coarser is then within 2/3 of it). On the paper's rule the coarser of
 * that pair is the answer, so a stroke the default step resolves keeps its bytes; the full
 * stroke takes the finer (its impacts near 1 cm/s need it: 236 of 245 strokes with the exact
 * engine's fast impacts against 227 with the coarser, README "The full stroke on the ODE
 * engine"). REFINE_HALVINGS halvings
 * without agreement is exit 1 naming it (often a chaotic stroke, README "The full stroke"). */
#define REFINE_HALVINGS 4

static void reset_traj(MoleTrajectory* tr)
{
    if (tr) {
        tr->count = 0;
        tr->dropped = 0;
        tr->extra_count = 0; /* start_driver names the audit columns again */
    }
}

static bool answers_agree(const MoleStroke* a, const MoleStroke* b)
{
    double tol = 0.01 * fabs(b->displacement) + 0.01 * MOLE_MM;
    return a->end == b->end && fabs(a->displacement - b->displacement) <= 0.5 * tol;
}

static MoleStatus run_refined(const MoleParams* p, const MoleRunOptions* opt, double h,
                              long max_steps, MoleStroke* out, MoleOdeStats* stats,
                              MoleError* err)
{
    MoleRunOptions quiet = opt ? *opt : (MoleRunOptions){0};
    quiet.traj = NULL;
    /* zeroed: copied to the caller whole, so every byte it gets is defined */
    MoleStroke* prev = calloc(1, sizeof *prev);
    if (!prev)
        return mole_error(err, MOLE_ERR_NOMEM, "ode engine: out of memory");
    MoleOdeStats prev_stats;
    MoleStatus st_prev = run_at(p, &quiet, false, h, max_steps, prev, &prev_stats, err);
    MoleStatus st = st_prev;
    bool budget = st_prev == MOLE_ERR_LIMIT && prev->steps >= max_steps;
    *out = *prev;
    for (int k = 0; k < REFINE_HALVINGS && !budget; k++) {
        MoleOdeStats fine_stats;
        st = run_at(p, &quiet, false, 0.5 * h, max_steps, out, &fine_stats, err);
        if (st_prev == MOLE_OK && st == MOLE_OK && answers_agree(prev, out)) {
            bool finer = p->stop == MOLE_STOP_REST;
            if (finer && opt && opt->traj) {
                reset_traj(opt->traj);
                st = run_at(p, opt, false, 0.5 * h, max_steps, out, stats, err);
            } else if (finer) {
                if (stats)
                    *stats = fine_stats;
            } else if (opt && opt->traj) {
                /* the answer at h, with its trajectory when one is recorded */
                reset_traj(opt->traj);
                st = run_at(p, opt, false, h, max_steps, out, stats, err);
            } else {
                *out = *prev;
                if (stats)
                    *stats = prev_stats;
            }
            free(prev);
            return st;
        }
        budget = st == MOLE_ERR_LIMIT && out->steps >= max_steps; /* finer cannot help */
        h *= 0.5;
        if (k + 1 < REFINE_HALVINGS && !budget) {
            st_prev = st;
            *prev = *out;
            prev_stats = fine_stats;
        }
        if (stats)
            *stats = fine_stats;
    }
    if (st == MOLE_OK) {
        /* the coarser run may have failed (a guard, ODE's own error): it has no S to show */
        char coarse[96];
        if (prev->end == MOLE_END_NONE)
            snprintf(coarse, sizeof coarse, "no answer at dt %g s", 2 * h);
        else
            snprintf(coarse, sizeof coarse, "S %.6g mm, end %s at dt %g s",
                     prev->displacement / MOLE_MM, mole_end_name(prev->end), 2 * h);
        st = mole_error(err, MOLE_ERR_LIMIT,
                        "ode engine: the stroke does not settle as the step shrinks (%s; %.6g "
                        "mm, %s at %g s; tolerance 1%% + 0.01 mm): too sensitive to its step "
                        "for this engine; use --engine analytic",
                        coarse, out->displacement / MOLE_MM, mole_end_name(out->end), h);
        out->end = MOLE_END_NONE; /* no answer: nothing to write */
    }
    free(prev);
    return st;
}

MoleStatus mole_ode_run_config(const MoleParams* p, const MoleRunOptions* opt,
                               const MoleOdeConfig* cfg, MoleStroke* out, MoleOdeStats* stats,
                               MoleError* err)
{
    mole_stroke_init(out, MOLE_ENGINE_ODE);
    double h = pick_step(p, opt, cfg);
    long max_steps = cfg && cfg->max_steps > 0 ? cfg->max_steps : MOLE_ODE_MAX_STEPS;
    bool naive = cfg && cfg->naive;
    MoleStatus st = check_resolvable(p, err);
    if (st != MOLE_OK)
        return st;
    /* a step given by the caller is taken as given */
    bool given = (cfg && cfg->dt > 0) || (opt && opt->dt > 0);
    if (!naive && !given)
        st = run_refined(p, opt, h, max_steps, out, stats, err);
    else
        st = run_at(p, opt, naive, h, max_steps, out, stats, err);
    if (st != MOLE_OK)
        return st;
    if (out->end == MOLE_END_TMAX)
        return mole_error(err, MOLE_ERR_LIMIT,
                          "ode engine: t_max = %g s reached at step %ld before the stroke ended",
                          p->t_max, out->steps);
    return MOLE_OK;
}

MoleStatus mole_ode_run(const MoleParams* p, const MoleRunOptions* opt, MoleStroke* out,
                        MoleError* err)
{
    return mole_ode_run_config(p, opt, NULL, out, NULL, err);
}

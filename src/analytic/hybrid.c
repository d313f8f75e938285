/* analytic: the hybrid driver. It walks the paper's phases (seed section 2.4, Figure 3) as a
 * sequence of linear regimes, asks a segment solver for the first event of each, and applies
 * the transition. The closed-form and the RK45 engines differ only in the solver. */
#include "analytic_internal.h"

#include <math.h>
#include <string.h>

enum { HOUSING_STUCK = 0, HOUSING_SLIDING = 1 };

/* one regime of the paper's model */
typedef struct Regime {
    bool spring_on;   /* force spring engaged: eq. (1) or (3), else (2) or (5) */
    bool hammer_on;   /* before the impact: M1 still in the model */
    bool post_impact; /* phase 3, eq. (5) */
    int housing;      /* HOUSING_STUCK or HOUSING_SLIDING */
    int dir;          /* sliding direction sign(v2): friction is -dir f; 0 = free (f = 0) */
    int vmax_sign;    /* +1 waiting for a speed maximum, -1 for a minimum (post-impact only) */
} Regime;

/* which event each slot of the event list stands for */
typedef enum Slot { SLOT_RELEASE, SLOT_IMPACT, SLOT_SLIP_FWD, SLOT_SLIP_BWD, SLOT_STOP,
                    SLOT_VMAX, SLOT_TIP } Slot;

void mole_impact_velocities(double M1, double M2, double e, double v1, double v2, double* v1_out,
                            double* v2_out)
{
    /* seed eq. (4) with restitution: M1 v1 + M2 v2 conserved, v2' - v1' = e (v1 - v2) */
    double p = M1 * v1 + M2 * v2, m = M1 + M2, rel = v1 - v2;
    *v1_out = (p - e * M2 * rel) / m;
    *v2_out = (p + e * M1 * rel) / m;
}

void mole_dynamics_springs(const MoleParams* p, bool spring_on, Dynamics* d)
{
    memset(d, 0, sizeof *d);
    d->mass[0] = p->M0;
    d->mass[1] = p->M1;
    d->mass[2] = p->M2;
    /* brake spring, seed eq. (1) M0 and M2 rows: k0 (x0 - x2) */
    d->K[0][0] += p->k0;
    d->K[0][2] -= p->k0;
    d->K[2][0] -= p->k0;
    d->K[2][2] += p->k0;
    /* the dashpots in parallel (issue 9): c0 (v0 - v2) beside k0, c1 (v1 - v0) beside k1
     * while it is engaged (a spring that has let go carries its dashpot's force no more) */
    if (mole_params_damped(p)) {
        double c0 = mole_params_dashpot(p, 0), c1 = spring_on ? mole_params_dashpot(p, 1) : 0.0;
        d->C[0][0] += c0 + c1;
        d->C[0][2] -= c0;
        d->C[2][0] -= c0;
        d->C[2][2] += c0;
        d->C[0][1] -= c1;
        d->C[1][0] -= c1;
        d->C[1][1] += c1;
    }
    if (spring_on) {
        /* force spring, eq. (1) M0 and M1 rows, with the preload: k1 (c - (x1 - x0)) */
        d->K[0][0] += p->k1;
        d->K[0][1] -= p->k1;
        d->K[1][0] -= p->k1;
        d->K[1][1] += p->k1;
        d->F[1] += p->k1 * p->preload;
        d->F[0] -= p->k1 * p->preload;
    }
}

static void build_dynamics(const MoleParams* p, const Regime* r, const Tip* tip, double f,
                           Dynamics* d)
{
    mole_dynamics_springs(p, r->spring_on, d);
    /* sliding friction on the housing, eq. (3) and (5): -f sgn(v2) */
    d->F[2] -= (double)r->dir * f;
    mole_tip_dynamics(tip, p, d); /* the soil: gravity, the tip, Smith damping */
    d->active[0] = true;
    d->active[1] = true; /* after eq. (5) drops it, the hammer flies on without forces */
    d->active[2] = r->housing == HOUSING_SLIDING;
}

/* the net force on the housing under d as a . y + c (eq. 1's M2 row: the brake spring, the
 * forcing of d, the dashpots), into ev; Smith's original tip damping as ev's nl term */
static void housing_force(const Dynamics* d, double a[Y_N], double* c)
{
    for (int j = 0; j < 3; j++) {
        a[j] = -d->K[2][j];
        a[3 + j] = -d->C[2][j];
    }
    *c = d->F[2];
}

static void housing_force_nl(const Dynamics* d, double sign, EventFn* ev)
{
    ev->nl = -sign * d->nl_tip;
    ev->nl_surface = d->nl_surface;
}

static double eval_force(const double a[Y_N], double c, const double y[Y_N])
{
    double F = c;
    for (int j = 0; j < Y_N; j++)
        F += a[j] * y[j];
    return F;
}

static int build_events(const MoleParams* p, const Regime* r, const Dynamics* d, const Tip* tip,
                        const double y[Y_N], int dir, double fs, EventFn* ev, Slot* slot,
                        TipEvent* tip_kind)
{
    int n = 0;
    /* the entries this regime's own events take (mole_tip_events clears its own) */
    int own = r->spring_on + r->hammer_on +
              (r->housing == HOUSING_STUCK ? 2 : r->dir != 0 ? 1 + r->post_impact : 0);
    memset(ev, 0, sizeof(EventFn) * (size_t)own);
    if (r->spring_on) {
        /* free length reached: c - (x1 - x0) = 0 (eq. 1 fails, eq. 2 takes over) */
        ev[n].a[Y_X0] = 1, ev[n].a[Y_X1] = -1, ev[n].c = p->preload;
        slot[n++] = SLOT_RELEASE;
    }
    if (r->hammer_on) {
        /* the hammer meets the anvil: G - (x1 - x2) = 0 (phase 2, eq. 4) */
        ev[n].a[Y_X1] = -1, ev[n].a[Y_X2] = 1, ev[n].c = p->gap;
        slot[n++] = SLOT_IMPACT;
    }
    double a[Y_N], c;
    housing_force(d, a, &c);
    if (r->housing == HOUSING_STUCK) {
        /* eq. (1) heaviside terms: the housing slips once the net force on it, |k0 (x0 - x2)|
         * in the paper, reaches the static limit (f itself when mu_s = mu, the paper's
         * single mu); with a soil the tip's spring and gravity join it */
        for (int j = 0; j < Y_N; j++)
            ev[n].a[j] = -a[j], ev[n + 1].a[j] = a[j];
        ev[n].c = fs - c;
        slot[n++] = SLOT_SLIP_FWD;
        ev[n].c = fs + c;
        slot[n++] = SLOT_SLIP_BWD;
    } else if (r->dir != 0) {
        /* sliding in direction dir until the velocity reaches zero: dir v2 = 0 */
        ev[n].a[Y_V2] = (double)r->dir;
        ev[n].leave_start = true;
        slot[n++] = SLOT_STOP;
        if (r->post_impact) {
            /* extremum of the housing speed: dir a2 = dir F2 / M2 (F2 with the friction
             * -dir f) changes sign; vmax_sign picks maxima (+) or minima (-) */
            double sg = (double)(r->dir * r->vmax_sign) / p->M2;
            for (int j = 0; j < Y_N; j++)
                ev[n].a[j] = sg * a[j];
            ev[n].c = sg * c;
            housing_force_nl(d, sg, &ev[n]);
            ev[n].extremum = true;
            ev[n].first_unused = r->vmax_sign < 0; /* the run below takes the maxima only */
            slot[n++] = SLOT_VMAX;
        }
    }
    int nt = mole_tip_events(tip, y, dir, r->housing == HOUSING_SLIDING, r->dir == 0, &ev[n],
                             &tip_kind[n]);
    for (int k = 0; k < nt; k++)
        slot[n++] = SLOT_TIP;
    return n;
}

static int sign_of(double v)
{
    return (v > 0) - (v < 0);
}

/* sets the regime after the impact from the housing's new velocity; the first speed
 * extremum to wait for is a maximum if the speed is rising (dir a2 > 0), else a minimum */
static void housing_after_impact(const MoleParams* p, const Tip* tip, double f,
                                 const double y[Y_N], Regime* r)
{
    r->housing = HOUSING_SLIDING;
    r->dir = sign_of(y[Y_V2]);
    Dynamics d;
    build_dynamics(p, r, tip, f, &d);
    double a[Y_N], c;
    housing_force(&d, a, &c);
    double dir_a2 = (double)r->dir * (eval_force(a, c, y) -
                                      d.nl_tip * (y[Y_X2] - d.nl_surface) * y[Y_V2]);
    r->vmax_sign = dir_a2 > 0 ? 1 : -1;
}

/* a housing at rest (v2 = 0) under a soil: held if the net force on it is within the static
 * limit, else sliding the way it pushes; the event it makes (STICK or a slip) is added */
static void housing_at_rest(const MoleParams* p, const Tip* tip, double fs, double t,
                            const double y[Y_N], bool announce, Regime* r, MoleStroke* out)
{
    Regime held = *r;
    held.housing = HOUSING_STUCK;
    held.dir = 0;
    Dynamics d;
    build_dynamics(p, &held, tip, 0.0, &d);
    double a[Y_N], c;
    housing_force(&d, a, &c);
    double F = eval_force(a, c, y);
    if (fabs(F) <= fs) {
        *r = held;
        if (announce)
            mole_stroke_add_event(out, t, MOLE_EV_STICK);
    } else {
        r->housing = HOUSING_SLIDING;
        r->dir = F > 0 ? 1 : -1;
        r->vmax_sign = 1;
        mole_stroke_add_event(out, t, F > 0 ? MOLE_EV_SLIP_FORWARD : MOLE_EV_SLIP_BACKWARD);
    }
}

double mole_kinetic_energy(const MoleParams* p, const double y[Y_N])
{
    return 0.5 * (p->M0 * y[Y_V0] * y[Y_V0] + p->M1 * y[Y_V1] * y[Y_V1] +
                  p->M2 * y[Y_V2] * y[Y_V2]);
}

double mole_springs_energy(const MoleParams* p, bool spring_on, const double y[Y_N])
{
    double u = y[Y_X0] - y[Y_X2], sc = spring_on ? fmax(p->preload - (y[Y_X1] - y[Y_X0]), 0) : 0;
    return 0.5 * p->k0 * u * u + 0.5 * p->k1 * sc * sc;
}

MoleStatus mole_hybrid_run(const MoleParams* p, SegmentSolver solve, void* ctx,
                           const MoleRunOptions* opt, MoleStroke* out, MoleError* err)
{
    if (p->resistance.count > 0)
        return mole_error(err, MOLE_ERR_UNSUPPORTED,
                          "the %s engine needs a constant N; a resistance table N(x) runs on "
                          "--engine ode", mole_engine_name(out->engine));
    if (p->stop == MOLE_STOP_REST)
        return mole_fullstroke_run(p, solve, ctx, opt, out, err);
    MoleTrajectory* traj = opt ? opt->traj : NULL;
    double y[Y_N], y0[Y_N];
    Tip tip;
    MoleStatus st0 = mole_tip_init(p, opt ? opt->start : NULL, &tip, y, err);
    if (st0 != MOLE_OK)
        return st0;
    memcpy(y0, y, sizeof y0);
    /* the soil's shaft friction joins the Coulomb friction, kinetic and static */
    double f = mole_params_friction(p, 0.0) + tip.f.R_shaft;
    double fs = mole_params_static_friction(p, 0.0) + tip.f.R_shaft;
    double t = 0.0;
    Regime r = {.spring_on = true, .hammer_on = true, .housing = HOUSING_STUCK};
    if (!(f > 0)) {
        /* f = 0: nothing holds the housing, it moves freely from the start */
        r.housing = HOUSING_SLIDING;
        r.dir = 0;
    } else if (y[Y_V2] != 0) {
        r.housing = HOUSING_SLIDING; /* a start that moves (a drive's periodic strokes) */
        r.dir = sign_of(y[Y_V2]);
        r.vmax_sign = 1;
    } else if (tip.on) {
        housing_at_rest(p, &tip, fs, t, y, false, &r, out); /* held: no stick event */
    }
    Ledger led = {0};
    double E_in = 0.5 * p->k1 * p->preload * p->preload;
    led.initial = mole_kinetic_energy(p, y) + mole_springs_energy(p, true, y) +
                  mole_tip_elastic_energy(&tip, y) - E_in;
    double max_backward = 0.0, vmax = 0.0;
    /* the paper's rule changes regime a handful of times; the bound only stops a logic error
     * from looping (speed extrema beyond a segment's list restart it and are not counted:
     * each restart moves on by MAX_EXTREMA extrema) */
    int changes = 0;
    while (out->end == MOLE_END_NONE) {
        if (changes > 10000)
            return mole_error(err, MOLE_ERR_DIVERGED, "more than 10000 regime changes by t = %g s",
                              t);
        int dir = r.housing == HOUSING_STUCK ? 0 : r.dir != 0 ? r.dir : sign_of(y[Y_V2]);
        mole_tip_normalize(&tip, y, dir);
        Dynamics d;
        EventFn ev[MAX_EVENT_FNS];
        Slot slot[MAX_EVENT_FNS];
        TipEvent tip_kind[MAX_EVENT_FNS];
        build_dynamics(p, &r, &tip, f, &d);
        int nev = build_events(p, &r, &d, &tip, y, dir, fs, ev, slot, tip_kind);
        SegmentResult seg;
        MoleStatus st = solve(ctx, &d, ev, nev, t, y, p->t_max, traj, &seg, err);
        out->steps += seg.steps;
        if (st != MOLE_OK)
            return st;
        /* speed extrema the solver passed without stopping: maxima and minima alternate */
        for (int i = 0; i < seg.extremum_count; i++) {
            if (r.vmax_sign > 0)
                vmax = fmax(vmax, fabs(seg.extremum_v2[i]));
            r.vmax_sign = -r.vmax_sign;
        }
        t = seg.t;
        led.damping += seg.damping; /* the dashpots' work, from the solver */
        if (r.housing == HOUSING_SLIDING) /* one way through the regime: f |dx2| exactly */
            led.friction += fabs((double)r.dir * f * (seg.y[Y_X2] - y[Y_X2]));
        memcpy(y, seg.y, sizeof y);
        /* x2 is monotone within a regime (one sliding direction, or stuck): its extremes
         * are at the events */
        out->x2_max = fmax(out->x2_max, y[Y_X2]);
        out->x2_min = fmin(out->x2_min, y[Y_X2]);
        out->peak_tip = fmax(out->peak_tip, mole_tip_force(&tip, y)); /* monotone likewise */
        if (seg.fired < 0) {
            out->end = MOLE_END_TMAX;
            break;
        }
        changes += slot[seg.fired] != SLOT_VMAX;
        switch (slot[seg.fired]) {
        case SLOT_RELEASE:
            mole_stroke_add_event(out, t, MOLE_EV_RELEASE);
            r.spring_on = false;
            y[Y_X1] = y[Y_X0] + p->preload; /* exactly at the free length */
            break;
        case SLOT_IMPACT: {
            mole_stroke_add_event(out, t, MOLE_EV_IMPACT);
            y[Y_X1] = y[Y_X2] + p->gap;
            max_backward = fmin(max_backward, y[Y_X2]);
            double v1, v2, ke = mole_kinetic_energy(p, y), sp = mole_springs_energy(p, r.spring_on, y);
            mole_impact_velocities(p->M1, p->M2, p->e, y[Y_V1], y[Y_V2], &v1, &v2);
            out->impact_speed = y[Y_V1] - y[Y_V2];
            out->impact_ke = 0.5 * p->M2 * v2 * v2;
            y[Y_V1] = v1;
            y[Y_V2] = v2;
            out->impacts++;
            out->first_impact = t;
            r.spring_on = false; /* eq. (5): M1 and k1 drop out */
            r.hammer_on = false;
            r.post_impact = true;
            /* the restitution's loss, and a force spring still compressed that eq. (5) drops */
            led.impact += ke - mole_kinetic_energy(p, y) + sp - mole_springs_energy(p, false, y);
            vmax = fabs(v2);
            housing_after_impact(p, &tip, f, y, &r);
            if (r.dir == 0) {
                out->end = MOLE_END_STOPPED;
                mole_stroke_add_event(out, t, MOLE_EV_STOP);
            }
            break;
        }
        case SLOT_SLIP_FWD:
        case SLOT_SLIP_BWD: {
            bool fwd = slot[seg.fired] == SLOT_SLIP_FWD;
            mole_stroke_add_event(out, t, fwd ? MOLE_EV_SLIP_FORWARD : MOLE_EV_SLIP_BACKWARD);
            r.housing = HOUSING_SLIDING;
            r.dir = fwd ? 1 : -1;
            r.vmax_sign = 1;
            y[Y_V2] = 0.0;
            break;
        }
        case SLOT_STOP:
            mole_stroke_add_event(out, t, MOLE_EV_STOP);
            y[Y_V2] = 0.0;
            mole_tip_unload(&tip, y);
            if (r.post_impact) {
                out->end = MOLE_END_STOPPED;
            } else {
                max_backward = fmin(max_backward, y[Y_X2]);
                if (tip.on) /* a drive's stroke goes on to its impact: stick or slip again */
                    housing_at_rest(p, &tip, fs, t, y, true, &r, out);
                else
                    out->end = MOLE_END_STOPPED_EARLY;
            }
            break;
        case SLOT_VMAX:
            if (r.vmax_sign > 0)
                vmax = fmax(vmax, fabs(y[Y_V2]));
            r.vmax_sign = -r.vmax_sign;
            break;
        case SLOT_TIP:
            mole_tip_fire(&tip, tip_kind[seg.fired], y);
            if (tip_kind[seg.fired] == TIP_EV_REVERSAL && r.post_impact) {
                out->end = MOLE_END_STOPPED; /* a free housing's first stop after the impact */
                mole_stroke_add_event(out, t, MOLE_EV_STOP);
            }
            break;
        }
        MoleEnergy now = mole_ledger(p, &tip, &led, mole_kinetic_energy(p, y),
                                     mole_springs_energy(p, r.spring_on, y), y, y0);
        led.residual = fmax(led.residual, now.residual);
    }
    if (out->end == MOLE_END_TMAX && !r.post_impact)
        max_backward = fmin(max_backward, y[Y_X2]);
    out->finished = out->end == MOLE_END_STOPPED;
    out->displacement = y[Y_X2];
    out->max_backward = max_backward;
    out->housing_vmax = r.post_impact ? vmax : 0.0;
    out->t_end = t;
    mole_tip_end(&tip, y, out);
    out->energy = mole_ledger(p, &tip, &led, mole_kinetic_energy(p, y),
                              mole_springs_energy(p, r.spring_on, y), y, y0);
    out->energy.residual = fmax(led.residual, out->energy.residual);
    if (out->end == MOLE_END_TMAX)
        return mole_error(err, MOLE_ERR_LIMIT, "t_max = %g s reached before the stroke ended",
                          p->t_max);
    return MOLE_OK;
}

void mole_dynamics_rhs(const Dynamics* d, const double y[Y_N], double dy[Y_N])
{
    double force[3];
    for (int i = 0; i < 3; i++) {
        force[i] = d->F[i];
        for (int j = 0; j < 3; j++)
            force[i] -= d->K[i][j] * y[j] + d->C[i][j] * y[3 + j];
    }
    if (d->nl_tip != 0) /* Smith's original tip damping (molesim/soil.h J_smith) */
        force[2] -= d->nl_tip * (y[Y_X2] - d->nl_surface) * y[Y_V2];
    for (int i = 0; i < 3; i++) {
        if (!d->active[i]) {
            dy[i] = 0.0;
            dy[3 + i] = 0.0;
            continue;
        }
        /* a group in resting contact: its members' forces over their masses */
        int r = mole_dyn_rep(d, i);
        double fg = force[r], mg = d->mass[r];
        for (int j = 0; j < 3; j++) {
            if (j != r && mole_dyn_rep(d, j) == r) {
                fg += force[j];
                mg += d->mass[j];
            }
        }
        dy[i] = y[3 + i];
        dy[3 + i] = fg / mg;
    }
}

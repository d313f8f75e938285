/* analytic: the full stroke (--stop rest), event by event, on either segment solver.
 *
 * The model beyond the paper's end rule (issue 9, README "The full stroke"):
 * - the force spring k1 re-engages whenever x1 - x0 comes back below c (eq. 1 again);
 * - three contacts, each a gap g = s . x + G_c >= 0 between two bodies: hammer-anvil
 *   (G - (x1 - x2), restitution e), hammer-suppressor at the force spring's solid length
 *   (x1 - x0 + hs_gap, e_hs) and suppressor-plug (x0 - x2 + plug_gap, e_plug). An impact is a
 *   Newton impulse between the two bodies (their resting groups) only: springs and friction
 *   carry no impulse, and a stuck housing takes the blow with its own mass;
 * - a contact whose rebound would be slower than MOLE_REST_SPEED becomes resting (plastic:
 *   common velocity, the loss booked), so the Zeno series of a bouncing hammer ends. The
 *   bodies then move as one group until the contact force, linear in the state, turns
 *   tensile; a tie whose impulse would pull is let go;
 * - the housing (with anything resting on it) sticks while the net spring force on it is at
 *   most the static limit mu_s g M + mu_s N and slides against mu_k g M + mu_k N otherwise;
 * - the stroke ends when the housing is stuck and provably cannot slip again (the_end_is
 *   proven below: energy barriers against every impact on it, and the largest force the
 *   remaining motion can put on it below the static limit), or at t_max. */
#include "analytic_internal.h"

#include <math.h>
#include <string.h>

/* zero-duration regime changes in a row that mean a logic loop, not physics */
#define MAX_SAME_TIME 200
/* sequential impulses at one instant before it counts as a logic loop */
#define MAX_IMPACT_ROUNDS 100000

enum { HOUSING_STUCK = 0, HOUSING_SLIDING, HOUSING_FREE };

typedef enum FSlot { FS_SPRING, FS_GAP, FS_TENSILE, FS_SLIP_FWD, FS_SLIP_BWD, FS_STOP,
                     FS_VMAX, FS_TIP } FSlot;

/* gap of contact c: g = s_c . x + G_c; its force lambda >= 0 pushes along +s_c */
static const double CS[MOLE_CONTACT_COUNT][3] = {{0, -1, 1}, {-1, 1, 0}, {1, 0, -1}};
static const int C_POS[MOLE_CONTACT_COUNT] = {2, 1, 0}; /* the body with s = +1 */
static const int C_NEG[MOLE_CONTACT_COUNT] = {1, 0, 2}; /* the body with s = -1 */

typedef struct Full {
    const MoleParams* p;
    double fk, fs;             /* N, sliding friction and static limit */
    /* m/s, speeds at the rounding of the stroke's own: 1e-12 of the release speed scale
     * c sqrt(k1 (1/M0 + 1/M1)); a housing or an approach slower than this is at rest */
    double vfloor;
    bool spring_on;            /* k1 engaged */
    int housing;               /* HOUSING_* */
    int dir;                   /* sliding direction of the housing */
    int vmax_sign;             /* +1 waiting for a speed maximum, -1 for a minimum */
    bool tied[MOLE_CONTACT_COUNT];
    int rep[3];                /* group carrier of each body (the housing if in its group) */
    /* s: when the force spring's free length or a contact's zero gap was last left by a
     * transition; a regime starting then marks that event leave_start */
    double spring_left, gap_left[MOLE_CONTACT_COUNT];
    double x2_slide_start;     /* m, x2 when the housing started its current slide */
    Tip tip;                   /* the soil (tip.c): gravity, the tip, Smith damping */
} Full;

static void update_groups(Full* s)
{
    for (int b = 0; b < 3; b++)
        s->rep[b] = b;
    /* at most two ties (a third would close a loop and is never made) */
    for (int pass = 0; pass < 2; pass++) {
        for (int c = 0; c < MOLE_CONTACT_COUNT; c++) {
            if (!s->tied[c])
                continue;
            int a = s->rep[C_POS[c]], b = s->rep[C_NEG[c]];
            if (a == b)
                continue;
            /* the housing carries its group, else the lower index */
            int keep = (a == 2 || b == 2) ? 2 : (a < b ? a : b), drop = keep == a ? b : a;
            for (int i = 0; i < 3; i++)
                if (s->rep[i] == drop)
                    s->rep[i] = keep;
        }
    }
}

static double group_mass(const Full* s, int rep)
{
    double m[3] = {s->p->M0, s->p->M1, s->p->M2}, sum = 0.0;
    for (int b = 0; b < 3; b++)
        if (s->rep[b] == rep)
            sum += m[b];
    return sum;
}

static void build_dynamics(const Full* s, Dynamics* d)
{
    mole_dynamics_springs(s->p, s->spring_on, d);
    if (s->housing == HOUSING_SLIDING)
        d->F[2] -= (double)s->dir * s->fk; /* eq. (3), (5): -f sgn(v2) */
    mole_tip_dynamics(&s->tip, s->p, d);
    for (int b = 0; b < 3; b++) {
        d->follow[b] = s->rep[b] == b ? 0 : s->rep[b] + 1;
        d->active[b] = !(s->rep[b] == s->rep[2] && s->housing == HOUSING_STUCK);
    }
}

/* the net force on a set of bodies as an event function a . y + c (springs, dashpots and the
 * forcing of d, internal forces cancelling); Smith's original tip damping on the housing,
 * nonlinear, is the event's nl term (rk45 only), added by the callers where the housing is
 * in the set and moving */
static void set_force(const Dynamics* d, const bool in[3], double a[Y_N], double* c)
{
    memset(a, 0, sizeof(double) * Y_N);
    *c = 0.0;
    for (int b = 0; b < 3; b++) {
        if (!in[b])
            continue;
        *c += d->F[b];
        for (int j = 0; j < 3; j++) {
            a[j] -= d->K[b][j];
            a[3 + j] -= d->C[b][j];
        }
    }
}

/* the compressive force of resting contact c as an event function: cut the tie, the two
 * sides P (its + body) and Q move with the group's acceleration, so
 * lambda = M_P a - F_P with a = (F_P + F_Q) / (M_P + M_Q); a stuck group has a = 0 and the
 * side without the housing gives lambda (its friction is unknown) */
static void contact_force(const Full* s, const Dynamics* d, int c, EventFn* ev)
{
    Full cut = *s;
    cut.tied[c] = false;
    update_groups(&cut);
    bool P[3], Q[3];
    for (int b = 0; b < 3; b++) {
        P[b] = cut.rep[b] == cut.rep[C_POS[c]];
        Q[b] = cut.rep[b] == cut.rep[C_NEG[c]];
    }
    double aP[Y_N], aQ[Y_N], cP, cQ;
    set_force(d, P, aP, &cP);
    set_force(d, Q, aQ, &cQ);
    double MP = group_mass(&cut, cut.rep[C_POS[c]]), MQ = group_mass(&cut, cut.rep[C_NEG[c]]);
    double wP, wQ; /* lambda = wP F_P + wQ F_Q */
    if (!d->active[C_POS[c]]) {
        if (P[2]) /* the housing's side is P: Q's balance M_Q 0 = F_Q - lambda */
            wP = 0.0, wQ = 1.0;
        else
            wP = -1.0, wQ = 0.0;
    } else {
        wP = -MQ / (MP + MQ);
        wQ = MP / (MP + MQ);
    }
    memset(ev, 0, sizeof *ev);
    for (int j = 0; j < Y_N; j++)
        ev->a[j] = wP * aP[j] + wQ * aQ[j];
    ev->c = wP * cP + wQ * cQ;
    ev->nl = -(P[2] ? wP : Q[2] ? wQ : 0.0) * d->nl_tip;
    ev->nl_surface = d->nl_surface;
}

static int build_events(const Full* s, const Dynamics* d, double t, const double y[Y_N],
                        int dir, EventFn* ev, FSlot* slot, int* index)
{
    const MoleParams* p = s->p;
    int n = 0;
    memset(ev, 0, sizeof(EventFn) * MAX_EVENT_FNS);
    if (s->rep[0] != s->rep[1]) {
        /* the force spring reaches its free length (release) or comes back within it */
        double sg = s->spring_on ? 1.0 : -1.0;
        ev[n].a[Y_X0] = sg, ev[n].a[Y_X1] = -sg, ev[n].c = sg * p->preload;
        ev[n].leave_start = t == s->spring_left;
        slot[n] = FS_SPRING, index[n++] = 0;
    }
    for (int c = 0; c < MOLE_CONTACT_COUNT; c++) {
        if (s->rep[C_POS[c]] != s->rep[C_NEG[c]]) {
            /* the contact closes: g = s . x + G_c reaches zero */
            for (int b = 0; b < 3; b++)
                ev[n].a[b] = CS[c][b];
            ev[n].c = c == MOLE_CONTACT_ANVIL ? p->gap
                      : c == MOLE_CONTACT_SUPPRESSOR ? p->hs_gap : p->plug_gap;
            ev[n].leave_start = t == s->gap_left[c];
            slot[n] = FS_GAP, index[n++] = c;
        } else if (s->tied[c]) {
            /* the resting contact's force turns tensile; a contact carrying no force at all
             * (nothing pushes either side) stays resting until a regime change */
            contact_force(s, d, c, &ev[n]);
            double mag = fabs(ev[n].c);
            for (int j = 0; j < Y_N; j++)
                mag += fabs(ev[n].a[j]);
            /* a contact carried by the force spring alone (the hammer resting on a stuck
             * housing: lambda = k1 (c - (x1 - x0))) loses its force exactly at the spring's
             * free length: the release event stands for both, and the bodies stay together
             * with no force between them (two equal zeros would be met in either order) */
            bool spring_only = false;
            if (s->spring_on && s->rep[0] != s->rep[1] && ev[n].c > 0) {
                double kappa = ev[n].c / p->preload, off = 0.0;
                double spring_a[Y_N] = {1, -1, 0, 0, 0, 0};
                for (int j = 0; j < Y_N; j++)
                    off += fabs(ev[n].a[j] - kappa * spring_a[j]);
                spring_only = off <= 1e-12 * mag;
            }
            if (mag > 0 && !spring_only) {
                slot[n] = FS_TENSILE, index[n++] = c;
            } else {
                memset(&ev[n], 0, sizeof ev[n]);
            }
        }
    }
    bool H[3];
    for (int b = 0; b < 3; b++)
        H[b] = s->rep[b] == s->rep[2];
    if (s->housing == HOUSING_STUCK) {
        /* the housing's group slips once the net force on it reaches the static limit */
        double a[Y_N], c;
        set_force(d, H, a, &c);
        for (int j = 0; j < Y_N; j++)
            ev[n].a[j] = -a[j], ev[n + 1].a[j] = a[j];
        ev[n].c = s->fs - c;
        ev[n + 1].c = s->fs + c;
        slot[n] = FS_SLIP_FWD, index[n++] = 0;
        slot[n] = FS_SLIP_BWD, index[n++] = 0;
    } else if (s->housing == HOUSING_SLIDING) {
        /* sliding until the velocity reaches zero: dir v2 = 0, left at the slide's start */
        ev[n].a[Y_V2] = (double)s->dir;
        ev[n].leave_start = true;
        slot[n] = FS_STOP, index[n++] = 0;
        if (n < MAX_EVENT_FNS) {
            /* an extremum of the housing speed: dir a2 changes sign (the friction is in d) */
            double a[Y_N], c;
            set_force(d, H, a, &c);
            double sg = (double)(s->dir * s->vmax_sign);
            for (int j = 0; j < Y_N; j++)
                ev[n].a[j] = sg * a[j];
            ev[n].c = sg * c;
            ev[n].nl = -sg * d->nl_tip;
            ev[n].nl_surface = d->nl_surface;
            ev[n].extremum = true;
            slot[n] = FS_VMAX, index[n++] = 0;
        }
    }
    TipEvent kind[2];
    int nt = mole_tip_events(&s->tip, y, dir, s->housing != HOUSING_STUCK,
                             s->housing == HOUSING_FREE, &ev[n], kind);
    for (int k = 0; k < nt; k++)
        slot[n] = FS_TIP, index[n++] = (int)kind[k];
    return n;
}

static double contact_gap(const MoleParams* p, int c, const double y[Y_N])
{
    double g = c == MOLE_CONTACT_ANVIL ? p->gap
               : c == MOLE_CONTACT_SUPPRESSOR ? p->hs_gap : p->plug_gap;
    for (int b = 0; b < 3; b++)
        g += CS[c][b] * y[b];
    return g;
}

/* the rate of the gap (negative: closing) */
static double gap_rate(int c, const double y[Y_N])
{
    return y[3 + C_POS[c]] - y[3 + C_NEG[c]];
}

static void sync_group_velocities(const Full* s, double y[Y_N])
{
    for (int b = 0; b < 3; b++)
        y[3 + b] = y[3 + s->rep[b]];
}

/* the housing's regime from its velocity after a transition: sliding with the sign of v2,
 * or, at v2 = 0, stuck if the net force is within the static limit, else slipping */
static void housing_after(Full* s, double y[Y_N], double t, bool stopped, MoleStroke* out)
{
    if (s->housing == HOUSING_FREE)
        return;
    int was = s->housing, was_dir = s->dir;
    /* a housing speed at the rounding of the others (a resting contact made at 1e-18 m/s)
     * is zero: its direction is noise, and the friction it would pick could tear a tie */
    double vscale = fmax(fmax(fabs(y[Y_V0]), fabs(y[Y_V1])), fabs(y[Y_V2]));
    if (fabs(y[Y_V2]) <= fmax(1e-12 * vscale, s->vfloor))
        for (int b = 0; b < 3; b++)
            if (s->rep[b] == s->rep[2])
                y[3 + b] = 0.0;
    if (y[Y_V2] != 0.0) {
        s->housing = HOUSING_SLIDING;
        s->dir = y[Y_V2] > 0 ? 1 : -1;
    } else {
        /* the net force on the group without friction: the dynamics of a stuck housing */
        bool H[3];
        for (int b = 0; b < 3; b++)
            H[b] = s->rep[b] == s->rep[2];
        Full held = *s;
        held.housing = HOUSING_STUCK;
        Dynamics d;
        build_dynamics(&held, &d);
        double a[Y_N], c;
        set_force(&d, H, a, &c);
        double F = c;
        for (int j = 0; j < Y_N; j++)
            F += a[j] * y[j];
        /* a slide that has just begun (v2 still 0, not a stop) goes on while the force beats
         * kinetic friction: it is motion already, static friction no longer holds it. (The
         * hammer resting on a housing that starts to slip is left behind when mu_k < mu_s;
         * judged with mu_s, the housing alone would stick, the hammer close on it, the pair
         * slip again: a loop at one instant with no consistent state.) */
        if (!stopped && was == HOUSING_SLIDING && was_dir != 0 && (double)was_dir * F > s->fk) {
            s->housing = HOUSING_SLIDING;
            s->dir = was_dir;
        } else if (fabs(F) <= s->fs) {
            s->housing = HOUSING_STUCK;
            s->dir = 0;
            if (was != HOUSING_STUCK)
                mole_stroke_add_event(out, t, MOLE_EV_STICK);
        } else {
            s->housing = HOUSING_SLIDING;
            s->dir = F > 0 ? 1 : -1;
            mole_stroke_add_event(out, t, s->dir > 0 ? MOLE_EV_SLIP_FORWARD
                                                     : MOLE_EV_SLIP_BACKWARD);
        }
    }
    if (s->housing == HOUSING_SLIDING && (was != HOUSING_SLIDING || was_dir != s->dir)) {
        s->x2_slide_start = y[Y_X2];
        /* the first speed extremum to wait for: a maximum if the speed is rising */
        bool H[3];
        for (int b = 0; b < 3; b++)
            H[b] = s->rep[b] == s->rep[2];
        Dynamics dd;
        build_dynamics(s, &dd);
        double a[Y_N], c;
        set_force(&dd, H, a, &c);
        double F = c - dd.nl_tip * (y[Y_X2] - dd.nl_surface) * y[Y_V2];
        for (int j = 0; j < Y_N; j++)
            F += a[j] * y[j];
        s->vmax_sign = (double)s->dir * F > 0 ? 1 : -1;
    }
}

double mole_contact_impulse(double MP, double MQ, double e, double u, bool rest)
{
    /* Newton: the gap rate goes from -u to e u, the two groups' momentum is kept */
    return (rest ? 1.0 : 1.0 + e) * (MP * MQ / (MP + MQ)) * u;
}

/* the impacts at one instant: every contact at zero gap and closing gets a Newton impulse
 * between its two groups, in turn, until none closes (Moreau's sequential impacts; with
 * three bodies a few rounds). A rebound slower than MOLE_REST_SPEED makes the contact
 * resting; a tie the impulse would pull apart is let go first. */
static MoleStatus resolve_impacts(Full* s, int first, double t, double y[Y_N],
                                  MoleStroke* out, Ledger* led, MoleError* err)
{
    const MoleParams* p = s->p;
    double ec[MOLE_CONTACT_COUNT] = {p->e, p->e_hs, p->e_plug};
    double xscale = fabs(y[Y_X0]) + fabs(y[Y_X1]) + fabs(y[Y_X2]) + p->gap + p->hs_gap +
                    p->plug_gap;
    /* a body squeezed between two others (the housing between the hammer on the anvil and
     * the suppressor on the plug) takes impulses from both sides in turn; each loses energy
     * (e < 1), so the closing speeds fall geometrically until they are resting, in a few
     * hundred rounds at a 4% loss a pair: the bound only stops a logic error */
    for (int round = 0; round < MAX_IMPACT_ROUNDS; round++) {
        /* the contact whose event fired comes first, closing or grazing (it is at zero) */
        int c = -1;
        double u = 0.0;
        if (first >= 0 && s->rep[C_POS[first]] != s->rep[C_NEG[first]]) {
            c = first;
            u = fmax(-gap_rate(c, y), 0.0);
        }
        for (int k = 0; k < MOLE_CONTACT_COUNT && c < 0; k++) {
            if (s->rep[C_POS[k]] == s->rep[C_NEG[k]])
                continue;
            double g = contact_gap(p, k, y), w = gap_rate(k, y);
            if (g <= 1e-12 * xscale && -w > u) {
                c = k;
                u = -w;
            }
        }
        if (c < 0)
            return MOLE_OK;
        int P = s->rep[C_POS[c]], Q = s->rep[C_NEG[c]];
        double MP = group_mass(s, P), MQ = group_mass(s, Q);
        bool rest = ec[c] * u < MOLE_REST_SPEED;
        /* an approach at the rounding floor is a touch: no impulse (it would only set a
         * stuck housing sliding at 1e-20 m/s), the contact rests if its force allows */
        double J = u > s->vfloor ? mole_contact_impulse(MP, MQ, ec[c], u, rest) : 0.0;
        /* a tie inside P or Q that this impulse would pull: let it go and try again */
        bool let_go = false;
        for (int k = 0; k < MOLE_CONTACT_COUNT && !let_go; k++) {
            if (!s->tied[k] || (s->rep[C_POS[k]] != P && s->rep[C_POS[k]] != Q))
                continue;
            Full cut = *s;
            cut.tied[k] = false;
            update_groups(&cut);
            int side = s->rep[C_POS[k]] == P ? P : Q;
            double dv = side == P ? J / MP : -J / MQ;
            /* the impulse through tie k on its + side: M_+ dv - (the external impulse there) */
            int plus = cut.rep[C_POS[k]];
            double Mplus = group_mass(&cut, plus);
            double Jext = 0.0;
            if (cut.rep[C_POS[c]] == plus)
                Jext += J;
            if (cut.rep[C_NEG[c]] == plus)
                Jext -= J;
            if (Mplus * dv - Jext < 0) {
                s->tied[k] = false;
                update_groups(s);
                mole_stroke_add_event(out, t, MOLE_EV_SEPARATE);
                let_go = true;
            }
        }
        if (let_go)
            continue;
        first = -1;
        double ke_before = mole_kinetic_energy(p, y);
        for (int b = 0; b < 3; b++) {
            if (s->rep[b] == P)
                y[3 + b] += J / MP;
            else if (s->rep[b] == Q)
                y[3 + b] -= J / MQ;
        }
        if (rest) {
            /* plastic: equal velocities exactly, then the two groups move as one */
            double v = (MP * y[3 + P] + MQ * y[3 + Q]) / (MP + MQ);
            for (int b = 0; b < 3; b++)
                if (s->rep[b] == P || s->rep[b] == Q)
                    y[3 + b] = v;
            s->tied[c] = true;
            update_groups(s);
            mole_stroke_add_event(out, t, MOLE_EV_RESTING);
            if (u >= MOLE_REST_SPEED)
                mole_stroke_add_impact(out, t, (MoleContact)c, u, J);
        } else {
            mole_stroke_add_impact(out, t, (MoleContact)c, u, J);
        }
        led->impact += ke_before - mole_kinetic_energy(p, y);
        if (c == MOLE_CONTACT_ANVIL && isnan(out->first_impact)) {
            out->first_impact = t;
            out->impact_speed = u;
            out->impact_ke = 0.5 * p->M2 * y[Y_V2] * y[Y_V2];
        }
    }
    return mole_error(err, MOLE_ERR_DIVERGED,
                      "the impacts at t = %.9g s did not settle in %d rounds", t,
                      MAX_IMPACT_ROUNDS);
}

/* a tie whose force is already tensile is let go (its gap opens from rest); true if one was */
static bool check_ties(Full* s, const double y[Y_N], double t, MoleStroke* out)
{
    bool released = false;
    for (int c = 0; c < MOLE_CONTACT_COUNT; c++) {
        if (!s->tied[c])
            continue;
        Dynamics d;
        build_dynamics(s, &d);
        EventFn ev;
        contact_force(s, &d, c, &ev);
        double lam = ev.c, scale = fabs(ev.c);
        for (int j = 0; j < Y_N; j++) {
            lam += ev.a[j] * y[j];
            scale += fabs(ev.a[j] * y[j]);
        }
        if (lam < -1e-12 * scale) {
            s->tied[c] = false;
            update_groups(s);
            mole_stroke_add_event(out, t, MOLE_EV_SEPARATE);
            s->gap_left[c] = t;
            released = true;
        }
    }
    return released;
}

/* the forces on the housing's group beside the springs and dashpots, fixed while it holds
 * (mole_rest_proven's F_group): alone, the tip's (gravity along the axis ends the proof for a
 * free hammer before it counts); with the hammer on it, the set's forcing at y */
static double group_constant_force(const Full* s, const double y[Y_N])
{
    const MoleParams* p = s->p;
    if (!s->tip.on)
        return 0.0;
    if (s->rep[1] != s->rep[2])
        return mole_tip_force(&s->tip, y);
    Dynamics d;
    build_dynamics(s, &d);
    bool H[3];
    for (int k = 0; k < 3; k++)
        H[k] = s->rep[k] == s->rep[2];
    double a[Y_N], c;
    set_force(&d, H, a, &c);
    double b = y[Y_X1] - p->preload;
    double Fc = c - (p->k0 * (y[Y_X0] - y[Y_X2]) + p->k1 * fmax(y[Y_X0] - b, 0.0));
    for (int j = 0; j < 3; j++) /* positions only: the dashpots are bounded apart */
        Fc += a[j] * y[j];
    return Fc;
}

/* the housing is stuck: can it provably never slip again (mole_rest_proven)? */
static bool cannot_slip_again(const Full* s, const double y[Y_N])
{
    MoleRestLoads r = {.hammer_on = s->rep[1] == s->rep[2],
                       .supp_on = s->rep[0] == s->rep[2],
                       .fs = s->fs,
                       .g_axis = s->tip.g_axis,
                       .F_group = group_constant_force(s, y)};
    return mole_rest_proven(s->p, y, &r);
}

MoleStatus mole_fullstroke_run(const MoleParams* p, SegmentSolver solve, void* ctx,
                               const MoleRunOptions* opt, MoleStroke* out, MoleError* err)
{
    MoleTrajectory* traj = opt ? opt->traj : NULL;
    const MoleStrokeStart* start = opt ? opt->start : NULL;
    Full s = {.p = p, .spring_on = true, .spring_left = -1, .gap_left = {-1, -1, -1}};
    double y[Y_N], y0[Y_N], t = 0.0;
    MoleStatus st0 = mole_tip_init(p, start, &s.tip, y, err);
    if (st0 != MOLE_OK)
        return st0;
    memcpy(y0, y, sizeof y0);
    /* the soil's shaft friction joins the Coulomb friction, kinetic and static */
    s.fk = mole_params_friction(p, 0.0) + s.tip.f.R_shaft;
    s.vfloor = 1e-12 * p->preload * sqrt(p->k1 * (1.0 / p->M0 + 1.0 / p->M1));
    s.fs = mole_params_static_friction(p, 0.0) + s.tip.f.R_shaft;
    s.housing = s.fs > 0 ? HOUSING_STUCK : HOUSING_FREE;
    update_groups(&s);
    if (start || s.tip.on) /* a start that moves, or a soil that pushes: stick or slip */
        housing_after(&s, y, t, true, out);
    Ledger led = {0};
    double E0 = 0.5 * p->k1 * p->preload * p->preload;
    led.initial = mole_kinetic_energy(p, y) + mole_springs_energy(p, true, y) + mole_tip_elastic_energy(&s.tip, y) - E0;
    double max_backward = 0.0, vmax = 0.0;
    MoleSettleHistory hist = {.count = 0};
    int same_time = 0;
    double t_prev = -1.0;
    while (out->end == MOLE_END_NONE) {
        Dynamics d;
        EventFn ev[MAX_EVENT_FNS];
        FSlot slot[MAX_EVENT_FNS];
        int index[MAX_EVENT_FNS];
        int dir = s.housing == HOUSING_STUCK     ? 0
                  : s.housing == HOUSING_SLIDING ? s.dir
                                                 : (y[Y_V2] > 0) - (y[Y_V2] < 0);
        mole_tip_normalize(&s.tip, y, dir);
        build_dynamics(&s, &d);
        int nev = build_events(&s, &d, t, y, dir, ev, slot, index);
        SegmentResult seg;
        MoleStatus st = solve(ctx, &d, ev, nev, t, y, p->t_max, traj, &seg, err);
        out->steps += seg.steps;
        if (st != MOLE_OK)
            return st;
        led.damping += seg.damping;
        for (int i = 0; i < seg.extremum_count; i++) {
            if (s.vmax_sign > 0 && !isnan(out->first_impact))
                vmax = fmax(vmax, fabs(seg.extremum_v2[i]));
            s.vmax_sign = -s.vmax_sign;
        }
        bool sliding = s.housing == HOUSING_SLIDING;
        t = seg.t;
        memcpy(y, seg.y, sizeof y);
        sync_group_velocities(&s, y);
        /* x2 is monotone within a regime (the housing stuck, or sliding one way until its
         * stop event; impacts change its velocity only at events): extremes at the events */
        out->x2_max = fmax(out->x2_max, y[Y_X2]);
        out->x2_min = fmin(out->x2_min, y[Y_X2]);
        out->peak_tip = fmax(out->peak_tip, mole_tip_force(&s.tip, y)); /* monotone likewise */
        if (sliding) /* the housing slid one way through this regime: f |dx2| exactly */
            led.friction += s.fk * fabs(y[Y_X2] - s.x2_slide_start);
        s.x2_slide_start = y[Y_X2];
        same_time = t == t_prev ? same_time + 1 : 0;
        t_prev = t;
        if (same_time > MAX_SAME_TIME)
            return mole_error(err, MOLE_ERR_DIVERGED,
                              "the full stroke changed regime %d times at t = %.9g s without "
                              "moving on", same_time, t);
        if (seg.fired < 0) {
            out->end = MOLE_END_TMAX;
            break;
        }
        FSlot fired = slot[seg.fired];
        int c = index[seg.fired];
        switch (fired) {
        case FS_SPRING:
            s.spring_on = !s.spring_on;
            mole_stroke_add_event(out, t, s.spring_on ? MOLE_EV_ENGAGE : MOLE_EV_RELEASE);
            y[Y_X1] = y[Y_X0] + p->preload; /* exactly at the free length */
            s.spring_left = t;
            break;
        case FS_GAP:
            if (isnan(out->first_impact) && c == MOLE_CONTACT_ANVIL)
                max_backward = fmin(max_backward, y[Y_X2]);
            st = resolve_impacts(&s, c, t, y, out, &led, err);
            if (st != MOLE_OK)
                return st;
            mole_settle_note(&hist, t, y[Y_X2]);
            break;
        case FS_TENSILE:
            s.tied[c] = false;
            update_groups(&s);
            mole_stroke_add_event(out, t, MOLE_EV_SEPARATE);
            s.gap_left[c] = t;
            break;
        case FS_SLIP_FWD:
        case FS_SLIP_BWD:
            mole_stroke_add_event(out, t, fired == FS_SLIP_FWD ? MOLE_EV_SLIP_FORWARD
                                                               : MOLE_EV_SLIP_BACKWARD);
            s.housing = HOUSING_SLIDING;
            s.dir = fired == FS_SLIP_FWD ? 1 : -1;
            s.x2_slide_start = y[Y_X2];
            for (int b = 0; b < 3; b++)
                if (s.rep[b] == s.rep[2])
                    y[3 + b] = 0.0;
            s.vmax_sign = 1; /* the speed rises from zero first */
            break;
        case FS_STOP:
            mole_stroke_add_event(out, t, MOLE_EV_STOP);
            for (int b = 0; b < 3; b++)
                if (s.rep[b] == s.rep[2])
                    y[3 + b] = 0.0;
            mole_tip_unload(&s.tip, y); /* the velocity reversal: elastic unloading */
            if (isnan(out->first_impact))
                max_backward = fmin(max_backward, y[Y_X2]);
            s.housing = HOUSING_SLIDING; /* housing_after decides stick or slip */
            mole_settle_note(&hist, t, y[Y_X2]);
            break;
        case FS_VMAX:
            if (s.vmax_sign > 0 && !isnan(out->first_impact))
                vmax = fmax(vmax, fabs(y[Y_V2]));
            s.vmax_sign = -s.vmax_sign;
            break;
        case FS_TIP:
            mole_tip_fire(&s.tip, (TipEvent)c, y);
            if (c == TIP_EV_REVERSAL) { /* a free housing's turning point */
                mole_settle_note(&hist, t, y[Y_X2]);
            }
            break;
        }
        if (fired != FS_VMAX && fired != FS_SLIP_FWD && fired != FS_SLIP_BWD &&
            fired != FS_TIP) {
            /* the housing's state first (a tie's force depends on its friction), then the
             * ties, then the housing again if a tie let go */
            housing_after(&s, y, t, fired == FS_STOP, out);
            if (check_ties(&s, y, t, out))
                housing_after(&s, y, t, fired == FS_STOP, out);
            if (!isnan(out->first_impact))
                vmax = fmax(vmax, fabs(y[Y_V2]));
        }
        /* the ledger closes at every event */
        MoleEnergy now = mole_ledger(p, &s.tip, &led, mole_kinetic_energy(p, y),
                                     mole_springs_energy(p, true, y), y, y0);
        led.residual = fmax(led.residual, now.residual);
        if (!(opt && opt->run_to_tmax) && s.housing == HOUSING_STUCK &&
            cannot_slip_again(&s, y)) {
            out->end = MOLE_END_REST;
            mole_stroke_add_event(out, t, MOLE_EV_REST);
        }
    }
    out->finished = out->end == MOLE_END_REST;
    out->displacement = y[Y_X2];
    out->max_backward = isnan(out->first_impact) ? fmin(max_backward, y[Y_X2]) : max_backward;
    out->housing_vmax = vmax;
    out->t_end = t;
    out->energy = mole_ledger(p, &s.tip, &led, mole_kinetic_energy(p, y),
                              mole_springs_energy(p, true, y), y, y0);
    out->energy.residual = led.residual;
    mole_tip_end(&s.tip, y, out);
    mole_settle_finish(&hist, y[Y_X2], out);
    if (out->end == MOLE_END_TMAX)
        return mole_error(err, MOLE_ERR_LIMIT,
                          "t_max = %g s reached before the full stroke came to rest (S so far "
                          "%.6f mm)", p->t_max, y[Y_X2] / MOLE_MM);
    return MOLE_OK;
}

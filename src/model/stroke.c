/* model: names of engines, events and ends; the stroke record; the trajectory recorder */
#include "model.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

static const char* const ENGINE_NAMES[MOLE_ENGINE_COUNT] = {"analytic", "rk45", "ode"};

const char* mole_engine_name(MoleEngine engine)
{
    return (unsigned)engine < MOLE_ENGINE_COUNT ? ENGINE_NAMES[engine] : "unknown";
}

bool mole_engine_parse(const char* name, MoleEngine* engine)
{
    for (int i = 0; i < MOLE_ENGINE_COUNT; i++) {
        if (strcmp(name, ENGINE_NAMES[i]) == 0) {
            *engine = (MoleEngine)i;
            return true;
        }
    }
    return false;
}

const char* mole_event_name(MoleEventKind kind)
{
    static const char* const names[MOLE_EV_KIND_COUNT] = {
        "release", "slip_forward", "slip_backward", "stop", "impact", "stick", "rest",
        "engage", "impact_suppressor", "impact_plug", "resting", "separate"};
    return (unsigned)kind < MOLE_EV_KIND_COUNT ? names[kind] : "unknown";
}

const char* mole_contact_name(MoleContact c)
{
    static const char* const names[MOLE_CONTACT_COUNT] = {"hammer-anvil", "hammer-suppressor",
                                                          "suppressor-plug"};
    return (unsigned)c < MOLE_CONTACT_COUNT ? names[c] : "unknown";
}

const char* mole_end_name(MoleEnd end)
{
    switch (end) {
    case MOLE_END_NONE: return "none";
    case MOLE_END_STOPPED: return "stopped";
    case MOLE_END_STOPPED_EARLY: return "stopped_before_impact";
    case MOLE_END_REST: return "rest";
    case MOLE_END_TMAX: return "t_max";
    }
    return "unknown";
}

void mole_stroke_init(MoleStroke* s, MoleEngine engine)
{
    /* everything but the event array, which is filled up to event_count (4 KiB a stroke
     * saved in sweeps) */
    memset(s, 0, offsetof(MoleStroke, events));
    s->steps = 0;
    s->engine = engine;
    s->first_impact = NAN;
    s->settle_time = NAN;
    s->settle_bound = false;
    s->impacts_fast = 0;
    s->impact_records = 0;
    memset(&s->energy, 0, sizeof s->energy);
    /* the end state is NAN until the engine reports it (a drive checks that it did) */
    for (int i = 0; i < 3; i++)
        s->x_end[i] = s->v_end[i] = NAN;
    s->soil_end = (MoleSoilState){NAN, NAN};
}

void mole_stroke_add_event(MoleStroke* s, double t, MoleEventKind kind)
{
    if (s->event_count < MOLE_EVENTS_MAX)
        s->events[s->event_count++] = (MoleEvent){t, kind};
    else
        s->events_dropped++;
}

void mole_stroke_add_impact(MoleStroke* s, double t, MoleContact c, double closing,
                            double impulse)
{
    static const MoleEventKind kind[MOLE_CONTACT_COUNT] = {MOLE_EV_IMPACT, MOLE_EV_IMPACT_HS,
                                                           MOLE_EV_IMPACT_PLUG};
    mole_stroke_add_event(s, t, kind[c]);
    s->impacts++;
    if (closing > MOLE_FAST_IMPACT)
        s->impacts_fast++;
    if (s->impact_records < MOLE_IMPACTS_MAX)
        s->impact_list[s->impact_records++] = (MoleImpact){t, c, closing, impulse};
}

void mole_settle_note(MoleSettleHistory* h, double t, double x2)
{
    h->t[h->count % MOLE_SETTLE_HISTORY] = t;
    h->x[h->count % MOLE_SETTLE_HISTORY] = x2;
    h->count++;
}

void mole_settle_finish(const MoleSettleHistory* h, double S, MoleStroke* s)
{
    long n = h->count < MOLE_SETTLE_HISTORY ? h->count : MOLE_SETTLE_HISTORY;
    double t = NAN;
    long i = 0;
    for (; i < n; i++) {
        long k = (h->count - 1 - i) % MOLE_SETTLE_HISTORY;
        if (fabs(h->x[k] - S) > MOLE_SETTLE_BAND)
            break;
        t = h->t[k];
    }
    s->settle_time = i == 0 ? s->t_end : t;
    s->settle_bound = i == n && h->count > MOLE_SETTLE_HISTORY;
}

/* the springs' energy with x0 - x2 = u and x1 - x0 = r */
static double springs_at(const MoleParams* p, double u, double r)
{
    double sc = fmax(p->preload - r, 0.0);
    return 0.5 * p->k0 * u * u + 0.5 * p->k1 * sc * sc;
}

/* the interval of z where q(z) = k0/2 (z - a)^2 + k1/2 (z - b)_+^2 - w (z - inside) <= E
 * (q convex, `inside` a point of it; w a constant force along z, gravity's), each end by
 * bisection (200 halvings: to rounding), the outer side kept */
static void level_interval(double k0, double a, double k1, double b, double w, double E,
                           double inside, double* lo, double* hi)
{
    double span = sqrt(2.0 * E / k0) + fabs(inside - a) + 1e-300;
    if (w != 0)
        span += 2.0 * fabs(w) / k0; /* the parabola's vertex moves by w / k0 */
    for (int side = 0; side < 2; side++) {
        double in = inside, outp = side ? inside + span : inside - span;
        for (int it = 0; it < 200; it++) {
            double m = 0.5 * (in + outp);
            double sc = fmax(m - b, 0.0);
            if (0.5 * k0 * (m - a) * (m - a) + 0.5 * k1 * sc * sc - w * (m - inside) <= E)
                in = m;
            else
                outp = m;
        }
        if (side)
            *hi = outp;
        else
            *lo = outp;
    }
}

/* the full stroke's end: the housing is stuck; can it provably never slip again? While it
 * holds, the bodies not in its group form a conservative or dissipative system (contacts
 * with e <= 1 and dashpots only lose energy), so their energy E (kinetic plus both springs)
 * bounds every configuration they reach. The housing cannot slip again if (1) no contact
 * with it can close: each needs at least the springs' energy at its closing configuration,
 * minimised over the free coordinates, and (2) the largest force on the housing's group over
 * {V <= E} is below the static limit. With a soil, gravity along the axis adds a linear
 * potential on the free bodies (their work from here to a configuration counts against its
 * barrier) and the group's constant forces (its own weight along the axis, the tip's spring,
 * fixed while it holds) add to the spring force; a free hammer under gravity falls onto the
 * anvil: no proof then. */
bool mole_rest_proven(const MoleParams* p, const double y[6], const MoleRestLoads* r)
{
    bool freeb[2] = {!r->supp_on, !r->hammer_on};
    if (!freeb[0] && !freeb[1])
        return true; /* everything rests on the stuck housing: static forces only */
    double ga = r->g_axis;
    if (freeb[1] && ga != 0)
        return false;
    double u0 = y[0] - y[2], sc0 = fmax(p->preload - (y[1] - y[0]), 0.0);
    double E = 0.5 * p->k0 * u0 * u0 + 0.5 * p->k1 * sc0 * sc0;
    for (int b = 0; b < 2; b++)
        if (freeb[b])
            E += 0.5 * (b ? p->M1 : p->M0) * y[3 + b] * y[3 + b];
    double x0 = y[0], x1 = y[1], x2 = y[2];
    if (r->e_rel > 0) {
        /* the springs' least energy over the free coordinates: 0 with both free (the hammer
         * lets k1 go); with the hammer resting, at k0 (z - x2) + k1 (z - b)_+ = 0 */
        double b = x1 - p->preload, vmin = 0.0;
        if (!freeb[1] && x2 > b)
            vmin = 0.5 * p->k0 * p->k1 / (p->k0 + p->k1) * (x2 - b) * (x2 - b);
        E += r->e_rel * fmax(E - vmin, 0.0);
    }
    const double margin = 1.0 - 1e-9; /* rounding of the energies */
    double Fmax;
    if (freeb[0] && freeb[1]) {
        /* anvil: x1 = x2 + G, min over x0 of k0/2 u^2 + k1/2 (c - G + u)_+^2 */
        double d = p->gap - p->preload; /* the k1 term is off for u <= d */
        double vmin = d >= 0 ? 0.0 : 0.5 * p->k0 * p->k1 / (p->k0 + p->k1) * d * d;
        if (!(E < margin * vmin))
            return false;
        /* plug: x0 = x2 - plug_gap; the hammer free (k1 off) */
        if (!(E < margin * 0.5 * p->k0 * p->plug_gap * p->plug_gap))
            return false;
        /* only the brake spring reaches the housing: |k0 u| <= sqrt(2 k0 E), and its dashpot
         * |c0 v0| <= c0 sqrt(2 E / M0), beside the housing's constant forces (a soil's tip;
         * gravity is 0 here) */
        Fmax = sqrt(2.0 * p->k0 * E) + mole_params_dashpot(p, 0) * sqrt(2.0 * E / p->M0) +
               fabs(r->F_group);
    } else if (freeb[0]) {
        /* the hammer rests on the housing: x1 fixed, z = x0 free (w: gravity on it) */
        double w = p->M0 * ga, z_plug = x2 - p->plug_gap;
        if (!(E + w * (z_plug - x0) < margin * springs_at(p, -p->plug_gap, x1 - z_plug)))
            return false; /* the plug */
        double z_hs = x1 + p->hs_gap; /* the suppressor meets the hammer */
        if (!(E + w * (z_hs - x0) < margin * springs_at(p, z_hs - x2, x1 - z_hs)))
            return false;
        /* the force on the group F_group + k0 (z - x2) + k1 (z - (x1 - c))_+ rises with z */
        double lo = x0, hi = x0, b = x1 - p->preload; /* set by level_interval */
        level_interval(p->k0, x2, p->k1, b, w, E, x0, &lo, &hi);
        double Flo = r->F_group + p->k0 * (lo - x2) + p->k1 * fmax(lo - b, 0.0);
        double Fhi = r->F_group + p->k0 * (hi - x2) + p->k1 * fmax(hi - b, 0.0);
        /* the dashpots on the group (v1 = v2 = 0): at most (c0 + c1) |v0| */
        double c01 = mole_params_dashpot(p, 0) + mole_params_dashpot(p, 1);
        Fmax = fmax(fabs(Flo), fabs(Fhi)) + c01 * sqrt(2.0 * E / p->M0);
    } else {
        /* the suppressor rests on the plug: the brake spring, compressed, pushes it off as
         * soon as the force spring lets go, which a free hammer can always do: no proof */
        return false;
    }
    return Fmax < margin * r->fs;
}

bool mole_stroke_hammer_in_model(MoleStopRule stop, const MoleStroke* s, double t)
{
    return stop != MOLE_STOP_PAPER || s->impacts == 0 || !(t > s->first_impact);
}

MoleTrajectory* mole_traj_create(double sample_dt, double t_max)
{
    if (!(sample_dt > 0) || !(t_max > 0) || t_max / sample_dt > 1e8)
        return NULL;
    MoleTrajectory* tr = calloc(1, sizeof *tr);
    if (!tr)
        return NULL;
    tr->sample_dt = sample_dt;
    tr->capacity = (size_t)(t_max / sample_dt) + 2;
    tr->t = malloc(tr->capacity * sizeof(double));
    bool ok = tr->t != NULL;
    for (int i = 0; i < 3; i++) {
        tr->x[i] = malloc(tr->capacity * sizeof(double));
        tr->v[i] = malloc(tr->capacity * sizeof(double));
        ok = ok && tr->x[i] && tr->v[i];
    }
    if (!ok) {
        mole_traj_destroy(tr);
        return NULL;
    }
    return tr;
}

void mole_traj_destroy(MoleTrajectory* tr)
{
    if (!tr)
        return;
    free(tr->t);
    for (int i = 0; i < 3; i++) {
        free(tr->x[i]);
        free(tr->v[i]);
    }
    for (int i = 0; i < tr->extra_count; i++)
        free(tr->extra[i]);
    free(tr);
}

int mole_traj_add_column(MoleTrajectory* tr, const char* name, double scale)
{
    if (tr->count > 0 || tr->extra_count >= MOLE_TRAJ_MAX_EXTRA)
        return -1;
    double* col = calloc(tr->capacity, sizeof(double));
    if (!col)
        return -1;
    int i = tr->extra_count++;
    tr->extra_name[i] = name;
    tr->extra_scale[i] = scale;
    tr->extra[i] = col;
    return i;
}

double mole_traj_next_time(const MoleTrajectory* tr)
{
    return (double)(tr->count + tr->dropped) * tr->sample_dt;
}

void mole_traj_push(MoleTrajectory* tr, double t, const double y[6], const double* extra)
{
    if (tr->count >= tr->capacity) {
        tr->dropped++;
        return;
    }
    size_t i = tr->count++;
    tr->t[i] = t;
    for (int b = 0; b < 3; b++) {
        tr->x[b][i] = y[b];
        tr->v[b][i] = y[3 + b];
    }
    for (int c = 0; c < tr->extra_count; c++)
        tr->extra[c][i] = extra ? extra[c] : 0.0;
}

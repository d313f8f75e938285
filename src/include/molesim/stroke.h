/* molesim/stroke.h: the outcome of one stroke (events, end, the paper's measures) that every
 * engine fills in the same way, and the sampled trajectory recorder. SI units. */
#ifndef MOLESIM_STROKE_H
#define MOLESIM_STROKE_H

#include <stdbool.h>
#include <stddef.h>

#include "molesim/params.h"
#include "molesim/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum MoleEngine {
    MOLE_ENGINE_ANALYTIC = 0, /* exact, event by event */
    MOLE_ENGINE_RK45 = 1,     /* Dormand-Prince 5(4) */
    MOLE_ENGINE_ODE = 2,      /* contact-detailed rigid bodies in ODE */
    MOLE_ENGINE_COUNT
} MoleEngine;

/* "analytic", "rk45", "ode"; "unknown" outside the enum; static strings */
MOLE_API const char* mole_engine_name(MoleEngine engine);
/* the engine named name; false (engine untouched) for an unknown name */
MOLE_API bool mole_engine_parse(const char* name, MoleEngine* engine);

typedef enum MoleEventKind {
    MOLE_EV_RELEASE = 0,   /* force spring reaches its free length (eq. 1 -> 2) */
    MOLE_EV_SLIP_FORWARD,  /* housing starts sliding forward (spring force exceeds f) */
    MOLE_EV_SLIP_BACKWARD, /* housing starts sliding backward (recoil) */
    MOLE_EV_STOP,          /* housing velocity reaches zero */
    MOLE_EV_IMPACT,        /* hammer meets the anvil (eq. 4) */
    MOLE_EV_STICK,         /* housing stops and friction holds it */
    MOLE_EV_REST,          /* everything at rest (full stroke) */
    MOLE_EV_ENGAGE,        /* force spring re-engages (full stroke) */
    MOLE_EV_IMPACT_HS,     /* hammer meets the suppressor at the force spring's solid length */
    MOLE_EV_IMPACT_PLUG,   /* suppressor meets the rear plug */
    MOLE_EV_RESTING,       /* a contact becomes resting: the two bodies move as one */
    MOLE_EV_SEPARATE,      /* a resting contact's force turns tensile: the bodies part */
    MOLE_EV_KIND_COUNT
} MoleEventKind;

/* the CSV/JSON name of an event kind ("release", "slip_forward", ...); static */
MOLE_API const char* mole_event_name(MoleEventKind kind);

typedef enum MoleEnd {
    MOLE_END_NONE = 0,      /* still running (never in a returned stroke) */
    MOLE_END_STOPPED,       /* paper rule: housing stopped after the impact (finished) */
    MOLE_END_STOPPED_EARLY, /* housing slid and stopped before any impact (situations 3, 7) */
    MOLE_END_REST,          /* full stroke: everything at rest */
    MOLE_END_TMAX,          /* t_max reached first */
} MoleEnd;

/* the CSV/JSON name of an end ("stopped", "stopped_before_impact", ...); static */
MOLE_API const char* mole_end_name(MoleEnd end);

typedef struct MoleEvent {
    double t; /* s */
    MoleEventKind kind;
} MoleEvent;

#define MOLE_EVENTS_MAX 256
#define MOLE_IMPACTS_MAX 256

/* the internal contacts of the full stroke */
typedef enum MoleContact {
    MOLE_CONTACT_ANVIL = 0,  /* hammer M1 - housing M2 at the anvil, restitution e */
    MOLE_CONTACT_SUPPRESSOR, /* hammer M1 - suppressor M0 at the force spring's solid length */
    MOLE_CONTACT_PLUG,       /* suppressor M0 - housing M2 at the rear plug */
    MOLE_CONTACT_COUNT
} MoleContact;

/* "hammer-anvil", "hammer-suppressor", "suppressor-plug"; "unknown" outside; static */
MOLE_API const char* mole_contact_name(MoleContact c);

/* one impact of the full stroke: a Newton impulse with restitution */
typedef struct MoleImpact {
    double t; /* s */
    MoleContact contact;
    double closing; /* m/s, approach speed before the impact, > 0 */
    double impulse; /* N s, on the contact's two bodies, > 0 */
} MoleImpact;

/* the stroke's energy ledger, J: stored + initial + gravity = kinetic + spring + friction +
 * impact + damping + tip + tip_elastic at every event. The soil's terms are 0 without a soil
 * and initial is 0 from the paper's release at rest. */
typedef struct MoleEnergy {
    double stored;   /* k1 c^2 / 2, the force spring at release */
    double kinetic;  /* at the end */
    double spring;   /* at the end, both springs */
    double friction; /* work of the housing's sliding friction (with the soil's shaft) */
    double impact;   /* lost in impacts and resting contacts */
    double residual; /* largest |ledger sum - inputs| / inputs (inputs: stored + initial +
                        |gravity|) */
    double damping;  /* work of the dashpots c0, c1 and the soil's Smith damping (the
                        integral of v^T C v) */
    double initial;     /* a start state's kinetic, brake-spring and tip energy */
    double gravity;     /* work of gravity along the axis (soil: g sin(theta)) */
    double tip;         /* plastic work of the tip resistance (the soil's set) */
    double tip_elastic; /* at the end, in the tip's quake spring */
    /* the ode engine's full stroke: residual beyond MOLE_LEDGER_WARN_REL (its leapfrog's
     * drift is about 1e-4 on Table 2's strokes); beyond MOLE_LEDGER_FAIL_REL the stroke fails */
    bool warning;
} MoleEnergy;

/* relative bounds on the ode engine's full-stroke ledger residual (issue 9) */
#define MOLE_LEDGER_WARN_REL 1e-2
#define MOLE_LEDGER_FAIL_REL 5e-2

/* m/s: in the full stroke a rebound slower than this makes the contact resting (plastic):
 * it would rise by v^2 / (2 a), nanometres at the accelerations of Table 2 (issue 9) */
#define MOLE_REST_SPEED 1e-4
/* m/s: impacts closing faster than this are counted in impacts_fast (issue 9's cross-checks) */
#define MOLE_FAST_IMPACT 1e-2

/* m, the band of the full stroke's settle time: 1 um, far below a measured advance */
#define MOLE_SETTLE_BAND 1e-6

/* where a stroke starts when it does not start from the paper's release at rest (a drive's
 * strokes, issue 10): the hammer latched onto the cocked suppressor (x1 - x0 as at release,
 * the force spring compressed by c), the suppressor `brake` off its brake spring's rest
 * place, every body with its own velocity, and the soil's state. Displacements x of the
 * stroke are measured from this start, the housing's x2 = 0 at soil.depth. */
typedef struct MoleStrokeStart {
    double brake;   /* m, x0 - x2 at release (0: the brake spring relaxed) */
    double v[3];    /* m/s, velocities of M0, M1, M2 at release (v1 = v0: latched) */
    MoleSoilState soil;
} MoleStrokeStart;

/* one stroke's result; caller storage (about 12 KiB), filled by an engine */
typedef struct MoleStroke {
    MoleEngine engine;
    bool finished;       /* the paper's three phases completed */
    MoleEnd end;
    double displacement; /* m, S: housing position at the end */
    double max_backward; /* m, most negative housing position before the first impact, <= 0 */
    double first_impact; /* s, NAN when there was no impact */
    double housing_vmax; /* m/s, largest housing speed after the first impact, 0 without */
    double t_end;        /* s */
    int impacts;
    int event_count;    /* events stored (the first MOLE_EVENTS_MAX) */
    int events_dropped; /* events beyond MOLE_EVENTS_MAX, counted but not stored */
    /* a drive's measures of the stroke (issue 10), both rules; the ODE engine fills x2_max
     * and x2_min from its steps */
    double x2_max;       /* m, largest housing displacement over the stroke, >= 0 */
    double x2_min;       /* m, smallest housing displacement over the stroke (the deepest
                            recoil, after the impact too), <= 0 */
    double impact_speed; /* m/s, closing speed of the first hammer-anvil impact; 0 without */
    double impact_ke;    /* J, the housing's kinetic energy M2 v2^2 / 2 just after that
                            impact's impulse; 0 without */
    double peak_tip;     /* N, the largest tip force of the soil (its spring or plastic part;
                            Smith damping not included); 0 without a soil */
    MoleEvent events[MOLE_EVENTS_MAX];
    long steps; /* integrator steps or root-finder iterations (diagnostic) */
    /* the full stroke only (MOLE_STOP_REST on analytic and rk45; zero or NAN otherwise) */
    double settle_time; /* s, x2 stays within MOLE_SETTLE_BAND of S from here on; NAN unknown */
    bool settle_bound;  /* settle_time is only an upper bound (older history not kept) */
    int impacts_fast;   /* impacts closing faster than 1 cm/s */
    int impact_records; /* entries in impact_list (the first MOLE_IMPACTS_MAX) */
    MoleEnergy energy;
    MoleImpact impact_list[MOLE_IMPACTS_MAX];
    /* the state at t_end, for the next stroke of a drive: positions and velocities of M0, M1,
     * M2 (measured as x in this stroke) and the soil's (soil.depth = start depth + x2);
     * NAN where the engine did not report them */
    double x_end[3], v_end[3];
    MoleSoilState soil_end;
} MoleStroke;

/* clears s for a new stroke of engine (first_impact NAN, no events) */
MOLE_API void mole_stroke_init(MoleStroke* s, MoleEngine engine);
/* appends an event (counted in events_dropped beyond MOLE_EVENTS_MAX) */
MOLE_API void mole_stroke_add_event(MoleStroke* s, double t, MoleEventKind kind);
/* the full stroke's impact at contact c: its event, the count (impacts_fast above
 * MOLE_FAST_IMPACT) and an impact_list entry (the first MOLE_IMPACTS_MAX) */
MOLE_API void mole_stroke_add_impact(MoleStroke* s, double t, MoleContact c, double closing,
                                     double impulse);

/* the full stroke's settle time, from the housing's turning points (stops and impacts): the
 * last MOLE_SETTLE_HISTORY of them are kept; settle_time is the first of the last run of
 * points all within MOLE_SETTLE_BAND of S (settle_bound when older ones were dropped) */
#define MOLE_SETTLE_HISTORY 1024
typedef struct MoleSettleHistory {
    double t[MOLE_SETTLE_HISTORY], x[MOLE_SETTLE_HISTORY]; /* s, m (x2) */
    long count;
} MoleSettleHistory;
MOLE_API void mole_settle_note(MoleSettleHistory* h, double t, double x2);
/* sets s->settle_time and s->settle_bound for the final S (m) at s->t_end */
MOLE_API void mole_settle_finish(const MoleSettleHistory* h, double S, MoleStroke* s);

/* what the full stroke's rest proof needs beside the params and the state */
typedef struct MoleRestLoads {
    bool hammer_on; /* the hammer rests on the anvil (moves with the housing) */
    bool supp_on;   /* the suppressor rests on the plug */
    double fs;      /* N, the static limit holding the housing (friction, a soil's shaft) */
    double g_axis;  /* m/s^2, gravity along the axis on the free bodies (a soil's); 0 without */
    double F_group; /* N, the forces on the housing's group beside the springs and dashpots,
                       constant while it holds (its weight along the axis, the soil tip's
                       spring); 0 without a soil */
    double e_rel;   /* how well the engine knows the free bodies' energy, relative to its
                       part above their springs' minimum (an ODE step's resolution; 0 exact):
                       the proof holds for that much more energy */
} MoleRestLoads;

/* the full stroke's end (README "The full stroke"): with the housing stuck, held up to the
 * static limit r->fs, can it provably never slip again? y = x0 x1 x2 v0 v1 v2 (m, m/s).
 * Energy barriers (gravity's linear potential included) against every contact that could
 * strike the housing, and the largest force on it (springs, the dashpots' bounds, r->F_group)
 * below fs. Both the exact and the ODE engine end their full strokes by it. */
MOLE_API bool mole_rest_proven(const MoleParams* p, const double y[6], const MoleRestLoads* r);

/* the paper's rule takes the hammer and the force spring out of the model at the first
 * impact (seed eq. 5): true when, under rule stop, the hammer still belongs to the model of
 * stroke s at time t (s). The full stroke keeps it throughout. */
MOLE_API bool mole_stroke_hammer_in_model(MoleStopRule stop, const MoleStroke* s, double t);

/* ---- sampled trajectory ------------------------------------------------------------------ */

#define MOLE_TRAJ_MAX_EXTRA 8

/* a trajectory sampled at a fixed rate, as columns (structure of arrays). The standard
 * columns are t and the positions and velocities of M0, M1, M2; an engine may add extra
 * columns (named with their unit, scaled at output). Capacity is fixed at creation so the
 * step loop never allocates; samples beyond it are counted in `dropped`. */
typedef struct MoleTrajectory {
    double sample_dt; /* s */
    size_t count, capacity, dropped;
    double* t;    /* s [capacity] */
    double* x[3]; /* m [capacity] for M0, M1, M2 */
    double* v[3]; /* m/s [capacity] */
    int extra_count;
    const char* extra_name[MOLE_TRAJ_MAX_EXTRA]; /* CSV column name with unit, static string */
    double extra_scale[MOLE_TRAJ_MAX_EXTRA];     /* SI -> printed unit */
    double* extra[MOLE_TRAJ_MAX_EXTRA];          /* [capacity] */
} MoleTrajectory;

/* a recorder with room for t_max / sample_dt + 2 samples, owned by the caller (destroy it);
 * NULL on bad arguments (non-positive or non-finite) or out of memory */
MOLE_API MoleTrajectory* mole_traj_create(double sample_dt, double t_max);
/* frees traj; NULL is a no-op */
MOLE_API void mole_traj_destroy(MoleTrajectory* traj);
/* adds a named extra column before the first sample (name is not copied: static storage);
 * returns its index, or -1 when full or after the first sample */
MOLE_API int mole_traj_add_column(MoleTrajectory* traj, const char* name, double scale);
/* the time of the next sample due: count * sample_dt */
MOLE_API double mole_traj_next_time(const MoleTrajectory* traj);
/* appends one sample: y = x0 x1 x2 v0 v1 v2 (SI). Nullable: extra (then zeros) */
MOLE_API void mole_traj_push(MoleTrajectory* traj, double t, const double y[6],
                             const double* extra);

#ifdef __cplusplus
}
#endif

#endif

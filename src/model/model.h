/* model: the penetrator's parameters (paper section 2, design.md 1), their presets and
 * validation, the regolith resistance law, and the result of one stroke (events, outcome,
 * sampled trajectory) that every engine fills in the same way.
 *
 * Conventions: x is the displacement of each body from its position at release, forward
 * (penetration direction) positive; x = v = 0 for every body at t = 0. SI units inside. */
#ifndef MOLE_MODEL_H
#define MOLE_MODEL_H

#include "core/core.h"

/* ---- parameters ------------------------------------------------------------------------ */

typedef enum MoleStopRule {
    MOLE_STOP_PAPER = 0, /* seed section 2.4: end at the first zero of the housing velocity
                            after the first impact; a stop before the impact is unfinished */
    MOLE_STOP_REST = 1,  /* full stroke: rebounds and repeated impacts until all rest */
} MoleStopRule;

#define MOLE_RESIST_MAX 64

/* regolith resistance N as a function of the housing's depth (its forward displacement
 * x2): piecewise linear through the points, constant beyond the ends. count == 0 means the
 * constant MoleParams.N. */
typedef struct MoleResistance {
    int count;
    double depth[MOLE_RESIST_MAX]; /* m, strictly increasing */
    double force[MOLE_RESIST_MAX]; /* N, >= 0 */
} MoleResistance;

typedef struct MoleParams {
    double M0;      /* kg, suppressor */
    double M1;      /* kg, hammer */
    double M2;      /* kg, housing */
    double k0;      /* N/m, brake spring between suppressor and housing, two-sided */
    double k1;      /* N/m, force spring between hammer and suppressor, compression only */
    double preload; /* m, c: force-spring compression at release (free length at x1-x0 = c) */
    double gap;     /* m, G: hammer travel relative to the housing until it meets the anvil */
    double mu;      /* mu_k, kinetic friction coefficient of the housing, >= 0 */
    double mu_s;    /* static friction coefficient (ODE engine), >= mu */
    double N;       /* N, regolith resistance (seed eq. 1: adds mu_k N to the friction) */
    double g;       /* m/s^2, gravity */
    double e;       /* coefficient of restitution of the hammer-anvil impact, 0..1 */
    double t_max;   /* s, simulated-time limit of one stroke */
    MoleStopRule stop;
    MoleResistance resistance;
} MoleParams;

/* the `paper` preset: the sweep's fixed values (mu_k 0.15, g 9.8, N 0, c = G = 20 mm) with
 * the masses and stiffnesses of the Table 3 maximum (M0 0.1, M1 1.1, M2 0.3 kg; k0 1.5,
 * k1 8.5 N/mm). scenes/paper.yaml holds the same numbers with their sources. */
MoleParams mole_params_paper(void);

/* checks every field; on failure err says which field, its value and what to fix */
MoleStatus mole_params_validate(const MoleParams* p, MoleError* err);

/* sets one parameter from text, in the units of design.md section 4 (kg, N/mm, mm, N,
 * m/s^2, s; `stop` takes paper|rest). Unknown keys, malformed or out-of-range numbers are
 * MOLE_ERR_INVALID with a message naming the key (without file or line: callers add them). */
MoleStatus mole_params_set(MoleParams* p, const char* key, const char* text, MoleError* err);

/* reads one parameter back in edge units (same keys as mole_params_set); false if unknown */
bool mole_params_get(const MoleParams* p, const char* key, double* value);

/* the keys mole_params_set accepts, in a stable order, NULL-terminated; and their units */
extern const char* const MOLE_PARAM_KEYS[];
const char* mole_params_unit(const char* key);

/* seed eq. (1): f = mu_k g (M0 + M1 + M2) + mu_k N, with N the resistance at depth x2 */
double mole_params_friction(const MoleParams* p, double x2);
double mole_resistance_at(const MoleParams* p, double x2); /* N at housing depth x2 (m) */

/* ---- geometry of the HIT-1 testbed (seed Table 1) -------------------------------------- */

/* body sizes and the layout along the axis; used by the ODE engine (geoms) and the renderer.
 * The paper gives the outer sizes only; the wall, anvil, plug and spring lengths are ours. */
typedef struct MoleGeometry {
    double housing_length;       /* m, 400 mm steel tube (Table 1) */
    double housing_radius;       /* m, outer, 40 mm diameter */
    double housing_inner_radius; /* m, 17 mm: a 3 mm wall (our choice) */
    double anvil_thickness;      /* m, disc at the front inside the tube (our choice) */
    double plug_thickness;       /* m, rear plug holding the brake spring (our choice) */
    double suppressor_length;    /* m, 70 mm (Table 1) */
    double suppressor_radius;    /* m, 33 mm diameter */
    double hammer_length;        /* m, 80 mm (Table 1) */
    double hammer_radius;        /* m, 33 mm diameter */
    double force_spring_length;  /* m, compressed length at release (our choice) */
} MoleGeometry;

MoleGeometry mole_geometry_hit1(void);

/* centres of M0, M1, M2 along the axis at release, m, with the housing's centre at 0:
 * the anvil's rear face is at housing_length/2 - anvil_thickness, the hammer's front face
 * `gap` behind it, the force spring (compressed) behind the hammer, then the suppressor, then
 * the brake spring (relaxed) down to the rear plug. Returns false (err set) when the layout
 * does not fit in the tube (gap or springs too long for 400 mm). */
bool mole_geometry_layout(const MoleGeometry* g, const MoleParams* p, double centre[3],
                          MoleError* err);

/* ---- engines and the outcome of one stroke ---------------------------------------------- */

typedef enum MoleEngine {
    MOLE_ENGINE_ANALYTIC = 0, /* exact, event by event */
    MOLE_ENGINE_RK45 = 1,     /* Dormand-Prince 5(4) */
    MOLE_ENGINE_ODE = 2,      /* contact-detailed rigid bodies in ODE */
    MOLE_ENGINE_COUNT
} MoleEngine;

const char* mole_engine_name(MoleEngine engine);
bool mole_engine_parse(const char* name, MoleEngine* engine);

typedef enum MoleEventKind {
    MOLE_EV_RELEASE = 0,   /* force spring reaches its free length (eq. 1 -> 2) */
    MOLE_EV_SLIP_FORWARD,  /* housing starts sliding forward (spring force exceeds f) */
    MOLE_EV_SLIP_BACKWARD, /* housing starts sliding backward (recoil) */
    MOLE_EV_STOP,          /* housing velocity reaches zero */
    MOLE_EV_IMPACT,        /* hammer meets the anvil (eq. 4) */
    MOLE_EV_STICK,         /* housing stops and friction holds it */
    MOLE_EV_REST,          /* everything at rest (full stroke) */
    MOLE_EV_KIND_COUNT
} MoleEventKind;

const char* mole_event_name(MoleEventKind kind);

typedef enum MoleEnd {
    MOLE_END_NONE = 0,          /* still running (never in a returned stroke) */
    MOLE_END_STOPPED,           /* paper rule: housing stopped after the impact (finished) */
    MOLE_END_STOPPED_EARLY,     /* housing slid and stopped before any impact (situations 3, 7) */
    MOLE_END_REST,              /* full stroke: everything at rest */
    MOLE_END_TMAX,              /* t_max reached first */
} MoleEnd;

const char* mole_end_name(MoleEnd end);

typedef struct MoleEvent {
    double t;           /* s */
    MoleEventKind kind;
} MoleEvent;

#define MOLE_EVENTS_MAX 256

typedef struct MoleStroke {
    MoleEngine engine;
    bool finished;        /* the paper's three phases completed */
    MoleEnd end;
    double displacement;  /* m, S: housing position at the end */
    double max_backward;  /* m, most negative housing position before the first impact, <= 0 */
    double first_impact;  /* s, NAN when there was no impact */
    double housing_vmax;  /* m/s, largest housing speed after the first impact, 0 without */
    double t_end;         /* s */
    int impacts;
    int event_count;      /* events stored (the first MOLE_EVENTS_MAX) */
    int events_dropped;   /* events beyond MOLE_EVENTS_MAX, counted but not stored */
    MoleEvent events[MOLE_EVENTS_MAX];
    long steps;           /* integrator steps or root-finder iterations (diagnostic) */
} MoleStroke;

void mole_stroke_init(MoleStroke* s, MoleEngine engine);
void mole_stroke_add_event(MoleStroke* s, double t, MoleEventKind kind);

/* ---- sampled trajectory ------------------------------------------------------------------ */

#define MOLE_TRAJ_MAX_EXTRA 8

/* a trajectory sampled at a fixed rate, as columns (structure of arrays). The standard
 * columns are t and the positions and velocities of M0, M1, M2; an engine may add extra
 * columns (named with their unit, scaled at output). Capacity is fixed at creation so the
 * step loop never allocates; samples beyond it are counted in `dropped`. */
typedef struct MoleTrajectory {
    double sample_dt; /* s */
    size_t count, capacity, dropped;
    double* t;        /* s [capacity] */
    double* x[3];     /* m [capacity] for M0, M1, M2 */
    double* v[3];     /* m/s [capacity] */
    int extra_count;
    const char* extra_name[MOLE_TRAJ_MAX_EXTRA]; /* CSV column name with unit, static string */
    double extra_scale[MOLE_TRAJ_MAX_EXTRA];     /* SI -> printed unit */
    double* extra[MOLE_TRAJ_MAX_EXTRA];          /* [capacity] */
} MoleTrajectory;

/* room for t_max / sample_dt + 2 samples; NULL on bad arguments or out of memory */
MoleTrajectory* mole_traj_create(double sample_dt, double t_max);
void mole_traj_destroy(MoleTrajectory* traj);
/* adds a named extra column before the first sample; returns its index or -1 */
int mole_traj_add_column(MoleTrajectory* traj, const char* name, double scale);
/* the time of the next sample due: count * sample_dt */
double mole_traj_next_time(const MoleTrajectory* traj);
/* appends one sample: y = x0 x1 x2 v0 v1 v2 (SI); extra may be NULL */
void mole_traj_push(MoleTrajectory* traj, double t, const double y[6], const double* extra);

/* ---- the engine interface ---------------------------------------------------------------- */

typedef struct MoleRunOptions {
    double dt;           /* s, fixed step of the ODE engine; 0 = the engine's default */
    double rtol, atol;   /* rk45 tolerances; 0 = defaults (1e-10, 1e-13 m) */
    MoleTrajectory* traj; /* optional recorder, not owned */
} MoleRunOptions;

/* every engine has this shape: runs one stroke of p (already validated) into out.
 * Returns MOLE_OK when the stroke ended by its rule (finished or not), MOLE_ERR_LIMIT when
 * t_max was reached, MOLE_ERR_DIVERGED on numerical failure, MOLE_ERR_UNSUPPORTED for a
 * stop rule the engine does not have; err says why. */
typedef MoleStatus (*MoleEngineFn)(const MoleParams* p, const MoleRunOptions* opt,
                                   MoleStroke* out, MoleError* err);

#endif

/* sim internals: the ODE scene of one stroke and its single step, shared by the stroke driver
 * (run.c) and the physics tests, which drive single components on purpose. */
#ifndef MOLE_SIM_INTERNAL_H
#define MOLE_SIM_INTERNAL_H

#include <ode/ode.h>

#include "sim.h"

/* body indices, in the order of the state vector y = x0 x1 x2 v0 v1 v2 */
enum { B_SUPP = 0, B_HAMMER = 1, B_HOUSING = 2 };
/* the full stroke's inner contacts: hammer-suppressor (hs_gap, e_hs), suppressor-plug */
enum { INNER_HS = 0, INNER_PLUG = 1 };

#define BAR_CONTACTS_MAX 4   /* a lying cylinder on a box: ODE returns 2 (one per end) */
#define ANVIL_CONTACTS_MAX 8 /* coaxial faces: ODE returns a ring of 8 */
#define SIM_PAIRS_MAX 4      /* collidable geom pairs: tube-bar and hammer-anvil */

/* surface layer and push-out cap (design.md 6: without them resting contacts launch bodies) */
#define SIM_SURFACE_LAYER 1e-6   /* m */
#define SIM_MAX_CORRECT_VEL 1e-3 /* m/s */
/* the step that lands on an impact aims at this overlap, inside the surface layer so ERP
 * does not push the bodies apart (that would add energy) */
#define SIM_LAND_DEPTH 2e-7 /* m */
/* the impulse sub-step of an impact: short enough that forces other than the contact give
 * no impulse in it (2.2 N of friction: 2e-7 N s against 1 N s of impact) */
#define SIM_IMPACT_STEP 1e-7 /* s */
/* below this speed (m/s) the housing counts as stuck: the stick rows leave ~1e-9 m/s */
#define SIM_V_STUCK 1e-6

/* what one step saw, for the driver's event logic */
typedef struct OdeStepInfo {
    double h;             /* s, the step taken */
    bool anvil_contact;   /* hammer and anvil overlapped at the start of the step */
    double anvil_depth;   /* m, their overlap then */
    double anvil_impulse; /* N s, impulse of the anvil contact on the housing along +x */
    double impact_loss;   /* J, kinetic energy the bounce took (e < 1) in an impulse step */
    double friction_work; /* J, work done on the housing by bar friction and regolith (<= 0) */
    double damping_work;  /* J, work of the dashpots c0, c1 in the step (>= 0) */
    double bar_depth;     /* m, deepest housing-bar contact */
    bool housing_stopped; /* the step was cut to end where the housing stops (after an impact;
                             in the full stroke at every stop) */
    bool impulse;         /* the step was an impact's impulse sub-step (h = 0) */
    int impulse_contact;  /* its contact (MoleContact), -1 without */
    double tau;           /* s, an inner impulse's touch was this long before the step */
    double closing;       /* m/s, the impulse sub-step's approach speed at the touch */
    bool resting;         /* full stroke: that impact was plastic (rebound < MOLE_REST_SPEED) */
    /* full stroke: the inner contacts (INNER_HS, INNER_PLUG) closing in this step */
    bool inner_impact[2];
    bool inner_closed[2];    /* the contact was closed in this step */
    double inner_closing[2]; /* m/s */
    double inner_impulse[2]; /* N s, on every closed one */
    bool inner_resting[2];
    /* full stroke, a step landed on a stop: the bodies' velocities now are the state's at the
     * step's end (leapfrog restarts from them with a half kick), and u_mean their means over
     * the step, which the driver reads steps by */
    bool v_end_exact;
    double u_mean[3];
} OdeStepInfo;

typedef struct OdeSim {
    MoleParams p;
    MoleGeometry geo;
    bool naive;
    dWorldID world;
    /* the geom pairs whose category and collide bits match (no ODE space: collide() tests
     * them directly, by ODE's own rule) */
    dGeomID pair[SIM_PAIRS_MAX][2];
    int pair_count;
    dJointGroupID contact_group;
    dThreadingImplementationID threading;
    bool abandoned; /* a step ODE failed inside (trap.c): its threading cannot be freed */
    dBodyID body[3];
    dGeomID bar, tube, anvil, plug, supp_geom, hammer_geom;
    double bar_length, bar_x; /* m, the bar's length and where its centre is now */
    double bar_cfm;           /* m/N, CFM of the housing-bar contacts */
    dJointID slider[2]; /* suppressor and hammer on the housing's axis */
    dJointID motor;     /* regolith: world linear motor on the housing, NULL when N = 0 */
    /* contacts found by the collision pass in this step (joints are made from them once the
     * step's length is known), with the joints' force feedback */
    int bar_count;
    dContactGeom bar_geom[BAR_CONTACTS_MAX];
    dJointFeedback bar_fb[BAR_CONTACTS_MAX];
    double bar_depth;
    bool anvil_found;
    dContactGeom anvil_geom;
    dJointFeedback anvil_fb;
    dJointFeedback motor_fb;
    double anvil_depth;
    bool anvil_prev;    /* a hammer-anvil contact in the previous step */
    bool after_impulse; /* the previous step was an impact's impulse sub-step */
    bool full;          /* the full stroke (--stop rest, not naive): steps land on every stop */
    double anvil_bounce; /* restitution of this step's hammer-anvil contact */
    /* full stroke: the hammer-suppressor and suppressor-plug contacts, from the gaps of the
     * parameters (hs_gap, plug_gap), not the geoms: closed (gap <= 0) in this step and the
     * last, and their joints' feedback */
    bool inner_on[2], inner_prev[2];
    dJointFeedback inner_fb[2];
    /* state kept between steps */
    double x_start[3];   /* m, world x of each body at release */
    double rel_start[2]; /* m, axis offset of suppressor and hammer from the housing at release */
    double t;            /* s */
    double h_prev;       /* s, previous step (0 before the first: the half kick) */
    double damping_power; /* W, the dashpots' v^T C v in this step's kick (0 undamped) */
    bool damped;          /* some dashpot: c0, c1 or a soil's Smith damping */
    /* the soil (molesim/soil.h), held for the stroke: its forces at the start depth z0,
     * gravity along the axis, the tip soil's plastic surface (in this stroke's x: the tip
     * presses while x2 > tip_surface, by at most the quake) and the tip's plastic work */
    bool soil_on;
    MoleSoilForces soil;
    double soil_z0, quake, g_axis, tip_surface, tip_work;
    bool force_spring_dropped; /* paper rule: dropped at its free length, never re-engages */
    bool hammer_out;           /* paper rule after the impact (seed eq. 5): the hammer has left */
    double hammer_x, hammer_v, hammer_t; /* its world x (m), speed (m/s) and time (s) then */
    /* forces the model does not have, set only through sim_testing.h */
    struct {
        double ext_accel; /* m/s^2 along +x on the housing */
        bool springs_off; /* no spring forces at all */
    } test;
    long contacts;
    long short_steps;
} OdeSim;

/* builds the scene of p at release (housing on the bar, springs at their release lengths);
 * MOLE_ERR_INVALID when the layout does not fit the tube. The caller deinits. */
MoleStatus ode_sim_init(OdeSim* s, const MoleParams* p, bool naive, MoleError* err);
void ode_sim_deinit(OdeSim* s);

/* one step of nominal length h: collision pass, the step landing on an impact (unless
 * naive), spring forces, regolith, dWorldStep. False when ODE failed inside it (its internal
 * error in why): the scene is then only fit for ode_sim_deinit. */
bool ode_sim_step(OdeSim* s, double h, OdeStepInfo* info, char* why, size_t why_size);

/* dInitODE2 + this thread's ODE data + the error handlers of ode_trap_call, and dCloseODE,
 * serialised across threads (trap.c): the only way this module starts and ends ODE */
void ode_open(void);
void ode_close(void);

/* fn(arg) with ODE's error and debug handlers (set by ode_open) turned from abort() into a
 * false return (src/sim/trap.c), the message in why */
bool ode_trap_call(void (*fn)(void*), void* arg, char* why, size_t why_size);

/* a threading implementation left mid-step by a trapped failure: ODE asserts if it is
 * freed, so it is kept (reachable, not leaked) for the process's life */
void ode_trap_keep(dThreadingImplementationID threading);

/* displacements from release along the bar (m) and the bodies' current velocities (m/s).
 * dWorldStep is symplectic Euler: the velocity of a body is its mean over the last step. */
void ode_sim_positions(const OdeSim* s, double x[3]);
void ode_sim_velocities(const OdeSim* s, double u[3]);
void ode_sim_set_velocity(OdeSim* s, int body, double v);

/* seed eq. (5): after the impact M1 and k1 drop out of the model. The hammer leaves the
 * dynamics (its body, slider and geom disabled, so nothing it does afterwards, such as
 * sliding out of the tube on an endless slider and levering the housing, feeds back) and
 * flies on at its speed in the state; its weight stays on the housing, because the paper's
 * friction keeps mu g (M0 + M1 + M2). */
void ode_sim_drop_hammer(OdeSim* s);

/* a drive's start (molesim/stroke.h): suppressor and hammer moved by the brake offset, the
 * bodies' velocities, the soil's state; right after ode_sim_init */
void ode_sim_set_start(OdeSim* s, const MoleStrokeStart* start);
/* N, the net push on the housing along +x that friction must hold while it is stuck: the
 * brake spring k0 (x0 - x2), with a soil also its weight along the axis and the tip's
 * spring (the dashpots are zero on a housing at rest) */
double ode_sim_housing_push(const OdeSim* s, const double x[3]);
/* N, the full stroke's rest proof's F_group (mole_rest_proven): the forces on the stuck
 * housing's group beside the springs, a soil's weight along the axis (the hammer's too when
 * hammer_on) and its tip; 0 without a soil */
double ode_sim_group_load(const OdeSim* s, const double x[3], bool hammer_on);
/* J, the soil's part of the energy budget at x: the tip's spring, the tip's plastic work so
 * far, less gravity's work along the axis since release (0 without a soil) */
double ode_sim_soil_energy(const OdeSim* s, const double x[3]);
/* the soil's terms of the full stroke's ledger at x (molesim/stroke.h MoleEnergy): gravity's
 * work along the axis since release, the tip's plastic work, its spring's energy (0 without) */
void ode_sim_soil_ledger(const OdeSim* s, const double x[3], MoleEnergy* e);

/* spring energy (J) at displacements x: brake spring and force spring (if engaged) */
double ode_sim_spring_energy(const OdeSim* s, const double x[3]);
/* the force-spring compression c - (x1 - x0), m (negative: not engaged) */
double ode_sim_compression(const OdeSim* s, const double x[3]);

/* libccd MPR calls this thread made, defined by ccd_count.c in programs that link it (the
 * executable, the tests); weak, so the library itself runs without (then it is NULL) */
long mole_ode_ccd_count(void) __attribute__((weak));

#endif

/* analytic internals: the regime description shared by the hybrid driver and the two
 * segment solvers (closed form and RK45). Tests include this on purpose. */
#ifndef MOLE_ANALYTIC_INTERNAL_H
#define MOLE_ANALYTIC_INTERNAL_H

#include "analytic.h"

#include <math.h>

/* state vector layout: y = x0 x1 x2 v0 v1 v2 (m, m/s) */
enum { Y_X0 = 0, Y_X1, Y_X2, Y_V0, Y_V1, Y_V2, Y_N };

/* the linear dynamics of one regime: for each active body i,
 * M_i a_i = F_i - sum_j K_ij x_j - sum_j C_ij v_j; inactive bodies (a stuck housing) keep x and have v = 0.
 * Bodies in a resting contact move as one: follow[i] = j + 1 ties body i to body j (same
 * velocity, constant offset; j itself follows nobody and i is active exactly when j is), and
 * the group's acceleration is the sum of its members' forces over the sum of their masses. */
typedef struct Dynamics {
    double mass[3];   /* kg */
    double K[3][3];   /* N/m, symmetric */
    double C[3][3];   /* N s/m, symmetric: dashpots (damping, Smith damping); zero = undamped */
    double F[3];      /* N, constant forcing (spring preload, friction) */
    /* Smith's original tip damping on the housing, -nl_tip (x2 - nl_surface) v2 (N): the one
     * nonlinear force (rk45 only; the closed forms never get it) */
    double nl_tip, nl_surface;
    bool active[3];
    int follow[3];    /* 0: a body of its own; j + 1: tied to body j */
} Dynamics;

/* the body that carries body i's group (i itself when untied) */
static inline int mole_dyn_rep(const Dynamics* d, int i)
{
    return d->follow[i] ? d->follow[i] - 1 : i;
}

/* an event function g(y) = a . y + c; the event fires when g reaches zero from above.
 * An `extremum` event (a speed maximum or minimum) does not end the regime: a solver may
 * note it in SegmentResult.extrema and go on with -g, or return it as a terminal event and
 * let the driver restart the regime (both give the same answer). */
typedef struct EventFn {
    double a[Y_N];
    double c;
    bool extremum;
    /* an extremum event whose driver takes the housing's velocity at every other extremum
     * only (the speed maxima): the first one passed is a minimum, its velocity unneeded
     * (a solver may report NAN there) */
    bool first_unused;
    /* Smith's original tip damping in a force event: g += nl (x2 - nl_surface) v2 (rk45) */
    double nl, nl_surface;
    /* g is zero at the regime's start and physics moves it off (v2 = 0 as the housing starts
     * to slip under a force that crossed f): a solver steps off that zero, never fires on it */
    bool leave_start;
} EventFn;

#define MAX_EVENT_FNS 8
#define MAX_EXTREMA 16

/* what a segment solver reports */
typedef struct SegmentResult {
    int fired;          /* index of the event that fired first, -1 if t_limit came first */
    double t;           /* s, time of the event (or t_limit) */
    double y[Y_N];      /* state there */
    long steps;         /* integrator steps or marcher evaluations */
    double damping;     /* J, the dashpots' work over the segment: the integral of v^T C v */
    int extremum_count; /* extremum events passed on the way, in time order */
    double extremum_v2[MAX_EXTREMA]; /* m/s, the housing's velocity at each (all a driver
                                        takes from an extremum; NAN where the event's
                                        first_unused says it is not needed) */
} SegmentResult;

/* integrates the regime from (t0, y0) until the first event or t_limit, pushing samples
 * due in [t0, t) to traj (may be NULL). Returns MOLE_OK or a failure with err set. */
typedef MoleStatus (*SegmentSolver)(void* ctx, const Dynamics* d, const EventFn* ev, int nev,
                                    double t0, const double y0[Y_N], double t_limit,
                                    MoleTrajectory* traj, SegmentResult* res, MoleError* err);

/* the hybrid driver: regimes, events and transitions of the paper's model; a MOLE_STOP_REST
 * run goes to mole_fullstroke_run */
MoleStatus mole_hybrid_run(const MoleParams* p, SegmentSolver solve, void* ctx,
                           const MoleRunOptions* opt, MoleStroke* out, MoleError* err);

/* the full stroke (fullstroke.c): every contact with restitution, resting contacts, the force
 * spring re-engaging, stick-slip throughout, until the housing provably rests or t_max */
MoleStatus mole_fullstroke_run(const MoleParams* p, SegmentSolver solve, void* ctx,
                               const MoleRunOptions* opt, MoleStroke* out, MoleError* err);

/* ---- the soil in a regime (tip.c) ------------------------------------------------------ */

typedef enum TipMode { TIP_DETACHED = 0, TIP_ELASTIC, TIP_PLASTIC } TipMode;
typedef enum TipEvent { TIP_EV_CONTACT, TIP_EV_QUAKE, TIP_EV_DETACH, TIP_EV_REVERSAL } TipEvent;

/* the soil's part of a stroke: the forces held for it, the tip's regime and its ledger */
typedef struct Tip {
    bool on;            /* a soil (MoleParams.soil.on) */
    MoleSoilForces f;   /* at the start depth */
    double z0;          /* m, the housing's depth at the stroke's start (x2 = 0) */
    double g_axis;      /* m/s^2, g sin(theta): gravity along the axis (0 without a soil) */
    double quake;       /* m */
    bool smith;         /* Smith's original tip damping (nonlinear, rk45 only) */
    TipMode mode;
    double surface;     /* m, the plastic surface p in this stroke's x (not in TIP_PLASTIC) */
    double x2_plastic;  /* m, x2 where the current plastic advance began */
    double work_plastic; /* J, R_tip times the plastic advances finished so far */
} Tip;

/* the start: y from start (NULL: the paper's release at rest, soil state {0, 0}), the soil's
 * forces at the start depth and the tip's regime; MOLE_ERR_INVALID for a start state out of
 * its invariants */
MoleStatus mole_tip_init(const MoleParams* p, const MoleStrokeStart* start, Tip* tip,
                         double y[Y_N], MoleError* err);
/* the tip's regime for a housing about to move in direction dir (+1 forward, -1 back, 0 held):
 * contact when moving forward at the surface, plastic when moving forward at the quake,
 * unloaded when not moving forward, detached when moving back at zero compression */
void mole_tip_normalize(Tip* tip, double y[Y_N], int dir);
/* plastic -> elastic at the housing's stop: the surface stays at x2 - quake */
void mole_tip_unload(Tip* tip, const double y[Y_N]);
/* adds gravity along the axis, the tip's spring or plastic force and the Smith dashpots */
void mole_tip_dynamics(const Tip* tip, const MoleParams* p, Dynamics* d);
/* the tip's event functions (at most 2) into ev and kind while the housing moves (at state y,
 * in direction dir as mole_tip_normalize's); reversal: also v2 = 0 in the plastic regime (a
 * free housing has no stop event of its own) */
int mole_tip_events(const Tip* tip, const double y[Y_N], int dir, bool moving, bool reversal,
                    EventFn* ev, TipEvent* kind);
/* the transition of a tip event that fired at state y */
void mole_tip_fire(Tip* tip, TipEvent kind, double y[Y_N]);
/* N, the tip's static force on the housing (compressive, backward), without the dashpot */
double mole_tip_force(const Tip* tip, const double y[Y_N]);
/* J, the energy in the tip's spring; the plastic work so far; gravity's work since y0 */
double mole_tip_elastic_energy(const Tip* tip, const double y[Y_N]);
double mole_tip_plastic_work(const Tip* tip, const double y[Y_N]);
double mole_gravity_work(const Tip* tip, const MoleParams* p, const double y[Y_N],
                         const double y0[Y_N]);
/* the energy ledger of a stroke (molesim/stroke.h MoleEnergy): what the drivers book as they
 * go (friction f |dx2| per one-way slide, impact losses) and the start's energy beyond k1 c^2/2 */
typedef struct Ledger {
    double friction, impact, initial;
    double damping;  /* the dashpots' work (c0, c1, Smith's), SegmentResult.damping summed */
    double residual; /* the largest so far */
} Ledger;
/* the ledger at state y (kinetic and spring energies from the caller, who knows which
 * springs belong to the model); residual of this state alone */
MoleEnergy mole_ledger(const MoleParams* p, const Tip* tip, const Ledger* led, double kinetic,
                       double spring, const double y[Y_N], const double y0[Y_N]);
/* fills out's end state (x_end, v_end, soil_end) from y */
void mole_tip_end(const Tip* tip, const double y[Y_N], MoleStroke* out);

/* the damped closed form (damped.c): a block of the real block-diagonal exp(T tau) */
typedef struct DampedBlock {
    int dim;       /* 1 or 2 */
    int col;       /* first column of W */
    double r;      /* dim 1: the eigenvalue */
    double m, d;   /* dim 2: centre and discriminant */
    double T[2][2];
} DampedBlock;

/* a damped regime's closed form: its decomposition (masses, K, C and ties only) and the
 * start it was set up for (y0, the loads, the coefficients) */
typedef struct DampedModal {
    int n;              /* active groups */
    int dof[3];
    double T[3][3];     /* x_dof[i] = sum_k T[i][k] eta_k */
    bool zero[3];       /* mode k has a zero eigenvalue */
    double P[3], C[3], S[3]; /* zero modes: eta = P + C tau + S tau^2 / 2 */
    int nm;             /* non-zero modes, w has 2 nm entries */
    int mode[3];        /* their mode indices */
    /* a rigid mode that C damps (a dashpot to the ground: a soil's Smith damping on the
     * housing) joins the first-order system with eigenvalue 0; its particular solution
     * drifts at the terminal speed kappa (its eta gains kappa tau) */
    bool drift[3];      /* per entry of mode[] */
    double wp[6];       /* particular solution (drifting modes: at tau = 0) */
    double W[6][6];     /* real basis of the blocks, by columns */
    double beta[6];     /* coefficients */
    int nb;
    DampedBlock blk[6];
    double rho;         /* largest |eigenvalue| of A, 1/s */
    double lambda[3], V[3][3], sq[3]; /* K's mass-weighted modes, sqrt of the group masses */
    double D[3][3];     /* modal damping V^T M^(-1/2) C M^(-1/2) V on the non-zero modes */
    double LU[36];      /* W's LU factors and pivots (dgetrf), for the coefficients */
    int ipiv[6];
    double tau_lim;     /* s, the segment's length at most */
    double y0[Y_N];
    int rep[3], idx[3];
    double off[3];
    bool act[3];
} DampedModal;

/* the decompositions of recent damped regimes, keyed by masses, K, C, active and ties: a
 * regime met again (the housing sliding the other way, a restart at a speed extremum, the
 * spring re-engaging) skips LAPACK */
#define MOLE_DAMPED_CACHE 4
typedef struct DampedCache {
    int next;
    bool valid[MOLE_DAMPED_CACHE];
    double key[MOLE_DAMPED_CACHE][21]; /* masses, K, C */
    int key_ties[MOLE_DAMPED_CACHE][6]; /* active, follow */
    DampedModal modal[MOLE_DAMPED_CACHE];
} DampedCache;

/* ---- the certified marcher both closed forms share (exact.c, damped.c) ---------------- */

/* relative size of the floating-point noise on g: cos of large arguments and the sums of
 * modal terms lose about 1e-13; 1e-12 keeps well clear and is still tiny (1e-12 m/s) */
#define MOLE_NOISE_REL 1e-12
/* relative size of the lower-order terms a located transition leaves on an event it starts
 * at zero (leave_start): its own function is zero to its noise floor only, 1e-10 relative
 * of f in the worst slip seen; 1e-6 of the derivative's scale is far above that and far
 * below any real slope or curvature (one that would turn g back at once) */
#define MOLE_LEAVE_REL 1e-6

/* the largest h such that g + g' h - L2 h^2 / 2 > 0 on [0, h) (g > 0) */
static inline double mole_march_safe_step(double g, double d1, double L2)
{
    if (L2 > 0) {
        double disc = sqrt(d1 * d1 + 2.0 * L2 * g);
        return d1 < 0 ? 2.0 * g / (disc - d1) : (d1 + disc) / L2;
    }
    return d1 < 0 ? g / -d1 : INFINITY;
}

/* an event form as the marcher sees it: its slope scale p1, the bounds L2 >= |g''| and
 * L3 >= |g'''|, the size of its terms, and its noise floor at tau (of either closed form) */
typedef struct MoleMarchForm {
    double p1, L2, L3, scale;
    double (*noise)(const void* modal, const void* form, double tau);
    const void *modal, *form;
} MoleMarchForm;

/* g is at zero at tau (a regime's start, or an extremum just passed): the first h > 0 from
 * which g is certified positive again, or 0 if g really heads below the noise floor (the
 * event is immediate). v holds g, g', g'' and the noise there; leave: the event's
 * leave_start */
double mole_march_step_off_zero(const MoleMarchForm* g, const double v[4], bool leave);

/* the closed-form solver's context: the eigen-decompositions of the recent regimes'
 * mass-weighted stiffness A (n x n), kept by A itself: regimes that differ only in their
 * loads (a speed extremum's restart, the housing sliding back before the release and forward
 * after the impact) or come back (the full stroke's spring letting go and re-engaging, the
 * housing sticking and slipping) share them; and the damped closed form's decompositions */
#define MOLE_EIGEN_CACHE 4
typedef struct ExactCache {
    int next; /* the entry the next new A takes */
    bool valid[MOLE_EIGEN_CACHE];
    int n[MOLE_EIGEN_CACHE];
    double A[MOLE_EIGEN_CACHE][3][3];
    double lambda[MOLE_EIGEN_CACHE][3], V[MOLE_EIGEN_CACHE][3][3];
    DampedCache damped;
} ExactCache;

/* some dashpot acts in the regime (C is positive semi-definite: it is zero when its
 * diagonal is) */
static inline bool mole_dynamics_damped(const Dynamics* d)
{
    if (d->nl_tip != 0.0)
        return true;
    return d->C[0][0] != 0.0 || d->C[1][1] != 0.0 || d->C[2][2] != 0.0;
}

/* closed-form solver (exact.c, ctx: an ExactCache or NULL) and RK45 solver (rk45.c); the
 * closed form of a damped regime (damped.c, through LAPACK) is the one mole_exact_segment
 * hands a regime with some C != 0 to */
MoleStatus mole_exact_segment(void* ctx, const Dynamics* d, const EventFn* ev, int nev,
                              double t0, const double y0[Y_N], double t_limit,
                              MoleTrajectory* traj, SegmentResult* res, MoleError* err);

MoleStatus mole_damped_segment(DampedCache* cache, const Dynamics* d, const EventFn* ev,
                               int nev, double t0, const double y0[Y_N], double t_limit,
                               MoleTrajectory* traj, SegmentResult* res, MoleError* err);

typedef struct Rk45Options {
    double rtol, atol;
    double h;            /* step carried from one segment to the next; 0 = pick one */
    long max_steps;      /* the stroke's budget, over all its segments */
    long spent;          /* steps taken by the stroke's earlier segments */
} Rk45Options;

MoleStatus mole_rk45_segment(void* ctx, const Dynamics* d, const EventFn* ev, int nev,
                             double t0, const double y0[Y_N], double t_limit,
                             MoleTrajectory* traj, SegmentResult* res, MoleError* err);

/* the Newton impulse of a contact between masses MP and MQ closing at u > 0 with
 * restitution e: J = (1 + e) mu u, mu = MP MQ / (MP + MQ); the rebound is e u and the loss
 * (1 - e^2) mu u^2 / 2. `rest` (a rebound below the resting speed) gives the plastic J = mu u */
double mole_contact_impulse(double MP, double MQ, double e, double u, bool rest);

/* d cleared to the masses and the springs of seed eq. (1): the brake spring k0 (x0 - x2),
 * two-sided, and, when spring_on, the force spring k1 (c - (x1 - x0)) with its preload;
 * no friction, every body active and untied (callers add those) */
void mole_dynamics_springs(const MoleParams* p, bool spring_on, Dynamics* d);

/* J, the bodies' kinetic energy, and the springs' (the brake spring, and the force spring
 * while compressed if spring_on: the paper rule drops it at eq. 5, the full stroke never) */
double mole_kinetic_energy(const MoleParams* p, const double y[Y_N]);
double mole_springs_energy(const MoleParams* p, bool spring_on, const double y[Y_N]);

/* the time derivative of the state under d (shared so both solvers see the same model) */
void mole_dynamics_rhs(const Dynamics* d, const double y[Y_N], double dy[Y_N]);

/* symmetric eigen-decomposition of an n x n matrix (n <= 3) by cyclic Jacobi:
 * A = V diag(lambda) V^T, columns of V are the eigenvectors */
void mole_sym_eigen(int n, const double A[3][3], double lambda[3], double V[3][3]);

#endif

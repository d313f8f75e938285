/* sim: the ODE scene of one stroke (bodies, geoms, joints, contacts) and its single step.
 *
 * The scene, x forward along the bar, z up:
 * - housing M2: a free body lying on the bar. Geoms: the tube (cylinder 40 x 400 mm, the only
 *   housing geom that touches the bar; ODE has no tube, so the inside is empty for contacts by
 *   collide bits), the anvil (a disc at the front, inner diameter) and the rear plug.
 * - suppressor M0 and hammer M1: cylinders on slider joints along the housing's axis, so their
 *   weight rests on the housing and friction sees mu g (M0 + M1 + M2) (seed eq. 1).
 * - bar: a static box; housing-bar contacts carry gravity and Coulomb friction
 *   (dContactApprox1: mu is a coefficient of the normal force of that step).
 * - regolith: a world linear motor on the housing's x, zero target speed, force limit mu N:
 *   it holds the housing while the push is below mu N and resists with exactly mu N while it
 *   slides (design.md 6: exact stick-slip in one LCP row).
 * - springs: explicit forces (see apply_springs for why not joint stops).
 * - impact: hammer against anvil through dCollide (collide()) and one contact joint with
 *   bounce e and no friction. */
#include "sim_testing.h"

#include <math.h>
#include <string.h>

/* collision categories: only the tube-bar and hammer-anvil pairs match (collision_pairs) */
enum { CAT_BAR = 1, CAT_TUBE = 2, CAT_ANVIL = 4, CAT_HAMMER = 8, CAT_INNER = 16 };

/* world ERP/CFM: a stiff but regular LCP. The bar's two end contacts give the same friction
 * row twice (both resist x at z = 0), so their rows need a little CFM or Dantzig fails
 * ("LCP internal error", design.md 6). 1e-9 m/N softens a 15 N normal by 1.5e-8 m. */
#define WORLD_CFM 1e-10
#define BAR_CFM 1e-9
/* up to this weight the bar's CFM is BAR_CFM; a heavier mole gets it scaled down with its
 * weight, so it sinks no deeper (1e-7 m) and the rows keep the same share of regularisation
 * against its smaller inverse mass (a 3e5 N mole sank 0.3 mm, its vertical jiggle tripping
 * the energy guard at the first step) */
#define BAR_CFM_WEIGHT 100.0 /* N */
#define WORLD_ERP 0.2

/* the bar: 4 m beyond the tube's length; moved under the housing past 1 m of travel */
#define BAR_LENGTH 4.0 /* m */
#define BAR_FOLLOW 1.0 /* m */
/* room kept behind the suppressor for the brake spring (as mole_geometry_layout) */
#define BRAKE_SPRING_ROOM 0.020 /* m */

static void set_geom_axis_x(dGeomID g, double offset_x)
{
    /* ODE cylinders lie along their local z; the body's x is the bar's axis */
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, 1, 0, M_PI / 2);
    dGeomSetOffsetRotation(g, R);
    dGeomSetOffsetPosition(g, offset_x, 0, 0);
}

static dBodyID make_body(dWorldID w, double mass, double radius, double length, double x, double z)
{
    dBodyID b = dBodyCreate(w);
    dMass m;
    dMassSetCylinderTotal(&m, mass, 1, radius, length); /* direction 1: along x */
    dBodySetMass(b, &m);
    dBodySetPosition(b, x, 0, z);
    /* no auto-disable: a resting housing must wake the instant the hammer strikes */
    dBodySetAutoDisableFlag(b, 0);
    return b;
}

static dGeomID make_cylinder(dBodyID b, double radius, double length, double offset_x,
                             unsigned long cat, unsigned long collide)
{
    dGeomID g = dCreateCylinder(0, radius, length);
    dGeomSetBody(g, b);
    set_geom_axis_x(g, offset_x);
    dGeomSetCategoryBits(g, cat);
    dGeomSetCollideBits(g, collide);
    return g;
}

/* the pairs of geoms that can touch, as an ODE space pairs them: on different bodies, with
 * one's category bits in the other's collide bits (tube-bar, hammer-anvil; the plug and the
 * suppressor match nothing) */
/* every geom of the scene, for the pairing and the teardown */
enum { SCENE_GEOMS = 6 };
static void scene_geoms(const OdeSim* s, dGeomID g[SCENE_GEOMS])
{
    dGeomID all[SCENE_GEOMS] = {s->tube, s->anvil, s->plug, s->supp_geom, s->hammer_geom, s->bar};
    memcpy(g, all, sizeof all);
}

static void collision_pairs(OdeSim* s)
{
    dGeomID g[SCENE_GEOMS];
    scene_geoms(s, g);
    int n = SCENE_GEOMS;
    s->pair_count = 0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            dBodyID bi = dGeomGetBody(g[i]), bj = dGeomGetBody(g[j]);
            if ((bi == bj && bi) || !((dGeomGetCategoryBits(g[i]) & dGeomGetCollideBits(g[j])) ||
                                      (dGeomGetCategoryBits(g[j]) & dGeomGetCollideBits(g[i]))))
                continue;
            MOLE_ASSERT(s->pair_count < SIM_PAIRS_MAX);
            s->pair[s->pair_count][0] = g[i];
            s->pair[s->pair_count][1] = g[j];
            s->pair_count++;
        }
    MOLE_ASSERT(s->pair_count == 2); /* tube-bar, hammer-anvil */
}

/* the housing's length for the gap: the testbed's 400 mm tube holds gaps up to 160 mm (the
 * anvil, hammer, compressed force spring, suppressor, plug and 20 mm of brake spring take the
 * other 240 mm, mole_geometry_layout). A longer gap gets a tube just long enough: the model
 * is one-dimensional, and the tube's length enters the stroke only through where the bar's
 * two contacts sit, so the sanity range's gaps (up to 10 m) all run. */
static void fit_housing(MoleGeometry* g, const MoleParams* p)
{
    double others = g->anvil_thickness + g->hammer_length + g->force_spring_length +
                    g->suppressor_length + g->plug_thickness + BRAKE_SPRING_ROOM;
    /* 1 um over the layout's bound, so rounding cannot put it a hair below */
    g->housing_length = fmax(g->housing_length, p->gap + others + 1e-6);
}

MoleStatus ode_sim_init(OdeSim* s, const MoleParams* p, bool naive, MoleError* err)
{
    memset(s, 0, sizeof *s);
    s->p = *p;
    s->geo = mole_geometry_hit1();
    fit_housing(&s->geo, p);
    s->naive = naive;
    s->full = !naive && p->stop == MOLE_STOP_REST;
    double centre[3];
    if (!mole_geometry_layout(&s->geo, p, centre, err))
        return MOLE_ERR_INVALID;

    /* ODE's init is reference counted: each stroke takes and releases one reference, so the
     * library needs no process-wide set-up by the caller */
    ode_open();
    s->world = dWorldCreate();
    /* the weight presses the housing on the bar: its normal part g cos(theta) on an axis
     * inclined by a soil's theta (the friction's weight term, molesim/soil.h) */
    dWorldSetGravity(s->world, 0, 0, -p->g * mole_soil_cos(&p->soil));
    s->damped = mole_params_damped(p) ||
                (p->soil.on && (p->soil.J_tip > 0 || p->soil.J_shaft > 0));
    if (p->soil.on) {
        s->soil_on = true;
        s->soil = mole_soil_forces(&p->soil, 0.0);
        s->quake = p->soil.quake;
        s->g_axis = p->g * mole_soil_sin(&p->soil);
    }
    dWorldSetERP(s->world, WORLD_ERP);
    dWorldSetCFM(s->world, WORLD_CFM);
    dWorldSetContactMaxCorrectingVel(s->world, SIM_MAX_CORRECT_VEL);
    dWorldSetContactSurfaceLayer(s->world, SIM_SURFACE_LAYER);
    /* each world its own threading implementation, so strokes in several threads are safe
     * (design.md 6); dWorldStep itself stays single-threaded and deterministic */
    s->threading = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(
        s->world, dThreadingImplementationGetFunctions(s->threading), s->threading);
    s->contact_group = dJointGroupCreate(0);

    /* housing resting on the bar: its lowest line half a surface layer below the bar's top,
     * so the contacts exist from the first step and ERP does not push it up */
    const MoleGeometry* g = &s->geo;
    double zc = g->housing_radius - 0.5 * SIM_SURFACE_LAYER;
    s->body[B_HOUSING] = make_body(s->world, p->M2, g->housing_radius, g->housing_length, 0, zc);
    s->body[B_SUPP] =
        make_body(s->world, p->M0, g->suppressor_radius, g->suppressor_length, centre[0], zc);
    s->body[B_HAMMER] =
        make_body(s->world, p->M1, g->hammer_radius, g->hammer_length, centre[1], zc);

    dBodyID h = s->body[B_HOUSING];
    /* no space: collide() tests the pairs the bits allow itself (collision_pairs) */
    s->tube = make_cylinder(h, g->housing_radius, g->housing_length, 0, CAT_TUBE, CAT_BAR);
    s->anvil = make_cylinder(h, g->housing_inner_radius, g->anvil_thickness,
                             0.5 * g->housing_length - 0.5 * g->anvil_thickness, CAT_ANVIL,
                             CAT_HAMMER);
    /* the plug and the suppressor touch nothing: collide bits 0, and no geom collides with
     * CAT_INNER */
    s->plug = make_cylinder(h, g->housing_inner_radius, g->plug_thickness,
                            -0.5 * g->housing_length + 0.5 * g->plug_thickness, CAT_INNER, 0);
    s->supp_geom = make_cylinder(s->body[B_SUPP], g->suppressor_radius, g->suppressor_length, 0,
                                 CAT_INNER, 0);
    s->hammer_geom = make_cylinder(s->body[B_HAMMER], g->hammer_radius, g->hammer_length, 0,
                                   CAT_HAMMER, CAT_ANVIL);
    /* the bar: 4 m longer than the tube, top face at z = 0; it follows a housing that
     * travels far (follow_bar), so a stroke of any length stays on it */
    s->bar_length = BAR_LENGTH + g->housing_length - mole_geometry_hit1().housing_length;
    s->bar_x = 0;
    s->bar = dCreateBox(0, s->bar_length, 0.1, 0.02);
    double weight = p->g * (p->M0 + p->M1 + p->M2);
    s->bar_cfm = weight > BAR_CFM_WEIGHT ? BAR_CFM * BAR_CFM_WEIGHT / weight : BAR_CFM;
    dGeomSetPosition(s->bar, 0, 0, -0.01);
    dGeomSetCategoryBits(s->bar, CAT_BAR);
    dGeomSetCollideBits(s->bar, CAT_TUBE);
    collision_pairs(s);

    /* slider joints: suppressor and hammer keep the housing's axis and orientation */
    for (int i = 0; i < 2; i++) {
        dBodySetGravityMode(s->body[i], 0);
        s->slider[i] = dJointCreateSlider(s->world, 0);
        dJointAttach(s->slider[i], s->body[i], h);
        dJointSetSliderAxis(s->slider[i], 1, 0, 0);
    }
    /* regolith resistance: only when some N, or a soil's shaft friction, can be non-zero */
    bool resist = p->N > 0 || p->soil.on;
    for (int i = 0; i < p->resistance.count; i++)
        resist = resist || p->resistance.force[i] > 0;
    if (resist) {
        s->motor = dJointCreateLMotor(s->world, 0);
        dJointAttach(s->motor, h, 0);
        dJointSetLMotorNumAxes(s->motor, 1);
        dJointSetLMotorAxis(s->motor, 0, 0, 1, 0, 0); /* rel 0: the world's x */
        dJointSetLMotorParam(s->motor, dParamVel, 0.0);
        dJointSetLMotorParam(s->motor, dParamFMax, 0.0);
        dJointSetFeedback(s->motor, &s->motor_fb);
    }

    for (int i = 0; i < 3; i++)
        s->x_start[i] = dBodyGetPosition(s->body[i])[0];
    for (int i = 0; i < 2; i++)
        s->rel_start[i] = s->x_start[i] - s->x_start[B_HOUSING];
    return MOLE_OK;
}

void ode_sim_deinit(OdeSim* s)
{
    if (!s->world)
        return;
    dJointGroupDestroy(s->contact_group);
    dGeomID geoms[SCENE_GEOMS];
    scene_geoms(s, geoms);
    for (int i = 0; i < SCENE_GEOMS; i++)
        dGeomDestroy(geoms[i]);
    dWorldSetStepThreadingImplementation(s->world, NULL, NULL);
    if (s->abandoned)
        ode_trap_keep(s->threading); /* its job list is mid-step: freeing it aborts */
    else
        dThreadingFreeImplementation(s->threading);
    dWorldDestroy(s->world); /* destroys bodies and joints */
    ode_close();
    s->world = NULL;
}

void ode_sim_positions(const OdeSim* s, double x[3])
{
    for (int i = 0; i < 3; i++)
        x[i] = dBodyGetPosition(s->body[i])[0] - s->x_start[i];
    if (s->hammer_out)
        x[B_HAMMER] = s->hammer_x + s->hammer_v * (s->t - s->hammer_t) - s->x_start[B_HAMMER];
}

void ode_sim_velocities(const OdeSim* s, double u[3])
{
    for (int i = 0; i < 3; i++)
        u[i] = dBodyGetLinearVel(s->body[i])[0];
    if (s->hammer_out)
        u[B_HAMMER] = s->hammer_v;
}

void ode_sim_drop_hammer(OdeSim* s)
{
    dBodyID b = s->body[B_HAMMER];
    s->hammer_x = dBodyGetPosition(b)[0];
    s->hammer_v = dBodyGetLinearVel(b)[0];
    s->hammer_t = s->t;
    s->hammer_out = true;
    s->force_spring_dropped = true;
    dGeomDisable(s->hammer_geom);
    dJointDisable(s->slider[B_HAMMER]);
    dBodyDisable(b);
}

void ode_sim_set_velocity(OdeSim* s, int body, double v)
{
    dBodySetLinearVel(s->body[body], v, 0, 0);
}

double ode_sim_compression(const OdeSim* s, const double x[3])
{
    return s->p.preload - (x[B_HAMMER] - x[B_SUPP]);
}

double ode_sim_spring_energy(const OdeSim* s, const double x[3])
{
    if (s->test.springs_off)
        return 0.0;
    double d = x[B_SUPP] - x[B_HOUSING];
    double e = 0.5 * s->p.k0 * d * d;
    double c = ode_sim_compression(s, x);
    if (c > 0 && !s->force_spring_dropped)
        e += 0.5 * s->p.k1 * c * c;
    return e;
}

/* the contacts of a pair whose bounding boxes overlap, in a fixed geom order so the
 * normals point from the bar into the housing and from the anvil into the hammer */
static void pair_contacts(OdeSim* s, dGeomID o1, dGeomID o2)
{
    dContactGeom cg[ANVIL_CONTACTS_MAX];
    if ((o1 == s->tube && o2 == s->bar) || (o1 == s->bar && o2 == s->tube)) {
        int n = dCollide(s->tube, s->bar, BAR_CONTACTS_MAX, cg, sizeof cg[0]);
        for (int i = 0; i < n && s->bar_count < BAR_CONTACTS_MAX; i++) {
            s->bar_geom[s->bar_count++] = cg[i];
            s->bar_depth = fmax(s->bar_depth, cg[i].depth);
        }
        return;
    }
    if ((o1 == s->hammer_geom && o2 == s->anvil) || (o1 == s->anvil && o2 == s->hammer_geom)) {
        int n = dCollide(s->hammer_geom, s->anvil, ANVIL_CONTACTS_MAX, cg, sizeof cg[0]);
        if (n <= 0)
            return;
        /* coaxial flat faces give a ring of 8 points; the slider already locks every other
         * degree of freedom, so one contact on the axis with the deepest overlap is the same
         * constraint without 7 redundant rows (those need CFM, and CFM costs energy) */
        dContactGeom c = cg[0];
        double pos[3] = {0, 0, 0};
        c.depth = 0;
        for (int i = 0; i < n; i++) {
            for (int k = 0; k < 3; k++)
                pos[k] += cg[i].pos[k] / n;
            c.depth = fmax(c.depth, cg[i].depth);
        }
        for (int k = 0; k < 3; k++)
            c.pos[k] = pos[k];
        s->anvil_geom = c;
        s->anvil_found = true;
        s->anvil_depth = c.depth;
    }
}

/* the contact joints of this step. `weight` scales the friction limits like the spring
 * kick (see ode_sim_step): mu is a coefficient of this step's normal impulse, which carries
 * a full step of gravity, so mu weight gives the friction a leapfrog kick of its own. */
static void make_contacts(OdeSim* s, double mu, double weight)
{
    for (int i = 0; i < s->bar_count; i++) {
        dContact c;
        memset(&c, 0, sizeof c);
        c.geom = s->bar_geom[i];
        /* Coulomb friction of the housing on the bar: a friction pyramid with mu a
         * coefficient of this contact's normal force (dContactApprox1) */
        c.surface.mode = dContactApprox1 | dContactSoftCFM;
        c.surface.mu = mu * weight;
        c.surface.soft_cfm = s->bar_cfm;
        dJointID j = dJointCreateContact(s->world, s->contact_group, &c);
        dJointAttach(j, s->body[B_HOUSING], 0);
        dJointSetFeedback(j, &s->bar_fb[i]);
        s->contacts++;
    }
    if (s->anvil_found) {
        dContact c;
        memset(&c, 0, sizeof c);
        c.geom = s->anvil_geom;
        /* seed eq. (4) with restitution e: bounce e of the normal approach speed, no friction
         * on the face (mu = 0 makes no friction rows) */
        c.surface.mode = dContactBounce | dContactSoftCFM;
        /* CFM 0: the row is solved exactly. ODE softens a row by CFM/h against its inverse
         * mass 1/M1 + 1/M2, so the world's 1e-10 costs 2.4e-4 of the impulse in the 1e-7 s
         * impulse sub-step (measured: the housing 7.5e-4 m/s slow). One row plus the sliders
         * is not redundant, so Dantzig needs no regularisation here. */
        c.surface.soft_cfm = 0;
        c.surface.mu = 0;
        c.surface.bounce = s->anvil_bounce;
        c.surface.bounce_vel = 0;
        dJointID j = dJointCreateContact(s->world, s->contact_group, &c);
        dJointAttach(j, s->body[B_HAMMER], s->body[B_HOUSING]);
        dJointSetFeedback(j, &s->anvil_fb);
        s->contacts++;
    }
}

/* the full stroke's inner contacts as in src/analytic/fullstroke.c: gap g = x_pos - x_neg +
 * G_c >= 0, a contact force pushing the + body forward: hammer on suppressor at the force
 * spring's solid length (x1 - x0 + hs_gap), suppressor on the rear plug (x0 - x2 + plug_gap) */
static const int INNER_POS[2] = {B_HAMMER, B_SUPP}, INNER_NEG[2] = {B_SUPP, B_HOUSING};

static double inner_gap(const OdeSim* s, int c, const double x[3])
{
    double G = c == INNER_HS ? s->p.hs_gap : s->p.plug_gap;
    return x[INNER_POS[c]] - x[INNER_NEG[c]] + G;
}

/* a closed inner contact's joint: one row along the axis, bounce e on its first step (a
 * rebound below MOLE_REST_SPEED: plastic), none while it persists (as the anvil's) */
static void make_inner_contact(OdeSim* s, int c, double depth, double bounce)
{
    dContact k;
    memset(&k, 0, sizeof k);
    const dReal* pos = dBodyGetPosition(s->body[INNER_NEG[c]]);
    for (int i = 0; i < 3; i++)
        k.geom.pos[i] = pos[i];
    k.geom.normal[0] = 1; /* into the + body */
    k.geom.depth = depth;
    k.surface.mode = dContactBounce | dContactSoftCFM;
    k.surface.soft_cfm = 0;
    k.surface.mu = 0;
    k.surface.bounce = bounce;
    dJointID j = dJointCreateContact(s->world, s->contact_group, &k);
    dJointAttach(j, s->body[INNER_POS[c]], s->body[INNER_NEG[c]]);
    dJointSetFeedback(j, &s->inner_fb[c]);
    s->contacts++;
}

/* the inner contacts of this step (full stroke): closed ones get their joint. The one whose
 * impulse sub-step this is (imp, or -1) bounces, unless plastic; the others persist and do
 * not, except one closing in the same instant as the anvil's impact, an impact too, with
 * its approach speed at the step's start */
static void inner_contacts(OdeSim* s, const double x[3], const double u[3], int imp,
                           OdeStepInfo* info)
{
    const double e[2] = {s->p.e_hs, s->p.e_plug};
    for (int c = 0; c < 2; c++) {
        double g = inner_gap(s, c, x);
        s->inner_prev[c] = s->inner_on[c];
        s->inner_on[c] = g <= 0;
        if (!s->inner_on[c])
            continue;
        info->inner_closed[c] = true;
        double bounce = 0.0;
        if (c == imp) {
            bounce = info->inner_resting[c] ? 0.0 : e[c];
        } else if (!s->inner_prev[c]) {
            double w = u[INNER_NEG[c]] - u[INNER_POS[c]]; /* closing speed */
            bool rest = e[c] * w < MOLE_REST_SPEED;
            if (w > 0) {
                info->inner_impact[c] = true;
                info->inner_closing[c] = w;
                info->inner_resting[c] = rest;
            }
            bounce = rest ? 0.0 : e[c];
        }
        make_inner_contact(s, c, -g, bounce);
    }
}

static void model_accel(const OdeSim* s, const double x[3], const double u[3], double a[3]);

/* land on an inner contact as on the anvil (land_on_impact): the step ends SIM_LAND_DEPTH past
 * the touch, with the closing speed after this step's kick */
static double land_on_inner(OdeSim* s, const double x[3], const double u[3], double h)
{
    double a[3];
    model_accel(s, x, u, a);
    for (int c = 0; c < 2; c++) {
        double g = inner_gap(s, c, x);
        if (g <= 0)
            continue;
        double w = (u[INNER_NEG[c]] - u[INNER_POS[c]]) + h * (a[INNER_NEG[c]] - a[INNER_POS[c]]);
        double t_hit = w > 0 ? (g + SIM_LAND_DEPTH) / w : INFINITY;
        if (t_hit < h) {
            s->short_steps++;
            h = fmax(t_hit, 1e-9);
        } else if (t_hit < 2 * h) {
            s->short_steps++;
            h = 0.5 * t_hit;
        }
    }
    return h;
}

/* the gap between the hammer's front face and the anvil's rear face along the bar, m */
static double anvil_gap(const OdeSim* s)
{
    const MoleGeometry* g = &s->geo;
    double anvil_rear =
        dBodyGetPosition(s->body[B_HOUSING])[0] + 0.5 * g->housing_length - g->anvil_thickness;
    double hammer_front = dBodyGetPosition(s->body[B_HAMMER])[0] + 0.5 * g->hammer_length;
    return anvil_rear - hammer_front;
}

/* the springs as explicit forces (dBodyAddForce), scaled by `kick` (see ode_sim_step).
 * Why not joint stops (a slider stop at the spring's rest with ERP = h k / (h k + c) and
 * CFM = 1 / (h k + c) emulating k): ODE solves a stop row implicitly, for the position at
 * the end of the step (backward Euler), which damps the oscillation by O(omega h) per step.
 * Measured here (0.3 kg on 2 N/mm, 10 periods, c = 0): the stop spring loses 40% of the
 * energy at h = 1e-4, 5.0% at 1e-5, 0.51% at 1e-6 (first order); the explicit force keeps
 * it to 2e-5, 8e-9, 7e-10. design.md 6 reports the same (11% at 1e-5 for its case). With
 * the half kick the explicit force in dWorldStep's symplectic Euler is leapfrog, second
 * order (tests/sim: the period, the energy over 10 periods, the convergence order). */
static void model_accel(const OdeSim* s, const double x[3], const double u[3], double a[3]);

/* the dashpots' forces (issue 9) on suppressor, hammer, housing at x with velocities v:
 * c0 (v0 - v2) beside k0, c1 (v1 - v0) beside k1 while it is engaged */
static double tip_force(const OdeSim* s, double x2);

static void dashpot_forces(const OdeSim* s, const double x[3], const double v[3], double on[3])
{
    const MoleParams* p = &s->p;
    double fd0 = mole_params_dashpot(p, 0) * (v[B_SUPP] - v[B_HOUSING]);
    bool engaged = ode_sim_compression(s, x) > 0 && !s->force_spring_dropped;
    double fd1 = engaged ? mole_params_dashpot(p, 1) * (v[B_HAMMER] - v[B_SUPP]) : 0.0;
    on[B_SUPP] = -fd0 + fd1;
    on[B_HAMMER] = -fd1;
    on[B_HOUSING] = fd0;
    if (s->soil_on) {
        /* Smith damping, linear form: the shaft always, the tip while it presses */
        double c = s->soil.c_shaft;
        if (x[B_HOUSING] > s->tip_surface) /* Smith's original form: J k_tip delta, else J R_u */
            c += s->p.soil.J_smith ? s->p.soil.J_tip * tip_force(s, x[B_HOUSING])
                                   : s->soil.c_tip;
        on[B_HOUSING] -= c * v[B_HOUSING];
    }
}

/* N, the tip's static force on the housing (backward) at x2: the quake spring, capped at
 * R_tip (elastic-plastic, compression only) */
static double tip_force(const OdeSim* s, double x2)
{
    double delta = fmin(fmax(x2 - s->tip_surface, 0.0), s->quake);
    return s->soil.k_tip * delta;
}

/* the dashpots in the leapfrog kick at x_n: the velocities there are brought from the half
 * step behind (u_n-1/2, what the bodies hold) by a half kick of the model's forces,
 * v_n = u_n-1/2 + h_prev / 2 a(x_n, u_n-1/2); its error is O(h^2), so the velocity force
 * keeps the scheme second order (the plain u_n-1/2 would make it first). Returns the
 * dashpots' power v_n^T C v_n (W), which the energy budget books */
static double dashpot_kick(OdeSim* s, const double x[3], double kick, const double axis[3])
{
    double u[3], a[3], v[3], on[3];
    ode_sim_velocities(s, u);
    model_accel(s, x, u, a);
    for (int i = 0; i < 3; i++)
        v[i] = u[i] + 0.5 * s->h_prev * a[i];
    dashpot_forces(s, x, v, on);
    double power = 0.0;
    for (int i = 0; i < 3; i++) {
        power -= on[i] * v[i];
        if (on[i] != 0)
            dBodyAddForce(s->body[i], kick * on[i] * axis[0], kick * on[i] * axis[1],
                          kick * on[i] * axis[2]);
    }
    return power;
}

static void apply_springs(OdeSim* s, const double x[3], double kick)
{
    s->damping_power = 0.0;
    if (s->test.springs_off)
        return;
    const MoleParams* p = &s->p;
    const dReal* ax = dBodyGetRotation(s->body[B_HOUSING]); /* column 0: the housing's x */
    double axis[3] = {ax[0], ax[4], ax[8]};
    /* brake spring, seed eq. (1) M0 and M2 rows: k0 (x0 - x2), two-sided */
    double fb = p->k0 * (x[B_SUPP] - x[B_HOUSING]) * kick;
    /* force spring, eq. (1) M0 and M1 rows: k1 (c - (x1 - x0)) while compressed */
    double c = ode_sim_compression(s, x);
    double ff = (c > 0 && !s->force_spring_dropped) ? p->k1 * c * kick : 0.0;
    double on[3] = {-fb - ff, ff, fb}; /* suppressor, hammer, housing */
    for (int i = 0; i < 3; i++)
        if (on[i] != 0)
            dBodyAddForce(s->body[i], on[i] * axis[0], on[i] * axis[1], on[i] * axis[2]);
    if (s->damped)
        s->damping_power = dashpot_kick(s, x, kick, axis);
}

/* the accelerations along the bar that the model's forces give at x with velocities u
 * (springs, the housing's friction if it slides or is pushed past f, the test field) */
static void model_accel(const OdeSim* s, const double x[3], const double u[3], double a[3])
{
    const MoleParams* p = &s->p;
    double m[3] = {p->M0, p->M1, p->M2};
    double fb = s->test.springs_off ? 0 : p->k0 * (x[B_SUPP] - x[B_HOUSING]);
    double c = ode_sim_compression(s, x);
    double ff = (c > 0 && !s->force_spring_dropped && !s->test.springs_off) ? p->k1 * c : 0.0;
    double f[3] = {-fb - ff, ff, fb};
    if (s->damped && !s->test.springs_off) {
        double on[3];
        dashpot_forces(s, x, u, on);
        for (int i = 0; i < 3; i++)
            f[i] += on[i];
    }
    f[B_HOUSING] += m[B_HOUSING] * s->test.ext_accel;
    if (s->soil_on) { /* gravity along the axis, the tip */
        for (int i = 0; i < 3; i++)
            f[i] += m[i] * s->g_axis;
        f[B_HOUSING] -= tip_force(s, x[B_HOUSING]);
    }
    /* seed eq. (1)-(3): the housing slides against f, or sticks while the push is below */
    double fr_k = mole_params_friction(p, x[B_HOUSING]) + s->soil.R_shaft;
    double fr_s = mole_params_static_friction(p, x[B_HOUSING]) + s->soil.R_shaft;
    if (fabs(u[B_HOUSING]) >= SIM_V_STUCK)
        f[B_HOUSING] -= (u[B_HOUSING] > 0 ? 1 : -1) * fr_k;
    else if (fabs(f[B_HOUSING]) > fr_s)
        f[B_HOUSING] -= (f[B_HOUSING] > 0 ? 1 : -1) * fr_k;
    else
        f[B_HOUSING] = 0;
    for (int i = 0; i < 3; i++)
        a[i] = f[i] / m[i];
    if (s->hammer_out)
        a[B_HAMMER] = 0;
}

/* the bar under a housing that has travelled more than BAR_FOLLOW from the bar's centre is
 * moved along its own axis to sit centred under it again: the bar is static and uniform, so
 * this changes no contact, and strokes travelling less (every Table 2 group) never move it */
static void follow_bar(OdeSim* s)
{
    double xh = dBodyGetPosition(s->body[B_HOUSING])[0];
    if (fabs(xh - s->bar_x) > BAR_FOLLOW) {
        s->bar_x = xh;
        dGeomSetPosition(s->bar, s->bar_x, 0, -0.01);
    }
}

/* ODE's test before it collides a pair in a space (collideAABBs in collision_space_internal.h
 * of ODE 0.16): both geoms enabled and their bounding boxes not disjoint, compared as ODE
 * compares them. Neither class here (cylinder, box) refines it with an AABBTest of its own,
 * and none of our geoms is zero sized. */
static bool pair_may_touch(dGeomID a, dGeomID b)
{
    if (!dGeomIsEnabled(a) || !dGeomIsEnabled(b))
        return false;
    dReal p[6], q[6];
    dGeomGetAABB(a, p);
    dGeomGetAABB(b, q);
    return !(p[0] > q[1] || p[1] < q[0] || p[2] > q[3] || p[3] < q[2] || p[4] > q[5] ||
             p[5] < q[4]);
}

/* the collision pass: bar contacts and the hammer-anvil contact of this step. ODE still
 * collides every pair it would in a space, with the same collider and the same bounding-box
 * test, in dCollide directly: a space's per-step bookkeeping (its dirty list, the pairing of
 * every geom with every other) is the part left out */
static void collide(OdeSim* s)
{
    follow_bar(s);
    s->bar_count = 0;
    s->bar_depth = 0;
    s->anvil_found = false;
    s->anvil_depth = 0;
    for (int i = 0; i < s->pair_count; i++)
        if (pair_may_touch(s->pair[i][0], s->pair[i][1]))
            pair_contacts(s, s->pair[i][0], s->pair[i][1]);
}

/* the impact: the first step with a hammer-anvil contact is an impulse sub-step. The
 * velocities are first brought from the last half step to this instant (the closing half kick
 * of leapfrog, with the forces of the model at x), so ODE's bounce rule, which reverses the
 * approach speed found at the start of the step, sees the approach speed at the touch; the
 * sub-step is so short that no force but the contact acts in it. Without this the bounce
 * mixes velocities half a step apart and friction of a whole step is shared by the hammer: an
 * O(dt) error in the housing's launch speed (measured 7e-4 m/s at dt 5e-5 on the Table 3
 * maximum). The next step restarts with a half kick. Sets v_minus (the velocities at the
 * touch) and returns tau, how long before this instant the touch was. The full stroke's
 * inner contacts take the same sub-step (depth: the overlap; pos, neg: the gap's bodies). */
static double bring_to_touch(OdeSim* s, const double x[3], const double u[3], double depth,
                             int pos, int neg, double v_minus[3])
{
    double a[3];
    model_accel(s, x, u, a);
    for (int i = 0; i < 3; i++)
        v_minus[i] = u[i] + 0.5 * s->h_prev * a[i];
    /* the touch was tau before this instant (the landing overlap over the approach); the
     * bounce must see the approach speed of the touch, not of now. The contact's gap grows
     * with x_pos - x_neg (the anvil's: pos the housing, neg the hammer) */
    double w = v_minus[neg] - v_minus[pos];
    double tau = w > 0 ? depth / w : 0.0;
    /* the contact was not there at the last step's start, so the touch was within that
     * step: a slow approach (mm/s) covering the landing overlap would put it further back */
    tau = fmin(tau, s->h_prev);
    for (int i = 0; i < 3; i++) {
        v_minus[i] -= tau * a[i];
        const dReal* v = dBodyGetLinearVel(s->body[i]);
        dBodySetLinearVel(s->body[i], v_minus[i], v[1], v[2]);
    }
    return tau;
}

/* land on the impact: when the hammer would pass the anvil's face within this step, shorten
 * the step so it ends at a touch (SIM_LAND_DEPTH of overlap); the next step then exchanges
 * momentum at the right instant instead of up to one step late, which would shift the whole
 * phase 3 by O(dt). The hammer flies free (its spring is released), so its closing speed over
 * the step is known. Returns the step to take. */
static double land_on_impact(OdeSim* s, const double x[3], const double u[3], double h)
{
    const MoleParams* p = &s->p;
    double gap = anvil_gap(s);
    double w = u[B_HAMMER] - u[B_HOUSING];
    double c = ode_sim_compression(s, x);
    if (c > 0 && !s->force_spring_dropped && !s->test.springs_off)
        w += h * p->k1 * c / p->M1;
    double t_hit = w > 0 ? (gap + SIM_LAND_DEPTH) / w : INFINITY;
    if (t_hit < h) {
        s->short_steps++;
        return fmax(t_hit, 1e-9);
    }
    if (t_hit < 2 * h) {
        /* two equal steps instead of a full one and a sliver: a sliver of a step makes the
         * contact rows' CFM/h large and the contacts soft for that step */
        s->short_steps++;
        return 0.5 * t_hit;
    }
    return h;
}

/* land on the housing's stop after an impact: a housing launched against a friction that
 * stops it within one step (a heavy hammer on a light housing, a large mu N) would stop inside
 * the step, where its end cannot show it: x moves by h v_1/2 with v_1/2 cut to zero by the
 * friction rows, S ~ 0 instead of v^2 / (2 a). Leapfrog from the instant after the impulse is
 * exact for a constant deceleration when the step ends at the stop, so the step is cut to it.
 * Returns the step to take. */
static double land_on_stop(OdeSim* s, const double x[3], const double u[3], double h)
{
    double a[3];
    model_accel(s, x, u, a);
    double v = u[B_HOUSING];
    if (!(a[B_HOUSING] * v < 0) || -v / a[B_HOUSING] >= h)
        return h;
    s->short_steps++;
    return fmax(-v / a[B_HOUSING], 1e-9 * h);
}

/* the housing's acceleration while it slides in direction dir against the sliding friction
 * (a soil's shaft friction too), with the hammer carried along when it rests on the anvil
 * (their contact persists); with a soil also gravity along the axis and the tip, with
 * dashpots their forces at the velocities u */
static double sliding_accel(const OdeSim* s, const double x[3], const double u[3], int dir,
                            bool hammer_on)
{
    const MoleParams* p = &s->p;
    double force = s->test.ext_accel * p->M2 -
                   dir * (mole_params_friction(p, x[B_HOUSING]) + s->soil.R_shaft);
    double mass = p->M2;
    if (hammer_on)
        mass += p->M1;
    if (!s->test.springs_off) {
        force += p->k0 * (x[B_SUPP] - x[B_HOUSING]);
        double c = ode_sim_compression(s, x);
        if (hammer_on && c > 0 && !s->force_spring_dropped)
            force += p->k1 * c;
        if (s->damped) {
            double on[3];
            dashpot_forces(s, x, u, on);
            force += on[B_HOUSING] + (hammer_on ? on[B_HAMMER] : 0.0);
        }
    }
    if (s->soil_on)
        force += mass * s->g_axis - tip_force(s, x[B_HOUSING]);
    return force / mass;
}

/* the full stroke: land on every stop of the sliding housing. Friction flips with the
 * velocity's sign (seed eq. 3), a jump of 2 f / M in its acceleration; a step across it would
 * apply one direction for the whole step (the LCP takes the end's), an O(dt) velocity error
 * at every reversal and a first-order stroke (issue 9: point B 37.30 mm at dt 1e-4 against an
 * exact 35.82). The velocity at t_n is the last mean plus half a kick; with the acceleration
 * of the slide the step is cut to end at its zero (two equal steps when it lies within two,
 * as land_on_impact). Returns the step to take; *stop when it ends on the stop. */
static double land_on_reversal(OdeSim* s, const double x[3], const double u[3], double h,
                               bool* stop)
{
    *stop = false;
    if (fabs(u[B_HOUSING]) < SIM_V_STUCK)
        return h;
    int dir = u[B_HOUSING] > 0 ? 1 : -1;
    double a = sliding_accel(s, x, u, dir, s->anvil_found);
    double v = u[B_HOUSING] + 0.5 * s->h_prev * a;
    if (!(a * v < 0) || -v / a >= 2 * h)
        return h;
    s->short_steps++;
    double tau = -v / a;
    if (tau >= h)
        return 0.5 * tau;
    *stop = true;
    return fmax(tau, 1e-9 * h);
}

/* after a step landed on the housing's stop (full stroke): the velocities are brought to the
 * step's end, the closing half kick of leapfrog with the forces there, the housing (and the
 * hammer resting on its anvil) at exactly zero, and the next step restarts with a half kick
 * from them, so the friction of the new regime (stuck, or sliding the other way) acts only
 * after the stop. The means over the step go to info for the driver. */
static void restart_at_stop(OdeSim* s, double h, bool hammer_on, OdeStepInfo* info)
{
    double x[3], u[3], a[3];
    ode_sim_positions(s, x);
    ode_sim_velocities(s, u);
    memcpy(info->u_mean, u, sizeof u);
    double rest[3] = {u[0], u[1], 0.0};
    model_accel(s, x, rest, a);
    for (int i = 0; i < 3; i++) {
        bool held = i == B_HOUSING || (i == B_HAMMER && hammer_on);
        const dReal* v = dBodyGetLinearVel(s->body[i]);
        dBodySetLinearVel(s->body[i], held ? 0.0 : u[i] + 0.5 * h * a[i], v[1], v[2]);
    }
    info->v_end_exact = true;
    info->housing_stopped = true;
}

/* the forces of the step, weighted by `kick`: contact joints with friction mu, the regolith
 * motor's limit, the springs, the dropped hammer's weight, the test push */
static void apply_forces(OdeSim* s, const double x[3], double mu, double kick)
{
    const MoleParams* p = &s->p;
    make_contacts(s, mu, kick);
    if (s->motor) {
        /* the regolith's mu N and a soil's shaft friction R_shaft (molesim/soil.h) */
        double fmax = mu * kick * mole_resistance_at(p, x[B_HOUSING]);
        if (s->soil_on)
            fmax += kick * s->soil.R_shaft;
        dJointSetLMotorParam(s->motor, dParamFMax, fmax);
    }
    apply_springs(s, x, kick);
    /* the weights of suppressor and hammer rest on the housing at its centre (seed eq. 1's
     * mu g (M0 + M1 + M2)); their own bodies feel no gravity, so a body that has ridden its
     * endless slider out beyond the tube's end cannot lever the housing off the bar */
    dBodyAddForce(s->body[B_HOUSING], 0, 0, -(p->M0 + p->M1) * p->g * mole_soil_cos(&p->soil));
    if (s->soil_on) {
        /* gravity along the axis on every body, the tip's quake spring on the housing */
        double m[3] = {p->M0, p->M1, p->M2};
        for (int i = 0; i < 3; i++)
            if (!(i == B_HAMMER && s->hammer_out))
                dBodyAddForce(s->body[i], m[i] * s->g_axis * kick, 0, 0);
        dBodyAddForce(s->body[B_HOUSING], -tip_force(s, x[B_HOUSING]) * kick, 0, 0);
    }
    if (s->test.ext_accel != 0)
        dBodyAddForce(s->body[B_HOUSING], p->M2 * s->test.ext_accel * kick, 0, 0);
}

/* time-of-impact correction after the impulse sub-step: the bodies are moved to where the
 * impulse at the touch, tau earlier, would have put them: x += tau (v+ - v-). It undoes the
 * landing overlap (measured before: the housing 0.16 um too far back at the impact and S off
 * by a step-independent 1.5 um on the Table 3 maximum). The sub-step takes no time: its drift
 * is undone and the clock stays, so the forces it left out (kick 0) are not missed either. The
 * velocities after the touch are carried the tau to now with the model's forces after it.
 * Returns the kinetic energy the bounce took (J). */
static double place_after_impulse(OdeSim* s, const double x[3], const double v_minus[3],
                                  double tau, double h)
{
    const MoleParams* p = &s->p;
    double v_plus[3], a[3], mass[3] = {p->M0, p->M1, p->M2}, loss = 0;
    for (int i = 0; i < 3; i++) {
        v_plus[i] = dBodyGetLinearVel(s->body[i])[0];
        loss += 0.5 * mass[i] * (mole_sq(v_minus[i]) - mole_sq(v_plus[i]));
    }
    model_accel(s, x, v_plus, a);
    for (int i = 0; i < 3; i++) {
        const dReal* pos = dBodyGetPosition(s->body[i]);
        const dReal* v = dBodyGetLinearVel(s->body[i]);
        double shift = tau * (v_plus[i] - v_minus[i]);
        double v_now = v_plus[i] + tau * a[i];
        /* friction stops a sliding housing, it never turns it round (seed eq. 3): with a
         * deceleration that would reverse it within tau, it is at rest now, having slid
         * v+ t_s / 2 in the t_s = -v+ / a it took to stop */
        if (i == B_HOUSING && v_now * v_plus[i] < 0) {
            shift = -0.5 * v_plus[i] * v_plus[i] / a[i] - tau * v_minus[i];
            v_now = 0;
        }
        dBodySetPosition(s->body[i], pos[0] - h * v[0] + shift, pos[1] - h * v[1],
                         pos[2] - h * v[2]);
        dBodySetLinearVel(s->body[i], v_now, v[1], v[2]);
    }
    return loss;
}

/* what the step saw, for the driver: its length, the budget from the constraint feedback
 * (forces of the step, times h), the contacts' depths and the anvil's impulse */
static void read_step(OdeSim* s, const double x[3], double h, bool impulse, double kick,
                      OdeStepInfo* info)
{
    double x2_before = x[B_HOUSING];
    double x2_after = dBodyGetPosition(s->body[B_HOUSING])[0] - s->x_start[B_HOUSING];
    double fx = 0;
    for (int i = 0; i < s->bar_count; i++)
        fx += s->bar_fb[i].f1[0];
    if (s->motor)
        fx += s->motor_fb.f1[0];
    info->h = impulse ? 0.0 : h;
    /* the full stroke books the friction's level (the row's force over the kick weight)
     * times the step's travel: the kick's weight would leave out half a step of friction
     * work at every restart (impacts, stops), a first-order drift of the ledger */
    if (s->full && kick > 0)
        fx /= kick;
    info->friction_work = impulse ? 0.0 : fx * (x2_after - x2_before);
    info->bar_depth = s->bar_depth;
    if (s->anvil_found) {
        info->anvil_contact = true;
        info->anvil_depth = s->anvil_depth;
        info->anvil_impulse = s->anvil_fb.f2[0] * h;
    }
}

/* the full stroke's contact losses in a step (a bounce, a plastic touch, a resting contact's
 * corrections): a contact's impulse J on its first body changes the pair's kinetic energy by
 * J times the mean of the relative velocities before and after it (the step's means), so the
 * loss is -J (w_before + w_after) / 2 for each closed contact. u: the means before the step. */
static double contact_losses(const OdeSim* s, const double u[3], double h)
{
    double v[3], loss = 0;
    ode_sim_velocities(s, v);
    if (s->anvil_found) /* hammer (first body) on the housing */
        loss -= s->anvil_fb.f1[0] * h *
                0.5 * ((u[B_HAMMER] - u[B_HOUSING]) + (v[B_HAMMER] - v[B_HOUSING]));
    for (int c = 0; c < 2; c++) {
        if (!s->inner_on[c])
            continue;
        int a = INNER_POS[c], b = INNER_NEG[c];
        loss -= s->inner_fb[c].f1[0] * h * 0.5 * ((u[a] - u[b]) + (v[a] - v[b]));
    }
    return loss;
}

static void step_scene(OdeSim* s, double h, OdeStepInfo* info)
{
    const MoleParams* p = &s->p;
    double x[3], u[3];
    ode_sim_positions(s, x);
    ode_sim_velocities(s, u);
    memset(info, 0, sizeof *info);
    /* static friction while the housing holds still, kinetic while it slides */
    double mu = fabs(u[B_HOUSING]) < SIM_V_STUCK ? p->mu_s : p->mu;
    collide(s);
    /* a newly closed inner contact (full stroke) takes the impulse sub-step as the anvil's */
    int inner_imp = -1;
    if (s->full && !(s->anvil_found && !s->anvil_prev))
        for (int c = 0; c < 2 && inner_imp < 0; c++)
            if (inner_gap(s, c, x) <= 0 && !s->inner_on[c])
                inner_imp = c;
    bool impulse = !s->naive && ((s->anvil_found && !s->anvil_prev) || inner_imp >= 0);
    s->anvil_prev = s->anvil_found;
    double v_minus[3] = {0, 0, 0}, tau = 0;
    /* the paper's only contact is its impact; in the full stroke the impulse sub-step bounces
     * unless the rebound would be slower than MOLE_REST_SPEED (then it is plastic and the
     * contact rests), and a persistent contact never bounces: ODE would reflect the approach
     * each step's kick gives it, a chatter of spurious impacts each losing (1 - e^2) of it */
    s->anvil_bounce = s->p.e;
    info->impulse_contact = -1;
    if (impulse && inner_imp >= 0) {
        int c = inner_imp, pos = INNER_POS[c], neg = INNER_NEG[c];
        tau = bring_to_touch(s, x, u, -inner_gap(s, c, x), pos, neg, v_minus);
        h = SIM_IMPACT_STEP;
        double e = c == INNER_HS ? p->e_hs : p->e_plug;
        info->impulse_contact = c == INNER_HS ? MOLE_CONTACT_SUPPRESSOR : MOLE_CONTACT_PLUG;
        info->inner_impact[c] = true;
        info->inner_closing[c] = v_minus[neg] - v_minus[pos];
        info->inner_resting[c] = e * info->inner_closing[c] < MOLE_REST_SPEED;
        info->tau = tau;
        s->anvil_bounce = 0;
    } else if (impulse) {
        tau = bring_to_touch(s, x, u, s->anvil_depth, B_HOUSING, B_HAMMER, v_minus);
        h = SIM_IMPACT_STEP;
        info->impulse_contact = MOLE_CONTACT_ANVIL;
        info->closing = v_minus[B_HAMMER] - v_minus[B_HOUSING];
        info->resting = s->full && s->p.e * info->closing < MOLE_REST_SPEED;
        if (info->resting)
            s->anvil_bounce = 0;
    } else if (s->full) {
        s->anvil_bounce = 0;
    }
    if (!impulse && !s->naive && !s->hammer_out && !s->anvil_found)
        h = land_on_impact(s, x, u, h);
    if (s->full && !impulse)
        h = land_on_inner(s, x, u, h);
    bool stop_landing = false, full_stop = false;
    if (s->full && !impulse) {
        h = land_on_reversal(s, x, u, h, &full_stop);
    } else if (!s->naive && s->after_impulse && !s->anvil_found) {
        double h_stop = land_on_stop(s, x, u, h);
        stop_landing = h_stop < h;
        h = h_stop;
    }
    s->after_impulse = impulse;
    /* leapfrog weight: dWorldStep kicks v by h F / m, then drifts x by h v. Read with v at
     * the half steps this is Stoermer-Verlet if the kick is (h_prev + h)/2 F / m, which makes
     * the first kick a half kick (h_prev = 0, from v = 0 at release) and keeps second order
     * across the shortened steps. The friction limits (bar contacts, regolith motor) get the
     * same weight: a sliding housing then feels a leapfrog kick of f too (measured: without it
     * S converged at first order, the restart after the impact taking a full step of
     * friction), and a housing held still by friction is held. The impulse sub-step has
     * weight 0: the impact alone. */
    double kick = s->naive ? 1.0 : impulse ? 0.0 : 0.5 * (s->h_prev + h) / h;
    apply_forces(s, x, mu, kick);
    if (s->full)
        inner_contacts(s, x, u, inner_imp, info);
    dWorldStep(s->world, h);
    info->damping_work = s->damping_power * kick * h; /* the kick's share of the step */
    if (s->full && !impulse)
        info->impact_loss = contact_losses(s, u, h);
    if (impulse)
        info->impact_loss = place_after_impulse(s, x, v_minus, tau, h);
    if (full_stop)
        restart_at_stop(s, h, s->anvil_found, info);
    if (stop_landing) {
        /* the step ended where the housing stops: at rest now (its speed there is exactly
         * zero for the constant deceleration the step was cut for) */
        const dReal* v = dBodyGetLinearVel(s->body[B_HOUSING]);
        dBodySetLinearVel(s->body[B_HOUSING], 0, v[1], v[2]);
        info->housing_stopped = true;
    }
    read_step(s, x, h, impulse, kick, info);
    info->impulse = impulse;
    for (int c = 0; c < 2 && s->full; c++)
        if (info->inner_closed[c])
            info->inner_impulse[c] = fabs(s->inner_fb[c].f1[0]) * h;
    if (s->soil_on) {
        /* the tip's plastic flow: past the quake the surface moves with the tip */
        double x2 = dBodyGetPosition(s->body[B_HOUSING])[0] - s->x_start[B_HOUSING];
        if (x2 - s->tip_surface > s->quake) {
            s->tip_work += s->soil.R_tip * (x2 - s->quake - s->tip_surface);
            s->tip_surface = x2 - s->quake;
        }
    }
    dJointGroupEmpty(s->contact_group);
    s->t += info->h;
    s->h_prev = full_stop ? 0.0 : info->h;
}

void ode_sim_set_start(OdeSim* s, const MoleStrokeStart* start)
{
    if (!start)
        return;
    /* the hammer latched on the cocked suppressor, both off by the brake offset */
    for (int i = 0; i < 2; i++) {
        const dReal* pos = dBodyGetPosition(s->body[i]);
        dBodySetPosition(s->body[i], pos[0] + start->brake, pos[1], pos[2]);
    }
    for (int i = 0; i < 3; i++)
        dBodySetLinearVel(s->body[i], start->v[i], 0, 0);
    if (s->soil_on) {
        s->soil_z0 = start->soil.depth;
        s->soil = mole_soil_forces(&s->p.soil, start->soil.depth);
        s->tip_surface = fmax(start->soil.tip_set - start->soil.depth, -s->quake);
    }
}

double ode_sim_housing_push(const OdeSim* s, const double x[3])
{
    double push = s->p.k0 * (x[B_SUPP] - x[B_HOUSING]);
    if (s->soil_on)
        push += s->p.M2 * s->g_axis - tip_force(s, x[B_HOUSING]);
    return push;
}

double ode_sim_group_load(const OdeSim* s, const double x[3], bool hammer_on)
{
    if (!s->soil_on)
        return 0.0;
    double m = hammer_on ? s->p.M1 + s->p.M2 : s->p.M2;
    return m * s->g_axis - tip_force(s, x[B_HOUSING]);
}

void ode_sim_soil_ledger(const OdeSim* s, const double x[3], MoleEnergy* e)
{
    e->gravity = e->tip = e->tip_elastic = 0.0;
    if (!s->soil_on)
        return;
    double delta = fmin(fmax(x[B_HOUSING] - s->tip_surface, 0.0), s->quake);
    /* the hammer, dropped by eq. (5), flies on without forces: its work stops there */
    double x1 = s->hammer_out ? s->hammer_x - s->x_start[B_HAMMER] : x[B_HAMMER];
    e->gravity = s->g_axis * (s->p.M0 * x[B_SUPP] + s->p.M1 * x1 + s->p.M2 * x[B_HOUSING]);
    e->tip = s->tip_work;
    e->tip_elastic = 0.5 * s->soil.k_tip * delta * delta;
}

double ode_sim_soil_energy(const OdeSim* s, const double x[3])
{
    MoleEnergy e;
    ode_sim_soil_ledger(s, x, &e);
    return e.tip_elastic + e.tip - e.gravity;
}

void ode_sim_test_push(OdeSim* s, double accel)
{
    s->test.ext_accel = accel;
}

void ode_sim_test_springs_off(OdeSim* s)
{
    s->test.springs_off = true;
}

typedef struct StepCall {
    OdeSim* s;
    double h;
    OdeStepInfo* info;
} StepCall;

static void step_call(void* arg)
{
    StepCall* c = arg;
    step_scene(c->s, c->h, c->info);
}

bool ode_sim_step(OdeSim* s, double h, OdeStepInfo* info, char* why, size_t why_size)
{
    StepCall c = {s, h, info};
    s->abandoned = !ode_trap_call(step_call, &c, why, why_size);
    return !s->abandoned;
}

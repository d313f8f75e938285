/* sim: which colliders run, and which go through libccd, found by colliding geoms.
 *
 * dGetConfiguration() of Debian's libode 0.16.2 does not mention libccd (design.md 6), and a
 * collider's output does not say where it came from. So we count libccd's MPR calls: the
 * counter lives in ccd_count.c, which the molesim executable and the tests link and the
 * library does not (it interposes a libccd symbol, which a library must not export, and a
 * stroke must not pay for). Without it the probe reports the calls as not counted (-1). */
#include <math.h>
#include <string.h>

#include "sim_internal.h"

static long ccd_calls_now(void)
{
    return mole_ode_ccd_count ? mole_ode_ccd_count() : -1;
}

long mole_ode_ccd_calls(void)
{
    return ccd_calls_now();
}

/* overlapping pair along x: a first geom at the origin, b moved and turned */
static void place_x(dGeomID g, double x, double tilt)
{
    dMatrix3 R;
    dRFromAxisAndAngle(R, 0, 1, 0, M_PI / 2 + tilt);
    dGeomSetRotation(g, R);
    dGeomSetPosition(g, x, 0, 0);
}

static void probe_pair(MoleColliderProbe* e, const char* pair, const char* use, dGeomID a,
                       dGeomID b)
{
    dContactGeom cg[16];
    long before = ccd_calls_now();
    e->pair = pair;
    e->use = use;
    e->contacts = dCollide(a, b, 16, cg, sizeof cg[0]);
    e->ccd_calls = before < 0 ? -1 : ccd_calls_now() - before;
}

int mole_ode_probe_colliders(MoleColliderProbe* out, int max)
{
    ode_open();
    MoleGeometry g = mole_geometry_hit1();
    /* the engine's own pairs with the engine's sizes, overlapping by 1 um */
    dGeomID hammer = dCreateCylinder(0, g.hammer_radius, g.hammer_length);
    dGeomID anvil = dCreateCylinder(0, g.housing_inner_radius, g.anvil_thickness);
    dGeomID tube = dCreateCylinder(0, g.housing_radius, g.housing_length);
    dGeomID bar = dCreateBox(0, 4.0, 0.1, 0.02);
    dGeomID capsule = dCreateCapsule(0, g.hammer_radius, g.hammer_length);
    dGeomID box = dCreateBox(0, g.hammer_length, 0.033, 0.033);
    dGeomID sphere = dCreateSphere(0, g.hammer_radius);
    MoleColliderProbe e[MOLE_PROBE_MAX];
    int n = 0;
    double touch = 0.5 * (g.hammer_length + g.anvil_thickness) - 1e-6;

    place_x(hammer, 0, 0);
    place_x(anvil, touch, 0);
    probe_pair(&e[n++], "cylinder-cylinder, coaxial", "hammer on anvil", hammer, anvil);
    place_x(tube, 0, 0);
    dGeomSetPosition(tube, 0, 0, g.housing_radius - 1e-6);
    dGeomSetPosition(bar, 0, 0, -0.01);
    probe_pair(&e[n++], "cylinder-box, lying", "housing on bar", tube, bar);
    place_x(anvil, touch, 0.1);
    probe_pair(&e[n++], "cylinder-cylinder, tilted 0.1 rad", "-", hammer, anvil);
    place_x(capsule, touch + 0.5 * g.hammer_radius, 0);
    probe_pair(&e[n++], "capsule-cylinder", "-", capsule, anvil);
    place_x(box, touch, 0);
    probe_pair(&e[n++], "box-cylinder", "-", box, anvil);
    dGeomSetPosition(sphere, touch, 0, 0);
    probe_pair(&e[n++], "sphere-cylinder", "-", sphere, hammer);

    dGeomDestroy(hammer);
    dGeomDestroy(anvil);
    dGeomDestroy(tube);
    dGeomDestroy(bar);
    dGeomDestroy(capsule);
    dGeomDestroy(box);
    dGeomDestroy(sphere);
    ode_close();
    if (n > max)
        n = max;
    memcpy(out, e, (size_t)n * sizeof e[0]);
    return n;
}

/* model: the testbed's geometry (seed Table 1) and the bodies' layout at release */
#include "model.h"

MoleGeometry mole_geometry_hit1(void)
{
    MoleGeometry g = {
        .housing_length = 0.400,
        .housing_radius = 0.020,
        .housing_inner_radius = 0.017,
        .anvil_thickness = 0.020,
        .plug_thickness = 0.010,
        .suppressor_length = 0.070,
        .suppressor_radius = 0.0165,
        .hammer_length = 0.080,
        .hammer_radius = 0.0165,
        .force_spring_length = 0.040,
    };
    return g;
}

bool mole_geometry_layout(const MoleGeometry* g, const MoleParams* p, double centre[3],
                          MoleError* err)
{
    double anvil_rear = 0.5 * g->housing_length - g->anvil_thickness;
    double hammer_front = anvil_rear - p->gap;
    double hammer_rear = hammer_front - g->hammer_length;
    double supp_front = hammer_rear - g->force_spring_length;
    double supp_rear = supp_front - g->suppressor_length;
    double plug_front = -0.5 * g->housing_length + g->plug_thickness;
    /* the brake spring needs room to be compressed by the recoil: keep at least 20 mm */
    if (supp_rear - plug_front < 0.020) {
        mole_error(err, MOLE_ERR_INVALID,
                   "gap %.1f mm leaves %.1f mm for the brake spring in the %g mm housing "
                   "(need 20 mm): the layout does not fit", p->gap / MOLE_MM,
                   (supp_rear - plug_front) / MOLE_MM, g->housing_length / MOLE_MM);
        return false;
    }
    centre[0] = supp_front - 0.5 * g->suppressor_length;
    centre[1] = hammer_front - 0.5 * g->hammer_length;
    centre[2] = 0.0;
    return true;
}

/* render: tessellation of the frame's shapes into lit triangles (world coordinates) */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render_internal.h"

#define PI 3.14159265358979323846

bool floatbuf_reserve(FloatBuf* b, size_t more)
{
    if (b->count + more <= b->capacity)
        return true;
    size_t cap = b->capacity ? b->capacity : 4096;
    while (cap < b->count + more)
        cap *= 2;
    float* p = realloc(b->data, cap * sizeof *p);
    if (!p)
        return false;
    b->data = p;
    b->capacity = cap;
    return true;
}

void floatbuf_free(FloatBuf* b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}

typedef struct V3 {
    double x, y, z;
} V3;

static V3 v3(double x, double y, double z)
{
    V3 r = {x, y, z};
    return r;
}
static V3 add(V3 a, V3 b)
{
    return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
static V3 scale(V3 a, double s)
{
    return v3(a.x * s, a.y * s, a.z * s);
}
static double dot(V3 a, V3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
static V3 cross(V3 a, V3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static V3 normalize(V3 a)
{
    double n = sqrt(dot(a, a));
    return n > 0 ? scale(a, 1.0 / n) : v3(1, 0, 0);
}

/* appends one triangle with a flat normal per vertex given */
static void vert(FloatBuf* b, V3 p, V3 n, MoleRgba c)
{
    float* f = b->data + b->count;
    f[0] = (float)p.x, f[1] = (float)p.y, f[2] = (float)p.z;
    f[3] = (float)n.x, f[4] = (float)n.y, f[5] = (float)n.z;
    f[6] = c.r, f[7] = c.g, f[8] = c.b, f[9] = c.a;
    b->count += VERT3D_FLOATS;
}

/* a quad p0 p1 p2 p3 (in order around it) with normals per corner, as two triangles */
static void quad(FloatBuf* b, const V3 p[4], const V3 n[4], MoleRgba c)
{
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++)
        vert(b, p[order[i]], n[order[i]], c);
}

static void flat_quad(FloatBuf* b, V3 p0, V3 p1, V3 p2, V3 p3, V3 n, MoleRgba c)
{
    V3 p[4] = {p0, p1, p2, p3}, nn[4] = {n, n, n, n};
    quad(b, p, nn, c);
}

/* an orthonormal frame around axis u: q lies as close to +z as possible, so the plane
 * spanned by u and p is the one facing the camera and sin(angle) < 0 is the back half */
static void axis_frame(V3 u, V3* p, V3* q)
{
    V3 z = v3(0, 0, 1);
    V3 qq = add(z, scale(u, -dot(z, u)));
    if (dot(qq, qq) < 1e-12)
        qq = add(v3(0, 1, 0), scale(u, -u.y));
    *q = normalize(qq);
    *p = normalize(cross(*q, u));
}

static MoleRgba darker(MoleRgba c, float k)
{
    MoleRgba r = {c.r * k, c.g * k, c.b * k, c.a};
    return r;
}

/* the angular range a half flag keeps */
static void half_range(unsigned flags, double* th0, double* th1)
{
    *th0 = 0.0, *th1 = 2.0 * PI;
    if (flags & MOLE_SHAPE_BACK_HALF)
        *th0 = PI, *th1 = 2.0 * PI;
    else if (flags & MOLE_SHAPE_FRONT_HALF)
        *th0 = 0.0, *th1 = PI;
}

/* a surface of revolution strip: radius r from a to b, normals outward (sign +1) or
 * inward (-1), over th0..th1 in n steps */
static void strip(FloatBuf* b, V3 a, V3 axis, double len, V3 p, V3 q, double r, double sign,
                  double th0, double th1, int n, MoleRgba c)
{
    for (int i = 0; i < n; i++) {
        double t0 = th0 + (th1 - th0) * i / n, t1 = th0 + (th1 - th0) * (i + 1) / n;
        V3 d0 = add(scale(p, cos(t0)), scale(q, sin(t0)));
        V3 d1 = add(scale(p, cos(t1)), scale(q, sin(t1)));
        V3 pts[4] = {add(a, scale(d0, r)), add(add(a, scale(axis, len)), scale(d0, r)),
                     add(add(a, scale(axis, len)), scale(d1, r)), add(a, scale(d1, r))};
        V3 nn[4] = {scale(d0, sign), scale(d0, sign), scale(d1, sign), scale(d1, sign)};
        quad(b, pts, nn, c);
    }
}

/* an annulus (ri = 0: a disc) at centre c facing normal n */
static void ring(FloatBuf* b, V3 c, V3 n, V3 p, V3 q, double ri, double ro, double th0, double th1,
                 int steps, MoleRgba col)
{
    for (int i = 0; i < steps; i++) {
        double t0 = th0 + (th1 - th0) * i / steps, t1 = th0 + (th1 - th0) * (i + 1) / steps;
        V3 d0 = add(scale(p, cos(t0)), scale(q, sin(t0)));
        V3 d1 = add(scale(p, cos(t1)), scale(q, sin(t1)));
        flat_quad(b, add(c, scale(d0, ri)), add(c, scale(d0, ro)), add(c, scale(d1, ro)),
                  add(c, scale(d1, ri)), n, col);
    }
}

static size_t revolution_floats(int steps, int surfaces)
{
    return (size_t)steps * (size_t)surfaces * 6 * VERT3D_FLOATS;
}

static bool cylinder_or_tube(FloatBuf* b, const MoleRenderShape* s, bool tube)
{
    V3 a = v3(s->a[0], s->a[1], s->a[2]), e = v3(s->b[0], s->b[1], s->b[2]);
    V3 d = add(e, scale(a, -1));
    double len = sqrt(dot(d, d));
    if (!(len > 0) || !(s->radius > 0))
        return true; /* nothing to draw */
    V3 u = scale(d, 1.0 / len), p, q;
    axis_frame(u, &p, &q);
    double th0, th1;
    half_range(s->flags, &th0, &th1);
    bool half = s->flags & (MOLE_SHAPE_BACK_HALF | MOLE_SHAPE_FRONT_HALF);
    /* 64 steps round a full circle keep the silhouette smooth at 1280 px */
    int steps = half ? 32 : 64;
    double ri = tube ? s->inner_radius : 0.0;
    if (!(ri >= 0) || ri >= s->radius)
        ri = 0.0, tube = false;
    if (!floatbuf_reserve(b, revolution_floats(steps, 4) + 4 * 6 * VERT3D_FLOATS))
        return false;
    strip(b, a, u, len, p, q, s->radius, 1.0, th0, th1, steps, s->color);
    if (tube)
        strip(b, a, u, len, p, q, ri, -1.0, th0, th1, steps, s->color);
    MoleRgba cap = darker(s->color, 0.92f);
    ring(b, a, scale(u, -1), p, q, ri, s->radius, th0, th1, steps, cap);
    ring(b, e, u, p, q, ri, s->radius, th0, th1, steps, cap);
    /* the cut faces of a cut-away: the section through the axis, in the section colour */
    if (s->flags & MOLE_SHAPE_BACK_HALF) {
        MoleRgba cc = s->cut_color.a > 0 ? s->cut_color : darker(s->color, 0.55f);
        if (tube) {
            flat_quad(b, add(a, scale(p, ri)), add(a, scale(p, s->radius)),
                      add(e, scale(p, s->radius)), add(e, scale(p, ri)), q, cc);
            flat_quad(b, add(a, scale(p, -ri)), add(a, scale(p, -s->radius)),
                      add(e, scale(p, -s->radius)), add(e, scale(p, -ri)), q, cc);
        } else {
            flat_quad(b, add(a, scale(p, -s->radius)), add(a, scale(p, s->radius)),
                      add(e, scale(p, s->radius)), add(e, scale(p, -s->radius)), q, cc);
        }
    }
    return true;
}

/* a helix of wire round the axis: the coil stretches and compresses with its end points
 * because the turns are spread over the current length */
static bool coil(FloatBuf* b, const MoleRenderShape* s)
{
    V3 a = v3(s->a[0], s->a[1], s->a[2]), e = v3(s->b[0], s->b[1], s->b[2]);
    V3 d = add(e, scale(a, -1));
    double len = sqrt(dot(d, d));
    double wire = s->inner_radius;
    if (!(len > 0) || !(s->radius > 0) || !(wire > 0) || !(s->turns > 0))
        return true;
    V3 u = scale(d, 1.0 / len), p, q;
    axis_frame(u, &p, &q);
    int per_turn = 20, sides = 6;
    int segs = (int)ceil(s->turns * per_turn);
    if (segs < 4)
        segs = 4;
    if (!floatbuf_reserve(b, (size_t)segs * (size_t)sides * 6 * VERT3D_FLOATS))
        return false;
    /* centreline c(t) and a frame (radial r, binormal w) around it at each station */
    V3 prev_c = v3(0, 0, 0), prev_r = prev_c, prev_w = prev_c;
    for (int i = 0; i <= segs; i++) {
        double t = (double)i / segs, th = 2.0 * PI * s->turns * t;
        V3 r = add(scale(p, cos(th)), scale(q, sin(th)));
        V3 c = add(add(a, scale(u, len * t)), scale(r, s->radius));
        V3 tangent = normalize(
            add(scale(add(scale(p, -sin(th)), scale(q, cos(th))), 2.0 * PI * s->turns * s->radius),
                scale(u, len)));
        V3 w = normalize(cross(tangent, r));
        r = normalize(cross(w, tangent));
        if (i > 0) {
            for (int k = 0; k < sides; k++) {
                double p0 = 2.0 * PI * k / sides, p1 = 2.0 * PI * (k + 1) / sides;
                V3 n00 = add(scale(prev_r, cos(p0)), scale(prev_w, sin(p0)));
                V3 n01 = add(scale(prev_r, cos(p1)), scale(prev_w, sin(p1)));
                V3 n10 = add(scale(r, cos(p0)), scale(w, sin(p0)));
                V3 n11 = add(scale(r, cos(p1)), scale(w, sin(p1)));
                V3 pts[4] = {add(prev_c, scale(n00, wire)), add(c, scale(n10, wire)),
                             add(c, scale(n11, wire)), add(prev_c, scale(n01, wire))};
                V3 nn[4] = {n00, n10, n11, n01};
                quad(b, pts, nn, s->color);
            }
        }
        prev_c = c, prev_r = r, prev_w = w;
    }
    return true;
}

static bool box(FloatBuf* b, const MoleRenderShape* s)
{
    double x0 = fmin(s->a[0], s->b[0]), x1 = fmax(s->a[0], s->b[0]);
    double y0 = fmin(s->a[1], s->b[1]), y1 = fmax(s->a[1], s->b[1]);
    double z0 = fmin(s->a[2], s->b[2]), z1 = fmax(s->a[2], s->b[2]);
    if (!floatbuf_reserve(b, 6 * 6 * VERT3D_FLOATS))
        return false;
    MoleRgba c = s->color;
    flat_quad(b, v3(x0, y0, z1), v3(x1, y0, z1), v3(x1, y1, z1), v3(x0, y1, z1), v3(0, 0, 1), c);
    flat_quad(b, v3(x0, y0, z0), v3(x0, y1, z0), v3(x1, y1, z0), v3(x1, y0, z0), v3(0, 0, -1), c);
    flat_quad(b, v3(x0, y1, z0), v3(x0, y1, z1), v3(x1, y1, z1), v3(x1, y1, z0), v3(0, 1, 0), c);
    flat_quad(b, v3(x0, y0, z0), v3(x1, y0, z0), v3(x1, y0, z1), v3(x0, y0, z1), v3(0, -1, 0), c);
    flat_quad(b, v3(x1, y0, z0), v3(x1, y1, z0), v3(x1, y1, z1), v3(x1, y0, z1), v3(1, 0, 0), c);
    flat_quad(b, v3(x0, y0, z0), v3(x0, y0, z1), v3(x0, y1, z1), v3(x0, y1, z0), v3(-1, 0, 0), c);
    return true;
}

bool mesh_shape(FloatBuf* out, const MoleRenderShape* s)
{
    switch (s->kind) {
    case MOLE_SHAPE_CYLINDER:
        return cylinder_or_tube(out, s, false);
    case MOLE_SHAPE_TUBE:
        return cylinder_or_tube(out, s, true);
    case MOLE_SHAPE_COIL:
        return coil(out, s);
    case MOLE_SHAPE_BOX:
        return box(out, s);
    }
    return true;
}

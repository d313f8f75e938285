/* cli: `molesim render SCENE`: frames and videos of one stroke, and the render benchmark.
 *
 * This is where the model meets the picture: the stroke's trajectory and the testbed's
 * geometry (seed Table 1, model.h) become a plain frame description (shapes, overlay items)
 * for the renderer (render/render.h), which knows nothing about moles. A body stands at its
 * layout centre at release plus its displacement x_i(t).
 *
 * Time: frames are spaced evenly in playback time. --slowmo X plays the whole stroke X
 * times slower than real time; around each impact (within --impact-window of it) playback
 * slows to --impact-slowmo. The last frame is held for --hold seconds so the result can be
 * read. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "render.h"

static const char HELP[] =
    "usage: molesim render SCENE [--engine analytic|rk45|ode] [--set KEY=VALUE]...\n"
    "                      [--out DIR] [--video FILE.mp4|FILE.gif] [--size WxH] [--fps N]\n"
    "                      [--slowmo X] [--impact-slowmo Y] [--impact-window SECONDS]\n"
    "                      [--hold SECONDS] [--times T1,T2,...] [--samples N]\n"
    "\n"
    "Renders one stroke offscreen (OSMesa, no display needed): the housing cut away so the\n"
    "hammer and the suppressor show inside, both springs, the anvil and rear plug, the\n"
    "sliding bar and a block of regolith, a millimetre scale, and an overlay with the time,\n"
    "the phase and the housing's displacement, above a live chart of x(t).\n"
    "\n"
    "  --out DIR           PNG frames DIR/frame_00000.png... and DIR/frames.csv: per frame\n"
    "                      the time, the slow-down, x0 x1 x2, where the hammer's centre is\n"
    "                      drawn (mm along the axis; column hammer_px, row axis_py) and the\n"
    "                      image scale px_per_mm\n"
    "  --video FILE        an MP4 (H.264) or GIF, encoded by ffmpeg\n"
    "  --size WxH          image size in pixels (default 1280x720)\n"
    "  --fps N             frames per second of playback (default 30)\n"
    "  --slowmo X          play X times slower than real time (default 20; 1 = real time)\n"
    "  --impact-slowmo Y   play Y times slower within --impact-window of an impact\n"
    "                      (default 100; 0 = as --slowmo)\n"
    "  --impact-window S   half-width of the slowed window, seconds (default 0.002)\n"
    "  --hold SECONDS      hold the last frame (default 1; 0 = none)\n"
    "  --times T1,T2,...   render only these stroke times instead of a playback: seconds,\n"
    "                      or an event's name (release, impact, stop, ...) or end\n"
    "  --samples N         MSAA samples (default 4, clamped to what the driver offers)\n"
    "At least one of --out and --video is needed. Exit codes: 0 ok, 1 the stroke failed,\n"
    "2 bad input or usage (also a missing ffmpeg).\n";

/* ---- the stroke to show ------------------------------------------------------------------ */

typedef struct View {
    MoleParams p;
    MoleGeometry g;
    double centre[3]; /* m, layout centres of M0, M1, M2 at release */
    MoleStroke stroke;
    MoleTrajectory* traj;  /* owned */
    double x_min, x_max;   /* m, world x the camera spans */
    double x2_min, x2_max; /* mm, housing extremes over the stroke (chart range) */
    double y_lo, y_hi;     /* mm, chart range over all bodies */
    const char* scene;
} View;

/* the sampled state at time t, linearly interpolated (positions are continuous; velocities
 * jump only at an impact, which the 10 us sampling resolves to one sample) */
static void state_at(const MoleTrajectory* tr, double t, double x[3], double v[3])
{
    if (tr->count == 0) {
        for (int i = 0; i < 3; i++)
            x[i] = v[i] = 0.0;
        return;
    }
    double u = t / tr->sample_dt;
    size_t k = u <= 0 ? 0 : (size_t)u;
    if (k + 1 >= tr->count) {
        k = tr->count - 1;
        for (int i = 0; i < 3; i++)
            x[i] = tr->x[i][k], v[i] = tr->v[i][k];
        return;
    }
    double w = (t - tr->t[k]) / (tr->t[k + 1] - tr->t[k]);
    w = w < 0 ? 0 : w > 1 ? 1 : w;
    for (int i = 0; i < 3; i++) {
        x[i] = tr->x[i][k] + w * (tr->x[i][k + 1] - tr->x[i][k]);
        v[i] = tr->v[i][k] + w * (tr->v[i][k + 1] - tr->v[i][k]);
    }
}

/* the state at t, with the velocities not blended across an impact (they jump there):
 * up to and at the impact the pre-impact sample's, after it the next sample's */
static void view_state(const View* v, double t, double x[3], double vel[3])
{
    const MoleTrajectory* tr = v->traj;
    state_at(tr, t, x, vel);
    if (tr->count < 2)
        return;
    double u = t / tr->sample_dt;
    size_t k = u <= 0 ? 0 : (size_t)u;
    if (k + 1 >= tr->count)
        return;
    for (int e = 0; e < v->stroke.event_count; e++) {
        double te = v->stroke.events[e].t;
        if (v->stroke.events[e].kind != MOLE_EV_IMPACT || te <= tr->t[k] || te >= tr->t[k + 1])
            continue;
        size_t j = t <= te ? k : k + 1;
        for (int i = 0; i < 3; i++)
            vel[i] = tr->v[i][j];
    }
}

static double event_time(const MoleStroke* s, MoleEventKind kind)
{
    for (int i = 0; i < s->event_count; i++)
        if (s->events[i].kind == kind)
            return s->events[i].t;
    return NAN;
}

/* runs the engine with a fine recorder and frames the camera on everything the stroke
 * reaches; returns an exit code (0 ok) */
static int view_init(View* v, const CliRunArgs* a, const char* scene)
{
    memset(v, 0, sizeof *v);
    v->scene = scene;
    int rc = cli_load_params(a, scene, &v->p);
    if (rc)
        return rc;
    v->g = mole_geometry_hit1();
    MoleError err = {{0}};
    if (!mole_geometry_layout(&v->g, &v->p, v->centre, &err))
        return cli_fail(MOLE_ERR_INVALID, &err);
    /* 10 us samples: at 100x slow motion and 30 fps a frame is 333 us of stroke */
    v->traj = mole_traj_create(1e-5, v->p.t_max);
    if (!v->traj)
        return cli_usage_error("t_max %g s is too long to record for rendering", v->p.t_max);
    MoleStatus st = cli_run_engine(a->engine, &v->p, a, v->traj, &v->stroke, &err);
    if (st != MOLE_OK && st != MOLE_ERR_LIMIT) {
        mole_traj_destroy(v->traj);
        v->traj = NULL;
        return cli_fail(st, &err);
    }
    v->x2_min = v->x2_max = 0.0;
    v->y_lo = v->y_hi = 0.0;
    /* the chart's range: the hammer counts only until the impact where the paper's model
     * drops it (eq. 5) */
    bool drops_hammer = v->p.stop == MOLE_STOP_PAPER && v->stroke.impacts > 0;
    for (size_t k = 0; k < v->traj->count; k++) {
        for (int i = 0; i < 3; i++) {
            if (i == 1 && drops_hammer && v->traj->t[k] > v->stroke.first_impact)
                continue;
            double mm = v->traj->x[i][k] / MOLE_MM;
            v->y_lo = mole_min(v->y_lo, mm), v->y_hi = mole_max(v->y_hi, mm);
        }
        v->x2_min = mole_min(v->x2_min, v->traj->x[2][k] / MOLE_MM);
        v->x2_max = mole_max(v->x2_max, v->traj->x[2][k] / MOLE_MM);
    }
    double half = 0.5 * v->g.housing_length;
    v->x_min = -half + v->x2_min * MOLE_MM - 0.040;
    v->x_max = half + v->x2_max * MOLE_MM + 0.110;
    return 0;
}

static void view_deinit(View* v)
{
    mole_traj_destroy(v->traj);
    v->traj = NULL;
}

/* ---- the frame description ---------------------------------------------------------------- */

#define MAX_SHAPES 32
#define MAX_RECTS 32
#define MAX_LINES 2600
#define MAX_TEXTS 80

typedef struct FrameBuild {
    MoleRenderShape shapes[MAX_SHAPES];
    MoleRenderRect rects[MAX_RECTS];
    MoleRenderLine lines[MAX_LINES];
    MoleRenderText texts[MAX_TEXTS];
    MoleRenderFrame frame;
    int w, h;
    double s;        /* px per "design pixel": sizes are laid out for 720 rows and scaled */
    double hammer_x; /* m, where the hammer's centre is drawn (frames.csv) */
    MoleRenderer* r; /* measures text for the labels' layout */
    int label_count;
    double label_box[16][4]; /* px: x0, x1, y0, y1 of the labels placed so far */
} FrameBuild;

static MoleRgba rgba(float r, float g, float b, float a)
{
    MoleRgba c = {r, g, b, a};
    return c;
}

/* the bodies' colours, shared by the 3-D picture, the chart and the plots' legend order */
#define COL_SUPPRESSOR rgba(0.18f, 0.42f, 0.86f, 1)
#define COL_HAMMER rgba(0.92f, 0.30f, 0.08f, 1)
#define COL_HOUSING rgba(0.66f, 0.69f, 0.74f, 1)
#define COL_HOUSING_CUT rgba(0.36f, 0.40f, 0.48f, 1)
#define COL_STEEL_DARK rgba(0.42f, 0.45f, 0.52f, 1)
#define COL_BRAKE rgba(0.16f, 0.62f, 0.30f, 1)
#define COL_FORCE rgba(0.92f, 0.74f, 0.10f, 1)
#define COL_BAR rgba(0.30f, 0.31f, 0.34f, 1)
#define COL_REGOLITH rgba(0.80f, 0.71f, 0.56f, 1)
#define COL_REGOLITH_CUT rgba(0.62f, 0.53f, 0.40f, 1)
#define COL_TEXT rgba(0.08f, 0.09f, 0.12f, 1)
#define COL_MUTED rgba(0.35f, 0.37f, 0.42f, 1)

static MoleRenderShape* add_shape(FrameBuild* b, MoleShapeKind kind, double x0, double x1,
                                  double radius, MoleRgba color)
{
    MOLE_ASSERT(b->frame.shape_count < MAX_SHAPES);
    MoleRenderShape* s = &b->shapes[b->frame.shape_count++];
    memset(s, 0, sizeof *s);
    s->kind = kind;
    s->a[0] = x0, s->b[0] = x1;
    s->radius = radius;
    s->color = color;
    return s;
}

static void add_box(FrameBuild* b, double x0, double y0, double z0, double x1, double y1, double z1,
                    MoleRgba color)
{
    MoleRenderShape* s = add_shape(b, MOLE_SHAPE_BOX, x0, x1, 0, color);
    s->a[1] = y0, s->a[2] = z0, s->b[1] = y1, s->b[2] = z1;
}

static void add_line(FrameBuild* b, double x0, double y0, double x1, double y1, double width,
                     MoleRgba color)
{
    if (b->frame.line_count >= MAX_LINES)
        return; /* a full chart loses its last segments, the frame still renders */
    MoleRenderLine* l = &b->lines[b->frame.line_count++];
    l->x0 = x0, l->y0 = y0, l->x1 = x1, l->y1 = y1, l->width = width, l->color = color;
}

static void add_rect(FrameBuild* b, double x, double y, double w, double h, MoleRgba color)
{
    MOLE_ASSERT(b->frame.rect_count < MAX_RECTS);
    MoleRenderRect* r = &b->rects[b->frame.rect_count++];
    r->x = x, r->y = y, r->w = w, r->h = h, r->color = color;
}

static MoleRenderText* add_text(FrameBuild* b, double x, double y, double size, bool bold,
                                MoleTextAnchor anchor, MoleRgba color, const char* fmt, ...)
    __attribute__((format(printf, 8, 9)));

static MoleRenderText* add_text(FrameBuild* b, double x, double y, double size, bool bold,
                                MoleTextAnchor anchor, MoleRgba color, const char* fmt, ...)
{
    MOLE_ASSERT(b->frame.text_count < MAX_TEXTS);
    MoleRenderText* t = &b->texts[b->frame.text_count++];
    memset(t, 0, sizeof *t);
    t->x = x, t->y = y, t->size = size * b->s, t->bold = bold, t->anchor = anchor;
    t->color = color;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->text, sizeof t->text, fmt, ap);
    va_end(ap);
    return t;
}

/* world point on the axis plane -> pixel */
static void to_px(const FrameBuild* b, double x, double y, double px[2])
{
    double p[3] = {x, y, 0.0};
    mole_render_project(&b->frame.camera, b->w, b->h, p, px);
}

/* the camera: orthographic, the whole stroke in view, the mole's axis at 40% height */
static MoleRenderCamera camera_for(const View* v, int w, int h)
{
    MoleRenderCamera c;
    c.elevation = 0.30;
    c.view_width = v->x_max - v->x_min;
    double vh = c.view_width * h / w;
    c.center[0] = 0.5 * (v->x_min + v->x_max);
    c.center[1] = -(0.5 - 0.40) * vh / cos(c.elevation);
    c.center[2] = 0.0;
    return c;
}

/* the phase of the stroke at t, as a short name and two short lines (for a viewer who has
 * not read the paper): seed section 2, release, impact, forward slide */
static void phase_text(const View* v, double t, const double vel[3], char* name, size_t nsize,
                       char* line1, char* line2, size_t lsize)
{
    const MoleStroke* s = &v->stroke;
    double t_release = event_time(s, MOLE_EV_RELEASE);
    bool recoil = vel[2] < -1e-6;
    line2[0] = '\0';
    if (t >= s->t_end) {
        double S = s->displacement / MOLE_MM;
        switch (s->end) {
        case MOLE_END_TMAX:
            snprintf(name, nsize, "time limit");
            snprintf(line1, lsize, "t_max was reached before everything came to rest;");
            snprintf(line2, lsize, "the housing is at %+.2f mm.", S);
            break;
        case MOLE_END_STOPPED_EARLY:
            snprintf(name, nsize, "stopped early");
            snprintf(line1, lsize, "The housing stopped before the hammer reached the anvil");
            snprintf(line2, lsize, "(an unfinished stroke), at %+.2f mm.", S);
            break;
        case MOLE_END_REST:
            snprintf(name, nsize, "at rest");
            snprintf(line1, lsize, "Every body has come to rest.");
            snprintf(line2, lsize, "This stroke moved the housing %+.2f mm.", S);
            break;
        default:
            snprintf(name, nsize, "stopped");
            snprintf(line1, lsize, "Friction has stopped the housing.");
            snprintf(line2, lsize, "This stroke moved it %+.2f mm.", S);
        }
    } else if (s->impacts > 0 && t >= s->first_impact) {
        /* the banner stays 1 ms, a few frames of the slowed window */
        if (t - s->first_impact < 1e-3) {
            snprintf(name, nsize, "IMPACT");
            snprintf(line1, lsize, "The hammer strikes the anvil and hands its");
            snprintf(line2, lsize, "momentum to the housing.");
        } else {
            snprintf(name, nsize, "forward slide");
            snprintf(line1, lsize, "The housing slides forward; friction with the bar");
            snprintf(line2, lsize, "and the regolith's resistance brake it.");
        }
    } else if (!isnan(t_release) && t >= t_release) {
        snprintf(name, nsize, "hammer flight");
        snprintf(line1, lsize, "The force spring is back at its free length;");
        snprintf(line2, lsize, "the hammer flies on to the anvil%s.",
                 recoil ? " while the housing recoils" : "");
    } else {
        snprintf(name, nsize, "release");
        snprintf(line1, lsize, "The force spring pushes the hammer forward and");
        snprintf(line2, lsize, "the suppressor back%s.",
                 recoil ? "; the brake spring drags the housing back" : "");
    }
}

/* a label above or below the mole with a leader line to the point it names; a label that
 * would overlap one already placed moves a row further away from the mole */
static void label(FrameBuild* b, double wx, double wy, double row_y, const char* text,
                  MoleRgba color)
{
    double px[2];
    to_px(b, wx, wy, px);
    double s = b->s, size = 15;
    bool above = row_y < px[1];
    double half = 0.5 * mole_render_text_width(b->r, text, size * s, true) + 6 * s;
    for (int tries = 0; tries < 4; tries++) {
        bool clash = false;
        for (int i = 0; i < b->label_count && !clash; i++) {
            const double* q = b->label_box[i];
            clash = px[0] - half < q[1] && px[0] + half > q[0] && row_y - 16 * s < q[3] &&
                    row_y + 6 * s > q[2];
        }
        if (!clash)
            break;
        row_y += above ? -24 * s : 24 * s;
    }
    if (b->label_count < 16) {
        double* q = b->label_box[b->label_count++];
        q[0] = px[0] - half, q[1] = px[0] + half, q[2] = row_y - 16 * s, q[3] = row_y + 6 * s;
    }
    add_line(b, px[0], px[1], px[0], above ? row_y + 4 * s : row_y - 15 * s, 1.3 * s,
             rgba(color.r * 0.7f, color.g * 0.7f, color.b * 0.7f, 0.8f));
    MoleRenderText* t =
        add_text(b, px[0], row_y, size, true, MOLE_ANCHOR_CENTER,
                 rgba(color.r * 0.75f, color.g * 0.75f, color.b * 0.75f, 1), "%s", text);
    t->box = rgba(1, 1, 1, 0.75f);
}

/* the live chart: x0, x1, x2 against t up to now, the events marked, a cursor at t */
static void chart(FrameBuild* b, const View* v, double t, double cx, double cy, double cw,
                  double ch)
{
    double s = b->s;
    const MoleTrajectory* tr = v->traj;
    double t_end = v->stroke.t_end > 0 ? v->stroke.t_end : tr->t[tr->count - 1];
    double lo = v->y_lo, hi = v->y_hi;
    double pad = 0.08 * (hi - lo > 1 ? hi - lo : 1);
    lo -= pad, hi += pad;
    /* opaque: the renderer draws opaque rectangles without blending, which is cheaper */
    add_rect(b, cx - 60 * s, cy - 28 * s, cw + 80 * s, ch + 58 * s,
             rgba(0.975f, 0.978f, 0.985f, 1));
    MoleRgba axis = rgba(0.45f, 0.47f, 0.52f, 1);
    add_line(b, cx, cy + ch, cx + cw, cy + ch, 1.2 * s, axis);
    add_line(b, cx, cy, cx, cy + ch, 1.2 * s, axis);
    /* the zero line: every body starts at x = 0 */
    double y0 = cy + ch * (hi - 0.0) / (hi - lo);
    add_line(b, cx, y0, cx + cw, y0, 1.0 * s, rgba(0.6f, 0.62f, 0.66f, 0.7f));
    add_text(b, cx - 6 * s, cy + 10 * s, 12, false, MOLE_ANCHOR_RIGHT, COL_MUTED, "%+.0f", hi);
    add_text(b, cx - 6 * s, y0 + 4 * s, 12, false, MOLE_ANCHOR_RIGHT, COL_MUTED, "0");
    add_text(b, cx - 6 * s, cy + ch, 12, false, MOLE_ANCHOR_RIGHT, COL_MUTED, "%+.0f", lo);
    add_text(b, cx, cy - 10 * s, 13, true, MOLE_ANCHOR_LEFT, COL_TEXT,
             "displacement x (mm) against time");
    add_text(b, cx + cw, cy + ch + 18 * s, 12, false, MOLE_ANCHOR_RIGHT, COL_MUTED, "%.1f ms",
             t_end * 1e3);
    add_text(b, cx, cy + ch + 18 * s, 12, false, MOLE_ANCHOR_LEFT, COL_MUTED, "0");
    /* events as vertical ticks; their names on two alternating rows, each left out where
     * it would run into the previous name of its row (a full stroke has many events) */
    double row_end[2] = {cx + 12 * s, cx}; /* the "0" of the time axis is on the first row */
    int shown = 0;
    for (int i = 0; i < v->stroke.event_count && i < 64; i++) {
        const MoleEvent* e = &v->stroke.events[i];
        if (e->t > t_end)
            continue;
        double ex = cx + cw * e->t / t_end;
        add_line(b, ex, cy, ex, cy + ch, 1.0 * s, rgba(0.5f, 0.5f, 0.55f, 0.55f));
        const char* name = mole_event_name(e->kind);
        double tw = mole_render_text_width(b->r, name, 11 * s, false);
        int row = shown % 2;
        if (ex + 3 * s < row_end[row] + 6 * s)
            row = 1 - row;
        if (ex + 3 * s < row_end[row] + 6 * s || ex + tw > cx + cw - 60 * s)
            continue; /* no room, or into the "t_end ms" label */
        add_text(b, ex + 3 * s, cy + ch + (row ? 32 : 18) * s, 11, false, MOLE_ANCHOR_LEFT,
                 COL_MUTED, "%s", name);
        row_end[row] = ex + 3 * s + tw;
        shown++;
    }
    /* the traces, decimated to about one point per 2 px */
    MoleRgba cols[3] = {COL_SUPPRESSOR, COL_HAMMER, COL_HOUSING_CUT};
    double step_t = t_end / (cw / (2.0 * s));
    /* the paper's model drops the hammer at the impact (eq. 5): its trace ends there */
    bool drops_hammer = v->p.stop == MOLE_STOP_PAPER && v->stroke.impacts > 0;
    for (int i = 0; i < 3; i++) {
        double px_prev = 0, py_prev = 0;
        bool have = false;
        double t_stop = i == 1 && drops_hammer ? mole_min(t, v->stroke.first_impact) : t;
        for (double tt = 0; tt <= t_stop + 1e-12 && tt <= t_end + 1e-12; tt += step_t) {
            double xs[3], vs[3];
            state_at(tr, mole_min(tt, t_stop), xs, vs);
            double px = cx + cw * mole_min(tt, t_stop) / t_end;
            double py = cy + ch * (hi - xs[i] / MOLE_MM) / (hi - lo);
            if (have)
                add_line(b, px_prev, py_prev, px, py, (i == 2 ? 2.6 : 1.8) * s, cols[i]);
            px_prev = px, py_prev = py, have = true;
            if (tt >= t_stop)
                break;
        }
        if (have) {
            double xs[3], vs[3];
            state_at(tr, t_stop, xs, vs);
            double px = cx + cw * mole_min(t_stop, t_end) / t_end;
            double py = cy + ch * (hi - xs[i] / MOLE_MM) / (hi - lo);
            add_line(b, px_prev, py_prev, px, py, (i == 2 ? 2.6 : 1.8) * s, cols[i]);
        }
    }
    /* the cursor */
    double tx = cx + cw * mole_min(t, t_end) / t_end;
    add_line(b, tx, cy - 2 * s, tx, cy + ch, 1.6 * s, rgba(0.1f, 0.1f, 0.1f, 0.6f));
    /* legend */
    const char* names[3] = {"suppressor x0", drops_hammer ? "hammer x1 (to impact)" : "hammer x1",
                            "housing x2"};
    double lx = cx + cw, ly = cy - 14 * s;
    for (int i = 2; i >= 0; i--) {
        lx -= mole_render_text_width(b->r, names[i], 12 * s, false) + 23 * s;
        add_line(b, lx, ly, lx + 18 * s, ly, 3 * s, cols[i]);
        add_text(b, lx + 23 * s, ly + 4 * s, 12, false, MOLE_ANCHOR_LEFT, COL_TEXT, "%s", names[i]);
        lx -= 22 * s;
    }
}

/* builds everything frame `t` shows; rate is the playback slow-down for the overlay (0 for
 * a still); r measures text for the layout */
static void build_frame(FrameBuild* b, MoleRenderer* r, const View* v, double t, double rate, int w,
                        int h)
{
    memset(&b->frame, 0, sizeof b->frame);
    b->r = r;
    b->label_count = 0;
    b->w = w, b->h = h;
    b->s = h / 720.0;
    if (w / 1280.0 < b->s)
        b->s = w / 1280.0;
    double s = b->s;
    b->frame.camera = camera_for(v, w, h);
    b->frame.background_top = rgba(0.97f, 0.975f, 0.985f, 1);
    b->frame.background_bottom = rgba(0.86f, 0.875f, 0.90f, 1);
    b->frame.shapes = b->shapes, b->frame.rects = b->rects;
    b->frame.lines = b->lines, b->frame.texts = b->texts;

    const MoleGeometry* g = &v->g;
    double x[3], vel[3];
    view_state(v, t, x, vel);
    double half = 0.5 * g->housing_length, R = g->housing_radius, ri = g->housing_inner_radius;
    double x2 = x[2];
    double house0 = -half + x2, house1 = half + x2;
    double supp_c = v->centre[0] + x[0], supp0 = supp_c - 0.5 * g->suppressor_length,
           supp1 = supp_c + 0.5 * g->suppressor_length;
    /* the force spring cannot be squeezed below a quarter of its length at release: the
     * paper's model drops the hammer after the impact (eq. 5), so its coordinate may run on
     * through the suppressor; the picture keeps the hammer against the spring instead */
    double spring_free = g->force_spring_length + v->p.preload;
    bool hammer_dropped =
        v->p.stop == MOLE_STOP_PAPER && v->stroke.impacts > 0 && t > v->stroke.first_impact;
    double hammer_c = v->centre[1] + x[1];
    double hammer0_min = supp1 + 0.25 * g->force_spring_length;
    if (hammer_c - 0.5 * g->hammer_length < hammer0_min)
        hammer_c = hammer0_min + 0.5 * g->hammer_length;
    double hammer0 = hammer_c - 0.5 * g->hammer_length, hammer1 = hammer_c + 0.5 * g->hammer_length;
    b->hammer_x = hammer_c;
    double plug1 = house0 + g->plug_thickness, anvil0 = house1 - g->anvil_thickness;

    /* the sliding bar the housing rests on, and the block of regolith ahead of the nose; the
     * block is cut at the axis plane like the housing, and holds the hole the nose has made */
    double bar_top = -R, bar_bot = -R - 0.008;
    double face = half, far = v->x_max + 0.05, ground = bar_bot - 0.006, top = R + 0.022;
    add_box(b, v->x_min - 0.05, bar_bot, -0.010, face, bar_top, 0.010, COL_BAR);
    double deepest = 0.0;
    for (size_t k = 0; k < v->traj->count && v->traj->t[k] <= t; k++)
        deepest = mole_max(deepest, v->traj->x[2][k]);
    deepest = mole_max(deepest, x2);
    if (deepest > 1e-4) {
        add_box(b, face, R, -0.035, face + deepest, top, 0.0, COL_REGOLITH);
        add_box(b, face, ground, -0.035, face + deepest, -R, 0.0, COL_REGOLITH);
        MoleRenderShape* bore =
            add_shape(b, MOLE_SHAPE_TUBE, face, face + deepest, R + 0.004, COL_REGOLITH_CUT);
        bore->inner_radius = R, bore->flags = MOLE_SHAPE_BACK_HALF;
        bore->cut_color = COL_REGOLITH;
    }
    add_box(b, face + deepest, ground, -0.035, far, top, 0.0, COL_REGOLITH);

    /* the housing cut away (back half with its wall in section), a glassy front half */
    MoleRenderShape* hs = add_shape(b, MOLE_SHAPE_TUBE, house0, house1, R, COL_HOUSING);
    hs->inner_radius = ri, hs->flags = MOLE_SHAPE_BACK_HALF, hs->cut_color = COL_HOUSING_CUT;
    MoleRenderShape* an = add_shape(b, MOLE_SHAPE_CYLINDER, anvil0, house1, ri, COL_STEEL_DARK);
    an->flags = MOLE_SHAPE_BACK_HALF;
    MoleRenderShape* pl = add_shape(b, MOLE_SHAPE_CYLINDER, house0, plug1, ri, COL_STEEL_DARK);
    pl->flags = MOLE_SHAPE_BACK_HALF;
    /* the bodies inside, whole */
    add_shape(b, MOLE_SHAPE_CYLINDER, supp0, supp1, g->suppressor_radius, COL_SUPPRESSOR);
    add_shape(b, MOLE_SHAPE_CYLINDER, hammer0, hammer1, g->hammer_radius, COL_HAMMER);
    /* brake spring k0: two-sided, from the plug to the suppressor's rear */
    MoleRenderShape* k0 = add_shape(b, MOLE_SHAPE_COIL, plug1, supp0, 0.0115, COL_BRAKE);
    k0->inner_radius = 0.0016, k0->turns = 11;
    /* force spring k1: sits on the suppressor; compression only, so past its free length
     * the hammer leaves it */
    double k1_end = mole_min(hammer0, supp1 + spring_free);
    MoleRenderShape* k1 = add_shape(b, MOLE_SHAPE_COIL, supp1, k1_end, 0.0120, COL_FORCE);
    k1->inner_radius = 0.0021, k1->turns = 6;
    MoleRenderShape* glass =
        add_shape(b, MOLE_SHAPE_TUBE, house0, house1, R, rgba(0.75f, 0.82f, 0.92f, 0.13f));
    glass->inner_radius = ri, glass->flags = MOLE_SHAPE_FRONT_HALF;

    /* millimetre scale fixed to the world below the bar: 0 at the housing's nose at
     * release, ticks every 10 mm, longer ones with numbers every 50 mm */
    double py0[2], py1[2];
    to_px(b, 0, ground, py0);
    double ruler_y = py0[1] + 52 * s;
    double r0 = ceil((v->x_min - half) / 0.01) * 0.01, r1 = v->x_max - half;
    to_px(b, r0 + half, 0, py0);
    to_px(b, r1 + half, 0, py1);
    add_line(b, py0[0], ruler_y, py1[0], ruler_y, 1.4 * s, COL_TEXT);
    for (long k = lround(r0 / 0.01); k * 0.01 <= r1 + 1e-9; k++) {
        double px[2];
        to_px(b, half + k * 0.01, 0, px);
        bool major = k % 5 == 0;
        add_line(b, px[0], ruler_y, px[0], ruler_y + (major ? 10 : 5) * s, 1.2 * s, COL_TEXT);
        if (major)
            add_text(b, px[0], ruler_y + 24 * s, 12, false, MOLE_ANCHOR_CENTER, COL_TEXT, "%s%ld",
                     k > 0   ? "+"
                     : k < 0 ? "\xe2\x88\x92"
                             : "",
                     labs(k) * 10);
    }
    add_text(b, py1[0] - 6 * s, ruler_y - 6 * s, 12, true, MOLE_ANCHOR_RIGHT, COL_TEXT, "mm");
    /* where the nose started, and where it is: the housing's displacement on the scale */
    double nose0[2], nose[2];
    to_px(b, half, 0, nose0);
    to_px(b, house1, 0, nose);
    add_line(b, nose0[0], ruler_y - 14 * s, nose0[0], ruler_y, 1.6 * s, COL_MUTED);
    add_line(b, nose0[0], ruler_y - 7 * s, nose[0], ruler_y - 7 * s, 4 * s, COL_HOUSING_CUT);
    add_line(b, nose[0], ruler_y - 16 * s, nose[0], ruler_y + 2 * s, 2.4 * s, COL_HOUSING_CUT);

    /* labels: bodies above the mole, springs and fixtures below */
    double axis_px[2];
    to_px(b, 0, R, axis_px);
    double row_up = axis_px[1] - 34 * s;
    to_px(b, 0, ground, axis_px);
    double row_dn = axis_px[1] + 30 * s;
    label(b, supp_c, g->suppressor_radius, row_up, "suppressor M0", COL_SUPPRESSOR);
    label(b, hammer_c, g->hammer_radius, row_up,
          hammer_dropped ? "hammer M1 (out of the model)" : "hammer M1", COL_HAMMER);
    label(b, house1 - 0.5 * g->anvil_thickness, ri, row_up - 24 * s, "anvil", COL_HOUSING_CUT);
    label(b, house0 + 0.045, R, row_up, "housing M2 (cut open)", COL_HOUSING_CUT);
    label(b, 0.5 * (plug1 + supp0), -0.0115, row_dn, "brake spring k0", COL_BRAKE);
    label(b, 0.5 * (supp1 + k1_end), -0.012, row_dn, "force spring k1", COL_FORCE);
    label(b, house0 + 0.5 * g->plug_thickness, -ri, row_dn, "rear plug", COL_HOUSING_CUT);
    /* the block stands still: its name sits on it, at the far end the nose never reaches */
    double block_px[2];
    to_px(b, face, ground, block_px);
    MoleRenderText* rt = add_text(b, w - 18 * s, block_px[1] - 12 * s, 15, true, MOLE_ANCHOR_RIGHT,
                                  rgba(0.30f, 0.23f, 0.15f, 1), "regolith block (resistance N)");
    rt->box = rgba(1, 0.97f, 0.90f, 0.55f);

    /* the overlay: what, when, which phase, how far */
    double tx = 26 * s;
    add_text(b, tx, 38 * s, 24, true, MOLE_ANCHOR_LEFT, COL_TEXT,
             "One hammer stroke of a mole penetrator");
    add_text(b, tx, 64 * s, 15, false, MOLE_ANCHOR_LEFT, COL_MUTED,
             "%s engine \xc2\xb7 M0 %.3g kg, M1 %.3g kg, M2 %.3g kg \xc2\xb7 k0 %.3g N/mm, "
             "k1 %.3g N/mm \xc2\xb7 N %.3g N",
             mole_engine_name(v->stroke.engine), v->p.M0, v->p.M1, v->p.M2, v->p.k0 / MOLE_N_PER_MM,
             v->p.k1 / MOLE_N_PER_MM, v->p.N);
    char name[64], line1[120], line2[120];
    phase_text(v, t, vel, name, sizeof name, line1, line2, sizeof line1);
    bool impact = strcmp(name, "IMPACT") == 0;
    MoleRenderText* ph =
        add_text(b, tx, 104 * s, 22, true, MOLE_ANCHOR_LEFT,
                 impact ? rgba(1, 1, 1, 1) : rgba(0.10f, 0.25f, 0.55f, 1), "%s", name);
    if (impact)
        ph->box = COL_HAMMER;
    add_text(b, tx, 130 * s, 16, false, MOLE_ANCHOR_LEFT, COL_TEXT, "%s", line1);
    add_text(b, tx, 152 * s, 16, false, MOLE_ANCHOR_LEFT, COL_TEXT, "%s", line2);
    /* the readout, top right */
    double rx = w - 26 * s;
    add_text(b, rx, 38 * s, 24, true, MOLE_ANCHOR_RIGHT, COL_TEXT, "t = %.3f ms", t * 1e3);
    if (rate <= 0)
        add_text(b, rx, 64 * s, 15, false, MOLE_ANCHOR_RIGHT, COL_MUTED, "still frame");
    else if (rate > 1.0001)
        add_text(b, rx, 64 * s, 15, false, MOLE_ANCHOR_RIGHT, COL_MUTED,
                 "playback %.0f\xc3\x97 slower than real time", rate);
    else
        add_text(b, rx, 64 * s, 15, false, MOLE_ANCHOR_RIGHT, COL_MUTED, "playback real time");
    add_text(b, rx, 104 * s, 22, true, MOLE_ANCHOR_RIGHT, COL_TEXT, "housing x2 = %+.2f mm",
             x2 / MOLE_MM);
    add_text(b, rx, 130 * s, 16, false, MOLE_ANCHOR_RIGHT, COL_TEXT, "housing v2 = %+.3f m/s",
             vel[2]);
    if (hammer_dropped)
        add_text(b, rx, 152 * s, 16, false, MOLE_ANCHOR_RIGHT, COL_MUTED,
                 "hammer: left the model at the impact");
    else
        add_text(b, rx, 152 * s, 16, false, MOLE_ANCHOR_RIGHT, COL_TEXT, "hammer v1 = %+.3f m/s",
                 vel[1]);

    /* the live chart along the bottom */
    double cy = ruler_y + 62 * s;
    double chh = h - cy - 48 * s;
    if (chh > 60 * s)
        chart(b, v, t, 80 * s, cy, w - 130 * s, chh);
}

/* ---- playback schedule ------------------------------------------------------------------- */

typedef struct Schedule {
    double* t;    /* s of stroke time, per frame */
    double* rate; /* slow-down factor shown in the overlay, per frame */
    size_t count;
} Schedule;

typedef struct PlaybackArgs {
    double fps, slowmo, impact_slowmo, impact_window, hold;
} PlaybackArgs;

static void schedule_free(Schedule* s)
{
    free(s->t), free(s->rate);
    memset(s, 0, sizeof *s);
}

static bool schedule_push(Schedule* s, size_t* cap, double t, double rate)
{
    if (s->count == *cap) {
        size_t n = *cap ? 2 * *cap : 256;
        double* a = realloc(s->t, n * sizeof *a);
        if (!a)
            return false;
        s->t = a;
        double* r = realloc(s->rate, n * sizeof *r);
        if (!r)
            return false;
        s->rate = r;
        *cap = n;
    }
    s->t[s->count] = t, s->rate[s->count] = rate;
    s->count++;
    return true;
}

/* the slow-down at stroke time t: --slowmo, or --impact-slowmo near an impact */
static double rate_at(const View* v, const PlaybackArgs* pa, double t)
{
    double rate = pa->slowmo;
    if (pa->impact_slowmo > rate)
        for (int i = 0; i < v->stroke.event_count; i++)
            if (v->stroke.events[i].kind == MOLE_EV_IMPACT &&
                fabs(t - v->stroke.events[i].t) <= pa->impact_window)
                rate = pa->impact_slowmo;
    return rate;
}

/* frames evenly spaced in playback time: each advances the stroke by 1 / (fps rate). In an
 * impact's slowed window the frames sit on a lattice through the impact instant, so the
 * strike is always on a frame and the spacing stays even up to it and after it */
static bool schedule_playback(Schedule* s, const View* v, const PlaybackArgs* pa)
{
    size_t cap = 0;
    double t_end = v->stroke.t_end;
    bool slowed = pa->impact_slowmo > pa->slowmo && pa->impact_window > 0;
    double dtw = slowed ? 1.0 / (pa->fps * pa->impact_slowmo) : 0.0;
    for (double t = 0.0; t < t_end;) {
        double rate = rate_at(v, pa, t);
        if (!schedule_push(s, &cap, t, rate))
            return false;
        double next = t + 1.0 / (pa->fps * rate);
        for (int i = 0; i < v->stroke.event_count; i++) {
            if (v->stroke.events[i].kind != MOLE_EV_IMPACT)
                continue;
            double te = v->stroke.events[i].t, ws = te - pa->impact_window;
            /* entering the window: the first lattice point te - k dtw at or after its start */
            if (slowed && t < ws && next > ws) {
                double first = te - floor((te - ws) / dtw) * dtw;
                if (first > t && first < next)
                    next = first;
            }
            /* never step over the impact itself; snap rounding onto it */
            if (te > t && (te < next || fabs(next - te) < 1e-9 * (1.0 + te)))
                next = te;
        }
        t = next;
    }
    long hold = lround(pa->hold * pa->fps);
    for (long i = 0; i <= hold; i++)
        if (!schedule_push(s, &cap, t_end, rate_at(v, pa, t_end)))
            return false;
    return true;
}

/* "0.001,0.017" -> times */
static int schedule_times(Schedule* s, const View* v, const char* list, double t_max)
{
    size_t cap = 0;
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", list);
    char* save = NULL;
    for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double t = NAN;
        /* an event's name stands for its first time, `end` for the end of the stroke */
        if (strcmp(tok, "end") == 0)
            t = v->stroke.t_end;
        for (int k = 0; k < MOLE_EV_KIND_COUNT && isnan(t); k++)
            if (strcmp(tok, mole_event_name((MoleEventKind)k)) == 0) {
                t = event_time(&v->stroke, (MoleEventKind)k);
                if (isnan(t))
                    return cli_usage_error("--times: this stroke has no '%s' event", tok);
            }
        if (isnan(t) && (!mole_parse_double(tok, &t) || t < 0 || t > t_max))
            return cli_usage_error("--times: '%s' is neither a time from 0 to t_max %g s nor "
                                   "an event (release, impact, stop, ..., end)",
                                   tok, t_max);
        /* rate 0: a still, not part of a playback */
        if (!schedule_push(s, &cap, t, 0.0))
            return cli_usage_error("--times: out of memory");
    }
    if (s->count == 0)
        return cli_usage_error("--times needs at least one time");
    return 0;
}

/* ---- the command ------------------------------------------------------------------------- */

typedef struct RenderArgs {
    CliRunArgs run;
    const char* out;
    const char* video;
    const char* times;
    int w, h, samples;
    PlaybackArgs play;
} RenderArgs;

static int parse_size(const char* text, int* w, int* h)
{
    char extra;
    if (sscanf(text, "%dx%d%c", w, h, &extra) != 2 || *w < 16 || *h < 16 || *w > 8192 || *h > 8192)
        return cli_usage_error("--size must be WxH with each side 16 to 8192 px (got '%s')", text);
    return 0;
}

static int parse_number(const char* flag, const char* text, double lo, double hi, double* out)
{
    double v;
    if (!mole_parse_double(text, &v) || !(v >= lo) || !(v <= hi))
        return cli_usage_error("%s must be a number from %g to %g (got '%s')", flag, lo, hi, text);
    *out = v;
    return 0;
}

/* render's own flags are taken out first; the rest (scene, --engine, --set, --stop, --dt)
 * go to the shared parser */
static int parse_render_args(int argc, char** argv, RenderArgs* a)
{
    memset(a, 0, sizeof *a);
    a->w = 1280, a->h = 720, a->samples = 4;
    a->play = (PlaybackArgs){
        .fps = 30, .slowmo = 20, .impact_slowmo = 100, .impact_window = 0.002, .hold = 1.0};
    char* rest[256];
    int n = 0;
    rest[n++] = argv[0], rest[n++] = argv[1];
    for (int i = 2; i < argc; i++) {
        const char* f = argv[i];
        bool ours = strcmp(f, "--video") == 0 || strcmp(f, "--size") == 0 ||
                    strcmp(f, "--fps") == 0 || strcmp(f, "--slowmo") == 0 ||
                    strcmp(f, "--impact-slowmo") == 0 || strcmp(f, "--impact-window") == 0 ||
                    strcmp(f, "--hold") == 0 || strcmp(f, "--times") == 0 ||
                    strcmp(f, "--samples") == 0;
        if (!ours) {
            if (n >= 255)
                return cli_usage_error("too many arguments");
            rest[n++] = argv[i];
            continue;
        }
        if (i + 1 >= argc)
            return cli_usage_error("%s needs a value", f);
        const char* val = argv[++i];
        int rc = 0;
        double d = 0;
        if (strcmp(f, "--video") == 0)
            a->video = val;
        else if (strcmp(f, "--times") == 0)
            a->times = val;
        else if (strcmp(f, "--size") == 0)
            rc = parse_size(val, &a->w, &a->h);
        else if (strcmp(f, "--fps") == 0)
            rc = parse_number(f, val, 1, 240, &a->play.fps);
        else if (strcmp(f, "--slowmo") == 0)
            rc = parse_number(f, val, 1, 1e6, &a->play.slowmo);
        else if (strcmp(f, "--impact-slowmo") == 0)
            rc = parse_number(f, val, 0, 1e6, &a->play.impact_slowmo);
        else if (strcmp(f, "--impact-window") == 0)
            rc = parse_number(f, val, 0, 10, &a->play.impact_window);
        else if (strcmp(f, "--hold") == 0)
            rc = parse_number(f, val, 0, 60, &a->play.hold);
        else if ((rc = parse_number(f, val, 0, 64, &d)) == 0)
            a->samples = (int)d;
        if (rc)
            return rc;
    }
    int rc = cli_parse_run_args(n, rest, 2, "--engine --stop --set --dt --out", &a->run);
    if (rc)
        return rc;
    a->out = a->run.out;
    if (a->run.scene_count != 1)
        return cli_usage_error("render takes exactly one SCENE (see molesim render --help)");
    if (!a->out && !a->video)
        return cli_usage_error("render needs --out DIR (PNG frames) or --video FILE.mp4|.gif");
    return 0;
}

/* frames.csv: the stroke time and the bodies' positions of every frame, and where the
 * hammer's centre is drawn in the image (column, and the row of the mole's axis), so tests
 * and users can match frames to the simulation */
static void frames_csv_row(FILE* f, size_t i, double t, double rate, const View* v,
                           const FrameBuild* b)
{
    double x[3], vel[3];
    state_at(v->traj, t, x, vel);
    double px[2], per_mm[2], origin[2];
    to_px(b, b->hammer_x, 0.0, px);
    to_px(b, 0.001, 0.0, per_mm);
    to_px(b, 0.0, 0.0, origin);
    fprintf(f, "%zu,%.9g,%.6g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n", i, t, rate, x[0] / MOLE_MM,
            x[1] / MOLE_MM, x[2] / MOLE_MM, b->hammer_x / MOLE_MM, px[0], px[1],
            per_mm[0] - origin[0]);
}

int cmd_render(int argc, char** argv)
{
    for (int i = 2; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(HELP, stdout);
            return CLI_EXIT_OK;
        }
    RenderArgs a;
    int rc = parse_render_args(argc, argv, &a);
    if (rc)
        return rc;
    View v;
    if ((rc = view_init(&v, &a.run, a.run.scenes[0])))
        return rc;
    Schedule sched = {0};
    if (a.times) {
        rc = schedule_times(&sched, &v, a.times, v.p.t_max);
    } else if (!schedule_playback(&sched, &v, &a.play)) {
        rc = cli_usage_error("out of memory planning the frames");
    }
    MoleError err = {{0}};
    MoleRenderer* r = NULL;
    MoleVideo* video = NULL;
    FrameBuild* b = NULL;
    uint8_t* img = NULL;
    FILE* csv = NULL;
    MoleStatus st = MOLE_OK;
    if (rc)
        goto done;
    MoleRendererDef def = mole_renderer_default();
    def.width = a.w, def.height = a.h, def.samples = a.samples;
    b = malloc(sizeof *b);
    img = malloc((size_t)a.w * (size_t)a.h * 4);
    if (!b || !img) {
        rc = cli_usage_error("out of memory for %dx%d frames", a.w, a.h);
        goto done;
    }
    if (a.out) {
        char path[4200];
        if ((st = mole_mkdir_p(a.out, &err)) != MOLE_OK)
            goto done;
        snprintf(path, sizeof path, "%s/frames.csv", a.out);
        if (!(csv = fopen(path, "w"))) {
            st = mole_error(&err, MOLE_ERR_IO, "cannot write %s", path);
            goto done;
        }
        fprintf(csv, "# molesim %s scene=%s engine=%s render %dx%d\n", MOLE_VERSION, v.scene,
                mole_engine_name(v.stroke.engine), a.w, a.h);
        fprintf(csv, "frame,t_s,slowmo,x0_mm,x1_mm,x2_mm,hammer_drawn_mm,hammer_px,axis_py,"
                     "px_per_mm\n");
    }
    /* the video first: a missing ffmpeg is reported before any rendering work */
    if (a.video && !(video = mole_video_open(a.video, a.w, a.h, a.play.fps, &err))) {
        st = MOLE_ERR_INVALID; /* every reason is exit code 2: bad path, name or no ffmpeg */
        goto done;
    }
    if (!(r = mole_renderer_create(&def, &err))) {
        st = MOLE_ERR_UNSUPPORTED;
        goto done;
    }
    double t0 = mole_wall_seconds(), t_shown = t0;
    bool progress = isatty(STDERR_FILENO);
    for (size_t i = 0; i < sched.count; i++) {
        /* progress on a terminal only, a few times a second */
        double now = mole_wall_seconds();
        if (progress && i > 0 && now - t_shown > 0.25) {
            double rate = (double)i / (now - t0);
            fprintf(stderr, "\rrender: %zu/%zu frames, %.1f frames/s, %.0f s left   ", i,
                    sched.count, rate, (double)(sched.count - i) / rate);
            t_shown = now;
        }
        build_frame(b, r, &v, sched.t[i], sched.rate[i], a.w, a.h);
        if ((st = mole_render_frame(r, &b->frame, img, &err)) != MOLE_OK)
            goto done;
        if (video && (st = mole_video_write(video, img, &err)) != MOLE_OK)
            goto done;
        if (a.out) {
            char path[4200];
            snprintf(path, sizeof path, "%s/frame_%05zu.png", a.out, i);
            if ((st = mole_png_write(path, img, a.w, a.h, &err)) != MOLE_OK)
                goto done;
            frames_csv_row(csv, i, sched.t[i], sched.rate[i], &v, b);
        }
    }
    if (video) {
        st = mole_video_close(video, &err);
        video = NULL;
        if (st != MOLE_OK)
            goto done;
    }
    if (progress)
        fputs("\r\033[K", stderr); /* clear the progress line */
    fprintf(stderr, "molesim: %zu frames %dx%d (%d-sample MSAA) in %.2f s%s%s%s%s\n", sched.count,
            a.w, a.h, mole_renderer_samples(r), mole_wall_seconds() - t0, a.out ? ", PNG in " : "",
            a.out ? a.out : "", a.video ? ", video " : "", a.video ? a.video : "");
done:
    if (video)
        mole_video_close(video, NULL);
    if (csv && fclose(csv) != 0 && st == MOLE_OK)
        st = mole_error(&err, MOLE_ERR_IO, "cannot write %s/frames.csv", a.out);
    mole_renderer_destroy(r);
    free(img);
    free(b);
    schedule_free(&sched);
    view_deinit(&v);
    if (rc)
        return rc;
    return st == MOLE_OK ? CLI_EXIT_OK : cli_fail(st, &err);
}

/* ---- bench ------------------------------------------------------------------------------- */

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* design.md 5: a 1280x720 anti-aliased frame < 40 ms (median; the first, which compiles
 * the shaders and rasterises the glyphs, apart) and a 300-frame MP4 < 30 s */
void cli_bench_render(FILE* out)
{
    CliRunArgs a;
    char* argv[] = {"molesim", "render", NULL};
    if (cli_parse_run_args(2, argv, 2, "", &a) != 0)
        return;
    View v;
    if (view_init(&v, &a, NULL) != 0)
        return;
    MoleError err = {{0}};
    MoleRendererDef def = mole_renderer_default();
    FrameBuild* b = malloc(sizeof *b);
    uint8_t* img = malloc((size_t)def.width * (size_t)def.height * 4);
    double t_create = mole_wall_seconds();
    MoleRenderer* r = b && img ? mole_renderer_create(&def, &err) : NULL;
    t_create = mole_wall_seconds() - t_create;
    if (!r) {
        fprintf(out, "render: unavailable (%s)\n", err.msg[0] ? err.msg : "out of memory");
        goto done;
    }
    fprintf(out, "render: %s, %dx%d, %d-sample MSAA\n", mole_renderer_gl_info(r), def.width,
            def.height, mole_renderer_samples(r));
    enum { RUNS = 40 };
    double samples[RUNS], build[RUNS], first = 0;
    /* CPU time of the whole process (llvmpipe's raster threads included): the work a frame
     * costs, which a loaded machine does not inflate the way it does wall time */
    double cpu0 = 0;
    for (int i = 0; i <= RUNS; i++) {
        if (i == 1)
            cpu0 = cpu_seconds();
        double t = v.stroke.t_end * (i % 20) / 19.0;
        double t0 = mole_wall_seconds();
        build_frame(b, r, &v, t, 20, def.width, def.height);
        double t1 = mole_wall_seconds();
        if (mole_render_frame(r, &b->frame, img, &err) != MOLE_OK) {
            fprintf(out, "render: frame failed: %s\n", err.msg);
            goto done;
        }
        double t2 = mole_wall_seconds();
        if (i == 0)
            first = t2 - t0;
        else
            samples[i - 1] = t2 - t0, build[i - 1] = t1 - t0;
    }
    double cpu = (cpu_seconds() - cpu0) / RUNS;
    MoleSpread sp = mole_spread(samples, RUNS), bs = mole_spread(build, RUNS);
    fprintf(out, "  context + framebuffers + fonts   %8.2f ms\n", t_create * 1e3);
    fprintf(out, "  first frame (shaders, glyphs)    %8.2f ms\n", first * 1e3);
    fprintf(out, "  frame median                     %8.2f ms  (p10 %.2f, p90 %.2f; goal < 40)\n",
            sp.median * 1e3, sp.p10 * 1e3, sp.p90 * 1e3);
    fprintf(out, "    of which building the description %5.2f ms\n", bs.median * 1e3);
    fprintf(out, "  CPU per frame (all threads)      %8.2f ms  (%ld cores)\n", cpu * 1e3,
            sysconf(_SC_NPROCESSORS_ONLN));
    /* the MP4: 300 frames through the ffmpeg pipe, rendering and encoding overlapped */
    char exe[4096];
    if (!mole_ffmpeg_path(exe, sizeof exe)) {
        fprintf(out, "  300-frame MP4                    skipped (no ffmpeg on PATH)\n");
        goto done;
    }
    char path[256];
    snprintf(path, sizeof path, "/tmp/molesim-bench-%ld.mp4", (long)getpid());
    double t0 = mole_wall_seconds();
    MoleVideo* video = mole_video_open(path, def.width, def.height, 30, &err);
    MoleStatus st = video ? MOLE_OK : MOLE_ERR_IO;
    for (int i = 0; st == MOLE_OK && i < 300; i++) {
        build_frame(b, r, &v, v.stroke.t_end * i / 299.0, 20, def.width, def.height);
        st = mole_render_frame(r, &b->frame, img, &err);
        if (st == MOLE_OK)
            st = mole_video_write(video, img, &err);
    }
    MoleStatus cst = mole_video_close(video, st == MOLE_OK ? &err : NULL);
    double wall = mole_wall_seconds() - t0;
    remove(path);
    if (st != MOLE_OK || cst != MOLE_OK)
        fprintf(out, "  300-frame MP4                    failed: %s\n", err.msg);
    else
        fprintf(out, "  300-frame MP4 (libx264)          %8.2f s   (goal < 30)\n", wall);
done:
    mole_renderer_destroy(r);
    free(img);
    free(b);
    view_deinit(&v);
}

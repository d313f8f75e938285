/* cli: `molesim render SCENE`: frames and videos of one stroke, and the render benchmark.
 *
 * The command runs the stroke, asks viz (molesim/viz.h) for the playback schedule and each
 * frame's description, and hands the descriptions to the drawing module (molesim/render.h),
 * which it opens only here: commands that do not draw never load OSMesa. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "molesim/render.h"
#include "molesim/viz.h"

static const char HELP[] =
    "usage: molesim render SCENE [--engine analytic|rk45|ode] [--set KEY=VALUE]...\n"
    "                      [--out DIR] [--video FILE.mp4|FILE.gif] [--size WxH] [--fps N]\n"
    "                      [--slowmo X] [--impact-slowmo Y] [--impact-window SECONDS]\n"
    "                      [--hold SECONDS] [--max-length SECONDS] [--times T1,T2,...]\n"
    "                      [--aa fxaa|msaa|none] [--samples N]\n"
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
    "  --max-length S      the longest playback, seconds of video (default 30, applied when\n"
    "                      neither --slowmo nor --impact-slowmo is given): a longer stroke\n"
    "                      plays faster outside the impact windows; 0 = every frame at the\n"
    "                      slow-down asked\n"
    "  --times T1,T2,...   render only these stroke times instead of a playback: seconds,\n"
    "                      or an event's name (release, impact, stop, ...) or end\n"
    "  --aa MODE           anti-aliasing: fxaa (default: FXAA 3.11 over the scene, the overlay\n"
    "                      drawn after it, unfiltered), msaa (the whole frame multisampled),\n"
    "                      none\n"
    "  --samples N         MSAA samples (default 4, clamped to what the driver offers);\n"
    "                      implies --aa msaa\n"
    "At least one of --out and --video is needed. Exit codes: 0 ok, 1 the stroke failed,\n"
    "2 bad input or usage (also a missing ffmpeg).\n"
    "\n"
    "usage: molesim render SCENE --drive [molesim drive's options: --until, --mode, --rule,\n"
    "                      --start-depth, --max-strokes, --refusal-set, ...] [--every N]\n"
    "                      [--slow-strokes S1,S2,...] [--out DIR] [--video FILE] [--size WxH]\n"
    "                      [--fps N] [--slowmo X] [--impact-slowmo Y] [--hold S] [--max-length S]\n"
    "\n"
    "A drive's time-lapse (issue 10): runs `molesim drive SCENE ...` and draws the mole\n"
    "entering the bed, one frame after every --every strokes (default 1) and after the last:\n"
    "the soil's layers with their q and tau, the bore, a depth gauge, the stroke counter and\n"
    "a live chart of depth against strokes. Each of --slow-strokes (up to 8) plays first in\n"
    "slow motion from its trajectory, as `render` plays one stroke (--slowmo, --impact-slowmo,\n"
    "each within --max-length), with the full stroke's contacts. frames.csv: per frame the\n"
    "strokes done, the slow stroke played (0: none) and its time, the tip's depth, the tip's\n"
    "and the gauge marker's image columns, px_per_mm.\n";

/* the stroke and its trajectory, recorded finely enough for the frames */
typedef struct Shown {
    MoleVizView view;
    MoleTrajectory* traj; /* owned */
} Shown;

/* loads the scene, checks that its layout can be drawn, runs the engine; an exit code */
static int shown_init(Shown* s, const CliRunArgs* a, const char* scene)
{
    memset(s, 0, sizeof *s);
    MoleParams p;
    int rc = cli_load_params(a, scene, &p);
    if (rc)
        return rc;
    MoleError err = {{0}};
    MoleStatus st = mole_viz_view_init(&s->view, &p, &err);
    if (st != MOLE_OK)
        return cli_fail(st, &err);
    s->traj = mole_traj_create(MOLE_VIZ_FRAME_SAMPLE_DT, p.t_max);
    if (!s->traj)
        return cli_usage_error("t_max %g s is too long to record for rendering", p.t_max);
    MoleStroke stroke;
    st = cli_run_engine(a->engine, &p, a, s->traj, &stroke, &err);
    if (st != MOLE_OK && st != MOLE_ERR_LIMIT) {
        mole_traj_destroy(s->traj);
        s->traj = NULL;
        return cli_fail(st, &err);
    }
    mole_viz_view_set_stroke(&s->view, &stroke, s->traj);
    return 0;
}

static void shown_deinit(Shown* s)
{
    mole_traj_destroy(s->traj);
    s->traj = NULL;
}

/* "0.001,0.017,impact" -> stills (rate 0) */
static int schedule_times(MoleVizSchedule* s, const MoleVizView* v, const char* list)
{
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", list);
    char* save = NULL;
    for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double t;
        MoleError err = {{0}};
        if (mole_viz_time_of(v, tok, &t, &err) != MOLE_OK)
            return cli_usage_error("--times: %s", err.msg);
        if (!mole_viz_schedule_add(s, t, 0.0))
            return cli_usage_error("--times: out of memory");
    }
    if (s->count == 0)
        return cli_usage_error("--times needs at least one time");
    return 0;
}

struct MoleRenderModule* cli_draw_open(void)
{
    MoleError err = {{0}};
    MoleRenderModule* m = mole_render_module_open(getenv("MOLE_RENDER_MODULE"), &err);
    if (!m)
        cli_fail(MOLE_ERR_UNSUPPORTED, &err);
    return m;
}

/* the renderer measures text for the description's layout */
typedef struct Measure {
    const MoleRenderApi* api;
    MoleRenderer* r;
} Measure;

static double measure_text(void* data, const char* text, double size, bool bold)
{
    const Measure* m = data;
    return m->api->text_width(m->r, text, size, bold);
}

/* frames.csv: the stroke time and the bodies' positions of every frame, and where the
 * hammer's centre is drawn in the image (column, and the row of the mole's axis), so tests
 * and users can match frames to the simulation */
static void frames_csv_row(FILE* f, size_t i, double t, double rate, const MoleVizView* v,
                           const MoleVizFrame* b)
{
    double x[3], vel[3];
    mole_viz_state(v, t, x, vel);
    MoleVizFrameMarks m = mole_viz_frame_marks(b);
    fprintf(f, "%zu,%.9g,%.6g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n", i, t, rate, x[0] / MOLE_MM,
            x[1] / MOLE_MM, x[2] / MOLE_MM, m.hammer_drawn / MOLE_MM, m.hammer_px, m.axis_py,
            m.px_per_mm);
}

/* ---- the command ------------------------------------------------------------------------- */

typedef struct RenderArgs {
    CliRunArgs run;
    const char* out;
    const char* video;
    const char* times;
    int w, h, samples;
    MoleAntialias aa;
    bool samples_given, aa_given;
    MoleVizPlayback play;
    double max_length; /* s of video, 0 = no cap */
    bool cap;          /* apply max_length: given, or no slow-down was asked for */
    /* --drive */
    bool drive;
    CliDriveArgs drive_args;
    long every;                   /* a time-lapse frame after every this many strokes */
    long slow[MOLE_VIZ_SLOW_MAX]; /* strokes played in slow motion, increasing */
    int slow_count;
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

/* "1,50,200" -> increasing stroke numbers */
static int parse_slow_strokes(const char* text, RenderArgs* a)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", text);
    char* save = NULL;
    for (char* tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double v;
        if (!mole_parse_double(tok, &v) || v != floor(v) || !(v >= 1) || !(v <= 1e9))
            return cli_usage_error("--slow-strokes takes stroke numbers from 1 (got '%s')", tok);
        if (a->slow_count == MOLE_VIZ_SLOW_MAX)
            return cli_usage_error("--slow-strokes takes at most %d strokes", MOLE_VIZ_SLOW_MAX);
        if (a->slow_count > 0 && !(v > (double)a->slow[a->slow_count - 1]))
            return cli_usage_error("--slow-strokes must increase (got %s after %ld)", tok,
                                   a->slow[a->slow_count - 1]);
        a->slow[a->slow_count++] = (long)v;
    }
    return a->slow_count ? 0 : cli_usage_error("--slow-strokes needs at least one stroke");
}

/* render's own flags are taken out first; the rest (scene, --engine, --set, --stop, --dt,
 * and with --drive the drive's options) go to the shared parsers */
static int parse_render_args(int argc, char** argv, RenderArgs* a)
{
    memset(a, 0, sizeof *a);
    a->w = 1280, a->h = 720, a->samples = 4, a->aa = MOLE_AA_FXAA;
    a->play = mole_viz_playback_default();
    a->max_length = 30;
    a->every = 1;
    bool max_given = false, slowmo_given = false, every_given = false;
    char* rest[256];
    int n = 0;
    rest[n++] = argv[0], rest[n++] = argv[1];
    for (int i = 2; i < argc; i++) {
        const char* f = argv[i];
        if (strcmp(f, "--drive") == 0) {
            a->drive = true;
            continue;
        }
        bool ours = strcmp(f, "--video") == 0 || strcmp(f, "--size") == 0 ||
                    strcmp(f, "--fps") == 0 || strcmp(f, "--slowmo") == 0 ||
                    strcmp(f, "--impact-slowmo") == 0 || strcmp(f, "--impact-window") == 0 ||
                    strcmp(f, "--hold") == 0 || strcmp(f, "--times") == 0 ||
                    strcmp(f, "--max-length") == 0 || strcmp(f, "--samples") == 0 ||
                    strcmp(f, "--aa") == 0 ||
                    strcmp(f, "--every") == 0 || strcmp(f, "--slow-strokes") == 0;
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
            rc = parse_number(f, val, 1, 1e6, &a->play.slowmo), slowmo_given = true;
        else if (strcmp(f, "--impact-slowmo") == 0)
            rc = parse_number(f, val, 0, 1e6, &a->play.impact_slowmo), slowmo_given = true;
        else if (strcmp(f, "--impact-window") == 0)
            rc = parse_number(f, val, 0, 10, &a->play.impact_window);
        else if (strcmp(f, "--hold") == 0)
            rc = parse_number(f, val, 0, 60, &a->play.hold);
        else if (strcmp(f, "--max-length") == 0)
            rc = parse_number(f, val, 0, 1e6, &a->max_length), max_given = true;
        else if (strcmp(f, "--every") == 0) {
            rc = parse_number(f, val, 1, 1e9, &d), every_given = true;
            if (rc == 0 && d != floor(d))
                rc = cli_usage_error("--every must be a whole number of strokes (got '%s')", val);
            a->every = (long)d;
        } else if (strcmp(f, "--slow-strokes") == 0)
            rc = parse_slow_strokes(val, a);
        else if (strcmp(f, "--aa") == 0) {
            a->aa_given = true;
            if (strcmp(val, "fxaa") == 0)
                a->aa = MOLE_AA_FXAA;
            else if (strcmp(val, "msaa") == 0)
                a->aa = MOLE_AA_MSAA;
            else if (strcmp(val, "none") == 0)
                a->aa = MOLE_AA_NONE;
            else
                rc = cli_usage_error("--aa must be fxaa, msaa or none (got '%s')", val);
        } else if ((rc = parse_number(f, val, 0, 64, &d)) == 0)
            a->samples = (int)d, a->samples_given = true;
        if (rc)
            return rc;
    }
    /* --samples alone asks for MSAA, as before there was a choice */
    if (a->samples_given && !a->aa_given)
        a->aa = MOLE_AA_MSAA;
    if (a->samples_given && a->aa != MOLE_AA_MSAA)
        return cli_usage_error("--samples is for --aa msaa (got --aa %s)",
                               mole_antialias_name(a->aa));
    a->cap = a->max_length > 0 && (max_given || !slowmo_given);
    if (!a->drive && (every_given || a->slow_count))
        return cli_usage_error("--every and --slow-strokes are for render --drive");
    int rc;
    if (a->drive) {
        if (a->times)
            return cli_usage_error("--times is for one stroke; render --drive shows strokes "
                                   "(--every, --slow-strokes)");
        if ((rc = cli_parse_drive_args(n, rest, &a->drive_args)))
            return rc;
        if (a->drive_args.find_min)
            return cli_usage_error("render --drive draws a drive, not --find-min-friction");
        if (a->drive_args.run.json)
            return cli_usage_error("render --drive prints no JSON (molesim drive --json does)");
        a->run = a->drive_args.run;
    } else if ((rc = cli_parse_run_args(n, rest, 2, "--engine --stop --set --dt --out", &a->run))) {
        return rc;
    }
    a->out = a->run.out;
    if (a->run.scene_count != 1)
        return cli_usage_error("render takes exactly one SCENE (see molesim render --help)");
    if (!a->out && !a->video)
        return cli_usage_error("render needs --out DIR (PNG frames) or --video FILE.mp4|.gif");
    return 0;
}

/* the frames to draw, whatever they show: a count, the description of frame i, its row of
 * frames.csv */
typedef struct FrameSource {
    size_t count;
    const MoleRenderFrame* (*build)(void* data, size_t i, MoleVizFrame* b, int w, int h,
                                    Measure* m);
    void (*csv_row)(void* data, FILE* f, size_t i, const MoleVizFrame* b);
    const char* csv_columns; /* frames.csv's column line */
    double playback_s;       /* s of playback (0: stills) */
    void* data;
} FrameSource;

/* "FXAA", "4-sample MSAA", "no anti-aliasing": what the renderer does */
static void aa_label(const MoleRenderApi* api, const MoleRenderer* r, char* buf, size_t size)
{
    MoleAntialias aa = api->renderer_antialias(r);
    if (aa == MOLE_AA_MSAA && api->renderer_samples(r) > 0)
        snprintf(buf, size, "%d-sample MSAA", api->renderer_samples(r));
    else
        snprintf(buf, size, "%s", aa == MOLE_AA_FXAA ? "FXAA" : "no anti-aliasing");
}

/* draws every frame of src into --out's PNGs and frames.csv and --video, atomically each; the
 * plan and its cost are printed first. Returns the exit code. */
static int draw_frames(const RenderArgs* a, const MoleRenderApi* api, const FrameSource* src,
                       MoleEngine engine)
{
    MoleError err = {{0}};
    MoleRenderer* r = NULL;
    MoleVideo* video = NULL;
    MoleVizFrame* b = NULL;
    uint8_t* img = NULL;
    MoleAtomicFile csv = {0}; /* frames.csv appears complete or not at all */
    MoleStatus st = MOLE_OK;
    int rc = 0;
    MoleRendererDef def = api->renderer_default();
    def.width = a->w, def.height = a->h, def.samples = a->samples, def.antialias = a->aa;
    b = mole_viz_frame_create();
    img = malloc((size_t)a->w * (size_t)a->h * 4);
    if (!b || !img) {
        rc = cli_usage_error("out of memory for %dx%d frames", a->w, a->h);
        goto done;
    }
    if (a->out) {
        char path[4200];
        if ((st = mole_mkdir_p(a->out, &err)) != MOLE_OK)
            goto done;
        snprintf(path, sizeof path, "%s/frames.csv", a->out);
        if ((st = mole_atomic_open(&csv, path, &err)) != MOLE_OK)
            goto done;
        fprintf(csv.f, "# molesim %s scene=%s engine=%s render %dx%d%s\n", MOLE_VERSION,
                a->run.scenes[0], mole_engine_name(engine), a->w, a->h, a->drive ? " drive" : "");
        fprintf(csv.f, "%s\n", src->csv_columns);
    }
    /* the video first: a missing ffmpeg is reported before any rendering work */
    if (a->video && !(video = api->video_open(a->video, a->w, a->h, a->play.fps, &err))) {
        st = MOLE_ERR_INVALID; /* every reason is exit code 2: bad path, name or no ffmpeg */
        goto done;
    }
    if (!(r = api->renderer_create(&def, &err))) {
        st = MOLE_ERR_UNSUPPORTED;
        goto done;
    }
    Measure measure = {api, r};
    /* the plan and its cost, before the first frame: the last frame drawn to compile the
     * shaders and rasterise the glyphs, then the middle one timed with its PNG (the chart
     * grows along the stroke, so the middle is a typical frame), written under a scratch
     * name that is removed again */
    double per_frame = 0;
    for (int k = 0; k < 2 && src->count > 0; k++) {
        size_t i = k == 0 ? src->count - 1 : src->count / 2;
        double tk = mole_wall_seconds();
        const MoleRenderFrame* frame = src->build(src->data, i, b, a->w, a->h, &measure);
        if ((st = api->render_frame(r, frame, img, &err)) != MOLE_OK)
            goto done;
        if (k == 1 && a->out) {
            char path[4200];
            snprintf(path, sizeof path, "%s/.molesim-estimate.png", a->out);
            if ((st = api->png_write(path, img, a->w, a->h, &err)) != MOLE_OK)
                goto done;
            remove(path);
        }
        per_frame = mole_wall_seconds() - tk;
    }
    fprintf(stderr, "molesim: drawing %zu frames %dx%d", src->count, a->w, a->h);
    if (src->playback_s > 0)
        fprintf(stderr, " (%.1f s of playback at %g fps)", src->playback_s, a->play.fps);
    double eta = per_frame * (double)src->count;
    fprintf(stderr, eta < 10 ? ", about %.2g s" : ", about %.0f s", eta);
    fprintf(stderr, " (%.1f ms a frame here%s)\n", per_frame * 1e3,
            a->video ? ", before video encoding"
            : a->out ? " with its PNG"
                     : "");
    double t0 = mole_wall_seconds(), t_shown = t0;
    bool progress = isatty(STDERR_FILENO);
    for (size_t i = 0; i < src->count; i++) {
        /* progress on a terminal only, a few times a second */
        double now = mole_wall_seconds();
        if (progress && i > 0 && now - t_shown > 0.25) {
            double rate = (double)i / (now - t0);
            fprintf(stderr, "\rrender: %zu/%zu frames, %.1f frames/s, %.0f s left   ", i,
                    src->count, rate, (double)(src->count - i) / rate);
            t_shown = now;
        }
        const MoleRenderFrame* frame = src->build(src->data, i, b, a->w, a->h, &measure);
        if ((st = api->render_frame(r, frame, img, &err)) != MOLE_OK)
            goto done;
        if (video && (st = api->video_write(video, img, &err)) != MOLE_OK)
            goto done;
        if (a->out) {
            char path[4200];
            snprintf(path, sizeof path, "%s/frame_%05zu.png", a->out, i);
            if ((st = api->png_write(path, img, a->w, a->h, &err)) != MOLE_OK)
                goto done;
            src->csv_row(src->data, csv.f, i, b);
        }
    }
    if (video) {
        st = api->video_close(video, &err);
        video = NULL;
        if (st != MOLE_OK)
            goto done;
    }
    if (csv.f && (st = mole_atomic_commit(&csv, &err)) != MOLE_OK)
        goto done;
    if (progress)
        fputs("\r\033[K", stderr); /* clear the progress line */
    char aa[32];
    aa_label(api, r, aa, sizeof aa);
    fprintf(stderr, "molesim: %zu frames %dx%d (%s) in %.2f s%s%s%s%s\n", src->count, a->w, a->h,
            aa, mole_wall_seconds() - t0,
            a->out ? ", PNG in " : "", a->out ? a->out : "", a->video ? ", video " : "",
            a->video ? a->video : "");
done:
    if (video)
        api->video_abort(video);
    if (csv.f)
        mole_atomic_abort(&csv);
    api->renderer_destroy(r);
    free(img);
    mole_viz_frame_destroy(b);
    if (rc)
        return rc;
    return st == MOLE_OK ? CLI_EXIT_OK : cli_fail(st, &err);
}

/* ---- one stroke ---------------------------------------------------------------------------- */

typedef struct StrokeFrames {
    const Shown* shown;
    const MoleVizSchedule* sched;
} StrokeFrames;

static const MoleRenderFrame* stroke_frame(void* data, size_t i, MoleVizFrame* b, int w, int h,
                                           Measure* m)
{
    const StrokeFrames* sf = data;
    return mole_viz_frame_build(b, &sf->shown->view, sf->sched->t[i], sf->sched->rate[i], w, h,
                                measure_text, m);
}

static void stroke_csv_row(void* data, FILE* f, size_t i, const MoleVizFrame* b)
{
    const StrokeFrames* sf = data;
    frames_csv_row(f, i, sf->sched->t[i], sf->sched->rate[i], &sf->shown->view, b);
}

static int render_stroke(const RenderArgs* args, const MoleRenderApi* api)
{
    RenderArgs a = *args;
    Shown v;
    int rc = shown_init(&v, &a.run, a.run.scenes[0]);
    if (rc)
        return rc;
    MoleVizSchedule sched = {0};
    if (a.times) {
        rc = schedule_times(&sched, &v.view, a.times);
    } else {
        MoleVizPlayback asked = a.play;
        if (a.cap && mole_viz_playback_cap(&v.view, &a.play, a.max_length))
            fprintf(stderr,
                    "molesim: note: the playback at %gx (%gx at impacts) would last over %g s; "
                    "playing %.3gx (%.3gx at impacts) instead: --max-length 0 keeps every "
                    "frame\n",
                    asked.slowmo, asked.impact_slowmo, a.max_length, a.play.slowmo,
                    a.play.impact_slowmo);
        if (!mole_viz_schedule_playback(&sched, &v.view, &a.play))
            rc = cli_usage_error("out of memory planning the frames");
    }
    if (rc == 0) {
        StrokeFrames sf = {&v, &sched};
        FrameSource src = {sched.count,
                           stroke_frame,
                           stroke_csv_row,
                           "frame,t_s,slowmo,x0_mm,x1_mm,x2_mm,hammer_drawn_mm,hammer_px,axis_py,"
                           "px_per_mm",
                           a.times ? 0.0 : (double)sched.count / a.play.fps,
                           &sf};
        rc = draw_frames(&a, api, &src, v.view.stroke.engine);
    }
    mole_viz_schedule_deinit(&sched);
    shown_deinit(&v);
    return rc;
}

/* ---- a drive ------------------------------------------------------------------------------- */

/* the drive as it runs: the tip's depth after every stroke, and the chosen strokes with their
 * trajectories */
typedef struct DriveShown {
    const RenderArgs* a;
    MoleParams p;
    double* depth; /* m [strokes + 1] */
    size_t cap;
    long strokes;
    MoleTrajectory* traj[MOLE_VIZ_SLOW_MAX];
    MoleStroke* stroke[MOLE_VIZ_SLOW_MAX]; /* the slow strokes as they ran */
    bool ran[MOLE_VIZ_SLOW_MAX];
    MoleVizView view[MOLE_VIZ_SLOW_MAX];
    MoleVizSchedule plan[MOLE_VIZ_SLOW_MAX];
    MoleVizDrive drive;
    MoleVizDriveSchedule sched;
} DriveShown;

static MoleTrajectory* drive_traj(void* data, long stroke)
{
    DriveShown* d = data;
    for (int i = 0; i < d->a->slow_count; i++)
        if (d->a->slow[i] == stroke)
            return d->traj[i];
    return NULL;
}

static MoleStatus drive_row(void* data, const MoleDriveRow* row)
{
    DriveShown* d = data;
    if ((size_t)row->stroke + 1 >= d->cap) {
        size_t n = d->cap ? 2 * d->cap : 1024;
        double* z = realloc(d->depth, n * sizeof *z);
        if (!z)
            return MOLE_ERR_NOMEM;
        d->depth = z, d->cap = n;
    }
    d->depth[row->stroke] = row->start_depth + row->set;
    d->strokes = row->stroke;
    for (int i = 0; i < d->a->slow_count; i++)
        if (d->a->slow[i] == row->stroke && row->detail) {
            *d->stroke[i] = *row->detail;
            d->ran[i] = true;
        }
    return MOLE_OK;
}

static void drive_shown_deinit(DriveShown* d)
{
    for (int i = 0; i < MOLE_VIZ_SLOW_MAX; i++) {
        mole_traj_destroy(d->traj[i]);
        free(d->stroke[i]);
        mole_viz_schedule_deinit(&d->plan[i]);
    }
    mole_viz_drive_schedule_deinit(&d->sched);
    free(d->depth);
}

/* runs the drive, keeps its record and the slow strokes; an exit code */
static int drive_shown_init(DriveShown* d, const RenderArgs* a)
{
    memset(d, 0, sizeof *d);
    d->a = a;
    CliDriveArgs da = a->drive_args;
    int rc = cli_load_params(&da.run, da.run.scenes[0], &d->p);
    if (rc)
        return rc;
    d->p.stop = da.o.rule;
    MoleError err = {{0}};
    MoleStatus st = mole_drive_validate(&d->p, &da.o, &err);
    if (st == MOLE_OK)
        st = mole_viz_drive_init(&d->drive, &d->p, &err);
    if (st != MOLE_OK)
        return cli_fail(st, &err);
    if (a->slow_count && da.o.until == MOLE_UNTIL_STROKES &&
        a->slow[a->slow_count - 1] > da.o.until_strokes)
        return cli_usage_error("--slow-strokes: stroke %ld is past the drive's %ld strokes",
                               a->slow[a->slow_count - 1], da.o.until_strokes);
    d->depth = malloc(1024 * sizeof *d->depth);
    if (!d->depth)
        return cli_usage_error("out of memory");
    d->cap = 1024;
    d->depth[0] = da.o.start_depth;
    for (int i = 0; i < a->slow_count; i++) {
        d->traj[i] = mole_traj_create(MOLE_VIZ_FRAME_SAMPLE_DT, d->p.t_max);
        d->stroke[i] = malloc(sizeof *d->stroke[i]);
        if (!d->traj[i] || !d->stroke[i])
            return cli_usage_error("t_max %g s is too long to record for rendering", d->p.t_max);
    }
    da.o.row = drive_row, da.o.row_data = d;
    da.o.traj = drive_traj, da.o.traj_data = d;
    MoleDriveSummary* sum = malloc(sizeof *sum);
    if (!sum)
        return cli_usage_error("out of memory");
    st = mole_drive_run(&d->p, &da.o, sum, &err);
    long refusal = sum->stalled ? sum->refusal_stroke : 0;
    double z1 = sum->depth;
    free(sum);
    if (st != MOLE_OK)
        return cli_fail(st, &err);
    mole_viz_drive_set_record(&d->drive, d->depth, d->strokes, refusal);
    /* the slow strokes' playbacks, each within --max-length */
    for (int i = 0; i < a->slow_count; i++) {
        if (!d->ran[i])
            return cli_usage_error("--slow-strokes: the drive ended after %ld strokes, before "
                                   "stroke %ld",
                                   d->strokes, a->slow[i]);
        if ((st = mole_viz_view_init(&d->view[i], &d->p, &err)) != MOLE_OK)
            return cli_fail(st, &err);
        mole_viz_view_set_stroke(&d->view[i], d->stroke[i], d->traj[i]);
        MoleVizPlayback pb = a->play;
        if (a->cap)
            mole_viz_playback_cap(&d->view[i], &pb, a->max_length);
        if (!mole_viz_schedule_playback(&d->plan[i], &d->view[i], &pb))
            return cli_usage_error("out of memory planning the frames");
    }
    fprintf(stderr, "molesim: drive: %ld strokes, %.3f to %.3f mm%s\n", d->strokes,
            da.o.start_depth / MOLE_MM, z1 / MOLE_MM, refusal ? ", refusal" : "");
    long hold = lround(a->play.hold * a->play.fps);
    if (!mole_viz_drive_schedule(&d->sched, &d->drive, a->every, a->slow, d->plan, a->slow_count,
                                 hold))
        return cli_usage_error("out of memory planning the frames");
    return 0;
}

static const MoleRenderFrame* drive_frame(void* data, size_t i, MoleVizFrame* b, int w, int h,
                                          Measure* m)
{
    const DriveShown* d = data;
    int k = d->sched.slow[i];
    return mole_viz_drive_frame(b, &d->drive, d->sched.stroke[i], k >= 0 ? &d->view[k] : NULL,
                                d->sched.t[i], d->sched.rate[i], w, h, measure_text, m);
}

static void drive_csv_row(void* data, FILE* f, size_t i, const MoleVizFrame* b)
{
    const DriveShown* d = data;
    MoleVizDriveMarks m = mole_viz_drive_marks(b);
    int k = d->sched.slow[i];
    fprintf(f, "%zu,%ld,%ld,%.9g,%.6g,%.9g,%.6g,%.6g,%.6g\n", i, m.stroke,
            k >= 0 ? d->a->slow[k] : 0L, d->sched.t[i], d->sched.rate[i], m.depth / MOLE_MM,
            m.tip_px, m.gauge_px, m.px_per_mm);
}

static int render_drive(const RenderArgs* a, const MoleRenderApi* api)
{
    DriveShown* d = malloc(sizeof *d);
    if (!d)
        return cli_usage_error("out of memory");
    int rc = drive_shown_init(d, a);
    if (rc == 0) {
        FrameSource src = {d->sched.count,
                           drive_frame,
                           drive_csv_row,
                           "frame,strokes_done,slow_stroke,t_s,slowmo,depth_mm,tip_px,gauge_px,"
                           "px_per_mm",
                           (double)d->sched.count / a->play.fps,
                           d};
        rc = draw_frames(a, api, &src, a->drive_args.o.engine);
    }
    drive_shown_deinit(d);
    free(d);
    return rc;
}

int cmd_render(int argc, char** argv)
{
    for (int i = 2; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(HELP, stdout);
            return CLI_EXIT_OK;
        }
    RenderArgs* a = malloc(sizeof *a);
    if (!a)
        return cli_usage_error("out of memory");
    int rc = parse_render_args(argc, argv, a);
    /* the drawing module first: without it nothing below can be shown */
    MoleRenderModule* mod = rc ? NULL : cli_draw_open();
    if (!rc && !mod)
        rc = CLI_EXIT_USAGE;
    if (!rc)
        rc = a->drive ? render_drive(a, mole_render_module_api(mod))
                      : render_stroke(a, mole_render_module_api(mod));
    mole_render_module_close(mod);
    free(a);
    return rc;
}

/* ---- bench ------------------------------------------------------------------------------- */

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time (user + sys) of the waited-for children: ffmpeg, once the video is closed */
static double children_cpu_seconds(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_CHILDREN, &ru) != 0)
        return NAN;
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
           1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* one anti-aliasing mode's rows: frame times, CPU per frame, the 300-frame MP4 (wall time and
 * the CPU time of molesim and ffmpeg together); the MP4's CPU seconds, or NAN */
static double bench_mode(FILE* out, const MoleRenderApi* api, const Shown* v, MoleAntialias aa)
{
    MoleError err = {{0}};
    MoleRendererDef def = api->renderer_default();
    def.antialias = aa;
    MoleVizFrame* b = mole_viz_frame_create();
    uint8_t* img = malloc((size_t)def.width * (size_t)def.height * 4);
    double t_create = mole_wall_seconds();
    MoleRenderer* r = b && img ? api->renderer_create(&def, &err) : NULL;
    t_create = mole_wall_seconds() - t_create;
    double mp4_cpu = NAN;
    if (!r) {
        fprintf(out, "render: unavailable (%s)\n", err.msg[0] ? err.msg : "out of memory");
        goto done;
    }
    Measure measure = {api, r};
    char label[32];
    aa_label(api, r, label, sizeof label);
    fprintf(out, "render: %s, %dx%d, %s\n", api->renderer_gl_info(r), def.width, def.height,
            label);
    enum { RUNS = 40 };
    double samples[RUNS], build[RUNS], first = 0;
    /* CPU time of the whole process (llvmpipe's raster threads included): the work a frame
     * costs, which a loaded machine does not inflate the way it does wall time */
    double cpu0 = 0;
    double t_end = v->view.stroke.t_end;
    for (int i = 0; i <= RUNS; i++) {
        if (i == 1)
            cpu0 = cpu_seconds();
        double t = t_end * (i % 20) / 19.0;
        double t0 = mole_wall_seconds();
        const MoleRenderFrame* frame =
            mole_viz_frame_build(b, &v->view, t, 20, def.width, def.height, measure_text, &measure);
        double t1 = mole_wall_seconds();
        if (api->render_frame(r, frame, img, &err) != MOLE_OK) {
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
    fprintf(out, "  CPU per frame (all threads)      %8.2f ms  (%ld cores, load average %.1f)\n",
            cpu * 1e3, sysconf(_SC_NPROCESSORS_ONLN), cli_load_average());
    /* the MP4: 300 frames through the ffmpeg pipe, rendering and encoding overlapped */
    char exe[4096];
    if (!api->ffmpeg_path(exe, sizeof exe)) {
        fprintf(out, "  300-frame MP4                    skipped (no ffmpeg on PATH)\n");
        goto done;
    }
    char path[256];
    snprintf(path, sizeof path, "/tmp/molesim-bench-%ld.mp4", (long)getpid());
    double t0 = mole_wall_seconds(), c0 = cpu_seconds(), k0 = children_cpu_seconds();
    MoleVideo* video = api->video_open(path, def.width, def.height, 30, &err);
    MoleStatus st = video ? MOLE_OK : MOLE_ERR_IO;
    for (int i = 0; st == MOLE_OK && i < 300; i++) {
        const MoleRenderFrame* frame = mole_viz_frame_build(
            b, &v->view, t_end * i / 299.0, 20, def.width, def.height, measure_text, &measure);
        st = api->render_frame(r, frame, img, &err);
        if (st == MOLE_OK)
            st = api->video_write(video, img, &err);
    }
    MoleStatus cst = api->video_close(video, st == MOLE_OK ? &err : NULL);
    double wall = mole_wall_seconds() - t0;
    double mine = cpu_seconds() - c0, ffmpeg = children_cpu_seconds() - k0;
    remove(path);
    if (st != MOLE_OK || cst != MOLE_OK) {
        fprintf(out, "  300-frame MP4                    failed: %s\n", err.msg);
    } else {
        mp4_cpu = mine + ffmpeg;
        fprintf(out, "  300-frame MP4 (libx264)          %8.2f s   (goal < 30; load average %.1f)\n",
                wall, cli_load_average());
        fprintf(out, "    CPU, molesim + ffmpeg          %8.2f s   (%.2f + %.2f)\n", mp4_cpu, mine,
                ffmpeg);
    }
done:
    api->renderer_destroy(r);
    free(img);
    mole_viz_frame_destroy(b);
    return mp4_cpu;
}

/* design.md 5: a 1280x720 anti-aliased frame < 40 ms (median; the first, which compiles
 * the shaders and rasterises the glyphs, apart) and a 300-frame MP4 < 30 s; issue 14: the
 * MP4 with FXAA (the default) at least 35% cheaper than with 4x MSAA, judged on CPU time
 * (molesim's threads and ffmpeg's), which the shared machine's load inflates less than wall
 * time. Loading the drawing module is timed too: it is what every drawing command pays first. */
void cli_bench_render(FILE* out)
{
    CliRunArgs a;
    char* argv[] = {"molesim", "render", NULL};
    if (cli_parse_run_args(2, argv, 2, "", &a) != 0)
        return;
    double t_load = mole_wall_seconds();
    MoleError err = {{0}};
    MoleRenderModule* mod = mole_render_module_open(getenv("MOLE_RENDER_MODULE"), &err);
    t_load = mole_wall_seconds() - t_load;
    if (!mod) {
        fprintf(out, "render: unavailable (%s)\n", err.msg);
        return;
    }
    const MoleRenderApi* api = mole_render_module_api(mod);
    Shown v;
    if (shown_init(&v, &a, NULL) != 0) {
        mole_render_module_close(mod);
        return;
    }
    fprintf(out, "render: load the drawing module   %8.2f ms  (%s)\n", t_load * 1e3,
            mole_render_module_path(mod));
    double msaa = bench_mode(out, api, &v, MOLE_AA_MSAA);
    double fxaa = bench_mode(out, api, &v, MOLE_AA_FXAA);
    if (msaa > 0 && fxaa > 0)
        fprintf(out, "  300-frame MP4 CPU, FXAA / 4x MSAA  %.2f (%.0f%% less; goal >= 35%%)\n",
                fxaa / msaa, 100 * (1 - fxaa / msaa));
    shown_deinit(&v);
    mole_render_module_close(mod);
}

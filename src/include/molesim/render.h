/* molesim/render.h: offscreen pictures of a plain frame description, and the files made
 * from them (the render/ module, built as the loadable module libmolesim-render.so).
 *
 * The renderer sees shapes with poses and colours, 2-D overlay items and a camera; it knows
 * nothing about moles, engines or ODE (design.md 3). It draws through an OSMesa OpenGL core
 * context (no display, no GPU, no X server), anti-aliased by FXAA or MSAA, writes PNG
 * through libpng and videos through an ffmpeg process fed raw RGBA frames by a pipe.
 * This module is the only includer of GL.
 *
 * World units are metres. The camera is orthographic so lengths along x read exactly off a
 * scale: world x maps linearly to image columns at any elevation. Images are RGBA8, the top
 * row first, w * h * 4 bytes.
 *
 * The functions below live in the drawing module: a program that links it (the render tests)
 * calls them directly; molesim and libmolesim users open it on demand and call them through
 * the table MoleRenderApi (the end of this header), so they never map OSMesa unless they draw. */
#ifndef MOLESIM_RENDER_H
#define MOLESIM_RENDER_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <strings.h>

#include "molesim/export.h"
#include "molesim/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* a colour, components 0..1; a < 1 is translucent (3-D: drawn after the opaque shapes) */
typedef struct MoleRgba {
    float r, g, b, a;
} MoleRgba;

/* ---- the frame description ---------------------------------------------------------------- */

typedef enum MoleShapeKind {
    MOLE_SHAPE_CYLINDER = 0, /* solid, capped: axis a -> b, radius */
    MOLE_SHAPE_TUBE,         /* hollow: axis a -> b, radius outside, inner_radius bore */
    MOLE_SHAPE_COIL,         /* helical spring: axis a -> b, coil radius, wire radius, turns */
    MOLE_SHAPE_BOX,          /* axis-aligned box: a = lowest corner, b = highest corner */
} MoleShapeKind;

/* which half of a cylinder or tube to draw, split by the plane through the axis that faces
 * the camera (the plane z = 0 for an axis in the x-y plane). The back half of a tube shows
 * its inside with the cut faces of the wall; the front half, translucent, reads as glass. */
enum {
    MOLE_SHAPE_BACK_HALF = 1u << 0,  /* keep z <= 0: a cut-away */
    MOLE_SHAPE_FRONT_HALF = 1u << 1, /* keep z >= 0 (no cut faces) */
};

typedef struct MoleRenderShape {
    MoleShapeKind kind;
    double a[3], b[3];   /* m: axis end points, or the box's corners */
    double radius;       /* m: cylinder, tube outside, coil (to the wire's centre) */
    double inner_radius; /* m: tube bore; coil: the wire's radius */
    double turns;        /* coil: number of turns, > 0 */
    unsigned flags;      /* MOLE_SHAPE_BACK_HALF or MOLE_SHAPE_FRONT_HALF, 0 = whole */
    MoleRgba color;
    MoleRgba cut_color; /* colour of the cut faces of a BACK_HALF shape; a = 0: darker color */
} MoleRenderShape;

/* overlay items in pixels, origin at the top-left corner, y downwards; drawn in the order
 * rects, lines, texts over the 3-D picture */
typedef struct MoleRenderRect {
    double x, y, w, h; /* px */
    MoleRgba color;
} MoleRenderRect;

typedef struct MoleRenderLine {
    double x0, y0, x1, y1; /* px */
    double width;          /* px, > 0 */
    MoleRgba color;
} MoleRenderLine;

typedef enum MoleTextAnchor {
    MOLE_ANCHOR_LEFT = 0, /* x is where the text starts */
    MOLE_ANCHOR_CENTER,   /* x is the text's middle */
    MOLE_ANCHOR_RIGHT,    /* x is where it ends */
} MoleTextAnchor;

#define MOLE_TEXT_MAX 160

typedef struct MoleRenderText {
    double x, y; /* px: the anchor point on the baseline */
    double size; /* px, the font's pixel size (em), 6..200 */
    bool bold;
    MoleTextAnchor anchor;
    MoleRgba color;
    MoleRgba box;             /* a padded box behind the text; a = 0 for none */
    char text[MOLE_TEXT_MAX]; /* UTF-8; characters the font lacks show as '?' */
} MoleRenderText;

/* orthographic camera: looks at `center` along -z, raised by `elevation` so the tops of
 * the cylinders show; world x stays parallel to the image rows */
typedef struct MoleRenderCamera {
    double center[3];  /* m, the world point at the middle of the image */
    double view_width; /* m, world width the image spans, > 0 */
    double elevation;  /* rad, 0 = side view, up to about 1 */
} MoleRenderCamera;

/* everything one frame shows; arrays are the caller's, read only during mole_render_frame */
typedef struct MoleRenderFrame {
    MoleRenderCamera camera;
    MoleRgba background_top, background_bottom; /* a vertical gradient */
    const MoleRenderShape* shapes;
    int shape_count;
    const MoleRenderRect* rects;
    int rect_count;
    const MoleRenderLine* lines;
    int line_count;
    const MoleRenderText* texts;
    int text_count;
} MoleRenderFrame;

/* where world point p (m) lands in a w x h image: px[0] column, px[1] row from the top.
 * Inline, so the frame's author (src/viz) and the renderer share one definition without the
 * author linking the renderer; render.c's view-projection matrix is the same map. */
static inline void mole_render_project(const MoleRenderCamera* c, int w, int h, const double p[3],
                                       double px[2])
{
    double vw = c->view_width, vh = c->view_width * h / w;
    double ce = cos(c->elevation), se = sin(c->elevation);
    double x = p[0] - c->center[0], y = p[1] - c->center[1], z = p[2] - c->center[2];
    double xn = 2.0 * x / vw, yn = 2.0 * (y * ce - z * se) / vh;
    px[0] = 0.5 * (xn + 1.0) * w;
    px[1] = 0.5 * (1.0 - yn) * h;
}

/* ---- the renderer ------------------------------------------------------------------------- */

/* how edges are smoothed. MSAA: the whole frame drawn with `samples` samples a pixel and
 * resolved. FXAA: the background and the 3-D scene drawn once a pixel and filtered by FXAA
 * 3.11's edge blend, then the overlay drawn on top unfiltered (lines with their own coverage,
 * text as the glyph atlas has it). NONE: as FXAA without the filter, lines without coverage. */
typedef enum MoleAntialias {
    MOLE_AA_MSAA = 0,
    MOLE_AA_FXAA,
    MOLE_AA_NONE,
} MoleAntialias;

/* "msaa", "fxaa", "none" */
static inline const char* mole_antialias_name(MoleAntialias aa)
{
    return aa == MOLE_AA_FXAA ? "fxaa" : aa == MOLE_AA_NONE ? "none" : "msaa";
}

typedef struct MoleRendererDef {
    int width, height;     /* px, 16..8192 */
    MoleAntialias antialias;
    int samples; /* MSAA samples wanted (MOLE_AA_MSAA only); clamped to what the driver offers,
                  * 0 = none */
    const char* font_path; /* a TrueType font; NULL = DejaVu Sans from fonts-dejavu-core */
    const char* bold_font_path; /* NULL = DejaVu Sans Bold */
} MoleRendererDef;

/* 1280 x 720, FXAA (4 samples if MSAA is chosen), DejaVu Sans */
MOLE_API MoleRendererDef mole_renderer_default(void);

typedef struct MoleRenderer MoleRenderer;

/* creates the OSMesa context, the framebuffers, shaders and fonts; NULL with err set when
 * OSMesa cannot give an OpenGL >= 3.3 core context or a font is missing. One renderer is
 * current on the calling thread; create and use it from one thread. */
MOLE_API MoleRenderer* mole_renderer_create(const MoleRendererDef* def, MoleError* err);
MOLE_API void mole_renderer_destroy(MoleRenderer* r); /* NULL is a no-op */

MOLE_API int mole_renderer_width(const MoleRenderer* r);
MOLE_API int mole_renderer_height(const MoleRenderer* r);
MOLE_API int mole_renderer_samples(const MoleRenderer* r); /* MSAA samples used (0: not MSAA) */
MOLE_API MoleAntialias mole_renderer_antialias(const MoleRenderer* r);
MOLE_API const char*
mole_renderer_gl_info(const MoleRenderer* r); /* "4.5 (Core Profile) Mesa ..." */

/* draws the frame into rgba (width * height * 4 bytes, the top row first, opaque) */
MOLE_API MoleStatus mole_render_frame(MoleRenderer* r, const MoleRenderFrame* frame, uint8_t* rgba,
                                      MoleError* err);

/* width in px of text at size px (for layout by the caller) */
MOLE_API double mole_render_text_width(MoleRenderer* r, const char* text, double size, bool bold);

/* ---- files -------------------------------------------------------------------------------- */

/* writes an RGBA image (top row first) as an 8-bit RGBA PNG, atomically */
MOLE_API MoleStatus mole_png_write(const char* path, const uint8_t* rgba, int w, int h,
                                   MoleError* err);

/* reads any PNG as RGBA8, top row first; *rgba is malloc'd, the caller frees it */
MOLE_API MoleStatus mole_png_read(const char* path, uint8_t** rgba, int* w, int* h, MoleError* err);

/* a video written by an ffmpeg process, which reads raw RGBA frames from a pipe: .mp4 is
 * H.264 (libx264, yuv420p, odd sizes padded by one pixel), .gif has a palette made for it.
 * A missing ffmpeg is MOLE_ERR_UNSUPPORTED with a one-line message, found before anything
 * is started. ffmpeg writes PATH.tmp.PID (molesim/output.h's atomic files): the video
 * appears complete under its name or not at all. ffmpeg is looked up on PATH, or taken
 * from the environment variable MOLE_FFMPEG. */
typedef struct MoleVideo MoleVideo;

MOLE_API MoleVideo* mole_video_open(const char* path, int w, int h, double fps, MoleError* err);
MOLE_API MoleStatus mole_video_write(MoleVideo* v, const uint8_t* rgba, MoleError* err);
/* waits for ffmpeg, checks the file it wrote is whole (ffmpeg exits 0 over a full disk) and
 * only then gives it its name; destroys v (NULL is a no-op returning OK). MOLE_ERR_IO when
 * ffmpeg failed or the file is incomplete, and then nothing is left under the name */
MOLE_API MoleStatus mole_video_close(MoleVideo* v, MoleError* err);
/* after a failure: ends ffmpeg, removes what it wrote, destroys v (NULL is a no-op) */
MOLE_API void mole_video_abort(MoleVideo* v);

/* the ffmpeg executable that would be used, or NULL when there is none */
MOLE_API const char* mole_ffmpeg_path(char* buf, size_t size);

/* ---- plots (PLplot, pngcairo) ------------------------------------------------------------ */

typedef enum MolePlotStyle {
    MOLE_PLOT_LINE = 0,   /* solid line */
    MOLE_PLOT_DASHED,     /* dashed line */
    MOLE_PLOT_POINTS,     /* a marker per point, no line */
    MOLE_PLOT_LINE_POINTS /* both */
} MolePlotStyle;

typedef enum MolePlotCorner {
    MOLE_CORNER_AUTO = 0, /* the corner the data leaves emptiest */
    MOLE_CORNER_TOP_RIGHT,
    MOLE_CORNER_BOTTOM_RIGHT,
    MOLE_CORNER_TOP_LEFT,
    MOLE_CORNER_BOTTOM_LEFT,
} MolePlotCorner;

typedef struct MolePlotSeries {
    const double* x; /* [count], in the axis' units */
    const double* y; /* [count] */
    int count;
    MolePlotStyle style;
    MoleRgba color;
    double width;      /* line width, 0 = 1.5 */
    const char* label; /* legend text, NULL = not in the legend */
    const char* symbol; /* marker (a PLplot string such as "x"), NULL = a filled disc */
} MolePlotSeries;

/* a vertical marker line across a panel, labelled at its top (an event) */
typedef struct MolePlotMark {
    double x;
    const char* label;
    MoleRgba color;
} MolePlotMark;

#define MOLE_PLOT_MAX_SERIES 16
#define MOLE_PLOT_MAX_MARKS 16

typedef struct MolePlotPanel {
    const char* title;
    const char* xlabel;
    const char* ylabel;
    bool logx, logy;       /* log10 axes; non-positive values are left out */
    bool zero_line;        /* a thin line at y = 0 */
    MolePlotCorner legend; /* the corner inside the panel the legend sits in (0 = auto) */
    int legend_columns;    /* 0 = one column */
    int series_count;
    MolePlotSeries series[MOLE_PLOT_MAX_SERIES];
    int mark_count;
    MolePlotMark marks[MOLE_PLOT_MAX_MARKS];
} MolePlotPanel;

/* PLplot's device for a plot file by its extension: "pngcairo" (.png), "pdfcairo" (.pdf),
 * "svgcairo" (.svg), any case; NULL for any other (path may be NULL). Inline: the CLI checks an
 * output name before it loads the drawing module. */
static inline const char* mole_plot_device(const char* path)
{
    static const char* const DEVICES[][2] = {
        {".png", "pngcairo"}, {".pdf", "pdfcairo"}, {".svg", "svgcairo"}};
    size_t n = path ? strlen(path) : 0;
    for (size_t i = 0; i < sizeof DEVICES / sizeof DEVICES[0]; i++)
        if (n > 4 && strcasecmp(path + n - 4, DEVICES[i][0]) == 0)
            return DEVICES[i][1];
    return NULL;
}

/* draws the panels stacked top to bottom into a w x h plot (pixels for PNG, points for PDF
 * and SVG) in the format of path's extension (mole_plot_device: MOLE_ERR_INVALID for another),
 * on one PLplot stream of its own, so other streams are left alone; title may be NULL */
MOLE_API MoleStatus mole_plot_png(const char* path, int w, int h, const char* title,
                                  const MolePlotPanel* panels, int panel_count, MoleError* err);

/* ---- the module, loaded on demand ----------------------------------------------------------
 *
 * The drawing libraries (OSMesa with libLLVM, PLplot, FreeType, libpng) cost 80-170 ms to map
 * at start-up, so they live in the module libmolesim-render.so, which a program opens only
 * when it draws (mole_render_module_open). Its one exported entry, mole_render_api, hands out
 * the functions above as a table. */

#define MOLE_RENDER_MODULE_NAME "libmolesim-render.so"
#define MOLE_RENDER_ABI 3 /* bumped whenever MoleRenderApi or a type it uses changes */

typedef struct MoleRenderApi {
    int abi; /* MOLE_RENDER_ABI of the module */
    MoleRendererDef (*renderer_default)(void);
    MoleRenderer* (*renderer_create)(const MoleRendererDef* def, MoleError* err);
    void (*renderer_destroy)(MoleRenderer* r);
    int (*renderer_samples)(const MoleRenderer* r);
    MoleAntialias (*renderer_antialias)(const MoleRenderer* r);
    const char* (*renderer_gl_info)(const MoleRenderer* r);
    MoleStatus (*render_frame)(MoleRenderer* r, const MoleRenderFrame* frame, uint8_t* rgba,
                               MoleError* err);
    double (*text_width)(MoleRenderer* r, const char* text, double size, bool bold);
    MoleStatus (*png_write)(const char* path, const uint8_t* rgba, int w, int h, MoleError* err);
    MoleVideo* (*video_open)(const char* path, int w, int h, double fps, MoleError* err);
    MoleStatus (*video_write)(MoleVideo* v, const uint8_t* rgba, MoleError* err);
    MoleStatus (*video_close)(MoleVideo* v, MoleError* err);
    void (*video_abort)(MoleVideo* v);
    const char* (*ffmpeg_path)(char* buf, size_t size);
    MoleStatus (*plot_png)(const char* path, int w, int h, const char* title,
                           const MolePlotPanel* panels, int panel_count, MoleError* err);
} MoleRenderApi;

/* the module's table (defined in the module only; static, never NULL) */
MOLE_API const MoleRenderApi* mole_render_api(void);

typedef struct MoleRenderModule MoleRenderModule;

/* opens the drawing module and checks its ABI (render/loader.c, linked without any drawing
 * library). path: the module file to open; NULL = search, in this order, the folder of the
 * running executable (/proc/self/exe: the build tree), that folder's ../lib, and the
 * install prefix's lib folder. Returns NULL with err set when no module opens (the message
 * names where it looked and the loader's reason, e.g. a missing libOSMesa); the caller
 * reports that as MOLE_ERR_UNSUPPORTED. Nullable: path, err. */
MOLE_API MoleRenderModule* mole_render_module_open(const char* path, MoleError* err);
/* the module's table, valid until mole_render_module_close */
MOLE_API const MoleRenderApi* mole_render_module_api(const MoleRenderModule* m);
/* the file that was opened */
MOLE_API const char* mole_render_module_path(const MoleRenderModule* m);
/* releases the handle; the code stays mapped until exit (RTLD_NODELETE: OSMesa and libLLVM
 * do not support being unloaded). NULL is a no-op. */
MOLE_API void mole_render_module_close(MoleRenderModule* m);

#ifdef __cplusplus
}
#endif

#endif

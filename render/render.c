/* render: the OSMesa context, the framebuffers, the shaders and the draw.
 *
 * Mesa's OSMesa (llvmpipe) gives an OpenGL 4.5 core context with up to 4x MSAA. The default
 * framebuffer of OSMesa is not multisampled, so under MSAA the frame is drawn into a
 * multisampled FBO and resolved by a blit into OSMesa's framebuffer, which is our memory.
 * Under FXAA (and with no anti-aliasing) the background and the 3-D scene go into a
 * single-sample colour texture with a depth buffer, over the scene's box only; the box is
 * copied into OSMesa's framebuffer, the FXAA pass (fxaa.c) rewrites its edge pixels, and only
 * then is the overlay drawn on top, so text and thin lines are never filtered (lines get
 * their own coverage instead). With OSMESA_Y_UP
 * set to 0 its rows are top row first, so after glFinish the image is ready without
 * glReadPixels (whose rows would come bottom-up) or a flip. GL entry points are the ones libOSMesa
 * exports (GL_GLEXT_PROTOTYPES); linking libGL as well would route them to a GLX dispatch
 * that silently does nothing. */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render_internal.h"

#define DEFAULT_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#define DEFAULT_BOLD_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf"

struct MoleRenderer {
    OSMesaContext ctx;
    int w, h, samples;
    MoleAntialias aa;
    GLuint fbo_ms, rb_color_ms, rb_depth_ms; /* the 3-D target: multisampled under MSAA */
    GLuint tex_scene;                        /* ... else its colour, a texture FXAA samples */
    GLuint prog3d, prog2d, prog_flat, prog_fxaa;
    GLint u3_vp, u3_light, u3_view, u2_size, u2_atlas, uflat_size, uf_scene, uf_rcp;
    GLuint vao3d, vbo3d, vao2d, vbo2d, vao_fxaa, vbo_fxaa;
    GLuint atlas_tex;
    Atlas* atlas;
    FloatBuf opaque, translucent, overlay, overlay_solid; /* vertices, reused across frames */
    FloatBuf tiles;  /* FXAA: the tiles the pass draws, 2-D vertices in window px */
    uint8_t* block;  /* FXAA: the scene's box read back, w * h * 4 at most */
    float* luma;     /* FXAA: its luma, w * h at most */
    uint8_t* image; /* w * h * 4, OSMesa's framebuffer: the resolved frame, top row first */
    char info[256];
};

static const char VS3D[] =
    "#version 330 core\n"
    "layout(location = 0) in vec3 a_pos;\n"
    "layout(location = 1) in vec3 a_nrm;\n"
    "layout(location = 2) in vec4 a_col;\n"
    "uniform mat4 u_vp;\n"
    "out vec3 v_nrm;\n"
    "out vec4 v_col;\n"
    "void main() { gl_Position = u_vp * vec4(a_pos, 1.0); v_nrm = a_nrm; v_col = a_col; }\n";

/* two-sided Blinn-Phong with a hemisphere ambient: the normal is turned towards the viewer
 * so the inside of a cut-away tube is lit like its outside, whatever the winding */
static const char FS3D[] =
    "#version 330 core\n"
    "in vec3 v_nrm;\n"
    "in vec4 v_col;\n"
    "uniform vec3 u_light;\n"
    "uniform vec3 u_view;\n"
    "out vec4 o_col;\n"
    "void main() {\n"
    "  vec3 n = normalize(v_nrm);\n"
    "  if (dot(n, u_view) < 0.0) n = -n;\n"
    "  float diff = max(dot(n, u_light), 0.0);\n"
    "  vec3 h = normalize(u_light + u_view);\n"
    "  float spec = pow(max(dot(n, h), 0.0), 48.0);\n"
    "  float hemi = 0.5 + 0.5 * n.y;\n"
    "  vec3 c = v_col.rgb * (0.22 + 0.18 * hemi + 0.62 * diff) + vec3(0.30) * spec;\n"
    "  o_col = vec4(min(c, vec3(1.0)), v_col.a);\n"
    "}\n";

static const char VS2D[] =
    "#version 330 core\n"
    "layout(location = 0) in vec2 a_pos;\n"
    "layout(location = 1) in vec2 a_uv;\n"
    "layout(location = 2) in vec4 a_col;\n"
    "uniform vec2 u_size;\n"
    "out vec2 v_uv;\n"
    "out vec4 v_col;\n"
    "void main() {\n"
    "  gl_Position = vec4(a_pos.x / u_size.x * 2.0 - 1.0, 1.0 - a_pos.y / u_size.y * 2.0, 0.0, "
    "1.0);\n"
    "  v_uv = a_uv; v_col = a_col;\n"
    "}\n";

/* uv.x = -1 marks solid quads, so rectangles, lines and glyphs share one draw in order. A line
 * drawn without MSAA (FXAA mode) carries its own coverage: uv.x = -2 - its half width,
 * uv.y the signed distance from its centre line in px (the quad is 1 px wider each side), and
 * a pixel is covered by the part of its 1-px box the line overlaps (a box filter, as MSAA's
 * samples approximate it) */
static const char FS2D[] =
    "#version 330 core\n"
    "in vec2 v_uv;\n"
    "in vec4 v_col;\n"
    "uniform sampler2D u_atlas;\n"
    "out vec4 o_col;\n"
    "void main() {\n"
    "  float hw = -2.0 - v_uv.x, d = abs(v_uv.y);\n"
    "  float cover = v_uv.x < -1.5  ? clamp(min(d + 0.5, hw) - max(d - 0.5, -hw), 0.0, 1.0)\n"
    "                : v_uv.x < 0.0 ? 1.0 : texture(u_atlas, v_uv).r;\n"
    "  o_col = vec4(v_col.rgb, v_col.a * cover);\n"
    "}\n";

/* the background gradient and opaque rectangles: colour only. FS2D's branches would cost them
 * a texture fetch and the coverage per pixel (llvmpipe runs both sides of a branch) */
static const char FS2D_FLAT[] = "#version 330 core\n"
                                "in vec2 v_uv;\n"
                                "in vec4 v_col;\n"
                                "out vec4 o_col;\n"
                                "void main() { o_col = v_col; }\n";

static GLuint compile(GLenum kind, const char* src, MoleError* err)
{
    GLuint s = glCreateShader(kind);
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[400];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        mole_error(err, MOLE_ERR_UNSUPPORTED, "shader does not compile: %s", log);
        glDeleteShader(s);
        return 0;
    }
    return s;
}

static GLuint link(const char* vs, const char* fs, MoleError* err)
{
    GLuint v = compile(GL_VERTEX_SHADER, vs, err);
    GLuint f = v ? compile(GL_FRAGMENT_SHADER, fs, err) : 0;
    if (!f) {
        glDeleteShader(v);
        return 0;
    }
    GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[400];
        glGetProgramInfoLog(p, sizeof log, NULL, log);
        mole_error(err, MOLE_ERR_UNSUPPORTED, "shaders do not link: %s", log);
        glDeleteProgram(p);
        return 0;
    }
    return p;
}

/* binds the context to its framebuffer, our image, with the top row first in memory */
static bool make_current(MoleRenderer* r)
{
    if (!OSMesaMakeCurrent(r->ctx, r->image, GL_UNSIGNED_BYTE, r->w, r->h))
        return false;
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    return true;
}

/* a VAO over one dynamic VBO with float attributes of the given sizes */
static void make_vao(GLuint* vao, GLuint* vbo, const int* sizes, int count)
{
    glGenVertexArrays(1, vao);
    glGenBuffers(1, vbo);
    glBindVertexArray(*vao);
    glBindBuffer(GL_ARRAY_BUFFER, *vbo);
    int stride = 0;
    for (int i = 0; i < count; i++)
        stride += sizes[i];
    int offset = 0;
    for (int i = 0; i < count; i++) {
        glEnableVertexAttribArray((GLuint)i);
        glVertexAttribPointer((GLuint)i, sizes[i], GL_FLOAT, GL_FALSE, stride * (int)sizeof(float),
                              (const void*)(size_t)(offset * (int)sizeof(float)));
        offset += sizes[i];
    }
    glBindVertexArray(0);
}

/* the 3-D target: a multisampled colour renderbuffer under MSAA, else a single-sample colour
 * texture (bilinear, for the FXAA pass's fetches between pixels); a depth buffer alike */
static bool make_targets(MoleRenderer* r, MoleError* err)
{
    bool ms = r->aa == MOLE_AA_MSAA;
    glGenFramebuffers(1, &r->fbo_ms);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_ms);
    if (ms) {
        glGenRenderbuffers(1, &r->rb_color_ms);
        glBindRenderbuffer(GL_RENDERBUFFER, r->rb_color_ms);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_RGBA8, r->w, r->h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  r->rb_color_ms);
    } else {
        glGenTextures(1, &r->tex_scene);
        glBindTexture(GL_TEXTURE_2D, r->tex_scene);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, r->w, r->h, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->tex_scene,
                               0);
    }
    glGenRenderbuffers(1, &r->rb_depth_ms);
    glBindRenderbuffer(GL_RENDERBUFFER, r->rb_depth_ms);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, ms ? r->samples : 0, GL_DEPTH_COMPONENT24,
                                     r->w, r->h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->rb_depth_ms);
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        mole_error(err, MOLE_ERR_UNSUPPORTED,
                   "OpenGL framebuffer %dx%d (%s, %d samples) is incomplete (status 0x%x)", r->w,
                   r->h, mole_antialias_name(r->aa), ms ? r->samples : 1, st);
        return false;
    }
    return true;
}

MoleRendererDef mole_renderer_default(void)
{
    MoleRendererDef d = {
        .width = 1280,
        .height = 720,
        .antialias = MOLE_AA_FXAA,
        .samples = 4,
        .font_path = NULL,
        .bold_font_path = NULL};
    return d;
}

MoleRenderer* mole_renderer_create(const MoleRendererDef* def, MoleError* err)
{
    if (def->width < 16 || def->width > 8192 || def->height < 16 || def->height > 8192) {
        mole_error(err, MOLE_ERR_INVALID, "image size %dx%d: each side must be 16 to 8192 px",
                   def->width, def->height);
        return NULL;
    }
    if (def->antialias != MOLE_AA_MSAA && def->antialias != MOLE_AA_FXAA &&
        def->antialias != MOLE_AA_NONE) {
        mole_error(err, MOLE_ERR_INVALID, "anti-aliasing mode %d is none of msaa, fxaa, none",
                   (int)def->antialias);
        return NULL;
    }
    MoleRenderer* r = calloc(1, sizeof *r);
    if (!r) {
        mole_error(err, MOLE_ERR_IO, "out of memory for the renderer");
        return NULL;
    }
    r->w = def->width, r->h = def->height, r->aa = def->antialias;
    r->image = malloc((size_t)r->w * (size_t)r->h * 4);
    r->atlas =
        r->image ? atlas_create(def->font_path ? def->font_path : DEFAULT_FONT,
                                def->bold_font_path ? def->bold_font_path : DEFAULT_BOLD_FONT, err)
                 : NULL;
    if (!r->atlas) {
        if (!r->image)
            mole_error(err, MOLE_ERR_IO, "out of memory for a %dx%d image", r->w, r->h);
        mole_renderer_destroy(r);
        return NULL;
    }
    /* a core profile context: asking for 3.3 gets the highest version Mesa has (4.5) */
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    r->ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!r->ctx || !make_current(r)) {
        mole_error(err, MOLE_ERR_UNSUPPORTED,
                   "OSMesa gives no OpenGL 3.3 core context (install libosmesa6, Mesa >= 20)");
        mole_renderer_destroy(r);
        return NULL;
    }
    snprintf(r->info, sizeof r->info, "OpenGL %s, %s", (const char*)glGetString(GL_VERSION),
             (const char*)glGetString(GL_RENDERER));
    /* MSAA: as many samples as asked, no more than the driver's limit (llvmpipe: 4) */
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    r->samples = def->samples < 0 || r->aa != MOLE_AA_MSAA ? 0 : def->samples;
    if (r->samples > max_samples)
        r->samples = max_samples;
    if (!make_targets(r, err)) {
        mole_renderer_destroy(r);
        return NULL;
    }
    r->prog3d = link(VS3D, FS3D, err);
    r->prog2d = r->prog3d ? link(VS2D, FS2D, err) : 0;
    r->prog_flat = r->prog2d ? link(VS2D, FS2D_FLAT, err) : 0;
    r->prog_fxaa = r->prog_flat && r->aa == MOLE_AA_FXAA ? link(MOLE_FXAA_VS, MOLE_FXAA_FS, err) : 0;
    if (!r->prog_flat || (r->aa == MOLE_AA_FXAA && !r->prog_fxaa)) {
        mole_renderer_destroy(r);
        return NULL;
    }
    r->u3_vp = glGetUniformLocation(r->prog3d, "u_vp");
    r->u3_light = glGetUniformLocation(r->prog3d, "u_light");
    r->u3_view = glGetUniformLocation(r->prog3d, "u_view");
    r->u2_size = glGetUniformLocation(r->prog2d, "u_size");
    r->u2_atlas = glGetUniformLocation(r->prog2d, "u_atlas");
    r->uflat_size = glGetUniformLocation(r->prog_flat, "u_size");
    if (r->prog_fxaa) {
        r->uf_scene = glGetUniformLocation(r->prog_fxaa, "u_scene");
        r->uf_rcp = glGetUniformLocation(r->prog_fxaa, "u_rcp");
    }
    if (r->aa == MOLE_AA_FXAA) {
        make_vao(&r->vao_fxaa, &r->vbo_fxaa, (const int[]){2}, 1);
        r->block = malloc((size_t)r->w * (size_t)r->h * 4);
        r->luma = malloc((size_t)r->w * (size_t)r->h * sizeof *r->luma);
        if (!r->block || !r->luma) {
            mole_error(err, MOLE_ERR_IO, "out of memory for a %dx%d FXAA pass", r->w, r->h);
            mole_renderer_destroy(r);
            return NULL;
        }
    }
    make_vao(&r->vao3d, &r->vbo3d, (const int[]){3, 3, 4}, 3);
    make_vao(&r->vao2d, &r->vbo2d, (const int[]){2, 2, 4}, 3);
    glGenTextures(1, &r->atlas_tex);
    glBindTexture(GL_TEXTURE_2D, r->atlas_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, ATLAS_SIZE, ATLAS_SIZE, 0, GL_RED, GL_UNSIGNED_BYTE,
                 NULL);
    /* glyphs are drawn at their raster size on whole pixels: nearest keeps them crisp */
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        mole_error(err, MOLE_ERR_UNSUPPORTED, "OpenGL setup failed (error 0x%x)", e);
        mole_renderer_destroy(r);
        return NULL;
    }
    return r;
}

void mole_renderer_destroy(MoleRenderer* r)
{
    if (!r)
        return;
    if (r->ctx) {
        /* GL objects go with the context; make it current so deletion reaches it */
        make_current(r);
        glDeleteTextures(1, &r->atlas_tex), glDeleteTextures(1, &r->tex_scene);
        glDeleteBuffers(1, &r->vbo3d), glDeleteBuffers(1, &r->vbo2d);
        glDeleteVertexArrays(1, &r->vao3d), glDeleteVertexArrays(1, &r->vao2d);
        glDeleteVertexArrays(1, &r->vao_fxaa), glDeleteBuffers(1, &r->vbo_fxaa);
        glDeleteProgram(r->prog3d), glDeleteProgram(r->prog2d), glDeleteProgram(r->prog_flat);
        glDeleteProgram(r->prog_fxaa);
        glDeleteFramebuffers(1, &r->fbo_ms);
        glDeleteRenderbuffers(1, &r->rb_color_ms), glDeleteRenderbuffers(1, &r->rb_depth_ms);
        OSMesaDestroyContext(r->ctx);
    }
    atlas_destroy(r->atlas);
    floatbuf_free(&r->opaque), floatbuf_free(&r->translucent), floatbuf_free(&r->overlay);
    floatbuf_free(&r->overlay_solid), floatbuf_free(&r->tiles);
    free(r->block), free(r->luma);
    free(r->image);
    free(r);
}

int mole_renderer_width(const MoleRenderer* r)
{
    return r->w;
}
int mole_renderer_height(const MoleRenderer* r)
{
    return r->h;
}
int mole_renderer_samples(const MoleRenderer* r)
{
    return r->samples;
}
MoleAntialias mole_renderer_antialias(const MoleRenderer* r)
{
    return r->aa;
}
const char* mole_renderer_gl_info(const MoleRenderer* r)
{
    return r->info;
}

/* ---- camera ------------------------------------------------------------------------------- */

/* depth range of the orthographic view, m either side of the centre */
#define DEPTH_RANGE 2.0

/* the view-projection matrix, column-major: camera right = +x, up = (0, cos e, -sin e),
 * towards the viewer d = (0, sin e, cos e) */
static void view_projection(const MoleRenderCamera* c, int w, int h, float m[16])
{
    double vw = c->view_width, vh = c->view_width * h / w;
    double ce = cos(c->elevation), se = sin(c->elevation);
    const double* k = c->center;
    double rows[4][4] = {
        {2.0 / vw, 0, 0, -2.0 * k[0] / vw},
        {0, 2.0 * ce / vh, -2.0 * se / vh, -2.0 * (k[1] * ce - k[2] * se) / vh},
        {0, -se / DEPTH_RANGE, -ce / DEPTH_RANGE, (k[1] * se + k[2] * ce) / DEPTH_RANGE},
        {0, 0, 0, 1},
    };
    for (int col = 0; col < 4; col++)
        for (int row = 0; row < 4; row++)
            m[col * 4 + row] = (float)rows[row][col];
}

/* ---- overlay tessellation ----------------------------------------------------------------- */

static void vert2(FloatBuf* b, double x, double y, float u, float v, MoleRgba c)
{
    float* f = b->data + b->count;
    f[0] = (float)x, f[1] = (float)y, f[2] = u, f[3] = v;
    f[4] = c.r, f[5] = c.g, f[6] = c.b, f[7] = c.a;
    b->count += VERT2D_FLOATS;
}

static bool quad2(FloatBuf* b, const double x[4], const double y[4], const float uv[8], MoleRgba c)
{
    if (!floatbuf_reserve(b, 6 * VERT2D_FLOATS))
        return false;
    static const int order[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++) {
        int k = order[i];
        vert2(b, x[k], y[k], uv ? uv[2 * k] : -1.0f, uv ? uv[2 * k + 1] : -1.0f, c);
    }
    return true;
}

static bool rect2(FloatBuf* b, double x, double y, double w, double h, MoleRgba c)
{
    double xs[4] = {x, x + w, x + w, x}, ys[4] = {y, y, y + h, y + h};
    return quad2(b, xs, ys, NULL, c);
}

/* a line as a quad along it; with coverage (no MSAA) the quad reaches 1 px further each side
 * and carries each corner's distance from the centre line for FS2D's box filter */
static bool line2(FloatBuf* b, const MoleRenderLine* l, bool coverage)
{
    double dx = l->x1 - l->x0, dy = l->y1 - l->y0, n = sqrt(dx * dx + dy * dy);
    if (!(n > 0))
        return true;
    double half = 0.5 * l->width, reach = coverage ? half + 1.0 : half;
    double hx = -dy / n * reach, hy = dx / n * reach;
    double xs[4] = {l->x0 + hx, l->x1 + hx, l->x1 - hx, l->x0 - hx};
    double ys[4] = {l->y0 + hy, l->y1 + hy, l->y1 - hy, l->y0 - hy};
    float u = (float)(-2.0 - half), v = (float)reach;
    float uv[8] = {u, v, u, v, u, -v, u, -v};
    return quad2(b, xs, ys, coverage ? uv : NULL, l->color);
}

static const GlyphSet* text_set(MoleRenderer* r, double size, bool bold)
{
    int px = (int)lround(size);
    if (px < 6)
        px = 6;
    if (px > 200)
        px = 200;
    return atlas_set(r->atlas, px, bold);
}

static double set_width(const GlyphSet* set, const char* text)
{
    double w = 0;
    for (const char* s = text; *s;) {
        const Glyph* g = atlas_glyph(set, utf8_next(&s));
        if (g)
            w += g->advance;
    }
    return w;
}

double mole_render_text_width(MoleRenderer* r, const char* text, double size, bool bold)
{
    const GlyphSet* set = text_set(r, size, bold);
    return set ? set_width(set, text) : 0.0;
}

static bool text2(MoleRenderer* r, FloatBuf* b, const MoleRenderText* t)
{
    const GlyphSet* set = text_set(r, t->size, t->bold);
    if (!set)
        return true; /* atlas full: the text is skipped rather than the frame failed */
    double w = set_width(set, t->text);
    double x = t->x - (t->anchor == MOLE_ANCHOR_CENTER  ? 0.5 * w
                       : t->anchor == MOLE_ANCHOR_RIGHT ? w
                                                        : 0.0);
    /* glyphs on whole pixels: the atlas holds them at raster size */
    x = floor(x + 0.5);
    double base = floor(t->y + 0.5);
    if (t->box.a > 0) {
        double pad = 0.3 * set->size;
        if (!rect2(b, x - pad, base - set->ascent - 0.5 * pad, w + 2 * pad,
                   set->ascent + set->size * 0.3 + pad, t->box))
            return false;
    }
    for (const char* s = t->text; *s;) {
        const Glyph* g = atlas_glyph(set, utf8_next(&s));
        if (!g)
            continue;
        if (g->w > 0 && g->h > 0) {
            double x0 = x + g->left, y0 = base - g->top;
            double xs[4] = {x0, x0 + g->w, x0 + g->w, x0};
            double ys[4] = {y0, y0, y0 + g->h, y0 + g->h};
            float uv[8] = {g->u0, g->v0, g->u1, g->v0, g->u1, g->v1, g->u0, g->v1};
            if (!quad2(b, xs, ys, uv, t->color))
                return false;
        }
        x += g->advance;
    }
    return true;
}

/* ---- the frame ---------------------------------------------------------------------------- */

/* uploads a buffer once per frame: on llvmpipe re-specifying a buffer the pending scene
 * still reads forces that scene to be rasterised first, so every batch of a frame shares
 * one upload and is drawn as a range of it */
static void upload(GLuint vao, GLuint vbo, const FloatBuf* b)
{
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(b->count * sizeof(float)), b->data, GL_STREAM_DRAW);
}

static void draw_range(GLuint vao, size_t first_float, size_t end_float, int floats_per_vertex)
{
    if (end_float <= first_float)
        return;
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, (GLint)(first_float / (size_t)floats_per_vertex),
                 (GLsizei)((end_float - first_float) / (size_t)floats_per_vertex));
}

/* appends src to dst; false when out of memory */
static bool append(FloatBuf* dst, const FloatBuf* src)
{
    if (!floatbuf_reserve(dst, src->count))
        return false;
    if (src->count)
        memcpy(dst->data + dst->count, src->data, src->count * sizeof(float));
    dst->count += src->count;
    return true;
}

/* how far FXAA reads from a pixel it filters: the neighbours and the search along an edge
 * (fxaa.c's steps add up to 26.5 px), rounded up */
#define FXAA_REACH 32

/* the bounding box of the 3-D scene's vertices in window pixels (x0, y0, x1, y1, GL's rows
 * counted from the bottom), rounded outwards; orthographic, so no division by w */
static void scene_box(const FloatBuf* b, const float m[16], int w, int h, int box[4])
{
    float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i + VERT3D_FLOATS <= b->count; i += VERT3D_FLOATS) {
        const float* p = b->data + i;
        for (int k = 0; k < 2; k++) {
            float c = m[k] * p[0] + m[4 + k] * p[1] + m[8 + k] * p[2] + m[12 + k];
            lo[k] = fminf(lo[k], c), hi[k] = fmaxf(hi[k], c);
        }
    }
    for (int k = 0; k < 2; k++) /* off-screen vertices: the image's edge will do */
        lo[k] = fmaxf(lo[k], -1.5f), hi[k] = fminf(hi[k], 1.5f);
    box[0] = (int)floor(0.5 * (lo[0] + 1.0) * w), box[1] = (int)floor(0.5 * (lo[1] + 1.0) * h);
    box[2] = (int)ceil(0.5 * (hi[0] + 1.0) * w), box[3] = (int)ceil(0.5 * (hi[1] + 1.0) * h);
}

/* box grown by margin px, within the image, as a rectangle (x, y, width, height) */
static void grow_box(const int box[4], int margin, int w, int h, int rect[4])
{
    int x0 = box[0] - margin, y0 = box[1] - margin, x1 = box[2] + margin, y1 = box[3] + margin;
    x0 = x0 < 0 ? 0 : x0, y0 = y0 < 0 ? 0 : y0;
    x1 = x1 > w ? w : x1, y1 = y1 > h ? h : y1;
    rect[0] = x0, rect[1] = y0, rect[2] = x1 > x0 ? x1 - x0 : 0, rect[3] = y1 > y0 ? y1 - y0 : 0;
}

/* the frame's background in the bound framebuffer: a flat one is a clear, which llvmpipe
 * does per tile at almost no cost; a gradient is the 2-D buffer's first quad (a shaded pass).
 * Depth is cleared too, before anything writes it. */
static void background(const MoleRenderer* r, const MoleRenderFrame* f)
{
    MoleRgba bt = f->background_top, bb = f->background_bottom;
    glClearColor(bb.r, bb.g, bb.b, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (!(bt.r == bb.r && bt.g == bb.g && bt.b == bb.b)) {
        glUseProgram(r->prog_flat);
        draw_range(r->vao2d, 0, 6 * VERT2D_FLOATS, VERT2D_FLOATS);
    }
}

MoleStatus mole_render_frame(MoleRenderer* r, const MoleRenderFrame* f, uint8_t* rgba,
                             MoleError* err)
{
    if (!(f->camera.view_width > 0))
        return mole_error(err, MOLE_ERR_INVALID, "camera view width must be positive (got %g)",
                          f->camera.view_width);
    make_current(r);

    /* tessellate: opaque and translucent shapes apart, the overlay in drawing order */
    r->opaque.count = r->translucent.count = r->overlay.count = 0;
    for (int i = 0; i < f->shape_count; i++) {
        const MoleRenderShape* s = &f->shapes[i];
        if (!mesh_shape(s->color.a < 1.0f ? &r->translucent : &r->opaque, s))
            return mole_error(err, MOLE_ERR_IO, "out of memory tessellating the frame");
    }
    /* the 2-D buffer: the background gradient, then the opaque rectangles (drawn without
     * blending; they come first in the order anyway), then everything that needs blending
     * for coverage and translucency */
    FloatBuf* solid = &r->overlay_solid;
    FloatBuf* o = &r->overlay;
    solid->count = 0;
    bool ok = floatbuf_reserve(solid, 6 * VERT2D_FLOATS);
    if (ok) {
        double xs[4] = {0, r->w, r->w, 0}, ys[4] = {0, 0, r->h, r->h};
        MoleRgba top = f->background_top, bot = f->background_bottom;
        top.a = bot.a = 1.0f;
        static const int order[6] = {0, 1, 2, 0, 2, 3};
        for (int i = 0; i < 6; i++) {
            int k = order[i];
            vert2(solid, xs[k], ys[k], -1.0f, -1.0f, k < 2 ? top : bot);
        }
    }
    for (int i = 0; ok && i < f->rect_count; i++)
        ok = rect2(f->rects[i].color.a >= 1.0f ? solid : o, f->rects[i].x, f->rects[i].y,
                   f->rects[i].w, f->rects[i].h, f->rects[i].color);
    for (int i = 0; ok && i < f->line_count; i++)
        ok = line2(o, &f->lines[i], r->aa == MOLE_AA_FXAA);
    for (int i = 0; ok && i < f->text_count; i++)
        ok = text2(r, o, &f->texts[i]);
    size_t end_solid = solid->count, end_opaque = r->opaque.count;
    ok = ok && append(solid, o) && append(&r->opaque, &r->translucent);
    if (!ok)
        return mole_error(err, MOLE_ERR_IO, "out of memory building the frame");
    FloatBuf* all2d = solid;
    FloatBuf* all3d = &r->opaque;
    const unsigned char* pixels;
    int row0, row1;
    if (atlas_dirty(r->atlas, &pixels, &row0, &row1)) {
        glBindTexture(GL_TEXTURE_2D, r->atlas_tex);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, row0, ATLAS_SIZE, row1 - row0, GL_RED,
                        GL_UNSIGNED_BYTE, pixels + (size_t)row0 * ATLAS_SIZE);
    }

    bool ms = r->aa == MOLE_AA_MSAA;
    float vp[16];
    view_projection(&f->camera, r->w, r->h, vp);
    /* without MSAA only the 3-D scene's box goes through the texture: the background
     * elsewhere is drawn straight into the image, which saves a full-frame copy */
    int box[4] = {0, 0, r->w, r->h}, rect[4];
    bool scene = all3d->count > 0;
    if (!ms && scene)
        scene_box(all3d, vp, r->w, r->h, box);

    glViewport(0, 0, r->w, r->h);
    glDisable(GL_CULL_FACE);
    /* blending only where something is translucent: on llvmpipe a blended pixel is a
     * read-modify-write of every sample, which costs as much as the shading */
    glDisable(GL_BLEND);
    /* alpha accumulates to 1 so the image stays opaque under translucent items */
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(r->prog_flat);
    glUniform2f(r->uflat_size, (float)r->w, (float)r->h);
    glUseProgram(r->prog2d);
    glUniform2f(r->u2_size, (float)r->w, (float)r->h);
    glUniform1i(r->u2_atlas, 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->atlas_tex);
    upload(r->vao2d, r->vbo2d, all2d);
    if (!ms) {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        background(r, f);
    }
    if (ms || scene) {
        /* the 3-D target; without MSAA only the scene's box, with FXAA's reach around it */
        glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_ms);
        if (!ms) {
            glEnable(GL_SCISSOR_TEST);
            grow_box(box, FXAA_REACH, r->w, r->h, rect);
            glScissor(rect[0], rect[1], rect[2], rect[3]);
        }
        background(r, f);

        /* the 3-D scene: opaque shapes, then translucent ones blended without depth writes */
        glUseProgram(r->prog3d);
        glUniformMatrix4fv(r->u3_vp, 1, GL_FALSE, vp);
        double lx = -0.35, ly = 0.75, lz = 0.56, ln = sqrt(lx * lx + ly * ly + lz * lz);
        glUniform3f(r->u3_light, (float)(lx / ln), (float)(ly / ln), (float)(lz / ln));
        glUniform3f(r->u3_view, 0.0f, (float)sin(f->camera.elevation),
                    (float)cos(f->camera.elevation));
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_TRUE);
        upload(r->vao3d, r->vbo3d, all3d);
        draw_range(r->vao3d, 0, end_opaque, VERT3D_FLOATS);
        glDepthMask(GL_FALSE);
        glEnable(GL_BLEND);
        draw_range(r->vao3d, end_opaque, all3d->count, VERT3D_FLOATS);
        glDepthMask(GL_TRUE);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_BLEND);
    }
    if (!ms && scene) {
        /* the scene's box into OSMesa's framebuffer, one pixel more each side (where FXAA
         * may blend the box's edge pixels), then with FXAA the pass over it */
        grow_box(box, 1, r->w, r->h, rect);
        glScissor(rect[0], rect[1], rect[2], rect[3]);
        int x1 = rect[0] + rect[2], y1 = rect[1] + rect[3];
        glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_ms);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
        glBlitFramebuffer(rect[0], rect[1], x1, y1, rect[0], rect[1], x1, y1, GL_COLOR_BUFFER_BIT,
                          GL_NEAREST);
        if (r->aa == MOLE_AA_FXAA) {
            /* the pass over the tiles where it may change a pixel only: llvmpipe runs the
             * whole shader for every pixel drawn, discarded or not, so the copy above stands
             * for the rest. The tiles come from the scene read back with one more pixel each
             * side (the contrast test's neighbours). */
            int rd[4];
            grow_box(box, 2, r->w, r->h, rd);
            glPixelStorei(GL_PACK_ALIGNMENT, 1);
            glReadPixels(rd[0], rd[1], rd[2], rd[3], GL_RGBA, GL_UNSIGNED_BYTE, r->block);
            size_t tiles =
                mole_fxaa_tiles(r->block, rd[2], rd[3], rd[0], rd[1], rect, r->luma, &r->tiles);
            if (tiles == (size_t)-1)
                return mole_error(err, MOLE_ERR_IO, "out of memory for the FXAA pass");
            if (tiles > 0) {
                glUseProgram(r->prog_fxaa);
                glUniform1i(r->uf_scene, 0);
                glUniform2f(r->uf_rcp, 1.0f / (float)r->w, 1.0f / (float)r->h);
                glBindTexture(GL_TEXTURE_2D, r->tex_scene);
                glBindVertexArray(r->vao_fxaa);
                glBindBuffer(GL_ARRAY_BUFFER, r->vbo_fxaa);
                glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->tiles.count * sizeof(float)),
                             r->tiles.data, GL_STREAM_DRAW);
                glDrawArrays(GL_TRIANGLES, 0, (GLsizei)(r->tiles.count / 2));
                glBindTexture(GL_TEXTURE_2D, r->atlas_tex);
            }
        }
        glDisable(GL_SCISSOR_TEST);
    }

    /* the overlay on top, unfiltered without MSAA: opaque rectangles (solid: the colour-only
     * program, as the background), then the blended rest */
    glUseProgram(r->prog_flat);
    draw_range(r->vao2d, 6 * VERT2D_FLOATS, end_solid, VERT2D_FLOATS);
    glUseProgram(r->prog2d);
    glEnable(GL_BLEND);
    draw_range(r->vao2d, end_solid, all2d->count, VERT2D_FLOATS);

    if (ms) {
        /* resolve the samples straight into OSMesa's framebuffer, which is our memory laid out
         * top row first (OSMESA_Y_UP 0): no glReadPixels, no flip */
        glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_ms);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
        glBlitFramebuffer(0, 0, r->w, r->h, 0, 0, r->w, r->h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    /* glFinish waits for llvmpipe */
    glFinish();
    GLenum e = glGetError();
    if (e != GL_NO_ERROR)
        return mole_error(err, MOLE_ERR_IO, "OpenGL error 0x%x while drawing the frame", e);
    memcpy(rgba, r->image, (size_t)r->w * (size_t)r->h * 4);
    return MOLE_OK;
}

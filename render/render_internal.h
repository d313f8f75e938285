/* render internals: the vertex buffers the frame is tessellated into, and the glyph atlas */
#ifndef MOLE_RENDER_INTERNAL_H
#define MOLE_RENDER_INTERNAL_H

#include <stddef.h>

#include "molesim/render.h"

/* a growable array of floats, reused frame after frame so a steady animation allocates
 * nothing once the largest frame has been seen */
typedef struct FloatBuf {
    float* data;
    size_t count, capacity; /* floats */
} FloatBuf;

bool floatbuf_reserve(FloatBuf* b, size_t more);
void floatbuf_free(FloatBuf* b);

/* ---- files another writer made (files.c) ------------------------------------------------- */

typedef enum MoleFileKind {
    MOLE_FILE_PNG,
    MOLE_FILE_MP4,
    MOLE_FILE_GIF,
    MOLE_FILE_PDF,
    MOLE_FILE_SVG
} MoleFileKind;

/* true when the regular file open on fd holds a whole file of that kind, read through its
 * structure (PNG chunks to IEND, MP4 boxes with moov, GIF trailer) or its end (%%EOF near
 * a PDF's end, </svg> closing an SVG): PLplot and ffmpeg report no write error of their own
 * on a full disk */
bool mole_file_complete(int fd, MoleFileKind kind);

/* 3-D vertices: position (m), normal, colour = 10 floats */
#define VERT3D_FLOATS 10
/* 2-D vertices: position (px), atlas uv (< 0: solid), colour = 8 floats */
#define VERT2D_FLOATS 8

/* tessellates one shape into triangles appended to out; false when out of memory */
bool mesh_shape(FloatBuf* out, const MoleRenderShape* s);

/* ---- the FXAA pass (fxaa.c) ---------------------------------------------------------------- */

/* the pass's shaders: triangles at a_pos (px, GL's window coordinates) and FXAA 3.11's
 * quality filter of u_scene (the scene's colour, bilinear) with u_rcp = 1 / the image size */
extern const char MOLE_FXAA_VS[];
extern const char MOLE_FXAA_FS[];

/* FXAA's contrast test (the shader's THRESHOLD, THRESHOLD_MIN) and the CPU's tile, px */
#define FXAA_THRESHOLD 0.125f
#define FXAA_THRESHOLD_MIN 0.0625f
#define FXAA_TILE 8

/* the tiles of test (x, y, width, height in window px) holding a pixel FXAA may change, as
 * triangles (2 floats a vertex, window px) in out; block is the RGBA image of the rectangle
 * at (bx, by) of size bw x bh holding test and its neighbours (GL's rows, bottom first), luma
 * scratch space of bw * bh floats. The number of tiles, (size_t)-1 when out of memory. */
size_t mole_fxaa_tiles(const uint8_t* block, int bw, int bh, int bx, int by, const int test[4],
                       float* luma, FloatBuf* out);

/* ---- glyph atlas (text.c) ---------------------------------------------------------------- */

typedef struct Glyph {
    unsigned code;        /* Unicode code point */
    float advance;        /* px */
    int left, top;        /* px, bitmap offset from the pen (top: above the baseline) */
    int w, h;             /* px, bitmap size */
    float u0, v0, u1, v1; /* atlas coordinates */
} Glyph;

#define ATLAS_SIZE 2048
#define ATLAS_MAX_SETS 16

/* the glyphs of one face at one pixel size */
typedef struct GlyphSet {
    int size;
    bool bold;
    int count;
    Glyph* glyphs; /* sorted by code */
    float ascent;  /* px */
} GlyphSet;

typedef struct Atlas Atlas;

/* loads the faces; NULL with err set when a font file cannot be read */
Atlas* atlas_create(const char* regular, const char* bold, MoleError* err);
void atlas_destroy(Atlas* a);
/* the set for a size (rasterised on first use into the atlas image); NULL if it is full */
const GlyphSet* atlas_set(Atlas* a, int size, bool bold);
const Glyph* atlas_glyph(const GlyphSet* set, unsigned code);
/* the atlas image (ATLAS_SIZE^2, 8-bit coverage) and the rows changed since the last call,
 * so the caller uploads only those; returns false when nothing changed */
bool atlas_dirty(Atlas* a, const unsigned char** pixels, int* row0, int* row1);

/* decodes one UTF-8 code point from *s and advances it; invalid bytes give '?' */
unsigned utf8_next(const char** s);

#endif

/* render: text through FreeType. Glyphs are rasterised once per pixel size into one 8-bit
 * atlas image, shelf-packed, so a frame's text is one textured draw with the other overlay
 * items and costs nothing to rasterise after the first frame. */
#include <ft2build.h>
#include FT_FREETYPE_H

#include <stdlib.h>
#include <string.h>

#include "render_internal.h"

struct Atlas {
    FT_Library lib;
    FT_Face face[2];               /* regular, bold */
    unsigned char* pixels;         /* ATLAS_SIZE * ATLAS_SIZE */
    int shelf_x, shelf_y, shelf_h; /* packing cursor */
    int dirty0, dirty1;            /* rows changed since the last upload, dirty1 exclusive */
    int set_count;
    GlyphSet sets[ATLAS_MAX_SETS];
};

/* the characters a label may use: printable ASCII, Latin-1, and the few symbols physics
 * text needs (minus sign, Greek, arrows, approximately, middle dot, dashes) */
static const unsigned EXTRA_CODES[] = {0x0394, 0x03B1, 0x03BC, 0x03C4, 0x2013, 0x2014,
                                       0x2026, 0x2190, 0x2192, 0x2212, 0x2248, 0x2264,
                                       0x2265, 0x25B2, 0x25BC, 0x2022};

static int code_list(unsigned* out)
{
    int n = 0;
    for (unsigned c = 32; c < 127; c++)
        out[n++] = c;
    for (unsigned c = 0xA0; c <= 0xFF; c++)
        out[n++] = c;
    for (size_t i = 0; i < sizeof EXTRA_CODES / sizeof EXTRA_CODES[0]; i++)
        out[n++] = EXTRA_CODES[i];
    return n;
}

Atlas* atlas_create(const char* regular, const char* bold, MoleError* err)
{
    Atlas* a = calloc(1, sizeof *a);
    if (!a) {
        mole_error(err, MOLE_ERR_IO, "out of memory for the glyph atlas");
        return NULL;
    }
    a->pixels = calloc((size_t)ATLAS_SIZE * ATLAS_SIZE, 1);
    if (!a->pixels || FT_Init_FreeType(&a->lib) != 0) {
        mole_error(err, MOLE_ERR_IO, "FreeType could not start");
        free(a->pixels), free(a);
        return NULL;
    }
    const char* paths[2] = {regular, bold};
    for (int i = 0; i < 2; i++) {
        if (FT_New_Face(a->lib, paths[i], 0, &a->face[i]) != 0) {
            mole_error(err, MOLE_ERR_IO,
                       "cannot read the font %s (install fonts-dejavu-core or pass another "
                       "TrueType font)",
                       paths[i]);
            atlas_destroy(a);
            return NULL;
        }
    }
    a->dirty0 = ATLAS_SIZE;
    return a;
}

void atlas_destroy(Atlas* a)
{
    if (!a)
        return;
    for (int i = 0; i < a->set_count; i++)
        free(a->sets[i].glyphs);
    for (int i = 0; i < 2; i++)
        if (a->face[i])
            FT_Done_Face(a->face[i]);
    FT_Done_FreeType(a->lib);
    free(a->pixels);
    free(a);
}

/* places a w x h bitmap on the current shelf (or a new one); false when the atlas is full */
static bool pack(Atlas* a, int w, int h, int* x, int* y)
{
    if (a->shelf_x + w + 1 > ATLAS_SIZE) {
        a->shelf_y += a->shelf_h + 1;
        a->shelf_x = 0;
        a->shelf_h = 0;
    }
    if (a->shelf_y + h + 1 > ATLAS_SIZE || w + 1 > ATLAS_SIZE)
        return false;
    *x = a->shelf_x, *y = a->shelf_y;
    a->shelf_x += w + 1;
    if (h > a->shelf_h)
        a->shelf_h = h;
    return true;
}

static int cmp_glyph(const void* x, const void* y)
{
    unsigned a = ((const Glyph*)x)->code, b = ((const Glyph*)y)->code;
    return (a > b) - (a < b);
}

const GlyphSet* atlas_set(Atlas* a, int size, bool bold)
{
    for (int i = 0; i < a->set_count; i++)
        if (a->sets[i].size == size && a->sets[i].bold == bold)
            return &a->sets[i];
    if (a->set_count >= ATLAS_MAX_SETS)
        return NULL;
    FT_Face face = a->face[bold ? 1 : 0];
    if (FT_Set_Pixel_Sizes(face, 0, (FT_UInt)size) != 0)
        return NULL;
    unsigned codes[256];
    int n = code_list(codes);
    GlyphSet* set = &a->sets[a->set_count];
    set->glyphs = calloc((size_t)n, sizeof *set->glyphs);
    if (!set->glyphs)
        return NULL;
    set->size = size, set->bold = bold, set->count = 0;
    set->ascent = (float)face->size->metrics.ascender / 64.0f;
    for (int i = 0; i < n; i++) {
        FT_UInt index = FT_Get_Char_Index(face, codes[i]);
        if (index == 0 || FT_Load_Glyph(face, index, FT_LOAD_RENDER) != 0)
            continue; /* the font lacks it: text shows '?' */
        FT_GlyphSlot g = face->glyph;
        Glyph* out = &set->glyphs[set->count];
        out->code = codes[i];
        out->advance = (float)g->advance.x / 64.0f;
        out->left = g->bitmap_left, out->top = g->bitmap_top;
        out->w = (int)g->bitmap.width, out->h = (int)g->bitmap.rows;
        if (out->w > 0 && out->h > 0) {
            int x, y;
            if (!pack(a, out->w, out->h, &x, &y))
                break; /* atlas full: keep what fitted */
            for (int r = 0; r < out->h; r++)
                memcpy(a->pixels + (size_t)(y + r) * ATLAS_SIZE + x,
                       g->bitmap.buffer + (ptrdiff_t)r * g->bitmap.pitch, (size_t)out->w);
            out->u0 = (float)x / ATLAS_SIZE, out->v0 = (float)y / ATLAS_SIZE;
            out->u1 = (float)(x + out->w) / ATLAS_SIZE, out->v1 = (float)(y + out->h) / ATLAS_SIZE;
            if (y < a->dirty0)
                a->dirty0 = y;
            if (y + out->h > a->dirty1)
                a->dirty1 = y + out->h;
        }
        set->count++;
    }
    qsort(set->glyphs, (size_t)set->count, sizeof *set->glyphs, cmp_glyph);
    a->set_count++;
    return set;
}

const Glyph* atlas_glyph(const GlyphSet* set, unsigned code)
{
    int lo = 0, hi = set->count - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (set->glyphs[mid].code == code)
            return &set->glyphs[mid];
        if (set->glyphs[mid].code < code)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return code == '?' ? NULL : atlas_glyph(set, '?');
}

bool atlas_dirty(Atlas* a, const unsigned char** pixels, int* row0, int* row1)
{
    if (a->dirty1 <= a->dirty0)
        return false;
    *pixels = a->pixels;
    *row0 = a->dirty0, *row1 = a->dirty1;
    a->dirty0 = ATLAS_SIZE, a->dirty1 = 0;
    return true;
}

unsigned utf8_next(const char** s)
{
    const unsigned char* p = (const unsigned char*)*s;
    unsigned c = p[0];
    int extra = c < 0x80             ? 0
                : (c & 0xE0) == 0xC0 ? 1
                : (c & 0xF0) == 0xE0 ? 2
                : (c & 0xF8) == 0xF0 ? 3
                                     : -1;
    if (extra < 0) {
        *s += 1;
        return '?';
    }
    unsigned code = extra == 0 ? c : c & (0x3Fu >> extra);
    for (int i = 1; i <= extra; i++) {
        if ((p[i] & 0xC0) != 0x80) {
            *s += i;
            return '?';
        }
        code = (code << 6) | (p[i] & 0x3Fu);
    }
    *s += extra + 1;
    return code;
}

/* render tests: the FXAA pass (issue 14). A hard diagonal edge of the 3-D scene, which a
 * frame without anti-aliasing draws as a stair of two colours, gets blended pixels on it;
 * every filtered pixel stays within its 3x3 neighbourhood's colours; text drawn over the
 * scene's box comes out exactly as without anti-aliasing (the overlay is drawn after the
 * pass, not filtered); overlay lines carry their own coverage. Skips (77) where OSMesa gives
 * no context. */
#include <stdlib.h>

#include "harness.h"
#include "molesim/render.h"
#include "osmesa_probe.h"

enum { W = 320, H = 180 };

static int luma(const uint8_t* img, int x, int y)
{
    const uint8_t* p = img + ((size_t)y * W + x) * 4;
    return (299 * p[0] + 587 * p[1] + 114 * p[2] + 500) / 1000;
}

static MoleRenderer* make(MoleAntialias aa)
{
    MoleRendererDef def = mole_renderer_default();
    def.width = W, def.height = H, def.antialias = aa;
    MoleError err = {{0}};
    MoleRenderer* r = mole_renderer_create(&def, &err);
    if (!r)
        fprintf(stderr, "%s\n", err.msg);
    return r;
}

int main(void)
{
    MoleRenderer* fx = make(MOLE_AA_FXAA);
    MoleRenderer* no = fx ? make(MOLE_AA_NONE) : NULL;
    if (!fx || !no) {
        if (osmesa_absent())
            return 77;
        CHECK(fx != NULL && no != NULL);
        return mole_test_exit();
    }
    CHECK(mole_renderer_antialias(fx) == MOLE_AA_FXAA);
    CHECK(mole_renderer_samples(fx) == 0);

    /* a red cylinder along a diagonal, seen from the side on a flat white background: its
     * silhouettes are straight lines at 30 degrees; text in the empty corner of its box */
    MoleRenderShape body;
    memset(&body, 0, sizeof body);
    body.kind = MOLE_SHAPE_CYLINDER;
    body.a[0] = -0.12, body.a[1] = -0.07, body.b[0] = 0.12, body.b[1] = 0.07;
    body.radius = 0.02;
    body.color = (MoleRgba){0.9f, 0.05f, 0.05f, 1};
    MoleRenderText text;
    memset(&text, 0, sizeof text);
    text.x = 72, text.y = 50, text.size = 16, text.color = (MoleRgba){0, 0, 0, 1};
    snprintf(text.text, sizeof text.text, "FXAA text");
    MoleRenderFrame f;
    memset(&f, 0, sizeof f);
    f.camera.view_width = 0.4;
    f.background_top = f.background_bottom = (MoleRgba){1, 1, 1, 1};
    f.shapes = &body, f.shape_count = 1;
    f.texts = &text, f.text_count = 1;

    uint8_t* a = malloc((size_t)W * H * 4); /* FXAA */
    uint8_t* b = malloc((size_t)W * H * 4); /* none */
    MoleError err = {{0}};
    CHECK(mole_render_frame(fx, &f, a, &err) == MOLE_OK);
    CHECK(mole_render_frame(no, &f, b, &err) == MOLE_OK);

    /* the upper silhouette, row by row: without anti-aliasing the step from the background
     * (exactly white) to the body is one pixel to the next, two colours; FXAA blends the
     * pixels beside the step, so one of the two lies strictly between them. Rows 40..100 are
     * the silhouette's middle, clear of the caps. */
    int steps = 0, blended = 0;
    for (int y = 40; y <= 100; y++)
        for (int x = 1; x < W; x++) {
            int l0 = luma(b, x - 1, y), l1 = luma(b, x, y);
            if (l0 != 255 || l1 > 200)
                continue;
            steps++;
            int lo = l1 < l0 ? l1 : l0, hi = l1 < l0 ? l0 : l1;
            int f0 = luma(a, x - 1, y), f1 = luma(a, x, y);
            blended += (f0 > lo + 2 && f0 < hi - 2) || (f1 > lo + 2 && f1 < hi - 2);
            break; /* the first step of the row: the upper silhouette */
        }
    printf("steps of the silhouette %d, blended by FXAA %d\n", steps, blended);
    CHECK(steps >= 50);
    CHECK(blended >= steps * 3 / 4);

    /* FXAA moves the sample by at most a pixel: each colour lies within the 3x3 colours of
     * the unfiltered frame (channel by channel, one level of rounding) */
    int outside = 0;
    for (int y = 1; y < H - 1; y++)
        for (int x = 1; x < W - 1; x++)
            for (int c = 0; c < 3; c++) {
                int lo = 255, hi = 0;
                for (int dy = -1; dy <= 1; dy++)
                    for (int dx = -1; dx <= 1; dx++) {
                        int v = b[((size_t)(y + dy) * W + x + dx) * 4 + c];
                        lo = v < lo ? v : lo, hi = v > hi ? v : hi;
                    }
                int v = a[((size_t)y * W + x) * 4 + c];
                outside += v < lo - 1 || v > hi + 1;
            }
    CHECK(outside == 0);

    /* the text: every pixel of its box exactly as without anti-aliasing. Its glyphs have hard
     * edges (many neighbours differ by over a quarter of the range), which the pass, were it
     * run over the text, would blend. */
    int edges = 0, differ = 0;
    for (int y = 32; y < 56; y++)
        for (int x = 70; x < 160; x++) {
            edges += abs(luma(b, x, y) - luma(b, x + 1, y)) > 64;
            differ += memcmp(a + ((size_t)y * W + x) * 4, b + ((size_t)y * W + x) * 4, 4) != 0;
        }
    printf("text box: %d hard edges, %d pixels unlike the unfiltered frame\n", edges, differ);
    CHECK(edges > 40);
    CHECK(differ == 0);
    /* and the text lies inside the pass's box: the body's pixels reach above and below it
     * and left and right of it, so the pass ran there (the body spans x 56..264, y 20..160) */
    int red_left = 0, red_right = 0;
    for (int y = 0; y < H; y++) {
        red_left += a[((size_t)y * W + 60) * 4 + 1] < 100;
        red_right += a[((size_t)y * W + 260) * 4 + 1] < 100;
    }
    CHECK(red_left > 0 && red_right > 0);

    /* an overlay line under FXAA has its own coverage: a slanted line leaves partly covered
     * pixels (more than two grey levels), where the unfiltered frame has two */
    MoleRenderLine line = {20, 20, 300, 120, 1.0, {0, 0, 0, 1}};
    MoleRenderFrame lf;
    memset(&lf, 0, sizeof lf);
    lf.camera.view_width = 1;
    lf.background_top = lf.background_bottom = (MoleRgba){1, 1, 1, 1};
    lf.lines = &line, lf.line_count = 1;
    int distinct[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        CHECK(mole_render_frame(k ? no : fx, &lf, k ? b : a, &err) == MOLE_OK);
        int levels[256] = {0};
        for (size_t i = 0; i < (size_t)W * H * 4; i += 4)
            levels[(k ? b : a)[i]] = 1;
        for (int i = 0; i < 256; i++)
            distinct[k] += levels[i];
    }
    printf("grey levels of a 1-px slanted line: FXAA %d, none %d\n", distinct[0], distinct[1]);
    CHECK(distinct[0] >= 8);
    CHECK(distinct[1] == 2);

    free(a), free(b);
    mole_renderer_destroy(fx);
    mole_renderer_destroy(no);
    return mole_test_exit();
}

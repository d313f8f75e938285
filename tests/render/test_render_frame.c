/* render tests: the renderer alone. A small frame is not blank, a body's colour stands where
 * the camera projects it and moves with it, MSAA smooths edges, text reaches the image, PNG
 * files round-trip. Skips (77) where OSMesa gives no context. */
#include <stdlib.h>
#include <unistd.h>

#include "harness.h"
#include "molesim/render.h"

enum { W = 320, H = 180 };

/* centroid (column, row) of pixels close to the pure red the test body has */
static int red_centroid(const uint8_t* img, double* cx, double* cy)
{
    double sx = 0, sy = 0;
    int n = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t* p = img + ((size_t)y * W + x) * 4;
            if (p[0] > 60 && p[0] > 3 * p[1] && p[0] > 3 * p[2])
                sx += x, sy += y, n++;
        }
    *cx = n ? sx / n : NAN, *cy = n ? sy / n : NAN;
    return n;
}

static MoleRenderFrame scene(MoleRenderShape* body, double x)
{
    memset(body, 0, sizeof *body);
    body->kind = MOLE_SHAPE_CYLINDER;
    body->a[0] = x - 0.02, body->b[0] = x + 0.02;
    body->radius = 0.015;
    body->color = (MoleRgba){0.9f, 0.05f, 0.05f, 1};
    MoleRenderFrame f;
    memset(&f, 0, sizeof f);
    f.camera.view_width = 0.4;
    f.camera.elevation = 0.3;
    f.background_top = f.background_bottom = (MoleRgba){1, 1, 1, 1};
    f.shapes = body;
    f.shape_count = 1;
    return f;
}

int main(void)
{
    MoleRendererDef def = mole_renderer_default();
    def.width = W, def.height = H, def.antialias = MOLE_AA_MSAA;
    def.samples = 64; /* far above any driver: must be clamped, not refused */
    MoleError err = {{0}};
    MoleRenderer* r = mole_renderer_create(&def, &err);
    if (!r && strstr(err.msg, "OSMesa")) {
        printf("skipped: %s\n", err.msg);
        return 77;
    }
    CHECK(r != NULL);
    if (!r) {
        fprintf(stderr, "%s\n", err.msg);
        return mole_test_exit();
    }
    printf("%s, %d samples\n", mole_renderer_gl_info(r), mole_renderer_samples(r));
    CHECK(mole_renderer_samples(r) >= 1 && mole_renderer_samples(r) <= 64);
    CHECK_CONTAINS(mole_renderer_gl_info(r), "Core Profile");

    uint8_t* a = malloc((size_t)W * H * 4);
    uint8_t* b = malloc((size_t)W * H * 4);
    MoleRenderShape body;

    /* not blank: the body covers a fair area and the image is opaque */
    MoleRenderFrame f = scene(&body, -0.05);
    CHECK(mole_render_frame(r, &f, a, &err) == MOLE_OK);
    double ax, ay, bx, by;
    int na = red_centroid(a, &ax, &ay);
    printf("red pixels %d at (%.2f, %.2f)\n", na, ax, ay);
    CHECK(na > 500);
    int opaque = 1;
    for (size_t i = 3; i < (size_t)W * H * 4; i += 4)
        opaque &= a[i] == 255;
    CHECK(opaque);

    /* the body stands where the camera projects it */
    double centre[3] = {-0.05, 0, 0}, px[2];
    mole_render_project(&f.camera, W, H, centre, px);
    CHECK_NEAR(ax, px[0], 1.0);
    CHECK_NEAR(ay, px[1], 2.0); /* the lit top shows more than the bottom: a little above */

    /* and moves with it: 0.1 m is W * 0.1 / 0.4 = 80 px along the rows */
    f = scene(&body, 0.05);
    CHECK(mole_render_frame(r, &f, b, &err) == MOLE_OK);
    int nb = red_centroid(b, &bx, &by);
    CHECK(nb > 500);
    CHECK_NEAR(bx - ax, 0.1 * W / 0.4, 1.0);
    CHECK_NEAR(by - ay, 0.0, 0.5);

    /* MSAA: a slanted solid line leaves partly covered pixels, so more than two values */
    MoleRenderLine line = {20, 20, 300, 120, 3.0, {0, 0, 0, 1}};
    MoleRenderFrame lf;
    memset(&lf, 0, sizeof lf);
    lf.camera.view_width = 1;
    lf.background_top = lf.background_bottom = (MoleRgba){1, 1, 1, 1};
    lf.lines = &line, lf.line_count = 1;
    CHECK(mole_render_frame(r, &lf, a, &err) == MOLE_OK);
    int levels[256] = {0}, distinct = 0;
    for (size_t i = 0; i < (size_t)W * H * 4; i += 4)
        levels[a[i]] = 1;
    for (int i = 0; i < 256; i++)
        distinct += levels[i];
    printf("grey levels along an anti-aliased line: %d\n", distinct);
    CHECK(distinct >= 4);

    /* text through FreeType darkens its box */
    MoleRenderText text;
    memset(&text, 0, sizeof text);
    text.x = 10, text.y = 40, text.size = 24, text.color = (MoleRgba){0, 0, 0, 1};
    snprintf(text.text, sizeof text.text, "molesim \xc2\xb5s \xc3\x97 10");
    lf.line_count = 0;
    lf.texts = &text, lf.text_count = 1;
    CHECK(mole_render_frame(r, &lf, a, &err) == MOLE_OK);
    int dark = 0;
    for (int y = 15; y < 48; y++)
        for (int x = 8; x < 220; x++)
            dark += a[((size_t)y * W + x) * 4] < 128;
    printf("dark text pixels %d\n", dark);
    CHECK(dark > 200);
    CHECK(mole_render_text_width(r, "molesim", 24, false) > 60);

    /* PNG round trip */
    char path[256];
    snprintf(path, sizeof path, "/tmp/molesim-test-render-%ld.png", (long)getpid());
    CHECK(mole_png_write(path, a, W, H, &err) == MOLE_OK);
    uint8_t* back = NULL;
    int w = 0, h = 0;
    CHECK(mole_png_read(path, &back, &w, &h, &err) == MOLE_OK);
    CHECK(w == W && h == H);
    CHECK(back && memcmp(back, a, (size_t)W * H * 4) == 0);
    remove(path);
    free(back);

    /* bad input is an error with a message, not a crash */
    lf.camera.view_width = 0;
    CHECK(mole_render_frame(r, &lf, a, &err) == MOLE_ERR_INVALID);
    CHECK_CONTAINS(err.msg, "view width");
    MoleRendererDef bad = def;
    bad.font_path = "/nonexistent/font.ttf";
    MoleRenderer* r2 = mole_renderer_create(&bad, &err);
    CHECK(r2 == NULL);
    CHECK_CONTAINS(err.msg, "/nonexistent/font.ttf");
    mole_renderer_destroy(NULL);

    free(a), free(b);
    mole_renderer_destroy(r);
    return mole_test_exit();
}

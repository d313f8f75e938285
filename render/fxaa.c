/* render: the FXAA pass, a fullscreen triangle that filters the scene's single-sample colour
 * texture into the output framebuffer (render.c draws the overlay afterwards).
 *
 * The algorithm is FXAA 3.11's "quality" path as Timothy Lottes published it (NVIDIA, 2011),
 * written here from its description:
 * 1. luma of the pixel and its 4 neighbours; a contrast (max - min) below max(1/16,
 *    1/8 of the brightest) is no edge, and the pixel is discarded: the copy of the scene
 *    under the pass stays, bit for bit (most of a frame);
 * 2. a sub-pixel amount from how far the pixel stands from the 3x3 low-pass average, for
 *    features thinner than a pixel;
 * 3. the edge's direction from second differences (horizontal when the rows change more
 *    than the columns), its side from the steeper of the two gradients across it;
 * 4. a search along the edge from half a pixel off the centre, both ways, with growing
 *    steps, until the average luma of the edge's pair leaves the gradient's quarter: the ends;
 * 5. the nearer end gives how far the pixel lies along a stair step, hence how much of the
 *    other side to blend in: the sample point moves across the edge by that fraction (the
 *    bilinear fetch does the blend), or by the sub-pixel amount if that is larger.
 * Tuning: FXAA 3.11's default sub-pixel amount 0.75 and the thresholds its notes call "high
 * quality", 1/8 and 1/16 (its defaults are 1/6 and 1/12); the search takes up to 12 steps (the
 * "39" preset's sizes). Luma is Rec. 601 from rgb, the scene being opaque. */
#include <math.h>
#include <string.h>

#include "render_internal.h"

const char MOLE_FXAA_VS[] =
    "#version 330 core\n"
    "layout(location = 0) in vec2 a_pos;\n" /* px, GL's window coordinates */
    "uniform vec2 u_rcp;\n"
    "void main() { gl_Position = vec4(a_pos * u_rcp * 2.0 - 1.0, 0.0, 1.0); }\n";

const char MOLE_FXAA_FS[] =
    "#version 330 core\n"
    "uniform sampler2D u_scene;\n"
    "uniform vec2 u_rcp;\n" /* 1 / the image size */
    "out vec4 o_col;\n"
    "const float SUBPIX = 0.75, THRESHOLD = 0.125, THRESHOLD_MIN = 0.0625;\n"
    "const int STEPS = 12;\n"
    "const float STEP[12] = float[12](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, "
    "8.0);\n"
    "float luma(vec3 c) { return dot(c, vec3(0.299, 0.587, 0.114)); }\n"
    "float lumaAt(vec2 p) { return luma(textureLod(u_scene, p, 0.0).rgb); }\n"
    "float lumaOff(ivec2 p, ivec2 o) {\n"
    "  ivec2 q = clamp(p + o, ivec2(0), textureSize(u_scene, 0) - 1);\n"
    "  return luma(texelFetch(u_scene, q, 0).rgb);\n"
    "}\n"
    "void main() {\n"
    "  ivec2 ip = ivec2(gl_FragCoord.xy);\n"
    "  vec2 pos = gl_FragCoord.xy * u_rcp;\n" /* the pixel's centre */
    "  vec4 rgbM = texelFetch(u_scene, ip, 0);\n"
    "  float lM = luma(rgbM.rgb);\n"
    "  float lN = lumaOff(ip, ivec2(0, 1)), lS = lumaOff(ip, ivec2(0, -1));\n"
    "  float lE = lumaOff(ip, ivec2(1, 0)), lW = lumaOff(ip, ivec2(-1, 0));\n"
    "  float hi = max(max(max(lN, lS), max(lE, lW)), lM);\n"
    "  float lo = min(min(min(lN, lS), min(lE, lW)), lM);\n"
    "  float range = hi - lo;\n"
    "  if (range < max(THRESHOLD_MIN, hi * THRESHOLD)) discard;\n"
    "  float lNW = lumaOff(ip, ivec2(-1, 1)), lNE = lumaOff(ip, ivec2(1, 1));\n"
    "  float lSW = lumaOff(ip, ivec2(-1, -1)), lSE = lumaOff(ip, ivec2(1, -1));\n"
    /* 2. sub-pixel: the 3x3 tent average against the centre, eased */
    "  float avg = (2.0 * (lN + lS + lE + lW) + (lNW + lNE + lSW + lSE)) / 12.0;\n"
    "  float sub = clamp(abs(avg - lM) / range, 0.0, 1.0);\n"
    "  sub = (-2.0 * sub + 3.0) * sub * sub;\n"
    "  float subpix = sub * sub * SUBPIX;\n"
    /* 3. direction and side */
    "  float edgeH = abs(lNW + lSW - 2.0 * lW) + 2.0 * abs(lN + lS - 2.0 * lM) + "
    "abs(lNE + lSE - 2.0 * lE);\n"
    "  float edgeV = abs(lNW + lNE - 2.0 * lN) + 2.0 * abs(lW + lE - 2.0 * lM) + "
    "abs(lSW + lSE - 2.0 * lS);\n"
    "  bool horz = edgeH >= edgeV;\n" /* the edge runs along the rows: blend across them */
    "  float l1 = horz ? lS : lW, l2 = horz ? lN : lE;\n"
    "  float g1 = l1 - lM, g2 = l2 - lM;\n"
    "  bool side1 = abs(g1) >= abs(g2);\n"
    "  float gradient = max(abs(g1), abs(g2));\n"
    "  float stepLen = horz ? u_rcp.y : u_rcp.x;\n"
    "  float lPair;\n" /* the average luma of the pixel and its neighbour across the edge */
    "  if (side1) { stepLen = -stepLen; lPair = 0.5 * (l1 + lM); } else lPair = 0.5 * (l2 + lM);\n"
    /* 4. the search along the edge, half a pixel towards the side */
    "  vec2 onEdge = pos;\n"
    "  if (horz) onEdge.y += 0.5 * stepLen; else onEdge.x += 0.5 * stepLen;\n"
    "  vec2 along = horz ? vec2(u_rcp.x, 0.0) : vec2(0.0, u_rcp.y);\n"
    "  vec2 p1 = onEdge - along * STEP[0], p2 = onEdge + along * STEP[0];\n"
    "  float e1 = lumaAt(p1) - lPair, e2 = lumaAt(p2) - lPair;\n"
    "  float quarter = 0.25 * gradient;\n"
    "  bool done1 = abs(e1) >= quarter, done2 = abs(e2) >= quarter;\n"
    "  for (int i = 1; i < STEPS && !(done1 && done2); i++) {\n"
    "    if (!done1) { p1 -= along * STEP[i]; e1 = lumaAt(p1) - lPair; done1 = abs(e1) >= quarter; }\n"
    "    if (!done2) { p2 += along * STEP[i]; e2 = lumaAt(p2) - lPair; done2 = abs(e2) >= quarter; }\n"
    "  }\n"
    /* 5. the nearer end; its luma must have crossed to the other side of the pair's average
     * than the centre, else this pixel is not on the step that end closes */
    "  float d1 = horz ? pos.x - p1.x : pos.y - p1.y;\n"
    "  float d2 = horz ? p2.x - pos.x : p2.y - pos.y;\n"
    "  bool near1 = d1 < d2;\n"
    "  float dist = min(d1, d2);\n"
    "  bool centreBelow = lM - lPair < 0.0;\n"
    "  bool good = ((near1 ? e1 : e2) < 0.0) != centreBelow;\n"
    "  float offset = good ? 0.5 - dist / (d1 + d2) : 0.0;\n"
    "  offset = max(offset, subpix);\n"
    "  vec2 q = pos;\n"
    "  if (horz) q.y += offset * stepLen; else q.x += offset * stepLen;\n"
    "  o_col = vec4(textureLod(u_scene, q, 0.0).rgb, 1.0);\n"
    "}\n";

/* step 1 of the pass on the CPU, tile by tile: llvmpipe runs the whole shader for every pixel
 * it covers, discarded or not (callgrind: ~1150 instructions a pixel), so the pass is drawn
 * only over the tiles holding a pixel the contrast test may pass. The test is FXAA's own with
 * a tenth of slack for rounding, so no pixel the shader would filter is left out. */
size_t mole_fxaa_tiles(const uint8_t* block, int bw, int bh, int bx, int by, const int test[4],
                       float* luma, FloatBuf* out)
{
    for (size_t i = 0; i < (size_t)bw * (size_t)bh; i++) {
        const uint8_t* p = block + 4 * i;
        luma[i] = (0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]) / 255.0f;
    }
    out->count = 0;
    size_t tiles = 0;
    int x0 = test[0] - bx, y0 = test[1] - by, x1 = x0 + test[2], y1 = y0 + test[3];
    for (int ty = y0; ty < y1; ty += FXAA_TILE)
        for (int tx = x0; tx < x1; tx += FXAA_TILE) {
            int ex = tx + FXAA_TILE < x1 ? tx + FXAA_TILE : x1;
            int ey = ty + FXAA_TILE < y1 ? ty + FXAA_TILE : y1;
            bool edge = false;
            for (int y = ty; y < ey && !edge; y++) {
                const float* row = luma + (size_t)y * bw;
                const float* up = y + 1 < bh ? row + bw : row;
                const float* dn = y > 0 ? row - bw : row;
                for (int x = tx; x < ex; x++) {
                    float m = row[x], e = row[x + 1 < bw ? x + 1 : x], w = row[x > 0 ? x - 1 : x];
                    float hi = fmaxf(fmaxf(fmaxf(up[x], dn[x]), fmaxf(e, w)), m);
                    float lo = fminf(fminf(fminf(up[x], dn[x]), fminf(e, w)), m);
                    if (hi - lo >= 0.9f * fmaxf(FXAA_THRESHOLD_MIN, hi * FXAA_THRESHOLD)) {
                        edge = true;
                        break;
                    }
                }
            }
            if (!edge)
                continue;
            if (!floatbuf_reserve(out, 12))
                return (size_t)-1;
            float ax = (float)(bx + tx), ay = (float)(by + ty);
            float cx = (float)(bx + ex), cy = (float)(by + ey);
            const float quad[12] = {ax, ay, cx, ay, cx, cy, ax, ay, cx, cy, ax, cy};
            memcpy(out->data + out->count, quad, sizeof quad);
            out->count += 12;
            tiles++;
        }
    return tiles;
}

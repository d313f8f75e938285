/* render: the module's one entry point, the table of its functions (molesim/render.h).
 * A program that opens libmolesim-render.so with dlopen looks up mole_render_api only, so
 * the rest of the module may change without the program noticing. */
#include "molesim/render.h"

static const MoleRenderApi API = {
    .abi = MOLE_RENDER_ABI,
    .renderer_default = mole_renderer_default,
    .renderer_create = mole_renderer_create,
    .renderer_destroy = mole_renderer_destroy,
    .renderer_samples = mole_renderer_samples,
    .renderer_antialias = mole_renderer_antialias,
    .renderer_gl_info = mole_renderer_gl_info,
    .render_frame = mole_render_frame,
    .text_width = mole_render_text_width,
    .png_write = mole_png_write,
    .video_open = mole_video_open,
    .video_write = mole_video_write,
    .video_close = mole_video_close,
    .video_abort = mole_video_abort,
    .ffmpeg_path = mole_ffmpeg_path,
    .plot_png = mole_plot_png,
};

const MoleRenderApi* mole_render_api(void)
{
    return &API;
}

/* render tests end to end: `molesim render` puts the hammer where the stroke says (the
 * centroid of its colour moves with its x between two frames), a video has the frame count
 * the playback plan gives (ffprobe), a missing ffmpeg is a one-line error with exit 2, and
 * every plot writes a PNG of the size asked. Skips (77) where OSMesa gives no context. */
#include <stdarg.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "molesim/render.h"
#include "osmesa_probe.h"

/* runs a shell command, returns its exit code (-1 if it did not exit) */
static int run(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
static int run(const char* fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* frames.csv: one row per frame, the columns of molesim render --help */
typedef struct FrameRow {
    double t, x1_mm, hammer_drawn_mm, hammer_px, axis_py, px_per_mm;
} FrameRow;

static int read_frames(const char* path, FrameRow* rows, int max)
{
    FILE* f = fopen(path, "r");
    if (!f)
        return -1;
    char line[1024];
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || strncmp(line, "frame,", 6) == 0)
            continue;
        FrameRow r;
        double frame, rate, x0, x2;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &frame, &r.t, &rate, &x0,
                   &r.x1_mm, &x2, &r.hammer_drawn_mm, &r.hammer_px, &r.axis_py,
                   &r.px_per_mm) == 10 &&
            n < max)
            rows[n++] = r;
        else if (n < max)
            n++; /* counted, so a malformed row fails the count check */
    }
    fclose(f);
    return n;
}

/* the hammer's orange (0.92, 0.30, 0.08) shaded: red well above green, blue small; only in
 * the band of the mole's axis, so the chart's orange trace and the labels do not count */
static double hammer_centroid(const char* png, double axis_row, int* count)
{
    uint8_t* img = NULL;
    int w = 0, h = 0;
    MoleError err;
    *count = 0;
    if (mole_png_read(png, &img, &w, &h, &err) != MOLE_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return NAN;
    }
    double sx = 0;
    int n = 0;
    int r0 = (int)axis_row - 12, r1 = (int)axis_row + 12;
    for (int y = r0 < 0 ? 0 : r0; y < h && y <= r1; y++)
        for (int x = 0; x < w; x++) {
            const uint8_t* p = img + ((size_t)y * w + x) * 4;
            if (p[0] > 70 && p[0] > 1.8 * p[1] && p[0] > 3.0 * p[2])
                sx += x, n++;
        }
    free(img);
    *count = n;
    return n ? sx / n : NAN;
}

static int png_size(const char* path, int* w, int* h)
{
    uint8_t* img = NULL;
    MoleError err;
    if (mole_png_read(path, &img, w, h, &err) != MOLE_OK)
        return -1;
    /* non-empty: not one flat colour */
    int varied = 0;
    for (size_t i = 4; i < (size_t)*w * *h * 4 && !varied; i += 4)
        varied = memcmp(img, img + i, 3) != 0;
    free(img);
    return varied;
}

/* the frames ffprobe counts in a video, -1 when it cannot */
static int video_frames(const char* path)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
             "stream=nb_read_frames -of csv=p=0 %s",
             path);
    FILE* pp = popen(cmd, "r");
    int counted = -1;
    if (pp && fscanf(pp, "%d", &counted) != 1)
        counted = -1;
    if (pp)
        pclose(pp);
    return counted;
}

/* the first line of DIR/err.txt into line (size n); *only: it is the file's one line */
static void err_line(const char* dir, char* line, size_t n, bool* only)
{
    char path[512];
    snprintf(path, sizeof path, "%s/err.txt", dir);
    FILE* f = fopen(path, "r");
    line[0] = '\0';
    *only = false;
    if (f && fgets(line, (int)n, f))
        *only = fgetc(f) == EOF;
    if (f)
        fclose(f);
}

/* plot drive of a CSV holding text: exit 2 and one line containing want */
static void plot_drive_refuses(const char* molesim, const char* dir, const char* text,
                               const char* want)
{
    char path[512], line[512];
    snprintf(path, sizeof path, "%s/bad.csv", dir);
    FILE* f = fopen(path, "w");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
    CHECK(run("'%s' plot drive %s --out %s/bad.png 2>%s/err.txt", molesim, path, dir, dir) == 2);
    bool only;
    err_line(dir, line, sizeof line, &only);
    CHECK_CONTAINS(line, want);
    CHECK(only);
}

int main(void)
{
    const char* molesim = getenv("MOLESIM");
    const char* scenes = getenv("MOLE_SCENES_DIR");
    if (!molesim || !scenes) {
        fprintf(stderr, "MOLESIM and MOLE_SCENES_DIR must be set (ctest sets them)\n");
        return 1;
    }
    if (osmesa_absent()) /* OSMesa truly absent: skip, as the frame test does */
        return 77;
    char dir[256];
    snprintf(dir, sizeof dir, "/tmp/molesim-test-render-XXXXXX");
    CHECK(mkdtemp(dir) != NULL);

    /* two stills before the impact: the hammer's colour moves with x1, at the scale
     * frames.csv states; and one after, where the housing carries it forward */
    CHECK(run("'%s' render %s/paper.yaml --size 640x360 --out %s/still --times 0,0.016,0.08",
              molesim, scenes, dir) == 0);
    char path[512];
    snprintf(path, sizeof path, "%s/still/frames.csv", dir);
    FrameRow rows[3];
    CHECK(read_frames(path, rows, 3) == 3);
    double c[3];
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s/still/frame_%05d.png", dir, i);
        int n;
        c[i] = hammer_centroid(path, rows[i].axis_py, &n);
        printf("frame %d: t %.3f s x1 %.3f mm drawn at %.2f px, colour centroid %.2f px (%d px)\n",
               i, rows[i].t, rows[i].x1_mm, rows[i].hammer_px, c[i], n);
        CHECK(n > 300);
    }
    /* before the impact the picture shows the model's x1 unchanged */
    CHECK_NEAR(rows[1].hammer_drawn_mm - rows[0].hammer_drawn_mm, rows[1].x1_mm - rows[0].x1_mm,
               1e-6);
    double want = (rows[1].x1_mm - rows[0].x1_mm) * rows[0].px_per_mm;
    CHECK(want > 4.0); /* a shift the test can see */
    CHECK_NEAR(c[1] - c[0], want, 1.0);
    CHECK_NEAR(c[2] - c[0], rows[2].hammer_px - rows[0].hammer_px, 1.5);
    CHECK(c[2] - c[0] > 20.0);

    /* a video: ffprobe counts as many frames as the playback plan (frames.csv) holds */
    CHECK(run("'%s' render %s/paper.yaml --size 320x180 --fps 12 --slowmo 10 --hold 0.5 "
              "--out %s/vid --video %s/v.mp4",
              molesim, scenes, dir, dir) == 0);
    snprintf(path, sizeof path, "%s/vid/frames.csv", dir);
    FrameRow many[4000];
    int planned = read_frames(path, many, 4000);
    /* 0.116 s at 10x slower and 12 fps is 14 frames; the 4 ms around the impact at 100x
     * instead of 10x add 4.3; the last frame is held 0.5 s (6 more, and itself) */
    printf("planned frames: %d\n", planned);
    CHECK_NEAR(planned, 0.11625 * 10 * 12 + 0.004 * 90 * 12 + 6 + 1, 2.0);
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
             "stream=nb_read_frames,width,height -of csv=p=0 %s/v.mp4",
             dir);
    FILE* pp = popen(cmd, "r");
    int vw = 0, vh = 0, counted = 0;
    CHECK(pp && fscanf(pp, "%d,%d,%d", &vw, &vh, &counted) == 3);
    if (pp)
        pclose(pp);
    printf("ffprobe: %dx%d, %d frames\n", vw, vh, counted);
    CHECK(vw == 320 && vh == 180);
    CHECK(counted == planned);

    /* a GIF of a few stills, and the count again */
    CHECK(run("'%s' render %s/paper.yaml --size 160x90 --times 0,0.01,0.02,0.03,0.04 "
              "--video %s/v.gif",
              molesim, scenes, dir) == 0);
    snprintf(path, sizeof path, "%s/v.gif", dir);
    CHECK(video_frames(path) == 5);

    /* no ffmpeg: exit 2 and one line that says so, before any frame is drawn */
    CHECK(run("PATH=/nonexistent '%s' render %s/paper.yaml --video %s/x.mp4 2>%s/err.txt", molesim,
              scenes, dir, dir) == 2);
    snprintf(path, sizeof path, "%s/err.txt", dir);
    FILE* ef = fopen(path, "r");
    char line[512] = "";
    CHECK(ef && fgets(line, sizeof line, ef));
    CHECK_CONTAINS(line, "ffmpeg not found");
    CHECK(ef && fgetc(ef) == EOF);
    if (ef)
        fclose(ef);
    /* an output that cannot be written is found before rendering, exit 2 */
    CHECK(run("'%s' render %s/paper.yaml --video /nonexistent/dir/x.mp4 2>%s/err.txt", molesim,
              scenes, dir) == 2);
    ef = fopen(path, "r");
    line[0] = '\0';
    CHECK(ef && fgets(line, sizeof line, ef));
    CHECK_CONTAINS(line, "/nonexistent/dir/x.mp4: cannot write");
    if (ef)
        fclose(ef);
    /* and usage errors are exit 2 */
    CHECK(run("'%s' render %s/paper.yaml 2>/dev/null", molesim, scenes) == 2);
    CHECK(run("'%s' render %s/paper.yaml --out %s/x --size 12x12 2>/dev/null", molesim, scenes,
              dir) == 2);
    CHECK(run("'%s' render %s/paper.yaml --video %s/x.avi 2>/dev/null", molesim, scenes, dir) == 2);
    CHECK(run("'%s' render %s/paper.yaml --out %s/x --aa smaa 2>/dev/null", molesim, scenes,
              dir) == 2);
    CHECK(run("'%s' render %s/paper.yaml --out %s/x --aa fxaa --samples 2 2>/dev/null", molesim,
              scenes, dir) == 2);
    /* each mode draws, and says which it used */
    const char* modes[][2] = {{"--aa msaa", "4-sample MSAA"}, {"--samples 2", "2-sample MSAA"},
                              {"--aa none", "no anti-aliasing"}, {"", "(FXAA)"}};
    for (int k = 0; k < 4; k++) {
        CHECK(run("'%s' render %s/paper.yaml --size 160x90 --times impact %s --out %s/aa "
                  "2>%s/aa.txt",
                  molesim, scenes, modes[k][0], dir, dir) == 0);
        snprintf(path, sizeof path, "%s/aa.txt", dir);
        FILE* af = fopen(path, "r");
        char said[512] = "", l2[512];
        while (af && fgets(l2, sizeof l2, af))
            snprintf(said, sizeof said, "%s", l2);
        if (af)
            fclose(af);
        CHECK_CONTAINS(said, modes[k][1]);
    }

    /* plots: a PNG of the size asked, not one flat colour */
    int w, h;
    CHECK(run("'%s' plot stroke %s/point-a.yaml --out %s/stroke.png --size 800x600 2>/dev/null",
              molesim, scenes, dir) == 0);
    snprintf(path, sizeof path, "%s/stroke.png", dir);
    CHECK(png_size(path, &w, &h) == 1 && w == 800 && h == 600);

    snprintf(path, sizeof path, "%s/fig6.csv", dir);
    FILE* f = fopen(path, "w");
    CHECK(f != NULL);
    if (f) {
        fprintf(f, "# made by test_render_cli\nn,S_mm,finished\n");
        for (int i = 0; i < 300; i++)
            fprintf(f, "%d,%.4f,%d\n", i + 1, -5.3 + 129.5 * (i / 299.0) * (i / 299.0), i % 7 != 0);
        fprintf(f, "301,,0\n");
        fclose(f);
    }
    CHECK(run("'%s' plot fig6 --in %s/fig6.csv --out %s/fig6.png --size 640x400 2>/dev/null",
              molesim, dir, dir) == 0);
    snprintf(path, sizeof path, "%s/fig6.png", dir);
    CHECK(png_size(path, &w, &h) == 1 && w == 640 && h == 400);

    snprintf(path, sizeof path, "%s/fig10.csv", dir);
    f = fopen(path, "w");
    if (f) {
        fprintf(f, "N_N,S_mm,max_backward_mm\n");
        for (int n = 0; n <= 600; n += 20)
            fprintf(f, "%d,%.4f,%.4f\n", n, 124.2 * exp(-n / 120.0),
                    n < 120 ? -12.0 + n * 0.05 : -6.0 * exp(-(n - 120) / 60.0));
        fclose(f);
    }
    CHECK(run("'%s' plot fig10 --in %s/fig10.csv --out %s/fig10.png --size 640x480 2>/dev/null",
              molesim, dir, dir) == 0);
    snprintf(path, sizeof path, "%s/fig10.png", dir);
    CHECK(png_size(path, &w, &h) == 1 && w == 640 && h == 480);

    snprintf(path, sizeof path, "%s/conv.csv", dir);
    f = fopen(path, "w");
    if (f) {
        fprintf(f, "dt_s,abs_dS_mm,abs_dt_impact_s\n");
        for (int k = 0; k < 5; k++) {
            double dt = 5e-5 / (1 << k);
            fprintf(f, "%g,%g,%g\n", dt, 9.7e-3 / (1 << (2 * k)), 3.6e-8 / (1 << k));
        }
        fclose(f);
    }
    CHECK(run("'%s' plot convergence --in %s/conv.csv --out %s/conv.png --size 640x400 "
              "2>/dev/null",
              molesim, dir, dir) == 0);
    snprintf(path, sizeof path, "%s/conv.png", dir);
    CHECK(png_size(path, &w, &h) == 1 && w == 640 && h == 400);
    /* a CSV without the columns is a usage error naming the column */
    CHECK(run("'%s' plot fig10 --in %s/conv.csv --out %s/bad.png 2>%s/err.txt", molesim, dir, dir,
              dir) == 2);
    snprintf(path, sizeof path, "%s/err.txt", dir);
    ef = fopen(path, "r");
    line[0] = '\0';
    CHECK(ef && fgets(line, sizeof line, ef));
    CHECK_CONTAINS(line, "no column 'N_N'");
    if (ef)
        fclose(ef);

    bool only = false;
    /* plot drive (issue 10) from a drive's CSV written here as `molesim drive --out` writes
     * it (its header's refusal criterion, NANs in the ledger columns of the paper rule), the
     * soil's layers from a scene: a PNG of the size asked */
    snprintf(path, sizeof path, "%s/drive.csv", dir);
    f = fopen(path, "w");
    if (f) {
        fprintf(f, "# molesim test\n# drive mode=settle rule=paper max_strokes=300 "
                   "start_depth_mm=0 refusal_set_mm=0.01 refusal_strokes=50\n"
                   "stroke,t_start_s,start_depth_mm,set_mm,advance_mm,recoil_mm,impacts,"
                   "impact_speed_m_s,peak_tip_N,E_stored_J,E_impact_J,E_friction_J,E_tip_J,"
                   "E_damping_J,transfer\n");
        double z = 0;
        for (int k = 1; k <= 300; k++) {
            double set = z < 40 ? 2.0 * exp(-z / 30.0) : 0.002;
            fprintf(f, "%d,%g,%.12g,%.12g,%.12g,0.1,1,2.2,150,1.7,1.2,nan,nan,nan,0.7\n", k,
                    0.3 * (k - 1), z, set, set);
            z += set;
        }
        fclose(f);
    }
    CHECK(run("'%s' plot drive %s/drive.csv --scene %s/soil-mars-duricrust.yaml --out %s/drive.png "
              "--size 700x800 2>%s/err.txt",
              molesim, dir, scenes, dir, dir) == 0);
    snprintf(path, sizeof path, "%s/drive.png", dir);
    CHECK(png_size(path, &w, &h) == 1 && w == 700 && h == 800);
    err_line(dir, line, sizeof line, &only);
    CHECK_CONTAINS(line, "refusal at stroke");
    /* a bad cell is one line naming the file, the line and the column, exit 2, no plot */
    plot_drive_refuses(molesim, dir,
                       "# hand-written\nstroke,start_depth_mm,set_mm\n1,0,1.5\n"
                       "2,1.5,oops\n",
                       "bad.csv:4: column 'set_mm' must be a number (got 'oops')");
    snprintf(path, sizeof path, "%s/bad.png", dir);
    CHECK(access(path, F_OK) != 0);
    /* a missing column, and strokes out of order */
    plot_drive_refuses(molesim, dir, "dt_s,abs_dS_mm\n1e-4,0.1\n", "bad.csv:1: no column 'stroke'");
    plot_drive_refuses(molesim, dir, "stroke,start_depth_mm,set_mm\n2,0,1.5\n1,1.5,1\n",
                       "bad.csv:3: stroke numbers must increase");

    /* render --drive (issue 10): the time-lapse of a 6-stroke paper-rule drive with stroke 2
     * in slow motion; every time-lapse frame's gauge reads the depth `molesim drive` writes
     * for that stroke, the slow frames start at stroke 1's depth, and the video has every
     * frame frames.csv lists */
    CHECK(run("'%s' drive %s/point-b.yaml --rule paper --until strokes=6 --out %s/d6.csv "
              ">/dev/null",
              molesim, scenes, dir) == 0);
    CHECK(run("'%s' render %s/point-b.yaml --drive --rule paper --until strokes=6 "
              "--slow-strokes 2 --size 320x180 --fps 10 --max-length 1 --hold 0.2 "
              "--out %s/drv --video %s/drv.mp4 2>/dev/null",
              molesim, scenes, dir, dir) == 0);
    double want_depth[7] = {0};
    snprintf(path, sizeof path, "%s/d6.csv", dir);
    f = fopen(path, "r");
    int got_rows = 0;
    if (f) {
        char row[1024];
        while (fgets(row, sizeof row, f)) {
            int k;
            double t0, z0, set;
            if (row[0] != '#' && sscanf(row, "%d,%lf,%lf,%lf", &k, &t0, &z0, &set) == 4 && k >= 1 &&
                k <= 6)
                want_depth[k] = z0 + set, got_rows++;
        }
        fclose(f);
    }
    CHECK(got_rows == 6);
    snprintf(path, sizeof path, "%s/drv/frames.csv", dir);
    f = fopen(path, "r");
    int frames = 0, lapse = 0, slow = 0;
    bool gauge = true;
    if (f) {
        char row[1024];
        while (fgets(row, sizeof row, f)) {
            long i, done, sk;
            double t, rate, z;
            if (row[0] == '#' ||
                sscanf(row, "%ld,%ld,%ld,%lf,%lf,%lf", &i, &done, &sk, &t, &rate, &z) != 6)
                continue;
            frames++;
            if (sk == 0 && done >= 1 && done <= 6) {
                lapse++;
                gauge = gauge && fabs(z - want_depth[done]) < 1e-6 * (1 + fabs(z));
            } else if (sk == 2) {
                slow++;
                gauge = gauge && done == 1 && (t > 0 || fabs(z - want_depth[1]) < 1e-6 * (1 + z));
            }
        }
        fclose(f);
    }
    printf("render --drive: %d frames, %d after a stroke, %d of stroke 2 slowed\n", frames, lapse,
           slow);
    CHECK(gauge && lapse >= 6 && slow >= 5);
    snprintf(path, sizeof path, "%s/drv.mp4", dir);
    CHECK(video_frames(path) == frames);
    /* its usage errors: a slow stroke past the drive's end, --times, --every without --drive */
    CHECK(run("'%s' render %s/point-b.yaml --drive --rule paper --until strokes=3 "
              "--slow-strokes 5 --out %s/x 2>%s/err.txt",
              molesim, scenes, dir, dir) == 2);
    err_line(dir, line, sizeof line, &only);
    CHECK_CONTAINS(line, "stroke 5 is past the drive's 3 strokes");
    CHECK(only);
    /* a drive that stops before a slow stroke (its refusal at stroke 50) says so */
    CHECK(
        run("'%s' render %s/table3-min.yaml --drive --set e=0.6 --until refusal --slow-strokes 60 "
            "--out %s/x 2>%s/err.txt",
            molesim, scenes, dir, dir) == 2);
    err_line(dir, line, sizeof line, &only);
    CHECK_CONTAINS(line, "the drive ended after 50 strokes, before stroke 60");
    CHECK(only);
    CHECK(run("'%s' render %s/point-b.yaml --drive --times 0 --out %s/x 2>/dev/null", molesim,
              scenes, dir) == 2);
    CHECK(run("'%s' render %s/point-b.yaml --every 3 --out %s/x 2>/dev/null", molesim, scenes,
              dir) == 2);

    int failures = mole_test_failures;
    if (failures == 0)
        run("rm -rf '%s'", dir);
    else
        fprintf(stderr, "kept %s for inspection\n", dir);
    return mole_test_exit();
}

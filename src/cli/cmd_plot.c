/* cli: `molesim plot`: the paper's figures and the engines' convergence as PNG plots. viz
 * (molesim/viz.h) lays out the panels; the drawing module draws them with PLplot
 * (molesim/render.h), opened only here.
 *
 *   plot stroke SCENE       x(t) and v(t) of the three bodies, events marked, analytic with
 *                           ode overlaid when this build has it (seed Figures 7-9)
 *   plot fig6 --in CSV      S of every finished group, sorted (seed Figure 6)
 *   plot fig10 --in CSV     S and the backward displacement against N (seed Figure 10)
 *   plot convergence --in CSV   |dS| (and |dt_impact|) of ode against the step, log-log */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "molesim/drive.h"
#include "molesim/render.h"
#include "molesim/viz.h"

static const char HELP[] =
    "usage: molesim plot stroke SCENE [--set KEY=VALUE]... [--stop paper|rest] [--dt S]\n"
    "                   --out FILE.png|.pdf|.svg [--size WxH]\n"
    "       molesim plot fig6 --in CSV --out FILE.png|.pdf|.svg [--size WxH]\n"
    "       molesim plot fig10 --in CSV --out FILE.png|.pdf|.svg [--size WxH]\n"
    "       molesim plot convergence --in CSV --out FILE.png|.pdf|.svg [--size WxH]\n"
    "       molesim plot drive FILE.csv [--scene SCENE] [--refusal-set MM]\n"
    "                   [--refusal-strokes K] --out FILE.png|.pdf|.svg [--size WxH]\n"
    "\n"
    "stroke       x(t) and v(t) of suppressor M0, hammer M1 and housing M2 with the events\n"
    "             marked (seed Figures 7-9): the exact (analytic) stroke, and the ode engine\n"
    "             dashed over it when this build has it.\n"
    "fig6         S of every finished group, sorted (seed Figure 6). CSV columns: S_mm, and\n"
    "             optionally finished (rows with finished = 0 are left out); the output of\n"
    "             `molesim sweep --out` or `--sort S` works as it is.\n"
    "fig10        S and the largest backward displacement against the resistance N (seed\n"
    "             Figure 10). CSV columns: N_N, S_mm, max_backward_mm, optionally finished:\n"
    "             strokes that stopped before the impact are crosses apart from the curve,\n"
    "             and a jump of S (a grazing stop) is drawn as a jump, marked.\n"
    "convergence  |S_ode - S_exact| against the step dt, log-log, with a first-order\n"
    "             reference. CSV columns: dt_s, abs_dS_mm, optionally abs_dt_impact_s.\n"
    "drive        a drive's record from `molesim drive --out FILE.csv` (columns stroke,\n"
    "             start_depth_mm, set_mm; every cell a number): the tip's depth against\n"
    "             strokes, the set of each stroke against its start depth, refusal marked\n"
    "             (the criterion of the CSV's header, or --refusal-set MM over\n"
    "             --refusal-strokes K); with --scene (the driven scene) its soil's layer\n"
    "             boundaries and the q and tau profile over the depths crossed.\n"
    "CSV files may start with '#' comment lines; the first other line names the columns.\n"
    "--size defaults to 1200x900 (stroke, fig10), 1200x700 (fig6, convergence) and\n"
    "1200x1300 (drive).\n";

/* ---- CSV columns ----------------------------------------------------------------------- */

typedef struct Columns {
    int count;       /* columns wanted */
    double* data[8]; /* [rows] each, NULL for an optional column the file lacks */
    size_t rows;
    /* set before reading: every cell of a wanted column must be a number (else an empty or
     * non-numeric cell, a failed group, is NaN), and comment lines go to on_comment */
    bool strict;
    void (*on_comment)(void* data, const char* line);
    void* comment_data;
    long* line; /* strict: [rows] the file line of each row, for messages */
} Columns;

static void columns_free(Columns* c)
{
    for (int i = 0; i < c->count; i++)
        free(c->data[i]);
    free(c->line);
    memset(c, 0, sizeof *c);
}

/* reads the named columns of a CSV (the io module's reader); names ending in '?' are
 * optional; out's strict and on_comment as set by the caller (zero: neither). Returns an
 * exit code (0 ok) after printing the error with file and line. */
static int read_columns(const char* path, const char* const* names, int count, Columns* out)
{
    Columns asked = *out;
    memset(out, 0, sizeof *out);
    out->count = count;
    out->strict = asked.strict;
    out->on_comment = asked.on_comment, out->comment_data = asked.comment_data;
    MoleCsv r;
    MoleError err = {{0}};
    MoleStatus st = mole_csv_open(&r, path, &err);
    if (st != MOLE_OK)
        return cli_usage_error("cannot read %s", path);
    int index[8];
    bool header = false;
    size_t cap = 0;
    int rc = 0;
    while (mole_csv_next(&r, &st, &err)) {
        const char* first = r.field[0];
        if (first[0] == '#' && out->on_comment)
            out->on_comment(out->comment_data, r.text);
        if (first[0] == '#' || (r.count == 1 && first[0] == '\0'))
            continue;
        if (!header) {
            header = true;
            for (int k = 0; k < count; k++) {
                size_t n = strlen(names[k]);
                bool optional = names[k][n - 1] == '?';
                if (optional)
                    n--;
                index[k] = -1;
                for (int j = 0; j < r.count; j++)
                    if (strlen(r.field[j]) == n && strncmp(r.field[j], names[k], n) == 0)
                        index[k] = j;
                if (index[k] < 0 && !optional) {
                    rc = cli_usage_error("%s:%ld: no column '%.*s' (columns are: %s...)", path,
                                         r.line, (int)n, names[k], first);
                    goto done;
                }
            }
            continue;
        }
        if (out->rows == cap) {
            cap = cap ? 2 * cap : 1024;
            for (int k = 0; k < count; k++) {
                if (index[k] < 0)
                    continue;
                double* d = realloc(out->data[k], cap * sizeof *d);
                if (!d) {
                    rc = cli_usage_error("%s: out of memory", path);
                    goto done;
                }
                out->data[k] = d;
            }
            long* l = out->strict ? realloc(out->line, cap * sizeof *l) : NULL;
            if (out->strict && !l) {
                rc = cli_usage_error("%s: out of memory", path);
                goto done;
            }
            out->line = l;
        }
        if (out->strict)
            out->line[out->rows] = r.line;
        /* an empty or non-numeric cell (a failed group) is NaN, and left out later */
        for (int k = 0; k < count; k++) {
            if (index[k] < 0)
                continue;
            double v = mole_csv_number_or_nan(&r, index[k]);
            if (out->strict && !isfinite(v)) {
                rc = cli_usage_error("%s:%ld: column '%s' must be a number (got '%s')", path,
                                     r.line, names[k], mole_csv_field(&r, index[k]));
                goto done;
            }
            out->data[k][out->rows] = v;
        }
        out->rows++;
    }
    if (st != MOLE_OK)
        rc = cli_fail(st, &err);
    else if (!header)
        rc = cli_usage_error("%s: no header line", path);
    else if (out->rows == 0)
        rc = cli_usage_error("%s: no data rows", path);
done:
    mole_csv_close(&r);
    if (rc)
        columns_free(out);
    return rc;
}

/* ---- common options -------------------------------------------------------------------- */

typedef struct PlotArgs {
    const char* in;
    const char* out;
    int w, h;
    char* rest[256]; /* what the stroke plot passes on to the run options */
    int rest_count;
} PlotArgs;

static int parse_plot_args(int argc, char** argv, PlotArgs* a, int w, int h)
{
    memset(a, 0, sizeof *a);
    a->w = w, a->h = h;
    a->rest[a->rest_count++] = argv[0];
    a->rest[a->rest_count++] = argv[1];
    for (int i = 3; i < argc; i++) {
        const char* f = argv[i];
        bool ours = strcmp(f, "--in") == 0 || strcmp(f, "--out") == 0 || strcmp(f, "--size") == 0;
        if (!ours) {
            if (a->rest_count >= 255)
                return cli_usage_error("too many arguments");
            a->rest[a->rest_count++] = argv[i];
            continue;
        }
        if (i + 1 >= argc)
            return cli_usage_error("%s needs a value", f);
        const char* val = argv[++i];
        if (strcmp(f, "--in") == 0) {
            a->in = val;
        } else if (strcmp(f, "--out") == 0) {
            a->out = val;
        } else {
            char extra;
            if (sscanf(val, "%dx%d%c", &a->w, &a->h, &extra) != 2 || a->w < 64 || a->h < 64 ||
                a->w > 8192 || a->h > 8192)
                return cli_usage_error("--size must be WxH, 64 to 8192 px each (got '%s')", val);
        }
    }
    if (!a->out)
        return cli_usage_error("plot %s needs --out FILE.png|.pdf|.svg", argv[2]);
    if (!mole_plot_device(a->out))
        return cli_usage_error("--out %s: a plot is written as .png, .pdf or .svg (by the "
                               "extension)",
                               a->out);
    return 0;
}

/* draws a laid-out plot into pa->out through the drawing module; frees the plot. st: the
 * status of laying it out. Returns the exit code. */
static int plot_draw(MoleStatus st, MoleVizPlot* plot, MoleError* err, const PlotArgs* pa)
{
    if (st == MOLE_OK) {
        MoleRenderModule* mod = cli_draw_open();
        if (!mod) {
            mole_viz_plot_deinit(plot);
            return CLI_EXIT_USAGE;
        }
        st = mole_render_module_api(mod)->plot_png(pa->out, pa->w, pa->h, plot->title, plot->panels,
                                                   plot->panel_count, err);
        mole_render_module_close(mod);
    }
    mole_viz_plot_deinit(plot);
    if (st != MOLE_OK)
        return cli_fail(st, err);
    fprintf(stderr, "molesim: wrote %s\n", pa->out);
    return CLI_EXIT_OK;
}

/* ---- plot stroke ----------------------------------------------------------------------- */

/* one engine's stroke with its trajectory (owned) */
static MoleStatus stroke_run(MoleEngine engine, const MoleParams* p, const CliRunArgs* a,
                             MoleStroke* s, MoleTrajectory** traj, MoleError* err)
{
    *traj = mole_traj_create(MOLE_VIZ_PLOT_SAMPLE_DT, p->t_max);
    if (!*traj)
        return mole_error(err, MOLE_ERR_INVALID, "t_max %g s is too long to plot", p->t_max);
    MoleStatus st = cli_run_engine(engine, p, a, *traj, s, err);
    return st == MOLE_ERR_LIMIT ? MOLE_OK : st;
}

static int plot_stroke(int argc, char** argv)
{
    PlotArgs pa;
    int rc = parse_plot_args(argc, argv, &pa, 1200, 900);
    if (rc)
        return rc;
    CliRunArgs a;
    /* the scene comes after `plot stroke`: hand the rest to the shared parser */
    if ((rc = cli_parse_run_args(pa.rest_count, pa.rest, 2, "--stop --set --dt", &a)))
        return rc;
    if (a.scene_count != 1)
        return cli_usage_error("plot stroke takes exactly one SCENE (see molesim plot --help)");
    MoleParams p;
    if ((rc = cli_load_params(&a, a.scenes[0], &p)))
        return rc;
    MoleError err = {{0}};
    MoleStroke exact, ode;
    MoleTrajectory *exact_traj = NULL, *ode_traj = NULL;
    MoleStatus st = stroke_run(MOLE_ENGINE_ANALYTIC, &p, &a, &exact, &exact_traj, &err);
    bool have_ode = false;
    if (st == MOLE_OK) {
        if (mole_engine_fn(MOLE_ENGINE_ODE)) {
            MoleError e2 = {{0}};
            MoleStatus so = stroke_run(MOLE_ENGINE_ODE, &p, &a, &ode, &ode_traj, &e2);
            have_ode = so == MOLE_OK;
            if (!have_ode)
                fprintf(stderr, "molesim: note: the ode engine failed (%s); analytic only\n",
                        e2.msg);
        } else {
            fprintf(stderr, "molesim: note: this build has no ode engine; analytic only\n");
        }
    }
    MoleVizPlot plot = {0};
    if (st == MOLE_OK) {
        const char* scene_name =
            strrchr(a.scenes[0], '/') ? strrchr(a.scenes[0], '/') + 1 : a.scenes[0];
        st = mole_viz_plot_stroke(&plot, &p, scene_name, &exact, exact_traj, have_ode ? &ode : NULL,
                                  have_ode ? ode_traj : NULL, &err);
    }
    /* the plot holds its own copies of the samples */
    mole_traj_destroy(exact_traj);
    mole_traj_destroy(ode_traj);
    return plot_draw(st, &plot, &err, &pa);
}

/* ---- plots of CSV columns -------------------------------------------------------------- */

static int plot_fig6(int argc, char** argv)
{
    PlotArgs pa;
    int rc = parse_plot_args(argc, argv, &pa, 1200, 700);
    if (rc)
        return rc;
    if (!pa.in)
        return cli_usage_error("plot fig6 needs --in CSV (columns S_mm, optionally finished)");
    const char* names[] = {"S_mm", "finished?"};
    Columns c = {0}; /* read_columns takes strict and on_comment from it */
    if ((rc = read_columns(pa.in, names, 2, &c)))
        return rc;
    MoleError err = {{0}};
    MoleVizPlot plot = {0};
    MoleStatus st = mole_viz_plot_fig6(&plot, c.data[0], c.data[1], c.rows, pa.in, &err);
    columns_free(&c);
    return plot_draw(st, &plot, &err, &pa);
}

static int plot_fig10(int argc, char** argv)
{
    PlotArgs pa;
    int rc = parse_plot_args(argc, argv, &pa, 1200, 900);
    if (rc)
        return rc;
    if (!pa.in)
        return cli_usage_error("plot fig10 needs --in CSV (columns N_N, S_mm, max_backward_mm)");
    const char* names[] = {"N_N", "S_mm", "max_backward_mm", "finished?"};
    Columns c = {0}; /* read_columns takes strict and on_comment from it */
    if ((rc = read_columns(pa.in, names, 4, &c)))
        return rc;
    MoleError err = {{0}};
    MoleVizPlot plot = {0};
    MoleStatus st =
        mole_viz_plot_fig10(&plot, c.data[0], c.data[1], c.data[2], c.data[3], c.rows, pa.in, &err);
    columns_free(&c);
    return plot_draw(st, &plot, &err, &pa);
}

static int plot_convergence(int argc, char** argv)
{
    PlotArgs pa;
    int rc = parse_plot_args(argc, argv, &pa, 1200, 700);
    if (rc)
        return rc;
    if (!pa.in)
        return cli_usage_error("plot convergence needs --in CSV (columns dt_s, abs_dS_mm)");
    const char* names[] = {"dt_s", "abs_dS_mm", "abs_dt_impact_s?"};
    Columns c = {0}; /* read_columns takes strict and on_comment from it */
    if ((rc = read_columns(pa.in, names, 3, &c)))
        return rc;
    MoleError err = {{0}};
    MoleVizPlot plot = {0};
    MoleStatus st =
        mole_viz_plot_convergence(&plot, c.data[0], c.data[1], c.data[2], c.rows, pa.in, &err);
    columns_free(&c);
    return plot_draw(st, &plot, &err, &pa);
}

/* ---- plot drive ------------------------------------------------------------------------ */

/* the refusal criterion `molesim drive` wrote in its CSV header (refusal_set_mm=...,
 * refusal_strokes=...), when the plot is not told another */
typedef struct DriveHeader {
    double refusal_set_mm;
    int refusal_strokes;
} DriveHeader;

static void drive_header_line(void* data, const char* line)
{
    DriveHeader* h = data;
    const char* a = strstr(line, " refusal_set_mm=");
    const char* b = strstr(line, " refusal_strokes=");
    double v;
    char* end;
    if (a && (v = strtod(a + 16, &end)) > 0 && isfinite(v))
        h->refusal_set_mm = v;
    if (b) {
        long k = strtol(b + 17, &end, 10);
        if (k >= 1 && k <= 1000000)
            h->refusal_strokes = (int)k;
    }
}

static int plot_drive(int argc, char** argv)
{
    PlotArgs pa;
    int rc = parse_plot_args(argc, argv, &pa, 1200, 1300);
    if (rc)
        return rc;
    /* the rest: the CSV (the first word after `drive`), the scene, the refusal criterion */
    const char* in = NULL;
    const char* scene = NULL;
    double refusal_set = NAN, refusal_strokes = NAN;
    for (int i = 2; i < pa.rest_count && rc == 0; i++) {
        const char* f = pa.rest[i];
        bool valued = strcmp(f, "--scene") == 0 || strcmp(f, "--refusal-set") == 0 ||
                      strcmp(f, "--refusal-strokes") == 0;
        if (!valued && f[0] != '-' && !in)
            in = f;
        else if (!valued)
            rc = cli_usage_error("plot drive: unknown argument '%s' (see molesim plot --help)", f);
        else if (i + 1 >= pa.rest_count)
            rc = cli_usage_error("%s needs a value", f);
        else if (strcmp(f, "--scene") == 0)
            scene = pa.rest[++i];
        else if (strcmp(f, "--refusal-set") == 0)
            rc = cli_parse_number(f, pa.rest[++i], 1e-9, 1e3, &refusal_set);
        else
            rc = cli_parse_number(f, pa.rest[++i], 1, 100000, &refusal_strokes);
    }
    if (rc)
        return rc;
    in = in ? in : pa.in;
    if (!in)
        return cli_usage_error("plot drive needs the drive's CSV (molesim drive --out FILE.csv)");
    /* the soil's layers from the scene that was driven */
    MoleParams p;
    bool have_soil = false;
    if (scene) {
        CliRunArgs a;
        char* scene_argv[] = {argv[0], argv[1], (char*)scene};
        if ((rc = cli_parse_run_args(3, scene_argv, 2, "", &a)) ||
            (rc = cli_load_params(&a, scene, &p)))
            return rc;
        have_soil = p.soil.on;
        if (!have_soil)
            fprintf(stderr, "molesim: note: %s has no soil: section; no layers drawn\n", scene);
    }
    DriveHeader hdr = {MOLE_REFUSAL_SET / MOLE_MM, MOLE_REFUSAL_STROKES};
    const char* names[] = {"stroke", "start_depth_mm", "set_mm"};
    Columns c = {.strict = true, .on_comment = drive_header_line, .comment_data = &hdr};
    if ((rc = read_columns(in, names, 3, &c)))
        return rc;
    for (size_t i = 1; i < c.rows; i++)
        if (!(c.data[0][i] > c.data[0][i - 1])) {
            int rc2 = cli_usage_error("%s:%ld: stroke numbers must increase (stroke %g after %g)",
                                      in, c.line[i], c.data[0][i], c.data[0][i - 1]);
            columns_free(&c);
            return rc2;
        }
    MoleVizDriveRecord rec = {c.data[0],
                              c.data[1],
                              c.data[2],
                              c.rows,
                              isnan(refusal_set) ? hdr.refusal_set_mm : refusal_set,
                              isnan(refusal_strokes) ? hdr.refusal_strokes : (int)refusal_strokes};
    MoleError err = {{0}};
    MoleVizPlot plot = {0};
    const char* base = strrchr(in, '/') ? strrchr(in, '/') + 1 : in;
    MoleStatus st = mole_viz_plot_drive(&plot, &rec, have_soil ? &p.soil : NULL, base, &err);
    long refusal = st == MOLE_OK ? mole_viz_drive_refusal(&rec) : -1;
    if (refusal >= 0)
        fprintf(stderr,
                "molesim: refusal at stroke %.0f, depth %.3f mm (net advance over %d "
                "strokes below %g mm each)\n",
                rec.stroke[refusal], rec.start_depth_mm[refusal] + rec.set_mm[refusal],
                rec.refusal_strokes, rec.refusal_set_mm);
    columns_free(&c);
    return plot_draw(st, &plot, &err, &pa);
}

int cmd_plot(int argc, char** argv)
{
    if (argc < 3 || strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0) {
        fputs(HELP, argc < 3 ? stderr : stdout);
        return argc < 3 ? CLI_EXIT_USAGE : CLI_EXIT_OK;
    }
    for (int i = 3; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(HELP, stdout);
            return CLI_EXIT_OK;
        }
    if (strcmp(argv[2], "stroke") == 0)
        return plot_stroke(argc, argv);
    if (strcmp(argv[2], "fig6") == 0)
        return plot_fig6(argc, argv);
    if (strcmp(argv[2], "fig10") == 0)
        return plot_fig10(argc, argv);
    if (strcmp(argv[2], "convergence") == 0)
        return plot_convergence(argc, argv);
    if (strcmp(argv[2], "drive") == 0)
        return plot_drive(argc, argv);
    return cli_usage_error("plot: unknown figure '%s' (stroke, fig6, fig10, convergence, drive)",
                           argv[2]);
}

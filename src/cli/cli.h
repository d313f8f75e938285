/* cli: the molesim executable. Each subcommand lives in cmd_<name>.c; this header is the
 * cli's internal interface (shared option parsing, the engine table, exit handling). */
#ifndef MOLE_CLI_H
#define MOLE_CLI_H

#include <stdio.h>

#include "io/io.h"
#include "molesim/drive.h"
#include "model/model.h"

/* exit codes of design.md 4 */
enum { CLI_EXIT_OK = 0, CLI_EXIT_FAILED = 1, CLI_EXIT_USAGE = 2 };

/* prints "molesim: <msg>" on stderr and returns the status's exit code */
int cli_fail(MoleStatus st, const MoleError* err);
/* prints "molesim: <fmt>" on stderr and returns exit code 2 */
int cli_usage_error(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/* with --json a failure also prints {"error": {"code": CODE, "message": "..."}} on out: the
 * message is the last line cli_fail or cli_usage_error printed (design.md 4) */
void cli_json_error(FILE* out, int code);
/* a number for flag in lo..hi, else a usage error naming the flag (exit 2); 0 when ok */
int cli_parse_number(const char* flag, const char* text, double lo, double hi, double* out);
/* draws plot panels into path (.png, .pdf or .svg by the extension) through the drawing
 * module, opened for the call: MOLE_ERR_INVALID for another extension, MOLE_ERR_UNSUPPORTED
 * (err says why) when the module does not load */
struct MolePlotPanel;
MoleStatus cli_plot(const char* path, int w, int h, const char* title,
                    const struct MolePlotPanel* panels, int panel_count, MoleError* err);
/* flushes stdout: CLI_EXIT_OK, or a usage error when the output could not be written */
int cli_finish_stdout(void);
/* the command printed its JSON result although it exits non-zero: cli_json_error stays quiet */
void cli_json_written(void);

/* options shared by the subcommands that run strokes */
typedef struct CliRunArgs {
    const char* scenes[64]; /* positional scene paths */
    int scene_count;
    const char* sets[128];  /* --set KEY=VALUE, applied after each scene */
    int set_count;
    MoleEngine engine;
    bool engine_given;
    const char* stop;       /* --stop paper|rest, NULL = the scene's */
    double dt;              /* s, 0 = default */
    double rtol, atol;      /* rk45, 0 = default */
    double sample_dt;       /* s, trajectory sampling */
    const char* out;        /* --out */
    bool json;
} CliRunArgs;

/* parses argv[first..] into a; unknown flags and missing values are usage errors (exit 2).
 * Flags in `allowed` (space separated, e.g. "--engine --set --json") are accepted. */
int cli_parse_run_args(int argc, char** argv, int first, const char* allowed, CliRunArgs* a);

/* loads scene i of a (or the paper preset when path is NULL), applies --set and --stop,
 * validates; on failure prints the error and returns its exit code, else 0 */
int cli_load_params(const CliRunArgs* a, const char* path, MoleParams* p);

/* runs one engine with the options of a; returns the status */
MoleStatus cli_run_engine(MoleEngine engine, const MoleParams* p, const CliRunArgs* a,
                          MoleTrajectory* traj, MoleStroke* out, MoleError* err);

/* the table of published numbers (assets/paper_values.csv) against analytic and rk45 on
 * the named scenes (scenes/), as aligned text or as Markdown; returns an exit code */
int cli_paper_table(FILE* out, bool markdown);
/* loads the published numbers ($MOLESIM_ASSETS/paper_values.csv, else the source tree's
 * assets/); on failure prints the error and returns its exit code, else 0 */
struct MolePaperValues;
int cli_paper_values(struct MolePaperValues* t);
/* the folder of the named scenes: $MOLE_SCENES_DIR, else the source tree's scenes/ */
const char* cli_scenes_dir(void);
/* the folder of the transcribed published numbers: $MOLESIM_ASSETS, else the source tree's
 * assets/ */
const char* cli_assets_dir(void);

/* subcommands: cmd_run.c, cmd_compare.c, cmd_bench.c */
int cmd_run(int argc, char** argv);
int cmd_compare(int argc, char** argv);
int cmd_bench(int argc, char** argv);

/* ODE engine hooks (cmd_ode.c): the convergence table of `compare` (dt, dt/2, ...: |dS| and
 * the first-impact time against the exact stroke, observed order), as text or as a JSON
 * fragment, and, when csv_path is not NULL, the same ladder as the CSV of `plot convergence`
 * (dt_s,abs_dS_mm,abs_dt_impact_s,steps; scene names it in the header). Returns the CSV's
 * status. cli_convergence_csv writes only the CSV. */
MoleStatus cli_compare_convergence(FILE* out, const MoleParams* p, const MoleStroke* exact,
                                   bool json, const char* csv_path, const char* scene,
                                   MoleError* err);
MoleStatus cli_convergence_csv(const char* path, const char* scene, const MoleParams* p,
                               const MoleStroke* exact, MoleError* err);
void cli_bench_ode(FILE* out);

/* sweeps (cmd_sweep.c) */
int cmd_sweep(int argc, char** argv);
int cmd_merge(int argc, char** argv);
int cmd_reproduce(int argc, char** argv);
void cli_bench_sweep(FILE* out);

/* design and calibration (cmd_optimize.c, cmd_fit.c; src/design) */
int cmd_optimize(int argc, char** argv);
int cmd_fit(int argc, char** argv);
void cli_bench_design(FILE* out); /* optimize and neighbourhood: strokes per second */
void cli_bench_fit(FILE* out);    /* the testbed fit: strokes per second */

/* many strokes (cmd_drive.c; src/drive) */
int cmd_drive(int argc, char** argv);
void cli_bench_drive(FILE* out); /* the drive goals of design.md 5 */

/* a drive's command line: the run arguments and the drive's options */
typedef struct CliDriveArgs {
    CliRunArgs run;
    MoleDriveOptions o;
    bool until_given;
    bool find_min;
    double at_depth; /* m, NAN unless given */
} CliDriveArgs;

/* parses `molesim drive`'s arguments (argv[0] and argv[1] the program and command, the scene
 * and the rest after them; `render --drive` passes what is not its own). An exit code. */
int cli_parse_drive_args(int argc, char** argv, CliDriveArgs* a);

/* rendering and plots (cmd_render.c, cmd_plot.c) */
int cmd_render(int argc, char** argv);
int cmd_plot(int argc, char** argv);
void cli_bench_render(FILE* out);
/* the 1-minute load average, -1 if unknown (printed beside timings) */
double cli_load_average(void);
/* opens the drawing module (molesim/render.h): $MOLE_RENDER_MODULE, else next to the
 * executable or installed; NULL after printing why (the caller exits with code 2) */
struct MoleRenderModule* cli_draw_open(void);

#endif

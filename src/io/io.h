/* io: scene files (YAML through libyaml, with file:line in every error), the JSON object and
 * the CSV files of the command-line contract (design.md 4), and atomic file writing. */
#ifndef MOLE_IO_H
#define MOLE_IO_H

#include <stdio.h>

#include "model/model.h"

/* loads a scene file over *p (keys it omits keep their value; start from
 * mole_params_paper()). The file is a YAML mapping of the `--set` keys (design.md 4, in the
 * same units) plus `name` (text) and `resistance` (a list of [depth_mm, N_newton] pairs).
 * Errors name the file, the line and the key: MOLE_ERR_IO for a missing file, MOLE_ERR_PARSE
 * for malformed YAML, unknown or duplicate keys, wrong types and out-of-range values. The
 * loaded parameters are not validated as a whole: call mole_params_validate. */
MoleStatus mole_scene_load(const char* path, MoleParams* p, MoleError* err);

/* the same from text in memory (path is only used in messages) */
MoleStatus mole_scene_parse(const char* path, const char* text, size_t len, MoleParams* p,
                            MoleError* err);

/* parses KEY=VALUE of `--set` into *p; errors say "--set KEY=VALUE: ..." */
MoleStatus mole_set_apply(MoleParams* p, const char* assignment, MoleError* err);

/* ---- JSON ------------------------------------------------------------------------------- */

/* a JSON number, or null when not finite */
void mole_json_number(FILE* f, double v);
/* a JSON string with escapes */
void mole_json_string(FILE* f, const char* s);
/* the parameters as a JSON object, SI units, keyed as in --set */
void mole_json_params(FILE* f, const MoleParams* p);
/* the run object of design.md 4 (without the closing brace when open_end, so callers can
 * append fields) */
void mole_json_stroke(FILE* f, const MoleStroke* s, const MoleParams* p, bool open_end);

/* ---- CSV -------------------------------------------------------------------------------- */

/* writes DIR/trajectory.csv and DIR/events.csv (creating DIR), each atomically */
MoleStatus mole_write_run_csv(const char* dir, const char* scene, const MoleStroke* s,
                              const MoleTrajectory* traj, MoleError* err);

/* ---- atomic files ----------------------------------------------------------------------- */

/* a file written under a temporary name and renamed into place on commit, so a reader sees
 * either nothing or the complete file */
typedef struct MoleAtomicFile {
    FILE* f;
    char path[4096];
    char tmp[4096];
} MoleAtomicFile;

MoleStatus mole_atomic_open(MoleAtomicFile* af, const char* path, MoleError* err);
MoleStatus mole_atomic_commit(MoleAtomicFile* af, MoleError* err); /* fsync, close, rename */
void mole_atomic_abort(MoleAtomicFile* af);                          /* close and remove */

/* creates a directory and its parents (like mkdir -p) */
MoleStatus mole_mkdir_p(const char* dir, MoleError* err);

#endif

/* cli: the table of the paper's published numbers (assets/paper_values.csv) against the
 * engines on the named scenes (scenes/). Verdict: "reproduced" within 2% (the paper prints
 * 3-4 digits and ran ode45 at its default rtol 1e-3, which alone moves S by up to ~1%),
 * "miss" beyond. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#define REPRODUCED_REL 0.02

static const char* dir_or_env(const char* env, const char* fallback)
{
    const char* v = getenv(env);
    return v && *v ? v : fallback;
}

const char* cli_scenes_dir(void)
{
    return dir_or_env("MOLE_SCENES_DIR", MOLE_SCENES_DIR);
}

static double quantity_of(const MoleStroke* s, const char* q)
{
    if (strcmp(q, "S_mm") == 0)
        return s->displacement / MOLE_MM;
    if (strcmp(q, "first_impact_s") == 0)
        return s->first_impact;
    if (strcmp(q, "housing_vmax_m_s") == 0)
        return s->housing_vmax;
    return NAN;
}

static const char* quantity_label(const char* q)
{
    if (strcmp(q, "S_mm") == 0)
        return "S (mm)";
    if (strcmp(q, "first_impact_s") == 0)
        return "first impact (s)";
    return "housing vmax (m/s)";
}

/* runs the scene with the ';'-separated overrides on analytic, rk45 and rk45 at MATLAB's
 * default tolerances; returns 0 or an exit code */
static int run_row(const char* scene, const char* sets, MoleStroke out[3], MoleParams* p)
{
    char path[4096], setbuf[512];
    snprintf(path, sizeof path, "%s/%s.yaml", cli_scenes_dir(), scene);
    CliRunArgs a;
    memset(&a, 0, sizeof a);
    snprintf(setbuf, sizeof setbuf, "%s", sets);
    for (char* tok = strtok(setbuf, ";"); tok && a.set_count < 128; tok = strtok(NULL, ";"))
        a.sets[a.set_count++] = tok;
    int rc = cli_load_params(&a, path, p);
    if (rc)
        return rc;
    MoleError err = {{0}};
    MoleStatus st = cli_run_engine(MOLE_ENGINE_ANALYTIC, p, &a, NULL, &out[0], &err);
    if (st == MOLE_OK)
        st = cli_run_engine(MOLE_ENGINE_RK45, p, &a, NULL, &out[1], &err);
    a.rtol = 1e-3; /* MATLAB ode45 defaults */
    a.atol = 1e-6;
    if (st == MOLE_OK)
        st = cli_run_engine(MOLE_ENGINE_RK45, p, &a, NULL, &out[2], &err);
    return st == MOLE_OK ? 0 : cli_fail(st, &err);
}

int cli_paper_table(FILE* out, bool markdown)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/paper_values.csv",
             dir_or_env("MOLESIM_ASSETS", MOLE_ASSETS_DIR));
    FILE* f = fopen(path, "r");
    if (!f)
        return cli_usage_error("%s: cannot open the table of published numbers", path);
    if (markdown) {
        fputs("| scene | c = G | quantity | source | paper | analytic | rk45 | rk45 at ode45 "
              "defaults | analytic - paper | relative | verdict |\n",
              out);
        fputs("|---|---|---|---|---:|---:|---:|---:|---:|---:|---|\n", out);
    } else {
        fprintf(out, "%-11s %-5s %-19s %10s %12s %12s %12s %10s %7s  %-10s %s\n", "scene",
                "c=G", "quantity", "paper", "analytic", "rk45", "ode45-def", "diff", "rel",
                "verdict", "source");
    }
    char line[1024];
    int lineno = 0, rc = 0, reproduced[2] = {0, 0}, rows[2] = {0, 0};
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == '#' || strncmp(line, "scene,", 6) == 0 || line[0] == '\n')
            continue;
        line[strcspn(line, "\r\n")] = '\0';
        char* field[5];
        int nf = 0;
        for (char *p = line, *comma; nf < 5; p = comma + 1) {
            field[nf++] = p;
            if (!(comma = strchr(p, ',')))
                break;
            *comma = '\0';
        }
        double paper;
        if (nf != 5 || !mole_parse_double(field[2], &paper)) {
            fclose(f);
            return cli_usage_error("%s:%d: expected scene,quantity,paper,set,source", path,
                                   lineno);
        }
        MoleStroke s[3];
        MoleParams p;
        if ((rc = run_row(field[0], field[3], s, &p)))
            break;
        double v[3];
        for (int i = 0; i < 3; i++)
            v[i] = quantity_of(&s[i], field[1]);
        double diff = v[0] - paper, rel = diff / fabs(paper);
        bool ok = fabs(rel) <= REPRODUCED_REL;
        int alt = field[3][0] != '\0'; /* a row at an alternative reading (--set overrides) */
        rows[alt]++;
        reproduced[alt] += ok;
        char cg[16];
        snprintf(cg, sizeof cg, "%g", p.preload / MOLE_MM);
        const char* verdict = ok ? "reproduced" : "miss";
        if (markdown)
            fprintf(out, "| %s | %s mm | %s | %s | %g | %.6g | %.6g | %.6g | %+.4g | %+.2f%% | %s |\n",
                    field[0], cg, quantity_label(field[1]), field[4], paper, v[0], v[1], v[2],
                    diff, 100 * rel, verdict);
        else
            fprintf(out, "%-11s %-5s %-19s %10g %12.6g %12.6g %12.6g %+10.4g %+6.2f%%  %-10s %s\n",
                    field[0], cg, quantity_label(field[1]), paper, v[0], v[1], v[2], diff,
                    100 * rel, verdict, field[4]);
    }
    fclose(f);
    if (!rc)
        fprintf(out,
                "%s%d of %d published numbers reproduced within %.0f%% by the scenes as "
                "shipped; %d of %d at the alternative readings shown for contrast\n",
                markdown ? "\n" : "", reproduced[0], rows[0], 100 * REPRODUCED_REL,
                reproduced[1], rows[1]);
    return rc;
}

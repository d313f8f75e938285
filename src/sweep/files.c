/* sweep: files made of sweep files: shards merged into one run's file, Figure 6's sorted rows */
#include "sweep_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/io.h"

#define LINE_MAX_BYTES 4096

typedef struct Shard {
    const char* path;
    FILE* f;
    char header[LINE_MAX_BYTES];
    char id[64];
    int index, count;
    long lo, hi, groups;
} Shard;

static MoleStatus open_shard(Shard* s, MoleError* err)
{
    s->f = fopen(s->path, "r");
    if (!s->f)
        return mole_error(err, MOLE_ERR_IO, "%s: cannot read: %s", s->path, strerror(errno));
    char cols[LINE_MAX_BYTES], sh[64], rows[64], groups[32];
    if (!fgets(s->header, sizeof s->header, s->f) || strncmp(s->header, "# molesim ", 10) != 0 ||
        !sweep_header_token(s->header, "id", s->id, sizeof s->id))
        return mole_error(err, MOLE_ERR_INVALID, "%s: not a molesim sweep file", s->path);
    if (!sweep_header_token(s->header, "shard", sh, sizeof sh) ||
        !sweep_header_token(s->header, "rows", rows, sizeof rows) ||
        !sweep_header_token(s->header, "groups", groups, sizeof groups) ||
        sscanf(sh, "%d/%d", &s->index, &s->count) != 2 ||
        sscanf(rows, "%ld:%ld", &s->lo, &s->hi) != 2 || !mole_parse_long(groups, &s->groups))
        return mole_error(err, MOLE_ERR_INVALID,
                          "%s: not a shard (its first line has no "
                          "shard=I/N rows=A:B): written without --shard?",
                          s->path);
    if (!fgets(cols, sizeof cols, s->f) || strcmp(cols, mole_sweep_columns()) != 0) {
        size_t n = strlen(cols);
        if (n == 0 || cols[n - 1] != '\n' || strncmp(cols, mole_sweep_columns(), n - 1) != 0 ||
            n - 1 != strlen(mole_sweep_columns()))
            return mole_error(err, MOLE_ERR_INVALID, "%s: its columns are not this molesim's",
                              s->path);
    }
    return MOLE_OK;
}

static int by_index(const void* a, const void* b)
{
    const Shard* x = a;
    const Shard* y = b;
    return (x->index > y->index) - (x->index < y->index);
}

/* copies the rows of s into out, checking that they are rows lo..hi-1 in order */
static MoleStatus copy_rows(Shard* s, FILE* out, MoleError* err)
{
    char line[LINE_MAX_BYTES];
    long want = s->lo;
    while (fgets(line, sizeof line, s->f)) {
        size_t n = strlen(line);
        char* end = NULL;
        long group = strtol(line, &end, 10);
        if (n == 0 || line[n - 1] != '\n' || end == line || *end != ',' || group != want ||
            want >= s->hi)
            return mole_error(err, MOLE_ERR_INVALID,
                              "%s: row %ld is not group %ld of shard "
                              "%d/%d: the shard is damaged",
                              s->path, want - s->lo + 1, want, s->index, s->count);
        fwrite(line, 1, n, out);
        want++;
    }
    if (want != s->hi)
        return mole_error(err, MOLE_ERR_INVALID,
                          "%s has %ld of the %ld rows of shard %d/%d: "
                          "it is not finished",
                          s->path, want - s->lo, s->hi - s->lo, s->index, s->count);
    return MOLE_OK;
}

MoleStatus mole_sweep_merge(const char* const* paths, int count, const char* out, MoleError* err)
{
    if (count < 1)
        return mole_error(err, MOLE_ERR_INVALID, "merge needs at least one shard file");
    Shard* s = calloc((size_t)count, sizeof *s);
    if (!s)
        return mole_error(err, MOLE_ERR_IO, "out of memory");
    MoleStatus st = MOLE_OK;
    for (int i = 0; i < count && st == MOLE_OK; i++) {
        s[i].path = paths[i];
        st = open_shard(&s[i], err);
    }
    /* the shards must be the pieces of one sweep: same identity, same N, each piece once */
    for (int i = 1; i < count && st == MOLE_OK; i++) {
        if (strcmp(s[i].id, s[0].id) != 0)
            st = mole_error(err, MOLE_ERR_INVALID,
                            "%s (id=%s) and %s (id=%s) are shards of "
                            "different sweeps",
                            s[0].path, s[0].id, s[i].path, s[i].id);
        else if (s[i].count != s[0].count)
            st = mole_error(err, MOLE_ERR_INVALID,
                            "%s is shard %d/%d but %s is %d/%d: not the "
                            "same split",
                            s[0].path, s[0].index, s[0].count, s[i].path, s[i].index, s[i].count);
    }
    if (st == MOLE_OK) {
        qsort(s, (size_t)count, sizeof *s, by_index);
        for (int i = 0; i < count && st == MOLE_OK; i++) {
            if (i > 0 && s[i].index == s[i - 1].index)
                st = mole_error(err, MOLE_ERR_INVALID, "%s and %s are both shard %d/%d",
                                s[i - 1].path, s[i].path, s[i].index, s[i].count);
            else if (s[i].index != i + 1)
                st = mole_error(err, MOLE_ERR_INVALID, "shard %d/%d is missing", i + 1, s[0].count);
            else if (s[i].lo != (i == 0 ? 0 : s[i - 1].hi))
                st = mole_error(err, MOLE_ERR_INVALID,
                                "%s: rows %ld:%ld do not follow shard "
                                "%d",
                                s[i].path, s[i].lo, s[i].hi, i);
        }
        if (st == MOLE_OK && count != s[0].count)
            st = mole_error(err, MOLE_ERR_INVALID, "shard %d/%d is missing", count + 1, s[0].count);
        if (st == MOLE_OK && s[count - 1].hi != s[0].groups)
            st = mole_error(err, MOLE_ERR_INVALID, "the shards cover %ld of %ld groups",
                            s[count - 1].hi, s[0].groups);
    }
    MoleAtomicFile af = {0};
    if (st == MOLE_OK)
        st = mole_atomic_open(&af, out, err);
    if (st == MOLE_OK) {
        /* the header of one run is the shard's without its place */
        char* cut = strstr(s[0].header, " shard=");
        fprintf(af.f, "%.*s\n%s\n", (int)(cut - s[0].header), s[0].header, mole_sweep_columns());
        for (int i = 0; i < count && st == MOLE_OK; i++)
            st = copy_rows(&s[i], af.f, err);
        if (st == MOLE_OK)
            st = mole_atomic_commit(&af, err);
        else
            mole_atomic_abort(&af);
    }
    for (int i = 0; i < count; i++)
        if (s[i].f)
            fclose(s[i].f);
    free(s);
    return st;
}

/* ---- Figure 6 --------------------------------------------------------------------------- */

typedef struct SortRow {
    double S;
    long group;
    char* text;
} SortRow;

static int by_S(const void* a, const void* b)
{
    const SortRow* x = a;
    const SortRow* y = b;
    if (x->S != y->S)
        return (x->S > y->S) - (x->S < y->S);
    return (x->group > y->group) - (x->group < y->group);
}

/* field i of a row (0-based) parsed as a number; NAN when missing */
static double field_number(const char* line, int i, char* text, size_t size)
{
    const char* p = line;
    for (int k = 0; k < i && p; k++) {
        p = strchr(p, ',');
        if (p)
            p++;
    }
    if (!p)
        return NAN;
    size_t n = strcspn(p, ",\n");
    if (text && n < size) {
        memcpy(text, p, n);
        text[n] = '\0';
    }
    return strtod(p, NULL);
}

MoleStatus mole_sweep_sort(const char* in, const char* out, long* rows, MoleError* err)
{
    FILE* f = fopen(in, "r");
    if (!f)
        return mole_error(err, MOLE_ERR_IO, "%s: cannot read: %s", in, strerror(errno));
    char header[LINE_MAX_BYTES], cols[LINE_MAX_BYTES], line[LINE_MAX_BYTES];
    if (!fgets(header, sizeof header, f) || strncmp(header, "# molesim ", 10) != 0 ||
        !fgets(cols, sizeof cols, f) ||
        strncmp(cols, mole_sweep_columns(), strlen(mole_sweep_columns())) != 0) {
        fclose(f);
        return mole_error(err, MOLE_ERR_INVALID, "%s: not a molesim sweep file", in);
    }
    /* column positions of the schema (mole_sweep_columns) */
    const int col_finished = 14, col_S = 16;
    SortRow* r = NULL;
    size_t n = 0, cap = 0;
    MoleStatus st = MOLE_OK;
    while (st == MOLE_OK && fgets(line, sizeof line, f)) {
        char fin[8] = "";
        field_number(line, col_finished, fin, sizeof fin);
        if (strcmp(fin, "1") != 0)
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 4096;
            SortRow* grown = realloc(r, cap * sizeof *r);
            if (!grown) {
                st = mole_error(err, MOLE_ERR_IO, "out of memory sorting %s", in);
                break;
            }
            r = grown;
        }
        r[n].S = field_number(line, col_S, NULL, 0);
        r[n].group = strtol(line, NULL, 10);
        r[n].text = strdup(line);
        if (!r[n].text)
            st = mole_error(err, MOLE_ERR_IO, "out of memory sorting %s", in);
        else
            n++;
    }
    fclose(f);
    if (st == MOLE_OK)
        qsort(r, n, sizeof *r, by_S);
    MoleAtomicFile af = {0};
    if (st == MOLE_OK && (st = mole_atomic_open(&af, out, err)) == MOLE_OK) {
        header[strcspn(header, "\n")] = '\0';
        fprintf(af.f, "%s sorted=S_mm finished-only\nn,%s", header, cols);
        for (size_t i = 0; i < n; i++)
            fprintf(af.f, "%zu,%s", i + 1, r[i].text);
        st = mole_atomic_commit(&af, err);
    }
    for (size_t i = 0; i < n; i++)
        free(r[i].text);
    free(r);
    if (rows)
        *rows = (long)n;
    return st;
}

/* core: status codes, error messages, units and small maths shared by every module.
 * No dependencies beyond libc. */
#ifndef MOLE_CORE_H
#define MOLE_CORE_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define MOLE_VERSION "0.1.0"

/* status codes: 0 ok, > 0 informational, < 0 failure (CVODE-style sign convention) */
typedef enum MoleStatus {
    MOLE_OK = 0,
    MOLE_ERR_INVALID = -1,  /* bad parameter or option: exit code 2 */
    MOLE_ERR_PARSE = -2,    /* malformed scene file or value: exit code 2 */
    MOLE_ERR_IO = -3,       /* file could not be read or written: exit code 2 */
    MOLE_ERR_DIVERGED = -4, /* numerical blow-up (NaN, energy growth, penetration): exit 1 */
    MOLE_ERR_LIMIT = -5,    /* t_max or a step budget reached: exit 1 */
    MOLE_ERR_UNSUPPORTED = -6, /* a feature this build or engine does not have: exit 2 */
} MoleStatus;

/* caller-owned error buffer: one line that says what is wrong and what to fix */
typedef struct MoleError {
    char msg[512];
} MoleError;

/* formats msg into err (err may be NULL) and returns status, so callers can write
 * `return mole_error(err, MOLE_ERR_INVALID, "k1 must be positive (got %g)", k1);` */
MoleStatus mole_error(MoleError* err, MoleStatus status, const char* fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* the process exit code the command-line contract assigns to a status (design.md 4) */
int mole_status_exit_code(MoleStatus status);
const char* mole_status_name(MoleStatus status);

/* programmer mistakes: kept on in every build type, message says where */
#define MOLE_ASSERT(cond)                                                                          \
    do {                                                                                           \
        if (!(cond))                                                                               \
            mole_assert_fail(#cond, __FILE__, __LINE__);                                           \
    } while (0)
_Noreturn void mole_assert_fail(const char* cond, const char* file, int line);

/* units: SI inside, paper units at the edges */
#define MOLE_MM 1e-3         /* m per mm */
#define MOLE_N_PER_MM 1e3    /* (N/m) per (N/mm) */
#define MOLE_G_TO_KG 1e-3    /* kg per g */
#define MOLE_PI 3.14159265358979323846

/* monotonic wall clock in seconds, for benchmarks and progress only (never for results) */
double mole_wall_seconds(void);

/* strict number parsing: the whole string must be a finite double */
bool mole_parse_double(const char* s, double* out);
bool mole_parse_long(const char* s, long* out);

/* small maths */
static inline double mole_sq(double x)
{
    return x * x;
}
static inline double mole_max(double a, double b)
{
    return a > b ? a : b;
}
static inline double mole_min(double a, double b)
{
    return a < b ? a : b;
}

/* statistics over a scratch array (sorted in place): median and the 10th/90th percentiles */
typedef struct MoleSpread {
    double median, p10, p90, min, max;
} MoleSpread;
MoleSpread mole_spread(double* samples, size_t count);

#endif

/* a tiny test harness: each check prints both values on failure; NaN always fails.
 * A test program returns mole_test_exit() from main: 0 if every check passed. */
#ifndef MOLE_TEST_HARNESS_H
#define MOLE_TEST_HARNESS_H

#include <math.h>
#include <stdio.h>
#include <string.h>

static int mole_test_failures = 0;
static int mole_test_checks = 0;

/* |got - want| <= tol; the negated form makes NaN fail */
#define CHECK_NEAR(got, want, tol)                                                                 \
    do {                                                                                           \
        double g_ = (got), w_ = (want), t_ = (tol);                                                \
        mole_test_checks++;                                                                        \
        if (!(fabs(g_ - w_) <= t_)) {                                                              \
            mole_test_failures++;                                                                  \
            fprintf(stderr, "%s:%d: %s = %.17g, want %.17g +- %.3g (off by %.3g)\n", __FILE__,     \
                    __LINE__, #got, g_, w_, t_, g_ - w_);                                          \
        }                                                                                          \
    } while (0)

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        mole_test_checks++;                                                                        \
        if (!(cond)) {                                                                             \
            mole_test_failures++;                                                                  \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);              \
        }                                                                                          \
    } while (0)

/* substring check for messages */
#define CHECK_CONTAINS(text, part)                                                                 \
    do {                                                                                           \
        const char* t_ = (text);                                                                   \
        mole_test_checks++;                                                                        \
        if (!t_ || !strstr(t_, (part))) {                                                          \
            mole_test_failures++;                                                                  \
            fprintf(stderr, "%s:%d: '%s' does not contain '%s'\n", __FILE__, __LINE__,             \
                    t_ ? t_ : "(null)", (part));                                                   \
        }                                                                                          \
    } while (0)

static inline int mole_test_exit(void)
{
    printf("%d checks, %d failed\n", mole_test_checks, mole_test_failures);
    return mole_test_failures == 0 && mole_test_checks > 0 ? 0 : 1;
}

#endif

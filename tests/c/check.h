/*
 * The checks the C tests share: one line per check ("ok   what" or
 * "FAIL what (line N)"), EXPECT for an exact status, CHECK for a condition,
 * last_error_has for the planner's last-error text, and finish() for the
 * closing "N passed, M failed" line and the exit status. Include it once,
 * after nartplan.h, in a test's only translation unit.
 */
#ifndef NARTPLAN_TEST_CHECK_H
#define NARTPLAN_TEST_CHECK_H

#include <stdio.h>
#include <string.h>

#include "nartplan.h"

static int passed, failed;

static void check(int ok, const char *what, long line) {
    if (ok) {
        passed++;
        printf("ok   %s\n", what);
    } else {
        failed++;
        printf("FAIL %s (line %ld)\n", what, line);
    }
}

/* EXPECT(call, status): the call returns exactly that status. */
#define EXPECT(call, want)                                                             \
    do {                                                                               \
        nart_status got_ = (call);                                                     \
        if (got_ != (want)) printf("     got %d (%s)\n", (int)got_, nart_status_str(got_)); \
        check(got_ == (want), #call " == " #want, __LINE__);                           \
    } while (0)
#define CHECK(cond) check((cond), #cond, __LINE__)

/* Whether planner p's last error contains `needle` (printed when it does not). */
static __attribute__((unused)) int last_error_has(const nart_planner *p, const char *needle) {
    char buf[NART_ERROR_CAPACITY];
    if (nart_planner_last_error(p, buf, sizeof buf) != NART_OK) return 0;
    if (strstr(buf, needle) == NULL) {
        printf("     last error: \"%s\" (wanted \"%s\")\n", buf, needle);
        return 0;
    }
    return 1;
}

/* Prints "N passed, M failed"; the exit status of main (0: all passed). */
static int finish(void) {
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}

#endif

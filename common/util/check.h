// SPDX-License-Identifier: Apache-2.0
// Invariant checks (pbrt's CHECK): a failed check is a bug in this program, never bad
// input. They stay on in every build type, including Release.
#pragma once

#include <cstdio>
#include <cstdlib>

#define CAUSTICS_CHECK(cond)                                                      \
    do {                                                                          \
        if (!(cond)) [[unlikely]] {                                               \
            std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, \
                         #cond);                                                  \
            std::abort();                                                         \
        }                                                                         \
    } while (false)

#ifdef NDEBUG
#define CAUSTICS_DCHECK(cond) ((void)0)
#else
#define CAUSTICS_DCHECK(cond) CAUSTICS_CHECK(cond)
#endif

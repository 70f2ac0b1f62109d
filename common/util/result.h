// SPDX-License-Identifier: Apache-2.0
// Result<T>: a value or an Error, for I/O, parsing, store and network code (STYLE.md,
// error handling rule 2). Math code does not use it: degenerate cases there are values.
#pragma once

#include <string>
#include <utility>

#include <tl/expected.hpp>

namespace caustics {

enum class ErrorCode {
    invalid_argument,  // bad input: a scene, a mesh, a parameter
    not_found,         // a file or key that does not exist
    io_error,          // reading or writing failed
    internal,          // a broken invariant that is not the caller's fault
};

struct Error {
    ErrorCode code = ErrorCode::internal;
    std::string message;  // complete, user-facing: names the file, line or field
};

template <typename T>
using Result = tl::expected<T, Error>;

// Returns an unexpected Error; usage: `return fail(ErrorCode::not_found, "...")`.
inline tl::unexpected<Error> fail(ErrorCode code, std::string message) {
    return tl::unexpected<Error>(Error{code, std::move(message)});
}

}  // namespace caustics

// TRY(expr): evaluates a Result<void>-like expression and returns its error on failure.
#define CAUSTICS_TRY(expr)                                       \
    do {                                                         \
        auto&& caustics_try_result_ = (expr);                    \
        if (!caustics_try_result_)                               \
            return tl::unexpected(caustics_try_result_.error()); \
    } while (false)

#define CAUSTICS_CONCAT_INNER_(a, b) a##b
#define CAUSTICS_CONCAT_(a, b) CAUSTICS_CONCAT_INNER_(a, b)

// TRY_ASSIGN(lhs, expr): lhs = *expr, or returns expr's error.
#define CAUSTICS_TRY_ASSIGN(lhs, expr) \
    CAUSTICS_TRY_ASSIGN_IMPL_(CAUSTICS_CONCAT_(caustics_try_, __LINE__), lhs, expr)
#define CAUSTICS_TRY_ASSIGN_IMPL_(tmp, lhs, expr) \
    auto tmp = (expr);                            \
    if (!tmp)                                     \
        return tl::unexpected(tmp.error());       \
    lhs = std::move(*tmp)

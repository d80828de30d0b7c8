// The error of a failed Status or Result, for tests that assert which error
// an input gives (not just that it failed: a crash in a check or the wrong
// refusal would pass EXPECT_FALSE(r.ok())).
#pragma once

#include <dp/error.hpp>

#include <string>

namespace dp::test {

// ErrorCode::ok when r succeeded.
template <class R> ErrorCode error_code(const R& r) { return r.ok() ? ErrorCode::ok : r.error().code; }

// "" when r succeeded.
template <class R> std::string error_message(const R& r) { return r.ok() ? std::string() : r.error().message; }

} // namespace dp::test

#pragma once
// Tests that hand our files to an independent program (the Khronos glTF validator, Blender, an X
// server for the viewer) skip where it is not installed, as in a user's own clone, but fail under
// CI=true: CI must never lose such a check silently (tools/setup.sh --with-test-tools installs
// them).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace come::test {

// CI=true (or 1), as CI services set it.
inline bool runningInCi() {
    const char* ci = std::getenv("CI");
    return ci && (std::string(ci) == "true" || std::string(ci) == "1");
}

}  // namespace come::test

// Skips the current test when `available` is false (FAIL under CI=true), saying `why`.
#define COME_REQUIRE_CHECKER(available, why)                                           \
    if (!(available)) {                                                                \
        if (::come::test::runningInCi()) FAIL() << why << " (required under CI=true)"; \
        GTEST_SKIP() << why << "; skipping";                                           \
    }

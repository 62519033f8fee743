#pragma once
// Where tests find ../shared (data and goldens): the COME_SHARED_DIR environment variable, else
// the CMake option of the same name (default: ../shared next to the source tree). Tests that need
// it skip with a clear message when it is absent, as in a user's own clone.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

namespace come::test {

std::optional<std::filesystem::path> sharedDir();
std::filesystem::path sourceDir();
std::filesystem::path binaryDir();
// A scratch folder unique to the running test, emptied first.
std::filesystem::path scratchDir(const std::string& name);

}  // namespace come::test

// Skips the current test when ../shared (or a file below it) is missing; else binds `var`.
#define COME_REQUIRE_SHARED(var, relative)                                                       \
    const auto var##_root = ::come::test::sharedDir();                                           \
    if (!var##_root) GTEST_SKIP() << "../shared not found (set COME_SHARED_DIR); skipping";     \
    const std::filesystem::path var = *var##_root / (relative);                                  \
    if (!std::filesystem::exists(var)) GTEST_SKIP() << var.string() << " not found; skipping"

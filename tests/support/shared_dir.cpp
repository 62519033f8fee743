#include "support/shared_dir.hpp"

#include <unistd.h>

#include <cstdlib>

namespace come::test {

std::optional<std::filesystem::path> sharedDir() {
    std::filesystem::path dir;
    if (const char* env = std::getenv("COME_SHARED_DIR"); env && *env)
        dir = env;
    else
        dir = COME_DEFAULT_SHARED_DIR;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
    return std::filesystem::weakly_canonical(dir, ec);
}

std::filesystem::path sourceDir() { return COME_SOURCE_DIR; }
std::filesystem::path binaryDir() { return COME_BINARY_DIR; }

std::filesystem::path scratchDir(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string leaf = name;
    if (info) leaf = std::string(info->test_suite_name()) + "." + info->name() + "." + name;
    // Outside a test (a suite's set-up) ctest may run several processes of the same suite at
    // once: each gets its own folder.
    else leaf += "." + std::to_string(::getpid());
    auto dir = std::filesystem::path(COME_BINARY_DIR) / "test-scratch" / leaf;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace come::test

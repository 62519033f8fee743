// Replays fuzz inputs through a target without libFuzzer, so the normal (gcc) test run feeds
// every committed crash file and seed to the parser: replay_<target> FILE|DIR...
// A crash or an escaping exception fails the process; an empty or missing folder is fine.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

// Inputs larger than this are not fuzz inputs (libFuzzer's -max_len is far below).
constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t(16) << 20;

int replay(const std::filesystem::path& file) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec || size > kMaxInputBytes) {
        std::fprintf(stderr, "replay: %s: unreadable or over 16 MiB\n", file.c_str());
        return 1;
    }
    std::ifstream in(file, std::ios::binary);
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
    // A copy of exactly `size` bytes on the heap, so ASan sees a read past the end.
    std::vector<uint8_t> input(bytes.begin(), bytes.end());
    LLVMFuzzerTestOneInput(input.empty() ? nullptr : input.data(), input.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    int failures = 0, count = 0;
    for (int i = 1; i < argc; ++i) {
        const std::filesystem::path arg = argv[i];
        if (std::filesystem::is_regular_file(arg)) {
            failures += replay(arg);
            ++count;
        } else if (std::filesystem::is_directory(arg)) {
            std::vector<std::filesystem::path> files;
            for (const auto& e : std::filesystem::directory_iterator(arg))
                if (e.is_regular_file() && e.path().filename() != ".gitkeep") files.push_back(e.path());
            std::sort(files.begin(), files.end());
            for (const auto& f : files) {
                failures += replay(f);
                ++count;
            }
        }
    }
    std::printf("replayed %d inputs\n", count);
    return failures ? 1 : 0;
}

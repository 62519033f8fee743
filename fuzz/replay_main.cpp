// Replays fuzz inputs through a target without libFuzzer, so the normal (gcc) test run feeds
// every committed seed and crash file to the parser:
//   replay_<target> --corpus DIR [--regressions DIR] [FILE...]
// The corpus folder must hold at least one input (a replay of nothing checks nothing); the
// regressions folder must exist but may be empty (only its .gitkeep) until a finding lands there;
// each FILE must exist. A crash or an escaping exception fails the process.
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

namespace fs = std::filesystem;

// Inputs larger than this are not fuzz inputs (libFuzzer's -max_len is far below).
constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t(16) << 20;

int replay(const fs::path& file) {
    std::error_code ec;
    const auto size = fs::file_size(file, ec);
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

// The inputs of a folder, sorted (.gitkeep is what keeps an empty folder in git, not an input).
bool folderInputs(const fs::path& dir, std::vector<fs::path>& out) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return false;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && e.path().filename() != ".gitkeep") out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return !ec;
}

int usage(const char* why) {
    std::fprintf(stderr, "replay: %s\nusage: replay --corpus DIR [--regressions DIR] [FILE...]\n",
                 why);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<fs::path> corpus, regressions, files;
    bool haveCorpus = false;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--corpus" || arg == "--regressions") {
            if (i + 1 >= argc) return usage((arg + " needs a folder").c_str());
            const fs::path dir = argv[++i];
            std::vector<fs::path>& into = arg == "--corpus" ? corpus : regressions;
            if (!folderInputs(dir, into)) {
                std::fprintf(stderr, "replay: %s folder %s is missing or unreadable\n",
                             arg.c_str() + 2, dir.c_str());
                return 2;
            }
            if (arg == "--corpus") {
                if (corpus.empty()) {
                    std::fprintf(stderr, "replay: corpus folder %s holds no inputs\n", dir.c_str());
                    return 2;
                }
                haveCorpus = true;
            }
        } else if (std::error_code ec; fs::is_regular_file(arg, ec)) {
            files.emplace_back(arg);
        } else {
            std::fprintf(stderr,
                         "replay: input %s is not a file (folders follow --corpus or "
                         "--regressions)\n",
                         arg.c_str());
            return 2;
        }
    }
    if (!haveCorpus) return usage("no --corpus folder");
    int failures = 0;
    for (const auto* list : {&corpus, &regressions, &files})
        for (const auto& f : *list) failures += replay(f);
    std::printf("replayed %zu corpus inputs, %zu regressions, %zu other files\n", corpus.size(),
                regressions.size(), files.size());
    return failures ? 1 : 0;
}

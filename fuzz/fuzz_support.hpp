#pragma once
// Shared by the fuzz targets. A parser of outside input may only fail with std::runtime_error
// (the project's documented error); anything else escaping - a nlohmann type_error, out_of_range,
// bad_alloc - is a bug and reaches libFuzzer as an uncaught exception (a crash it records).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace come::fuzz {

inline std::string_view bytes(const uint8_t* data, size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

// Runs `parse`, swallowing the one exception type a parser is allowed to throw.
template <class F>
void expectOnlyRuntimeErrors(F&& parse) {
    try {
        parse();
    } catch (const std::runtime_error&) {
    }
}

// For the loaders that only take a path: the input written to a file in a private, otherwise
// empty folder (so that relative URIs inside the input resolve to nothing).
inline std::filesystem::path writeInput(std::string_view input, const std::string& fileName) {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() /
                 ("come-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    const auto path = dir / fileName;
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(input.data(),
                                                                  std::streamsize(input.size()));
    return path;
}

// A property the parser promises was broken (e.g. a round trip): crash so libFuzzer records it.
[[noreturn]] inline void broken(const char* what) {
    std::fprintf(stderr, "fuzz property broken: %s\n", what);
    std::abort();
}

}  // namespace come::fuzz

#pragma once
// The pretrained sentence encoder's folder for tests (fetched by tools/setup.sh, git-ignored):
// COME_SENTENCE_ENCODER_DIR, else assets/models/sentence-encoder. Tests that need it skip
// without it, and fail under CI=true (CI's set-up fetches it).
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "support/independent_checker.hpp"
#include "support/shared_dir.hpp"

namespace come::test {

inline std::optional<std::filesystem::path> sentenceEncoderDir() {
    const char* env = std::getenv("COME_SENTENCE_ENCODER_DIR");
    const std::filesystem::path dir =
        env ? std::filesystem::path(env) : sourceDir() / "assets/models/sentence-encoder";
    if (!std::filesystem::exists(dir / "model.safetensors") ||
        !std::filesystem::exists(dir / "vocab.txt"))
        return std::nullopt;
    return dir;
}

}  // namespace come::test

#define COME_REQUIRE_SENTENCE_ENCODER(dir)                                                       \
    const auto dir##_opt = ::come::test::sentenceEncoderDir();                                   \
    COME_REQUIRE_CHECKER(dir##_opt.has_value(),                                                  \
                         "sentence encoder weights not fetched (python3 "                        \
                         "tools/text/fetch_sentence_encoder.py, or COME_SENTENCE_ENCODER_DIR)"); \
    const std::filesystem::path dir = *dir##_opt

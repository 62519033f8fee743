// Model loading and queries.
#include <cstring>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_strings.hpp"

using namespace come::abi;

extern "C" {

COME_API come_status come_model_load(const char* model_dir, come_model** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_model_load: out is NULL");
        *out = nullptr;
        require(model_dir != nullptr, "come_model_load: model_dir is NULL");
        const std::string dir = checkedString(model_dir, 4096, "model_dir");
        auto model = std::make_unique<come_model>();
        try {
            model->generator = come::Generator::load(dir);
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_MODEL, e.what());
        }
        *out = HandleRegistry<come_model>::instance().add(std::move(model));
        return COME_OK;
    });
}

COME_API void come_model_free(come_model* model) {
    // Jobs hold their own reference, so freeing a model with jobs running is safe.
    abiCall([&]() -> come_status {
        HandleRegistry<come_model>::instance().remove(model);
        return COME_OK;
    });
}

COME_API int32_t come_model_has_controlnet(const come_model* model) {
    return abiCall(
        [&]() -> come_status { return live(model, "model").generator->hasControlNet() ? 1 : 0; });
}

COME_API int64_t come_model_unknown_words(const come_model* model, const char* prompt, char* dst,
                                          int64_t capacity) {
    return abiCount([&]() -> int64_t {
        auto& m = live(model, "model");
        require(prompt != nullptr, "come_model_unknown_words: prompt is NULL");
        const std::string text =
            checkedString(prompt, m.generator->limits().maxPromptBytes, "prompt");
        std::string joined;
        for (const auto& w : m.generator->unknownWords(text)) {
            if (!joined.empty()) joined += ' ';
            joined += w;
        }
        return copyString(joined, dst, capacity);
    });
}

}  // extern "C"

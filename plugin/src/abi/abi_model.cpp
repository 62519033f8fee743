// Model loading and queries.
#include <chrono>
#include <cstddef>
#include <cstring>
#include <filesystem>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_log.hpp"
#include "abi/abi_params.hpp"
#include "abi/abi_strings.hpp"
#include "runtime/compute_device.hpp"
#include "runtime/request_validation.hpp"

using namespace come::abi;

namespace {

static_assert(sizeof(come_model_load_params_v1) == COME_MODEL_LOAD_PARAMS_V1_SIZE);
static_assert(sizeof(come_model_load_params) == COME_MODEL_LOAD_PARAMS_V2_SIZE);
static_assert(offsetof(come_model_load_params, precision) == COME_MODEL_LOAD_PARAMS_V1_SIZE);
constexpr std::initializer_list<uint32_t> kLoadParamsSizes = {COME_MODEL_LOAD_PARAMS_V1_SIZE,
                                                              COME_MODEL_LOAD_PARAMS_V2_SIZE};

come_model_load_params loadDefaults() {
    come_model_load_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof p;
    return p;
}

come_model* loadModel(const char* modelDir, const come_model_load_params& p) {
    const std::string dir = checkedString(modelDir, 4096, "model_dir");
    come::ComputeOptions compute;
    if (p.device) compute.device = checkedString(p.device, 256, "params.device");
    if (p.precision) compute.precision = checkedString(p.precision, 256, "params.precision");
    require(p.threads >= 0 && p.threads <= 4096,
            "params.threads " + std::to_string(p.threads) + " is not in 0..4096");
    try {
        come::resolveCompute(compute, "params");  // an unknown name: COME_ERR_ARG (abiCall)
    } catch (const come::DeviceUnavailable& e) {
        throw AbiError(COME_ERR_UNSUPPORTED, e.what());
    }
    if (p.threads > 0) come_set_num_threads(p.threads);
    TorchWarningsToLog torchWarnings;
    const auto start = std::chrono::steady_clock::now();
    auto model = std::make_unique<come_model>();
    come::LoadProgress progress;
    if (p.progress)
        progress = [&p](int done, int total) { return p.progress(done, total, p.user_data) != 0; };
    try {
        // The caller's bytes are UTF-8: u8path keeps them so on Windows too (a std::string
        // there would be read in the ANSI code page).
        model->generator = come::Generator::load(std::filesystem::u8path(dir), progress, compute);
    } catch (const come::Cancelled&) {
        throw AbiError(COME_ERR_CANCELLED, dir + ": model load aborted by the progress callback");
    } catch (const std::exception& e) {
        throw AbiError(COME_ERR_MODEL, e.what());
    }
    if (logEnabled(COME_LOG_INFO))
        logMessage(COME_LOG_INFO,
                   "loaded model " + dir +
                       (model->generator->hasControlNet() ? " (ControlNet)" : "") + " on " +
                       model->generator->device() + " (" + model->generator->precision() + ") in " +
                       std::to_string(
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                               .count()) +
                       " s");
    return HandleRegistry<come_model>::instance().add(std::move(model));
}

// A float query: -1.0f and the last error on failure.
template <typename Fn>
float floatQuery(Fn&& fn) noexcept {
    try {
        clearLastError();
        return fn();
    } catch (...) {
        statusForCurrentException();
        return -1.0f;
    }
}

}  // namespace

extern "C" {

COME_API come_status come_model_load(const char* model_dir, come_model** out) {
    return come_model_load_with_params(model_dir, nullptr, out);
}

COME_API come_status come_model_load_params_init(come_model_load_params* params, uint32_t size) {
    return abiCall([&]() -> come_status {
        initParams(params, size, loadDefaults(), kLoadParamsSizes, "come_model_load_params_init");
        return COME_OK;
    });
}

COME_API come_status come_model_load_with_params(const char* model_dir,
                                                 const come_model_load_params* params,
                                                 come_model** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_model_load: out is NULL");
        *out = nullptr;
        require(model_dir != nullptr, "come_model_load: model_dir is NULL");
        *out = loadModel(model_dir, readParams(params, loadDefaults(), kLoadParamsSizes, "params"));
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
        [&]() -> come_status { return live(model, "model")->generator->hasControlNet() ? 1 : 0; });
}

COME_API int32_t come_model_student(const come_model* model, int32_t* default_steps,
                                    int32_t* max_steps, float* guidance_min, float* guidance_max) {
    return abiCall([&]() -> come_status {
        const std::optional<come::StudentInfo> student = live(model, "model")->generator->student();
        if (!student) return 0;
        if (default_steps) *default_steps = student->defaultSteps;
        if (max_steps) *max_steps = student->maxSteps;
        if (guidance_min) *guidance_min = student->guidanceMin;
        if (guidance_max) *guidance_max = student->guidanceMax;
        return 1;
    });
}

COME_API int64_t come_model_unknown_words(const come_model* model, const char* prompt, char* dst,
                                          int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto m = live(model, "model");
        require(prompt != nullptr, "come_model_unknown_words: prompt is NULL");
        const std::string text =
            checkedString(prompt, m->generator->limits().maxPromptBytes, "prompt");
        std::string joined;
        for (const auto& w : m->generator->unknownWords(text)) {
            if (!joined.empty()) joined += ' ';
            joined += w;
        }
        return copyString(joined, dst, capacity);
    });
}

COME_API int64_t come_model_nearest_captions(const come_model* model, const char* prompt,
                                             int32_t count, char* dst, int64_t capacity,
                                             float* similarities, int32_t* familiar) {
    return abiCount([&]() -> int64_t {
        const auto m = live(model, "model");
        require(prompt != nullptr, "come_model_nearest_captions: prompt is NULL");
        require(count >= 0 && count <= 100, "come_model_nearest_captions: count " +
                                                std::to_string(count) + " is not in 0..100");
        const std::string text =
            checkedString(prompt, m->generator->limits().maxPromptBytes, "prompt");
        const auto result = m->generator->familiarity(text, static_cast<size_t>(count));
        std::string lines;
        for (size_t i = 0; i < result.nearest.size(); ++i) {
            lines += (i ? "\n" : "") + result.nearest[i].caption;
            if (similarities) similarities[i] = result.nearest[i].similarity;
        }
        if (familiar) *familiar = result.familiar ? 1 : 0;
        return copyString(lines, dst, capacity);
    });
}

COME_API int32_t come_cuda_device_count(void) {
    try {
        return come::cudaDeviceCount();
    } catch (...) {
        return 0;  // a driver that fails to answer shows no device
    }
}

COME_API int64_t come_model_device(const come_model* model, char* dst, int64_t capacity) {
    return abiCount([&]() -> int64_t {
        return copyString(live(model, "model")->generator->device(), dst, capacity);
    });
}

COME_API int64_t come_model_precision(const come_model* model, char* dst, int64_t capacity) {
    return abiCount([&]() -> int64_t {
        return copyString(live(model, "model")->generator->precision(), dst, capacity);
    });
}

COME_API int64_t come_model_name(const come_model* model, char* dst, int64_t capacity) {
    return abiCount([&]() -> int64_t {
        return copyString(live(model, "model")->generator->name(), dst, capacity);
    });
}

COME_API int64_t come_model_description(const come_model* model, char* dst, int64_t capacity) {
    return abiCount([&]() -> int64_t {
        return copyString(live(model, "model")->generator->description(), dst, capacity);
    });
}

COME_API float come_model_min_seconds(const come_model* model) {
    return floatQuery([&] {
        live(model, "model");
        return come::kMinSeconds;
    });
}

COME_API float come_model_max_seconds(const come_model* model) {
    return floatQuery([&] {
        live(model, "model");
        return come::kMaxSeconds;
    });
}

COME_API float come_model_fps(const come_model* model) {
    return floatQuery([&] {
        live(model, "model");
        return come::kFps;
    });
}

COME_API int32_t come_model_max_clips_per_job(const come_model* model) {
    return abiCall(
        [&]() -> come_status { return live(model, "model")->generator->limits().maxBatch; });
}

COME_API int32_t come_model_joint_count(const come_model* model) {
    return abiCall([&]() -> come_status {
        live(model, "model");
        return come::kNumJoints;
    });
}

COME_API int64_t come_model_joint_name(const come_model* model, int32_t joint, char* dst,
                                       int64_t capacity) {
    return abiCount([&]() -> int64_t {
        live(model, "model");
        require(joint >= 0 && joint < come::kNumJoints,
                "come_model_joint_name: joint " + std::to_string(joint) + " is not in 0.." +
                    std::to_string(come::kNumJoints - 1));
        return copyString(std::string(come::jointName(joint)), dst, capacity);
    });
}

COME_API int64_t come_model_copy_joint_parents(const come_model* model, int32_t* dst,
                                               int64_t capacity) {
    return abiCount([&]() -> int64_t {
        live(model, "model");
        const int64_t needed = come::kNumJoints;
        if (dst) {
            require(capacity >= needed, "capacity " + std::to_string(capacity) + " is below the " +
                                            std::to_string(needed) + " parents needed");
            for (int j = 0; j < come::kNumJoints; ++j)
                dst[j] = static_cast<int32_t>(come::kJointParents[static_cast<size_t>(j)]);
        }
        return needed;
    });
}

COME_API int32_t come_model_example_prompt_count(const come_model* model) {
    return abiCall([&]() -> come_status {
        return static_cast<int32_t>(live(model, "model")->generator->examplePrompts().size());
    });
}

COME_API int64_t come_model_example_prompt(const come_model* model, int32_t index, char* dst,
                                           int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto prompts = live(model, "model")->generator->examplePrompts();
        require(index >= 0 && static_cast<size_t>(index) < prompts.size(),
                "come_model_example_prompt: index " + std::to_string(index) + " is not below " +
                    std::to_string(prompts.size()));
        return copyString(prompts[static_cast<size_t>(index)], dst, capacity);
    });
}

}  // extern "C"

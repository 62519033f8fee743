// What the C ABI gained after version 1, checked through come.h and come.hpp on the random model:
// params sizes (come_*_params_init, the version-1 size and too small or too large sizes),
// getters' failure values, model information against the model's own model.json, batches
// (prompts x samples clips), come_generate against come_job_start bit for bit, the log callback,
// model-load progress, abort and device, polls racing a free, the trajectory's copy and cut, and
// (1.2) a character's joint map and bone names.
// Usage: abi_features MODEL_DIR   (exit 0 when every check passes)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "abi_check.hpp"
#include "come/come.h"
#include "come/come.hpp"

using come_abi_test::expectError;
using come_abi_test::failures;
using come_abi_test::runJob;

namespace {

come_generate_params defaults() {
    come_generate_params p;
    CHECK(come_generate_params_init(&p, sizeof p) == COME_OK, "init: %s", come_last_error());
    return p;
}

come_generate_params quick(const char* prompt, uint64_t seed) {
    come_generate_params p = defaults();
    p.prompt = prompt;
    p.seconds = 2.0f;
    p.steps = 3;
    p.seed = seed;
    return p;
}

std::vector<float> featuresOf(const come_clip* clip) {
    const int64_t n = come_clip_copy_features(clip, nullptr, 0);
    std::vector<float> out(static_cast<size_t>(std::max<int64_t>(n, 0)));
    CHECK(n > 0 && come_clip_copy_features(clip, out.data(), n) == n, "copy_features: %s",
          come_last_error());
    return out;
}

bool sameBytes(const std::vector<float>& a, const std::vector<float>& b) {
    return !a.empty() && a.size() == b.size() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::vector<float> jointsOf(const come_clip* clip) {
    const int64_t n = come_clip_copy_joints(clip, nullptr, 0);
    std::vector<float> out(static_cast<size_t>(std::max<int64_t>(n, 0)));
    CHECK(n > 0 && come_clip_copy_joints(clip, out.data(), n) == n, "copy_joints: %s",
          come_last_error());
    return out;
}

float headingOf(const come_clip* clip) {
    float radians = -100.0f;
    CHECK(come_clip_heading(clip, &radians) == COME_OK, "come_clip_heading: %s", come_last_error());
    return radians;
}

// Every clip of an asynchronous job, as features.
std::vector<std::vector<float>> runAsync(come_model* model, const come_generate_params& p) {
    come_job* job = nullptr;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
    if (!job) return {};
    CHECK(come_job_wait(job, -1) == COME_OK, "wait: %s", come_last_error());
    const int32_t count = come_job_clip_count(job);
    CHECK(count >= 1, "clip count %d: %s", count, come_last_error());
    std::vector<std::vector<float>> out;
    for (int32_t i = 0; i < count; ++i) {
        come_clip* clip = nullptr;
        CHECK(come_job_take_clip_at(job, i, &clip) == COME_OK, "take %d: %s", i, come_last_error());
        out.push_back(featuresOf(clip));
        come_clip_free(clip);
    }
    come_job_free(job);
    return out;
}

std::vector<std::vector<float>> runSync(come_model* model, const come_generate_params& p) {
    std::vector<come_clip*> clips(64, nullptr);
    int32_t count = -1;
    CHECK(come_generate(model, &p, clips.data(), 64, &count) == COME_OK, "come_generate: %s",
          come_last_error());
    std::vector<std::vector<float>> out;
    for (int32_t i = 0; i < count; ++i) {
        out.push_back(featuresOf(clips[static_cast<size_t>(i)]));
        come_clip_free(clips[static_cast<size_t>(i)]);
    }
    return out;
}

// One version: the library's string and ABI number are the header's.
void versions() {
    char expected[64];
    std::snprintf(expected, sizeof expected, "come %d.%d.%d", COME_VERSION_MAJOR,
                  COME_VERSION_MINOR, COME_VERSION_PATCH);
    CHECK(std::strcmp(come_version_string(), expected) == 0, "version '%s', header '%s'",
          come_version_string(), expected);
    CHECK(come_abi_version() == COME_ABI_VERSION && COME_VERSION_MAJOR == COME_ABI_VERSION,
          "ABI %u", come_abi_version());
}

void paramsSizes(come_model* model) {
    come_generate_params p = defaults();
    CHECK(p.struct_size == sizeof p && sizeof p == COME_GENERATE_PARAMS_V4_SIZE, "size %u",
          p.struct_size);
    CHECK(p.steps == 10 && p.cfg_scale == 2.5f && p.samples_per_prompt == 1 && !p.prompts &&
              p.prompt_count == 0 && p.control_scale == 1.0f && !p.targets && p.target_count == 0 &&
              p.guidance == 1.0f && p.pin_feet == 1 && p.heading_mode == COME_HEADING_AUTO &&
              p.heading == 0.0f,
          "init defaults");
    // A version-1 caller's init writes its 80 bytes and not one more.
    unsigned char buffer[sizeof(come_generate_params)];
    std::memset(buffer, 0xCD, sizeof buffer);
    CHECK(come_generate_params_init(reinterpret_cast<come_generate_params*>(buffer),
                                    COME_GENERATE_PARAMS_V1_SIZE) == COME_OK,
          "init v1: %s", come_last_error());
    uint32_t written = 0;
    std::memcpy(&written, buffer, sizeof written);
    CHECK(written == COME_GENERATE_PARAMS_V1_SIZE, "init v1 struct_size %u", written);
    bool untouched = true;
    for (size_t i = COME_GENERATE_PARAMS_V1_SIZE; i < sizeof buffer; ++i)
        untouched = untouched && buffer[i] == 0xCD;
    CHECK(untouched, "init with the version-1 size wrote past it");
    // Other sizes are refused and nothing is written.
    for (uint32_t size :
         {0u, 8u, COME_GENERATE_PARAMS_V1_SIZE - 1, 88u, COME_GENERATE_PARAMS_V2_SIZE + 8,
          COME_GENERATE_PARAMS_V3_SIZE + 4, COME_GENERATE_PARAMS_V4_SIZE + 8, 4096u}) {
        std::memset(buffer, 0xCD, sizeof buffer);
        expectError(
            come_generate_params_init(reinterpret_cast<come_generate_params*>(buffer), size),
            COME_ERR_ARG, "init: unpublished size");
        CHECK(std::strstr(come_last_error(), "80") && std::strstr(come_last_error(), "96") &&
                  std::strstr(come_last_error(), "120") && std::strstr(come_last_error(), "128"),
              "init message names the sizes: %s", come_last_error());
        CHECK(buffer[0] == 0xCD && buffer[sizeof buffer - 1] == 0xCD, "a refused init wrote");
    }
    expectError(come_generate_params_init(nullptr, sizeof p), COME_ERR_ARG, "init: NULL");

    // A version-1 size is accepted; the appended fields past it keep their defaults (one clip of
    // `prompt`, whatever the bytes after the caller's struct hold).
    come_generate_params v1 = quick("a person walks forward", 41);
    v1.struct_size = COME_GENERATE_PARAMS_V1_SIZE;
    const char* const others[] = {"someone jumps", "a person bows"};
    v1.prompts = others;
    v1.prompt_count = 2;
    v1.samples_per_prompt = 3;
    const auto oldSize = runAsync(model, v1);
    CHECK(oldSize.size() == 1, "a version-1 struct made %zu clips", oldSize.size());
    const auto newSize = runAsync(model, quick("a person walks forward", 41));
    CHECK(oldSize.size() == 1 && newSize.size() == 1 && sameBytes(oldSize[0], newSize[0]),
          "the version-1 size gives another clip than the current size");

    come_job* job = nullptr;
    for (uint32_t size : {COME_GENERATE_PARAMS_V1_SIZE - 8, 4u, 84u}) {
        come_generate_params small = quick("a person walks forward", 1);
        small.struct_size = size;
        expectError(come_job_start(model, &small, &job), COME_ERR_ARG, "start: size too small");
        CHECK(std::strstr(come_last_error(), "struct_size") && std::strstr(come_last_error(), "80"),
              "message: %s", come_last_error());
    }
    come_generate_params large = quick("a person walks forward", 1);
    large.struct_size = COME_GENERATE_PARAMS_V4_SIZE + 16;
    expectError(come_job_start(model, &large, &job), COME_ERR_ARG, "start: newer header");
    CHECK(std::strstr(come_last_error(), "newer"), "message: %s", come_last_error());
    CHECK(job == nullptr, "a job from a refused size");

    come_retarget_params r;
    CHECK(come_retarget_params_init(&r, sizeof r) == COME_OK && r.fps == 30 &&
              r.struct_size == COME_RETARGET_PARAMS_V1_SIZE,
          "retarget init: %s", come_last_error());
    expectError(come_retarget_params_init(&r, 12), COME_ERR_ARG, "retarget init: small");
    come_model_load_params l;
    CHECK(come_model_load_params_init(&l, sizeof l) == COME_OK && !l.device && !l.progress &&
              !l.precision && l.threads == 0 && l.struct_size == COME_MODEL_LOAD_PARAMS_V2_SIZE,
          "load init: %s", come_last_error());
    expectError(come_model_load_params_init(&l, 31), COME_ERR_ARG, "load init: small");
    expectError(come_model_load_params_init(&l, 40), COME_ERR_ARG, "load init: between sizes");
    // A version-1 caller's struct: the fields after it are not touched.
    l.precision = "untouched";
    CHECK(come_model_load_params_init(&l, COME_MODEL_LOAD_PARAMS_V1_SIZE) == COME_OK &&
              l.struct_size == COME_MODEL_LOAD_PARAMS_V1_SIZE &&
              std::strcmp(l.precision, "untouched") == 0,
          "load init v1: %s", come_last_error());
}

// Every getter's documented failure value, with a message; a successful call clears it.
void failureValues(come_model* model) {
    char text[16];
    int32_t parents[32];
    expectError(come_model_has_controlnet(nullptr), COME_ERR_ARG, "has_controlnet(NULL)");
    expectError(come_model_name(nullptr, text, 16), COME_ERR_ARG, "name(NULL)");
    expectError(come_model_description(nullptr, text, 16), COME_ERR_ARG, "description(NULL)");
    CHECK(come_model_min_seconds(nullptr) == -1.0f && come_last_error()[0], "min_seconds(NULL)");
    CHECK(come_model_max_seconds(nullptr) == -1.0f && come_last_error()[0], "max_seconds(NULL)");
    CHECK(come_model_fps(nullptr) == -1.0f && come_last_error()[0], "fps(NULL)");
    expectError(come_model_max_clips_per_job(nullptr), COME_ERR_ARG, "max_clips(NULL)");
    expectError(come_model_joint_count(nullptr), COME_ERR_ARG, "joint_count(NULL)");
    expectError(come_model_joint_name(model, 22, text, 16), COME_ERR_ARG, "joint_name(22)");
    expectError(come_model_joint_name(model, -1, text, 16), COME_ERR_ARG, "joint_name(-1)");
    expectError(come_model_copy_joint_parents(model, parents, 21), COME_ERR_ARG,
                "joint_parents: small capacity");
    expectError(come_model_copy_joint_parents(nullptr, parents, 32), COME_ERR_ARG,
                "joint_parents(NULL)");
    expectError(come_model_example_prompt_count(nullptr), COME_ERR_ARG, "example count(NULL)");
    const int32_t examples = come_model_example_prompt_count(model);
    expectError(come_model_example_prompt(model, examples, text, 16), COME_ERR_ARG,
                "example_prompt(count)");
    expectError(come_job_clip_count(nullptr), COME_ERR_ARG, "job_clip_count(NULL)");
    come_clip* clip = reinterpret_cast<come_clip*>(1);
    expectError(come_job_take_clip_at(nullptr, 0, &clip), COME_ERR_ARG, "take_clip_at(NULL)");
    CHECK(clip == nullptr, "out cleared");
    CHECK(come_job_progress(nullptr) == -1.0f && come_last_error()[0], "job_progress(NULL)");
    expectError(come_clip_frames(nullptr), COME_ERR_ARG, "clip_frames(NULL)");
    CHECK(come_clip_fps(nullptr) == -1.0f && come_last_error()[0], "clip_fps(NULL)");
    expectError(come_character_bone_count(nullptr), COME_ERR_ARG, "bone_count(NULL)");
    CHECK(come_animation_fps(nullptr) == -1.0f && come_last_error()[0], "animation_fps(NULL)");
    CHECK(come_model_fps(model) == 20.0f && come_last_error()[0] == '\0',
          "a successful call leaves the last error empty: '%s'", come_last_error());

    // The C++ wrapper turns failure values into exceptions instead of reading them as answers
    // (-1 from come_model_has_controlnet is not "yes").
    bool threw = false;
    try {
        (void)come::api::detail::checked(come_model_has_controlnet(nullptr));
    } catch (const come::api::Error& e) {
        threw = e.status() == COME_ERR_ARG;
    }
    CHECK(threw, "come.hpp: a failed has_controlnet did not throw");
    threw = false;
    try {
        (void)come::api::detail::checkedFloat(come_clip_fps(nullptr));
    } catch (const come::api::Error&) {
        threw = true;
    }
    CHECK(threw, "come.hpp: a failed fps did not throw");
}

std::string copyString(int64_t (*copy)(const come_model*, char*, int64_t), come_model* model) {
    const int64_t n = copy(model, nullptr, 0);
    CHECK(n >= 1, "string size %lld", static_cast<long long>(n));
    std::string s(static_cast<size_t>(std::max<int64_t>(n, 1)), '\0');
    CHECK(copy(model, s.data(), n) == n, "string copy");
    s.resize(s.size() - 1);
    return s;
}

// The queries against the model's own manifest and HumanML3D's skeleton.
void modelInfo(come_model* model, const std::string& modelDir) {
    std::ifstream file(modelDir + "/model.json");
    const nlohmann::json manifest = nlohmann::json::parse(file, nullptr, false);
    CHECK(manifest.is_object(), "%s/model.json is not JSON", modelDir.c_str());
    if (!manifest.is_object()) return;
    CHECK(copyString(come_model_name, model) == manifest.at("name").get<std::string>(),
          "name differs from model.json");
    CHECK(
        copyString(come_model_description, model) == manifest.at("description").get<std::string>(),
        "description differs from model.json");
    const auto examples = manifest.at("example_prompts").get<std::vector<std::string>>();
    CHECK(come_model_example_prompt_count(model) == static_cast<int32_t>(examples.size()) &&
              !examples.empty(),
          "example prompt count %d", come_model_example_prompt_count(model));
    for (size_t i = 0; i < examples.size(); ++i) {
        char text[512];
        const int64_t n = come_model_example_prompt(model, static_cast<int32_t>(i), text, 512);
        CHECK(n == static_cast<int64_t>(examples[i].size()) + 1 && examples[i] == text,
              "example %zu: '%s'", i, text);
    }
    CHECK(come_model_has_controlnet(model) == (manifest.at("has_controlnet").get<bool>() ? 1 : 0),
          "has_controlnet");
    // The distilled student (1.6) as model.json describes it.
    int32_t steps = -1, most = -1;
    float low = -1.0f, high = -1.0f;
    const int32_t student = come_model_student(model, &steps, &most, &low, &high);
    if (manifest.contains("student")) {
        const nlohmann::json& s = manifest.at("student");
        CHECK(student == 1 && steps == s.at("default_steps").get<int>() &&
                  most == 1000 / s.at("consistency_interval").get<int>() &&
                  low == s.at("guidance_range")[0].get<float>() &&
                  high == s.at("guidance_range")[1].get<float>(),
              "student %d: %d steps of %d, guidance %g..%g", student, steps, most, low, high);
    } else {
        CHECK(student == 0 && steps == -1, "a student reported for a model without one");
    }
    CHECK(come_model_student(model, nullptr, nullptr, nullptr, nullptr) == student,
          "come_model_student without outputs");
    expectError(come_model_student(nullptr, &steps, nullptr, nullptr, nullptr), COME_ERR_ARG,
                "student(NULL)");
    CHECK(come_model_min_seconds(model) == 2.0f && come_model_max_seconds(model) == 9.8f,
          "seconds %f .. %f", come_model_min_seconds(model), come_model_max_seconds(model));
    CHECK(come_model_fps(model) == 20.0f, "fps");
    CHECK(come_model_max_clips_per_job(model) == 64, "max clips %d",
          come_model_max_clips_per_job(model));
    CHECK(come_model_joint_count(model) == 22, "joints %d", come_model_joint_count(model));
    char name[32];
    CHECK(come_model_joint_name(model, 0, name, 32) == 7 && std::strcmp(name, "pelvis") == 0,
          "joint 0: %s", name);
    CHECK(come_model_joint_name(model, 21, name, 32) > 0 && std::strcmp(name, "r_wrist") == 0,
          "joint 21: %s", name);
    int32_t parents[22];
    CHECK(come_model_copy_joint_parents(model, nullptr, 0) == 22, "parents size");
    CHECK(come_model_copy_joint_parents(model, parents, 22) == 22, "parents copy");
    CHECK(parents[0] == -1, "the pelvis is the root");
    for (int j = 1; j < 22; ++j)
        CHECK(parents[j] >= 0 && parents[j] < j, "joint %d's parent %d", j, parents[j]);
    // HumanML3D's tree: the knees hang from the hips, the wrists from the elbows.
    CHECK(parents[4] == 1 && parents[5] == 2 && parents[20] == 18 && parents[21] == 19,
          "HumanML3D's parents");
    // The wrapper reads the same.
    come::api::Model wrapped(modelDir);
    CHECK(wrapped.hasControlNet() == (come_model_has_controlnet(model) == 1), "wrapper ControlNet");
    CHECK(wrapped.jointNames().size() == 22 && wrapped.jointNames()[15] == "head",
          "wrapper joints");
    CHECK(wrapped.examplePrompts() == examples && wrapped.name() == manifest.at("name"),
          "wrapper strings");
}

// The training captions nearest to a prompt: an exact training caption finds itself first.
void nearestCaptions(come_model* model, const std::string& modelDir) {
    const char* caption = "a person bows politely";  // one of the random model's captions
    char lines[1024];
    float similarity[3] = {-2.0f, -2.0f, -2.0f};
    int32_t familiar = -1;
    const int64_t n =
        come_model_nearest_captions(model, caption, 3, lines, 1024, similarity, &familiar);
    CHECK(n > 0 && n < 1024, "nearest captions: %lld (%s)", static_cast<long long>(n),
          come_last_error());
    if (n <= 0) return;
    const std::string text = lines;
    CHECK(text.rfind(std::string(caption) + "\n", 0) == 0, "the caption itself first: '%s'", lines);
    CHECK(std::count(text.begin(), text.end(), '\n') == 2, "three captions: '%s'", lines);
    CHECK(similarity[0] > 0.999f && similarity[0] <= 1.0001f, "self similarity %f", similarity[0]);
    CHECK(
        similarity[0] >= similarity[1] && similarity[1] >= similarity[2] && similarity[2] >= -1.0f,
        "similarities %f %f %f", similarity[0], similarity[1], similarity[2]);
    CHECK(familiar == 1, "a training caption is familiar (%d)", familiar);
    char small[6];
    CHECK(come_model_nearest_captions(model, caption, 3, small, 6, nullptr, nullptr) == n &&
              std::strlen(small) == 5,
          "truncated copy");
    CHECK(come_model_nearest_captions(model, caption, 0, lines, 1024, similarity, &familiar) == 1 &&
              lines[0] == '\0',
          "count 0: no captions");
    expectError(come_model_nearest_captions(model, nullptr, 3, lines, 1024, nullptr, nullptr),
                COME_ERR_ARG, "prompt is NULL");
    expectError(come_model_nearest_captions(model, caption, 101, lines, 1024, nullptr, nullptr),
                COME_ERR_ARG, "count 101");
    expectError(come_model_nearest_captions(nullptr, caption, 3, lines, 1024, nullptr, nullptr),
                COME_ERR_ARG, "model");
    come::api::Model wrapped(modelDir);
    const auto nearest = wrapped.nearestCaptions(caption, 3);
    CHECK(nearest.captions.size() == 3 && nearest.captions[0] == caption && nearest.familiar &&
              nearest.similarities.size() == 3 && nearest.similarities[0] > 0.999f,
          "wrapper nearest captions");
}

void batches(come_model* model) {
    const char* const prompts[] = {"a person walks forward", "someone jumps in place",
                                   "a man waves with his right hand"};
    come_generate_params p = quick(nullptr, 5);
    p.prompts = prompts;
    p.prompt_count = 3;
    p.samples_per_prompt = 2;
    come_job* job = nullptr;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "batch start: %s", come_last_error());
    if (!job) return;
    CHECK(come_job_wait(job, -1) == COME_OK, "batch wait: %s", come_last_error());
    CHECK(come_job_clip_count(job) == 6, "3 prompts x 2 samples: %d clips",
          come_job_clip_count(job));
    std::vector<std::vector<float>> clips;
    for (int32_t i = 0; i < come_job_clip_count(job); ++i) {
        come_clip* clip = nullptr;
        CHECK(come_job_take_clip_at(job, i, &clip) == COME_OK, "take %d: %s", i, come_last_error());
        CHECK(come_clip_frames(clip) == 40, "clip %d: %d frames", i, come_clip_frames(clip));
        clips.push_back(featuresOf(clip));
        come_clip_free(clip);
    }
    come_clip* again = nullptr;
    expectError(come_job_take_clip_at(job, 3, &again), COME_ERR_ARG, "a clip taken twice");
    expectError(come_job_take_clip(job, &again), COME_ERR_ARG, "clip 0 taken twice");
    expectError(come_job_take_clip_at(job, 6, &again), COME_ERR_ARG, "clip 6 of 6");
    expectError(come_job_take_clip_at(job, -1, &again), COME_ERR_ARG, "clip -1");
    come_job_free(job);
    // Two samples of one prompt differ, and so do two prompts.
    if (clips.size() == 6) {
        CHECK(!sameBytes(clips[0], clips[1]), "the samples of one prompt are identical");
        CHECK(!sameBytes(clips[0], clips[2]), "two prompts gave the same clip");
    }
    // A batch's clip count is known only once it is done.
    come_generate_params slow = quick("a person walks forward", 1);
    slow.steps = 1000;
    CHECK(come_job_start(model, &slow, &job) == COME_OK, "start: %s", come_last_error());
    expectError(come_job_clip_count(job), COME_ERR_ARG, "clip_count while running");
    come_job_free(job);

    // Hostile batches.
    job = nullptr;
    const auto refused = [&](come_generate_params bad, const char* what) {
        expectError(come_job_start(model, &bad, &job), COME_ERR_ARG, what);
    };
    come_generate_params bad = p;
    bad.prompts = nullptr;
    refused(bad, "prompts NULL");
    const char* const withNull[] = {"a person walks", nullptr};
    bad = p;
    bad.prompts = withNull;
    bad.prompt_count = 2;
    refused(bad, "a NULL prompt in prompts");
    for (int32_t count : {-1, 65, std::numeric_limits<int32_t>::max()}) {
        bad = p;
        bad.prompt_count = count;
        refused(bad, "prompt_count");
    }
    for (int32_t samples : {0, -3, 22, std::numeric_limits<int32_t>::max()}) {
        bad = p;
        bad.samples_per_prompt = samples;  // 22 x 3 = 66 clips: over 64
        refused(bad, "samples_per_prompt");
    }
    CHECK(job == nullptr, "a job from a refused batch");
}

// come_generate and come_job_start give the same clips, bit for bit, single and batched.
void syncGenerate(come_model* model) {
    const come_generate_params one = quick("a person kicks with the left leg", 77);
    const auto async1 = runAsync(model, one);
    const auto sync1 = runSync(model, one);
    CHECK(async1.size() == 1 && sync1.size() == 1 && sameBytes(async1[0], sync1[0]),
          "come_generate differs from the job's clip");
    const char* const prompts[] = {"a person walks forward", "a woman dances happily"};
    come_generate_params batch = quick(nullptr, 78);
    batch.prompts = prompts;
    batch.prompt_count = 2;
    batch.samples_per_prompt = 2;
    batch.sampler = COME_SAMPLER_DPMPP_SDE;
    const auto asyncN = runAsync(model, batch);
    const auto syncN = runSync(model, batch);
    CHECK(asyncN.size() == 4 && syncN.size() == 4, "batch sizes %zu, %zu", asyncN.size(),
          syncN.size());
    for (size_t i = 0; i < std::min(asyncN.size(), syncN.size()); ++i)
        CHECK(sameBytes(asyncN[i], syncN[i]), "batch clip %zu differs between job and generate", i);

    // Refusals leave no clips; the callback cancels on the calling thread.
    come_clip* clips[4] = {};
    int32_t count = -1;
    expectError(come_generate(model, &batch, clips, 3, &count), COME_ERR_ARG, "capacity 3 of 4");
    CHECK(count == 0 && !clips[0], "a refused come_generate gave clips");
    expectError(come_generate(model, &batch, nullptr, 4, &count), COME_ERR_ARG, "clips NULL");
    expectError(come_generate(model, &batch, clips, 4, nullptr), COME_ERR_ARG, "count NULL");
    expectError(come_generate(nullptr, &batch, clips, 4, &count), COME_ERR_ARG, "model NULL");
    struct Seen {
        std::thread::id thread;
        bool otherThread = false;
    } seen{std::this_thread::get_id()};
    come_generate_params cancelled = one;
    cancelled.steps = 10;
    cancelled.user_data = &seen;
    cancelled.progress = [](int32_t step, int32_t, void* userData) -> int32_t {
        auto* s = static_cast<Seen*>(userData);
        if (std::this_thread::get_id() != s->thread) s->otherThread = true;
        return step < 2 ? 1 : 0;
    };
    expectError(come_generate(model, &cancelled, clips, 4, &count), COME_ERR_CANCELLED,
                "come_generate cancelled by its callback");
    CHECK(count == 0 && !seen.otherThread, "come_generate's callback ran on another thread");
}

struct LogCapture {
    std::mutex mutex;
    std::vector<std::pair<int32_t, std::string>> messages;
    std::atomic<int> inside{0};
    std::atomic<bool> overlapped{false};
    std::atomic<bool> tryReentry{false};
    std::atomic<int32_t> reentryStatus{COME_OK};

    size_t count() {
        std::lock_guard<std::mutex> lock(mutex);
        return messages.size();
    }
    bool has(int32_t level, const char* text) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& [l, m] : messages)
            if (l == level && m.find(text) != std::string::npos) return true;
        return false;
    }
};

// COME_SAMPLER_LCM (1.6): the student's clip, the same from a job and from come_generate, apart
// from the teacher's; more steps than its grid refused.
void studentSampler(come_model* model) {
    int32_t steps = 0, most = 0;
    if (come_model_student(model, &steps, &most, nullptr, nullptr) != 1) {
        come_generate_params p = quick("a person walks forward", 5);
        p.sampler = COME_SAMPLER_LCM;
        come_job* job = nullptr;
        expectError(come_job_start(model, &p, &job), COME_ERR_UNSUPPORTED, "lcm without a student");
        return;
    }
    come_generate_params p = quick("a person walks forward", 5);
    p.sampler = COME_SAMPLER_LCM;
    p.steps = steps;
    const auto async = runAsync(model, p);
    const auto sync = runSync(model, p);
    CHECK(async.size() == 1 && sync.size() == 1 && sameBytes(async[0], sync[0]),
          "the lcm job's clip differs from come_generate's");
    p.sampler = COME_SAMPLER_DDIM;
    const auto teacher = runSync(model, p);
    CHECK(teacher.size() == 1 && sync.size() == 1 && !sameBytes(teacher[0], sync[0]),
          "the lcm sampler gave the teacher's clip");
    p.sampler = COME_SAMPLER_LCM;
    p.steps = most + 1;
    come_job* job = nullptr;
    expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "lcm past its grid");
    CHECK(job == nullptr, "a job from a refused lcm request");
}

void onLog(int32_t level, const char* message, void* userData) {
    auto* capture = static_cast<LogCapture*>(userData);
    if (capture->inside.fetch_add(1) != 0) capture->overlapped = true;
    {
        std::lock_guard<std::mutex> lock(capture->mutex);
        capture->messages.emplace_back(level, message);
    }
    if (capture->tryReentry) capture->reentryStatus = come_set_log_callback(nullptr, nullptr, 0);
    std::this_thread::sleep_for(std::chrono::microseconds(50));  // widen any overlap
    capture->inside.fetch_sub(1);
}

void logCallback(come_model* model, const std::string& modelDir) {
    LogCapture capture;
    expectError(come_set_log_callback(onLog, &capture, 7), COME_ERR_ARG, "log: bad level");
    CHECK(come_set_log_callback(onLog, &capture, COME_LOG_DEBUG) == COME_OK, "log: %s",
          come_last_error());

    come_model* loaded = nullptr;
    CHECK(come_model_load(modelDir.c_str(), &loaded) == COME_OK, "load: %s", come_last_error());
    come_model_free(loaded);
    CHECK(capture.has(COME_LOG_INFO, "loaded model"), "no INFO message for a model load");
    expectError(come_model_load("/nonexistent/model", &loaded), COME_ERR_MODEL, "missing model");
    CHECK(capture.has(COME_LOG_ERROR, "/nonexistent"), "no ERROR message for a failed load");

    come_generate_params p = quick("a person zorbles the flimflam", 3);
    p.steps = 0;
    come_job* job = nullptr;
    expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "steps 0");
    CHECK(capture.has(COME_LOG_WARNING, "steps"), "no WARNING for a refused argument");
    p.steps = 2;
    CHECK(runAsync(model, p).size() == 1, "job");
    CHECK(capture.has(COME_LOG_WARNING, "zorbles"), "no WARNING for unknown words");
    CHECK(capture.has(COME_LOG_INFO, "generated 1 clip"), "no INFO for a finished job");

    // Many threads logging at once: the callback never runs twice at the same time.
    const size_t before = capture.count();
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([] {
            for (int i = 0; i < 50; ++i) come_clip_frames(nullptr);
        });
    for (auto& t : threads) t.join();
    CHECK(capture.count() - before == 200, "%zu messages from 200 failed calls",
          capture.count() - before);
    CHECK(!capture.overlapped, "the log callback ran on two threads at once");

    // From inside the callback: come_set_log_callback is refused, and that refusal is not logged
    // back into the callback.
    capture.tryReentry = true;
    const size_t beforeReentry = capture.count();
    come_clip_frames(nullptr);
    capture.tryReentry = false;
    CHECK(capture.reentryStatus == COME_ERR_ARG, "set_log_callback inside the callback: %d",
          capture.reentryStatus.load());
    CHECK(capture.count() - beforeReentry == 1, "re-entry logged %zu messages",
          capture.count() - beforeReentry);

    // min_level filters; NULL turns logging off.
    CHECK(come_set_log_callback(onLog, &capture, COME_LOG_ERROR) == COME_OK, "log: level");
    const size_t beforeFilter = capture.count();
    come_clip_frames(nullptr);  // a WARNING
    CHECK(capture.count() == beforeFilter, "a WARNING passed min_level ERROR");
    CHECK(come_set_log_callback(nullptr, nullptr, 0) == COME_OK, "log off");
    come_model_load("/nonexistent/model", &loaded);
    CHECK(capture.count() == beforeFilter, "a message after logging was turned off");
}

struct LoadSeen {
    std::vector<std::pair<int32_t, int32_t>> calls;
    int32_t abortAt = -1;
};

int32_t onLoad(int32_t done, int32_t total, void* userData) {
    auto* seen = static_cast<LoadSeen*>(userData);
    seen->calls.emplace_back(done, total);
    return done == seen->abortAt ? 0 : 1;
}

void modelLoad(const std::string& modelDir) {
    come_model_load_params params;
    CHECK(come_model_load_params_init(&params, sizeof params) == COME_OK, "init");
    LoadSeen seen;
    params.progress = onLoad;
    params.user_data = &seen;
    come_model* model = nullptr;
    CHECK(come_model_load_with_params(modelDir.c_str(), &params, &model) == COME_OK, "load: %s",
          come_last_error());
    come_model_free(model);
    // Manifest, MoCMAE, ccDIT, ControlNet, student, text encoder, statistics: 1..7 of 7, in
    // order.
    bool ordered = seen.calls.size() == 7;
    for (size_t i = 0; ordered && i < seen.calls.size(); ++i)
        ordered = seen.calls[i] == std::make_pair(static_cast<int32_t>(i + 1), 7);
    CHECK(ordered, "load progress: %zu calls", seen.calls.size());

    LoadSeen aborting;
    aborting.abortAt = 2;
    params.user_data = &aborting;
    model = reinterpret_cast<come_model*>(1);
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model), COME_ERR_CANCELLED,
                "load aborted at 2 of 6");
    CHECK(model == nullptr && aborting.calls.size() == 2, "abort: %zu calls",
          aborting.calls.size());
    CHECK(std::strstr(come_last_error(), "abort") != nullptr, "message: %s", come_last_error());

    params.progress = nullptr;
    for (const char* device : {"cpu", "auto", ""}) {
        params.device = device;
        CHECK(come_model_load_with_params(modelDir.c_str(), &params, &model) == COME_OK,
              "device '%s': %s", device, come_last_error());
        come_model_free(model);
    }
    // Where it runs, as the model reports it.
    const int32_t gpus = come_cuda_device_count();
    CHECK(gpus >= 0, "cuda device count %d", gpus);
    char where[32];
    params.device = "cpu";
    params.precision = "bfloat16";
    CHECK(come_model_load_with_params(modelDir.c_str(), &params, &model) == COME_OK,
          "cpu bfloat16: %s", come_last_error());
    CHECK(come_model_device(model, where, sizeof where) == 4 && std::strcmp(where, "cpu") == 0,
          "device: %s", where);
    CHECK(come_model_precision(model, where, sizeof where) == 9 &&
              std::strcmp(where, "bfloat16") == 0,
          "precision: %s", where);
    come_model_free(model);
    expectError(come_model_device(nullptr, where, sizeof where), COME_ERR_ARG, "device(NULL)");
    // A device past the last GPU (every device where there is none), float16 on the CPU: what
    // this build or machine lacks. Unknown names: the caller's mistake.
    const std::string pastLast = "cuda:" + std::to_string(gpus);
    params.precision = nullptr;
    params.device = pastLast.c_str();
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model),
                COME_ERR_UNSUPPORTED, "device past the last GPU");
    CHECK(std::strstr(come_last_error(), pastLast.c_str()) != nullptr, "message: %s",
          come_last_error());
    CHECK(model == nullptr, "a model from a refused device");
    params.device = "cpu";
    params.precision = "float16";
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model),
                COME_ERR_UNSUPPORTED, "float16 on the cpu");
    params.precision = "half";
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model), COME_ERR_ARG,
                "precision half");
    CHECK(std::strstr(come_last_error(), "params.precision") != nullptr, "message: %s",
          come_last_error());
    params.precision = nullptr;
    params.device = "gpu";
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model), COME_ERR_ARG,
                "device gpu");
    params.device = nullptr;
    params.threads = -2;
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model), COME_ERR_ARG,
                "threads -2");
    params.threads = 0;
    // A version-1 caller: struct_size 32, whatever lies past it is ignored.
    params.struct_size = COME_MODEL_LOAD_PARAMS_V1_SIZE;
    params.precision = "garbage past the caller's struct";
    params.threads = -7;
    CHECK(come_model_load_with_params(modelDir.c_str(), &params, &model) == COME_OK,
          "load v1 size: %s", come_last_error());
    CHECK(
        come_model_precision(model, where, sizeof where) > 0 && std::strcmp(where, "float32") == 0,
        "v1 precision: %s", where);
    come_model_free(model);
    params.struct_size = COME_MODEL_LOAD_PARAMS_V2_SIZE;
    params.precision = nullptr;
    params.threads = 0;
    params.device = nullptr;
    params.struct_size = 16;
    expectError(come_model_load_with_params(modelDir.c_str(), &params, &model), COME_ERR_ARG,
                "load: struct_size 16");
    CHECK(come_model_load_with_params(modelDir.c_str(), nullptr, &model) == COME_OK,
          "load: NULL params: %s", come_last_error());
    come_model_free(model);
}

// Threads polling a job while another frees it: the calls see the live job or a refusal, never
// freed memory, and the progress callback never runs after come_job_free returns.
void pollsRacingFree(come_model* model) {
    std::mt19937 rng(11);
    int refusedPolls = 0, livePolls = 0;
    for (int round = 0; round < 150; ++round) {
        std::atomic<int> callbacks{0};
        come_generate_params p = quick("a person walks forward", static_cast<uint64_t>(round));
        p.steps = round % 3 == 0 ? 2 : 1000;  // some finish, most are freed while running
        p.user_data = &callbacks;
        p.progress = [](int32_t, int32_t, void* userData) -> int32_t {
            ++*static_cast<std::atomic<int>*>(userData);
            return 1;
        };
        come_job* job = nullptr;
        CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
        std::atomic<bool> stop{false};
        std::atomic<int> refused{0}, live{0}, wrong{0};
        std::vector<std::thread> pollers;
        for (int t = 0; t < 3; ++t)
            pollers.emplace_back([&, t] {
                while (!stop) {
                    const float progress = come_job_progress(job);
                    const come_status s = t == 0   ? come_job_wait(job, 1)
                                          : t == 1 ? come_job_clip_count(job)
                                                   : (come_job_cancel(job), COME_OK);
                    if (progress == -1.0f) {
                        ++refused;
                    } else {
                        ++live;
                        if (!(progress >= 0.0f && progress <= 1.0f)) ++wrong;
                    }
                    if (t == 0 && s != COME_OK && s != COME_PENDING && s != COME_ERR_CANCELLED &&
                        s != COME_ERR_ARG)
                        ++wrong;
                }
            });
        std::this_thread::sleep_for(std::chrono::microseconds(rng() % 3000));
        // Every other round a second thread frees the job at the same moment: whichever free
        // returns, the worker has stopped.
        std::atomic<int> atSecondFree{-1};
        std::thread second;
        if (round % 2)
            second = std::thread([&] {
                come_job_free(job);
                atSecondFree = callbacks.load();
            });
        come_job_free(job);
        const int atFree = callbacks.load();
        if (second.joinable()) second.join();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        stop = true;
        for (auto& t : pollers) t.join();
        CHECK(callbacks.load() == atFree, "round %d: the callback ran after come_job_free returned",
              round);
        CHECK(round % 2 == 0 || callbacks.load() == atSecondFree,
              "round %d: the callback ran after the second come_job_free returned", round);
        CHECK(wrong == 0, "round %d: %d impossible answers", round, wrong.load());
        refusedPolls += refused;
        livePolls += live;
    }
    CHECK(refusedPolls > 0 && livePolls > 0, "polls: %d live, %d refused", livePolls, refusedPolls);
    std::printf("[ features ] polls racing come_job_free: %d on the live job, %d refused\n",
                livePolls, refusedPolls);
}

// Trajectory arrays are copied at come_job_start; a trajectory longer than the clip is cut.
void trajectoryCopyAndCut(come_model* model) {
    const int frames = 40;  // the 2-s clip
    std::vector<float> xyz;
    for (int f = 0; f < frames; ++f) xyz.insert(xyz.end(), {0.02f * f, 0.9f, 0.03f * f});
    std::vector<uint8_t> mask(frames, COME_TRAJECTORY_EXACT);
    come_generate_params p = quick("a person walks forward", 23);
    p.trajectory_xyz = xyz.data();
    p.trajectory_mask = mask.data();
    p.trajectory_frames = frames;
    const auto reference = runAsync(model, p);

    std::vector<float> scratchXyz = xyz;
    std::vector<uint8_t> scratchMask = mask;
    p.trajectory_xyz = scratchXyz.data();
    p.trajectory_mask = scratchMask.data();
    come_job* job = nullptr;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "start: %s", come_last_error());
    std::fill(scratchXyz.begin(), scratchXyz.end(), std::numeric_limits<float>::quiet_NaN());
    std::fill(scratchMask.begin(), scratchMask.end(), uint8_t{0});
    CHECK(come_job_wait(job, -1) == COME_OK, "wait: %s", come_last_error());
    come_clip* clip = nullptr;
    CHECK(come_job_take_clip(job, &clip) == COME_OK, "take: %s", come_last_error());
    come_job_free(job);
    CHECK(reference.size() == 1 && sameBytes(featuresOf(clip), reference[0]),
          "overwriting the arrays after come_job_start changed the clip");
    come_clip_free(clip);

    // 196 frames on a 40-frame clip: the frames past its end are ignored.
    std::vector<float> longXyz = xyz;
    std::vector<uint8_t> longMask = mask;
    for (int f = frames; f < 196; ++f) {
        longXyz.insert(longXyz.end(), {5.0f, 0.9f, -5.0f});
        longMask.push_back(COME_TRAJECTORY_EXACT);
    }
    p.trajectory_xyz = longXyz.data();
    p.trajectory_mask = longMask.data();
    p.trajectory_frames = 196;
    const auto cut = runAsync(model, p);
    CHECK(reference.size() == 1 && cut.size() == 1 && sameBytes(cut[0], reference[0]),
          "a trajectory longer than the clip is not cut at the clip's end");
}

// 1.5: joint targets, guidance and foot pinning. A version-2 caller gets the defaults (guidance
// on, feet pinned) whatever follows its struct; guidance 0 ignores the targets; a pose's 22
// targets are its clip frame's body-frame joints; bad targets are refused naming the field.
void jointTargets(come_model* model) {
    come_generate_params p = quick("a person walks forward", 31);
    const auto plain = runAsync(model, p);
    come_generate_params v2 = p;
    v2.struct_size = COME_GENERATE_PARAMS_V2_SIZE;
    v2.guidance = 0.0f;  // past the caller's struct: never read
    v2.pin_feet = 0;
    CHECK(plain.size() == 1 && sameBytes(runAsync(model, v2)[0], plain[0]),
          "a version-2 struct does not get the 1.5 defaults");
    p.pin_feet = 0;
    const auto unpinned = runAsync(model, p);
    CHECK(unpinned.size() == 1 && unpinned[0].size() == plain[0].size(), "pin_feet 0 gave no clip");

    const come_joint_target wrist{20, 21, 0.3f, 1.5f, 0.4f, 1.0f, COME_SPACE_WORLD, 0};
    p.targets = &wrist;
    p.target_count = 1;
    const auto guided = runAsync(model, p);
    CHECK(guided.size() == 1 && !sameBytes(guided[0], unpinned[0]),
          "a target changed nothing with guidance on");
    p.guidance = 0.0f;
    CHECK(sameBytes(runAsync(model, p)[0], unpinned[0]), "guidance 0 still followed the target");

    come_clip* clips[1] = {nullptr};
    int32_t count = 0;
    p = quick("a person walks forward", 32);
    CHECK(come_generate(model, &p, clips, 1, &count) == COME_OK && count == 1, "generate: %s",
          come_last_error());
    CHECK(come_pose_targets(clips[0], 5, 10, 2.0f, COME_SPACE_BODY, nullptr, 0) == 22,
          "pose target count: %s", come_last_error());
    come_joint_target pose[22];
    CHECK(come_pose_targets(clips[0], 5, 10, 2.0f, COME_SPACE_BODY, pose, 22) == 22,
          "pose targets: %s", come_last_error());
    const auto features = featuresOf(clips[0]);
    CHECK(pose[0].joint == 0 && pose[0].x == 0.0f && pose[0].y == features[5 * 263 + 3] &&
              pose[21].joint == 21 && pose[21].frame == 10 && pose[21].weight == 2.0f &&
              pose[21].space == COME_SPACE_BODY && pose[21].x == features[5 * 263 + 4 + 3 * 20],
          "the pose targets are not the frame's body joints");
    expectError(come_pose_targets(clips[0], 5, 10, 1.0f, COME_SPACE_BODY, pose, 21), COME_ERR_ARG,
                "pose targets: small capacity");
    expectError(come_pose_targets(clips[0], 40, 10, 1.0f, COME_SPACE_BODY, pose, 22), COME_ERR_ARG,
                "pose targets: clip frame past the end");
    CHECK(std::strstr(come_last_error(), "clip_frame"), "message: %s", come_last_error());
    expectError(come_pose_targets(clips[0], 5, 10, 1.0f, 7, pose, 22), COME_ERR_ARG,
                "pose targets: bad space");

    come_job* job = nullptr;
    p = quick("a person walks forward", 33);
    p.targets = pose;
    p.target_count = 22;
    CHECK(come_job_start(model, &p, &job) == COME_OK, "start with a pose: %s", come_last_error());
    if (job) {
        CHECK(come_job_wait(job, -1) == COME_OK, "wait: %s", come_last_error());
        come_job_free(job);
        job = nullptr;
    }
    struct Bad {
        come_joint_target target;
        int32_t count;
        const char* message;
    };
    const Bad bad[] = {
        {{40, 0, 0, 0, 0, 1, COME_SPACE_WORLD, 0}, 1, "target 0: frame 40 is outside"},
        {{0, 22, 0, 0, 0, 1, COME_SPACE_WORLD, 0}, 1, "target 0: joint"},
        {{0, 1, 0, 0, 0, 0, COME_SPACE_WORLD, 0}, 1, "target 0: weight"},
        {{0, 1, std::numeric_limits<float>::infinity(), 0, 0, 1, COME_SPACE_WORLD, 0},
         1,
         "target 0: position x"},
        {{0, 1, 0, 0, 0, 1, 5, 0}, 1, "params.targets[0].space"},
        {{0, 1, 0, 0, 0, 1, COME_SPACE_WORLD, 0}, -1, "params.target_count"},
    };
    for (const Bad& b : bad) {
        p.targets = &b.target;
        p.target_count = b.count;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, b.message);
        CHECK(std::strstr(come_last_error(), b.message), "message '%s' lacks '%s'",
              come_last_error(), b.message);
    }
    p.targets = nullptr;
    p.target_count = 3;
    expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "targets NULL");
    p.target_count = 0;
    p.guidance = 2.5f;
    expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "guidance above 2");
    CHECK(std::strstr(come_last_error(), "guidance"), "message: %s", come_last_error());
    come_clip_free(clips[0]);
}

}  // namespace

// 1.2: an engine skeleton named like HumanML3D's joints maps each joint onto its own bone, the
// map comes back as the JSON joint_map_json_path reads, and bone names are copied out.
void characterJointMap(come_model* model) {
    const int32_t joints = come_model_joint_count(model);
    CHECK(joints == 22, "joint_count %d", joints);
    if (joints != 22) return;
    std::vector<std::string> names(22);
    std::vector<const char*> namePointers(22);
    char text[64];
    for (int32_t j = 0; j < 22; ++j) {
        CHECK(come_model_joint_name(model, j, text, sizeof text) > 0, "joint_name %d", j);
        names[static_cast<size_t>(j)] = text;
        namePointers[static_cast<size_t>(j)] = names[static_cast<size_t>(j)].c_str();
    }
    std::vector<int32_t> parents(22);
    CHECK(come_model_copy_joint_parents(model, parents.data(), 22) == 22, "parents");
    // A T-pose in metres, Y up, facing +Z, the character's left at +X.
    const float offsets[22][3] = {
        {0, 0.95f, 0}, {0.1f, -0.05f, 0}, {-0.1f, -0.05f, 0}, {0, 0.1f, 0},
        {0, -0.4f, 0}, {0, -0.4f, 0},     {0, 0.12f, 0},      {0, -0.4f, 0},
        {0, -0.4f, 0}, {0, 0.1f, 0},      {0, -0.05f, 0.12f}, {0, -0.05f, 0.12f},
        {0, 0.15f, 0}, {0.07f, 0.1f, 0},  {-0.07f, 0.1f, 0},  {0, 0.12f, 0},
        {0.1f, 0, 0},  {-0.1f, 0, 0},     {0.26f, 0, 0},      {-0.26f, 0, 0},
        {0.25f, 0, 0}, {-0.25f, 0, 0}};
    std::vector<float> trs(22 * 10, 0.0f);
    for (size_t j = 0; j < 22; ++j) {
        for (size_t k = 0; k < 3; ++k) trs[10 * j + k] = offsets[j][k];
        trs[10 * j + 6] = 1.0f;                                      // w
        trs[10 * j + 7] = trs[10 * j + 8] = trs[10 * j + 9] = 1.0f;  // scale
    }
    come_character* character = nullptr;
    CHECK(come_character_create(22, namePointers.data(), parents.data(), trs.data(), nullptr,
                                &character) == COME_OK,
          "character_create: %s", come_last_error());
    if (!character) return;
    const int64_t needed = come_character_joint_map(character, nullptr, 0);
    CHECK(needed > 1, "joint_map size: %s", come_last_error());
    std::string json(static_cast<size_t>(std::max<int64_t>(needed, 1)), '\0');
    CHECK(come_character_joint_map(character, json.data(), needed) == needed, "joint_map copy");
    const auto map = nlohmann::json::parse(json.c_str(), nullptr, false);
    CHECK(map.is_object() && map.size() == 22, "joint_map is an object of 22 joints: %s",
          json.c_str());
    for (size_t j = 0; j < 22 && map.is_object(); ++j)
        CHECK(map.value(names[j], std::string()) == names[j], "joint %s mapped to '%s'",
              names[j].c_str(), map.value(names[j], std::string("?")).c_str());
    CHECK(come_character_bone_name(character, 21, text, sizeof text) == 8 &&
              std::strcmp(text, "r_wrist") == 0,
          "bone_name(21) '%s'", text);
    CHECK(come_character_bone_name(character, 0, text, 4) == 7 && std::strcmp(text, "pel") == 0,
          "bone_name truncates to the capacity: '%s'", text);
    expectError(come_character_bone_name(character, 22, text, sizeof text), COME_ERR_ARG,
                "bone_name(22)");
    expectError(come_character_bone_name(character, -1, text, sizeof text), COME_ERR_ARG,
                "bone_name(-1)");
    expectError(come_character_joint_map(nullptr, text, sizeof text), COME_ERR_ARG,
                "joint_map(NULL)");
    come_character_free(character);
    expectError(come_character_joint_map(character, text, sizeof text), COME_ERR_ARG,
                "joint_map(freed)");
}

// 1.4: composition. A timeline's segment array checked field by field, a continuation keeping
// its clip bit for bit (from a handle freed while the job runs), a span redone and an
// in-between through clip handles, transitions readable.
come_compose_params composeDefaults() {
    come_compose_params p;
    CHECK(come_compose_params_init(&p, sizeof p) == COME_OK, "compose init: %s", come_last_error());
    CHECK(p.steps == 10 && p.cfg_scale == 2.5f && p.sampler == COME_SAMPLER_DPMPP_ODE &&
              !p.segments && p.segment_count == 0 && p.guidance == 1.0f && p.pin_feet == 1 &&
              !p.targets && p.target_count == 0,
          "compose defaults");
    p.steps = 3;
    return p;
}

come_clip* takeOne(come_job* job, const char* what) {
    come_clip* clip = nullptr;
    CHECK(job && come_job_wait(job, -1) == COME_OK, "%s wait: %s", what, come_last_error());
    CHECK(job && come_job_take_clip(job, &clip) == COME_OK, "%s take: %s", what, come_last_error());
    come_job_free(job);
    return clip;
}

void composition(come_model* model) {
    come_compose_params p = composeDefaults();
    come_timeline_segment segments[3] = {{"walk forward", 0.0f, 2.0f, -1.0f, 0},
                                         {"wave", 2.0f, 3.5f, 4.0f, 0},
                                         {"walk forward", 3.5f, 12.0f, -1.0f, 0}};
    p.segments = segments;
    p.segment_count = 3;
    come_job* job = nullptr;
    CHECK(come_timeline_start(model, &p, &job) == COME_OK, "timeline: %s", come_last_error());
    come_clip* timeline = takeOne(job, "timeline");
    CHECK(come_clip_frames(timeline) == 240, "timeline frames %d", come_clip_frames(timeline));
    CHECK(come_clip_transition_count(timeline) == 2 &&
              come_clip_transition_frame(timeline, 0) == 40 &&
              come_clip_transition_frame(timeline, 1) == 70 &&
              come_clip_transition_frame(timeline, 2) == -1,
          "transitions");

    // A timeline with the distilled student (1.6): made in its 2 steps; past its grid refused at
    // the start, not by the job.
    if (come_model_student(model, nullptr, nullptr, nullptr, nullptr) == 1) {
        come_compose_params fast = p;
        fast.sampler = COME_SAMPLER_LCM;
        fast.steps = 2;
        CHECK(come_timeline_start(model, &fast, &job) == COME_OK, "lcm timeline: %s",
              come_last_error());
        come_clip* quick = takeOne(job, "lcm timeline");
        CHECK(come_clip_frames(quick) == 240, "lcm timeline frames %d", come_clip_frames(quick));
        come_clip_free(quick);
        fast.steps = 11;
        come_job* none = nullptr;
        expectError(come_timeline_start(model, &fast, &none), COME_ERR_ARG, "lcm timeline steps");
        CHECK(none == nullptr, "a job from a refused lcm timeline");
    }

    // Hostile segment arrays and values: refused, naming the field, and no job.
    const auto refused = [&](come_compose_params q, const char* needle) {
        come_job* j = nullptr;
        expectError(come_timeline_start(model, &q, &j), COME_ERR_ARG, needle);
        CHECK(std::strstr(come_last_error(), needle), "'%s' not in: %s", needle, come_last_error());
        CHECK(j == nullptr, "a job from a refused timeline (%s)", needle);
    };
    come_compose_params q = p;
    q.segments = nullptr;
    refused(q, "params.segments is NULL");
    q = p;
    q.segment_count = -1;
    refused(q, "params.segment_count -1");
    q.segment_count = 1000000;
    refused(q, "params.segment_count 1000000");
    come_timeline_segment bad[2] = {segments[0], segments[1]};
    q = p;
    q.segments = bad;
    q.segment_count = 2;
    bad[1].prompt = nullptr;
    refused(q, "params.segments[1].prompt");
    bad[1] = segments[1];
    bad[1].start_seconds = 2.5f;
    refused(q, "segment 1: starts at frame 50, leaving a gap");
    bad[1] = segments[1];
    bad[1].end_seconds = std::nanf("");
    refused(q, "params.segments[1].end_seconds");
    bad[1] = segments[1];
    bad[1].cfg_scale = std::nanf("");
    refused(q, "segment 1: cfg scale");
    q = p;
    q.struct_size = 40;
    refused(q, "struct_size");
    q = p;
    q.trajectory_frames = 5;
    refused(q, "params.trajectory_xyz and trajectory_mask must both be set");
    q.trajectory_frames = 100000;
    refused(q, "params.trajectory_frames");

    // A trajectory over the whole timeline: the pelvis ends on its last keyframe (x and z).
    std::vector<float> xyz(3 * 240, 0.0f);
    std::vector<uint8_t> mask(240, COME_TRAJECTORY_FREE);
    xyz[3 * 239 + 0] = 3.0f;
    xyz[3 * 239 + 2] = 6.0f;
    mask[239] = COME_TRAJECTORY_EXACT;
    q = p;
    q.trajectory_xyz = xyz.data();
    q.trajectory_mask = mask.data();
    q.trajectory_frames = 240;
    CHECK(come_timeline_start(model, &q, &job) == COME_OK, "timeline + path: %s",
          come_last_error());
    come_clip* onPath = takeOne(job, "timeline + path");
    std::vector<float> joints(
        size_t(std::max<int64_t>(0, come_clip_copy_joints(onPath, nullptr, 0))));
    CHECK(!joints.empty() && come_clip_copy_joints(onPath, joints.data(), int64_t(joints.size())) ==
                                 int64_t(joints.size()),
          "joints of the path clip");
    if (joints.size() == 240u * 22u * 3u)
        CHECK(std::fabs(joints[239 * 66 + 0] - 3.0f) < 1e-3f &&
                  std::fabs(joints[239 * 66 + 2] - 6.0f) < 1e-3f,
              "pelvis at the last keyframe: %f, %f", joints[239 * 66], joints[239 * 66 + 2]);
    come_clip_free(onPath);

    // 1.7: a timeline's targets, guidance and pinning. A version-1 caller gets the defaults
    // (guidance on, feet pinned) whatever follows its struct; pin_feet 0 changes the clip; a
    // target changes it with guidance on and not with guidance 0 (that guidance reaches it is
    // the runtime's composition test, on the shipped model); a kept-frame request refuses
    // targets.
    come_compose_params v1 = p;
    v1.struct_size = COME_COMPOSE_PARAMS_V1_SIZE;
    v1.pin_feet = 0;  // past the caller's struct: never read
    v1.guidance = 0.0f;
    CHECK(come_timeline_start(model, &v1, &job) == COME_OK, "v1 timeline: %s", come_last_error());
    come_clip* old = takeOne(job, "v1 timeline");
    CHECK(sameBytes(featuresOf(old), featuresOf(timeline)),
          "a version-1 compose struct does not get the 1.7 defaults");
    come_clip_free(old);
    q = p;
    q.pin_feet = 0;
    CHECK(come_timeline_start(model, &q, &job) == COME_OK, "unpinned timeline: %s",
          come_last_error());
    come_clip* unpinned = takeOne(job, "unpinned timeline");
    const std::vector<float> unpinnedFeatures = featuresOf(unpinned);
    CHECK(!sameBytes(unpinnedFeatures, featuresOf(timeline)), "pin_feet 0 changed nothing");
    std::vector<float> free(
        size_t(std::max<int64_t>(0, come_clip_copy_joints(unpinned, nullptr, 0))));
    CHECK(free.size() == 240u * 22u * 3u &&
              come_clip_copy_joints(unpinned, free.data(), int64_t(free.size())) ==
                  int64_t(free.size()),
          "joints of the unpinned timeline");
    come_clip_free(unpinned);
    free.resize(240u * 22u * 3u);                            // zeros if the copy failed
    const float* before = &free[size_t(100) * 66 + 21 * 3];  // the right wrist at frame 100
    const come_joint_target raise{100,       21,   before[0],        before[1] + 0.4f,
                                  before[2], 1.0f, COME_SPACE_WORLD, 0};
    const auto targeted = [&](float guidance) {
        come_compose_params g = p;
        g.pin_feet = 0;
        g.targets = &raise;
        g.target_count = 1;
        g.guidance = guidance;
        come_job* gj = nullptr;
        CHECK(come_timeline_start(model, &g, &gj) == COME_OK, "targeted timeline: %s",
              come_last_error());
        come_clip* c = takeOne(gj, "targeted timeline");
        const std::vector<float> f = featuresOf(c);
        come_clip_free(c);
        return f;
    };
    CHECK(!sameBytes(targeted(1.0f), unpinnedFeatures), "a target changed nothing with guidance");
    CHECK(sameBytes(targeted(0.0f), unpinnedFeatures), "guidance 0 still followed the target");

    // Continuation from a handle freed right after the start: the given frames come back exactly.
    const std::vector<float> given = featuresOf(timeline);
    come_compose_params e = composeDefaults();
    e.prompt = "wave";
    e.seconds = 2.0f;
    CHECK(come_extend_start(model, timeline, &e, &job) == COME_OK, "extend: %s", come_last_error());
    come_clip_free(timeline);
    come_clip* extended = takeOne(job, "extend");
    CHECK(come_clip_frames(extended) == 280, "extended frames %d", come_clip_frames(extended));
    const std::vector<float> out = featuresOf(extended);
    CHECK(out.size() > given.size() &&
              std::memcmp(out.data(), given.data(), given.size() * sizeof(float)) == 0,
          "extend changed the given frames");
    CHECK(come_clip_transition_count(extended) == 0, "a continuation has no transitions");

    // A span made anew (frames 20..40) and an in-between; bad handles and values refused.
    CHECK(come_redo_span_start(model, extended, 1.0f, 2.0f, &e, &job) == COME_OK, "span: %s",
          come_last_error());
    come_clip* redone = takeOne(job, "span");
    const std::vector<float> spanOut = featuresOf(redone);
    const size_t row = out.size() / 280;
    CHECK(spanOut.size() == out.size() &&
              std::memcmp(spanOut.data(), out.data(), 20 * row * sizeof(float)) == 0 &&
              std::memcmp(spanOut.data() + 40 * row, out.data() + 40 * row,
                          (out.size() - 40 * row) * sizeof(float)) == 0 &&
              std::memcmp(spanOut.data() + 20 * row, out.data() + 20 * row,
                          20 * row * sizeof(float)) != 0,
          "span: kept frames changed or the span did not");
    CHECK(come_inbetween_start(model, redone, extended, &e, &job) == COME_OK, "inbetween: %s",
          come_last_error());
    come_clip* between = takeOne(job, "inbetween");
    CHECK(come_clip_frames(between) == 280 + 40 + 280, "in-between frames %d",
          come_clip_frames(between));
    come_job* none = nullptr;
    expectError(come_redo_span_start(model, extended, 2.0f, 1.0f, &e, &none), COME_ERR_ARG,
                "span backwards");
    expectError(come_extend_start(model, nullptr, &e, &none), COME_ERR_ARG, "extend(NULL)");
    come_clip* freed = extended;
    come_clip_free(extended);
    expectError(come_inbetween_start(model, redone, freed, &e, &none), COME_ERR_ARG,
                "in-between with a freed clip");
    e.trajectory_frames = 240;
    e.trajectory_xyz = xyz.data();
    e.trajectory_mask = mask.data();
    expectError(come_extend_start(model, redone, &e, &none), COME_ERR_ARG, "extend + trajectory");
    CHECK(std::strstr(come_last_error(), "come_timeline_start only"), "message: %s",
          come_last_error());
    e.trajectory_frames = 0;
    e.trajectory_xyz = nullptr;
    e.trajectory_mask = nullptr;
    e.targets = &raise;
    e.target_count = 1;
    expectError(come_extend_start(model, redone, &e, &none), COME_ERR_ARG, "extend + targets");
    CHECK(std::strstr(come_last_error(), "params.targets"), "message: %s", come_last_error());
    e.targets = nullptr;
    e.target_count = 0;
    e.seconds = -1.0f;
    expectError(come_extend_start(model, redone, &e, &none), COME_ERR_ARG, "negative seconds");
    CHECK(none == nullptr, "a job from a refused composition");
    CHECK(come_clip_transition_count(nullptr) < 0 && come_clip_transition_frame(nullptr, 0) == -1,
          "transitions of NULL");
    come_clip_free(redone);
    come_clip_free(between);
}

// The same through come.hpp: a timeline's clip with its transitions, then extended.
void compositionCpp(const std::string& modelDir) {
    come::api::Model model(modelDir);
    come_compose_params p = come::api::composeParams();
    p.steps = 3;
    const come_timeline_segment segments[2] = {{"walk forward", 0.0f, 2.0f, -1.0f, 0},
                                               {"wave", 2.0f, 4.0f, -1.0f, 0}};
    p.segments = segments;
    p.segment_count = 2;
    come::api::Job timeline = model.startTimeline(p);
    timeline.wait();
    const come::api::Clip clip = timeline.takeClip();
    CHECK(clip.frames() == 80 && clip.transitions() == std::vector<int32_t>{40},
          "come.hpp timeline: %d frames", clip.frames());
    p.prompt = "wave";
    p.seconds = 1.0f;
    come::api::Job extend = model.startExtend(clip, p);
    extend.wait();
    const std::vector<float> given = clip.features(), out = extend.takeClip().features();
    CHECK(out.size() == given.size() * 100 / 80 &&
              std::equal(given.begin(), given.end(), out.begin()),
          "come.hpp extend changed the given frames");
}

// 1.8: the start heading. A version-3 caller gets clips facing +Z whatever follows its struct;
// COME_HEADING_FIXED keeps the features and turns the joints; a trajectory is met where it was
// asked whatever the heading; a continuation keeps its clip's heading; bad modes, headings and
// handles are refused.
void startHeading(come_model* model) {
    const float quarter = 1.57079633f;
    come_generate_params p = quick("a person walks forward", 51);
    come_generate_params v3 = p;
    v3.struct_size = COME_GENERATE_PARAMS_V3_SIZE;
    v3.heading_mode = COME_HEADING_FIXED;  // past the caller's struct: never read
    v3.heading = 1.0f;
    come_clip* facing = runJob(model, v3);
    p.heading_mode = COME_HEADING_FIXED;
    p.heading = quarter;
    come_clip* turned = runJob(model, p);
    if (!facing || !turned) return;
    CHECK(headingOf(facing) == 0.0f, "a version-3 clip's heading is %g", headingOf(facing));
    CHECK(std::abs(headingOf(turned) - quarter) < 1e-6f, "heading %g, asked %g", headingOf(turned),
          quarter);
    CHECK(sameBytes(featuresOf(facing), featuresOf(turned)),
          "a fixed heading without a trajectory changed the features");
    const std::vector<float> a = jointsOf(facing), b = jointsOf(turned);
    float worst = a.size() == b.size() ? 0.0f : 1e9f;
    for (size_t i = 0; i + 2 < a.size() && a.size() == b.size(); i += 3)  // +Z -> +X
        worst = std::max({worst, std::abs(b[i] - a[i + 2]), std::abs(b[i + 1] - a[i + 1]),
                          std::abs(b[i + 2] + a[i])});
    CHECK(worst < 1e-5f, "the joints are not the features' turned a quarter (off by %g)", worst);

    // A continuation keeps the clip's heading: its kept frames' joints are the clip's own.
    come_compose_params c;
    CHECK(come_compose_params_init(&c, sizeof c) == COME_OK, "compose init: %s", come_last_error());
    c.prompt = "a person walks forward";
    c.seconds = 2.0f;
    c.steps = 3;
    come_job* job = nullptr;
    CHECK(come_extend_start(model, turned, &c, &job) == COME_OK, "extend: %s", come_last_error());
    come_clip* extended = takeOne(job, "extend");
    if (extended) {
        CHECK(std::abs(headingOf(extended) - quarter) < 1e-6f, "continuation heading %g",
              headingOf(extended));
        const std::vector<float> e = jointsOf(extended);
        float keptOff = e.size() > b.size() ? 0.0f : 1e9f;
        for (size_t i = 0; i < b.size() && e.size() > b.size(); ++i)
            keptOff = std::max(keptOff, std::abs(e[i] - b[i]));
        CHECK(keptOff < 1e-5f, "the continuation's kept joints moved by %g", keptOff);
        come_clip_free(extended);
    }
    come_clip_free(facing);
    come_clip_free(turned);

    // A path along +X, every frame exact: met where it was asked, turned or not.
    const int frames = 40;
    std::vector<float> xyz;
    for (int f = 0; f < frames; ++f) xyz.insert(xyz.end(), {0.04f * f, 0.9f, 0.0f});
    std::vector<uint8_t> mask(frames, COME_TRAJECTORY_EXACT);
    p.trajectory_xyz = xyz.data();
    p.trajectory_mask = mask.data();
    p.trajectory_frames = frames;
    for (int32_t mode : {COME_HEADING_AUTO, COME_HEADING_FIXED}) {
        p.heading_mode = mode;
        come_clip* clip = runJob(model, p);
        if (!clip) continue;
        const float h = headingOf(clip);
        CHECK(h > -3.1416f && h <= 3.1416f, "heading %g outside (-pi, pi]", h);
        const std::vector<float> j = jointsOf(clip);
        float off = j.size() == size_t(frames) * 22 * 3 ? 0.0f : 1e9f;
        for (int f = 0; f < frames && off < 1e9f; ++f)
            off = std::max({off, std::abs(j[size_t(f) * 66] - xyz[size_t(f) * 3]),
                            std::abs(j[size_t(f) * 66 + 2] - xyz[size_t(f) * 3 + 2])});
        CHECK(off < 1e-3f, "heading mode %d: the pelvis is %g m off the path", mode, off);
        come_clip_free(clip);
    }

    p.heading_mode = 2;
    expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "heading_mode 2");
    CHECK(std::strstr(come_last_error(), "heading_mode"), "message: %s", come_last_error());
    p.heading_mode = COME_HEADING_FIXED;
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), 7.0f, -7.0f}) {
        p.heading = bad;
        expectError(come_job_start(model, &p, &job), COME_ERR_ARG, "heading out of range");
        CHECK(std::strstr(come_last_error(), "heading"), "message: %s", come_last_error());
    }
    float radians = 0.0f;
    expectError(come_clip_heading(nullptr, &radians), COME_ERR_ARG, "come_clip_heading(NULL)");
}

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: abi_features MODEL_DIR\n");
        return 2;
    }
    const std::string modelDir = argv[1];
    // One intra-op thread: exact comparisons need one summation order.
    CHECK(come_set_num_threads(1) == COME_OK, "threads: %s", come_last_error());
    come_model* model = nullptr;
    CHECK(come_model_load(modelDir.c_str(), &model) == COME_OK, "load: %s", come_last_error());
    if (!model) return 1;
    versions();
    paramsSizes(model);
    failureValues(model);
    modelInfo(model, modelDir);
    nearestCaptions(model, modelDir);
    batches(model);
    syncGenerate(model);
    studentSampler(model);
    logCallback(model, modelDir);
    modelLoad(modelDir);
    pollsRacingFree(model);
    trajectoryCopyAndCut(model);
    characterJointMap(model);
    composition(model);
    compositionCpp(modelDir);
    jointTargets(model);
    startHeading(model);
    come_model_free(model);
    if (failures)
        std::fprintf(stderr, "%d check(s) failed\n", failures.load());
    else
        std::printf("abi_features: all checks passed\n");
    return failures ? 1 : 0;
}

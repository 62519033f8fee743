// Clips: 263-dim features and their joint positions.
#include <algorithm>
#include <cstring>
#include <filesystem>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_strings.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/heading.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "come/skeleton/motion_file.hpp"
#include "come/skeleton/npy.hpp"

using namespace come::abi;

namespace {

int64_t copyFloats(const float* src, size_t count, float* dst, int64_t capacity) {
    const int64_t needed = static_cast<int64_t>(count);
    if (dst) {
        if (capacity < needed)
            throw AbiError(COME_ERR_ARG, "capacity " + std::to_string(capacity) + " is below the " +
                                             std::to_string(needed) + " floats needed");
        std::memcpy(dst, src, count * sizeof(float));
    }
    return needed;
}

}  // namespace

extern "C" {

COME_API come_status come_clip_load_features(const char* npy_path, come_clip** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_clip_load_features: out is NULL");
        *out = nullptr;
        const std::string path = checkedString(npy_path, 4096, "npy_path");
        auto clip = std::make_unique<come_clip>();
        try {
            clip->features = come::readFeatureClip(path);
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_IO, e.what());
        }
        if (clip->features.frames < 1 || clip->features.frames > 100000)
            throw AbiError(COME_ERR_ARG, path + ": frame count out of range");
        clip->joints = come::jointsFromFeatures(clip->features);
        *out = HandleRegistry<come_clip>::instance().add(std::move(clip));
        return COME_OK;
    });
}

COME_API come_status come_clip_load(const char* path, const char* joint_map_json_path,
                                    come_clip** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_clip_load: out is NULL");
        *out = nullptr;
        const std::string file = checkedString(path, 4096, "path");
        if (!come::isMotionFilePath(file)) return come_clip_load_features(path, out);
        const std::string map =
            joint_map_json_path ? checkedString(joint_map_json_path, 4096, "joint_map_json_path")
                                : std::string();
        if (!std::filesystem::is_regular_file(file))
            throw AbiError(COME_ERR_IO, file + ": no such file");
        auto clip = std::make_unique<come_clip>();
        try {
            come::MotionFileClip read = come::readMotionFileClip(file, map);
            clip->features = std::move(read.features);
            clip->joints = std::move(read.joints);
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_ARG, e.what());  // readable, but not a usable motion
        }
        *out = HandleRegistry<come_clip>::instance().add(std::move(clip));
        return COME_OK;
    });
}

COME_API int32_t come_clip_frames(const come_clip* clip) {
    return abiCall([&]() -> come_status { return live(clip, "clip")->features.frames; });
}

COME_API float come_clip_fps(const come_clip* clip) {
    try {
        clearLastError();
        return live(clip, "clip")->fps;
    } catch (...) {
        statusForCurrentException();
        return -1.0f;
    }
}

COME_API int64_t come_clip_copy_joints(const come_clip* clip, float* dst, int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto c = live(clip, "clip");
        static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "packed vec3");
        return copyFloats(&c->joints.positions.data()->x, c->joints.positions.size() * 3, dst,
                          capacity);
    });
}

COME_API int64_t come_clip_copy_features(const come_clip* clip, float* dst, int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto c = live(clip, "clip");
        return copyFloats(c->features.values.data(), c->features.values.size(), dst, capacity);
    });
}

COME_API int64_t come_pose_targets(const come_clip* clip, int32_t clip_frame, int32_t frame,
                                   float weight, int32_t space, come_joint_target* dst,
                                   int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto c = live(clip, "clip");
        if (clip_frame < 0 || clip_frame >= c->features.frames)
            throw AbiError(COME_ERR_ARG, "clip_frame " + std::to_string(clip_frame) +
                                             " is outside the clip's frames 0.." +
                                             std::to_string(c->features.frames - 1));
        if (space != COME_SPACE_WORLD && space != COME_SPACE_BODY)
            throw AbiError(COME_ERR_ARG, "space " + std::to_string(space) +
                                             " is not COME_SPACE_WORLD or COME_SPACE_BODY");
        // The frame and the weight are checked with the request that uses them (its clip's
        // length is known there).
        std::vector<come::JointTarget> targets = come::poseTargets(
            c->features, clip_frame, frame, weight,
            space == COME_SPACE_BODY ? come::TargetSpace::kBody : come::TargetSpace::kWorld);
        if (space == COME_SPACE_WORLD)  // where the clip's joints are, not its features
            for (come::JointTarget& t : targets)
                t.position = come::turnedBy(t.position, c->heading);
        const int64_t needed = static_cast<int64_t>(targets.size());
        if (!dst) return needed;
        if (capacity < needed)
            throw AbiError(COME_ERR_ARG, "capacity " + std::to_string(capacity) + " is below the " +
                                             std::to_string(needed) + " targets needed");
        for (size_t i = 0; i < targets.size(); ++i) {
            const come::JointTarget& t = targets[i];
            dst[i] = come_joint_target{t.frame,      t.joint,  t.position.x, t.position.y,
                                       t.position.z, t.weight, space,        t.horizontal ? 1 : 0};
        }
        return needed;
    });
}

COME_API come_status come_clip_heading(const come_clip* clip, float* radians) {
    return abiCall([&]() -> come_status {
        require(radians != nullptr, "come_clip_heading: radians is NULL");
        *radians = live(clip, "clip")->heading;
        return COME_OK;
    });
}

COME_API void come_clip_free(come_clip* clip) {
    abiCall([&]() -> come_status {
        HandleRegistry<come_clip>::instance().remove(clip);
        return COME_OK;
    });
}

}  // extern "C"

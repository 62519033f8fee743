// Characters, retargeting and export.
#include <cmath>
#include <cstring>

#include "abi/abi_guard.hpp"
#include "abi/abi_handles.hpp"
#include "abi/abi_params.hpp"
#include "abi/abi_strings.hpp"
#include "come/skeleton/character.hpp"
#include "come/skeleton/export_clip.hpp"
#include "come/skeleton/joint_map.hpp"
#include "come/skeleton/mannequin.hpp"

struct come_character {
    come::Character character;
    come::JointMap map;
};

struct come_animation {
    come::Animation animation;
};

using namespace come::abi;

namespace {

constexpr size_t kMaxPath = 4096;

come::JointMap mapFor(const come::Skeleton& skeleton, const char* jointMapPath,
                      const std::string& what) {
    // A map file that cannot be read or applied is an I/O error; a skeleton whose bones cannot
    // be recognised is the caller's argument, not a failure inside the library.
    if (jointMapPath) {
        const std::string file = checkedString(jointMapPath, kMaxPath, "joint_map_json_path");
        try {
            return come::readJointMap(file, skeleton);
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_IO, e.what());
        }
    }
    try {
        return come::autoJointMap(skeleton, what);
    } catch (const std::exception& e) {
        throw AbiError(COME_ERR_ARG, e.what());
    }
}

const come_character& defaultCharacter(bool glb) {
    // Built once: the mannequin for GLB (it has a skin), the bare SMPL skeleton for BVH.
    static const come_character mannequin = [] {
        come_character c{come::makeMannequin(), {}};
        c.map = come::autoJointMap(c.character.skeleton, "builtin:mannequin");
        return c;
    }();
    static const come_character smpl = [] {
        come_character c;
        c.character.name = "builtin:smpl";
        c.character.skeleton = come::smplSkeleton();
        c.map = come::autoJointMap(c.character.skeleton, "builtin:smpl");
        return c;
    }();
    return glb ? mannequin : smpl;
}

static_assert(sizeof(come_retarget_params) == COME_RETARGET_PARAMS_V1_SIZE);
constexpr std::initializer_list<uint32_t> kRetargetParamsSizes = {COME_RETARGET_PARAMS_V1_SIZE};

come_retarget_params retargetDefaults() {
    come_retarget_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof(come_retarget_params);
    p.fps = 30;
    return p;
}

come_retarget_params readRetargetParams(const come_retarget_params* given) {
    const come_retarget_params p =
        readParams(given, retargetDefaults(), kRetargetParamsSizes, "params");
    if (p.fps != 20 && p.fps != 30 && p.fps != 60)
        throw AbiError(COME_ERR_ARG, "params.fps must be 20, 30 or 60");
    return p;
}

come::Animation retargetClip(const come_clip& clip, const come_character& target,
                             const come_retarget_params& p) {
    come::ExportRequest request;
    request.fps = static_cast<float>(p.fps);
    request.inPlace = p.in_place != 0;
    request.footLock = p.foot_lock != 0;
    return come::retargetForExport(target.character.skeleton, target.map, clip.joints,
                                   &clip.features, request)
        .animation;
}

}  // namespace

extern "C" {

COME_API come_retarget_params_v1 come_retarget_default_params(void) {
    return retargetDefaults();
}

COME_API come_status come_retarget_params_init(come_retarget_params* params, uint32_t size) {
    return abiCall([&]() -> come_status {
        initParams(params, size, retargetDefaults(), kRetargetParamsSizes,
                   "come_retarget_params_init");
        return COME_OK;
    });
}

COME_API come_status come_character_load(const char* path, const char* joint_map_json_path,
                                         come_character** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_character_load: out is NULL");
        *out = nullptr;
        const std::string file = checkedString(path, kMaxPath, "path");
        auto c = std::make_unique<come_character>();
        try {
            c->character = come::resolveCharacter(file);
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_IO, e.what());
        }
        c->map = mapFor(c->character.skeleton, joint_map_json_path, file);
        *out = HandleRegistry<come_character>::instance().add(std::move(c));
        return COME_OK;
    });
}

COME_API come_status come_character_create(int32_t bone_count, const char* const* bone_names,
                                           const int32_t* parents, const float* rest_local_trs,
                                           const char* joint_map_json_path, come_character** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_character_create: out is NULL");
        *out = nullptr;
        require(bone_count >= 1 && bone_count <= 1024, "bone_count must be in [1, 1024]");
        require(bone_names && parents && rest_local_trs, "bone arrays must not be NULL");
        auto c = std::make_unique<come_character>();
        c->character.name = "engine skeleton";
        for (int32_t i = 0; i < bone_count; ++i) {
            come::Bone bone;
            bone.name = checkedString(bone_names[i], 256, "bone_names[i]");
            bone.parent = parents[i];
            const float* t = rest_local_trs + 10 * static_cast<size_t>(i);
            for (int k = 0; k < 10; ++k)
                require(std::isfinite(t[k]),
                        "rest_local_trs of bone " + std::to_string(i) + " is not finite");
            bone.translation = {t[0], t[1], t[2]};
            // glm normalises a zero quaternion to the identity; it is the caller's mistake.
            const glm::quat q(t[6], t[3], t[4], t[5]);
            require(glm::length(q) > 1e-6f,
                    "rest_local_trs of bone " + std::to_string(i) + ": zero rotation quaternion");
            bone.rotation = glm::normalize(q);
            bone.scale = {t[7], t[8], t[9]};
            c->character.skeleton.bones.push_back(std::move(bone));
        }
        try {
            come::validateCharacter(c->character, "engine skeleton");
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_ARG, e.what());
        }
        // Bind matrices from the rest pose, as loaders do for bones without a mesh.
        const auto globals = c->character.skeleton.restGlobals();
        for (size_t i = 0; i < globals.size(); ++i)
            c->character.skeleton.bones[i].inverseBind = glm::inverse(globals[i]);
        c->map = mapFor(c->character.skeleton, joint_map_json_path, "engine skeleton");
        *out = HandleRegistry<come_character>::instance().add(std::move(c));
        return COME_OK;
    });
}

COME_API int32_t come_character_bone_count(const come_character* character) {
    return abiCall([&]() -> come_status {
        return static_cast<int32_t>(live(character, "character")->character.skeleton.bones.size());
    });
}

COME_API int64_t come_character_joint_map(const come_character* character, char* dst,
                                          int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto held = live(character, "character");
        return copyString(come::jointMapToJson(held->map, held->character.skeleton), dst, capacity);
    });
}

COME_API int64_t come_character_bone_name(const come_character* character, int32_t bone, char* dst,
                                          int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto held = live(character, "character");
        const auto& bones = held->character.skeleton.bones;
        require(bone >= 0 && bone < static_cast<int32_t>(bones.size()),
                "bone " + std::to_string(bone) + " is out of range [0, " +
                    std::to_string(bones.size()) + ")");
        return copyString(bones[static_cast<size_t>(bone)].name, dst, capacity);
    });
}

COME_API void come_character_free(come_character* character) {
    abiCall([&]() -> come_status {
        HandleRegistry<come_character>::instance().remove(character);
        return COME_OK;
    });
}

COME_API come_status come_clip_retarget(const come_clip* clip, const come_character* character,
                                        const come_retarget_params* params, come_animation** out) {
    return abiCall([&]() -> come_status {
        require(out != nullptr, "come_clip_retarget: out is NULL");
        *out = nullptr;
        const auto c = live(clip, "clip");
        const auto chosen = character ? live(character, "character") : nullptr;
        const come_character& target = chosen ? *chosen : defaultCharacter(true);
        const come_retarget_params p = readRetargetParams(params);
        auto animation = std::make_unique<come_animation>();
        animation->animation = retargetClip(*c, target, p);
        *out = HandleRegistry<come_animation>::instance().add(std::move(animation));
        return COME_OK;
    });
}

COME_API int32_t come_animation_frames(const come_animation* animation) {
    return abiCall([&]() -> come_status { return live(animation, "animation")->animation.frames; });
}

COME_API float come_animation_fps(const come_animation* animation) {
    try {
        clearLastError();
        return live(animation, "animation")->animation.fps;
    } catch (...) {
        statusForCurrentException();
        return -1.0f;
    }
}

COME_API int32_t come_animation_bone_count(const come_animation* animation) {
    return abiCall([&]() -> come_status { return live(animation, "animation")->animation.bones; });
}

COME_API int64_t come_animation_copy_rotations(const come_animation* animation, float* dst,
                                               int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto held = live(animation, "animation");
        const auto& a = held->animation;
        const int64_t needed = static_cast<int64_t>(a.rotations.size()) * 4;
        if (dst) {
            require(capacity >= needed, "capacity is below the floats needed");
            for (size_t i = 0; i < a.rotations.size(); ++i) {
                dst[4 * i + 0] = a.rotations[i].x;
                dst[4 * i + 1] = a.rotations[i].y;
                dst[4 * i + 2] = a.rotations[i].z;
                dst[4 * i + 3] = a.rotations[i].w;
            }
        }
        return needed;
    });
}

COME_API int64_t come_animation_copy_root_translation(const come_animation* animation, float* dst,
                                                      int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto held = live(animation, "animation");
        const auto& a = held->animation;
        const int64_t needed = static_cast<int64_t>(a.frames) * 3;
        if (dst) {
            require(capacity >= needed, "capacity is below the floats needed");
            for (int f = 0; f < a.frames; ++f) {
                const glm::vec3 t =
                    a.rootTrack.empty() ? a.translation(f, 0) : a.rootTrack[static_cast<size_t>(f)];
                dst[3 * f + 0] = t.x;
                dst[3 * f + 1] = t.y;
                dst[3 * f + 2] = t.z;
            }
        }
        return needed;
    });
}

COME_API int64_t come_animation_copy_translations(const come_animation* animation, float* dst,
                                                  int64_t capacity) {
    return abiCount([&]() -> int64_t {
        const auto held = live(animation, "animation");
        const auto& a = held->animation;
        const int64_t needed = static_cast<int64_t>(a.translations.size()) * 3;
        if (dst) {
            require(capacity >= needed, "capacity is below the floats needed");
            for (size_t i = 0; i < a.translations.size(); ++i) {
                dst[3 * i + 0] = a.translations[i].x;
                dst[3 * i + 1] = a.translations[i].y;
                dst[3 * i + 2] = a.translations[i].z;
            }
        }
        return needed;
    });
}

COME_API void come_animation_free(come_animation* animation) {
    abiCall([&]() -> come_status {
        HandleRegistry<come_animation>::instance().remove(animation);
        return COME_OK;
    });
}

COME_API come_status come_clip_export(const come_clip* clip, const come_character* character,
                                      const come_retarget_params* params, const char* path) {
    return abiCall([&]() -> come_status {
        const auto c = live(clip, "clip");
        const std::string out = checkedString(path, kMaxPath, "path");
        const auto format = come::exportFormatOf(out);
        if (!format) throw AbiError(COME_ERR_ARG, out + ": the path must end in .glb or .bvh");
        const come_retarget_params p = readRetargetParams(params);
        const auto chosen = character ? live(character, "character") : nullptr;
        const come_character& target =
            chosen ? *chosen : defaultCharacter(*format == come::ExportFormat::kGlb);
        const come::Animation animation = retargetClip(*c, target, p);
        try {
            come::writeExportedAnimation(out, target.character, animation);
        } catch (const std::exception& e) {
            throw AbiError(COME_ERR_IO, e.what());
        }
        return COME_OK;
    });
}

}  // extern "C"

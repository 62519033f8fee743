/* come.h as libcome 0.1 (ABI 1) shipped it, frozen: abi_host.c is built against it, as an engine
 * binary built before the appended functions and fields was, and must keep working with the
 * current library. Never edit it; add checks of new behaviour to abi_soak.cpp. */
/*
 * come.h: the C ABI of libcome, the COME text-to-motion engine plugin.
 *
 * This is the only header an engine needs (Unity P/Invoke, Unreal third-party module, Godot
 * GDExtension). Rules that keep it stable:
 *   - opaque handles; the creator frees what it creates (come_*_free);
 *   - parameter structs are filled by come_*_default_params() and carry struct_size: fields are only
 *     ever appended, and the library reads only the fields the caller's struct_size covers;
 *   - fixed-size C types only (no bool, no enums in structs);
 *   - every function returns a status (or a documented sentinel) and sets a thread-local message
 *     (come_last_error); no C++ exception, abort or LibTorch error ever crosses this boundary;
 *   - bulk data is copied into caller buffers after a size query.
 *
 * Threads: a come_model is immutable after loading and may be shared by any number of concurrent
 * jobs. A come_job is driven from any thread; come_job_cancel and come_job_progress never block.
 * From a job's own progress callback, come_job_wait and come_job_free on that job are refused
 * (COME_ERR_ARG, come_last_error): the job cannot wait for or join itself. Two jobs whose
 * callbacks wait for or free each other deadlock, as two threads joining each other would: wait
 * for and free other jobs outside progress callbacks.
 *
 * Units: metres, seconds, Y up, HumanML3D's 22-joint skeleton at 20 frames per second unless a
 * function says otherwise.
 */
#ifndef COME_COME_H
#define COME_COME_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#if defined(COME_BUILDING_LIBRARY)
#define COME_API __declspec(dllexport)
#else
#define COME_API __declspec(dllimport)
#endif
#else
#define COME_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped on any incompatible change; new functions and appended struct fields do not bump it. */
#define COME_ABI_VERSION 1

typedef struct come_model come_model; /* loaded weights: read-only, shareable across threads */
typedef struct come_job come_job;     /* one generation: owns all mutable state */
typedef struct come_clip come_clip;   /* a motion clip: features and joints (from a job or a file) */
typedef struct come_character come_character; /* a target skeleton (and skin) to retarget onto */
typedef struct come_animation come_animation; /* a clip retargeted onto a character */

typedef int32_t come_status;
#define COME_OK 0
#define COME_PENDING 1             /* come_job_wait: the job is still running */
#define COME_ERR_ARG (-1)          /* a parameter is invalid (null, NaN, out of range, bad size) */
#define COME_ERR_IO (-2)           /* a file could not be read or written */
#define COME_ERR_MODEL (-3)        /* the model directory is missing, malformed or incompatible */
#define COME_ERR_CANCELLED (-4)    /* the job was cancelled */
#define COME_ERR_INTERNAL (-5)     /* an unexpected failure inside the library */
#define COME_ERR_UNSUPPORTED (-6)  /* the request needs something the model lacks (e.g. ControlNet) */

/* Trajectory mask values (come_generate_params.trajectory_mask). */
#define COME_TRAJECTORY_FREE 0
#define COME_TRAJECTORY_EXACT 1
#define COME_TRAJECTORY_GUIDE 2

/* Samplers (come_generate_params.sampler). */
#define COME_SAMPLER_DPMPP_SDE 0 /* DPM-Solver++ 2nd order SDE, Karras sigmas (the paper's) */
#define COME_SAMPLER_DPMPP_ODE 1 /* DPM-Solver++ 2nd order (2M), Karras sigmas: the default */
#define COME_SAMPLER_DDIM 2
#define COME_SAMPLER_DDPM 3

/* Progress callback, called on the job's worker thread after each diffusion step.
 * Return 0 to cancel the job, non-zero to continue. */
typedef int32_t (*come_progress_fn)(int32_t step, int32_t steps, void* user_data);

typedef struct come_generate_params {
    uint32_t struct_size;  /* sizeof(come_generate_params) of the caller's header */
    const char* prompt;    /* UTF-8, copied at come_job_start */
    float seconds;         /* clip length, 2.0 .. 9.8 (rounded to whole latent steps) */
    float cfg_scale;       /* classifier-free guidance scale, 0 .. 20 (default 2.5) */
    int32_t steps;         /* diffusion steps, 1 .. 1000 (default 10) */
    int32_t sampler;       /* COME_SAMPLER_* */
    uint64_t seed;         /* same seed, same parameters, same model: same clip */
    /* Optional pelvis trajectory for COME-ControlNet: trajectory_frames frames at 20 fps of
     * x, y, z in the clip's global frame (metres); trajectory_mask[i] != 0 marks frame i as
     * constrained: COME_TRAJECTORY_GUIDE frames only steer the ControlNet; every other non-zero
     * value (COME_TRAJECTORY_EXACT) is also met exactly in x and z (the root is moved over the
     * ground onto it after decoding; heights stay the motion's own, frame 0 stays at the
     * origin). NULL / 0 frames: no control. */
    const float* trajectory_xyz;
    const uint8_t* trajectory_mask;
    int32_t trajectory_frames;
    float control_scale; /* default 1.0 */
    come_progress_fn progress;
    void* user_data;
} come_generate_params;

typedef struct come_retarget_params {
    uint32_t struct_size;
    int32_t fps;       /* 20, 30 or 60 (resampled with quaternion interpolation) */
    int32_t in_place;  /* non-zero: root XZ removed from the root bone, kept as the root track */
    int32_t foot_lock; /* non-zero: planted feet stay put (two-bone IK), blended in and out */
} come_retarget_params;

/* Library */
COME_API uint32_t come_abi_version(void);
COME_API const char* come_version_string(void);
/* Sets LibTorch's intra-op thread count; only the first call before any model load takes effect.
 * threads <= 0 means the number of cores. */
COME_API come_status come_set_num_threads(int32_t threads);
/* The calling thread's message for its last failed call; valid until its next call. Never NULL. */
COME_API const char* come_last_error(void);

/* Models */
COME_API come_status come_model_load(const char* model_dir, come_model** out);
COME_API void come_model_free(come_model* model);
COME_API int32_t come_model_has_controlnet(const come_model* model);
/* Copies the words of `prompt` the model's text encoder does not know, space separated, into
 * dst (NUL terminated, truncated to capacity). Returns the bytes needed including the NUL, or a
 * negative come_status. */
COME_API int64_t come_model_unknown_words(const come_model* model, const char* prompt, char* dst,
                                          int64_t capacity);

/* Generation jobs */
COME_API come_generate_params come_generate_default_params(void);
COME_API come_status come_job_start(come_model* model, const come_generate_params* params,
                                    come_job** out);
COME_API float come_job_progress(const come_job* job); /* 0 .. 1; any thread, never blocks */
COME_API void come_job_cancel(come_job* job);          /* any thread, never blocks */
/* Waits up to timeout_ms (negative: forever). COME_OK when done, COME_PENDING on timeout, or
 * the job's error (COME_ERR_CANCELLED, ...). */
COME_API come_status come_job_wait(come_job* job, int32_t timeout_ms);
/* The finished job's clip, owned by the caller (free with come_clip_free). */
COME_API come_status come_job_take_clip(come_job* job, come_clip** out);
COME_API void come_job_free(come_job* job); /* cancels and joins */

/* Clips */
COME_API come_status come_clip_load_features(const char* npy_path, come_clip** out);
COME_API int32_t come_clip_frames(const come_clip* clip);
COME_API float come_clip_fps(const come_clip* clip);
/* Copies frames x 22 x 3 joint positions; returns the floats needed, or a negative status. */
COME_API int64_t come_clip_copy_joints(const come_clip* clip, float* dst, int64_t capacity);
/* Copies frames x 263 HumanML3D features; returns the floats needed, or a negative status. */
COME_API int64_t come_clip_copy_features(const come_clip* clip, float* dst, int64_t capacity);
COME_API void come_clip_free(come_clip* clip);

/* Characters: from a file (.glb, .gltf, .fbx, .dae; bones mapped automatically for SMPL, Mixamo,
 * Unreal mannequin and Bandai namings, or by a JSON map), or from the engine's own skeleton:
 * bone names, parent indices (-1 for roots, parents before children) and rest local transforms
 * as translation xyz + rotation quaternion xyzw + scale xyz (10 floats per bone). */
COME_API come_status come_character_load(const char* path, const char* joint_map_json_path,
                                         come_character** out);
COME_API come_status come_character_create(int32_t bone_count, const char* const* bone_names,
                                           const int32_t* parents, const float* rest_local_trs,
                                           const char* joint_map_json_path, come_character** out);
COME_API int32_t come_character_bone_count(const come_character* character);
COME_API void come_character_free(come_character* character);

/* Retargeting */
COME_API come_retarget_params come_retarget_default_params(void);
/* character NULL: the built-in mannequin on HumanML3D's skeleton. */
COME_API come_status come_clip_retarget(const come_clip* clip, const come_character* character,
                                        const come_retarget_params* params, come_animation** out);
COME_API int32_t come_animation_frames(const come_animation* animation);
COME_API float come_animation_fps(const come_animation* animation);
COME_API int32_t come_animation_bone_count(const come_animation* animation);
/* frames x bones x 4 local rotations (x, y, z, w); returns the floats needed. */
COME_API int64_t come_animation_copy_rotations(const come_animation* animation, float* dst,
                                               int64_t capacity);
/* frames x 3 root translations (the root bone's, or the separate root track when in place). */
COME_API int64_t come_animation_copy_root_translation(const come_animation* animation, float* dst,
                                                      int64_t capacity);
COME_API void come_animation_free(come_animation* animation);

/* Export: .glb (skinned character with the animation) or .bvh (the character's hierarchy, or the
 * SMPL skeleton when character is NULL), chosen by the path's extension; written atomically. */
COME_API come_status come_clip_export(const come_clip* clip, const come_character* character,
                                      const come_retarget_params* params, const char* path);

#ifdef __cplusplus
}
#endif

#endif /* COME_COME_H */

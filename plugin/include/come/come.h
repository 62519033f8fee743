/*
 * come.h: the C ABI of libcome, the COME text-to-motion engine plugin.
 *
 * This is the only header an engine needs (Unity P/Invoke, Unreal third-party module, Godot
 * GDExtension). Rules that keep it stable:
 *   - opaque handles; the creator frees what it creates (come_*_free);
 *   - parameter structs carry struct_size: fields are only ever appended, and the library reads
 *     only the fields the caller's struct_size covers (the others keep their defaults). Fill a
 *     struct with come_*_params_init(&p, sizeof p): it writes exactly the bytes the caller's
 *     header knows. The by-value come_*_default_params() return the version-1 layout, forever;
 *   - fixed-size C types only (no bool, no enums in structs), padding as explicit fields; the
 *     layouts below are those of 64-bit platforms (the only ones libcome is built for);
 *   - every function returns a status or a documented failure value and sets a thread-local
 *     message (come_last_error); no C++ exception, abort or LibTorch error ever crosses this
 *     boundary;
 *   - bulk data and strings are copied into caller buffers after a size query;
 *   - functions are only appended: a binary built against an older come.h keeps working.
 *
 * Threads: a come_model is immutable after loading and may be shared by any number of concurrent
 * jobs. Every function may be called from any thread. A handle may be freed while other threads
 * are inside calls on it: those calls finish on the live object (the library holds it for the
 * length of each call), later calls are refused with COME_ERR_ARG. Never use a handle after its
 * free returned, though: once its memory is reused, a new handle may have the same address.
 * come_job_cancel and come_job_progress never block. From a job's own progress callback,
 * come_job_wait and come_job_free on that job are refused (COME_ERR_ARG, come_last_error): the
 * job cannot wait for or join itself. Two jobs whose callbacks wait for or free each other
 * deadlock, as two threads joining each other would: wait for and free other jobs outside
 * progress callbacks.
 *
 * Lifetimes:
 *   - come_model_free while jobs of that model run is safe: each job keeps the weights it needs
 *     until it is freed;
 *   - come_job_start copies everything params points to (prompts, trajectory arrays): the caller
 *     may free them when it returns. user_data is not copied: it must stay valid until
 *     come_job_free returns;
 *   - come_job_free cancels the job and blocks until its worker has stopped. The worker checks
 *     for cancellation between diffusion steps, so the worst case is one step, or the text
 *     encoding before the first step, or the decoding after the last. For the default model at
 *     9.8 s on one thread of a 2-core x86-64 CPU: a step took up to 33 ms, the encoding 7 ms,
 *     the decoding 3 ms (a batch of 8 clips: 233 ms a step); a step grows with the clip's
 *     length and the batch. After come_job_free returns the progress callback is never called
 *     again;
 *   - a clip taken from a job is the caller's and outlives the job.
 *
 * Units: metres, seconds, Y up, HumanML3D's 22-joint skeleton at 20 frames per second unless a
 * function says otherwise. Strings are UTF-8, NUL terminated.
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

/* The one version of libcome: the ABI version is its major number and the shared library's
 * SOVERSION; the minor number grows with every appended function or field. */
#define COME_ABI_VERSION 1 /* bumped only on an incompatible change */
#define COME_VERSION_MAJOR COME_ABI_VERSION
#define COME_VERSION_MINOR 8
#define COME_VERSION_PATCH 0

typedef struct come_model come_model; /* loaded weights: read-only, shareable across threads */
typedef struct come_job come_job;     /* one generation: owns all mutable state */
typedef struct come_clip come_clip; /* a motion clip: features and joints (from a job or a file) */
typedef struct come_character come_character; /* a target skeleton (and skin) to retarget onto */
typedef struct come_animation come_animation; /* a clip retargeted onto a character */

typedef int32_t come_status;
#define COME_OK 0
#define COME_PENDING 1            /* come_job_wait: the job is still running */
#define COME_ERR_ARG (-1)         /* a parameter is invalid (null, NaN, out of range, bad size) */
#define COME_ERR_IO (-2)          /* a file could not be read or written */
#define COME_ERR_MODEL (-3)       /* the model directory is missing, malformed or incompatible */
#define COME_ERR_CANCELLED (-4)   /* the job (or model load) was cancelled */
#define COME_ERR_INTERNAL (-5)    /* an unexpected failure inside the library */
#define COME_ERR_UNSUPPORTED (-6) /* the request needs something the model or build lacks */

/* Trajectory mask values (come_generate_params.trajectory_mask). */
#define COME_TRAJECTORY_FREE 0
#define COME_TRAJECTORY_EXACT 1
#define COME_TRAJECTORY_GUIDE 2

/* Start headings (come_generate_params.heading_mode, since 1.8). */
#define COME_HEADING_AUTO 0  /* along the trajectory's start (see come_generate_params) */
#define COME_HEADING_FIXED 1 /* come_generate_params.heading */

/* Samplers (come_generate_params.sampler). */
#define COME_SAMPLER_DPMPP_SDE 0 /* DPM-Solver++ 2nd order SDE, Karras sigmas (the paper's) */
#define COME_SAMPLER_DPMPP_ODE 1 /* DPM-Solver++ 2nd order (2M), Karras sigmas: the default */
#define COME_SAMPLER_DDIM 2
#define COME_SAMPLER_DDPM 3
/* Since 1.6: the model's consistency-distilled student, 1 to a few steps (come_model_student);
 * COME_ERR_UNSUPPORTED for a model without one. */
#define COME_SAMPLER_LCM 4

/* Log levels (come_set_log_callback). */
#define COME_LOG_DEBUG 0   /* nothing logs at this level yet */
#define COME_LOG_INFO 1    /* model loads, finished generations, cancellations */
#define COME_LOG_WARNING 2 /* refused arguments, unknown words, LibTorch's warnings */
#define COME_LOG_ERROR 3   /* failed loads, I/O errors, internal errors */

/* Progress callback, called on the job's worker thread before the first diffusion step (step 0)
 * and after each one (or on the calling thread, for come_generate). Return 0 to cancel the job,
 * non-zero to continue. */
typedef int32_t (*come_progress_fn)(int32_t step, int32_t steps, void* user_data);

/* Model-load progress, called on the loading thread after each part of the model is loaded
 * (done of total). Return 0 to abort the load (COME_ERR_CANCELLED), non-zero to continue. */
typedef int32_t (*come_load_progress_fn)(int32_t done, int32_t total, void* user_data);

/* Log callback: see come_set_log_callback. */
typedef void (*come_log_fn)(int32_t level, const char* message, void* user_data);

/* Published sizes of each parameter struct (64-bit). A caller's struct_size must be one of its
 * struct's sizes up to this header's. */
#define COME_GENERATE_PARAMS_V1_SIZE 80u
#define COME_GENERATE_PARAMS_V2_SIZE 96u  /* + prompts, prompt_count, samples_per_prompt */
#define COME_GENERATE_PARAMS_V3_SIZE 120u /* + targets, target_count, guidance, pin_feet (1.5) */
#define COME_GENERATE_PARAMS_V4_SIZE 128u /* + heading_mode, heading (1.8) */
#define COME_RETARGET_PARAMS_V1_SIZE 16u
#define COME_MODEL_LOAD_PARAMS_V1_SIZE 32u
#define COME_MODEL_LOAD_PARAMS_V2_SIZE 48u /* + precision, threads */
#define COME_COMPOSE_PARAMS_V1_SIZE 96u    /* since 1.4 */
#define COME_COMPOSE_PARAMS_V2_SIZE 120u   /* + targets, target_count, guidance, pin_feet (1.7) */
#define COME_TIMELINE_SEGMENT_SIZE 24u     /* since 1.4; arrays of it are not versioned */
#define COME_JOINT_TARGET_SIZE 32u         /* since 1.5; arrays of it are not versioned */

/* Joint target spaces (come_joint_target.space, since 1.5). */
#define COME_SPACE_WORLD 0 /* the clip's global frame (frame 0's pelvis over the origin, +Z) */
/* The body's own frame at the target's frame: x and z from the pelvis over the ground in its
 * heading (+Z forward), y the height above the floor; a pose keyed so is struck wherever the
 * body is then. */
#define COME_SPACE_BODY 1

/* A joint at a position at a frame (since 1.5): an end-effector target (a wrist or a foot), a
 * pelvis waypoint, or, 22 of them at one frame, a full-body keyframe pose (come_pose_targets).
 * Generation meets them by sampling-time guidance; any model takes them. */
typedef struct come_joint_target {
    int32_t frame;      /* 0 .. the clip's frames - 1, at 20 fps */
    int32_t joint;      /* 0 .. 21 in HumanML3D's order (come_model_joint_name) */
    float x, y, z;      /* metres, in `space` */
    float weight;       /* (0, 100]; a trajectory frame weighs 1 */
    int32_t space;      /* COME_SPACE_* */
    int32_t horizontal; /* non-zero: only x and z count (the height stays the motion's own) */
} come_joint_target;

typedef struct come_generate_params {
    uint32_t struct_size; /* the caller's sizeof(come_generate_params) */
    uint32_t reserved0;   /* padding: ignored */
    const char* prompt;   /* the prompt (when prompt_count is 0) */
    float seconds;        /* clip length, 2.0 .. 9.8 (rounded to whole latent steps) */
    float cfg_scale;      /* classifier-free guidance scale, 0 .. 20 (default 2.5) */
    int32_t steps;        /* diffusion steps, 1 .. 1000 (default 10) */
    int32_t sampler;      /* COME_SAMPLER_* */
    uint64_t seed;        /* same seed, same parameters, same model: same clips */
    /* Optional pelvis trajectory for COME-ControlNet: trajectory_frames (1 .. 196) frames at 20
     * fps of x, y, z in the clip's global frame (metres); trajectory_mask[i] != 0 marks frame i
     * as constrained: COME_TRAJECTORY_GUIDE frames only steer the ControlNet; every other
     * non-zero value (COME_TRAJECTORY_EXACT) is also met exactly in x and z (the root is moved
     * over the ground onto it after decoding; heights stay the motion's own, frame 0 stays at
     * the origin). A trajectory longer than the clip is cut: frames past the clip's end are
     * ignored; frames a shorter one does not reach are free. NULL / 0 frames: no control. A
     * model without ControlNet refuses a trajectory (COME_ERR_UNSUPPORTED). */
    const float* trajectory_xyz;
    const uint8_t* trajectory_mask;
    int32_t trajectory_frames;
    float control_scale; /* 0 .. 10, default 1.0 */
    come_progress_fn progress;
    void* user_data;
    /* ---- version 1 ends here (COME_GENERATE_PARAMS_V1_SIZE) ---- */
    /* A batch: prompt_count (>= 1) prompts, each sampled samples_per_prompt times with the one
     * seed (prompt_count x samples_per_prompt clips, at most come_model_max_clips_per_job);
     * prompt is then ignored. prompt_count 0: the one prompt above. */
    const char* const* prompts;
    int32_t prompt_count;
    int32_t samples_per_prompt; /* default 1 */
    /* ---- version 2 ends here (COME_GENERATE_PARAMS_V2_SIZE) ---- */
    /* Optional joint targets (since 1.5): target_count (0 .. 8192) of them, copied at the call;
     * frames past the clip's end are refused (COME_ERR_ARG). */
    const come_joint_target* targets;
    int32_t target_count;
    /* Sampling-time guidance towards the trajectory and the targets: each step's predicted
     * clean motion is decoded and moved down its distance to them. 0 .. 2, default 1; 0: off
     * (the ControlNet and the root path fit alone). */
    float guidance;
    /* Non-zero (the default): planted feet (the clip's foot contacts) are held in place with
     * two-bone IK, blended in and out, after guidance and the fit; 0: left as generated. */
    int32_t pin_feet;
    uint32_t reserved1; /* padding: ignored */
    /* ---- version 3 ends here (COME_GENERATE_PARAMS_V3_SIZE) ---- */
    /* The start heading (since 1.8): which way the clip faces at frame 0. COME_HEADING_AUTO (the
     * default): the prompt's own motion lined up with a drawn trajectory where it first passes
     * 1 m from the origin within 2 s, so a walk starts facing along the path and a backwards walk
     * with its back to it; +Z for scattered keyframes, end points and no trajectory.
     * COME_HEADING_FIXED: `heading`, radians about +Y (0 faces +Z, pi/2 faces +X), within one
     * turn either way. The request is met as given; the clip's joints (come_clip_copy_joints,
     * retargeting, export) are turned by the heading, its features stay in the clip's own frame
     * (facing +Z at frame 0): come_clip_heading says by how much. A version-3 or older struct
     * gets COME_HEADING_FIXED with heading 0 (every clip starts facing +Z, as before 1.8). */
    int32_t heading_mode;
    float heading;
} come_generate_params;

/* The version-1 layout of come_generate_params, which come_generate_default_params returns by
 * value (a by-value return cannot grow: the caller's header sized the buffer). */
typedef struct come_generate_params_v1 {
    uint32_t struct_size;
    uint32_t reserved0;
    const char* prompt;
    float seconds;
    float cfg_scale;
    int32_t steps;
    int32_t sampler;
    uint64_t seed;
    const float* trajectory_xyz;
    const uint8_t* trajectory_mask;
    int32_t trajectory_frames;
    float control_scale;
    come_progress_fn progress;
    void* user_data;
} come_generate_params_v1;

typedef struct come_retarget_params {
    uint32_t struct_size;
    int32_t fps;       /* 20, 30 or 60 (resampled with quaternion interpolation) */
    int32_t in_place;  /* non-zero: root XZ removed from the root bone, kept as the root track */
    int32_t foot_lock; /* non-zero: planted feet stay put (two-bone IK), blended in and out */
} come_retarget_params;
/* Its version-1 layout (today the same struct). */
typedef come_retarget_params come_retarget_params_v1;

typedef struct come_model_load_params {
    uint32_t struct_size;
    uint32_t reserved0; /* padding: ignored */
    /* NULL, "" or "auto" (the first CUDA device when this build has CUDA and the machine a GPU,
     * else the CPU), "cpu", "cuda" or "cuda:N". A device this build or machine lacks is
     * COME_ERR_UNSUPPORTED (come_cuda_device_count says what there is). */
    const char* device;
    come_load_progress_fn progress; /* NULL: none */
    void* user_data;                /* for progress; valid until the load returns */
    /* ---- version 1 ends here (COME_MODEL_LOAD_PARAMS_V1_SIZE) ---- */
    /* The diffusion networks' precision: NULL, "" or "float32" (the default), "float16" (CUDA
     * only) or "bfloat16". The decoder always runs in float32. */
    const char* precision;
    /* LibTorch's intra-op CPU threads: 0 leaves the count as it is; > 0 sets it as
     * come_set_num_threads(threads) does (only the first setting in a process takes effect). */
    int32_t threads;
    uint32_t reserved1; /* padding: ignored */
} come_model_load_params;
/* Its version-1 layout. */
typedef struct come_model_load_params_v1 {
    uint32_t struct_size;
    uint32_t reserved0;
    const char* device;
    come_load_progress_fn progress;
    void* user_data;
} come_model_load_params_v1;

/* Composition (since 1.4): one clip of up to 60 s made in one denoising pass, from prompts over
 * a timeline or around frames that are kept exactly (a clip continued, the motion between two
 * clips, a span of a clip made anew). Kept frames come out bit for bit; the made ones join them
 * with continuous position and velocity. */
typedef struct come_timeline_segment {
    const char* prompt;
    /* Seconds at 20 fps: the first segment starts at 0, each next one where the previous ends;
     * each lasts at least 1 s; the last one ends the clip, at most 60 s. */
    float start_seconds;
    float end_seconds;
    float cfg_scale;    /* < 0: the params' cfg_scale */
    uint32_t reserved0; /* padding: ignored */
} come_timeline_segment;

typedef struct come_compose_params {
    uint32_t struct_size; /* the caller's sizeof(come_compose_params) */
    uint32_t reserved0;   /* padding: ignored */
    const char* prompt;   /* extend, in-between, span: what the made frames show */
    float seconds;        /* extend, in-between: the length made, > 0 (the clip stays <= 60 s) */
    float cfg_scale;      /* 0 .. 20, default 2.5 */
    int32_t steps;        /* 1 .. 1000, default 10 */
    int32_t sampler;      /* COME_SAMPLER_* */
    uint64_t seed;
    const come_timeline_segment* segments; /* come_timeline_start: segment_count (1 .. 64) */
    int32_t segment_count;
    uint32_t reserved1; /* padding: ignored */
    come_progress_fn progress;
    void* user_data;
    /* come_timeline_start only (optional): a pelvis path over the clip, as in
     * come_generate_params (1 .. the clip's frames at 20 fps; mask != 0 constrains a frame, and
     * every value but COME_TRAJECTORY_GUIDE is met exactly in x and z by the root path fit;
     * since 1.7 guidance steers the motion towards it first; the ControlNet does not steer a
     * composition). NULL / 0 frames: none. */
    const float* trajectory_xyz;
    const uint8_t* trajectory_mask;
    int32_t trajectory_frames;
    uint32_t reserved2; /* padding: ignored */
    /* ---- version 1 ends here (COME_COMPOSE_PARAMS_V1_SIZE) ---- */
    /* come_timeline_start only (since 1.7), as in come_generate_params: joint targets (frames
     * of the composed clip; 0 .. 8192, copied at the call), sampling-time guidance towards them
     * and the trajectory (0 .. 2, default 1; 0: off), and planted feet held after the fit
     * (non-zero, the default). Kept-frame requests (extend, in-between, span) take no targets
     * and are not pinned: their kept frames come out exactly. A version-1 caller gets the
     * defaults: guidance 1, feet pinned. */
    const come_joint_target* targets;
    int32_t target_count;
    float guidance;
    int32_t pin_feet;
    uint32_t reserved3; /* padding: ignored */
} come_compose_params;

/* Library */
COME_API uint32_t come_abi_version(void); /* COME_ABI_VERSION of the library */
/* "come MAJOR.MINOR.PATCH"; a static string, never freed. */
COME_API const char* come_version_string(void);
/* Sets LibTorch's intra-op thread count; only the first call before any model load takes effect.
 * threads <= 0 means the number of cores. */
COME_API come_status come_set_num_threads(int32_t threads);
/* The calling thread's message for its last failed call; valid until its next call. Never NULL. */
COME_API const char* come_last_error(void);

/* Models */
COME_API come_status come_model_load(const char* model_dir, come_model** out);
COME_API void come_model_free(come_model* model);
/* 1 with a ControlNet (trajectories), 0 without, COME_ERR_ARG (negative) for a bad handle. */
COME_API int32_t come_model_has_controlnet(const come_model* model);
/* Copies the words of `prompt` the model's text encoder does not know, space separated, into
 * dst (NUL terminated, truncated to capacity). Returns the bytes needed including the NUL, or a
 * negative come_status. */
COME_API int64_t come_model_unknown_words(const come_model* model, const char* prompt, char* dst,
                                          int64_t capacity);

/* Generation jobs */
/* The defaults in the version-1 layout (struct_size COME_GENERATE_PARAMS_V1_SIZE). */
COME_API come_generate_params_v1 come_generate_default_params(void);
COME_API come_status come_job_start(come_model* model, const come_generate_params* params,
                                    come_job** out);
/* 0 .. 1; any thread, never blocks. -1.0f for a bad handle. */
COME_API float come_job_progress(const come_job* job);
COME_API void come_job_cancel(come_job* job); /* any thread, never blocks */
/* Waits up to timeout_ms (negative: forever). COME_OK when done, COME_PENDING on timeout, or
 * the job's error (COME_ERR_CANCELLED, ...). */
COME_API come_status come_job_wait(come_job* job, int32_t timeout_ms);
/* The finished job's first clip, owned by the caller (free with come_clip_free). */
COME_API come_status come_job_take_clip(come_job* job, come_clip** out);
COME_API void come_job_free(come_job* job); /* cancels and joins (see Lifetimes above) */

/* Clips */
COME_API come_status come_clip_load_features(const char* npy_path, come_clip** out);
/* Frames of the clip, or COME_ERR_ARG (negative) for a bad handle. */
COME_API int32_t come_clip_frames(const come_clip* clip);
/* 20.0f, or -1.0f for a bad handle. */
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
/* Bones, or COME_ERR_ARG (negative) for a bad handle. */
COME_API int32_t come_character_bone_count(const come_character* character);
COME_API void come_character_free(come_character* character);

/* Retargeting */
COME_API come_retarget_params_v1 come_retarget_default_params(void);
/* character NULL: the built-in mannequin on HumanML3D's skeleton. */
COME_API come_status come_clip_retarget(const come_clip* clip, const come_character* character,
                                        const come_retarget_params* params, come_animation** out);
/* Frames / bones, or COME_ERR_ARG (negative) for a bad handle; fps: -1.0f for a bad handle. */
COME_API int32_t come_animation_frames(const come_animation* animation);
COME_API float come_animation_fps(const come_animation* animation);
COME_API int32_t come_animation_bone_count(const come_animation* animation);
/* frames x bones x 4 local rotations (x, y, z, w); returns the floats needed, or a negative
 * status. */
COME_API int64_t come_animation_copy_rotations(const come_animation* animation, float* dst,
                                               int64_t capacity);
/* frames x 3 root translations (the root bone's, or the separate root track when in place);
 * returns the floats needed, or a negative status. */
COME_API int64_t come_animation_copy_root_translation(const come_animation* animation, float* dst,
                                                      int64_t capacity);
COME_API void come_animation_free(come_animation* animation);

/* Export: .glb (skinned character with the animation) or .bvh (the character's hierarchy, or the
 * SMPL skeleton when character is NULL), chosen by the path's extension; written atomically. */
COME_API come_status come_clip_export(const come_clip* clip, const come_character* character,
                                      const come_retarget_params* params, const char* path);

/* ---- Since 1.1 ---- */

/* Fills the first `size` bytes of *params with the defaults and sets struct_size = size. size
 * is the caller's sizeof (one of the struct's published sizes up to this library's); other
 * sizes are refused with COME_ERR_ARG and nothing is written. */
COME_API come_status come_generate_params_init(come_generate_params* params, uint32_t size);
COME_API come_status come_retarget_params_init(come_retarget_params* params, uint32_t size);
COME_API come_status come_model_load_params_init(come_model_load_params* params, uint32_t size);

/* Log messages of the library (model loads, job ends, every failed call's message) and the
 * LibTorch warnings raised on the threads that run its work (a job's worker, the thread inside
 * come_model_load* or come_generate; warnings from LibTorch's own pool threads stay on stderr),
 * at min_level and above. fn NULL: logging off (the default; LibTorch then prints its warnings
 * to stderr as usual). The callback runs on the thread that logs, never two calls at once (the
 * library serialises them); it may call come functions, but those do not log from inside it,
 * and come_set_log_callback is refused there. Do not wait there for work that logs
 * (come_job_wait, come_job_free, come_generate, come_model_load*): its thread may be waiting to
 * log. come_set_log_callback waits for a callback running on another thread to return; after it
 * returns, the previous callback is never called again. message is valid during the call only. */
COME_API come_status come_set_log_callback(come_log_fn fn, void* user_data, int32_t min_level);

/* Loads a model with options (params NULL: the defaults): progress with abort
 * (COME_ERR_CANCELLED), the device (COME_ERR_UNSUPPORTED for a device this build lacks). */
COME_API come_status come_model_load_with_params(const char* model_dir,
                                                 const come_model_load_params* params,
                                                 come_model** out);

/* Model information. Strings are copied into dst (NUL terminated, truncated to capacity) and
 * the bytes needed including the NUL are returned, or a negative come_status. Integer queries
 * return a negative come_status, float queries -1.0f, for a bad handle or index. */
COME_API int64_t come_model_name(const come_model* model, char* dst, int64_t capacity);
COME_API int64_t come_model_description(const come_model* model, char* dst, int64_t capacity);
COME_API float come_model_min_seconds(const come_model* model);         /* 2.0 */
COME_API float come_model_max_seconds(const come_model* model);         /* 9.8 */
COME_API float come_model_fps(const come_model* model);                 /* 20.0 */
COME_API int32_t come_model_max_clips_per_job(const come_model* model); /* prompts x samples */
COME_API int32_t come_model_joint_count(const come_model* model);       /* 22 */
/* HumanML3D's joint names: "pelvis", "l_hip", ..., "r_wrist". */
COME_API int64_t come_model_joint_name(const come_model* model, int32_t joint, char* dst,
                                       int64_t capacity);
/* Copies joint_count parent indices (-1 for the pelvis, parents before children); returns the
 * integers needed, or a negative status. */
COME_API int64_t come_model_copy_joint_parents(const come_model* model, int32_t* dst,
                                               int64_t capacity);
COME_API int32_t come_model_example_prompt_count(const come_model* model);
COME_API int64_t come_model_example_prompt(const come_model* model, int32_t index, char* dst,
                                           int64_t capacity);

/* What the model knows of a prompt, in place of a list of unknown words: the (at most) `count`
 * training captions nearest to it, most similar first, copied into dst one per line ('\n'
 * between them, NUL terminated, truncated to capacity), their cosine similarities into
 * similarities[0 .. n) (may be NULL), and into *familiar (may be NULL) 1 when the nearest is
 * close enough for the model to count the prompt as like its training data, else 0. Returns the
 * bytes the captions need including the NUL, or a negative come_status. A model packaged without
 * its training captions lists none (returns 1, *familiar 1). Each call is one pass of the text
 * encoder over the prompt (the captions' vectors ship with the model); any thread. */
COME_API int64_t come_model_nearest_captions(const come_model* model, const char* prompt,
                                             int32_t count, char* dst, int64_t capacity,
                                             float* similarities, int32_t* familiar);

/* Batches: a finished job's clip count (prompt_count x samples_per_prompt, or 1) or a negative
 * status; clip index i is prompt i / samples_per_prompt, sample i % samples_per_prompt. Each
 * clip can be taken once. */
COME_API int32_t come_job_clip_count(const come_job* job);
COME_API come_status come_job_take_clip_at(come_job* job, int32_t index, come_clip** out);

/* Synchronous generation on the calling thread, for engines with their own task systems: the
 * same clips come_job_start gives for the same params, bit for bit. params.progress is called on
 * the calling thread (return 0: COME_ERR_CANCELLED). On COME_OK, clips[0 .. *clip_count) are
 * the caller's; clip_capacity must hold every clip of the request. On failure nothing is
 * allocated and *clip_count is 0. */
COME_API come_status come_generate(come_model* model, const come_generate_params* params,
                                   come_clip** clips, int32_t clip_capacity, int32_t* clip_count);

/* ---- Since 1.2 ---- */

/* The joint map the character retargets with (the automatic one, or the JSON map it was given)
 * as the JSON a joint_map_json_path reads: one key per HumanML3D joint ("pelvis" .. "r_wrist"),
 * each the character's bone name or null. Copied into dst (NUL terminated, truncated to
 * capacity); returns the bytes needed including the NUL, or a negative come_status. A tool shows
 * it for editing and passes the edited file back to come_character_load / _create. */
COME_API int64_t come_character_joint_map(const come_character* character, char* dst,
                                          int64_t capacity);
/* The name of bone `bone` (0 .. bone count - 1), copied as above. */
COME_API int64_t come_character_bone_name(const come_character* character, int32_t bone, char* dst,
                                          int64_t capacity);
/* A clip from a file: HumanML3D features (.npy, frames x 263) or a motion file of any rig (.bvh,
 * or the first animation of a .glb / .gltf / .fbx / .dae, such as an exported clip), its
 * skeleton mapped as a character's is (automatically, or by joint_map_json_path; NULL: the
 * automatic map), resampled to 20 fps and processed as HumanML3D does (on the floor, starting at
 * the origin facing +Z; one frame fewer than the file). COME_ERR_IO for a missing or unreadable
 * .npy or a missing motion file, COME_ERR_ARG for a motion file that cannot be used (malformed,
 * no animation, a rig that cannot be mapped, too few frames), the message naming the file. */
COME_API come_status come_clip_load(const char* path, const char* joint_map_json_path,
                                    come_clip** out);
/* frames x bones x 3 local translations (with in_place, the root bone's without the ground
 * motion that come_animation_copy_root_translation then returns as the root track); returns the
 * floats needed, or a negative status. */
COME_API int64_t come_animation_copy_translations(const come_animation* animation, float* dst,
                                                  int64_t capacity);

/* ---- Since 1.3 ---- */

/* CUDA devices this build of libcome can use here: 0 where its LibTorch has no CUDA or the
 * machine shows no GPU. Never fails. */
COME_API int32_t come_cuda_device_count(void);
/* Where the model runs ("cpu", "cuda:0", ...) and its diffusion networks' precision ("float32",
 * "float16", "bfloat16"), copied into dst (NUL terminated, truncated to capacity); returns the
 * bytes needed including the NUL, or a negative come_status. */
COME_API int64_t come_model_device(const come_model* model, char* dst, int64_t capacity);
COME_API int64_t come_model_precision(const come_model* model, char* dst, int64_t capacity);

/* ---- Since 1.4 ---- */

COME_API come_status come_compose_params_init(come_compose_params* params, uint32_t size);
/* Each starts a job of one clip (come_job_* as for come_job_start). The clips given are copied
 * at the call: they may be freed while the job runs. */
COME_API come_status come_timeline_start(come_model* model, const come_compose_params* params,
                                         come_job** out);
/* clip followed by params->seconds of params->prompt. */
COME_API come_status come_extend_start(come_model* model, const come_clip* clip,
                                       const come_compose_params* params, come_job** out);
/* first, params->seconds of params->prompt, then second (a pose is a one-frame clip). */
COME_API come_status come_inbetween_start(come_model* model, const come_clip* first,
                                          const come_clip* second,
                                          const come_compose_params* params, come_job** out);
/* clip with [start_seconds, end_seconds) made anew from params->prompt, the rest kept. */
COME_API come_status come_redo_span_start(come_model* model, const come_clip* clip,
                                          float start_seconds, float end_seconds,
                                          const come_compose_params* params, come_job** out);
/* A composed clip's transitions: the frames where a timeline segment starts (after the first);
 * 0 for other clips. Returns the count, or a negative come_status; frame: the frame, or -1. */
COME_API int32_t come_clip_transition_count(const come_clip* clip);
COME_API int32_t come_clip_transition_frame(const come_clip* clip, int32_t index);

/* ---- Since 1.5 ---- */

/* The 22 targets of a full-body keyframe pose: frame clip_frame of clip struck at frame `frame`
 * of the clip to generate, each weighing `weight`, in `space` (COME_SPACE_BODY: its body-frame
 * joints; COME_SPACE_WORLD: its global joints). Writes up to capacity targets to dst (NULL with
 * capacity 0 asks the count); returns the targets needed (22), or a negative come_status. */
COME_API int64_t come_pose_targets(const come_clip* clip, int32_t clip_frame, int32_t frame,
                                   float weight, int32_t space, come_joint_target* dst,
                                   int64_t capacity);

/* ---- Since 1.6 ---- */

/* Whether the model ships a consistency-distilled student (COME_SAMPLER_LCM): returns 1 and
 * writes, where the pointers are not NULL, its default and largest step counts and the range of
 * guidance scales (cfg_scale) it was distilled on (others are extrapolated); returns 0 without
 * one (nothing written), or a negative come_status. */
COME_API int32_t come_model_student(const come_model* model, int32_t* default_steps,
                                    int32_t* max_steps, float* guidance_min, float* guidance_max);

/* ---- Since 1.8 ---- */

/* The clip's start heading (radians about +Y through the origin, in (-pi, pi]): its joints are
 * its features' joints turned by it (come_generate_params.heading_mode). 0 for clips loaded from
 * files and clips generated before 1.8's heading; a composed clip has the heading of the clip
 * it continues, redoes or starts from (0 for timelines). Returns COME_OK, or COME_ERR_ARG for a
 * bad handle or a NULL radians. */
COME_API come_status come_clip_heading(const come_clip* clip, float* radians);

#ifdef __cplusplus
}
#endif

#endif /* COME_COME_H */

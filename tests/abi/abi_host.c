/* An engine's view of libcome: load the library with dlopen, resolve the C ABI with dlsym and drive
 * it the way a game engine would, including the mistakes engines make. Plain C99, built against
 * the frozen version-1 header (v1/come/come.h): an old engine binary against the current library,
 * its 80-byte come_generate_params included.
 * Usage: abi_host LIBCOME.so MODEL_DIR OUT_DIR   (exit 0 when every check passes) */
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "come/come.h"

static int failures = 0;
#define CHECK(cond, ...)                                          \
    do {                                                          \
        if (!(cond)) {                                            \
            ++failures;                                           \
            fprintf(stderr, "FAILED %s:%d: ", __FILE__, __LINE__); \
            fprintf(stderr, __VA_ARGS__);                         \
            fprintf(stderr, "\n");                                \
        }                                                         \
    } while (0)

/* The ABI as function pointers, resolved at run time as engines bind plugins. */
static struct {
    uint32_t (*abi_version)(void);
    const char* (*version_string)(void);
    const char* (*last_error)(void);
    come_status (*set_num_threads)(int32_t);
    come_status (*model_load)(const char*, come_model**);
    void (*model_free)(come_model*);
    int32_t (*model_has_controlnet)(const come_model*);
    int64_t (*model_unknown_words)(const come_model*, const char*, char*, int64_t);
    come_generate_params (*generate_default_params)(void);
    come_status (*job_start)(come_model*, const come_generate_params*, come_job**);
    float (*job_progress)(const come_job*);
    void (*job_cancel)(come_job*);
    come_status (*job_wait)(come_job*, int32_t);
    come_status (*job_take_clip)(come_job*, come_clip**);
    void (*job_free)(come_job*);
    int32_t (*clip_frames)(const come_clip*);
    int64_t (*clip_copy_joints)(const come_clip*, float*, int64_t);
    int64_t (*clip_copy_features)(const come_clip*, float*, int64_t);
    void (*clip_free)(come_clip*);
    come_retarget_params (*retarget_default_params)(void);
    come_status (*clip_export)(const come_clip*, const come_character*, const come_retarget_params*,
                               const char*);
} api;

static void* resolve(void* lib, const char* name) {
    void* p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

#define BIND(field, name) *(void**)(&api.field) = resolve(lib, name)

static int32_t cancel_at_step_3(int32_t step, int32_t steps, void* user_data) {
    (void)steps;
    int32_t* seen = (int32_t*)user_data;
    *seen = step;
    return step >= 3 ? 0 : 1;
}

static come_generate_params base_params(const char* prompt, uint64_t seed) {
    come_generate_params p = api.generate_default_params();
    p.prompt = prompt;
    p.seconds = 3.0f;
    p.steps = 6;
    p.seed = seed;
    return p;
}

static float* generate_joints(come_model* model, const char* prompt, uint64_t seed, int64_t* count) {
    come_generate_params p = base_params(prompt, seed);
    come_job* job = NULL;
    CHECK(api.job_start(model, &p, &job) == COME_OK, "job_start: %s", api.last_error());
    if (!job) return NULL;
    CHECK(api.job_wait(job, -1) == COME_OK, "job_wait: %s", api.last_error());
    come_clip* clip = NULL;
    CHECK(api.job_take_clip(job, &clip) == COME_OK, "take_clip: %s", api.last_error());
    api.job_free(job);
    if (!clip) return NULL;
    *count = api.clip_copy_joints(clip, NULL, 0);
    float* joints = (float*)malloc((size_t)*count * sizeof(float));
    CHECK(api.clip_copy_joints(clip, joints, *count) == *count, "copy_joints");
    api.clip_free(clip);
    return joints;
}

struct concurrent_arg {
    come_model* model;
    const char* prompt;
    uint64_t seed;
    float* joints;
    int64_t count;
};

static void* concurrent_job(void* raw) {
    struct concurrent_arg* a = (struct concurrent_arg*)raw;
    a->joints = generate_joints(a->model, a->prompt, a->seed, &a->count);
    return NULL;
}

int main(int argc, char** argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: abi_host LIBCOME.so MODEL_DIR OUT_DIR\n");
        return 2;
    }
    void* lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    BIND(abi_version, "come_abi_version");
    BIND(version_string, "come_version_string");
    BIND(last_error, "come_last_error");
    BIND(set_num_threads, "come_set_num_threads");
    BIND(model_load, "come_model_load");
    BIND(model_free, "come_model_free");
    BIND(model_has_controlnet, "come_model_has_controlnet");
    BIND(model_unknown_words, "come_model_unknown_words");
    BIND(generate_default_params, "come_generate_default_params");
    BIND(job_start, "come_job_start");
    BIND(job_progress, "come_job_progress");
    BIND(job_cancel, "come_job_cancel");
    BIND(job_wait, "come_job_wait");
    BIND(job_take_clip, "come_job_take_clip");
    BIND(job_free, "come_job_free");
    BIND(clip_frames, "come_clip_frames");
    BIND(clip_copy_joints, "come_clip_copy_joints");
    BIND(clip_copy_features, "come_clip_copy_features");
    BIND(clip_free, "come_clip_free");
    BIND(retarget_default_params, "come_retarget_default_params");
    BIND(clip_export, "come_clip_export");

    CHECK(api.abi_version() == COME_ABI_VERSION, "abi version %u", api.abi_version());
    CHECK(strncmp(api.version_string(), "come 1.", 7) == 0, "version string '%s'",
          api.version_string());
    /* The by-value defaults keep the version-1 layout this host was built with. */
    {
        come_generate_params p = api.generate_default_params();
        come_retarget_params r = api.retarget_default_params();
        CHECK(sizeof p == 80 && p.struct_size == sizeof p, "default params: struct_size %u",
              p.struct_size);
        CHECK(r.struct_size == sizeof r && r.fps == 30, "retarget defaults: %u, %d", r.struct_size,
              r.fps);
        CHECK(p.steps == 10 && p.cfg_scale == 2.5f && p.sampler == COME_SAMPLER_DPMPP_ODE,
              "default values");
    }
    CHECK(api.set_num_threads(2) == COME_OK, "set_num_threads: %s", api.last_error());

    /* A missing model directory: an error code and a message naming it, no crash. */
    come_model* missing = (come_model*)1;
    CHECK(api.model_load("/nonexistent/come-model", &missing) == COME_ERR_MODEL, "missing model");
    CHECK(missing == NULL, "out must be cleared on failure");
    CHECK(strstr(api.last_error(), "/nonexistent/come-model") != NULL, "message names the dir: %s",
          api.last_error());
    CHECK(api.model_load(NULL, &missing) == COME_ERR_ARG, "NULL dir");

    come_model* model = NULL;
    CHECK(api.model_load(argv[2], &model) == COME_OK, "model_load: %s", api.last_error());
    if (!model) return 1;

    /* Hostile parameters: every one an error code with a message, never a crash. */
    come_job* job = NULL;
    come_generate_params bad = base_params("a person walks forward", 1);
    bad.struct_size = 7;
    CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG && job == NULL, "wrong struct_size");
    CHECK(strstr(api.last_error(), "struct_size") != NULL, "message: %s", api.last_error());
    bad = base_params("a person walks forward", 1);
    bad.cfg_scale = NAN;
    CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "NaN cfg");
    bad = base_params("a person walks forward", 1);
    bad.seconds = INFINITY;
    CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "infinite seconds");
    bad = base_params("a person walks forward", 1);
    bad.steps = 1000000;
    CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "absurd steps");
    bad = base_params(NULL, 1);
    CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "NULL prompt");
    bad = base_params("a person walks forward", 1);
    bad.sampler = 99;
    CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "unknown sampler");
    CHECK(api.job_start(NULL, &bad, &job) == COME_ERR_ARG, "NULL model");
    {
        size_t n = 100 * 1024;
        char* huge = (char*)malloc(n + 1);
        memset(huge, 'a', n);
        huge[n] = '\0';
        bad = base_params(huge, 1);
        CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "100 KB prompt");
        CHECK(strstr(api.last_error(), "longer") != NULL, "message: %s", api.last_error());
        free(huge);
    }
    {
        const char invalid_utf8[] = {(char)0xC3, (char)0x28, 0};
        bad = base_params(invalid_utf8, 1);
        CHECK(api.job_start(model, &bad, &job) == COME_ERR_ARG, "invalid UTF-8 prompt");
    }
    CHECK(api.job_wait(NULL, 0) == COME_ERR_ARG, "wait on NULL");
    api.job_cancel(NULL);
    api.job_free(NULL);
    CHECK(api.clip_frames(NULL) == COME_ERR_ARG, "frames of NULL");

    /* A struct built by hand, with garbage in the padding after struct_size (C leaves it
     * unspecified): the version-1 size is accepted and gives the clip the defaults give. */
    {
        int64_t n1 = 0, n2 = 0;
        float* by_defaults = generate_joints(model, "a person walks forward", 21, &n1);
        come_generate_params p;
        memset(&p, 0xAB, sizeof p);
        p.struct_size = sizeof p;
        p.prompt = "a person walks forward";
        p.seconds = 3.0f;
        p.cfg_scale = 2.5f;
        p.steps = 6;
        p.sampler = COME_SAMPLER_DPMPP_ODE;
        p.seed = 21;
        p.trajectory_xyz = NULL;
        p.trajectory_mask = NULL;
        p.trajectory_frames = 0;
        p.control_scale = 1.0f;
        p.progress = NULL;
        p.user_data = NULL;
        CHECK(api.job_start(model, &p, &job) == COME_OK, "hand-built params: %s",
              api.last_error());
        if (job) {
            come_clip* clip = NULL;
            CHECK(api.job_wait(job, -1) == COME_OK, "wait: %s", api.last_error());
            CHECK(api.job_take_clip(job, &clip) == COME_OK, "take: %s", api.last_error());
            api.job_free(job);
            n2 = clip ? api.clip_copy_joints(clip, NULL, 0) : 0;
            if (clip && by_defaults && n2 == n1) {
                float* joints = (float*)malloc((size_t)n2 * sizeof(float));
                CHECK(api.clip_copy_joints(clip, joints, n2) == n2, "copy");
                CHECK(memcmp(joints, by_defaults, (size_t)n2 * sizeof(float)) == 0,
                      "hand-built params give another clip than the defaults");
                free(joints);
            } else {
                CHECK(0, "hand-built params: %lld floats, defaults %lld", (long long)n2,
                      (long long)n1);
            }
            api.clip_free(clip);
        }
        free(by_defaults);
    }

    /* Unknown words come back to the caller. */
    {
        char words[256];
        int64_t needed = api.model_unknown_words(model, "a person zorbles the flimflam", words, 256);
        CHECK(needed > 0 && strstr(words, "zorbles") != NULL, "unknown words: '%s'", words);
    }

    /* Cancel in the middle of a generation, from the progress callback. */
    {
        int32_t seen = 0;
        come_generate_params p = base_params("a person walks forward", 5);
        p.steps = 20;
        p.progress = cancel_at_step_3;
        p.user_data = &seen;
        CHECK(api.job_start(model, &p, &job) == COME_OK, "start: %s", api.last_error());
        CHECK(api.job_wait(job, -1) == COME_ERR_CANCELLED, "cancelled job reports it");
        CHECK(seen == 3, "the callback saw step %d", seen);
        come_clip* none = NULL;
        CHECK(api.job_take_clip(job, &none) != COME_OK && none == NULL, "no clip after cancel");
        api.job_free(job);
        /* Cancel from another thread's point of view: a timed wait, then cancel. */
        p.progress = NULL;
        p.steps = 200;
        CHECK(api.job_start(model, &p, &job) == COME_OK, "start: %s", api.last_error());
        come_status s = api.job_wait(job, 1);
        CHECK(s == COME_PENDING || s == COME_OK, "short wait: %d", s);
        api.job_cancel(job);
        s = api.job_wait(job, -1);
        CHECK(s == COME_ERR_CANCELLED || s == COME_OK, "after cancel: %d", s);
        float progress = api.job_progress(job);
        CHECK(progress >= 0.0f && progress <= 1.0f, "progress %f", progress);
        api.job_free(job);
        /* A freed handle used again is refused, not touched. */
        CHECK(api.job_wait(job, 0) == COME_ERR_ARG, "freed job handle");
    }

    /* Two concurrent jobs on one shared model give the clips single runs give. */
    {
        int64_t n1 = 0, n2 = 0;
        float* single1 = generate_joints(model, "a person walks forward", 11, &n1);
        float* single2 = generate_joints(model, "someone runs in a circle", 12, &n2);
        struct concurrent_arg a = {model, "a person walks forward", 11, NULL, 0};
        struct concurrent_arg b = {model, "someone runs in a circle", 12, NULL, 0};
        pthread_t ta, tb;
        pthread_create(&ta, NULL, concurrent_job, &a);
        pthread_create(&tb, NULL, concurrent_job, &b);
        pthread_join(ta, NULL);
        pthread_join(tb, NULL);
        CHECK(single1 && a.joints && n1 == a.count && memcmp(single1, a.joints, (size_t)n1 * 4) == 0,
              "concurrent clip 1 differs from its single run");
        CHECK(single2 && b.joints && n2 == b.count && memcmp(single2, b.joints, (size_t)n2 * 4) == 0,
              "concurrent clip 2 differs from its single run");
        CHECK(n1 == 60 * 22 * 3, "3 s at 20 fps: %lld floats", (long long)n1);
        free(single1);
        free(single2);
        free(a.joints);
        free(b.joints);
    }

    /* Export: BVH and GLB written atomically under the target name. */
    {
        come_generate_params p = base_params("a person bows politely", 3);
        CHECK(api.job_start(model, &p, &job) == COME_OK, "start: %s", api.last_error());
        CHECK(api.job_wait(job, -1) == COME_OK, "wait: %s", api.last_error());
        come_clip* clip = NULL;
        CHECK(api.job_take_clip(job, &clip) == COME_OK, "take: %s", api.last_error());
        come_clip* again = NULL;
        CHECK(api.job_take_clip(job, &again) == COME_ERR_ARG && !again, "a clip can be taken once");
        api.job_free(job);
        char path[4096];
        struct stat st;
        come_retarget_params rp = api.retarget_default_params();
        snprintf(path, sizeof path, "%s/clip.bvh", argv[3]);
        CHECK(api.clip_export(clip, NULL, &rp, path) == COME_OK, "bvh: %s", api.last_error());
        CHECK(stat(path, &st) == 0 && st.st_size > 1000, "bvh written");
        snprintf(path, sizeof path, "%s/clip.glb", argv[3]);
        CHECK(api.clip_export(clip, NULL, &rp, path) == COME_OK, "glb: %s", api.last_error());
        CHECK(stat(path, &st) == 0 && st.st_size > 1000, "glb written");
        snprintf(path, sizeof path, "%s/clip.xyz", argv[3]);
        CHECK(api.clip_export(clip, NULL, &rp, path) == COME_ERR_ARG, "unknown extension");
        rp.fps = 17;
        snprintf(path, sizeof path, "%s/clip17.bvh", argv[3]);
        CHECK(api.clip_export(clip, NULL, &rp, path) == COME_ERR_ARG, "fps 17");
        CHECK(stat(path, &st) != 0, "no file after a refused export");
        api.clip_free(clip);
    }

    api.model_free(model);
    dlclose(lib);
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    else printf("abi_host: all checks passed\n");
    return failures ? 1 : 0;
}

/* The smallest tour of the C ABI: load a model, generate a clip from a prompt, export it.
 * Usage: minimal_host MODEL_DIR "a person walks forward" OUT.bvh */
#include <stdio.h>

#include <come/come.h>

static int32_t print_progress(int32_t step, int32_t steps, void* user_data) {
    (void)user_data;
    fprintf(stderr, "\rstep %d/%d", step, steps);
    return 1; /* keep going */
}

int main(int argc, char** argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s MODEL_DIR PROMPT OUT.bvh|OUT.glb\n", argv[0]);
        return 2;
    }
    if (come_abi_version() != COME_ABI_VERSION) {
        fprintf(stderr, "libcome ABI %u, header %d\n", come_abi_version(), COME_ABI_VERSION);
        return 1;
    }
    come_model* model = NULL;
    if (come_model_load(argv[1], &model) != COME_OK) {
        fprintf(stderr, "load: %s\n", come_last_error());
        return 1;
    }
    come_generate_params params;
    come_generate_params_init(&params, (uint32_t)sizeof params); /* this header's size */
    params.prompt = argv[2];
    params.seconds = 4.0f;
    params.seed = 1;
    params.progress = print_progress;

    come_job* job = NULL;
    come_clip* clip = NULL;
    int rc = 1;
    if (come_job_start(model, &params, &job) == COME_OK && come_job_wait(job, -1) == COME_OK &&
        come_job_take_clip(job, &clip) == COME_OK) {
        come_retarget_params export_params;
        come_retarget_params_init(&export_params, (uint32_t)sizeof export_params);
        if (come_clip_export(clip, NULL, &export_params, argv[3]) == COME_OK) {
            printf("\n%d frames written to %s\n", come_clip_frames(clip), argv[3]);
            rc = 0;
        }
    }
    if (rc) fprintf(stderr, "\nerror: %s\n", come_last_error());
    come_clip_free(clip);
    come_job_free(job);
    come_model_free(model);
    return rc;
}

/* The published layout of every public struct, checked at compile time by the C and the C++
 * header checks: a field moved, resized or inserted (rather than appended) fails the build.
 * COME_LAYOUT_CHECK(name, condition) is defined by the including file. */
#include <stddef.h>

#include "come/come.h"

COME_LAYOUT_CHECK(pointers_are_64_bit, sizeof(void*) == 8);

COME_LAYOUT_CHECK(generate_size, sizeof(come_generate_params) == COME_GENERATE_PARAMS_V4_SIZE);
COME_LAYOUT_CHECK(generate_heading_mode,
                  offsetof(come_generate_params, heading_mode) == COME_GENERATE_PARAMS_V3_SIZE);
COME_LAYOUT_CHECK(generate_heading, offsetof(come_generate_params, heading) == 124);
COME_LAYOUT_CHECK(generate_targets,
                  offsetof(come_generate_params, targets) == COME_GENERATE_PARAMS_V2_SIZE);
COME_LAYOUT_CHECK(generate_target_count, offsetof(come_generate_params, target_count) == 104);
COME_LAYOUT_CHECK(generate_guidance, offsetof(come_generate_params, guidance) == 108);
COME_LAYOUT_CHECK(generate_pin_feet, offsetof(come_generate_params, pin_feet) == 112);
COME_LAYOUT_CHECK(joint_target_size, sizeof(come_joint_target) == COME_JOINT_TARGET_SIZE);
COME_LAYOUT_CHECK(joint_target_weight, offsetof(come_joint_target, weight) == 20);
COME_LAYOUT_CHECK(joint_target_space, offsetof(come_joint_target, space) == 24);
COME_LAYOUT_CHECK(generate_struct_size, offsetof(come_generate_params, struct_size) == 0);
COME_LAYOUT_CHECK(generate_reserved0, offsetof(come_generate_params, reserved0) == 4);
COME_LAYOUT_CHECK(generate_prompt, offsetof(come_generate_params, prompt) == 8);
COME_LAYOUT_CHECK(generate_seconds, offsetof(come_generate_params, seconds) == 16);
COME_LAYOUT_CHECK(generate_cfg_scale, offsetof(come_generate_params, cfg_scale) == 20);
COME_LAYOUT_CHECK(generate_steps, offsetof(come_generate_params, steps) == 24);
COME_LAYOUT_CHECK(generate_sampler, offsetof(come_generate_params, sampler) == 28);
COME_LAYOUT_CHECK(generate_seed, offsetof(come_generate_params, seed) == 32);
COME_LAYOUT_CHECK(generate_trajectory_xyz, offsetof(come_generate_params, trajectory_xyz) == 40);
COME_LAYOUT_CHECK(generate_trajectory_mask, offsetof(come_generate_params, trajectory_mask) == 48);
COME_LAYOUT_CHECK(generate_trajectory_frames,
                  offsetof(come_generate_params, trajectory_frames) == 56);
COME_LAYOUT_CHECK(generate_control_scale, offsetof(come_generate_params, control_scale) == 60);
COME_LAYOUT_CHECK(generate_progress, offsetof(come_generate_params, progress) == 64);
COME_LAYOUT_CHECK(generate_user_data, offsetof(come_generate_params, user_data) == 72);
COME_LAYOUT_CHECK(generate_v1_end,
                  offsetof(come_generate_params, prompts) == COME_GENERATE_PARAMS_V1_SIZE);
COME_LAYOUT_CHECK(generate_prompt_count, offsetof(come_generate_params, prompt_count) == 88);
COME_LAYOUT_CHECK(generate_samples_per_prompt,
                  offsetof(come_generate_params, samples_per_prompt) == 92);

/* The by-value version-1 struct is the first COME_GENERATE_PARAMS_V1_SIZE bytes of the current one.
 */
COME_LAYOUT_CHECK(generate_v1_size,
                  sizeof(come_generate_params_v1) == COME_GENERATE_PARAMS_V1_SIZE);
COME_LAYOUT_CHECK(generate_v1_prompt, offsetof(come_generate_params_v1, prompt) ==
                                          offsetof(come_generate_params, prompt));
COME_LAYOUT_CHECK(generate_v1_seed,
                  offsetof(come_generate_params_v1, seed) == offsetof(come_generate_params, seed));
COME_LAYOUT_CHECK(generate_v1_trajectory_frames,
                  offsetof(come_generate_params_v1, trajectory_frames) ==
                      offsetof(come_generate_params, trajectory_frames));
COME_LAYOUT_CHECK(generate_v1_control_scale, offsetof(come_generate_params_v1, control_scale) ==
                                                 offsetof(come_generate_params, control_scale));
COME_LAYOUT_CHECK(generate_v1_progress, offsetof(come_generate_params_v1, progress) ==
                                            offsetof(come_generate_params, progress));
COME_LAYOUT_CHECK(generate_v1_user_data, offsetof(come_generate_params_v1, user_data) ==
                                             offsetof(come_generate_params, user_data));

COME_LAYOUT_CHECK(retarget_size, sizeof(come_retarget_params) == COME_RETARGET_PARAMS_V1_SIZE);
COME_LAYOUT_CHECK(retarget_struct_size, offsetof(come_retarget_params, struct_size) == 0);
COME_LAYOUT_CHECK(retarget_fps, offsetof(come_retarget_params, fps) == 4);
COME_LAYOUT_CHECK(retarget_in_place, offsetof(come_retarget_params, in_place) == 8);
COME_LAYOUT_CHECK(retarget_foot_lock, offsetof(come_retarget_params, foot_lock) == 12);

COME_LAYOUT_CHECK(load_size, sizeof(come_model_load_params) == COME_MODEL_LOAD_PARAMS_V2_SIZE);
COME_LAYOUT_CHECK(load_v1_size,
                  sizeof(come_model_load_params_v1) == COME_MODEL_LOAD_PARAMS_V1_SIZE);
COME_LAYOUT_CHECK(load_struct_size, offsetof(come_model_load_params, struct_size) == 0);
COME_LAYOUT_CHECK(load_reserved0, offsetof(come_model_load_params, reserved0) == 4);
COME_LAYOUT_CHECK(load_device, offsetof(come_model_load_params, device) == 8);
COME_LAYOUT_CHECK(load_progress, offsetof(come_model_load_params, progress) == 16);
COME_LAYOUT_CHECK(load_user_data, offsetof(come_model_load_params, user_data) == 24);
COME_LAYOUT_CHECK(load_precision, offsetof(come_model_load_params, precision) == 32);
COME_LAYOUT_CHECK(load_threads, offsetof(come_model_load_params, threads) == 40);
COME_LAYOUT_CHECK(load_v1_user_data, offsetof(come_model_load_params_v1, user_data) ==
                                         offsetof(come_model_load_params, user_data));

COME_LAYOUT_CHECK(compose_size, sizeof(come_compose_params) == COME_COMPOSE_PARAMS_V2_SIZE);
COME_LAYOUT_CHECK(compose_prompt, offsetof(come_compose_params, prompt) == 8);
COME_LAYOUT_CHECK(compose_seconds, offsetof(come_compose_params, seconds) == 16);
COME_LAYOUT_CHECK(compose_cfg_scale, offsetof(come_compose_params, cfg_scale) == 20);
COME_LAYOUT_CHECK(compose_steps, offsetof(come_compose_params, steps) == 24);
COME_LAYOUT_CHECK(compose_sampler, offsetof(come_compose_params, sampler) == 28);
COME_LAYOUT_CHECK(compose_seed, offsetof(come_compose_params, seed) == 32);
COME_LAYOUT_CHECK(compose_segments, offsetof(come_compose_params, segments) == 40);
COME_LAYOUT_CHECK(compose_segment_count, offsetof(come_compose_params, segment_count) == 48);
COME_LAYOUT_CHECK(compose_progress, offsetof(come_compose_params, progress) == 56);
COME_LAYOUT_CHECK(compose_user_data, offsetof(come_compose_params, user_data) == 64);
COME_LAYOUT_CHECK(compose_trajectory_xyz, offsetof(come_compose_params, trajectory_xyz) == 72);
COME_LAYOUT_CHECK(compose_trajectory_mask, offsetof(come_compose_params, trajectory_mask) == 80);
COME_LAYOUT_CHECK(compose_trajectory_frames,
                  offsetof(come_compose_params, trajectory_frames) == 88);
COME_LAYOUT_CHECK(compose_targets, offsetof(come_compose_params, targets) == 96);
COME_LAYOUT_CHECK(compose_target_count, offsetof(come_compose_params, target_count) == 104);
COME_LAYOUT_CHECK(compose_guidance, offsetof(come_compose_params, guidance) == 108);
COME_LAYOUT_CHECK(compose_pin_feet, offsetof(come_compose_params, pin_feet) == 112);
COME_LAYOUT_CHECK(segment_size, sizeof(come_timeline_segment) == COME_TIMELINE_SEGMENT_SIZE);
COME_LAYOUT_CHECK(segment_start, offsetof(come_timeline_segment, start_seconds) == 8);
COME_LAYOUT_CHECK(segment_end, offsetof(come_timeline_segment, end_seconds) == 12);
COME_LAYOUT_CHECK(segment_cfg_scale, offsetof(come_timeline_segment, cfg_scale) == 16);

/* Fixed-size fields: the statuses and callbacks' integer types. */
COME_LAYOUT_CHECK(status_is_32_bit, sizeof(come_status) == 4);

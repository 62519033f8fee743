#pragma once
// What the ABI functions that start jobs share: the caller's trajectory arrays read into the
// runtime's PelvisTrajectory, its joint targets into JointTargets, and the worker that runs a job's
// work with the caller's progress callback.
#include <functional>
#include <optional>
#include <vector>

#include "abi/abi_handles.hpp"

namespace come::abi {

// NULL arrays and 0 frames: no trajectory. Otherwise `frames` (1 .. maxFrames) entries of x, y,
// z and a mask value (COME_TRAJECTORY_*); throws AbiError naming the params.trajectory_* field.
std::optional<PelvisTrajectory> trajectoryFromParams(const float* xyz, const uint8_t* mask,
                                                     int32_t frames, int32_t maxFrames);

// The caller's joint target array (0 entries: none); throws AbiError naming the params.targets
// field. Ranges are come::validateTargets', checked with the clip's length by the runtime.
std::vector<JointTarget> targetsFromParams(const come_joint_target* targets, int32_t count);

using JobWork =
    std::function<std::vector<GeneratedClip>(const Generator& generator, const StepCallback&)>;

// Starts `job`'s worker: `work` runs with a step callback that reports progress to the job and
// to `progress` (whose 0 cancels) and honours come_job_cancel; its clips become the job's.
void startWorker(come_job* job, come_progress_fn progress, void* userData, JobWork work);

}  // namespace come::abi

#include "abi/abi_job_start.hpp"

#include <string>

#include "abi/abi_guard.hpp"

namespace come::abi {

std::optional<PelvisTrajectory> trajectoryFromParams(const float* xyz, const uint8_t* mask,
                                                     int32_t frames, int32_t maxFrames) {
    if (frames == 0 && !xyz && !mask) return std::nullopt;
    if (frames < 1 || frames > maxFrames)
        throw AbiError(COME_ERR_ARG, "params.trajectory_frames must be in [1, " +
                                         std::to_string(maxFrames) + "]");
    if (!xyz || !mask)
        throw AbiError(COME_ERR_ARG, "params.trajectory_xyz and trajectory_mask must both be set");
    PelvisTrajectory t;
    for (int32_t i = 0; i < frames; ++i) {
        const float* p = xyz + 3 * static_cast<size_t>(i);
        const uint8_t m = mask[i];
        t.positions.emplace_back(p[0], p[1], p[2]);
        t.mask.push_back(m == COME_TRAJECTORY_GUIDE ? kTrajectoryGuide
                         : m != 0                   ? kTrajectoryExact
                                                    : 0);
    }
    return t;
}

std::vector<JointTarget> targetsFromParams(const come_joint_target* targets, int32_t count) {
    if (count == 0) return {};
    if (count < 0 || static_cast<size_t>(count) > kMaxJointTargets)
        throw AbiError(COME_ERR_ARG, "params.target_count " + std::to_string(count) +
                                         " is not in 0.." + std::to_string(kMaxJointTargets));
    require(targets != nullptr,
            "params.targets is NULL with target_count " + std::to_string(count));
    std::vector<JointTarget> out;
    for (int32_t i = 0; i < count; ++i) {
        const come_joint_target& t = targets[i];
        if (t.space != COME_SPACE_WORLD && t.space != COME_SPACE_BODY)
            throw AbiError(COME_ERR_ARG, "params.targets[" + std::to_string(i) + "].space " +
                                             std::to_string(t.space) +
                                             " is not COME_SPACE_WORLD or COME_SPACE_BODY");
        out.push_back({t.frame, t.joint, glm::vec3(t.x, t.y, t.z), t.weight, t.horizontal != 0,
                       t.space == COME_SPACE_BODY ? TargetSpace::kBody : TargetSpace::kWorld});
    }
    return out;
}

void startWorker(come_job* job, come_progress_fn progress, void* userData, JobWork work) {
    job->job =
        std::make_unique<Job>([job, progress, userData, work = std::move(work)](Job::Context& ctx) {
            auto onStep = [&](int step, int steps) {
                ctx.setProgress(static_cast<float>(step) / static_cast<float>(steps));
                if (progress && progress(step, steps, userData) == 0) return false;
                return !ctx.cancelled();
            };
            job->result = work(*job->generator, onStep);
            job->taken.assign(job->result.size(), false);
        });
}

}  // namespace come::abi

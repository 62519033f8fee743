#include "abi/abi_job_start.hpp"

#include <string>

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

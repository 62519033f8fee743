#include "diffusion/scheduler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "diffusion/ddim.hpp"
#include "diffusion/ddpm.hpp"
#include "diffusion/dpm_solver.hpp"
#include "diffusion/euler.hpp"
#include "diffusion/lcm.hpp"

namespace come::diffusion {

Scheduler::Scheduler(const SamplerConfig& config)
    : config_((config.validate(), config)), schedule_(config.schedule) {}

torch::Tensor Scheduler::scaleModelInput(const torch::Tensor& sample, int step) const {
    return sample;
}

NoiseLevel Scheduler::sampleLevel(int step) const {
    if (step < 0 || step > numSteps())
        throw std::out_of_range("scheduler: no sample level for step " + std::to_string(step));
    if (step == numSteps()) return {};
    const double alphaBar =
        schedule_.alphaBar(static_cast<int64_t>(timesteps_[static_cast<size_t>(step)]));
    return {std::sqrt(alphaBar), std::sqrt(1.0 - alphaBar)};
}

StepOutput Scheduler::step(int step, const torch::Tensor& modelOutput, const torch::Tensor& sample,
                           const NoiseSource& noise) {
    if (step != nextStep_)
        throw std::logic_error("scheduler: step " + std::to_string(step) + " taken, expected " +
                               std::to_string(nextStep_));
    if (step >= numSteps()) throw std::logic_error("scheduler: all steps already taken");
    if (!modelOutput.defined() || !sample.defined() || modelOutput.sizes() != sample.sizes())
        throw std::invalid_argument(
            "scheduler: model output shape " +
            (modelOutput.defined() ? c10::str(modelOutput.sizes()) : std::string("(undefined)")) +
            " does not match the sample's " +
            (sample.defined() ? c10::str(sample.sizes()) : std::string()));
    if (!at::isFloatingType(modelOutput.scalar_type()) || !at::isFloatingType(sample.scalar_type()))
        throw std::invalid_argument("scheduler: model output and sample must be floating point");
    StepOutput out = doStep(step, modelOutput, sample, noise);
    ++nextStep_;
    return out;
}

torch::Tensor Scheduler::drawNoise(const NoiseSource& noise, int step, const torch::Tensor& like,
                                   at::ScalarType dtype) {
    if (!noise) throw std::invalid_argument("scheduler: this sampler needs a noise source");
    torch::Tensor n = noise(step, like.sizes(), dtype);
    if (!n.defined() || n.sizes() != like.sizes())
        throw std::runtime_error(
            "scheduler: the noise source returned a tensor of the wrong shape "
            "at step " +
            std::to_string(step));
    return n.to(like.device(), dtype);
}

std::unique_ptr<Scheduler> makeScheduler(const SamplerConfig& config) {
    switch (config.kind) {
        case SamplerKind::DpmppSde:
        case SamplerKind::DpmppOde:
            return std::make_unique<DpmSolverScheduler>(config);
        case SamplerKind::Ddim:
            return std::make_unique<DdimScheduler>(config);
        case SamplerKind::Ddpm:
            return std::make_unique<DdpmScheduler>(config);
        case SamplerKind::Euler:
            return std::make_unique<EulerScheduler>(config);
        case SamplerKind::Lcm:
            return std::make_unique<LcmScheduler>(config);
    }
    throw std::invalid_argument("makeScheduler: bad sampler kind");
}

}  // namespace come::diffusion

#include "diffusion/sampler.hpp"

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace come::diffusion {

NoiseSource generatorNoise(uint64_t seed) {
    auto generator = std::make_shared<at::Generator>(at::detail::createCPUGenerator(seed));
    return [generator](int, at::IntArrayRef shape, at::ScalarType dtype) {
        return torch::randn(shape, *generator, torch::TensorOptions().dtype(dtype));
    };
}

torch::Tensor sample(const SamplerConfig& config, const Denoiser& model,
                     const torch::Tensor& initialNoise, const NoiseSource& noise,
                     const StepCallback& onStep, Trace* trace, const KnownSample* known) {
    if (!model) throw std::invalid_argument("sample: no model given");
    if (!initialNoise.defined() || initialNoise.dim() < 1 || initialNoise.size(0) < 1 ||
        !at::isFloatingType(initialNoise.scalar_type()))
        throw std::invalid_argument("sample: initial noise must be a floating tensor (B, ...)");
    if (config.stochastic() && !noise)
        throw std::invalid_argument("sample: sampler " + samplerKindName(config.kind) +
                                    " draws noise and needs a noise source");
    std::unique_ptr<Scheduler> scheduler = makeScheduler(config);
    const int steps = scheduler->numSteps();
    const auto& timesteps = scheduler->timesteps();
    const auto& sigmas = scheduler->sigmas();

    torch::Tensor x = initialNoise * scheduler->initNoiseSigma();
    std::function<void(int)> holdKnown = [](int) {};
    if (known) {
        if (!known->clean.defined() || known->clean.sizes() != initialNoise.sizes() ||
            !known->mask.defined() || known->mask.scalar_type() != torch::kBool ||
            (known->noise.defined() && known->noise.sizes() != initialNoise.sizes()))
            throw std::invalid_argument(
                "sample: the known sample needs clean values of the sample's shape and a bool "
                "mask");
        const torch::Tensor clean = known->clean.to(x.device(), x.scalar_type());
        const torch::Tensor mask = known->mask.to(x.device());
        const torch::Tensor unit =
            (known->noise.defined() ? known->noise : initialNoise).to(x.device(), x.scalar_type());
        holdKnown = [&, clean, mask, unit](int level) {
            const NoiseLevel l = scheduler->sampleLevel(level);
            x = torch::where(mask, clean * l.signal + unit * l.noise, x);
        };
    }
    holdKnown(0);
    if (trace) {
        *trace = Trace{};
        trace->timesteps = timesteps;
        trace->sigmas = sigmas;
        trace->initNoiseSigma = scheduler->initNoiseSigma();
        trace->initialSample = x;
    }
    if (onStep && !onStep(0, steps)) throw Cancelled("sampling cancelled before the first step");
    const int64_t batch = x.size(0);
    for (int i = 0; i < steps; ++i) {
        const torch::Tensor input = scheduler->scaleModelInput(x, i);
        const torch::Tensor t =
            torch::full({batch}, timesteps[static_cast<size_t>(i)],
                        torch::TensorOptions().dtype(torch::kFloat32).device(x.device()));
        const torch::Tensor prediction = model(input, t);
        if (!prediction.defined() || prediction.sizes() != x.sizes())
            throw std::runtime_error(
                "sample: the model returned shape " +
                (prediction.defined() ? c10::str(prediction.sizes()) : std::string("(undefined)")) +
                " for input " + c10::str(x.sizes()) + " at step " + std::to_string(i));
        StepOutput out = scheduler->step(i, prediction, x, noise);
        if (trace) {
            TraceStep record;
            record.index = i;
            record.timestep = timesteps[static_cast<size_t>(i)];
            if (!sigmas.empty()) {
                record.sigma = sigmas[static_cast<size_t>(i)];
                record.sigmaNext = sigmas[static_cast<size_t>(i) + 1];
            }
            record.modelInput = input;
            record.modelOutput = prediction;
            record.x0Pred = out.x0Pred;
            record.prevSample = out.prevSample;
            record.solverOrder = out.solverOrder;
            record.noise = out.noise;
            trace->steps.push_back(std::move(record));
        }
        x = out.prevSample;
        holdKnown(i + 1);
        if (onStep && !onStep(i + 1, steps) && i + 1 < steps)
            throw Cancelled("sampling cancelled after step " + std::to_string(i + 1) + " of " +
                            std::to_string(steps));
    }
    return x;
}

}  // namespace come::diffusion

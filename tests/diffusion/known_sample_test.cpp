// Inpainting in the sampling loop (diffusion::KnownSample): known values come out exactly where
// the mask says, the rest of the sample is untouched by them when the model is elementwise, and
// each sampler's Scheduler::sampleLevel is the level its own update rule puts a sample at.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion/sampler.hpp"
#include "diffusion/scheduler.hpp"

using namespace come::diffusion;

namespace {

// The exact v-prediction for data on one point x0 (elementwise: no value sees another).
Denoiser pointMassModel(const torch::Tensor& x0) {
    auto schedule = std::make_shared<NoiseSchedule>();
    return [schedule, x0](const torch::Tensor& x, const torch::Tensor& t) {
        const auto step = static_cast<int64_t>(std::nearbyint(t[0].item<double>()));
        const double alphaBar = std::max<double>(schedule->alphaBar(step), std::ldexp(1.0, -24));
        const double a = std::sqrt(alphaBar), s = std::sqrt(1.0 - alphaBar);
        return (x * a - x0.to(x.scalar_type())) / s;
    };
}

SamplerConfig configFor(SamplerKind kind) {
    SamplerConfig c;
    c.kind = kind;
    c.steps = 10;
    return c;
}

const SamplerKind kKinds[] = {SamplerKind::DpmppSde, SamplerKind::DpmppOde, SamplerKind::Ddim,
                              SamplerKind::Ddpm, SamplerKind::Euler};

}  // namespace

TEST(KnownSample, KnownValuesComeOutExactlyAndTheRestAsWithout) {
    const torch::Tensor x0 =
        0.5 * torch::sin(torch::arange(24, torch::kFloat32)).reshape({2, 3, 4});
    const torch::Tensor clean = torch::cos(torch::arange(24, torch::kFloat32)).reshape({2, 3, 4});
    // Tokens 0 and 2 of the first clip known, everything else free.
    auto mask = torch::zeros({2, 3, 1}, torch::kBool);
    mask[0][0] = true;
    mask[0][2] = true;
    for (SamplerKind kind : kKinds) {
        const torch::Tensor noise = torch::randn({2, 3, 4});
        const KnownSample known{clean, mask, {}};
        const torch::Tensor free =
            sample(configFor(kind), pointMassModel(x0), noise, generatorNoise(3));
        const torch::Tensor held = sample(configFor(kind), pointMassModel(x0), noise,
                                          generatorNoise(3), {}, nullptr, &known);
        const torch::Tensor m = mask.expand({2, 3, 4});
        EXPECT_TRUE(torch::equal(held.masked_select(m), clean.masked_select(m)))
            << samplerKindName(kind);
        EXPECT_TRUE(torch::equal(held.masked_select(~m), free.masked_select(~m)))
            << samplerKindName(kind);
        EXPECT_GT((held - free).abs().max().item<double>(), 0.1) << samplerKindName(kind);
    }
}

TEST(KnownSample, EachLevelIsWhereTheSamplersOwnUpdatePutsTheSample) {
    // With the exact model of a point mass, the deterministic samplers move the sample along
    // x = signal * x0 + noise * initial noise; holding x0 everywhere must then change nothing.
    const torch::Tensor x0 =
        0.5 * torch::sin(torch::arange(12, torch::kFloat32)).reshape({1, 3, 4});
    const torch::Tensor noise = torch::randn({1, 3, 4});
    for (SamplerKind kind : {SamplerKind::Ddim, SamplerKind::DpmppOde, SamplerKind::Euler}) {
        Trace trace;
        sample(configFor(kind), pointMassModel(x0), noise, {}, {}, &trace);
        const auto scheduler = makeScheduler(configFor(kind));
        for (size_t i = 0; i < trace.steps.size(); ++i) {
            const NoiseLevel level = scheduler->sampleLevel(static_cast<int>(i) + 1);
            const torch::Tensor expected = x0 * level.signal + noise * level.noise;
            // The model floors the zero-SNR alpha_bar at 2^-24 (its first x0 is off by ~1e-3),
            // and DPM-Solver and Euler step on Karras sigmas while the model sees the rounded
            // timestep, so their x0 predictions agree to rounding of that size.
            const double tolerance = kind == SamplerKind::Ddim ? 2e-3 : 2e-2;
            EXPECT_LT((trace.steps[i].prevSample - expected).abs().max().item<double>(),
                      tolerance * (1.0 + level.noise))
                << samplerKindName(kind) << " step " << i;
        }
        EXPECT_EQ(scheduler->sampleLevel(scheduler->numSteps()).noise, 0.0)
            << samplerKindName(kind);
    }
}

TEST(KnownSample, RefusesMismatchedShapes) {
    const torch::Tensor x0 = torch::zeros({1, 3, 4});
    const KnownSample wrong{torch::zeros({1, 2, 4}), torch::ones({1, 2, 1}, torch::kBool), {}};
    EXPECT_THROW(sample(configFor(SamplerKind::DpmppOde), pointMassModel(x0),
                        torch::randn({1, 3, 4}), {}, {}, nullptr, &wrong),
                 std::invalid_argument);
    const KnownSample notBool{torch::zeros({1, 3, 4}), torch::ones({1, 3, 1}), {}};
    EXPECT_THROW(sample(configFor(SamplerKind::DpmppOde), pointMassModel(x0),
                        torch::randn({1, 3, 4}), {}, {}, nullptr, &notBool),
                 std::invalid_argument);
}

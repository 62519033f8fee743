// The schedule and every sampler run of ../shared/golden/diffusion, step by step (timesteps,
// sigmas, model inputs and outputs, x0 predictions, samples), float64 and float32 runs.
#include <gtest/gtest.h>

#include <cstdio>

#include <torch/version.h>

#include "diffusion/diffusers_config.hpp"
#include "diffusion/golden_replay.hpp"
#include "diffusion/json_fields.hpp"
#include "support/shared_dir.hpp"

using namespace come::diffusion;

namespace {

// The goldens were recorded with PyTorch 1.13's CPU kernels, which Debian's LibTorch 1.13
// reproduces to the bit. The schedule's ends are ill-conditioned (alphas_cumprod near 1 and near
// 0: SNRs and sigmas amplify one float32 rounding of it): LibTorch 2.x rounds those entries
// differently, by up to 1.9e-5 with 2.16 (max at betas[997] and sigmas[998]). Its samplers still
// meet kGoldenTolerance step by step (the tests below).
#if TORCH_VERSION_MAJOR >= 2
constexpr double kScheduleTolerance = 5e-5;
#else
constexpr double kScheduleTolerance = kGoldenTolerance;
#endif

void expectWithinTolerance(const GoldenReport& report, size_t expectedEntries,
                           double tolerance = kGoldenTolerance) {
    ASSERT_EQ(report.entries.size(), expectedEntries);
    for (const auto& e : report.entries) {
        std::printf("  %-52s %.3e  (%s)\n", e.name.c_str(), e.deviation.value,
                    e.deviation.where.c_str());
        EXPECT_LE(e.deviation.value, tolerance) << e.name << " worst at " << e.deviation.where;
    }
    std::printf("  max deviation: %.3e\n", report.maxDeviation());
}

void replayFile(const std::filesystem::path& path, size_t runs) {
    const GoldenSamplerFile file =
        parseGoldenSamplerFile(readJsonFile(path), path.filename().string());
    ASSERT_EQ(file.runs.size(), runs);
    for (const auto& run : file.runs) ASSERT_TRUE(run.float32.has_value()) << run.label;
    expectWithinTolerance(replayGoldenSamplerFile(file), 2 * runs);
}

}  // namespace

TEST(GoldenDiffusion, Schedule) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/schedule.json");
    const GoldenReport report = checkGoldenScheduleFile(readJsonFile(path), "schedule.json");
    expectWithinTolerance(report, 13, kScheduleTolerance);
    // The float32 tables are the reference's own numbers: with its kernels they must agree
    // exactly, except the log-sigma table whose float32 log may differ by an ulp between math
    // libraries.
    if (TORCH_VERSION_MAJOR >= 2) return;
    for (const auto& e : report.entries) {
        if (e.name != "karras_train_log_sigmas_float32") {
            EXPECT_EQ(e.deviation.value, 0.0) << e.name;
        }
    }
}

TEST(GoldenDiffusion, DpmSolverSdeKarras) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/dpmsolver_sde_karras.json");
    replayFile(path, 5);
}

TEST(GoldenDiffusion, DpmSolverOdeKarras) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/dpmsolver_ode_karras.json");
    replayFile(path, 2);
}

TEST(GoldenDiffusion, DdimTrailing) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/ddim_trailing.json");
    replayFile(path, 1);
}

TEST(GoldenDiffusion, Ddpm) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/ddpm.json");
    replayFile(path, 2);
    // The full 1000-step grids.
    const auto doc = readJsonFile(path);
    const auto& t1000 = doc.at("timesteps_1000");
    const auto grid = discreteTimesteps(TimestepSpacing::Leading, 1000, 1000, 0);
    for (const char* key : {"constructor_default", "set_timesteps_1000"}) {
        const std::vector<double> ref = jsonf::numbers(t1000.at(key), key, 1000);
        ASSERT_EQ(ref.size(), 1000u);
        for (size_t i = 0; i < ref.size(); ++i)
            ASSERT_EQ(static_cast<double>(grid[i]), ref[i]) << key << i;
    }
}

TEST(GoldenDiffusion, EulerKarras) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/euler_karras.json");
    replayFile(path, 1);
}

// The configurations diffusers rejected are rejected here too; the accepted ones are accepted.
TEST(GoldenDiffusion, ConfigProbes) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/dpmsolver_sde_karras.json");
    const auto doc = readJsonFile(path);
    const auto& base = doc.at("common_config");
    int accepts = 0, rejects = 0;
    for (const auto& probe : doc.at("config_probes")) {
        if (probe.contains("set_timesteps_call")) continue;  // custom timesteps: not an API here
        nlohmann::json config = base;
        for (const auto& [k, v] : probe.at("kwargs").items()) config[k] = v;
        const std::string cls = probe.at("class");
        const bool accepted = probe.at("accepted");
        ++(accepted ? accepts : rejects);
        if (accepted) {
            EXPECT_NO_THROW(samplerConfigFromDiffusers(cls, config, 10, nlohmann::json(), "probe"))
                << probe.at("description");
        } else {
            EXPECT_THROW(samplerConfigFromDiffusers(cls, config, 10, nlohmann::json(), "probe"),
                         jsonf::FormatError)
                << probe.at("description");
        }
    }
    // Probes of both kinds were checked (not all skipped as custom timesteps).
    EXPECT_GT(accepts, 0);
    EXPECT_GT(rejects, 0);
}

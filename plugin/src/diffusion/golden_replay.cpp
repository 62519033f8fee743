#include "diffusion/golden_replay.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "diffusion/ddpm.hpp"
#include "diffusion/json_fields.hpp"
#include "diffusion/sampler.hpp"

namespace come::diffusion {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double tensorDeviation(const torch::Tensor& ours, const torch::Tensor& reference) {
    if (!ours.defined() || ours.sizes() != reference.sizes()) return kInf;
    const torch::Tensor a = ours.to(torch::kCPU, torch::kFloat64);
    const torch::Tensor b = reference.to(torch::kCPU, torch::kFloat64);
    if (b.numel() == 0) return 0.0;
    const double diff = (a - b).abs().max().item<double>();
    const double scale = std::max(1.0, b.abs().max().item<double>());
    return diff / scale;
}

double scalarDeviation(double ours, double reference) {
    return std::fabs(ours - reference) / std::max(1.0, std::fabs(reference));
}

// Hands out the recorded noise of each step in order, checking that the sampler asks for
// exactly what was recorded.
class ReplayNoise {
  public:
    ReplayNoise(const GoldenTrajectory& trajectory, Deviation& deviation)
        : trajectory_(trajectory), deviation_(deviation), used_(trajectory.steps.size(), 0) {}

    torch::Tensor draw(int step, at::IntArrayRef shape, at::ScalarType dtype) {
        const std::string where = "steps[" + std::to_string(step) + "].noise_drawn";
        if (step < 0 || static_cast<size_t>(step) >= trajectory_.steps.size())
            throw std::runtime_error(where + ": step out of range");
        const auto& recorded = trajectory_.steps[static_cast<size_t>(step)].noise;
        size_t& k = used_[static_cast<size_t>(step)];
        if (k >= recorded.size())
            throw std::runtime_error(where + ": the sampler draws more noise than was recorded");
        const GoldenNoise& n = recorded[k++];
        if (n.dtype != dtype) deviation_.update(kInf, where + " (dtype differs)");
        if (n.values.sizes() != shape) throw std::runtime_error(where + ": shape differs");
        return n.values.to(dtype);
    }
    size_t used(size_t step) const { return used_[step]; }

  private:
    const GoldenTrajectory& trajectory_;
    Deviation& deviation_;
    std::vector<size_t> used_;
};

Deviation replayTrajectory(const GoldenSamplerFile& file, const GoldenRun& run,
                           const GoldenTrajectory& trajectory) {
    Deviation dev;
    const bool main = trajectory.dtype == torch::kFloat64;
    const ToyModelParams toy = file.toyModel;
    Denoiser model = [&toy](const torch::Tensor& x, const torch::Tensor& t) {
        const torch::Tensor tt = t.to(torch::kFloat64);
        const double t0 = tt[0].item<double>();
        if (!torch::all(tt == t0).item<bool>())
            throw std::runtime_error("toy model: timesteps differ across the batch");
        return toy(x, t0);
    };
    ReplayNoise replay(trajectory, dev);
    NoiseSource noise = [&replay](int step, at::IntArrayRef shape, at::ScalarType dtype) {
        return replay.draw(step, shape, dtype);
    };
    Trace trace;
    const torch::Tensor initial = run.initialNoise.to(trajectory.dtype);
    const torch::Tensor final = sample(run.config, model, initial, noise, {}, &trace);

    if (trace.timesteps.size() != run.timesteps.size()) {
        dev.update(kInf, "set_timesteps.timesteps (count)");
        return dev;
    }
    for (size_t i = 0; i < run.timesteps.size(); ++i)
        dev.update(scalarDeviation(trace.timesteps[i], run.timesteps[i]),
                   "set_timesteps.timesteps[" + std::to_string(i) + "]");
    if (!run.sigmas.empty()) {
        if (trace.sigmas.size() != run.sigmas.size()) {
            dev.update(kInf, "set_timesteps.sigmas (count)");
            return dev;
        }
        for (size_t i = 0; i < run.sigmas.size(); ++i)
            dev.update(scalarDeviation(trace.sigmas[i], run.sigmas[i]),
                       "set_timesteps.sigmas[" + std::to_string(i) + "]");
    }
    dev.update(scalarDeviation(trace.initNoiseSigma, run.initNoiseSigma), "init_noise_sigma");
    if (main) dev.update(tensorDeviation(trace.initialSample, run.initialSample), "initial_sample");

    if (!run.variances.empty() && main) {
        DdpmScheduler ddpm(run.config);
        for (int i = 0; i < ddpm.numSteps(); ++i)
            dev.update(scalarDeviation(ddpm.variance(i), run.variances[static_cast<size_t>(i)]),
                       "per_step_variance_fixed_small[" + std::to_string(i) + "]");
    }
    for (size_t i = 0; i < trajectory.steps.size(); ++i) {
        const GoldenStep& ref = trajectory.steps[i];
        const TraceStep& got = trace.steps[i];
        const std::string p = "steps[" + std::to_string(i) + "].";
        dev.update(scalarDeviation(got.timestep, ref.timestep), p + "timestep");
        if (ref.sigma)
            dev.update(got.sigma ? scalarDeviation(*got.sigma, *ref.sigma) : kInf, p + "sigma");
        if (ref.sigmaNext)
            dev.update(got.sigmaNext ? scalarDeviation(*got.sigmaNext, *ref.sigmaNext) : kInf,
                       p + "sigma_next");
        dev.update(tensorDeviation(got.modelInput, ref.modelInput), p + "model_input");
        dev.update(tensorDeviation(got.modelOutput, ref.modelOutput), p + "model_output");
        dev.update(tensorDeviation(got.x0Pred, ref.x0Pred), p + "x0_pred");
        dev.update(tensorDeviation(got.prevSample, ref.prevSample), p + "prev_sample");
        if (ref.solverOrder && *ref.solverOrder != got.solverOrder)
            dev.update(kInf, p + "solver_order_used");
        if (replay.used(i) != ref.noise.size()) dev.update(kInf, p + "noise_drawn (count)");
        if (got.prevSample.scalar_type() != trajectory.dtype)
            dev.update(kInf, p + "prev_sample dtype");
    }
    dev.update(tensorDeviation(final, trajectory.finalSample), "final_sample");
    return dev;
}

}  // namespace

void Deviation::update(double v, const std::string& at) {
    if (std::isnan(v)) v = kInf;
    if (v > value || where.empty()) {
        value = std::max(value, v);
        where = at;
    }
}

double GoldenReport::maxDeviation() const {
    double m = 0.0;
    for (const auto& e : entries) m = std::max(m, e.deviation.value);
    return m;
}

GoldenReport replayGoldenSamplerFile(const GoldenSamplerFile& file) {
    GoldenReport report;
    for (const GoldenRun& run : file.runs) {
        report.entries.push_back({run.label + " float64", replayTrajectory(file, run, run.main)});
        if (run.float32)
            report.entries.push_back(
                {run.label + " float32", replayTrajectory(file, run, *run.float32)});
    }
    return report;
}

GoldenReport checkGoldenScheduleFile(const nlohmann::json& doc, const std::string& name) {
    using nlohmann::json;
    NoiseScheduleConfig config;
    const std::string cp = name + ".config";
    const json& c = jsonf::field(doc, "config", name);
    config.numTrainTimesteps = jsonf::integer(jsonf::field(c, "num_train_timesteps", cp),
                                              cp + ".num_train_timesteps", 2, 100000);
    config.betaStart = jsonf::number(jsonf::field(c, "beta_start", cp), cp + ".beta_start");
    config.betaEnd = jsonf::number(jsonf::field(c, "beta_end", cp), cp + ".beta_end");
    try {
        config.betaSchedule = parseBetaSchedule(
            jsonf::string(jsonf::field(c, "beta_schedule", cp), cp + ".beta_schedule"));
        config.validate();
    } catch (const std::invalid_argument& e) {
        jsonf::fail(cp, e.what());
    }
    config.zeroTerminalSnr = jsonf::boolean(jsonf::field(c, "rescale_betas_zero_snr", cp),
                                            cp + ".rescale_betas_zero_snr");
    const NoiseSchedule schedule(config);
    const auto n = static_cast<size_t>(config.numTrainTimesteps);

    GoldenReport report;
    const auto compare = [&](const std::string& label, const json& value,
                             const torch::Tensor& ours) {
        const std::vector<double> ref = jsonf::numbers(value, name + "." + label, n);
        if (ref.size() != n)
            jsonf::fail(name + "." + label, "must have " + std::to_string(n) + " entries");
        const torch::Tensor o = ours.to(torch::kFloat64).contiguous();
        Deviation d;
        for (size_t i = 0; i < n; ++i)
            d.update(scalarDeviation(o[static_cast<int64_t>(i)].item<double>(), ref[i]),
                     "[" + std::to_string(i) + "]");
        report.entries.push_back({label, d});
    };
    const auto vec = [](const std::vector<float>& v) {
        return torch::tensor(std::vector<double>(v.begin(), v.end()), torch::kFloat64);
    };
    compare("betas_before_rescale_float32", jsonf::field(doc, "betas_before_rescale_float32", name),
            schedule.betasBeforeRescale());
    compare("betas_float32", jsonf::field(doc, "betas_float32", name), schedule.betas());
    compare("alphas_float32", jsonf::field(doc, "alphas_float32", name), schedule.alphas());
    compare("alphas_cumprod_raw_float32", jsonf::field(doc, "alphas_cumprod_raw_float32", name),
            schedule.alphasCumprod());
    const json& used = jsonf::field(doc, "alphas_cumprod_used_by_scheduler", name);
    for (const char* cls : {"DDPMScheduler", "DDIMScheduler"})
        compare(std::string("alphas_cumprod_used_by_scheduler.") + cls,
                jsonf::field(used, cls, name + ".alphas_cumprod_used_by_scheduler"),
                schedule.alphasCumprod());
    for (const char* cls : {"DPMSolverMultistepScheduler", "EulerDiscreteScheduler"})
        compare(std::string("alphas_cumprod_used_by_scheduler.") + cls,
                jsonf::field(used, cls, name + ".alphas_cumprod_used_by_scheduler"),
                schedule.alphasCumprodTerminalFloor());
    compare("snr_raw", jsonf::field(doc, "snr_raw", name), schedule.snrTable());
    const torch::Tensor floorAc = schedule.alphasCumprodTerminalFloor().to(torch::kFloat64);
    compare("snr_with_terminal_override", jsonf::field(doc, "snr_with_terminal_override", name),
            floorAc / (1.0 - floorAc));
    compare("snr_compute_snr_float32", jsonf::field(doc, "snr_compute_snr_float32", name),
            schedule.snrTableFloat32());
    compare("karras_train_sigmas_float32", jsonf::field(doc, "karras_train_sigmas_float32", name),
            vec(schedule.trainSigmas()));
    compare("karras_train_log_sigmas_float32",
            jsonf::field(doc, "karras_train_log_sigmas_float32", name),
            vec(schedule.trainLogSigmas()));
    return report;
}

GoldenReport checkGoldenFile(const std::filesystem::path& path) {
    const nlohmann::json doc = readJsonFile(path);
    const std::string name = path.filename().string();
    if (doc.is_object() && doc.contains("betas_float32") && !doc.contains("runs"))
        return checkGoldenScheduleFile(doc, name);
    return replayGoldenSamplerFile(parseGoldenSamplerFile(doc, name));
}

}  // namespace come::diffusion

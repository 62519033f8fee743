// A small file in the golden/diffusion format whose numbers come from a float64 reference
// implementation written here from the published formulas (not from come_diffusion's code),
// with its own shape, toy-model parameters, seeds and step counts.
#include "diffusion/reference_file.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "diffusion/noise_schedule.hpp"

namespace come::test {

using come::diffusion::NoiseSchedule;
using come::diffusion::ToyModelParams;
using nlohmann::json;

namespace {

constexpr int64_t kT = 1000;
const std::vector<int64_t> kShape{1, 5, 3};
constexpr size_t kN = 15;  // elements
const ToyModelParams kToy{0.3, 700.0, 0.2, 50.0};

using Vec = std::vector<double>;

json nested(const Vec& v) {
    json out = json::array();
    json batch = json::array();
    for (int64_t r = 0; r < kShape[1]; ++r) {
        json row = json::array();
        for (int64_t c = 0; c < kShape[2]; ++c)
            row.push_back(v[static_cast<size_t>(r * kShape[2] + c)]);
        batch.push_back(row);
    }
    out.push_back(batch);
    return out;
}

Vec toy(const Vec& x, double t) {
    Vec v(kN);
    for (size_t i = 0; i < kN; ++i)
        v[i] = kToy.a * x[i] * std::cos(t / kToy.b) + kToy.c * std::sin(t / kToy.d);
    return v;
}

Vec randomVec(std::mt19937_64& rng, bool asFloat) {
    std::normal_distribution<double> n;
    Vec v(kN);
    for (double& x : v) x = asFloat ? static_cast<double>(static_cast<float>(n(rng))) : n(rng);
    return v;
}

json commonConfig() {
    return {{"num_train_timesteps", kT},
            {"beta_start", 0.00085},
            {"beta_end", 0.012},
            {"beta_schedule", "scaled_linear"},
            {"prediction_type", "v_prediction"},
            {"rescale_betas_zero_snr", true},
            {"trained_betas", nullptr}};
}

json stepRecord(size_t i, double t, const Vec& in, const Vec& out, const Vec& x0, const Vec& prev) {
    return {{"index", i},
            {"timestep", t},
            {"model_input", nested(in)},
            {"model_output", nested(out)},
            {"x0_pred", nested(x0)},
            {"prev_sample", nested(prev)},
            {"noise_drawn", json::array()}};
}

// DDIM, trailing spacing, eta 0, clip on: x0 = sqrt(a) x - sqrt(1-a) v, eps = sqrt(a) v +
// sqrt(1-a) x, x' = sqrt(a') x0 + sqrt(1-a') eps.
json ddimTrajectory(const Vec& ac, int64_t steps, const Vec& noise, Vec& timesteps) {
    timesteps.clear();
    for (int64_t k = 0; k < steps; ++k)
        timesteps.push_back(std::nearbyint(kT - k * (static_cast<double>(kT) / steps)) - 1);
    json out = {{"steps", json::array()}};
    Vec x = noise;
    for (size_t i = 0; i < timesteps.size(); ++i) {
        const auto t = static_cast<int64_t>(timesteps[i]);
        const int64_t prev = t - kT / steps;
        const double a = ac[static_cast<size_t>(t)],
                     ap = prev >= 0 ? ac[static_cast<size_t>(prev)] : 1.0;
        const Vec v = toy(x, static_cast<double>(t));
        Vec x0(kN), next(kN);
        for (size_t j = 0; j < kN; ++j) {
            x0[j] = std::clamp(std::sqrt(a) * x[j] - std::sqrt(1 - a) * v[j], -1.0, 1.0);
            const double eps = std::sqrt(a) * v[j] + std::sqrt(1 - a) * x[j];
            next[j] = std::sqrt(ap) * x0[j] + std::sqrt(1 - ap) * eps;
        }
        out["steps"].push_back(stepRecord(i, static_cast<double>(t), x, v, x0, next));
        x = next;
    }
    out["final_sample"] = nested(x);
    return out;
}

// DPM-Solver++ SDE, 2nd order (midpoint), Karras sigmas (rho 7), final sigma 0, float64.
json dpmSdeTrajectory(const Vec& ac, int64_t steps, const Vec& noise, std::mt19937_64& rng,
                      Vec& timesteps, Vec& sigmasOut) {
    Vec sig(kT), logSig(kT);
    for (int64_t j = 0; j < kT; ++j) {
        const double a = j == kT - 1 ? std::ldexp(1.0, -24) : ac[static_cast<size_t>(j)];
        sig[static_cast<size_t>(j)] = static_cast<float>(std::sqrt((1 - a) / a));
        logSig[static_cast<size_t>(j)] = std::log(sig[static_cast<size_t>(j)]);
    }
    const double lo = std::pow(sig.front(), 1 / 7.0), hi = std::pow(sig.back(), 1 / 7.0);
    timesteps.clear();
    sigmasOut.clear();
    for (int64_t i = 0; i < steps; ++i) {
        const double s = std::pow(hi + (static_cast<double>(i) / (steps - 1)) * (lo - hi), 7.0);
        const double ls = std::log(s);
        size_t j = 0;
        while (j + 2 < sig.size() && logSig[j + 1] <= ls) ++j;
        const double w = std::clamp((ls - logSig[j]) / (logSig[j + 1] - logSig[j]), 0.0, 1.0);
        timesteps.push_back(std::nearbyint(static_cast<double>(j) + w));
        sigmasOut.push_back(static_cast<float>(s));
    }
    sigmasOut.push_back(0.0);
    const auto alphaOf = [](double s) { return 1 / std::sqrt(1 + s * s); };
    const auto lambdaOf = [&](double s) { return std::log(alphaOf(s)) - std::log(s * alphaOf(s)); };

    json out = {{"steps", json::array()}};
    Vec x = noise, x0Prev;
    for (size_t i = 0; i < timesteps.size(); ++i) {
        const double s = sigmasOut[i], sn = sigmasOut[i + 1];
        const Vec v = toy(x, timesteps[i]);
        const Vec z = randomVec(rng, true);
        Vec x0(kN), next(kN);
        for (size_t k = 0; k < kN; ++k) x0[k] = alphaOf(s) * x[k] - s * alphaOf(s) * v[k];
        const bool firstOrder = i == 0 || i + 1 == timesteps.size();
        if (sn == 0.0) {
            next = x0;
        } else {
            const double h = lambdaOf(sn) - lambdaOf(s);
            const double an = alphaOf(sn), stn = sn * an, st = s * alphaOf(s);
            const double r0 = firstOrder ? 1.0 : (lambdaOf(s) - lambdaOf(sigmasOut[i - 1])) / h;
            for (size_t k = 0; k < kN; ++k) {
                next[k] = stn / st * std::exp(-h) * x[k] + an * (1 - std::exp(-2 * h)) * x0[k] +
                          stn * std::sqrt(1 - std::exp(-2 * h)) * z[k];
                if (!firstOrder)
                    next[k] += 0.5 * an * (1 - std::exp(-2 * h)) * (x0[k] - x0Prev[k]) / r0;
            }
        }
        json rec = stepRecord(i, timesteps[i], x, v, x0, next);
        rec["sigma"] = s;
        rec["sigma_next"] = sn;
        rec["solver_order_used"] = firstOrder ? 1 : 2;
        rec["noise_drawn"].push_back(
            {{"dtype", "float32"}, {"shape", kShape}, {"values", nested(z)}});
        out["steps"].push_back(rec);
        x0Prev = x0;
        x = next;
    }
    out["final_sample"] = nested(x);
    return out;
}

}  // namespace

json makeGoldenReferenceFile() {
    const NoiseSchedule schedule;  // float32 alpha_bar, checked against schedule.json elsewhere
    Vec ac(static_cast<size_t>(kT));
    for (int64_t t = 0; t < kT; ++t) ac[static_cast<size_t>(t)] = schedule.alphaBar(t);
    std::mt19937_64 rng(2024);
    json doc = {
        {"sample_shape", kShape},
        {"toy_model", {{"params", {{"a", kToy.a}, {"b", kToy.b}, {"c", kToy.c}, {"d", kToy.d}}}}},
        {"runs", json::array()}};
    {
        const Vec noise = randomVec(rng, false);
        Vec ts;
        json traj = ddimTrajectory(ac, 7, noise, ts);
        json config = commonConfig();
        config["timestep_spacing"] = "trailing";
        config["clip_sample"] = true;
        json run = {{"label", "ddim_trailing_7"},
                    {"scheduler_class", "DDIMScheduler"},
                    {"config", config},
                    {"num_inference_steps", 7},
                    {"set_timesteps", {{"timesteps", ts}}},
                    {"init_noise_sigma", 1.0},
                    {"step_kwargs", {{"eta", 0.0}}},
                    {"initial_noise", nested(noise)},
                    {"initial_sample", nested(noise)},
                    {"steps", traj["steps"]},
                    {"final_sample", traj["final_sample"]}};
        // The same float64 numbers stand in for a float32 run: float32 rounding stays far below
        // the tolerance.
        run["float32_run"] = traj;
        doc["runs"].push_back(run);
    }
    {
        const Vec noise = randomVec(rng, false);
        Vec ts, sigmas;
        json traj = dpmSdeTrajectory(ac, 7, noise, rng, ts, sigmas);
        json config = commonConfig();
        config["algorithm_type"] = "sde-dpmsolver++";
        config["solver_order"] = 2;
        config["use_karras_sigmas"] = true;
        config["final_sigmas_type"] = "zero";
        json run = {{"label", "dpm_sde_7"},
                    {"scheduler_class", "DPMSolverMultistepScheduler"},
                    {"config", config},
                    {"num_inference_steps", 7},
                    {"set_timesteps", {{"timesteps", ts}, {"sigmas", sigmas}}},
                    {"init_noise_sigma", 1.0},
                    {"step_kwargs", json::object()},
                    {"initial_noise", nested(noise)},
                    {"initial_sample", nested(noise)},
                    {"steps", traj["steps"]},
                    {"final_sample", traj["final_sample"]}};
        doc["runs"].push_back(run);
    }
    return doc;
}

}  // namespace come::test

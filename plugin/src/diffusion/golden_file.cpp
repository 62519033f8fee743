#include "diffusion/golden_file.hpp"

#include <cmath>

#include "come/skeleton/atomic_file.hpp"
#include "diffusion/diffusers_config.hpp"
#include "diffusion/json_fields.hpp"

namespace come::diffusion {

namespace {

using nlohmann::json;
constexpr size_t kMaxRuns = 256;
constexpr size_t kMaxSteps = 1000;
constexpr int64_t kMaxElements = 1 << 20;

std::string at(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
}

at::ScalarType parseDtype(const json& v, const std::string& path) {
    const std::string s = jsonf::string(v, path);
    if (s == "float32") return torch::kFloat32;
    if (s == "float64") return torch::kFloat64;
    jsonf::fail(path, "unsupported dtype '" + s + "'");
}

std::vector<GoldenNoise> parseNoise(const json& list, at::IntArrayRef shape,
                                    const std::string& path) {
    jsonf::array(list, path, 16);
    std::vector<GoldenNoise> out;
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string p = at(path, i);
        const json& record = list[i];
        GoldenNoise n;
        n.dtype = parseDtype(jsonf::field(record, "dtype", p), p + ".dtype");
        const json& shapeJson = jsonf::field(record, "shape", p);
        std::vector<int64_t> recorded;
        jsonf::array(shapeJson, p + ".shape", 8);
        for (size_t k = 0; k < shapeJson.size(); ++k)
            recorded.push_back(jsonf::integer(shapeJson[k], at(p + ".shape", k), 1, kMaxElements));
        if (at::IntArrayRef(recorded) != shape)
            jsonf::fail(p + ".shape", "is " + c10::str(at::IntArrayRef(recorded)) +
                                          ", the sample shape is " + c10::str(shape));
        n.values =
            jsonf::tensor(jsonf::field(record, "values", p), shape, p + ".values").to(n.dtype);
        out.push_back(std::move(n));
    }
    return out;
}

GoldenTrajectory parseTrajectory(const json& object, at::ScalarType dtype, at::IntArrayRef shape,
                                 size_t expectedSteps, bool hasSigmas, const std::string& path) {
    GoldenTrajectory out;
    out.dtype = dtype;
    const std::string stepsPath = path + ".steps";
    const json& steps = jsonf::array(jsonf::field(object, "steps", path), stepsPath, kMaxSteps);
    if (steps.size() != expectedSteps)
        jsonf::fail(stepsPath, "has " + std::to_string(steps.size()) +
                                   " steps, set_timesteps has " + std::to_string(expectedSteps));
    for (size_t i = 0; i < steps.size(); ++i) {
        const std::string p = at(stepsPath, i);
        const json& s = steps[i];
        GoldenStep step;
        step.index = static_cast<int>(jsonf::integer(jsonf::field(s, "index", p), p + ".index", 0,
                                                     static_cast<int64_t>(kMaxSteps)));
        if (step.index != static_cast<int>(i)) jsonf::fail(p + ".index", "out of order");
        step.timestep = jsonf::number(jsonf::field(s, "timestep", p), p + ".timestep");
        if (hasSigmas) {
            step.sigma = jsonf::number(jsonf::field(s, "sigma", p), p + ".sigma");
            step.sigmaNext = jsonf::number(jsonf::field(s, "sigma_next", p), p + ".sigma_next");
        }
        step.modelInput =
            jsonf::tensor(jsonf::field(s, "model_input", p), shape, p + ".model_input");
        step.modelOutput =
            jsonf::tensor(jsonf::field(s, "model_output", p), shape, p + ".model_output");
        step.x0Pred = jsonf::tensor(jsonf::field(s, "x0_pred", p), shape, p + ".x0_pred");
        step.prevSample =
            jsonf::tensor(jsonf::field(s, "prev_sample", p), shape, p + ".prev_sample");
        if (const json* order = jsonf::optionalField(s, "solver_order_used", p))
            step.solverOrder =
                static_cast<int>(jsonf::integer(*order, p + ".solver_order_used", 1, 3));
        step.noise = parseNoise(jsonf::field(s, "noise_drawn", p), shape, p + ".noise_drawn");
        out.steps.push_back(std::move(step));
    }
    out.finalSample =
        jsonf::tensor(jsonf::field(object, "final_sample", path), shape, path + ".final_sample");
    return out;
}

GoldenRun parseRun(const json& r, at::IntArrayRef shape, const std::string& basePath) {
    GoldenRun run;
    run.label = jsonf::string(jsonf::field(r, "label", basePath), basePath + ".label");
    const std::string path = basePath + " (" + run.label + ")";
    run.path = path;
    run.schedulerClass =
        jsonf::string(jsonf::field(r, "scheduler_class", path), path + ".scheduler_class");
    const int64_t steps =
        jsonf::integer(jsonf::field(r, "num_inference_steps", path), path + ".num_inference_steps",
                       1, static_cast<int64_t>(kMaxSteps));
    const json* kwargs = jsonf::optionalField(r, "step_kwargs", path);
    run.config = samplerConfigFromDiffusers(run.schedulerClass, jsonf::field(r, "config", path),
                                            steps, kwargs ? *kwargs : json(), path);

    const std::string setPath = path + ".set_timesteps";
    const json& set = jsonf::field(r, "set_timesteps", path);
    run.timesteps =
        jsonf::numbers(jsonf::field(set, "timesteps", setPath), setPath + ".timesteps", kMaxSteps);
    if (run.timesteps.size() != static_cast<size_t>(steps))
        jsonf::fail(setPath + ".timesteps", "has " + std::to_string(run.timesteps.size()) +
                                                " entries for " + std::to_string(steps) + " steps");
    const bool hasSigmas = run.config.kind == SamplerKind::DpmppSde ||
                           run.config.kind == SamplerKind::DpmppOde ||
                           run.config.kind == SamplerKind::Euler;
    if (hasSigmas) {
        run.sigmas = jsonf::numbers(jsonf::field(set, "sigmas", setPath), setPath + ".sigmas",
                                    kMaxSteps + 1);
        if (run.sigmas.size() != run.timesteps.size() + 1)
            jsonf::fail(setPath + ".sigmas", "must have one entry more than the timesteps");
    }
    run.initNoiseSigma =
        jsonf::number(jsonf::field(r, "init_noise_sigma", path), path + ".init_noise_sigma");
    run.initialNoise =
        jsonf::tensor(jsonf::field(r, "initial_noise", path), shape, path + ".initial_noise");
    run.initialSample =
        jsonf::tensor(jsonf::field(r, "initial_sample", path), shape, path + ".initial_sample");
    run.main = parseTrajectory(r, torch::kFloat64, shape, run.timesteps.size(), hasSigmas, path);
    if (const json* f32 = jsonf::optionalField(r, "float32_run", path))
        run.float32 = parseTrajectory(*f32, torch::kFloat32, shape, run.timesteps.size(), hasSigmas,
                                      path + ".float32_run");
    if (const json* v = jsonf::optionalField(r, "per_step_variance_fixed_small", path)) {
        run.variances = jsonf::numbers(*v, path + ".per_step_variance_fixed_small", kMaxSteps);
        if (run.variances.size() != run.timesteps.size())
            jsonf::fail(path + ".per_step_variance_fixed_small", "must have one entry per step");
    }
    return run;
}

}  // namespace

torch::Tensor ToyModelParams::operator()(const torch::Tensor& x, double t) const {
    return (x * a) * std::cos(t / b) + c * std::sin(t / d);
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
    const std::string text = readFileLimited(path, size_t{256} << 20);
    try {
        return json::parse(text);
    } catch (const json::parse_error& e) {
        throw jsonf::FormatError(path.string() + ": invalid JSON: " + e.what());
    }
}

GoldenSamplerFile parseGoldenSamplerFile(const nlohmann::json& document, const std::string& name) {
    GoldenSamplerFile file;
    file.name = name;
    const json& shape =
        jsonf::array(jsonf::field(document, "sample_shape", name), name + ".sample_shape", 8);
    if (shape.empty()) jsonf::fail(name + ".sample_shape", "must not be empty");
    int64_t elements = 1;
    for (size_t i = 0; i < shape.size(); ++i) {
        file.sampleShape.push_back(
            jsonf::integer(shape[i], at(name + ".sample_shape", i), 1, kMaxElements));
        elements *= file.sampleShape.back();
        if (elements > kMaxElements)
            jsonf::fail(name + ".sample_shape",
                        "more than " + std::to_string(kMaxElements) + " elements");
    }
    const std::string toyPath = name + ".toy_model";
    const json& toy = jsonf::field(document, "toy_model", name);
    const json& params = jsonf::field(toy, "params", toyPath);
    const std::string pp = toyPath + ".params";
    file.toyModel.a = jsonf::number(jsonf::field(params, "a", pp), pp + ".a");
    file.toyModel.b = jsonf::number(jsonf::field(params, "b", pp), pp + ".b");
    file.toyModel.c = jsonf::number(jsonf::field(params, "c", pp), pp + ".c");
    file.toyModel.d = jsonf::number(jsonf::field(params, "d", pp), pp + ".d");
    if (file.toyModel.b == 0.0) jsonf::fail(pp + ".b", "must not be 0");
    if (file.toyModel.d == 0.0) jsonf::fail(pp + ".d", "must not be 0");

    const json& runs = jsonf::array(jsonf::field(document, "runs", name), name + ".runs", kMaxRuns);
    if (runs.empty()) jsonf::fail(name + ".runs", "no runs");
    for (size_t i = 0; i < runs.size(); ++i)
        file.runs.push_back(parseRun(runs[i], file.sampleShape, at(name + ".runs", i)));
    return file;
}

}  // namespace come::diffusion

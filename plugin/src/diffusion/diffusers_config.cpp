#include "diffusion/diffusers_config.hpp"

#include <cmath>
#include <set>

#include "diffusion/json_fields.hpp"

namespace come::diffusion {

namespace {

using nlohmann::json;

class ConfigReader {
  public:
    ConfigReader(const json& config, std::string path) : config_(config), path_(std::move(path)) {
        if (!config.is_object()) jsonf::fail(path_, "expected an object");
    }
    std::string where(const std::string& key) const { return path_ + "." + key; }
    const json* get(const std::string& key) const {
        const json* v = jsonf::optionalField(config_, key, path_);
        return (v && v->is_null()) ? nullptr : v;
    }
    std::string str(const std::string& key, const std::string& fallback) const {
        const json* v = get(key);
        return v ? jsonf::string(*v, where(key)) : fallback;
    }
    bool flag(const std::string& key, bool fallback) const {
        const json* v = get(key);
        return v ? jsonf::boolean(*v, where(key)) : fallback;
    }
    double num(const std::string& key, double fallback) const {
        const json* v = get(key);
        return v ? jsonf::number(*v, where(key)) : fallback;
    }
    int64_t integer(const std::string& key, int64_t fallback, int64_t min, int64_t max) const {
        const json* v = get(key);
        return v ? jsonf::integer(*v, where(key), min, max) : fallback;
    }
    // A setting this implementation does not have: only its default value is accepted.
    void requireFlag(const std::string& key, bool expected) const {
        if (flag(key, expected) != expected)
            jsonf::fail(where(key),
                        std::string("only ") + (expected ? "true" : "false") + " is supported");
    }
    void requireString(const std::string& key, const std::set<std::string>& allowed,
                       const std::string& fallback) const {
        const std::string v = str(key, fallback);
        if (!allowed.count(v)) jsonf::fail(where(key), "unsupported value '" + v + "'");
    }
    void requireNull(const std::string& key) const {
        if (get(key)) jsonf::fail(where(key), "only null is supported");
    }

  private:
    const json& config_;
    std::string path_;
};

void readCommon(const ConfigReader& c, SamplerConfig& out) {
    out.schedule.numTrainTimesteps = c.integer("num_train_timesteps", 1000, 2, 100000);
    out.schedule.betaStart = c.num("beta_start", 0.0001);
    out.schedule.betaEnd = c.num("beta_end", 0.02);
    try {
        out.schedule.betaSchedule = parseBetaSchedule(c.str("beta_schedule", "linear"));
    } catch (const std::invalid_argument& e) {
        jsonf::fail(c.where("beta_schedule"), e.what());
    }
    c.requireNull("trained_betas");
    out.schedule.zeroTerminalSnr = c.flag("rescale_betas_zero_snr", false);
    const std::string prediction = c.str("prediction_type", "epsilon");
    if (prediction == "v_prediction")
        out.prediction = PredictionType::V;
    else if (prediction == "epsilon")
        out.prediction = PredictionType::Epsilon;
    else if (prediction == "sample")
        out.prediction = PredictionType::Sample;
    else
        jsonf::fail(c.where("prediction_type"), "unsupported value '" + prediction + "'");
    c.requireFlag("thresholding", false);
    out.stepsOffset = c.integer("steps_offset", 0, 0, out.schedule.numTrainTimesteps - 1);
}

void readSpacing(const ConfigReader& c, SamplerConfig& out, const std::string& fallback) {
    try {
        out.spacing = parseTimestepSpacing(c.str("timestep_spacing", fallback));
    } catch (const std::invalid_argument& e) {
        jsonf::fail(c.where("timestep_spacing"), e.what());
    }
}

void readClip(const ConfigReader& c, SamplerConfig& out) {
    out.clipSample = c.flag("clip_sample", true);
    out.clipSampleRange = c.num("clip_sample_range", 1.0);
    if (out.clipSampleRange <= 0.0) jsonf::fail(c.where("clip_sample_range"), "must be > 0");
}

FinalSigmas readFinalSigmas(const ConfigReader& c) {
    const std::string v = c.str("final_sigmas_type", "zero");
    if (v == "zero") return FinalSigmas::Zero;
    if (v == "sigma_min") return FinalSigmas::SigmaMin;
    jsonf::fail(c.where("final_sigmas_type"), "unsupported value '" + v + "'");
}

void readDpmSolver(const ConfigReader& c, SamplerConfig& out) {
    const std::string algorithm = c.str("algorithm_type", "dpmsolver++");
    if (algorithm == "sde-dpmsolver++")
        out.kind = SamplerKind::DpmppSde;
    else if (algorithm == "dpmsolver++")
        out.kind = SamplerKind::DpmppOde;
    else
        jsonf::fail(c.where("algorithm_type"), "unsupported value '" + algorithm + "'");
    out.solverOrder = static_cast<int>(c.integer("solver_order", 2, 1, 3));
    if (out.solverOrder > 2)
        jsonf::fail(c.where("solver_order"), "only orders 1 and 2 are supported");
    c.requireString("solver_type", {"midpoint"}, "midpoint");
    out.lowerOrderFinal = c.flag("lower_order_final", true);
    out.eulerAtFinal = c.flag("euler_at_final", false);
    // The Karras grid is the only sigma grid implemented.
    c.requireFlag("use_karras_sigmas", true);
    for (const char* key : {"use_exponential_sigmas", "use_beta_sigmas", "use_lu_lambdas",
                            "use_flow_sigmas", "use_dynamic_shifting"})
        c.requireFlag(key, false);
    c.requireNull("variance_type");
    out.finalSigmas = readFinalSigmas(c);
    // lambda_min_clipped only trims the non-Karras grid; any value is accepted but must be valid.
    if (const json* v = c.get("lambda_min_clipped"))
        if (!(v->is_string() && v->get<std::string>() == "-inf") && !v->is_number())
            jsonf::fail(c.where("lambda_min_clipped"), "expected a number or \"-inf\"");
    readSpacing(c, out, "linspace");
}

void readDdim(const ConfigReader& c, SamplerConfig& out) {
    out.kind = SamplerKind::Ddim;
    readClip(c, out);
    out.setAlphaToOne = c.flag("set_alpha_to_one", true);
    readSpacing(c, out, "leading");
}

void readDdpm(const ConfigReader& c, SamplerConfig& out) {
    out.kind = SamplerKind::Ddpm;
    readClip(c, out);
    c.requireString("variance_type", {"fixed_small"}, "fixed_small");
    readSpacing(c, out, "leading");
}

void readEuler(const ConfigReader& c, SamplerConfig& out) {
    out.kind = SamplerKind::Euler;
    c.requireFlag("use_karras_sigmas", true);
    c.requireFlag("use_exponential_sigmas", false);
    c.requireFlag("use_beta_sigmas", false);
    c.requireString("interpolation_type", {"linear"}, "linear");
    c.requireString("timestep_type", {"discrete"}, "discrete");
    if (const json* v = c.get("sigma_min"))
        out.karrasSigmaMin = jsonf::number(*v, c.where("sigma_min"));
    if (const json* v = c.get("sigma_max"))
        out.karrasSigmaMax = jsonf::number(*v, c.where("sigma_max"));
    out.finalSigmas = readFinalSigmas(c);
    readSpacing(c, out, "linspace");
}

void readStepKwargs(const json& kwargs, const std::string& path, SamplerConfig& out) {
    if (kwargs.is_null()) return;
    if (!kwargs.is_object()) jsonf::fail(path, "expected an object");
    for (const auto& [key, value] : kwargs.items()) {
        const std::string where = path + "." + key;
        if (key == "eta" && out.kind == SamplerKind::Ddim) {
            out.eta = jsonf::number(value, where);
            if (out.eta < 0.0) jsonf::fail(where, "must be >= 0");
        } else if (key == "s_churn" && out.kind == SamplerKind::Euler) {
            if (jsonf::number(value, where) != 0.0) jsonf::fail(where, "only 0 is supported");
        } else if (key == "use_clipped_model_output" && out.kind == SamplerKind::Ddim) {
            if (jsonf::boolean(value, where)) jsonf::fail(where, "only false is supported");
        } else {
            jsonf::fail(where, "unsupported step() argument");
        }
    }
}

}  // namespace

SamplerConfig samplerConfigFromDiffusers(const std::string& schedulerClass,
                                         const nlohmann::json& config, int64_t numInferenceSteps,
                                         const nlohmann::json& stepKwargs,
                                         const std::string& path) {
    SamplerConfig out;
    const ConfigReader reader(config, path + ".config");
    readCommon(reader, out);
    if (schedulerClass == "DPMSolverMultistepScheduler")
        readDpmSolver(reader, out);
    else if (schedulerClass == "DDIMScheduler")
        readDdim(reader, out);
    else if (schedulerClass == "DDPMScheduler")
        readDdpm(reader, out);
    else if (schedulerClass == "EulerDiscreteScheduler")
        readEuler(reader, out);
    else
        jsonf::fail(path + ".scheduler_class", "unsupported scheduler '" + schedulerClass + "'");
    readStepKwargs(stepKwargs, path + ".step_kwargs", out);
    out.steps = numInferenceSteps;
    try {
        out.validate();
    } catch (const std::invalid_argument& e) {
        jsonf::fail(path, e.what());
    }
    return out;
}

}  // namespace come::diffusion

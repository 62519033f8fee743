#include "train/train_config.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

namespace come::train {

namespace {

void require(bool ok, const std::string& field, const std::string& what) {
    if (!ok) throw std::runtime_error("training config: " + field + " " + what);
}

}  // namespace

void TrainConfig::validate() const {
    constexpr int64_t kMaxSteps = int64_t(1) << 40;
    require(steps >= 1 && steps <= kMaxSteps, "steps", "must be in [1, 2^40]");
    require(batchSize >= 1 && batchSize <= (1 << 20), "batch_size", "must be in [1, 2^20]");
    require(warmupSteps >= 0 && warmupSteps <= kMaxSteps, "warmup_steps", "must be >= 0");
    require(std::isfinite(clipGradNorm) && clipGradNorm >= 0, "clip_grad_norm", "must be >= 0");
    require(std::isfinite(emaDecay) && emaDecay >= 0 && emaDecay < 1, "ema_decay",
            "must be in [0, 1)");
    require(logEvery >= 1 && logEvery <= kMaxSteps, "log_every", "must be >= 1");
    require(valEvery >= 0 && valEvery <= kMaxSteps, "val_every", "must be >= 0");
    require(checkpointEvery >= 1 && checkpointEvery <= kMaxSteps, "checkpoint_every",
            "must be >= 1");
    require(keepCheckpoints >= 1 && keepCheckpoints <= 1000, "keep_checkpoints",
            "must be in [1, 1000]");
    require(threads >= 0 && threads <= 1024, "threads", "must be in [0, 1024]");
    require(device == "cpu" || device == "cuda" || device.rfind("cuda:", 0) == 0, "device",
            "must be cpu, cuda or cuda:N");
    require(distributedBackend == "auto" || distributedBackend == "gloo" ||
                distributedBackend == "nccl",
            "distributed_backend", "must be auto, gloo or nccl");
    schedule().validate();
    adamW().validate();
}

LrSchedule TrainConfig::schedule() const {
    return LrSchedule{lr, warmupSteps, steps, lrFloorRatio};
}

AdamWConfig TrainConfig::adamW() const {
    return AdamWConfig{lr, beta1, beta2, eps, weightDecay, decayVectors};
}

nlohmann::json TrainConfig::toJson() const {
    return {{"steps", steps},
            {"batch_size", batchSize},
            {"lr", lr},
            {"warmup_steps", warmupSteps},
            {"lr_floor_ratio", lrFloorRatio},
            {"weight_decay", weightDecay},
            {"beta1", beta1},
            {"beta2", beta2},
            {"eps", eps},
            {"decay_vectors", decayVectors},
            {"clip_grad_norm", clipGradNorm},
            {"ema_decay", emaDecay},
            {"validate_with_ema", validateWithEma},
            {"log_every", logEvery},
            {"val_every", valEvery},
            {"checkpoint_every", checkpointEvery},
            {"keep_checkpoints", keepCheckpoints},
            {"seed", seed},
            {"threads", threads},
            {"device", device},
            {"distributed_backend", distributedBackend},
            {"plot_log_scale", plotLogScale},
            {"progress", progress}};
}

TrainConfig TrainConfig::fromJson(const nlohmann::json& j, const std::string& source) {
    if (!j.is_object()) throw std::runtime_error(source + ": training config is not an object");
    TrainConfig c;
    using Setter = std::function<void(const nlohmann::json&, const std::string&)>;
    auto integer = [](auto& field, int64_t lo, int64_t hi) -> Setter {
        return [&field, lo, hi](const nlohmann::json& v, const std::string& where) {
            if (!v.is_number_integer()) throw std::runtime_error(where + " must be an integer");
            // Read as signed or unsigned as stored, so huge values are caught rather than wrapped.
            const bool fits = v.is_number_unsigned()
                                  ? v.get<uint64_t>() <= static_cast<uint64_t>(hi)
                                  : v.get<int64_t>() >= lo && v.get<int64_t>() <= hi;
            if (!fits)
                throw std::runtime_error(where + " must be in [" + std::to_string(lo) + ", " +
                                         std::to_string(hi) + "]");
            field = static_cast<std::remove_reference_t<decltype(field)>>(
                v.is_number_unsigned() ? static_cast<int64_t>(v.get<uint64_t>())
                                       : v.get<int64_t>());
        };
    };
    auto real = [](double& field) -> Setter {
        return [&field](const nlohmann::json& v, const std::string& where) {
            if (!v.is_number()) throw std::runtime_error(where + " must be a number");
            field = v.get<double>();
        };
    };
    auto boolean = [](bool& field) -> Setter {
        return [&field](const nlohmann::json& v, const std::string& where) {
            if (!v.is_boolean()) throw std::runtime_error(where + " must be true or false");
            field = v.get<bool>();
        };
    };
    auto text = [](std::string& field) -> Setter {
        return [&field](const nlohmann::json& v, const std::string& where) {
            if (!v.is_string() || v.get<std::string>().size() > 64)
                throw std::runtime_error(where + " must be a short string");
            field = v.get<std::string>();
        };
    };
    constexpr int64_t kBig = int64_t(1) << 40;
    const std::map<std::string, Setter> setters = {
        {"steps", integer(c.steps, 1, kBig)},
        {"batch_size", integer(c.batchSize, 1, 1 << 20)},
        {"lr", real(c.lr)},
        {"warmup_steps", integer(c.warmupSteps, 0, kBig)},
        {"lr_floor_ratio", real(c.lrFloorRatio)},
        {"weight_decay", real(c.weightDecay)},
        {"beta1", real(c.beta1)},
        {"beta2", real(c.beta2)},
        {"eps", real(c.eps)},
        {"decay_vectors", boolean(c.decayVectors)},
        {"clip_grad_norm", real(c.clipGradNorm)},
        {"ema_decay", real(c.emaDecay)},
        {"validate_with_ema", boolean(c.validateWithEma)},
        {"log_every", integer(c.logEvery, 1, kBig)},
        {"val_every", integer(c.valEvery, 0, kBig)},
        {"checkpoint_every", integer(c.checkpointEvery, 1, kBig)},
        {"keep_checkpoints", integer(c.keepCheckpoints, 1, 1000)},
        {"seed", integer(c.seed, 0, std::numeric_limits<int64_t>::max())},
        {"threads", integer(c.threads, 0, 1024)},
        {"device", text(c.device)},
        {"distributed_backend", text(c.distributedBackend)},
        {"plot_log_scale", boolean(c.plotLogScale)},
        {"progress", boolean(c.progress)},
    };
    for (auto it = j.begin(); it != j.end(); ++it) {
        auto setter = setters.find(it.key());
        if (setter == setters.end())
            throw std::runtime_error(source + ": unknown training option '" + it.key() + "'");
        setter->second(it.value(), source + ": " + it.key());
    }
    try {
        c.validate();
    } catch (const std::exception& e) {
        throw std::runtime_error(source + ": " + e.what());
    }
    return c;
}

std::vector<std::string> resumeIncompatibilities(const TrainConfig& a, const TrainConfig& b) {
    const auto ja = a.toJson(), jb = b.toJson();
    std::vector<std::string> out;
    for (const char* key :
         {"batch_size", "lr", "warmup_steps", "lr_floor_ratio", "weight_decay", "beta1", "beta2",
          "eps", "decay_vectors", "clip_grad_norm", "ema_decay", "seed"})
        if (ja[key] != jb[key]) out.push_back(key);
    return out;
}

}  // namespace come::train

#pragma once
// The generic training hyperparameters every stage shares, as a JSON object (snake_case keys,
// the paper's values as defaults). Stage configurations embed it as their "train" field.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "train/lr_schedule.hpp"
#include "train/optimizer.hpp"

namespace come::train {

struct TrainConfig {
    int64_t steps = 1000;
    int64_t batchSize = 64;      // global: split evenly over the processes
    double lr = 1e-4;            // peak learning rate
    int64_t warmupSteps = 100;   // linear warm-up, then cosine decay
    double lrFloorRatio = 0.01;  // the cosine ends at lr * lrFloorRatio
    double weightDecay = 0.01;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double eps = 1e-8;
    bool decayVectors = false;  // weight decay on biases and norm gains
    double clipGradNorm = 1.0;  // 0 = no clipping
    double emaDecay = 0.999;    // 0 = no EMA
    bool validateWithEma = true;
    int64_t logEvery = 10;
    int64_t valEvery = 500;  // 0 = never (the last step always validates when a callback is set)
    int64_t checkpointEvery = 1000;
    int keepCheckpoints = 3;
    uint64_t seed = 1;
    int threads = 0;                          // 0 = every core
    std::string device = "cpu";               // "cpu", "cuda", "cuda:N"
    std::string distributedBackend = "auto";  // "auto", "gloo", "nccl"
    bool plotLogScale = true;
    bool progress = true;

    // Throws std::runtime_error naming the field when a value is out of range.
    void validate() const;
    nlohmann::json toJson() const;
    // Strict: unknown keys and wrong types are errors naming `source` and the key; absent keys
    // keep their defaults.
    static TrainConfig fromJson(const nlohmann::json& j, const std::string& source);

    LrSchedule schedule() const;
    AdamWConfig adamW() const;
};

// The fields whose change would make a resumed run differ from an uninterrupted one (all but
// steps, intervals, threads, device and display options) that differ between `a` and `b`.
std::vector<std::string> resumeIncompatibilities(const TrainConfig& a, const TrainConfig& b);

}  // namespace come::train

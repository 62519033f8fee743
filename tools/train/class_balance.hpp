#pragma once
// Class-balanced sampling: a dataset whose contents come in very different numbers (hundreds of
// hand raises, one kick) is drawn so that rare contents are seen often enough to be learned.
// Each clip of a group of n clips weighs n^-power: power 0 keeps the data's own proportions,
// power 1 draws every group equally often, values between temper the rare groups' boost.
// Groups are the clips' content labels, or content x style (labels.tsv of the dataset).
// Configuration (a stage file's "balance" field): {"by": "none" | "content" | "content_style",
// "power": 1.0}.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace come::train {

struct BalanceConfig {
    std::string by = "none";  // "none" | "content" | "content_style"
    double power = 1.0;       // in [0, 1]

    bool enabled() const { return by != "none" && power > 0.0; }
    nlohmann::json toJson() const;
    // Strict: unknown keys, wrong types and out-of-range values are errors naming `source`.
    static BalanceConfig fromJson(const nlohmann::json& json, const std::string& source);
};

// One weight per clip (empty when balancing is off). `contents` and `styles` are per clip;
// throws naming the dataset when balancing asks for labels the clips do not have.
std::vector<double> balancedSampleWeights(const BalanceConfig& config,
                                          const std::vector<std::string>& contents,
                                          const std::vector<std::string>& styles,
                                          const std::string& datasetName);

// One line per group: its clips and its share of the draws before and after balancing, rarest
// first (printed at the start of training so the effect is visible).
std::string balanceReport(const BalanceConfig& config, const std::vector<std::string>& contents,
                          const std::vector<std::string>& styles,
                          const std::vector<double>& weights);

}  // namespace come::train

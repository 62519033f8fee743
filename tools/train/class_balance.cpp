#include "train/class_balance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace come::train {

namespace {

std::vector<std::string> groupsOf(const BalanceConfig& config,
                                  const std::vector<std::string>& contents,
                                  const std::vector<std::string>& styles) {
    std::vector<std::string> groups = contents;
    if (config.by == "content_style")
        for (size_t i = 0; i < groups.size(); ++i) groups[i] += " / " + styles[i];
    return groups;
}

}  // namespace

nlohmann::json BalanceConfig::toJson() const {
    return {{"by", by}, {"power", power}};
}

BalanceConfig BalanceConfig::fromJson(const nlohmann::json& json, const std::string& source) {
    const std::string where = source + ": balance";
    if (!json.is_object()) throw std::runtime_error(where + " is not an object");
    BalanceConfig c;
    for (const auto& [key, value] : json.items()) {
        if (key == "by") {
            if (!value.is_string()) throw std::runtime_error(where + ".by is not a string");
            c.by = value.get<std::string>();
            if (c.by != "none" && c.by != "content" && c.by != "content_style")
                throw std::runtime_error(where + ".by is '" + c.by +
                                         "', not \"none\", \"content\" or \"content_style\"");
        } else if (key == "power") {
            if (!value.is_number()) throw std::runtime_error(where + ".power is not a number");
            c.power = value.get<double>();
            if (!(c.power >= 0.0 && c.power <= 1.0))
                throw std::runtime_error(where + ".power must be in [0, 1]");
        } else {
            throw std::runtime_error(where + ": unknown field '" + key + "'");
        }
    }
    return c;
}

std::vector<double> balancedSampleWeights(const BalanceConfig& config,
                                          const std::vector<std::string>& contents,
                                          const std::vector<std::string>& styles,
                                          const std::string& datasetName) {
    if (!config.enabled()) return {};
    if (contents.size() != styles.size())
        throw std::invalid_argument("balancedSampleWeights: contents and styles differ in size");
    for (size_t i = 0; i < contents.size(); ++i)
        if (contents[i].empty() || (config.by == "content_style" && styles[i].empty()))
            throw std::runtime_error(datasetName + ": balance by " + config.by +
                                     " needs content/style labels (labels.tsv) for every "
                                     "clip; clip " +
                                     std::to_string(i) + " has none");
    const auto groups = groupsOf(config, contents, styles);
    std::map<std::string, size_t> counts;
    for (const auto& g : groups) ++counts[g];
    std::vector<double> weights;
    weights.reserve(groups.size());
    for (const auto& g : groups)
        weights.push_back(std::pow(static_cast<double>(counts[g]), -config.power));
    return weights;
}

std::string balanceReport(const BalanceConfig& config, const std::vector<std::string>& contents,
                          const std::vector<std::string>& styles,
                          const std::vector<double>& weights) {
    if (weights.empty()) return "";
    const auto groups = groupsOf(config, contents, styles);
    struct Share {
        size_t clips = 0;
        double weight = 0.0;
    };
    std::map<std::string, Share> shares;
    double total = 0.0;
    for (size_t i = 0; i < groups.size(); ++i) {
        ++shares[groups[i]].clips;
        shares[groups[i]].weight += weights[i];
        total += weights[i];
    }
    std::vector<std::pair<std::string, Share>> rows(shares.begin(), shares.end());
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& a, const auto& b) { return a.second.clips < b.second.clips; });
    std::string out = "balance by " + config.by + " (power " + std::to_string(config.power) +
                      "): " + std::to_string(rows.size()) + " groups\n";
    char line[256];
    for (const auto& [name, s] : rows) {
        std::snprintf(line, sizeof line, "  %-40s %6zu clips  %6.2f%% -> %6.2f%% of draws\n",
                      name.c_str(), s.clips, 100.0 * double(s.clips) / double(groups.size()),
                      100.0 * s.weight / total);
        out += line;
    }
    return out;
}

}  // namespace come::train

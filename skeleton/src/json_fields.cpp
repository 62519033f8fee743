#include "come/skeleton/json_fields.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <unordered_set>
#include <vector>

#include "come/skeleton/humanml3d.hpp"
#include "come/skeleton/json_depth.hpp"

namespace come::json_fields {

void fail(const std::string& name, const std::string& field, const std::string& what) {
    throw std::runtime_error(name + ": " + (field.empty() ? "" : "field " + field + ": ") + what);
}

void checkKeys(const nlohmann::json& object, const std::set<std::string>& allowed,
               const std::string& name, const std::string& prefix) {
    for (const auto& item : object.items())
        if (!allowed.count(item.key())) fail(name, prefix + item.key(), "unknown field");
}

double finiteNumber(const nlohmann::json& value, const std::string& name,
                    const std::string& field) {
    if (!value.is_number()) fail(name, field, "must be a number");
    const double v = value.get<double>();
    if (!std::isfinite(v)) fail(name, field, "must be finite");
    return v;
}

double optionalNumberIn(const nlohmann::json& object, const std::string& key, double fallback,
                        double lo, double hi, const std::string& name) {
    if (!object.contains(key)) return fallback;
    const double v = finiteNumber(object.at(key), name, key);
    if (v < lo || v > hi)
        fail(name, key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
}

std::string secondsText(double seconds) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g s", seconds);
    return buf;
}

int frameAtSeconds(double t, int frames, const std::string& name, const std::string& field) {
    if (t < 0.0) fail(name, field, "must be >= 0");
    const double frame = std::round(t * double(kFps));
    if (frame >= double(frames))
        fail(name, field,
             secondsText(t) + " is beyond the clip (" + std::to_string(frames) +
                 " frames, last frame at " + secondsText(double(frames - 1) / kFps) + ")");
    return int(frame);
}

nlohmann::json parseStrict(std::string_view text, const std::string& name, int maxDepth) {
    using nlohmann::json;
    checkJsonNesting(text, maxDepth, name);
    std::vector<std::unordered_set<std::string>> keysPerObject;
    auto callback = [&](int, json::parse_event_t event, json& parsed) -> bool {
        if (event == json::parse_event_t::object_start) {
            keysPerObject.emplace_back();
        } else if (event == json::parse_event_t::object_end) {
            if (!keysPerObject.empty()) keysPerObject.pop_back();
        } else if (event == json::parse_event_t::key && !keysPerObject.empty()) {
            const auto& key = parsed.get_ref<const std::string&>();
            if (!keysPerObject.back().insert(key).second)
                fail(name, "", "duplicate key \"" + key.substr(0, 64) + "\"");
        }
        return true;
    };
    try {
        return json::parse(text.begin(), text.end(), callback);
    } catch (const json::exception& e) {
        fail(name, "", std::string("invalid JSON: ") + e.what());
    }
}

void checkFormat(const nlohmann::json& root, const std::string& format, int version,
                 const std::string& name) {
    if (!root.contains("format") || root["format"] != format)
        fail(name, "format", "must be \"" + format + "\"");
    if (!root.contains("version") || root["version"] != version)
        fail(name, "version", "must be " + std::to_string(version));
}

std::string optionalString(const nlohmann::json& object, const std::string& key,
                           const std::string& name) {
    if (!object.contains(key)) return "";
    if (!object[key].is_string()) fail(name, key, "must be a string");
    return object[key].get<std::string>();
}

}  // namespace come::json_fields

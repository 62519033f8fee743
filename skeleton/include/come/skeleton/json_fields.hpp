#pragma once
// Strict JSON field checks shared by the project's hand-written file formats (rig maps, caption
// tables): errors read "FILE: field PATH: what".
#include <set>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace come::json_fields {

[[noreturn]] void fail(const std::string& name, const std::string& field, const std::string& what);
// Refuses any key of `object` outside `allowed`, naming it as prefix + key.
void checkKeys(const nlohmann::json& object, const std::set<std::string>& allowed,
               const std::string& name, const std::string& prefix);
// A versioned file's header: "format" must be `format` and "version" must be `version`.
void checkFormat(const nlohmann::json& root, const std::string& format, int version,
                 const std::string& name);
// The optional string field `key` of `object` ("" when absent).
std::string optionalString(const nlohmann::json& object, const std::string& key,
                           const std::string& name);
// A number that is finite (JSON has no NaN, but 1e400 parses to infinity), else fail().
double finiteNumber(const nlohmann::json& value, const std::string& name, const std::string& field);
// The optional number field `key` of `object` in [lo, hi] (`fallback` when absent), else fail().
double optionalNumberIn(const nlohmann::json& object, const std::string& key, double fallback,
                        double lo, double hi, const std::string& name);
// "2.5 s": a time for error messages.
std::string secondsText(double seconds);
// The frame (at 20 fps, rounded) of a time `t` >= 0 inside a clip of `frames` frames, else fail()
// naming the clip's length and last frame.
int frameAtSeconds(double t, int frames, const std::string& name, const std::string& field);
// Parses `text` as JSON, refusing nesting deeper than `maxDepth` (checked before the parser
// recurses) and duplicate keys (which a plain parse silently collapses to the last one).
nlohmann::json parseStrict(std::string_view text, const std::string& name, int maxDepth);

}  // namespace come::json_fields

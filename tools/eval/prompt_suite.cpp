#include "eval/prompt_suite.hpp"

#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_fields.hpp"
#include "eval/content_checks.hpp"

namespace come::eval {

namespace {

using json_fields::fail;
using nlohmann::json;

constexpr int kMaxDepth = 8;
constexpr float kMinSeconds = 2.0f, kMaxSeconds = 9.8f;
constexpr size_t kMaxChecks = 8, kMaxSharedWords = 500, kMaxLabel = 64;

std::string promptText(const json& value, const std::string& name, const std::string& field) {
    if (!value.is_string()) fail(name, field, "must be a string");
    const std::string s = value.get<std::string>();
    if (s.empty() || s.size() > kMaxPromptTextBytes)
        fail(name, field, "must have 1.." + std::to_string(kMaxPromptTextBytes) + " bytes");
    for (char c : s)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
            fail(name, field, "only printable ASCII characters are allowed");
    return s;
}

// Content, style and check names: lowercase letters, digits and '-'.
std::string labelField(const json& value, const std::string& name, const std::string& field) {
    if (!value.is_string()) fail(name, field, "must be a string");
    const std::string s = value.get<std::string>();
    if (s.empty() || s.size() > kMaxLabel) fail(name, field, "must have 1..64 characters");
    for (char c : s)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'))
            fail(name, field, "only lowercase letters, digits and '-' are allowed");
    return s;
}

float secondsField(const json& value, const std::string& name, const std::string& field) {
    if (!value.is_number()) fail(name, field, "must be a number");
    const double s = value.get<double>();
    if (!std::isfinite(s) || s < kMinSeconds || s > kMaxSeconds)
        fail(name, field, "must be in 2..9.8 seconds");
    return static_cast<float>(s);
}

PromptKind kindField(const json& value, const std::string& name, const std::string& field) {
    const std::string s = labelField(value, name, field);
    for (int k = 0; k < kPromptKinds; ++k)
        if (promptKindName(static_cast<PromptKind>(k)) == s) return static_cast<PromptKind>(k);
    fail(name, field, "must be in-vocabulary, paraphrase or unseen-combination, not '" + s + "'");
}

SuitePrompt promptField(const json& value, float defaultSeconds, const std::string& name,
                        const std::string& field) {
    if (!value.is_object()) fail(name, field, "must be an object");
    json_fields::checkKeys(value, {"text", "kind", "content", "checks", "style", "seconds"}, name,
                           field + ".");
    for (const char* key : {"text", "kind", "content", "checks"})
        if (!value.contains(key)) fail(name, field + "." + key, "missing");
    SuitePrompt p;
    p.text = promptText(value["text"], name, field + ".text");
    p.kind = kindField(value["kind"], name, field + ".kind");
    p.content = labelField(value["content"], name, field + ".content");
    if (checksOfContent(p.content).empty())
        fail(name, field + ".content",
             "'" + p.content + "' is not a content label with checks (walk, bow, kick, ...)");
    const json& checks = value["checks"];
    if (!checks.is_array() || checks.empty() || checks.size() > kMaxChecks)
        fail(name, field + ".checks", "must be an array of 1..8 check names");
    for (size_t i = 0; i < checks.size(); ++i) {
        const std::string f = field + ".checks[" + std::to_string(i) + "]";
        const std::string check = labelField(checks[i], name, f);
        try {
            contentCheck(check);
        } catch (const std::invalid_argument& e) {
            fail(name, f, e.what());
        }
        for (const auto& earlier : p.checks)
            if (earlier == check) fail(name, f, "duplicate check");
        p.checks.push_back(check);
    }
    if (value.contains("style")) p.style = labelField(value["style"], name, field + ".style");
    if (p.kind == PromptKind::kUnseenCombination && p.style.empty())
        fail(name, field + ".style", "missing (an unseen combination names its style)");
    if (p.kind != PromptKind::kUnseenCombination && !p.style.empty())
        fail(name, field + ".style", "only unseen-combination prompts name a style");
    p.seconds = value.contains("seconds") ? secondsField(value["seconds"], name, field + ".seconds")
                                          : defaultSeconds;
    return p;
}

}  // namespace

std::string promptKindName(PromptKind kind) {
    switch (kind) {
        case PromptKind::kInVocabulary:
            return "in-vocabulary";
        case PromptKind::kParaphrase:
            return "paraphrase";
        case PromptKind::kUnseenCombination:
            return "unseen-combination";
    }
    return "?";
}

PromptSuite parsePromptSuite(std::string_view jsonText, const std::string& name) {
    if (jsonText.size() > kMaxSuiteBytes) fail(name, "", "larger than 4 MiB");
    const json root = json_fields::parseStrict(jsonText, name, kMaxDepth);
    if (!root.is_object()) fail(name, "", "must be a JSON object");
    json_fields::checkKeys(
        root, {"format", "version", "description", "seconds", "shared_words", "prompts"}, name, "");
    json_fields::checkFormat(root, "come-prompt-suite", 1, name);
    PromptSuite suite;
    suite.description = json_fields::optionalString(root, "description", name);
    if (root.contains("seconds")) suite.seconds = secondsField(root["seconds"], name, "seconds");
    if (root.contains("shared_words")) {
        const json& words = root["shared_words"];
        if (!words.is_array() || words.size() > kMaxSharedWords)
            fail(name, "shared_words", "must be an array of at most 500 words");
        for (size_t i = 0; i < words.size(); ++i)
            suite.sharedWords.push_back(
                labelField(words[i], name, "shared_words[" + std::to_string(i) + "]"));
    }
    if (!root.contains("prompts")) fail(name, "prompts", "missing");
    const json& prompts = root["prompts"];
    if (!prompts.is_array() || prompts.empty() || prompts.size() > kMaxSuitePrompts)
        fail(name, "prompts", "must be an array of 1..2000 prompts");
    std::set<std::string> seen;
    for (size_t i = 0; i < prompts.size(); ++i) {
        const std::string field = "prompts[" + std::to_string(i) + "]";
        suite.prompts.push_back(promptField(prompts[i], suite.seconds, name, field));
        if (!seen.insert(suite.prompts.back().text).second)
            fail(name, field + ".text", "duplicate prompt");
    }
    return suite;
}

PromptSuite readPromptSuite(const std::filesystem::path& path) {
    return parsePromptSuite(readFileLimited(path, kMaxSuiteBytes), path.string());
}

}  // namespace come::eval

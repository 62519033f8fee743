#include "eval/prompt_report.hpp"

#include <algorithm>
#include <cstdio>

#include "eval/content_checks.hpp"
#include "eval/report_table.hpp"

namespace come::eval {

namespace {

std::string cell(const std::optional<PassCount>& c) {
    if (!c || c->total == 0) return "-";
    char s[64];
    std::snprintf(s, sizeof s, "%.0f%% (%d/%d)", 100.0 * c->rate(), c->passed, c->total);
    return s;
}

nlohmann::json countJson(const std::optional<PassCount>& c) {
    if (!c || c->total == 0) return nullptr;
    return {{"passed", c->passed}, {"total", c->total}, {"rate", c->rate()}};
}

std::string joined(const std::vector<std::string>& words, const std::string& sep) {
    std::string out;
    for (const auto& w : words) out += (out.empty() ? "" : sep) + w;
    return out;
}

void add(std::optional<PassCount>& into, const PassCount& c) {
    if (!into) into = PassCount{};
    into->passed += c.passed;
    into->total += c.total;
}

}  // namespace

std::optional<PassCount> ContentRow::reference() const {
    if (real && real->total >= kMinReferenceTakes) return real;
    if (realAll && realAll->total > 0) return realAll;
    return real;
}

std::string ContentRow::status() const {
    const auto& own = kinds[static_cast<int>(PromptKind::kInVocabulary)];
    const auto ref = reference();
    if (!ref || ref->total == 0 || !own || own->total == 0) return "-";
    return own->rate() < ref->rate() - kNotKnownGap ? "not known" : "known";
}

std::vector<ContentRow> contentRows(const std::vector<PromptOutcome>& outcomes,
                                    const RealContentRates* real, const RealContentRates* realAll) {
    std::vector<ContentRow> rows;
    auto rowOf = [&](const std::string& content) -> ContentRow& {
        for (auto& r : rows)
            if (r.content == content) return r;
        ContentRow r;
        r.content = content;
        r.checks = checksOfContent(content);
        if (real) {
            const auto it = real->byContent.find(content);
            if (it != real->byContent.end()) r.real = it->second;
        }
        if (realAll) {
            const auto it = realAll->byContent.find(content);
            if (it != realAll->byContent.end()) r.realAll = it->second;
        }
        rows.push_back(std::move(r));
        return rows.back();
    };
    for (const auto& o : outcomes) add(rowOf(o.prompt.content).kinds[int(o.prompt.kind)], o.all);
    for (const RealContentRates* rates : {real, realAll})
        if (rates)
            for (const auto& [content, count] : rates->byContent) rowOf(content);
    return rows;
}

std::string promptReportMarkdown(const PromptReportInfo& info, const std::vector<ContentRow>& rows,
                                 const std::vector<PromptOutcome>& outcomes,
                                 const RealContentRates* real, const RealContentRates* realAll) {
    std::string md = "# Per-content checks\n\n";
    md += "Suite `" + info.suite + "`";
    if (!info.model.empty())
        md += ", model `" + info.model + "`, " + std::to_string(info.seeds) +
              " samples per prompt (seed " + std::to_string(info.seed) + ")";
    if (real)
        md += ", real takes: " + info.split + " split of `" + info.dataset + "` (" +
              std::to_string(real->clips.size()) + " labelled clips, centred windows)";
    md +=
        ".\n\nA clip passes when it passes every check of its content (real takes) or of its "
        "prompt (generated clips). Not known: the in-vocabulary rate is more than 20 points "
        "below real motion's (the split's takes where it holds at least 5 of the content, else "
        "all takes).\n\n";

    MarkdownTable t;
    const bool all =
        std::any_of(rows.begin(), rows.end(), [](const ContentRow& r) { return bool(r.realAll); });
    t.header = {"content", "checks",
                info.split.empty() ? "real takes" : "real takes (" + info.split + ")"};
    if (all) t.header.push_back("real takes (all)");
    for (const char* h : {"in-vocabulary", "paraphrase", "unseen combination", "status"})
        t.header.push_back(h);
    std::optional<PassCount> totals[kPromptKinds];
    std::optional<PassCount> realTotal, realAllTotal;
    for (const auto& r : rows) {
        std::vector<std::string> row = {r.content, joined(r.checks, " + "), cell(r.real)};
        if (all) row.push_back(cell(r.realAll));
        for (const std::string& c :
             {cell(r.kinds[0]), cell(r.kinds[1]), cell(r.kinds[2]), r.status()})
            row.push_back(c);
        t.rows.push_back(row);
        if (r.real) add(realTotal, *r.real);
        if (r.realAll) add(realAllTotal, *r.realAll);
        for (int k = 0; k < kPromptKinds; ++k)
            if (r.kinds[k]) add(totals[k], *r.kinds[k]);
    }
    std::vector<std::string> total = {"all clips", "", cell(realTotal)};
    if (all) total.push_back(cell(realAllTotal));
    for (const std::string& c : {cell(totals[0]), cell(totals[1]), cell(totals[2]), std::string()})
        total.push_back(c);
    t.rows.push_back(total);
    md += toMarkdown(t);

    if (realAll) real = realAll;  // the calibration table over every take
    if (real) {
        md +=
            "\n## The checks on real takes\n\nEach check alone on the takes of its own "
            "contents, and the contents of other takes it passes most often (" +
            std::string(realAll ? "every take" : info.split + " split") + ").\n\n";
        MarkdownTable c;
        c.header = {"check", "meaning", "own contents", "other contents", "most passed other"};
        for (const auto& check : contentChecks()) {
            const auto it = real->byCheckAndContent.find(check.name);
            if (it == real->byCheckAndContent.end()) continue;
            std::optional<PassCount> own, other;
            std::vector<std::pair<double, std::string>> others;
            for (const auto& [content, count] : it->second) {
                const auto checks = checksOfContent(content);
                if (std::find(checks.begin(), checks.end(), check.name) != checks.end()) {
                    add(own, count);
                } else {
                    add(other, count);
                    if (count.passed > 0) others.push_back({count.rate(), content});
                }
            }
            std::sort(others.rbegin(), others.rend());
            std::string top;
            for (size_t i = 0; i < std::min<size_t>(3, others.size()); ++i)
                top += (i ? ", " : "") + others[i].second + " " +
                       formatNumber(100.0 * others[i].first, 0) + "%";
            c.rows.push_back({check.name, check.meaning, cell(own), cell(other), top});
        }
        md += toMarkdown(c);
    }

    if (!outcomes.empty()) {
        md += "\n## Prompts\n\n";
        MarkdownTable p;
        p.header = {"kind",   "content", "prompt",
                    "checks", "passed",  "words the model does not know"};
        for (const auto& o : outcomes)
            p.rows.push_back({promptKindName(o.prompt.kind) +
                                  (o.prompt.style.empty() ? "" : " (" + o.prompt.style + ")"),
                              o.prompt.content, o.prompt.text, joined(o.prompt.checks, " + "),
                              cell(o.all), joined(o.unknownWords, ", ")});
        md += toMarkdown(p);
    }
    return md;
}

nlohmann::json promptReportJson(const PromptReportInfo& info, const std::vector<ContentRow>& rows,
                                const std::vector<PromptOutcome>& outcomes,
                                const RealContentRates* real, const RealContentRates* realAll) {
    nlohmann::json j;
    j["suite"] = info.suite;
    j["model"] = info.model.empty() ? nlohmann::json(nullptr) : nlohmann::json(info.model);
    j["samples_per_prompt"] = info.seeds;
    j["seed"] = info.seed;
    j["dataset"] = real ? nlohmann::json(info.dataset) : nlohmann::json(nullptr);
    j["split"] = real ? nlohmann::json(info.split) : nlohmann::json(nullptr);
    j["contents"] = nlohmann::json::array();
    for (const auto& r : rows)
        j["contents"].push_back({{"content", r.content},
                                 {"checks", r.checks},
                                 {"real", countJson(r.real)},
                                 {"real_all", countJson(r.realAll)},
                                 {"in_vocabulary", countJson(r.kinds[0])},
                                 {"paraphrase", countJson(r.kinds[1])},
                                 {"unseen_combination", countJson(r.kinds[2])},
                                 {"status", r.status()}});
    j["prompts"] = nlohmann::json::array();
    for (const auto& o : outcomes) {
        nlohmann::json checks = nlohmann::json::object();
        for (const auto& [name, count] : o.checks) checks[name] = countJson(count);
        j["prompts"].push_back({{"text", o.prompt.text},
                                {"kind", promptKindName(o.prompt.kind)},
                                {"content", o.prompt.content},
                                {"style", o.prompt.style.empty() ? nlohmann::json(nullptr)
                                                                 : nlohmann::json(o.prompt.style)},
                                {"checks", checks},
                                {"passed", countJson(o.all)},
                                {"unknown_words", o.unknownWords}});
    }
    if (const RealContentRates* calibration = realAll ? realAll : real) {
        nlohmann::json matrix = nlohmann::json::object();
        for (const auto& [check, byContent] : calibration->byCheckAndContent)
            for (const auto& [content, count] : byContent)
                matrix[check][content] = countJson(count);
        j["real_check_by_content"] = matrix;
    }
    return j;
}

}  // namespace come::eval

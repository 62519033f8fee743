#include "eval/real_content_rates.hpp"

#include <algorithm>
#include <cstdio>

#include "come/skeleton/clip_window.hpp"
#include "come/skeleton/features.hpp"
#include "eval/content_checks.hpp"

namespace come::eval {

JointClip evaluationJoints(const DatasetItem& item) {
    const FrameWindow w = evaluationWindow(item.features.frames);
    return jointsFromFeatures(clipWindow(item.features, w.start, w.length));
}

RealContentRates measureRealContents(const std::vector<DatasetItem>& items) {
    RealContentRates rates;
    for (const DatasetItem& item : items) {
        if (item.mirrored || item.content.empty() || item.features.frames < 2) continue;
        const std::vector<std::string> checks = checksOfContent(item.content);
        if (checks.empty()) continue;
        MeasuredClip clip{item.name, item.content, item.style,
                          measureContent(evaluationJoints(item))};
        PassCount& own = rates.byContent[item.content];
        own.passed += passesChecks(clip.measures, checks) ? 1 : 0;
        ++own.total;
        for (const auto& check : contentChecks()) {
            PassCount& count = rates.byCheckAndContent[check.name][item.content];
            count.passed += check.passes(clip.measures) ? 1 : 0;
            ++count.total;
        }
        rates.clips.push_back(std::move(clip));
    }
    return rates;
}

std::string measuresTsv(const std::vector<MeasuredClip>& clips) {
    std::string out = "id\tcontent\tstyle";
    if (!clips.empty())
        for (const auto& [name, value] : measureColumns(clips.front().measures)) out += "\t" + name;
    out += "\n";
    char number[32];
    for (const auto& clip : clips) {
        out += clip.id + "\t" + clip.content + "\t" + clip.style;
        for (const auto& [name, value] : measureColumns(clip.measures)) {
            std::snprintf(number, sizeof number, "\t%.4g", static_cast<double>(value));
            out += number;
        }
        out += "\n";
    }
    return out;
}

}  // namespace come::eval

#pragma once
// The content checks on real takes: each labelled clip of a dataset split (its centred
// evaluation window, as the T2M protocol judges real motion) against the checks of its content
// label, and every check against every content (which checks pass where they should not).
#include <map>
#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "eval/content_measures.hpp"

namespace come::eval {

struct PassCount {
    int passed = 0, total = 0;
    double rate() const { return total ? double(passed) / double(total) : 0.0; }
};

struct MeasuredClip {
    std::string id, content, style;
    ContentMeasures measures;
};

struct RealContentRates {
    std::vector<MeasuredClip> clips;             // labelled clips with checks, in dataset order
    std::map<std::string, PassCount> byContent;  // content label -> its own checks
    // check -> content label -> clips of that content passing the check alone.
    std::map<std::string, std::map<std::string, PassCount>> byCheckAndContent;
};

// Needs items with features (loadMotionDataset's default); items without a content label, or
// whose label has no checks, and mirrored copies are left out.
RealContentRates measureRealContents(const std::vector<DatasetItem>& items);

// The joints of a real item's centred evaluation window (HumanML3D's recovery from features).
JointClip evaluationJoints(const DatasetItem& item);

// Tab-separated: id, content, style, then measureColumns; one header line.
std::string measuresTsv(const std::vector<MeasuredClip>& clips);

}  // namespace come::eval

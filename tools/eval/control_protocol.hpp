#pragma once
// Trajectory-control evaluation (the paper's Table 6, OmniControl's protocol) on a test split:
// every captioned clip is generated once with its caption, its length and its own ground-truth
// pelvis path under a mask (dense: every frame; sparse: ~5% of the frames, at least one,
// seeded; end: the last frame), and once without control. The controlled clips are measured as
// the ControlNet leaves them and again after the root path fit (model/root_path_fit), which
// generation applies by default. Reported per row:
//   trajectory error: fraction of clips with any constrained frame more than 50 cm off
//   location error:   fraction of constrained frames more than 50 cm off
//   average error:    mean pelvis distance over constrained frames (m), and its x-z part
//                     (what the root path fit and the guidance meet; heights stay the motion's)
//   foot skate:       eval/foot_skating's ratio over all frames
// plus FID, R-precision top-3 and Diversity of the generated set under the project evaluator
// (one draw; FID against the clips' centred windows). The ground-truth row puts the real clips
// through the same measurements (its control errors are zero by construction).
#include <functional>
#include <string>
#include <vector>

#include "come/skeleton/dataset.hpp"
#include "come/skeleton/foot_pinning.hpp"
#include "eval/evaluator.hpp"
#include "eval/model_source.hpp"
#include "eval/report_table.hpp"
#include "runtime/constraint_guidance.hpp"
#include "runtime/model_directory.hpp"

namespace come::eval {

enum class ControlMode { Dense, Sparse, End };
ControlMode parseControlMode(const std::string& name);  // "dense" | "sparse" | "end"
std::string controlModeName(ControlMode mode);

inline constexpr double kControlThresholdMetres = 0.5;

struct ControlRow {
    std::string name;
    double trajectoryError = 0.0, locationError = 0.0, averageError = 0.0;
    double groundError = 0.0;  // the average error's horizontal (x, z) part
    double fid = 0.0, top3 = 0.0, diversity = 0.0;
    double footSkating = 0.0;
    double secondsPerClip = 0.0;  // generation (batched), 0 for real motion
};

struct ControlOptions {
    ControlMode mode = ControlMode::Dense;
    ModelSourceOptions generation;
    uint64_t seed = 0;
    int64_t diversityPairs = 300;
    GuidanceSettings guidance;  // for the guided rows
    FootPinOptions pinning;     // for the pinned rows
    // Steered rows start along their paths (runtime/start_heading), as generation does; off:
    // every clip starts facing +Z.
    bool startHeading = true;
};

// Rows: ground truth, then the model without control, with the ControlNet, and with the
// ControlNet and sampling-time guidance (runtime/constraint_guidance), each as generated and
// with the root path fit. `onGenerated(n)` reports motions generated so far (of 3 x clips).
std::vector<ControlRow> evaluateControl(const LoadedModel& model, TrainedEvaluator& evaluator,
                                        const std::vector<const DatasetItem*>& items,
                                        const ControlOptions& options,
                                        const std::function<void(int64_t)>& onGenerated = {});

// Table 6's columns.
MarkdownTable controlTable(const std::vector<ControlRow>& rows);

}  // namespace come::eval

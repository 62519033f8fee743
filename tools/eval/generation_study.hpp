#pragma once
// Inference-side studies of one trained model: the sampler study (samplers x step counts, the
// paper's Figure 10), the CFG sweep (Figure 11) and the inference-time table (Table 20). Each
// point runs the T2M protocol on the same clips with the same seeds, so points differ only in
// how they sample; each also times the generation (seconds per clip in batches, and the latency
// of one 196-frame clip on its own).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "come/skeleton/line_chart.hpp"
#include "eval/model_source.hpp"
#include "eval/report_table.hpp"
#include "eval/t2m_protocol.hpp"

namespace come::eval {

struct StudyPoint {
    SamplerChoice sampler = kDefaultSampler;
    int steps = 10;
    float cfgScale = 2.5f;
};

struct StudyResult {
    StudyPoint point;
    T2mRow row;
    double secondsPerClip = 0.0;  // generation wall time / motions, batched as ModelSourceOptions
    double latencySeconds = 0.0;  // one 196-frame clip, batch 1, median of `latencyRuns`
};

struct StudyOptions {
    ModelSourceOptions generation;  // batch size; sampler, steps and CFG come from each point
    int latencyRuns = 3;            // 0 skips the latency measurement
};

// Called with (points done, points in all) after each point.
using StudyProgress = std::function<void(size_t done, size_t total)>;

// One result per point, in order. `protocol` fixes the clips and seeds of every point.
std::vector<StudyResult> runGenerationStudy(const LoadedModel& model, T2mProtocol& protocol,
                                            const std::vector<StudyPoint>& points,
                                            const StudyOptions& options,
                                            const StudyProgress& onPoint = {});

// Median wall time of generating one clip of `frames` frames with the point's settings.
double clipLatencySeconds(const LoadedModel& model, const StudyPoint& point, int frames, int runs);

// The sampler study as a table: sampler, steps, FID, R-precision top 3, MM-Dist, diversity,
// seconds per clip and single-clip latency (Table 20's columns).
MarkdownTable studyTable(const std::vector<StudyResult>& results);

// One series per sampler (x: steps) or, with `byCfg`, one series (x: CFG scale); y is FID
// (`metric` "fid") or R-precision top 3 ("top3").
std::vector<ChartSeries> studySeries(const std::vector<StudyResult>& results, bool byCfg,
                                     const std::string& metric);

}  // namespace come::eval

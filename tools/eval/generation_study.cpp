#include "eval/generation_study.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>

#include "runtime/latent_generation.hpp"

namespace come::eval {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

double clipLatencySeconds(const LoadedModel& model, const StudyPoint& point, int frames, int runs) {
    if (runs < 1) throw std::invalid_argument("latency runs must be >= 1");
    const int factor = 1 << model.manifest.config.mocmae.downsampleLayers;
    LatentBatchRequest request;
    request.prompts = {"a person walks forward"};
    request.frames = {std::max(factor, frames / factor * factor)};
    request.cfgScale = point.cfgScale;
    request.steps = point.steps;
    request.sampler = point.sampler;
    torch::NoGradGuard noGrad;
    generateBatch(model, request);  // warm-up: first calls allocate
    std::vector<double> times;
    for (int r = 0; r < runs; ++r) {
        request.seed = static_cast<uint64_t>(r + 1);
        const auto start = std::chrono::steady_clock::now();
        generateBatch(model, request);
        times.push_back(secondsSince(start));
    }
    std::sort(times.begin(), times.end());
    return times[times.size() / 2];
}

std::vector<StudyResult> runGenerationStudy(const LoadedModel& model, T2mProtocol& protocol,
                                            const std::vector<StudyPoint>& points,
                                            const StudyOptions& options,
                                            const StudyProgress& onPoint) {
    std::vector<StudyResult> results;
    for (const StudyPoint& p : points) {
        if (p.steps < 1 || p.steps > 1000)
            throw std::invalid_argument("study steps must be in 1..1000");
        if (!(p.cfgScale >= 0.0f && p.cfgScale <= 100.0f))
            throw std::invalid_argument("study CFG scale must be in 0..100");
        ModelSourceOptions gen = options.generation;
        gen.sampler = p.sampler;
        gen.steps = p.steps;
        gen.cfgScale = p.cfgScale;
        int64_t motions = 0;
        double generating = 0.0;
        const MotionSource timed = [&, inner = modelMotionSource(model, gen)](
                                       const std::vector<std::string>& captions,
                                       const std::vector<int>& frames, uint64_t seed) {
            const auto start = std::chrono::steady_clock::now();
            auto out = inner(captions, frames, seed);
            generating += secondsSince(start);
            motions += static_cast<int64_t>(out.size());
            return out;
        };
        StudyResult r;
        r.point = p;
        r.row = protocol.model(samplerChoiceName(p.sampler), timed);
        r.secondsPerClip = motions > 0 ? generating / static_cast<double>(motions) : 0.0;
        if (options.latencyRuns > 0)
            r.latencySeconds = clipLatencySeconds(model, p, kMaxFrames, options.latencyRuns);
        results.push_back(std::move(r));
        if (onPoint) onPoint(results.size(), points.size());
    }
    return results;
}

MarkdownTable studyTable(const std::vector<StudyResult>& results) {
    MarkdownTable t;
    t.header = {"Sampler",
                "Steps",
                "CFG",
                "FID ↓",
                "R-Precision top-3 ↑",
                "MM-Dist ↓",
                "Diversity →",
                "s / clip (batched) ↓",
                "latency 196 frames (s) ↓"};
    for (const auto& r : results)
        t.rows.push_back({samplerChoiceName(r.point.sampler), std::to_string(r.point.steps),
                          formatNumber(r.point.cfgScale, 1), formatMeanCi(r.row.fid),
                          formatMeanCi(r.row.top3), formatMeanCi(r.row.mmDist),
                          formatMeanCi(r.row.diversity), formatNumber(r.secondsPerClip, 4),
                          r.latencySeconds > 0 ? formatNumber(r.latencySeconds, 3) : "-"});
    return t;
}

std::vector<ChartSeries> studySeries(const std::vector<StudyResult>& results, bool byCfg,
                                     const std::string& metric) {
    if (metric != "fid" && metric != "top3")
        throw std::invalid_argument("study metric must be fid or top3");
    std::vector<ChartSeries> series;
    std::map<std::string, size_t> index;
    for (const auto& r : results) {
        const std::string label = byCfg ? samplerChoiceName(r.point.sampler) + ", " +
                                              std::to_string(r.point.steps) + " steps"
                                        : samplerChoiceName(r.point.sampler);
        auto it = index.find(label);
        if (it == index.end()) {
            it = index.emplace(label, series.size()).first;
            series.push_back({label, {}, true});
        }
        const double x = byCfg ? r.point.cfgScale : r.point.steps;
        const double y = metric == "fid" ? r.row.fid.mean : r.row.top3.mean;
        series[it->second].points.emplace_back(x, y);
    }
    for (auto& s : series) std::sort(s.points.begin(), s.points.end());
    return series;
}

}  // namespace come::eval

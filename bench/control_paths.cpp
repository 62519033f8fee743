// Trajectory control on paths the data lacks (a quarter arc of 2 m radius, a diagonal line, a
// line to the side, a zig-zag; every frame keyed at a walk's pelvis height, covered at walking
// pace), prompt "A person walks forward in a normal way.", through come::Generator as every front
// end calls it:
//   ControlNet alone (no guidance, no fit), + guidance, + guidance + root path fit + foot
//   pinning (what generation does by default), and the ControlNet + fit without guidance or
//   pinning, and the default starting towards +Z whatever the path (without the start heading,
//   runtime/start_heading).
// Per row: the mean horizontal pelvis distance to the path, foot skating (GMD's measure,
// eval/foot_skating) and seconds per clip. With --data, first the skating of the real walks
// of that dataset's test split (captions that say "walk"): the reference for walking paths.
//   bench_control_paths [--model DIR] [--data DIR] [--seeds 4] [--threads 2]
#include <cmath>
#include <filesystem>

#include "bench_common.hpp"
#include "come/skeleton/dataset.hpp"
#include "come/skeleton/features.hpp"
#include "eval/foot_skating.hpp"
#include "runtime/generator.hpp"

namespace {

using namespace come;
namespace fs = std::filesystem;

constexpr float kPelvisHeight = 0.93f;
constexpr int kFrames = 120;  // 6 s

PelvisTrajectory keyedEveryFrame(const std::vector<glm::vec2>& ground) {
    PelvisTrajectory t;
    for (const glm::vec2& p : ground) {
        t.positions.emplace_back(p.x, kPelvisHeight, p.y);
        t.mask.push_back(kTrajectoryExact);
    }
    return t;
}

// A path of `length` metres from the origin, heading +Z first, as a function of arc length.
template <typename At>
PelvisTrajectory path(float length, At at) {
    std::vector<glm::vec2> ground;
    for (int f = 0; f < kFrames; ++f) ground.push_back(at(length * float(f) / float(kFrames - 1)));
    return keyedEveryFrame(ground);
}

bool saysWalk(const DatasetItem& item) {
    for (const DatasetText& text : item.texts)
        for (const std::string& token : text.tokens)
            if (token.rfind("walk", 0) == 0) return true;
    return false;
}

void printRealWalks(const fs::path& data) {
    const MotionDataset test = loadMotionDataset(data, "test");
    eval::SkateCount skate;
    int clips = 0;
    for (const DatasetItem& item : test.items) {
        if (!saysWalk(item)) continue;
        const eval::SkateCount c = eval::footSkating(jointsFromFeatures(item.features));
        skate.skating += c.skating;
        skate.pairs += c.pairs;
        ++clips;
    }
    std::printf("Real walks (%s, test split, %d clips): foot skate %.3f\n\n",
                datasetName(data).c_str(), clips, skate.ratio());
}

struct Row {
    const char* name;
    float guidance;
    bool fit, pin;
    bool forward = false;  // start facing +Z whatever the path (the heading before kAuto)
};

}  // namespace

int main(int argc, char** argv) {
    const fs::path modelDir = bench::option(argc, argv, "model", COME_DEFAULT_MODEL_DIR);
    const int seeds = bench::intListOption(argc, argv, "seeds", "4", 1, 100).front();
    torch::set_num_threads(bench::intListOption(argc, argv, "threads", "2", 1, 256).front());
    const std::string data = bench::option(argc, argv, "data", "");
    if (!data.empty()) printRealWalks(data);
    const auto generator = Generator::load(modelDir);

    const float pi = 3.14159265f;
    const std::vector<std::pair<const char*, PelvisTrajectory>> paths = {
        {"quarter arc, 2 m radius", path(0.5f * pi * 2.0f,
                                         [&](float s) {
                                             const float a = s / 2.0f;
                                             return glm::vec2(2.0f - 2.0f * std::cos(a),
                                                              2.0f * std::sin(a));
                                         })},
        {"diagonal line, 5 m",
         path(5.0f, [](float s) { return glm::vec2(s * std::sqrt(0.5f), s * std::sqrt(0.5f)); })},
        {"straight line along +Z, 5 m (the data's own heading)",
         path(5.0f, [](float s) { return glm::vec2(0.0f, s); })},
        {"straight line to the side (+X), 5 m",
         path(5.0f, [](float s) { return glm::vec2(s, 0.0f); })},
        {"zig-zag, 1 m legs",
         path(5.0f,
              [](float s) {
                  const float leg = std::fmod(s, 2.0f);
                  const float x =
                      leg < 1.0f ? leg : 2.0f - leg;  // out 1 m and back, while going on
                  return glm::vec2(0.5f * x * std::sqrt(2.0f), s * std::sqrt(0.5f));
              })},
    };
    const std::vector<Row> rows = {
        {"ControlNet alone", 0.0f, false, false},
        {"ControlNet + root path fit (no guidance, no pinning)", 0.0f, true, false},
        {"ControlNet + guidance", 1.0f, false, false},
        {"ControlNet + guidance + fit + foot pinning (default)", 1.0f, true, true},
        {"the default, starting towards +Z (no start heading)", 1.0f, true, true, true},
    };
    std::printf("| path | steering | pelvis error (m) | foot skate | s / clip |\n");
    std::printf("|---|---|---|---|---|\n");
    for (const auto& [pathName, trajectory] : paths)
        for (const Row& row : rows) {
            GenerationRequest r;
            r.prompts = {"A person walks forward in a normal way."};
            r.seconds = kFrames / kFps;
            r.trajectory = trajectory;
            r.guidance = row.guidance;
            r.fitTrajectory = row.fit;
            r.pinFeet = row.pin;
            r.headingChoice = row.forward ? HeadingChoice::kFixed : HeadingChoice::kAuto;
            double error = 0.0, time = 0.0;
            eval::SkateCount skate;
            for (int s = 0; s < seeds; ++s) {
                r.seed = uint64_t(100 + s);
                std::vector<GeneratedClip> clips;
                time += bench::seconds([&] { clips = generator->generate(r); });
                const JointClip& j = clips.at(0).joints;
                for (int f = 0; f < j.frames; ++f)
                    error += std::hypot(j.at(f, kPelvis).x - trajectory.positions[size_t(f)].x,
                                        j.at(f, kPelvis).z - trajectory.positions[size_t(f)].z) /
                             j.frames;
                const eval::SkateCount c = eval::footSkating(j);
                skate.skating += c.skating;
                skate.pairs += c.pairs;
            }
            std::printf("| %s | %s | %.3f | %.3f | %.2f |\n", pathName, row.name, error / seeds,
                        skate.ratio(), time / seeds);
            std::fflush(stdout);
        }
    return 0;
}

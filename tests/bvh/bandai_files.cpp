#include "bandai_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/rig_map.hpp"
#include "support/shared_dir.hpp"

namespace come::test {

namespace fs = std::filesystem;

const std::vector<std::string>& bandaiClipNames() {
    static const std::vector<std::string> names = {
        "dataset-1_walk_normal_001", "dataset-1_bow_active_001", "dataset-1_kick_normal_001"};
    return names;
}

namespace {

std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

struct ArchiveTakes {
    fs::path archive;
    std::vector<std::string> names;
};

// Extracts the takes of every archive into build/test-data/<folder> (once) and returns that
// folder; the archives unpack to dataset/Bandai-Namco-Research-Motiondataset-N/data/.
fs::path extractOnce(const std::vector<ArchiveTakes>& archives, const std::string& folder) {
    const fs::path root = binaryDir() / "test-data" / folder;
    if (fs::exists(root / "stamp")) return root;
    // Extract into a private folder, then rename it into place: a test running beside this one
    // either sees the complete folder or extracts its own copy.
    fs::create_directories(root.parent_path());
    const fs::path tmp = root.parent_path() / (folder + ".tmp-" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    for (const ArchiveTakes& a : archives) {
        std::string command = "tar -xJf " + shellQuote(a.archive.string()) + " -C " +
                              shellQuote(tmp.string()) + " --wildcards";
        for (const auto& name : a.names) command += " " + shellQuote("*/" + name + ".bvh");
        if (std::system(command.c_str()) != 0) {
            fs::remove_all(tmp);
            throw std::runtime_error("extracting Bandai takes failed: " + command);
        }
    }
    std::ofstream(tmp / "stamp") << folder << "\n";
    std::error_code ec;
    fs::rename(tmp, root, ec);
    if (ec) fs::remove_all(tmp);  // another process won the race; its copy is complete
    if (!fs::exists(root / "stamp"))
        throw std::runtime_error("Bandai takes missing after extraction in " + root.string());
    return root;
}

fs::path datasetData(const fs::path& root, int dataset) {
    return root / "dataset" / ("Bandai-Namco-Research-Motiondataset-" + std::to_string(dataset)) /
           "data";
}

}  // namespace

fs::path extractBandaiClips(const fs::path& archive) {
    return datasetData(extractOnce({{archive, bandaiClipNames()}}, "bandai-bvh"), 1);
}

std::vector<BandaiMotion> bandaiMotions(const fs::path& shared, int maxFrames) {
    const fs::path archives = shared / "data/bandai-namco";
    // Dataset 1 has the run and the kick, dataset 2 the turn (about 90 degrees to the left).
    const std::vector<std::pair<int, std::string>> takes = {
        {1, "dataset-1_run_happy_001"},
        {2, "dataset-2_walk-turn-left_normal_001"},
        {1, "dataset-1_kick_normal_001"}};
    std::vector<ArchiveTakes> byArchive(2);
    for (int d = 1; d <= 2; ++d)
        byArchive[size_t(d - 1)].archive =
            archives / ("bandai-namco-motion-dataset-" + std::to_string(d) + ".tar.xz");
    for (const auto& [dataset, name] : takes) byArchive[size_t(dataset - 1)].names.push_back(name);
    const fs::path root = extractOnce(byArchive, "bandai-motion-takes-v1");
    const RigMap rigMap = readRigMap(sourceDir() / "assets/rigs/bandai.json");
    std::vector<BandaiMotion> out;
    for (const auto& [dataset, name] : takes) {
        const fs::path file = datasetData(root, dataset) / (name + ".bvh");
        const BvhClip bvh = readBvh(file);
        std::vector<std::string> joints;
        for (const BvhJoint& j : bvh.joints) joints.push_back(j.name);
        const JointClip mapped =
            resampleJoints(jointsFromBvh(bvh, bindRigMap(rigMap, joints, file.string())),
                           1.0 / bvh.frameTime, kFps);
        FeatureClip features = featuresFromJoints(mapped);
        if (features.frames > maxFrames) {
            features.values.resize(size_t(maxFrames) * kFeatureDim);
            features.frames = maxFrames;
        }
        out.push_back({name, std::move(features)});
    }
    return out;
}

}  // namespace come::test

#include "bandai_files.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "support/shared_dir.hpp"

namespace come::test {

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

}  // namespace

std::filesystem::path extractBandaiClips(const std::filesystem::path& archive) {
    namespace fs = std::filesystem;
    const fs::path root = binaryDir() / "test-data" / "bandai-bvh";
    const fs::path data = root / "dataset" / "Bandai-Namco-Research-Motiondataset-1" / "data";
    if (fs::exists(root / "stamp")) return data;
    // Extract into a private folder, then rename it into place: a test running beside this one
    // either sees the complete folder or extracts its own copy.
    fs::create_directories(root.parent_path());
    const fs::path tmp = root.parent_path() / ("bandai-bvh.tmp-" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    std::string command = "tar -xJf " + shellQuote(archive.string()) + " -C " +
                          shellQuote(tmp.string()) + " --wildcards";
    for (const auto& name : bandaiClipNames()) command += " " + shellQuote("*/" + name + ".bvh");
    if (std::system(command.c_str()) != 0) {
        fs::remove_all(tmp);
        throw std::runtime_error("extracting Bandai clips failed: " + command);
    }
    std::ofstream(tmp / "stamp") << archive.string() << "\n";
    std::error_code ec;
    fs::rename(tmp, root, ec);
    if (ec) fs::remove_all(tmp);  // another process won the race; its copy is complete
    if (!fs::exists(root / "stamp"))
        throw std::runtime_error("Bandai clips missing after extraction");
    return data;
}

}  // namespace come::test

// `come golden-sampler`: output format, exit codes and error messages on files it has not seen.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>

#include "come/skeleton/atomic_file.hpp"
#include "diffusion/golden_replay.hpp"
#include "diffusion/reference_file.hpp"
#include "support/shared_dir.hpp"

using namespace come::diffusion;
using come::test::makeGoldenReferenceFile;
using nlohmann::json;

namespace {

struct CommandResult {
    int exitCode = -1;
    std::string output;
};

CommandResult runCli(const std::filesystem::path& file) {
    const char* bin = std::getenv("COME_BIN_DIR");
    const std::filesystem::path dir = bin ? bin : (come::test::binaryDir() / "bin");
    const std::string cmd =
        "'" + (dir / "come").string() + "' golden-sampler '" + file.string() + "' 2>&1";
    CommandResult r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    char buffer[4096];
    while (fgets(buffer, sizeof buffer, pipe)) r.output += buffer;
    const int status = pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string lastLine(const std::string& text) {
    std::string s = text;
    while (!s.empty() && s.back() == '\n') s.pop_back();
    const auto pos = s.rfind('\n');
    return pos == std::string::npos ? s : s.substr(pos + 1);
}

}  // namespace

TEST(GoldenFile, CommandReportsDeviationAndExitCode) {
    const auto dir = come::test::scratchDir("golden_sampler_cli");
    const auto good = dir / "made.json";
    come::writeFileAtomically(good, makeGoldenReferenceFile().dump());
    CommandResult r = runCli(good);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string last = lastLine(r.output);
    ASSERT_EQ(last.rfind("max deviation: ", 0), 0u) << r.output;
    EXPECT_LE(std::stod(last.substr(15)), kGoldenTolerance);
    EXPECT_NE(r.output.find("dpm_sde_7 float64"), std::string::npos);
    EXPECT_NE(r.output.find("ddim_trailing_7 float32"), std::string::npos);

    // A reference value off by 1e-3 is found and fails the run.
    json doc = makeGoldenReferenceFile();
    doc["runs"][1]["steps"][3]["prev_sample"][0][2][1] =
        doc["runs"][1]["steps"][3]["prev_sample"][0][2][1].get<double>() + 1e-3;
    const auto bad = dir / "perturbed.json";
    come::writeFileAtomically(bad, doc.dump());
    r = runCli(bad);
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("steps[3].prev_sample"), std::string::npos) << r.output;
    const std::string badLast = lastLine(r.output);
    ASSERT_EQ(badLast.rfind("max deviation: ", 0), 0u) << r.output;
    // Deviations are relative to max(1, the quantity's largest |value|), so 1e-3 shows as <= 1e-3.
    const double reported = std::stod(badLast.substr(15));
    EXPECT_GT(reported, 1e-4);
    EXPECT_LE(reported, 1e-3 + 1e-6);

    // Malformed: a clear error naming the field, nonzero exit.
    doc = makeGoldenReferenceFile();
    doc["runs"][0]["config"]["timestep_spacing"] = "sideways";
    const auto malformed = dir / "malformed.json";
    come::writeFileAtomically(malformed, doc.dump());
    r = runCli(malformed);
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("config.timestep_spacing"), std::string::npos) << r.output;

    const auto notJson = dir / "truncated.json";
    come::writeFileAtomically(notJson, makeGoldenReferenceFile().dump().substr(0, 500));
    r = runCli(notJson);
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("invalid JSON"), std::string::npos) << r.output;

    r = runCli(dir / "missing.json");
    EXPECT_NE(r.exitCode, 0);
}

TEST(GoldenFile, CommandOnTheSharedFiles) {
    COME_REQUIRE_SHARED(path, "golden/diffusion/ddim_trailing.json");
    const CommandResult r = runCli(path);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(lastLine(r.output).rfind("max deviation: ", 0), 0u) << r.output;
}

// The golden-file replay on files it has never seen: a file in the reference format with other
// shapes, toy-model parameters, seeds and step counts, whose expected numbers come from a small
// float64 reference implementation written here from the published formulas; then the errors
// for malformed files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "diffusion/golden_replay.hpp"
#include "diffusion/json_fields.hpp"
#include "diffusion/reference_file.hpp"

using namespace come::diffusion;
using nlohmann::json;

namespace {

using come::test::makeGoldenReferenceFile;

std::string expectFormatError(const json& doc) {
    try {
        replayGoldenSamplerFile(parseGoldenSamplerFile(doc, "t.json"));
    } catch (const jsonf::FormatError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no FormatError";
    return {};
}

}  // namespace

TEST(GoldenFile, ReplayMatchesAnIndependentFloat64Reference) {
    const GoldenSamplerFile file = parseGoldenSamplerFile(makeGoldenReferenceFile(), "made.json");
    ASSERT_EQ(file.runs.size(), 2u);
    EXPECT_EQ(file.sampleShape, come::test::kReferenceShape);
    EXPECT_EQ(file.toyModel.b, 700.0);
    const GoldenReport report = replayGoldenSamplerFile(file);
    ASSERT_EQ(report.entries.size(), 3u);
    for (const auto& e : report.entries) {
        std::printf("  %-24s %.3e (%s)\n", e.name.c_str(), e.deviation.value,
                    e.deviation.where.c_str());
        EXPECT_LE(e.deviation.value, kGoldenTolerance) << e.name << " at " << e.deviation.where;
    }
}

TEST(GoldenFile, MalformedFilesNameTheField) {
    const json good = makeGoldenReferenceFile();
    json doc = good;
    doc.erase("runs");
    EXPECT_NE(expectFormatError(doc).find("t.json.runs: missing"), std::string::npos);

    doc = good;
    doc["runs"][0]["steps"][2]["model_output"][0][1].erase(0);
    EXPECT_NE(expectFormatError(doc).find("runs[0] (ddim_trailing_7).steps[2].model_output[0][1]"),
              std::string::npos);

    doc = good;
    doc["runs"][1]["config"]["algorithm_type"] = "dpmsolver";
    EXPECT_NE(expectFormatError(doc).find("config.algorithm_type: unsupported value 'dpmsolver'"),
              std::string::npos);

    doc = good;
    doc["toy_model"]["params"]["a"] = "half";
    EXPECT_NE(expectFormatError(doc).find("toy_model.params.a: expected a number"),
              std::string::npos);

    doc = good;
    doc["sample_shape"] = {1, 0, 3};
    EXPECT_NE(expectFormatError(doc).find("sample_shape[1]"), std::string::npos);

    doc = good;
    doc["runs"][1]["steps"][3]["noise_drawn"][0]["shape"] = {1, 3, 5};
    EXPECT_NE(expectFormatError(doc).find("steps[3].noise_drawn[0].shape"), std::string::npos);

    doc = good;
    doc["runs"][0]["num_inference_steps"] = 8;
    EXPECT_NE(expectFormatError(doc).find("set_timesteps.timesteps"), std::string::npos);

    doc = good;
    doc["runs"][0]["step_kwargs"]["generator"] = 3;
    EXPECT_NE(expectFormatError(doc).find("step_kwargs.generator: unsupported"), std::string::npos);

    // Noise missing where the sampler draws: the replay refuses to invent it.
    doc = good;
    doc["runs"][1]["steps"][4]["noise_drawn"] = json::array();
    EXPECT_THROW(replayGoldenSamplerFile(parseGoldenSamplerFile(doc, "t.json")),
                 std::runtime_error);
}

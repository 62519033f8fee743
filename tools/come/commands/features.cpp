// `come features`: HumanML3D joint positions (T, 22, 3) -> features (T-1, 263), float32 .npy.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/npy.hpp"

namespace {

int runFeatures(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"joints", "out", "foot-threshold"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::JointsToFeaturesOptions options;
    options.footContactThreshold = static_cast<float>(args.number("foot-threshold", 0.002));
    if (!(options.footContactThreshold > 0.0f))
        throw come::cli::UsageError("option --foot-threshold must be positive");
    const come::JointClip joints = come::readJointClip(args.str("joints"));
    const come::FeatureClip features = come::featuresFromJoints(joints, options);
    come::writeFeatureClip(args.str("out"), features);
    std::printf("wrote %s: %d frames x %d features\n", args.str("out").c_str(), features.frames,
                come::kFeatureDim);
    return 0;
}

}  // namespace

COME_COMMAND("features", "--joints IN.npy --out OUT.npy [--foot-threshold 0.002]",
             "HumanML3D joint positions (T,22,3) -> 263-dim features (T-1,263)", runFeatures);

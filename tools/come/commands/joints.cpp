// `come joints`: HumanML3D features (T, 263) -> joint positions (T, 22, 3), float32 .npy.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/npy.hpp"

namespace {

int runJoints(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"features", "out", "via"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const std::string via = args.str("via", "ric");
    if (via != "ric" && via != "rotations")
        throw come::cli::UsageError("option --via must be 'ric' or 'rotations', not '" + via + "'");
    const come::FeatureClip features = come::readFeatureClip(args.str("features"));
    const come::JointClip joints =
        via == "ric" ? come::jointsFromFeatures(features) : come::jointsFromRotations(features);
    come::writeJointClip(args.str("out"), joints);
    std::printf("wrote %s: %d frames x %d joints (via %s)\n", args.str("out").c_str(),
                joints.frames, come::kNumJoints, via.c_str());
    return 0;
}

}  // namespace

COME_COMMAND("joints", "--features IN.npy --out OUT.npy [--via ric|rotations]",
             "HumanML3D 263-dim features -> joint positions (T,22,3)", runJoints);

// `come render`: a contact sheet PNG of a clip: HumanML3D features (T, 263), joints (T, 22, 3),
// or a BVH file mapped to the 22 joints by a rig map.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/bandai_import.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/contact_sheet.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/rig_map.hpp"

namespace {

come::JointClip loadClip(const std::string& path, const std::string& rigPath) {
    if (path.size() > 4 && path.substr(path.size() - 4) == ".bvh") {
        if (rigPath.empty()) throw come::cli::UsageError("a .bvh clip needs --rig RIG.json");
        const come::BvhClip bvh = come::readBvh(path);
        std::vector<std::string> names;
        for (const auto& j : bvh.joints) names.push_back(j.name);
        const auto rig = come::bindRigMap(come::readRigMap(rigPath), names, path);
        if (!(bvh.frameTime > 0.0))
            throw std::runtime_error(path + ": frame time must be positive");
        return come::resampleJoints(come::jointsFromBvh(bvh, rig), 1.0 / bvh.frameTime, come::kFps);
    }
    const come::NpyArray array = come::readNpy(path);
    if (array.shape.size() == 2)
        return come::jointsFromFeatures(come::featureClipFromNpy(array, path));
    return come::jointClipFromNpy(array, path);
}

int runRender(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"clip", "out", "frames", "title", "rig"}, {"no-top"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::ContactSheetOptions options;
    const int64_t frames = args.integer("frames", 8);
    if (frames < 1 || frames > 64) throw come::cli::UsageError("option --frames must be in 1..64");
    options.frames = static_cast<int>(frames);
    options.title = args.str("title", args.str("clip"));
    options.topView = !args.has("no-top");
    const come::JointClip clip = loadClip(args.str("clip"), args.str("rig", ""));
    come::savePng(come::renderContactSheet(clip, options), args.str("out"));
    std::printf("wrote %s: %d frames of %d\n", args.str("out").c_str(),
                static_cast<int>(come::contactSheetFrames(clip.frames, options.frames).size()),
                clip.frames);
    return 0;
}

}  // namespace

COME_COMMAND(
    "render",
    "--clip CLIP.npy|CLIP.bvh --out SHEET.png [--frames 8] [--title TEXT] [--rig RIG.json] "
    "[--no-top]",
    "contact sheet of a motion: (T,263) features, (T,22,3) joints or a BVH (20 fps)", runRender);

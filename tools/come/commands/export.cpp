// `come export`: a clip (263-dim features, or joints (T,22,3)) retargeted onto a character and
// written as GLB (skin, mesh, animation) or BVH.
#include <cstdio>
#include <filesystem>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/heading_option.hpp"
#include "come/skeleton/export_clip.hpp"

namespace {

int runExport(const std::vector<std::string>& argv) {
    const come::cli::Args args(
        argv, {"in", "character", "out", "fps", "joint-map", "save-joint-map", "twist", "heading"},
        {"in-place", "foot-lock"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::ExportRequest request;
    request.input = args.str("in");
    request.output = args.str("out");
    request.character = args.str("character", "");
    request.jointMap = args.str("joint-map", "");
    request.saveJointMap = args.str("save-joint-map", "");
    request.fps = static_cast<float>(args.number("fps", 20.0));
    if (request.fps != 20.0f && request.fps != 30.0f && request.fps != 60.0f)
        throw come::cli::UsageError("option --fps must be 20, 30 or 60");
    request.inPlace = args.has("in-place");
    request.footLock = args.has("foot-lock");
    request.heading = come::cli::headingRadians(args);
    const std::string twist = args.str("twist", "minimal");
    if (twist == "minimal")
        request.twist = come::TwistSource::kMinimal;
    else if (twist == "clip")
        request.twist = come::TwistSource::kClipRotations;
    else
        throw come::cli::UsageError("option --twist must be 'minimal' or 'clip'");
    const std::string ext = std::filesystem::path(request.output).extension().string();
    if (ext != ".glb" && ext != ".bvh")
        throw come::cli::UsageError("--out must end in .glb or .bvh");
    const come::ExportSummary s = come::exportClip(request);
    std::printf("wrote %s: %d frames at %g fps on '%s' (%d bones, scale %.4f)%s\n",
                request.output.c_str(), s.frames, s.fps, s.character.c_str(), s.bones, s.scale,
                s.footLocked ? ", feet locked" : "");
    // A user's own character: show the bones the automatic map chose, so a wrong pick is seen
    // and fixed (save it, edit one bone, pass it back with --joint-map).
    const bool builtin = s.character.rfind("builtin:", 0) == 0;
    if (s.automaticJointMap && !builtin)
        std::printf(
            "joint map (automatic; --save-joint-map FILE writes it, --joint-map FILE "
            "reads an edited one):\n%s",
            s.jointMapJson.c_str());
    if (!request.saveJointMap.empty())
        std::printf("wrote joint map %s\n", request.saveJointMap.c_str());
    return 0;
}

}  // namespace

COME_COMMAND(
    "export",
    "--in clip.npy|take.bvh|take.glb|take.fbx [--character "
    "CHAR.glb|builtin:mannequin|builtin:smpl|builtin:bandai] "
    "--out OUT.glb|OUT.bvh [--fps 20|30|60] [--in-place] [--foot-lock] [--joint-map MAP.json] "
    "[--save-joint-map MAP.json] "
    "[--twist minimal|clip] [--heading DEGREES]",
    "retarget a clip onto a character and write GLB or BVH", runExport);

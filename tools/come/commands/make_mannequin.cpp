// `come make-mannequin`: writes the default character (a low-poly skinned humanoid on the SMPL
// skeleton with HumanML3D's bone lengths) as a GLB.
#include <cstdio>

#include "come/args.hpp"
#include "come/command.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/mannequin.hpp"

namespace {

int runMakeMannequin(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, {"out"});
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    const std::string out = args.str("out");
    const come::Character mannequin = come::makeMannequin();
    come::writeGlb(out, mannequin, nullptr);
    size_t vertices = 0;
    for (const auto& m : mannequin.meshes) vertices += m.positions.size();
    std::printf("wrote %s: %zu bones, %zu vertices\n", out.c_str(), mannequin.skeleton.bones.size(),
                vertices);
    return 0;
}

}  // namespace

COME_COMMAND("make-mannequin", "--out assets/characters/mannequin.glb",
             "write the default skinned mannequin character (GLB)", runMakeMannequin);

// A file written by writeBvh, imported headless by Blender's own BVH importer: bone count, bone
// names and frame range. Skips where `blender` is not on PATH (it is large); fails so under
// CI=true (tools/test.sh installs it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "bandai_files.hpp"
#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh.hpp"
#include "support/independent_checker.hpp"
#include "support/shared_dir.hpp"

namespace {

bool blenderOnPath() {
    return std::system("command -v blender > /dev/null 2>&1") == 0;
}

TEST(BvhBlender, ImportsWrittenBandaiClip) {
    COME_REQUIRE_CHECKER(blenderOnPath(), "blender not on PATH (the Blender import check)");
    COME_REQUIRE_BANDAI_CLIPS(dir);
    const auto clip = come::readBvh(dir / (come::test::bandaiClipNames()[1] + ".bvh"));
    const auto scratch = come::test::scratchDir("bvh_blender");
    const auto bvh = scratch / "clip.bvh";
    const auto report = scratch / "report.txt";
    come::writeBvh(bvh, clip);
    // The script prints what the importer built into a small report.
    const auto script = scratch / "import.py";
    come::writeFileAtomically(
        script,
        "import bpy, sys\n"
        "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
        // Debian's Blender 3.4 importer opens files with mode 'rU', which Python 3.11 removed;
        // give the importer a compatible open().
        "import builtins, io_anim_bvh.import_bvh as importer\n"
        "importer.open = lambda f, mode='r', *a, **k: "
        "builtins.open(f, mode.replace('U', ''), *a, **k)\n"
        "bpy.ops.import_anim.bvh(filepath=sys.argv[sys.argv.index('--') + 1],"
        " update_scene_fps=True, update_scene_duration=True)\n"
        "arm = [o for o in bpy.context.scene.objects if o.type == 'ARMATURE'][0]\n"
        "scene = bpy.context.scene\n"
        "action = arm.animation_data.action\n"
        "with open(sys.argv[sys.argv.index('--') + 2], 'w') as f:\n"
        "    f.write('bones %d\\n' % len(arm.data.bones))\n"
        "    for b in arm.data.bones:\n"
        "        f.write('bone %s %s\\n' % (b.name, b.parent.name if b.parent else '-'))\n"
        "    f.write('frames %d %d\\n' % (scene.frame_start, scene.frame_end))\n"
        "    f.write('action %g %g\\n' % tuple(action.frame_range))\n"
        "    f.write('fps %g\\n' % (scene.render.fps / scene.render.fps_base))\n"
        // Joint positions at a few frames, in Blender's Z-up world.
        "    for frame in (1, 40, 100):\n"
        "        scene.frame_set(frame)\n"
        "        for b in arm.pose.bones:\n"
        "            p = arm.matrix_world @ b.head\n"
        "            f.write('pos %d %s %.6f %.6f %.6f\\n' % (frame, b.name, p.x, p.y, p.z))\n");
    const std::string command = "blender -b --factory-startup --python " + script.string() +
                                " -- " + bvh.string() + " " + report.string() + " > " +
                                (scratch / "blender.log").string() + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0)
        << command << "\n"
        << come::readFileLimited(scratch / "blender.log", 1u << 20);
    std::ifstream in(report);
    std::string word;
    int bones = -1, start = -1, end = -1;
    double actionStart = -1, actionEnd = -1, fps = -1;
    std::map<std::string, std::string> parents;
    struct Pose {
        int frame = 0;
        std::string name;
        glm::vec3 p{0.0f};
    };
    std::vector<Pose> poses;
    while (in >> word) {
        if (word == "bones") {
            in >> bones;
        } else if (word == "bone") {
            std::string name, parent;
            in >> name >> parent;
            parents[name] = parent;
        } else if (word == "frames") {
            in >> start >> end;
        } else if (word == "action") {
            in >> actionStart >> actionEnd;
        } else if (word == "fps") {
            in >> fps;
        } else if (word == "pos") {
            Pose pose;
            in >> pose.frame >> pose.name >> pose.p.x >> pose.p.y >> pose.p.z;
            poses.push_back(pose);
        }
    }
    EXPECT_EQ(bones, static_cast<int>(clip.joints.size()));
    for (const auto& joint : clip.joints) {
        ASSERT_EQ(parents.count(joint.name), 1u) << joint.name;
        EXPECT_EQ(parents[joint.name], joint.parent < 0 ? "-" : clip.joints[joint.parent].name);
    }
    // The importer only lengthens the scene's range (default 1..250); the action is exact.
    EXPECT_EQ(start, 1);
    EXPECT_GE(end, clip.frames);
    EXPECT_EQ(actionEnd - actionStart + 1, clip.frames);
    EXPECT_NEAR(fps, 1.0 / clip.frameTime, 0.01);
    // Blender's pose matches our forward kinematics (its import turns Y up into Z up).
    ASSERT_EQ(poses.size(), 3 * clip.joints.size());
    for (const auto& pose : poses) {
        const int joint = clip.findJoint(pose.name);
        ASSERT_GE(joint, 0) << pose.name;
        const auto ours = come::bvhGlobalPositions(clip, pose.frame - 1)[joint];
        const glm::vec3 zUp(ours.x, -ours.z, ours.y);
        EXPECT_LE(glm::length(pose.p - zUp), 1e-2f)
            << pose.name << " frame " << pose.frame << ": blender " << pose.p.x << " " << pose.p.y
            << " " << pose.p.z << ", ours (z up) " << zUp.x << " " << zUp.y << " " << zUp.z;
    }
}

}  // namespace

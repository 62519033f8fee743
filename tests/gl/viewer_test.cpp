// come-viewer end to end: headless runs under xvfb-run (Mesa), checked on real pixels of the
// screenshots (character where the viewer's own camera puts it, panels, the drawn trajectory)
// and on the files a scripted session exports.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "camera.hpp"
#include "come/skeleton/character_gltf.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/npy.hpp"
#include "support/independent_checker.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;
using come::viewer::framingCamera;

namespace {

constexpr int kWidth = 1280, kHeight = 720;

struct Png {
    int width = 0, height = 0;
    std::unique_ptr<unsigned char, void (*)(void*)> data{nullptr, stbi_image_free};
    glm::ivec3 at(int x, int y) const {
        const unsigned char* p = data.get() + (size_t(y) * size_t(width) + size_t(x)) * 3;
        return {p[0], p[1], p[2]};
    }
};

Png readPng(const fs::path& path) {
    Png png;
    int channels = 0;
    png.data.reset(stbi_load(path.string().c_str(), &png.width, &png.height, &channels, 3));
    if (!png.data) ADD_FAILURE() << "cannot read " << path;
    return png;
}

fs::path viewerBinary() {
    const char* dir = std::getenv("COME_BIN_DIR");
    return fs::path(dir && *dir ? dir : (come::test::binaryDir() / "bin").string()) / "come-viewer";
}

bool haveXvfb() {
    return std::system("command -v xvfb-run > /dev/null 2>&1") == 0;
}

// Runs come-viewer under a fresh X server; returns the exit status and fills `output`.
int runViewer(const std::string& args, std::string& output) {
    const std::string command = "xvfb-run -a -s \"-screen 0 1280x720x24\" " +
                                viewerBinary().string() + " " + args + " 2>&1";
    output.clear();
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return -1;
    char buffer[4096];
    while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
    const int status = pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream(path) << text;
}

int difference(const glm::ivec3& a, const glm::ivec3& b) {
    return std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z);
}

bool isPanel(const glm::ivec3& c) {
    return c.x < 45 && c.y < 45 && c.z < 50;
}
bool isTrajectoryOrange(const glm::ivec3& c) {
    return c.x > 200 && c.y > 90 && c.y < 190 && c.z < 80;
}

class ViewerTest : public ::testing::Test {
  protected:
    void SetUp() override {
        COME_REQUIRE_CHECKER(haveXvfb(), "xvfb-run not installed (the viewer tests)");
        ASSERT_TRUE(fs::exists(viewerBinary())) << viewerBinary() << " missing (build come_viewer)";
    }
};

std::string q(const fs::path& p) {
    return "\"" + p.string() + "\"";
}

}  // namespace

TEST_F(ViewerTest, ClipScreenshotShowsCharacterPanelsAndTrajectory) {
    COME_REQUIRE_SHARED(clip, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const fs::path dir = come::test::scratchDir("viewer_shot");
    const come::JointClip joints = come::jointsFromFeatures(come::readFeatureClip(clip));
    ASSERT_GT(joints.frames, 40);
    const int frame = 40;
    const glm::vec3 pelvis = joints.at(frame, come::kPelvis);
    const come::viewer::Camera camera = framingCamera(pelvis);

    // The simplest form: --clip --frame --screenshot.
    std::string out;
    ASSERT_EQ(
        runViewer("--headless --clip " + q(clip) + " --frame 40 --screenshot " + q(dir / "a.png"),
                  out),
        0)
        << out;
    // The same frame with the character and overlays hidden, then a drawn trajectory.
    const glm::vec3 t0 = glm::vec3(pelvis.x - 0.8f, 0.02f, pelvis.z - 0.8f),
                    t1 = glm::vec3(pelvis.x + 0.8f, 0.02f, pelvis.z - 0.8f);
    const std::string script =
        "[{\"action\": \"load_clip\", \"path\": " + q(clip) +
        "}, {\"action\": \"scrub\", \"frame\": 40}, {\"action\": \"frame_camera\"},"
        " {\"action\": \"show\", \"character\": false, \"skeleton\": false,"
        " \"root_path\": false, \"contacts\": false},"
        " {\"action\": \"screenshot\", \"path\": " +
        q(dir / "b.png") +
        "},"
        " {\"action\": \"trajectory\", \"points\": [[" +
        std::to_string(t0.x) + ", " + std::to_string(t0.z) + "], [" + std::to_string(t1.x) + ", " +
        std::to_string(t1.z) +
        "]]},"
        " {\"action\": \"screenshot\", \"path\": " +
        q(dir / "c.png") + "}]";
    writeText(dir / "shot.json", script);
    ASSERT_EQ(runViewer("--headless --script " + q(dir / "shot.json"), out), 0) << out;

    const Png a = readPng(dir / "a.png"), b = readPng(dir / "b.png"), c = readPng(dir / "c.png");
    ASSERT_EQ(a.width, kWidth);
    ASSERT_EQ(a.height, kHeight);
    ASSERT_EQ(b.width, kWidth);
    ASSERT_EQ(c.width, kWidth);

    // The character: where the camera projects the pelvis, spine and chest, the shot with the
    // character differs from the one without it.
    for (int joint : {int(come::kPelvis), int(come::kSpine2), int(come::kSpine3)}) {
        const auto p = camera.project(joints.at(frame, joint), kWidth, kHeight);
        ASSERT_TRUE(p.has_value());
        const int x = int(p->x), y = int(p->y);
        ASSERT_TRUE(x > 400 && x < 940 && y > 10 && y < 600)
            << "joint " << joint << " at " << x << "," << y;
        EXPECT_GT(difference(a.at(x, y), b.at(x, y)), 40)
            << "joint " << joint << " at " << x << "," << y;
    }
    // The sky above the horizon, between the panels, is the background colour in both shots
    // (0.30, 0.34, 0.40).
    const glm::ivec3 sky(77, 87, 102);
    EXPECT_LT(difference(a.at(660, 40), sky), 8);
    EXPECT_LT(difference(b.at(660, 40), sky), 8);

    // The panels: the prompt panel's left margin (its right edge holds a scrollbar when the
    // content overflows) and the timeline's top band are panel-dark.
    int dark = 0, total = 0;
    for (int y = 60; y < 560; y += 5, ++total) dark += isPanel(a.at(14, y));
    EXPECT_GT(dark, total * 8 / 10) << dark << " of " << total;
    dark = total = 0;
    for (int x = 420; x < 1250; x += 10, ++total) dark += isPanel(a.at(x, kHeight - 14));
    EXPECT_GT(dark, total * 8 / 10) << dark << " of " << total;
    // ... and the scene between them is not.
    EXPECT_FALSE(isPanel(a.at(660, 40)));

    // The trajectory: orange near its projected midpoint in c, never in b.
    const auto mid = camera.project((t0 + t1) * 0.5f, kWidth, kHeight);
    ASSERT_TRUE(mid.has_value());
    ASSERT_TRUE(mid->x > 400 && mid->x < 930 && mid->y > 190 && mid->y < 590)
        << mid->x << "," << mid->y;
    int orangeC = 0, orangeB = 0;
    for (int dy = -4; dy <= 4; ++dy)
        for (int dx = -4; dx <= 4; ++dx) {
            orangeC += isTrajectoryOrange(c.at(int(mid->x) + dx, int(mid->y) + dy));
            orangeB += isTrajectoryOrange(b.at(int(mid->x) + dx, int(mid->y) + dy));
        }
    EXPECT_GT(orangeC, 0);
    EXPECT_EQ(orangeB, 0);
}

TEST_F(ViewerTest, ScriptedSessionExportsGlbAndBvhFromTheDatasetBrowser) {
    COME_REQUIRE_SHARED(clip, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const fs::path dir = come::test::scratchDir("viewer_export");
    const fs::path data = dir / "data";
    fs::create_directories(data / "new_joint_vecs");
    fs::create_directories(data / "texts");
    fs::copy_file(clip, data / "new_joint_vecs" / "012314.npy");
    writeText(data / "texts" / "012314.txt",
              "a person walks forward.#a/DET person/NOUN walk/VERB forward/ADV#0.0#0.0\n");
    writeText(data / "test.txt", "012314\n");
    const int frames = come::readFeatureClip(clip).frames;

    const std::string script = "[{\"action\": \"open_dataset\", \"path\": " + q(data) +
                               ", \"split\": \"test\"}, {\"action\": \"play_item\", \"index\": 0},"
                               " {\"action\": \"scrub\", \"frame\": 10},"
                               " {\"action\": \"export\", \"path\": " +
                               q(dir / "out.glb") +
                               "},"
                               " {\"action\": \"export\", \"path\": " +
                               q(dir / "out.bvh") + ", \"in_place\": true, \"foot_lock\": true}]";
    writeText(dir / "export.json", script);
    std::string out;
    ASSERT_EQ(runViewer("--headless --script " + q(dir / "export.json"), out), 0) << out;
    EXPECT_NE(out.find("out.glb"), std::string::npos) << out;

    const come::GltfAnimated glb = come::loadAnimatedGltf((dir / "out.glb").string(), 20.0f);
    EXPECT_FALSE(glb.character.meshes.empty());
    EXPECT_GE(glb.character.skeleton.bones.size(), size_t(22));
    EXPECT_NEAR(glb.animation.frames, frames, 1);
    std::ifstream bvh(dir / "out.bvh");
    std::string first;
    std::getline(bvh, first);
    EXPECT_EQ(first.rfind("HIERARCHY", 0), 0u) << first;
}

TEST_F(ViewerTest, ScriptErrorsNameTheActionAndGenerateExplainsWhyItIsUnavailable) {
    const fs::path dir = come::test::scratchDir("viewer_errors");
    writeText(dir / "bad.json", "[{\"action\": \"scrub\", \"frame\": \"forty\"}]");
    std::string out;
    EXPECT_NE(runViewer("--headless --script " + q(dir / "bad.json"), out), 0);
    EXPECT_NE(out.find("action 0"), std::string::npos) << out;
    EXPECT_NE(out.find("'frame'"), std::string::npos) << out;

    writeText(
        dir / "gen.json",
        "[{\"action\": \"set_prompt\", \"text\": \"a person jumps\"}, {\"action\": \"generate\"}]");
    EXPECT_NE(runViewer("--headless --no-model --script " + q(dir / "gen.json"), out), 0);
    EXPECT_NE(out.find("no model loaded"), std::string::npos) << out;

    writeText(dir / "deep.json", std::string(100, '[') + std::string(100, ']'));
    EXPECT_NE(runViewer("--headless --script " + q(dir / "deep.json"), out), 0);
    EXPECT_NE(out.find("nested"), std::string::npos) << out;
}

// The device and precision dropdowns (the script's set_device): the model moves in the
// background and generation goes on there; a device this machine lacks is refused by name and
// the model stays where it was.
TEST_F(ViewerTest, TheModelMovesToAnotherPrecisionAndGenerationGoesOn) {
    const fs::path model = come::test::sourceDir() / "assets/models/default";
    if (!fs::exists(model / "model.json")) GTEST_SKIP() << model << " not found (no shipped model)";
    const fs::path dir = come::test::scratchDir("viewer_device");
    writeText(dir / "move.json",
              "[{\"action\": \"set_device\", \"device\": \"cpu\", \"precision\": "
              "\"bfloat16\"},"
              " {\"action\": \"set_prompt\", \"text\": \"A person walks forward.\"},"
              " {\"action\": \"generate\"}, {\"action\": \"wait\"},"
              " {\"action\": \"export\", \"path\": " +
                  q(dir / "walk.bvh") + "}]");
    std::string out;
    ASSERT_EQ(
        runViewer("--headless --model " + q(model) + " --script " + q(dir / "move.json"), out), 0)
        << out;
    EXPECT_NE(out.find("model on cpu (bfloat16)"), std::string::npos) << out;
    std::ifstream bvh(dir / "walk.bvh");
    std::string first;
    std::getline(bvh, first);
    EXPECT_EQ(first.rfind("HIERARCHY", 0), 0u) << first;

    writeText(dir / "missing.json", "[{\"action\": \"set_device\", \"device\": \"cuda:99\"}]");
    EXPECT_NE(
        runViewer("--headless --model " + q(model) + " --script " + q(dir / "missing.json"), out),
        0);
    EXPECT_NE(out.find("cuda:99"), std::string::npos) << out;
    EXPECT_NE(out.find("action 0"), std::string::npos) << out;
    EXPECT_NE(runViewer("--headless --device gpu --model " + q(model) + " --script " +
                            q(dir / "move.json"),
                        out),
              0);
    EXPECT_NE(out.find("unknown device \"gpu\""), std::string::npos) << out;
}

// `--prompt` generates with the shipped default model and shoots: the scene shows the same clip
// `come generate` makes from that prompt and seed (drawn at the same frame, nearly the same
// pixels), and not another frame of it.
TEST_F(ViewerTest, PromptScreenshotShowsTheClipTheModelGenerates) {
    const fs::path model = come::test::sourceDir() / "assets/models/default";
    if (!fs::exists(model / "model.json")) GTEST_SKIP() << model << " not found (no shipped model)";
    const fs::path come = viewerBinary().parent_path() / "come";
    ASSERT_TRUE(fs::exists(come)) << come;
    const fs::path dir = come::test::scratchDir("viewer_prompt");
    const std::string prompt = "\"A person waves the right hand above the head in a normal way.\"";
    std::string out;
    ASSERT_EQ(runViewer("--headless --prompt " + prompt + " --frame 40 --screenshot " +
                            q(dir / "prompt.png"),
                        out),
              0)
        << out;
    const std::string generate = q(come) + " generate --prompt " + prompt +
                                 " --seconds 6 --seed 1 --out " + q(dir / "clip.npy") +
                                 " > /dev/null 2>&1";
    ASSERT_EQ(std::system(generate.c_str()), 0) << generate;
    for (const char* frame : {"40", "100"})
        ASSERT_EQ(runViewer("--headless --clip " + q(dir / "clip.npy") + " --frame " + frame +
                                " --screenshot " + q(dir / (std::string("clip") + frame + ".png")),
                            out),
                  0)
            << out;
    const Png shot = readPng(dir / "prompt.png"), same = readPng(dir / "clip40.png"),
              other = readPng(dir / "clip100.png");
    ASSERT_EQ(shot.width, kWidth);
    // Fraction of scene pixels (between the panels) that differ visibly.
    auto changed = [&](const Png& a, const Png& b) {
        int n = 0, total = 0;
        for (int y = 20; y < 590; y += 2)
            for (int x = 400; x < 930; x += 2, ++total)
                n += difference(a.at(x, y), b.at(x, y)) > 30;
        return double(n) / total;
    };
    const double sameFrame = changed(shot, same), otherFrame = changed(shot, other);
    std::printf("changed pixels: same frame %.4f, frame 100 %.4f\n", sameFrame, otherFrame);
    EXPECT_LT(sameFrame, 0.005);
    EXPECT_GT(otherFrame, 0.01);
    EXPECT_GT(otherFrame, 5 * sameFrame);
}

// The user's character in the viewer: a GLB whose bones no naming rule knows is mapped by its
// shape, the map saved, a joint changed and saved again, an impossible change refused naming the
// bone, the saved map given back with --joint-map; an exported GLB and BVH open for preview.
TEST_F(ViewerTest, CharacterMapIsEditedAndSavedAndExportedFilesPreview) {
    COME_REQUIRE_SHARED(clip, "data/humanml3d-reference/new_joint_vecs/012314.npy");
    const fs::path dir = come::test::scratchDir("viewer_character");
    come::Character figure = come::loadCharacterGltf(
        (come::test::sourceDir() / "assets/characters/mannequin.glb").string());
    std::vector<std::string> original;
    for (size_t i = 0; i < figure.skeleton.bones.size(); ++i) {
        original.push_back(figure.skeleton.bones[i].name);
        figure.skeleton.bones[i].name = "Bone." + std::to_string(100 + i);
    }
    come::writeGlb(dir / "figure.glb", figure, nullptr);
    const int frames = come::readFeatureClip(clip).frames;

    const std::string script =
        "[{\"action\": \"load_clip\", \"path\": " + q(clip) +
        "},"
        " {\"action\": \"export\", \"path\": " +
        q(dir / "out.glb") +
        "},"
        " {\"action\": \"export\", \"path\": " +
        q(dir / "out.bvh") +
        "},"
        " {\"action\": \"load_character\", \"path\": " +
        q(dir / "figure.glb") +
        "},"
        " {\"action\": \"save_joint_map\", \"path\": " +
        q(dir / "proposed.json") +
        "},"
        " {\"action\": \"set_joint_bone\", \"joint\": \"spine2\", \"bone\": null},"
        " {\"action\": \"save_joint_map\", \"path\": " +
        q(dir / "edited.json") +
        "},"
        " {\"action\": \"load_clip\", \"path\": " +
        q(dir / "out.glb") +
        "},"
        " {\"action\": \"export\", \"path\": " +
        q(dir / "from_glb.bvh") +
        "},"
        " {\"action\": \"load_clip\", \"path\": " +
        q(dir / "out.bvh") +
        "},"
        " {\"action\": \"export\", \"path\": " +
        q(dir / "from_bvh.bvh") +
        "},"
        " {\"action\": \"browse_tab\", \"tab\": \"character\"},"
        " {\"action\": \"screenshot\", \"path\": " +
        q(dir / "character.png") + "}]";
    writeText(dir / "session.json", script);
    std::string out;
    ASSERT_EQ(runViewer("--headless --no-model --script " + q(dir / "session.json"), out), 0)
        << out;

    // Proposed by shape: each joint on the renamed copy of the bone the names gave.
    const auto proposed = nlohmann::json::parse(std::ifstream(dir / "proposed.json"));
    ASSERT_EQ(proposed.size(), 22u) << proposed.dump();
    for (const auto& [joint, bone] : proposed.items()) {
        if (bone.is_null()) continue;
        const std::string name = bone.get<std::string>();
        const size_t index = std::stoul(name.substr(5)) - 100;
        ASSERT_LT(index, original.size()) << name;
        std::string lower = original[index];
        for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
        EXPECT_EQ(lower, joint) << joint << " -> " << name << " (" << original[index] << ")";
    }
    auto edited = nlohmann::json::parse(std::ifstream(dir / "edited.json"));
    EXPECT_TRUE(edited["spine2"].is_null());
    edited["spine2"] = proposed["spine2"];
    EXPECT_EQ(edited, proposed);

    // The previews retargeted and exported again: the clip's length, 20 fps.
    for (const char* name : {"from_glb.bvh", "from_bvh.bvh"}) {
        std::ifstream bvh(dir / name);
        std::string text((std::istreambuf_iterator<char>(bvh)), {});
        const auto at = text.find("Frames: ");
        ASSERT_NE(at, std::string::npos) << name;
        EXPECT_NEAR(std::stoi(text.substr(at + 8)), frames, 1) << name;
    }
    const Png shot = readPng(dir / "character.png");
    EXPECT_EQ(shot.width, kWidth);

    // The saved map given back on the command line is the map in use.
    writeText(dir / "again.json",
              "[{\"action\": \"save_joint_map\", \"path\": " + q(dir / "again_map.json") + "}]");
    ASSERT_EQ(
        runViewer("--headless --no-model --character " + q(dir / "figure.glb") + " --joint-map " +
                      q(dir / "edited.json") + " --script " + q(dir / "again.json"),
                  out),
        0)
        << out;
    EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "again_map.json")),
              nlohmann::json::parse(std::ifstream(dir / "edited.json")));

    // A bone used twice: refused, naming it; the session stops with the action's number.
    writeText(dir / "bad.json",
              "[{\"action\": \"load_character\", \"path\": " + q(dir / "figure.glb") +
                  "}, {\"action\": \"set_joint_bone\", \"joint\": \"l_wrist\", "
                  "\"bone\": \"" +
                  proposed["r_wrist"].get<std::string>() + "\"}]");
    EXPECT_NE(runViewer("--headless --no-model --script " + q(dir / "bad.json"), out), 0);
    EXPECT_NE(out.find("action 1"), std::string::npos) << out;
    EXPECT_NE(out.find(proposed["r_wrist"].get<std::string>()), std::string::npos) << out;
}

// The sequence track (timeline panel) drives the same composition as `come generate`: a
// three-segment track composed, one segment regenerated and the clip extended in the viewer give
// exactly the files the CLI writes from the viewer's saved timeline (same seed and settings),
// and refusals name the action.
TEST_F(ViewerTest, TheSequenceTrackComposesWhatTheCliComposes) {
    const fs::path model = come::test::sourceDir() / "assets/models/default";
    if (!fs::exists(model / "model.json")) GTEST_SKIP() << model << " not found (no shipped model)";
    const fs::path come = viewerBinary().parent_path() / "come";
    ASSERT_TRUE(fs::exists(come)) << come;
    const fs::path dir = come::test::scratchDir("viewer_sequence");
    const std::string walk = "A person walks forward in a normal way.";
    const std::string wave = "A person waves both hands above the head in a normal way.";
    writeText(dir / "track.json",
              "[{\"action\": \"add_segment\", \"prompt\": \"" + walk +
                  "\", \"seconds\": 5},"
                  " {\"action\": \"add_segment\", \"prompt\": \"" +
                  wave +
                  "\", \"seconds\": 3},"
                  " {\"action\": \"add_segment\", \"prompt\": \"A person runs.\", \"seconds\": 6},"
                  " {\"action\": \"resize_segment\", \"index\": 2, \"seconds\": 4},"
                  " {\"action\": \"compose\"}, {\"action\": \"wait\"},"
                  " {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_timeline.bvh") +
                  "},"
                  " {\"action\": \"save_sequence\", \"path\": " +
                  q(dir / "shot.json") +
                  "},"
                  " {\"action\": \"regenerate_segment\", \"index\": 1}, {\"action\": \"wait\"},"
                  " {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_regenerated.bvh") +
                  "},"
                  " {\"action\": \"set_prompt\", \"text\": \"A person bows.\"},"
                  " {\"action\": \"extend\", \"seconds\": 2}, {\"action\": \"wait\"},"
                  " {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_extended.bvh") + "}]");
    std::string out;
    ASSERT_EQ(
        runViewer("--headless --model " + q(model) + " --script " + q(dir / "track.json"), out), 0)
        << out;
    EXPECT_NE(out.find("viewer_timeline.bvh (240 frames"), std::string::npos) << out;
    EXPECT_NE(out.find("viewer_regenerated.bvh (240 frames"), std::string::npos) << out;
    EXPECT_NE(out.find("viewer_extended.bvh (280 frames"), std::string::npos) << out;

    const auto cli = [&](const std::string& args) {
        const std::string command = q(come) + " generate " + args + " > /dev/null 2>&1";
        ASSERT_EQ(std::system(command.c_str()), 0) << command;
    };
    const auto bytes = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    cli("--timeline " + q(dir / "shot.json") + " --out " + q(dir / "cli_timeline.npy"));
    cli("--timeline " + q(dir / "shot.json") + " --out " + q(dir / "cli_timeline.bvh"));
    cli("--redo " + q(dir / "cli_timeline.npy") + " --span 5:8 --prompt \"" + wave + "\" --out " +
        q(dir / "cli_regenerated.npy"));
    cli("--redo " + q(dir / "cli_timeline.npy") + " --span 5:8 --prompt \"" + wave + "\" --out " +
        q(dir / "cli_regenerated.bvh"));
    cli("--extend " + q(dir / "cli_regenerated.npy") +
        " --seconds 2 --prompt \"A person bows.\" "
        "--out " +
        q(dir / "cli_extended.bvh"));
    for (const char* name : {"timeline", "regenerated", "extended"}) {
        const std::string viewer = bytes(dir / (std::string("viewer_") + name + ".bvh"));
        EXPECT_FALSE(viewer.empty()) << name;
        EXPECT_TRUE(viewer == bytes(dir / (std::string("cli_") + name + ".bvh")))
            << "the viewer's " << name << " clip is not the CLI's";
    }

    writeText(dir / "bad.json",
              "[{\"action\": \"add_segment\", \"prompt\": \"x\", \"seconds\": 2},"
              " {\"action\": \"regenerate_segment\", \"index\": 7}]");
    EXPECT_NE(runViewer("--headless --model " + q(model) + " --script " + q(dir / "bad.json"), out),
              0);
    EXPECT_NE(out.find("action 1"), std::string::npos) << out;
    EXPECT_NE(out.find("no segment 7"), std::string::npos) << out;
    writeText(dir / "short.json",
              "[{\"action\": \"add_segment\", \"prompt\": \"x\", \"seconds\": 0}]");
    EXPECT_NE(
        runViewer("--headless --model " + q(model) + " --script " + q(dir / "short.json"), out), 0);
    EXPECT_NE(out.find("field 'seconds'"), std::string::npos) << out;
}

// Constraints in the viewer (the script's key_pose / add_target / guidance, the panel's
// buttons) give the clip `come generate --targets` gives for the same pose and target.
TEST_F(ViewerTest, KeyedPosesAndTargetsGiveTheClipTheCliGives) {
    const fs::path model = come::test::sourceDir() / "assets/models/default";
    if (!fs::exists(model / "model.json")) GTEST_SKIP() << model << " not found (no shipped model)";
    const fs::path come = viewerBinary().parent_path() / "come";
    ASSERT_TRUE(fs::exists(come)) << come;
    const fs::path dir = come::test::scratchDir("viewer_targets");
    const std::string walk = "A person walks forward in a normal way.";
    const std::string raise = "A thug raises the right hand above the head with a swagger.";
    writeText(dir / "keys.json",
              "[{\"action\": \"set_prompt\", \"text\": \"" + raise +
                  "\"}, {\"action\": \"generate\"}, {\"action\": \"wait\"},"
                  " {\"action\": \"scrub\", \"frame\": 30}, {\"action\": \"key_pose\", "
                  "\"seconds\": 3.0},"
                  " {\"action\": \"add_target\", \"joint\": \"l_wrist\", \"seconds\": 1.0, "
                  "\"position\": [0.4, 1.2, 0.6]},"
                  " {\"action\": \"guidance\", \"value\": 1.0, \"pin_feet\": true},"
                  " {\"action\": \"set_prompt\", \"text\": \"" +
                  walk +
                  "\"}, {\"action\": \"generate\"}, {\"action\": \"wait\"},"
                  " {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_keyed.bvh") + "}]");
    std::string out;
    ASSERT_EQ(
        runViewer("--headless --model " + q(model) + " --script " + q(dir / "keys.json"), out), 0)
        << out;
    EXPECT_NE(out.find("viewer_keyed.bvh (120 frames"), std::string::npos) << out;

    const auto cli = [&](const std::string& args) {
        const std::string command = q(come) + " generate " + args + " > /dev/null 2>&1";
        ASSERT_EQ(std::system(command.c_str()), 0) << command;
    };
    cli("--prompt \"" + raise + "\" --out " + q(dir / "raise.npy"));
    writeText(dir / "targets.json",
              "{\"fps\": 20, \"targets\": [{\"t\": 1.0, \"joint\": \"l_wrist\", \"position\": "
              "[0.4, 1.2, 0.6]}], \"poses\": [{\"t\": 3.0, \"clip\": \"raise.npy\", \"frame\": "
              "30}]}");
    cli("--prompt \"" + walk + "\" --targets " + q(dir / "targets.json") + " --out " +
        q(dir / "cli_keyed.bvh"));
    const auto bytes = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string viewer = bytes(dir / "viewer_keyed.bvh");
    EXPECT_FALSE(viewer.empty());
    EXPECT_TRUE(viewer == bytes(dir / "cli_keyed.bvh"))
        << "the viewer's keyed clip is not the CLI's";

    writeText(dir / "bad.json",
              "[{\"action\": \"add_target\", \"joint\": \"hand\", \"seconds\": "
              "1, \"position\": [0, 1, 0]}]");
    EXPECT_NE(runViewer("--headless --model " + q(model) + " --script " + q(dir / "bad.json"), out),
              0);
    EXPECT_NE(out.find("no joint named 'hand'"), std::string::npos) << out;
}

// Live mode: each edit supersedes the preview still running, and what the viewer ends up showing
// is exactly the CLI's clip of the last settings with live mode's sampler and steps; Generate
// pressed during a preview makes the full clip once the preview has given way.
TEST_F(ViewerTest, LiveModeShowsThePreviewOfTheLatestEdit) {
    const fs::path model = come::test::sourceDir() / "assets/models/default";
    if (!fs::exists(model / "model.json")) GTEST_SKIP() << model << " not found (no shipped model)";
    const fs::path come = viewerBinary().parent_path() / "come";
    ASSERT_TRUE(fs::exists(come)) << come;
    const fs::path dir = come::test::scratchDir("viewer_live");
    const std::string walk = "A person walks forward and turns left.";
    const std::string wave = "A person waves both hands above the head in a normal way.";
    writeText(dir / "live.json",
              "[{\"action\": \"live\", \"on\": true},"
              " {\"action\": \"set_prompt\", \"text\": \"" +
                  walk +
                  "\"},"
                  " {\"action\": \"set_cfg\", \"value\": 1.5}, {\"action\": \"wait\"},"
                  " {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_live.bvh") +
                  "},"
                  " {\"action\": \"set_cfg\", \"value\": 2.5},"
                  " {\"action\": \"set_prompt\", \"text\": \"" +
                  wave +
                  "\"},"
                  " {\"action\": \"generate\"}, {\"action\": \"wait\"},"
                  " {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_full.bvh") +
                  "},"
                  " {\"action\": \"add_segment\", \"prompt\": \"" +
                  walk +
                  "\", \"seconds\": 3},"
                  " {\"action\": \"set_cfg\", \"value\": 2.0}, {\"action\": \"compose\"},"
                  " {\"action\": \"wait\"}, {\"action\": \"export\", \"path\": " +
                  q(dir / "viewer_composed.bvh") + "}]");
    std::string out;
    ASSERT_EQ(
        runViewer("--headless --model " + q(model) + " --script " + q(dir / "live.json"), out), 0)
        << out;
    // The start-up prompt's preview gave way to the edits; one preview of the last was shown.
    // With the shipped student, live mode previews with it at its default 2 steps.
    EXPECT_NE(out.find("live preview 1 (2 lcm steps; 1 superseded)"), std::string::npos) << out;
    EXPECT_NE(out.find("generated 1 sample(s)"), std::string::npos) << out;
    // Compose asked for while the preview of the new CFG ran: the 3 s composition, not a preview.
    EXPECT_NE(out.find("viewer_composed.bvh (60 frames"), std::string::npos) << out;

    const auto cli = [&](const std::string& args, const fs::path& to) {
        const std::string command =
            q(come) + " generate " + args + " --out " + q(to) + " > /dev/null 2>&1";
        ASSERT_EQ(std::system(command.c_str()), 0) << command;
    };
    cli("--prompt \"" + walk + "\" --cfg 1.5 --steps 2 --sampler lcm", dir / "cli_live.bvh");
    cli("--prompt \"" + wave + "\"", dir / "cli_full.bvh");
    const auto bytes = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_FALSE(bytes(dir / "viewer_live.bvh").empty());
    EXPECT_TRUE(bytes(dir / "viewer_live.bvh") == bytes(dir / "cli_live.bvh"))
        << "the live preview is not the clip of the last edit";
    EXPECT_TRUE(bytes(dir / "viewer_full.bvh") == bytes(dir / "cli_full.bvh"))
        << "Generate in live mode did not make the full clip";

    writeText(dir / "bad.json", "[{\"action\": \"live\", \"steps\": 50}]");
    EXPECT_NE(runViewer("--headless --model " + q(model) + " --script " + q(dir / "bad.json"), out),
              0);
    EXPECT_NE(out.find("steps"), std::string::npos) << out;
}

// The glTF loader on our own GLBs (round trip) and on damaged ones: truncations, accessors and
// buffer views pointing past the data, huge counts, bad indices, cycles, deep nesting, random
// byte damage. Every failure must be a std::runtime_error naming the file, never a crash, and
// for the targeted damage also the element and field (or the external file) at fault.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include <nlohmann/json.hpp>

#include "come/skeleton/character_gltf.hpp"
#include "come/skeleton/glb_export.hpp"
#include "come/skeleton/mannequin.hpp"
#include "support/shared_dir.hpp"

namespace come {
namespace {

using nlohmann::json;

struct Glb {
    json doc;
    std::string bin;
};

Glb split(const std::string& bytes) {
    uint32_t jsonLength, binLength;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    std::memcpy(&binLength, bytes.data() + 20 + jsonLength, 4);
    return {json::parse(bytes.substr(20, jsonLength)), bytes.substr(28 + jsonLength, binLength)};
}

std::string join(const Glb& g) {
    std::string text = g.doc.dump();
    while (text.size() % 4) text.push_back(' ');
    std::string out;
    auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(0x46546C67u);
    u32(2);
    u32(static_cast<uint32_t>(28 + text.size() + g.bin.size()));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534Au);
    out += text;
    u32(static_cast<uint32_t>(g.bin.size()));
    u32(0x004E4942u);
    out += g.bin;
    return out;
}

const std::string& mannequinGlb() {
    static const std::string bytes = encodeGlb(makeMannequin(), nullptr);
    return bytes;
}

// Parses and reports: "ok", or the error (which must name the file).
std::string outcome(const std::string& bytes) {
    try {
        parseCharacterGltf(bytes, "damaged.glb", "");
        return "ok";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("damaged.glb", 0), 0u) << what;
        return what;
    }
}

// The loader refuses `g` with a message holding `needle` (the element and field at fault).
void expectError(const Glb& g, const std::string& needle) {
    ASSERT_FALSE(needle.empty());
    const std::string what = outcome(join(g));
    EXPECT_NE(what, "ok");
    EXPECT_NE(what.find(needle), std::string::npos) << what;
}

TEST(GltfLoader, RoundTripsTheMannequin) {
    const Character original = makeMannequin();
    const Character loaded = parseCharacterGltf(mannequinGlb(), "mannequin.glb", "");
    ASSERT_EQ(loaded.skeleton.bones.size(), original.skeleton.bones.size());
    for (size_t b = 0; b < loaded.skeleton.bones.size(); ++b) {
        const Bone& x = loaded.skeleton.bones[b];
        const Bone& y = original.skeleton.bones[b];
        EXPECT_EQ(x.name, y.name);
        EXPECT_EQ(x.parent, y.parent);
        EXPECT_LT(glm::distance(x.translation, y.translation), 1e-6f);
        EXPECT_GT(std::fabs(glm::dot(x.rotation, y.rotation)), 1.0f - 1e-6f);
    }
    ASSERT_EQ(loaded.meshes.size(), 1u);
    EXPECT_EQ(loaded.meshes[0].positions.size(), original.meshes[0].positions.size());
    EXPECT_EQ(loaded.meshes[0].indices, original.meshes[0].indices);
    for (size_t v = 0; v < loaded.meshes[0].positions.size(); ++v) {
        EXPECT_EQ(loaded.meshes[0].joints[v], original.meshes[0].joints[v]);
        EXPECT_LT(glm::distance(loaded.meshes[0].positions[v], original.meshes[0].positions[v]),
                  1e-6f);
    }
    ASSERT_EQ(loaded.materials.size(), 1u);
    EXPECT_NEAR(loaded.materials[0].baseColor.x, 0.62f, 1e-6f);
}

TEST(GltfLoader, CommittedMannequinMatchesTheGenerator) {
    const auto path = test::sourceDir() / "assets/characters/mannequin.glb";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not generated";
    const Character committed = loadCharacterGltf(path.string());
    const Character fresh = makeMannequin();
    ASSERT_EQ(committed.skeleton.bones.size(), fresh.skeleton.bones.size());
    for (size_t b = 0; b < fresh.skeleton.bones.size(); ++b)
        EXPECT_LT(glm::distance(committed.skeleton.bones[b].translation,
                                fresh.skeleton.bones[b].translation),
                  1e-6f);
}

TEST(GltfLoader, Truncations) {
    const std::string& bytes = mannequinGlb();
    for (size_t n = 0; n < bytes.size(); n += 1 + n / 8)
        EXPECT_NE(outcome(bytes.substr(0, n)), "ok") << n;
}

TEST(GltfLoader, ContainerDamage) {
    std::string bytes = mannequinGlb();
    uint32_t big = 0x7fffffff;
    std::string b1 = bytes;
    std::memcpy(&b1[8], &big, 4);  // total length
    EXPECT_NE(outcome(b1).find("exceeds the file size"), std::string::npos);
    std::string b2 = bytes;
    std::memcpy(&b2[12], &big, 4);  // JSON chunk length
    EXPECT_NE(outcome(b2).find("JSON chunk"), std::string::npos);
    std::string b3 = bytes;
    b3[4] = 1;  // version
    EXPECT_NE(outcome(b3).find("version"), std::string::npos);
    EXPECT_NE(outcome("glTF"), "ok");
    EXPECT_NE(outcome(""), "ok");
    EXPECT_NE(outcome("{\"asset\": {\"version\": \"2.0\"}}"), "ok");  // no skin
}

TEST(GltfLoader, BadAccessorsAndViews) {
    const Glb good = split(mannequinGlb());
    {
        Glb g = good;
        g.doc["accessors"][0]["count"] = 1000000000;
        expectError(g, "accessor 0");
    }
    {
        Glb g = good;
        for (auto& a : g.doc["accessors"]) a["count"] = 4294967295u;
        expectError(g, "count");
    }
    {
        Glb g = good;
        g.doc["bufferViews"][1]["byteOffset"] = 1u << 30;
        expectError(g, "bufferView 1 runs past the end of its buffer");
    }
    {
        Glb g = good;
        g.doc["accessors"][2]["byteOffset"] = 4000000000u;
        expectError(g,
                    "accessor 2 (mesh 0 'mannequin' primitive 0 NORMAL): runs past the end of "
                    "bufferView 2");
    }
    {
        Glb g = good;
        for (auto& v : g.doc["bufferViews"]) v["byteLength"] = 4;
        expectError(g, "runs past the end of bufferView 0");
    }
    {
        Glb g = good;
        g.doc["accessors"][1]["bufferView"] = 999;
        expectError(
            g, "accessor 1 (mesh 0 'mannequin' primitive 0 POSITION): bufferView 999 out of range");
    }
    {
        Glb g = good;
        g.doc["accessors"][1]["componentType"] = 5130;  // double: not glTF
        expectError(g, "accessor 1 (mesh 0 'mannequin' primitive 0 POSITION): component type 5130");
    }
    {
        Glb g = good;
        g.doc["bufferViews"][2]["byteStride"] = 2;
        expectError(g, "`byteStride' must be the multiple of 4");
    }
    {
        Glb g = good;
        g.doc["meshes"][0]["primitives"][0]["indices"] = 1;  // a float VEC3 accessor as indices
        expectError(g, "accessor 1 (mesh 0 'mannequin' primitive 0 indices): has 3 components");
    }
    {
        Glb g = good;
        g.doc["accessors"][0]["sparse"] = {
            {"count", 1},
            {"indices", {{"bufferView", 0}, {"componentType", 5125}}},
            {"values", {{"bufferView", 0}}}};
        expectError(g, "sparse accessors are not supported");
    }
}

TEST(GltfLoader, BadHierarchyAndSkin) {
    const Glb good = split(mannequinGlb());
    {
        Glb g = good;
        g.doc["nodes"][3]["children"].push_back(0);  // a cycle through the pelvis
        expectError(g, "node 0: hierarchy deeper than 256 (or a cycle)");
    }
    {
        Glb g = good;
        g.doc["nodes"][1]["children"] = {9999};
        expectError(g, "node 1: child 9999 invalid");
    }
    {
        Glb g = good;
        g.doc["skins"][0]["joints"][3] = 12345;
        expectError(g, "joint node 12345 out of range");
    }
    {
        Glb g = good;
        g.doc["nodes"][4]["rotation"] = {0, 0, 0, 0};
        expectError(g, "node 4 'L_Knee': rotation is not a unit quaternion");
    }
    {
        Glb g = good;
        g.doc["nodes"][4]["scale"] = {0, 0, 0};
        expectError(g, "node 4 'L_Knee': scale component 0 is 0");
    }
    {
        Glb g = good;
        g.doc["buffers"][0]["uri"] =
            "/etc/passwd";  // external files are refused without a base folder
        expectError(g, "/etc/passwd");
    }
    {
        Glb g = good;
        std::string text = g.doc.dump();
        text.insert(text.size() - 1,
                    ",\"extras\":" + std::string(200000, '[') + std::string(200000, ']'));
        // Re-encode with the deep text by hand.
        Glb raw = g;
        std::string bytes;
        while (text.size() % 4) text.push_back(' ');
        auto u32 = [&](uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
        u32(0x46546C67u);
        u32(2);
        u32(static_cast<uint32_t>(28 + text.size() + raw.bin.size()));
        u32(static_cast<uint32_t>(text.size()));
        u32(0x4E4F534Au);
        bytes += text;
        u32(static_cast<uint32_t>(raw.bin.size()));
        u32(0x004E4942u);
        bytes += raw.bin;
        EXPECT_NE(outcome(bytes).find("nested deeper"), std::string::npos);
    }
}

TEST(GltfLoader, AnimationSamplesAreBounded) {
    // Two keys 3000 s apart: sampling allocates frames x bones up front, so the product is
    // checked before it (a 1024-bone skeleton would need gigabytes from a few KB).
    const Character mannequin = makeMannequin();
    const Animation slow = restAnimation(mannequin.skeleton, 2, 1.0f / 3000.0f);
    const auto path = test::scratchDir("gltf_samples") / "slow.glb";
    writeGlb(path, mannequin, &slow);
    CharacterLimits limits;
    limits.maxAnimationSamples = 1'000'000;
    try {
        loadAnimatedGltf(path.string(), 60.0f, limits);
        ADD_FAILURE() << "sample limit ignored";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("exceeds the limit of 1000000 samples"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_GT(loadAnimatedGltf(path.string(), 20.0f).animation.frames, 59000);
}

TEST(GltfLoader, RandomDamageNeverCrashes) {
    const std::string& good = mannequinGlb();
    std::mt19937 rng(1234);
    int rejected = 0;
    for (int trial = 0; trial < 400; ++trial) {
        std::string bytes = good;
        const int flips = 1 + static_cast<int>(rng() % 8);
        for (int k = 0; k < flips; ++k) {
            // Half the damage lands in the JSON (where structure lives), half anywhere.
            const size_t limit = trial % 2 ? bytes.size() : std::min<size_t>(bytes.size(), 4000);
            bytes[rng() % limit] = static_cast<char>(rng() & 0xff);
        }
        try {
            parseCharacterGltf(bytes, "fuzz.glb", "");
        } catch (const std::runtime_error&) {
            ++rejected;
        }
    }
    EXPECT_GT(rejected, 100);
}

}  // namespace
}  // namespace come

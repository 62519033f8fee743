// Files written by writeBvh, read by Assimp (an independent BVH reader): the node hierarchy, one
// animation channel per joint with every frame, the duration and rate, and the same pose.
#include <gtest/gtest.h>

#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <functional>
#include <map>
#include <string>

#include "bandai_files.hpp"
#include "come/skeleton/bvh.hpp"
#include "support/shared_dir.hpp"

namespace {

const aiNode* findNode(const aiNode* node, const std::string& name) {
    if (name == node->mName.C_Str()) return node;
    for (unsigned i = 0; i < node->mNumChildren; ++i)
        if (const aiNode* found = findNode(node->mChildren[i], name)) return found;
    return nullptr;
}

TEST(BvhAssimp, ImportsWrittenBandaiClip) {
    COME_REQUIRE_BANDAI_CLIPS(dir);
    const auto clip = come::readBvh(dir / (come::test::bandaiClipNames()[0] + ".bvh"));
    const auto path = come::test::scratchDir("bvh_assimp") / "walk.bvh";
    come::writeBvh(path, clip);

    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.string(), 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    ASSERT_NE(scene->mRootNode, nullptr);

    // Every joint is a node under its BVH parent.
    for (const auto& joint : clip.joints) {
        const aiNode* node = findNode(scene->mRootNode, joint.name);
        ASSERT_NE(node, nullptr) << joint.name;
        if (joint.parent >= 0) {
            ASSERT_NE(node->mParent, nullptr);
            EXPECT_EQ(std::string(node->mParent->mName.C_Str()), clip.joints[joint.parent].name);
        }
        // End Sites become one extra child node.
        if (joint.hasEndSite) {
            unsigned jointChildren = 0;
            for (const auto& other : clip.joints)
                if (other.parent >= 0 && clip.joints[other.parent].name == joint.name)
                    ++jointChildren;
            EXPECT_EQ(node->mNumChildren, jointChildren + 1) << joint.name;
        }
    }

    ASSERT_EQ(scene->mNumAnimations, 1u);
    const aiAnimation* anim = scene->mAnimations[0];
    EXPECT_EQ(anim->mNumChannels, clip.joints.size());
    EXPECT_NEAR(anim->mTicksPerSecond, 1.0 / clip.frameTime, 1e-3);
    // Assimp's duration counts ticks from the first to the last frame, or frames; accept both
    // exactly and nothing else.
    EXPECT_TRUE(anim->mDuration == clip.frames - 1 || anim->mDuration == clip.frames)
        << anim->mDuration << " for " << clip.frames << " frames";
    std::map<std::string, const aiNodeAnim*> channels;
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
        const aiNodeAnim* ch = anim->mChannels[c];
        channels[ch->mNodeName.C_Str()] = ch;
        EXPECT_EQ(ch->mNumPositionKeys, static_cast<unsigned>(clip.frames));
        EXPECT_EQ(ch->mNumRotationKeys, static_cast<unsigned>(clip.frames));
    }

    // Assimp's own keys put the joints where our forward kinematics does.
    for (int f = 0; f < clip.frames; f += 11) {
        const auto ours = come::bvhGlobalPositions(clip, f);
        std::vector<glm::quat> rot(clip.joints.size());
        std::vector<glm::vec3> pos(clip.joints.size());
        for (std::size_t j = 0; j < clip.joints.size(); ++j) {
            const aiNodeAnim* ch = channels.at(clip.joints[j].name);
            const aiVector3D t = ch->mPositionKeys[f].mValue;
            const aiQuaternion q = ch->mRotationKeys[f].mValue;
            const glm::quat lq(q.w, q.x, q.y, q.z);
            const glm::vec3 lt(t.x, t.y, t.z);
            const int p = clip.joints[j].parent;
            rot[j] = p < 0 ? lq : rot[p] * lq;
            pos[j] = p < 0 ? lt : pos[p] + rot[p] * lt;
            EXPECT_LE(glm::length(pos[j] - ours[j]), 1e-3f)
                << "frame " << f << " joint " << clip.joints[j].name;
        }
    }
}

TEST(BvhAssimp, ImportsHandWrittenMixedChannelClip) {
    // 0-, 3- and 6-channel joints in mixed orders written by formatBvh.
    come::BvhClip clip;
    clip.frameTime = 0.04;
    clip.frames = 3;
    using C = come::BvhChannel;
    clip.joints = {
        {"pelvis",
         -1,
         {0, 90, 0},
         {C::Xposition, C::Yposition, C::Zposition, C::Yrotation, C::Xrotation, C::Zrotation},
         false,
         {}},
        {"spine", 0, {0, 10, 0}, {C::Xrotation, C::Zrotation, C::Yrotation}, false, {}},
        {"head", 1, {0, 20, 0}, {}, true, {0, 5, 0}},
        {"leg", 0, {10, -5, 0}, {C::Zrotation, C::Yrotation, C::Xrotation}, true, {0, -40, 0}},
    };
    for (int f = 0; f < clip.frames; ++f)
        for (float v : {1.0f * f, 90.0f, 0.0f, 10.0f * f, 20.0f, -30.0f, 15.0f, 25.0f * f, 35.0f,
                        -40.0f, 5.0f * f, 50.0f})
            clip.motion.push_back(v);
    const auto path = come::test::scratchDir("bvh_assimp_mixed") / "mixed.bvh";
    come::writeBvh(path, clip);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.string(), 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    ASSERT_EQ(scene->mNumAnimations, 1u);
    const aiAnimation* anim = scene->mAnimations[0];
    EXPECT_NEAR(anim->mTicksPerSecond, 25.0, 1e-6);
    std::map<std::string, const aiNodeAnim*> channels;
    for (unsigned c = 0; c < anim->mNumChannels; ++c)
        channels[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];
    for (int f = 0; f < clip.frames; ++f) {
        const auto ours = come::bvhGlobalPositions(clip, f);
        std::vector<glm::quat> rot(clip.joints.size());
        std::vector<glm::vec3> pos(clip.joints.size());
        for (std::size_t j = 0; j < clip.joints.size(); ++j) {
            glm::quat lq(1, 0, 0, 0);
            glm::vec3 lt = clip.joints[j].offset;
            const auto it = channels.find(clip.joints[j].name);
            if (it != channels.end()) {
                // A joint without channels of a kind gets a constant key (Assimp 5.2: one
                // position key, or a rotation key per frame).
                const aiNodeAnim* ch = it->second;
                bool hasPosition = false, hasRotation = false;
                for (auto c : clip.joints[j].channels)
                    (come::isBvhPosition(c) ? hasPosition : hasRotation) = true;
                if (hasPosition) {
                    EXPECT_EQ(ch->mNumPositionKeys, 3u) << clip.joints[j].name;
                }
                if (hasRotation) {
                    EXPECT_EQ(ch->mNumRotationKeys, 3u) << clip.joints[j].name;
                }
                ASSERT_GE(ch->mNumPositionKeys, 1u);
                ASSERT_GE(ch->mNumRotationKeys, 1u);
                const aiQuaternion q =
                    ch->mRotationKeys[std::min<unsigned>(f, ch->mNumRotationKeys - 1)].mValue;
                const aiVector3D t =
                    ch->mPositionKeys[std::min<unsigned>(f, ch->mNumPositionKeys - 1)].mValue;
                lq = glm::quat(q.w, q.x, q.y, q.z);
                lt = glm::vec3(t.x, t.y, t.z);
            }
            const int p = clip.joints[j].parent;
            rot[j] = p < 0 ? lq : rot[p] * lq;
            pos[j] = p < 0 ? lt : pos[p] + rot[p] * lt;
            EXPECT_LE(glm::length(pos[j] - ours[j]), 1e-3f)
                << "frame " << f << " joint " << clip.joints[j].name;
        }
    }
}

TEST(BvhAssimp, PortabilityIssuesPredictRefusals) {
    // Assimp 5.2 refuses a second ROOT, exactly what bvhPortabilityIssues reports.
    const auto clip = come::parseBvh(
        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n"
        "ROOT b\n{\n OFFSET 1 0 0\n CHANNELS 1 Yrotation\n}\nMOTION\nFrames: 1\n"
        "Frame Time: 0.1\n1 2 3 4\n",
        "two-roots");
    const auto issues = come::bvhPortabilityIssues(clip);
    ASSERT_EQ(issues.size(), 2u);
    EXPECT_NE(issues[0].find("2 roots"), std::string::npos);
    EXPECT_NE(issues[1].find("joint 'b' has 1 rotation"), std::string::npos);
    const auto path = come::test::scratchDir("bvh_assimp_roots") / "roots.bvh";
    come::writeBvh(path, clip);
    Assimp::Importer importer;
    EXPECT_EQ(importer.ReadFile(path.string(), 0), nullptr);
    // One root: Assimp reads it.
    auto single = clip;
    single.joints[1].parent = 0;
    EXPECT_EQ(come::bvhPortabilityIssues(single).size(), 1u);
    come::writeBvh(path, single);
    Assimp::Importer fresh;  // Assimp's BVH loader keeps state from a failed read
    EXPECT_NE(fresh.ReadFile(path.string(), 0), nullptr) << fresh.GetErrorString();
}

}  // namespace

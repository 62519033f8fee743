// The mirror x -> -x with left and right exchanged. On features: yaw velocity and every X
// component change sign, rotations R become M R M (M = diag(-1, 1, 1)), so the 6D entries
// [R00, R10, R20, R01, R11, R21] take the signs (+, -, -, -, +, +), and per-joint columns move
// to the mirror joint.
#include "come/skeleton/mirror.hpp"

#include <cctype>
#include <stdexcept>

namespace come {

JointClip mirrorJoints(const JointClip& joints) {
    if (joints.positions.size() != static_cast<size_t>(joints.frames) * kNumJoints)
        throw std::runtime_error("mirrorJoints: joint clip size does not match its frames");
    JointClip out(joints.frames);
    for (int t = 0; t < joints.frames; ++t)
        for (int j = 0; j < kNumJoints; ++j) {
            glm::vec3 p = joints.at(t, kMirrorJoint[j]);
            p.x = -p.x;
            out.at(t, j) = p;
        }
    return out;
}

FeatureClip mirrorFeatures(const FeatureClip& features) {
    if (features.values.size() != static_cast<size_t>(features.frames) * kFeatureDim)
        throw std::runtime_error("mirrorFeatures: feature clip size does not match its frames");
    static constexpr float kSixDSigns[6] = {1, -1, -1, -1, 1, 1};
    FeatureClip out(features.frames);
    for (int t = 0; t < features.frames; ++t) {
        const float* in = features.frame(t);
        float* o = out.frame(t);
        o[columns::kRootAngularVelocity] = -in[columns::kRootAngularVelocity];
        o[columns::kRootLinearVelocity] = -in[columns::kRootLinearVelocity];
        o[columns::kRootLinearVelocity + 1] = in[columns::kRootLinearVelocity + 1];
        o[columns::kRootHeight] = in[columns::kRootHeight];
        for (int j = 1; j < kNumJoints; ++j) {
            const int m = kMirrorJoint[j];
            const float* ric = in + columns::kJointPositions + 3 * (m - 1);
            float* dst = o + columns::kJointPositions + 3 * (j - 1);
            dst[0] = -ric[0];
            dst[1] = ric[1];
            dst[2] = ric[2];
            const float* rot = in + columns::kJointRotations + 6 * (m - 1);
            float* rdst = o + columns::kJointRotations + 6 * (j - 1);
            for (int k = 0; k < 6; ++k) rdst[k] = kSixDSigns[k] * rot[k];
        }
        for (int j = 0; j < kNumJoints; ++j) {
            const float* v = in + columns::kJointVelocities + 3 * kMirrorJoint[j];
            float* dst = o + columns::kJointVelocities + 3 * j;
            dst[0] = -v[0];
            dst[1] = v[1];
            dst[2] = v[2];
        }
        // [l_ankle, l_foot, r_ankle, r_foot] -> [r_ankle, r_foot, l_ankle, l_foot]
        o[columns::kFootContacts + 0] = in[columns::kFootContacts + 2];
        o[columns::kFootContacts + 1] = in[columns::kFootContacts + 3];
        o[columns::kFootContacts + 2] = in[columns::kFootContacts + 0];
        o[columns::kFootContacts + 3] = in[columns::kFootContacts + 1];
    }
    return out;
}

namespace {

bool isLetter(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) != 0;
}

// Writes `word` ("left"/"right") in the case pattern of `original` (lower, Capitalized, UPPER).
std::string withCaseOf(const std::string& word, std::string_view original) {
    std::string out = word;
    const bool allUpper = std::isupper(static_cast<unsigned char>(original[0])) &&
                          original.size() > 1 &&
                          std::isupper(static_cast<unsigned char>(original[1]));
    for (size_t i = 0; i < out.size(); ++i) {
        if (allUpper || (i == 0 && std::isupper(static_cast<unsigned char>(original[0]))))
            out[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[i])));
    }
    return out;
}

bool matchesAt(const std::string& text, size_t pos, std::string_view word) {
    if (pos + word.size() > text.size()) return false;
    for (size_t i = 0; i < word.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(text[pos + i])) != word[i]) return false;
    return true;
}

}  // namespace

std::string mirrorCaption(const std::string& text) {
    // Only at the start of a word, so "left-hand" and "leftwards" swap but "bright" and
    // "upright" stay.
    std::string out;
    out.reserve(text.size() + text.size() / 8);
    size_t i = 0;
    while (i < text.size()) {
        const bool wordStart = i == 0 || !isLetter(text[i - 1]);
        if (wordStart && matchesAt(text, i, "left")) {
            out += withCaseOf("right", std::string_view(text).substr(i, 4));
            i += 4;
        } else if (wordStart && matchesAt(text, i, "right")) {
            out += withCaseOf("left", std::string_view(text).substr(i, 5));
            i += 5;
        } else {
            out += text[i++];
        }
    }
    return out;
}

}  // namespace come

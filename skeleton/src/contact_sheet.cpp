#include "come/skeleton/contact_sheet.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace come {

namespace {

constexpr Rgb kLeftColor = colors::kBlue;
constexpr Rgb kRightColor = colors::kRed;
constexpr Rgb kCentreColor{30, 30, 30};

enum class View { Side, Front, Top };

// Colour of the bone from joint j to its parent: by the chain that holds j.
Rgb boneColor(int joint) {
    const std::string_view name = jointName(joint);
    if (name.rfind("left", 0) == 0 || name.rfind("l_", 0) == 0) return kLeftColor;
    if (name.rfind("right", 0) == 0 || name.rfind("r_", 0) == 0) return kRightColor;
    return kCentreColor;
}

struct Box {
    float minX = std::numeric_limits<float>::max(), maxX = -std::numeric_limits<float>::max();
    float minY = std::numeric_limits<float>::max(), maxY = -std::numeric_limits<float>::max();
    void add(float x, float y) {
        minX = std::min(minX, x), maxX = std::max(maxX, x);
        minY = std::min(minY, y), maxY = std::max(maxY, y);
    }
};

// Horizontal and vertical coordinate (metres) of a point in a view; side and front follow the
// root of the frame horizontally.
glm::vec2 project(View view, const glm::vec3& p, const glm::vec3& root) {
    switch (view) {
        case View::Side:
            return {p.z - root.z, p.y};
        case View::Front:
            return {p.x - root.x, p.y};
        case View::Top:
            return {-p.x, p.z};
    }
    return {};
}

std::string fitText(const std::string& text, float maxWidth, float scale) {
    if (Image::textWidth(text, scale) <= maxWidth) return text;
    std::string cut = text;
    while (!cut.empty() && Image::textWidth(cut + "...", scale) > maxWidth) cut.pop_back();
    return cut + "...";
}

}  // namespace

std::vector<int> contactSheetFrames(int clipFrames, int count) {
    std::vector<int> out;
    if (clipFrames <= 0 || count <= 0) return out;
    count = std::min(count, clipFrames);
    if (count == 1) return {0};
    for (int i = 0; i < count; ++i) {
        const int f =
            static_cast<int>(std::lround(static_cast<double>(i) * (clipFrames - 1) / (count - 1)));
        if (out.empty() || f != out.back()) out.push_back(f);
    }
    return out;
}

glm::vec3 facingDirection(const JointClip& clip, int frame) {
    const glm::vec3 across = (clip.at(frame, kRightHip) - clip.at(frame, kLeftHip)) +
                             (clip.at(frame, kRightShoulder) - clip.at(frame, kLeftShoulder));
    glm::vec3 forward = glm::cross(glm::vec3(0, 1, 0), across);
    forward.y = 0.0f;
    const float len = glm::length(forward);
    return len > 1e-8f ? forward / len : glm::vec3(0, 0, 1);
}

Image renderContactSheet(const JointClip& clip, const ContactSheetOptions& options) {
    if (clip.frames <= 0 || clip.positions.size() != static_cast<size_t>(clip.frames) * kNumJoints)
        throw std::invalid_argument("contact sheet: the clip has no frames or a wrong size");
    for (const glm::vec3& p : clip.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw std::invalid_argument("contact sheet: the clip has non-finite positions");
    if (options.frames < 1 || options.frames > 64)
        throw std::invalid_argument("contact sheet: frames must be in 1..64");
    if (options.panelWidth < 60 || options.panelWidth > 1024 || options.panelHeight < 60 ||
        options.panelHeight > 1024)
        throw std::invalid_argument("contact sheet: panel size must be in 60..1024");
    if (!(options.fps > 0.0f) || !std::isfinite(options.fps))
        throw std::invalid_argument("contact sheet: fps must be positive");

    const std::vector<int> shown = contactSheetFrames(clip.frames, options.frames);
    const int columns = static_cast<int>(shown.size());
    std::vector<View> views = {View::Side, View::Front};
    if (options.topView) views.push_back(View::Top);
    const int rows = static_cast<int>(views.size());

    const int pw = options.panelWidth, ph = options.panelHeight;
    const int labelWidth = 56, header = 26, footer = 20;
    const int width = labelWidth + columns * pw;
    const int height = header + rows * ph + footer;
    Image image(width, height, colors::kWhite);

    // The floor: the lowest joint of the whole clip (HumanML3D puts the feet there).
    float floor = std::numeric_limits<float>::max();
    for (const glm::vec3& p : clip.positions) floor = std::min(floor, p.y);

    // One scale for side and front over the shown frames (poses stay comparable); the top view
    // fits the whole path.
    Box body;
    for (int f : shown) {
        const glm::vec3 root = clip.at(f, kPelvis);
        for (int j = 0; j < kNumJoints; ++j) {
            for (View v : {View::Side, View::Front}) {
                const glm::vec2 q = project(v, clip.at(f, j), root);
                body.add(q.x, q.y);
            }
        }
    }
    const float bodyHalfWidth = std::max({std::fabs(body.minX), std::fabs(body.maxX), 0.3f});
    const float bodyHeight = std::max(body.maxY - floor, 0.5f);
    const float margin = 14.0f;
    const float bodyScale =
        std::min((pw - 2 * margin) / (2 * bodyHalfWidth), (ph - 2 * margin - 12) / bodyHeight);
    Box path;
    for (int f = 0; f < clip.frames; ++f)
        for (int j = 0; j < kNumJoints; ++j) {
            const glm::vec2 q = project(View::Top, clip.at(f, j), {});
            path.add(q.x, q.y);
        }
    const float pathSpan = std::max({path.maxX - path.minX, path.maxY - path.minY, 0.5f});
    const float topScale = std::min(pw - 2 * margin, ph - 2 * margin - 12) / pathSpan;
    const glm::vec2 pathCentre{(path.minX + path.maxX) * 0.5f, (path.minY + path.maxY) * 0.5f};

    // Title and legend.
    image.drawText(6, 6, fitText(options.title, width - 12.0f, 1.5f), colors::kBlack, 1.5f);
    const float legendY = static_cast<float>(header + rows * ph + 5);
    image.drawText(6, legendY, "left", kLeftColor, 1.2f);
    image.drawText(40, legendY, "right", kRightColor, 1.2f);
    char info[160];
    std::snprintf(info, sizeof info,
                  "%d frames, %.2f s at %g fps; side: forward (+Z) ->, front: "
                  "facing you, top: +Z up",
                  clip.frames, clip.frames / options.fps, options.fps);
    image.drawText(84, legendY, fitText(info, width - 90.0f, 1.2f), colors::kGrey, 1.2f);

    for (int r = 0; r < rows; ++r) {
        const View view = views[r];
        const float top = static_cast<float>(header + r * ph);
        const char* name = view == View::Side ? "side" : view == View::Front ? "front" : "top";
        image.drawText(6, top + ph * 0.5f - 6, name, colors::kBlack, 1.4f);
        for (int c = 0; c < columns; ++c) {
            const int f = shown[c];
            const float left = static_cast<float>(labelWidth + c * pw);
            image.drawRect(left, top, left + pw, top + ph, colors::kLightGrey, 1.0f);
            if (r == 0) {
                char t[32];
                std::snprintf(t, sizeof t, "%d  %.2fs", f, f / options.fps);
                image.drawText(left + 4, top + 3, t, colors::kGrey, 1.2f);
            }
            const glm::vec3 root = clip.at(f, kPelvis);
            std::function<glm::vec2(const glm::vec3&)> toScreen;
            if (view == View::Top) {
                const glm::vec2 centre{left + pw * 0.5f, top + 12 + (ph - 12) * 0.5f};
                toScreen = [=](const glm::vec3& p) {
                    const glm::vec2 q = project(View::Top, p, {}) - pathCentre;
                    return glm::vec2(centre.x + q.x * topScale, centre.y - q.y * topScale);
                };
                // The whole root path, then where this frame is on it.
                for (int g = 1; g < clip.frames; ++g) {
                    const glm::vec2 a = toScreen(clip.at(g - 1, kPelvis));
                    const glm::vec2 b = toScreen(clip.at(g, kPelvis));
                    image.drawLine(a.x, a.y, b.x, b.y, colors::kLightGrey, 2.0f);
                }
                const glm::vec2 start = toScreen(clip.at(0, kPelvis));
                image.fillCircle(start.x, start.y, 3.0f, colors::kGreen);
            } else {
                const float groundY = top + ph - margin;
                const float cx = left + pw * 0.5f;
                toScreen = [=](const glm::vec3& p) {
                    const glm::vec2 q = project(view, p, root);
                    return glm::vec2(cx + q.x * bodyScale, groundY - (q.y - floor) * bodyScale);
                };
                image.drawLine(left + 2, groundY, left + pw - 2, groundY, colors::kGrey, 1.0f);
                // World-fixed ticks every 0.5 m show travel under the following camera.
                const float along = view == View::Side ? root.z : root.x;
                const float first = std::ceil((along - pw * 0.5f / bodyScale) / 0.5f) * 0.5f;
                for (float w = first; (w - along) * bodyScale < pw * 0.5f; w += 0.5f) {
                    const float x = cx + (w - along) * bodyScale;
                    image.drawLine(x, groundY, x, groundY + 5, colors::kGrey, 1.0f);
                }
            }
            // Bones, centre first so that the limbs are drawn over the spine.
            for (int pass = 0; pass < 2; ++pass)
                for (int j = 1; j < kNumJoints; ++j) {
                    const Rgb color = boneColor(j);
                    const bool centre = color.r == kCentreColor.r && color.b == kCentreColor.b;
                    if (centre != (pass == 0)) continue;
                    const glm::vec2 a = toScreen(clip.at(f, j));
                    const glm::vec2 b = toScreen(clip.at(f, kJointParents[j]));
                    image.drawLine(a.x, a.y, b.x, b.y, color, 2.5f);
                }
            const glm::vec2 head = toScreen(clip.at(f, kHead));
            image.fillCircle(head.x, head.y, 4.0f, kCentreColor);
            for (int j : {kLeftWrist, kRightWrist}) {
                const glm::vec2 w = toScreen(clip.at(f, j));
                image.fillCircle(w.x, w.y, 3.0f, boneColor(j));
            }
            if (view == View::Top) {
                const glm::vec3 facing = facingDirection(clip, f);
                const glm::vec2 a = toScreen(root);
                const glm::vec2 b = toScreen(root + facing * (24.0f / topScale));
                image.drawLine(a.x, a.y, b.x, b.y, colors::kOrange, 2.5f);
                image.fillCircle(b.x, b.y, 3.5f, colors::kOrange);
            }
        }
    }
    return image;
}

}  // namespace come

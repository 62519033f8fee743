// The timeline panel's sequence track: prompt segments drawn to scale, selected by a click and
// resized by dragging their right edge, with the actions that compose from them (the whole
// track, one segment again, the clip extended, two samples in-betweened, a marked span redone).
#include <algorithm>
#include <cstdio>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "app.hpp"

namespace come::viewer {
namespace {

constexpr float kTrackHeight = 24.0f;
constexpr float kEdgeGrab = 5.0f;  // pixels either side of a segment's end that resize it

ImU32 segmentColour(size_t i, bool selected) {
    static const ImU32 colours[] = {IM_COL32(70, 110, 170, 255), IM_COL32(90, 140, 90, 255),
                                    IM_COL32(150, 110, 60, 255), IM_COL32(120, 80, 140, 255)};
    return selected ? IM_COL32(220, 170, 60, 255) : colours[i % 4];
}

// Runs an action, showing its refusal in the status line instead of throwing out of the UI.
template <typename F>
void attempt(std::string& status, F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        status = e.what();
    }
}

}  // namespace

void App::sequenceTrackPanel(float width) {
    const MotionTake* take = currentTake();
    const float clipSeconds = take ? float(take->frames()) / kFps : 0.0f;
    const float shown = std::max({sequence_.totalSeconds(), clipSeconds, 10.0f});
    const float scale = width / shown;
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImGui::InvisibleButton("##sequence", ImVec2(width, kTrackHeight));
    const bool clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);
    const bool active = ImGui::IsItemActive();
    const float mouseSeconds = (ImGui::GetIO().MousePos.x - origin.x) / scale;
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(origin, ImVec2(origin.x + width, origin.y + kTrackHeight),
                        IM_COL32(40, 40, 45, 255));
    const auto& segments = sequence_.segments();
    for (size_t i = 0; i < segments.size(); ++i) {
        const float x0 = origin.x + sequence_.startOf(i) * scale;
        const float x1 = origin.x + sequence_.startOf(i + 1) * scale;
        draw->AddRectFilled(ImVec2(x0 + 1, origin.y + 1),
                            ImVec2(x1 - 1, origin.y + kTrackHeight - 1),
                            segmentColour(i, int(i) == selectedSegment_), 3.0f);
        draw->PushClipRect(ImVec2(x0 + 3, origin.y), ImVec2(x1 - 3, origin.y + kTrackHeight), true);
        draw->AddText(ImVec2(x0 + 4, origin.y + 4), IM_COL32(255, 255, 255, 255),
                      segments[i].prompt.empty() ? "(empty prompt)" : segments[i].prompt.c_str());
        draw->PopClipRect();
        if (clicked) {
            if (std::abs(ImGui::GetIO().MousePos.x - x1) <= kEdgeGrab)
                resizingSegment_ = int(i);
            else if (mouseSeconds >= sequence_.startOf(i) &&
                     mouseSeconds < sequence_.startOf(i + 1))
                selectedSegment_ = int(i);
        }
    }
    if (active && resizingSegment_ >= 0 && size_t(resizingSegment_) < segments.size())
        resizeSegment(size_t(resizingSegment_),
                      mouseSeconds - sequence_.startOf(size_t(resizingSegment_)));
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) resizingSegment_ = -1;
    if (take) {  // the playhead, the clip's transitions and the marked span
        const float playhead = origin.x + time_ * scale;
        draw->AddLine(ImVec2(playhead, origin.y), ImVec2(playhead, origin.y + kTrackHeight),
                      IM_COL32(255, 255, 255, 200), 2.0f);
        for (int frame : take->transitions) {
            const float x = origin.x + float(frame) / kFps * scale;
            draw->AddTriangleFilled(ImVec2(x - 4, origin.y), ImVec2(x + 4, origin.y),
                                    ImVec2(x, origin.y + 6), IM_COL32(255, 80, 80, 255));
        }
        if (markIn_ >= 0.0f && markOut_ > markIn_)
            draw->AddRectFilled(ImVec2(origin.x + markIn_ * scale, origin.y + kTrackHeight - 5),
                                ImVec2(origin.x + markOut_ * scale, origin.y + kTrackHeight),
                                IM_COL32(255, 80, 80, 180));
    }

    const bool busy = !generation_.hasModel() || (generation_.running() && !live_.previewRunning());
    if (ImGui::Button("+ segment")) attempt(status_, [&] { addSegment(prompt_, 3.0f); });
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("a 3 s segment of the prompt box's prompt");
    ImGui::SameLine();
    ImGui::BeginDisabled(busy || sequence_.empty());
    if (ImGui::Button("Compose")) attempt(status_, [&] { composeSequence(); });
    ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::Text("%.1f s", double(sequence_.totalSeconds()));
    ImGui::SameLine();
    ImGui::SetNextItemWidth(140);
    ImGui::InputText("##sequencePath", &sequencePath_);
    ImGui::SameLine();
    if (ImGui::Button("Save")) attempt(status_, [&] { saveSequence(sequencePath_); });
    ImGui::SameLine();
    if (ImGui::Button("Open")) attempt(status_, [&] { openSequence(sequencePath_); });
    ImGui::SameLine();
    ImGui::BeginDisabled(busy || !take);
    ImGui::SetNextItemWidth(70);
    ImGui::SliderFloat("##extend", &extendSeconds_, 1.0f, 10.0f, "%.1f s");
    ImGui::SameLine();
    if (ImGui::Button("Extend")) attempt(status_, [&] { extendCurrent(extendSeconds_); });
    ImGui::SameLine();
    ImGui::BeginDisabled(takes_.size() < 2);
    if (ImGui::Button("In-between 1>2"))
        attempt(status_, [&] { inbetweenTakes(0, 1, extendSeconds_); });
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("in")) markIn_ = time_;
    ImGui::SameLine();
    if (ImGui::Button("out")) markOut_ = time_;
    ImGui::SameLine();
    if (ImGui::Button("Redo span")) attempt(status_, [&] { redoSpan(markIn_, markOut_); });
    ImGui::EndDisabled();

    if (selectedSegment_ >= 0 && size_t(selectedSegment_) < segments.size()) {
        const size_t i = size_t(selectedSegment_);
        std::string prompt = segments[i].prompt;
        ImGui::SetNextItemWidth(width * 0.5f);
        if (ImGui::InputText("##segmentPrompt", &prompt)) setSegmentPrompt(i, prompt);
        ImGui::SameLine();
        float seconds = segments[i].seconds;
        ImGui::SetNextItemWidth(90);
        if (ImGui::SliderFloat("##segmentSeconds", &seconds, SequenceTrack::kMinSeconds, 20.0f,
                               "%.2f s"))
            resizeSegment(i, seconds);
        ImGui::SameLine();
        if (ImGui::Button("Remove")) attempt(status_, [&] { removeSegment(i); });
        ImGui::SameLine();
        ImGui::BeginDisabled(busy);
        if (ImGui::Button("Regenerate")) attempt(status_, [&] { regenerateSegment(i); });
        ImGui::EndDisabled();
    }
}

}  // namespace come::viewer

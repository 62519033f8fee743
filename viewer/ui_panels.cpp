// The viewer's panels: prompt (with the trajectory tool), timeline, export, and a browser of the
// dataset, the character (its joint map) and files to preview.
// Each widget calls an App action, the same one the headless scripts call.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "app.hpp"
#include "runtime/compute_device.hpp"
#include "runtime/request_validation.hpp"

namespace come::viewer {
namespace {

// Greys out what follows and shows why when `reason` is non-empty.
struct Disabled {
    explicit Disabled(bool disabled) : on(disabled) {
        if (on) ImGui::BeginDisabled();
    }
    ~Disabled() {
        if (on) ImGui::EndDisabled();
    }
    bool on;
};

void reasonText(const std::string& reason) {
    if (!reason.empty()) ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.3f, 1.0f), "%s", reason.c_str());
}

void place(float x, float y, float w, float h) {
    ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(w, h), ImGuiCond_Always);
}

constexpr ImGuiWindowFlags kPanelFlags =
    ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse;

}  // namespace

void App::drawPanels(int width, int height) {
    promptPanel(width, height);
    timelinePanel(width, height);
    exportPanel(width, height);
    browsePanel(width, height);
}

void App::livePanel(const std::vector<const char*>& samplerItems) {
    ImGui::Checkbox("live", &live_.enabled);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("every edit of the prompt or a setting regenerates a short preview");
    if (!live_.enabled) return;
    ImGui::SameLine();
    ImGui::SetNextItemWidth(90);
    // The student's grid bounds its steps.
    int studentSteps = 0;
    if (generation_.hasModel())
        if (const auto student = generation_.generator()->student())
            studentSteps = student->maxSteps;
    const auto mostSteps = [&] {
        return live_.sampler == SamplerChoice::kLcm && studentSteps > 0 ? studentSteps : 20;
    };
    ImGui::SliderInt("live steps", &live_.steps, 1, mostSteps(), "%d",
                     ImGuiSliderFlags_AlwaysClamp);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100);
    int sampler = static_cast<int>(live_.sampler);
    if (ImGui::Combo("##live sampler", &sampler, samplerItems.data(), int(samplerItems.size()))) {
        live_.sampler = samplerChoiceAt(sampler);
        live_.steps = std::min(live_.steps, mostSteps());
    }
}

void App::promptPanel(int, int height) {
    place(10, 10, 380, float(std::max(200, height - 140)));
    ImGui::Begin("Prompt", nullptr, kPanelFlags);
    if (ImGui::InputTextMultiline("##prompt", &prompt_, ImVec2(-1, 70))) setPrompt(prompt_);
    if (!unknownWords_.empty()) {
        std::string words;
        for (const auto& w : unknownWords_) words += (words.empty() ? "" : ", ") + w;
        ImGui::TextColored(ImVec4(1, 0.5f, 0.4f, 1), "unknown words: %s", words.c_str());
    }
    familiarity_.poll();
    const PromptFamiliarity& known = familiarity_.shown();
    if (familiarity_.shownPrompt() == prompt_ && !known.nearest.empty()) {
        if (!known.familiar)
            ImGui::TextColored(ImVec4(1, 0.5f, 0.4f, 1),
                               "nothing like this was in the training data");
        ImGui::TextDisabled("closest training captions:");
        for (const auto& m : known.nearest)
            ImGui::TextWrapped("%.2f  %s", static_cast<double>(m.similarity), m.caption.c_str());
    }
    if (!history_.empty() && ImGui::BeginCombo("history", "(previous prompts)")) {
        for (auto it = history_.rbegin(); it != history_.rend(); ++it)
            if (ImGui::Selectable(it->c_str())) setPrompt(*it);
        ImGui::EndCombo();
    }
    if (generation_.hasModel() && ImGui::TreeNode("example prompts")) {
        for (const auto& example : generation_.generator()->examplePrompts())
            if (ImGui::Selectable(example.c_str())) setPrompt(example);
        ImGui::TreePop();
    }
    ImGui::SliderFloat("seconds", &seconds_, float(kMinFrames) / kFps, float(kMaxFrames) / kFps,
                       "%.1f");
    ImGui::SliderFloat("CFG scale", &cfg_, 0.0f, 10.0f, "%.2f");
    ImGui::SliderInt("steps", &steps_, 1, 100);
    static const std::vector<std::string> samplerNames = [] {
        std::vector<std::string> names;
        for (SamplerChoice c : kSamplerChoices) names.push_back(samplerChoiceName(c));
        return names;
    }();
    static const std::vector<const char*> samplerItems = [] {
        std::vector<const char*> items;
        for (const auto& name : samplerNames) items.push_back(name.c_str());
        return items;
    }();
    ImGui::Combo("sampler", &sampler_, samplerItems.data(), int(samplerItems.size()));
    ImGui::InputScalar("seed", ImGuiDataType_U64, &seed_);
    ImGui::SameLine();
    if (ImGui::Button("re-roll"))
        seed_ = std::random_device{}() | (uint64_t(std::random_device{}()) << 32);
    ImGui::SliderInt("samples", &samples_, 1, 4);
    ImGui::Checkbox("side by side", &sideBySide_);
    livePanel(samplerItems);
    devicePanel();

    const bool running = generation_.running();
    {
        Disabled off(!generation_.hasModel() || (running && !live_.previewRunning()));
        if (ImGui::Button("Generate", ImVec2(120, 0))) {
            try {
                generate();
            } catch (const std::exception& e) {
                status_ = e.what();
            }
        }
    }
    if (running) {
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) cancelGeneration();
        ImGui::ProgressBar(generation_.progress(), ImVec2(-1, 0));
    }
    reasonText(generation_.unavailableReason());

    ImGui::Separator();
    ImGui::Text("Trajectory (pelvis path)");
    const bool control = generation_.hasModel() && generation_.generator()->hasControlNet();
    int mode = trajectory_.mode == TrajectoryTool::Mode::kStroke ? 0 : 1;
    if (ImGui::RadioButton("draw path", mode == 0))
        trajectory_.mode = TrajectoryTool::Mode::kStroke;
    ImGui::SameLine();
    if (ImGui::RadioButton("keyframes", mode == 1))
        trajectory_.mode = TrajectoryTool::Mode::kKeyframes;
    ImGui::Checkbox("edit on ground (LMB, shift = move)", &drawingTrajectory_);
    if (ImGui::Button("undo point")) trajectory_.removeLast();
    ImGui::SameLine();
    if (ImGui::Button("clear")) trajectory_.clear();
    ImGui::Text("%zu point(s)", trajectory_.points().size());
    {
        Disabled off(!control);
        ImGui::Checkbox("use trajectory in Generate", &useTrajectory_);
        ImGui::Checkbox("fit the path exactly", &fitTrajectory_);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip(
                "move the generated root onto the path over the ground after decoding;\n"
                "off: the ControlNet's own path (drifts by decimetres)");
        ImGui::Checkbox("start along the path", &startAlongPath_);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip(
                "the clip starts facing where the path leaves (a backwards walk with its back\n"
                "to it); off: every clip starts facing +Z and turns onto the path");
    }
    if (!control)
        reasonText(generation_.hasModel() ? "the loaded model has no ControlNet"
                                          : "trajectory control needs a model with a ControlNet");
    constraintsPanel();
    ImGui::Separator();
    ImGui::Checkbox("character", &showCharacter_);
    ImGui::SameLine();
    ImGui::Checkbox("skeleton", &showSkeleton_);
    ImGui::Checkbox("root path", &showTrajectory_);
    ImGui::SameLine();
    ImGui::Checkbox("foot contacts", &showContacts_);
    ImGui::TextWrapped("%s", status_.c_str());
    ImGui::End();
}

void App::constraintsPanel() {
    ImGui::Separator();
    ImGui::Text("Constraints (%zu target(s))", targets_.size());
    ImGui::SliderFloat("guidance", &guidance_, 0.0f, kMaxGuidance, "%.2f");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "each step decodes the predicted motion and moves it towards the path and the\n"
            "targets; 0: the ControlNet and the fit alone");
    ImGui::Checkbox("pin planted feet", &pinFeet_);
    const MotionTake* take = currentTake();
    const float at = float(currentFrame()) / kFps;
    {
        Disabled off(!take || !take->features.has_value());
        if (ImGui::Button("key this pose here")) {
            try {
                keyCurrentPose(at);
            } catch (const std::exception& e) {
                status_ = e.what();
            }
        }
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("the next clip strikes the shown pose at %.2f s, wherever it is", at);
    }
    const char* current = jointName(targetJoint_).data();
    if (ImGui::BeginCombo("joint", current)) {
        for (int j = 0; j < kNumJoints; ++j)
            if (ImGui::Selectable(jointName(j).data(), j == targetJoint_)) targetJoint_ = j;
        ImGui::EndCombo();
    }
    ImGui::DragFloat3("offset (m)", &targetOffset_.x, 0.01f, -3.0f, 3.0f, "%.2f");
    {
        Disabled off(!take);
        if (ImGui::Button("reach: joint + offset here") && take) {
            try {
                const int f = std::clamp(currentFrame(), 0, take->joints.frames - 1);
                addJointTarget(std::string(jointName(targetJoint_)),
                               take->joints.at(f, targetJoint_) + targetOffset_, at);
            } catch (const std::exception& e) {
                status_ = e.what();
            }
        }
    }
    ImGui::SameLine();
    if (ImGui::Button("clear targets")) clearTargets();
}

void App::timelinePanel(int width, int height) {
    place(400, float(height - 200), float(std::max(200, width - 410)), 190);
    ImGui::Begin("Timeline", nullptr, kPanelFlags);
    const MotionTake* take = currentTake();
    if (!take) {
        ImGui::Text("no clip: open one with --clip, the dataset browser or Generate");
        ImGui::Separator();
        sequenceTrackPanel(ImGui::GetContentRegionAvail().x);
        ImGui::End();
        return;
    }
    if (ImGui::Button(playing_ ? "Pause" : "Play", ImVec2(60, 0))) playing_ = !playing_;
    ImGui::SameLine();
    ImGui::Checkbox("loop", &loop_);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(120);
    ImGui::SliderFloat("speed", &speed_, 0.1f, 3.0f, "%.2fx");
    ImGui::SameLine();
    ImGui::Text("frame %d / %d   %.2f s / %.2f s", currentFrame(), take->frames() - 1, time_,
                float(take->frames()) / kFps);
    int frame = currentFrame();
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderInt("##scrub", &frame, 0, take->frames() - 1)) setFrame(frame);
    // A composed clip's transitions, as marks over the scrub bar.
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    for (int transition : take->transitions) {
        const float x =
            lo.x + (hi.x - lo.x) * float(transition) / float(std::max(1, take->frames() - 1));
        ImGui::GetWindowDrawList()->AddLine(ImVec2(x, lo.y), ImVec2(x, hi.y),
                                            IM_COL32(255, 80, 80, 255), 2.0f);
    }
    if (takes_.size() > 1) {
        for (size_t i = 0; i < takes_.size(); ++i) {
            if (i) ImGui::SameLine();
            char label[32];
            std::snprintf(label, sizeof label, "sample %zu", i + 1);
            if (ImGui::RadioButton(label, current_ == i)) selectTake(i);
        }
    }
    ImGui::TextUnformatted(take->label.c_str());
    ImGui::Separator();
    sequenceTrackPanel(ImGui::GetContentRegionAvail().x);
    ImGui::End();
}

void App::exportPanel(int width, int) {
    place(float(width - 340), 10, 330, 170);
    ImGui::Begin("Export", nullptr, kPanelFlags);
    ImGui::InputText("path", &exportPath_);
    ImGui::Checkbox("in place", &exportOptions_.inPlace);
    ImGui::SameLine();
    ImGui::Checkbox("foot lock", &exportOptions_.footLock);
    const auto save = [this](const char* extension) {
        std::string path = exportPath_;
        const auto dot = path.find_last_of('.');
        path = (dot == std::string::npos ? path : path.substr(0, dot)) + extension;
        exportPath_ = path;
        try {
            exportCurrent(path, exportOptions_);
        } catch (const std::exception& e) {
            exportMessage_ = std::string("export failed: ") + e.what();
        }
    };
    {
        // Ends before ImGui::End: a disabled block must not outlive its window.
        Disabled off(currentTake() == nullptr);
        if (ImGui::Button("Export GLB")) save(".glb");
        ImGui::SameLine();
        if (ImGui::Button("Export BVH")) save(".bvh");
    }
    ImGui::TextWrapped("%s", exportMessage_.c_str());
    ImGui::End();
}

void App::browsePanel(int width, int height) {
    place(float(width - 340), 190, 330, float(std::max(120, height - 400)));
    ImGui::Begin("Browse", nullptr, kPanelFlags);
    const auto flags = [this](const char* tab) {
        return selectTab_ == tab ? ImGuiTabItemFlags_SetSelected : ImGuiTabItemFlags_None;
    };
    if (ImGui::BeginTabBar("browse")) {
        if (ImGui::BeginTabItem("Dataset", nullptr, flags("dataset"))) {
            datasetTab();
            ImGui::EndTabItem();
        }
        if (ImGui::BeginTabItem("Character", nullptr, flags("character"))) {
            characterTab();
            ImGui::EndTabItem();
        }
        if (ImGui::BeginTabItem("Open clip", nullptr, flags("clip"))) {
            clipTab();
            ImGui::EndTabItem();
        }
        ImGui::EndTabBar();
    }
    selectTab_.clear();
    ImGui::End();
}

void App::datasetTab() {
    ImGui::InputText("folder", &datasetDir_);
    ImGui::InputText("split", &datasetSplit_);
    if (ImGui::Button("Open")) {
        try {
            openDataset(datasetDir_, datasetSplit_);
        } catch (const std::exception& e) {
            status_ = e.what();
        }
    }
    if (!dataset_) return;
    ImGui::Text("%zu clips", dataset_->items.size());
    ImGui::BeginChild("clips");
    for (size_t i = 0; i < dataset_->items.size(); ++i) {
        const auto& item = dataset_->items[i];
        std::string line =
            item.name + "  " + (item.texts.empty() ? "" : item.texts.front().caption);
        if (ImGui::Selectable(line.c_str(), datasetSelected_ == int(i))) {
            try {
                playDatasetItem(i);
            } catch (const std::exception& e) {
                status_ = e.what();
            }
        }
    }
    ImGui::EndChild();
}

// The user's character: a file, the bone that plays each joint (proposed automatically, any of
// them changed from the character's bones), and the map saved for `--joint-map` and export.
void App::characterTab() {
    ImGui::InputText("file", &characterPath_);
    ImGui::InputText("joint map", &jointMapPath_);
    if (ImGui::Button("Load character")) {
        try {
            loadCharacter(characterPath_, jointMapPath_);
            characterMessage_.clear();
        } catch (const std::exception& e) {
            characterMessage_ = e.what();
        }
    }
    ImGui::SameLine();
    if (ImGui::Button("Mannequin")) {
        characterPath_ = "builtin:mannequin";
        jointMapPath_.clear();
        loadCharacter(characterPath_);
        characterMessage_.clear();
    }
    reasonText(characterMessage_);
    ImGui::InputText("save as", &saveMapPath_);
    if (ImGui::Button("Save joint map")) {
        try {
            saveJointMap(saveMapPath_);
            characterMessage_ = "saved " + saveMapPath_;
        } catch (const std::exception& e) {
            characterMessage_ = e.what();
        }
    }
    const Skeleton& skeleton = rig_.character.skeleton;
    ImGui::BeginChild("map");
    for (int j = 0; j < kNumJoints; ++j) {
        const int b = rig_.map.bone[j];
        const std::string joint(jointName(j));
        const char* shown = b >= 0 ? skeleton.bones[size_t(b)].name.c_str() : "(none)";
        ImGui::SetNextItemWidth(190);
        if (ImGui::BeginCombo(joint.c_str(), shown)) {
            for (int choice = -1; choice < int(skeleton.bones.size()); ++choice) {
                const char* name =
                    choice < 0 ? "(none)" : skeleton.bones[size_t(choice)].name.c_str();
                if (ImGui::Selectable(name, choice == b) && choice != b) {
                    try {
                        setJointBone(joint, choice < 0 ? std::string() : std::string(name));
                        characterMessage_.clear();
                    } catch (const std::exception& e) {
                        characterMessage_ = e.what();  // the map is left as it was
                    }
                }
            }
            ImGui::EndCombo();
        }
    }
    ImGui::EndChild();
}

// An exported file (or any HumanML3D .npy) played on the current character, to check it.
void App::clipTab() {
    ImGui::TextWrapped("A .npy clip, or an exported .bvh / .glb / .gltf / .fbx to preview");
    ImGui::InputText("path", &clipPath_);
    if (ImGui::Button("Open clip")) {
        try {
            loadClip(clipPath_);
        } catch (const std::exception& e) {
            status_ = e.what();
        }
    }
}

// Where the model runs: the devices this build sees and the diffusion networks' precision.
// A change moves the model in the background; the current one serves until the new one is in.
void App::devicePanel() {
    if (!generation_.hasModel()) return;
    static const std::vector<std::string> devices = selectableDevices();
    static const std::vector<std::string> precisions = {"float32", "bfloat16", "float16"};
    const ComputeOptions current = generation_.compute();
    ComputeOptions wanted = current;
    Disabled off(generation_.running() || generation_.reloading());
    const auto combo = [](const char* label, const std::vector<std::string>& items,
                          std::string& value) {
        if (!ImGui::BeginCombo(label, value.c_str())) return;
        for (const auto& item : items)
            if (ImGui::Selectable(item.c_str(), item == value)) value = item;
        ImGui::EndCombo();
    };
    ImGui::SetNextItemWidth(120);
    combo("device", devices, wanted.device);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(120);
    combo("precision", precisions, wanted.precision);
    if (wanted.device != current.device || wanted.precision != current.precision) {
        try {
            setCompute(wanted);
        } catch (const std::exception& e) {
            status_ = e.what();
        }
    }
    if (generation_.reloading())
        ImGui::TextDisabled("moving the model ...");
    else
        ImGui::TextDisabled("running on %s (%s)", generation_.generator()->device().c_str(),
                            generation_.generator()->precision().c_str());
}

}  // namespace come::viewer

#include "app.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/clip_window.hpp"
#include "come/skeleton/export_clip.hpp"
#include "come/skeleton/features.hpp"
#include "come/skeleton/joint_targets.hpp"
#include "come/skeleton/npy.hpp"
#include "runtime/request_validation.hpp"

namespace come::viewer {
namespace {

constexpr glm::vec4 kSkeletonColor{0.95f, 0.85f, 0.2f, 1.0f};
constexpr glm::vec4 kRootPathColor{0.2f, 0.85f, 0.95f, 1.0f};
constexpr glm::vec4 kContactColor{0.95f, 0.2f, 0.25f, 1.0f};
constexpr glm::vec4 kTrajectoryColor{1.0f, 0.55f, 0.0f, 1.0f};
constexpr glm::vec4 kTargetColor{0.3f, 1.0f, 0.4f, 1.0f};
constexpr float kSampleSpacing = 1.6f;  // metres between samples shown side by side
constexpr int kContactJoints[4] = {kLeftAnkle, kLeftFoot, kRightAnkle, kRightFoot};

}  // namespace

App::App(GLFWwindow* window, const AppOptions& options)
    : window_(window), rig_(loadCharacterRig(options.character, options.jointMap)) {
    characterPath_ = options.character;
    jointMapPath_ = options.jointMap;
    mesh_ = std::make_unique<SkinnedMesh>(rig_.character);
    if (!options.model.empty()) generation_.loadModel(options.model, options.compute);
    if (generation_.hasModel()) {
        const auto examples = generation_.generator()->examplePrompts();
        if (!examples.empty()) prompt_ = examples.front();
        // Live mode previews with the distilled student where the model ships one.
        if (const auto student = generation_.generator()->student()) {
            live_.sampler = SamplerChoice::kLcm;
            live_.steps = student->defaultSteps;
        }
    }
    setPrompt(prompt_.empty() ? "a person walks forward and waves" : prompt_);
    if (!options.data.empty()) openDataset(options.data, options.split);
    if (!options.clip.empty()) loadClip(options.clip);
}

App::~App() = default;

// ---------------------------------------------------------------- actions

void App::loadClip(const std::string& path) {
    takes_.clear();
    takes_.push_back(loadTakeFile(path, rig_));
    current_ = 0;
    time_ = 0.0f;
    frameCurrentTake();
    status_ = "loaded " + path;
}

void App::loadCharacter(const std::string& source, const std::string& jointMap) {
    CharacterRig rig = loadCharacterRig(source, jointMap);
    std::vector<MotionTake> retargeted = takes_;
    for (auto& take : retargeted) retargetTake(take, rig);
    auto mesh = std::make_unique<SkinnedMesh>(rig.character);
    // Only now, when everything succeeded, the new character replaces the old one.
    rig_ = std::move(rig);
    takes_ = std::move(retargeted);
    mesh_ = std::move(mesh);
    characterPath_ = source;
    jointMapPath_ = jointMap;
    status_ = "character " + source + (jointMap.empty() ? "" : " mapped by " + jointMap);
}

void App::setJointBone(const std::string& joint, const std::string& bone) {
    int j = -1;
    for (int i = 0; i < kNumJoints; ++i)
        if (jointName(i) == joint) j = i;
    if (j < 0) throw std::runtime_error("no joint '" + joint + "' (pelvis, l_hip, ..., r_wrist)");
    const Skeleton& skeleton = rig_.character.skeleton;
    const int b = bone.empty() ? -1 : skeleton.find(bone);
    if (!bone.empty() && b < 0)
        throw std::runtime_error(rig_.source + " has no bone '" + bone + "'");
    CharacterRig rig = rig_;
    rig.map.bone[j] = b;
    validateJointMap(rig.map, skeleton, rig.source);
    std::vector<MotionTake> retargeted = takes_;
    for (auto& take : retargeted) retargetTake(take, rig);
    rig_ = std::move(rig);
    takes_ = std::move(retargeted);
    status_ = joint + " -> " + (bone.empty() ? "(none)" : bone);
}

void App::showBrowseTab(const std::string& tab) {
    if (tab != "dataset" && tab != "character" && tab != "clip")
        throw std::runtime_error("no browse tab '" + tab + "' (dataset, character, clip)");
    selectTab_ = tab;
}

void App::saveJointMap(const std::string& path) {
    writeFileAtomically(path, jointMapToJson(rig_.map, rig_.character.skeleton));
    status_ = "saved joint map " + path;
}

void App::openDataset(const std::string& dir, const std::string& split) {
    DatasetOptions options;
    options.loadFeatures = false;  // clips are read when played: a folder may hold 29k of them
    dataset_ = loadMotionDataset(dir, split, options);
    datasetDir_ = dir;
    datasetSplit_ = split;
    datasetSelected_ = -1;
    status_ = "dataset " + dir + ": " + std::to_string(dataset_->items.size()) + " clips";
}

void App::playDatasetItem(size_t index) {
    if (!dataset_ || index >= dataset_->items.size())
        throw std::runtime_error("dataset: no clip number " + std::to_string(index));
    const DatasetItem& item = dataset_->items[index];
    const auto path = std::filesystem::path(datasetDir_) / "new_joint_vecs" / (item.id + ".npy");
    FeatureClip whole = readFeatureClip(path);
    if (item.endFrame > whole.frames || item.startFrame < 0 || item.startFrame >= item.endFrame)
        throw std::runtime_error(path.string() + ": item " + item.name + " is outside the clip");
    FeatureClip clip = clipWindow(whole, item.startFrame, item.endFrame - item.startFrame);
    JointClip joints = jointsFromFeatures(clip);
    const std::string caption = item.texts.empty() ? item.name : item.texts.front().caption;
    takes_.clear();
    takes_.push_back(
        makeTake(item.name + ": " + caption, std::move(clip), std::move(joints), rig_));
    current_ = 0;
    time_ = 0.0f;
    datasetSelected_ = int(index);
    frameCurrentTake();
}

void App::setPrompt(const std::string& text) {
    if (text.size() > GeneratorLimits{}.maxPromptBytes)
        throw std::runtime_error("prompt: longer than " +
                                 std::to_string(GeneratorLimits{}.maxPromptBytes) + " bytes");
    prompt_ = text;
    unknownWords_ = generation_.hasModel() ? generation_.generator()->unknownWords(prompt_)
                                           : std::vector<std::string>{};
    familiarity_.request(generation_.sharedGenerator(), prompt_);
    updateLive();
}

GenerationRequest App::buildRequest() const {
    GenerationRequest request;
    request.prompts = {prompt_};
    request.seconds = seconds_;
    request.cfgScale = cfg_;
    request.steps = steps_;
    request.sampler = samplerChoiceAt(sampler_);
    request.seed = seed_;
    request.samplesPerPrompt = samples_;
    if (useTrajectory_ && generation_.hasModel() && generation_.generator()->hasControlNet())
        request.trajectory = trajectory_.constraint(int(std::lround(seconds_ * kFps)));
    request.fitTrajectory = fitTrajectory_;
    // Targets past the clip's length (keyed for a longer one) wait for a longer clip.
    const int frames = generation_.hasModel() ? generation_.generator()->framesFor(seconds_)
                                              : int(std::lround(seconds_ * kFps));
    request.targets = targetsWithin(frames);
    request.guidance = guidance_;
    request.pinFeet = pinFeet_;
    request.headingChoice = startAlongPath_ ? HeadingChoice::kAuto : HeadingChoice::kFixed;
    request.heading = 0.0f;
    return request;
}

std::vector<JointTarget> App::targetsWithin(int frames) const {
    std::vector<JointTarget> within;
    for (const JointTarget& t : targets_)
        if (t.frame < frames) within.push_back(t);
    return within;
}

void App::keyCurrentPose(float atSeconds) {
    const FeatureClip& features = currentFeatures("key a pose");
    const int frame = int(std::lround(atSeconds * kFps));
    if (!(atSeconds >= 0.0f) || frame >= kMaxFrames)
        throw std::invalid_argument("a pose can be keyed within 0.." +
                                    std::to_string(kMaxFrames / kFps) + " s");
    // A pose keyed again at the same frame replaces the earlier one.
    targets_.erase(std::remove_if(targets_.begin(), targets_.end(),
                                  [&](const JointTarget& t) {
                                      return t.frame == frame && t.space == TargetSpace::kBody;
                                  }),
                   targets_.end());
    const int source = std::clamp(currentFrame(), 0, features.frames - 1);
    for (const JointTarget& t : poseTargets(features, source, frame, 1.0f, TargetSpace::kBody))
        targets_.push_back(t);
    status_ = "pose of frame " + std::to_string(source) + " keyed at " + std::to_string(frame) +
              " (" + std::to_string(targets_.size()) + " targets)";
}

void App::addJointTarget(const std::string& joint, const glm::vec3& position, float atSeconds) {
    JointTarget t;
    t.joint = jointIndex(joint);
    if (t.joint < 0) throw std::invalid_argument("no joint named '" + joint + "'");
    t.frame = int(std::lround(atSeconds * kFps));
    if (!(atSeconds >= 0.0f) || t.frame >= kMaxFrames)
        throw std::invalid_argument("a target's time must be within 0.." +
                                    std::to_string(kMaxFrames / kFps) + " s");
    t.position = position;
    validateTargets({t}, kMaxFrames);
    targets_.push_back(t);
    status_ = joint + " target at frame " + std::to_string(t.frame);
}

void App::setGuidance(float guidance) {
    requireFiniteIn(guidance, 0.0f, kMaxGuidance, "guidance");
    guidance_ = guidance;
}

void App::generate() {
    if (live_.previewRunning()) {  // the preview gives way: the full clip starts when it ends
        generation_.cancel();
        pendingStart_ = [this] { generate(); };
        status_ = "generating...";
        return;
    }
    const GenerationRequest request = buildRequest();
    generation_.start(request);
    live_.markShown(request);  // the full clip stands for these settings: no preview replaces it
    if (history_.empty() || history_.back() != prompt_) history_.push_back(prompt_);
    if (history_.size() > 50) history_.erase(history_.begin());
    status_ = "generating...";
}

void App::startPending() {
    if (!pendingStart_ || generation_.running()) return;
    const std::function<void()> start = std::move(pendingStart_);
    pendingStart_ = nullptr;
    try {
        start();
    } catch (const std::exception& e) {
        status_ = e.what();
    }
}

void App::cancelGeneration() {
    generation_.cancel();
}

void App::setCompute(const ComputeOptions& compute) {
    generation_.reloadOn(compute);
}

std::string App::waitForCompute() {
    if (auto moved = generation_.waitForReload()) status_ = *moved;
    return status_;
}

void App::waitForGeneration() {
    if (auto moved = generation_.waitForReload()) status_ = *moved;
    do {
        generation_.waitForJob();
        takeFinishedJob();
        startPending();
        updateLive();  // a cancelled preview is followed by the current one
    } while (generation_.running());
}

void App::setLive(bool on, int steps, SamplerChoice sampler) {
    if (steps < 1 || steps > 20) throw std::invalid_argument("live: steps must be in 1..20");
    live_.enabled = on;
    live_.steps = steps;
    live_.sampler = sampler;
    updateLive();
}

void App::setCfg(float cfg) {
    if (!(cfg >= 0.0f && cfg <= 10.0f)) throw std::invalid_argument("CFG scale: expected 0..10");
    cfg_ = cfg;
    updateLive();
}

void App::updateLive() {
    if (prompt_.empty() || pendingStart_) return;
    if (std::string problem = live_.update(generation_, buildRequest()); !problem.empty())
        status_ = problem;
}

void App::takeFinishedJob() {
    auto clips = generation_.poll();
    if (!clips) return;
    const bool cancelled = clips->empty() && generation_.lastError() == "cancelled";
    const bool preview = live_.jobEnded(cancelled);
    if (preview && cancelled) return;  // superseded by a newer edit: nothing to show
    takeGeneratedClips(std::move(*clips), preview);
}

void App::takeGeneratedClips(std::vector<GeneratedClip> clips, bool preview) {
    if (clips.empty()) {
        status_ = "generation: " + generation_.lastError();
        return;
    }
    const bool firstTake = takes_.empty();
    std::vector<MotionTake> takes;
    for (auto& clip : clips) {
        takes.push_back(makeTake(clip.prompt + " #" + std::to_string(clip.sample),
                                 std::move(clip.features), std::move(clip.joints), rig_));
        takes.back().transitions = std::move(clip.transitions);
        takes.back().heading = clip.heading;
    }
    takes_ = std::move(takes);
    current_ = 0;
    if (preview) {
        // Playback and the camera stay where they were, so edits read as changes of one clip.
        time_ = std::min(time_, float(takes_[0].frames() - 1) / kFps);
        if (firstTake) frameCurrentTake();
        status_ = "live preview " + std::to_string(live_.previewsShown()) + " (" +
                  std::to_string(live_.steps) + " " + samplerChoiceName(live_.sampler) +
                  " steps; " + std::to_string(live_.previewsCancelled()) + " superseded)";
        return;
    }
    time_ = 0.0f;
    frameCurrentTake();
    status_ = "generated " + std::to_string(takes_.size()) + " sample(s)";
}

int App::currentFrame() const {
    const MotionTake* take = currentTake();
    if (!take) return 0;
    return std::clamp(int(std::floor(time_ * kFps)), 0, take->frames() - 1);
}

const MotionTake* App::currentTake() const {
    return current_ < takes_.size() ? &takes_[current_] : nullptr;
}

void App::setFrame(int frame) {
    const MotionTake* take = currentTake();
    if (!take) throw std::runtime_error("scrub: no clip loaded");
    if (frame < 0 || frame >= take->frames())
        throw std::runtime_error("scrub: frame " + std::to_string(frame) + " outside 0.." +
                                 std::to_string(take->frames() - 1));
    time_ = (float(frame) + 0.5f) / kFps;
}

void App::selectTake(size_t index) {
    if (index >= takes_.size())
        throw std::runtime_error("sample " + std::to_string(index) + " does not exist");
    current_ = index;
}

void App::addTrajectoryPoint(const glm::vec3& ground, float time) {
    trajectory_.addPoint(ground, time);
}

std::string App::exportCurrent(const std::string& path, const ExportOptions& options) {
    const MotionTake* take = currentTake();
    if (!take) throw std::runtime_error("export: no clip loaded");
    ExportRequest request;
    request.output = path;
    request.character = rig_.source;
    request.inPlace = options.inPlace;
    request.footLock = options.footLock && take->features.has_value();
    const ExportSummary summary =
        exportMotion(take->joints, take->features ? &*take->features : nullptr, request);
    exportMessage_ = "wrote " + std::filesystem::absolute(path).string() + " (" +
                     std::to_string(summary.frames) + " frames, " + std::to_string(summary.bones) +
                     " bones" + (summary.footLocked ? ", feet locked" : "") + ")";
    return exportMessage_;
}

void App::setShow(bool character, bool skeleton, bool trajectory, bool contacts) {
    showCharacter_ = character;
    showSkeleton_ = skeleton;
    showTrajectory_ = trajectory;
    showContacts_ = contacts;
}

void App::frameCurrentTake() {
    const MotionTake* take = currentTake();
    if (!take) return;
    camera_ = framingCamera(take->joints.at(currentFrame(), kPelvis) + takeOffset(current_));
}

glm::vec3 App::takeOffset(size_t index) const {
    if (!sideBySide_ || takes_.size() < 2) return glm::vec3(0.0f);
    return glm::vec3((float(index) - float(takes_.size() - 1) * 0.5f) * kSampleSpacing, 0, 0);
}

// ---------------------------------------------------------------- frame

void App::frame(float dt) {
    if (auto moved = generation_.pollReload()) status_ = *moved;
    takeFinishedJob();
    startPending();
    updateLive();
    if (const MotionTake* take = currentTake(); take && playing_) {
        const float length = float(take->frames()) / kFps;
        time_ += dt * speed_;
        if (time_ >= length) time_ = loop_ ? std::fmod(time_, length) : length - 0.5f / kFps;
        if (time_ < 0.0f) time_ = loop_ ? length + std::fmod(time_, length) : 0.0f;
    }
    int width = 0, height = 0;
    glfwGetFramebufferSize(window_, &width, &height);
    const auto start = std::chrono::steady_clock::now();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handleMouse(width, height);
    drawPanels(width, height);
    ImGui::Render();
    drawScene(width, height);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glFinish();  // so that the measured time includes the GPU's (or Mesa's) work
    drawMs_ =
        std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void App::drawScene(int width, int height) {
    if (width <= 0 || height <= 0) return;
    const glm::mat4 viewProj = camera_.viewProjection(width, height);
    renderer_.beginFrame(width, height, viewProj, camera_.eye());
    renderer_.drawGround();
    std::vector<ColoredVertex> lines, points, contacts;
    for (size_t i = 0; i < takes_.size(); ++i) {
        if (!sideBySide_ && i != current_) continue;
        const MotionTake& take = takes_[i];
        const int f = std::min(currentFrame(), take.frames() - 1);
        const glm::vec3 offset = takeOffset(i);
        if (showCharacter_) {
            const glm::mat4 model =
                glm::scale(glm::translate(glm::mat4(1.0f), offset), glm::vec3(1.0f / take.scale));
            mesh_->draw(animationGlobals(rig_.character.skeleton, take.animation, f), model,
                        viewProj);
        }
        const float alpha = i == current_ ? 1.0f : 0.5f;
        if (showSkeleton_)
            for (int j = 1; j < kNumJoints; ++j) {
                const glm::vec4 c(glm::vec3(kSkeletonColor), alpha);
                lines.push_back({take.joints.at(f, kJointParents[j]) + offset, c});
                lines.push_back({take.joints.at(f, j) + offset, c});
            }
        if (showTrajectory_)
            for (int k = 1; k < take.frames(); ++k) {
                const glm::vec4 c(glm::vec3(kRootPathColor), alpha);
                glm::vec3 a = take.joints.at(k - 1, kPelvis), b = take.joints.at(k, kPelvis);
                a.y = b.y = 0.01f;
                lines.push_back({a + offset, c});
                lines.push_back({b + offset, c});
            }
        if (showContacts_)
            for (int ch = 0; ch < 4; ++ch)
                if (take.contact(f, ch)) {
                    glm::vec3 p = take.joints.at(f, kContactJoints[ch]) + offset;
                    p.y = std::max(p.y, 0.01f);
                    contacts.push_back({p, kContactColor});
                }
    }
    // The drawn pelvis path: a line on the ground plus a dot per point (keyframes are larger).
    const auto& path = trajectory_.points();
    for (size_t k = 0; k < path.size(); ++k) {
        const glm::vec3 p = path[k].position + glm::vec3(0, 0.02f, 0);
        points.push_back({p, kTrajectoryColor});
        if (k > 0) {
            lines.push_back({path[k - 1].position + glm::vec3(0, 0.02f, 0), kTrajectoryColor});
            lines.push_back({p, kTrajectoryColor});
        }
    }
    renderer_.drawLines(lines, 3.0f, true);
    renderer_.drawPoints(points,
                         trajectory_.mode == TrajectoryTool::Mode::kKeyframes ? 12.0f : 7.0f, true);
    renderer_.drawPoints(contacts, 14.0f, true);
    // World-space joint targets: where the generation was asked to put a joint.
    std::vector<ColoredVertex> goals;
    for (const JointTarget& t : targets_)
        if (t.space == TargetSpace::kWorld) goals.push_back({t.position, kTargetColor});
    renderer_.drawPoints(goals, 16.0f, true);
}

void App::handleMouse(int width, int height) {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureMouse && !dragging_) return;
    const glm::vec2 mouse(io.MousePos.x, io.MousePos.y);
    if (io.MouseWheel != 0.0f) camera_.zoom(io.MouseWheel);
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) ||
        ImGui::IsMouseClicked(ImGuiMouseButton_Right) ||
        ImGui::IsMouseClicked(ImGuiMouseButton_Middle))
        dragging_ = true;
    if (!ImGui::IsAnyMouseDown()) dragging_ = false;
    if (!dragging_) return;
    const float dx = io.MouseDelta.x, dy = io.MouseDelta.y;
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
        if (drawingTrajectory_) {
            if (auto hit = camera_.groundHit(mouse, width, height)) {
                const bool edit = io.KeyShift;
                if (edit) {
                    trajectory_.movePointNear(*hit, 0.3f);
                } else if (trajectory_.mode == TrajectoryTool::Mode::kStroke ||
                           ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
                    trajectory_.addPoint(*hit, time_);
                }
            }
        } else {
            camera_.orbit(dx, dy);
        }
    } else if (ImGui::IsMouseDown(ImGuiMouseButton_Right) ||
               ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
        camera_.pan(dx, dy, height);
    }
}

}  // namespace come::viewer

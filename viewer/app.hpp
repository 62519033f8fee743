#pragma once
// The viewer's state and every user action. The panels and the headless script runner call the
// same action functions, so a script exercises exactly the code paths the UI does.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "camera.hpp"
#include "come/skeleton/dataset.hpp"
#include "familiarity_watcher.hpp"
#include "generation_session.hpp"
#include "live_preview.hpp"
#include "motion_take.hpp"
#include "renderer.hpp"
#include "sequence_track.hpp"
#include "skinned_mesh.hpp"
#include "trajectory_tool.hpp"

struct GLFWwindow;

namespace come::viewer {

struct AppOptions {
    std::string clip, data, model, character = "builtin:mannequin";
    std::string jointMap;  // --joint-map: the character's bones by a JSON map
    std::string split = "test";
    ComputeOptions compute;  // --device, --precision
};

struct ExportOptions {
    bool inPlace = false;
    bool footLock = false;
};

class App {
  public:
    App(GLFWwindow* window, const AppOptions& options);
    ~App();

    // One frame: generation polling, playback, ImGui's NewFrame, panels, scene, ImGui draw data.
    // `dt` in seconds (0 in scripted runs so that frames stay where scripts put them).
    void frame(float dt);
    float lastDrawMilliseconds() const { return drawMs_; }

    // --- actions (UI and scripts) ---
    void loadClip(const std::string& path);
    // `jointMap`: a JSON joint map file ("": the automatic map).
    void loadCharacter(const std::string& source, const std::string& jointMap = {});
    // The character's bone that plays a HumanML3D joint ("" unmaps an optional joint); the takes
    // are retargeted again. Throws, changing nothing, when the map would be invalid.
    void setJointBone(const std::string& joint, const std::string& bone);
    // The character's current map as the JSON --joint-map reads, written atomically.
    void saveJointMap(const std::string& path);
    // Brings a tab of the browse panel to the front: "dataset", "character" or "clip".
    void showBrowseTab(const std::string& tab);
    void openDataset(const std::string& dir, const std::string& split);
    void playDatasetItem(size_t index);
    void setPrompt(const std::string& text);
    // Throws with the reason when it cannot start; in live mode a running preview is cancelled
    // first and the clip starts when it has ended.
    void generate();
    void cancelGeneration();
    // Moves the model to another device or precision in the background (scripts' "set_device";
    // the panel's dropdowns); throws with the reason when it cannot start.
    void setCompute(const ComputeOptions& compute);
    // Waits for that move; what became of it ("model on cpu (bfloat16)", or why not).
    std::string waitForCompute();
    // Blocks, then takes the result in (in live mode: until the preview of the current settings
    // is in).
    void waitForGeneration();
    // Live mode (live_preview.hpp): every edit regenerates a short preview; `steps` 1..20.
    void setLive(bool on, int steps, SamplerChoice sampler);
    void setCfg(float cfg);  // the CFG slider, 0..10
    void setFrame(int frame);
    void setPlaying(bool playing) { playing_ = playing; }
    void selectTake(size_t index);
    void addTrajectoryPoint(const glm::vec3& ground, float time);
    void clearTrajectory() { trajectory_.clear(); }
    void setTrajectoryMode(TrajectoryTool::Mode mode) { trajectory_.mode = mode; }
    std::string exportCurrent(const std::string& path, const ExportOptions& options);

    // --- constraints met by sampling-time guidance (come/skeleton/joint_targets) ---
    // The current take's pose at the current frame, keyed to be struck at `atSeconds` of the
    // next generation, wherever the body is then (22 body-frame targets).
    void keyCurrentPose(float atSeconds);
    // Joint `joint` (a HumanML3D name) at `position` (metres, the clip's frame) at `atSeconds`.
    void addJointTarget(const std::string& joint, const glm::vec3& position, float atSeconds);
    void clearTargets() { targets_.clear(); }
    void setGuidance(float guidance);  // 0 .. 2 (0: off)
    void setPinFeet(bool pin) { pinFeet_ = pin; }
    const std::vector<JointTarget>& targets() const { return targets_; }

    // --- sequences: the timeline track and compositions (app_sequence.cpp) ---
    void addSegment(const std::string& prompt, float seconds);
    void removeSegment(size_t index);
    void resizeSegment(size_t index, float seconds);
    void setSegmentPrompt(size_t index, const std::string& prompt);
    void saveSequence(const std::string& path);  // a timeline file (come generate --timeline)
    void openSequence(const std::string& path);
    // Each starts one job (the panel's sampling settings); throw with the reason when they
    // cannot. The whole track as one clip:
    void composeSequence();
    // Segment `index` of the current clip (the track's, composed) made anew, the rest kept.
    void regenerateSegment(size_t index);
    // The current clip followed by `seconds` of the prompt box's prompt.
    void extendCurrent(float seconds);
    // Sample `first`, `seconds` of the prompt, then sample `second`.
    void inbetweenTakes(size_t first, size_t second, float seconds);
    // Seconds [start, end) of the current clip made anew from the prompt.
    void redoSpan(float startSeconds, float endSeconds);
    const SequenceTrack& sequence() const { return sequence_; }
    void setShow(bool character, bool skeleton, bool trajectory, bool contacts);
    void setCamera(const Camera& camera) { camera_ = camera; }
    void frameCurrentTake();  // the framing camera on the current take's frame

    // --- state the runner and tests read ---
    const Camera& camera() const { return camera_; }
    int currentFrame() const;
    const MotionTake* currentTake() const;
    const std::vector<MotionTake>& takes() const { return takes_; }
    const GenerationSession& generation() const { return generation_; }
    const LivePreview& live() const { return live_; }
    const std::string& status() const { return status_; }
    const TrajectoryTool& trajectory() const { return trajectory_; }
    const CharacterRig& rig() const { return rig_; }
    // Whether every background lookup the panels show (the prompt's nearest captions) has
    // finished, so that a screenshot shows a settled layout.
    bool panelsSettled() const { return familiarity_.current(); }

  private:
    void drawScene(int width, int height);
    void drawPanels(int width, int height);
    void promptPanel(int width, int height);
    void timelinePanel(int width, int height);
    void exportPanel(int width, int height);
    void browsePanel(int width, int height);
    void datasetTab();
    void characterTab();
    void clipTab();
    void devicePanel();  // in the prompt panel: device and precision
    void livePanel(const std::vector<const char*>& samplerItems);  // live mode's settings
    void constraintsPanel();               // in the prompt panel: targets, guidance, feet
    void sequenceTrackPanel(float width);  // in the timeline panel (ui_sequence.cpp)
    void startComposition(const CompositionRequest& request, const std::string& what);
    const FeatureClip& currentFeatures(const char* what) const;
    void handleMouse(int width, int height);
    void takeFinishedJob();
    void startPending();
    void updateLive();
    void takeGeneratedClips(std::vector<GeneratedClip> clips, bool preview = false);
    glm::vec3 takeOffset(size_t index) const;
    GenerationRequest buildRequest() const;
    // The keyed targets inside a clip of `frames` frames (targets keyed for a longer clip wait).
    std::vector<JointTarget> targetsWithin(int frames) const;

    GLFWwindow* window_;
    Renderer renderer_;
    CharacterRig rig_;
    std::unique_ptr<SkinnedMesh> mesh_;
    std::vector<MotionTake> takes_;
    size_t current_ = 0;
    bool sideBySide_ = true;
    float time_ = 0.0f;
    bool playing_ = true, loop_ = true;
    float speed_ = 1.0f;
    Camera camera_;
    bool showCharacter_ = true, showSkeleton_ = true, showTrajectory_ = true, showContacts_ = true;

    GenerationSession generation_;
    LivePreview live_;
    // Generate or a composition asked for while a preview ran: started once the preview has ended.
    std::function<void()> pendingStart_;
    std::string prompt_;
    std::vector<std::string> history_;
    std::vector<std::string> unknownWords_;
    FamiliarityWatcher familiarity_;  // the nearest training captions of the prompt
    float seconds_ = 6.0f, cfg_ = 2.5f;
    // sampler_ indexes the panel list, which is in SamplerChoice order.
    int steps_ = 10, sampler_ = static_cast<int>(kDefaultSampler), samples_ = 1;
    unsigned long long seed_ = 1;

    SequenceTrack sequence_;
    int selectedSegment_ = -1, resizingSegment_ = -1;
    float extendSeconds_ = 3.0f;
    float markIn_ = -1.0f, markOut_ = -1.0f;  // seconds of the current clip, -1: unset
    std::string sequencePath_ = "sequence.json";

    TrajectoryTool trajectory_;
    bool drawingTrajectory_ = false, useTrajectory_ = true, fitTrajectory_ = true;

    std::vector<JointTarget> targets_;
    float guidance_ = 1.0f;
    bool pinFeet_ = true;
    bool startAlongPath_ = true;     // HeadingChoice::kAuto; off: every clip starts facing +Z
    int targetJoint_ = kRightWrist;  // the panel's joint for "reach here"
    glm::vec3 targetOffset_{0.0f, 0.3f, 0.0f};  // added to the joint's current position

    std::string exportPath_ = "motion.glb";
    ExportOptions exportOptions_;
    std::string exportMessage_;

    std::string characterPath_, jointMapPath_, saveMapPath_ = "joint_map.json";
    std::string clipPath_;
    std::string characterMessage_;
    std::string selectTab_;  // the browse tab to bring to the front on the next frame

    std::string datasetDir_, datasetSplit_ = "test";
    std::optional<MotionDataset> dataset_;
    int datasetSelected_ = -1;

    std::string status_;
    float drawMs_ = 0.0f;
    bool dragging_ = false;
};

}  // namespace come::viewer

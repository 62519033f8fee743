#include "headless_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/image.hpp"
#include "come/skeleton/json_depth.hpp"
#include "gl.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace come::viewer {
namespace {

using nlohmann::json;

constexpr size_t kMaxScriptBytes = size_t(1) << 20;
constexpr size_t kMaxActions = 10000;

Image readFramebuffer(int width, int height) {
    std::vector<uint8_t> rgba(size_t(width) * size_t(height) * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    Image image(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            // GL's rows start at the bottom.
            const uint8_t* p = &rgba[(size_t(height - 1 - y) * size_t(width) + size_t(x)) * 4];
            image.setPixel(x, y, Rgb{p[0], p[1], p[2]});
        }
    return image;
}

// The script's view of one action: typed field access with errors naming action and field.
class Action {
  public:
    Action(const json& j, std::string where) : j_(j), where_(std::move(where)) {}
    const std::string& where() const { return where_; }
    [[noreturn]] void fail(const std::string& field, const std::string& message) const {
        throw std::runtime_error(where_ + ": field '" + field + "': " + message);
    }
    std::string string(const char* field) const {
        const auto it = j_.find(field);
        if (it == j_.end() || !it->is_string()) fail(field, "expected a string");
        return it->get<std::string>();
    }
    double number(const char* field, double lo, double hi) const {
        const auto it = j_.find(field);
        if (it == j_.end() || !it->is_number()) fail(field, "expected a number");
        const double v = it->get<double>();
        if (!std::isfinite(v) || v < lo || v > hi)
            fail(field, "expected a value in " + std::to_string(lo) + ".." + std::to_string(hi));
        return v;
    }
    int integer(const char* field, int lo, int hi) const {
        const double v = number(field, lo, hi);
        if (v != std::floor(v)) fail(field, "expected an integer");
        return int(v);
    }
    bool flag(const char* field, bool fallback) const {
        const auto it = j_.find(field);
        if (it == j_.end()) return fallback;
        if (!it->is_boolean()) fail(field, "expected true or false");
        return it->get<bool>();
    }
    bool has(const char* field) const { return j_.contains(field); }
    const json& raw(const char* field) const {
        const auto it = j_.find(field);
        if (it == j_.end()) fail(field, "missing");
        return *it;
    }
    void allowOnly(std::initializer_list<const char*> fields) const {
        for (const auto& [key, value] : j_.items()) {
            (void)value;
            if (std::none_of(fields.begin(), fields.end(), [&](const char* f) { return key == f; }))
                fail(key, "unknown field for this action");
        }
    }

  private:
    const json& j_;
    std::string where_;
};

std::vector<glm::vec2> pointList(const Action& action, const char* field, double limit) {
    const json& list = action.raw(field);
    if (!list.is_array() || list.empty() || list.size() > 4096)
        action.fail(field, "expected a list of 1..4096 [x, y] pairs");
    std::vector<glm::vec2> points;
    for (const auto& p : list) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
            action.fail(field, "each point must be [x, y] numbers");
        const double x = p[0].get<double>(), y = p[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > limit || std::abs(y) > limit)
            action.fail(field, "coordinates must be finite and within " + std::to_string(limit));
        points.emplace_back(float(x), float(y));
    }
    return points;
}

// One [x, y, z] point in metres (|v| <= 1000).
glm::vec3 pointList3(const Action& action, const char* field) {
    const json& p = action.raw(field);
    if (!p.is_array() || p.size() != 3) action.fail(field, "expected [x, y, z]");
    glm::vec3 out;
    for (int k = 0; k < 3; ++k) {
        const double v = p[size_t(k)].is_number() ? p[size_t(k)].get<double>() : NAN;
        if (!std::isfinite(v) || std::abs(v) > 1000.0)
            action.fail(field, "coordinates must be finite numbers within 1000 m");
        out[k] = float(v);
    }
    return out;
}

void runAction(App& app, GLFWwindow* window, const Action& a, const std::string& name) {
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    if (name == "load_clip") {
        a.allowOnly({"action", "path"});
        app.loadClip(a.string("path"));
    } else if (name == "load_character") {
        a.allowOnly({"action", "path", "joint_map"});
        app.loadCharacter(a.string("path"), a.has("joint_map") ? a.string("joint_map") : "");
    } else if (name == "set_joint_bone") {
        // {"joint": "l_wrist", "bone": "Hand_L"}; "bone": null unmaps an optional joint.
        a.allowOnly({"action", "joint", "bone"});
        const bool none = a.raw("bone").is_null();
        app.setJointBone(a.string("joint"), none ? std::string() : a.string("bone"));
    } else if (name == "browse_tab") {
        a.allowOnly({"action", "tab"});
        app.showBrowseTab(a.string("tab"));
    } else if (name == "save_joint_map") {
        a.allowOnly({"action", "path"});
        app.saveJointMap(a.string("path"));
    } else if (name == "open_dataset") {
        a.allowOnly({"action", "path", "split"});
        app.openDataset(a.string("path"), a.string("split"));
    } else if (name == "play_item") {
        a.allowOnly({"action", "index"});
        app.playDatasetItem(size_t(a.integer("index", 0, 10'000'000)));
    } else if (name == "set_prompt") {
        a.allowOnly({"action", "text"});
        app.setPrompt(a.string("text"));
    } else if (name == "live") {
        // {"on": true, "steps": 3, "sampler": "ddim"}: live mode; every later edit regenerates.
        a.allowOnly({"action", "on", "steps", "sampler"});
        const LivePreview& live = app.live();
        app.setLive(a.flag("on", true), a.has("steps") ? a.integer("steps", 1, 20) : live.steps,
                    a.has("sampler") ? parseSamplerChoice(a.string("sampler")) : live.sampler);
    } else if (name == "set_cfg") {
        a.allowOnly({"action", "value"});
        app.setCfg(float(a.number("value", 0.0, 10.0)));
    } else if (name == "generate") {
        a.allowOnly({"action"});
        app.generate();
    } else if (name == "add_segment") {
        a.allowOnly({"action", "prompt", "seconds"});
        app.addSegment(a.string("prompt"), float(a.number("seconds", 1.0, 60.0)));
    } else if (name == "resize_segment") {
        a.allowOnly({"action", "index", "seconds"});
        app.resizeSegment(size_t(a.integer("index", 0, 1000)),
                          float(a.number("seconds", 0.0, 60.0)));
    } else if (name == "remove_segment") {
        a.allowOnly({"action", "index"});
        app.removeSegment(size_t(a.integer("index", 0, 1000)));
    } else if (name == "set_segment_prompt") {
        a.allowOnly({"action", "index", "text"});
        app.setSegmentPrompt(size_t(a.integer("index", 0, 1000)), a.string("text"));
    } else if (name == "save_sequence" || name == "open_sequence") {
        a.allowOnly({"action", "path"});
        if (name == "save_sequence")
            app.saveSequence(a.string("path"));
        else
            app.openSequence(a.string("path"));
    } else if (name == "compose") {
        a.allowOnly({"action"});
        app.composeSequence();
    } else if (name == "regenerate_segment") {
        a.allowOnly({"action", "index"});
        app.regenerateSegment(size_t(a.integer("index", 0, 1000)));
    } else if (name == "extend") {
        a.allowOnly({"action", "seconds"});
        app.extendCurrent(float(a.number("seconds", 0.05, 60.0)));
    } else if (name == "inbetween") {
        // Samples `first` and `second` of the last generation, `seconds` between them.
        a.allowOnly({"action", "first", "second", "seconds"});
        app.inbetweenTakes(size_t(a.integer("first", 0, 1000)),
                           size_t(a.integer("second", 0, 1000)),
                           float(a.number("seconds", 0.05, 60.0)));
    } else if (name == "redo_span") {
        a.allowOnly({"action", "start", "end"});
        app.redoSpan(float(a.number("start", 0.0, 60.0)), float(a.number("end", 0.0, 60.0)));
    } else if (name == "set_device") {
        // {"device": "cpu" | "cuda:0" | "auto", "precision": "float32" | "bfloat16" | ...}:
        // the panel's dropdowns; the script goes on once the model has moved.
        a.allowOnly({"action", "device", "precision"});
        ComputeOptions compute;
        compute.device = a.string("device");
        if (a.has("precision")) compute.precision = a.string("precision");
        app.setCompute(compute);
        std::printf("%s\n", app.waitForCompute().c_str());
    } else if (name == "wait") {
        a.allowOnly({"action"});
        app.waitForGeneration();
        std::printf("%s\n", app.status().c_str());
    } else if (name == "cancel") {
        a.allowOnly({"action"});
        app.cancelGeneration();
    } else if (name == "scrub") {
        a.allowOnly({"action", "frame"});
        app.setFrame(a.integer("frame", 0, 1'000'000));
    } else if (name == "play" || name == "pause") {
        a.allowOnly({"action"});
        app.setPlaying(name == "play");
    } else if (name == "select_sample") {
        a.allowOnly({"action", "index"});
        app.selectTake(size_t(a.integer("index", 0, 1000)));
    } else if (name == "trajectory_mode") {
        a.allowOnly({"action", "mode"});
        const std::string mode = a.string("mode");
        if (mode != "stroke" && mode != "keyframes") a.fail("mode", "expected stroke or keyframes");
        app.setTrajectoryMode(mode == "stroke" ? TrajectoryTool::Mode::kStroke
                                               : TrajectoryTool::Mode::kKeyframes);
    } else if (name == "trajectory") {
        // Ground-plane points [x, z] in metres; "times" (seconds) for keyframes.
        a.allowOnly({"action", "points", "times"});
        const auto points = pointList(a, "points", 1000.0);
        std::vector<float> times(points.size(), 0.0f);
        if (a.has("times")) {
            const json& t = a.raw("times");
            if (!t.is_array() || t.size() != points.size())
                a.fail("times", "expected one time per point");
            for (size_t i = 0; i < t.size(); ++i) {
                const double v = t[i].is_number() ? t[i].get<double>() : -1.0;
                if (!std::isfinite(v) || v < 0.0 || v > 60.0)
                    a.fail("times", "each time must be a number in 0..60 seconds");
                times[i] = float(v);
            }
        }
        for (size_t i = 0; i < points.size(); ++i)
            app.addTrajectoryPoint(glm::vec3(points[i].x, 0.0f, points[i].y), times[i]);
    } else if (name == "drag_trajectory") {
        // Window pixels, turned into ground points with the camera as a mouse drag would be.
        a.allowOnly({"action", "pixels"});
        for (const auto& p : pointList(a, "pixels", 16384.0))
            if (auto hit = app.camera().groundHit(p, width, height))
                app.addTrajectoryPoint(*hit, 0.0f);
    } else if (name == "key_pose") {
        // The current take's pose at the current frame, struck at `seconds` of the next clip.
        a.allowOnly({"action", "seconds"});
        app.keyCurrentPose(float(a.number("seconds", 0.0, 9.8)));
    } else if (name == "add_target") {
        a.allowOnly({"action", "joint", "seconds", "position"});
        const glm::vec3 p = pointList3(a, "position");
        app.addJointTarget(a.string("joint"), p, float(a.number("seconds", 0.0, 9.8)));
    } else if (name == "clear_targets") {
        a.allowOnly({"action"});
        app.clearTargets();
    } else if (name == "guidance") {
        a.allowOnly({"action", "value", "pin_feet"});
        app.setGuidance(float(a.number("value", 0.0, 2.0)));
        app.setPinFeet(a.flag("pin_feet", true));
    } else if (name == "clear_trajectory") {
        a.allowOnly({"action"});
        app.clearTrajectory();
    } else if (name == "export") {
        a.allowOnly({"action", "path", "in_place", "foot_lock"});
        ExportOptions options;
        options.inPlace = a.flag("in_place", false);
        options.footLock = a.flag("foot_lock", false);
        std::printf("%s\n", app.exportCurrent(a.string("path"), options).c_str());
    } else if (name == "show") {
        a.allowOnly({"action", "character", "skeleton", "root_path", "contacts"});
        app.setShow(a.flag("character", true), a.flag("skeleton", true), a.flag("root_path", true),
                    a.flag("contacts", true));
    } else if (name == "frame_camera") {
        a.allowOnly({"action"});
        app.frameCurrentTake();
    } else if (name == "frames") {
        a.allowOnly({"action", "count"});
        const int n = a.integer("count", 1, 100000);
        for (int i = 0; i < n; ++i) {
            glfwPollEvents();
            app.frame(1.0f / 60.0f);
            glfwSwapBuffers(window);
        }
    } else if (name == "screenshot") {
        a.allowOnly({"action", "path"});
        saveScreenshot(app, window, a.string("path"));
    } else {
        a.fail("action", "unknown action '" + name + "'");
    }
}

}  // namespace

void saveScreenshot(App& app, GLFWwindow* window, const std::string& path) {
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    // Frames until the panels' background lookups are in (bounded: a stuck lookup must not hang
    // a script), then three more: ImGui sizes windows and scrollbars from the previous frame's
    // content, so a panel whose content just changed settles a frame or two later.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!app.panelsSettled() && std::chrono::steady_clock::now() < deadline) {
        glfwPollEvents();
        app.frame(0.0f);
        glfwSwapBuffers(window);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (int pass = 0; pass < 3; ++pass) {
        glfwPollEvents();
        app.frame(0.0f);
        if (pass < 2) glfwSwapBuffers(window);
    }
    savePng(readFramebuffer(width, height), path);
    glfwSwapBuffers(window);
}

void runScript(App& app, GLFWwindow* window, const std::string& path) {
    const std::string text = readFileLimited(path, kMaxScriptBytes);
    checkJsonNesting(text, 16, path);
    json script;
    try {
        script = json::parse(text);
    } catch (const json::exception& e) {
        throw std::runtime_error(path + ": invalid JSON: " + e.what());
    }
    if (!script.is_array()) throw std::runtime_error(path + ": expected a list of actions");
    if (script.size() > kMaxActions)
        throw std::runtime_error(path + ": more than " + std::to_string(kMaxActions) + " actions");
    app.setPlaying(false);  // scripts decide the frame
    for (size_t i = 0; i < script.size(); ++i) {
        const std::string where = path + ": action " + std::to_string(i);
        if (!script[i].is_object()) throw std::runtime_error(where + ": expected an object");
        const Action action(script[i], where);
        const std::string name = action.string("action");
        try {
            runAction(app, window, action, name);
        } catch (const std::exception& e) {
            const std::string message = e.what();
            if (message.rfind(where, 0) == 0) throw;
            throw std::runtime_error(where + " (" + name + "): " + message);
        }
    }
}

BenchmarkResult runBenchmark(App& app, GLFWwindow* window, int frames) {
    BenchmarkResult result;
    std::vector<double> ms;
    app.setPlaying(true);
    for (int i = 0; i < frames; ++i) {
        glfwPollEvents();
        result.generating = result.generating || app.generation().running();
        app.frame(1.0f / 60.0f);
        ms.push_back(app.lastDrawMilliseconds());
        glfwSwapBuffers(window);
    }
    if (ms.empty()) return result;
    result.frames = int(ms.size());
    for (double v : ms) result.meanMs += v / double(ms.size());
    std::sort(ms.begin(), ms.end());
    result.medianMs = ms[ms.size() / 2];
    result.p95Ms = ms[std::min(ms.size() - 1, ms.size() * 95 / 100)];
    result.maxMs = ms.back();
    return result;
}

}  // namespace come::viewer

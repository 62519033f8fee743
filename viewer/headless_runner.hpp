#pragma once
// Headless mode: scripted UI actions (JSON), screenshots (glReadPixels -> PNG) and the
// frame-time benchmark. Scripts call App's actions, the same ones the panels call.
#include <string>

#include "app.hpp"

struct GLFWwindow;

namespace come::viewer {

// Renders the frame (two passes so that ImGui's layout has settled) and writes it as PNG.
void saveScreenshot(App& app, GLFWwindow* window, const std::string& path);

// Runs FILE.json: a list of actions, e.g.
//   [{"action": "load_clip", "path": "a.npy"}, {"action": "scrub", "frame": 40},
//    {"action": "trajectory", "points": [[0, 0], [1, 2]]}, {"action": "screenshot", "path":
//    "o.png"}]
// Every action and field is checked; errors name the file, the action's index and the field.
void runScript(App& app, GLFWwindow* window, const std::string& path);

struct BenchmarkResult {
    int frames = 0;
    double meanMs = 0, medianMs = 0, p95Ms = 0, maxMs = 0;
    bool generating = false;  // a generation Job ran during the measured frames
};
// Draws `frames` frames (playback running), timing draw + UI per frame (App::frame).
BenchmarkResult runBenchmark(App& app, GLFWwindow* window, int frames);

}  // namespace come::viewer

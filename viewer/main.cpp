// come-viewer: the window loop (Dear ImGui's example_glfw_opengl3 recipe); everything else lives
// in App (state, actions, panels) and the headless runner (scripts, screenshots, benchmark).
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app.hpp"
#include "headless_runner.hpp"
#include "options.hpp"
#include "window_context.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace {

int run(const come::viewer::ViewerOptions& options) {
    using namespace come::viewer;
    const bool offscreen = options.headless || options.benchmarkFrames > 0;
    WindowContext context(options.width, options.height, "come-viewer", !offscreen);
    App app(context.window(), options.app);
    if (!options.prompt.empty()) {
        app.setPrompt(options.prompt);
        app.generate();
        // Headless shots wait for the clip; the benchmark measures while it generates.
        if (options.headless) app.waitForGeneration();
    }
    // The benchmark measures drawing while a generation runs whenever a model is loaded.
    if (options.prompt.empty() && options.benchmarkFrames > 0 && app.generation().hasModel())
        app.generate();
    if (options.frame) {
        app.setFrame(*options.frame);
        app.frameCurrentTake();
    }
    if (options.benchmarkFrames > 0) {
        const BenchmarkResult r = runBenchmark(app, context.window(), options.benchmarkFrames);
        std::printf(
            "benchmark: %d frames at %dx%d on %s%s: draw+UI mean %.2f ms, median %.2f ms, "
            "p95 %.2f ms, max %.2f ms\n",
            r.frames, options.width, options.height, context.rendererName().c_str(),
            r.generating ? " (generation running)" : "", r.meanMs, r.medianMs, r.p95Ms, r.maxMs);
        return 0;
    }
    if (options.headless) {
        app.setPlaying(false);
        if (!options.script.empty()) runScript(app, context.window(), options.script);
        if (!options.screenshot.empty()) saveScreenshot(app, context.window(), options.screenshot);
        return 0;
    }
    auto last = std::chrono::steady_clock::now();
    while (!glfwWindowShouldClose(context.window())) {
        glfwPollEvents();
        const auto now = std::chrono::steady_clock::now();
        const float dt = std::chrono::duration<float>(now - last).count();
        last = now;
        app.frame(dt);
        glfwSwapBuffers(context.window());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const auto options =
            come::viewer::parseViewerOptions(std::vector<std::string>(argv + 1, argv + argc));
        if (options.help) {
            std::fputs(come::viewer::viewerUsage(), stdout);
            return 0;
        }
        return run(options);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "come-viewer: %s\n", e.what());
        return 1;
    }
}

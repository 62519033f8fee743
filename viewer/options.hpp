#pragma once
// come-viewer's command line.
#include <optional>
#include <string>
#include <vector>

#include "app.hpp"

namespace come::viewer {

struct ViewerOptions {
    AppOptions app;
    bool headless = false;
    std::string prompt;  // --prompt: generate (needs --model), then shoot
    std::optional<int> frame;
    std::string screenshot;  // --screenshot OUT.png
    std::string script;      // --script FILE.json
    int benchmarkFrames = 0;
    int width = 1280, height = 720;
    bool help = false;
};

// Throws std::runtime_error naming the bad option.
ViewerOptions parseViewerOptions(const std::vector<std::string>& args);
const char* viewerUsage();

}  // namespace come::viewer

#include "options.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "runtime/compute_device.hpp"

namespace come::viewer {
namespace {

int parseInt(const std::string& option, const std::string& text, int lo, int hi) {
    size_t used = 0;
    int value = 0;
    try {
        value = std::stoi(text, &used);
    } catch (...) {
        used = 0;
    }
    if (used != text.size() || text.empty() || value < lo || value > hi)
        throw std::runtime_error(option + ": expected an integer in " + std::to_string(lo) + ".." +
                                 std::to_string(hi) + ", got '" + text + "'");
    return value;
}

}  // namespace

const char* viewerUsage() {
    return "usage: come-viewer [--clip FILE] [--data DIR [--split NAME]] [--model DIR | "
           "--no-model]\n"
           "                   [--character FILE|builtin:mannequin [--joint-map MAP.json]]\n"
           "                   [--device auto|cpu|cuda|cuda:N] [--precision float32|float16|"
           "bfloat16]\n"
           "                   [--size WxH]\n"
           "       (--clip: HumanML3D .npy, or an exported .bvh / .glb / .gltf / .fbx to preview)\n"
           "       come-viewer --headless (--clip FILE.npy | --prompt TEXT --model DIR)\n"
           "                   [--frame N] --screenshot OUT.png\n"
           "       come-viewer --headless --script FILE.json [--clip ...] [--model DIR]\n"
           "       come-viewer --benchmark-frames N [--clip FILE.npy] [--model DIR [--prompt "
           "TEXT]]\n";
}

ViewerOptions parseViewerOptions(const std::vector<std::string>& args) {
    ViewerOptions o;
    bool noModel = false;  // --no-model: start without the embedded default model
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        const auto value = [&]() -> const std::string& {
            if (i + 1 >= args.size()) throw std::runtime_error(a + ": missing value");
            return args[++i];
        };
        if (a == "--help" || a == "-h")
            o.help = true;
        else if (a == "--headless")
            o.headless = true;
        else if (a == "--clip")
            o.app.clip = value();
        else if (a == "--data")
            o.app.data = value();
        else if (a == "--split")
            o.app.split = value();
        else if (a == "--model")
            o.app.model = value();
        else if (a == "--no-model")
            noModel = true;
        else if (a == "--device")
            o.app.compute.device = value();
        else if (a == "--precision")
            o.app.compute.precision = value();
        else if (a == "--character")
            o.app.character = value();
        else if (a == "--joint-map")
            o.app.jointMap = value();
        else if (a == "--prompt")
            o.prompt = value();
        else if (a == "--frame")
            o.frame = parseInt(a, value(), 0, 1'000'000);
        else if (a == "--screenshot")
            o.screenshot = value();
        else if (a == "--script")
            o.script = value();
        else if (a == "--benchmark-frames")
            o.benchmarkFrames = parseInt(a, value(), 1, 1'000'000);
        else if (a == "--size") {
            const std::string& s = value();
            const auto x = s.find('x');
            if (x == std::string::npos)
                throw std::runtime_error("--size: expected WxH, got '" + s + "'");
            o.width = parseInt(a, s.substr(0, x), 64, 8192);
            o.height = parseInt(a, s.substr(x + 1), 64, 8192);
        } else
            throw std::runtime_error("unknown option '" + a + "'");
    }
    // Without --model the embedded default model is loaded ($COME_MODEL_DIR overrides its place).
    if (o.app.model.empty() && !noModel) {
        const char* env = std::getenv("COME_MODEL_DIR");
        const std::string dir = env && *env ? env : COME_DEFAULT_MODEL_DIR;
        if (std::filesystem::exists(std::filesystem::path(dir) / "model.json")) o.app.model = dir;
    }
    resolveCompute(o.app.compute);  // an unknown or unavailable device fails here, named
    if (!o.prompt.empty() && o.app.model.empty() && o.benchmarkFrames == 0)
        throw std::runtime_error("--prompt needs --model DIR");
    if (o.headless && o.screenshot.empty() && o.script.empty())
        throw std::runtime_error("--headless needs --screenshot OUT.png or --script FILE.json");
    return o;
}

}  // namespace come::viewer

#include "come/composition_options.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "come/skeleton/npy.hpp"
#include "come/skeleton/trajectory.hpp"
#include "runtime/timeline_file.hpp"

namespace come::cli {

namespace {

std::string onePrompt(const std::vector<std::string>& prompts, const std::string& mode) {
    if (prompts.size() != 1)
        throw UsageError(mode + " takes exactly one --prompt (got " +
                         std::to_string(prompts.size()) + ")");
    return prompts[0];
}

float secondsOption(const Args& args, const std::string& mode) {
    if (!args.has("seconds")) throw UsageError(mode + " needs --seconds (the length to make)");
    return static_cast<float>(args.number("seconds"));
}

// "START:END" in seconds -> frames of `clip`.
std::pair<int, int> spanFrames(const std::string& text, const FeatureClip& clip) {
    const size_t colon = text.find(':');
    const auto parse = [&](const std::string& part) {
        size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != part.size() || !std::isfinite(v) || v < 0.0)
            throw UsageError("--span must be START:END in seconds (got '" + text + "')");
        return static_cast<int>(std::lround(v * kFps));
    };
    if (colon == std::string::npos) throw UsageError("--span must be START:END in seconds");
    const int start = parse(text.substr(0, colon)), end = parse(text.substr(colon + 1));
    if (end <= start || end > clip.frames) {
        char length[64];
        std::snprintf(length, sizeof length, "%d frames, %.2f s", clip.frames, clip.frames / kFps);
        throw UsageError("--span " + text + " is not inside the clip (" + length + ")");
    }
    return {start, end};
}

}  // namespace

const std::vector<std::string>& compositionOptionNames() {
    static const std::vector<std::string> names = {"timeline", "extend", "from",
                                                   "to",       "redo",   "span"};
    return names;
}

std::optional<CompositionRequest> compositionRequest(const Args& args,
                                                     const std::vector<std::string>& prompts) {
    int modes = 0;
    for (const char* mode : {"timeline", "extend", "from", "redo"}) modes += args.has(mode);
    if (modes == 0) {
        for (const char* stray : {"to", "span"})
            if (args.has(stray))
                throw UsageError(std::string("--") + stray + " belongs to " +
                                 (std::string(stray) == "to" ? "--from" : "--redo"));
        return std::nullopt;
    }
    if (modes > 1) throw UsageError("--timeline, --extend, --from and --redo exclude each other");
    if (args.has("samples")) throw UsageError("--samples does not apply to a composition");
    for (const char* control : {"control-scale", "fit-trajectory"})
        if (args.has(control))
            throw UsageError(std::string("--") + control +
                             " does not apply to a composition (its trajectory is met by the "
                             "root path fit alone)");
    if (args.has("trajectory") && !args.has("timeline"))
        throw UsageError("--trajectory applies to --timeline, not to kept frames");
    CompositionRequest request;
    try {
        if (auto file = args.optional("timeline")) {
            if (!prompts.empty()) throw UsageError("--timeline takes its prompts from the file");
            if (args.has("seconds"))
                throw UsageError("--timeline takes its length from the file, not --seconds");
            request = timelineRequest(readTimeline(*file));
            if (auto path = args.optional("trajectory")) {
                // Parsed for the timeline's length: keyframes past its end are named errors.
                const TrajectoryConstraint c = readTrajectory(*path, request.frames);
                PelvisTrajectory trajectory;
                for (int f = 0; f < c.frames; ++f) {
                    trajectory.positions.emplace_back(
                        c.xyz[3 * size_t(f)], c.xyz[3 * size_t(f) + 1], c.xyz[3 * size_t(f) + 2]);
                    trajectory.mask.push_back(c.mask[size_t(f)] ? kTrajectoryExact : 0);
                }
                request.trajectory = std::move(trajectory);
            }
        } else if (auto clip = args.optional("extend")) {
            request = continuationRequest(readFeatureClip(*clip), onePrompt(prompts, "--extend"),
                                          secondsOption(args, "--extend"));
        } else if (auto first = args.optional("from")) {
            if (!args.has("to")) throw UsageError("--from needs --to (the clip to end in)");
            request = inbetweenRequest(readFeatureClip(*first), readFeatureClip(args.str("to")),
                                       onePrompt(prompts, "--from"), secondsOption(args, "--from"));
        } else {
            const FeatureClip clip = readFeatureClip(args.str("redo"));
            if (!args.has("span")) throw UsageError("--redo needs --span START:END (seconds)");
            if (args.has("seconds")) throw UsageError("--redo takes its length from --span");
            const auto [start, end] = spanFrames(args.str("span"), clip);
            request = spanRequest(clip, start, end, onePrompt(prompts, "--redo"));
        }
        validateComposition(request);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    return request;
}

}  // namespace come::cli

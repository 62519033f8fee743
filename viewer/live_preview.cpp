#include "live_preview.hpp"

#include <sstream>

namespace come::viewer {

GenerationRequest LivePreview::previewOf(GenerationRequest request) const {
    request.steps = steps;
    request.sampler = sampler;
    request.samplesPerPrompt = 1;
    return request;
}

std::string LivePreview::update(GenerationSession& session, const GenerationRequest& request) {
    if (!enabled || !session.hasModel() || session.reloading()) return {};
    const GenerationRequest preview = previewOf(request);
    const std::string key = requestKey(preview);
    if (key == key_) return {};
    if (session.running()) {
        if (running_) session.cancel();  // it ends at its next step; the new one starts then
        return {};
    }
    key_ = key;  // also when it cannot start: a bad setting is reported once, not every frame
    try {
        session.start(preview);
        running_ = true;
        return {};
    } catch (const std::exception& e) {
        return std::string("live: ") + e.what();
    }
}

bool LivePreview::jobEnded(bool cancelled) {
    const bool preview = running_;
    running_ = false;
    if (!preview) return false;
    if (cancelled) {
        ++cancelled_;
        key_.clear();
    } else {
        ++shown_;
    }
    return true;
}

std::string requestKey(const GenerationRequest& r) {
    std::ostringstream key;
    key.precision(9);
    for (const std::string& p : r.prompts) key << p.size() << ':' << p << '|';
    key << r.seconds << '|' << r.cfgScale << '|' << r.steps << '|' << int(r.sampler) << '|'
        << r.seed << '|' << r.samplesPerPrompt << '|' << r.controlScale << '|' << r.fitTrajectory
        << '|' << r.guidance << '|' << r.pinFeet << '|' << int(r.headingChoice) << '|' << r.heading
        << '|';
    if (r.trajectory) {
        key << "path" << r.trajectory->positions.size() << ':';
        for (size_t i = 0; i < r.trajectory->positions.size(); ++i) {
            const glm::vec3& p = r.trajectory->positions[i];
            key << p.x << ',' << p.y << ',' << p.z << ','
                << int(i < r.trajectory->mask.size() ? r.trajectory->mask[i] : 0) << ';';
        }
    }
    key << "targets" << r.targets.size() << ':';
    for (const JointTarget& t : r.targets)
        key << t.frame << ',' << t.joint << ',' << t.position.x << ',' << t.position.y << ','
            << t.position.z << ',' << t.weight << ',' << t.horizontal << ',' << int(t.space) << ';';
    return key.str();
}

}  // namespace come::viewer

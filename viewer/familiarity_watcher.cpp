#include "familiarity_watcher.hpp"

#include <chrono>

namespace come::viewer {

void FamiliarityWatcher::request(std::shared_ptr<const Generator> generator,
                                 const std::string& prompt) {
    pending_ = Ask{std::move(generator), prompt};
    poll();
}

void FamiliarityWatcher::poll() {
    if (running_.valid()) {
        if (running_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
        try {
            shown_ = running_.get();
        } catch (const std::exception&) {
            shown_ = {};  // an over-long prompt: the prompt box reports it
        }
        shownPrompt_ = runningPrompt_;
    }
    if (!pending_) return;
    Ask ask = std::move(*pending_);
    pending_.reset();
    if (!ask.generator) {
        shown_ = {};
        shownPrompt_ = ask.prompt;
        return;
    }
    runningPrompt_ = ask.prompt;
    running_ = std::async(std::launch::async, [ask = std::move(ask)] {
        return ask.generator->familiarity(ask.prompt, 3);
    });
}

}  // namespace come::viewer

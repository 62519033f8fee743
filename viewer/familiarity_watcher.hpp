#pragma once
// The prompt box's "what the model knows of this prompt", computed off the UI thread: typing
// asks for the latest prompt, one lookup runs at a time, and a lookup whose prompt has changed
// meanwhile is followed by one for the newest, so the viewer never waits on the text encoder.
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "runtime/generator.hpp"

namespace come::viewer {

class FamiliarityWatcher {
  public:
    // Asks for `prompt` on `generator` (null: nothing to show).
    void request(std::shared_ptr<const Generator> generator, const std::string& prompt);
    // Called once a frame: takes a finished lookup and starts the pending one.
    void poll();
    // The last finished lookup, for `shownPrompt()`; empty before the first.
    const PromptFamiliarity& shown() const { return shown_; }
    const std::string& shownPrompt() const { return shownPrompt_; }
    // Whether the shown result is for the prompt last asked for.
    bool current() const { return !running_.valid() && !pending_; }

  private:
    struct Ask {
        std::shared_ptr<const Generator> generator;
        std::string prompt;
    };
    std::optional<Ask> pending_;
    std::future<PromptFamiliarity> running_;
    std::string runningPrompt_;
    PromptFamiliarity shown_;
    std::string shownPrompt_;
};

}  // namespace come::viewer

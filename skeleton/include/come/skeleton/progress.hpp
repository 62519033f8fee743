#pragma once
// A one-line progress bar with rate and ETA for long work (import, training, evaluation),
// redrawn at most a few times a second on stderr.
#include <chrono>
#include <cstdint>
#include <string>

namespace come {

class ProgressBar {
public:
    ProgressBar(std::string label, int64_t total);
    // `done` items finished so far; `extra` is appended (running loss, current file, ...).
    void update(int64_t done, const std::string& extra = "");
    void finish(const std::string& extra = "");
    double elapsedSeconds() const;

private:
    void draw(int64_t done, const std::string& extra, bool final);
    std::string label_;
    int64_t total_;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point lastDraw_;
    bool tty_;
};

std::string formatDuration(double seconds);  // "1h02m", "3m05s", "12.3s"

}  // namespace come

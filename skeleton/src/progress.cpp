#include "come/skeleton/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace come {

ProgressBar::ProgressBar(std::string label, int64_t total)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_ - std::chrono::seconds(10)),
      tty_(::isatty(STDERR_FILENO) != 0) {}

double ProgressBar::elapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::update(int64_t done, const std::string& extra) {
    const auto now = std::chrono::steady_clock::now();
    // Not a terminal (logs, CI): a line every 5 s instead of redraws.
    const auto interval = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
    if (now - lastDraw_ < interval) return;
    lastDraw_ = now;
    draw(done, extra, false);
}

void ProgressBar::finish(const std::string& extra) { draw(total_, extra, true); }

void ProgressBar::draw(int64_t done, const std::string& extra, bool final) {
    const double elapsed = elapsedSeconds();
    const double fraction = static_cast<double>(done) / static_cast<double>(total_);
    const double eta = done > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    constexpr int kWidth = 24;
    const int filled = static_cast<int>(fraction * kWidth + 0.5);
    std::string bar(static_cast<size_t>(filled < 0 ? 0 : filled > kWidth ? kWidth : filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%s%s [%s] %lld/%lld %5.1f%% %s %s %s%s", tty_ ? "\r\033[K" : "",
                 label_.c_str(), bar.c_str(), static_cast<long long>(done),
                 static_cast<long long>(total_), 100.0 * fraction,
                 final ? "took" : "ETA", formatDuration(final ? elapsed : eta).c_str(),
                 extra.c_str(), (final || !tty_) ? "\n" : "");
    std::fflush(stderr);
}

std::string formatDuration(double seconds) {
    char buf[32];
    if (seconds < 60.0) {
        std::snprintf(buf, sizeof buf, "%.1fs", seconds);
    } else if (seconds < 3600.0) {
        std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(seconds) / 60,
                      static_cast<int>(seconds) % 60);
    } else {
        std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(seconds) / 3600,
                      (static_cast<int>(seconds) / 60) % 60);
    }
    return buf;
}

}  // namespace come

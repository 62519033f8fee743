// Exports killed mid-write: `come export` writing a large BVH or GLB is SIGKILLed again and again,
// at random moments of its run and right after its temporary file appears. After every kill the
// target is absent, still the previous file byte for byte, or the complete new file (read back by
// the project's own readers); the only leftover is the killed process's temporary file, named
// ".<target>.tmp-<pid>-..." by writeFileAtomically (no process is left to remove it).
#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "come/skeleton/bvh.hpp"
#include "come/skeleton/character_gltf.hpp"
#include "come/skeleton/npy.hpp"
#include "come/skeleton/resample.hpp"
#include "support/child_process.hpp"
#include "support/shared_dir.hpp"

namespace fs = std::filesystem;

namespace {

constexpr const char* kClip = "data/humanml3d-reference/new_joint_vecs/012314.npy";
// 170 frames x 30 at 60 fps: 15,300 frames, an 11 MB BVH or a 6 MB GLB (a write of tens of ms).
constexpr int kRepeats = 30;
constexpr int kKillsPerFormat = 12;

std::string comeBinary() {
    const char* dir = std::getenv("COME_BIN_DIR");
    const fs::path bin = (dir && *dir) ? fs::path(dir) : come::test::binaryDir() / "bin";
    return (bin / "come").string();
}

std::string readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Events in a folder (inotify): a file created (the temporary) or renamed into it (the
// target), so that kills can be aimed inside the write.
class FolderEvents {
  public:
    explicit FolderEvents(const fs::path& dir) : fd_(::inotify_init1(IN_NONBLOCK | IN_CLOEXEC)) {
        if (fd_ >= 0) ::inotify_add_watch(fd_, dir.c_str(), IN_CREATE | IN_MOVED_TO);
    }
    ~FolderEvents() {
        if (fd_ >= 0) ::close(fd_);
    }
    bool ok() const { return fd_ >= 0; }
    void drain() { (void)next(0, 0); }
    // Waits for an event in `mask`; false on timeout. Events of other kinds are dropped.
    bool wait(uint32_t mask, int timeoutMs) { return next(mask, timeoutMs); }

  private:
    bool next(uint32_t mask, int timeoutMs) {
        const auto deadline =
            std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
        for (;;) {
            alignas(inotify_event) char buffer[4096];
            const ssize_t n = ::read(fd_, buffer, sizeof buffer);
            for (ssize_t at = 0; at < n;) {
                const auto* e = reinterpret_cast<const inotify_event*>(buffer + at);
                if (e->mask & mask) return true;  // later events in the buffer are dropped
                at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
            }
            if (n > 0) continue;
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                deadline - std::chrono::steady_clock::now());
            if (left.count() <= 0) return false;
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
        }
    }
    int fd_;
};

struct ExportRun {
    int status = 0;
    double seconds = 0.0;
    double writeSeconds = -1.0;  // from the temporary file's creation to its rename
};

class ExportKill : public ::testing::TestWithParam<const char*> {
  protected:
    void SetUp() override {
        if (!fs::exists(comeBinary())) FAIL() << comeBinary() << " not built";
    }

    std::vector<std::string> exportArgs(const fs::path& in, const fs::path& out) const {
        return {comeBinary(), "export", "--in", in.string(), "--out", out.string(), "--fps", "60"};
    }

    ExportRun runToEnd(const std::vector<std::string>& args, FolderEvents& events) {
        events.drain();
        ExportRun r;
        const auto start = std::chrono::steady_clock::now();
        auto child = come::test::spawnChild(args);
        EXPECT_GT(child.pid, 0);
        if (events.wait(IN_CREATE, 60000)) {
            const auto created = std::chrono::steady_clock::now();
            if (events.wait(IN_MOVED_TO, 60000))
                r.writeSeconds =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - created)
                        .count();
        }
        r.status = come::test::waitChild(child, 120000);
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return r;
    }
};

// Everything in `dir` other than `target`: only temporary files of process `pid` are allowed.
std::vector<std::string> unexpectedLeftovers(const fs::path& dir, const fs::path& target, pid_t pid,
                                             int* temporaries) {
    const std::string prefix =
        "." + target.filename().string() + ".tmp-" + std::to_string(pid) + "-";
    std::vector<std::string> unexpected;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (e.path() == target) continue;
        if (name.rfind(prefix, 0) == 0) {
            ++*temporaries;
            fs::remove(e.path());
            continue;
        }
        unexpected.push_back(name);
    }
    return unexpected;
}

// The project's readers accept the file and see the frames it should hold.
void expectReadable(const fs::path& path, bool bvh, int frames) {
    if (bvh) {
        come::BvhClip clip;
        ASSERT_NO_THROW(clip = come::readBvh(path)) << path;
        EXPECT_EQ(clip.frames, frames);
    } else {
        come::GltfAnimated g;
        ASSERT_NO_THROW(g = come::loadAnimatedGltf(path.string(), 60.0f)) << path;
        EXPECT_EQ(g.animation.frames, frames);
    }
}

}  // namespace

TEST_P(ExportKill, SigkillLeavesNoPartialTarget) {
    COME_REQUIRE_SHARED(clip, kClip);
    const std::string ext = GetParam();
    const bool bvh = ext == "bvh";
    const auto dir = come::test::scratchDir("export_kill");
    const fs::path inputs = dir / "in", outputs = dir / "out";
    fs::create_directories(inputs);
    fs::create_directories(outputs);
    FolderEvents events(outputs);
    ASSERT_TRUE(events.ok()) << "inotify";

    // A long input: the reference clip repeated (its features are per-frame velocities and local
    // positions, so the repeats join into one continuous motion).
    const come::NpyArray short_ = come::readNpy(clip);
    std::vector<float> tiled;
    for (int r = 0; r < kRepeats; ++r)
        tiled.insert(tiled.end(), short_.data.begin(), short_.data.end());
    const int64_t inFrames = short_.shape[0] * kRepeats;
    come::writeNpy(inputs / "long.npy", {inFrames, short_.shape[1]}, tiled.data());
    const int newFrames = come::resampledFrameCount(static_cast<int>(inFrames), 20, 60);
    const int oldFrames = come::resampledFrameCount(static_cast<int>(short_.shape[0]), 20, 60);

    // Uninterrupted runs: the previous content (the short clip) and the new one (the long clip).
    const fs::path target = outputs / ("clip." + ext);
    ExportRun old = runToEnd(exportArgs(clip, target), events);
    ASSERT_TRUE(come::test::exitedCleanly(old.status));
    const std::string oldBytes = readBytes(target);
    expectReadable(target, bvh, oldFrames);
    fs::remove(target);
    ExportRun clean = runToEnd(exportArgs(inputs / "long.npy", target), events);
    ASSERT_TRUE(come::test::exitedCleanly(clean.status));
    ASSERT_GT(clean.writeSeconds, 0.0) << "no temporary file renamed over the target";
    const std::string newBytes = readBytes(target);
    expectReadable(target, bvh, newFrames);
    int temporaries = 0;
    EXPECT_TRUE(unexpectedLeftovers(outputs, target, 0, &temporaries).empty());
    EXPECT_EQ(temporaries, 0);

    std::mt19937 rng(bvh ? 1 : 2);
    int kills = 0, absent = 0, kept = 0, replaced = 0, midWrite = 0;
    // One export killed: `aimed` kills come `delay` seconds after the temporary file appears,
    // the others `delay` seconds after the start. Every outcome must be a complete file.
    const auto killOnce = [&](int i, bool hadOld, bool aimed, double delay) {
        fs::remove(target);
        if (hadOld) std::ofstream(target, std::ios::binary) << oldBytes;
        events.drain();
        auto child = come::test::spawnChild(exportArgs(inputs / "long.npy", target));
        ASSERT_GT(child.pid, 0);
        if (aimed) {
            ASSERT_TRUE(events.wait(IN_CREATE, 60000)) << "no temporary file appeared";
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(delay));
        ::kill(child.pid, SIGKILL);
        const int status = come::test::waitChild(child, 60000);
        kills += WIFSIGNALED(status) ? 1 : 0;

        int left = 0;
        const auto unexpected = unexpectedLeftovers(outputs, target, child.pid, &left);
        EXPECT_TRUE(unexpected.empty()) << "unexpected file " << unexpected.front();
        midWrite += left > 0 ? 1 : 0;
        if (!fs::exists(target)) {
            EXPECT_FALSE(hadOld) << "kill " << i << ": the previous file vanished";
            ++absent;
            return;
        }
        const std::string now = readBytes(target);
        if (hadOld && now == oldBytes) {
            ++kept;
            expectReadable(target, bvh, oldFrames);
        } else {
            EXPECT_EQ(now.size(), newBytes.size()) << "kill " << i << ": a partial file";
            EXPECT_TRUE(now == newBytes) << "kill " << i << ": neither the old nor the new file";
            ++replaced;
            expectReadable(target, bvh, newFrames);
        }
    };
    // Half the kills anywhere in the run, half inside the write: after the temporary file
    // appears, within 1.5 times the write's duration on the uninterrupted run.
    for (int i = 0; i < kKillsPerFormat; ++i) {
        const bool aimed = i % 4 >= 2;
        const double delay = std::uniform_real_distribution<double>(
            0.0, aimed ? 1.5 * clean.writeSeconds : clean.seconds)(rng);
        killOnce(i, i % 2 == 0, aimed, delay);
    }
    // The write takes milliseconds, so on a busy machine the aimed kills can all come after the
    // rename; more kills right as the temporary file appears until one lands inside the write.
    for (int i = kKillsPerFormat; midWrite == 0 && i < 4 * kKillsPerFormat; ++i)
        killOnce(i, i % 2 == 0, true, 0.0);
    std::printf(
        "[ kill %s ] %d kills (run %.2f s, write %.0f ms): %d absent, %d kept the previous file, "
        "%d complete new files, %d left a temporary\n",
        ext.c_str(), kills, clean.seconds, clean.writeSeconds * 1000, absent, kept, replaced,
        midWrite);
    EXPECT_GE(kills, kKillsPerFormat / 2);
    EXPECT_GE(midWrite, 1) << "no kill of " << kills << " landed inside a write";
}

INSTANTIATE_TEST_SUITE_P(Formats, ExportKill, ::testing::Values("bvh", "glb"));

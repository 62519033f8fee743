#include "eval/mpjpe.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace come::eval {
namespace {

double millimetres(const glm::vec3& d) {
    return 1000.0 * std::sqrt(static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y +
                              static_cast<double>(d.z) * d.z);
}

}  // namespace

void MpjpeAccumulator::add(const JointClip& a, const JointClip& b) {
    if (a.frames != b.frames || a.positions.size() != b.positions.size() ||
        a.positions.size() != static_cast<size_t>(a.frames) * kNumJoints)
        throw std::invalid_argument("mpjpe: clips of " + std::to_string(a.frames) + " and " +
                                    std::to_string(b.frames) + " frames");
    for (int f = 0; f < a.frames; ++f) {
        const glm::vec3 rootA = a.at(f, 0), rootB = b.at(f, 0);
        sumPelvisMm += millimetres(rootA - rootB);
        for (int j = 0; j < kNumJoints; ++j) {
            sumGlobalMm += millimetres(a.at(f, j) - b.at(f, j));
            sumRootAlignedMm += millimetres((a.at(f, j) - rootA) - (b.at(f, j) - rootB));
        }
    }
    count += static_cast<long long>(a.positions.size());
    frames += a.frames;
}

double MpjpeAccumulator::rootAlignedMean() const {
    if (count == 0) throw std::invalid_argument("mpjpe: no joint positions");
    return sumRootAlignedMm / static_cast<double>(count);
}

double MpjpeAccumulator::globalMean() const {
    if (count == 0) throw std::invalid_argument("mpjpe: no joint positions");
    return sumGlobalMm / static_cast<double>(count);
}

double MpjpeAccumulator::pelvisMean() const {
    if (frames == 0) throw std::invalid_argument("mpjpe: no joint positions");
    return sumPelvisMm / static_cast<double>(frames);
}

double mpjpeMillimetres(const JointClip& a, const JointClip& b) {
    MpjpeAccumulator acc;
    acc.add(a, b);
    return acc.rootAlignedMean();
}

double globalMpjpeMillimetres(const JointClip& a, const JointClip& b) {
    MpjpeAccumulator acc;
    acc.add(a, b);
    return acc.globalMean();
}

}  // namespace come::eval

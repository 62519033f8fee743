#include "eval/mpjpe.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace come::eval {

void MpjpeAccumulator::add(const JointClip& a, const JointClip& b) {
    if (a.frames != b.frames || a.positions.size() != b.positions.size())
        throw std::invalid_argument("mpjpe: clips of " + std::to_string(a.frames) + " and " +
                                    std::to_string(b.frames) + " frames");
    for (size_t i = 0; i < a.positions.size(); ++i) {
        const glm::vec3 d = a.positions[i] - b.positions[i];
        sumMm +=
            1000.0 * std::sqrt(static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y +
                               static_cast<double>(d.z) * d.z);
    }
    count += static_cast<long long>(a.positions.size());
}

double MpjpeAccumulator::mean() const {
    if (count == 0) throw std::invalid_argument("mpjpe: no joint positions");
    return sumMm / static_cast<double>(count);
}

double mpjpeMillimetres(const JointClip& a, const JointClip& b) {
    MpjpeAccumulator acc;
    acc.add(a, b);
    return acc.mean();
}

}  // namespace come::eval

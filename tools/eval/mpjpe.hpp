#pragma once
// Mean per-joint position error between two joint sequences of the same shape, in millimetres
// (inputs in metres): the mean Euclidean distance over frames and joints.
#include <vector>

#include "come/skeleton/humanml3d.hpp"

namespace come::eval {

double mpjpeMillimetres(const JointClip& a, const JointClip& b);

// Sums for averaging over many clips: total distance (mm) and the number of joint positions.
struct MpjpeAccumulator {
    double sumMm = 0.0;
    long long count = 0;
    void add(const JointClip& a, const JointClip& b);
    double mean() const;
};

}  // namespace come::eval

#pragma once
// Mean per-joint position error between two joint sequences of the same shape, in millimetres
// (inputs in metres): the mean Euclidean distance over frames and joints. Two variants:
// - root-aligned (the tokenizer protocol of MoMask and its successors, which the paper's 8.8 mm
//   follows): each frame's joints are taken relative to that frame's pelvis (joint 0), so it
//   measures the pose;
// - global: raw world positions, so the drift of the integrated root trajectory adds in.
// The accumulator also keeps the pelvis path error alone (joint 0, world positions): what
// trajectory control sees of a decoder's drift.
#include <vector>

#include "come/skeleton/humanml3d.hpp"

namespace come::eval {

double mpjpeMillimetres(const JointClip& a, const JointClip& b);        // root-aligned
double globalMpjpeMillimetres(const JointClip& a, const JointClip& b);  // world positions

// Sums for averaging over many clips: total distances (mm) and the number of joint positions.
struct MpjpeAccumulator {
    double sumRootAlignedMm = 0.0;
    double sumGlobalMm = 0.0;
    double sumPelvisMm = 0.0;
    long long count = 0;
    long long frames = 0;
    void add(const JointClip& a, const JointClip& b);
    double rootAlignedMean() const;
    double globalMean() const;
    double pelvisMean() const;  // mean over frames of the pelvis distance
};

}  // namespace come::eval

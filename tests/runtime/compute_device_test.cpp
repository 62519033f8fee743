// Device and precision: names parsed the one way every front end uses, unavailable devices
// refused with a reason, and a request giving the same clip wherever it runs (to rounding).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include <glm/geometric.hpp>

#include "runtime/compute_device.hpp"
#include "runtime/generator.hpp"
#include "runtime/model_directory.hpp"
#include "runtime/random_model.hpp"

namespace come {
namespace {

namespace fs = std::filesystem;

template <typename Exception, typename Fn>
std::string messageOf(Fn&& fn) {
    try {
        fn();
    } catch (const Exception& e) {
        return e.what();
    }
    ADD_FAILURE() << "no exception";
    return {};
}

TEST(ComputeDevice, NamesParse) {
    EXPECT_TRUE(resolveDevice("cpu").is_cpu());
    EXPECT_EQ(resolveDevice("auto").is_cuda(), cudaAvailable());
    EXPECT_EQ(resolveDevice("").is_cuda(), cudaAvailable());
    EXPECT_EQ(parsePrecision("float32"), torch::kFloat32);
    EXPECT_EQ(parsePrecision("float16"), torch::kFloat16);
    EXPECT_EQ(parsePrecision("bfloat16"), torch::kBFloat16);
    EXPECT_EQ(deviceName(torch::kCPU), "cpu");
    EXPECT_EQ(deviceName(torch::Device(torch::kCUDA, 2)), "cuda:2");
    EXPECT_EQ(precisionName(torch::kBFloat16), "bfloat16");
    const auto devices = selectableDevices();
    ASSERT_GE(devices.size(), 2u);
    EXPECT_EQ(devices[0], "auto");
    EXPECT_EQ(devices[1], "cpu");
    EXPECT_EQ(static_cast<int>(devices.size()) - 2, cudaDeviceCount());
}

TEST(ComputeDevice, UnknownNamesAreRefusedNamingTheOption) {
    for (const char* bad :
         {"gpu", "CPU", "cuda:", "cuda:-1", "cuda:1x", "cuda:0:0", "cuda:12345", "mps", " cpu"}) {
        const std::string message =
            messageOf<std::invalid_argument>([&] { resolveDevice(bad, "--device"); });
        EXPECT_NE(message.find("--device"), std::string::npos) << bad << ": " << message;
        EXPECT_NE(message.find("unknown device"), std::string::npos) << bad << ": " << message;
        EXPECT_NE(message.find(kDeviceNames), std::string::npos) << message;
    }
    const std::string message =
        messageOf<std::invalid_argument>([] { parsePrecision("fp16", "params.precision"); });
    EXPECT_NE(message.find("params.precision"), std::string::npos) << message;
    EXPECT_NE(message.find(kPrecisionNames), std::string::npos) << message;
}

TEST(ComputeDevice, UnavailableDevicesSayWhy) {
    // Past the last GPU (or any GPU where there is none): the reason, not a LibTorch crash.
    const std::string message =
        messageOf<DeviceUnavailable>([] { resolveDevice("cuda:99", "device"); });
    EXPECT_NE(message.find("cuda:99"), std::string::npos) << message;
    if (!cudaAvailable()) {
        EXPECT_NE(message.find(cudaAbsence()), std::string::npos) << message;
        EXPECT_THROW(resolveDevice("cuda"), DeviceUnavailable);
        EXPECT_THROW(resolveDevice("cuda:0"), DeviceUnavailable);
    }
    // float16 is for CUDA; on the CPU it is refused before anything loads.
    ComputeOptions half;
    half.device = "cpu";
    half.precision = "float16";
    const std::string halfMessage = messageOf<DeviceUnavailable>([&] { resolveCompute(half); });
    EXPECT_NE(halfMessage.find("float16 needs a CUDA device"), std::string::npos) << halfMessage;
}

class PlacedGeneration : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = new fs::path(fs::temp_directory_path() /
                            ("come-compute-device-" + std::to_string(::getpid())));
        RandomModelOptions options;
        options.seed = 11;
        writeModelDirectory(*dir_, makeRandomModel(options));
    }
    static void TearDownTestSuite() {
        fs::remove_all(*dir_);
        delete dir_;
    }

    static GenerationRequest request(bool withTrajectory) {
        GenerationRequest r;
        r.prompts = {"a person walks forward", "a person waves"};
        r.seconds = 3.0f;
        r.steps = 6;
        r.seed = 5;
        if (withTrajectory) {
            PelvisTrajectory path;
            for (int f = 0; f < 60; ++f) {
                path.positions.emplace_back(0.0f, 0.9f, 0.02f * static_cast<float>(f));
                path.mask.push_back(f % 10 == 0 ? kTrajectoryExact : 0);
            }
            r.trajectory = path;
            // The ControlNet on each placement; guidance on a random decoder is chaotic
            // (constraint_guidance_test checks it on the shipped model, on every device).
            r.guidance = 0.0f;
        }
        return r;
    }

    static std::vector<GeneratedClip> generateOn(const std::string& device,
                                                 const std::string& precision,
                                                 bool withTrajectory = false) {
        ComputeOptions compute;
        compute.device = device;
        compute.precision = precision;
        const auto generator = Generator::load(*dir_, {}, compute);
        EXPECT_EQ(generator->device(), deviceName(resolveDevice(device)));
        EXPECT_EQ(generator->precision(), precision);
        return generator->generate(request(withTrajectory));
    }

    // Largest joint distance between two sets of clips, metres.
    static double maxJointGap(const std::vector<GeneratedClip>& a,
                              const std::vector<GeneratedClip>& b) {
        EXPECT_EQ(a.size(), b.size());
        double gap = 0.0;
        for (size_t c = 0; c < a.size() && c < b.size(); ++c) {
            EXPECT_EQ(a[c].joints.frames, b[c].joints.frames);
            for (size_t i = 0; i < a[c].joints.positions.size(); ++i)
                gap = std::max(gap, static_cast<double>(glm::length(a[c].joints.positions[i] -
                                                                    b[c].joints.positions[i])));
        }
        return gap;
    }

    // The clips' extent: how far the joints are from the first frame's pelvis at most.
    static double extent(const std::vector<GeneratedClip>& clips) {
        double e = 0.0;
        for (const auto& c : clips)
            for (const auto& p : c.joints.positions)
                e = std::max(e, static_cast<double>(glm::length(p - c.joints.positions[0])));
        return e;
    }

    static fs::path* dir_;
};

fs::path* PlacedGeneration::dir_ = nullptr;

TEST_F(PlacedGeneration, TheSameRequestGivesTheSameClipOnThePlacementTwice) {
    const auto first = generateOn("cpu", "float32");
    EXPECT_EQ(maxJointGap(first, generateOn("cpu", "float32")), 0.0);
}

TEST_F(PlacedGeneration, BFloat16FollowsFloat32) {
    // bfloat16 keeps 8 bits of mantissa: the diffusion networks' outputs differ by about 0.4%,
    // and ten steps carry that into the clip; what must hold is the same motion, not the same bits.
    const auto reference = generateOn("cpu", "float32");
    const auto half = generateOn("cpu", "bfloat16");
    const double gap = maxJointGap(reference, half);
    EXPECT_GT(gap, 0.0) << "bfloat16 was not used";
    EXPECT_LT(gap, 0.1 * extent(reference)) << "extent " << extent(reference);
}

TEST_F(PlacedGeneration, TrajectoryControlRunsInBFloat16) {
    const auto reference = generateOn("cpu", "float32", true);
    const auto half = generateOn("cpu", "bfloat16", true);
    EXPECT_LT(maxJointGap(reference, half), 0.1 * extent(reference));
}

TEST_F(PlacedGeneration, CudaFollowsTheCpu) {
    if (!cudaAvailable()) GTEST_SKIP() << "no CUDA device: " << cudaAbsence();
    const auto cpu = generateOn("cpu", "float32", true);
    EXPECT_LT(maxJointGap(cpu, generateOn("cuda", "float32", true)), 1e-3);
    for (const char* half : {"float16", "bfloat16"})
        EXPECT_LT(maxJointGap(cpu, generateOn("cuda:0", half, true)), 0.1 * extent(cpu)) << half;
}

TEST_F(PlacedGeneration, ModelLoadsRefuseADeviceBeforeReadingFiles) {
    ComputeOptions compute;
    compute.device = "cuda:99";
    // Refused for the device even though the folder does not exist: nothing was read.
    EXPECT_THROW(Generator::load(*dir_ / "missing", {}, compute), DeviceUnavailable);
}

}  // namespace
}  // namespace come

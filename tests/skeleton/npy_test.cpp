// The .npy reader rejects every malformed input with a clear std::runtime_error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/npy.hpp"
#include "support/shared_dir.hpp"

namespace {

// A .npy file with the given header dict text and raw data bytes.
std::string makeNpy(const std::string& dict, const std::string& data, int major = 1) {
    std::string header = dict;
    const size_t prefix = major == 1 ? 10 : 12;
    while ((prefix + header.size() + 1) % 64 != 0) header += ' ';
    header += '\n';
    std::string out("\x93NUMPY", 6);
    out += static_cast<char>(major);
    out += '\0';
    const size_t n = header.size();
    out += static_cast<char>(n & 0xff);
    out += static_cast<char>((n >> 8) & 0xff);
    if (major != 1) out += std::string(2, '\0');
    return out + header + data;
}

template <typename T>
std::string rawBytes(const std::vector<T>& v) {
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

void expectError(const std::string& bytes, const std::string& needle) {
    try {
        come::parseNpy(bytes, "test.npy");
        ADD_FAILURE() << "accepted; expected an error mentioning '" << needle << "'";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("test.npy"), std::string::npos) << what;
        EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
}

TEST(Npy, ReadsFloat32) {
    const auto a =
        come::parseNpy(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                               rawBytes(std::vector<float>{1, 2, 3, 4, 5, 6.5f})),
                       "x");
    EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
    EXPECT_EQ(a.data, (std::vector<float>{1, 2, 3, 4, 5, 6.5f}));
}

TEST(Npy, ReadsFloat64NarrowedAndVersion2) {
    const auto a =
        come::parseNpy(makeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }",
                               rawBytes(std::vector<double>{0.1, -2.0, 1e30}), 2),
                       "x");
    EXPECT_EQ(a.shape, (std::vector<int64_t>{3}));
    EXPECT_EQ(a.data, (std::vector<float>{0.1f, -2.0f, 1e30f}));
}

TEST(Npy, ScalarAndEmptyShapes) {
    const auto s = come::parseNpy(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (), }",
                                          rawBytes(std::vector<float>{7})),
                                  "x");
    EXPECT_TRUE(s.shape.empty());
    EXPECT_EQ(s.data, std::vector<float>{7});
    const auto e = come::parseNpy(
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (0, 263), }", ""), "x");
    EXPECT_TRUE(e.data.empty());
}

TEST(Npy, WriteReadRoundTrip) {
    const auto dir = come::test::scratchDir("npy_roundtrip");
    std::vector<float> values(4 * 5 * 3);
    for (size_t i = 0; i < values.size(); ++i) values[i] = 0.25f * static_cast<float>(i) - 3.0f;
    come::writeNpy(dir / "a.npy", {4, 5, 3}, values.data());
    const auto a = come::readNpy(dir / "a.npy");
    EXPECT_EQ(a.shape, (std::vector<int64_t>{4, 5, 3}));
    EXPECT_EQ(a.data, values);
    const std::string bytes = come::readFileLimited(dir / "a.npy", 1 << 20);
    EXPECT_EQ((bytes.size() - values.size() * 4) % 64, 0u);  // NumPy's header alignment

    come::FeatureClip f(3);
    for (size_t i = 0; i < f.values.size(); ++i) f.values[i] = static_cast<float>(i % 17) - 8;
    come::writeFeatureClip(dir / "f.npy", f);
    EXPECT_EQ(come::readFeatureClip(dir / "f.npy").values, f.values);
    come::JointClip j(2);
    for (size_t i = 0; i < j.positions.size(); ++i) j.positions[i] = glm::vec3(i, -1.0f * i, 0.5f);
    come::writeJointClip(dir / "j.npy", j);
    EXPECT_EQ(come::readJointClip(dir / "j.npy").positions, j.positions);
    EXPECT_THROW(come::readFeatureClip(dir / "j.npy"), std::runtime_error);
    EXPECT_THROW(come::readNpy(dir / "missing.npy"), std::runtime_error);
}

TEST(Npy, RejectsOtherDtypes) {
    expectError(
        makeNpy("{'descr': '<i4', 'fortran_order': False, 'shape': (1,), }", std::string(4, '\0')),
        "descr");
    expectError(
        makeNpy("{'descr': '>f4', 'fortran_order': False, 'shape': (1,), }", std::string(4, '\0')),
        "descr");
    expectError(
        makeNpy("{'descr': '<f2', 'fortran_order': False, 'shape': (1,), }", std::string(2, '\0')),
        "descr");
}

TEST(Npy, RejectsFortranOrder) {
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }",
                        std::string(16, '\0')),
                "fortran_order");
}

TEST(Npy, RejectsBadMagicAndVersion) {
    std::string good =
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", std::string(4, '\0'));
    std::string bad = good;
    bad[1] = 'X';
    expectError(bad, "magic");
    expectError("", "magic");
    bad = good;
    bad[6] = 9;
    expectError(bad, "version");
}

TEST(Npy, RejectsBadHeaderDicts) {
    const std::string d4(4, '\0');
    expectError(makeNpy("{'descr': '<f4', 'shape': (1,), }", d4), "missing");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), 'x': 1}", d4),
                "unknown key");
    expectError(makeNpy("['descr', '<f4']", d4), "header");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': Maybe, 'shape': (1,), }", d4),
                "fortran_order");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1.5,), }", d4),
                "shape");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (-1,), }", d4), "shape");
    expectError(makeNpy("{'descr': '<f4, 'fortran_order': False, 'shape': (1,), }", d4), "header");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1,) } junk", d4),
                "trailing");
    expectError(
        makeNpy("{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (1,)}", d4),
        "duplicate");
}

TEST(Npy, RejectsSizeMismatchTruncationAndAbsurdShapes) {
    expectError(
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", std::string(8, '\0')),
        "shape");
    expectError(
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", std::string(12, '\0')),
        "shape");
    std::string truncated =
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", std::string(4, '\0'));
    expectError(truncated.substr(0, 40), "truncated");
    expectError(truncated.substr(0, 9), "truncated");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': "
                        "(4294967296, 4294967296, 4294967296), }",
                        ""),
                "overflow");
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': "
                        "(99999999999999999999999,), }",
                        ""),
                "overflow");
    expectError(
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000000,), }", ""),
        "shape");
    // Empty, yet its other dimensions multiply past int64_t (found by fuzzing).
    expectError(makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': "
                        "(3, 4611686018427387904, 0), }",
                        ""),
                "overflow");
    const come::NpyArray empty = come::parseNpy(
        makeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (5, 0, 262), }", ""), "e.npy");
    EXPECT_EQ(empty.shape, (std::vector<int64_t>{5, 0, 262}));
    EXPECT_TRUE(empty.data.empty());
}

TEST(Npy, ClipLayoutsAreChecked) {
    come::NpyArray a;
    a.shape = {2, 262};
    a.data.assign(2 * 262, 0.0f);
    EXPECT_THROW(come::featureClipFromNpy(a, "f"), std::runtime_error);
    a.shape = {0, 263};
    a.data.clear();
    EXPECT_THROW(come::featureClipFromNpy(a, "f"), std::runtime_error);
    a.shape = {1, 263};
    a.data.assign(263, 0.0f);
    a.data[5] = std::nanf("");
    EXPECT_THROW(come::featureClipFromNpy(a, "f"), std::runtime_error);
    a.data[5] = 0.0f;
    EXPECT_EQ(come::featureClipFromNpy(a, "f").frames, 1);
    a.shape = {1, 22, 2};
    a.data.assign(44, 0.0f);
    EXPECT_THROW(come::jointClipFromNpy(a, "j"), std::runtime_error);
}

}  // namespace

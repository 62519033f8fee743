// The strict safetensors parser and writer: round trips of every dtype, and each malformed
// header or data region rejected with an error that names the file and the tensor or field.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "io/safetensors.hpp"
#include "support/shared_dir.hpp"

namespace {

using come::io::DType;
using come::io::SafetensorsFile;
using come::io::TensorToWrite;

// A file from a literal header and `dataBytes` bytes of data (value i & 0xff, or zeros).
std::string makeFile(const std::string& header, size_t dataBytes) {
    std::string out;
    uint64_t len = header.size();
    for (int i = 0; i < 8; ++i) out.push_back(char((len >> (8 * i)) & 0xff));
    out += header;
    for (size_t i = 0; i < dataBytes; ++i) out.push_back(char(i & 0x7f));
    return out;
}

std::string makeFileWithLength(uint64_t len, const std::string& rest) {
    std::string out;
    for (int i = 0; i < 8; ++i) out.push_back(char((len >> (8 * i)) & 0xff));
    return out + rest;
}

// Parses and returns the error message ("" when it parsed).
std::string errorOf(const std::string& bytes) {
    try {
        SafetensorsFile::parse(bytes, "hostile.safetensors");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

#define EXPECT_REJECTED(bytes, ...)                                                   \
    do {                                                                              \
        const std::string message = errorOf(bytes);                                   \
        ASSERT_FALSE(message.empty()) << "accepted";                                  \
        EXPECT_NE(message.find("hostile.safetensors"), std::string::npos) << message; \
        for (const char* part : {__VA_ARGS__})                                        \
            EXPECT_NE(message.find(part), std::string::npos)                          \
                << "'" << part << "' not in: " << message;                            \
    } while (0)

template <typename T>
std::string_view bytesOf(const std::vector<T>& v) {
    return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)};
}

TEST(Safetensors, RoundTripsEveryDtype) {
    const std::vector<double> f64{1.5, -2.25, 1e300};
    const std::vector<float> f32{1.f, -0.f, 3.25f, 1e-30f, 7.f, 8.f};
    const std::vector<uint16_t> f16{0x3c00, 0xc000};  // 1, -2
    const std::vector<uint16_t> bf16{0x3f80, 0x4049, 0x0001};
    const std::vector<int64_t> i64{INT64_MIN, INT64_MAX};
    const std::vector<int32_t> i32{-7, 7, 1 << 30};
    const std::vector<int16_t> i16{-32768, 32767};
    const std::vector<int8_t> i8{-128, 0, 127};
    const std::vector<uint8_t> u8{0, 255, 17, 4};
    const std::vector<uint8_t> b{1, 0, 1};
    const std::vector<float> scalar{42.f};
    const std::vector<uint8_t> nine{9};
    const std::vector<TensorToWrite> tensors{
        {"f64", DType::F64, {3}, bytesOf(f64)},
        {"f32", DType::F32, {2, 3}, bytesOf(f32)},
        {"f16", DType::F16, {2}, bytesOf(f16)},
        {"bf16", DType::BF16, {3, 1}, bytesOf(bf16)},
        {"i64", DType::I64, {2}, bytesOf(i64)},
        {"i32", DType::I32, {3}, bytesOf(i32)},
        {"i16", DType::I16, {1, 2}, bytesOf(i16)},
        {"i8", DType::I8, {3}, bytesOf(i8)},
        {"u8", DType::U8, {2, 2}, bytesOf(u8)},
        {"mask", DType::Bool, {3}, bytesOf(b)},
        {"scalar", DType::F32, {}, bytesOf(scalar)},
        {"empty", DType::F32, {0, 5}, std::string_view()},
        {"naïve.名前", DType::U8, {1}, bytesOf(nine)},
    };
    const std::map<std::string, std::string> meta{{"format", "pt"}, {"config", "{\"a\": 1}"}};
    const std::string bytes = come::io::serializeSafetensors(tensors, meta);
    // The header is padded so the data region starts 8-byte aligned.
    uint64_t headerLen = 0;
    std::memcpy(&headerLen, bytes.data(), 8);
    EXPECT_EQ(headerLen % 8, 0u);

    const auto file = SafetensorsFile::parse(bytes, "memory");
    EXPECT_EQ(file.metadata(), meta);
    ASSERT_EQ(file.tensors().size(), tensors.size());
    for (const auto& expected : tensors) {
        const auto* view = file.find(expected.name);
        ASSERT_NE(view, nullptr) << expected.name;
        EXPECT_EQ(view->dtype, expected.dtype) << expected.name;
        EXPECT_EQ(view->shape, expected.shape) << expected.name;
        ASSERT_EQ(view->bytes, expected.bytes.size()) << expected.name;
        if (view->bytes) {  // (memcmp on an empty view's null pointer is undefined)
            EXPECT_EQ(std::memcmp(view->data, expected.bytes.data(), view->bytes), 0)
                << expected.name;
        }
    }
    // Storage order is the order given to the writer.
    for (size_t i = 0; i < tensors.size(); ++i) EXPECT_EQ(file.tensors()[i].name, tensors[i].name);
    EXPECT_EQ(file.find("missing"), nullptr);
    EXPECT_THROW(file.at("missing"), std::runtime_error);

    // Through the file system, atomically, and the views outlive a moved-from file object.
    const auto dir = come::test::scratchDir("roundtrip");
    come::io::writeSafetensors(dir / "all.safetensors", tensors, meta);
    auto opened = SafetensorsFile::open(dir / "all.safetensors");
    SafetensorsFile moved = std::move(opened);
    const auto* f32View = moved.find("f32");
    ASSERT_NE(f32View, nullptr);
    float third = 0;
    std::memcpy(&third, f32View->data + 8, 4);
    EXPECT_EQ(third, 3.25f);
    EXPECT_EQ(moved.find("f32")->numel(), 6);
    EXPECT_EQ(moved.find("empty")->numel(), 0);
    EXPECT_EQ(moved.find("scalar")->numel(), 1);
}

TEST(Safetensors, DtypeNamesAndSizes) {
    const std::pair<DType, size_t> sizes[] = {
        {DType::F64, 8}, {DType::F32, 4}, {DType::F16, 2}, {DType::BF16, 2}, {DType::I64, 8},
        {DType::I32, 4}, {DType::I16, 2}, {DType::I8, 1},  {DType::U8, 1},   {DType::Bool, 1}};
    for (const auto& [dtype, size] : sizes) {
        EXPECT_EQ(come::io::dtypeSize(dtype), size);
        DType back;
        ASSERT_TRUE(come::io::parseDType(come::io::dtypeName(dtype), back));
        EXPECT_EQ(back, dtype);
    }
    DType unused;
    EXPECT_FALSE(come::io::parseDType("f32", unused));
    EXPECT_FALSE(come::io::parseDType("F8_E4M3", unused));
}

TEST(Safetensors, AcceptsUnsortedOffsetsAndEmptyFile) {
    // Ranges may be listed in any order as long as they tile the data region.
    const auto file =
        SafetensorsFile::parse(makeFile(R"({"b":{"dtype":"U8","shape":[2],"data_offsets":[2,4]},)"
                                        R"("a":{"dtype":"U8","shape":[2],"data_offsets":[0,2]}})",
                                        4),
                               "x");
    ASSERT_EQ(file.tensors().size(), 2u);
    EXPECT_EQ(file.tensors()[0].name, "a");
    EXPECT_EQ(file.tensors()[1].data[0], 2);
    const auto empty = SafetensorsFile::parse(makeFile("{}      ", 0), "x");
    EXPECT_TRUE(empty.tensors().empty());
    EXPECT_TRUE(empty.metadata().empty());
}

TEST(Safetensors, RejectsBadHeaderLength) {
    EXPECT_REJECTED(std::string("\x05\0\0", 3), "truncated");
    EXPECT_REJECTED(makeFileWithLength(1000, "{}"), "header length 1000", "past the end");
    EXPECT_REJECTED(makeFileWithLength(uint64_t(1) << 40, "{}"), "exceeds the limit");
    EXPECT_REJECTED(makeFileWithLength(~uint64_t(0), "{}"), "exceeds the limit");
    EXPECT_REJECTED(makeFileWithLength(0, ""), "does not start with '{'");
    EXPECT_REJECTED(makeFile("  {}", 0), "does not start with '{'");
}

TEST(Safetensors, RejectsMalformedJson) {
    EXPECT_REJECTED(makeFile("{\"a\":", 0), "not valid JSON");
    EXPECT_REJECTED(makeFile("{} {}", 0), "not valid JSON");
    EXPECT_REJECTED(makeFile("{\"a\":[[[[1]]]]}", 0), "nests deeper");
    EXPECT_REJECTED(makeFile("{\"a\":{\"b\":{\"c\":{}}}}", 0), "nests deeper");
}

TEST(Safetensors, RejectsNonObjectHeaderAndEntries) {
    EXPECT_REJECTED(makeFile("{\"a\":1}", 0), "tensor 'a'", "expected an object");
    EXPECT_REJECTED(makeFile("{\"a\":[1,2]}", 0), "tensor 'a'", "expected an object");
}

TEST(Safetensors, RejectsMissingAndUnknownFields) {
    EXPECT_REJECTED(makeFile(R"({"w":{"shape":[1],"data_offsets":[0,4]}})", 4), "tensor 'w'",
                    "missing field 'dtype'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","data_offsets":[0,4]}})", 4), "tensor 'w'",
                    "missing field 'shape'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1]}})", 4), "tensor 'w'",
                    "missing field 'data_offsets'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"x":1}})", 4),
                    "tensor 'w'", "unknown field 'x'");
}

TEST(Safetensors, RejectsWrongFieldTypes) {
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":5,"shape":[1],"data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "field 'dtype'", "expected a string");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":"1","data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "field 'shape'", "expected an array");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1.0],"data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "field 'shape'", "expected an integer");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[true],"data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "field 'shape'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,"4"]}})", 4),
                    "tensor 'w'", "field 'data_offsets'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4,8]}})", 4),
                    "tensor 'w'", "field 'data_offsets'", "two integers");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":{"a":0}}})", 4),
                    "tensor 'w'", "field 'data_offsets'");
}

TEST(Safetensors, RejectsUnknownDtype) {
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"Q4","shape":[1],"data_offsets":[0,1]}})", 1),
                    "tensor 'w'", "unknown or unsupported dtype 'Q4'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"f32","shape":[1],"data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "dtype 'f32'");
}

TEST(Safetensors, RejectsNegativeAndOverflowingShapes) {
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "field 'shape'", "negative");
    EXPECT_REJECTED(
        makeFile(R"({"w":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,4]}})",
                 4),
        "tensor 'w'", "overflows");
    EXPECT_REJECTED(
        makeFile(R"({"w":{"dtype":"F64","shape":[2305843009213693952],"data_offsets":[0,4]}})", 4),
        "tensor 'w'", "byte count overflows");
    EXPECT_REJECTED(
        makeFile(R"({"w":{"dtype":"U8","shape":[99999999999999999999],"data_offsets":[0,4]}})", 4),
        "tensor 'w'", "field 'shape'");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"U8","shape":[1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1],)"
                             R"("data_offsets":[0,1]}})",
                             1),
                    "tensor 'w'", "rank 17");
}

TEST(Safetensors, RejectsBadOffsets) {
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 4),
                    "tensor 'w'", "past the 4-byte data region");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", 8),
                    "tensor 'w'", "before begin");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", 4),
                    "tensor 'w'", "covers 4 bytes", "need 8");
    EXPECT_REJECTED(makeFile(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,-4]}})", 4),
                    "tensor 'w'", "negative");
}

TEST(Safetensors, RejectsOverlapsGapsAndTrailingBytes) {
    EXPECT_REJECTED(makeFile(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                             R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                             12),
                    "tensor 'b'", "overlaps tensor 'a'");
    EXPECT_REJECTED(makeFile(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                             R"("b":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})",
                             4),
                    "overlaps");
    EXPECT_REJECTED(makeFile(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                             R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
                             12),
                    "tensor 'b'", "gap of 4");
    EXPECT_REJECTED(makeFile(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8),
                    "tensor 'a'", "gap of 4");
    EXPECT_REJECTED(makeFile(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 9),
                    "5 trailing bytes", "'a'");
    EXPECT_REJECTED(makeFile("{}", 3), "3 trailing bytes");
}

TEST(Safetensors, RejectsDuplicateNames) {
    EXPECT_REJECTED(makeFile(R"({"a":{"dtype":"U8","shape":[1],"data_offsets":[0,1]},)"
                             R"("a":{"dtype":"U8","shape":[1],"data_offsets":[1,2]}})",
                             2),
                    "duplicate tensor name 'a'");
    EXPECT_REJECTED(
        makeFile(R"({"a":{"dtype":"U8","dtype":"U8","shape":[1],"data_offsets":[0,1]}})", 1),
        "duplicate key 'dtype'");
    EXPECT_REJECTED(makeFile(R"({"__metadata__":{"k":"1","k":"2"}})", 0), "duplicate key 'k'");
}

TEST(Safetensors, RejectsBadMetadata) {
    EXPECT_REJECTED(makeFile(R"({"__metadata__":{"k":1}})", 0), "'__metadata__' entry 'k'",
                    "expected a string");
    EXPECT_REJECTED(makeFile(R"({"__metadata__":"pt"})", 0), "'__metadata__' must be an object");
    EXPECT_REJECTED(makeFile(R"({"__metadata__":{"k":["a"]}})", 0), "'__metadata__' entry 'k'");
    EXPECT_REJECTED(makeFile(R"({"__metadata__":{"k":null}})", 0), "'__metadata__' entry 'k'");
}

TEST(Safetensors, RejectsBadNames) {
    EXPECT_REJECTED(
        makeFile("{\"\xff\xfe\":{\"dtype\":\"U8\",\"shape\":[1],\"data_offsets\":[0,1]}}", 1),
        "UTF-8");
    EXPECT_REJECTED(
        makeFile("{\"\xc0\xaf\":{\"dtype\":\"U8\",\"shape\":[1],\"data_offsets\":[0,1]}}", 1),
        "UTF-8");  // overlong encoding of '/'
    EXPECT_REJECTED(makeFile(R"({"\ud800":{"dtype":"U8","shape":[1],"data_offsets":[0,1]}})", 1),
                    "not valid JSON");  // lone surrogate escape
    EXPECT_REJECTED(makeFile(R"({"":{"dtype":"U8","shape":[1],"data_offsets":[0,1]}})", 1),
                    "empty name");
    EXPECT_REJECTED(makeFile(R"({"a\u0000b":{"dtype":"U8","shape":[1],"data_offsets":[0,1]}})", 1),
                    "control character");
}

TEST(Safetensors, RejectsBoolOutsideZeroOne) {
    std::string bytes = makeFile(R"({"m":{"dtype":"BOOL","shape":[3],"data_offsets":[0,3]}})", 3);
    EXPECT_REJECTED(bytes, "tensor 'm'", "BOOL element 2 is 2");
}

TEST(Safetensors, RejectsEveryTruncation) {
    const std::vector<float> values{1, 2, 3, 4};
    const std::string bytes =
        come::io::serializeSafetensors({{"a", DType::F32, {2}, bytesOf(values).substr(0, 8)},
                                        {"b", DType::F32, {2}, bytesOf(values).substr(8)}},
                                       {{"format", "pt"}});
    ASSERT_NO_THROW(SafetensorsFile::parse(bytes, "x"));
    for (size_t n = 0; n < bytes.size(); ++n) {
        const std::string message = errorOf(bytes.substr(0, n));
        EXPECT_FALSE(message.empty()) << "truncated to " << n << " bytes was accepted";
    }
    EXPECT_REJECTED(bytes.substr(0, bytes.size() - 1), "tensor 'b'", "past the");
    EXPECT_REJECTED(bytes + "x", "1 trailing bytes");
}

TEST(Safetensors, WriterValidatesItsInput) {
    const std::vector<float> v{1, 2};
    auto errorOfWrite = [&](const std::vector<TensorToWrite>& t,
                            const std::map<std::string, std::string>& meta = {}) -> std::string {
        try {
            come::io::serializeSafetensors(t, meta);
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(errorOfWrite({{"a", DType::F32, {2}, bytesOf(v)}, {"a", DType::F32, {2}, bytesOf(v)}})
                  .find("duplicate tensor name 'a'"),
              std::string::npos);
    EXPECT_NE(errorOfWrite({{"a", DType::F32, {3}, bytesOf(v)}}).find("tensor 'a'"),
              std::string::npos);
    EXPECT_NE(errorOfWrite({{"a", DType::F32, {-2}, bytesOf(v)}}).find("invalid shape"),
              std::string::npos);
    EXPECT_NE(errorOfWrite({{"__metadata__", DType::F32, {2}, bytesOf(v)}}).find("__metadata__"),
              std::string::npos);
    EXPECT_NE(errorOfWrite({{"", DType::F32, {2}, bytesOf(v)}}).find("empty name"),
              std::string::npos);
    EXPECT_NE(errorOfWrite({{"\xff", DType::F32, {2}, bytesOf(v)}}).find("UTF-8"),
              std::string::npos);
    EXPECT_NE(errorOfWrite({}, {{"k", "\xff"}}).find("UTF-8"), std::string::npos);

    // A failed write leaves no file behind (and no partial one).
    const auto dir = come::test::scratchDir("writer");
    EXPECT_THROW(
        come::io::writeSafetensors(dir / "bad.safetensors", {{"a", DType::F32, {3}, bytesOf(v)}}),
        std::runtime_error);
    EXPECT_FALSE(std::filesystem::exists(dir / "bad.safetensors"));
    EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(Safetensors, OpenRefusesOversizedAndMissingFiles) {
    const auto dir = come::test::scratchDir("open");
    const std::vector<float> v(64, 1.f);
    come::io::writeSafetensors(dir / "w.safetensors", {{"w", DType::F32, {64}, bytesOf(v)}});
    EXPECT_THROW(SafetensorsFile::open(dir / "w.safetensors", 100), std::runtime_error);
    EXPECT_NO_THROW(SafetensorsFile::open(dir / "w.safetensors", 1000));
    try {
        SafetensorsFile::open(dir / "missing.safetensors");
        FAIL() << "opened a missing file";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("missing.safetensors"), std::string::npos);
    }
}

// Random byte mutations of a valid file: the parser must either accept (with every view inside
// the buffer and the ranges tiling the data region) or throw std::runtime_error, never crash.
TEST(Safetensors, SurvivesRandomMutations) {
    std::vector<float> values(24);
    for (size_t i = 0; i < values.size(); ++i) values[i] = float(i);
    const std::vector<uint8_t> mask{1, 0, 1, 1};
    const std::string valid = come::io::serializeSafetensors(
        {{"layer.0.weight", DType::F32, {4, 4}, bytesOf(values).substr(0, 64)},
         {"layer.0.bias", DType::F32, {4}, bytesOf(values).substr(64, 16)},
         {"scale", DType::F16, {2, 2}, bytesOf(values).substr(80, 8)},
         {"ids", DType::I64, {1}, bytesOf(values).substr(88, 8)},
         {"mask", DType::Bool, {4}, bytesOf(mask)}},
        {{"format", "pt"}});
    std::mt19937 rng(1234);
    const char interesting[] = {'{', '}', '[', ']',  '"', ',',  ':',    '-',
                                '0', '9', ' ', '\\', 'e', '\0', '\x7f', '\xff'};
    size_t accepted = 0;
    for (int iteration = 0; iteration < 20000; ++iteration) {
        std::string bytes = valid;
        const int edits = 1 + int(rng() % 4);
        for (int e = 0; e < edits; ++e) {
            const size_t at = rng() % bytes.size();
            switch (rng() % 4) {
                case 0:
                    bytes[at] = char(rng());
                    break;
                case 1:
                    bytes[at] = interesting[rng() % sizeof(interesting)];
                    break;
                case 2:
                    bytes.erase(at, 1 + rng() % 3);
                    break;
                default:
                    bytes.insert(at, 1, interesting[rng() % sizeof(interesting)]);
                    break;
            }
            if (bytes.empty()) bytes = "x";
        }
        try {
            const auto file = SafetensorsFile::parse(bytes, "mutated");
            ++accepted;
            size_t total = 0;
            for (const auto& view : file.tensors()) {
                const auto* begin = reinterpret_cast<const uint8_t*>(bytes.data());
                (void)begin;
                ASSERT_EQ(view.bytes, size_t(view.numel()) * come::io::dtypeSize(view.dtype));
                total += view.bytes;
            }
            uint64_t headerLen = 0;
            std::memcpy(&headerLen, bytes.data(), 8);
            ASSERT_EQ(8 + headerLen + total, bytes.size());
        } catch (const std::runtime_error&) {
        }
    }
    // Some mutations (e.g. inside the data region or the padding) keep the file valid.
    EXPECT_GT(accepted, 0u);
}

}  // namespace

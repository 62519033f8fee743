#pragma once
// The safetensors container (https://github.com/huggingface/safetensors): an 8-byte little-endian
// header length N, N bytes of JSON describing every tensor, then the raw little-endian tensor
// bytes. This parser is strict (every byte of the data region belongs to exactly one tensor, no
// duplicate names, bounded sizes) and has no LibTorch dependency so that it can be fuzzed alone.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace come::io {

enum class DType { F64, F32, F16, BF16, I64, I32, I16, I8, U8, Bool };

// Bytes per element of `dtype`.
size_t dtypeSize(DType dtype);
// The spelling used in safetensors headers ("F32", "BF16", "BOOL", ...).
std::string_view dtypeName(DType dtype);
// Parses a header spelling; returns false for an unknown one.
bool parseDType(std::string_view name, DType& out);

// One tensor inside a parsed file. `data` points into the file's bytes (little-endian, row-major,
// not necessarily aligned for the element type: copy with memcpy) and stays valid as long as any
// copy of the SafetensorsFile that produced it is alive.
struct TensorView {
    std::string name;
    DType dtype;
    std::vector<int64_t> shape;
    const uint8_t* data;
    size_t bytes;

    // Product of the shape (1 for a scalar).
    int64_t numel() const;
};

// Limits on what a header may declare (outside input: every count is bounded).
inline constexpr size_t kMaxHeaderBytes = size_t(100) << 20;  // as in the reference implementation
inline constexpr size_t kMaxTensors = 1 << 20;
inline constexpr size_t kMaxRank = 16;

// A parsed safetensors file. Owns its bytes (shared between copies, so copies and moves are cheap
// and never invalidate TensorView::data). Tensors are listed in storage order (by data offset).
class SafetensorsFile {
  public:
    // Reads and parses `path`; files over `maxBytes` are refused. Throws std::runtime_error naming
    // the file and the offending tensor or field.
    static SafetensorsFile open(const std::filesystem::path& path, size_t maxBytes = size_t(4)
                                                                                     << 30);
    // Parses bytes already in memory; `nameForErrors` is the file name used in error messages.
    static SafetensorsFile parse(std::string bytes, const std::string& nameForErrors);

    const std::vector<TensorView>& tensors() const { return tensors_; }
    // The tensor called `name`, or nullptr.
    const TensorView* find(std::string_view name) const;
    // Like find, but throws an error naming the file and the tensor when it is missing.
    const TensorView& at(std::string_view name) const;
    const std::map<std::string, std::string>& metadata() const { return metadata_; }
    // The name given to open/parse (used in error messages).
    const std::string& sourceName() const { return sourceName_; }

  private:
    SafetensorsFile() = default;

    std::shared_ptr<const std::string> bytes_;
    std::string sourceName_;
    std::vector<TensorView> tensors_;
    std::unordered_map<std::string, size_t> index_;
    std::map<std::string, std::string> metadata_;
};

// A tensor to write; `bytes` must hold exactly numel * dtypeSize(dtype) little-endian bytes.
struct TensorToWrite {
    std::string name;
    DType dtype;
    std::vector<int64_t> shape;
    std::string_view bytes;
};

// Serialises tensors (stored in the given order, header padded with spaces to a multiple of 8 so
// the data region is 8-byte aligned). Validates names (non-empty, UTF-8, unique, not
// "__metadata__"), shapes and byte counts first; throws std::runtime_error naming the tensor.
std::string serializeSafetensors(const std::vector<TensorToWrite>& tensors,
                                 const std::map<std::string, std::string>& metadata = {});
// serializeSafetensors written through come::writeFileAtomically (never a partial file).
void writeSafetensors(const std::filesystem::path& path, const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata = {});

}  // namespace come::io

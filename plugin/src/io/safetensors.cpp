#include "io/safetensors.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_set>

#include "come/skeleton/atomic_file.hpp"
#include "io/utf8.hpp"

namespace come::io {

namespace {

using Json = nlohmann::json;

constexpr std::string_view kMetadataKey = "__metadata__";
// A valid header nests at most three levels: {"name": {"shape": [..]}}.
constexpr int kMaxJsonDepth = 3;

struct DTypeInfo {
    DType dtype;
    std::string_view name;
    size_t size;
};
constexpr DTypeInfo kDTypes[] = {
    {DType::F64, "F64", 8},   {DType::F32, "F32", 4}, {DType::F16, "F16", 2},
    {DType::BF16, "BF16", 2}, {DType::I64, "I64", 8}, {DType::I32, "I32", 4},
    {DType::I16, "I16", 2},   {DType::I8, "I8", 1},   {DType::U8, "U8", 1},
    {DType::Bool, "BOOL", 1},
};

const DTypeInfo& infoOf(DType dtype) {
    for (const auto& info : kDTypes)
        if (info.dtype == dtype) return info;
    throw std::logic_error("safetensors: unknown DType enumerator");
}

// Builds "safetensors file 'F': tensor 'T': what" style messages.
[[noreturn]] void fail(const std::string& file, const std::string& what) {
    throw std::runtime_error("safetensors file '" + file + "': " + what);
}

std::string nameInQuotes(std::string_view s) {
    // Names in messages are shown as written, with control bytes escaped and shortened, so a
    // hostile header cannot flood or garble a log.
    static const char* hex = "0123456789abcdef";
    std::string out = "'";
    for (size_t i = 0; i < s.size() && i < 120; ++i) {
        const auto c = uint8_t(s[i]);
        if (c < 0x20 || c == 0x7f) {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        } else {
            out.push_back(char(c));
        }
    }
    if (s.size() > 120) out += "...";
    return out + "'";
}

bool mulOverflows(uint64_t a, uint64_t b, uint64_t& out) {
    return __builtin_mul_overflow(a, b, &out);
}

// Parses the JSON header with nlohmann's callback parser so that duplicate keys (which a plain
// parse silently collapses to the last one) and excessive nesting are reported.
Json parseHeaderJson(const std::string& file, std::string_view text) {
    std::vector<std::unordered_set<std::string>> keysPerObject;
    auto callback = [&](int depth, Json::parse_event_t event, Json& parsed) -> bool {
        switch (event) {
            case Json::parse_event_t::object_start:
            case Json::parse_event_t::array_start:
                if (depth >= kMaxJsonDepth)
                    fail(file, "header JSON nests deeper than " + std::to_string(kMaxJsonDepth) +
                                   " levels");
                if (event == Json::parse_event_t::object_start) keysPerObject.emplace_back();
                break;
            case Json::parse_event_t::object_end:
                if (!keysPerObject.empty()) keysPerObject.pop_back();
                break;
            case Json::parse_event_t::key: {
                const auto& key = parsed.get_ref<const std::string&>();
                if (keysPerObject.empty()) break;
                if (!keysPerObject.back().insert(key).second) {
                    if (depth <= 1)
                        fail(file, "duplicate tensor name " + nameInQuotes(key) + " in the header");
                    fail(file, "duplicate key " + nameInQuotes(key) + " in the header");
                }
                break;
            }
            default:
                break;
        }
        return true;
    };
    try {
        return Json::parse(text.begin(), text.end(), callback, /*allow_exceptions=*/true,
                           /*ignore_comments=*/false);
    } catch (const Json::exception& e) {
        fail(file, std::string("header is not valid JSON: ") + e.what());
    }
}

uint64_t readUnsigned(const std::string& file, const std::string& tensor, const char* field,
                      const Json& value) {
    if (value.is_number_unsigned()) return value.get<uint64_t>();
    std::string what = "tensor " + nameInQuotes(tensor) + ": field '" + field + "': ";
    if (value.is_number_integer()) fail(file, what + "negative value " + value.dump());
    if (value.is_number_float()) fail(file, what + "expected an integer, got " + value.dump());
    fail(file, what + "expected a non-negative integer, got " + std::string(value.type_name()));
}

struct Entry {
    TensorView view;
    uint64_t begin = 0;
    uint64_t end = 0;
};

Entry parseEntry(const std::string& file, const std::string& name, const Json& entry) {
    const std::string where = "tensor " + nameInQuotes(name);
    if (!entry.is_object())
        fail(file, where + ": expected an object, got " + std::string(entry.type_name()));
    for (const auto& [key, value] : entry.items())
        if (key != "dtype" && key != "shape" && key != "data_offsets")
            fail(file, where + ": unknown field " + nameInQuotes(key));

    Entry out;
    out.view.name = name;

    const auto dtypeIt = entry.find("dtype");
    if (dtypeIt == entry.end()) fail(file, where + ": missing field 'dtype'");
    if (!dtypeIt->is_string())
        fail(file, where + ": field 'dtype': expected a string, got " +
                       std::string(dtypeIt->type_name()));
    const auto& dtypeName = dtypeIt->get_ref<const std::string&>();
    if (!parseDType(dtypeName, out.view.dtype))
        fail(file,
             where + ": field 'dtype': unknown or unsupported dtype " + nameInQuotes(dtypeName));

    const auto shapeIt = entry.find("shape");
    if (shapeIt == entry.end()) fail(file, where + ": missing field 'shape'");
    if (!shapeIt->is_array())
        fail(file, where + ": field 'shape': expected an array, got " +
                       std::string(shapeIt->type_name()));
    if (shapeIt->size() > kMaxRank)
        fail(file, where + ": field 'shape': rank " + std::to_string(shapeIt->size()) +
                       " exceeds the limit of " + std::to_string(kMaxRank));
    uint64_t numel = 1;
    for (const auto& dim : *shapeIt) {
        const uint64_t d = readUnsigned(file, name, "shape", dim);
        if (d > uint64_t(std::numeric_limits<int64_t>::max()) || mulOverflows(numel, d, numel))
            fail(file, where + ": field 'shape': element count overflows");
        out.view.shape.push_back(static_cast<int64_t>(d));
    }
    if (numel > uint64_t(std::numeric_limits<int64_t>::max()))
        fail(file, where + ": field 'shape': element count overflows");
    uint64_t bytes = 0;
    if (mulOverflows(numel, dtypeSize(out.view.dtype), bytes))
        fail(file, where + ": field 'shape': byte count overflows");

    const auto offsetsIt = entry.find("data_offsets");
    if (offsetsIt == entry.end()) fail(file, where + ": missing field 'data_offsets'");
    if (!offsetsIt->is_array() || offsetsIt->size() != 2)
        fail(file, where + ": field 'data_offsets': expected an array of two integers");
    out.begin = readUnsigned(file, name, "data_offsets", (*offsetsIt)[0]);
    out.end = readUnsigned(file, name, "data_offsets", (*offsetsIt)[1]);
    if (out.end < out.begin)
        fail(file, where + ": field 'data_offsets': end " + std::to_string(out.end) +
                       " is before begin " + std::to_string(out.begin));
    if (out.end - out.begin != bytes)
        fail(file, where + ": field 'data_offsets': covers " + std::to_string(out.end - out.begin) +
                       " bytes but shape and dtype " + std::string(dtypeName) + " need " +
                       std::to_string(bytes));
    out.view.bytes = static_cast<size_t>(bytes);
    return out;
}

}  // namespace

size_t dtypeSize(DType dtype) {
    return infoOf(dtype).size;
}
std::string_view dtypeName(DType dtype) {
    return infoOf(dtype).name;
}

bool parseDType(std::string_view name, DType& out) {
    for (const auto& info : kDTypes)
        if (info.name == name) {
            out = info.dtype;
            return true;
        }
    return false;
}

int64_t TensorView::numel() const {
    int64_t n = 1;
    for (int64_t d : shape) n *= d;  // overflow excluded when the view was parsed
    return n;
}

SafetensorsFile SafetensorsFile::open(const std::filesystem::path& path, size_t maxBytes) {
    return parse(come::readFileLimited(path, maxBytes), path.string());
}

SafetensorsFile SafetensorsFile::parse(std::string bytesIn, const std::string& file) {
    SafetensorsFile result;
    result.sourceName_ = file;
    auto owned = std::make_shared<const std::string>(std::move(bytesIn));
    const std::string& bytes = *owned;

    if (bytes.size() < 8)
        fail(file, "truncated: " + std::to_string(bytes.size()) +
                       " bytes, shorter than the 8-byte header length");
    uint64_t headerLen = 0;
    for (int i = 7; i >= 0; --i) headerLen = (headerLen << 8) | uint8_t(bytes[size_t(i)]);
    if (headerLen > kMaxHeaderBytes)
        fail(file, "header length " + std::to_string(headerLen) + " exceeds the limit of " +
                       std::to_string(kMaxHeaderBytes) + " bytes");
    if (headerLen > bytes.size() - 8)
        fail(file, "header length " + std::to_string(headerLen) + " runs past the end of the " +
                       std::to_string(bytes.size()) + "-byte file (truncated?)");
    if (headerLen < 2 || bytes[8] != '{')
        fail(file, "header does not start with '{' (not a safetensors file?)");
    const std::string_view headerText(bytes.data() + 8, size_t(headerLen));
    if (!isValidUtf8(headerText)) fail(file, "header is not valid UTF-8");

    const Json header = parseHeaderJson(file, headerText);
    if (!header.is_object())
        fail(file, "header must be a JSON object, got " + std::string(header.type_name()));
    if (header.size() > kMaxTensors + 1)
        fail(file, "header lists more than " + std::to_string(kMaxTensors) + " tensors");

    const size_t dataStart = 8 + size_t(headerLen);
    const uint64_t dataSize = bytes.size() - dataStart;
    const auto* data = reinterpret_cast<const uint8_t*>(bytes.data()) + dataStart;

    std::vector<Entry> entries;
    entries.reserve(header.size());
    for (const auto& [name, value] : header.items()) {
        if (name == kMetadataKey) {
            if (!value.is_object())
                fail(file,
                     "'__metadata__' must be an object, got " + std::string(value.type_name()));
            for (const auto& [key, text] : value.items()) {
                if (!text.is_string())
                    fail(file, "'__metadata__' entry " + nameInQuotes(key) +
                                   ": expected a string, got " + std::string(text.type_name()));
                result.metadata_.emplace(key, text.get<std::string>());
            }
            continue;
        }
        if (name.empty()) fail(file, "a tensor has an empty name");
        if (!isValidUtf8(name)) fail(file, "tensor name is not valid UTF-8");
        if (std::any_of(name.begin(), name.end(), [](char c) { return uint8_t(c) < 0x20; }))
            fail(file, "tensor " + nameInQuotes(name) + ": name contains a control character");
        entries.push_back(parseEntry(file, name, value));
    }

    // Every byte of the data region belongs to exactly one tensor: sorted by offset, each range
    // starts where the previous one ended, and the last one ends at the end of the file.
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
    });
    uint64_t cursor = 0;
    const Entry* previous = nullptr;
    for (auto& entry : entries) {
        const std::string where = "tensor " + nameInQuotes(entry.view.name);
        if (entry.end > dataSize)
            fail(file, where + ": field 'data_offsets': range [" + std::to_string(entry.begin) +
                           ", " + std::to_string(entry.end) + ") runs past the " +
                           std::to_string(dataSize) + "-byte data region (truncated?)");
        if (entry.begin < cursor)
            fail(file, where + ": field 'data_offsets': range [" + std::to_string(entry.begin) +
                           ", " + std::to_string(entry.end) + ") overlaps tensor " +
                           nameInQuotes(previous ? previous->view.name : "") + " (which ends at " +
                           std::to_string(cursor) + ")");
        if (entry.begin > cursor)
            fail(file, where + ": field 'data_offsets': gap of " +
                           std::to_string(entry.begin - cursor) + " unused bytes before it (at " +
                           std::to_string(cursor) + ")");
        entry.view.data = data + entry.begin;
        if (entry.view.dtype == DType::Bool)
            for (size_t i = 0; i < entry.view.bytes; ++i)
                if (entry.view.data[i] > 1)
                    fail(file, where + ": BOOL element " + std::to_string(i) + " is " +
                                   std::to_string(entry.view.data[i]) + ", not 0 or 1");
        cursor = entry.end;
        previous = &entry;
    }
    if (cursor != dataSize)
        fail(file, std::to_string(dataSize - cursor) + " trailing bytes after the last tensor" +
                       (previous ? " " + nameInQuotes(previous->view.name) : std::string()) +
                       " (the data region must be covered exactly)");

    result.tensors_.reserve(entries.size());
    for (auto& entry : entries) {
        result.index_.emplace(entry.view.name, result.tensors_.size());
        result.tensors_.push_back(std::move(entry.view));
    }
    result.bytes_ = std::move(owned);
    return result;
}

const TensorView* SafetensorsFile::find(std::string_view name) const {
    const auto it = index_.find(std::string(name));
    return it == index_.end() ? nullptr : &tensors_[it->second];
}

const TensorView& SafetensorsFile::at(std::string_view name) const {
    if (const auto* view = find(name)) return *view;
    fail(sourceName_, "missing tensor " + nameInQuotes(name));
}

namespace {

std::string serialize(const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata, const std::string& file) {
    Json header = Json::object();
    if (!metadata.empty()) {
        Json meta = Json::object();
        for (const auto& [key, value] : metadata) {
            if (!isValidUtf8(key) || !isValidUtf8(value))
                fail(file, "'__metadata__' entry " + nameInQuotes(key) + " is not valid UTF-8");
            meta[key] = value;
        }
        header[std::string(kMetadataKey)] = std::move(meta);
    }
    uint64_t offset = 0;
    for (const auto& tensor : tensors) {
        const std::string where = "tensor " + nameInQuotes(tensor.name);
        if (tensor.name.empty()) fail(file, "a tensor has an empty name");
        if (tensor.name == kMetadataKey) fail(file, "'__metadata__' cannot name a tensor");
        if (!isValidUtf8(tensor.name)) fail(file, "tensor name is not valid UTF-8");
        if (std::any_of(tensor.name.begin(), tensor.name.end(),
                        [](char c) { return uint8_t(c) < 0x20; }))
            fail(file, where + ": name contains a control character");
        if (header.contains(tensor.name))
            fail(file, "duplicate tensor name " + nameInQuotes(tensor.name));
        if (tensor.shape.size() > kMaxRank) fail(file, where + ": rank exceeds the limit");
        uint64_t numel = 1;
        for (int64_t d : tensor.shape)
            if (d < 0 || mulOverflows(numel, uint64_t(d), numel))
                fail(file, where + ": invalid shape");
        uint64_t bytes = 0;
        if (mulOverflows(numel, dtypeSize(tensor.dtype), bytes) || bytes != tensor.bytes.size())
            fail(file, where + ": holds " + std::to_string(tensor.bytes.size()) +
                           " bytes, shape and dtype need " + std::to_string(bytes));
        header[tensor.name] = {{"dtype", std::string(dtypeName(tensor.dtype))},
                               {"shape", tensor.shape},
                               {"data_offsets", {offset, offset + bytes}}};
        offset += bytes;
    }
    if (tensors.size() > kMaxTensors) fail(file, "too many tensors");
    std::string text = header.dump();
    text.append((8 - text.size() % 8) % 8, ' ');
    if (text.size() > kMaxHeaderBytes) fail(file, "header exceeds the size limit");

    std::string out;
    out.reserve(8 + text.size() + size_t(offset));
    uint64_t len = text.size();
    for (int i = 0; i < 8; ++i) out.push_back(char((len >> (8 * i)) & 0xff));
    out += text;
    for (const auto& tensor : tensors) out.append(tensor.bytes.data(), tensor.bytes.size());
    return out;
}

}  // namespace

std::string serializeSafetensors(const std::vector<TensorToWrite>& tensors,
                                 const std::map<std::string, std::string>& metadata) {
    return serialize(tensors, metadata, "(in memory)");
}

void writeSafetensors(const std::filesystem::path& path, const std::vector<TensorToWrite>& tensors,
                      const std::map<std::string, std::string>& metadata) {
    // Validate and serialise completely before touching the file system.
    come::writeFileAtomically(path, serialize(tensors, metadata, path.string()));
}

}  // namespace come::io

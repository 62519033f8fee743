// .npy reader/writer. The header is a Python dict literal; only the subset NumPy itself writes
// is accepted, every size is checked before use, and errors name the file and the field.
#include "come/skeleton/npy.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"

namespace come {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kMaxDims = 32;
constexpr size_t kMaxHeaderBytes = 1 << 20;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
    throw std::runtime_error(name + ": invalid .npy: " + what);
}

bool hostIsLittleEndian() {
    const uint16_t one = 1;
    unsigned char first = 0;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

// A cursor over the header dict text.
class HeaderParser {
  public:
    HeaderParser(std::string_view text, const std::string& name) : s_(text), name_(name) {}

    void skipSpace() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n'))
            ++pos_;
    }
    bool peek(char c) {
        skipSpace();
        return pos_ < s_.size() && s_[pos_] == c;
    }
    void expect(char c, const char* where) {
        if (!peek(c)) fail(name_, std::string("header: expected '") + c + "' " + where);
        ++pos_;
    }
    std::string stringLiteral(const char* where) {
        skipSpace();
        if (pos_ >= s_.size() || (s_[pos_] != '\'' && s_[pos_] != '"'))
            fail(name_, std::string("header: expected a string ") + where);
        const char quote = s_[pos_++];
        const size_t start = pos_;
        while (pos_ < s_.size() && s_[pos_] != quote) {
            if (s_[pos_] == '\\') fail(name_, "header: escapes in strings are not supported");
            ++pos_;
        }
        if (pos_ >= s_.size()) fail(name_, std::string("header: unterminated string ") + where);
        std::string out(s_.substr(start, pos_ - start));
        ++pos_;
        return out;
    }
    bool boolean(const char* where) {
        skipSpace();
        if (s_.substr(pos_, 4) == "True") {
            pos_ += 4;
            return true;
        }
        if (s_.substr(pos_, 5) == "False") {
            pos_ += 5;
            return false;
        }
        fail(name_, std::string("header: expected True or False ") + where);
    }
    std::vector<int64_t> shapeTuple() {
        expect('(', "opening 'shape'");
        std::vector<int64_t> dims;
        while (!peek(')')) {
            skipSpace();
            const size_t start = pos_;
            int64_t value = 0;
            while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') {
                const int digit = s_[pos_] - '0';
                if (value > (std::numeric_limits<int64_t>::max() - digit) / 10)
                    fail(name_, "header: 'shape' dimension overflows");
                value = value * 10 + digit;
                ++pos_;
            }
            if (pos_ == start) fail(name_, "header: 'shape' holds a non-integer");
            if (pos_ < s_.size() && s_[pos_] == 'L') ++pos_;  // Python 2 long suffix
            dims.push_back(value);
            if (dims.size() > kMaxDims) fail(name_, "header: 'shape' has too many dimensions");
            if (peek(',')) {
                ++pos_;
            } else if (!peek(')')) {
                fail(name_, "header: expected ',' or ')' in 'shape'");
            }
        }
        ++pos_;
        return dims;
    }
    bool atEnd() {
        skipSpace();
        return pos_ == s_.size();
    }

  private:
    std::string_view s_;
    const std::string& name_;
    size_t pos_ = 0;
};

struct Header {
    std::string descr;
    bool fortranOrder = false;
    std::vector<int64_t> shape;
};

Header parseHeader(std::string_view text, const std::string& name) {
    HeaderParser p(text, name);
    Header h;
    bool haveDescr = false, haveOrder = false, haveShape = false;
    p.expect('{', "at the start of the header dict");
    while (!p.peek('}')) {
        const std::string key = p.stringLiteral("as a header key");
        p.expect(':', ("after key '" + key + "'").c_str());
        if (key == "descr") {
            if (haveDescr) fail(name, "header: duplicate 'descr'");
            h.descr = p.stringLiteral("for 'descr'");
            haveDescr = true;
        } else if (key == "fortran_order") {
            if (haveOrder) fail(name, "header: duplicate 'fortran_order'");
            h.fortranOrder = p.boolean("for 'fortran_order'");
            haveOrder = true;
        } else if (key == "shape") {
            if (haveShape) fail(name, "header: duplicate 'shape'");
            h.shape = p.shapeTuple();
            haveShape = true;
        } else {
            fail(name, "header: unknown key '" + key + "'");
        }
        if (p.peek(',')) {
            p.expect(',', "");
        } else if (!p.peek('}')) {
            fail(name, "header: expected ',' or '}' after '" + key + "'");
        }
    }
    p.expect('}', "closing the header dict");
    if (!p.atEnd()) fail(name, "header: trailing characters after the dict");
    if (!haveDescr || !haveOrder || !haveShape)
        fail(name, "header: missing 'descr', 'fortran_order' or 'shape'");
    return h;
}

}  // namespace

NpyArray parseNpy(std::string_view bytes, const std::string& nameForErrors) {
    const std::string& name = nameForErrors;
    if (bytes.size() < kMagicSize + 2 || std::memcmp(bytes.data(), kMagic, kMagicSize) != 0)
        fail(name, "bad magic (not a .npy file)");
    const auto major = static_cast<unsigned char>(bytes[6]);
    size_t headerLength = 0, headerStart = 0;
    if (major == 1) {
        if (bytes.size() < 10) fail(name, "truncated header length");
        headerLength = static_cast<unsigned char>(bytes[8]) |
                       (static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8);
        headerStart = 10;
    } else if (major == 2 || major == 3) {
        if (bytes.size() < 12) fail(name, "truncated header length");
        for (int i = 3; i >= 0; --i)
            headerLength = (headerLength << 8) | static_cast<unsigned char>(bytes[8 + i]);
        headerStart = 12;
    } else {
        fail(name, "unsupported format version " + std::to_string(major));
    }
    if (headerLength > kMaxHeaderBytes) fail(name, "header too long");
    if (headerLength > bytes.size() - headerStart) fail(name, "truncated header");
    const Header h = parseHeader(bytes.substr(headerStart, headerLength), name);

    size_t itemSize = 0;
    const bool little = hostIsLittleEndian();
    if (h.descr == "<f4" || (little && h.descr == "=f4")) {
        itemSize = 4;
    } else if (h.descr == "<f8" || (little && h.descr == "=f8")) {
        itemSize = 8;
    } else {
        fail(name, "'descr' is '" + h.descr + "', expected little-endian float32 or float64");
    }
    if (!little) fail(name, "big-endian hosts are not supported");
    if (h.fortranOrder) fail(name, "'fortran_order' True is not supported (C order expected)");

    // The product of the non-zero dimensions must fit int64_t too: an empty array such as
    // (2^62, 3, 0) holds no data, but a caller multiplying its dimensions in order would overflow.
    int64_t nonZeroProduct = 1;
    bool empty = false;
    for (int64_t d : h.shape) {
        if (d < 0) fail(name, "'shape' has a negative dimension");
        if (d == 0) {
            empty = true;
            continue;
        }
        if (nonZeroProduct > std::numeric_limits<int64_t>::max() / d)
            fail(name, "'shape' element count overflows");
        nonZeroProduct *= d;
    }
    const size_t count = empty ? 0 : static_cast<size_t>(nonZeroProduct);
    const size_t dataStart = headerStart + headerLength;
    const size_t available = bytes.size() - dataStart;
    if (count > available / itemSize || count * itemSize != available) {
        std::ostringstream msg;
        msg << "'shape' needs " << count << " elements of " << itemSize << " bytes but "
            << available << " data bytes follow the header";
        fail(name, msg.str());
    }
    NpyArray out;
    out.shape = h.shape;
    out.data.resize(count);
    const char* src = bytes.data() + dataStart;
    if (count == 0) {
        // nothing to copy (and data() may be null)
    } else if (itemSize == 4) {
        std::memcpy(out.data.data(), src, count * 4);
    } else {
        for (size_t i = 0; i < count; ++i) {
            double v = 0;
            std::memcpy(&v, src + i * 8, 8);
            out.data[i] = static_cast<float>(v);
        }
    }
    return out;
}

NpyArray readNpy(const std::filesystem::path& path, size_t maxBytes) {
    const std::string bytes = readFileLimited(path, maxBytes);
    return parseNpy(bytes, path.string());
}

void writeNpy(const std::filesystem::path& path, const std::vector<int64_t>& shape,
              const float* data) {
    if (!hostIsLittleEndian()) throw std::runtime_error(path.string() + ": big-endian host");
    if (shape.size() > kMaxDims)
        throw std::runtime_error(path.string() + ": too many dimensions to write");
    size_t count = 1;
    std::string dims;
    for (int64_t d : shape) {
        if (d < 0) throw std::runtime_error(path.string() + ": negative dimension to write");
        const auto ud = static_cast<size_t>(d);
        if (ud != 0 && count > std::numeric_limits<size_t>::max() / 4 / ud)
            throw std::runtime_error(path.string() + ": array too large to write");
        count *= ud;
        if (!dims.empty()) dims += ", ";
        dims += std::to_string(d);
    }
    if (shape.size() == 1) dims += ",";
    if (count > 0 && data == nullptr)
        throw std::runtime_error(path.string() + ": no data to write");
    // NumPy's own layout: version 1.0, the dict padded with spaces and a newline so that the
    // data starts at a multiple of 64 bytes.
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
    const size_t unpadded = kMagicSize + 2 + 2 + header.size() + 1;
    header.append((64 - unpadded % 64) % 64, ' ');
    header += '\n';
    if (header.size() > 0xffff) throw std::runtime_error(path.string() + ": header too long");
    std::string bytes(kMagic, kMagicSize);
    bytes += '\x01';
    bytes += '\x00';
    bytes += static_cast<char>(header.size() & 0xff);
    bytes += static_cast<char>((header.size() >> 8) & 0xff);
    bytes += header;
    if (count > 0) bytes.append(reinterpret_cast<const char*>(data), count * 4);
    writeFileAtomically(path, bytes);
}

namespace {

void requireFinite(const std::vector<float>& values, const std::string& name) {
    for (size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i]))
            throw std::runtime_error(name + ": non-finite value at element " + std::to_string(i));
}

// Bounds the frame count so that sizes computed from it cannot overflow an int.
int checkedFrames(int64_t frames, const std::string& name) {
    if (frames < 1) throw std::runtime_error(name + ": needs at least one frame");
    if (frames > 10'000'000) throw std::runtime_error(name + ": too many frames");
    return static_cast<int>(frames);
}

}  // namespace

FeatureClip featureClipFromNpy(const NpyArray& array, const std::string& nameForErrors) {
    if (array.shape.size() != 2 || array.shape[1] != kFeatureDim)
        throw std::runtime_error(nameForErrors + ": expected HumanML3D features of shape (T, " +
                                 std::to_string(kFeatureDim) + ")");
    FeatureClip clip;
    clip.frames = checkedFrames(array.shape[0], nameForErrors);
    requireFinite(array.data, nameForErrors);
    clip.values = array.data;
    return clip;
}

JointClip jointClipFromNpy(const NpyArray& array, const std::string& nameForErrors) {
    if (array.shape.size() != 3 || array.shape[1] != kNumJoints || array.shape[2] != 3)
        throw std::runtime_error(nameForErrors + ": expected HumanML3D joints of shape (T, " +
                                 std::to_string(kNumJoints) + ", 3)");
    JointClip clip(checkedFrames(array.shape[0], nameForErrors));
    requireFinite(array.data, nameForErrors);
    for (size_t i = 0; i < clip.positions.size(); ++i)
        clip.positions[i] =
            glm::vec3(array.data[3 * i], array.data[3 * i + 1], array.data[3 * i + 2]);
    return clip;
}

FeatureClip readFeatureClip(const std::filesystem::path& path) {
    return featureClipFromNpy(readNpy(path), path.string());
}

JointClip readJointClip(const std::filesystem::path& path) {
    return jointClipFromNpy(readNpy(path), path.string());
}

void writeFeatureClip(const std::filesystem::path& path, const FeatureClip& clip) {
    if (clip.values.size() != static_cast<size_t>(clip.frames) * kFeatureDim)
        throw std::runtime_error(path.string() + ": feature clip size does not match its frames");
    writeNpy(path, {clip.frames, kFeatureDim}, clip.values.data());
}

void writeJointClip(const std::filesystem::path& path, const JointClip& clip) {
    if (clip.positions.size() != static_cast<size_t>(clip.frames) * kNumJoints)
        throw std::runtime_error(path.string() + ": joint clip size does not match its frames");
    std::vector<float> flat(clip.positions.size() * 3);
    for (size_t i = 0; i < clip.positions.size(); ++i) {
        flat[3 * i] = clip.positions[i].x;
        flat[3 * i + 1] = clip.positions[i].y;
        flat[3 * i + 2] = clip.positions[i].z;
    }
    writeNpy(path, {clip.frames, kNumJoints, 3}, flat.data());
}

}  // namespace come

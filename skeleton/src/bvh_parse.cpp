// BVH reader. The hierarchy is read token by token with an explicit stack (no recursion, so deep
// nesting cannot overflow the C++ stack); the motion section line by line, so that a frame with too
// few or too many values is reported at its own line.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/bvh.hpp"

namespace come {

namespace {

bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}
bool isBlank(char c) {
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

bool equalsNoCase(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i])))
            return false;
    return true;
}

// A token as it appears in messages: quoted and cut short, non-printable bytes escaped.
std::string quoteToken(std::string_view token) {
    std::string out = "'";
    const std::size_t n = std::min<std::size_t>(token.size(), 40);
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char c = static_cast<unsigned char>(token[i]);
        if (c >= 0x20 && c < 0x7f) {
            out += static_cast<char>(c);
        } else {
            static const char* hex = "0123456789abcdef";
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    if (token.size() > n) out += "...";
    return out + "'";
}

using Line = std::int64_t;  // 64 bits: parseBvh takes any text, not only bounded files

class BvhParser {
  public:
    BvhParser(std::string_view text, const std::string& name, const BvhLimits& limits)
        : text_(text), name_(name), limits_(limits) {
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
    }

    BvhClip parse() {
        BvhClip clip;
        const auto head = next();
        if (!equalsNoCase(head, "HIERARCHY"))
            fail(tokenLine_, "expected HIERARCHY at the start, found " +
                                 (head.empty() ? std::string("end of file") : quoteToken(head)));
        for (;;) {
            const auto tok = next();
            if (equalsNoCase(tok, "ROOT")) {
                parseRoot(clip);
            } else if (equalsNoCase(tok, "MOTION")) {
                break;
            } else if (tok.empty()) {
                fail(line_, "end of file before MOTION");
            } else {
                fail(tokenLine_, "expected ROOT or MOTION, found " + quoteToken(tok));
            }
        }
        if (clip.joints.empty()) fail(tokenLine_, "MOTION before any ROOT joint");
        parseMotion(clip);
        return clip;
    }

  private:
    [[noreturn]] void fail(Line line, const std::string& message) const {
        throw std::runtime_error(name_ + ":" + std::to_string(line) + ": " + message);
    }

    // Consumes one line break at pos_ ("\n", "\r\n" or a lone "\r") and counts it.
    bool consumeLineBreak() {
        if (pos_ >= text_.size()) return false;
        if (text_[pos_] == '\n') {
            ++pos_;
        } else if (text_[pos_] == '\r') {
            ++pos_;
            if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
        } else {
            return false;
        }
        ++line_;
        return true;
    }

    // The next whitespace-separated token, across lines; empty at the end of the text.
    std::string_view next() {
        for (;;) {
            while (pos_ < text_.size() && isBlank(text_[pos_])) ++pos_;
            if (!consumeLineBreak()) break;
        }
        tokenLine_ = line_;
        const std::size_t start = pos_;
        while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
        return text_.substr(start, pos_ - start);
    }

    // The rest of the current line (without its line break, which stays unconsumed).
    std::string_view restOfLine() {
        const std::size_t start = pos_;
        while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
        return text_.substr(start, pos_ - start);
    }

    static std::string_view trim(std::string_view s) {
        while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
        while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
        return s;
    }

    // A finite decimal number ("12", "-1.5e-05", "+3"); NaN, infinities and hex are refused.
    double parseDouble(std::string_view token, Line line, const std::string& what) const {
        std::string_view t = token;
        if (!t.empty() && t.front() == '+') t.remove_prefix(1);
        double value = 0.0;
        const auto* end = t.data() + t.size();
        const auto result = std::from_chars(t.data(), end, value, std::chars_format::general);
        if (t.empty() || result.ec == std::errc::invalid_argument || result.ptr != end)
            fail(line, what + ": malformed number " + quoteToken(token));
        if (result.ec == std::errc::result_out_of_range) {
            // Underflow is harmless (the value is 0 for a float); overflow is not.
            if (!isDenormalSized(t))
                fail(line, what + ": number out of range " + quoteToken(token));
            value = 0.0;
        }
        if (!std::isfinite(value)) fail(line, what + ": number not finite " + quoteToken(token));
        return value;
    }

    // An out-of-range literal is tiny when its exponent is negative ("1e-400").
    static bool isDenormalSized(std::string_view t) {
        const auto e = t.find_first_of("eE");
        return e != std::string_view::npos && e + 1 < t.size() && t[e + 1] == '-';
    }

    float parseFloat(std::string_view token, Line line, const std::string& what) const {
        const double value = parseDouble(token, line, what);
        if (std::fabs(value) > std::numeric_limits<float>::max())
            fail(line, what + ": number out of float range " + quoteToken(token));
        return static_cast<float>(value);
    }

    // The hot path of a motion section: no message is built unless the value is bad.
    float parseMotionValue(std::string_view token, std::int64_t frame, std::int64_t index) const {
        float value = 0.0f;
        const auto* end = token.data() + token.size();
        const auto result = std::from_chars(token.data(), end, value, std::chars_format::general);
        if (result.ec == std::errc() && result.ptr == end && std::isfinite(value)) return value;
        return parseFloat(token, lineNumber_,
                          "frame " + std::to_string(frame) + " value " + std::to_string(index));
    }

    std::int64_t parseInteger(std::string_view token, Line line, const std::string& what) const {
        std::int64_t value = 0;
        const auto* end = token.data() + token.size();
        const auto result = std::from_chars(token.data(), end, value);
        if (token.empty() || result.ptr != end)
            fail(line, what + ": malformed integer " + quoteToken(token));
        if (result.ec == std::errc::result_out_of_range)
            fail(line, what + ": integer out of range " + quoteToken(token));
        return value;
    }

    glm::vec3 parseVec3(const std::string& what) {
        glm::vec3 v{0.0f};
        for (int i = 0; i < 3; ++i) {
            const auto tok = next();
            if (tok.empty()) fail(line_, what + ": end of file inside OFFSET");
            v[i] = parseFloat(tok, tokenLine_, what);
        }
        return v;
    }

    // "ROOT name" / "JOINT name": the name is the rest of the line (names with spaces exist in
    // the wild); a '{' at the end of that line opens the block.
    void beginJoint(BvhClip& clip, int parent, std::string_view keyword) {
        const Line line = tokenLine_;
        if (static_cast<int>(clip.joints.size()) >= limits_.maxJoints)
            fail(line, "more than " + std::to_string(limits_.maxJoints) + " joints");
        if (static_cast<int>(open_.size()) >= limits_.maxDepth)
            fail(line, "joints nested deeper than " + std::to_string(limits_.maxDepth));
        std::string_view name = trim(restOfLine());
        bool braceOpened = false;
        if (!name.empty() && name.back() == '{') {
            name.remove_suffix(1);
            name = trim(name);
            braceOpened = true;
        }
        if (name.empty()) fail(line, std::string(keyword) + " without a joint name");
        if (name.find_first_of("{}") != std::string_view::npos)
            fail(line, "joint name " + quoteToken(name) + " contains a brace");
        BvhJoint joint;
        joint.parent = parent;
        // Runs of blanks inside a name become one space.
        for (char c : name) {
            if (isBlank(c)) {
                if (joint.name.back() != ' ') joint.name += ' ';
            } else {
                joint.name += c;
            }
        }
        if (!braceOpened) {
            const auto tok = next();
            if (tok != "{")
                fail(tokenLine_, "expected '{' after " + std::string(keyword) + " " +
                                     quoteToken(joint.name) + ", found " +
                                     (tok.empty() ? std::string("end of file") : quoteToken(tok)));
        }
        clip.joints.push_back(std::move(joint));
        open_.push_back(static_cast<int>(clip.joints.size()) - 1);
        hasOffset_.push_back(false);
        hasChannels_.push_back(false);
    }

    void parseChannels(BvhJoint& joint, const std::string& label) {
        const auto countTok = next();
        const Line line = tokenLine_;
        if (countTok.empty()) fail(line_, label + ": end of file inside CHANNELS");
        const auto count = parseInteger(countTok, line, label + " CHANNELS count");
        if (count < 0 || count > limits_.maxChannelsPerJoint || count > 6)
            fail(line, label + ": CHANNELS count " + std::to_string(count) + " outside 0.." +
                           std::to_string(std::min(limits_.maxChannelsPerJoint, 6)));
        unsigned seen = 0;
        for (std::int64_t i = 0; i < count; ++i) {
            const auto tok = next();
            if (tok.empty()) fail(line_, label + ": end of file inside CHANNELS");
            static const char* names[] = {"Xposition", "Yposition", "Zposition",
                                          "Xrotation", "Yrotation", "Zrotation"};
            int found = -1;
            for (int c = 0; c < 6; ++c)
                if (equalsNoCase(tok, names[c])) found = c;
            if (found < 0)
                fail(tokenLine_, label + ": unknown channel " + quoteToken(tok) + " (expected " +
                                     std::to_string(count) + " channel names)");
            if (seen & (1u << found))
                fail(tokenLine_, label + ": channel " + quoteToken(tok) + " repeated");
            seen |= 1u << found;
            joint.channels.push_back(static_cast<BvhChannel>(found));
        }
    }

    void parseEndSite(BvhJoint& joint, const std::string& label) {
        const Line line = tokenLine_;
        const auto site = next();
        if (!equalsNoCase(site, "Site"))
            fail(tokenLine_, "expected 'Site' after 'End', found " + quoteToken(site));
        if (joint.hasEndSite) fail(line, label + ": second End Site");
        auto tok = next();
        if (tok != "{") fail(tokenLine_, "expected '{' after End Site, found " + quoteToken(tok));
        tok = next();
        if (!equalsNoCase(tok, "OFFSET"))
            fail(tokenLine_, label + " End Site: expected OFFSET, found " + quoteToken(tok));
        joint.endSiteOffset = parseVec3(label + " End Site OFFSET");
        tok = next();
        if (tok != "}")
            fail(tokenLine_, label + " End Site: expected '}', found " + quoteToken(tok));
        joint.hasEndSite = true;
    }

    void parseRoot(BvhClip& clip) {
        beginJoint(clip, -1, "ROOT");
        while (!open_.empty()) {
            const int j = open_.back();
            const std::string label = "joint " + quoteToken(clip.joints[j].name);
            const auto tok = next();
            if (tok.empty()) {
                fail(line_, "end of file inside " + label + " (missing '}')");
            } else if (equalsNoCase(tok, "OFFSET")) {
                if (hasOffset_.back()) fail(tokenLine_, label + ": second OFFSET");
                hasOffset_.back() = true;
                clip.joints[j].offset = parseVec3(label + " OFFSET");
            } else if (equalsNoCase(tok, "CHANNELS")) {
                if (hasChannels_.back()) fail(tokenLine_, label + ": second CHANNELS line");
                hasChannels_.back() = true;
                parseChannels(clip.joints[j], label);
            } else if (equalsNoCase(tok, "JOINT")) {
                if (!hasOffset_.back()) fail(tokenLine_, label + ": JOINT before OFFSET");
                beginJoint(clip, j, "JOINT");
            } else if (equalsNoCase(tok, "End")) {
                parseEndSite(clip.joints[j], label);
            } else if (tok == "}") {
                if (!hasOffset_.back()) fail(tokenLine_, label + " has no OFFSET");
                open_.pop_back();
                hasOffset_.pop_back();
                hasChannels_.pop_back();
            } else {
                fail(tokenLine_, "unexpected " + quoteToken(tok) + " inside " + label);
            }
        }
    }

    // Reads the next non-blank line into `line` (without its break); false at the end of text.
    bool nextLine(std::string_view& line) {
        while (pos_ < text_.size()) {
            line = restOfLine();
            lineNumber_ = line_;
            consumeLineBreak();
            if (!trim(line).empty()) return true;
        }
        return false;
    }

    // "Frames: 12", "Frame Time: 0.0333", tolerating any case, missing or extra spaces, ':' or '='.
    // Returns the text after the label and its separator, or false when `line` is another label.
    static bool matchLabel(std::string_view line, std::string_view label, std::string_view& value) {
        std::size_t i = 0;
        for (char want : label) {
            if (want == ' ') {
                while (i < line.size() && isBlank(line[i])) ++i;
                continue;
            }
            if (i >= line.size() || std::tolower(static_cast<unsigned char>(line[i])) != want)
                return false;
            ++i;
        }
        while (i < line.size() && isBlank(line[i])) ++i;
        if (i < line.size() && (line[i] == ':' || line[i] == '=')) ++i;
        value = trim(line.substr(i));
        return true;
    }

    void parseMotion(BvhClip& clip) {
        const Line motionLine = tokenLine_;
        const auto extra = trim(restOfLine());
        if (!extra.empty()) fail(motionLine, "unexpected " + quoteToken(extra) + " after MOTION");
        std::string_view line, value;
        if (!nextLine(line)) fail(line_, "end of file: missing 'Frames:' line");
        if (!matchLabel(line, "frames", value))
            fail(lineNumber_, "expected 'Frames: N', found " + quoteToken(trim(line)));
        const auto frames = parseInteger(value, lineNumber_, "Frames");
        if (frames < 0) fail(lineNumber_, "negative frame count " + std::to_string(frames));
        if (frames > limits_.maxFrames)
            fail(lineNumber_, "Frames: " + std::to_string(frames) + " exceeds the limit of " +
                                  std::to_string(limits_.maxFrames) + " frames");
        const std::int64_t channels = clip.channelCount();
        // No byte count below bounds a motion without channels: its own, tighter limit does.
        if (channels == 0 && frames > limits_.maxFramesWithoutChannels)
            fail(lineNumber_, "Frames: " + std::to_string(frames) +
                                  " without any channels exceeds the limit of " +
                                  std::to_string(limits_.maxFramesWithoutChannels) + " frames");
        if (frames > std::numeric_limits<int>::max() ||
            (channels > 0 && frames > limits_.maxValues / channels))
            fail(lineNumber_, "Frames: " + std::to_string(frames) + " x " +
                                  std::to_string(channels) + " channels exceeds the limit of " +
                                  std::to_string(limits_.maxValues) + " values");
        const Line framesLine = lineNumber_;
        if (!nextLine(line)) fail(line_, "end of file: missing 'Frame Time:' line");
        if (!matchLabel(line, "frame time", value))
            fail(lineNumber_, "expected 'Frame Time: seconds', found " + quoteToken(trim(line)));
        const double frameTime = parseDouble(value, lineNumber_, "Frame Time");
        if (!(frameTime > 0.0))
            fail(lineNumber_, "Frame Time must be positive, found " + quoteToken(value));
        // Every value but the last takes at least two bytes (a digit and a separator), so a count
        // the rest of the file cannot hold is refused before any allocation.
        const std::int64_t values = frames * channels;
        const auto remaining = static_cast<std::int64_t>(text_.size() - pos_);
        if (values > (remaining + 1) / 2)
            fail(framesLine, "Frames: " + std::to_string(frames) + " x " +
                                 std::to_string(channels) + " channels needs at least " +
                                 std::to_string(2 * values - 1) + " bytes but only " +
                                 std::to_string(remaining) + " follow (truncated file?)");
        clip.frames = static_cast<int>(frames);
        clip.frameTime = frameTime;
        clip.motion.resize(static_cast<std::size_t>(values));

        float* out = clip.motion.data();
        std::int64_t frame = 0;
        while (nextLine(line)) {
            if (frame >= frames)
                fail(lineNumber_, "more frame lines than 'Frames: " + std::to_string(frames) + "'");
            std::int64_t count = 0;
            std::size_t i = 0;
            for (;;) {
                while (i < line.size() && isSpace(line[i])) ++i;
                if (i >= line.size()) break;
                const std::size_t start = i;
                while (i < line.size() && !isSpace(line[i])) ++i;
                if (count >= channels)
                    fail(lineNumber_, "frame " + std::to_string(frame) + " has more than " +
                                          std::to_string(channels) + " values");
                out[count] = parseMotionValue(line.substr(start, i - start), frame, count);
                ++count;
            }
            if (count != channels)
                fail(lineNumber_, "frame " + std::to_string(frame) + " has " +
                                      std::to_string(count) + " values, expected " +
                                      std::to_string(channels));
            out += channels;
            ++frame;
        }
        if (frame < frames && channels > 0)
            fail(line_, "file ends after " + std::to_string(frame) + " of " +
                            std::to_string(frames) + " frames (truncated?)");
    }

    std::string_view text_;
    const std::string& name_;
    const BvhLimits& limits_;
    std::size_t pos_ = 0;
    Line line_ = 1;          // line of pos_
    Line tokenLine_ = 1;     // line where the last token started
    Line lineNumber_ = 1;    // line of the last line nextLine returned
    std::vector<int> open_;  // joints whose block is open, outermost first
    std::vector<bool> hasOffset_, hasChannels_;
};

}  // namespace

BvhClip parseBvh(std::string_view text, const std::string& nameForErrors, const BvhLimits& limits) {
    return BvhParser(text, nameForErrors, limits).parse();
}

BvhClip readBvh(const std::filesystem::path& path, const BvhLimits& limits) {
    const std::string text = readFileLimited(path, limits.maxFileBytes);
    return parseBvh(text, path.string(), limits);
}

}  // namespace come

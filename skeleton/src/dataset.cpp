#include "come/skeleton/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/npy.hpp"

namespace fs = std::filesystem;

namespace come {

namespace {

constexpr size_t kMaxTextBytes = 1 << 20;
constexpr size_t kMaxSplitBytes = size_t(64) << 20;
constexpr size_t kMaxLines = 1000;

std::string where(const std::string& name, int line) {
    return name + ":" + std::to_string(line) + ": ";
}

std::vector<std::string> splitOn(const std::string& s, char sep) {
    std::vector<std::string> parts;
    size_t from = 0;
    for (size_t at = s.find(sep); at != std::string::npos; at = s.find(sep, from)) {
        parts.push_back(s.substr(from, at - from));
        from = at + 1;
    }
    parts.push_back(s.substr(from));
    return parts;
}

// Python's float() of a HumanML3D time field, NaN mapped to 0 as HumanML3D does.
float parseSeconds(const std::string& field, const std::string& at) {
    std::string s = field;
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
    if (s == "nan" || s == "NaN") return 0.0f;
    char* end = nullptr;
    const double v = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v < 0.0 || v > 1e6)
        throw std::runtime_error(at + "time \"" + field + "\" is not a number of seconds >= 0");
    return static_cast<float>(v);
}

std::string stripLine(std::string line) {
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' '))
        line.pop_back();
    return line;
}

}  // namespace

int64_t MotionDataset::totalFrames() const {
    int64_t n = 0;
    for (const auto& item : items) n += item.frames();
    return n;
}

uint64_t uniformBelow(std::mt19937_64& rng, uint64_t bound) {
    if (bound <= 1) return 0;
    const uint64_t limit =
        std::numeric_limits<uint64_t>::max() - std::numeric_limits<uint64_t>::max() % bound;
    uint64_t x;
    do x = rng();
    while (x >= limit);
    return x % bound;
}

std::vector<DatasetText> parseTexts(const std::string& text, const std::string& name) {
    std::vector<DatasetText> out;
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
        ++number;
        const std::string line = stripLine(raw);
        if (line.empty()) continue;
        if (out.size() >= kMaxLines)
            throw std::runtime_error(where(name, number) + "too many lines");
        const auto fields = splitOn(line, '#');
        if (fields.size() != 4)
            throw std::runtime_error(where(name, number) +
                                     "expected caption#tokens#start#end, found " +
                                     std::to_string(fields.size()) + " '#'-separated fields");
        DatasetText t;
        t.caption = fields[0];
        if (t.caption.empty() || t.caption.size() > 2000)
            throw std::runtime_error(where(name, number) + "caption must have 1..2000 characters");
        for (const std::string& token : splitOn(fields[1], ' ')) {
            if (token.empty()) continue;
            const size_t slash = token.rfind('/');
            if (slash == std::string::npos || slash == 0 || slash + 1 == token.size())
                throw std::runtime_error(where(name, number) + "token \"" + token +
                                         "\" is not word/POS");
            t.tokens.push_back(token);
        }
        const std::string at = where(name, number);
        t.start = parseSeconds(fields[2], at);
        t.end = parseSeconds(fields[3], at);
        if (!(t.start == 0.0f && t.end == 0.0f) && t.end <= t.start)
            throw std::runtime_error(at + "sub-clip end must be after its start");
        out.push_back(std::move(t));
    }
    if (out.empty()) throw std::runtime_error(name + ": no caption lines");
    return out;
}

std::vector<std::string> parseSplitIds(const std::string& text, const std::string& name,
                                       size_t maxIds) {
    std::vector<std::string> ids;
    std::set<std::string> seen;
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
        ++number;
        std::string id = stripLine(raw);
        while (!id.empty() && std::isspace(static_cast<unsigned char>(id.front())))
            id.erase(id.begin());
        if (id.empty()) continue;
        if (id.size() > 128 ||
            !std::all_of(id.begin(), id.end(),
                         [](char c) {
                             return std::isalnum(static_cast<unsigned char>(c)) || c == '_' ||
                                    c == '-' || c == '.';
                         }) ||
            id == "." || id == "..")
            throw std::runtime_error(where(name, number) + "id \"" + id.substr(0, 64) +
                                     "\" must be 1..128 characters of [A-Za-z0-9_.-]");
        if (!seen.insert(id).second)
            throw std::runtime_error(where(name, number) + "id \"" + id + "\" listed twice");
        if (ids.size() >= maxIds)
            throw std::runtime_error(where(name, number) + "more than " + std::to_string(maxIds) +
                                     " ids");
        ids.push_back(std::move(id));
    }
    return ids;
}

std::map<std::string, std::pair<std::string, std::string>> parseLabels(const std::string& text,
                                                                       const std::string& name) {
    std::map<std::string, std::pair<std::string, std::string>> out;
    std::istringstream in(text);
    std::string raw;
    int number = 0, idCol = -1, contentCol = -1, styleCol = -1;
    size_t columns = 0;
    while (std::getline(in, raw)) {
        ++number;
        const std::string line = stripLine(raw);
        if (line.empty()) continue;
        const auto fields = splitOn(line, '\t');
        if (idCol < 0) {
            for (size_t i = 0; i < fields.size(); ++i) {
                if (fields[i] == "id") idCol = static_cast<int>(i);
                if (fields[i] == "content") contentCol = static_cast<int>(i);
                if (fields[i] == "style") styleCol = static_cast<int>(i);
            }
            if (idCol < 0 || contentCol < 0 || styleCol < 0)
                throw std::runtime_error(where(name, number) +
                                         "header needs id, content and style columns");
            columns = fields.size();
            continue;
        }
        if (fields.size() != columns)
            throw std::runtime_error(where(name, number) + "expected " + std::to_string(columns) +
                                     " tab-separated fields, found " +
                                     std::to_string(fields.size()));
        if (out.size() > 10'000'000)
            throw std::runtime_error(where(name, number) + "too many rows");
        out[fields[idCol]] = {fields[contentCol], fields[styleCol]};
    }
    if (idCol < 0) throw std::runtime_error(name + ": empty labels file");
    return out;
}

MotionDataset loadMotionDataset(const fs::path& dir, const std::string& split,
                                const DatasetOptions& options) {
    if (split.empty() || split.find('/') != std::string::npos ||
        split.find("..") != std::string::npos)
        throw std::runtime_error("dataset: bad split name \"" + split + "\"");
    MotionDataset data;
    data.dir = dir;
    data.split = split;
    const fs::path splitFile = dir / (split + ".txt");
    const auto ids = parseSplitIds(readFileLimited(splitFile, kMaxSplitBytes), splitFile.string(),
                                   options.maxIds);
    std::error_code ec;
    if (fs::exists(dir / "Mean.npy", ec) && fs::exists(dir / "Std.npy", ec))
        data.stats = loadNormalizationStats(dir / "Mean.npy", dir / "Std.npy");
    std::map<std::string, std::pair<std::string, std::string>> labels;
    if (fs::exists(dir / "labels.tsv", ec))
        labels = parseLabels(readFileLimited(dir / "labels.tsv", kMaxSplitBytes),
                             (dir / "labels.tsv").string());
    int64_t total = 0;
    for (const std::string& id : ids) {
        const fs::path motionPath = dir / "new_joint_vecs" / (id + ".npy");
        const fs::path textPath = dir / "texts" / (id + ".txt");
        if (!fs::exists(motionPath, ec) || !fs::exists(textPath, ec)) {
            data.warnings.push_back(id + ": motion or text file missing, skipped");
            continue;
        }
        const auto texts = parseTexts(readFileLimited(textPath, kMaxTextBytes), textPath.string());
        FeatureClip motion;
        int frames = 0;
        if (options.loadFeatures) {
            motion = readFeatureClip(motionPath);
            frames = motion.frames;
        } else {
            const NpyArray header = readNpy(motionPath);  // bounded; shape checked below
            motion = featureClipFromNpy(header, motionPath.string());
            frames = motion.frames;
            motion = FeatureClip();
        }
        if (frames < options.minFrames || (options.dropLonger && frames >= 200)) {
            data.warnings.push_back(id + ": " + std::to_string(frames) + " frames, skipped");
            continue;
        }
        const bool mirrored = id.size() > 1 && id[0] == 'M';
        std::pair<std::string, std::string> label;
        if (auto it = labels.find(id); it != labels.end())
            label = it->second;
        else if (auto jt = labels.find(mirrored ? id.substr(1) : id); jt != labels.end())
            label = jt->second;
        const auto slice = [&](int start, int end) {
            FeatureClip out;
            if (!options.loadFeatures) return out;
            out = FeatureClip(end - start);
            std::copy(motion.frame(start),
                      motion.frame(start) + static_cast<size_t>(end - start) * kFeatureDim,
                      out.values.begin());
            return out;
        };
        DatasetItem whole;
        whole.name = id;
        whole.id = id;
        whole.mirrored = mirrored;
        whole.endFrame = frames;
        whole.content = label.first;
        whole.style = label.second;
        std::vector<DatasetItem> subClips;
        int lineNumber = 0;
        for (const DatasetText& t : texts) {
            ++lineNumber;
            if (t.start == 0.0f && t.end == 0.0f) {
                whole.texts.push_back(t);
                continue;
            }
            const int start = static_cast<int>(std::floor(t.start * kFps));
            const int end = std::min(frames, static_cast<int>(std::floor(t.end * kFps)));
            if (end - start < options.minFrames || (options.dropLonger && end - start >= 200)) {
                data.warnings.push_back(id + "#" + std::to_string(lineNumber) + ": sub-clip of " +
                                        std::to_string(std::max(0, end - start)) +
                                        " frames, skipped");
                continue;
            }
            DatasetItem sub = whole;
            sub.name = id + "#" + std::to_string(lineNumber);
            sub.texts = {t};
            sub.startFrame = start;
            sub.endFrame = end;
            subClips.push_back(std::move(sub));
        }
        for (DatasetItem* item : {&whole}) {
            if (item->texts.empty()) continue;
            total += item->frames();
            item->features = slice(item->startFrame, item->endFrame);
            data.items.push_back(std::move(*item));
        }
        for (DatasetItem& sub : subClips) {
            total += sub.frames();
            sub.features = slice(sub.startFrame, sub.endFrame);
            data.items.push_back(std::move(sub));
        }
        if (total > options.maxTotalFrames)
            throw std::runtime_error(splitFile.string() + ": more than " +
                                     std::to_string(options.maxTotalFrames) + " frames in total");
    }
    return data;
}

FrameWindow trainingWindow(int frames, std::mt19937_64& rng, int maxFrames, int minFrames) {
    if (frames <= 0) return {};
    int length = std::min(frames, maxFrames) / 4 * 4;
    if (uniformBelow(rng, 3) == 2) length -= 4;  // HumanML3D's coin: single, single, double
    length = std::min(std::max(length, minFrames), frames);
    const int start =
        static_cast<int>(uniformBelow(rng, static_cast<uint64_t>(frames - length) + 1));
    return {start, length};
}

FrameWindow evaluationWindow(int frames, int maxFrames, int minFrames) {
    if (frames <= 0) return {};
    int length = std::min(std::max(std::min(frames, maxFrames) / 4 * 4, minFrames), frames);
    return {(frames - length) / 2, length};
}

std::string datasetName(const std::filesystem::path& dir) {
    std::filesystem::path p = dir.lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // a trailing separator
    if (p.filename().empty() || p.filename() == "." || p.filename() == "..")
        p = std::filesystem::absolute(p).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
    return p.filename().string();
}

}  // namespace come

// A folder of takes and a captions table -> ImportTakes for dataset_import.
#include "come/skeleton/takes_import.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/captions.hpp"
#include "come/skeleton/json_fields.hpp"
#include "come/skeleton/motion_file.hpp"

namespace fs = std::filesystem;

namespace come {
namespace {

constexpr size_t kMaxCaptionTableBytes = 64u << 20;
constexpr size_t kMaxTakes = 200000;
constexpr size_t kMaxCaptionBytes = 1000;

// One CSV record (RFC 4180: quoted fields, "" inside quotes, commas and newlines in quotes).
// Returns false at the end of the text; `line` counts the lines the record started on.
bool nextCsvRecord(std::string_view text, size_t& at, std::vector<std::string>& fields, int& line,
                   const std::string& name) {
    fields.clear();
    if (at >= text.size()) return false;
    std::string field;
    bool quoted = false, wasQuoted = false;
    const int startLine = line;
    for (; at < text.size(); ++at) {
        const char c = text[at];
        if (quoted) {
            if (c == '"' && at + 1 < text.size() && text[at + 1] == '"') {
                field += '"';
                ++at;
            } else if (c == '"') {
                quoted = false;
            } else {
                if (c == '\n') ++line;
                field += c;
            }
        } else if (c == '"' && field.empty() && !wasQuoted) {
            quoted = wasQuoted = true;
        } else if (c == ',') {
            fields.push_back(field);
            field.clear();
            wasQuoted = false;
        } else if (c == '\n' || c == '\r') {
            if (c == '\r' && at + 1 < text.size() && text[at + 1] == '\n') ++at;
            ++at;
            ++line;
            break;
        } else {
            field += c;
        }
    }
    if (quoted)
        throw std::runtime_error(name + ":" + std::to_string(startLine) +
                                 ": a quoted field is not closed");
    fields.push_back(field);
    return true;
}

std::string trimmed(const std::string& s) {
    const auto a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return {};
    return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

// Seconds from a table cell ("" is 0); nullopt for anything that is not a finite number >= 0.
std::optional<double> secondsCell(const std::string& cell) {
    if (cell.empty()) return 0.0;
    try {
        size_t used = 0;
        const double v = std::stod(cell, &used);
        if (used != cell.size() || !std::isfinite(v) || v < 0) return std::nullopt;
        return v;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

// A row's checks shared by both formats; false (with a problem line) for a row to leave out.
bool usableRow(const TakeCaptionRow& row, std::vector<std::string>& problems) {
    const auto refuse = [&](const std::string& why) {
        problems.push_back("skipped caption at " + row.where + ": " + why);
        return false;
    };
    if (row.file.empty()) return refuse("no file");
    if (trimmed(row.text).empty()) return refuse("empty caption");
    if (row.text.size() > kMaxCaptionBytes) return refuse("caption longer than 1000 bytes");
    // The dataset's text lines are "caption#tags#start#end", one per line.
    if (row.text.find_first_of("#\r\n") != std::string::npos)
        return refuse("a caption may not hold '#' or a line break");
    if (row.end != 0.0 && row.end <= row.start) return refuse("end is not after start");
    if (!row.split.empty() && row.split != "train" && row.split != "val" && row.split != "test")
        return refuse("split must be train, val or test, not '" + row.split + "'");
    return true;
}

std::vector<TakeCaptionRow> readCsv(std::string_view text, const std::string& name,
                                    std::vector<std::string>& problems) {
    size_t at = 0;
    int line = 1;
    std::vector<std::string> fields;
    if (!nextCsvRecord(text, at, fields, line, name))
        throw std::runtime_error(name + ": empty (a header row naming file and caption is needed)");
    std::map<std::string, size_t> column;
    for (size_t i = 0; i < fields.size(); ++i) {
        std::string key = trimmed(fields[i]);
        std::transform(key.begin(), key.end(), key.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        static const std::set<std::string> known = {"file",    "caption", "start", "end",
                                                    "content", "style",   "split"};
        if (!known.count(key))
            throw std::runtime_error(name + ":1: unknown column '" + key +
                                     "' (file, caption, start, end, content, style, split)");
        if (!column.emplace(key, i).second)
            throw std::runtime_error(name + ":1: column '" + key + "' appears twice");
    }
    if (!column.count("file") || !column.count("caption"))
        throw std::runtime_error(name + ":1: the header must name the columns file and caption");
    std::vector<TakeCaptionRow> rows;
    for (int record = line; nextCsvRecord(text, at, fields, line, name); record = line) {
        if (fields.size() == 1 && trimmed(fields[0]).empty()) continue;  // a blank line
        const std::string where = name + ":" + std::to_string(record);
        if (fields.size() != column.size()) {
            problems.push_back("skipped caption at " + where + ": " +
                               std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(column.size()));
            continue;
        }
        const auto cell = [&](const char* key) {
            const auto it = column.find(key);
            return it == column.end() ? std::string() : trimmed(fields[it->second]);
        };
        TakeCaptionRow row;
        row.where = where;
        row.file = cell("file");
        row.text = cell("caption");
        row.content = cell("content");
        row.style = cell("style");
        row.split = cell("split");
        const auto start = secondsCell(cell("start")), end = secondsCell(cell("end"));
        if (!start || !end) {
            problems.push_back("skipped caption at " + where +
                               ": start and end must be seconds >= 0");
            continue;
        }
        row.start = *start;
        row.end = *end;
        if (usableRow(row, problems)) rows.push_back(std::move(row));
        if (rows.size() > kMaxTakes)
            throw std::runtime_error(name + ": more than 200,000 captions");
    }
    return rows;
}

std::vector<TakeCaptionRow> readJson(std::string_view text, const std::string& name,
                                     std::vector<std::string>& problems) {
    const nlohmann::json root = json_fields::parseStrict(text, name, 8);
    if (!root.is_object() || !root.contains("takes") || !root["takes"].is_array())
        json_fields::fail(name, "takes", "expected {\"takes\": [...]}");
    json_fields::checkKeys(root, {"takes"}, name, "");
    if (root["takes"].size() > kMaxTakes) json_fields::fail(name, "takes", "more than 200,000");
    std::vector<TakeCaptionRow> rows;
    for (size_t i = 0; i < root["takes"].size(); ++i) {
        const nlohmann::json& take = root["takes"][i];
        const std::string at = "takes[" + std::to_string(i) + "]";
        if (!take.is_object()) json_fields::fail(name, at, "expected an object");
        json_fields::checkKeys(take, {"file", "captions", "content", "style", "split"}, name,
                               at + ".");
        TakeCaptionRow base;
        base.file = json_fields::optionalString(take, "file", name);
        base.content = json_fields::optionalString(take, "content", name);
        base.style = json_fields::optionalString(take, "style", name);
        base.split = json_fields::optionalString(take, "split", name);
        if (!take.contains("captions") || !take["captions"].is_array())
            json_fields::fail(name, at + ".captions", "expected a list of captions");
        for (size_t k = 0; k < take["captions"].size(); ++k) {
            const nlohmann::json& c = take["captions"][k];
            TakeCaptionRow row = base;
            row.where = name + ": " + at + ".captions[" + std::to_string(k) + "]";
            if (c.is_string()) {
                row.text = c.get<std::string>();
            } else if (c.is_object()) {
                json_fields::checkKeys(c, {"text", "start", "end"}, name,
                                       at + ".captions[" + std::to_string(k) + "].");
                row.text = json_fields::optionalString(c, "text", name);
                bool badTime = false;
                for (const char* key : {"start", "end"}) {
                    if (!c.contains(key)) continue;
                    if (!c[key].is_number() || !std::isfinite(c[key].get<double>()) ||
                        c[key].get<double>() < 0) {
                        badTime = true;
                        break;
                    }
                    (key[0] == 's' ? row.start : row.end) = c[key].get<double>();
                }
                if (badTime) {
                    problems.push_back("skipped caption at " + row.where +
                                       ": start and end must be seconds >= 0");
                    continue;
                }
            } else {
                json_fields::fail(name, at + ".captions[" + std::to_string(k) + "]",
                                  "expected a string or {\"text\", \"start\", \"end\"}");
            }
            if (usableRow(row, problems)) rows.push_back(std::move(row));
        }
    }
    return rows;
}

bool matches(const std::string& pattern, const std::string& relative) {
    if (pattern.find('/') == std::string::npos) {
        const std::string name = fs::path(relative).filename().string();
        return fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
    }
    return fnmatch(pattern.c_str(), relative.c_str(), FNM_PATHNAME) == 0;
}

// "t_" + the relative path without its extension, lower case, other characters as '_'.
std::string takeId(const std::string& relative) {
    std::string stem = fs::path(relative).replace_extension().generic_string();
    std::string id = "t_";
    for (unsigned char c : stem)
        id += std::isalnum(c) ? static_cast<char>(std::tolower(c)) : (c == '-' ? '-' : '_');
    return id;
}

// "lemma/POS" from the lexicon where it knows the word, else "word/OTHER".
std::string tagsFor(const CaptionTable* lexicon, const std::string& sentence) {
    std::string out;
    for (const std::string& w : captionWords(sentence)) {
        if (!out.empty()) out += ' ';
        if (lexicon) {
            const auto it = lexicon->lexicon.find(w);
            if (it != lexicon->lexicon.end()) {
                out += it->second.first + "/" + it->second.second;
                continue;
            }
        }
        out += w + "/OTHER";
    }
    return out;
}

}  // namespace

std::vector<TakeCaptionRow> parseTakeCaptions(std::string_view text, const std::string& name,
                                              bool json, std::vector<std::string>& problems) {
    if (text.size() > kMaxCaptionTableBytes)
        throw std::runtime_error(name + ": a captions table is at most 64 MiB");
    return json ? readJson(text, name, problems) : readCsv(text, name, problems);
}

std::vector<TakeCaptionRow> readTakeCaptions(const fs::path& path,
                                             std::vector<std::string>& problems) {
    const std::string text = readFileLimited(path, kMaxCaptionTableBytes);
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".csv" || ext == ".json")
        return parseTakeCaptions(text, path.string(), ext == ".json", problems);
    throw std::runtime_error(path.string() + ": a captions table is .csv or .json");
}

ImportReport importTakeFolder(const TakesImportOptions& options) {
    std::error_code ec;
    if (!fs::is_directory(options.input, ec))
        throw std::runtime_error(options.input.string() + ": not a folder of takes");
    std::vector<std::string> notes, problems;  // caption rows left out; takes left out
    const std::vector<TakeCaptionRow> rows = readTakeCaptions(options.captions, notes);
    std::optional<CaptionTable> lexicon;
    if (!options.lexicon.empty()) lexicon = readCaptionTable(options.lexicon);

    // Every motion file under the folder, by its path relative to it.
    std::vector<std::string> files;
    for (auto it = fs::recursive_directory_iterator(
             options.input, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file(ec) || !isMotionFilePath(it->path().string())) continue;
        files.push_back(fs::relative(it->path(), options.input, ec).generic_string());
        if (files.size() > kMaxTakes)
            throw std::runtime_error(options.input.string() + ": more than 200,000 takes");
    }
    if (ec) throw std::runtime_error(options.input.string() + ": " + ec.message());
    std::sort(files.begin(), files.end());

    std::vector<bool> used(rows.size(), false);
    std::vector<ImportTake> takes;
    std::set<std::string> ids;
    for (const std::string& file : files) {
        ImportTake take;
        take.source = (options.input / file).string();
        take.sourceName = file;
        take.dataset = "takes";
        std::set<std::string> seen;
        for (size_t r = 0; r < rows.size(); ++r) {
            if (!matches(rows[r].file, file)) continue;
            used[r] = true;
            const TakeCaptionRow& row = rows[r];
            if (take.content.empty()) take.content = row.content;
            if (take.style.empty()) take.style = row.style;
            if (!row.split.empty()) {
                const Split split = parseSplitName(row.split);
                if (take.split && *take.split != split) {
                    notes.push_back("skipped caption at " + row.where + ": split " + row.split +
                                    ", but an earlier row put " + file + " in " +
                                    splitName(*take.split));
                    continue;
                }
                take.split = split;
            }
            const std::string key =
                row.text + "#" + std::to_string(row.start) + "#" + std::to_string(row.end);
            if (!seen.insert(key).second) {
                notes.push_back("skipped caption at " + row.where + ": the same caption of " +
                                file + " again");
                continue;
            }
            take.textLines.push_back(captionLine(
                row.text, tagsFor(lexicon ? &*lexicon : nullptr, row.text), row.start, row.end));
        }
        if (take.textLines.empty()) {
            problems.push_back("skipped " + take.source + ": no caption names it");
            continue;
        }
        take.id = takeId(file);
        for (int n = 2; !ids.insert(take.id).second; ++n)
            take.id = takeId(file) + "_" + std::to_string(n);
        take.take = static_cast<int>(takes.size());
        take.stratum = take.content + "/" + take.style;
        take.poolStratum = take.content;
        takes.push_back(std::move(take));
    }
    for (size_t r = 0; r < rows.size(); ++r)
        if (!used[r])
            notes.push_back("skipped caption at " + rows[r].where + ": '" + rows[r].file +
                            "' names no take in " + options.input.string());

    const std::string jointMap = options.jointMap.string();
    const auto load = [&](const ImportTake& take) {
        const MotionFileJoints read = readMotionFileJoints(take.source, jointMap, options.upAxis);
        // Units are normalised by the legs; a scale this far from metres is a broken rig.
        if (!(read.metresPerUnit > 1e-4f && read.metresPerUnit < 1e4f))
            throw std::runtime_error(take.source + ": implausible units (" +
                                     std::to_string(read.metresPerUnit) + " m per unit)");
        return read.joints;
    };
    return importTakes(takes, load, options, std::move(problems), notes);
}

}  // namespace come

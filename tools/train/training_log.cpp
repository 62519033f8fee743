#include "train/training_log.hpp"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "come/skeleton/atomic_file.hpp"

namespace come::train {

namespace {

constexpr size_t kMaxLogBytes = size_t(512) << 20;
constexpr size_t kMaxRecords = size_t(10) << 20;
constexpr size_t kMaxLossNames = 256;

// JSON has no NaN or infinity; a diverged loss is logged as null and read back as NaN.
nlohmann::json number(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

double readNumber(const nlohmann::json& j, const std::string& where) {
    if (j.is_null()) return std::nan("");
    if (!j.is_number()) throw std::runtime_error(where + " is not a number");
    return j.get<double>();
}

std::map<std::string, double> readLosses(const nlohmann::json& j, const std::string& where) {
    if (!j.is_object()) throw std::runtime_error(where + " is not an object");
    if (j.size() > kMaxLossNames) throw std::runtime_error(where + " has too many entries");
    std::map<std::string, double> out;
    for (auto it = j.begin(); it != j.end(); ++it)
        out[it.key()] = readNumber(it.value(), where + "." + it.key());
    return out;
}

}  // namespace

std::string toJsonLine(const LogRecord& r) {
    nlohmann::json j;
    j["step"] = r.step;
    j["lr"] = number(r.lr);
    nlohmann::json train = nlohmann::json::object();
    for (const auto& [k, v] : r.train) train[k] = number(v);
    j["train"] = train;
    if (!r.val.empty()) {
        nlohmann::json val = nlohmann::json::object();
        for (const auto& [k, v] : r.val) val[k] = number(v);
        j["val"] = val;
    }
    j["grad_norm"] = number(r.gradNorm);
    j["clips_per_s"] = number(r.clipsPerSecond);
    j["elapsed_s"] = number(r.elapsedSeconds);
    return j.dump();
}

LogRecord parseLogLine(const std::string& line, const std::string& source) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(source + ": not valid JSON: " + e.what());
    }
    if (!j.is_object()) throw std::runtime_error(source + ": not a JSON object");
    LogRecord r;
    auto step = j.find("step");
    if (step == j.end() || !step->is_number_integer() || step->get<int64_t>() < 0)
        throw std::runtime_error(source + ": step is missing or not a non-negative integer");
    r.step = step->get<int64_t>();
    auto field = [&](const char* key) -> const nlohmann::json& {
        auto it = j.find(key);
        if (it == j.end()) throw std::runtime_error(source + ": " + key + " is missing");
        return *it;
    };
    r.lr = readNumber(field("lr"), source + ": lr");
    r.train = readLosses(field("train"), source + ": train");
    if (j.contains("val")) r.val = readLosses(j["val"], source + ": val");
    r.gradNorm = readNumber(field("grad_norm"), source + ": grad_norm");
    r.clipsPerSecond = readNumber(field("clips_per_s"), source + ": clips_per_s");
    r.elapsedSeconds = readNumber(field("elapsed_s"), source + ": elapsed_s");
    return r;
}

std::vector<LogRecord> readTrainingLog(const std::filesystem::path& path) {
    const std::string bytes = readFileLimited(path, kMaxLogBytes);
    std::vector<LogRecord> out;
    size_t start = 0, lineNo = 0;
    while (start < bytes.size()) {
        const size_t end = bytes.find('\n', start);
        ++lineNo;
        if (end == std::string::npos) break;  // cut short by a kill
        const std::string line = bytes.substr(start, end - start);
        start = end + 1;
        if (line.empty()) continue;
        if (out.size() >= kMaxRecords)
            throw std::runtime_error(path.string() + ": more than " + std::to_string(kMaxRecords) +
                                     " records");
        out.push_back(parseLogLine(line, path.string() + ":" + std::to_string(lineNo)));
    }
    return out;
}

TrainingLog::TrainingLog(std::filesystem::path path, int64_t keepUpToStep)
    : path_(std::move(path)) {
    std::error_code ec;
    if (keepUpToStep >= 0 && std::filesystem::exists(path_, ec)) {
        for (auto& r : readTrainingLog(path_))
            if (r.step <= keepUpToStep) records_.push_back(std::move(r));
    }
    std::string kept;
    for (const auto& r : records_) kept += toJsonLine(r) + "\n";
    writeFileAtomically(path_, kept);
    out_.open(path_, std::ios::binary | std::ios::app);
    if (!out_) throw std::runtime_error(path_.string() + ": cannot open for appending");
}

void TrainingLog::append(const LogRecord& record) {
    out_ << toJsonLine(record) << '\n';
    out_.flush();
    if (!out_) throw std::runtime_error(path_.string() + ": write failed (disk full?)");
    records_.push_back(record);
}

}  // namespace come::train

#pragma once
// The training log: one JSON object per logged step in RUN/log.jsonl, e.g.
//   {"step":100,"lr":9.9e-05,"train":{"loss":0.41,"rec":0.38},"val":{"loss":0.45},
//    "grad_norm":1.2,"clips_per_s":310.5,"elapsed_s":12.5}
// ("val" only on validation steps). Appended line by line and flushed, so a killed run keeps
// every line it finished; a resumed run first drops the lines past its checkpoint.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace come::train {

struct LogRecord {
    int64_t step = 0;
    double lr = 0.0;
    std::map<std::string, double> train;
    std::map<std::string, double> val;
    double gradNorm = 0.0;
    double clipsPerSecond = 0.0;
    double elapsedSeconds = 0.0;
};

std::string toJsonLine(const LogRecord& record);  // without the newline
// Parses one line; errors name `source` (file:line) and the field.
LogRecord parseLogLine(const std::string& line, const std::string& source);

// Reads a whole log (bounded size and line count). A last line without its newline is a write
// cut short by a kill and is ignored; any other malformed line is an error naming its number.
std::vector<LogRecord> readTrainingLog(const std::filesystem::path& path);

class TrainingLog {
  public:
    // Opens `path` for appending. With `keepUpToStep` >= 0 (a resume), records past that step
    // are dropped first (rewritten atomically); with -1 the file starts empty.
    TrainingLog(std::filesystem::path path, int64_t keepUpToStep);
    void append(const LogRecord& record);
    // Every record in the file, including the ones kept from before a resume.
    const std::vector<LogRecord>& records() const { return records_; }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
    std::ofstream out_;
    std::vector<LogRecord> records_;
};

}  // namespace come::train

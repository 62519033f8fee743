#pragma once
// Markdown tables shaped like the paper's (Table 1: text-to-motion metrics; Table 2: tokenizer
// reconstruction; Table 7: latent clustering; appendix A.2: retrieval). Cells are formatted
// here so every report prints numbers the same way: "0.511±0.003".
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/statistics.hpp"

namespace come::eval {

struct MarkdownTable {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;  // each as wide as the header
};
// "| a | b |\n| --- | --- |\n| ... |\n"; pipes in cells are escaped; rows of the wrong width
// are errors.
std::string toMarkdown(const MarkdownTable& table);

// Fixed decimals ("0.511"); non-finite values print as "nan"/"inf".
std::string formatNumber(double value, int decimals = 3);
// "0.511±0.003" (UTF-8 plus-minus).
std::string formatMeanCi(const MeanCi& value, int decimals = 3);

// Pairs of one content whose caption ranked within 3 (R-precision top 3 of that content's
// motions, in their ordinary batches of 32), pooled over the repeats.
struct ContentTop3 {
    int64_t pairs = 0, hits = 0;
    double rate() const { return pairs ? double(hits) / double(pairs) : 0.0; }
};

// One row of the text-to-motion table, every metric as mean and 95% CI over the repeats.
struct T2mRow {
    std::string name;
    MeanCi fid, top1, top2, top3, mmDist, diversity;
    std::optional<MeanCi> mmodality;                   // absent for real motions (printed as "-")
    std::map<std::string, ContentTop3> top3ByContent;  // by the clips' content labels
};
// Table 1's columns: R-Precision top 1/2/3, FID, MM-Dist, Diversity, MModality.
MarkdownTable t2mTable(const std::vector<T2mRow>& rows);

}  // namespace come::eval

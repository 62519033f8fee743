#pragma once
// The text-to-motion numbers as JSON (`come eval --json`): {"ground_truth": ROW, "model": ROW}
// with ROW = {"fid", "r_precision_top1", "r_precision_top2", "r_precision_top3", "mm_dist",
// "diversity", "mmodality"}, each {"mean": x, "ci95": y}. Real motions have no MModality: its
// mean and ci95 are null.
#include <nlohmann/json.hpp>

#include "eval/report_table.hpp"

namespace come::eval {

nlohmann::json t2mRowJson(const T2mRow& row);
nlohmann::json t2mReportJson(const T2mRow& groundTruth, const T2mRow& model);

}  // namespace come::eval

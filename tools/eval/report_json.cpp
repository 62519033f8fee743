#include "eval/report_json.hpp"

#include <cmath>

namespace come::eval {
namespace {

nlohmann::json number(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json meanCiJson(const MeanCi& v) {
    return {{"mean", number(v.mean)}, {"ci95", number(v.ci95)}};
}

}  // namespace

nlohmann::json t2mRowJson(const T2mRow& row) {
    nlohmann::json j = nlohmann::json::object();
    j["fid"] = meanCiJson(row.fid);
    j["r_precision_top1"] = meanCiJson(row.top1);
    j["r_precision_top2"] = meanCiJson(row.top2);
    j["r_precision_top3"] = meanCiJson(row.top3);
    j["mm_dist"] = meanCiJson(row.mmDist);
    j["diversity"] = meanCiJson(row.diversity);
    j["mmodality"] = row.mmodality ? meanCiJson(*row.mmodality)
                                   : nlohmann::json{{"mean", nullptr}, {"ci95", nullptr}};
    return j;
}

nlohmann::json t2mReportJson(const T2mRow& groundTruth, const T2mRow& model) {
    return {{"ground_truth", t2mRowJson(groundTruth)}, {"model", t2mRowJson(model)}};
}

}  // namespace come::eval

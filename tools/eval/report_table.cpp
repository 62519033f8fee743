#include "eval/report_table.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace come::eval {
namespace {

std::string escapeCell(const std::string& cell) {
    std::string out;
    for (char c : cell) {
        if (c == '|')
            out += "\\|";
        else if (c == '\n' || c == '\r')
            out += ' ';
        else
            out += c;
    }
    return out;
}

void appendRow(std::string& out, const std::vector<std::string>& cells) {
    out += "|";
    for (const auto& c : cells) out += " " + escapeCell(c) + " |";
    out += "\n";
}

}  // namespace

std::string toMarkdown(const MarkdownTable& table) {
    if (table.header.empty()) throw std::invalid_argument("toMarkdown: a table needs columns");
    std::string out;
    appendRow(out, table.header);
    out += "|";
    for (size_t i = 0; i < table.header.size(); ++i) out += " --- |";
    out += "\n";
    for (size_t r = 0; r < table.rows.size(); ++r) {
        if (table.rows[r].size() != table.header.size())
            throw std::invalid_argument("toMarkdown: row " + std::to_string(r) + " has " +
                                        std::to_string(table.rows[r].size()) + " cells, not " +
                                        std::to_string(table.header.size()));
        appendRow(out, table.rows[r]);
    }
    return out;
}

std::string formatNumber(double value, int decimals) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    if (decimals < 0 || decimals > 12) throw std::invalid_argument("formatNumber: decimals");
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
    std::string s = buffer;
    if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) {
        if (s[0] == '-') s.erase(0, 1);  // no "-0.000"
    }
    return s;
}

std::string formatMeanCi(const MeanCi& value, int decimals) {
    return formatNumber(value.mean, decimals) + "\xC2\xB1" + formatNumber(value.ci95, decimals);
}

MarkdownTable t2mTable(const std::vector<T2mRow>& rows) {
    MarkdownTable table;
    table.header = {"Methods", "R-Precision Top 1 ↑", "Top 2 ↑",     "Top 3 ↑",
                    "FID ↓",   "MM-Dist ↓",           "Diversity →", "MModality ↑"};
    for (const auto& r : rows)
        table.rows.push_back({r.name, formatMeanCi(r.top1), formatMeanCi(r.top2),
                              formatMeanCi(r.top3), formatMeanCi(r.fid), formatMeanCi(r.mmDist),
                              formatMeanCi(r.diversity),
                              r.mmodality ? formatMeanCi(*r.mmodality) : std::string("-")});
    return table;
}

}  // namespace come::eval

#pragma once
// The options every import command shares (jobs, seed, split fractions, windows, mirroring), read
// from the command line, and the summary line they print.
#include <set>
#include <string>

#include "come/args.hpp"
#include "come/skeleton/dataset_import.hpp"

namespace come::cli {

// `valued` and `flags` plus the shared options' names, for Args.
std::set<std::string> withImportOptions(std::set<std::string> valued);
std::set<std::string> withImportFlags(std::set<std::string> flags);

void readImportOptions(const Args& args, ImportOptions& options);
// Problems on stderr, the summary on stdout; returns 0 (bad files are not fatal).
int printImportReport(const ImportReport& report, const ImportOptions& options);

}  // namespace come::cli

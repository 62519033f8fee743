#pragma once
// SATO's robustness protocol (synonym-perturbed captions): the model generates from each test
// caption with its words swapped for synonyms while the evaluator still scores the motion
// against the original caption, so R-precision and FID show how much the motion changes when a
// user words the same request differently.
//
// The table is a committed JSON file of whole-word swaps:
//   {"format": "come-synonyms", "version": 1, "description": "...",
//    "synonyms": {"walks": ["strolls", "paces"], "person": ["individual"], ...}}
// Keys are lowercase words; each value is 1..8 replacements (words, spaces and '-' allowed).
// A replacement may not itself be a key, so one pass swaps each word once.
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace come::eval {

class SynonymTable {
  public:
    static constexpr size_t kMaxBytes = 1 << 20, kMaxEntries = 5000, kMaxReplacements = 8;

    // Strict: errors read "NAME: field PATH: what".
    static SynonymTable parse(std::string_view jsonText, const std::string& name);
    static SynonymTable read(const std::filesystem::path& path);

    // The caption with every word found in the table replaced; the replacement is chosen by a
    // hash of the caption and the word's position, so a caption always becomes the same
    // sentence. A capitalised word stays capitalised; punctuation and spacing are kept.
    std::string perturb(const std::string& caption) const;
    // Words of `caption` (letters only, as perturb() splits them) that the table would swap.
    size_t swappableWords(const std::string& caption) const;

    const std::map<std::string, std::vector<std::string>>& entries() const { return entries_; }
    const std::string& description() const { return description_; }

  private:
    std::map<std::string, std::vector<std::string>> entries_;
    std::string description_;
};

// Swap statistics over a caption list, for the report: captions with at least one swap, and
// swapped words out of all words.
struct PerturbationCoverage {
    size_t captions = 0, changedCaptions = 0, words = 0, swappedWords = 0;
};
PerturbationCoverage perturbationCoverage(const SynonymTable& table,
                                          const std::vector<std::string>& captions);

}  // namespace come::eval

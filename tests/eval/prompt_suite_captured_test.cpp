// The shipped prompt suite's unseen combinations against the Bandai Namco archives' file lists:
// no take of the content was captured in the prompt's style, nor in a style whose captions say
// the same (old and elderly both give "an elderly person").
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "come/skeleton/captions.hpp"
#include "eval/prompt_suite.hpp"
#include "eval/suite_vocabulary.hpp"
#include "support/shared_dir.hpp"

namespace {

TEST(PromptSuite, UnseenCombinationsWereNeverCaptured) {
    COME_REQUIRE_SHARED(archives, "data/bandai-namco");
    std::vector<std::string> files;
    for (int dataset : {1, 2}) {
        const std::string command =
            "tar -tJf '" +
            (archives / ("bandai-namco-motion-dataset-" + std::to_string(dataset) + ".tar.xz"))
                .string() +
            "'";
        std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
        ASSERT_TRUE(pipe) << command;
        char line[4096];
        while (std::fgets(line, sizeof line, pipe.get())) {
            std::string name = line;
            while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) name.pop_back();
            files.push_back(name);
        }
    }
    const auto captured = come::eval::capturedPairs(files);
    ASSERT_GT(captured.size(), 100u);
    EXPECT_TRUE(captured.count({"kick", "normal"}));
    EXPECT_FALSE(captured.count({"kick", "elderly"}));
    EXPECT_TRUE(captured.count({"raise-up-right-hand", "feminine"}));
    const auto problems = come::eval::suiteVocabularyProblems(
        come::eval::readPromptSuite(come::test::sourceDir() / "assets/eval/prompt_suite.json"),
        come::readCaptionTable(come::test::sourceDir() / "assets/captions/bandai.json"), captured);
    for (const auto& p : problems) ADD_FAILURE() << p;
}

}  // namespace

// Atomic replacement of a folder: a failed fill leaves the previous folder as it was and no
// temporary sibling behind; a complete fill replaces the whole content.
#include "come/skeleton/atomic_file.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "support/shared_dir.hpp"

namespace {

namespace fs = std::filesystem;

std::set<std::string> namesIn(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir))
        names.insert(entry.path().filename().string());
    return names;
}

// `root/model` holding one file, old.txt.
fs::path previousModel(const fs::path& root) {
    const fs::path dir = root / "model";
    fs::create_directories(dir);
    come::writeFileAtomically(dir / "old.txt", std::string("previous"));
    return dir;
}

TEST(ReplaceDirectoryAtomically, FailedFillKeepsThePreviousFolder) {
    const fs::path root = come::test::scratchDir("replace_dir_fails");
    const fs::path dir = previousModel(root);
    const auto failingFill = [](const fs::path& tmp) {
        come::writeFileAtomically(tmp / "new.txt", std::string("half"));
        throw std::runtime_error("disk full");
    };
    EXPECT_THROW(come::replaceDirectoryAtomically(dir, failingFill), std::runtime_error);
    EXPECT_EQ(namesIn(root), std::set<std::string>{"model"});
    EXPECT_EQ(namesIn(dir), std::set<std::string>{"old.txt"});
    EXPECT_EQ(come::readFileLimited(dir / "old.txt", 64), "previous");
}

TEST(ReplaceDirectoryAtomically, CompleteFillReplacesTheContent) {
    const fs::path root = come::test::scratchDir("replace_dir_succeeds");
    const fs::path dir = previousModel(root);
    come::replaceDirectoryAtomically(dir, [&](const fs::path& tmp) {
        EXPECT_NE(tmp, dir);
        EXPECT_EQ(tmp.parent_path(), dir.parent_path());
        EXPECT_TRUE(fs::is_empty(tmp));
        come::writeFileAtomically(tmp / "new.txt", std::string("complete"));
    });
    EXPECT_EQ(namesIn(root), std::set<std::string>{"model"});
    EXPECT_EQ(namesIn(dir), std::set<std::string>{"new.txt"});
    EXPECT_EQ(come::readFileLimited(dir / "new.txt", 64), "complete");
}

TEST(ReplaceDirectoryAtomically, CreatesAMissingFolderAndItsParents) {
    const fs::path root = come::test::scratchDir("replace_dir_creates");
    const fs::path dir = root / "a" / "b" / "model";
    come::replaceDirectoryAtomically(dir, [](const fs::path& tmp) {
        come::writeFileAtomically(tmp / "model.json", std::string("{}"));
    });
    EXPECT_EQ(namesIn(dir.parent_path()), std::set<std::string>{"model"});
    EXPECT_EQ(come::readFileLimited(dir / "model.json", 64), "{}");
}

}  // namespace

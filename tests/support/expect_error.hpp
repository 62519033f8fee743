#pragma once
// Error tests that check what the message says: a refused input must name the file (or field)
// at fault, so a test that accepts any exception of the right type would pass on a wrong error.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace come::test {

// Calls `f`, which must throw an `Error` whose message holds `needle`.
template <class Error = std::runtime_error, class F>
void expectThrowNaming(F&& f, const std::string& needle) {
    ASSERT_FALSE(needle.empty());
    try {
        f();
        ADD_FAILURE() << "no exception; expected one naming \"" << needle << "\"";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

}  // namespace come::test

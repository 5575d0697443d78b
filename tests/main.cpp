// doctest's main, with two rules added, for tests that cannot fail:
// - a run whose filter selects no test case fails. CTest runs each test case as `--test-case=<name>`, and
//   doctest_discover_tests cuts a name at ';' (a CMake list separator), so a name with one registered as tests
//   matching nothing, which doctest reports as success (sixteen tests ran in no CTest suite that way);
// - a test case that checked nothing (no assertion reached) fails.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace {

bool g_ran_nothing = false;
std::vector<std::string> g_checked_nothing;  // test cases that reached no assertion
std::string g_current;

// Sees the end of a run (not of a listing or a count, which never start one) and of every test case.
struct CannotFailListener : doctest::IReporter {
    explicit CannotFailListener(const doctest::ContextOptions&) {}
    void report_query(const doctest::QueryData&) override {}
    void test_run_start() override {}
    void test_run_end(const doctest::TestRunStats& stats) override { g_ran_nothing = stats.numTestCasesPassingFilters == 0; }
    void test_case_start(const doctest::TestCaseData& data) override { g_current = data.m_name; }
    void test_case_reenter(const doctest::TestCaseData&) override {}
    void test_case_end(const doctest::CurrentTestCaseStats& stats) override {
        if (stats.numAssertsCurrentTest == 0) g_checked_nothing.push_back(g_current);
    }
    void test_case_exception(const doctest::TestCaseException&) override {}
    void subcase_start(const doctest::SubcaseSignature&) override {}
    void subcase_end() override {}
    void log_assert(const doctest::AssertData&) override {}
    void log_message(const doctest::MessageData&) override {}
    void test_case_skipped(const doctest::TestCaseData&) override {}
};

}  // namespace

REGISTER_LISTENER("cannot_fail", 1, CannotFailListener);

int main(int argc, char** argv) {
    doctest::Context context(argc, argv);
    const int result = context.run();
    if (context.shouldExit() || result != 0) return result;
    if (g_ran_nothing) {
        std::fprintf(stderr, "no test case matches the filter (does its name hold a ';', where CTest cuts names?)\n");
        return 1;
    }
    for (const std::string& name : g_checked_nothing) std::fprintf(stderr, "test case checked nothing: %s\n", name.c_str());
    return g_checked_nothing.empty() ? 0 : 1;
}

// Long work shows progress (issue 11): cli::ProgressNotice prints "<program>: still <stage> (<s> s)"
// on stderr once per interval while work runs, and nothing for work that ends sooner.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "cli/cli.h"

using namespace std::chrono_literals;

TEST(ProgressNotice, QuickWorkPrintsNothing) {
    testing::internal::CaptureStderr();
    {
        cli::ProgressNotice notice("tool", 2s);
        notice.stage("loading");
        std::this_thread::sleep_for(20ms);
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

TEST(ProgressNotice, LongWorkNamesTheCurrentStageEachInterval) {
    testing::internal::CaptureStderr();
    {
        cli::ProgressNotice notice("tool", 100ms);
        notice.stage("rendering frame 1 of 2");
        std::this_thread::sleep_for(250ms);  // two intervals
        notice.stage("rendering frame 2 of 2");
        std::this_thread::sleep_for(150ms);  // a third
    }
    const std::string out = testing::internal::GetCapturedStderr();
    size_t lines = 0;
    for (char c : out) lines += c == '\n';
    EXPECT_GE(lines, 3u) << out;
    EXPECT_LE(lines, 5u) << out;  // one per interval, not one per stage change or per poll
    EXPECT_EQ(out.rfind("tool: still rendering frame 1 of 2 (", 0), 0u) << out;
    EXPECT_NE(out.find("tool: still rendering frame 2 of 2 ("), std::string::npos) << out;
}

#include "v2m/core/interrupt.h"

#include <gtest/gtest.h>

#include <csignal>

namespace v2m {
namespace {

// One test: the flag cannot be reset, by design (a run that was asked to stop stays stopped).
TEST(InterruptTest, FirstSignalSetsTheFlagAndTheSecondGetsTheDefaultAction) {
  InstallInterruptHandler();
  EXPECT_EQ(InterruptSignal(), 0);
  EXPECT_NO_THROW(ThrowIfInterrupted());
  std::raise(SIGINT);  // handled: the process goes on
  EXPECT_EQ(InterruptSignal(), SIGINT);
  try {
    ThrowIfInterrupted();
    FAIL() << "no Interrupted thrown";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGINT);
    EXPECT_NE(std::string(e.what()).find("SIGINT"), std::string::npos);
  }
  struct sigaction now;
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);  // SA_RESETHAND: a second Ctrl-C stops at once
}

}  // namespace
}  // namespace v2m

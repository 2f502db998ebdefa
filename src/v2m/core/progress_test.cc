#include "v2m/core/progress.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fcntl.h>
#include <sstream>
#include <unistd.h>

namespace v2m {
namespace {

// Runs `body` with standard error redirected into a file; returns what it printed.
template <typename Body>
std::string CaptureStderr(Body body) {
  testing::ScratchDir dir;
  const std::string path = (dir / "stderr.txt").string();
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, STDERR_FILENO);
  ::close(fd);
  body();
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  return testing::ReadFileBytes(path);
}

TEST(Progress, JsonModePrintsOneObjectPerUpdateAndAFinalOne) {
  SetProgressMode(ProgressMode::kJson);
  const std::string text = CaptureStderr([] {
    Progress progress("depth", 1000);
    ParallelFor(0, 1000, [&](std::int64_t b, std::int64_t e) { progress.Advance(e - b); });
    progress.Finish();
  });
  SetProgressMode(ProgressMode::kAuto);
  std::istringstream lines(text);
  std::string line;
  std::vector<nlohmann::json> updates;
  while (std::getline(lines, line)) updates.push_back(nlohmann::json::parse(line));
  ASSERT_GE(updates.size(), 2u);  // the initial and the final update at least
  EXPECT_EQ(updates.front()["done"], 0);
  EXPECT_EQ(updates.back()["stage"], "depth");
  EXPECT_EQ(updates.back()["done"], 1000);
  EXPECT_EQ(updates.back()["total"], 1000);
  EXPECT_EQ(updates.back()["finished"], true);
  for (const auto& u : updates) EXPECT_LE(u["done"].get<int>(), 1000);
}

TEST(Progress, NoneModePrintsNothingAndBarEndsWithANewline) {
  SetProgressMode(ProgressMode::kNone);
  EXPECT_EQ(CaptureStderr([] { Progress p("x", 3); p.Advance(3); }), "");
  SetProgressMode(ProgressMode::kBar);
  const std::string bar = CaptureStderr([] { Progress p("tessellate", 4); p.Advance(4); });
  SetProgressMode(ProgressMode::kAuto);
  EXPECT_NE(bar.find("tessellate"), std::string::npos);
  EXPECT_NE(bar.find("4/4"), std::string::npos);
  EXPECT_EQ(bar.back(), '\n');
}

TEST(Progress, TheContextPrefixesBarsAndTagsJsonUpdates) {
  SetProgressContext("3/5 depth");
  SetProgressMode(ProgressMode::kBar);
  const std::string bar = CaptureStderr([] { Progress p("depth", 2); p.Advance(2); });
  SetProgressMode(ProgressMode::kJson);
  const std::string json = CaptureStderr([] { Progress p("depth", 2); p.Advance(2); });
  SetProgressContext("");
  const std::string plain = CaptureStderr([] { Progress p("depth", 2); p.Advance(2); });
  SetProgressMode(ProgressMode::kAuto);
  EXPECT_NE(bar.find("[3/5 depth] depth"), std::string::npos) << bar;
  std::istringstream lines(json);
  std::string line;
  while (std::getline(lines, line)) EXPECT_EQ(nlohmann::json::parse(line)["context"], "3/5 depth") << line;
  EXPECT_EQ(plain.find("context"), std::string::npos) << plain;
}

TEST(Progress, ModesAndLevelsAreValidated) {
  EXPECT_EQ(ParseProgressMode("json"), ProgressMode::kJson);
  EXPECT_THROW(ParseProgressMode("fancy"), InvalidArgument);
  EXPECT_NO_THROW(SetLogLevel("warn"));
  EXPECT_THROW(SetLogLevel("loud"), InvalidArgument);
}

}  // namespace
}  // namespace v2m

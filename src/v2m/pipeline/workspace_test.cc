#include "v2m/pipeline/workspace.h"

#include "v2m/core/error.h"
#include "v2m/pipeline/manifest.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

namespace v2m::pipeline {
namespace {

namespace fs = std::filesystem;
using v2m::testing::ScratchDir;
using v2m::testing::WriteFileBytes;

TEST(Workspace, CreatesANewWorkspaceWithAnEmptyManifest) {
  ScratchDir dir;
  const Workspace ws = Workspace::Open(dir / "work");
  EXPECT_TRUE(fs::is_regular_file(dir / "work/manifest.json"));
  EXPECT_TRUE(ReadManifest(ws.manifest_path()).stages.empty());
  EXPECT_EQ(ws.folder("depth"), dir / "work/depth");
  EXPECT_THROW(ws.folder("nonsense"), InvalidArgument);
}

TEST(Workspace, ReopensAnExistingWorkspaceOnceReleased) {
  ScratchDir dir;
  { const Workspace first = Workspace::Open(dir / "work"); }
  EXPECT_NO_THROW(Workspace::Open(dir / "work"));
}

TEST(Workspace, IsHeldByOneProcessUntilItDiesEvenBySigkill) {
  ScratchDir dir;
  { const Workspace create = Workspace::Open(dir / "work"); }
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // holds the workspace until killed
    const Workspace held = Workspace::Open(dir / "work");
    const char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(3);
    for (;;) pause();
  }
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  try {
    Workspace::Open(dir / "work");
    ADD_FAILURE() << "opened a workspace another process holds";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another video2mesh process (pid " + std::to_string(child)),
              std::string::npos)
        << e.what();
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_NO_THROW(Workspace::Open(dir / "work"));
  close(ready[0]);
  close(ready[1]);
}

TEST(Workspace, AnEmptyFolderBecomesAWorkspace) {
  ScratchDir dir;
  Workspace::Open(dir.path());
  EXPECT_TRUE(fs::is_regular_file(dir / "manifest.json"));
}

TEST(Workspace, RefusesAFolderThatIsNotAWorkspace) {
  ScratchDir dir;
  WriteFileBytes(dir / "thesis.tex", "precious");
  try {
    Workspace::Open(dir.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a video2mesh workspace"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(dir.path().string()), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / "manifest.json"));
  WriteFileBytes(dir / "afile", "x");
  EXPECT_THROW(Workspace::Open(dir / "afile"), IoError);
}

TEST(Workspace, CorruptManifestIsRefusedNamingIt) {
  ScratchDir dir;
  WriteFileBytes(dir / "manifest.json", "{ not json");
  try {
    Workspace::Open(dir.path());
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos);
  }
}

TEST(Workspace, RemovesTemporaryFoldersOfAKilledRun) {
  ScratchDir dir;
  fs::path temporary;
  {
    const Workspace killed = Workspace::Open(dir.path());
    temporary = killed.temporary_folder("depth");
    fs::create_directories(temporary);
    WriteFileBytes(temporary / "half.depth.bin", "partial");
  }
  Workspace::Open(dir.path());
  EXPECT_FALSE(fs::exists(temporary));
}

}  // namespace
}  // namespace v2m::pipeline

// End-to-end tests of `video2mesh texture`: bad input exits 2 with a message
// naming the problem; a good run writes the model files atomically.
#include "v2m/io/ply.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace v2m {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

class TextureCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    std::string out;
    ASSERT_EQ(RunCommand(Cli() + " --log-level warn synth --frames 4 --size 160x120 --gt-points 1000 --out " +
                             Data().string(),
                         &out),
              0)
        << out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Cli() { return testing::CliPath().string() + " --progress none"; }
  static fs::path Data() { return dir_->path() / "urban"; }
  static std::string Args(const std::string& mesh, const std::string& images, const std::string& poses,
                          const std::string& out) {
    return Cli() + " texture --mesh " + mesh + " --images " + images + " --poses " + poses + " --out " + out;
  }
  static std::string Good(const std::string& out) {
    return Args((Data() / "gt" / "mesh.ply").string(), (Data() / "images").string(),
                "colmap:" + (Data() / "sparse").string(), out);
  }
  static testing::ScratchDir* dir_;
};
testing::ScratchDir* TextureCli::dir_ = nullptr;

// One test for the good runs (each test is a process and sets up its own dataset).
TEST_F(TextureCli, WritesTheModel) {
  testing::ScratchDir out;
  std::string log;
  ASSERT_EQ(RunCommand(Good((out / "model").string()) + " --depth " + (Data() / "depth").string(), &log), 0) << log;
  for (const char* name : {"model.obj", "model.mtl", "model.glb", "model.ply", "model_tex0.png", "texture.json"})
    EXPECT_TRUE(fs::exists(out / "model" / name)) << name;
  for (const auto& e : fs::directory_iterator(out / "model"))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  const auto summary = nlohmann::json::parse(testing::ReadFileBytes(out / "model" / "texture.json"));
  EXPECT_EQ(summary["views"], 4);
  EXPECT_EQ(summary["method"], "graph");
  EXPECT_GT(summary["faces"]["textured"].get<int>(), 0);
  const TriangleMesh ply = io::ReadPly(out / "model" / "model.ply");
  EXPECT_EQ(ply.faces.size(), summary["faces"]["output"].get<std::size_t>());
  EXPECT_NE(log.find("textured"), std::string::npos) << log;

  // Best views, no adjustment, vertex colours for the untextured faces.
  EXPECT_EQ(RunCommand(Good((out / "best").string()) + " --views best --color-adjust off --untextured vertex-colors",
                       &log),
            0)
      << log;
  const auto best = nlohmann::json::parse(testing::ReadFileBytes(out / "best" / "texture.json"));
  EXPECT_EQ(best["method"], "best");
  EXPECT_EQ(best["color_adjust"], false);
}

TEST_F(TextureCli, BadInputExitsTwoAndNamesTheProblem) {
  testing::ScratchDir out;
  const std::string mesh = (Data() / "gt" / "mesh.ply").string(), images = (Data() / "images").string(),
                    poses = "colmap:" + (Data() / "sparse").string(), o = (out / "m").string();
  struct Case {
    std::string command, expect;
  };
  testing::WriteFileBytes(out / "not_a_folder", "x");
  // A PLY without faces.
  TriangleMesh points;
  points.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  io::WritePly(out / "points.ply", points);
  // A mesh above the cameras, which look down: no view sees it.
  TriangleMesh sky;
  sky.vertices = {{-500, -500, 1000}, {500, -500, 1000}, {0, 500, 1000}};
  sky.faces = {{0, 1, 2}};
  io::WritePly(out / "sky.ply", sky);
  // An image folder missing one of the posed images.
  fs::create_directories(out / "images");
  for (const auto& e : fs::directory_iterator(images))
    if (e.path().filename() != "frame_0002.png") fs::copy_file(e.path(), out / "images" / e.path().filename());
  const std::vector<Case> cases = {
      {Args("/nonexistent/mesh.ply", images, poses, o), "/nonexistent/mesh.ply"},
      {Args((out / "points.ply").string(), images, poses, o), "no faces"},
      {Args((out / "sky.ply").string(), images, poses, o), "none of the 4 views sees the mesh"},
      {Args(mesh, images, poses, o) + " --min-textured-area 1.5", "min_textured_area"},
      // The faces at the image borders are seen in part only, and filled.
      {Args(mesh, images, poses, o) + " --min-textured-area 1", "that the 4 views see is textured from them"},
      {Args(mesh, "/nonexistent/images", poses, o), "/nonexistent/images"},
      {Args(mesh, images, "colmap:/nonexistent/sparse", o), "/nonexistent/sparse"},
      {Args(mesh, images, "bogus:/x", o), "bogus"},
      {Args(mesh, (out / "images").string(), poses, o), "frame_0002.png"},
      {Args(mesh, images, poses, (out / "not_a_folder").string()), "not_a_folder"},
      {Args(mesh, images, poses, o) + " --views nearest", "nearest"},
      {Args(mesh, images, poses, o) + " --color-adjust maybe", "maybe"},
      {Args(mesh, images, poses, o) + " --max-page-size 10", "max_page_size"},
      {Args(mesh, images, poses, o) + " --depth /nonexistent/depth", "/nonexistent/depth"},
      {Cli() + " texture --mesh " + mesh, "required"},
  };
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(RunCommand(c.command, &log), 2) << c.command << "\n" << log;
    EXPECT_NE(log.find(c.expect), std::string::npos) << c.command << "\n" << log;
  }
  EXPECT_FALSE(fs::exists(out / "m" / "model.obj"));
}

}  // namespace
}  // namespace v2m

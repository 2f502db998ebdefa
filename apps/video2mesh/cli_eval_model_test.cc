// `video2mesh run --holdout K` and `video2mesh eval --model` end to end on a
// small synthetic flight: the held-out keyframes never reach the depth and
// model stages, the model is scored by rendering it from every camera
// (input and held-out views apart), and bad input exits 2 naming the file.
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using v2m::testing::CliPath;
using v2m::testing::RunCommand;
using v2m::testing::ScratchDir;

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

std::set<std::string> ImageNames(const fs::path& sparse) {
  std::set<std::string> names;
  for (const auto& [id, image] : v2m::io::ReadColmapText(sparse).images) names.insert(image.name);
  return names;
}

// One flight of 10 frames and one run with every 5th keyframe held out,
// shared by the tests (the run takes most of the time).
class CliEvalModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    std::string out;
    ASSERT_EQ(RunCommand(Cli() + "synth --frames 10 --size 256x192 --gt-points 1000 --out " + Data().string() + " 2>&1",
                         &out),
              0)
        << out;
    ASSERT_EQ(RunCommand(Cli() + "run --images " + (Data() / "images").string() + " --poses colmap:" +
                             (Data() / "sparse").string() + " --holdout 5 --out " + Work().string() + " 2>&1",
                         &run_output_),
              0)
        << run_output_;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Cli() { return CliPath().string() + " --progress none --log-level warn "; }
  static fs::path Data() { return dir_->path() / "urban"; }
  static fs::path Work() { return dir_->path() / "work"; }
  static std::string EvalArgs() {
    return "eval --model " + (Work() / "model/model.obj").string() + " --images " + (Data() / "images").string() +
           " --poses colmap:" + (Data() / "sparse").string();
  }
  static ScratchDir* dir_;
  static std::string run_output_;
};
ScratchDir* CliEvalModel::dir_ = nullptr;
std::string CliEvalModel::run_output_;

TEST_F(CliEvalModel, RunLeavesTheHeldOutKeyframesOutOfTheReconstruction) {
  const std::vector<fs::path> images = v2m::io::ListImages(Data() / "images");
  ASSERT_EQ(images.size(), 10u);
  const json keyframes = ReadJson(Work() / "frames/keyframes.json")["frames"];
  for (const json& f : keyframes) ASSERT_TRUE(f["kept"].get<bool>()) << f.dump();  // else the rule below shifts
  std::set<std::string> held, input;
  for (std::size_t i = 0; i < images.size(); ++i)
    (i % 5 == 4 ? held : input).insert(images[i].stem().string() + ".png");
  EXPECT_EQ(ImageNames(Work() / "sparse"), input);
  EXPECT_EQ(ImageNames(Work() / "sparse/holdout"), held);
  for (const std::string& name : held) {
    const std::string stem = fs::path(name).stem().string();
    EXPECT_TRUE(fs::exists(Work() / "frames/holdout" / name)) << name;
    EXPECT_FALSE(fs::exists(Work() / "frames" / name)) << name;
    EXPECT_FALSE(fs::exists(Work() / "depth" / (stem + ".depth.bin"))) << name;
  }
  for (const std::string& name : input)
    EXPECT_TRUE(fs::exists(Work() / "depth" / (fs::path(name).stem().string() + ".depth.bin"))) << name;
  EXPECT_EQ(ReadJson(Work() / "model/texture.json")["views"], input.size());
  const json manifest = ReadJson(Work() / "manifest.json");
  EXPECT_NE(manifest.dump().find("\"holdout_every\":5"), std::string::npos);
  EXPECT_NE(run_output_.find("held out: 2 keyframes (every 5-th)"), std::string::npos) << run_output_;
}

TEST_F(CliEvalModel, ScoresInputAndHeldOutViewsApart) {
  const fs::path json_path = dir_->path() / "render.json", pictures = dir_->path() / "compare";
  std::string out;
  ASSERT_EQ(RunCommand(Cli() + EvalArgs() + " --gt " + Data().string() + " --holdout 5 --json " + json_path.string() +
                           " --comparisons " + pictures.string() + " 2>&1",
                       &out),
            0)
      << out;
  EXPECT_NE(out.find("scene pixels: ground-truth depth > 0"), std::string::npos) << out;
  EXPECT_NE(out.find("held out"), std::string::npos) << out;
  const json r = ReadJson(json_path)["render"];
  EXPECT_EQ(r["overall"]["frames"], 10);
  EXPECT_EQ(r["input_views"]["frames"], 8);
  EXPECT_EQ(r["held_out_views"]["frames"], 2);
  EXPECT_EQ(r["overall"]["frames_without_depth"], 0);
  EXPECT_GT(r["overall"]["scene_pixels"].get<double>(), 0);
  // Pooled over pixels: the parts add up to the whole. (The 10-frame run
  // covers 65 % of the scene pixels, 53 % textured, at 22.8 dB.)
  EXPECT_EQ(r["input_views"]["textured_pixels"].get<std::size_t>() + r["held_out_views"]["textured_pixels"].get<std::size_t>(),
            r["overall"]["textured_pixels"].get<std::size_t>());
  EXPECT_GT(r["overall"]["coverage"].get<double>(), 0.5) << r["overall"].dump();
  EXPECT_GT(r["overall"]["psnr_db"].get<double>(), 20) << r["overall"].dump();
  EXPECT_LE(r["overall"]["psnr_all_db"].get<double>(), r["overall"]["psnr_db"].get<double>());
  ASSERT_EQ(r["frames"].size(), 10u);
  EXPECT_TRUE(r["frames"][4]["held_out"].get<bool>());
  EXPECT_FALSE(r["frames"][5]["held_out"].get<bool>());
  const cv::Mat picture = v2m::io::ReadImage(r["frames"][0]["comparison"].get<std::string>());
  EXPECT_EQ(picture.cols, 3 * 256);
  EXPECT_EQ(picture.rows, 192);

  // Without ground truth every pixel is a scene pixel (the same here: the
  // flight sees ground everywhere, so no more than the same coverage).
  ASSERT_EQ(RunCommand(Cli() + EvalArgs() + " --json " + json_path.string() + " 2>&1", &out), 0) << out;
  const json all = ReadJson(json_path)["render"]["overall"];
  EXPECT_EQ(all["scene_pixels"], all["pixels"]);
  EXPECT_LE(all["coverage"].get<double>(), r["overall"]["coverage"].get<double>());
  EXPECT_NE(out.find("every pixel (no ground-truth depth)"), std::string::npos) << out;
}

TEST_F(CliEvalModel, BadInputExits2NamingTheFile) {
  std::string out;
  const std::string absent = (dir_->path() / "absent.obj").string();
  EXPECT_EQ(RunCommand(Cli() + "eval --model " + absent + " --images " + (Data() / "images").string() + " --poses colmap:" +
                           (Data() / "sparse").string() + " 2>&1",
                       &out),
            2);
  EXPECT_NE(out.find(absent), std::string::npos) << out;
  // The model without its texture pages.
  const fs::path bare = dir_->path() / "bare";
  fs::create_directories(bare);
  fs::copy_file(Work() / "model/model.obj", bare / "model.obj");
  fs::copy_file(Work() / "model/model.mtl", bare / "model.mtl");
  EXPECT_EQ(RunCommand(Cli() + "eval --model " + (bare / "model.obj").string() + " --images " + (Data() / "images").string() +
                           " --poses colmap:" + (Data() / "sparse").string() + " 2>&1",
                       &out),
            2);
  EXPECT_NE(out.find((bare / "model.mtl").string() + ":"), std::string::npos) << out;
  EXPECT_NE(out.find("does not exist"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(Cli() + EvalArgs() + " --gt " + absent + " 2>&1", &out), 2);
  EXPECT_NE(out.find(absent), std::string::npos) << out;
  EXPECT_EQ(RunCommand(Cli() + "eval --model " + (Work() / "model/model.obj").string() + " 2>&1", &out), 2);
  EXPECT_NE(out.find("--images"), std::string::npos) << out;
  EXPECT_EQ(RunCommand(Cli() + "run --images " + (Data() / "images").string() + " --holdout 1 --out " +
                           (dir_->path() / "w1").string() + " 2>&1",
                       &out),
            2);
  EXPECT_FALSE(fs::exists(dir_->path() / "w1"));
}

}  // namespace

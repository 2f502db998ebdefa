// `video2mesh run` from frames and poses to the textured model, end to end on
// a small synthetic flight: the model lies on the true surface, a rerun skips
// everything, a changed option reruns from its stage, and a run killed
// (SIGINT or SIGKILL) in the middle of the depth or the texturing stage
// resumes to outputs byte-identical to an uninterrupted run's; frames with
// lens distortion are undistorted before the depth stage and model the same
// surface.
#include "v2m/io/colmap.h"
#include "v2m/io/image_io.h"
#include "v2m/pipeline/manifest.h"
#include "v2m/testing/testing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <thread>

#include <opencv2/imgproc.hpp>

namespace {

namespace fs = std::filesystem;
using v2m::testing::CliPath;
using v2m::testing::ReadFileBytes;
using v2m::testing::RunCommand;
using v2m::testing::ScratchDir;

class CliRunPipeline : public ::testing::Test {
 protected:
  // One flight and one uninterrupted run for all tests (about 15 s).
  static void SetUpTestSuite() {
    scratch_ = new ScratchDir;
    std::string out;
    ASSERT_EQ(RunCommand(CliPath().string() + " synth --out " + (Flight()).string() +
                             " --frames 12 --size 256x192 2>&1", &out), 0) << out;
    ASSERT_EQ(Run(Reference(), "", &out), 0) << out;
  }
  static void TearDownTestSuite() { delete scratch_; }

  static fs::path Flight() { return *scratch_ / "flight"; }
  static fs::path Reference() { return *scratch_ / "reference"; }

  static int Run(const fs::path& work, const std::string& args, std::string* out) {
    return RunCommand(CliPath().string() + " run " + RunArgs(work) + " " + args + " 2>&1", out);
  }
  static std::string RunArgs(const fs::path& work) {
    return "--images " + (Flight() / "images").string() + " --poses colmap:" + (Flight() / "sparse").string() +
           " --out " + work.string();
  }

  static ScratchDir* scratch_;
};

ScratchDir* CliRunPipeline::scratch_ = nullptr;

// Every file the stages wrote, but the JSON summaries (they hold timings).
std::map<std::string, std::string> FinalOutputs(const fs::path& work) {
  std::map<std::string, std::string> files;
  for (const char* stage : {"frames", "sparse", "depth", "tessellate", "model"})
    for (const auto& e : fs::recursive_directory_iterator(work / stage))
      if (e.is_regular_file() && e.path().extension() != ".json")
        files[fs::relative(e.path(), work).string()] = ReadFileBytes(e.path());
  return files;
}

void ExpectSameOutputs(const fs::path& work, const fs::path& reference) {
  const auto a = FinalOutputs(work), b = FinalOutputs(reference);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : b) {
    ASSERT_TRUE(a.count(name)) << name << " is missing";
    EXPECT_TRUE(a.at(name) == bytes) << name << " differs from the uninterrupted run's";
  }
}

const v2m::pipeline::StageRecord* Record(const v2m::pipeline::Manifest& m, const std::string& stage) {
  for (const auto& r : m.stages)
    if (r.name == stage) return &r;
  return nullptr;
}

// Precision and F-score at the largest tolerance of `eval --gt` on a model.
std::pair<double, double> Scores(const fs::path& flight, const fs::path& model, const fs::path& json_path) {
  std::string out;
  EXPECT_EQ(RunCommand(CliPath().string() + " eval --gt " + flight.string() + " --mesh " + model.string() +
                           " --json " + json_path.string() + " 2>&1", &out),
            0) << out;
  std::ifstream in(json_path);
  const nlohmann::json s = nlohmann::json::parse(in)["surface"]["scores"];
  return {s.back()["precision"].get<double>(), s.back()["f_score"].get<double>()};
}

TEST_F(CliRunPipeline, TheModelLiesOnTheTrueSurface) {
  const v2m::pipeline::Manifest m = v2m::pipeline::ReadManifest(Reference() / "manifest.json");
  for (const char* stage : {"frames", "sparse", "depth", "tessellate", "model"}) {
    const auto* r = Record(m, stage);
    ASSERT_NE(r, nullptr) << stage;
    EXPECT_EQ(r->status, v2m::pipeline::StageStatus::kComplete) << stage;
  }
  for (const char* f : {"model.glb", "model.obj", "model.mtl", "model.ply", "texture.json"})
    EXPECT_TRUE(fs::exists(Reference() / "model" / f)) << f;
  const auto [precision, f_score] = Scores(Flight(), Reference() / "model/model.ply", *scratch_ / "eval.json");
  // At 0.5 % of the scene diagonal most of the model is on the ground truth,
  // and most of the truth is modelled. The default graph cut and plane fill
  // close weakly seen parts of this short, coarse flight (12 frames 256×192),
  // which costs precision and gains recall: measured 2026-12-20, P 0.889 and
  // F 0.794, against P 0.977 and F 0.728 with volume fusion and no fill.
  EXPECT_GT(precision, 0.85);
  EXPECT_GT(f_score, 0.75);
}

// The flight as a camera with pincushion distortion would have seen it: each
// pixel of the distorted frame samples the pinhole frame along its ray (core's
// Unproject inverts the distortion), and the model's 2D points move with it.
// Pincushion (k1 > 0) narrows the view, so every pixel has a source.
void WriteDistortedFlight(const fs::path& flight, const fs::path& out, double k1) {
  v2m::SparseModel model = v2m::io::ReadColmapModel(flight / "sparse");
  fs::create_directories(out / "images");
  for (auto& [id, camera] : model.cameras) {
    const v2m::Intrinsics pinhole = camera.intrinsics;
    camera.intrinsics.distortion.k1 = k1;
    camera.model = v2m::CameraModel::kRadial;
    cv::Mat map_x(pinhole.height, pinhole.width, CV_32FC1), map_y(pinhole.height, pinhole.width, CV_32FC1);
    for (int y = 0; y < pinhole.height; ++y)
      for (int x = 0; x < pinhole.width; ++x) {
        const v2m::Vec2d source = pinhole.Project(camera.intrinsics.Unproject({x, y}));
        map_x.at<float>(y, x) = static_cast<float>(source.x()), map_y.at<float>(y, x) = static_cast<float>(source.y());
      }
    for (auto& [image_id, image] : model.images) {
      if (image.camera_id != id) continue;
      cv::Mat distorted;
      cv::remap(v2m::io::ReadImage(flight / "images" / image.name), distorted, map_x, map_y, cv::INTER_CUBIC,
                cv::BORDER_REPLICATE);
      v2m::io::WriteImage(out / "images" / image.name, distorted);
      for (v2m::Vec2d& p : image.points2d) p = camera.intrinsics.Project(pinhole.Unproject(p));
    }
  }
  v2m::io::WriteColmapModel(model, out / "sparse", v2m::io::ColmapFormat::kText);
}

TEST_F(CliRunPipeline, DistortedFramesAreUndistortedAndModelTheSameSurface) {
  // k1 = 0.1 moves the corners of these 256×192 frames by about 8 px.
  const fs::path distorted = *scratch_ / "distorted";
  WriteDistortedFlight(Flight(), distorted, 0.1);
  const fs::path work = *scratch_ / "distorted-run";
  std::string out;
  ASSERT_EQ(RunCommand(CliPath().string() + " run --images " + (distorted / "images").string() + " --poses colmap:" +
                           (distorted / "sparse").string() + " --out " + work.string() + " 2>&1", &out),
            0) << out;
  // The rest of the pipeline ran on pinhole keyframes; the given model is kept.
  EXPECT_TRUE(v2m::io::ReadColmapModel(work / "sparse").cameras.begin()->second.intrinsics.distortion.IsZero());
  EXPECT_EQ(v2m::io::ReadColmapModel(work / "sparse/distorted").cameras.begin()->second.intrinsics.distortion.k1, 0.1);
  EXPECT_TRUE(fs::is_regular_file(work / "sparse/images/frame_0000.png"));
  const auto [p_ref, f_ref] = Scores(Flight(), Reference() / "model/model.ply", *scratch_ / "ref-eval.json");
  const auto [p, f] = Scores(Flight(), work / "model/model.ply", *scratch_ / "distorted-eval.json");
  // The pinhole view that fits inside the distorted frames is narrower (focal
  // × 1.047 here), so less of the ground is seen: precision holds, recall drops
  // a little (measured 2026-12-20: P 0.891 against 0.889, F 0.761 against
  // 0.794). Without the undistortion the run failed at the tessellate stage.
  EXPECT_GT(p, p_ref - 0.02) << p << " vs " << p_ref;
  EXPECT_GT(f, f_ref - 0.05) << f << " vs " << f_ref;
}

TEST_F(CliRunPipeline, ARerunSkipsAndAChangedTextureOptionRerunsOnlyTheModel) {
  std::string out;
  ASSERT_EQ(Run(Reference(), "", &out), 0) << out;
  for (const char* stage : {"frames     skipped", "depth      skipped", "model      skipped"})
    EXPECT_NE(out.find(stage), std::string::npos) << out;
  const fs::path work = *scratch_ / "changed";
  fs::copy(Reference(), work, fs::copy_options::recursive);
  fs::remove(work / ".lock");
  const fs::path config = *scratch_ / "best.json";
  std::ofstream(config) << R"({"texture": {"views": "best"}})";
  ASSERT_EQ(Run(work, "--config " + config.string(), &out), 0) << out;
  EXPECT_NE(out.find("tessellate skipped"), std::string::npos) << out;
  EXPECT_NE(out.find("model      ran          options changed"), std::string::npos) << out;
}

TEST_F(CliRunPipeline, ABadConfigFieldIsRefusedNamingIt) {
  std::string out;
  const fs::path config = *scratch_ / "bad.json";
  std::ofstream(config) << R"({"depth": {"neighbors": 3}})";
  EXPECT_EQ(Run(*scratch_ / "bad-config", "--config " + config.string(), &out), 2) << out;
  EXPECT_NE(out.find("bad.json: depth.neighbors: unknown field"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(*scratch_ / "bad-config"));
}

// Starts a run in the background, its output into `log`.
pid_t Spawn(const std::string& command, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

std::size_t CountFiles(const fs::path& dir, const std::string& suffix) {
  std::error_code ec;
  std::size_t n = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    n += name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  }
  return n;
}

// True once `stage` is running in `work` (and, for depth, has finished two
// frames: the middle of the stage).
bool InTheMiddleOf(const fs::path& work, const std::string& stage) {
  try {
    const auto m = v2m::pipeline::ReadManifest(work / "manifest.json");
    const auto* r = Record(m, stage);
    if (!r || r->status != v2m::pipeline::StageStatus::kRunning) return false;
  } catch (const std::exception&) {
    return false;  // not written yet
  }
  return stage != "depth" || CountFiles(work / ".depth.v2m-tmp", ".depth.bin") >= 2;
}

struct InterruptCase {
  int signal;
  const char* stage;
};

class CliRunInterrupted : public CliRunPipeline, public ::testing::WithParamInterface<InterruptCase> {};

TEST_P(CliRunInterrupted, ResumesToTheSameOutputs) {
  const auto [signal, stage] = GetParam();
  const fs::path work = *scratch_ / (std::string("killed-") + stage + "-" + std::to_string(signal));
  const pid_t pid = Spawn(CliPath().string() + " run " + RunArgs(work), work.string() + ".log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!InTheMiddleOf(work, stage)) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, WNOHANG), 0) << "the run ended before the middle of " << stage << ":\n"
                                                 << ReadFileBytes(work.string() + ".log");
    ASSERT_LT(std::chrono::steady_clock::now(), deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, signal);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  const v2m::pipeline::Manifest manifest = v2m::pipeline::ReadManifest(work / "manifest.json");
  const auto* record = Record(manifest, stage);
  ASSERT_NE(record, nullptr);
  if (signal == SIGKILL) {
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    EXPECT_EQ(record->status, v2m::pipeline::StageStatus::kRunning);  // the next run sees it never finished
  } else {
    ASSERT_TRUE(WIFEXITED(status)) << ReadFileBytes(work.string() + ".log");
    EXPECT_EQ(WEXITSTATUS(status), 130) << ReadFileBytes(work.string() + ".log");
    EXPECT_EQ(record->status, v2m::pipeline::StageStatus::kFailed);
    EXPECT_NE(record->error.find("interrupted by SIGINT"), std::string::npos) << record->error;
    EXPECT_FALSE(fs::exists(work / (std::string(".") + stage + ".v2m-tmp")));  // cleaned up on the way out
  }
  EXPECT_FALSE(fs::exists(work / stage)) << "a half-written " << stage << " folder is in place";
  std::string out;
  ASSERT_EQ(Run(work, "", &out), 0) << out;
  EXPECT_NE(out.find("frames     skipped"), std::string::npos) << out;
  ExpectSameOutputs(work, Reference());
}

INSTANTIATE_TEST_SUITE_P(SignalsAndStages, CliRunInterrupted,
                         ::testing::Values(InterruptCase{SIGINT, "depth"}, InterruptCase{SIGKILL, "depth"},
                                           InterruptCase{SIGINT, "model"}, InterruptCase{SIGKILL, "model"}),
                         [](const auto& info) {
                           return std::string(info.param.signal == SIGINT ? "Sigint" : "Sigkill") + "In" +
                                  (info.param.stage[0] == 'd' ? "Depth" : "Texturing");
                         });

}  // namespace

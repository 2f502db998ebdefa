#include "readers.h"

#include "v2m/core/depth_map.h"
#include "v2m/core/error.h"
#include "v2m/core/sparse_model.h"
#include "v2m/io/colmap.h"
#include "v2m/io/depth_io.h"
#include "v2m/io/obj.h"
#include "v2m/io/ply.h"
#include "v2m/io/projection_matrices.h"
#include "v2m/pipeline/manifest.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace v2m::fuzz {
namespace {

namespace fs = std::filesystem;

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path.string());
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `bytes` split at kPartSeparator into exactly `names.size()` files (missing
// parts are empty files, extra separators stay in the last part).
void WriteParts(const std::string& bytes, const fs::path& dir, const std::vector<const char*>& names) {
  std::size_t begin = 0;
  const std::string separator = kPartSeparator;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::size_t end = i + 1 == names.size() ? std::string::npos : bytes.find(separator, begin);
    const std::string part = begin >= bytes.size() ? "" : bytes.substr(begin, end == std::string::npos ? end : end - begin);
    WriteBytes(dir / names[i], part);
    begin = end == std::string::npos ? bytes.size() : end + separator.size();
  }
}

std::string JoinParts(const fs::path& dir, const std::vector<const char*>& names) {
  std::string joined;
  for (std::size_t i = 0; i < names.size(); ++i) joined += (i ? kPartSeparator : "") + ReadBytes(dir / names[i]);
  return joined;
}

// A small model with every kind of entry: two camera models, two images
// with observations of tracked and untracked points, two 3D points.
SparseModel SeedModel() {
  SparseModel m;
  const auto camera = [](std::uint32_t id, CameraModel model, int w, int h, double fx, double fy) {
    SparseCamera c{id, model, {}};
    c.intrinsics.width = w;
    c.intrinsics.height = h;
    c.intrinsics.fx = fx;
    c.intrinsics.fy = fy;
    c.intrinsics.cx = w / 2.0;
    c.intrinsics.cy = h / 2.0;
    return c;
  };
  SparseCamera pinhole = camera(1, CameraModel::kPinhole, 640, 480, 500, 510);
  SparseCamera radial = camera(2, CameraModel::kRadial, 320, 240, 300, 300);
  radial.intrinsics.distortion.k1 = -0.1;
  radial.intrinsics.distortion.k2 = 0.01;
  m.cameras = {{1, pinhole}, {2, radial}};
  for (std::uint32_t id : {1u, 2u}) {
    SparseImage image;
    image.id = id;
    image.camera_id = id;
    image.name = "frame_000" + std::to_string(id) + ".png";
    image.qvec = Vec4d(0.5, 0.5, -0.5, 0.5);
    image.tvec = Vec3d(0.1 * id, -2, 3);
    image.points2d = {Vec2d(10.5, 20.25), Vec2d(100, 200), Vec2d(5, 6)};
    image.point3d_ids = {1, 2, kInvalidPoint3DId};
    m.images.emplace(id, image);
  }
  for (std::uint64_t id : {1u, 2u}) {
    SparsePoint p;
    p.id = id;
    p.xyz = Vec3d(1.0 * id, 2, -3);
    p.color = Rgb8(200, 100, static_cast<std::uint8_t>(id));
    p.error = 0.5;
    p.track = {{1, static_cast<std::uint32_t>(id - 1)}, {2, static_cast<std::uint32_t>(id - 1)}};
    m.points.emplace(id, p);
  }
  return m;
}

TriangleMesh SeedMesh(bool textured) {
  TriangleMesh mesh;
  mesh.vertices = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1)};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}};
  mesh.colors = {Rgb8(255, 0, 0), Rgb8(0, 255, 0), Rgb8(0, 0, 255), Rgb8(9, 9, 9)};
  if (textured) {
    for (int i = 0; i < 9; ++i) mesh.wedge_uvs.push_back(Vec2f(0.1f * i, 0.05f * i));
    mesh.face_texture = {0, 0, -1};
  }
  return mesh;
}

DepthMap SeedDepth() {
  DepthMap depth(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) depth.at(x, y) = y == 1 && x == 2 ? 0.f : 1.5f + 0.25f * x + y;
  return depth;
}

std::vector<io::FrameProjection> SeedProjections() {
  std::vector<io::FrameProjection> frames;
  for (int i = 1; i <= 2; ++i) {
    io::FrameProjection f;
    f.name = "frame_000" + std::to_string(i) + ".png";
    Mat3d K;
    K << 500, 0, 320, 0, 510, 240, 0, 0, 1;
    const Mat3d R = Eigen::AngleAxisd(0.1 * i, Vec3d::UnitY()).toRotationMatrix();
    const Vec3d t(0.1 * i, 0, 2);
    f.P.leftCols<3>() = K * R;
    f.P.col(3) = K * t;
    f.K = K;
    f.R = R;
    f.t = t;
    frames.push_back(f);
  }
  return frames;
}

// A float map file (the extension picks the format) read as a depth map and
// as any float image: the two readers share the header parser but check
// different things.
void ReadFloatMap(const std::string& bytes, const fs::path& path) {
  WriteBytes(path, bytes);
  try {
    io::ReadDepthMap(path);
  } catch (const Error&) {
  }
  io::ReadFloatImage(path);
}

const std::vector<const char*> kColmapText = {"cameras.txt", "images.txt", "points3D.txt"};
const std::vector<const char*> kColmapBinary = {"cameras.bin", "images.bin", "points3D.bin"};
const std::vector<const char*> kObj = {"model.obj", "model.mtl"};

std::vector<Reader> MakeReaders() {
  return {
      {"colmap_text",
       [](const std::string& b, const fs::path& s) {
         WriteParts(b, s, kColmapText);
         io::ReadColmapModel(s);  // the path users take (text: no .bin here)
       },
       [](const fs::path& s) {
         io::WriteColmapModel(SeedModel(), s, io::ColmapFormat::kText);
         return std::vector<std::string>{JoinParts(s, kColmapText)};
       }},
      {"colmap_binary",
       [](const std::string& b, const fs::path& s) {
         WriteParts(b, s, kColmapBinary);
         io::ReadColmapModel(s);
       },
       [](const fs::path& s) {
         io::WriteColmapModel(SeedModel(), s, io::ColmapFormat::kBinary);
         return std::vector<std::string>{JoinParts(s, kColmapBinary)};
       }},
      {"ply",  // as a mesh and as a point cloud: both readers share the header parser
       [](const std::string& b, const fs::path& s) {
         WriteBytes(s / "m.ply", b);
         try {
           io::ReadPly(s / "m.ply");
         } catch (const Error&) {
         }
         io::ReadPlyPointCloud(s / "m.ply");
       },
       [](const fs::path& s) {
         std::vector<std::string> seeds;
         for (io::PlyFormat f : {io::PlyFormat::kAscii, io::PlyFormat::kBinaryLittleEndian,
                                 io::PlyFormat::kBinaryBigEndian}) {
           io::WritePly(s / "m.ply", SeedMesh(false), f);
           seeds.push_back(ReadBytes(s / "m.ply"));
         }
         return seeds;
       }},
      {"obj",  // model.obj | model.mtl
       [](const std::string& b, const fs::path& s) {
         WriteParts(b, s, kObj);
         std::vector<fs::path> textures;
         io::ReadObj(s / "model.obj", &textures);
       },
       [](const fs::path& s) {
         io::WriteObj(s / "model.obj", SeedMesh(true), {cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))});
         return std::vector<std::string>{JoinParts(s, kObj)};
       }},
      {"pfm",
       [](const std::string& b, const fs::path& s) { ReadFloatMap(b, s / "d.pfm"); },
       [](const fs::path& s) {
         io::WriteDepthMap(s / "d.pfm", SeedDepth());
         io::WriteFloatImage(s / "c.pfm", cv::Mat(2, 3, CV_32FC3, cv::Scalar(1, 2, 3)));
         return std::vector<std::string>{ReadBytes(s / "d.pfm"), ReadBytes(s / "c.pfm")};
       }},
      {"colmap_depth",  // COLMAP's dense .bin float maps
       [](const std::string& b, const fs::path& s) { ReadFloatMap(b, s / "d.bin"); },
       [](const fs::path& s) {
         io::WriteDepthMap(s / "d.bin", SeedDepth());
         io::WriteFloatImage(s / "n.bin", cv::Mat(2, 3, CV_32FC3, cv::Scalar(0, 0, 1)));
         return std::vector<std::string>{ReadBytes(s / "d.bin"), ReadBytes(s / "n.bin")};
       }},
      {"par",  // Middlebury *_par.txt
       [](const std::string& b, const fs::path& s) {
         WriteBytes(s / "x_par.txt", b);
         io::ReadMiddleburyPar(s / "x_par.txt");
       },
       [](const fs::path& s) {
         io::WriteMiddleburyPar(SeedProjections(), s / "x_par.txt");
         return std::vector<std::string>{ReadBytes(s / "x_par.txt")};
       }},
      {"projmatrix",  // one <stem>.projmatrix in a folder
       [](const std::string& b, const fs::path& s) {
         fs::create_directories(s / "p");
         WriteBytes(s / "p" / "a.projmatrix", b);
         io::ReadProjMatrixDir(s / "p");
       },
       [](const fs::path& s) {
         io::WriteProjMatrixDir({SeedProjections().front()}, s / "p");
         return std::vector<std::string>{ReadBytes(s / "p" / "frame_0001.projmatrix")};
       }},
      {"manifest",  // a workspace's manifest.json
       [](const std::string& b, const fs::path& s) {
         WriteBytes(s / "manifest.json", b);
         pipeline::ReadManifest(s / "manifest.json");
       },
       [](const fs::path& s) {
         pipeline::Manifest m;
         m.inputs = {{"images", "/data/images"}, {"poses", "colmap:/data/sparse"}};
         pipeline::StageRecord& r = m.FindOrAdd("frames");
         r.status = pipeline::StageStatus::kComplete;
         r.input_hash = 0x1234567890abcdefULL;
         r.options = {{"keyframes", {{"blur_ratio", 0.5}}}};
         r.outputs = {{"frames/keyframes.json", 42}};
         r.started = "2026-12-20T05:00:00Z";
         r.finished = "2026-12-20T05:00:01Z";
         m.FindOrAdd("sparse").error = "failed: example";
         pipeline::WriteManifest(s / "manifest.json", m);
         return std::vector<std::string>{ReadBytes(s / "manifest.json")};
       }},
  };
}

}  // namespace

const std::vector<Reader>& Readers() {
  static const std::vector<Reader> readers = MakeReaders();
  return readers;
}

const Reader& FindReader(const std::string& name) {
  std::string names;
  for (const Reader& r : Readers()) {
    if (name == r.name) return r;
    names += std::string(names.empty() ? "" : ", ") + r.name;
  }
  throw std::invalid_argument("fuzz: no reader '" + name + "' (readers: " + names + ")");
}

}  // namespace v2m::fuzz

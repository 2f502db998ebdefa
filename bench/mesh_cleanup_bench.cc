// Clean-up of a fused mesh (tessellate/mesh_cleanup.h), step by step: reads
// a PLY (e.g. the fused.ply of `video2mesh tessellate --fusion volume`),
// cleans it with the given budget and prints the time of each step.
//
//   v2m_bench_mesh_cleanup MESH.ply [MAX_FACES [MAX_ERROR [OUT.ply]]]
#include "v2m/io/ply.h"
#include "v2m/tessellate/mesh_cleanup.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH.ply [MAX_FACES [MAX_ERROR [OUT.ply]]]\n", argv[0]);
    return 2;
  }
  try {
    const v2m::TriangleMesh mesh = v2m::io::ReadPly(argv[1]);
    v2m::tessellate::CleanupOptions o;
    if (argc > 2) o.max_faces = std::atoll(argv[2]);
    if (argc > 3) o.max_error = std::atof(argv[3]);
    v2m::tessellate::CleanupStats s;
    const auto t0 = std::chrono::steady_clock::now();
    const v2m::TriangleMesh out = v2m::tessellate::CleanMesh(mesh, o, &s);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s\n", v2m::tessellate::ToJson(s).dump(2).c_str());
    std::printf("total %.3f s, %zu -> %zu faces\n", total, mesh.faces.size(), out.faces.size());
    if (argc > 4) v2m::io::WritePly(argv[4], out, v2m::io::PlyFormat::kBinaryLittleEndian);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

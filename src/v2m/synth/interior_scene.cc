// The interior scene: a furnished room of 8 × 6 × 3 m (x east, y north, z up;
// the floor at z = 0, the room spans x ∈ [0, 8], y ∈ [0, 6]) with a polished
// stone floor that is weakly textured and glossy (it mirrors the room, so its
// colour changes with the viewpoint), weakly textured plaster walls and
// ceiling, two ceiling lamps, furniture (a table on a rug, a sofa, a
// sideboard, a bookshelf, a stack of boxes), three paintings, and in the
// north wall (12 cm thick) a doorway and an interior window of glass, both
// into a back room (x ∈ [1, 7.2], y ∈ [6.12, 8.1], parquet floor, its own
// lamp, a bookshelf and a cabinet) that is seen only through them.
//
// Ground truth: the glass pane is in gt/mesh.ply (a reconstruction that puts
// a surface there is not wrong) but, transparent, it is not in the depth
// maps (they see the opaque surface behind it) nor among the dense
// ground-truth points (no method can be asked to complete it).
#include "v2m/synth/scene.h"
#include "v2m/synth/textures.h"

#include <algorithm>
#include <array>
#include <vector>

namespace v2m::synth {

namespace {

// A rectangle of a plane: origin + a·u + b·v, a ∈ [a0, a1], b ∈ [b0, b1],
// facing `normal`; texture tiles along u and v of the given size (metres).
struct PlaneRect {
  Vec3d origin, u, v, normal;
  double a0, a1, b0, b1;
};

void AddRect(SceneBuilder& b, const PlaneRect& r, int material, const Vec2d& tile, const Vec2d& uv_offset = {0, 0}) {
  UvMap uv;
  uv.origin = r.origin;
  uv.u_axis = r.u;
  uv.v_axis = r.v;
  uv.u_size = tile.x();
  uv.v_size = tile.y();
  uv.u_offset = uv_offset.x();
  uv.v_offset = uv_offset.y();
  auto at = [&](double a, double c) -> Vec3d { return r.origin + a * r.u + c * r.v; };
  b.AddPolygon({at(r.a0, r.b0), at(r.a1, r.b0), at(r.a1, r.b1), at(r.a0, r.b1)}, uv, material, r.normal);
}

// An opening of a wall: a ∈ [a0, a1] along it, z ∈ [z0, z1].
struct Opening {
  double a0, a1, z0, z1;
};

// A wall face of length `length` and height `height` with rectangular holes:
// the face is cut along every opening's edges into cells, and the cells
// outside the openings are kept.
void AddWall(SceneBuilder& b, const Vec3d& origin, const Vec3d& along, const Vec3d& normal, double length,
             double height, const std::vector<Opening>& openings, int material) {
  std::vector<double> as = {0, length}, zs = {0, height};
  for (const Opening& o : openings) {
    as.insert(as.end(), {o.a0, o.a1});
    zs.insert(zs.end(), {o.z0, o.z1});
  }
  for (auto* cuts : {&as, &zs}) {
    std::sort(cuts->begin(), cuts->end());
    cuts->erase(std::unique(cuts->begin(), cuts->end()), cuts->end());
  }
  const Vec2d tile = b.TileSize(material);
  for (std::size_t i = 0; i + 1 < as.size(); ++i)
    for (std::size_t j = 0; j + 1 < zs.size(); ++j) {
      const double am = 0.5 * (as[i] + as[i + 1]), zm = 0.5 * (zs[j] + zs[j + 1]);
      const bool hole = std::any_of(openings.begin(), openings.end(), [&](const Opening& o) {
        return am > o.a0 && am < o.a1 && zm > o.z0 && zm < o.z1;
      });
      if (!hole) AddRect(b, {origin, along, Vec3d::UnitZ(), normal, as[i], as[i + 1], zs[j], zs[j + 1]}, material, tile);
    }
}

// An axis-aligned box with four sides and its top (it stands on something)
// or, `hanging`, its bottom (it hangs from the ceiling); the side facing
// `front` (one of ±x, ±y) gets `front_material`, the other faces `material`.
void AddBox(SceneBuilder& b, const Vec3d& lo, const Vec3d& hi, int material, int front_material = -1,
            const Vec3d& front = Vec3d::Zero(), bool hanging = false) {
  const Vec3d X = Vec3d::UnitX(), Y = Vec3d::UnitY(), Z = Vec3d::UnitZ();
  auto pick = [&](const Vec3d& n) { return front_material >= 0 && n == front ? front_material : material; };
  // Origins at the box's lower corner so that a front's texture starts at its edge.
  const Vec3d cap_origin(lo.x(), lo.y(), hanging ? lo.z() : hi.z());
  const Vec3d cap_normal = hanging ? Vec3d(-Z) : Z;
  AddRect(b, {cap_origin, X, Y, cap_normal, 0, hi.x() - lo.x(), 0, hi.y() - lo.y()}, material, b.TileSize(material));
  for (const Vec3d& n : {X, Vec3d(-X), Y, Vec3d(-Y)}) {
    const bool along_x = n.y() != 0;
    const Vec3d u = along_x ? X : Y;
    const double plane = (n.x() + n.y()) > 0 ? (along_x ? hi.y() : hi.x()) : (along_x ? lo.y() : lo.x());
    const Vec3d origin = along_x ? Vec3d(lo.x(), plane, lo.z()) : Vec3d(plane, lo.y(), lo.z());
    const double length = along_x ? hi.x() - lo.x() : hi.y() - lo.y();
    AddRect(b, {origin, u, Z, n, 0, length, 0, hi.z() - lo.z()}, pick(n), b.TileSize(pick(n)));
  }
}

}  // namespace

Scene BuildInteriorScene(std::uint64_t seed) {
  SceneBuilder b("interior");
  const int floor = b.AddMaterial("polished_floor", kFloorStoneTexture, Region::kGround, /*weak=*/true);
  b.material(floor).reflectance = 0.08f;
  const int walls = b.AddMaterial("plaster_walls", kInteriorPlasterTexture, Region::kWall, /*weak=*/true);
  const int ceiling = b.AddMaterial("ceiling", kInteriorPlasterTexture, Region::kRoof, /*weak=*/true);
  const int parquet = b.AddMaterial("back_room_parquet", kParquetTexture, Region::kGround);
  const int wood = b.AddMaterial("wood", kWoodTexture, Region::kDetail);
  const int fabric = b.AddMaterial("sofa_fabric", kFabricTexture, Region::kDetail);
  const int books = b.AddMaterial("books", kBooksTexture, Region::kDetail);
  const int painting = b.AddMaterial("paintings", kPaintingTexture, Region::kDetail);
  const int rug = b.AddMaterial("rug", kRugTexture, Region::kDetail);
  const int cardboard = b.AddMaterial("boxes", kConcreteTexture, Region::kDetail);
  const int lamp = b.AddMaterial("lamps", kLampTexture, Region::kDetail);
  b.material(lamp).emissive = true;
  const int glass = b.AddMaterial("glass_pane", kGlassPaneTexture, Region::kDetail);
  b.material(glass).transmittance = 0.9f;
  b.material(glass).reflectance = 0.05f;

  const Vec3d X = Vec3d::UnitX(), Y = Vec3d::UnitY(), Z = Vec3d::UnitZ();
  const double W = 8, D = 6, H = 3, wall = 0.12;     // the main room and the north wall's thickness
  const double bx0 = 1.0, bx1 = 7.2, by1 = 8.1;      // the back room (y from D + wall)
  const double by0 = D + wall;
  const Opening door{5.3, 6.3, 0.0, 2.1}, window{1.6, 3.8, 0.9, 2.1};

  // Main room: floor, ceiling, four walls (facing in).
  AddRect(b, {Vec3d::Zero(), X, Y, Z, 0, W, 0, D}, floor, b.TileSize(floor));
  AddRect(b, {Vec3d(0, 0, H), X, Y, -Z, 0, W, 0, D}, ceiling, b.TileSize(ceiling));
  AddWall(b, Vec3d(0, 0, 0), X, Y, W, H, {}, walls);             // south
  AddWall(b, Vec3d(0, 0, 0), Y, X, D, H, {}, walls);             // west
  AddWall(b, Vec3d(W, 0, 0), Y, -X, D, H, {}, walls);            // east
  AddWall(b, Vec3d(0, D, 0), X, -Y, W, H, {door, window}, walls);  // north, with the openings
  // The north wall's reveals (through its thickness) and the doorway's threshold.
  for (const Opening& o : {door, window}) {
    AddRect(b, {Vec3d(o.a0, D, 0), Y, Z, X, 0, wall, o.z0, o.z1}, walls, b.TileSize(walls));
    AddRect(b, {Vec3d(o.a1, D, 0), Y, Z, -X, 0, wall, o.z0, o.z1}, walls, b.TileSize(walls));
    AddRect(b, {Vec3d(0, D, o.z1), X, Y, -Z, o.a0, o.a1, 0, wall}, walls, b.TileSize(walls));
    const int sill = o.z0 > 0 ? wood : floor;
    AddRect(b, {Vec3d(0, D, o.z0), X, Y, Z, o.a0, o.a1, 0, wall}, sill, b.TileSize(sill));
  }
  // The pane, in the middle of the wall's thickness.
  AddRect(b, {Vec3d(0, D + 0.5 * wall, 0), X, Z, -Y, window.a0, window.a1, window.z0, window.z1}, glass,
          b.TileSize(glass));

  // Back room: parquet, ceiling, the back of the north wall (with the same
  // openings, shifted into the room's own frame), three walls.
  AddRect(b, {Vec3d(0, 0, 0), X, Y, Z, bx0, bx1, by0, by1}, parquet, b.TileSize(parquet));
  AddRect(b, {Vec3d(0, 0, H), X, Y, -Z, bx0, bx1, by0, by1}, ceiling, b.TileSize(ceiling));
  const Opening door_back{door.a0 - bx0, door.a1 - bx0, door.z0, door.z1};
  const Opening window_back{window.a0 - bx0, window.a1 - bx0, window.z0, window.z1};
  AddWall(b, Vec3d(bx0, by0, 0), X, Y, bx1 - bx0, H, {door_back, window_back}, walls);
  AddWall(b, Vec3d(bx0, by1, 0), X, -Y, bx1 - bx0, H, {}, walls);
  AddWall(b, Vec3d(bx0, by0, 0), Y, X, by1 - by0, H, {}, walls);
  AddWall(b, Vec3d(bx1, by0, 0), Y, -X, by1 - by0, H, {}, walls);

  // Furniture. A table (1.6 × 0.9 m, 76 cm high) on a rug in the middle.
  const Vec2d t0(3.2, 2.55), t1(4.8, 3.45);
  AddRect(b, {Vec3d(2.9, 2.3, 0.008), X, Y, Z, 0, 2.2, 0, 1.4}, rug, Vec2d(2.2, 1.4));
  AddBox(b, Vec3d(t0.x(), t0.y(), 0.72), Vec3d(t1.x(), t1.y(), 0.76), wood);
  for (const Vec2d& c : {Vec2d(t0.x() + 0.06, t0.y() + 0.06), Vec2d(t1.x() - 0.12, t0.y() + 0.06),
                         Vec2d(t0.x() + 0.06, t1.y() - 0.12), Vec2d(t1.x() - 0.12, t1.y() - 0.12)})
    AddBox(b, Vec3d(c.x(), c.y(), 0.008), Vec3d(c.x() + 0.06, c.y() + 0.06, 0.72), wood);
  // A sofa against the west wall: seat, back, armrests.
  AddBox(b, Vec3d(0.05, 1.8, 0), Vec3d(0.95, 4.0, 0.45), fabric);
  AddBox(b, Vec3d(0.05, 1.8, 0.45), Vec3d(0.3, 4.0, 0.85), fabric);
  AddBox(b, Vec3d(0.3, 1.8, 0.45), Vec3d(0.95, 1.98, 0.62), fabric);
  AddBox(b, Vec3d(0.3, 3.82, 0.45), Vec3d(0.95, 4.0, 0.62), fabric);
  // A sideboard against the south wall, a bookshelf against the east wall,
  // boxes in the north-east corner.
  AddBox(b, Vec3d(2.5, 0.02, 0), Vec3d(4.5, 0.5, 0.85), wood);
  AddBox(b, Vec3d(7.6, 1.0, 0), Vec3d(7.98, 3.0, 2.0), wood, books, -X);
  AddBox(b, Vec3d(7.1, 4.7, 0), Vec3d(7.9, 5.5, 0.6), cardboard);
  AddBox(b, Vec3d(7.25, 4.85, 0.6), Vec3d(7.8, 5.35, 1.0), cardboard);
  // Back room: a bookshelf behind the window, a cabinet facing the doorway.
  AddBox(b, Vec3d(1.5, 7.75, 0), Vec3d(4.0, 8.08, 2.0), wood, books, -Y);
  AddBox(b, Vec3d(5.0, 7.6, 0), Vec3d(6.6, 8.08, 1.0), wood);
  // Paintings, 5 mm off the walls; the texture holds 2 × 2 pictures (each
  // painting shows one).
  AddRect(b, {Vec3d(0, 0.005, 0), X, Z, Y, 2.9, 4.1, 1.3, 2.1}, painting, Vec2d(2.4, 1.6), Vec2d(-2.9 / 2.4, -1.3 / 1.6));
  AddRect(b, {Vec3d(0.005, 0, 0), Y, Z, X, 2.3, 3.5, 1.3, 2.1}, painting, Vec2d(2.4, 1.6),
          Vec2d(0.5 - 2.3 / 2.4, -1.3 / 1.6));
  AddRect(b, {Vec3d(W - 0.005, 0, 0), Y, Z, -X, 4.0, 5.0, 1.2, 2.0}, painting, Vec2d(2.0, 1.6),
          Vec2d(-4.0 / 2.0, 0.5 - 1.2 / 1.6));
  // Lamps: flat boxes under the ceiling, lit (emissive); the bulbs just below.
  const std::array<Vec3d, 3> lamps = {Vec3d(2.7, 3.0, H), Vec3d(5.3, 3.0, H), Vec3d(4.1, 7.1, H)};
  for (const Vec3d& c : lamps)
    AddBox(b, c + Vec3d(-0.25, -0.25, -0.06), c + Vec3d(0.25, 0.25, -0.001), lamp, -1, Vec3d::Zero(), true);

  BoundingBox roi;
  roi.Extend(Vec3d(0, 0, 0));
  roi.Extend(Vec3d(W, by1, H));
  ViewHints hints;
  hints.centre = Vec3d(4.0, 3.0, 0);
  hints.half_extent = Vec2d(2.2, 1.45);
  Scene scene = b.Build(roi, hints, seed);
  // Downlights: the bulbs 15 cm under the ceiling, shining down.
  for (std::size_t i = 0; i < lamps.size(); ++i)
    scene.lights.push_back({lamps[i] - Vec3d(0, 0, 0.15), 0.08, i < 2 ? 6.0 : 4.0, -Z});
  scene.info.max_height = H;
  return scene;
}

}  // namespace v2m::synth

#include "tactex/geometry/signed_distance_field.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Point ToPoint(const Eigen::Vector3d& v) { return Point(v.x(), v.y(), v.z()); }

std::vector<Triangle> ToTriangles(const TriangleMesh& mesh) {
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    triangles.emplace_back(ToPoint(mesh.vertices[t[0]]), ToPoint(mesh.vertices[t[1]]),
                           ToPoint(mesh.vertices[t[2]]));
  }
  return triangles;
}

// Bump when the cache file layout or the way values are computed changes: old cache
// files then stop matching (the version is part of the key and of the header).
constexpr uint32_t kCacheFormatVersion = 1;
constexpr char kCacheMagic[8] = {'T', 'A', 'C', 'T', 'X', 'S', 'D', 'F'};
constexpr int64_t kMaxNodes = int64_t{1} << 27;  // 512 MB of floats.
// Distance queries run on two threads: the machines we target have two cores.
constexpr int kBuildThreads = 2;
constexpr double kPi = 3.14159265358979323846;

// The grid a mesh and options give: the mesh's bounds grown by the padding, rounded up
// to whole voxels, at least two nodes along every axis.
struct Grid {
  Eigen::Vector3d origin;
  Eigen::Vector3i dims;
  double resolution_m;

  int64_t num_nodes() const { return int64_t{dims.x()} * dims.y() * dims.z(); }
  int64_t Index(int i, int j, int k) const { return (int64_t{k} * dims.y() + j) * dims.x() + i; }
  Eigen::Vector3d Node(int i, int j, int k) const {
    return origin + resolution_m * Eigen::Vector3d(i, j, k);
  }
};

Grid MakeGrid(const TriangleMesh& mesh, const SdfOptions& options) {
  ThrowIfInvalid(options, "SdfOptions");
  Grid grid;
  grid.resolution_m = options.resolution_m;
  grid.origin = mesh.min_corner() - Eigen::Vector3d::Constant(options.padding_m);
  const Eigen::Vector3d size =
      mesh.max_corner() - mesh.min_corner() + Eigen::Vector3d::Constant(2.0 * options.padding_m);
  double num_nodes = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil(size[a] / options.resolution_m);
    num_nodes *= cells + 1.0;
    if (num_nodes > static_cast<double>(kMaxNodes)) {
      TACTEX_THROW("SdfOptions: a " << options.resolution_m << " m grid over this mesh ("
                                    << size.transpose() << " m with padding) needs more than "
                                    << kMaxNodes << " nodes; use a coarser resolution_m");
    }
    grid.dims[a] = std::max(2, static_cast<int>(cells) + 1);
  }
  return grid;
}

// 64-bit FNV-1a, fed in pieces.
class Fnv1a {
 public:
  void Add(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      hash_ = (hash_ ^ bytes[i]) * 0x100000001b3ULL;
    }
  }
  template <typename T>
  void AddValue(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    Add(&value, sizeof(value));
  }
  uint64_t hash() const { return hash_; }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ULL;
};

// ---------------------------------------------------------------------------------------
// Inside/outside.
//
// Along every grid line parallel to an axis, the crossings of the line with the triangles
// give a winding number at each node (+1 entering through a face whose outward normal
// points against the line, -1 leaving). Counting from both ends of the line gives the
// same answer on a closed mesh, and on a union of overlapping closed parts (winding 2 in
// an overlap is still inside). Where the two ends disagree the line went through a hole
// and abstains; the three axes then vote, and the rare tie is settled by the generalized
// winding number (Jacobson et al. 2013).

// Lines are moved off the grid by these fractions of a voxel (irrational, tiny), so that
// they do not run exactly through the edges and vertices of meshes built on round numbers.
constexpr std::array<double, 3> kLineJitter = {0.70710678118654752e-4, 0.57721566490153286e-4,
                                               0.61803398874989485e-4};

// The 2D edge function of `q` against edge (a, b): positive when q is left of a→b. It is
// evaluated with the endpoints in a canonical order so that the two triangles sharing an
// edge compute exactly opposite values, and zero counts as left of the canonical
// direction: a line through a shared edge then crosses exactly one of the two triangles.
double EdgeFunction(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q) {
  const bool canonical = a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  const Eigen::Vector2d& p0 = canonical ? a : b;
  const Eigen::Vector2d& p1 = canonical ? b : a;
  double value = (p1.x() - p0.x()) * (q.y() - p0.y()) - (p1.y() - p0.y()) * (q.x() - p0.x());
  if (value == 0.0) value = std::numeric_limits<double>::min();
  return canonical ? value : -value;
}

struct Crossing {
  int64_t line;
  double t;   // Coordinate along the line's axis.
  int delta;  // Change of the winding number when passing the crossing in +axis direction.
  bool operator<(const Crossing& other) const {
    return line != other.line ? line < other.line : t < other.t;
  }
};

// Adds each node's vote (+1 inside, -1 outside, 0 abstain) along lines parallel to `axis`
// to `votes`. `orientation` is +1 for a mesh with outward normals, -1 for an inverted one.
void VoteAlongAxis(const TriangleMesh& mesh, const Grid& grid, int axis, int orientation,
                   std::vector<int8_t>* votes) {
  const int u = (axis + 1) % 3;
  const int v = (axis + 2) % 3;
  const double res = grid.resolution_m;
  const double line_u0 = grid.origin[u] + kLineJitter[u] * res;
  const double line_v0 = grid.origin[v] + kLineJitter[v] * res;
  const int num_u = grid.dims[u];
  const int num_v = grid.dims[v];

  std::vector<Crossing> crossings;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const std::array<Eigen::Vector3d, 3> p = {mesh.vertices[t[0]], mesh.vertices[t[1]],
                                              mesh.vertices[t[2]]};
    const std::array<Eigen::Vector2d, 3> q = {Eigen::Vector2d(p[0][u], p[0][v]),
                                              Eigen::Vector2d(p[1][u], p[1][v]),
                                              Eigen::Vector2d(p[2][u], p[2][v])};
    // Twice the signed area of the projection: the normal's component along the axis.
    const double area2 =
        (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
    if (area2 == 0.0) continue;  // Parallel to the lines.
    const double sign = area2 > 0.0 ? 1.0 : -1.0;
    const Eigen::Vector2d low = q[0].cwiseMin(q[1]).cwiseMin(q[2]);
    const Eigen::Vector2d high = q[0].cwiseMax(q[1]).cwiseMax(q[2]);
    // One line of margin either side; the edge test decides.
    const int iu_begin = std::max(0, static_cast<int>(std::floor((low.x() - line_u0) / res)));
    const int iu_end = std::min(num_u - 1, static_cast<int>(std::ceil((high.x() - line_u0) / res)));
    const int iv_begin = std::max(0, static_cast<int>(std::floor((low.y() - line_v0) / res)));
    const int iv_end = std::min(num_v - 1, static_cast<int>(std::ceil((high.y() - line_v0) / res)));
    for (int iv = iv_begin; iv <= iv_end; ++iv) {
      for (int iu = iu_begin; iu <= iu_end; ++iu) {
        const Eigen::Vector2d line(line_u0 + iu * res, line_v0 + iv * res);
        // e[i] is the edge function of the edge opposite vertex i, a barycentric weight.
        const std::array<double, 3> e = {EdgeFunction(q[1], q[2], line),
                                         EdgeFunction(q[2], q[0], line),
                                         EdgeFunction(q[0], q[1], line)};
        if (sign * e[0] <= 0.0 || sign * e[1] <= 0.0 || sign * e[2] <= 0.0) continue;
        const double at =
            (e[0] * p[0][axis] + e[1] * p[1][axis] + e[2] * p[2][axis]) / (e[0] + e[1] + e[2]);
        const double lo = std::min({p[0][axis], p[1][axis], p[2][axis]});
        const double hi = std::max({p[0][axis], p[1][axis], p[2][axis]});
        // Entering (winding +1) through a face whose normal points against the line.
        crossings.push_back({int64_t{iv} * num_u + iu, std::clamp(at, lo, hi),
                             sign > 0.0 ? -orientation : orientation});
      }
    }
  }
  std::sort(crossings.begin(), crossings.end());

  std::array<int, 3> node{};
  auto begin = crossings.begin();
  for (int64_t line = 0; line < int64_t{num_u} * num_v; ++line) {
    auto end = begin;
    int total = 0;
    while (end != crossings.end() && end->line == line) total += (end++)->delta;
    node[u] = static_cast<int>(line % num_u);
    node[v] = static_cast<int>(line / num_u);
    int winding = 0;
    auto next = begin;
    for (int s = 0; s < grid.dims[axis]; ++s) {
      node[axis] = s;
      const double coordinate = grid.origin[axis] + s * res;
      while (next != end && next->t < coordinate) winding += (next++)->delta;
      const bool inside_from_low = winding > 0;
      const bool inside_from_high = winding - total > 0;
      if (inside_from_low == inside_from_high) {
        (*votes)[grid.Index(node[0], node[1], node[2])] += inside_from_low ? 1 : -1;
      }
    }
    begin = end;
  }
}

// The generalized winding number of the mesh at `point` (1 inside, 0 outside a closed
// mesh): the sum of the triangles' signed solid angles over 4π (Van Oosterom & Strackee).
double GeneralizedWindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& point) {
  double solid_angle = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - point;
    const Eigen::Vector3d b = mesh.vertices[t[1]] - point;
    const Eigen::Vector3d c = mesh.vertices[t[2]] - point;
    const double la = a.norm();
    const double lb = b.norm();
    const double lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    solid_angle += 2.0 * std::atan2(numerator, denominator);
  }
  return solid_angle / (4.0 * kPi);
}

// ---------------------------------------------------------------------------------------
// Cache file: this header, then the values as native floats, i-fastest. Native byte order
// (a cache is local to one machine).
struct CacheHeader {
  char magic[8];
  uint32_t version;
  uint32_t header_bytes;
  uint64_t key;
  int32_t dims[3];
  uint32_t reserved;
  double origin[3];
  double resolution_m;
  uint64_t values_checksum;
};
static_assert(sizeof(CacheHeader) == 80 && std::is_trivially_copyable_v<CacheHeader>);

uint64_t Checksum(const std::vector<float>& values) {
  Fnv1a hash;
  hash.Add(values.data(), values.size() * sizeof(float));
  return hash.hash();
}

fs::path CachePath(const fs::path& cache_dir, uint64_t key) {
  char name[32];
  std::snprintf(name, sizeof(name), "sdf-%016llx.bin", static_cast<unsigned long long>(key));
  return cache_dir / name;
}

// The values stored for `grid` under `key`, or nothing when the file is missing, of
// another version or grid, truncated or corrupt.
std::optional<std::vector<float>> ReadCache(const fs::path& path, uint64_t key, const Grid& grid) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  CacheHeader header;
  if (!in.read(reinterpret_cast<char*>(&header), sizeof(header))) return std::nullopt;
  if (std::memcmp(header.magic, kCacheMagic, sizeof(kCacheMagic)) != 0 ||
      header.version != kCacheFormatVersion || header.header_bytes != sizeof(CacheHeader) ||
      header.key != key || header.resolution_m != grid.resolution_m) {
    return std::nullopt;
  }
  for (int a = 0; a < 3; ++a) {
    if (header.dims[a] != grid.dims[a] || header.origin[a] != grid.origin[a]) return std::nullopt;
  }
  std::error_code error;
  const uintmax_t file_bytes = fs::file_size(path, error);
  const uintmax_t expected_bytes = sizeof(CacheHeader) + grid.num_nodes() * sizeof(float);
  if (error || file_bytes != expected_bytes) return std::nullopt;
  std::vector<float> values(grid.num_nodes());
  if (!in.read(reinterpret_cast<char*>(values.data()), values.size() * sizeof(float))) {
    return std::nullopt;
  }
  if (Checksum(values) != header.values_checksum) return std::nullopt;
  for (float value : values) {
    if (!std::isfinite(value)) return std::nullopt;
  }
  return values;
}

// Writes to a file of its own beside the target, then renames it over the target, so a
// reader never sees a partial file and concurrent writers do not interleave. Returns
// false (and leaves no temporary file) when the folder is not writable.
bool WriteCache(const fs::path& path, uint64_t key, const Grid& grid,
                const std::vector<float>& values) {
  static std::atomic<int> counter{0};
  std::error_code error;
  fs::create_directories(path.parent_path(), error);
  if (error) return false;
  const fs::path temporary = path.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                             std::to_string(counter.fetch_add(1));
  CacheHeader header{};
  std::memcpy(header.magic, kCacheMagic, sizeof(kCacheMagic));
  header.version = kCacheFormatVersion;
  header.header_bytes = sizeof(CacheHeader);
  header.key = key;
  for (int a = 0; a < 3; ++a) {
    header.dims[a] = grid.dims[a];
    header.origin[a] = grid.origin[a];
  }
  header.resolution_m = grid.resolution_m;
  header.values_checksum = Checksum(values);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(&header), sizeof(header));
    out.write(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    out.close();
    if (!out) {
      fs::remove(temporary, error);
      return false;
    }
  }
  fs::rename(temporary, path, error);
  if (error) {
    fs::remove(temporary, error);
    return false;
  }
  return true;
}

}  // namespace

SignedDistanceField SignedDistanceField::Build(const TriangleMesh& mesh,
                                               const SdfOptions& options) {
  ValidateMesh(mesh, "SignedDistanceField::Build");
  const Grid grid = MakeGrid(mesh, options);

  const std::vector<Triangle> triangles = ToTriangles(mesh);
  AabbTree tree(triangles.begin(), triangles.end());
  // Build now: the lazy build (and the KD-tree for hints) must not race between threads.
  tree.build();
  tree.accelerate_distance_queries();

  const int orientation = mesh.Volume() >= 0.0 ? 1 : -1;
  std::vector<int8_t> votes(grid.num_nodes(), 0);
  for (int axis = 0; axis < 3; ++axis) VoteAlongAxis(mesh, grid, axis, orientation, &votes);

  SignedDistanceField field;
  field.origin_ = grid.origin;
  field.dims_ = grid.dims;
  field.resolution_m_ = grid.resolution_m;
  field.values_.resize(grid.num_nodes());

  // Threads take whole z slices; each slice starts its own chain of hints (the previous
  // node's closest point, visiting rows back and forth), so the values do not depend on
  // which thread computed them.
  std::atomic<int> next_slice{0};
  std::vector<std::exception_ptr> failures(kBuildThreads);
  const auto work = [&](int thread) {
    try {
      for (int k = next_slice++; k < grid.dims.z(); k = next_slice++) {
        std::optional<Point> hint;
        for (int j = 0; j < grid.dims.y(); ++j) {
          for (int step = 0; step < grid.dims.x(); ++step) {
            const int i = j % 2 == 0 ? step : grid.dims.x() - 1 - step;
            const Eigen::Vector3d node = grid.Node(i, j, k);
            const Point query = ToPoint(node);
            const Point closest =
                hint ? tree.closest_point(query, *hint) : tree.closest_point(query);
            hint = closest;
            const double distance = std::sqrt(CGAL::squared_distance(query, closest));
            const int64_t index = grid.Index(i, j, k);
            const bool inside =
                votes[index] > 0 ||
                (votes[index] == 0 && orientation * GeneralizedWindingNumber(mesh, node) > 0.5);
            field.values_[index] = static_cast<float>(inside ? -distance : distance);
          }
        }
      }
    } catch (...) {
      failures[thread] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (int thread = 1; thread < kBuildThreads; ++thread) threads.emplace_back(work, thread);
  work(0);
  for (std::thread& thread : threads) thread.join();
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
  return field;
}

SignedDistanceField SignedDistanceField::LoadOrBuild(const TriangleMesh& mesh,
                                                     const SdfOptions& options,
                                                     const std::filesystem::path& cache_dir,
                                                     bool* loaded_from_cache) {
  if (cache_dir.empty()) TACTEX_THROW("SignedDistanceField::LoadOrBuild: cache_dir is empty");
  ValidateMesh(mesh, "SignedDistanceField::LoadOrBuild");
  const Grid grid = MakeGrid(mesh, options);
  const uint64_t key = CacheKey(mesh, options);
  const fs::path path = CachePath(cache_dir, key);
  if (std::optional<std::vector<float>> values = ReadCache(path, key, grid)) {
    SignedDistanceField field;
    field.origin_ = grid.origin;
    field.dims_ = grid.dims;
    field.resolution_m_ = grid.resolution_m;
    field.values_ = std::move(*values);
    if (loaded_from_cache != nullptr) *loaded_from_cache = true;
    return field;
  }
  SignedDistanceField field = Build(mesh, options);
  // A cache that cannot be written costs a rebuild next time, not this result.
  WriteCache(path, key, grid, field.values_);
  if (loaded_from_cache != nullptr) *loaded_from_cache = false;
  return field;
}

double SignedDistanceField::Distance(const Eigen::Vector3d& point) const {
  return DistanceAndGradient(point, nullptr);
}

double SignedDistanceField::DistanceAndGradient(const Eigen::Vector3d& point,
                                                Eigen::Vector3d* gradient) const {
  TACTEX_CHECK(!values_.empty());
  if (!point.allFinite()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (gradient != nullptr) gradient->setConstant(nan);
    return nan;
  }
  const Eigen::Vector3d clamped = point.cwiseMax(origin_).cwiseMin(max_corner());
  const Eigen::Vector3d cell_coordinates = (clamped - origin_) / resolution_m_;
  std::array<int, 3> cell;
  std::array<double, 3> t;
  for (int a = 0; a < 3; ++a) {
    cell[a] = std::clamp(static_cast<int>(cell_coordinates[a]), 0, dims_[a] - 2);
    t[a] = cell_coordinates[a] - cell[a];
  }
  const auto value = [&](int di, int dj, int dk) -> double {
    return node(cell[0] + di, cell[1] + dj, cell[2] + dk);
  };
  const double c000 = value(0, 0, 0), c100 = value(1, 0, 0);
  const double c010 = value(0, 1, 0), c110 = value(1, 1, 0);
  const double c001 = value(0, 0, 1), c101 = value(1, 0, 1);
  const double c011 = value(0, 1, 1), c111 = value(1, 1, 1);
  // Interpolate along x, then y, then z.
  const double c00 = c000 + t[0] * (c100 - c000);
  const double c10 = c010 + t[0] * (c110 - c010);
  const double c01 = c001 + t[0] * (c101 - c001);
  const double c11 = c011 + t[0] * (c111 - c011);
  const double c0 = c00 + t[1] * (c10 - c00);
  const double c1 = c01 + t[1] * (c11 - c01);
  double distance = c0 + t[2] * (c1 - c0);

  // Beyond the grid the field grows with the distance to the grid's box.
  const Eigen::Vector3d outside = point - clamped;
  const double outside_norm = outside.norm();
  distance += outside_norm;

  if (gradient != nullptr) {
    // The analytic gradient of the interpolant.
    const double dx0 = (c100 - c000) + t[1] * ((c110 - c010) - (c100 - c000));
    const double dx1 = (c101 - c001) + t[1] * ((c111 - c011) - (c101 - c001));
    const double dy = (c10 - c00) + t[2] * ((c11 - c01) - (c10 - c00));
    *gradient = Eigen::Vector3d(dx0 + t[2] * (dx1 - dx0), dy, c1 - c0) / resolution_m_;
    // Along a clamped axis the interpolant is constant; the distance to the box grows.
    for (int a = 0; a < 3; ++a) {
      if (outside[a] != 0.0) (*gradient)[a] = outside[a] / outside_norm;
    }
  }
  return distance;
}

Eigen::Vector3d SignedDistanceField::max_corner() const {
  return origin_ + resolution_m_ * (dims_ - Eigen::Vector3i::Ones()).cast<double>();
}

bool SdfOptions::IsValid(std::string* error) const {
  return CheckPositive(resolution_m, "resolution_m", error) &&
         CheckNonNegative(padding_m, "padding_m", error);
}

uint64_t SignedDistanceField::CacheKey(const TriangleMesh& mesh, const SdfOptions& options) {
  Fnv1a hash;
  hash.AddValue(kCacheFormatVersion);
  hash.AddValue(static_cast<uint64_t>(mesh.vertices.size()));
  hash.Add(mesh.vertices.data(), mesh.vertices.size() * sizeof(Eigen::Vector3d));
  hash.AddValue(static_cast<uint64_t>(mesh.triangles.size()));
  hash.Add(mesh.triangles.data(), mesh.triangles.size() * sizeof(Eigen::Vector3i));
  HashArchive options_hash;
  options_hash.Accept(options);
  hash.AddValue(options_hash.value());
  return hash.hash();
}

std::vector<double> DistancesToMesh(const TriangleMesh& mesh,
                                    std::span<const Eigen::Vector3d> points) {
  if (mesh.triangles.empty()) TACTEX_THROW("DistancesToMesh: the mesh has no triangles");
  const std::vector<Triangle> triangles = ToTriangles(mesh);
  AabbTree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  std::vector<double> distances;
  distances.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    distances.push_back(std::sqrt(tree.squared_distance(ToPoint(p))));
  }
  return distances;
}

std::filesystem::path DefaultCacheDir(std::string_view tactex_cache_dir,
                                      std::string_view xdg_cache_home, std::string_view home) {
  if (!tactex_cache_dir.empty()) return fs::path(tactex_cache_dir);
  if (!xdg_cache_home.empty()) return fs::path(xdg_cache_home) / "tactex";
  if (!home.empty()) return fs::path(home) / ".cache" / "tactex";
  std::error_code error;
  fs::path temporary = fs::temp_directory_path(error);
  if (error) temporary = "/tmp";
  return temporary / "tactex-cache";
}

}  // namespace tactex::geometry

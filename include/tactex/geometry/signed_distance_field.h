#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/common/serialize.h"
#include "tactex/geometry/mesh.h"

namespace tactex::geometry {

/// Options for building a signed distance field.
struct SdfOptions {
  double resolution_m = 0.0025;  ///< Voxel edge length.
  double padding_m = 0.03;       ///< Margin added around the mesh's bounds on every side.

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(TACTEX_NVP(resolution_m));
    a->Visit(TACTEX_NVP(padding_m));
  }
  /// Whether resolution_m is finite and > 0 and padding_m finite and >= 0; otherwise says
  /// which is not in `error` ("resolution_m must be finite and > 0, got 0").
  bool IsValid(std::string* error) const;
};

/// A signed distance field of a mesh on a regular grid in the mesh's frame: negative
/// inside, positive outside, in metres. Values come from exact point-to-triangle distances
/// (CGAL's AABB tree); the sign from a vote of ray-crossing winding numbers along the three
/// axes, which tolerates the small holes of scanned meshes. Queries interpolate trilinearly;
/// outside the grid the distance grows with the distance to the grid's box.
/// Immutable after construction; queries are thread-safe.
class SignedDistanceField {
 public:
  /// Builds the field from the mesh (exact distances at every grid node), on two threads.
  /// A mesh whose volume is negative (inward normals) gives the same field as its flip.
  /// @throws tactex::Error when the mesh fails ValidateMesh, when resolution_m is not > 0 or
  /// padding_m is negative (or either is not finite), or when the grid would need more
  /// than 2^27 nodes.
  static SignedDistanceField Build(const TriangleMesh& mesh, const SdfOptions& options = {});

  /// Loads the field from `cache_dir` if a file keyed by the mesh's content and the
  /// options is there, otherwise builds it and writes it there (atomically). A corrupt or
  /// mismatched cache file is rebuilt, never trusted. When the folder cannot be created or
  /// written, the built field is returned all the same (and rebuilt next time).
  /// @throws tactex::Error as Build, and when `cache_dir` is empty.
  static SignedDistanceField LoadOrBuild(const TriangleMesh& mesh, const SdfOptions& options,
                                         const std::filesystem::path& cache_dir,
                                         bool* loaded_from_cache = nullptr);

  /// Signed distance at a point in the mesh frame, metres.
  double Distance(const Eigen::Vector3d& point) const;

  /// Signed distance and its gradient (the outward normal of the nearest surface where the
  /// field is smooth) at a point in the mesh frame. The gradient is the exact gradient of
  /// the trilinear interpolant, not normalized. A non-finite point gives NaN.
  double DistanceAndGradient(const Eigen::Vector3d& point, Eigen::Vector3d* gradient) const;

  const Eigen::Vector3d& origin() const { return origin_; }  ///< Grid node (0, 0, 0).
  const Eigen::Vector3i& dims() const { return dims_; }      ///< Nodes along x, y, z.
  double resolution_m() const { return resolution_m_; }
  Eigen::Vector3d max_corner() const;
  /// Value at grid node (i, j, k).
  float node(int i, int j, int k) const {
    return values_[(static_cast<size_t>(k) * dims_.y() + j) * dims_.x() + i];
  }
  /// Every node's value, node (i, j, k) at (k · dims.y + j) · dims.x + i.
  std::span<const float> values() const { return values_; }
  size_t memory_bytes() const { return values_.size() * sizeof(float); }

  /// A key that changes with the mesh's vertices and triangles and with the options.
  static uint64_t CacheKey(const TriangleMesh& mesh, const SdfOptions& options);

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double resolution_m_ = 0.0;
  std::vector<float> values_;
};

/// The exact (unsigned) distance from each of `points` to the nearest triangle of `mesh`, in
/// the mesh's frame, in metres, from one CGAL AABB tree: for a few points, where building a
/// whole field would cost more (tactex objects --check).
/// @throws tactex::Error when the mesh has no triangles.
std::vector<double> DistancesToMesh(const TriangleMesh& mesh,
                                    std::span<const Eigen::Vector3d> points);

/// The default cache folder, from the values of the environment variables TACTEX_CACHE_DIR,
/// XDG_CACHE_HOME and HOME (empty when unset), which the caller reads (the library reads no
/// environment): `tactex_cache_dir`, else `xdg_cache_home`/tactex, else `home`/.cache/tactex,
/// else a folder under the system's temporary directory.
std::filesystem::path DefaultCacheDir(std::string_view tactex_cache_dir,
                                      std::string_view xdg_cache_home, std::string_view home);

}  // namespace tactex::geometry

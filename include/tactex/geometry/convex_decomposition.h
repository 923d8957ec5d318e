#pragma once

#include <vector>

#include "tactex/geometry/mesh.h"

namespace tactex::geometry {

/// How DecomposeConvex splits a mesh (docs/objects.md, "Synthesizing an object").
struct ConvexDecompositionOptions {
  /// HACD's largest concavity of a part: how far the part's hull may reach past the mesh's
  /// surface into a dent (a cup's inside, a handle's opening), in metres. Dents shallower than
  /// this are filled in the simulator. At 1 cm the shipped cup's inside stays open
  /// (tests/geometry/convex_decomposition_test.cc).
  double concavity_m = 0.01;
  /// At most this many parts: MuJoCo's collision cost grows with them. A decomposition with
  /// more is computed again with the concavity doubled, up to `max_attempts` in all; the last
  /// attempt is kept whatever its count (the YCB mug: 34 parts at 4 cm).
  int max_parts = 32;
  int max_attempts = 3;

  /// @throws tactex::Error naming the first field out of its range.
  void Validate() const;
};

/// What DecomposeConvex made.
struct ConvexDecomposition {
  /// Each part the convex hull of a cluster of the mesh's triangles (so together they cover
  /// its surface), with outward faces, in the mesh's frame.
  std::vector<TriangleMesh> parts;
  double concavity_m = 0.0;  ///< The concavity of the attempt that was kept.
  int attempts = 0;
  double seconds = 0.0;  ///< Wall time of all attempts.
};

/// Splits a closed mesh into convex parts with HACD (K. Mamou and F. Ghorbel, "A simple and
/// efficient approach for 3D mesh approximate convex decomposition", ICIP 2009; Debian's
/// libHACD from Bullet's Extras). A convex mesh gives one part. The mesh's triangles must
/// share their vertices (as LoadMesh gives them), or each triangle is a part of its own.
/// Not to be called from two threads at once: HACD keeps a global cancel flag.
/// @throws tactex::Error for invalid options, an empty mesh, or when HACD fails.
ConvexDecomposition DecomposeConvex(const TriangleMesh& mesh,
                                    const ConvexDecompositionOptions& options);

/// The mesh's edges not shared by exactly two triangles (a closed mesh has none; the YCB
/// scans have 0 to 9 of their 24,576), with vertices closer than 1 µm taken as one.
int CountOpenEdges(const TriangleMesh& mesh);

}  // namespace tactex::geometry

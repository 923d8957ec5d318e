#include "tactex/geometry/mesh.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <exception>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "geometry/ply_check.h"
#include "geometry/stl_check.h"
#include "tactex/common/error.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

constexpr double kMinExtentM = 0.001;
constexpr double kMaxExtentM = 5.0;

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// Shortest text that reads back as the same double (OBJ output round-trips exactly).
void AppendNumber(double value, std::string* out) {
  std::array<char, 32> buffer;
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out->append(buffer.data(), result.ptr);
}

// Missing, unreadable and unsupported files are told apart before assimp sees them, so
// the message says which it is.
void CheckMeshFile(const fs::path& path) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) TACTEX_THROW(path.string() << ": mesh file not found");
  if (!fs::is_regular_file(status)) TACTEX_THROW(path.string() << ": not a regular file");
  if (!std::ifstream(path, std::ios::binary)) {
    TACTEX_THROW(path.string() << ": mesh file cannot be opened for reading");
  }
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".obj" && extension != ".stl" && extension != ".ply") {
    TACTEX_THROW(path.string() << ": unknown mesh format '" << extension
                               << "' (expected .obj, .stl or .ply)");
  }
  if (fs::file_size(path, error) == 0 && !error) TACTEX_THROW(path.string() << ": file is empty");
  // assimp mishandles some malformed PLY and STL files badly enough to refuse them first.
  if (extension == ".ply") CheckPlyFile(path);
  if (extension == ".stl") CheckStlFile(path);
}

// Appends the triangles of `mesh`, with its vertices mapped through `transform`, to `out`.
// Points and lines (an OBJ may carry them) are skipped.
void AppendAssimpMesh(const aiMesh& mesh, const aiMatrix4x4& transform, double scale,
                      TriangleMesh* out) {
  const int offset = static_cast<int>(out->vertices.size());
  out->vertices.reserve(out->vertices.size() + mesh.mNumVertices);
  for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
    const aiVector3D v = transform * mesh.mVertices[i];
    out->vertices.emplace_back(scale * v.x, scale * v.y, scale * v.z);
  }
  // A mirroring node transform turns counter-clockwise triangles clockwise.
  const bool mirrored = transform.Determinant() < 0;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3) continue;
    Eigen::Vector3i triangle(static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                             static_cast<int>(face.mIndices[2]));
    if (mirrored) std::swap(triangle[1], triangle[2]);
    out->triangles.push_back(triangle + Eigen::Vector3i::Constant(offset));
  }
}

// One mesh per instance of an assimp mesh in the node tree, in depth-first order (for an
// OBJ: one per `o` group, in file order), with node transforms applied.
void CollectParts(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent_transform,
                  double scale, std::vector<TriangleMesh>* parts) {
  const aiMatrix4x4 transform = parent_transform * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    if (node.mMeshes[i] >= scene.mNumMeshes) continue;
    TriangleMesh part;
    AppendAssimpMesh(*scene.mMeshes[node.mMeshes[i]], transform, scale, &part);
    if (!part.triangles.empty()) parts->push_back(std::move(part));
  }
  for (unsigned i = 0; i < node.mNumChildren; ++i) {
    CollectParts(scene, *node.mChildren[i], transform, scale, parts);
  }
}

}  // namespace

Eigen::Vector3d TriangleMesh::min_corner() const {
  if (vertices.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d corner = vertices.front();
  for (const Eigen::Vector3d& v : vertices) corner = corner.cwiseMin(v);
  return corner;
}

Eigen::Vector3d TriangleMesh::max_corner() const {
  if (vertices.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d corner = vertices.front();
  for (const Eigen::Vector3d& v : vertices) corner = corner.cwiseMax(v);
  return corner;
}

Eigen::Vector3d TriangleMesh::TriangleNormal(int i) const {
  const Eigen::Vector3i& t = triangles.at(i);
  const Eigen::Vector3d cross =
      (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
  const double norm = cross.norm();
  return norm > 0.0 ? Eigen::Vector3d(cross / norm) : Eigen::Vector3d::Zero();
}

double TriangleMesh::Volume() const {
  // Signed tetrahedra against a vertex of the mesh rather than the origin: the same sum
  // for a closed mesh, with less cancellation when the mesh is far from the origin.
  if (vertices.empty()) return 0.0;
  const Eigen::Vector3d& apex = vertices.front();
  double six_volume = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    six_volume += (vertices[t[0]] - apex).dot((vertices[t[1]] - apex).cross(vertices[t[2]] - apex));
  }
  return six_volume / 6.0;
}

Eigen::Vector3d TriangleMesh::VolumeCentroid() const {
  if (vertices.empty()) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d& apex = vertices.front();
  double six_volume = 0.0;
  Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]] - apex;
    const Eigen::Vector3d b = vertices[t[1]] - apex;
    const Eigen::Vector3d c = vertices[t[2]] - apex;
    const double tetra_six_volume = a.dot(b.cross(c));
    six_volume += tetra_six_volume;
    weighted_sum += tetra_six_volume * (a + b + c) / 4.0;  // The apex itself is at zero.
  }
  const double extent = (max_corner() - min_corner()).maxCoeff();
  if (std::abs(six_volume) <= 1e-9 * 6.0 * extent * extent * extent) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& v : vertices) mean += v;
    return mean / static_cast<double>(vertices.size());
  }
  return apex + weighted_sum / six_volume;
}

void ValidateMesh(const TriangleMesh& mesh, const std::string& what) {
  if (mesh.triangles.empty()) TACTEX_THROW(what << ": mesh has no triangles");
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      const Eigen::Vector3d& v = mesh.vertices[i];
      TACTEX_THROW(what << ": vertex " << i << " is not finite (" << v.x() << ", " << v.y() << ", "
                        << v.z() << ")");
    }
  }
  const int num_vertices = static_cast<int>(mesh.vertices.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    if (t.minCoeff() < 0 || t.maxCoeff() >= num_vertices) {
      TACTEX_THROW(what << ": triangle " << i << " has a vertex index outside [0, " << num_vertices
                        << "): (" << t[0] << ", " << t[1] << ", " << t[2] << ")");
    }
  }
  const double extent = (mesh.max_corner() - mesh.min_corner()).maxCoeff();
  double area = 0.0;
  for (int i = 0; i < static_cast<int>(mesh.triangles.size()); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                      .norm();
  }
  // Relative to the extent: rounding leaves a collinear mesh a tiny non-zero area.
  if (!(area > 1e-9 * extent * extent)) {
    TACTEX_THROW(what << ": mesh is degenerate (total triangle area " << area << " m^2)");
  }
  if (extent < kMinExtentM || extent > kMaxExtentM) {
    TACTEX_THROW(what << ": mesh extent " << extent << " m is outside [" << kMinExtentM << ", "
                      << kMaxExtentM << "] m; is it in millimetres or another unit? (scale it)");
  }
}

std::vector<TriangleMesh> ReadMeshFile(const fs::path& path, double scale) {
  if (!std::isfinite(scale) || scale <= 0.0) {
    TACTEX_THROW(path.string() << ": scale must be a finite number > 0, got " << scale);
  }
  CheckMeshFile(path);

  Assimp::Importer importer;  // No logger is attached: assimp stays silent.
  // Only positions matter here; without the other components JoinIdenticalVertices welds
  // the corners that an STL repeats per facet (with per-facet normals) into shared vertices.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS |
                                  aiComponent_BONEWEIGHTS);
  // ValidateDataStructure runs before the other steps and rejects out-of-range face
  // indices, which Triangulate and JoinIdenticalVertices would otherwise read past.
  const unsigned read_flags = aiProcess_ValidateDataStructure | aiProcess_RemoveComponent;
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(path.string(), read_flags);
    // A face without vertices (a PLY list of length 0) passes validation but aborts
    // Triangulate on an assertion (found by the mesh_ply fuzzer): refused before it runs.
    for (unsigned m = 0; scene != nullptr && m < scene->mNumMeshes; ++m) {
      const aiMesh& mesh = *scene->mMeshes[m];
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        if (mesh.mFaces[f].mNumIndices == 0) {
          TACTEX_THROW(path.string()
                       << ": cannot be read as a mesh: face " << f << " has no vertices");
        }
      }
    }
    if (scene != nullptr) {
      scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    TACTEX_THROW(path.string() << ": cannot be read as a mesh: " << OneLine(e.what()));
  }
  if (scene == nullptr) {
    TACTEX_THROW(path.string() << ": cannot be read as a mesh: "
                               << OneLine(importer.GetErrorString()));
  }
  std::vector<TriangleMesh> parts;
  if (scene->mRootNode != nullptr) {
    CollectParts(*scene, *scene->mRootNode, aiMatrix4x4(), scale, &parts);
  }
  return parts;
}

TriangleMesh MergeParts(const std::vector<TriangleMesh>& parts) {
  TriangleMesh merged;
  for (const TriangleMesh& part : parts) {
    const int offset = static_cast<int>(merged.vertices.size());
    merged.vertices.insert(merged.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (const Eigen::Vector3i& t : part.triangles) {
      merged.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
    }
  }
  return merged;
}

void ValidateMeshParts(const std::vector<TriangleMesh>& parts, const std::string& what) {
  if (parts.empty()) TACTEX_THROW(what << ": mesh has no triangles");
  for (size_t i = 0; i < parts.size(); ++i) {
    ValidateMesh(parts[i], what + " (part " + std::to_string(i) + " of " +
                               std::to_string(parts.size()) + ")");
  }
}

TriangleMesh LoadMesh(const std::filesystem::path& path, double scale) {
  TriangleMesh merged = MergeParts(ReadMeshFile(path, scale));
  ValidateMesh(merged, path.string());
  return merged;
}

std::vector<TriangleMesh> LoadMeshParts(const std::filesystem::path& path, double scale) {
  std::vector<TriangleMesh> parts = ReadMeshFile(path, scale);
  ValidateMeshParts(parts, path.string());
  return parts;
}

void WriteObj(const std::vector<TriangleMesh>& parts, const std::filesystem::path& path) {
  std::string text;
  int offset = 1;  // OBJ indices are 1-based and global over the file.
  for (size_t p = 0; p < parts.size(); ++p) {
    const TriangleMesh& part = parts[p];
    const int num_vertices = static_cast<int>(part.vertices.size());
    text += "o part_" + std::to_string(p) + "\n";
    for (const Eigen::Vector3d& v : part.vertices) {
      text += "v ";
      AppendNumber(v.x(), &text);
      text += ' ';
      AppendNumber(v.y(), &text);
      text += ' ';
      AppendNumber(v.z(), &text);
      text += '\n';
    }
    for (size_t i = 0; i < part.triangles.size(); ++i) {
      const Eigen::Vector3i& t = part.triangles[i];
      if (t.minCoeff() < 0 || t.maxCoeff() >= num_vertices) {
        TACTEX_THROW(path.string() << ": cannot write part " << p << ": triangle " << i
                                   << " has a vertex index outside [0, " << num_vertices << ")");
      }
      text += "f " + std::to_string(t[0] + offset) + ' ' + std::to_string(t[1] + offset) + ' ' +
              std::to_string(t[2] + offset) + '\n';
    }
    offset += num_vertices;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) TACTEX_THROW(path.string() << ": cannot open for writing");
  out << text;
  out.close();
  if (!out) TACTEX_THROW(path.string() << ": write failed");
}

}  // namespace tactex::geometry

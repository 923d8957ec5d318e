#pragma once

#include <filesystem>

namespace tactex::geometry {

/// Checks the structure of an STL file before assimp reads it, and refuses the files that
/// Debian's assimp 5.2 mishandles. Its ASCII reader (code/AssetLib/STL/STLLoader.cpp,
/// LoadASCIIFile) keeps the meshes and nodes it builds in local vectors until the end, so
/// every exception it throws leaks them (45 of the mesh_stl fuzzer's first 110 inputs; kept in
/// tests/fuzz/regressions/mesh_stl/); it throws on a facet without "normal" or without three
/// vertices, a number that does not parse, and a solid name of 1024 characters or more. It
/// also reads some files wrongly without a word: it skips every word it does not know, so a
/// facet without "outer loop", "endloop" or "endfacet" loads, a fourth vertex is dropped,
/// digits beyond 64 bits wrap (123456789012345678901 read as 1.28e19) or read as 0, the line
/// "vertex 0.1.5 0" as (0.1, 0.5, 0), and whatever follows a NUL byte is ignored.
///
/// So an ASCII STL (a file that starts with "solid" and whose size does not make it a binary
/// one, as assimp tells them apart) must be, in assimp's words (space, tab and line ends
/// separate them):
///   solid [name]
///     facet normal <x> <y> <z>       (on one line, as each vertex below)
///       outer loop
///         vertex <x> <y> <z>         (three times)
///       endloop
///     endfacet                       (any number of facets, at least one)
///   endsolid [name]                  (then nothing, or another solid)
/// where every number is one that assimp reads whole (its fast_atoreal_move: digits, a '.'
/// or ',' fraction, an exponent; nan and inf too, which the mesh checks then refuse), and
/// the file holds text only (no byte below 0x20 but tab and line ends). A binary STL must be
/// 84 + 50 × its triangle count bytes long; assimp reads its records as they are.
/// @throws tactex::Error "<path>: cannot be read as a mesh: …" naming the line and what is
/// wrong, or why the file is neither binary nor ASCII STL.
void CheckStlFile(const std::filesystem::path& path);

/// The longest solid name assimp takes (its MAXLEN, 1024, less one).
inline constexpr int kMaxStlNameLength = 1023;

}  // namespace tactex::geometry

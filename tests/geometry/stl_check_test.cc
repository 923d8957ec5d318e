#include "geometry/stl_check.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "tactex/common/error.h"
#include "tactex/geometry/mesh.h"
#include "testing/expect_throws_message.h"
#include "testing/temp_dir.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

// One facet of an ASCII STL (lines 2 to 8 after "solid a"), a triangle in z = 0.
constexpr char kFacet[] =
    "facet normal 0 0 1\n"
    "  outer loop\n"
    "    vertex 0 0 0\n"
    "    vertex 0.1 0 0\n"
    "    vertex 0 0.1 0\n"
    "  endloop\n"
    "endfacet\n";

std::string Solid(const std::string& facets) { return "solid a\n" + facets + "endsolid a\n"; }

// kFacet with its `line`-th line (1-based) replaced by `with` (a line end included).
std::string FacetWithLine(int line, const std::string& with) {
  std::string facet = kFacet;
  size_t begin = 0;
  for (int k = 1; k < line; ++k) begin = facet.find('\n', begin) + 1;
  return facet.replace(begin, facet.find('\n', begin) + 1 - begin, with);
}

// A binary STL: an 80-byte header, the triangle count `count`, and `triangles` records of
// zeros (a normal, three corners, two spare bytes).
std::string BinaryStl(uint32_t count, int triangles, const std::string& header = "binary") {
  std::string bytes = header + std::string(80 - header.size(), ' ');
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  return bytes + std::string(50 * static_cast<size_t>(triangles), '\0');
}

class StlCheckTest : public ::testing::Test {
 protected:
  fs::path Write(const std::string& content) const {
    const fs::path path = temp_.path() / "mesh.stl";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    return path;
  }

  // CheckStlFile refuses `content` with one line that names the file and holds `part`, and
  // so does LoadMesh.
  void ExpectRefused(const std::string& content, const std::string& part) const {
    const fs::path path = Write(content);
    EXPECT_THROWS_MESSAGE(CheckStlFile(path), Error,
                          {testing::StartsWith(path.string() + ": cannot be read as a mesh: "),
                           testing::OneLine(), part});
    EXPECT_THROWS_MESSAGE(LoadMesh(path), Error, part);
  }

  testing::TempDir temp_;
};

TEST_F(StlCheckTest, WellFormedAsciiAndBinaryFilesPassAndLoad) {
  const fs::path ascii = Write(Solid(kFacet));
  EXPECT_NO_THROW(CheckStlFile(ascii));
  EXPECT_EQ(LoadMesh(ascii).triangles.size(), 1u);

  // Words on the solid and endsolid lines, tabs, Windows line ends, no line end at the end,
  // and a second solid (assimp reads it as a second part).
  std::string loose = "solid a part\tfrom a CAD tool\n" + std::string(kFacet) +
                      "endsolid a part\n  solid b\n" + kFacet + kFacet + "endsolid";
  for (size_t at = loose.find('\n'); at != std::string::npos; at = loose.find('\n', at + 2)) {
    loose.insert(at, "\r");
  }
  const fs::path two = Write(loose);
  EXPECT_NO_THROW(CheckStlFile(two));
  const std::vector<TriangleMesh> parts = LoadMeshParts(two);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[1].triangles.size(), 2u);

  // A binary STL whose header starts with "solid" is binary: its size says so.
  EXPECT_NO_THROW(CheckStlFile(Write(BinaryStl(2, 2, "solid binary"))));
}

TEST_F(StlCheckTest, NumbersAreThoseAssimpReadsWhole) {
  // Signs, a missing integer or fraction part, exponents, a decimal comma, and nan and inf,
  // which the mesh checks then refuse.
  for (const char* number :
       {"-1", "+1.5", ".5", "-.5", "1.", "1.e2", "1E+2", "2.5e-3", "1,5", "nan", "-INF",
        "infinity", "0.123456789012345678901234", "1234567890123456789"}) {
    SCOPED_TRACE(number);
    EXPECT_NO_THROW(CheckStlFile(
        Write(Solid(FacetWithLine(3, std::string("vertex 0 ") + number + " 0\n")))));
  }
}

TEST_F(StlCheckTest, ASolidWithoutEndsolidIsRefused) {
  // assimp loads it (with a warning); a file cut short is refused instead.
  ExpectRefused("solid a\n" + std::string(kFacet),
                "the ASCII STL ends (line 8) inside solid 'a' (line 1), before its endsolid line");
}

TEST_F(StlCheckTest, AFacetWithoutNormalIsRefusedBeforeAssimpLeaksTheMesh) {
  // assimp then has fewer normals than vertices and throws, leaking the mesh it was building.
  ExpectRefused(Solid(FacetWithLine(1, "facet\n")),
                "ASCII STL line 2: 'facet' without 'normal' and three numbers on its line");
  ExpectRefused(Solid(FacetWithLine(1, "facet normal 0 0\n")),
                "ASCII STL line 2: 'facet normal' holds 2 numbers; it needs three on its line");
}

TEST_F(StlCheckTest, AFacetWithoutOuterLoopEndloopOrEndfacetIsRefused) {
  // assimp skips these words, so it would load each of these files.
  ExpectRefused(Solid(FacetWithLine(2, "")),
                "ASCII STL line 3: 'vertex' where 'outer loop' of the facet of line 2 must be");
  ExpectRefused(Solid(FacetWithLine(6, "")),
                "ASCII STL line 7: 'endfacet' where 'endloop' of the facet of line 2 must be");
  ExpectRefused(Solid(FacetWithLine(7, "")),
                "ASCII STL line 8: 'endsolid' where 'endfacet' of the facet of line 2 must be");
  ExpectRefused("solid a\n" + FacetWithLine(7, ""),
                "the ASCII STL ends (line 7) before 'endfacet' of the facet of line 2");
}

TEST_F(StlCheckTest, AFacetWithoutThreeVerticesIsRefused) {
  // Two vertices: assimp throws ("Invalid number of vertices") and leaks; four: it drops one.
  ExpectRefused(Solid(FacetWithLine(5, "")),
                "ASCII STL line 6: 'endloop' where vertex 3 of 3 of the facet of line 2 must be");
  ExpectRefused(Solid(FacetWithLine(5, "vertex 0 0.1 0\nvertex 0.1 0.1 0\n")),
                "ASCII STL line 7: the facet of line 2 has more than three vertices");
}

TEST_F(StlCheckTest, ANumberThatDoesNotParseIsRefused) {
  // assimp throws on "x" (and leaks), and reads "0.1.5" as 0.1 and 0.5.
  ExpectRefused(Solid(FacetWithLine(3, "vertex 0 x 0\n")),
                "ASCII STL line 4: 'x' in 'vertex' is not a number");
  ExpectRefused(Solid(FacetWithLine(3, "vertex 0.1.5 0\n")),
                "ASCII STL line 4: '0.1.5' in 'vertex' is not a number");
  ExpectRefused(Solid(FacetWithLine(1, "facet normal 0 0 1e\n")),
                "ASCII STL line 2: '1e' in 'facet normal' is not a number");
  // A vertex's numbers go on its line: assimp does not read on past a line end.
  ExpectRefused(Solid(FacetWithLine(3, "vertex 0 0\n0\n")),
                "ASCII STL line 4: 'vertex' holds 2 numbers; it needs three on its line");
}

TEST_F(StlCheckTest, ANumberWithMoreDigitsThanAssimpCanReadIsRefused) {
  // assimp wraps 123456789012345678901 to 1.28e19, silently.
  ExpectRefused(Solid(FacetWithLine(4, "vertex 123456789012345678901 0 0\n")),
                "ASCII STL line 5: '123456789012345678901' in 'vertex' has more digits than "
                "assimp can read");
  ExpectRefused(Solid(FacetWithLine(4, "vertex 1e123456789012345678901 0 0\n")),
                "has more digits than assimp can read");
}

TEST_F(StlCheckTest, ASolidNameLongerThanAssimpReadsIsRefused) {
  // assimp throws ("Node name too long") and leaks.
  ExpectRefused("solid " + std::string(1024, 'n') + "\n" + kFacet + "endsolid\n",
                "ASCII STL line 1: the solid's name is 1024 characters long, more than the 1023 "
                "assimp reads");
  EXPECT_NO_THROW(CheckStlFile(Write("solid " + std::string(1023, 'n') + "\n" + kFacet +
                                     "endsolid\n")));
}

TEST_F(StlCheckTest, ASolidWithoutFacetsIsRefused) {
  // assimp's validation refuses the empty mesh too ("The mesh a contains no vertices").
  ExpectRefused("solid a\nendsolid a\n",
                "ASCII STL solid 'a' (lines 1 to 2) has no facets");
}

TEST_F(StlCheckTest, WordsThatAreNotPartOfAFacetAreRefused) {
  ExpectRefused(Solid(std::string(kFacet) + "color 1 0 0\n"),
                "ASCII STL line 9: 'color' where a facet or the endsolid line of solid 'a' "
                "(line 1) must be");
  ExpectRefused(Solid(kFacet) + "trailing\n",
                "ASCII STL line 10: 'trailing' after the endsolid line of solid 'a' (line 1); "
                "only another solid may follow it");
}

TEST_F(StlCheckTest, ControlBytesAreRefused) {
  // assimp ends the file at a NUL byte, and a line at a form feed.
  std::string with_nul = Solid(kFacet);
  with_nul.insert(with_nul.find("endloop"), 1, '\0');
  ExpectRefused(with_nul, "the STL starts with 'solid' as ASCII ones do but holds a NUL byte at "
                          "line 7; if it is binary, its triangle count ");
  ExpectRefused(Solid(FacetWithLine(3, "vertex 0\f0 0\n")),
                "the ASCII STL holds the control byte 0x0c at line 4; an ASCII STL holds text "
                "only");
  // A binary STL whose header starts with "solid" and whose count is wrong.
  ExpectRefused(BinaryStl(3, 2, "solid binary"),
                "holds a NUL byte at line 1; if it is binary, its triangle count 3 needs 234 "
                "bytes, and the file has 184");
}

TEST_F(StlCheckTest, ABinaryStlWhoseTriangleCountDoesNotMatchItsSizeIsRefused) {
  ExpectRefused(BinaryStl(3, 2),
                "the file is neither a binary STL (its triangle count 3 needs 234 bytes, and "
                "the file has 184) nor an ASCII one, which starts with 'solid'");
  ExpectRefused("binary", "the file (6 bytes) is neither a binary STL, which takes at least 84 "
                          "bytes, nor an ASCII one, which starts with 'solid'");
  // 50 × 2147483650 + 84 is 184 modulo 2^32: assimp takes it for binary, then too small.
  ExpectRefused(BinaryStl(2147483650u, 2),
                "the binary STL's triangle count 2147483650 needs 107374182584 bytes, and the "
                "file has 184");
}

}  // namespace
}  // namespace tactex::geometry

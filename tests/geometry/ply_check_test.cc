#include "geometry/ply_check.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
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

// The header of a PLY of vertices (x, y, z floats) and faces (uchar-counted int lists);
// `format` is "ascii" or "binary_little_endian".
std::string Header(const std::string& format, int vertices, int faces,
                   const std::string& list = "uchar int") {
  return "ply\nformat " + format + " 1.0\ncomment a test\nelement vertex " +
         std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(faces) + "\nproperty list " + list + " vertex_indices\nend_header\n";
}

constexpr char kTriangleBody[] = "0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2\n";

// Binary little-endian records: three vertices and one face of `count` indices, of which
// only `written` are in the file.
std::string BinaryTriangle(uint8_t count, int written) {
  std::string body;
  const float corners[3][3] = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}};
  for (const auto& corner : corners) body.append(reinterpret_cast<const char*>(corner), 12);
  body.push_back(static_cast<char>(count));
  for (int32_t i = 0; i < written; ++i) body.append(reinterpret_cast<const char*>(&i), 4);
  return body;
}

class PlyCheckTest : public ::testing::Test {
 protected:
  fs::path Write(const std::string& content) const {
    const fs::path path = temp_.path() / "mesh.ply";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    return path;
  }

  // CheckPlyFile refuses `content` with one line that names the file and holds `part`.
  void ExpectRefused(const std::string& content, const std::string& part) const {
    const fs::path path = Write(content);
    EXPECT_THROWS_MESSAGE(CheckPlyFile(path), Error,
                          {testing::StartsWith(path.string() + ": cannot be read as a mesh: "),
                           testing::OneLine(), part});
  }

  testing::TempDir temp_;
};

TEST_F(PlyCheckTest, WellFormedAsciiAndBinaryFilesPassAndLoad) {
  const fs::path ascii = Write(Header("ascii", 3, 1) + kTriangleBody);
  EXPECT_NO_THROW(CheckPlyFile(ascii));
  EXPECT_EQ(LoadMesh(ascii).triangles.size(), 1u);

  // Windows line ends, and no newline after the last line.
  std::string crlf = Header("ascii", 3, 1) + "0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2";
  for (size_t at = crlf.find('\n'); at != std::string::npos; at = crlf.find('\n', at + 2)) {
    crlf.insert(at, "\r");
  }
  EXPECT_NO_THROW(CheckPlyFile(Write(crlf)));

  const fs::path binary = Write(Header("binary_little_endian", 3, 1) + BinaryTriangle(3, 3));
  EXPECT_NO_THROW(CheckPlyFile(binary));
  EXPECT_EQ(LoadMesh(binary).triangles.size(), 1u);
}

TEST_F(PlyCheckTest, AnElementDeclaredTwiceIsRefusedBeforeAssimpWritesPastItsArray) {
  // assimp sizes its vertex array by the first declaration's count (1) and writes the second
  // one's three vertices past its end.
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  ExpectRefused(header + "0 0 0\n" + kTriangleBody,
                "the PLY header declares element 'vertex' twice (lines 3 and 7)");
}

TEST_F(PlyCheckTest, AnElementCountBeyondWhatTheFileHoldsIsRefused) {
  ExpectRefused(Header("ascii", 3, 1000000) + kTriangleBody,
                "declares 1000000 'face' elements (line 8), more than the 30 bytes after the "
                "header can hold (each takes at least 2 bytes)");
  // Counts beyond 2^32 wrap in assimp (42949672955 reads as 4294967291); here they saturate.
  ExpectRefused(Header("ascii", 3, 1)
                        .replace(Header("ascii", 3, 1).find("vertex 3"), 8, "vertex 42949672955") +
                    kTriangleBody,
                "declares 42949672955 'vertex' elements");
  ExpectRefused(Header("binary_little_endian", 3, 1000) + BinaryTriangle(3, 3),
                "declares 1000 'face' elements (line 8), more than the 49 bytes");
  // An element assimp does not know: it takes the count from the name's leading digits.
  std::string named = Header("ascii", 3, 1);
  named.insert(named.find("end_header"), "element 2147483648operty list\n");
  ExpectRefused(named + kTriangleBody,
                "declares 2147483648 '2147483648operty' elements (line 10), more than the 30 "
                "bytes");
  // An element without properties takes no bytes, but assimp walks each of its instances.
  std::string empty = Header("binary_little_endian", 3, 1);
  empty.insert(empty.find("end_header"), "element nothing 2147483648\n");
  ExpectRefused(empty + BinaryTriangle(3, 3),
                "declares 2147483648 'nothing' elements (line 10), more than the 49 bytes after "
                "the header can hold (each takes at least 1 byte)");
}

TEST_F(PlyCheckTest, AFaceListLongerThanItsLineIsRefusedBeforeAssimpAllocatesIt) {
  // The fuzzer's input: assimp reserved 34 GB for this face's list.
  const std::string body = "0 0 0\n0.1 0 0\n0 0.1 0\n42949672955 7 6\n";
  ExpectRefused(Header("ascii", 3, 1) + body,
                "PLY 'face' 0 of 1 (line 14) lists 42949672955 vertex_indices, but its line "
                "holds only 2 more numbers");
  ExpectRefused(Header("ascii", 3, 1) + "0 0 0\n0.1 0 0\n0 0.1 0\n4 0 1 2\n",
                "lists 4 vertex_indices, but its line holds only 3 more numbers");
}

TEST_F(PlyCheckTest, AnAsciiLineWithoutAValueForEveryPropertyIsRefused) {
  // The fuzzer's input, reduced: the second vertex line lacks its list, which assimp read from
  // the tail of the line before ("49672953" of "-0.15 42949672953") and allocated 400 MB for.
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty list uchar int extra\nend_header\n";
  ExpectRefused(header + "-0.15 42949672953 0 0\n 533 7 5\n",
                "PLY 'vertex' 1 of 2 (line 10) holds 3 numbers, no value for its property "
                "'extra' (4 of 4); each instance's line must hold all its values");
  ExpectRefused(Header("ascii", 3, 1) + "0 0 0\n0.1 0\n0 0.1 0\n3 0 1 2\n",
                "PLY 'vertex' 1 of 3 (line 12) holds 2 numbers, no value for its property 'z' "
                "(3 of 3)");
  // Extra values are ignored, as assimp does; so are the lines of an element it does not know.
  std::string unknown = Header("ascii", 3, 1);
  unknown.insert(unknown.find("end_header"), "element extra 1\nproperty float w\n");
  EXPECT_NO_THROW(CheckPlyFile(Write(unknown + "0 0 0 9\n0.1 0 0\n0 0.1 0\n3 0 1 2 9\n  \n")));
}

TEST_F(PlyCheckTest, AnAsciiBodyEndingBeforeTheInstancesItDeclaresIsRefused) {
  // assimp reads each missing face from the last line again (the fuzzer's input made that a
  // list of 94,967,295 indices, 24 times).
  // (Padded with spaces so that the counts fit the bytes.)
  const std::string pad(40, ' ');
  ExpectRefused(Header("ascii", 3, 24) + "0 0 0" + pad + "\n0.1 0 0" + pad + "\n0 0.1 0\n3 0 1 2",
                "the PLY body ends at line 14, before 'face' 1 of 24; each instance the header "
                "declares needs a line of its own");
  ExpectRefused(Header("ascii", 3, 1) + "0 0 0" + pad + "\n0.1 0 0\n",
                "the PLY body ends at line 12, before 'vertex' 2 of 3");
  // The lines of an element assimp does not know it skips without reading them.
  std::string unknown = Header("ascii", 3, 1);
  unknown.insert(unknown.find("end_header"), "element extra 5\nproperty float w\n");
  EXPECT_NO_THROW(CheckPlyFile(Write(unknown + kTriangleBody + "1\n2\n")));
}

TEST_F(PlyCheckTest, ANegativeListLengthIsRefused) {
  // A signed count type: assimp would read -1 as 4294967295.
  ExpectRefused(Header("ascii", 3, 1, "char int") + "0 0 0\n0.1 0 0\n0 0.1 0\n-1 0\n",
                "lists -1 vertex_indices; a list's length must be >= 0");
  ExpectRefused(Header("binary_little_endian", 3, 1, "char int") + BinaryTriangle(0xFF, 3),
                "lists a negative number of vertex_indices");
  // Behind an element with a property of a type assimp does not know (found by the fuzzer:
  // the check stopped there, and assimp asked for 34 GB).
  std::string unknown = Header("binary_little_endian", 3, 1, "char int");
  unknown.insert(unknown.find("element face"), "element extra 0\nproperty fl\n");
  ExpectRefused(unknown + BinaryTriangle(0xFF, 3), "lists a negative number of vertex_indices");
}

TEST_F(PlyCheckTest, ABinaryListBeyondTheFileOrABodyEndingInsideAnElementIsRefused) {
  ExpectRefused(Header("binary_little_endian", 3, 1) + BinaryTriangle(250, 3),
                "PLY 'face' 0 of 1 lists 250 vertex_indices of 4 bytes, more than the 12 bytes "
                "left in the file");
  // The counts fit (a face takes at least its length's byte), but the face's three indices
  // leave 2 of the last element's 4 bytes. (An element assimp knows: of another, it would
  // read no instances, as "extra 1" counts zero by its name.)
  std::string header = Header("binary_little_endian", 3, 1);
  header.insert(header.find("end_header"), "element edge 1\nproperty float w\n");
  ExpectRefused(header + BinaryTriangle(3, 3) + "ab",
                "the PLY body ends inside 'edge' 0 of 1 (the header declares 1)");
}

TEST_F(PlyCheckTest, AListCountedByAFloatIsRefused) {
  ExpectRefused(Header("ascii", 3, 1, "float int") + kTriangleBody,
                "PLY property list 'vertex_indices' of element 'face' (line 9) counts its items "
                "with type float; a list's length must be an integer type");
}

TEST_F(PlyCheckTest, AHeaderWithoutEndHeaderIsRefused) {
  ExpectRefused("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_hea\n",
                "PLY header has no end_header line in its first 1048576 bytes");
}

TEST_F(PlyCheckTest, AFileEndingAtEndHeaderWithoutALineEndIsRefused) {
  // The fuzzer's input, reduced: assimp's header reader never returned on it.
  ExpectRefused("ply\nformat ascii 1.0\nelem15 -0.03 0\nend_header",
                "the PLY file ends at its end_header line (line 4) without a line end; the "
                "body must follow it on the next line");
  EXPECT_NO_THROW(CheckPlyFile(Write("ply\nformat ascii 1.0\nelem15 -0.03 0\nend_header\n")));
}

TEST_F(PlyCheckTest, APropertyAfterAnotherHeaderLineIsRefused) {
  // assimp stops taking the vertex's properties at "obj_info" and skips "pad", so it reads each
  // binary vertex one byte short (found in review: it read the face's list length from the
  // third vertex's bytes, 2^31 - 1, and allocated 16 GB for a 551-byte file).
  std::string stray = Header("binary_little_endian", 3, 1);
  stray.insert(stray.find("element face"), "obj_info written by hand\nproperty uchar pad\n");
  ExpectRefused(stray + BinaryTriangle(3, 3),
                "PLY header line 9: a property of element 'vertex' after a line that is neither "
                "the element's nor one of its properties; assimp reads an element's properties "
                "only from the lines right after it");
  // A comment there: assimp skips it into older bytes of its line buffer.
  std::string commented = Header("ascii", 3, 1);
  commented.insert(commented.find("property float y"), "comment y follows\n");
  ExpectRefused(commented + kTriangleBody,
                "PLY header line 6: a comment among the properties of element 'vertex'; assimp "
                "reads the element's properties wrongly after it (put comments before the first "
                "element)");
  // Leading spaces are skipped, by assimp as here: an indented property is a property.
  std::string indented = Header("ascii", 3, 1);
  indented.replace(indented.find("property float y"), 16, "  property float y");
  const fs::path path = Write(indented + kTriangleBody);
  EXPECT_NO_THROW(CheckPlyFile(path));
  EXPECT_EQ(LoadMesh(path).triangles.size(), 1u);
}

TEST_F(PlyCheckTest, AnAsciiLastLineWithoutALineEndIsRefusedWhereAssimpWouldReadPastIt) {
  // At the end of the file assimp leaves the line unterminated in its buffer, so the last
  // line's list length 0 runs on into the "2345678" the line before left there: 37 MB
  // allocated for a 114-byte file (found in review; with 15 digits there, 31 GB).
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty list uint int extra\nend_header\n";
  ExpectRefused(header + "0 0 0 0\n0 0 0.12345678 0\n0 0 0 0",
                "the PLY body's last line (line 11) has no line end, and assimp would read its "
                "last value on into the bytes an earlier line left in its buffer; end the file "
                "with a line end");
  EXPECT_NO_THROW(CheckPlyFile(Write(header + "0 0 0 0\n0 0 0.12345678 0\n0 0 0 0\n")));
  // Where the latest line at least as long ended, or held a space, assimp stops there.
  EXPECT_NO_THROW(CheckPlyFile(Write(header + "0 0 0 0\n0 0 0 0\n0 0 0 0")));
  EXPECT_NO_THROW(CheckPlyFile(Write(header + "0 0 0.1234 0\n0 0 0 0 0.5\n0 0 0 0")));
  // Longer than every body line before it: what the buffer holds there is not known.
  ExpectRefused(header + "0 0 0 0\n0 0 0 0\n0.5 0.5 0.5 0", "(line 11) has no line end");
}

}  // namespace
}  // namespace tactex::geometry

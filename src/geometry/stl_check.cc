#include "geometry/stl_check.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/common/error.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kBinaryHeaderBytes = 84;  // 80 bytes of header, the triangle count.
constexpr uint64_t kBinaryTriangleBytes = 50;

[[noreturn]] void Refuse(const fs::path& path, const std::string& why) {
  TACTEX_THROW(path.string() << ": cannot be read as a mesh: " << why);
}

bool IsSpace(char c) { return c == ' ' || c == '\t'; }
bool IsLineBreak(char c) { return c == '\n' || c == '\r'; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// The triangle count of a binary STL's header (little-endian, at byte 80).
uint32_t BinaryTriangleCount(std::string_view bytes) {
  uint32_t count = 0;
  for (int k = 3; k >= 0; --k) count = (count << 8) | static_cast<uint8_t>(bytes[80 + k]);
  return count;
}

// assimp's IsBinarySTL: the size equals 84 + 50 × the count, computed in 32 bits.
bool AssimpReadsAsBinary(std::string_view bytes) {
  if (bytes.size() < kBinaryHeaderBytes) return false;
  const uint32_t expected = BinaryTriangleCount(bytes) * 50u + 84u;
  return expected == bytes.size();
}

uint64_t BinaryBytesNeeded(std::string_view bytes) {
  return kBinaryHeaderBytes + kBinaryTriangleBytes * BinaryTriangleCount(bytes);
}

// assimp's IsAsciiSTL after IsBinarySTL: spaces and tabs, then "solid" with more after it.
bool AssimpReadsAsAscii(std::string_view bytes) {
  size_t at = 0;
  while (at < bytes.size() && IsSpace(bytes[at])) ++at;
  return bytes.substr(at, 5) == "solid" && at + 5 < bytes.size();
}

std::string Quoted(std::string_view word) {
  constexpr size_t kShown = 40;
  std::string text = "'" + std::string(word.substr(0, kShown));
  if (word.size() > kShown) text += "…";
  return text + "'";
}

// A word of an ASCII STL as assimp's reader separates them: a run of bytes that are not
// space, tab or a line end. `line` is 1-based; `line_index` counts every line end (\n, \r,
// or \r\n) before it, so that two words are on one line when it is equal.
struct Word {
  std::string_view text;
  size_t offset = 0;
  int line = 0;
  int line_index = 0;
};

std::vector<Word> SplitWords(std::string_view text) {
  std::vector<Word> words;
  int line = 1;
  int line_index = 0;
  size_t at = 0;
  while (at < text.size()) {
    const char c = text[at];
    if (IsSpace(c)) {
      ++at;
    } else if (IsLineBreak(c)) {
      if (c == '\n') ++line;
      // "\r\n" is one line end; "\r" alone is one too, as assimp reads it.
      if (!(c == '\r' && at + 1 < text.size() && text[at + 1] == '\n')) ++line_index;
      if (c == '\r' && !(at + 1 < text.size() && text[at + 1] == '\n')) ++line;
      ++at;
    } else {
      const size_t begin = at;
      while (at < text.size() && !IsSpace(text[at]) && !IsLineBreak(text[at])) ++at;
      words.push_back({text.substr(begin, at - begin), begin, line, line_index});
    }
  }
  return words;
}

bool StartsWithNoCase(std::string_view text, std::string_view word) {
  if (text.size() < word.size()) return false;
  for (size_t k = 0; k < word.size(); ++k) {
    if ((text[k] | 0x20) != word[k]) return false;
  }
  return true;
}

// Digits from `at`, as assimp's strtoul10_64 reads them; false when they do not fit in 64
// bits (assimp then wraps, or returns 0 without moving on).
bool SkipDigitsThatFit(std::string_view text, size_t* at) {
  uint64_t value = 0;
  for (; *at < text.size() && IsDigit(text[*at]); ++*at) {
    const uint64_t digit = static_cast<uint64_t>(text[*at] - '0');
    if (value > (std::numeric_limits<uint64_t>::max() - digit) / 10) return false;
    value = 10 * value + digit;
  }
  return true;
}

enum class NumberReading { kWhole, kNotANumber, kTooLarge };

// Whether assimp's fast_atoreal_move (check_comma on, as the STL reader calls it) reads all
// of `word` as one number: [+-], then nan, inf or infinity (any case), or digits with a '.'
// or ',' fraction (either part may be missing, not both), then an exponent [eE][+-]digits.
NumberReading ReadNumber(std::string_view word) {
  size_t at = 0;
  if (at < word.size() && (word[at] == '-' || word[at] == '+')) ++at;
  const std::string_view rest = word.substr(at);
  if (StartsWithNoCase(rest, "nan")) return rest.size() == 3 ? NumberReading::kWhole
                                                              : NumberReading::kNotANumber;
  if (StartsWithNoCase(rest, "inf")) {
    return rest.size() == 3 || (rest.size() == 8 && StartsWithNoCase(rest, "infinity"))
               ? NumberReading::kWhole
               : NumberReading::kNotANumber;
  }
  const auto fraction_follows = [&] {
    return at + 1 < word.size() && (word[at] == '.' || word[at] == ',') && IsDigit(word[at + 1]);
  };
  if (!(at < word.size() && IsDigit(word[at])) && !fraction_follows()) {
    return NumberReading::kNotANumber;
  }
  if (!SkipDigitsThatFit(word, &at)) return NumberReading::kTooLarge;
  if (fraction_follows()) {
    ++at;
    // assimp reads 15 digits of the fraction and skips the others: no overflow.
    while (at < word.size() && IsDigit(word[at])) ++at;
  } else if (at < word.size() && word[at] == '.') {
    ++at;  // "1." reads as 1.
  }
  if (at < word.size() && (word[at] == 'e' || word[at] == 'E')) {
    ++at;
    if (at < word.size() && (word[at] == '-' || word[at] == '+')) ++at;
    if (!(at < word.size() && IsDigit(word[at]))) return NumberReading::kNotANumber;
    if (!SkipDigitsThatFit(word, &at)) return NumberReading::kTooLarge;
  }
  return at == word.size() ? NumberReading::kWhole : NumberReading::kNotANumber;
}

// Walks the words of an ASCII STL through the grammar of CheckStlFile's comment.
class AsciiStlReader {
 public:
  AsciiStlReader(const fs::path& path, std::string_view text)
      : path_(path), text_(text), words_(SplitWords(text)) {}

  void Check() {
    do {
      CheckSolid();
    } while (AnotherSolidFollows());
    if (at_ < words_.size()) {
      Refuse(path_, "ASCII STL line " + std::to_string(words_[at_].line) + ": " +
                        Quoted(words_[at_].text) + " after the endsolid line of solid '" +
                        solid_name_ + "' (line " + std::to_string(solid_line_) +
                        "); only another solid may follow it");
    }
  }

 private:
  // "solid", its name, then its facets up to the endsolid line.
  void CheckSolid() {
    const Word& solid = words_[at_++];
    solid_line_ = solid.line;
    // assimp takes what follows "solid" as the name, up to the next space or line end, and
    // skips the other words of the line.
    std::string_view name = solid.text.substr(5);
    if (name.empty() && at_ < words_.size() && SameLine(words_[at_], solid)) {
      name = words_[at_++].text;
    }
    if (name.size() > static_cast<size_t>(kMaxStlNameLength)) {
      Refuse(path_, "ASCII STL line " + std::to_string(solid.line) + ": the solid's name is " +
                        std::to_string(name.size()) + " characters long, more than the " +
                        std::to_string(kMaxStlNameLength) + " assimp reads");
    }
    solid_name_ = std::string(name.substr(0, 40));
    while (at_ < words_.size() && SameLine(words_[at_], solid) && !IsKeyword(words_[at_].text)) {
      ++at_;
    }
    int facets = 0;
    while (true) {
      if (at_ >= words_.size()) {
        Refuse(path_, "the ASCII STL ends (line " + std::to_string(LastLine()) +
                          ") inside solid '" + solid_name_ + "' (line " +
                          std::to_string(solid_line_) + "), before its endsolid line");
      }
      const Word& word = words_[at_];
      if (word.text.starts_with("endsolid")) break;
      if (word.text != "facet") {
        Refuse(path_, "ASCII STL line " + std::to_string(word.line) + ": " + Quoted(word.text) +
                          " where a facet or the endsolid line of solid '" + solid_name_ +
                          "' (line " + std::to_string(solid_line_) + ") must be");
      }
      CheckFacet();
      ++facets;
    }
    const Word& end = words_[at_++];
    if (facets == 0) {
      Refuse(path_, "ASCII STL solid '" + solid_name_ + "' (lines " +
                        std::to_string(solid_line_) + " to " + std::to_string(end.line) +
                        ") has no facets");
    }
    // assimp skips the rest of the endsolid line.
    while (at_ < words_.size() && SameLine(words_[at_], end)) ++at_;
  }

  // "facet normal x y z", "outer loop", three "vertex x y z", "endloop", "endfacet".
  void CheckFacet() {
    const Word& facet = words_[at_++];
    facet_line_ = facet.line;
    if (!(at_ < words_.size() && SameLine(words_[at_], facet) && words_[at_].text == "normal")) {
      Refuse(path_, "ASCII STL line " + std::to_string(facet.line) +
                        ": 'facet' without 'normal' and three numbers on its line");
    }
    CheckThreeNumbers(words_[at_++], "facet normal");
    Expect("outer", "'outer loop'");
    Expect("loop", "'outer loop'");
    for (int corner = 1; corner <= 3; ++corner) {
      const std::string what = "vertex " + std::to_string(corner) + " of 3";
      Expect("vertex", what);
      CheckThreeNumbers(words_[at_ - 1], "vertex");
    }
    if (at_ < words_.size() && words_[at_].text == "vertex") {
      Refuse(path_, "ASCII STL line " + std::to_string(words_[at_].line) + ": the facet of line " +
                        std::to_string(facet_line_) + " has more than three vertices");
    }
    Expect("endloop", "'endloop'");
    Expect("endfacet", "'endfacet'");
  }

  // The next word must be `word`, which `what` names in the message.
  void Expect(std::string_view word, const std::string& what) {
    if (at_ >= words_.size()) {
      Refuse(path_, "the ASCII STL ends (line " + std::to_string(LastLine()) + ") before " +
                        what + " of the facet of line " + std::to_string(facet_line_));
    }
    if (words_[at_].text != word) {
      Refuse(path_, "ASCII STL line " + std::to_string(words_[at_].line) + ": " +
                        Quoted(words_[at_].text) + " where " + what + " of the facet of line " +
                        std::to_string(facet_line_) + " must be");
    }
    ++at_;
  }

  // Three numbers follow `keyword` on its line.
  void CheckThreeNumbers(const Word& keyword, const std::string& what) {
    for (int k = 0; k < 3; ++k) {
      if (!(at_ < words_.size() && SameLine(words_[at_], keyword))) {
        Refuse(path_, "ASCII STL line " + std::to_string(keyword.line) + ": '" + what +
                          "' holds " + std::to_string(k) + " numbers; it needs three on its line");
      }
      const Word& number = words_[at_++];
      switch (ReadNumber(number.text)) {
        case NumberReading::kWhole:
          break;
        case NumberReading::kNotANumber:
          Refuse(path_, "ASCII STL line " + std::to_string(number.line) + ": " +
                            Quoted(number.text) + " in '" + what + "' is not a number");
        case NumberReading::kTooLarge:
          Refuse(path_, "ASCII STL line " + std::to_string(number.line) + ": " +
                            Quoted(number.text) + " in '" + what +
                            "' has more digits than assimp can read (at most 19 before the "
                            "point or in the exponent)");
      }
    }
  }

  // After an endsolid line assimp reads on when the rest starts with "solid" and more, and
  // its size does not make it a binary STL (IsAsciiSTL on what is left).
  bool AnotherSolidFollows() const {
    if (at_ >= words_.size() || !words_[at_].text.starts_with("solid")) return false;
    const std::string_view rest = text_.substr(words_[at_].offset);
    return !AssimpReadsAsBinary(rest) && rest.size() > 5;
  }

  // The words assimp acts on (as the first word of a solid's line they end its name).
  static bool IsKeyword(std::string_view word) {
    return word == "facet" || word == "vertex" || word.starts_with("endsolid");
  }
  static bool SameLine(const Word& a, const Word& b) { return a.line_index == b.line_index; }
  int LastLine() const { return words_.empty() ? 1 : words_.back().line; }

  const fs::path& path_;
  std::string_view text_;
  std::vector<Word> words_;
  size_t at_ = 0;
  std::string solid_name_;
  int solid_line_ = 0;
  int facet_line_ = 0;
};

int LineOf(std::string_view text, size_t offset) {
  int line = 1;
  for (size_t k = 0; k < offset; ++k) line += text[k] == '\n' ? 1 : 0;
  return line;
}

// An ASCII STL holds text: assimp ends the file at a NUL byte and the line at a form feed.
// A NUL byte is most likely a binary STL whose header starts with "solid" and whose triangle
// count does not match its size (assimp then reads the bytes as text).
void CheckText(const fs::path& path, std::string_view text) {
  const size_t nul = text.find('\0');
  if (nul != std::string_view::npos && text.size() >= kBinaryHeaderBytes) {
    Refuse(path, "the STL starts with 'solid' as ASCII ones do but holds a NUL byte at line " +
                     std::to_string(LineOf(text, nul)) + "; if it is binary, its triangle count " +
                     std::to_string(BinaryTriangleCount(text)) + " needs " +
                     std::to_string(BinaryBytesNeeded(text)) + " bytes, and the file has " +
                     std::to_string(text.size()));
  }
  for (size_t k = 0; k < text.size(); ++k) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c >= 0x20 || c == '\t' || c == '\n' || c == '\r') continue;
    const std::string where = "line " + std::to_string(LineOf(text, k));
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02x", c);
    Refuse(path, "the ASCII STL holds the control byte " + std::string(hex) + " at " + where +
                     "; an ASCII STL holds text only");
  }
}

}  // namespace

void CheckStlFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (AssimpReadsAsBinary(text)) {
    // The count and the size agree only modulo 2^32 (a count of billions): assimp would
    // then find the file too small.
    if (BinaryBytesNeeded(text) != text.size()) {
      Refuse(path, "the binary STL's triangle count " + std::to_string(BinaryTriangleCount(text)) +
                       " needs " + std::to_string(BinaryBytesNeeded(text)) +
                       " bytes, and the file has " + std::to_string(text.size()));
    }
    return;
  }
  if (!AssimpReadsAsAscii(text)) {
    if (text.size() < kBinaryHeaderBytes) {
      Refuse(path, "the file (" + std::to_string(text.size()) +
                       " bytes) is neither a binary STL, which takes at least 84 bytes, nor an "
                       "ASCII one, which starts with 'solid'");
    }
    Refuse(path, "the file is neither a binary STL (its triangle count " +
                     std::to_string(BinaryTriangleCount(text)) + " needs " +
                     std::to_string(BinaryBytesNeeded(text)) + " bytes, and the file has " +
                     std::to_string(text.size()) + ") nor an ASCII one, which starts with 'solid'");
  }
  CheckText(path, text);
  AsciiStlReader(path, text).Check();
}

}  // namespace tactex::geometry

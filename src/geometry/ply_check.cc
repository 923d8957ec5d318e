#include "geometry/ply_check.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/common/error.h"

namespace tactex::geometry {
namespace {

namespace fs = std::filesystem;

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian, kUnknown };

// A scalar type of the PLY header: its size in bytes (0: a type assimp does not know).
struct PlyType {
  int bytes = 0;
  bool is_integer = false;
  bool is_signed = false;
};

PlyType ParseType(std::string_view name) {
  if (name == "char" || name == "int8") return {1, true, true};
  if (name == "uchar" || name == "uint8") return {1, true, false};
  if (name == "short" || name == "int16") return {2, true, true};
  if (name == "ushort" || name == "uint16") return {2, true, false};
  if (name == "int" || name == "int32") return {4, true, true};
  if (name == "uint" || name == "uint32") return {4, true, false};
  if (name == "float" || name == "float32") return {4, false, true};
  if (name == "double" || name == "float64" || name == "double64") return {8, false, true};
  return {};
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count;  // Lists only.
  PlyType value;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;     // How many instances assimp reads (see ReadHeader).
  uint64_t declared = 0;  // The count the line states after the name.
  int line = 0;           // 1-based line of the header that declares it.
  bool known = false;     // A name assimp knows (vertex, face, …): it parses the instances.
  std::vector<PlyProperty> properties;
};

// assimp's IsLineEnd (ParsingUtils.h).
bool IsLineEnd(char c) { return c == '\r' || c == '\n' || c == '\0' || c == '\f'; }
bool IsSpace(char c) { return c == ' ' || c == '\t'; }

// The lines of the file as assimp's PLY reader gets them (IOStreamBuffer::getNextLine): a
// line ends at any of \r \n \0 \f, which is consumed; a line that starts at such a character
// skips everything up to and including the next \n. So "\r\n" ends one line, one blank
// line between two is skipped, and a second blank line is an empty line.
class PlyLines {
 public:
  explicit PlyLines(std::string_view text) : text_(text) {}

  // The next line, or nothing at the end of the file.
  std::optional<std::string_view> Next() {
    if (pos_ < text_.size() && IsLineEnd(text_[pos_])) {
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      Advance(pos_ + 1);
    }
    if (pos_ >= text_.size()) return std::nullopt;
    line_number_ = newlines_ + 1;
    const size_t begin = pos_;
    size_t end = begin;
    while (end < text_.size() && !IsLineEnd(text_[end])) ++end;
    terminated_ = end < text_.size();
    Advance(end + 1);  // The line end.
    return text_.substr(begin, end - begin);
  }
  // Whether the line Next returned last ended in a line end, not at the end of the file
  // (where assimp's reader returns it unterminated and reports failure).
  bool terminated() const { return terminated_; }
  // Where the next line starts (assimp's binary body starts there after end_header).
  size_t position() const { return pos_; }
  // The 1-based line of the file that Next returned last, counting \n.
  int line_number() const { return line_number_; }

 private:
  void Advance(size_t to) {
    to = std::min(to, text_.size());
    newlines_ +=
        static_cast<int>(std::count(text_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                    text_.begin() + static_cast<std::ptrdiff_t>(to), '\n'));
    pos_ = to;
  }

  std::string_view text_;
  size_t pos_ = 0;
  int newlines_ = 0;  // In text_[0, pos_).
  int line_number_ = 0;
  bool terminated_ = true;
};

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t at = 0;
  while (at < line.size()) {
    while (at < line.size() && IsSpace(line[at])) ++at;
    const size_t begin = at;
    while (at < line.size() && !IsSpace(line[at])) ++at;
    if (at > begin) tokens.push_back(line.substr(begin, at - begin));
  }
  return tokens;
}

// Whether `line` starts with the word `word` (assimp's TokenMatch: the word followed by a
// space or the line's end).
bool StartsWithWord(std::string_view line, std::string_view word) {
  return line.substr(0, word.size()) == word &&
         (line.size() == word.size() || IsSpace(line[word.size()]));
}

// `line` without its leading spaces and tabs: assimp skips them before it matches the
// header's words (element, property, comment, end_header).
std::string_view WithoutLeadingSpace(std::string_view line) {
  size_t at = 0;
  while (at < line.size() && IsSpace(line[at])) ++at;
  return line.substr(at);
}

// The leading decimal digits of `text` as assimp's strtoul10_64 reads an element count,
// saturated at the largest value instead of wrapping.
uint64_t LeadingCount(std::string_view text) {
  uint64_t value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') break;
    const uint64_t digit = static_cast<uint64_t>(c - '0');
    if (value > (std::numeric_limits<uint64_t>::max() - digit) / 10) {
      return std::numeric_limits<uint64_t>::max();
    }
    value = 10 * value + digit;
  }
  return value;
}

struct PlyHeader {
  PlyFormat format = PlyFormat::kUnknown;
  std::vector<PlyElement> elements;
  size_t body_begin = 0;  // Byte offset of the body.
};

[[noreturn]] void Refuse(const fs::path& path, const std::string& why) {
  TACTEX_THROW(path.string() << ": cannot be read as a mesh: " << why);
}

// The header up to its end_header line, which must start in the first kMaxPlyHeaderBytes
// (assimp's reader never returns on a header without one).
PlyHeader ReadHeader(const fs::path& path, PlyLines& lines) {
  PlyHeader header;
  // Whether the lines since the last element line have all been its properties: assimp takes
  // an element's properties from the lines right after it, up to the first other line.
  bool in_properties = false;
  while (true) {
    const size_t line_start = lines.position();
    const std::optional<std::string_view> full_line = lines.Next();
    if (!full_line || line_start >= static_cast<size_t>(kMaxPlyHeaderBytes)) {
      Refuse(path, "PLY header has no end_header line in its first " +
                       std::to_string(kMaxPlyHeaderBytes) + " bytes");
    }
    const std::string_view line = WithoutLeadingSpace(*full_line);
    if (StartsWithWord(line, "end_header")) {
      // At the end of the file without a line end, assimp's header reader can loop for ever
      // (found by the mesh_ply fuzzer); such a file has no body anyway.
      if (!lines.terminated()) {
        Refuse(path, "the PLY file ends at its end_header line (line " +
                         std::to_string(lines.line_number()) +
                         ") without a line end; the body must follow it on the next line");
      }
      break;
    }
    const std::vector<std::string_view> tokens = Tokens(line);
    if (StartsWithWord(line, "format") && tokens.size() >= 2) {
      if (tokens[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (tokens[1].substr(0, 7) == "binary_") {
        // assimp's isBigEndian: binary_big_endian, anything else little-endian.
        header.format = tokens[1].substr(7, 1) == "b" || tokens[1].substr(7, 1) == "B"
                            ? PlyFormat::kBinaryBigEndian
                            : PlyFormat::kBinaryLittleEndian;
      }
    } else if (StartsWithWord(line, "element") && tokens.size() >= 2) {
      PlyElement element;
      element.name = std::string(tokens[1]);
      // assimp reads the count after the name only for the elements it knows; of any other it
      // reads the name's own leading digits (found by the mesh_ply fuzzer: to assimp,
      // "element 2147483648operty list ..." is 2^31 instances, and it reserved 48 GB for them).
      constexpr std::string_view kKnown[] = {"vertex", "face", "tristrips", "edge", "material"};
      const bool known =
          std::find(std::begin(kKnown), std::end(kKnown), tokens[1]) != std::end(kKnown);
      element.declared = tokens.size() >= 3 ? LeadingCount(tokens[2]) : 0;
      element.count = known ? element.declared : LeadingCount(tokens[1]);
      element.known = known;
      element.line = lines.line_number();
      for (const PlyElement& earlier : header.elements) {
        if (earlier.name == element.name) {
          Refuse(path, "the PLY header declares element '" + element.name + "' twice (lines " +
                           std::to_string(earlier.line) + " and " + std::to_string(element.line) +
                           "); each element may be declared once");
        }
      }
      header.elements.push_back(std::move(element));
      in_properties = true;
      continue;
    } else if (StartsWithWord(line, "property") && !header.elements.empty()) {
      // After another line assimp no longer reads properties (it skips this one), so the
      // element's values would be read one property short: in binary, every later record at
      // the wrong offset (found in review: a list length read from a float's bytes, 2^31 - 1,
      // made it allocate 16 GB for a 551-byte file).
      if (!in_properties) {
        Refuse(path, "PLY header line " + std::to_string(lines.line_number()) +
                         ": a property of element '" + header.elements.back().name +
                         "' after a line that is neither the element's nor one of its "
                         "properties; assimp reads an element's properties only from the "
                         "lines right after it");
      }
      PlyProperty property;
      if (tokens.size() >= 5 && tokens[1] == "list") {
        property.is_list = true;
        property.count = ParseType(tokens[2]);
        property.value = ParseType(tokens[3]);
        property.name = std::string(tokens[4]);
        if (property.count.bytes > 0 && !property.count.is_integer) {
          Refuse(path, "PLY property list '" + property.name + "' of element '" +
                           header.elements.back().name + "' (line " +
                           std::to_string(lines.line_number()) + ") counts its items with type " +
                           std::string(tokens[2]) + "; a list's length must be an integer type");
        }
      } else if (tokens.size() >= 3) {
        property.value = ParseType(tokens[1]);
        property.name = std::string(tokens[2]);
      }
      header.elements.back().properties.push_back(std::move(property));
      continue;
    } else if (StartsWithWord(line, "comment") && in_properties) {
      // assimp skips a comment by moving past its line end, here into bytes that earlier,
      // longer lines left in its line buffer, and reads those as the next property.
      Refuse(path, "PLY header line " + std::to_string(lines.line_number()) +
                       ": a comment among the properties of element '" +
                       header.elements.back().name +
                       "'; assimp reads the element's properties wrongly after it (put comments "
                       "before the first element)");
    }
    in_properties = false;
  }
  header.body_begin = lines.position();
  return header;
}

// The fewest bytes one instance of `element` takes in the body: in ASCII a line of at least
// one character per value and a separator, in binary its scalars and its lists' lengths. An
// element without data (no properties, or none of a known type) is counted as one byte per
// instance all the same: assimp walks every instance, and 2^31 of them in a 200-byte file
// kept the walk below busy for ever (found by the mesh_ply fuzzer).
uint64_t MinimumInstanceBytes(const PlyElement& element, PlyFormat format) {
  if (format == PlyFormat::kUnknown) return 0;
  if (format == PlyFormat::kAscii) return std::max<uint64_t>(1, 2 * element.properties.size());
  uint64_t bytes = 0;
  for (const PlyProperty& property : element.properties) {
    bytes += static_cast<uint64_t>(property.is_list ? property.count.bytes : property.value.bytes);
  }
  return std::max<uint64_t>(1, bytes);
}

// Every element count must fit in the bytes after the header.
void CheckCounts(const fs::path& path, const PlyHeader& header, uint64_t body_bytes) {
  // An ASCII file may lack its last newline.
  const uint64_t available = body_bytes + (header.format == PlyFormat::kAscii ? 1 : 0);
  uint64_t used = 0;
  for (const PlyElement& element : header.elements) {
    const uint64_t each = MinimumInstanceBytes(element, header.format);
    if (each == 0) continue;
    // Both readings of the line: the count it states, and the one assimp takes.
    const uint64_t count = std::max(element.count, element.declared);
    if (count > (available - std::min(used, available)) / each) {
      Refuse(path, "the PLY header declares " + std::to_string(count) + " '" + element.name +
                       "' elements (line " + std::to_string(element.line) + "), more than the " +
                       std::to_string(body_bytes) +
                       " bytes after the header can hold (each takes at least " +
                       std::to_string(each) + (each == 1 ? " byte)" : " bytes)"));
    }
    used += count * each;
  }
}

std::string InstanceName(const PlyElement& element, uint64_t index) {
  return "'" + element.name + "' " + std::to_string(index) + " of " + std::to_string(element.count);
}

// A list's length as assimp reads it from ASCII text: a signed type with strtol10 (a sign,
// then digits), an unsigned one with strtoul10 (digits only); saturated, not wrapped. Sets
// `negative` for a negative signed length.
uint64_t AsciiListLength(std::string_view token, const PlyType& type, bool* negative) {
  *negative = false;
  if (type.is_signed && !token.empty() && (token[0] == '-' || token[0] == '+')) {
    *negative = token[0] == '-' && LeadingCount(token.substr(1)) > 0;
    return LeadingCount(token.substr(1));
  }
  return LeadingCount(token);
}

// The properties assimp reads of `element`: those before the first of a type it does not
// know, where its header reader stops taking properties for the element.
std::vector<PlyProperty> PropertiesAssimpReads(const PlyElement& element) {
  std::vector<PlyProperty> read;
  for (const PlyProperty& property : element.properties) {
    if (property.value.bytes == 0 || (property.is_list && property.count.bytes == 0)) break;
    read.push_back(property);
  }
  return read;
}

// The ASCII body ended (after line `last_line`) before instance `index` of element `e`: no
// instance assimp parses may be left, from there to the last element.
void CheckNoneParsedAfterTheEnd(const fs::path& path, const PlyHeader& header, size_t e,
                                uint64_t index, int last_line) {
  for (size_t k = e; k < header.elements.size(); ++k) {
    const PlyElement& element = header.elements[k];
    const uint64_t first = k == e ? index : 0;
    if (!element.known || first >= element.count || PropertiesAssimpReads(element).empty()) {
      continue;
    }
    Refuse(path, "the PLY body ends at line " + std::to_string(last_line) + ", before " +
                     InstanceName(element, first) +
                     "; each instance the header declares needs a line of its own");
  }
}

// At the end of the file assimp's line reader returns the last line without writing a line
// end after it, so the line's last value runs on into whatever an earlier, longer line left
// in the buffer at that place (found in review: "0 0 0 0" after "0 0 0.123456789012345 0"
// read its list length 0 as 023456789012345, and assimp asked for 31 GB). That byte is the
// one the last line written that long put there (its line end, when it ended there); when
// no body line since the last shift was that long, it is not known here.
void CheckLastLineEnds(const fs::path& path, std::string_view line, int line_number,
                       const std::vector<std::string_view>& written) {
  const size_t end = line.size();
  for (auto earlier = written.rbegin(); earlier != written.rend(); ++earlier) {
    if (earlier->size() < end) continue;
    if (earlier->size() == end || IsSpace((*earlier)[end])) return;
    break;
  }
  Refuse(path, "the PLY body's last line (line " + std::to_string(line_number) +
                   ") has no line end, and assimp would read its last value on into the bytes "
                   "an earlier line left in its buffer; end the file with a line end");
}

// ASCII: each instance is one line, which must hold a value for every property, and a list
// may not claim more items than its line holds. assimp reads the lines of an element it knows
// into one buffer without clearing it, so the values a short line lacks it takes from the
// rest of a longer line before (found by the mesh_ply fuzzer: a list length of 49672953, read
// from the tail of the line before, made it allocate 400 MB). Nor may the body end before
// the instances of such an element: at the end of the file assimp's line reader leaves the
// buffer as it is, and every instance left parses the last line again (found by the fuzzer:
// 24 faces read from a vertex line "094967295…", each a list of 94,967,295 indices).
void CheckAsciiBody(const fs::path& path, const PlyHeader& header, PlyLines& lines) {
  // The body lines assimp has read into its line buffer since the header, or since it last
  // shifted that buffer (it erases each line of an element it skips from the buffer's front),
  // each longer than the later ones: a line overwrites the bytes of every shorter one before.
  std::vector<std::string_view> written;
  for (size_t e = 0; e < header.elements.size(); ++e) {
    const PlyElement& element = header.elements[e];
    const std::vector<PlyProperty> properties =
        element.known ? PropertiesAssimpReads(element) : std::vector<PlyProperty>();
    for (uint64_t i = 0; i < element.count; ++i) {
      const std::optional<std::string_view> line = lines.Next();
      if (!line) {
        CheckNoneParsedAfterTheEnd(path, header, e, i, lines.line_number());
        return;
      }
      if (properties.empty()) {  // assimp skips the line, and shifts its buffer.
        written.clear();
        continue;
      }
      if (!lines.terminated()) CheckLastLineEnds(path, *line, lines.line_number(), written);
      while (!written.empty() && written.back().size() <= line->size()) written.pop_back();
      written.push_back(*line);
      const std::vector<std::string_view> tokens = Tokens(*line);
      const auto where = [&] {
        return "PLY " + InstanceName(element, i) + " (line " + std::to_string(lines.line_number()) +
               ")";
      };
      size_t at = 0;
      for (size_t p = 0; p < properties.size(); ++p) {
        const PlyProperty& property = properties[p];
        if (at >= tokens.size()) {
          Refuse(path, where() + " holds " + std::to_string(tokens.size()) +
                           " numbers, no value for its property '" + property.name + "' (" +
                           std::to_string(p + 1) + " of " + std::to_string(properties.size()) +
                           "); each instance's line must hold all its values");
        }
        if (!property.is_list) {
          ++at;
          continue;
        }
        const std::string_view length_text = tokens[at++];
        bool negative = false;
        const uint64_t length = AsciiListLength(length_text, property.count, &negative);
        if (negative) {
          Refuse(path, where() + " lists " + std::string(length_text) + " " + property.name +
                           "; a list's length must be >= 0");
        }
        const size_t left = tokens.size() - at;
        if (length > left) {
          Refuse(path, where() + " lists " + std::string(length_text) + " " + property.name +
                           ", but its line holds only " + std::to_string(left) + " more numbers");
        }
        at += static_cast<size_t>(length);
      }
    }
  }
}

uint64_t ReadUnsigned(std::string_view bytes, size_t at, int size, bool big_endian) {
  uint64_t value = 0;
  for (int k = 0; k < size; ++k) {
    const int index = big_endian ? k : size - 1 - k;
    value = (value << 8) | static_cast<uint8_t>(bytes[at + static_cast<size_t>(index)]);
  }
  return value;
}

// Binary: the records are walked exactly; a list's items must fit in the rest of the file,
// and the body may not end inside an element.
void CheckBinaryBody(const fs::path& path, const PlyHeader& header, std::string_view body) {
  const bool big_endian = header.format == PlyFormat::kBinaryBigEndian;
  size_t at = 0;
  for (const PlyElement& element : header.elements) {
    // assimp reads the properties before the first of a type it does not know, and walks
    // every element (an element of 0 instances, or none it reads, has no bytes: the
    // mesh_ply fuzzer's "element vertexuchart y" with an unknown property once stopped this
    // walk before the face list whose negative length made assimp ask for 34 GB).
    const std::vector<PlyProperty> properties = PropertiesAssimpReads(element);
    if (properties.empty()) continue;  // No bytes to walk.
    for (uint64_t i = 0; i < element.count; ++i) {
      for (const PlyProperty& property : properties) {
        const size_t left = body.size() - at;
        const auto ends_inside = [&] {
          Refuse(path, "the PLY body ends inside " + InstanceName(element, i) +
                           " (the header declares " + std::to_string(element.count) + ")");
        };
        if (!property.is_list) {
          if (left < static_cast<size_t>(property.value.bytes)) ends_inside();
          at += static_cast<size_t>(property.value.bytes);
          continue;
        }
        const int count_bytes = property.count.bytes;
        if (left < static_cast<size_t>(count_bytes)) ends_inside();
        uint64_t length = ReadUnsigned(body, at, count_bytes, big_endian);
        at += static_cast<size_t>(count_bytes);
        const bool negative = property.count.is_signed && (length >> (8 * count_bytes - 1)) != 0;
        if (negative) {
          Refuse(path, "PLY " + InstanceName(element, i) + " lists a negative number of " +
                           property.name + "; a list's length must be >= 0");
        }
        const uint64_t item_bytes = static_cast<uint64_t>(property.value.bytes);
        if (length > (body.size() - at) / item_bytes) {
          Refuse(path, "PLY " + InstanceName(element, i) + " lists " + std::to_string(length) +
                           " " + property.name + " of " + std::to_string(item_bytes) +
                           " bytes, more than the " + std::to_string(body.size() - at) +
                           " bytes left in the file");
        }
        at += static_cast<size_t>(length * item_bytes);
      }
    }
  }
}

}  // namespace

void CheckPlyFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PlyLines lines(text);
  const PlyHeader header = ReadHeader(path, lines);
  const std::string_view body = std::string_view(text).substr(header.body_begin);
  CheckCounts(path, header, body.size());
  if (header.format == PlyFormat::kAscii) {
    CheckAsciiBody(path, header, lines);
  } else if (header.format != PlyFormat::kUnknown) {
    CheckBinaryBody(path, header, body);
  }
}

}  // namespace tactex::geometry

// report.html from report.md: the Markdown that RenderMarkdown writes (headings,
// paragraphs, "- " lists, pipe tables, **bold**, *emphasis*, `code`, [links](href) and
// ![images](file)) as HTML, with the images inlined, so that the page is one file that
// opens offline. Only that subset is read: the input is ours, not arbitrary Markdown.
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/experiment/report.h"

namespace tactex::experiment::report {
namespace {

namespace fs = std::filesystem;

std::string Escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t word = 0;
    for (size_t k = 0; k < 3; ++k) {
      word = (word << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (size_t k = 0; k < 4; ++k) {
      out += k <= n ? kDigits[(word >> (18 - 6 * k)) & 63] : '=';
    }
  }
  return out;
}

// An image of the report folder as a data: URI, or empty with `why` set.
std::string DataUri(const fs::path& image_dir, std::string_view file, std::string* why) {
  const fs::path path = image_dir / std::string(file);
  const std::string extension = path.extension().string();
  const char* mime = extension == ".png"   ? "image/png"
                     : extension == ".svg" ? "image/svg+xml"
                                           : nullptr;
  if (mime == nullptr) {
    *why = "not a PNG or SVG file";
    return "";
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  if (!in || bytes.str().empty()) {
    *why = "cannot be read";
    return "";
  }
  return std::string("data:") + mime + ";base64," + Base64(bytes.str());
}

// Inline Markdown of one line or cell, as HTML.
class InlineRenderer {
 public:
  explicit InlineRenderer(const fs::path& image_dir) : image_dir_(image_dir) {}

  std::string Render(std::string_view text) const {
    std::string out;
    size_t i = 0;
    while (i < text.size()) {
      const char c = text[i];
      if (c == '\\' && i + 1 < text.size() &&
          std::string_view("\\|*`[]()!_").find(text[i + 1]) != std::string_view::npos) {
        out += Escape(text.substr(i + 1, 1));
        i += 2;
      } else if (c == '`') {
        const size_t end = text.find('`', i + 1);
        if (end == std::string_view::npos) {
          out += '`';
          ++i;
          continue;
        }
        out += "<code>" + Escape(text.substr(i + 1, end - i - 1)) + "</code>";
        i = end + 1;
      } else if (c == '*' && text.substr(i, 2) == "**") {
        const size_t end = text.find("**", i + 2);
        if (end == std::string_view::npos) {
          out += "**";
          i += 2;
          continue;
        }
        out += "<strong>" + Render(text.substr(i + 2, end - i - 2)) + "</strong>";
        i = end + 2;
      } else if (c == '*' && i + 1 < text.size() && text[i + 1] != ' ') {
        const size_t end = text.find('*', i + 1);
        if (end == std::string_view::npos) {
          out += '*';
          ++i;
          continue;
        }
        out += "<em>" + Render(text.substr(i + 1, end - i - 1)) + "</em>";
        i = end + 1;
      } else if (c == '[' || (c == '!' && i + 1 < text.size() && text[i + 1] == '[')) {
        const bool image = c == '!';
        const size_t open = image ? i + 1 : i;
        const size_t close = text.find("](", open);
        const size_t end = close == std::string_view::npos ? close : text.find(')', close);
        // A label holds no bracket: "[0.1, 0.2)" before a link is text, not the label.
        if (end == std::string_view::npos || text.find(']', open) != close) {
          out += Escape(text.substr(i, 1));
          ++i;
          continue;
        }
        const std::string_view label = text.substr(open + 1, close - open - 1);
        const std::string_view target = text.substr(close + 2, end - close - 2);
        out += image ? Image(label, target)
                     : "<a href=\"" + Escape(target) + "\">" + Render(label) + "</a>";
        i = end + 1;
      } else {
        out += Escape(text.substr(i, 1));
        ++i;
      }
    }
    return out;
  }

 private:
  std::string Image(std::string_view alt, std::string_view file) const {
    std::string why;
    const std::string uri = DataUri(image_dir_, file, &why);
    if (uri.empty()) {
      return "<span class=\"missing\">[" + Escape(alt) + ": " + Escape(file) + " " + why +
             "]</span>";
    }
    return "<img alt=\"" + Escape(alt) + "\" title=\"" + Escape(file) + "\" src=\"" + uri + "\">";
  }

  const fs::path& image_dir_;
};

// The cells of a table row "| a | b \| c |": split on the pipes that are not escaped.
std::vector<std::string> Cells(std::string_view row) {
  if (!row.empty() && row.front() == '|') row.remove_prefix(1);
  if (!row.empty() && row.back() == '|' && (row.size() < 2 || row[row.size() - 2] != '\\')) {
    row.remove_suffix(1);
  }
  std::vector<std::string> cells(1);
  for (size_t i = 0; i < row.size(); ++i) {
    if (row[i] == '\\' && i + 1 < row.size()) {
      cells.back() += row.substr(i, 2);
      ++i;
    } else if (row[i] == '|') {
      cells.emplace_back();
    } else {
      cells.back() += row[i];
    }
  }
  for (std::string& cell : cells) {
    const size_t first = cell.find_first_not_of(' ');
    const size_t last = cell.find_last_not_of(' ');
    cell = first == std::string::npos ? "" : cell.substr(first, last - first + 1);
  }
  return cells;
}

bool IsRuleRow(std::string_view row) {
  return row.find_first_not_of("|-: ") == std::string_view::npos &&
         row.find('-') != std::string_view::npos;
}

std::string Table(const std::vector<std::string_view>& rows, const InlineRenderer& inline_html) {
  std::vector<std::string> align;
  if (rows.size() > 1 && IsRuleRow(rows[1])) {
    for (const std::string& rule : Cells(rows[1])) {
      align.push_back(!rule.empty() && rule.back() == ':' ? " class=\"num\"" : "");
    }
  }
  std::string out = "<table>\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    if (r == 1 && !align.empty()) continue;
    const bool head = r == 0 && !align.empty();
    const std::vector<std::string> cells = Cells(rows[r]);
    out += head ? "<thead><tr>" : "<tr>";
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string attributes = !head && c < align.size() ? align[c] : "";
      out += std::string(head ? "<th>" : "<td" + attributes + ">") + inline_html.Render(cells[c]) +
             (head ? "</th>" : "</td>");
    }
    out += head ? "</tr></thead>\n" : "</tr>\n";
  }
  return out + "</table>\n";
}

// "Fig. 4 — success per object" → "fig-4-success-per-object", for links within the page.
std::string Anchor(std::string_view heading) {
  std::string anchor;
  for (char c : heading) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (alnum) {
      anchor += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    } else if (!anchor.empty() && anchor.back() != '-') {
      anchor += '-';
    }
  }
  while (!anchor.empty() && anchor.back() == '-') anchor.pop_back();
  return anchor;
}

constexpr std::string_view kStyle = R"(
body { font: 15px/1.45 system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; vertical-align: top; }
th { background: #f2f2f2; text-align: left; } td.num { text-align: right; }
tr:nth-child(even) td { background: #fafafa; }
code { background: #f4f4f4; padding: 0 0.2em; font-size: 0.9em; }
img { max-width: 100%; display: block; margin: 1em 0; }
.missing { color: #a00; }
a { color: #0645ad; }
)";

}  // namespace

std::string RenderHtml(std::string_view markdown, const std::filesystem::path& image_dir) {
  const InlineRenderer inline_html(image_dir);
  std::vector<std::string_view> lines;
  for (size_t start = 0; start <= markdown.size();) {
    const size_t end = markdown.find('\n', start);
    lines.push_back(
        markdown.substr(start, (end == std::string_view::npos ? markdown.size() : end) - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }

  std::string title = "tactex report";
  std::ostringstream body;
  for (size_t i = 0; i < lines.size();) {
    const std::string_view line = lines[i];
    if (line.find_first_not_of(' ') == std::string_view::npos) {
      ++i;
    } else if (line.starts_with("#")) {
      const size_t level = std::min<size_t>(line.find_first_not_of('#'), 6);
      const std::string_view text = line.substr(std::min(line.size(), level + 1));
      if (level == 1) title = std::string(text);
      body << "<h" << level << " id=\"" << Anchor(text) << "\">" << inline_html.Render(text)
           << "</h" << level << ">\n";
      ++i;
    } else if (line.starts_with("|")) {
      std::vector<std::string_view> rows;
      for (; i < lines.size() && lines[i].starts_with("|"); ++i) rows.push_back(lines[i]);
      body << Table(rows, inline_html);
    } else if (line.starts_with("- ")) {
      body << "<ul>\n";
      for (; i < lines.size() && lines[i].starts_with("- "); ++i) {
        body << "<li>" << inline_html.Render(lines[i].substr(2)) << "</li>\n";
      }
      body << "</ul>\n";
    } else {
      // A paragraph: the lines up to a blank line or the start of another block.
      std::string text;
      for (; i < lines.size(); ++i) {
        const std::string_view next = lines[i];
        if (next.find_first_not_of(' ') == std::string_view::npos) break;
        if (!text.empty() &&
            (next.starts_with("#") || next.starts_with("|") || next.starts_with("- "))) {
          break;
        }
        text += (text.empty() ? "" : "\n") + std::string(next);
      }
      body << "<p>" << inline_html.Render(text) << "</p>\n";
    }
  }
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         Escape(title) + "</title>\n<style>" + std::string(kStyle) + "</style>\n</head>\n<body>\n" +
         body.str() + "</body>\n</html>\n";
}

}  // namespace tactex::experiment::report

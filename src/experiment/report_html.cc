// report.html from report.md: the Markdown that RenderMarkdown writes, parsed and rendered by
// cmark-gfm (CommonMark with the GFM table extension), with the images inlined as data: URIs
// so that the page is one file that opens offline.
#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tactex/common/error.h"
#include "tactex/experiment/report.h"

namespace tactex::experiment::report {
namespace {

namespace fs = std::filesystem;

// RFC 4648 base64 of `bytes`, with its '=' padding (Boost's encoder leaves the padding out).
std::string Base64(std::string_view bytes) {
  using Encoder = boost::archive::iterators::base64_from_binary<
      boost::archive::iterators::transform_width<const char*, 6, 8>>;
  std::string out(Encoder(bytes.data()), Encoder(bytes.data() + bytes.size()));
  out.append((3 - bytes.size() % 3) % 3, '=');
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

// cmark's handles, and the strings its renderers return (allocated with malloc).
struct CmarkFree {
  void operator()(cmark_parser* parser) const { cmark_parser_free(parser); }
  void operator()(cmark_node* node) const { cmark_node_free(node); }
  void operator()(cmark_iter* iter) const { cmark_iter_free(iter); }
  void operator()(char* text) const { std::free(text); }
};
template <typename T>
using CmarkPtr = std::unique_ptr<T, CmarkFree>;

// A custom inline node: `on_enter`, `text` as escaped HTML, `on_exit`. It is how an image
// gets its data: URI past the safe renderer, which blanks data:image/svg+xml sources.
CmarkPtr<cmark_node> CustomInline(const std::string& on_enter, const std::string& text,
                                  const std::string& on_exit) {
  CmarkPtr<cmark_node> node(cmark_node_new(CMARK_NODE_CUSTOM_INLINE));
  cmark_node* literal = cmark_node_new(CMARK_NODE_TEXT);
  cmark_node_set_literal(literal, text.c_str());
  cmark_node_append_child(node.get(), literal);
  cmark_node_set_on_enter(node.get(), on_enter.c_str());
  cmark_node_set_on_exit(node.get(), on_exit.c_str());
  return node;
}

// The text of a node's inlines ("Fig. 4 — success"), without markup.
std::string PlainText(cmark_node* node) {
  const CmarkPtr<char> text(cmark_render_plaintext(node, CMARK_OPT_DEFAULT, 0));
  std::string out = text.get();
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

// `text` escaped for HTML, by the renderer that escapes the rest of the page.
std::string HtmlText(const std::string& text) {
  const CmarkPtr<cmark_node> node(cmark_node_new(CMARK_NODE_TEXT));
  cmark_node_set_literal(node.get(), text.c_str());
  const CmarkPtr<char> html(cmark_render_html(node.get(), CMARK_OPT_DEFAULT, nullptr));
  return html.get();
}

// Every image of the document in the order of the text; collected first, since replacing a
// node under an iterator would leave the iterator on a freed node.
std::vector<cmark_node*> Images(cmark_node* root) {
  std::vector<cmark_node*> images;
  const CmarkPtr<cmark_iter> iter(cmark_iter_new(root));
  for (cmark_event_type event; (event = cmark_iter_next(iter.get())) != CMARK_EVENT_DONE;) {
    cmark_node* node = cmark_iter_get_node(iter.get());
    if (event == CMARK_EVENT_ENTER && cmark_node_get_type(node) == CMARK_NODE_IMAGE) {
      images.push_back(node);
    }
  }
  return images;
}

// Replaces each image by an <img> with its file as a data: URI, or by a note that says why
// the file cannot be shown.
void InlineImages(cmark_node* root, const fs::path& image_dir) {
  for (cmark_node* image : Images(root)) {
    const char* url = cmark_node_get_url(image);
    const std::string file = url != nullptr ? url : "";
    const std::string alt = PlainText(image);
    std::string why;
    const std::string uri = DataUri(image_dir, file, &why);
    // The URI is base64 of a fixed MIME type, so needs no escaping; the alt text is escaped.
    CmarkPtr<cmark_node> replacement =
        uri.empty() ? CustomInline("<span class=\"missing\">",
                                   "[" + alt + ": " + file + " " + why + "]", "</span>")
                    : CustomInline("<img src=\"" + uri + "\" alt=\"", alt, "\" />");
    cmark_node_replace(image, replacement.release());
    cmark_node_free(image);
  }
}

// The text of the first level-1 heading, or `fallback`.
std::string Title(cmark_node* root, std::string fallback) {
  for (cmark_node* node = cmark_node_first_child(root); node; node = cmark_node_next(node)) {
    if (cmark_node_get_type(node) == CMARK_NODE_HEADING &&
        cmark_node_get_heading_level(node) == 1) {
      return PlainText(node);
    }
  }
  return fallback;
}

// The table extension registered once per process, whichever thread renders first.
cmark_syntax_extension* TableExtension() {
  static cmark_syntax_extension* const table = [] {
    cmark_gfm_core_extensions_ensure_registered();
    return cmark_find_syntax_extension("table");
  }();
  if (table == nullptr) TACTEX_THROW("the cmark-gfm found at run time has no table extension");
  return table;
}

constexpr std::string_view kStyle = R"(
body { font: 15px/1.45 system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; vertical-align: top; }
th { background: #f2f2f2; text-align: left; } td[align="right"] { text-align: right; }
tr:nth-child(even) td { background: #fafafa; }
code { background: #f4f4f4; padding: 0 0.2em; font-size: 0.9em; }
img { max-width: 100%; display: block; margin: 1em 0; }
.missing { color: #a00; }
a { color: #0645ad; }
)";

}  // namespace

std::string RenderHtml(std::string_view markdown, const std::filesystem::path& image_dir) {
  const CmarkPtr<cmark_parser> parser(cmark_parser_new(CMARK_OPT_DEFAULT));
  cmark_parser_attach_syntax_extension(parser.get(), TableExtension());
  cmark_parser_feed(parser.get(), markdown.data(), markdown.size());
  const CmarkPtr<cmark_node> root(cmark_parser_finish(parser.get()));
  InlineImages(root.get(), image_dir);
  // Raw HTML in report.md is not rendered (CMARK_OPT_DEFAULT is cmark's safe mode): object
  // names and paths in the tables are text, whatever they contain.
  const CmarkPtr<char> body(cmark_render_html(root.get(), CMARK_OPT_DEFAULT,
                                              cmark_parser_get_syntax_extensions(parser.get())));
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         HtmlText(Title(root.get(), "tactex report")) + "</title>\n<style>" + std::string(kStyle) +
         "</style>\n</head>\n<body>\n" + body.get() + "</body>\n</html>\n";
}

}  // namespace tactex::experiment::report

#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "experiment/results_fixture.h"
#include "tactex/experiment/report.h"

namespace tactex::experiment::report {
namespace {

using testing::TempFolder;
using testing::WriteText;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(ReportHtmlTest, TablesKeepTheirHeaderAlignmentAndEscapedPipes) {
  TempFolder tmp;
  const std::string html = RenderHtml(
      "# Title\n\n| object | rate | note |\n|---|---:|---|\n| a\\|b | 50.0% | x < y & z |\n",
      tmp.path());
  EXPECT_TRUE(Contains(html, "<title>Title</title>")) << html;
  EXPECT_TRUE(Contains(html, "<h1>Title</h1>")) << html;
  EXPECT_TRUE(Contains(html,
                       "<tr>\n<th>object</th>\n<th align=\"right\">rate</th>\n<th>note</th>\n"
                       "</tr>\n</thead>"))
      << html;
  EXPECT_TRUE(Contains(html,
                       "<tr>\n<td>a|b</td>\n<td align=\"right\">50.0%</td>\n<td>x &lt; y &amp; "
                       "z</td>\n</tr>"))
      << html;
}

TEST(ReportHtmlTest, InlineMarkupLinksAndListsBecomeHtml) {
  TempFolder tmp;
  const std::string html = RenderHtml(
      "Some **bold**, *emphasis* and `code <b>`.\nSecond line.\n\n- one [#3](views/a_3.html)\n"
      "- [0.1, 0.2) stays text\n",
      tmp.path());
  EXPECT_TRUE(Contains(html,
                       "<p>Some <strong>bold</strong>, <em>emphasis</em> and <code>code "
                       "&lt;b&gt;</code>.\nSecond line.</p>"))
      << html;
  EXPECT_TRUE(Contains(html, "<li>one <a href=\"views/a_3.html\">#3</a></li>")) << html;
  EXPECT_TRUE(Contains(html, "<li>[0.1, 0.2) stays text</li>")) << html;
}

TEST(ReportHtmlTest, ImagesAreInlinedSoThePageFetchesNothing) {
  TempFolder tmp;
  WriteText(tmp.path() / "fig4.png", "PNG!");  // Base64 "UE5HIQ=="
  WriteText(tmp.path() / "fig5.svg", "<svg/>");
  WriteText(tmp.path() / "fig7.png", "PNG!!");  // Base64 "UE5HISE=": one '=' of padding
  const std::string html = RenderHtml(
      "![fig4](fig4.png)\n\n![fig5](fig5.svg)\n\n![fig6](fig6.png)\n\n"
      "![\"a\" & b](fig4.png)\n\n![fig7](fig7.png)\n",
      tmp.path());
  EXPECT_TRUE(Contains(html, "<img src=\"data:image/png;base64,UE5HIQ==\" alt=\"fig4\"")) << html;
  EXPECT_TRUE(Contains(html, "src=\"data:image/svg+xml;base64,PHN2Zy8+\"")) << html;
  EXPECT_TRUE(Contains(html, "src=\"data:image/png;base64,UE5HISE=\"")) << html;
  EXPECT_TRUE(Contains(html, "[fig6: fig6.png cannot be read]")) << html;
  EXPECT_TRUE(Contains(html, "alt=\"&quot;a&quot; &amp; b\"")) << html;
  // No src or href that a browser would fetch from the network, and no script.
  EXPECT_FALSE(std::regex_search(html, std::regex("(src|href)=\"(https?:)?//")));
  EXPECT_FALSE(Contains(html, "<script"));
  EXPECT_FALSE(Contains(html, "src=\"fig"));
}

TEST(ReportHtmlTest, RawHtmlInTheMarkdownDoesNotReachThePage) {
  TempFolder tmp;
  const std::string html = RenderHtml(
      "# <b>Title</b>\n\n| object |\n|---|\n| <script>x()</script> |\n\n"
      "<div onclick=\"x()\">block</div>\n",
      tmp.path());
  EXPECT_TRUE(Contains(html, "<title>Title</title>")) << html;
  EXPECT_FALSE(Contains(html, "<script")) << html;
  EXPECT_FALSE(Contains(html, "<b>")) << html;
  EXPECT_FALSE(Contains(html, "onclick")) << html;
}

}  // namespace
}  // namespace tactex::experiment::report

#pragma once

#include <string_view>

/// The files of the episode viewer, embedded in the binary at build time
/// (viewer/embed_assets.cmake), so that `tactex view` needs none of them at run time.
namespace tactex::cli::viewer_assets {

extern const std::string_view kViewerHtml;       ///< viewer/viewer.html: the page's shell.
extern const std::string_view kViewerCss;        ///< viewer/viewer.css
extern const std::string_view kViewerJs;         ///< viewer/viewer.js: draws the episode.
extern const std::string_view kThreeJs;          ///< three.min.js of Debian's libjs-three.
extern const std::string_view kOrbitControlsJs;  ///< Its examples/js/controls/OrbitControls.js.

}  // namespace tactex::cli::viewer_assets

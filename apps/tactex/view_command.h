#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace tactex::cli {

/// `tactex view EPISODE.json [--out FILE.html]`: writes the viewer page of an episode that
/// `tactex episode --record-view --json` wrote (docs/viewer.md).
struct ViewOptions {
  std::filesystem::path episode;
  std::optional<std::filesystem::path> out;  ///< Default: EPISODE with the extension .html.
};

/// Exit status 0 after writing the page.
/// @throws tactex::Error for a missing, unreadable or malformed episode file, one without
/// the view record, or an output file that cannot be written.
int RunView(const ViewOptions& options);

/// The episode JSON in `path`. @throws tactex::Error naming the file when it is missing,
/// unreadable or not JSON.
nlohmann::json ReadEpisodeJson(const std::filesystem::path& path);

/// Checks that `episode` holds everything the viewer draws, of the right types and sizes
/// (the keys of experiment::ToJson(EpisodeResult) with its "view"), so that the page never
/// meets a value it cannot draw. `what` names the source in the message.
/// @throws tactex::Error "<what>: <key path> must be ..., got ..." for the first that is not,
/// and a message saying how to record one when the episode has no "view".
void CheckViewableEpisode(const nlohmann::json& episode, const std::string& what);

/// The viewer page of a checked episode: one self-contained HTML file with three.js, the
/// viewer's script and style, and the episode inlined; it fetches nothing when opened.
std::string ViewerHtml(const nlohmann::json& episode);

}  // namespace tactex::cli

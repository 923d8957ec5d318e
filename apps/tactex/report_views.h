#pragma once

#include <filesystem>
#include <vector>

#include "tactex/experiment/report.h"

namespace tactex::cli {

/// The viewer pages of `tactex report --views N` (docs/report.md, "Viewer pages of failed
/// episodes"): each episode of experiment::report::SampleFailedEpisodes(results, per_cause)
/// is run again from its results line with view recording — the trial rebuilt from the
/// manifest.json of the folder the line came from (its suite, seed, objects, strategies,
/// trials, world, belief, wrist, aim and world options) and its id, so the same config, seed
/// and world — and its page written to `out_dir`/ViewFileName(id) with a banner that says
/// whether the re-run reproduced the line (experiment::report::EpisodeDifferences). A trial
/// that cannot be re-run (no manifest, an object the library lacks, a seed that does not
/// match) gets no page and a link entry saying why. `extra_roots` are the --path folders of
/// the object library. The .html pages an earlier report left in `out_dir`/views are removed
/// first. Nothing is written outside `out_dir`/views but the planner's cache.
/// @throws tactex::Error when the views folder or a page cannot be written.
experiment::report::FailureViews MakeFailureViews(
    const experiment::report::ResultSet& results, int per_cause,
    const std::filesystem::path& out_dir, const std::vector<std::filesystem::path>& extra_roots);

}  // namespace tactex::cli

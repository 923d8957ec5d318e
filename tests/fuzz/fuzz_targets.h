#pragma once

// The entry points of the fuzz targets (tests/fuzz/*_fuzzer.cc), shared with the regression
// test (fuzz_regression_test.cc) that replays every kept input through the same code in the
// normal build. Each feeds `data` to a parser of the library the way the CLI would, accepts
// tactex::Error (bad input, reported as such) and checks what a successful parse returned.
// Anything else — a crash, a sanitizer report, another exception (std::logic_error from a
// TACTEX_CHECK included) — is a bug, and escapes.

#include <cstdint>
#include <span>
#include <string_view>

namespace tactex::fuzz {

/// The bytes as `object.yaml` in a folder `box/` beside the box's valid mesh and convex
/// parts, read with model::LoadObject.
void FuzzObjectYaml(std::span<const uint8_t> data);

/// The bytes as a mesh file with `extension` (".obj", ".stl" or ".ply"), read with
/// geometry::LoadMesh and geometry::LoadMeshParts.
void FuzzMesh(std::span<const uint8_t> data, std::string_view extension);

/// The bytes as the text of a command-line value: geometry::ParseTablePose (--true-pose,
/// --at), experiment::Uncertainty::Parse (--uncertainty), planning::ParseStrategy
/// (--strategy).
void FuzzCliOptions(std::span<const uint8_t> data);

/// The bytes as the `results.jsonl` of a results folder resumed by `tactex experiment
/// --suite fig4 --objects can --strategies open-loop --trials 2 --resume`: the folder's check
/// (experiment::ResultsFolder::Check), the resume point (experiment::FindResumePoint), one
/// more appended line, which must read back whole after the earlier ones, and the report's
/// reader (experiment::report::ReadResultFolders).
void FuzzResultsFile(std::span<const uint8_t> data);

/// The target names, as the folders of tests/fuzz/corpus/ and tests/fuzz/regressions/.
inline constexpr std::string_view kTargets[] = {"object_yaml", "mesh_obj", "mesh_stl", "mesh_ply",
                                                "cli_options", "results_file"};

/// Runs the entry point of the target called `target` (one of kTargets).
void RunTarget(std::string_view target, std::span<const uint8_t> data);

}  // namespace tactex::fuzz

#include "tactex/experiment/results.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tactex/common/error.h"
#include "tactex/io/config_json.h"

#ifndef TACTEX_VERSION
#error "TACTEX_VERSION must be defined by the build (CMake's PROJECT_VERSION)"
#endif

namespace tactex::experiment {
namespace {

namespace fs = std::filesystem;

std::string Errno() { return std::strerror(errno); }

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ",") + name;
  return out.empty() ? "(none)" : out;
}

// Writes all of `text` to `fd`. A regular file takes it in one write(); the loop only
// matters if the kernel ever returns short (a full disk, a signal).
void WriteAll(int fd, const std::string& text, const fs::path& path) {
  const char* data = text.data();
  size_t left = text.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      TACTEX_THROW(path.string() << ": cannot append a result: " << Errno());
    }
    data += written;
    left -= static_cast<size_t>(written);
  }
}

void SyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // Durability of the entry only; the data itself is already synced.
  ::fsync(fd);
  ::close(fd);
}

// The manifest through a temporary file, synced and renamed into place: a reader sees the
// old file or the whole new one.
void WriteManifest(const fs::path& dir, const nlohmann::json& manifest) {
  const fs::path target = dir / ResultsFolder::kManifestFile;
  const fs::path temporary = dir / (std::string(ResultsFolder::kManifestFile) + ".tmp");
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) TACTEX_THROW(temporary.string() << ": cannot write the manifest: " << Errno());
  try {
    WriteAll(fd, manifest.dump(2) + "\n", temporary);
    if (::fsync(fd) != 0) TACTEX_THROW(temporary.string() << ": fsync failed: " << Errno());
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    TACTEX_THROW(target.string() << ": cannot move the manifest into place: " << Errno());
  }
  SyncDirectory(dir);
}

std::string Describe(const Manifest& m) {
  std::ostringstream out;
  out << "suite " << m.suite << ", seed " << m.seed << ", shard " << m.shard.ToString()
      << ", objects " << Join(m.objects) << ", strategies " << Join(m.strategies) << ", trials "
      << (m.trials_per_group ? std::to_string(*m.trials_per_group) : "default");
  if (!m.only.empty()) out << ", only " << Join(m.only);
  out << ", world " << m.world << ", belief " << m.belief << ", aim " << m.aim << ", wrist "
      << m.wrist;
  if (m.contact_motion != "bump") out << ", contact motion " << m.contact_motion;
  if (m.nominal_noise_ratio != planning::LookaheadConfig{}.nominal_noise_ratio) {
    out << ", nominal noise " << m.nominal_noise_ratio;
  }
  if (m.pad_contact != "face") out << ", pad contact " << m.pad_contact;
  if (!m.world_options.empty()) out << ", world options " << m.world_options.dump();
  if (!m.estimator_options.empty()) out << ", estimator options " << m.estimator_options.dump();
  if (!m.planner_options.empty()) out << ", planner options " << m.planner_options.dump();
  out << ", tactex "
      << m.version << " format " << m.results_format;
  return out.str();
}

// A run must learn that its folder cannot be made before it spends minutes compiling
// planner tables: make the folders that are missing, then remove them again.
void ProbeCreatable(const fs::path& dir) {
  std::vector<fs::path> missing;
  std::error_code error;
  for (fs::path p = fs::absolute(dir, error); !p.empty() && !fs::exists(p, error);
       p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, error);
  if (error) TACTEX_THROW("--out " << dir.string() << ": cannot create: " << error.message());
  for (const fs::path& p : missing) fs::remove(p, error);  // deepest first
}

// An existing folder must take a new file (a read-only mount, a folder of another user).
void ProbeWritable(const fs::path& dir) {
  const fs::path probe = dir / (".tactex-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) TACTEX_THROW("--out " << dir.string() << ": cannot write there: " << Errno());
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

std::string_view TactexVersion() { return TACTEX_VERSION; }

nlohmann::json VersionJson() {
  return {{"tactex", std::string(TactexVersion())}, {"results_format", kResultsFormat}};
}

bool IsTimingKey(std::string_view key) { return key == "ms" || key.ends_with("_ms"); }

nlohmann::json WithoutTimings(const nlohmann::json& line) {
  if (line.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, value] : line.items()) {
      if (!IsTimingKey(key)) out[key] = WithoutTimings(value);
    }
    return out;
  }
  if (line.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const nlohmann::json& value : line) out.push_back(WithoutTimings(value));
    return out;
  }
  return line;
}

Manifest Manifest::For(const Suite& suite, const Shard& shard) {
  Manifest manifest;
  manifest.suite = suite.name;
  manifest.seed = suite.seed;
  manifest.objects = suite.objects;
  manifest.strategies = suite.strategies;
  manifest.trials_per_group = suite.trials_per_group;
  manifest.only = suite.only;
  manifest.world = std::string(world::WorldKindName(suite.world));
  manifest.belief = suite.adaptive_belief ? "adaptive" : "fixed";
  manifest.aim = std::string(EnumName(suite.aim));
  manifest.contact_motion = std::string(EnumName(suite.contact_motion));
  manifest.nominal_noise_ratio = suite.nominal_noise_ratio;
  manifest.pad_contact = suite.pad_contact_on_face ? "face" : "centre";
  manifest.wrist = suite.wrist_sensing ? "on" : "off";
  manifest.world_options = suite.world_options;
  manifest.estimator_options = suite.estimator_options;
  manifest.planner_options = suite.planner_options;
  manifest.suite_trials = static_cast<int>(suite.trials.size());
  manifest.shard = shard;
  manifest.shard_trials = static_cast<int>(SelectShard(suite, shard).size());
  manifest.config = io::ConfigToJson(BaseTrialConfig(), io::ConfigFields::kResults);
  return manifest;
}

nlohmann::json Manifest::ToJson() const {
  return {{"suite", suite},
          {"seed", seed},
          {"objects", objects},
          {"strategies", strategies},
          {"trials_per_group",
           trials_per_group ? nlohmann::json(*trials_per_group) : nlohmann::json(nullptr)},
          {"only", only},
          {"world", world},
          {"belief", belief},
          {"aim", aim},
          {"contact_motion", contact_motion},
          {"nominal_noise_ratio", nominal_noise_ratio},
          {"pad_contact", pad_contact},
          {"wrist", wrist},
          {"world_options", world_options},
          {"estimator_options", estimator_options},
          {"planner_options", planner_options},
          {"suite_trials", suite_trials},
          {"shard", {{"index", shard.index}, {"count", shard.count}}},
          {"shard_trials", shard_trials},
          {"config", config},
          {"version", {{"tactex", version}, {"results_format", results_format}}}};
}

Manifest Manifest::FromJson(const nlohmann::json& json) {
  Manifest m;
  try {
    m.suite = json.at("suite").get<std::string>();
    m.seed = json.at("seed").get<uint64_t>();
    m.objects = json.at("objects").get<std::vector<std::string>>();
    m.strategies = json.at("strategies").get<std::vector<std::string>>();
    const nlohmann::json& trials = json.at("trials_per_group");
    if (!trials.is_null()) m.trials_per_group = trials.get<int>();
    m.only = json.at("only").get<std::vector<std::string>>();
    // Folders written before the geometric world existed ran in MuJoCo.
    m.world = json.value("world", std::string(world::WorldKindName(world::WorldKind::kMujoco)));
    // Folders written before the adaptive belief existed ran on the fixed grid.
    m.belief = json.value("belief", std::string("fixed"));
    // And aimed at the MAP.
    m.aim = json.value("aim", std::string("map"));
    // And predicted contacts with the bump mixture.
    m.contact_motion = json.value("contact_motion", std::string("bump"));
    // And searched with noise-free nominal observations.
    m.nominal_noise_ratio = json.value("nominal_noise_ratio", 0.0);
    // And read a pad's touch at its centre.
    m.pad_contact = json.value("pad_contact", std::string("centre"));
    // And had no wrist sensor.
    m.wrist = json.value("wrist", std::string("off"));
    // And the worlds' default options.
    m.world_options = json.value("world_options", nlohmann::json::object());
    // And the estimator's and the planner's.
    m.estimator_options = json.value("estimator_options", nlohmann::json::object());
    m.planner_options = json.value("planner_options", nlohmann::json::object());
    m.suite_trials = json.at("suite_trials").get<int>();
    m.shard.index = json.at("shard").at("index").get<int>();
    m.shard.count = json.at("shard").at("count").get<int>();
    m.shard_trials = json.at("shard_trials").get<int>();
    m.config = json.value("config", nlohmann::json());
    m.version = json.at("version").at("tactex").get<std::string>();
    m.results_format = json.at("version").at("results_format").get<int>();
  } catch (const nlohmann::json::exception& e) {
    TACTEX_THROW("manifest.json: " << e.what());
  }
  return m;
}

std::optional<std::string> Manifest::Difference(const Manifest& other) const {
  if (ToJson() == other.ToJson()) return std::nullopt;
  if (Describe(*this) == Describe(other) && config != other.config) {
    if (config.is_null())
      return std::string("it records no trial config (an older tactex wrote it)");
    // The first field that differs, by its JSON pointer ("/filter/explain_sigmas").
    const nlohmann::json patch = nlohmann::json::diff(config, other.config);
    const std::string field = patch.empty() ? "" : patch[0].value("path", "");
    const nlohmann::json::json_pointer pointer(field);
    return "its trials ran with another config (config" + field + " is " +
           (config.contains(pointer) ? config[pointer].dump() : "absent") + " there, " +
           (other.config.contains(pointer) ? other.config[pointer].dump() : "absent") +
           " in this run)";
  }
  return "it was written for " + Describe(*this) + "; this run is " + Describe(other);
}

nlohmann::json OutcomeOf(const nlohmann::json& line) {
  nlohmann::json out = nlohmann::json::object();
  for (const char* key : {"suite", "trial", "version", "outcome", "inside", "feasible", "in_goal",
                          "lifted", "measure", "depth", "ms"}) {
    if (line.contains(key)) out[key] = line[key];
  }
  return out;
}

ResultsContents ReadResults(const fs::path& file, bool outcomes_only) {
  ResultsContents contents;
  std::error_code error;
  if (!fs::exists(file, error)) return contents;
  std::ifstream in(file, std::ios::binary);
  if (!in) TACTEX_THROW(file.string() << ": cannot read the results");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  contents.ends_mid_line = !text.empty() && text.back() != '\n';
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    nlohmann::json json = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    const bool has_id = json.is_object() && json.contains("trial") && json["trial"].is_object() &&
                        json["trial"].contains("id") && json["trial"]["id"].is_string();
    if (!has_id) {
      ++contents.ignored_lines;
      continue;
    }
    contents.lines.push_back(outcomes_only ? OutcomeOf(json) : std::move(json));
  }
  return contents;
}

ResultsContents ResultsFolder::Check(const fs::path& dir, const Manifest& manifest, bool resume) {
  std::error_code error;
  if (!fs::exists(dir, error)) {
    ProbeCreatable(dir);
    return {};
  }
  if (!fs::is_directory(dir, error)) {
    TACTEX_THROW("--out " << dir.string() << " exists and is not a folder");
  }
  ProbeWritable(dir);
  const fs::path manifest_path = dir / kManifestFile;
  if (!fs::exists(manifest_path, error)) {
    if (fs::is_empty(dir, error)) return {};
    TACTEX_THROW("--out " << dir.string()
                          << " is not empty and holds no manifest.json, so it is not a tactex "
                             "results folder; choose another --out");
  }
  std::ifstream in(manifest_path);
  const nlohmann::json json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) {
    TACTEX_THROW(manifest_path.string() << " is not valid JSON; choose another --out");
  }
  const Manifest found = Manifest::FromJson(json);
  if (!resume) {
    TACTEX_THROW("--out " << dir.string() << " already holds results (" << Describe(found)
                          << "); pass --resume to continue it, or choose another --out");
  }
  if (const std::optional<std::string> difference = found.Difference(manifest)) {
    TACTEX_THROW("--out " << dir.string() << " cannot be resumed by this run: " << *difference
                          << "; choose another --out");
  }
  return ReadResults(dir / kResultsFile, /*outcomes_only=*/true);
}

std::unique_ptr<ResultsFolder> ResultsFolder::Open(const fs::path& dir, const Manifest& manifest,
                                                   bool resume) {
  return OpenChecked(dir, manifest, Check(dir, manifest, resume));
}

std::unique_ptr<ResultsFolder> ResultsFolder::OpenChecked(const fs::path& dir,
                                                          const Manifest& manifest,
                                                          ResultsContents existing) {
  std::error_code error;
  if (!fs::exists(dir / kManifestFile, error)) {
    fs::create_directories(dir, error);
    if (error) TACTEX_THROW("--out " << dir.string() << ": cannot create: " << error.message());
    WriteManifest(dir, manifest.ToJson());
  }
  const fs::path results = dir / kResultsFile;
  const int fd = ::open(results.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) TACTEX_THROW(results.string() << ": cannot open for appending: " << Errno());
  // One writer per folder: two runs of the same shard would duplicate trials. The lock dies
  // with the process, so a killed run never leaves the folder locked. A file system without
  // flock (some NFS setups) only loses this guard.
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    ::close(fd);
    TACTEX_THROW("--out " << dir.string()
                          << " is being written by another tactex experiment right now; wait "
                             "for it or choose another --out");
  }
  SyncDirectory(dir);
  return std::unique_ptr<ResultsFolder>(new ResultsFolder(dir, fd, std::move(existing)));
}

ResultsFolder::ResultsFolder(fs::path dir, int fd, ResultsContents existing)
    : dir_(std::move(dir)), fd_(fd), existing_(std::move(existing)) {
  needs_newline_ = existing_.ends_mid_line;
}

ResultsFolder::~ResultsFolder() {
  if (fd_ >= 0) ::close(fd_);
}

void ResultsFolder::Append(const nlohmann::json& line) {
  // dump() escapes control characters, so the text holds no newline of its own.
  std::string text = line.dump();
  text.push_back('\n');
  const std::lock_guard<std::mutex> lock(mutex_);
  // Past a torn line left by a killed run: the fragment stays, alone on its line.
  if (needs_newline_) text.insert(text.begin(), '\n');
  const fs::path path = dir_ / kResultsFile;
  WriteAll(fd_, text, path);
  if (::fsync(fd_) != 0) TACTEX_THROW(path.string() << ": fsync failed: " << Errno());
  needs_newline_ = false;
}

}  // namespace tactex::experiment

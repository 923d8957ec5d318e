#include "tactex/planning/compiled_model.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numeric>
#include <sstream>

#include "tactex/common/config_check.h"
#include "tactex/common/error.h"

namespace tactex::planning {
namespace {

using Clock = std::chrono::steady_clock;

// Bump when the compile's output, the file layout or the key's meaning changes (3: the key
// hashes every result field of the config through its visitor; 4: felt stops; 5: pads' axes).
constexpr uint32_t kFormatVersion = 5;
constexpr char kMagic[8] = {'T', 'A', 'C', 'T', 'X', 'C', 'M', '1'};

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// What the compile simulates with: the config's world, with noise-free readings and swept
// paths as `record_swept_paths` (the nominal observations need none; the no-contact
// clusters' swept-path factor does). The key hashes this, not the config's own fields.
estimation::GeometricSimulatorOptions NominalWorldOptions(const CompiledModelConfig& config,
                                                          bool record_swept_paths) {
  estimation::GeometricSimulatorOptions options = config.world;
  options.record_swept_paths = record_swept_paths;
  options.fingertip_location_noise_m = 0.0;
  options.fingertip_normal_noise_rad = 0.0;
  return options;
}

void HashVector(const Eigen::Vector3d& v, HashArchive* h) {
  for (int i = 0; i < 3; ++i) h->Double(v[i]);
}

void HashPose(const Eigen::Isometry3d& pose, HashArchive* h) {
  for (int i = 0; i < 16; ++i) h->Double(pose.matrix().data()[i]);
}

// ----- The cache file: little-endian binary, read back with bounds checks. -----

class Writer {
 public:
  template <typename T>
  void Put(const T& value) {
    const auto* bytes = reinterpret_cast<const char*>(&value);
    data_.insert(data_.end(), bytes, bytes + sizeof(T));
  }
  void PutString(const std::string& text) {
    Put<uint32_t>(static_cast<uint32_t>(text.size()));
    data_.insert(data_.end(), text.begin(), text.end());
  }
  void PutVector(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) Put<double>(v[i]);
  }
  // Runs of kRuledOut as the marker and a varint length; other bytes as they are.
  void PutTable(const std::vector<uint8_t>& table) {
    std::vector<char> encoded;
    for (size_t i = 0; i < table.size();) {
      if (table[i] != CompiledCluster::kRuledOut) {
        encoded.push_back(static_cast<char>(table[i++]));
        continue;
      }
      size_t run = 0;
      while (i < table.size() && table[i] == CompiledCluster::kRuledOut) ++run, ++i;
      encoded.push_back(static_cast<char>(CompiledCluster::kRuledOut));
      while (run >= 0x80) {
        encoded.push_back(static_cast<char>((run & 0x7f) | 0x80));
        run >>= 7;
      }
      encoded.push_back(static_cast<char>(run));
    }
    Put<uint32_t>(static_cast<uint32_t>(table.size()));
    Put<uint32_t>(static_cast<uint32_t>(encoded.size()));
    data_.insert(data_.end(), encoded.begin(), encoded.end());
  }
  const std::vector<char>& data() const { return data_; }

 private:
  std::vector<char> data_;
};

struct ReadFailure {};

class Reader {
 public:
  explicit Reader(const std::vector<char>& data) : data_(data) {}
  template <typename T>
  T Get() {
    if (offset_ + sizeof(T) > data_.size()) throw ReadFailure{};
    T value;
    std::memcpy(&value, data_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  std::string GetString() {
    const uint32_t size = Get<uint32_t>();
    if (offset_ + size > data_.size()) throw ReadFailure{};
    std::string text(data_.data() + offset_, size);
    offset_ += size;
    return text;
  }
  Eigen::Vector3d GetVector() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = Get<double>();
    return v;
  }
  std::vector<uint8_t> GetTable() {
    const uint32_t size = Get<uint32_t>();
    const uint32_t encoded = Get<uint32_t>();
    if (offset_ + encoded > data_.size()) throw ReadFailure{};
    std::vector<uint8_t> table;
    table.reserve(size);
    const size_t end = offset_ + encoded;
    while (offset_ < end) {
      const auto byte = static_cast<uint8_t>(data_[offset_++]);
      if (byte != CompiledCluster::kRuledOut) {
        table.push_back(byte);
        continue;
      }
      size_t run = 0;
      int shift = 0;
      while (true) {
        if (offset_ >= end || shift > 35) throw ReadFailure{};
        const auto part = static_cast<uint8_t>(data_[offset_++]);
        run |= static_cast<size_t>(part & 0x7f) << shift;
        shift += 7;
        if (!(part & 0x80)) break;
      }
      if (table.size() + run > size) throw ReadFailure{};
      table.insert(table.end(), run, CompiledCluster::kRuledOut);
    }
    if (table.size() != size) throw ReadFailure{};
    return table;
  }
  bool done() const { return offset_ == data_.size(); }

 private:
  const std::vector<char>& data_;
  size_t offset_ = 0;
};

std::vector<char> Serialize(const CompiledModel& model) {
  Writer w;
  for (char c : kMagic) w.Put<char>(c);
  w.Put<uint32_t>(kFormatVersion);
  w.Put<uint64_t>(model.key);
  w.PutString(model.object);
  const belief::PoseGrid& grid = model.relative_grid;
  w.Put<double>(grid.centre().x_m);
  w.Put<double>(grid.centre().y_m);
  w.Put<double>(grid.centre().theta_rad);
  for (int a = 0; a < 3; ++a) w.Put<int32_t>(grid.counts()[a]);
  for (int a = 0; a < 3; ++a) w.Put<double>(grid.half_span(static_cast<belief::Axis>(a)));
  w.Put<uint32_t>(static_cast<uint32_t>(model.wrts.size()));
  for (const CompiledWrt& wrt : model.wrts) {
    w.PutString(wrt.name);
    w.Put<int32_t>(static_cast<int32_t>(wrt.kind));
    w.Put<int32_t>(wrt.num_structures);
    w.Put<int32_t>(wrt.num_kept);
    for (double m : wrt.kept_mass) w.Put<double>(m);
    w.Put<double>(wrt.nominal_ms);
    w.Put<double>(wrt.clustering_ms);
    w.Put<double>(wrt.likelihood_ms);
    w.Put<uint32_t>(static_cast<uint32_t>(wrt.assignment.size()));
    for (int32_t a : wrt.assignment) w.Put<int32_t>(a);
    w.Put<uint32_t>(static_cast<uint32_t>(wrt.clusters.size()));
    for (const CompiledCluster& cluster : wrt.clusters) {
      const ObservationCluster& s = cluster.stats;
      w.Put<int32_t>(s.representative);
      w.Put<int32_t>(s.num_members);
      w.Put<int32_t>(s.structure);
      w.Put<double>(s.weight);
      for (double p : s.probabilities) w.Put<double>(p);
      w.Put<uint8_t>(s.kept ? 1 : 0);
      w.Put<double>(cluster.representative_pose.x_m);
      w.Put<double>(cluster.representative_pose.y_m);
      w.Put<double>(cluster.representative_pose.theta_rad);
      w.Put<uint32_t>(static_cast<uint32_t>(cluster.representative.contacts.size()));
      for (const NominalContact& c : cluster.representative.contacts) {
        w.Put<int32_t>(c.motion);
        w.Put<int32_t>(c.sensor);
        w.PutVector(c.location);
        w.PutVector(c.normal);
        w.Put<uint8_t>(c.normal_measured ? 1 : 0);
        w.PutVector(c.pad_axis);
      }
      const std::optional<model::HandConfiguration>& felt = cluster.representative.felt_stop;
      w.Put<uint8_t>(felt.has_value() ? 1 : 0);
      if (felt.has_value()) {
        for (int i = 0; i < 16; ++i) w.Put<double>(felt->hand_in_world.matrix().data()[i]);
        w.Put<double>(felt->spread_rad);
        for (double flex : felt->flex_rad) w.Put<double>(flex);
      }
      w.Put<uint8_t>(cluster.log_likelihood_steps.empty() ? 0 : 1);
      if (!cluster.log_likelihood_steps.empty()) w.PutTable(cluster.log_likelihood_steps);
    }
  }
  return w.data();
}

CompiledModel Deserialize(const std::vector<char>& data, uint64_t key) {
  Reader r(data);
  for (char c : kMagic) {
    if (r.Get<char>() != c) throw ReadFailure{};
  }
  if (r.Get<uint32_t>() != kFormatVersion) throw ReadFailure{};
  CompiledModel model;
  model.key = r.Get<uint64_t>();
  if (model.key != key) throw ReadFailure{};
  model.object = r.GetString();
  geometry::TablePose centre;
  centre.x_m = r.Get<double>();
  centre.y_m = r.Get<double>();
  centre.theta_rad = r.Get<double>();
  std::array<int, 3> counts{};
  for (int a = 0; a < 3; ++a) counts[a] = r.Get<int32_t>();
  std::array<double, 3> half_spans{};
  for (int a = 0; a < 3; ++a) half_spans[a] = r.Get<double>();
  try {
    model.relative_grid = belief::PoseGrid(centre, counts, half_spans);
  } catch (const Error&) {
    throw ReadFailure{};
  }
  const int cells = model.relative_grid.num_cells();
  const uint32_t num_wrts = r.Get<uint32_t>();
  if (num_wrts > 1000) throw ReadFailure{};
  for (uint32_t i = 0; i < num_wrts; ++i) {
    CompiledWrt wrt;
    wrt.name = r.GetString();
    wrt.kind = static_cast<model::WrtKind>(r.Get<int32_t>());
    wrt.num_structures = r.Get<int32_t>();
    wrt.num_kept = r.Get<int32_t>();
    for (double& m : wrt.kept_mass) m = r.Get<double>();
    wrt.nominal_ms = r.Get<double>();
    wrt.clustering_ms = r.Get<double>();
    wrt.likelihood_ms = r.Get<double>();
    const uint32_t n = r.Get<uint32_t>();
    if (static_cast<int>(n) != cells) throw ReadFailure{};
    wrt.assignment.resize(n);
    for (int32_t& a : wrt.assignment) a = r.Get<int32_t>();
    const uint32_t num_clusters = r.Get<uint32_t>();
    if (num_clusters > n) throw ReadFailure{};
    for (int32_t a : wrt.assignment) {
      if (a < 0 || a >= static_cast<int32_t>(num_clusters)) throw ReadFailure{};
    }
    wrt.clusters.resize(num_clusters);
    for (CompiledCluster& cluster : wrt.clusters) {
      ObservationCluster& s = cluster.stats;
      s.representative = r.Get<int32_t>();
      s.num_members = r.Get<int32_t>();
      s.structure = r.Get<int32_t>();
      s.weight = r.Get<double>();
      for (double& p : s.probabilities) p = r.Get<double>();
      s.kept = r.Get<uint8_t>() != 0;
      cluster.representative_pose.x_m = r.Get<double>();
      cluster.representative_pose.y_m = r.Get<double>();
      cluster.representative_pose.theta_rad = r.Get<double>();
      const uint32_t contacts = r.Get<uint32_t>();
      if (contacts > 64) throw ReadFailure{};
      for (uint32_t c = 0; c < contacts; ++c) {
        NominalContact contact;
        contact.motion = r.Get<int32_t>();
        contact.sensor = r.Get<int32_t>();
        contact.location = r.GetVector();
        contact.normal = r.GetVector();
        contact.normal_measured = r.Get<uint8_t>() != 0;
        contact.pad_axis = r.GetVector();
        if (contact.motion < 0 || contact.motion >= estimation::kNumMotions) throw ReadFailure{};
        cluster.representative.contacts.push_back(contact);
      }
      if (r.Get<uint8_t>() != 0) {
        model::HandConfiguration felt;
        for (int i = 0; i < 16; ++i) felt.hand_in_world.matrix().data()[i] = r.Get<double>();
        felt.spread_rad = r.Get<double>();
        for (double& flex : felt.flex_rad) flex = r.Get<double>();
        if (!felt.hand_in_world.matrix().allFinite()) throw ReadFailure{};
        cluster.representative.felt_stop = felt;
      }
      if (r.Get<uint8_t>() != 0) {
        cluster.log_likelihood_steps = r.GetTable();
        if (static_cast<int>(cluster.log_likelihood_steps.size()) != cells) throw ReadFailure{};
      }
      if (s.kept != !cluster.log_likelihood_steps.empty()) throw ReadFailure{};
    }
    model.wrts.push_back(std::move(wrt));
  }
  if (!r.done()) throw ReadFailure{};
  return model;
}

}  // namespace

bool CompiledModelConfig::IsValid(std::string* error) const {
  for (int a = 0; a < 3; ++a) {
    if (!CheckPositive(prior_sigma[a], "prior_sigma[" + std::to_string(a) + "]", error)) {
      return false;
    }
  }
  return CheckNested(belief, "belief", error) && CheckNested(reduction, "reduction", error) &&
         CheckNested(observation, "observation", error) &&
         CheckPositive(likelihood_step_nats, "likelihood_step_nats", error) &&
         CheckAtLeast(num_threads, 1, "num_threads", error);
}

const CompiledWrt& CompiledModel::Find(const std::string& wrt_name) const {
  std::ostringstream names;
  for (const CompiledWrt& wrt : wrts) {
    if (wrt.name == wrt_name) return wrt;
    names << (names.tellp() > 0 ? ", " : "") << wrt.name;
  }
  TACTEX_THROW("the compiled model of '" << object << "' has no WRT '" << wrt_name
                                         << "'; compiled: " << names.str());
}

size_t CompiledModel::memory_bytes() const {
  size_t bytes = sizeof(*this);
  for (const CompiledWrt& wrt : wrts) {
    bytes += wrt.assignment.capacity() * sizeof(int32_t);
    for (const CompiledCluster& cluster : wrt.clusters) {
      bytes += sizeof(cluster) + cluster.log_likelihood_steps.capacity() +
               cluster.representative.contacts.capacity() * sizeof(NominalContact);
    }
  }
  return bytes;
}

uint64_t CompiledModelKey(const model::HandModel& hand, const model::ObjectModel& object,
                          const geometry::SignedDistanceField& sdf,
                          const CompiledModelConfig& config) {
  HashArchive h;
  h.Int(kFormatVersion);
  h.String(object.name);
  h.Int(static_cast<int64_t>(geometry::SignedDistanceField::CacheKey(object.mesh, {})));
  HashVector(object.center_of_mass, &h);
  h.Int(object.symmetric);
  // The SDF the nominal observations and likelihoods were computed with, node by node.
  HashVector(sdf.origin(), &h);
  for (int i = 0; i < 3; ++i) h.Int(sdf.dims()[i]);
  h.Double(sdf.resolution_m());
  for (int k = 0; k < sdf.dims().z(); ++k) {
    for (int j = 0; j < sdf.dims().y(); ++j) {
      for (int i = 0; i < sdf.dims().x(); ++i) {
        const float value = sdf.node(i, j, k);
        h.Bytes(&value, sizeof(value));
      }
    }
  }
  for (const model::Wrt& wrt : object.wrts) {
    h.String(wrt.name);
    h.Int(static_cast<int>(wrt.kind));
    h.Double(wrt.spread_rad);
    h.Double(wrt.preshape_flex_rad);
    h.Int(wrt.close_fingers ? 1 : 0);
    h.Double(wrt.reorient_rad);
    h.Double(wrt.reorient_lift_m);
    for (const Eigen::Isometry3d& waypoint : wrt.waypoints) HashPose(waypoint, &h);
  }
  for (const model::SurfaceSample& sample : hand.surface_samples()) {
    h.Int(sample.link);
    HashVector(sample.point_in_link, &h);
    HashVector(sample.normal_in_link, &h);
    h.Int(sample.sensor);
  }
  for (const model::SensorInfo& sensor : hand.sensors()) {
    h.String(sensor.name);
    h.Int(static_cast<int>(sensor.kind));
    h.Int(sensor.link);
    HashPose(sensor.site_in_link, &h);
  }
  for (double flex : {0.0, 0.7, 1.4, 2.1}) {
    model::HandConfiguration probe;
    probe.spread_rad = 0.5 * flex;
    probe.flex_rad = {flex, 0.5 * flex, 0.25 * flex};
    for (const Eigen::Isometry3d& pose : hand.LinkPoses(probe)) HashPose(pose, &h);
  }
  // Every result field of the config, through its visitor (thread counts are left out); the
  // world as the compile simulates with it.
  CompiledModelConfig compiled = config;
  compiled.world = NominalWorldOptions(config, /*record_swept_paths=*/false);
  h.Accept(compiled);
  return h.value();
}

CompiledModel CompileModel(const model::HandModel& hand, const model::ObjectModel& object,
                           const geometry::SignedDistanceField& sdf,
                           const CompiledModelConfig& config, ExecutionContext* context) {
  if (context == nullptr) {
    ExecutionContext own;
    return CompileModel(hand, object, sdf, config, &own);
  }
  const auto start = Clock::now();
  ThrowIfInvalid(config, "CompiledModelConfig");
  CompiledModel model;
  model.object = object.name;
  model.config = config;
  model.key = CompiledModelKey(hand, object, sdf, config);
  const belief::PoseGrid grid =
      belief::PoseGrid::ForPrior({0.0, 0.0, 0.0}, config.prior_sigma[0], config.prior_sigma[1],
                                 config.prior_sigma[2], config.belief);
  model.relative_grid = RelativeGridFor(grid);
  const belief::PoseGrid& relative = model.relative_grid;

  const estimation::GeometricSimulator simulator(
      hand, object, sdf, NominalWorldOptions(config, /*record_swept_paths=*/false));
  const estimation::GeometricSimulator path_simulator(
      hand, object, sdf, NominalWorldOptions(config, /*record_swept_paths=*/true));
  const std::array<double, 3> cells = {grid.cell_size(belief::Axis::kX),
                                       grid.cell_size(belief::Axis::kY),
                                       grid.cell_size(belief::Axis::kTheta)};
  const std::array<std::vector<double>, 3> beliefs =
      SubsamplingBeliefs(relative, config.prior_sigma, cells, config.reduction);
  estimation::ObservationModelConfig observation_config = config.observation;
  observation_config.num_threads = config.num_threads;
  const estimation::ObservationModel observation_model(hand, object, sdf, *context,
                                                       observation_config);
  std::vector<int> all_cells(relative.num_cells());
  std::iota(all_cells.begin(), all_cells.end(), 0);
  const geometry::TablePose identity{0.0, 0.0, 0.0};

  for (const model::Wrt& wrt : object.wrts) {
    CompiledWrt compiled;
    compiled.name = wrt.name;
    compiled.kind = wrt.kind;
    const NominalTable table =
        ComputeNominalTable(simulator, wrt, relative, *context, config.num_threads);
    compiled.nominal_ms = table.compute_ms;

    auto phase = Clock::now();
    ClusterSet set = ClusterObservations(table.observations, beliefs[0], config.reduction);
    SubsampleClusters(beliefs, config.reduction.prune_probability, &set);
    compiled.assignment.assign(set.assignment.begin(), set.assignment.end());
    compiled.num_structures = static_cast<int>(set.structures.size());
    compiled.num_kept = set.num_kept();
    compiled.clustering_ms = MillisecondsSince(phase);

    phase = Clock::now();
    for (const ObservationCluster& stats : set.clusters) {
      CompiledCluster cluster;
      cluster.stats = stats;
      cluster.representative = table.observations[stats.representative];
      cluster.representative_pose = relative.CanonicalPose(stats.representative);
      if (stats.kept) {
        for (int b = 0; b < 3; ++b) compiled.kept_mass[b] += stats.probabilities[b];
        estimation::Observation observation = ToObservation(cluster.representative, identity);
        if (config.no_contact_swept_path && cluster.representative.contacts.empty() &&
            !cluster.representative.felt_stop.has_value()) {
          observation = path_simulator.Simulate(path_simulator.Prepare(wrt), identity,
                                                cluster.representative_pose);
          TACTEX_CHECK(observation.num_contacts() == 0);
        }
        const estimation::ObservationLikelihood likelihood =
            observation_model.Evaluate(relative, all_cells, observation);
        const std::vector<double> total = likelihood.Total();
        const double best = *std::max_element(total.begin(), total.end());
        cluster.log_likelihood_steps.resize(total.size());
        for (size_t r = 0; r < total.size(); ++r) {
          const double steps = std::round((best - total[r]) / config.likelihood_step_nats);
          cluster.log_likelihood_steps[r] = steps < CompiledCluster::kRuledOut
                                                ? static_cast<uint8_t>(steps)
                                                : CompiledCluster::kRuledOut;
        }
      }
      compiled.clusters.push_back(std::move(cluster));
    }
    compiled.likelihood_ms = MillisecondsSince(phase);
    model.wrts.push_back(std::move(compiled));
  }
  model.compile_ms = MillisecondsSince(start);
  return model;
}

std::filesystem::path CompiledModelPath(const std::filesystem::path& cache_dir,
                                        const std::string& object, uint64_t key) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(key));
  return cache_dir / ("planning-" + object + "-" + hex + ".bin");
}

CompiledModel LoadOrCompileModel(const model::HandModel& hand, const model::ObjectModel& object,
                                 const geometry::SignedDistanceField& sdf,
                                 const CompiledModelConfig& config,
                                 const std::filesystem::path& cache_dir,
                                 ExecutionContext* context) {
  if (cache_dir.empty()) TACTEX_THROW("LoadOrCompileModel: the cache folder must not be empty");
  ThrowIfInvalid(config, "CompiledModelConfig");
  const auto start = Clock::now();
  const uint64_t key = CompiledModelKey(hand, object, sdf, config);
  const std::filesystem::path path = CompiledModelPath(cache_dir, object.name, key);
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::vector<char> data((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      try {
        CompiledModel model = Deserialize(data, key);
        if (model.object == object.name && model.wrts.size() == object.wrts.size()) {
          model.config = config;
          model.loaded_from_cache = true;
          model.file_bytes = data.size();
          model.load_ms = MillisecondsSince(start);
          return model;
        }
      } catch (const ReadFailure&) {
        // Corrupt or foreign: recompiled below, and the file replaced.
      }
    }
  }
  CompiledModel model = CompileModel(hand, object, sdf, config, context);
  const std::vector<char> data = Serialize(model);
  std::error_code ec;
  std::filesystem::create_directories(cache_dir, ec);
  const std::filesystem::path temporary =
      path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (out) out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out) {
      std::filesystem::remove(temporary, ec);
      return model;
    }
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
  } else {
    model.file_bytes = data.size();
  }
  return model;
}

}  // namespace tactex::planning

#include "view_command.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "tactex/common/error.h"
#include "viewer_assets.h"

namespace tactex::cli {
namespace {

using nlohmann::json;

// The first characters of a value, for a message.
std::string Shown(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

// Checks the pieces of an episode JSON, naming each by its key path ("view.steps[2].belief").
class EpisodeChecker {
  static constexpr double kHuge = 1e300;

 public:
  explicit EpisodeChecker(std::string what) : what_(std::move(what)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& expected,
                         const std::string& got) const {
    TACTEX_THROW(what_ << ": " << path << " must be " << expected << ", got " << got);
  }
  void Require(bool ok, const std::string& path, const std::string& expected,
               const json& got) const {
    if (!ok) Fail(path, expected, Shown(got));
  }

  // The member `key` of the object at `path`.
  const json& Field(const json& parent, const std::string& path, const std::string& key) const {
    Require(parent.is_object(), path.empty() ? "the episode" : path, "a JSON object", parent);
    const std::string field = path.empty() ? key : path + "." + key;
    if (!parent.contains(key)) Fail(field, "present", "nothing");
    return parent.at(key);
  }
  double Number(const json& parent, const std::string& path, const std::string& key) const {
    const json& value = Field(parent, path, key);
    Require(value.is_number(), Join(path, key), "a number", value);
    return value.get<double>();
  }
  void String(const json& parent, const std::string& path, const std::string& key) const {
    const json& value = Field(parent, path, key);
    Require(value.is_string(), Join(path, key), "a string", value);
  }
  void Bool(const json& parent, const std::string& path, const std::string& key) const {
    const json& value = Field(parent, path, key);
    Require(value.is_boolean(), Join(path, key), "true or false", value);
  }
  void Pose(const json& parent, const std::string& path, const std::string& key) const {
    const json& pose = Field(parent, path, key);
    for (const char* axis : {"x", "y", "theta_deg"}) Number(pose, Join(path, key), axis);
  }
  // An array at `path`, of `size` elements unless size < 0.
  const json& Array(const json& parent, const std::string& path, const std::string& key,
                    long size = -1) const {
    const json& value = Field(parent, path, key);
    const std::string field = Join(path, key);
    Require(value.is_array(), field, "an array", value);
    if (size >= 0 && static_cast<long>(value.size()) != size) {
      Fail(field, "an array of " + std::to_string(size) + " values",
           std::to_string(value.size()) + " values");
    }
    return value;
  }
  // An array of `size` numbers (any length unless size >= 0), each in [low, high].
  void Numbers(const json& parent, const std::string& path, const std::string& key, long size,
               double low = -kHuge, double high = kHuge) const {
    NumbersIn(Field(parent, path, key), Join(path, key), size, low, high);
  }
  void NumbersIn(const json& values, const std::string& path, long size, double low = -kHuge,
                 double high = kHuge) const {
    Require(values.is_array(), path, "an array", values);
    if (size >= 0 && static_cast<long>(values.size()) != size) {
      Fail(path, "an array of " + std::to_string(size) + " numbers",
           std::to_string(values.size()) + " values");
    }
    for (size_t i = 0; i < values.size(); ++i) {
      const json& v = values[i];
      Require(v.is_number() && v.get<double>() >= low && v.get<double>() <= high, Index(path, i),
              Range(low, high), v);
    }
  }
  // A whole number in [low, high].
  long Integer(const json& parent, const std::string& path, const std::string& key, long low,
               long high) const {
    return IntegerIn(Field(parent, path, key), Join(path, key), low, high);
  }
  long IntegerIn(const json& value, const std::string& path, long low, long high) const {
    Require(value.is_number_integer() && value.get<long>() >= low && value.get<long>() <= high,
            path, "a whole number from " + std::to_string(low) + " to " + std::to_string(high),
            value);
    return value.get<long>();
  }
  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string Index(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

 private:
  static std::string Range(double low, double high) {
    std::ostringstream text;
    if (low == -kHuge && high == kHuge) {
      text << "a number";
    } else if (high == kHuge) {
      text << "a number >= " << low;
    } else {
      text << "a number in [" << low << ", " << high << "]";
    }
    return text.str();
  }
  std::string what_;
};

void CheckBelief(const EpisodeChecker& c, const json& parent, const std::string& path,
                 const std::string& key) {
  const json& belief = c.Field(parent, path, key);
  const std::string at = EpisodeChecker::Join(path, key);
  const json& grid = c.Field(belief, at, "grid");
  const std::string grid_at = at + ".grid";
  c.Pose(grid, grid_at, "centre");
  const json& counts = c.Array(grid, grid_at, "counts", 3);
  long cells_of_axis[3];
  for (int a = 0; a < 3; ++a) {
    cells_of_axis[a] =
        c.IntegerIn(counts[a], EpisodeChecker::Index(grid_at + ".counts", a), 1, 1 << 26);
  }
  c.Numbers(grid, grid_at, "cells", 3, 1e-12);
  c.Pose(belief, at, "aim");
  c.Number(belief, at, "risk");
  c.Number(belief, at, "entropy");
  c.Numbers(belief, at, "xy", cells_of_axis[0] * cells_of_axis[1], 0.0, 1.0);
  c.Numbers(belief, at, "theta", cells_of_axis[2], 0.0, 1.0);
}

void CheckMotion(const EpisodeChecker& c, const json& motion, const std::string& at,
                 size_t num_links, size_t num_sensors) {
  c.String(motion, at, "motion");
  const json& links = c.Array(motion, at, "stop_links", static_cast<long>(num_links));
  for (size_t l = 0; l < links.size(); ++l) {
    c.NumbersIn(links[l], EpisodeChecker::Index(at + ".stop_links", l), 7);
  }
  const json& path = c.Array(motion, at, "path");
  for (size_t p = 0; p < path.size(); ++p) {
    c.NumbersIn(path[p], EpisodeChecker::Index(at + ".path", p), 3);
  }
  const json& contacts = c.Array(motion, at, "contacts");
  for (size_t k = 0; k < contacts.size(); ++k) {
    const std::string contact_at = EpisodeChecker::Index(at + ".contacts", k);
    c.Integer(contacts[k], contact_at, "sensor", 0, static_cast<long>(num_sensors) - 1);
    c.Numbers(contacts[k], contact_at, "location", 3);
    c.Numbers(contacts[k], contact_at, "normal", 3);
  }
  c.Bool(motion, at, "felt");
}

void CheckHand(const EpisodeChecker& c, const json& view, size_t* num_links, size_t* num_sensors) {
  const json& hand = c.Field(view, "view", "hand");
  const json& links = c.Array(hand, "view.hand", "links");
  c.Require(!links.empty(), "view.hand.links", "a non-empty array", links);
  *num_links = links.size();
  const json& geoms = c.Array(hand, "view.hand", "geoms");
  for (size_t g = 0; g < geoms.size(); ++g) {
    const std::string at = EpisodeChecker::Index("view.hand.geoms", g);
    c.Integer(geoms[g], at, "link", 0, static_cast<long>(*num_links) - 1);
    const json& shape = c.Field(geoms[g], at, "shape");
    c.Require(shape == "box" || shape == "sphere" || shape == "cylinder" || shape == "capsule",
              at + ".shape", "box, sphere, cylinder or capsule", shape);
    c.Numbers(geoms[g], at, "size", 3, 0.0);
    c.Numbers(geoms[g], at, "pose", 7);
    c.Numbers(geoms[g], at, "rgba", 4, 0.0, 1.0);
  }
  const json& sensors = c.Array(hand, "view.hand", "sensors");
  for (size_t s = 0; s < sensors.size(); ++s) {
    c.String(sensors[s], EpisodeChecker::Index("view.hand.sensors", s), "name");
  }
  *num_sensors = sensors.size();
}

void CheckObjectMesh(const EpisodeChecker& c, const json& view) {
  const json& mesh = c.Field(view, "view", "object_mesh");
  const json& vertices = c.Array(mesh, "view.object_mesh", "vertices");
  c.Require(!vertices.empty() && vertices.size() % 3 == 0, "view.object_mesh.vertices",
            "a non-empty array of x, y, z triples", json(vertices.size()));
  c.Numbers(mesh, "view.object_mesh", "vertices", -1);
  const json& triangles = c.Array(mesh, "view.object_mesh", "triangles");
  c.Require(!triangles.empty() && triangles.size() % 3 == 0, "view.object_mesh.triangles",
            "a non-empty array of vertex index triples", json(triangles.size()));
  for (size_t i = 0; i < triangles.size(); ++i) {
    c.IntegerIn(triangles[i], EpisodeChecker::Index("view.object_mesh.triangles", i), 0,
                static_cast<long>(vertices.size() / 3) - 1);
  }
}

void CheckSteps(const EpisodeChecker& c, const json& episode) {
  const json& steps = c.Array(episode, "", "steps");
  for (size_t i = 0; i < steps.size(); ++i) {
    const std::string at = EpisodeChecker::Index("steps", i);
    c.String(steps[i], at, "wrt");
    c.Pose(steps[i], at, "at");
    c.Bool(steps[i], at, "final_grasp");
    c.Bool(steps[i], at, "feasible");
    c.Number(steps[i], at, "num_contacts");
    c.Bool(steps[i], at, "felt");
    c.Pose(steps[i], at, "object_after");
    c.Pose(steps[i], at, "map");
    c.String(steps[i], at, "reason");
    const json& predicted = c.Field(steps[i], at, "predicted_risk");
    c.Require(predicted.is_null() || predicted.is_number(), at + ".predicted_risk",
              "a number or null", predicted);
  }
}

void CheckSummary(const EpisodeChecker& c, const json& episode) {
  for (const char* key : {"object", "strategy", "world"}) c.String(episode, "", key);
  const json& depth = c.Field(episode, "", "depth");
  c.Require(depth.is_null() || depth.is_number(), "depth", "a number or null", depth);
  c.Number(episode, "", "seed");
  c.Number(episode, "", "target_success");
  c.Pose(episode, "", "true_pose");
  const json& prior = c.Field(episode, "", "prior");
  c.Pose(prior, "prior", "mean");
  const json& sigma = c.Field(prior, "prior", "sigma");
  for (const char* axis : {"x", "y", "theta_deg"}) c.Number(sigma, "prior.sigma", axis);
  const json& outcome = c.Field(episode, "", "outcome");
  for (const char* key : {"in_goal", "lifted", "success"}) c.Bool(outcome, "outcome", key);
  c.Number(outcome, "outcome", "actions");
}

constexpr std::string_view kCssMarker = "/*@TACTEX_CSS@*/";
constexpr std::string_view kScriptsMarker = "<!--@TACTEX_SCRIPTS@-->";

// three.js's licence (the MIT licence, as Debian's libjs-three gives it), which must travel
// with every copy.
constexpr std::string_view kThreeLicence =
    "<!-- three.js r111 and its OrbitControls (Debian's libjs-three): Copyright (c) 2010-2019 "
    "three.js authors.\n"
    "Permission is hereby granted, free of charge, to any person obtaining a copy of this "
    "software and associated documentation files (the \"Software\"), to deal in the Software "
    "without restriction, including without limitation the rights to use, copy, modify, merge, "
    "publish, distribute, sublicense, and/or sell copies of the Software, and to permit persons "
    "to whom the Software is furnished to do so, subject to the following conditions:\n"
    "The above copyright notice and this permission notice shall be included in all copies or "
    "substantial portions of the Software.\n"
    "THE SOFTWARE IS PROVIDED \"AS IS\", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR IMPLIED, "
    "INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY, FITNESS FOR A PARTICULAR "
    "PURPOSE AND NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS BE LIABLE "
    "FOR ANY CLAIM, DAMAGES OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR "
    "OTHERWISE, ARISING FROM, OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER "
    "DEALINGS IN THE SOFTWARE. -->\n";

// A script element holding `code`, which must not end the element early.
std::string ScriptElement(std::string_view code) {
  TACTEX_CHECK(code.find("</script") == std::string_view::npos);
  std::string element = "<script>\n";
  element.append(code);
  element += "\n</script>\n";
  return element;
}

// The episode as JSON that a script element can hold: '<', '>' and '&' (only ever inside
// strings) as \u escapes, so that no "</script>" in a name or reason ends the element.
std::string EmbeddableJson(const json& episode) {
  const std::string text = episode.dump();
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    if (ch == '<') {
      out += "\\u003c";
    } else if (ch == '>') {
      out += "\\u003e";
    } else if (ch == '&') {
      out += "\\u0026";
    } else {
      out += ch;
    }
  }
  return out;
}

void ReplaceOnce(std::string* text, std::string_view marker, const std::string& replacement) {
  const size_t at = text->find(marker);
  TACTEX_CHECK(at != std::string::npos);
  text->replace(at, marker.size(), replacement);
}

}  // namespace

nlohmann::json ReadEpisodeJson(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    TACTEX_THROW(path.string() << ": no such episode file (write one with tactex episode "
                                  "--record-view --json FILE)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) TACTEX_THROW(path.string() << ": cannot read the episode file");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    // "[json.exception.parse_error.101] parse error at line 1, column 2: ..." without its tag.
    std::string message = e.what();
    const size_t tag_end = message.find("] ");
    if (tag_end != std::string::npos) message = message.substr(tag_end + 2);
    TACTEX_THROW(path.string() << ": not valid JSON: " << message);
  }
}

void CheckViewableEpisode(const nlohmann::json& episode, const std::string& what) {
  const EpisodeChecker c(what);
  c.Require(episode.is_object(), "the episode", "a JSON object (tactex episode --json)", episode);
  if (!episode.contains("view")) {
    TACTEX_THROW(what << ": the episode has no \"view\" record; write it with tactex episode "
                         "--record-view --json FILE");
  }
  CheckSummary(c, episode);
  CheckSteps(c, episode);
  const json& view = c.Field(episode, "", "view");
  const json& object = c.Field(view, "view", "object");
  const json& goal = c.Field(object, "view.object", "goal");
  const json& tolerance = c.Field(goal, "view.object.goal", "tolerance");
  c.Number(tolerance, "view.object.goal.tolerance", "x");
  c.Number(tolerance, "view.object.goal.tolerance", "y");
  CheckObjectMesh(c, view);
  size_t num_links = 0;
  size_t num_sensors = 0;
  CheckHand(c, view, &num_links, &num_sensors);
  CheckBelief(c, view, "view", "prior");
  const json& view_steps =
      c.Array(view, "view", "steps", static_cast<long>(episode.at("steps").size()));
  for (size_t i = 0; i < view_steps.size(); ++i) {
    const std::string at = EpisodeChecker::Index("view.steps", i);
    const json& motions = c.Array(view_steps[i], at, "motions");
    c.Require(motions.empty() || motions.size() == 4, at + ".motions",
              "the four motions, or none for an infeasible action", json(motions.size()));
    for (size_t m = 0; m < motions.size(); ++m) {
      CheckMotion(c, motions[m], EpisodeChecker::Index(at + ".motions", m), num_links, num_sensors);
    }
    CheckBelief(c, view_steps[i], at, "belief");
  }
}

std::string ViewerHtml(const nlohmann::json& episode) {
  std::string page(viewer_assets::kViewerHtml);
  ReplaceOnce(&page, kCssMarker, std::string(viewer_assets::kViewerCss));
  std::string scripts(kThreeLicence);
  scripts += ScriptElement(viewer_assets::kThreeJs);
  scripts += ScriptElement(viewer_assets::kOrbitControlsJs);
  scripts += "<script id=\"episode\" type=\"application/json\">";
  scripts += EmbeddableJson(episode);
  scripts += "</script>\n";
  scripts += ScriptElement(viewer_assets::kViewerJs);
  ReplaceOnce(&page, kScriptsMarker, scripts);
  return page;
}

int RunView(const ViewOptions& options) {
  const json episode = ReadEpisodeJson(options.episode);
  CheckViewableEpisode(episode, options.episode.string());
  const std::filesystem::path out =
      options.out ? *options.out
                  : std::filesystem::path(options.episode).replace_extension(".html");
  const std::string page = ViewerHtml(episode);
  {
    std::ofstream file(out, std::ios::binary | std::ios::trunc);
    file << page;
    file.flush();
    if (!file) TACTEX_THROW(out.string() << ": cannot write the HTML file");
  }
  std::printf("wrote %s: %s, %zu steps, %.1f MB; open it in a browser (it fetches nothing)\n",
              out.string().c_str(), episode.at("object").get<std::string>().c_str(),
              episode.at("steps").size(), static_cast<double>(page.size()) / 1e6);
  return 0;
}

}  // namespace tactex::cli

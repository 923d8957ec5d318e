#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "tactex/common/error.h"
#include "tactex/common/serialize.h"

/// The JSON of config structs, derived from their field visitor (tactex/common/serialize.h):
/// one key per field, as the field is spelled (units in the name, SI), nested structs as
/// objects, enums by name, std::array and Eigen vectors as lists.
namespace tactex::io {

/// Which fields a config's JSON holds.
enum class ConfigFields {
  kAll,      ///< Every field: a complete config that reads back as it was.
  kResults,  ///< Only the fields that can change results (no thread counts): what result
             ///< files record, so that they do not differ with the job count.
};

/// Writes the visited fields into a JSON object.
class JsonWriteArchive {
 public:
  explicit JsonWriteArchive(ConfigFields fields = ConfigFields::kAll) : fields_(fields) {}

  template <typename T>
  void Accept(const T& config) {
    VisitFields(this, const_cast<T&>(config));
  }

  template <typename T>
  void Visit(const NameValue<T>& field) {
    if (fields_ == ConfigFields::kResults && field.role == FieldRole::kPerformance) return;
    json_[field.name] = ToJson(*field.value);
  }

  const nlohmann::json& json() const { return json_; }

 private:
  template <typename T>
  nlohmann::json ToJson(const T& value) const {
    if constexpr (std::is_enum_v<T>) {
      static_assert(NamedEnum<T>, "a config enum needs an EnumNames specialization");
      return std::string(EnumName(value));
    } else if constexpr (ScalarField<T>) {
      return value;
    } else if constexpr (StdArray<T> || FixedVector<T>) {
      nlohmann::json list = nlohmann::json::array();
      for (int i = 0; i < static_cast<int>(value.size()); ++i) list.push_back(ToJson(value[i]));
      return list;
    } else {
      JsonWriteArchive nested(fields_);
      nested.Accept(value);
      return nested.json_;
    }
  }

  ConfigFields fields_;
  nlohmann::json json_ = nlohmann::json::object();
};

/// Reads the visited fields from a JSON object: a key that is absent leaves the field as it
/// was (its default), a key that names no field or a value of the wrong type is an error that
/// names the field by its path ("filter.observation.sigma_penetration_m must be a number,
/// got \"x\"").
class JsonReadArchive {
 public:
  /// `path` prefixes every field's name in messages ("" at the top).
  /// @throws tactex::Error when `json` is not an object.
  JsonReadArchive(const nlohmann::json& json, std::string path)
      : json_(json), path_(std::move(path)) {
    if (!json_.is_object()) {
      TACTEX_THROW((path_.empty() ? std::string("the config") : path_)
                   << " must be a JSON object, got " << json_.dump());
    }
  }

  /// Reads `config` and checks that every key of the object was a field.
  template <typename T>
  void Accept(T* config) {
    VisitFields(this, *config);
    for (const auto& [key, value] : json_.items()) {
      if (!seen_.contains(key)) TACTEX_THROW(PathOf(key) << " is not a config field");
    }
  }

  template <typename T>
  void Visit(const NameValue<T>& field) {
    seen_.insert(field.name);
    const auto it = json_.find(field.name);
    if (it != json_.end()) Read(*it, PathOf(field.name), field.value);
  }

 private:
  std::string PathOf(std::string_view name) const {
    return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
  }

  template <typename T>
  static void Read(const nlohmann::json& json, const std::string& path, T* value) {
    if constexpr (std::is_same_v<T, bool>) {
      if (!json.is_boolean()) Fail(path, "true or false", json);
      *value = json.get<bool>();
    } else if constexpr (std::is_enum_v<T>) {
      static_assert(NamedEnum<T>, "a config enum needs an EnumNames specialization");
      const std::optional<T> parsed =
          json.is_string() ? EnumFromName<T>(json.get<std::string>()) : std::nullopt;
      if (!parsed) {
        std::string names;
        for (const EnumEntry<T>& entry : EnumNames<T>::kEntries) {
          names += (names.empty() ? "" : ", ") + std::string(entry.name);
        }
        Fail(path, "one of " + names, json);
      }
      *value = *parsed;
    } else if constexpr (std::is_integral_v<T>) {
      const bool fits = std::is_signed_v<T> ? json.is_number_integer() : json.is_number_unsigned();
      if (!fits) Fail(path, std::is_signed_v<T> ? "an integer" : "an integer >= 0", json);
      *value = json.get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!json.is_number()) Fail(path, "a number", json);
      *value = json.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!json.is_string()) Fail(path, "a string", json);
      *value = json.get<std::string>();
    } else if constexpr (StdArray<T> || FixedVector<T>) {
      const int n = static_cast<int>(value->size());
      if (!json.is_array() || static_cast<int>(json.size()) != n) {
        Fail(path, "a list of " + std::to_string(n), json);
      }
      for (int i = 0; i < n; ++i) {
        Read(json[i], path + "[" + std::to_string(i) + "]", &(*value)[i]);
      }
    } else {
      JsonReadArchive nested(json, path);
      nested.Accept(value);
    }
  }

  [[noreturn]] static void Fail(const std::string& path, const std::string& expected,
                                const nlohmann::json& got) {
    TACTEX_THROW(path << " must be " << expected << ", got " << got.dump());
  }

  const nlohmann::json& json_;
  std::string path_;
  std::set<std::string, std::less<>> seen_;
};

/// The JSON of a config struct (see ConfigFields).
template <typename T>
nlohmann::json ConfigToJson(const T& config, ConfigFields fields = ConfigFields::kAll) {
  JsonWriteArchive archive(fields);
  archive.Accept(config);
  return archive.json();
}

/// `defaults` with the fields `json` holds read over it (see JsonReadArchive). It is not
/// validated: call the config's IsValid.
/// @throws tactex::Error naming the field for an unknown key or a value of the wrong type.
template <typename T>
T ConfigFromJson(const nlohmann::json& json, T defaults = {}) {
  JsonReadArchive archive(json, "");
  archive.Accept(&defaults);
  return defaults;
}

}  // namespace tactex::io

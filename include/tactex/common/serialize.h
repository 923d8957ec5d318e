#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

/// The field visitor of tactex's config structs, in the manner of Drake's
/// `Serialize(Archive*)` (systems/analysis/simulator_config.h): a config struct lists its
/// fields once,
///
///   template <typename Archive>
///   void Serialize(Archive* a) {
///     a->Visit(TACTEX_NVP(sigma_penetration_m));
///     a->Visit(TACTEX_NVP_PERFORMANCE(num_threads));
///   }
///
/// and everything that needs every field (the planner's cache key, the config's JSON, the
/// results manifest) is an archive that visits them: HashArchive here, io::JsonWriteArchive
/// and io::JsonReadArchive in tactex/io/config_json.h. A struct that cannot hold the member
/// may instead have a free `Serialize(Archive*, T*)` in its namespace (found by ADL).
///
/// A field's value is one of: bool, an integer, double, std::string, an enum with
/// EnumNames, std::array of these, a fixed-size Eigen vector, or another visitable struct.
namespace tactex {

/// Whether changing a field can change what tactex computes.
enum class FieldRole {
  kResult,       ///< It can: part of cache keys, of manifests and of result JSON.
  kPerformance,  ///< Only how fast (thread counts): never in a cache key or result JSON.
};

/// One field as an archive sees it: its name, where it lives, and its role.
template <typename T>
struct NameValue {
  const char* name;
  T* value;
  FieldRole role = FieldRole::kResult;
};

template <typename T>
NameValue<T> MakeNameValue(const char* name, T* value, FieldRole role = FieldRole::kResult) {
  return {name, value, role};
}

/// An enum value and its name in JSON ("rrg-info", "stop").
template <typename E>
struct EnumEntry {
  E value;
  std::string_view name;
};

/// Every enum a config holds specializes this (beside the enum where it can) with
///   static constexpr std::array<EnumEntry<E>, N> kEntries = {{...}};
template <typename E>
struct EnumNames;

template <typename E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::kEntries;
};

/// The name of an enum value; empty when it has none.
template <NamedEnum E>
std::string_view EnumName(E value) {
  for (const EnumEntry<E>& entry : EnumNames<E>::kEntries) {
    if (entry.value == value) return entry.name;
  }
  return {};
}

/// The value of that name, or empty.
template <NamedEnum E>
std::optional<E> EnumFromName(std::string_view name) {
  for (const EnumEntry<E>& entry : EnumNames<E>::kEntries) {
    if (entry.name == name) return entry.value;
  }
  return std::nullopt;
}

namespace serialize_internal {
template <typename T>
struct IsStdArray : std::false_type {};
template <typename T, size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <typename T>
struct IsFixedVector : std::false_type {};
template <typename Scalar, int N, int Options, int MaxN>
struct IsFixedVector<Eigen::Matrix<Scalar, N, 1, Options, MaxN, 1>> : std::bool_constant<(N > 0)> {
};
}  // namespace serialize_internal

template <typename T>
concept StdArray = serialize_internal::IsStdArray<T>::value;
template <typename T>
concept FixedVector = serialize_internal::IsFixedVector<T>::value;
/// A field value that is a single number, flag, name or enum (not a list or a struct).
template <typename T>
concept ScalarField =
    std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::string>;

/// Visits the fields of `value` with `archive`: its member Serialize, else a free
/// Serialize(archive, &value) found by argument-dependent lookup.
template <typename Archive, typename T>
void VisitFields(Archive* archive, T& value) {
  if constexpr (requires { value.Serialize(archive); }) {
    value.Serialize(archive);
  } else {
    Serialize(archive, &value);
  }
}

/// A 64-bit FNV-1a hash of the result fields of configs (FieldRole::kPerformance fields are
/// skipped), field names included, so that a renamed or added field changes the hash too.
/// Also takes raw values, for the non-config inputs of a cache key. Same value on every run
/// and thread count on one machine (doubles are hashed by their bytes).
class HashArchive {
 public:
  /// Hashes every result field of `config`.
  template <typename T>
  void Accept(const T& config) {
    // Archives only read through the visitor; Serialize is non-const to serve readers too.
    VisitFields(this, const_cast<T&>(config));
  }

  template <typename T>
  void Visit(const NameValue<T>& field) {
    if (field.role == FieldRole::kPerformance) return;
    String(field.name);
    Value(*field.value);
  }

  void Bytes(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001b3ull;
    }
  }
  void Double(double value) { Bytes(&value, sizeof(value)); }
  void Int(int64_t value) { Bytes(&value, sizeof(value)); }
  void String(std::string_view text) {
    Int(static_cast<int64_t>(text.size()));
    Bytes(text.data(), text.size());
  }
  uint64_t value() const { return hash_; }

 private:
  template <typename T>
  void Value(const T& value) {
    if constexpr (std::is_floating_point_v<T>) {
      Double(static_cast<double>(value));
    } else if constexpr (std::is_integral_v<T> || std::is_enum_v<T>) {
      Int(static_cast<int64_t>(value));
    } else if constexpr (std::is_same_v<T, std::string>) {
      String(value);
    } else if constexpr (StdArray<T>) {
      for (const auto& element : value) Value(element);
    } else if constexpr (FixedVector<T>) {
      for (int i = 0; i < value.size(); ++i) Value(value[i]);
    } else {
      VisitFields(this, const_cast<T&>(value));
    }
  }

  uint64_t hash_ = 0xcbf29ce484222325ull;
};

}  // namespace tactex

/// The field `field` of a config struct, named as it is spelled, for its Serialize.
#define TACTEX_NVP(field) ::tactex::MakeNameValue(#field, &(field))
/// A field that changes only how fast results come (a thread count): archives that key or
/// record results (HashArchive, result JSON) leave it out.
#define TACTEX_NVP_PERFORMANCE(field) \
  ::tactex::MakeNameValue(#field, &(field), ::tactex::FieldRole::kPerformance)
/// The field `field` of `*object`, for a free Serialize(Archive*, T* object).
#define TACTEX_NVP_OF(object, field) ::tactex::MakeNameValue(#field, &((object)->field))

#pragma once

#include <string>
#include <type_traits>

#include "tactex/common/serialize.h"

namespace tactex::testing {

/// Changes one leaf field of a config through its visitor (every element of an array or
/// vector is a leaf; nested structs are walked), so that a test can perturb each field in
/// turn and a field added later is covered without touching the test:
///
///   for (int i = 0;; ++i) {
///     Config changed = base;
///     PerturbArchive perturb(i);
///     perturb.Accept(&changed);
///     if (!perturb.perturbed()) break;  // past the last field
///     ... perturb.path() is "observation.sigma_penetration_m", perturb.role() its role ...
///   }
///
/// With target -1 every leaf is perturbed at once.
class PerturbArchive {
 public:
  explicit PerturbArchive(int target) : target_(target) {}

  template <typename T>
  void Accept(T* config) {
    VisitFields(this, *config);
  }

  template <typename T>
  void Visit(const NameValue<T>& field) {
    const FieldRole saved = role_;
    if (field.role == FieldRole::kPerformance) role_ = FieldRole::kPerformance;
    Leaf(prefix_ + field.name, field.value);
    role_ = saved;
  }

  bool perturbed() const { return perturbed_; }
  /// The perturbed field's path ("filter.observation.num_threads", "belief.counts[2]").
  const std::string& path() const { return path_; }
  /// Its role, kPerformance also when a struct holding it is.
  FieldRole role() const { return path_role_; }
  int num_leaves() const { return count_; }

 private:
  template <typename T>
  void Leaf(const std::string& path, T* value) {
    if constexpr (ScalarField<T>) {
      if (target_ >= 0 && count_++ != target_) return;
      if (target_ < 0) ++count_;
      Perturb(value);
      perturbed_ = true;
      path_ = path;
      path_role_ = role_;
    } else if constexpr (StdArray<T> || FixedVector<T>) {
      for (int i = 0; i < static_cast<int>(value->size()); ++i) {
        Leaf(path + "[" + std::to_string(i) + "]", &(*value)[i]);
      }
    } else {
      const std::string saved = prefix_;
      prefix_ = path + ".";
      VisitFields(this, *value);
      prefix_ = saved;
    }
  }

  template <typename T>
  static void Perturb(T* value) {
    if constexpr (std::is_same_v<T, bool>) {
      *value = !*value;
    } else if constexpr (std::is_enum_v<T>) {
      const auto& entries = EnumNames<T>::kEntries;
      for (size_t i = 0; i < entries.size(); ++i) {
        if (entries[i].value == *value) {
          *value = entries[(i + 1) % entries.size()].value;
          return;
        }
      }
    } else if constexpr (std::is_integral_v<T>) {
      *value += 1;
    } else if constexpr (std::is_floating_point_v<T>) {
      *value = *value == 0.0 ? 0.125 : *value * 1.25;
    } else {
      *value += "x";
    }
  }

  int target_;
  int count_ = 0;
  bool perturbed_ = false;
  std::string prefix_;
  std::string path_;
  FieldRole role_ = FieldRole::kResult;
  FieldRole path_role_ = FieldRole::kResult;
};

}  // namespace tactex::testing

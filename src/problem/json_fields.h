// One JSON mapping per options struct, written once: a struct lists its fields as
// (key, member) pairs in a `visit` function, and the same list writes the JSON and reads it
// back. Reading keeps a field's present value when its key is absent, so a file written before
// a field existed reads with the default the caller put there (the default it had then).
#pragma once

#include <nlohmann/json.hpp>

#include "common/setting.h"

namespace gridrl::problem {

// Adapts a (Setting, member) visit (common/setting.h) to the (key, member) one below.
template <class Field>
auto by_key(Field field) {
  return [field](const Setting& s, auto& member) { field(s.key, member); };
}

// Writes every visited field of `object` into `j` (j[key] = field).
template <class T, class Visit>
void write_fields(nlohmann::json* j, const T& object, Visit visit) {
  T copy = object;  // visit takes a mutable struct; writing must not change the original
  visit(copy, [j](const char* key, const auto& field) { (*j)[key] = field; });
}

// Reads every visited field present in `j` into `object`; an absent key keeps the field's
// value. A value of the wrong type throws nlohmann::json::exception (the caller names the file).
template <class T, class Visit>
void read_fields(const nlohmann::json& j, T* object, Visit visit) {
  visit(*object, [&j](const char* key, auto& field) {
    const auto it = j.find(key);
    if (it != j.end()) it->get_to(field);
  });
}

}  // namespace gridrl::problem

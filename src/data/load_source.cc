#include "data/load_source.h"

#include "common/error.h"
#include "common/strings.h"

namespace gridrl::data {
namespace {

constexpr const char* kShapes = "shapes";
constexpr const char* kBuiltin = "builtin";
constexpr const char* kIowaPrefix = "iowa:";
constexpr const char* kLvPrefix = "lv:";

}  // namespace

LoadSource parse_load_source(const std::string& text) {
  LoadSource s;
  if (text.empty()) return s;
  if (text == kShapes) {
    s.kind = LoadSource::Kind::kShapes;
  } else {
    s.kind = LoadSource::Kind::kIndex;
    s.index_csv = text;
  }
  return s;
}

std::string text_of(const LoadSource& s) {
  switch (s.kind) {
    case LoadSource::Kind::kNone:
      return "";
    case LoadSource::Kind::kShapes:
      return kShapes;
    case LoadSource::Kind::kIndex:
      return s.index_csv;
  }
  return "";
}

ProfileSource ProfileSource::builtin() {
  ProfileSource s;
  s.kind = Kind::kBuiltin;
  return s;
}

ProfileSource parse_profile_source(const std::string& text) {
  ProfileSource s;
  if (trim(text).empty()) return s;
  const size_t colon = text.find(':');
  const std::string kind =
      to_lower(trim(text.substr(0, colon == std::string::npos ? 0 : colon + 1)));
  const std::string path = colon == std::string::npos ? "" : trim(text.substr(colon + 1));
  if (kind == kIowaPrefix && !path.empty()) {
    s.kind = ProfileSource::Kind::kIowaIndex;
  } else if (kind == kLvPrefix && !path.empty()) {
    s.kind = ProfileSource::Kind::kLvFolder;
  } else if (to_lower(trim(text)) == kBuiltin) {
    return ProfileSource::builtin();
  } else {
    throw Error("--load-profiles " + text +
                ": unknown source; use iowa:INDEX.csv, lv:DIR or builtin");
  }
  s.path = path;
  return s;
}

std::string text_of(const ProfileSource& s) {
  switch (s.kind) {
    case ProfileSource::Kind::kNone:
      return "";
    case ProfileSource::Kind::kIowaIndex:
      return kIowaPrefix + s.path;
    case ProfileSource::Kind::kLvFolder:
      return kLvPrefix + s.path;
    case ProfileSource::Kind::kBuiltin:
      return kBuiltin;
  }
  return "";
}

}  // namespace gridrl::data

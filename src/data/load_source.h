// Where a problem's load data come from, as values: the text a user writes (--loads,
// --load-profiles, their keys in policy.json and Python's keywords) is parsed once where the
// settings come in and written back in the same form, so nothing past that edge reads it again.
//   --loads          INDEX.csv (a load index, data/load_data.h) | shapes (the script's own
//                    LoadShapes, data/load_shapes.h; ./shapes names a file)
//   --load-profiles  iowa:INDEX.csv | lv:DIR | builtin (synthesized data, data/load_profiles.h)
#pragma once

#include <string>

namespace gridrl::data {

struct LoadSource {
  enum class Kind { kNone, kIndex, kShapes };
  Kind kind = Kind::kNone;  // kNone: not given
  std::string index_csv;    // kIndex

  bool given() const { return kind != Kind::kNone; }
  bool operator==(const LoadSource& o) const { return kind == o.kind && index_csv == o.index_csv; }
};

struct ProfileSource {
  enum class Kind { kNone, kIowaIndex, kLvFolder, kBuiltin };
  Kind kind = Kind::kNone;  // kNone: not given
  std::string path;         // kIowaIndex: the index CSV; kLvFolder: the folder

  bool given() const { return kind != Kind::kNone; }
  static ProfileSource builtin();
  bool operator==(const ProfileSource& o) const { return kind == o.kind && path == o.path; }
};

// "" is not given; "shapes" the script's LoadShapes; anything else an index CSV's path.
LoadSource parse_load_source(const std::string& text);
// Throws Error naming --load-profiles for a source that is none of the three (or lacks its
// path); "" is not given.
ProfileSource parse_profile_source(const std::string& text);
// The text the parse functions read back to the same value ("" when not given).
std::string text_of(const LoadSource& source);
std::string text_of(const ProfileSource& source);

// For the settings' CLI options (app/setting_options.h), found beside the types.
inline void parse_text(const std::string& text, LoadSource* source) {
  *source = parse_load_source(text);
}
inline void parse_text(const std::string& text, ProfileSource* source) {
  *source = parse_profile_source(text);
}

}  // namespace gridrl::data

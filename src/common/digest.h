// A 128-bit content digest (xxHash's XXH3, Debian libxxhash-dev) of everything fed to it, for
// keys that must change whenever their input does: the regulator pass's disk cache
// (env/hourly_cache.h) keys its files by the digest of the script's text, the data and the
// code. Not cryptographic: it guards against stale answers, not against an adversary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gridrl {

class Digest {
 public:
  Digest();
  ~Digest();
  Digest(const Digest& other);
  Digest& operator=(const Digest& other);

  // Each piece is fed with its length first, so ("ab", "c") and ("a", "bc") differ.
  Digest& add_bytes(std::string_view bytes);
  Digest& add_int(std::int64_t value);
  Digest& add_double(double value);  // its bits: -0.0 and 0.0 differ, as they may in a result
  Digest& add_doubles(const std::vector<double>& values);

  // 32 lowercase hex digits of what was fed so far (feeding may go on after).
  std::string hex() const;

 private:
  void add_raw(const void* data, size_t bytes);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace gridrl

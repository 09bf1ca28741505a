#include "common/digest.h"

// The state by value (copyable), which xxHash exposes with this definition.
#define XXH_STATIC_LINKING_ONLY
#include <xxhash.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace gridrl {

struct Digest::State {
  XXH3_state_t xxh;
};

Digest::Digest() : state_(std::make_unique<State>()) {
  if (XXH3_128bits_reset(&state_->xxh) != XXH_OK) throw std::runtime_error("XXH3 reset failed");
}
Digest::~Digest() = default;
Digest::Digest(const Digest& other) : state_(std::make_unique<State>(*other.state_)) {}
Digest& Digest::operator=(const Digest& other) {
  *state_ = *other.state_;
  return *this;
}

void Digest::add_raw(const void* data, size_t bytes) {
  if (XXH3_128bits_update(&state_->xxh, data, bytes) != XXH_OK) {
    throw std::runtime_error("XXH3 update failed");
  }
}

Digest& Digest::add_bytes(std::string_view bytes) {
  add_int(static_cast<std::int64_t>(bytes.size()));
  add_raw(bytes.data(), bytes.size());
  return *this;
}

Digest& Digest::add_int(std::int64_t value) {
  add_raw(&value, sizeof value);
  return *this;
}

Digest& Digest::add_double(double value) {
  add_raw(&value, sizeof value);
  return *this;
}

Digest& Digest::add_doubles(const std::vector<double>& values) {
  add_int(static_cast<std::int64_t>(values.size()));
  add_raw(values.data(), values.size() * sizeof(double));
  return *this;
}

std::string Digest::hex() const {
  const XXH128_hash_t h = XXH3_128bits_digest(&state_->xxh);
  char text[33];
  std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return text;
}

}  // namespace gridrl

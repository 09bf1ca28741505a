#include "common/build_id.h"

#include <elf.h>
#include <link.h>

#include <cstdio>
#include <cstring>

namespace gridrl {
namespace {

struct Search {
  ElfW(Addr) code = 0;  // an address inside gridrl's code
  std::string id;
};

// Whether one of the object's loaded segments holds `address`.
bool holds(const dl_phdr_info& info, ElfW(Addr) address) {
  for (int i = 0; i < info.dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info.dlpi_phdr[i];
    const ElfW(Addr) start = info.dlpi_addr + ph.p_vaddr;
    if (ph.p_type == PT_LOAD && address >= start && address < start + ph.p_memsz) return true;
  }
  return false;
}

// The NT_GNU_BUILD_ID note among the object's PT_NOTE segments.
std::string build_id_of(const dl_phdr_info& info) {
  for (int i = 0; i < info.dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info.dlpi_phdr[i];
    if (ph.p_type != PT_NOTE) continue;
    const char* p = reinterpret_cast<const char*>(info.dlpi_addr + ph.p_vaddr);
    const char* end = p + ph.p_memsz;
    while (p + sizeof(ElfW(Nhdr)) <= end) {
      const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(p);
      const char* name = p + sizeof(ElfW(Nhdr));
      const char* desc = name + ((note->n_namesz + 3) & ~3u);
      if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 &&
          std::memcmp(name, "GNU", 4) == 0 && desc + note->n_descsz <= end) {
        std::string hex;
        char byte[3];
        for (unsigned k = 0; k < note->n_descsz; ++k) {
          std::snprintf(byte, sizeof byte, "%02x", static_cast<unsigned char>(desc[k]));
          hex += byte;
        }
        return hex;
      }
      p = desc + ((note->n_descsz + 3) & ~3u);
    }
  }
  return "";
}

int visit(dl_phdr_info* info, size_t, void* data) {
  auto* search = static_cast<Search*>(data);
  if (!holds(*info, search->code)) return 0;
  search->id = build_id_of(*info);
  return 1;
}

}  // namespace

std::string code_build_id() {
  Search search;
  search.code = reinterpret_cast<ElfW(Addr)>(&code_build_id);
  dl_iterate_phdr(visit, &search);
  return search.id;
}

}  // namespace gridrl

#include "core/file_system_kind.h"

#include <sys/vfs.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace dcuprl {
namespace {

struct KnownFileSystem {
  uint32_t magic;
  const char* name;
  bool network;
};

// Magic numbers from linux/magic.h and the vendors' headers (Lustre, GPFS, BeeGFS, PanFS).
constexpr KnownFileSystem kKnown[] = {
    {0xEF53, "ext4", false},        {0x58465342, "xfs", false},     {0x9123683E, "btrfs", false},
    {0x01021994, "tmpfs", false},   {0x794C7630, "overlay", false}, {0x2FC12FC1, "zfs", false},
    {0xF2F52010, "f2fs", false},    {0x4D44, "vfat", false},        {0x6969, "nfs", true},
    {0x517B, "smb", true},          {0xFF534D42, "cifs", true},     {0xFE534D42, "smb2", true},
    {0x0BD00BD0, "lustre", true},   {0x47504653, "gpfs", true},     {0x00C36400, "ceph", true},
    {0x19830326, "beegfs", true},   {0x5346414F, "afs", true},      {0x01021997, "9p", true},
    {0xAAD7AAEA, "panfs", true},    {0x65735546, "fuse", true},     {0x7461636F, "ocfs2", true},
    {0x01161970, "gfs2", true},
};

}  // namespace

FileSystemKind file_system_of(const std::string& path) {
  std::filesystem::path p = path.empty() ? std::filesystem::path(".") : std::filesystem::path(path);
  std::error_code ec;
  while (!std::filesystem::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  struct statfs st {};
  if (statfs(p.c_str(), &st) != 0) throw RunError(p.string() + ": statfs: " + std::strerror(errno));
  const auto magic = static_cast<uint32_t>(st.f_type);
  for (const KnownFileSystem& k : kKnown) {
    if (k.magic == magic) return {k.name, k.network};
  }
  char hex[16];
  std::snprintf(hex, sizeof(hex), "0x%X", magic);
  return {hex, false};
}

}  // namespace dcuprl

// What kind of file system holds a path (statfs), and whether it is a network one: the run registry
// chooses how it records by this (SQLite's WAL needs every writer on one host; DESIGN.md, run registry).
#pragma once
#include <string>

namespace dcuprl {

struct FileSystemKind {
  std::string name;      // "ext4", "nfs", "fuse", ... or "0x<magic>" for one this table does not know
  bool network = false;  // NFS, SMB/CIFS, Lustre, GPFS, CephFS, BeeGFS, AFS, 9p, FUSE (sshfs and others)
};

// The file system of `path`, or of its nearest existing parent folder; RunError when statfs fails.
FileSystemKind file_system_of(const std::string& path);

}  // namespace dcuprl

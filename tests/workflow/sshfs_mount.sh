# Sourced by the workflow tests: a network file system made on this machine, one folder exported by
# OpenSSH's SFTP server and mounted with sshfs (FUSE), as a cluster node mounts its shared runs/ folder.
# sshfs starts the server as its "ssh" command, so the transport is a pipe, not TCP; what is tested is the
# client side: FUSE's caching, locking and renames.
#   sshfs_missing                    prints why no mount can be made here (and returns 0), or returns 1
#   sshfs_mount EXPORT MOUNT SCRATCH mounts EXPORT at MOUNT (SCRATCH: its transport script and log); 1 if not
#   sshfs_unmount MOUNT              unmounts it when it is mounted
sshfs_server=/usr/lib/openssh/sftp-server
sshfs_missing() {
  [ -c /dev/fuse ] || { echo "no /dev/fuse (FUSE) on this machine"; return 0; }
  local tool
  for tool in sshfs "$sshfs_server"; do command -v "$tool" > /dev/null || { echo "$tool missing (tools/setup.sh installs it)"; return 0; }; done
  command -v fusermount3 > /dev/null || command -v fusermount > /dev/null || { echo "fusermount missing"; return 0; }
  return 1
}
sshfs_mount() {
  local export_dir=$1 mount=$2 scratch=$3
  printf '#!/bin/sh\nexec %s\n' "$sshfs_server" > "$scratch/sftp_transport.sh"
  chmod +x "$scratch/sftp_transport.sh"
  mkdir -p "$export_dir" "$mount"
  # dir_cache=no: sshfs's own 20 s listing cache is more than a network file system's close-to-open
  # consistency allows (NFS revalidates a folder when it is opened); the kernel's attribute cache stays.
  sshfs -o ssh_command="$scratch/sftp_transport.sh",dir_cache=no "server:$export_dir" "$mount" 2>> "$scratch/sshfs.log"
}
sshfs_unmount() {
  local unmount
  unmount=$(command -v fusermount3 || command -v fusermount)
  if mountpoint -q "$1" 2> /dev/null; then "$unmount" -u "$1" || true; fi
}

// A test hook for kill-safety tests (issue 12): with DCUPRL_KILL_AT=<point>:<n> in the environment, the
// process kills itself with SIGKILL (no handler runs, as with the OOM killer or a power cut to the process)
// the n-th time it passes the named point. Every commit of a file or a folder passes "rename" just before
// its rename and "renamed" just after, so a test can stop a stage at each of its writes in turn. Without
// the variable a point costs one comparison; the hook is in every build so that the binaries tested are
// the binaries shipped.
#pragma once

namespace dcuprl {

void kill_point(const char* point);

}  // namespace dcuprl

#pragma once
// Result files are written atomically and durably: the bytes go to a temporary file beside the
// target, which is fsynced, renamed over the target only when complete, and the folder fsynced
// after the rename, so an interrupted run or a crash leaves the old file or the new one, never a
// truncated one. A target that exists and is not a regular file (a FIFO, a device, a symlink
// such as /dev/stdout) is written through instead: opened and written in place, never replaced.
#include <string>

namespace laxray {

void write_file_atomic(const std::string& path, const std::string& bytes);
// true when `path` exists and is not a regular file (write_file_atomic writes it through)
bool is_write_through(const std::string& path);
// fsync the folder that holds `path` (after a rename into it); throws naming the folder
void sync_parent_dir(const std::string& path);
// create a directory (and parents); throws naming the folder when it cannot be created/written
void ensure_output_dir(const std::string& dir);
// a path as result files record it: an absolute one relative to the working directory (so a
// committed result names no folder of the machine that made it), a relative one as given
std::string recorded_path(const std::string& path);

}  // namespace laxray

#pragma once
// Result files are written atomically: the bytes go to a temporary file beside the target,
// which is renamed over it only when complete, so an interrupted run leaves no truncated file.
#include <string>

namespace laxray {

void write_file_atomic(const std::string& path, const std::string& bytes);
// create a directory (and parents); throws naming the folder when it cannot be created/written
void ensure_output_dir(const std::string& dir);

}  // namespace laxray

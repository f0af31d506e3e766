#include "splam_mm/core/common/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace splam_mm {
namespace core {

Status checkInputFile(const std::string& path, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR)
      return Status(StatusCode::kNotFound, what + " '" + path + "' does not exist");
    return Status(StatusCode::kIoError,
                  "cannot read " + what + " '" + path + "': " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode))
    return Status(StatusCode::kInvalidArgument,
                  what + " '" + path + "' is a directory, not a file");
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm

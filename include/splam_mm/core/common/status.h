// Status: the error channel of the core. No exceptions cross component boundaries and nothing calls
// exit(); a failed operation returns a Status whose message says what went wrong and where.
#pragma once

#include <string>
#include <utility>

namespace splam_mm {
namespace core {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // bad parameter or input data
  kNotFound,         // unknown id, missing file
  kCorrupt,          // file exists but is not what it should be (not a database, bad format)
  kVersion,          // database from a newer version than this build understands
  kIoError,          // read-only, disk full, or another I/O failure; retrying later may succeed
  kInternal,
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string toString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

const char* statusCodeName(StatusCode code);

}  // namespace core
}  // namespace splam_mm

// The one error convention of host/ and tools/: every fallible host call returns an Error (or a
// Result<T> that holds a value or an Error). The Status names the cause for scripts (JSON "status"),
// the message says it for a person ("file: key: reason", "cable 2 ..."). An empty message never
// means success; status == kOk does.
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "cdpr/status.hpp"

namespace cdpr::host {

struct [[nodiscard]] Error {
  Status status = Status::kOk;
  std::string message;

  static Error ok() { return {}; }
  bool is_ok() const { return status == Status::kOk; }
  explicit operator bool() const { return status != Status::kOk; }  // true when it is an error
  // "kSlackCable: cable 2 ..." (the status name, then the message).
  std::string what() const { return std::string(status_name(status)) + ": " + message; }
};

// A fallible call's failure; `message` must say what to change.
inline Error make_error(Status status, std::string message) {
  return Error{status == Status::kOk ? Status::kInvalidArgument : status, std::move(message)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}     // NOLINT: implicit on purpose (return value;)
  Result(Error error) : error_(std::move(error)) {  // NOLINT: implicit on purpose (return error;)
    if (error_.status == Status::kOk) error_.status = Status::kInvalidArgument;  // an error is never ok
  }
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return error_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Error error_;
};

}  // namespace cdpr::host

#pragma once
// Errors carry their full context (file, entity, value) in the message, because the tool
// boundary prints exactly one line and a user on a cluster has nothing else to go by.
#include <stdexcept>
#include <string>

namespace remesh {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Raised identically on every rank after a collective agreement (Comm::raise_if_any), so the
// tool boundary can finalize MPI cleanly instead of aborting.
class CollectiveError : public Error {
 public:
  using Error::Error;
};

// An option out of its range, found by the library (the options structs validate themselves):
// the tools exit with the usage status, as for a flag they cannot parse.
class OptionError : public CollectiveError {
 public:
  using CollectiveError::CollectiveError;
};

}  // namespace remesh

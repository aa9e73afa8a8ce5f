// The typed exceptions of medmesh. Library code throws these; only the CLI (src/cli) turns
// them into exit codes: UsageError -> 2, InputError -> 3, everything else -> 1.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace medmesh {

/// Base of every medmesh exception.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The input (a file, its contents, a requested entity) is invalid. The message names the
/// problem and where it is (file, loop, point index, tag), on one line.
struct InputError : Error {
  using Error::Error;
};

/// The file holds no solid (only surfaces, or nothing that reads as one): the CLI then points to
/// the planar faces it has.
struct NoSolidError : InputError {
  using InputError::InputError;
};

/// Meshing the input at the asked element size would make more elements than allowed
/// (SolidReadOptions::max_elements): refused before the work. `estimate` is the element count.
struct ElementBudgetError : InputError {
  ElementBudgetError(const std::string& message, double estimate_) : InputError(message), estimate(estimate_) {}
  double estimate;
};

/// Interval assignment found no integer solution for a set of linked kernels
/// (meshing/interval_assignment.hpp); `kernels` lists them, so a mesher can relax their schemes.
struct IntervalInfeasible : InputError {
  IntervalInfeasible(const std::string& message, std::vector<int> kernels_)
      : InputError(message), kernels(std::move(kernels_)) {}
  std::vector<int> kernels;
};

/// The command was called wrongly (bad option value, missing argument).
struct UsageError : Error {
  using Error::Error;
};

/// A precondition of an API call was violated by the caller (wrong id, point off the entity).
struct InvalidArgument : Error {
  using Error::Error;
};

/// An algorithm failed although its input was valid: a bug or a numerical breakdown.
struct InternalError : Error {
  using Error::Error;
};

/// A step ran past its time limit (OpenCASCADE's Boolean fragment of a solid with many cuts): the
/// caller may fall back to a simpler scheme.
struct TimeLimitError : InternalError {
  using InternalError::InternalError;
};

/// The caller withdrew the request while it ran (a result computed ahead that is no longer needed).
struct Cancelled : Error {
  using Error::Error;
};

}  // namespace medmesh

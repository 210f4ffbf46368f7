// Local RETURN_IF_ERROR / ASSIGN_OR_RETURN (Debian's Abseil ships no status_macros.h).
// Use in functions that return absl::Status or absl::StatusOr<T>.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define AVS_STATUS_CONCAT_INNER_(a, b) a##b
#define AVS_STATUS_CONCAT_(a, b) AVS_STATUS_CONCAT_INNER_(a, b)

// Returns the status of `expr` from the enclosing function if it is not OK.
#define AVS_RETURN_IF_ERROR(expr)                 \
  do {                                            \
    const ::absl::Status avs_status_ = (expr);    \
    if (!avs_status_.ok()) return avs_status_;    \
  } while (false)

// `AVS_ASSIGN_OR_RETURN(auto x, StatusOrExpr())`: binds the value or returns the error.
#define AVS_ASSIGN_OR_RETURN(lhs, expr) \
  AVS_ASSIGN_OR_RETURN_IMPL_(AVS_STATUS_CONCAT_(avs_statusor_, __LINE__), lhs, expr)
#define AVS_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return std::move(tmp).status();   \
  lhs = std::move(tmp).value()

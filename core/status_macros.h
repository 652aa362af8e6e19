// Small helpers for propagating absl::Status, which Abseil 20220623 does not ship.
// Thread safety: macros only; no state.
// Errors: they return the failing status unchanged to the caller.
#ifndef HEADTRACK_CORE_STATUS_MACROS_H_
#define HEADTRACK_CORE_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define HT_CONCAT_INNER_(a, b) a##b
#define HT_CONCAT_(a, b) HT_CONCAT_INNER_(a, b)

// Returns from the enclosing function if `expr` (an absl::Status) is not OK.
#define HT_RETURN_IF_ERROR(expr)                  \
  do {                                            \
    const ::absl::Status ht_status_ = (expr);     \
    if (!ht_status_.ok()) return ht_status_;      \
  } while (0)

// Evaluates `rexpr` (an absl::StatusOr<T>); on error returns its status,
// otherwise moves the value into `lhs` (which may be a declaration).
#define HT_ASSIGN_OR_RETURN(lhs, rexpr) \
  HT_ASSIGN_OR_RETURN_IMPL_(HT_CONCAT_(ht_statusor_, __LINE__), lhs, rexpr)

#define HT_ASSIGN_OR_RETURN_IMPL_(var, lhs, rexpr) \
  auto var = (rexpr);                              \
  if (!var.ok()) return var.status();              \
  lhs = std::move(var).value()

#endif  // HEADTRACK_CORE_STATUS_MACROS_H_

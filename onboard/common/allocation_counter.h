// Test support: counts heap allocations made on the calling thread (DESIGN.md §5:
// the control loop never allocates). Linking avs::allocation_counter interposes
// malloc and friends (forwarding to glibc's __libc_* entry points); operator new
// goes through malloc, so it is counted too. For test binaries only.
#pragma once

namespace avs::common {

// Arms the counter for its scope, on this thread only.
class AllocationGuard {
 public:
  AllocationGuard();
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;
  // Allocations on this thread since the guard was made.
  long count() const;
};

}  // namespace avs::common

#include "onboard/common/allocation_counter.h"

#include <cstddef>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {
thread_local bool t_armed = false;
thread_local long t_allocations = 0;
inline void Note() {
  if (t_armed) ++t_allocations;
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  Note();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t m) {
  Note();
  return __libc_calloc(n, m);
}
void* realloc(void* p, size_t n) {
  Note();
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
  Note();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
  Note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
  Note();
  *out = __libc_memalign(a, n);
  return *out == nullptr ? 12 /*ENOMEM*/ : 0;
}
void free(void* p) { __libc_free(p); }
}

namespace avs::common {

AllocationGuard::AllocationGuard() {
  t_allocations = 0;
  t_armed = true;
}
AllocationGuard::~AllocationGuard() { t_armed = false; }
long AllocationGuard::count() const { return t_allocations; }

}  // namespace avs::common

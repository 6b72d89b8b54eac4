#include "nodes/corvus/allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// Every replaceable global allocation function is replaced, so that each counts and each pair
// allocates and frees through malloc/free alike. A form left out (the nothrow, aligned or sized
// ones) would go to the C++ runtime's own operator new while our operator delete frees it with
// free(): AddressSanitizer reports that as an alloc-dealloc mismatch (issue 18 measured 1,427 in
// one run), and a runtime whose operator new is not malloc would be handed a foreign pointer.

namespace {
std::atomic<std::uint64_t> allocations{0};

void* try_allocate(std::size_t size) noexcept {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}

void* try_allocate_aligned(std::size_t size, std::align_val_t alignment) noexcept {
  allocations.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(alignment);
  // aligned_alloc needs a size that is a multiple of the alignment (a power of two).
  const std::size_t rounded = size == 0 ? a : (size + a - 1) & ~(a - 1);
  if (rounded < size) return nullptr;  // overflow
  return std::aligned_alloc(a < sizeof(void*) ? sizeof(void*) : a, rounded);
}

void* allocate(std::size_t size) {
  if (void* p = try_allocate(size)) return p;
  throw std::bad_alloc();
}

void* allocate_aligned(std::size_t size, std::align_val_t alignment) {
  if (void* p = try_allocate_aligned(size, alignment)) return p;
  throw std::bad_alloc();
}
}  // namespace

std::uint64_t corvus::heap_allocation_count() {
  return allocations.load(std::memory_order_relaxed);
}

// ---- operator new: plain, nothrow, aligned, aligned nothrow ------------------------------------
void* operator new(std::size_t size) {
  return allocate(size);
}
void* operator new[](std::size_t size) {
  return allocate(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return try_allocate(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return try_allocate(size);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return allocate_aligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return allocate_aligned(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return try_allocate_aligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return try_allocate_aligned(size, alignment);
}

// ---- operator delete: plain, sized, nothrow, and each of them aligned --------------------------
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  std::free(p);
}

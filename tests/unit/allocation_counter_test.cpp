// The allocation counter (nodes/corvus/allocation_counter.cpp) replaces every global allocation
// function: each form counts one allocation, returns usable memory (aligned as asked), and pairs
// with its operator delete. Under AddressSanitizer (scripts/test --sanitize) a form left to the
// runtime would be reported as an alloc-dealloc mismatch here (issue 18: 1,427 of them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"

namespace {

struct alignas(256) Wide {
  unsigned char bytes[256];
};

// Counts the allocations `f` makes (the delta of the counter).
template <class F>
std::uint64_t allocations_of(F&& f) {
  const std::uint64_t before = corvus::heap_allocation_count();
  f();
  return corvus::heap_allocation_count() - before;
}

bool aligned(const void* p, std::size_t alignment) {
  return reinterpret_cast<std::uintptr_t>(p) % alignment == 0;
}

TEST(AllocationCounter, PlainAndArrayFormsCountOnce) {
  EXPECT_EQ(allocations_of([] {
              int* p = new int(7);
              EXPECT_EQ(*p, 7);
              delete p;
            }),
            1u);
  EXPECT_EQ(allocations_of([] {
              int* p = new int[100];
              std::fill(p, p + 100, 3);
              EXPECT_EQ(p[99], 3);
              delete[] p;
            }),
            1u);
}

TEST(AllocationCounter, NothrowFormsCountOnce) {
  EXPECT_EQ(allocations_of([] {
              int* p = new (std::nothrow) int(5);
              ASSERT_NE(p, nullptr);
              EXPECT_EQ(*p, 5);
              delete p;
            }),
            1u);
  EXPECT_EQ(allocations_of([] {
              char* p = new (std::nothrow) char[64];
              ASSERT_NE(p, nullptr);
              std::memset(p, 1, 64);
              delete[] p;
            }),
            1u);
  // The explicit nothrow delete (what a throwing constructor after a nothrow new calls).
  EXPECT_EQ(allocations_of([] {
              void* p = ::operator new(32, std::nothrow);
              ASSERT_NE(p, nullptr);
              ::operator delete(p, std::nothrow);
              void* q = ::operator new[](32, std::nothrow);
              ASSERT_NE(q, nullptr);
              ::operator delete[](q, std::nothrow);
            }),
            2u);
}

TEST(AllocationCounter, AlignedFormsCountOnceAndAlign) {
  EXPECT_EQ(allocations_of([] {
              Wide* p = new Wide;
              EXPECT_TRUE(aligned(p, 256));
              p->bytes[255] = 1;
              delete p;
            }),
            1u);
  EXPECT_EQ(allocations_of([] {
              Wide* p = new Wide[3];
              EXPECT_TRUE(aligned(p, 256));
              p[2].bytes[0] = 1;
              delete[] p;
            }),
            1u);
  EXPECT_EQ(allocations_of([] {
              Wide* p = new (std::nothrow) Wide;
              ASSERT_NE(p, nullptr);
              EXPECT_TRUE(aligned(p, 256));
              delete p;
              void* q = ::operator new(10, std::align_val_t{4096}, std::nothrow);
              ASSERT_NE(q, nullptr);
              EXPECT_TRUE(aligned(q, 4096));
              ::operator delete(q, std::align_val_t{4096}, std::nothrow);
              void* r = ::operator new[](0, std::align_val_t{64});
              EXPECT_TRUE(aligned(r, 64));
              ::operator delete[](r, std::align_val_t{64});
            }),
            3u);
}

TEST(AllocationCounter, SizedDeletesAndLibraryUsersPair) {
  // std::stable_sort's buffer comes from nothrow new; a vector of over-aligned elements from the
  // aligned form and goes back through the sized aligned delete.
  std::vector<int> v(1000);
  for (int i = 0; i < 1000; ++i) v[i] = (i * 7919) % 1000;
  EXPECT_GE(allocations_of([&] { std::stable_sort(v.begin(), v.end()); }), 1u);
  EXPECT_TRUE(std::is_sorted(v.begin(), v.end()));
  EXPECT_EQ(v.front(), 0);
  EXPECT_EQ(v.back(), 999);
  EXPECT_EQ(allocations_of([] {
              std::vector<Wide> w(5);
              EXPECT_TRUE(aligned(w.data(), 256));
            }),
            1u);
  EXPECT_EQ(allocations_of([] { auto p = std::make_unique<double[]>(9); p[8] = 1.0; }), 1u);
}

}  // namespace

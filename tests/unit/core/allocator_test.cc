// When rmxd and rmx-inject re-execute themselves with huge pages for malloc (core::HugePageTunables).
#include "core/allocator.h"

#include <gtest/gtest.h>

namespace rmx::core {
namespace {

constexpr const char* kMadvise = "always [madvise] never";

TEST(HugePageTunables, AddsTheTunableWhenTheKernelOffersHugePages) {
  EXPECT_EQ(HugePageTunables(nullptr, nullptr, kMadvise), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(HugePageTunables(nullptr, nullptr, "[always] madvise never"), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(HugePageTunables("1", nullptr, kMadvise), "glibc.malloc.hugetlb=1");  // only "0" turns it off
}

TEST(HugePageTunables, KeepsTheUsersOtherTunables) {
  EXPECT_EQ(HugePageTunables(nullptr, "glibc.malloc.arena_max=2", kMadvise),
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
}

TEST(HugePageTunables, NoReExecWhenOffAlreadySetOrNotOffered) {
  EXPECT_EQ(HugePageTunables("0", nullptr, kMadvise), std::nullopt);
  // Already set, by the user (any value, also 0) or by our own first exec: never a second exec.
  EXPECT_EQ(HugePageTunables(nullptr, "glibc.malloc.hugetlb=0", kMadvise), std::nullopt);
  EXPECT_EQ(HugePageTunables(nullptr, "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1", kMadvise), std::nullopt);
  EXPECT_EQ(HugePageTunables(nullptr, nullptr, "always madvise [never]"), std::nullopt);
  EXPECT_EQ(HugePageTunables(nullptr, nullptr, ""), std::nullopt);  // no THP file (container, old kernel)
}

}  // namespace
}  // namespace rmx::core

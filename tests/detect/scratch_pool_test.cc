#include "detect/scratch_pool.h"

#include <gtest/gtest.h>

#include <vector>

namespace org::detect {
namespace {

TEST(ScratchPool, ReturnedObjectsAreReusedAndConcurrentLeasesAreDistinct) {
  ScratchPool<std::vector<int>> pool;
  const std::vector<int>* first = nullptr;
  {
    ScratchPool<std::vector<int>>::Lease lease = pool.Acquire();
    lease->assign(1000, 7);
    first = lease.get();
  }
  ScratchPool<std::vector<int>>::Lease again = pool.Acquire();
  EXPECT_EQ(again.get(), first);       // the same object, buffer kept
  EXPECT_EQ(again->size(), 1000u);
  ScratchPool<std::vector<int>>::Lease other = pool.Acquire();
  EXPECT_NE(other.get(), again.get());  // held at once: two objects
  ScratchPool<std::vector<int>>::Lease moved = std::move(other);
  EXPECT_EQ(other.get(), nullptr);
  EXPECT_NE(moved.get(), nullptr);
}

}  // namespace
}  // namespace org::detect

#pragma once

// A pool of reusable scratch objects (image buffers of one frame's stage).
//
// Why: a stage that allocates tens of MB per frame pays for fresh pages on
// every frame (the allocator returns large blocks to the system when they
// are freed; on a virtual machine each 4 KiB page fault costs ~25 us, so
// 44 MB cost ~300 ms, more than the arithmetic). Leasing the buffers from a
// pool keeps them mapped: a cv::Mat that already has the right size and type
// is reused by create() and by OpenCV functions writing into it.
//
// Thread safe: each lease is exclusive; the pool holds as many objects as
// were ever leased at once (one per concurrent frame).
//
//   static ScratchPool<Buffers> pool;
//   ScratchPool<Buffers>::Lease lease = pool.Acquire();
//   lease->image.create(...);   // returned to the pool when `lease` dies

#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace org::detect {

template <typename T>
class ScratchPool {
 public:
  class Lease {
   public:
    Lease() = default;
    Lease(ScratchPool* pool, std::unique_ptr<T> object) : pool_(pool), object_(std::move(object)) {}
    Lease(Lease&& other) noexcept = default;
    Lease& operator=(Lease&& other) noexcept {
      if (this != &other) {
        Release();
        pool_ = other.pool_;
        object_ = std::move(other.object_);
      }
      return *this;
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() { Release(); }
    T* operator->() const { return object_.get(); }
    T& operator*() const { return *object_; }
    T* get() const { return object_.get(); }

   private:
    void Release() {
      if (pool_ && object_) pool_->Return(std::move(object_));
    }
    ScratchPool* pool_ = nullptr;
    std::unique_ptr<T> object_;
  };

  Lease Acquire() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        std::unique_ptr<T> object = std::move(free_.back());
        free_.pop_back();
        return Lease(this, std::move(object));
      }
    }
    return Lease(this, std::make_unique<T>());
  }

 private:
  void Return(std::unique_ptr<T> object) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(object));
  }
  std::mutex mutex_;
  std::vector<std::unique_ptr<T>> free_;
};

}  // namespace org::detect

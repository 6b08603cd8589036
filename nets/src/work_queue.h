/*
 * pcl_dss: Deep Sliding Shapes as PCL-style pipeline stages.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

// Private to pcl_dss_nets (the RPN and ORN trainers): items k = first, first + 1, ... made on worker threads at most
// `capacity` ahead of the consumer, handed out in order.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace pcl {
namespace dss {
namespace nets_detail {

template <typename T> class OrderedWorkQueue
{
public:
  /** \a make (k, worker) builds item k on worker thread \a worker (0 .. threads - 1). */
  OrderedWorkQueue (std::function<T (std::int64_t, int)> make, int threads, int capacity, std::int64_t first)
      : make_ (std::move (make)), capacity_ (capacity < 1 ? 1 : capacity), next_ (first), consumed_ (first)
  {
    for (int w = 0; w < (threads < 1 ? 1 : threads); ++w)
      workers_.emplace_back ([this, w] { run (w); });
  }
  ~OrderedWorkQueue ()
  {
    {
      std::lock_guard<std::mutex> lk (m_);
      stop_ = true;
    }
    cv_.notify_all ();
    for (auto& t : workers_)
      t.join ();
  }
  OrderedWorkQueue (const OrderedWorkQueue&) = delete;
  OrderedWorkQueue&
  operator= (const OrderedWorkQueue&)
      = delete;

  /** The next item (in order); rethrows the exception its worker hit. */
  T
  take ()
  {
    std::unique_lock<std::mutex> lk (m_);
    const std::int64_t k = consumed_;
    cv_.wait (lk, [&] { return ready_.count (k) || errors_.count (k); });
    ++consumed_;
    cv_.notify_all ();
    if (errors_.count (k))
      std::rethrow_exception (errors_[k]);
    T item = std::move (ready_[k]);
    ready_.erase (k);
    return item;
  }

private:
  void
  run (int worker)
  {
    for (;;) {
      std::int64_t k;
      {
        std::unique_lock<std::mutex> lk (m_);
        cv_.wait (lk, [&] { return stop_ || next_ < consumed_ + capacity_; });
        if (stop_)
          return;
        k = next_++;
      }
      try {
        T item = make_ (k, worker);
        std::lock_guard<std::mutex> lk (m_);
        ready_.emplace (k, std::move (item));
      } catch (...) {
        std::lock_guard<std::mutex> lk (m_);
        errors_.emplace (k, std::current_exception ());
      }
      cv_.notify_all ();
    }
  }

  std::function<T (std::int64_t, int)> make_;
  const std::int64_t capacity_;
  std::int64_t next_, consumed_;
  bool stop_ = false;
  std::map<std::int64_t, T> ready_;
  std::map<std::int64_t, std::exception_ptr> errors_;
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::thread> workers_;
};

} // namespace nets_detail
} // namespace dss
} // namespace pcl

#pragma once
// Small parallel loops over independent items: one index at a time, handed out as threads
// come free (the candidate planes of the anchors: uneven work), or in one contiguous range
// per thread (the vertices of a skin: even work, many items). Results do not depend on the
// number of threads: each index is computed on its own.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace sketchbone {

/// Calls body(i) for i in [0, n), on up to `threads` threads (0: one per core).
template <class Body>
void parallel_for(std::size_t n, const Body& body, unsigned threads = 0) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, n));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) body(i);
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

/// Calls body(lo, hi) over [0, n) split into one contiguous range per thread (0: one per
/// core); below `min_parallel` items, once on the calling thread.
template <class Body>
void parallel_for_ranges(std::size_t n, const Body& body, unsigned threads = 0,
                         std::size_t min_parallel = 4096) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  if (n < min_parallel) threads = 1;
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, n > 0 ? n : 1));
  if (threads <= 1) {
    body(std::size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + threads - 1) / threads;
  for (unsigned t = 1; t < threads; ++t) {
    const std::size_t lo = std::min(n, t * chunk), hi = std::min(n, lo + chunk);
    pool.emplace_back([&body, lo, hi] { body(lo, hi); });
  }
  body(0, std::min(n, chunk));
  for (auto& th : pool) th.join();
}

}  // namespace sketchbone

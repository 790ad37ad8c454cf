#pragma once
// Calendar queue of scheduled events (R. Brown, Comm. ACM 31, 1988): a window of nb
// time buckets of width w ahead of the current one and an unsorted list for events beyond
// it. Scheduling an event writes to the tail of one bucket, which stays in cache; only the
// current bucket is ever sorted (once, when it is reached; entries scheduled into it after
// that go to a small heap beside it).
// At N = 10^6 the indexed heap this replaces spent most of its time on DRAM misses along
// sift paths (measured: docs/performance.md).
//
// Pop order is the strict total order (t, id), so it does not depend on the bucket width,
// on when buckets were re-tuned, or on entries that no longer count: a checkpoint that
// stores only the current events resumes bit-identically.
//
// Entries are not removed when a particle is re-predicted; the caller recognises superseded
// ones by their tag (the engine: the particle's collision count when it was scheduled).
#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "engine/prefetch.hpp"

namespace roughgas::engine {

struct Event {
  double t;
  std::int32_t id;
  std::uint32_t tag;  // the caller's: the engine keeps id's collision count and the kind
};
static_assert(sizeof(Event) == 16);

// Pop order: time, then id.
struct EventEarlier {
  bool operator()(const Event& a, const Event& b) const {
    return a.t < b.t || (a.t == b.t && a.id < b.id);
  }
};
// The reverse, which makes the std heap functions a min-heap.
struct EventLater {
  bool operator()(const Event& a, const Event& b) const { return EventEarlier{}(b, a); }
};

class EventCalendar {
 public:
  // Empties the calendar and picks the bucket count for about n particles.
  void reset(std::size_t n) {
    nb_ = std::clamp<std::size_t>(std::bit_floor(std::max<std::size_t>(n / 64, 1)), 16, 1024);
    clear();
  }
  // Also returns the memory (a clear is rare: rebuilds and re-tunes). Until the next rebuild
  // the calendar is untuned: pushes collect beyond the window, and the first top() tunes
  // the buckets to them.
  void clear() {
    head_.assign(nb_, Head{-1, 0});
    tails_ = std::vector<Chunk>(nb_);
    slabs_.clear();
    next_ = std::vector<std::int32_t>();
    free_ = -1;
    chunks_ = 0;
    cur_ = std::vector<Event>();  // (`= {}` would keep the capacity)
    late_ = std::vector<Event>();
    tmp_ = std::vector<Event>();
    keys_ = std::vector<std::uint32_t>();
    count_ = std::vector<std::uint32_t>();
    far_ = std::deque<Event>();
    pos_ = 0;
    size_ = in_buckets_ = 0;
    t0_ = 0, inv_w_ = 0;  // every x = 0, beyond the window [k_, k_ + nb)
    k_ = -static_cast<std::int64_t>(nb_);
    scan_at_ = 0;
  }

  // Replaces the content by `events` and tunes the bucket width to them.
  void rebuild(std::span<const Event> events) {
    clear();
    tune(events);
    for (const Event& e : events) push(e);
    // The first bucket went to the late heap: sort it instead, so ahead() sees it.
    cur_.swap(late_);
    std::sort(cur_.begin(), cur_.end(), EventEarlier{});
  }

  // e.t must be finite (the engine never schedules what will not happen).
  void push(const Event& e) {
    assert(std::isfinite(e.t));
    ++size_;
    const double x = (e.t - t0_) * inv_w_;
    if (x < static_cast<double>(k_ + 1)) {
      late_.push_back(e);
      std::push_heap(late_.begin(), late_.end(), EventLater{});
    } else if (x < static_cast<double>(k_ + static_cast<std::int64_t>(nb_))) {
      append(static_cast<std::size_t>(static_cast<std::int64_t>(x)) & (nb_ - 1), e);
      ++in_buckets_;
    } else {
      far_.push_back(e);
    }
  }

  // The earliest entry, or nullptr when there is none. May move to the next bucket.
  const Event* top() {
    while (pos_ == cur_.size() && late_.empty()) {
      if (size_ == 0) return nullptr;
      advance();
    }
    return top_is_late() ? &late_.front() : &cur_[pos_];
  }
  // Removes the entry top() returned.
  void pop() {
    if (top_is_late()) {
      std::pop_heap(late_.begin(), late_.end(), EventLater{});
      late_.pop_back();
    } else {
      ++pos_;
    }
    --size_;
  }

  // The next (up to) k entries of the current bucket in pop order, current or superseded,
  // for prefetching; entries scheduled into the bucket after it was sorted are not seen.
  std::span<const Event> ahead(std::size_t k) const {
    return {cur_.data() + pos_, std::min(k, cur_.size() - pos_)};
  }

  // Every entry, current or superseded, in no particular order.
  template <class F>
  void for_each(F&& f) const {
    for (std::size_t k = pos_; k < cur_.size(); ++k) f(cur_[k]);
    for (const Event& e : late_) f(e);
    for (const Event& e : far_) f(e);
    for (std::size_t b = 0; b < nb_; ++b) {
      for (int m = 0; m < head_[b].fill; ++m) f(tails_[b].e[m]);
      for (std::int32_t c = head_[b].full; c >= 0; c = next_[static_cast<std::size_t>(c)])
        for (const Event& e : chunk(c).e) f(e);
    }
  }

  std::size_t size() const { return size_; }
  std::size_t bytes() const {
    return (slabs_.size() * kSlab + tails_.capacity()) * sizeof(Chunk) +
           head_.capacity() * sizeof(Head) + next_.capacity() * sizeof(std::int32_t) +
           (cur_.capacity() + tmp_.capacity() + late_.capacity() + far_.size() + 64) *
               sizeof(Event) +
           (keys_.capacity() + count_.capacity()) * sizeof(std::uint32_t);
  }
  std::uint64_t retunes() const { return retunes_; }

 private:
  static constexpr int kChunkEvents = 16;   // 256 bytes: four cache lines
  static constexpr std::size_t kSlab = 16;  // chunks per allocation (4 KB)
  struct alignas(64) Chunk {
    Event e[kChunkEvents];
  };
  // A bucket: its newest full chunk and how full its tail is. Kept apart from the chunks
  // so that scheduling reads only this small, cached array.
  struct Head {
    std::int32_t full;
    std::int32_t fill;
  };
  static_assert(sizeof(Chunk) == 256);
  static constexpr double kSpan = 4.0;  // window = kSpan x median time to the events
  static constexpr std::size_t kMedianSample = 65536;

  Chunk& chunk(std::int32_t c) {
    return slabs_[static_cast<std::size_t>(c) / kSlab][static_cast<std::size_t>(c) % kSlab];
  }
  const Chunk& chunk(std::int32_t c) const {
    return slabs_[static_cast<std::size_t>(c) / kSlab][static_cast<std::size_t>(c) % kSlab];
  }
  std::int32_t new_chunk() {
    std::int32_t c = free_;
    if (c >= 0) {
      free_ = next_[static_cast<std::size_t>(c)];
    } else {
      if (chunks_ == slabs_.size() * kSlab) {
        slabs_.push_back(std::make_unique<Chunk[]>(kSlab));
        next_.resize(slabs_.size() * kSlab);
      }
      c = static_cast<std::int32_t>(chunks_++);
    }
    return c;
  }
  // Scheduling writes to the bucket's tail, and the tails sit side by side (nb x 256 bytes),
  // so they stay in cache and in the TLB at large N (a push was a TLB miss when each tail
  // was a chunk somewhere in the slabs). A full tail is copied to a chunk.
  void append(std::size_t slot, const Event& e) {
    Head& h = head_[slot];
    if (h.fill == kChunkEvents) {
      const std::int32_t fresh = new_chunk();
      chunk(fresh) = tails_[slot];
      next_[static_cast<std::size_t>(fresh)] = h.full;
      h = Head{fresh, 0};
    }
    tails_[slot].e[h.fill++] = e;
  }
  bool top_is_late() const {
    return !late_.empty() && (pos_ == cur_.size() || EventEarlier{}(late_.front(), cur_[pos_]));
  }
  // Makes bucket `slot` the current one (the old one is used up), sorted; frees its chunks.
  void drain(std::size_t slot) {
    tmp_.assign(tails_[slot].e, tails_[slot].e + head_[slot].fill);
    std::int32_t c = head_[slot].full;
    head_[slot] = Head{-1, 0};
    while (c >= 0) {
      const std::int32_t next = next_[static_cast<std::size_t>(c)];
      if (next >= 0) prefetch(&chunk(next));
      tmp_.insert(tmp_.end(), std::begin(chunk(c).e), std::end(chunk(c).e));
      next_[static_cast<std::size_t>(c)] = free_;
      free_ = c;
      c = next;
    }
    in_buckets_ -= tmp_.size();
    sort_by_subbucket();
    pos_ = 0;
  }

  // Sorts tmp_ (one bucket, floor(x) = k_ for all) into cur_: a counting sort on
  // floor(frac(x) m) with m about n / 2, then each sub-bucket on its own. The key never
  // decreases with t (every step of it rounds monotonically), so the order is exactly that
  // of EventEarlier; O(n) instead of std::sort's n log n, which was a sixth of the time at
  // N = 11025 (perf).
  void sort_by_subbucket() {
    const std::size_t n = tmp_.size();
    const std::size_t m = std::max<std::size_t>(n / 2, 1);
    const double scale = static_cast<double>(m), k = static_cast<double>(k_);
    keys_.resize(n);
    count_.assign(m + 1, 0);
    for (std::size_t a = 0; a < n; ++a) {
      const double f = ((tmp_[a].t - t0_) * inv_w_ - k) * scale;
      const auto key = static_cast<std::uint32_t>(
          std::clamp(f, 0.0, static_cast<double>(m - 1)));  // (clamp: rounding at the ends)
      keys_[a] = key;
      ++count_[key + 1];
    }
    for (std::size_t b = 0; b < m; ++b) count_[b + 1] += count_[b];
    cur_.resize(n);
    for (std::size_t a = 0; a < n; ++a) cur_[count_[keys_[a]]++] = tmp_[a];
    // count_[b] is now the end of sub-bucket b.
    std::size_t start = 0;
    for (std::size_t b = 0; b < m; ++b) {
      const std::size_t end = count_[b];
      if (end - start > 16) {
        std::sort(cur_.begin() + static_cast<std::ptrdiff_t>(start),
                  cur_.begin() + static_cast<std::ptrdiff_t>(end), EventEarlier{});
      } else {
        for (std::size_t a = start + 1; a < end; ++a) {
          const Event e = cur_[a];
          std::size_t z = a;
          for (; z > start && EventEarlier{}(e, cur_[z - 1]); --z) cur_[z] = cur_[z - 1];
          cur_[z] = e;
        }
      }
      start = end;
    }
  }

  // Steps to the next bucket (the heap is empty and entries remain).
  void advance() {
    if (in_buckets_ == 0) {
      // Window exhausted, everything is beyond it: restart the window at the earliest.
      retune();
      return;
    }
    ++k_;
    if (k_ >= scan_at_) {
      scan_far();
      if (far_.size() > size_ / 2) {  // the window has become too short: widen it
        retune();
        return;
      }
    }
    drain(static_cast<std::size_t>(k_) & (nb_ - 1));
  }

  // Moves the far entries that the window now reaches into their buckets.
  void scan_far() {
    scan_at_ = k_ + static_cast<std::int64_t>(nb_ / 2);
    const double end = static_cast<double>(k_ + static_cast<std::int64_t>(nb_));
    std::size_t kept = 0;
    for (std::size_t m = 0; m < far_.size(); ++m) {
      const Event e = far_[m];
      if ((e.t - t0_) * inv_w_ < end) {
        --size_;
        push(e);
      } else {
        far_[kept++] = e;
      }
    }
    far_.resize(kept);
  }

  // Re-tunes the width to the current entries and re-inserts them. The entries are gathered
  // in far_, tuned to there and re-inserted from its front (a deque frees its blocks as it
  // empties), so they are held at most twice, not three and a half times (a copy, the
  // median's times, the new buckets); at the first pop, where every entry waits in far_,
  // about once: 10^7 particles took 400 MB more there before.
  // Rare (window exhausted or too short): kept out of line, away from the event loop's code.
  [[gnu::noinline, gnu::cold]] void retune() {
    ++retunes_;
    for (std::size_t k = pos_; k < cur_.size(); ++k) far_.push_back(cur_[k]);
    for (const Event& e : late_) far_.push_back(e);
    cur_ = std::vector<Event>();
    late_ = std::vector<Event>();
    for (std::size_t b = 0; b < nb_; ++b) {
      for (int m = 0; m < head_[b].fill; ++m) far_.push_back(tails_[b].e[m]);
      for (std::int32_t c = head_[b].full; c >= 0; c = next_[static_cast<std::size_t>(c)])
        for (const Event& e : chunk(c).e) far_.push_back(e);
      head_[b] = Head{-1, 0};
    }
    std::deque<Event> all;
    all.swap(far_);
    const std::size_t n = all.size();
    clear();
    tune(all);
    for (std::size_t m = 0; m < n; ++m) {
      push(all.front());
      all.pop_front();
    }
    cur_.swap(late_);
    std::sort(cur_.begin(), cur_.end(), EventEarlier{});
  }

  // Origin at the earliest entry; the window spans kSpan median times to the entries. The
  // median is that of every stride-th entry (at most kMedianSample of them): the width only
  // sets the speed, never the order, and a full copy is 80 MB at N = 10^7.
  template <class Events>
  void tune(const Events& events) {
    if (events.empty()) return;
    double t_min = events[0].t;
    for (const Event& e : events) t_min = std::min(t_min, e.t);
    const std::size_t stride = std::max<std::size_t>(events.size() / kMedianSample, 1);
    std::vector<double> dt;
    dt.reserve(events.size() / stride + 1);
    for (std::size_t m = 0; m < events.size(); m += stride) dt.push_back(events[m].t - t_min);
    const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
    std::nth_element(dt.begin(), mid, dt.end());
    double span = kSpan * *mid;
    if (!(span > 0)) span = *std::max_element(dt.begin(), dt.end());
    if (!(span > 0) || !std::isfinite(span)) span = 1.0;
    t0_ = t_min;
    inv_w_ = 1.0 / std::max(span / static_cast<double>(nb_), 1e-300);  // 1 / bucket width
    k_ = 0;
    scan_at_ = static_cast<std::int64_t>(nb_ / 2);
  }

  std::size_t nb_ = 16;
  std::vector<Head> head_;
  std::vector<Chunk> tails_;                     // per bucket: the chunk being filled
  std::vector<std::unique_ptr<Chunk[]>> slabs_;  // chunk storage, never moved
  std::vector<std::int32_t> next_;  // per chunk: the bucket's previous (full) chunk, or -1
  std::size_t chunks_ = 0;
  std::int32_t free_ = -1;
  std::vector<Event> cur_;  // the current bucket, sorted; entries before pos_ are gone
  std::size_t pos_ = 0;
  std::vector<Event> tmp_;  // drain's scratch: the bucket before sorting
  std::vector<std::uint32_t> keys_, count_;
  std::vector<Event> late_;  // scheduled into the current bucket after it was sorted: a heap
  std::deque<Event> far_;    // beyond the window (a deque: no doubling slack)
  std::size_t size_ = 0, in_buckets_ = 0;
  double t0_ = 0, inv_w_ = 0;
  std::int64_t k_ = 0, scan_at_ = 8;  // current absolute bucket; next far scan
  std::uint64_t retunes_ = 0;
};

}  // namespace roughgas::engine

#pragma once
// Indexed d-ary min-heap of one event per particle. The time and the kind of the event live
// inside the heap nodes so sifting and popping never touch per-particle arrays; pos[id]
// locates a particle's node.
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <vector>

namespace roughgas::engine {

struct HeapNode {
  double t;
  std::int32_t id;
  std::int32_t what = -5;  // >= 0: collision partner; < 0: engine event code (fills 16 bytes)
};

// Cache-line aligned storage, so that (with the offset below) the D = 4 children of a node
// are exactly one 64-byte line.
template <class T>
struct LineAllocator {
  using value_type = T;
  LineAllocator() = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{64}));
  }
  void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{64}); }
  friend bool operator==(const LineAllocator&, const LineAllocator&) { return true; }
};

template <int D>
class EventHeap {
 public:
  void reset(int n, double t) {
    buf_.assign(static_cast<std::size_t>(n) + kOff, HeapNode{t, 0, -5});
    pos_.resize(static_cast<std::size_t>(n));
    size_ = n;
    for (int i = 0; i < n; ++i) {
      node(i).id = i;
      pos_[static_cast<std::size_t>(i)] = i;
    }
  }
  const HeapNode& top() const { return node(0); }
  // The probable next event once the top and `partner` (the top's collision partner, whose
  // mirrored event is also due now) are re-keyed: the earliest of the top's children other
  // than the partner and of the partner's children. A prefetching hint, nothing more.
  const HeapNode& next_hint(int partner) const {
    if (size_ < 1 + D * (D + 1)) return node(0);
    const int skip = partner >= 0 ? pos_[static_cast<std::size_t>(partner)] : -1;
    const HeapNode* best = nullptr;
    for (int c = 1; c <= D; ++c) {
      if (c == skip) {
        for (int g = D * c + 1; g <= D * c + D; ++g)
          if (!best || node(g).t < best->t) best = &node(g);
      } else if (!best || node(c).t < best->t) {
        best = &node(c);
      }
    }
    return *best;
  }
  bool empty() const { return size_ == 0; }
  double time_of(int id) const { return node(pos_[static_cast<std::size_t>(id)]).t; }

  void update(int id, double t, std::int32_t what) {
    const int k = pos_[static_cast<std::size_t>(id)];
    const double old = node(k).t;
    if (t < old) {
      up(k, HeapNode{t, id, what});
    } else {
      down(k, HeapNode{t, id, what});
    }
  }
  void prefetch_slot(int id) const { __builtin_prefetch(&pos_[static_cast<std::size_t>(id)]); }
  // The node itself (call once pos[id] is likely cached).
  void prefetch_node(int id) const {
    __builtin_prefetch(&node(pos_[static_cast<std::size_t>(id)]));
  }
  // Moves the whole time axis (clock re-basing).
  void shift(double dt) {
    for (int k = 0; k < size_; ++k) node(k).t -= dt;
  }
  // Renames ids and partners after particles are renumbered: new_of[old] = new.
  void rename(const std::vector<std::int32_t>& new_of) {
    for (int k = 0; k < size_; ++k) {
      HeapNode& n = node(k);
      n.id = new_of[static_cast<std::size_t>(n.id)];
      if (n.what >= 0) n.what = new_of[static_cast<std::size_t>(n.what)];
      pos_[static_cast<std::size_t>(n.id)] = k;
    }
  }
  // The nodes in heap order (checkpoints).
  std::span<const HeapNode> nodes() const {
    return {buf_.data() + kOff, static_cast<std::size_t>(size_)};
  }
  void set_nodes(std::span<const HeapNode> in) {
    buf_.assign(in.size() + kOff, HeapNode{0.0, 0, -5});
    for (std::size_t k = 0; k < in.size(); ++k) buf_[k + kOff] = in[k];
    size_ = static_cast<int>(in.size());
  }
  std::vector<std::int32_t>& pos() { return pos_; }
  const std::vector<std::int32_t>& pos() const { return pos_; }
  std::size_t bytes() const {
    return buf_.capacity() * sizeof(HeapNode) + pos_.capacity() * sizeof(std::int32_t);
  }
  // True when the heap property and the index hold (tests, checkpoint validation).
  bool valid() const {
    const auto n = static_cast<std::size_t>(size_);
    if (pos_.size() != n) return false;
    for (int k = 0; k < size_; ++k) {
      const HeapNode& e = node(k);
      if (e.id < 0 || static_cast<std::size_t>(e.id) >= n) return false;
      if (e.what < -5 || e.what >= static_cast<std::int64_t>(n)) return false;
      if (pos_[static_cast<std::size_t>(e.id)] != k) return false;
      if (k > 0 && node((k - 1) / D).t > e.t) return false;
    }
    return true;
  }

 private:
  // Node k lives at buf_[k + D - 1]: the children D k + 1 .. D k + D then start at a
  // multiple of D, one cache line for D = 4.
  static constexpr std::size_t kOff = D - 1;
  static constexpr int kPrefetchFrom = 16384;
  HeapNode& node(int k) { return buf_[static_cast<std::size_t>(k) + kOff]; }
  const HeapNode& node(int k) const { return buf_[static_cast<std::size_t>(k) + kOff]; }

  void place(int k, const HeapNode& n) {
    node(k) = n;
    pos_[static_cast<std::size_t>(n.id)] = k;
  }
  void up(int k, HeapNode n) {
    while (k > 0) {
      const int p = (k - 1) / D;
      if (!(n.t < node(p).t)) break;
      place(k, node(p));
      k = p;
    }
    place(k, n);
  }
  // Index of the smallest of the D children starting at `first` (all present). Written as
  // selects, not branches: which child wins is unpredictable.
  int min_child(int first) const {
    const HeapNode* c = &node(first);
    if constexpr (D == 4) {
      const int a = c[1].t < c[0].t ? 1 : 0;
      const int b = c[3].t < c[2].t ? 3 : 2;
      return first + (c[b].t < c[a].t ? b : a);
    } else {
      int best = 0;
      for (int m = 1; m < D; ++m) best = c[m].t < c[best].t ? m : best;
      return first + best;
    }
  }
  void down(int k, HeapNode n) {
    const int size = size_;
    for (;;) {
      const int first = D * k + 1;
      int best;
      if (first + D <= size) {
        // Deep levels are cache misses on a serial chain: fetch all grandchildren lines now
        // so the next level's comparison does not wait for memory. The top ~16k nodes
        // (256 KB) stay cached; prefetching there only costs instructions.
        const int gc = D * first + 1;
        if (gc >= kPrefetchFrom)
          for (int m = 0; m < D; ++m)
            if (gc + D * m < size) __builtin_prefetch(&node(gc + D * m));
        best = min_child(first);
      } else {
        if (first >= size) break;
        best = first;
        for (int c = first + 1; c < size; ++c)
          if (node(c).t < node(best).t) best = c;
      }
      if (!(node(best).t < n.t)) break;
      place(k, node(best));
      k = best;
    }
    place(k, n);
  }

  std::vector<HeapNode, LineAllocator<HeapNode>> buf_;
  std::vector<std::int32_t> pos_;
  int size_ = 0;
};

}  // namespace roughgas::engine

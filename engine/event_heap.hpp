#pragma once
// Indexed d-ary min-heap of one event time per particle. The times live inside the heap nodes
// so sifting never touches per-particle arrays; pos[id] locates a particle's node.
#include <cstdint>
#include <vector>

namespace roughgas::engine {

struct HeapNode {
  double t;
  std::int32_t id;
  std::int32_t pad = 0;  // keeps the node 16 bytes and its bytes defined for checkpoints
};

template <int D>
class EventHeap {
 public:
  void reset(int n, double t) {
    nodes_.assign(static_cast<std::size_t>(n), HeapNode{t, 0});
    pos_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      nodes_[static_cast<std::size_t>(i)].id = i;
      pos_[static_cast<std::size_t>(i)] = i;
    }
  }
  const HeapNode& top() const { return nodes_[0]; }
  bool empty() const { return nodes_.empty(); }
  double time_of(int id) const { return nodes_[static_cast<std::size_t>(pos_[id])].t; }

  void update(int id, double t) {
    const int k = pos_[static_cast<std::size_t>(id)];
    const double old = nodes_[static_cast<std::size_t>(k)].t;
    if (t < old) {
      up(k, HeapNode{t, id});
    } else {
      down(k, HeapNode{t, id});
    }
  }
  // Moves the whole time axis (clock re-basing).
  void shift(double dt) {
    for (auto& n : nodes_) n.t -= dt;
  }
  // Renames ids after particles are renumbered: new_of[old] = new.
  void rename(const std::vector<std::int32_t>& new_of) {
    for (std::size_t k = 0; k < nodes_.size(); ++k) {
      nodes_[k].id = new_of[static_cast<std::size_t>(nodes_[k].id)];
      pos_[static_cast<std::size_t>(nodes_[k].id)] = static_cast<std::int32_t>(k);
    }
  }
  std::vector<HeapNode>& nodes() { return nodes_; }
  std::vector<std::int32_t>& pos() { return pos_; }
  const std::vector<HeapNode>& nodes() const { return nodes_; }
  const std::vector<std::int32_t>& pos() const { return pos_; }
  // True when the heap property and the index hold (tests, checkpoint validation).
  bool valid() const {
    const std::size_t n = nodes_.size();
    if (pos_.size() != n) return false;
    for (std::size_t k = 0; k < n; ++k) {
      const auto id = nodes_[k].id;
      if (id < 0 || static_cast<std::size_t>(id) >= n) return false;
      if (pos_[static_cast<std::size_t>(id)] != static_cast<std::int32_t>(k)) return false;
      if (k > 0 && nodes_[(k - 1) / D].t > nodes_[k].t) return false;
    }
    return true;
  }

 private:
  void place(int k, const HeapNode& n) {
    nodes_[static_cast<std::size_t>(k)] = n;
    pos_[static_cast<std::size_t>(n.id)] = k;
  }
  void up(int k, HeapNode n) {
    while (k > 0) {
      const int p = (k - 1) / D;
      if (!(n.t < nodes_[static_cast<std::size_t>(p)].t)) break;
      place(k, nodes_[static_cast<std::size_t>(p)]);
      k = p;
    }
    place(k, n);
  }
  // Index of the smallest of the D children starting at `first` (all present). Written as
  // selects, not branches: which child wins is unpredictable.
  int min_child(int first) const {
    const HeapNode* c = &nodes_[static_cast<std::size_t>(first)];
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
    const int size = static_cast<int>(nodes_.size());
    for (;;) {
      const int first = D * k + 1;
      int best;
      if (first + D <= size) {
        best = min_child(first);
      } else {
        if (first >= size) break;
        best = first;
        for (int c = first + 1; c < size; ++c)
          if (nodes_[static_cast<std::size_t>(c)].t < nodes_[static_cast<std::size_t>(best)].t)
            best = c;
      }
      if (!(nodes_[static_cast<std::size_t>(best)].t < n.t)) break;
      place(k, nodes_[static_cast<std::size_t>(best)]);
      k = best;
    }
    place(k, n);
  }

  std::vector<HeapNode> nodes_;
  std::vector<std::int32_t> pos_;
};

}  // namespace roughgas::engine

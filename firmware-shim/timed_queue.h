// Things to happen at their own virtual times (frames and bytes to send, replies a device
// holds, input a delay fault holds back): in time order, and equal times in the order they
// were queued, so an echo stays before the reply it precedes and two frames of one instant
// leave as they were decided. The one queue type between the twins and the wire.
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <utility>

namespace lauv::shim {

template <class T>
class TimedQueue {
 public:
  // Behind everything queued at t_s already (a multimap inserts at the end of an equal range).
  void push(double t_s, T item) { items_.emplace(t_s, std::move(item)); }

  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  // The first item's time (infinity when empty).
  double next_time_s() const { return items_.empty() ? std::numeric_limits<double>::infinity() : items_.begin()->first; }
  const T& front() const { return items_.begin()->second; }
  // The first item and its time, taken out.
  std::pair<double, T> pop() {
    auto node = items_.extract(items_.begin());
    return {node.key(), std::move(node.mapped())};
  }
  // Every item due strictly before t_until_s, in order, to f(t_s, item).
  template <class F>
  void pop_before(double t_until_s, F&& f) {
    while (!items_.empty() && items_.begin()->first < t_until_s) {
      auto [t_s, item] = pop();
      f(t_s, std::move(item));
    }
  }
  void clear() { items_.clear(); }
  auto begin() const { return items_.begin(); }
  auto end() const { return items_.end(); }

 private:
  std::multimap<double, T> items_;
};

}  // namespace lauv::shim

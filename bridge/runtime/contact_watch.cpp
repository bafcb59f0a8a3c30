#include "runtime/contact_watch.h"

namespace lauv::bridge {

std::vector<sim::WorldContact> ContactWatch::started(const std::vector<sim::WorldContact>& contacts) {
  std::vector<sim::WorldContact> started;
  std::set<std::pair<int, int>> now_touching;
  for (const auto& c : contacts) {
    const std::pair<int, int> pair{c.body_a, c.body_b};
    now_touching.insert(pair);
    if (touching_.count(pair) != 0) continue;
    ++contacts_started_;
    started.push_back(c);
  }
  touching_ = std::move(now_touching);
  return started;
}

}  // namespace lauv::bridge

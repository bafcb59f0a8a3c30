// A small, fully specified random generator (xoshiro256** seeded by splitmix64, normals by
// Box-Muller), so that a seed gives the same samples on every machine and standard library.
#pragma once

#include <cstdint>
#include <string_view>

namespace lauv::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed);
  std::uint64_t next_u64();
  double uniform();  // [0, 1)
  double normal();   // mean 0, standard deviation 1

 private:
  std::uint64_t s_[4];
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

// Independent stream seeds for named channels from one run seed.
std::uint64_t derive_seed(std::uint64_t run_seed, std::string_view channel_name);

}  // namespace lauv::sim

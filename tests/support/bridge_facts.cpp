#include "bridge_facts.h"

#include <chrono>
#include <thread>

#include "child_process.h"
#include "run_command.h"
#include "test_can_socket.h"
#include "test_paths.h"

namespace lauv::test {

nlohmann::json ctl_result(const std::string& run_dir, const std::string& command) {
  const auto r = run_command(binary_path("lauv-hil") + " ctl --run-dir " + run_dir + " --json " + command);
  if (r.exit_code != 0) return nullptr;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  if (j.is_discarded() || !j.contains("result")) return nullptr;
  return j["result"];
}

bool wait_until(const std::function<bool()>& pred, double timeout_s, double poll_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  return pred();
}

bool wait_for_sim_time(const std::string& run_dir, double t_sim_s, double timeout_s) {
  return wait_until(
      [&] {
        const auto s = ctl_result(run_dir, "status");
        return s.is_object() && s.contains("t_sim_s") && s["t_sim_s"].get<double>() >= t_sim_s;
      },
      timeout_s);
}

bool wait_for_sim_time_to_advance(const std::string& run_dir, double dt_s, double timeout_s) {
  const auto now = ctl_result(run_dir, "status");
  if (!now.is_object() || !now.contains("t_sim_s")) return false;
  return wait_for_sim_time(run_dir, now["t_sim_s"].get<double>() + dt_s, timeout_s);
}

bool wait_for_text(const std::string& path, const std::string& text, double timeout_s) {
  return wait_until([&] { return read_file(path).find(text) != std::string::npos; }, timeout_s, 0.02);
}

bool wait_for_operational(TestCanSocket& bus, std::uint32_t heartbeat_id, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    const double left_s = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    const auto f = bus.receive_id(heartbeat_id, left_s);
    if (f && f->len >= 1 && f->data[0] == 1) return true;
  }
  return false;
}

}  // namespace lauv::test

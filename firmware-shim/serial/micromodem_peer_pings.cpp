// The Micro-Modem twin's two-way pings of other vehicles' modems (a world of several vehicles).
// Both vehicles move, so each leg is solved on the true tracks: the query leaves our transducer
// at t_query and meets the peer where c (t - t_query) = |p_peer(t) - p_tx(t_query)|; the peer
// replies after its turnaround and the reply meets us where c (t - t_bounce) = |p_self(t) -
// p_peer(t_hit)|. The tracks are known at each step's time (the DeviceWorld), straight in between,
// so a leg is solved on the segment from the previous step to this one: a crossing is found once
// the step after it is known, and its line leaves at most one step after the wavefront arrived
// (the travel time it reports is exact).
#include <algorithm>

#include <fmt/format.h>

#include "micromodem_twin.h"

namespace lauv::shim {

namespace {
bool is_address(int v) { return v >= 0 && v <= 127; }

const AcousticPeer* find_peer(const std::vector<AcousticPeer>& peers, const std::string& vehicle, int address) {
  for (const auto& p : peers)
    if (p.vehicle == vehicle && p.address == address) return &p;
  return nullptr;
}
}  // namespace

void MicroModemTwin::start_peer_ping(const AcousticPeer& peer, int source_address, double t_query_s,
                                     double t_deadline_s) {
  PeerPing ping;
  ping.vehicle = peer.vehicle;
  ping.address = peer.address;
  ping.source_address = source_address;
  ping.t_query_s = t_query_s;
  ping.t_deadline_s = t_deadline_s;
  ping.fate = draw_reply_fate(t_query_s, fmt::format("modem {} ({})", peer.address, peer.vehicle));
  peer_pings_.push_back(ping);
}

void MicroModemTwin::advance_peer_pings(double t_s, const DeviceWorld& world) {
  next_sample_.valid = true;
  next_sample_.t_s = t_s;
  next_sample_.transducer_ned_m = transducer_ned_m(world.truth);
  next_sample_.peers.assign(world.acoustic_peers.begin(), world.acoustic_peers.end());
  // The first sample, or time going back: this step alone is the segment.
  const bool segment_known = last_sample_.valid && last_sample_.t_s <= t_s;
  const AcousticSample& from = segment_known ? last_sample_ : next_sample_;
  const double c = std::max(1.0, world.environment.sound_speed_m_s);
  for (auto& ping : peer_pings_) {
    follow_peer_ping(ping, from, next_sample_, c);
    if (ping.reported) continue;
    if (ping.leg == PeerPing::Leg::kHeard && ping.t_arrival_s <= ping.t_deadline_s) {
      const double t_heard = ping.t_arrival_s + ping.fate.detection_jitter_s;
      const double one_way_s = (t_heard - ping.t_query_s - params_.modem_turnaround_s) / 2.0;
      // Never before the wavefront is physically there, whatever the detection jitter says.
      queue(std::max(ping.t_arrival_s, t_heard),
            fmt::format("CAMPR,{},{},{}", ping.address, address(), nmea::fixed(one_way_s, 4)));
      ping.reported = true;
    } else if (ping.leg == PeerPing::Leg::kHeard || ping.t_deadline_s <= t_s) {
      log_event(t_s, "lbl_no_reply", fmt::format("modem {} ({})", ping.address, ping.vehicle));
      ping.reported = true;
      if (ping.leg == PeerPing::Leg::kBack) ping.leg = PeerPing::Leg::kSilent;  // nobody listens any more
    }
  }
  // A ping lives on past our timeout until the peer has heard it (or it cannot).
  std::erase_if(peer_pings_, [](const PeerPing& p) {
    return p.reported && (p.leg == PeerPing::Leg::kHeard || p.leg == PeerPing::Leg::kSilent);
  });
  std::swap(last_sample_, next_sample_);
}

void MicroModemTwin::follow_peer_ping(PeerPing& ping, const AcousticSample& from, const AcousticSample& to,
                                      double c_m_s) {
  using Leg = PeerPing::Leg;
  const sim::LinearTrack self{from.t_s, to.t_s, from.transducer_ned_m, to.transducer_ned_m};
  const double reach_s = params_.max_range_m / c_m_s;  // a front farther than max_range_m is too weak to detect
  if (ping.leg == Leg::kWaitingToSend) {
    if (ping.t_query_s > to.t_s) return;
    ping.query_from_ned_m = self.at(ping.t_query_s);
    ping.leg = Leg::kToPeer;
  }
  if (ping.leg == Leg::kToPeer) {
    const AcousticPeer* peer_now = find_peer(to.peers, ping.vehicle, ping.address);
    if (peer_now == nullptr) {
      log_event(to.t_s, "lbl_peer_gone", fmt::format("modem {} ({}) left the world", ping.address, ping.vehicle));
      ping.leg = Leg::kSilent;
      return;
    }
    const AcousticPeer* peer_before = find_peer(from.peers, ping.vehicle, ping.address);
    const sim::LinearTrack peer{from.t_s, to.t_s, (peer_before ? peer_before : peer_now)->transducer_ned_m,
                           peer_now->transducer_ned_m};
    const double t_limit = ping.t_query_s + reach_s;
    if (const auto t_hit = sim::wavefront_arrival_s(ping.query_from_ned_m, ping.t_query_s, c_m_s, peer, from.t_s,
                                               std::min(to.t_s, t_limit))) {
      ping.reply_from_ned_m = peer.at(*t_hit);
      ping.t_bounce_s = *t_hit + params_.modem_turnaround_s;
      pings_delivered_.push_back({ping.vehicle, ping.address, ping.source_address, *t_hit});
      // A dropout loses the reply on its way back: the peer did hear the query.
      ping.leg = ping.fate.lost || ping.reported ? Leg::kSilent : Leg::kBack;
    } else if (to.t_s >= t_limit) {
      log_event(to.t_s, "lbl_out_of_reach",
                fmt::format("modem {} ({}) beyond {:.0f} m", ping.address, ping.vehicle, params_.max_range_m));
      ping.leg = Leg::kSilent;
      return;
    }
  }
  if (ping.leg == Leg::kBack) {
    const double t_limit = ping.t_bounce_s + reach_s;
    if (const auto t_back = sim::wavefront_arrival_s(ping.reply_from_ned_m, ping.t_bounce_s, c_m_s, self, from.t_s,
                                                std::min(to.t_s, t_limit))) {
      ping.t_arrival_s = *t_back + ping.fate.extra_delay_s;
      ping.leg = Leg::kHeard;
    } else if (to.t_s >= t_limit) {
      log_event(to.t_s, "lbl_out_of_reach",
                fmt::format("reply of modem {} ({}) beyond {:.0f} m", ping.address, ping.vehicle, params_.max_range_m));
      ping.leg = Leg::kSilent;
    }
  }
}

std::vector<PingDelivery> MicroModemTwin::take_pings_delivered() {
  std::vector<PingDelivery> out;
  out.swap(pings_delivered_);
  std::stable_sort(out.begin(), out.end(),
                   [](const PingDelivery& a, const PingDelivery& b) { return a.t_arrival_s < b.t_arrival_s; });
  return out;
}

void MicroModemTwin::hear_ping(int source_address, int destination_address, double t_s) {
  if (!is_address(source_address) || !is_address(destination_address)) return;
  if (!booted(t_s)) {
    log_event(t_s, "ping_not_heard", fmt::format("from modem {}: booting", source_address));
    return;
  }
  if (destination_address != address()) {
    log_event(t_s, "ping_not_heard", fmt::format("from modem {} to {}, not us ({})", source_address,
                                                 destination_address, address()));
    return;
  }
  queue(t_s, fmt::format("CAMPA,{},{}", source_address, destination_address));
}

}  // namespace lauv::shim

// The WHOI Micro-Modem as DUNE's Sensors.MLBL drives it (micromodem-lbl.md): NVRAM
// configuration ($CCCFG -> $CACFG echo), $CAREV heartbeats, narrow-band transponder pings
// ($CCPNT -> $SNPNT at once, $SNTTA after the listening window), two-way modem pings
// ($CCMPC -> $CAMPC, then $CAMPR when the reply is heard), mini-packets and data frames
// ($CCMUC, $CCTXD/$CCCYC -> echoes, $CATXP, $CATXF), and what other nodes send us
// acoustically ($CAMUA, $CARXD). Acoustic replies are real wavefronts on the virtual clock:
// the query leaves the transducer, reaches the beacon, waits its turnaround and comes back;
// a reply exists only once it has arrived. In a world of several vehicles a $CCMPC may ping
// another vehicle's modem (DeviceWorld::acoustic_peers): both legs follow the moving vehicles,
// the ping's arrival at the peer is handed out (take_pings_delivered) for the bridge to pass to
// that vehicle's twin (hear_ping: $CAMPA). Every emitted line is a complete, checksummed
// "$...*HH\r\n" sentence (DUNE restarts its task on anything else).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "acoustic_node.h"
#include "acoustic_propagation.h"
#include "device_world.h"
#include "kinematics.h"
#include "nmea.h"
#include "random.h"
#include "serial_twin.h"

namespace lauv::shim {

constexpr int kMicroModemBeaconSlots = 8;  // world beacon ids 0..7 can be given an acoustic identity

struct MicroModemParams {
  double boot_time_s = 0.5;            // power-on until the modem parses commands ($CAREV INIT then)
  double reply_latency_s = 0.02;       // command to serial echo ("well under 100 ms")
  double heartbeat_period_s = 5.0;     // $CAREV,...,AUV (DUNE needs a line every 15 s)
  double utc_at_t0_s = 1797120000.0;   // the modem clock at virtual t = 0 (2026-12-13T00:00:00Z)
  double address = 1.0;                // SRC in NVRAM until DUNE configures it
  double turnaround_ms = 20.0;         // TAT in NVRAM until DUNE configures it
  double transponder_query_hz = 26000.0;
  double transponder_turnaround_s = 0.020;  // what the transponders really wait before replying
  double modem_turnaround_s = 0.020;   // remote Micro-Modems' fixed reply delay (known, removed)
  double modem_ping_timeout_s = 3.0;   // $CCMPC: no reply by then, nothing is reported
  double nb_report_delay_s = 0.05;     // $SNTTA this long after the $CCPNT listening timeout
  double max_range_m = 2000.0;         // acoustic reach: farther beacons never hear the query
  double dropout_probability = 0.0;    // a beacon's reply is lost
  double outlier_probability = 0.0;    // a reply comes by a longer (multipath) route
  double outlier_extra_s = 0.05;       // extra round-trip delay of a multipath reply
  double timing_noise_s = 2e-5;        // round-trip detection jitter, standard deviation
  double minipacket_tx_delay_s = 0.2;  // $CCMUC echo -> $CATXP
  double minipacket_duration_s = 0.5;  // $CATXP -> $CATXF
  double data_tx_delay_s = 0.3;        // $CCCYC echo -> $CATXP
  double data_frame_duration_s = 3.5;  // one 32-byte frame at rate 0
  double transducer_x_m = 0.0;         // transducer relative to the CB, body frame
  double transducer_y_m = 0.0;
  double transducer_z_m = 0.0;
  // Which world beacon (by id) answers which transponder reply frequency / modem address.
  std::array<double, kMicroModemBeaconSlots> beacon_reply_hz = {25000.0, 27000.0, 28000.0, 29000.0,
                                                                30000.0, 31000.0, 0.0,     0.0};
  std::array<double, kMicroModemBeaconSlots> beacon_modem_address = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

  template <class Visitor>
  void visit(Visitor& v) {
    v.number("boot_time_s", boot_time_s, 0.0, 60.0, "s", "power-on until the modem answers commands");
    v.number("reply_latency_s", reply_latency_s, 0.0, 1.0, "s", "command to its serial echo");
    v.number("heartbeat_period_s", heartbeat_period_s, 1.0, 14.0, "s", "$CAREV keep-alive period");
    v.number("utc_at_t0_s", utc_at_t0_s, 0.0, 4102444800.0, "s", "Unix time of the modem clock at virtual t = 0");
    v.number("address", address, 0.0, 127.0, "", "source address in NVRAM before DUNE sets SRC");
    v.number("turnaround_ms", turnaround_ms, 0.0, 1000.0, "ms", "TAT in NVRAM before DUNE sets it");
    v.number("transponder_query_hz", transponder_query_hz, 0.0, 50000.0, "Hz", "the transponders' query frequency");
    v.number("transponder_turnaround_s", transponder_turnaround_s, 0.0, 1.0, "s", "transponders' real reply delay");
    v.number("modem_turnaround_s", modem_turnaround_s, 0.0, 1.0, "s", "remote modems' reply delay");
    v.number("modem_ping_timeout_s", modem_ping_timeout_s, 0.1, 10.0, "s", "$CCMPC listening time");
    v.number("nb_report_delay_s", nb_report_delay_s, 0.0, 0.3, "s", "$SNTTA after the $CCPNT listen timeout");
    v.number("max_range_m", max_range_m, 1.0, 20000.0, "m", "beacons farther away do not answer");
    v.number("dropout_probability", dropout_probability, 0.0, 1.0, "", "a reply is lost");
    v.number("outlier_probability", outlier_probability, 0.0, 1.0, "", "a reply comes by a multipath route");
    v.number("outlier_extra_s", outlier_extra_s, 0.0, 2.0, "s", "extra round-trip delay of a multipath reply");
    v.number("timing_noise_s", timing_noise_s, 0.0, 0.01, "s", "round-trip detection jitter, standard deviation");
    v.number("minipacket_tx_delay_s", minipacket_tx_delay_s, 0.0, 1.0, "s", "mini-packet echo to $CATXP");
    v.number("minipacket_duration_s", minipacket_duration_s, 0.0, 1.0, "s", "$CATXP to $CATXF of a mini-packet");
    v.number("data_tx_delay_s", data_tx_delay_s, 0.0, 2.0, "s", "$CACYC echo to $CATXP");
    v.number("data_frame_duration_s", data_frame_duration_s, 0.0, 6.5, "s", "$CATXP to $CATXF of a data frame");
    v.number("transducer_x_m", transducer_x_m, -5.0, 5.0, "m", "transducer position, body x (forward) from the CB");
    v.number("transducer_y_m", transducer_y_m, -5.0, 5.0, "m", "transducer position, body y (starboard)");
    v.number("transducer_z_m", transducer_z_m, -5.0, 5.0, "m", "transducer position, body z (down)");
    static constexpr const char* kReplyKeys[kMicroModemBeaconSlots] = {
        "beacon0_reply_hz", "beacon1_reply_hz", "beacon2_reply_hz", "beacon3_reply_hz",
        "beacon4_reply_hz", "beacon5_reply_hz", "beacon6_reply_hz", "beacon7_reply_hz"};
    static constexpr const char* kAddressKeys[kMicroModemBeaconSlots] = {
        "beacon0_modem_address", "beacon1_modem_address", "beacon2_modem_address", "beacon3_modem_address",
        "beacon4_modem_address", "beacon5_modem_address", "beacon6_modem_address", "beacon7_modem_address"};
    for (int i = 0; i < kMicroModemBeaconSlots; ++i) {
      v.number(kReplyKeys[i], beacon_reply_hz[i], 0.0, 50000.0, "Hz",
               "transponder reply frequency of the world beacon with this id (0 = not a transponder)");
      v.number(kAddressKeys[i], beacon_modem_address[i], 0.0, 127.0, "",
               "Micro-Modem address of the world beacon with this id (0 = not a modem)");
    }
  }
};

// What the modem hears on the query of one beacon: the reply's wavefront on its way back
// (sim-core's round trip), and the error of its measured arrival.
struct AcousticReply : sim::BeaconRoundTrip {
  int beacon_id = -1;
  double detection_jitter_s = 0.0;  // error of the measured arrival time
};

// What a reply's fate was drawn to be at its query: always the same three draws per query.
struct ReplyFate {
  bool lost = false;                // dropout
  double extra_delay_s = 0.0;       // multipath: a longer route, really later
  double detection_jitter_s = 0.0;  // error of the measured arrival time
};

class MicroModemTwin : public SerialTwin, public AcousticNode {
 public:
  MicroModemTwin(const MicroModemParams& params, std::uint64_t seed, EventSink* events);
  int default_baud() const override { return 19200; }

  void receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) override;
  void advance(double t_s, double dt_s, const DeviceWorld& world) override;
  // Every step: the acoustic wavefronts it follows are sampled at each step's truth.
  double next_deadline_s() const override { return -kNoDeadline_s; }
  void on_port_reopened(double t_s) override;
  void on_baud_changed(int baud, double t_s) override;
  void reset(double t_s) override;

  // Another node's acoustic traffic reaching this modem (e.g. an abort from the ship).
  void hear_minipacket(int source_address, int destination_address, unsigned value, double t_s);
  void hear_data_frame(int source_address, int destination_address, const std::vector<std::uint8_t>& frame,
                       double t_s);
  // Another vehicle's $CCMPC reached this modem at t_s: $CAMPA,src,dst then (booted, addressed to us).
  // The reply itself is the pinging twin's business (it models our turnaround).
  void hear_ping(int source_address, int destination_address, double t_s) override;
  // The pings this modem's $CCMPC delivered to other vehicles since the last call, in arrival order.
  std::vector<PingDelivery> take_pings_delivered() override;
  AcousticNode* acoustic_node() override { return this; }

  int address() const override;
  sim::Vector3 transducer_ned_m(const sim::VehicleState& truth) const override;
  const std::map<std::string, long>& nvram() const { return nvram_; }
  static constexpr const char* kFirmwareVersion = "0.93.0.30";

 private:
  struct NarrowBandPing {
    double t_query_s;
    double listen_s;
    double t_report_s;
    std::array<AcousticReply, 4> replies{};  // beacon_id < 0: nobody answers that channel
  };
  struct ModemPing {
    int remote_address;
    double t_deadline_s;
    AcousticReply reply;
  };
  // A two-way ping of another vehicle's modem, leg by leg on the sampled tracks of both vehicles.
  struct PeerPing {
    enum class Leg { kWaitingToSend, kToPeer, kBack, kHeard, kSilent };
    std::string vehicle;
    int address = 0;
    int source_address = 0;
    double t_query_s = 0.0;
    double t_deadline_s = 0.0;
    ReplyFate fate;
    Leg leg = Leg::kWaitingToSend;
    sim::Vector3 query_from_ned_m = sim::Vector3::Zero();  // our transducer at t_query
    double t_bounce_s = 0.0;                               // the peer starts replying
    sim::Vector3 reply_from_ned_m = sim::Vector3::Zero();  // the peer's transducer when the query hit it
    double t_arrival_s = 0.0;
    bool reported = false;  // $CAMPR queued or lbl_no_reply logged
  };
  // Our transducer and the other vehicles' at one step's time.
  struct AcousticSample {
    bool valid = false;
    double t_s = 0.0;
    sim::Vector3 transducer_ned_m = sim::Vector3::Zero();
    std::vector<AcousticPeer> peers;
  };

  void handle_line(const nmea::Line& line, double t_s, const DeviceWorld& world);
  void handle_cfg(const std::vector<std::string>& f, double t_s);
  void handle_cfq(const std::vector<std::string>& f, double t_s);
  void handle_clk(const std::vector<std::string>& f, double t_s);
  void handle_pnt(const std::vector<std::string>& f, double t_s, const DeviceWorld& world);
  void handle_mpc(const std::vector<std::string>& f, double t_s, const DeviceWorld& world);
  void handle_muc(const std::vector<std::string>& f, double t_s);
  void handle_txd(const std::vector<std::string>& f, double t_s);
  void handle_cyc(const std::vector<std::string>& f, double t_s);
  void reply_error(double t_s, int code, const std::string& text);

  ReplyFate draw_reply_fate(double t_query_s, const std::string& who);
  AcousticReply query_beacon(int beacon_id, const sim::Vector3& beacon_ned_m, double t_query_s, double turnaround_s);
  void start_peer_ping(const AcousticPeer& peer, int source_address, double t_query_s, double t_deadline_s);
  void advance_peer_pings(double t_s, const DeviceWorld& world);
  void follow_peer_ping(PeerPing& ping, const AcousticSample& from, const AcousticSample& to, double c_m_s);
  void propagate(AcousticReply& reply, double t_s, double dt_s, const DeviceWorld& world) const;
  double acoustic_start_s(double t_s) const;  // the channel is free (one transmission at a time)
  void schedule_transmission(double t_s, double tx_delay_s, double duration_s, int nbytes);

  // The sentence with this body (between '$' and '*') starts leaving at t_s.
  void queue(double t_s, const std::string& body);
  double clock_utc_s(double t_s) const { return params_.utc_at_t0_s + clock_offset_s_ + t_s; }
  std::string hhmmss(double t_s, int decimals) const;
  bool booted(double t_s) const { return t_s >= power_on_s_ + params_.boot_time_s; }

  MicroModemParams params_;
  sim::Random random_;
  nmea::LineParser parser_;
  std::uint64_t parser_discarded_ = 0;
  std::map<std::string, long> nvram_;
  double clock_offset_s_ = 0.0;
  double power_on_s_ = 0.0;
  bool announced_boot_ = false;
  double next_heartbeat_s_ = 0.0;
  double channel_free_s_ = 0.0;
  std::vector<NarrowBandPing> nb_pings_;
  std::vector<ModemPing> modem_pings_;
  std::vector<PeerPing> peer_pings_;
  std::vector<PingDelivery> pings_delivered_;
  AcousticSample last_sample_;  // the previous step's: with this step's, one straight segment
  AcousticSample next_sample_;
  std::vector<std::uint8_t> pending_data_frame_;
};

}  // namespace lauv::shim

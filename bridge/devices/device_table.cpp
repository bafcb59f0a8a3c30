// The registry's rows: one line per twin (device_rows.h makes it). A new twin is its own
// files and a line here; its params, defaults and schema keys come from its Params type.
#include "devices/device_table.h"

#include "broom_twin.h"
#include "devices/device_rows.h"
#include "keller_twin.h"
#include "lbl_modem_twin.h"
#include "micromodem_twin.h"
#include "microstrain_3dm_gx3_twin.h"
#include "motor_controller_twin.h"
#include "nmea_gps_twin.h"
#include "scrtv4_twin.h"
#include "sensor_twins.h"
#include "servo_controller_twin.h"

namespace lauv::bridge {

std::vector<DeviceEntry> device_table() {
  using namespace rows;
  using namespace shim;
  return {
      // CAN twins (can-defs/lauv.dbc): key (id and seed stream), config section, DBC node, description.
      can_row<MotorControllerTwin, MotorControllerParams>("mcu", "motor_controller", "MCU", "thruster motor controller (MCU)"),
      can_row<ServoControllerTwin, ServoControllerParams, fin_count>("scu", "servo_controller", "SCU", "fin servo controller (SCU)"),
      can_row<AhrsTwin, SensorDeviceParams, ahrs_model, environment>("ahrs", "ahrs", "AHRS", "attitude and heading reference system"),
      can_row<DepthSensorTwin, SensorDeviceParams, depth_model, environment>("depth", "depth_sensor", "DEPTH", "pressure sensor"),
      can_row<LblModemTwin, LblModemParams>("lbl", "lbl_modem", "LBL", "LBL acoustic modem"),
      can_row<GpsTwin, SensorDeviceParams, gps_model, environment>("gps", "gps", "GPS", "GPS receiver"),
      // Serial twins (the real LAUV's devices), in the order their ports are opened: key (id,
      // section, logs), description, twin name, seed stream (none: draws no random numbers),
      // the device's baud, other short names.
      serial_row<BroomTwin, BroomParams>("broom", "BROOM motor controller", "broom", "", 115200),
      serial_row<Scrtv4Twin, Scrtv4Params>("scrtv4", "SCRTv4 servo controller", "scrtv4", "scrtv4", 115200),
      serial_row<KellerTwin, KellerParams, depth_model, environment>("keller", "Keller depth sensor", "keller", "keller", 9600),
      serial_row<Microstrain3dmGx3Twin, Microstrain3dmGx3Params, ahrs_model, environment>("ahrs", "MicroStrain 3DM-GX3 AHRS",
                                                                                         "ahrs", "gx3", 115200, {"gx3"}),
      with_acoustic_address<MicroModemParams>(
          serial_row<MicroModemTwin, MicroModemParams>("umodem", "WHOI Micro-Modem (LBL)", "micromodem", "umodem", 19200, {"micromodem"})),
      // 19200 as the spec's twin (nmea-gps.md); the config's default link runs at 57600 (gps-lc2m.ini).
      with_config_baud(serial_row<NmeaGpsTwin, NmeaGpsParams, gps_model, environment>("gps", "u-blox NMEA GPS", "gps", "gps-serial", 19200),
                       57600),
  };
}

}  // namespace lauv::bridge

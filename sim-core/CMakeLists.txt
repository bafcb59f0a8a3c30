# sim-core: the vehicle model and its ODE stepping. Pure: no I/O, no clocks, no sockets.
add_library(lauv_sim_core STATIC
  kinematics.cpp
  hydrodynamics.cpp
  restoring.cpp
  actuation.cpp
  fin_lift.cpp
  actuator_dynamics.cpp
  vehicle_model.cpp
  physics_world.cpp
  rigid_body.cpp
  vehicle_simulation.cpp
  world_simulation.cpp
  acoustic_propagation.cpp
  trim.cpp
  sensors/random.cpp
  sensors/noisy_channel.cpp
  sensors/sensor_models.cpp
)
target_include_directories(lauv_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/sensors)
target_link_libraries(lauv_sim_core PUBLIC Eigen3::Eigen PkgConfig::ODE PRIVATE fmt::fmt)

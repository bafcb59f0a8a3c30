# wmm-convert: NOAA's WMM.COF -> GeographicLib's NAME.wmm + NAME.wmm.cof (run by the build).
add_executable(wmm-convert main.cpp)
target_link_libraries(wmm-convert PRIVATE fmt::fmt lauv_version)

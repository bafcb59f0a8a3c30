# tests/package: install, package, man page, completion and the tools' --help, as a user meets them.
# They copy what the build made (no rebuild): seconds each.
foreach(script install_test deb_test lintian_test man_completion_test service_test)
  add_test(NAME package_${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package_${script} PROPERTIES TIMEOUT 120)
endforeach()
add_test(NAME tools_answer_help COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools_help_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_answer_help PROPERTIES TIMEOUT 120)
add_test(NAME binaries_report_one_version
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/version_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(binaries_report_one_version PROPERTIES TIMEOUT 60)
set_tests_properties(package_lintian_test PROPERTIES TIMEOUT 300)  # lintian itself takes most of a minute

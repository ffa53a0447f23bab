# Tests mirror the source tree. Each *_test.cpp is one executable; the folder
# gives its CTest label: tests/engine -> unit, tests/sim -> scenario,
# tests/gui -> gui.
include(GoogleTest)
find_package(Threads REQUIRED)

function(capstan_add_tests folder label)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main capstan::warnings)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    # Loopback tests keep real-time bounds (a 12 ms watchdog): nothing runs beside them.
    if(label STREQUAL "hardware")
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} RUN_SERIAL TRUE DISCOVERY_TIMEOUT 30)
    else()
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 30)
    endif()
  endforeach()
endfunction()

capstan_add_tests(engine unit capstan::engine capstan::sim)
capstan_add_tests(eval unit capstan::eval)
capstan_add_tests(sim scenario capstan::sim)
# The MCAP log test reads our files with the official reader from npm too.
target_compile_definitions(mcap_log_test PRIVATE CAPSTAN_NPM_DIR="${PROJECT_BINARY_DIR}/npm" CAPSTAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# GUI tests: one executable, run under Xvfb (xvfb-run comes with scripts/setup).
if(CAPSTAN_BUILD_GUI)
  find_program(XVFB_RUN xvfb-run REQUIRED)
  set(CMAKE_AUTOMOC ON)
  add_executable(console_test gui/console_test.cpp gui/legibility_test.cpp gui/fixed_bridge.h ${PROJECT_SOURCE_DIR}/app/engine_runner.cpp ${PROJECT_SOURCE_DIR}/app/cell_scene.cpp ${PROJECT_SOURCE_DIR}/app/cell_editor.cpp ${PROJECT_SOURCE_DIR}/app/cell_editor.h)
  target_link_libraries(console_test PRIVATE capstan::ui capstan::sim capstan::hardware capstan_egm_fake Qt6::Test GTest::gtest Threads::Threads capstan::warnings)
  set_target_properties(console_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_compile_definitions(console_test PRIVATE CAPSTAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(console_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/hardware)
  add_test(NAME console_gui COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:console_test>)
  set_tests_properties(console_gui PROPERTIES LABELS gui ENVIRONMENT "QT_QPA_PLATFORM=xcb" TIMEOUT 300)
endif()

# Hardware tests: the EGM and Net F/T codecs against libprotobuf and hand
# packing, the backend against loopback fakes of the controller and boxes.
find_package(Protobuf REQUIRED)
protobuf_generate_cpp(EGM_FAKE_SRCS EGM_FAKE_HDRS hardware/egm_fake.proto)
add_library(capstan_egm_fake STATIC ${EGM_FAKE_SRCS})
target_include_directories(capstan_egm_fake PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(capstan_egm_fake PUBLIC protobuf::libprotobuf)
capstan_add_tests(hardware hardware capstan::hardware capstan_egm_fake Threads::Threads)
target_compile_definitions(hw_check_test PRIVATE CAPSTAN_RUN="$<TARGET_FILE:capstan-run>")
add_dependencies(hw_check_test capstan-run)
target_sources(rt_check_test PRIVATE ${PROJECT_SOURCE_DIR}/app/rt_check.cpp)

# The headless runner from the command line, as a user calls it: the demo
# converges and writes its files; a directory given as the scenario is named
# as such.
if(TARGET capstan-run)
  set(cli_out ${PROJECT_BINARY_DIR}/test_out/cli_demo)
  add_test(NAME cli_demo COMMAND ${CMAKE_COMMAND} -DRUN=$<TARGET_FILE:capstan-run> -DOUT=${cli_out}
                                 -DWITH_PLOT=${CAPSTAN_BUILD_GUI} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/demo_test.cmake)
  add_test(NAME cli_session COMMAND ${CMAKE_COMMAND} -DRUN=$<TARGET_FILE:capstan-run> -DOUT=${PROJECT_BINARY_DIR}/test_out/cli_session
                                    -DSCRIPT=${PROJECT_SOURCE_DIR}/resources/scripts/demo.yaml -DWITH_PLOT=${CAPSTAN_BUILD_GUI}
                                    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/session_test.cmake)
  set_tests_properties(cli_session PROPERTIES LABELS scenario TIMEOUT 300)
  add_test(NAME cli_campaign COMMAND ${CMAKE_COMMAND} -DRUN=$<TARGET_FILE:capstan-run> -DOUT=${PROJECT_BINARY_DIR}/test_out/cli_campaign
                                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/campaign_test.cmake)
  set_tests_properties(cli_campaign PROPERTIES LABELS scenario TIMEOUT 300)
  add_test(NAME cli_directory_as_scenario
           COMMAND capstan-run pipeline --scenario ${PROJECT_SOURCE_DIR}/resources/scenarios --out ${cli_out}_dir)
  set_tests_properties(cli_directory_as_scenario PROPERTIES LABELS scenario
                       PASS_REGULAR_EXPRESSION "resources/scenarios: is a directory, not a file")
  set_tests_properties(cli_demo PROPERTIES LABELS scenario)
  # cluster: a one-node Slurm from Debian's packages (scripts/setup --cluster),
  # scripts/campaign's 4 shards against --jobs 2, a cancelled shard resumed.
  add_test(NAME cluster_campaign COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cluster/campaign_test.sh ${PROJECT_SOURCE_DIR}
                                         ${PROJECT_BINARY_DIR}/test_out/cluster)
  set_tests_properties(cluster_campaign PROPERTIES LABELS cluster RUN_SERIAL TRUE TIMEOUT 900)
endif()

# libFuzzer targets (clang only: configure with CC=clang-14 CXX=clang++-14
# and -DCAPSTAN_FUZZ=ON; scripts/fuzz does it). Every library is built with
# coverage and AddressSanitizer + UBSan; anything but ConfigError escaping a
# loader is a crash.
function(capstan_fuzzer name src)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

capstan_fuzzer(egm_fuzz egm_fuzz.cpp capstan::hardware)
capstan_fuzzer(rdt_fuzz rdt_fuzz.cpp capstan::hardware)
capstan_fuzzer(mcap_fuzz mcap_fuzz.cpp capstan::engine)
foreach(loader scenario params script hwconfig)
  capstan_fuzzer(${loader}_fuzz config_fuzz.cpp capstan::sim capstan::hardware)
endforeach()
target_compile_definitions(scenario_fuzz PRIVATE CAPSTAN_FUZZ_LOADER=1)
target_compile_definitions(params_fuzz PRIVATE CAPSTAN_FUZZ_LOADER=2)
target_compile_definitions(script_fuzz PRIVATE CAPSTAN_FUZZ_LOADER=3)
target_compile_definitions(hwconfig_fuzz PRIVATE CAPSTAN_FUZZ_LOADER=4)

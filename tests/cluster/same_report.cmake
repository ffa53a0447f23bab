# cmake -DA=summary.json -DB=summary.json -P same_report.cmake: the two
# campaign reports have the same runs and figures (as tests/cli/campaign_test.cmake
# compares a whole campaign with its merged shards).
file(READ ${A} a_json)
file(READ ${B} b_json)
foreach(part families failure_modes errors by_parameter runs)
  string(JSON a ERROR_VARIABLE ea GET "${a_json}" ${part})
  string(JSON b ERROR_VARIABLE eb GET "${b_json}" ${part})
  if(ea OR eb)
    message(FATAL_ERROR "${part} missing: ${A}: ${ea}; ${B}: ${eb}")
  endif()
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "the reports' ${part} differ:\n${A}: ${a}\n${B}: ${b}")
  endif()
endforeach()

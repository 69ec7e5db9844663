# Runs edgegrasp-calibrate on tests/data/calib/synthetic_points.csv (made by
# make_synthetic_points.py from the pose in synthetic_truth.json, 0.5 px noise, table at 50 mm)
# and checks the printed pose against the truth, the reported residual, the written file (via
# --check), and the refusals of bad input with their exit codes (2 bad input, 1 usage).
string(REPLACE "|" ";" emu "${EMULATOR}")

# A decimal without exponent -> integer millionths (CMake's math() is integer only).
function(to_micro text out)
  if(NOT text MATCHES "^([-+]?)([0-9]+)(\\.([0-9]*))?$")
    message(FATAL_ERROR "not a plain decimal: '${text}'")
  endif()
  set(sign "${CMAKE_MATCH_1}")
  set(int "${CMAKE_MATCH_2}")
  string(SUBSTRING "${CMAKE_MATCH_4}000000" 0 6 frac)
  # "1${frac} - 1000000": the fraction's leading zeros stay digits (REGEX REPLACE's ^ would
  # match again after each replacement).
  math(EXPR v "${int} * 1000000 + 1${frac} - 1000000")
  if(sign STREQUAL "-")
    math(EXPR v "0 - ${v}")
  endif()
  set(${out} ${v} PARENT_SCOPE)
endfunction()

# Fails unless |actual - expected| <= tolerance (all decimal strings).
function(expect_near label actual expected tolerance)
  to_micro("${actual}" a)
  to_micro("${expected}" e)
  to_micro("${tolerance}" t)
  math(EXPR d "${a} - ${e}")
  if(d LESS 0)
    math(EXPR d "0 - ${d}")
  endif()
  if(d GREATER t)
    message(FATAL_ERROR "${label}: ${actual}, expected ${expected} +- ${tolerance}")
  endif()
endfunction()

function(run_tool rc_var out_var err_var)
  execute_process(COMMAND ${emu} "${TOOL}" ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${rc_var} "${rc}" PARENT_SCOPE)
  set(${out_var} "${out}" PARENT_SCOPE)
  set(${err_var} "${err}" PARENT_SCOPE)
endfunction()

set(num "[-+]?[0-9]+\\.[0-9]+")

# The fit.
file(REMOVE "${OUT}")
run_tool(rc out err --intrinsics "${DATA}/sim_intrinsics.json"
         --points "${DATA}/synthetic_points.csv" --out "${OUT}" --table-height-mm 50)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "edgegrasp-calibrate failed (${rc}): ${err}\n${out}")
endif()
message(STATUS "${out}")
if(NOT out MATCHES "points: 48\n" OR NOT out MATCHES "point 47: pixel [^\n]* residual_px ${num}")
  message(FATAL_ERROR "the per-point residuals of all 48 points are not printed")
endif()
if(NOT out MATCHES "rms_px: (${num})")
  message(FATAL_ERROR "no RMS residual printed")
endif()
# 0.5 px per axis over 48 points: the expected RMS is 0.5 sqrt(2 (1 - 6/96)) = 0.68 px.
set(rms "${CMAKE_MATCH_1}")
expect_near("rms_px" "${rms}" "0.68" "0.15")
if(NOT out MATCHES "max_px: (${num})")
  message(FATAL_ERROR "no max residual printed")
endif()
expect_near("max_px" "${CMAKE_MATCH_1}" "1.5" "1.0")

file(READ "${DATA}/synthetic_truth.json" truth)
if(NOT out MATCHES "T_base_camera.translation_mm: \\[(${num}), (${num}), (${num})\\]")
  message(FATAL_ERROR "no translation printed")
endif()
set(fitted_t "${CMAKE_MATCH_1};${CMAKE_MATCH_2};${CMAKE_MATCH_3}")
foreach(i RANGE 2)
  list(GET fitted_t ${i} v)
  string(JSON e GET "${truth}" T_base_camera translation_mm ${i})
  expect_near("translation_mm[${i}]" "${v}" "${e}" "5.0")
endforeach()
set(row "\\[(${num}), (${num}), (${num})\\]")
if(NOT out MATCHES "T_base_camera.rotation: \\[${row}, ${row}, ${row}\\]")
  message(FATAL_ERROR "no rotation printed")
endif()
foreach(i RANGE 8)
  math(EXPR m "${i} + 1")
  math(EXPR r "${i} / 3")
  math(EXPR c "${i} % 3")
  string(JSON e GET "${truth}" T_base_camera rotation ${r} ${c})
  expect_near("rotation[${r}][${c}]" "${CMAKE_MATCH_${m}}" "${e}" "0.01")
endforeach()

# The written file, checked the way a user would: the image centre sees the same table point
# as through the true calibration (the camera looks at base (420, 20, 50)).
run_tool(rc out err --check "${OUT}" --pixel 160 120)
if(NOT rc EQUAL 0 OR NOT out MATCHES "-> base \\((${num}), (${num}), (${num})\\) mm")
  message(FATAL_ERROR "--check on the written file failed (${rc}): ${err}\n${out}")
endif()
expect_near("check x" "${CMAKE_MATCH_1}" "420" "2.0")
expect_near("check y" "${CMAKE_MATCH_2}" "20" "2.0")
expect_near("check z" "${CMAKE_MATCH_3}" "50" "0.001")
# The same pixel given in a 640x480 frame.
run_tool(rc out err --check "${OUT}" --pixel 320 240 --image-size 640 480)
if(NOT rc EQUAL 0 OR NOT out MATCHES "at 640x480 -> base \\((${num}), (${num}), ${num}\\) mm")
  message(FATAL_ERROR "--check --image-size failed (${rc}): ${err}\n${out}")
endif()
expect_near("check 640 x" "${CMAKE_MATCH_1}" "420" "2.0")

# Refusals: exit 2 with a message naming what is wrong.
foreach(case "too_few_points.csv|sim_intrinsics.json|at least 4 points"
             "bad_line_points.csv|sim_intrinsics.json|line 4"
             "synthetic_points.csv|bad_fx_intrinsics.json|intrinsics.fx")
  string(REPLACE "|" ";" case "${case}")
  list(GET case 0 points)
  list(GET case 1 intrinsics)
  list(GET case 2 expected)
  run_tool(rc out err --intrinsics "${DATA}/${intrinsics}" --points "${DATA}/${points}"
           --out "${OUT}.bad")
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${expected}")
    message(FATAL_ERROR "${points} / ${intrinsics}: expected exit 2 naming '${expected}', "
                        "got ${rc}: ${err}")
  endif()
endforeach()
if(EXISTS "${OUT}.bad")
  message(FATAL_ERROR "a refused fit wrote ${OUT}.bad")
endif()
run_tool(rc out err --check "${DATA}/no_such_calibration.json" --pixel 1 2)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "--check of a missing file: expected exit 2, got ${rc}: ${err}")
endif()
# Usage errors: exit 1.
foreach(args "--intrinsics;${DATA}/sim_intrinsics.json;--points;${DATA}/synthetic_points.csv"
             "--check;${OUT};--pixel;1"
             "--check;${OUT};--points;${DATA}/synthetic_points.csv;--pixel;1;2")
  run_tool(rc out err ${args})
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "${args}: expected the usage exit 1, got ${rc}: ${err}")
  endif()
endforeach()

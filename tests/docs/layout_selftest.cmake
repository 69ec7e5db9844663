# layout_test.cmake must fail when the tree and the docs differ: on a small tree made here (no
# git, so the glob path) it passes, then fails naming the folder for each kind of drift: a folder
# added without a row, a row without a folder, a top-level folder and a library folder without a
# README, a README that does not say what its folder may depend on.
# Run: cmake -DTEST=<layout_test.cmake> -DWORK=<scratch dir> -P layout_selftest.cmake
set(tree "${WORK}/tree")
file(REMOVE_RECURSE "${tree}")
set(table "# t\n\n## Layout\n\n| folder | owns |\n|---|---|\n| `alpha/` | a |\n| `beta/`, `gamma/` | b, g |\n\n## Next\n")
file(WRITE "${tree}/README.md" "${table}")
foreach(d alpha beta gamma)
  file(WRITE "${tree}/${d}/README.md" "# ${d}\nMay depend on: nothing.\n")
endforeach()
file(WRITE "${tree}/beta/lib/CMakeLists.txt" "if(X)\n  add_library(beta_lib a.cpp)\nendif()\n")
file(WRITE "${tree}/beta/lib/README.md" "# lib\nMay depend on: alpha.\n")
file(MAKE_DIRECTORY "${tree}/build-dev" "${tree}/.hidden")  # neither needs a row

function(run_layout expect_ok expect_text what)
  execute_process(COMMAND "${CMAKE_COMMAND}" -DSRC=${tree} -P "${TEST}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(all "${out}${err}")
  string(REGEX REPLACE "[ \t\r\n]+" " " all "${all}")
  if(expect_ok AND NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: expected a pass, got ${rc}: ${all}")
  elseif(NOT expect_ok AND rc EQUAL 0)
    message(FATAL_ERROR "${what}: expected a failure, it passed: ${all}")
  endif()
  if(NOT all MATCHES "${expect_text}")
    message(FATAL_ERROR "${what}: expected '${expect_text}' in: ${all}")
  endif()
  message(STATUS "${what}: ok")
endfunction()

run_layout(TRUE "names all 3 top-level folders.*all 4 READMEs" "docs match the tree")

file(WRITE "${tree}/delta/README.md" "# delta\nMay depend on: alpha.\n")
run_layout(FALSE "folders without a row: 'delta', rows without a folder: ''" "folder without a row")
file(REMOVE_RECURSE "${tree}/delta")

file(REMOVE_RECURSE "${tree}/gamma")
run_layout(FALSE "folders without a row: '', rows without a folder: 'gamma'" "row without a folder")
file(WRITE "${tree}/gamma/README.md" "# gamma\nMay depend on: nothing.\n")

file(REMOVE "${tree}/alpha/README.md")
file(WRITE "${tree}/alpha/x.txt" "x\n")
run_layout(FALSE "folders without a README.md: 'alpha'" "top-level folder without a README")
file(WRITE "${tree}/alpha/README.md" "# alpha\nMay depend on: nothing.\n")

file(REMOVE "${tree}/beta/lib/README.md")
run_layout(FALSE "folders without a README.md: 'beta/lib'" "library folder without a README")
file(WRITE "${tree}/beta/lib/README.md" "# lib\nUses alpha.\n")
run_layout(FALSE "do not say what the folder may depend on: 'beta/lib'" "README without its depends")

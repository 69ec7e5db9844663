# Docs that match the tree: the README's layout table names exactly the top-level folders git
# tracks, and every top-level and library folder has a README that says what it may depend on.
find_package(Git QUIET)
add_test(NAME docs.readme_layout
         COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DGIT=${GIT_EXECUTABLE} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.cmake)
# The check itself fails on each kind of drift (a scratch tree in the build dir).
add_test(NAME docs.readme_layout_detects_drift
         COMMAND ${CMAKE_COMMAND} -DTEST=${CMAKE_CURRENT_SOURCE_DIR}/layout_test.cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layout_selftest -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/layout_selftest.cmake)
set_tests_properties(docs.readme_layout docs.readme_layout_detects_drift PROPERTIES
                     LABELS docs TIMEOUT 30)

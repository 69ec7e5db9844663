# Docs that match the tree: the README's layout table names exactly the top-level folders.
add_test(NAME docs.readme_layout
         COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.cmake)
set_tests_properties(docs.readme_layout PROPERTIES LABELS docs TIMEOUT 30)

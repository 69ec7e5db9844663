# Server unit tests, one executable per concept. The detector's own tests are tests/detect.
foreach(sub IN ITEMS support metrics net batch infer)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt")
    add_subdirectory(${sub})
  endif()
endforeach()

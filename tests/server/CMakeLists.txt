# Server unit tests, one executable per concept. The detector's own tests live in detect/.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/detect/CMakeLists.txt")
  add_subdirectory(detect)
endif()
foreach(sub IN ITEMS support metrics net batch infer)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt")
    add_subdirectory(${sub})
  endif()
endforeach()

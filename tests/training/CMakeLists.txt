# Python tests of training/ (Debian's /usr/bin/python3 with torch), run by ctest as smoke tests.
foreach(sub IN ITEMS codec detector render)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt")
    add_subdirectory(${sub})
  endif()
endforeach()

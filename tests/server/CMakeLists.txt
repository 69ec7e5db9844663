# Server unit tests, one executable per concept. The detector's own tests are tests/detect.
foreach(sub IN ITEMS support metrics net batch infer)
  add_subdirectory(${sub})
endforeach()

# Python tests of training/render (Debian's /usr/bin/python3), from the source tree. The Blender
# smoke test renders one view at 2 samples (~5 s) and is skipped where blender is not installed.
set(_render_py_env "PYTHONPATH=${CMAKE_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1" "OMP_NUM_THREADS=1")
foreach(_t IN ITEMS labels sources scene_spec mesh_io writer_pack blender_smoke)
  add_test(NAME training_render.${_t}
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(training_render.${_t} PROPERTIES ENVIRONMENT "${_render_py_env}" TIMEOUT 300
                       LABELS "python;training")
endforeach()

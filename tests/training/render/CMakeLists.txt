# Python tests of training/render (Debian's /usr/bin/python3), from the source tree. The Blender
# smoke test renders one view at 2 samples (~5 s) and is skipped where blender is not installed.
foreach(_t IN ITEMS labels sources scene_spec mesh_io writer_pack blender_smoke)
  edgegrasp_add_pytest(training_render.${_t} ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py
                       TIMEOUT 300)
endforeach()

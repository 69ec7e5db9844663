# Python tests of training/detector (Debian's /usr/bin/python3 with torch), from the source tree.
foreach(_t IN ITEMS grasp datasets metric ood_report capacity postprocess train_export_smoke)
  edgegrasp_add_pytest(training_detector.${_t} ${CMAKE_CURRENT_SOURCE_DIR}/test_${_t}.py
                       TIMEOUT 600)
endforeach()

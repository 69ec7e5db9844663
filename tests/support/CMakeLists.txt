# Helpers shared by tests (see README.md): headers only, for test executables only. It brings no
# libraries of its own; a header names what its user must link (the CAN fixture: hal_canopen and
# hal_sim, plus gtest, which every edgegrasp_add_test target has; the TLS fixture: nothing, it runs
# scripts/make-certs.sh from EDGEGRASP_SOURCE_DIR, which edgegrasp_add_test defines).
add_library(edgegrasp_test_support INTERFACE)
add_library(edgegrasp::test_support ALIAS edgegrasp_test_support)
target_include_directories(edgegrasp_test_support INTERFACE
                           ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Warnings for our own code only: link `edgegrasp::warnings` PRIVATE to every project target.
# GoogleTest and other third-party code never see these flags (GCC 12 warns -Wrestrict in gtest).
# -Wnull-dereference is left out: GCC 12 reports false positives on std::vector copies at -O3.
add_library(edgegrasp_warnings INTERFACE)
add_library(edgegrasp::warnings ALIAS edgegrasp_warnings)
target_compile_options(edgegrasp_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wdouble-promotion
  -Wimplicit-fallthrough -Wformat=2)
if(EDGEGRASP_WERROR)
  target_compile_options(edgegrasp_warnings INTERFACE -Werror)
endif()

# edgegrasp_use_tcmalloc(TARGET): links gperftools' tcmalloc_minimal into a long-running host
# program (the server and its tools). Inference allocates and frees multi-megabyte tensors every
# frame; glibc's malloc returns them to the kernel and page-faults them back in each time, which
# measured as the largest single cost of a detection. Skipped under sanitizers (ASan brings its
# own allocator) and where the library is missing (Debian: libtcmalloc-minimal4).
function(edgegrasp_use_tcmalloc target)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    return()
  endif()
  find_library(EDGEGRASP_TCMALLOC_LIBRARY NAMES tcmalloc_minimal libtcmalloc_minimal.so.4)
  if(EDGEGRASP_TCMALLOC_LIBRARY)
    target_link_libraries(${target} PRIVATE ${EDGEGRASP_TCMALLOC_LIBRARY})
  else()
    message(STATUS "${target}: tcmalloc_minimal not found; glibc malloc")
  endif()
endfunction()

# The decode-and-detect server (host only). One library per sub-folder, linked by the app (the
# detector's post-processing is the top-level detect/, shared with the edge's LOCAL scheme):
#   support  the listeners' accept loop (back-off on EMFILE, never stops) and log throttling
#   metrics  Prometheus text + /healthz /readyz over Boost.Beast
#   net      TLS 1.3 mutual-auth acceptor, sessions, latest-frame-wins slots
#   batch    dynamic batcher
#   infer    backend interface, LibTorch (TorchScript) and OpenCV DNN (ONNX) backends, pipeline
#   app      edgegrasp-server
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)

option(EDGEGRASP_SERVER_TORCH "Build the LibTorch (TorchScript) backend when LibTorch is found" ON)
option(EDGEGRASP_SERVER_CUDA
       "Compile the CUDA path of the LibTorch backend (needs a CUDA-built LibTorch)" OFF)
if(EDGEGRASP_SERVER_TORCH)
  find_package(Torch QUIET)
  if(Torch_FOUND)
    # Imported targets are directory-scoped; tests/server/* link libraries that carry LibTorch's
    # targets, so make them visible project-wide.
    get_property(_torch_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
    foreach(t IN LISTS _torch_targets)
      get_target_property(_global ${t} IMPORTED_GLOBAL)
      if(NOT _global)
        set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
      endif()
    endforeach()
  endif()
  if(NOT Torch_FOUND)
    message(STATUS "edgegrasp server: LibTorch not found, building the OpenCV DNN backend only")
    set(EDGEGRASP_SERVER_TORCH OFF)
  endif()
endif()
if(EDGEGRASP_SERVER_CUDA AND NOT (EDGEGRASP_SERVER_TORCH AND TORCH_CUDA_LIBRARIES))
  message(FATAL_ERROR "EDGEGRASP_SERVER_CUDA needs a CUDA-built LibTorch (Debian's is CPU-only)")
endif()

foreach(sub IN ITEMS support metrics net batch infer app)
  add_subdirectory(${sub})
endforeach()

# Install rules and CPack DEB packages (deploy/PACKAGING.md).
#
#   cmake --preset release -B build/pkg-amd64 -DEDGEGRASP_DEVELOPER_MODE=OFF
#   cmake --build build/pkg-amd64 --target edgegrasp-server edgegrasp-edge \
#         edgegrasp-gripper-sim edgegrasp-gripper-ctl
#   (cd build/pkg-amd64 && cpack -G DEB)        # or scripts/package.sh, which also checks them
#
# Packages (components):
#   edgegrasp-server       amd64   /usr/bin/edgegrasp-server, /etc/edgegrasp/edgegrasp-server.conf,
#                                   the systemd unit
#   edgegrasp-edge         any     /usr/bin/edgegrasp-edge, edgegrasp-gripper-sim, -ctl,
#                                   /etc/edgegrasp/edge.conf, the units (edge, gripper-sim@IFACE)
#   edgegrasp-models-edge  all     the int8 encoders (encoder_N.egm), the codec manifest and the
#                                   grasp-accuracy table: the edge runs them, the server needs the
#                                   same files to pair each decoder with its encoder (--codec E=D)
#   edgegrasp-models-server all    the decoders (TorchScript .pt, ONNX) and the detector graphs
# The models are data, the same bytes on every architecture, so they are Architecture: all and
# are built from the host tree only; a robot does not download the ~decoder/detector graphs.
#
# Included from the root CMakeLists.txt after the parts (add_subdirectory) so the targets exist;
# when included earlier (e.g. as CMAKE_PROJECT_INCLUDE) it defers itself to the end of the top
# directory.
include_guard(GLOBAL)

if(NOT TARGET edgegrasp-edge)
  get_property(_eg_pkg_deferred GLOBAL PROPERTY EDGEGRASP_PACKAGING_DEFERRED)
  if(NOT _eg_pkg_deferred)
    set_property(GLOBAL PROPERTY EDGEGRASP_PACKAGING_DEFERRED TRUE)
    cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL
                   _edgegrasp_packaging_rules)
  endif()
endif()

function(_edgegrasp_install_file_mode src dest comp)
  install(FILES "${src}" DESTINATION "${dest}" COMPONENT ${comp}
          PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ ${ARGN})
endfunction()

macro(_edgegrasp_packaging_rules)
  set(_eg_src "${CMAKE_SOURCE_DIR}")
  set(_eg_gen "${CMAKE_BINARY_DIR}/packaging")
  file(MAKE_DIRECTORY "${_eg_gen}")
  # Debian paths: packages install under /usr; /etc and /lib/systemd/system (Debian 12 keeps
  # units under /lib) are absolute.
  set(_eg_etc /etc/edgegrasp)
  set(_eg_units /lib/systemd/system)
  set(_eg_share share/edgegrasp)
  set(_eg_components "")
  set(EDGEGRASP_DEB_MAINTAINER "edgegrasp maintainers <edgegrasp-maintainers@example.com>"
      CACHE STRING "Maintainer: of the .deb packages")

  # ---- edge (every architecture) ---------------------------------------------------------------
  if(TARGET edgegrasp-edge)
    install(TARGETS edgegrasp-edge edgegrasp-gripper-sim edgegrasp-gripper-ctl
            RUNTIME DESTINATION bin COMPONENT edge)
    _edgegrasp_install_file_mode("${_eg_src}/deploy/systemd/edge.conf" ${_eg_etc} edge)
    _edgegrasp_install_file_mode("${_eg_src}/edge_fw/app/config/sim_camera.json"
                                 ${_eg_share}/calibration edge)
    _edgegrasp_install_file_mode("${_eg_src}/deploy/systemd/edgegrasp-edge.service" ${_eg_units} edge)
    _edgegrasp_install_file_mode("${_eg_src}/deploy/systemd/edgegrasp-gripper-sim@.service"
                                 ${_eg_units} edge)
    list(APPEND _eg_components edge)
  endif()

  # ---- server (host only) ----------------------------------------------------------------------
  if(TARGET edgegrasp-server)
    install(TARGETS edgegrasp-server RUNTIME DESTINATION bin COMPONENT server)
    _edgegrasp_install_file_mode("${_eg_src}/deploy/edgegrasp-server.conf" ${_eg_etc} server)
    _edgegrasp_install_file_mode("${_eg_src}/deploy/systemd/edgegrasp-server.service"
                                 ${_eg_units} server)
    _edgegrasp_install_file_mode("${_eg_src}/server/README.md" share/doc/edgegrasp-server server)
    list(APPEND _eg_components server)

    # ---- models: arch-independent, from the host tree only -------------------------------------
    set(_eg_m "${_eg_src}/models")
    file(GLOB _eg_enc "${_eg_m}/codec/encoder_*.egm")
    file(GLOB _eg_dec "${_eg_m}/codec/decoder_*.pt" "${_eg_m}/codec/decoder_*.onnx")
    file(GLOB _eg_det "${_eg_m}/detector/*.pt" "${_eg_m}/detector/*.onnx")
    install(FILES ${_eg_enc} "${_eg_m}/codec/manifest.json" "${_eg_m}/codec/MODEL_CARD.md"
            DESTINATION ${_eg_share}/models/codec COMPONENT models-edge)
    install(FILES "${_eg_m}/codec/grasp_accuracy/results.json"
            DESTINATION ${_eg_share}/models/codec/grasp_accuracy COMPONENT models-edge)
    install(FILES "${_eg_m}/FORMAT.md" DESTINATION ${_eg_share}/models COMPONENT models-edge)
    install(FILES ${_eg_dec} DESTINATION ${_eg_share}/models/codec COMPONENT models-server)
    install(FILES ${_eg_det} "${_eg_m}/detector/detector.cfg" "${_eg_m}/detector/MODEL_CARD.md"
            DESTINATION ${_eg_share}/models/detector COMPONENT models-server)
    list(APPEND _eg_components models-edge models-server)
  endif()

  # ---- per-package documentation: copyright, changelog -----------------------------------------
  foreach(_c IN LISTS _eg_components)
    set(_p edgegrasp-${_c})
    set(_d "${_eg_gen}/${_p}")
    file(MAKE_DIRECTORY "${_d}")
    # changelog.gz, reproducible: a fixed date, gzip -9n (no name, no time stamp).
    set(_eg_changelog "${_d}/changelog")
    file(WRITE "${_eg_changelog}"
         "${_p} (${PROJECT_VERSION}) unstable; urgency=medium\n\n"
         "  * Packaged from the edgegrasp tree (CPack).\n\n"
         " -- ${EDGEGRASP_DEB_MAINTAINER}  Thu, 24 Dec 2026 00:00:00 +0000\n")
    execute_process(COMMAND gzip -9n -f "${_eg_changelog}")
    install(FILES "${_eg_src}/deploy/debian/copyright" "${_d}/changelog.gz"
            DESTINATION share/doc/${_p} COMPONENT ${_c})
  endforeach()

  # ---- CPack -----------------------------------------------------------------------------------
  set(CPACK_GENERATOR DEB)
  set(CPACK_PACKAGE_NAME edgegrasp)
  set(CPACK_PACKAGE_VENDOR "edgegrasp")
  set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
  set(CPACK_PACKAGE_CONTACT "${EDGEGRASP_DEB_MAINTAINER}")
  # Each package's description is its own (first line = synopsis), not the project's.
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "")
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_STRIP_FILES ON)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL ${_eg_components})
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
  set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
  set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
  set(CPACK_PACKAGE_HOMEPAGE_URL "https://example.invalid/edgegrasp")

  # Depends from dpkg-shlibdeps. For a cross tree dpkg-shlibdeps must look the target's
  # libraries up in the multiarch dpkg database (libssl3:arm64 etc., installed by bootstrap.sh)
  # and read the ELF with the target's objdump: scripts/package.sh sets DEB_HOST_ARCH and
  # puts the cross objdump first on PATH for cpack. EDGEGRASP_DEB_SHLIBDEPS=OFF falls back to
  # the hand-written list below.
  option(EDGEGRASP_DEB_SHLIBDEPS "Compute Depends with dpkg-shlibdeps" ON)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ${EDGEGRASP_DEB_SHLIBDEPS})
  if(CMAKE_CROSSCOMPILING)
    if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
      set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
    elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
      set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
    endif()
    set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS "")
  endif()

  set(CPACK_DEBIAN_EDGE_PACKAGE_NAME edgegrasp-edge)
  set(CPACK_DEBIAN_EDGE_PACKAGE_DEPENDS "edgegrasp-models-edge (= ${PROJECT_VERSION})")
  if(NOT EDGEGRASP_DEB_SHLIBDEPS)
    string(APPEND CPACK_DEBIAN_EDGE_PACKAGE_DEPENDS
           ", libc6 (>= 2.34), libgcc-s1 (>= 3.0), libssl3 (>= 3.0.0), libstdc++6 (>= 12)")
  endif()
  set(CPACK_DEBIAN_EDGE_PACKAGE_RECOMMENDS "systemd")
  set(CPACK_DEBIAN_EDGE_DESCRIPTION
      "edgegrasp robot application, gripper emulator and driver CLI
edgegrasp-edge runs the robot's loop: camera, int8 learned encoder, TLS 1.3
link to edgegrasp-server, grasp selection and the CANopen (CiA 402) gripper
over SocketCAN. edgegrasp-gripper-sim emulates the gripper on a CAN
interface (systemd template unit per interface); edgegrasp-gripper-ctl
drives one by hand.")
  set(CPACK_DEBIAN_EDGE_PACKAGE_CONTROL_EXTRA "${_eg_src}/deploy/debian/edgegrasp-edge/conffiles")

  set(CPACK_DEBIAN_SERVER_PACKAGE_NAME edgegrasp-server)
  set(CPACK_DEBIAN_SERVER_PACKAGE_DEPENDS
      "edgegrasp-models-edge (= ${PROJECT_VERSION}), edgegrasp-models-server (= ${PROJECT_VERSION})")
  set(CPACK_DEBIAN_SERVER_PACKAGE_RECOMMENDS "systemd")
  set(CPACK_DEBIAN_SERVER_DESCRIPTION
      "edgegrasp decode-and-detect server
Decodes the robots' entropy-coded latents with the learned decoder, runs the
two-stage multi-grasp detector and answers with grasps over TLS 1.3 with
mutual authentication. Ships a systemd unit and a default configuration.")
  set(CPACK_DEBIAN_SERVER_PACKAGE_CONTROL_EXTRA "${_eg_src}/deploy/debian/edgegrasp-server/conffiles")

  set(CPACK_DEBIAN_MODELS-EDGE_PACKAGE_NAME edgegrasp-models-edge)
  set(CPACK_DEBIAN_MODELS-EDGE_PACKAGE_ARCHITECTURE all)
  set(CPACK_DEBIAN_MODELS-EDGE_PACKAGE_SHLIBDEPS OFF)
  # Multi-Arch: foreign, so edgegrasp-edge:arm64 may depend on this Architecture: all package
  # (without it apt looks for edgegrasp-models-edge:arm64). CPack has no variable for the
  # field; the Section value carries it onto a line of its own in the control file.
  set(CPACK_DEBIAN_MODELS-EDGE_PACKAGE_SECTION "science\nMulti-Arch: foreign")
  set(CPACK_DEBIAN_MODELS-EDGE_DESCRIPTION
      "edgegrasp int8 encoder models
The fixed-point learned encoders (encoder_N.egm, one per codec operating
point), the codec manifest and the grasp-accuracy table. Used by the edge
application and, to pair each decoder with its encoder, by the server.")
  set(CPACK_DEBIAN_MODELS-SERVER_PACKAGE_NAME edgegrasp-models-server)
  set(CPACK_DEBIAN_MODELS-SERVER_PACKAGE_ARCHITECTURE all)
  set(CPACK_DEBIAN_MODELS-SERVER_PACKAGE_SHLIBDEPS OFF)
  set(CPACK_DEBIAN_MODELS-SERVER_PACKAGE_SECTION "science\nMulti-Arch: foreign")
  set(CPACK_DEBIAN_MODELS-SERVER_DESCRIPTION
      "edgegrasp decoder and detector models
The learned latent decoders (TorchScript and ONNX) and the two-stage grasp
detector graphs (backbone + RPN, ROI head) loaded by edgegrasp-server.")

  include(CPack)
endmacro()

if(TARGET edgegrasp-edge)
  _edgegrasp_packaging_rules()
endif()

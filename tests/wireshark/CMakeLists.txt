# The Wireshark dissector (tools/wireshark/edgegrasp.lua) under tshark: golden and
# broken frames in a pcap the test writes, a live capture of the real edgegrasp-server and
# edgegrasp-edge (--insecure) on loopback, and a TLS capture decrypted with a key log file.
# Debian's python3 with pytest; skips itself when tshark is missing, and its capturing parts skip
# when dumpcap is missing or may not capture on lo.
if(NOT TARGET edgegrasp-server)  # tests/ adds this part only where the server is built
  message(FATAL_ERROR "tests/wireshark: edgegrasp-server is missing (EDGEGRASP_BUILD_SERVER is on)")
endif()
set(_wireshark_env
  "EDGEGRASP_SERVER_BIN=$<TARGET_FILE:edgegrasp-server>"
  "EDGEGRASP_SERVER_BACKEND=$<IF:$<BOOL:${EDGEGRASP_SERVER_TORCH}>,torch,opencv>"
  "PYTHONDONTWRITEBYTECODE=1")
if(TARGET edgegrasp-edge)
  # Without the edge the live capture skips; the golden and TLS parts still run.
  list(APPEND _wireshark_env "EDGEGRASP_EDGE_BIN=$<TARGET_FILE:edgegrasp-edge>")
endif()
add_test(NAME wireshark.dissector
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_dissector.py)
set_tests_properties(wireshark.dissector PROPERTIES
  ENVIRONMENT "${_wireshark_env}"
  TIMEOUT 300
  LABELS "wireshark")

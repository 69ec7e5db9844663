# Parameters of edgegrasp_edge (private namespace). Paths are relative to the working directory
# of roslaunch unless absolute; edgegrasp_demo.launch passes absolute ones.
host: 127.0.0.1
port: 7443              # the server's robots' port
server_name: localhost  # the name the server certificate must carry
insecure: false         # true: plaintext, for a server started --insecure
# ca, cert, key: PEM files of the deployment (scripts/make-certs.sh)
device: robot-1         # must match the device certificate's CN and the server's allowlist
scheme: latent          # latent (int8 encoder + rANS), jpeg, raw
point: 1                # codec operating point: models/codec/encoder_<point>.egm
jpeg_quality: 75
threads: 1              # encoder threads
# models: <repo>/models/codec
# calibration: <repo>/edge_fw/app/config/sim_camera.json   (empty: pixels only, no poses/markers)
base_frame: base_link   # frame_id of the poses and markers (the calibration's base frame)
grasp_height_mm: 0.0    # the plane the jaws close in, above the table
min_score: 0.5          # the edge selector's limits (GraspArray.selected)
min_opening_mm: 5.0
max_opening_mm: 85.0
max_age_ms: 500
answer_timeout_ms: 3000
max_in_flight: 2        # images waiting for answers; newer images are skipped beyond this

# The server's answer for one image. header = the image's header (same stamp and frame_id), so a
# consumer matches it to the picture it came from.
std_msgs/Header header
string base_frame        # frame of the grasps' poses (the calibration's base frame)
string scheme            # what went on the wire: latent:POINT, jpeg:qQ, raw
uint32 payload_bytes     # FRAME data bytes sent
float32 encode_ms        # on the edge
float32 queue_ms         # on the server
float32 decode_ms
float32 detect_ms
float32 total_ms         # image received by the node -> answer received
Grasp[] grasps           # best first, as the server sent them
int32 selected           # index of the grasp the edge's selector would execute; -1: none
string refusal           # why none was selected (the selector's reason), empty otherwise

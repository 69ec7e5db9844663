# One grasp the edgegrasp server found, as the edge received it (protocol/SPEC.md 5.4), and, when
# the node has a camera/table calibration, the same grasp in the robot base frame.

# --- image pixels (pixel-corner origin, x right, y down), of the image the grasp came from ---
float32 cx             # rectangle centre
float32 cy
float32 width          # gripper opening, along (cos angle, sin angle)
float32 height         # plate size, across it
float32 angle          # radians, [-pi/2, pi/2), counter-clockwise from the image x axis
float32 score          # [0, 1]
uint16 object_id       # index of the object within this frame's detections
float32[4] object_box  # the object's axis-aligned box: x0, y0, x1, y1

# --- base frame (GraspArray.base_frame), only when has_pose ---
bool has_pose
geometry_msgs/Pose pose        # metres (REP-103); orientation = R_base_gripper: x closing axis,
                               # z approach (towards the object), y = z cross x
float64 opening_mm             # distance between the two jaw points
float64 plate_mm               # the rectangle's height at the same plane
float64 yaw_rad                # closing direction in the table plane, [-pi/2, pi/2)
float64 height_above_table_mm  # of the plane the jaws were placed in

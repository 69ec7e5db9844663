#!/usr/bin/python3
"""Writes the synthetic marked points of the edgegrasp-calibrate CTest (calibrate_tool_test.cmake).

A known camera pose (synthetic_truth.json) views an 8 x 6 grid on a table whose surface is at
z = 50 mm in the base frame; the CSV holds each visible grid point's pixel (pixel-corner origin,
Gaussian noise sigma = 0.5 px per axis, seed 20240601) and its table coordinates (mm, table frame
= base frame lowered by 50 mm). Run from this folder: /usr/bin/python3 make_synthetic_points.py
"""
import json
import math

import numpy as np

TABLE_HEIGHT_MM = 50.0
W, H, FX, FY, CX, CY = 320, 240, 277.0, 277.0, 160.0, 120.0


def unit(v):
    return v / np.linalg.norm(v)


def main():
    camera = np.array([170.0, -60.0, TABLE_HEIGHT_MM + 560.0])
    target = np.array([420.0, 20.0, TABLE_HEIGHT_MM])
    z = unit(target - camera)
    hint = np.array([-1.0, 0.0, 0.0])  # image down = towards the robot
    y = unit(hint - hint.dot(z) * z)
    x = np.cross(y, z)
    r = np.column_stack([x, y, z])
    tilt = math.degrees(math.acos(-z[2]))

    rng = np.random.default_rng(20240601)
    rows = []
    for gx in np.linspace(230.0, 650.0, 8):
        for gy in np.linspace(-250.0, 270.0, 6):
            p_base = np.array([gx, gy, TABLE_HEIGHT_MM])
            pc = r.T @ (p_base - camera)
            u = FX * pc[0] / pc[2] + CX
            v = FY * pc[1] / pc[2] + CY
            if not (4.0 <= u <= W - 4.0 and 4.0 <= v <= H - 4.0):
                continue
            nu, nv = rng.normal(0.0, 0.5, 2)
            rows.append((u + nu, v + nv, gx, gy))

    with open("synthetic_points.csv", "w") as f:
        f.write("# made by make_synthetic_points.py: camera at (%.1f, %.1f, %.1f) mm, "
                "optical axis tilted %.2f deg, table at z = %.0f mm, noise 0.5 px\n"
                % (*camera, tilt, TABLE_HEIGHT_MM))
        f.write("u,v,x_mm,y_mm\n")
        for u, v, gx, gy in rows:
            f.write("%.4f,%.4f,%.1f,%.1f\n" % (u, v, gx, gy))
    truth = {
        "version": 1,
        "description": "ground truth of synthetic_points.csv (tilt %.2f deg)" % tilt,
        "intrinsics": {"image_width": W, "image_height": H, "fx": FX, "fy": FY, "cx": CX,
                       "cy": CY},
        "T_base_camera": {"rotation": r.tolist(), "translation_mm": camera.tolist()},
        "table": {"height_mm": TABLE_HEIGHT_MM},
    }
    with open("synthetic_truth.json", "w") as f:
        json.dump(truth, f, indent=2)
        f.write("\n")
    print("%d points, tilt %.2f deg" % (len(rows), tilt))


if __name__ == "__main__":
    main()

"""Rendered grasp scenes: procedural objects settled by Blender's rigid-body simulation, rendered
by Cycles, labelled with antipodal grasps computed from the meshes (README.md beside this file).

Everything but `blender/` is plain numpy, importable by /usr/bin/python3 and by Blender's Python.
"""

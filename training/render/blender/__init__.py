"""The parts that run inside Blender (bpy, mathutils): scene building, settling, rendering."""

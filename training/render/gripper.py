"""The parallel-jaw gripper the labels are made for (the emulator's: hal/canopen gripper_config)."""
from __future__ import annotations

import dataclasses
import math


@dataclasses.dataclass(frozen=True)
class Gripper:
    max_opening_mm: float = 85.0    # GripperConfig::max_width_m
    min_contact_mm: float = 5.0     # thinner parts (a decal, a sheet) cannot be pinched
    finger_width_mm: float = 20.0   # plate size across the opening: the rectangle's height
    finger_thickness_mm: float = 8.0
    finger_length_mm: float = 40.0  # the object may rise this far above the contacts (palm)
    clearance_mm: float = 5.0       # free gap each side of the contacts before the jaws close
    friction: float = 0.45          # mu: friction cone half-angle atan(0.45) = 24.2 deg
    max_axis_tilt_deg: float = 15.0  # grasp axis vs the image plane (approach along the view ray)
    min_height_mm: float = 5.0      # contacts above the table so the fingertips clear it

    @property
    def cone_cos(self) -> float:
        return math.cos(math.atan(self.friction))

    @property
    def max_contact_mm(self) -> float:
        """Widest contact span: the open jaws also need the clearance on each side."""
        return self.max_opening_mm - 2.0 * self.clearance_mm


DEFAULT = Gripper()

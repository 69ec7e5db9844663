"""Helpers shared by the training packages (codec, detector)."""

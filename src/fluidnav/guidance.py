"""Line-of-sight guidance (SPEC 8)."""

"""What turns other data into a Trajectory: keyframes, physics, motion capture."""

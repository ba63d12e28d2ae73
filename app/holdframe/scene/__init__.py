"""Scenes of tracks (no Qt): the model (`model`), the pipeline that turns a track into its
result (`pipeline`), and the version-2 timed-path file (`file`)."""

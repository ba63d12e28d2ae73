"""Every limit on what a user may set or a file may hold, defined once.

The filter (`core.bilateral`), the file readers and writers (`core.timed_path`, `sources.bvh`),
the command line (`cli`) and the editor's panel all read these constants, so a value one of them
accepts is accepted by all of them: a file the command line writes opens in the editor, and a
value the panel can show is one the file may hold.
"""

from __future__ import annotations

#: σs, the temporal reach of a hold, seconds. Below 1 ms no input device resolves anything;
#: past 10 s a "hold" spans longer than any sketch.
SIGMA_S_MIN = 0.001
SIGMA_S_MAX = 10.0
#: σv, which poses count as "the same pose", space units. The bounds keep 1/σv² finite and
#: non-zero in double precision with room to spare (σv → 1e12 is "any pose is the same").
#: The automatic σv is kept within them too.
SIGMA_V_MIN = 1e-4
SIGMA_V_MAX = 1e12
#: Passes of the filter and the strongest blend of its warp.
MAX_PASSES = 20
MAX_STRENGTH = 2.0
#: Orientation scale L of a rigid body, px per radian.
ANGLE_SCALE_MAX = 1000.0

#: Times: the smallest step between samples (1 ns; no recording or frame rate is finer), and
#: the largest magnitude (≈ 11.6 days; a step of 1 ns is still ≥ 8 ulp there).
MIN_TIME_STEP = 1e-9
MAX_TIME = 1e6
#: Largest coordinate magnitude; beyond this squared distances overflow.
MAX_COORDINATE = 1e100
#: Highest fixed frame rate: a frame every 10 `MIN_TIME_STEP` (rounding never makes a step
#: shorter than `MIN_TIME_STEP`).
MAX_FPS = 0.1 / MIN_TIME_STEP
#: Lowest fixed frame rate: one frame per `MAX_TIME` (a BVH frame time reads back).
MIN_FPS = 1.0 / MAX_TIME
#: Lowest chart rate (frames per second of the timing chart) a file or the panel may set: the
#: chart's frames are a fixed-rate sampling like ``--fps``, and one chart frame (1/rate s) must
#: stay a finite time (5e-324 fps made it infinite, and the timing edits NaN).
MIN_CHART_FPS = MIN_FPS

#: The memory budget, as numbers in one motion file (times, coordinates, source times, BVH
#: channel values). A writer refuses up front to produce more; every file within it reads back.
#: 8 million numbers: a 10⁶-frame 2-D retiming (4 × 10⁶ numbers) fits with room.
MAX_VALUES = 8_000_000
#: The most frames any fixed-rate sampling may produce (one number per frame at the least).
MAX_FRAMES = MAX_VALUES
#: The most JSON values (numbers, strings, lists, objects) a motion file may hold, counted in
#: its text before it is parsed: every number of `MAX_VALUES` with the row around it, and as
#: much again for the extra keys. A parsed value costs about 100 bytes at most, so no file
#: takes more than ~1.6 GB to read, whatever its extra keys hold (a 245 MiB file of empty
#: lists would have taken 6.3 GB).
MAX_JSON_VALUES = 2 * MAX_VALUES
#: The longest JSON text of one number with its separator: ``-2.2250738585072014e-308,`` plus
#: the brackets of a one-coordinate row.
BYTES_PER_VALUE = 28
#: Largest file Holdframe reads: every file within `MAX_VALUES` fits, plus room for the embedded
#: BVH text of a capture and the editor's settings. Writers refuse to write anything larger.
MAX_FILE_BYTES = BYTES_PER_VALUE * MAX_VALUES + 32 * 2**20
#: Deepest BVH joint hierarchy (real skeletons have fewer than 20 levels).
MAX_BVH_DEPTH = 200

#: Longest ease σe a user may ask for, seconds (core, CLI and panel), and its default.
MAX_EASE = 0.5
DEFAULT_EASE = 0.06

#: Exaggeration of the cartoon timing (`core.shaping`): 0 = none (holds as the filter makes
#: them, no eases added), 1 = the default (eases of four halvings, holds a quarter longer),
#: 2 = strong.
EXAGGERATION_MIN = 0.0
EXAGGERATION_MAX = 2.0
EXAGGERATION_DEFAULT = 1.0
#: Accent on turns: 0 = none, 1 = the default depth, 2 = twice as deep.
ACCENT_MIN = 0.0
ACCENT_MAX = 2.0
ACCENT_DEFAULT = 1.0
#: How a motion begins and ends: from and to rest, at the drawn speed, or as a seamless cycle.
ENDS_CHOICES = ("rest", "continue", "loop")
ENDS_DEFAULT = "rest"
#: Path edits (`core.path_edit`): the radius of a smoothing, of a dragged point's falloff and
#: how near the path a redrawn section must start and end, space units (sheet px for strokes).
MIN_PATH_RADIUS = 0.5
MAX_PATH_RADIUS = 5000.0
#: Performance timing (`core.perform`): the capture speeds a take may be recorded at are
#: `scene.model.CAPTURE_SPEEDS`; the most a pen's pressure lengthens a hold (×, at full
#: pressure) is this.
MAX_EMPHASIS = 3.0

#: Squash and stretch amount of a track's look (`core.deform`): 0 = none, 1 = the most (a
#: sprite stretched up to 1.5 × along its travel).
SQUASH_MIN = 0.0
SQUASH_MAX = 1.0

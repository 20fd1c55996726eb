"""Slots of the three small arrays the kernel takes: integer settings, float settings, carried state.

The settings are computed once per ``(PadSpec, FeatureParams)`` by
:func:`footsee.features.api.kernel_config`, with the same Python arithmetic the
reference uses (so thresholds are the same doubles). The carried state is
:class:`~footsee.features.FeatureState` without its label memory, which travels
as an int8 image.
"""

# -- integer settings (int64 array) -------------------------------------------
I_CONTACT = 0        # contact_level
I_MIN_SENSELS = 1    # min_foot_sensels
I_CONNECTIVITY = 2   # 1: 4-neighbour, 2: 8-neighbour
I_BOX_H = 3          # the foot box in sensels, front-back
I_BOX_W = 4          # and left-right
I_ANKLE_ROWS = 5
I_NEAREST = 6        # 1: segmentation "nearest", 0: "box"
I_CONTINUITY = 7     # 1: left_right "continuity", 0: "facing"
I_HU_SOURCE = 8      # HU_RELATIVE, HU_PRESSURE or HU_CONTACT
I_LOAD = 9           # 1: load features on
I_LOAD_FRAMES = 10   # load_calibration_frames
I_OFFSET = 11        # 1: COP-offset features on
I_SIGNED_LOG = 12    # 1: hu_scaling "signed-log", 0: "raw"
N_INT = 13

HU_RELATIVE, HU_PRESSURE, HU_CONTACT = 0, 1, 2

# -- float settings (float64 array) -------------------------------------------
F_PITCH = 0
F_X0 = 1
F_Z0 = 2
F_HALF_ROWS = 3      # (rows - 1) / 2
F_HALF_COLS = 4      # (cols - 1) / 2
F_SENSEL_AREA = 5    # m^2
F_NEWTON = 6         # N per level and sensel: kpa_per_level * 1000 * sensel_area
F_RATE = 7           # frames per second
F_FULL_ROWS = 8      # full_contact_fraction * box rows
F_MAX_CROSS = 9      # max_cross_width, metres
F_ALPHA = 10         # weight of the COP offset's exponential mean
F_FIT_H = 11         # H * H / 12: principal variance of a uniform box, along
F_FIT_W = 12         # W * W / 12, across
F_TWO = 13           # 2.0, a run-time exponent: x ** 2 through libm's pow, as the reference's Python floats
F_LOG_EPS = 14       # eps of the signed log
N_FLOAT = 15

# -- carried state (float64 array) ---------------------------------------------
S_PAIR = 0           # 4 slots: last pair's centroids (left row, left col, right row, right col)
S_HAS_PAIR = 4
S_PREV_COP = 5       # 2 slots: previous frame's COP (x, z)
S_HAS_PREV_COP = 7
S_LOAD_TOTAL = 8     # sum of total force over the calibration frames so far
S_LOAD_N = 9         # their number
S_OFFSET_REF = 10    # 2 slots: the COP offset's reference
S_HAS_OFFSET_REF = 12
S_OFFSET_HELD = 13   # 2 slots: the last loaded frame's COP
S_HAS_OFFSET_HELD = 15
S_HAS_PREV_LABELS = 16  # the previous frame's labels are the label memory (continuity and a foot)
N_STATE = 17

# -- per-frame outputs ----------------------------------------------------------
# float64 (T, n_features + O_TAIL): the feature vector's n_features columns, then these, relative to its end
O_COP = 0            # 2: overall COP, world (x, z)
O_FOOT_COP = 2       # 4: (left, right) x (x, z)
O_AREAS = 6          # 2
O_FORCE = 8          # 2
O_ANKLE = 10         # 4: (left, right) x (x, z)
O_ANKLE_CELL = 14    # 4: (left, right) x (row, col)
O_HU_RAW = 18        # 7
O_HU_SIGN = 25       # 6: sign(Hu 1..6) of the signed log (the vector's columns 4..9 hold 1 + |h| / eps)
O_TAIL = 31
# bool (T, B_WIDTH)
B_COP_VALID = 0
B_PRESENT = 1        # 2
B_ANKLE_VALID = 3    # 2
B_WIDTH = 5

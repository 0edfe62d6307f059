# Schunk WSG 50 on the iiwa flange, in the flange frame (z out of the flange, fingers slide along x).
# Stroke 0-110 mm, finger speed 5-420 mm/s, grip force 5-80 N (data sheet). The ball is held with its
# centre at `grasp_point`, between the finger pads.
name: wsg50
body: {mass: 0.988, com: [0, 0, 0.036], inertia: [0.0012, 0.0016, 0.0022, 0, 0, 0], half_size: [0.073, 0.025, 0.036]}
finger: {mass: 0.05, half_size: [0.008, 0.011, 0.03], base_z: 0.072}   # each finger box; pads face inward
grasp_point: [0, 0, 0.104]        # [m] held ball centre in the flange frame
stroke_mm: [0, 110]
speed_mm_s: [5, 420]
force_n: [5, 80]
acceleration_mm_s2: [100, 5000]
nominal_opening_mm: 110           # opening at which the fingers are lumped into link 7 for KDL

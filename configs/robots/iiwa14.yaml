# KUKA LBR iiwa 14 R820 with a Schunk WSG 50 (same conventions as iiwa7.yaml). Link offsets
# base->A2, A2->A4, A4->A6, A6->flange are the manufacturer's 0.36, 0.42, 0.40, 0.126 m; link masses are
# Drake's iiwa 14 URDF figures (5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2 kg), inertias plausible.
name: iiwa14
model: LBR iiwa 14 R820
payload_kg: 14.0
joints:
  - {name: iiwa_joint_1, origin: [0, 0, 0.1575], axis: [0, 0, 1], range_deg: [-170, 170],
     mass: 5.76, com: [0, -0.03, 0.12], inertia: [0.0330, 0.0333, 0.0123, 0, 0, 0], radius: 0.065}
  - {name: iiwa_joint_2, origin: [0, 0, 0.2025], axis: [0, 1, 0], range_deg: [-120, 120],
     mass: 6.35, com: [0.0003, 0.042, 0.059], inertia: [0.0305, 0.0304, 0.0110, 0, 0, 0], radius: 0.065}
  - {name: iiwa_joint_3, origin: [0, 0, 0.2045], axis: [0, 0, 1], range_deg: [-170, 170],
     mass: 3.5, com: [0, 0.03, 0.13], inertia: [0.0250, 0.0238, 0.0076, 0, 0, 0], radius: 0.06}
  - {name: iiwa_joint_4, origin: [0, 0, 0.2155], axis: [0, -1, 0], range_deg: [-120, 120],
     mass: 3.5, com: [0, -0.034, 0.067], inertia: [0.0170, 0.0164, 0.0060, 0, 0, 0], radius: 0.06}
  - {name: iiwa_joint_5, origin: [0, 0, 0.1845], axis: [0, 0, 1], range_deg: [-170, 170],
     mass: 3.5, com: [0.0001, 0.021, 0.076], inertia: [0.0100, 0.0087, 0.0045, 0, 0, 0], radius: 0.055}
  - {name: iiwa_joint_6, origin: [0, 0, 0.2155], axis: [0, 1, 0], range_deg: [-120, 120],
     mass: 1.8, com: [0, 0.0006, 0.0004], inertia: [0.0049, 0.0047, 0.0036, 0, 0, 0], radius: 0.05}
  - {name: iiwa_joint_7, origin: [0, 0, 0.081], axis: [0, 0, 1], range_deg: [-175, 175],
     mass: 1.2, com: [0, 0, 0.02], inertia: [0.0010, 0.0010, 0.0010, 0, 0, 0], radius: 0.045}
flange: [0, 0, 0.045]
base_mass: 5.0
# The base stands on a pedestal: the world frame is the base, the floor lies height_m below it. On the floor
# itself the catching hand's dwell takes the forearm into the floor (docs/planner.md "Floor").
mount: {height_m: 0.4, pedestal_radius_m: 0.15}

profiles:
  manufacturer:
    velocity_deg_s: [85, 85, 100, 75, 130, 135, 135]
    torque_nm: [320, 320, 176, 176, 110, 40, 40]
    acceleration_rad_s2: [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72]
  seed:
    velocity_rad_s: [10, 10, 10, 10, 10, 10, 10]
    torque_nm: [300, 300, 300, 300, 300, 300, 300]
    acceleration_rad_s2: [50, 50, 50, 50, 50, 50, 50]
  # `datasheet`: KUKA's speed and torque limits and nothing else. KUKA publishes no acceleration limit, so each
  # joint's is only what its torque can give it on its own inertia in any configuration (max_q tau_max / M_ii,
  # `juggler-feasibility --robot iiwa14 --acceleration-bound`): never the binding limit; the planner's torque
  # check along every plan is.
  datasheet:
    velocity_deg_s: [85, 85, 100, 75, 130, 135, 135]
    torque_nm: [320, 320, 176, 176, 110, 40, 40]
    acceleration_rad_s2: [4340, 225, 5204, 212, 8304, 795, 11102]

gripper: {include: wsg50.yaml}

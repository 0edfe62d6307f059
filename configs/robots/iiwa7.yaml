# KUKA LBR iiwa 7 R800 with a Schunk WSG 50: the single source of the arm's kinematics, inertias and
# limits. The simulator's MJCF and the controller's / planner's KDL chain are both generated from it
# (tests/common/test_robot_model.cpp holds them against each other).
#
# Frames: every link frame is parallel to the world frame when q = 0 (the arm stands straight up, z up).
# A joint's `origin` is the position of its frame in the previous joint's frame (the first: in the base
# frame); `com` and `inertia` of a link are in its joint's frame: inertia = [ixx, iyy, izz, ixy, ixz, iyz]
# about the centre of mass [kg m^2]. Link offsets base->A2, A2->A4, A4->A6, A6->flange are the
# manufacturer's 0.34, 0.40, 0.40, 0.126 m; masses and inertias are plausible public-model values
# `radius`: the link's collision capsule (joint origin to the next joint / the flange), for the simulator's
# floor contacts and the planner's floor clearance.
# (total 15.5 kg of links above the base).
name: iiwa7
model: LBR iiwa 7 R800
payload_kg: 7.0
joints:
  - {name: iiwa_joint_1, origin: [0, 0, 0.1575], axis: [0, 0, 1], range_deg: [-170, 170],
     mass: 2.7025, com: [0, -0.03, 0.12], inertia: [0.0170, 0.0162, 0.0060, 0, 0, 0], radius: 0.065}
  - {name: iiwa_joint_2, origin: [0, 0, 0.1825], axis: [0, 1, 0], range_deg: [-120, 120],
     mass: 2.7258, com: [0.0003, 0.042, 0.059], inertia: [0.0170, 0.0164, 0.0062, 0, 0, 0], radius: 0.065}
  - {name: iiwa_joint_3, origin: [0, 0, 0.2], axis: [0, 0, 1], range_deg: [-170, 170],
     mass: 3.175, com: [0, 0.03, 0.13], inertia: [0.0250, 0.0238, 0.0076, 0, 0, 0], radius: 0.06}
  - {name: iiwa_joint_4, origin: [0, 0, 0.2], axis: [0, -1, 0], range_deg: [-120, 120],
     mass: 2.73, com: [0, -0.034, 0.067], inertia: [0.0170, 0.0164, 0.0060, 0, 0, 0], radius: 0.06}
  - {name: iiwa_joint_5, origin: [0, 0, 0.2], axis: [0, 0, 1], range_deg: [-170, 170],
     mass: 1.69, com: [0.0001, 0.021, 0.076], inertia: [0.0100, 0.0087, 0.0045, 0, 0, 0], radius: 0.055}
  - {name: iiwa_joint_6, origin: [0, 0, 0.2], axis: [0, 1, 0], range_deg: [-120, 120],
     mass: 1.8, com: [0, 0.0006, 0.0004], inertia: [0.0049, 0.0047, 0.0036, 0, 0, 0], radius: 0.05}
  - {name: iiwa_joint_7, origin: [0, 0, 0.081], axis: [0, 0, 1], range_deg: [-175, 175],
     mass: 0.4, com: [0, 0, 0.02], inertia: [0.0010, 0.0010, 0.0010, 0, 0, 0], radius: 0.045}
flange: [0, 0, 0.045]      # flange in joint 7's frame
base_mass: 3.863           # link 0 (fixed to the world; no effect on the dynamics)
# The base stands on a pedestal: the world frame is the base, the floor lies height_m below it. On the floor
# itself the catching hand's dwell takes the forearm into the floor (docs/planner.md "Floor").
mount: {height_m: 0.4, pedestal_radius_m: 0.15}

# Limit profiles. `manufacturer`: KUKA's data sheet (speed, torque); acceleration: Drake's measured iiwa 14
# figures (none published for the iiwa 7; the same drives). `seed`: the permissive limits the models of the
# seed report's time carried (10 rad/s, 300 Nm on every joint); the seed's own acceleration bounds are not
# stated, 50 rad/s^2 is assumed.
profiles:
  manufacturer:
    velocity_deg_s: [98, 98, 100, 130, 140, 180, 180]
    torque_nm: [176, 176, 110, 110, 110, 40, 40]
    acceleration_rad_s2: [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72]
  seed:
    velocity_rad_s: [10, 10, 10, 10, 10, 10, 10]
    torque_nm: [300, 300, 300, 300, 300, 300, 300]
    acceleration_rad_s2: [50, 50, 50, 50, 50, 50, 50]
  # `datasheet`: KUKA's speed and torque limits and nothing else. KUKA publishes no acceleration limit, so each
  # joint's is only what its torque can give it on its own inertia in any configuration (max_q tau_max / M_ii,
  # `juggler-feasibility --robot iiwa7 --acceleration-bound`): never the binding limit; the planner's torque
  # check along every plan is.
  datasheet:
    velocity_deg_s: [98, 98, 100, 130, 140, 180, 180]
    torque_nm: [176, 176, 110, 110, 110, 40, 40]
    acceleration_rad_s2: [3417, 178, 3441, 177, 8836, 949, 11102]

gripper: {include: wsg50.yaml}

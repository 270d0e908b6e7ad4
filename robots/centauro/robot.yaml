# CENTAURO parameter table: the single source of the project's CENTAURO model.
#
# wbqp.description reads this file and emits (a) the pinocchio model (free-flyer root)
# and (b) the MuJoCo scene. Where every figure came from: README.md beside this file.
# Units: length m, mass kg, inertia kg m^2 (about the link CoM, link axes),
# angle rad, effort N m, velocity rad/s. Joint origins are the child link frame in
# the parent link frame (xyz, then roll-pitch-yaw about fixed x, y, z); joint axes
# are in the child link frame.
# Leg numbering: 1 front-left (+x,+y), 2 front-right, 3 rear-left, 4 rear-right.
# Pelvis frame: x forward, y left, z up.
format: 1
name: centauro
root: pelvis

# Wheels, legs 1..4. The wheel link origin is the wheel centre and its z axis the
# spin axis. forward_sign: the sign of the spin-joint velocity that drives the wheel
# towards its heading (+x at home) when rolling: legs 1 and 3 +1, legs 2 and 4 -1
# (the URDF axes are mirrored). tests/test_description.py checks it by kinematics.
wheels:
  radius: 0.078
  width: 0.110
  legs:
    - {leg: 1, wheel: wheel_1, spin_joint: j_wheel_1, steering_joint: ankle_yaw_1, hip_yaw_joint: hip_yaw_1, forward_sign: 1}
    - {leg: 2, wheel: wheel_2, spin_joint: j_wheel_2, steering_joint: ankle_yaw_2, hip_yaw_joint: hip_yaw_2, forward_sign: -1}
    - {leg: 3, wheel: wheel_3, spin_joint: j_wheel_3, steering_joint: ankle_yaw_3, hip_yaw_joint: hip_yaw_3, forward_sign: 1}
    - {leg: 4, wheel: wheel_4, spin_joint: j_wheel_4, steering_joint: ankle_yaw_4, hip_yaw_joint: hip_yaw_4, forward_sign: -1}

# Steering convention, valid while the ankle-yaw axis is vertical (as at home):
#   heading_i = home_heading + hip_yaw_sign * (hip_yaw_i - hip_yaw_i,home)
#                            + ankle_yaw_sign * (ankle_yaw_i - ankle_yaw_i,home)
# heading is the wheel's rolling direction in the pelvis frame, about +z, rad.
# At home ankle_yaw_i = -hip_yaw_i and every wheel points along +x;
# ankle_yaw = 0 is NOT straight (it leaves the wheels at about +-42.8 deg).
steering:
  home_heading: 0.0
  hip_yaw_sign: -1
  ankle_yaw_sign: -1

# Collision shapes (the project's own). Wheels get a cylinder of wheels.radius and
# wheels.width about their spin axis automatically. The pelvis box is a safety
# contact with the ground only (robot geoms never collide with each other).
collision:
  - {link: pelvis, type: box, size: [0.61, 0.36, 0.2892], pos: [0.0, 0.0, 0.0836]}

# MuJoCo settings (seen to work on this model, see README.md).
mujoco:
  timestep: 0.001
  integrator: implicitfast
  cone: elliptic
  solver: Newton
  iterations: 100
  ls_iterations: 50
  friction: [1.0, 0.005, 0.0001]
  # Joint servos, matched by the longest joint-name prefix. Position servos:
  # kp in N m/rad, kv in N m s/rad. Velocity servos (wheels): kv in N m s/rad.
  servos:
    - {prefix: hip_yaw, mode: position, kp: 1000.0, kv: 30.0}
    - {prefix: hip_pitch, mode: position, kp: 1500.0, kv: 40.0}
    - {prefix: knee_pitch, mode: position, kp: 1500.0, kv: 40.0}
    - {prefix: ankle_pitch, mode: position, kp: 1000.0, kv: 20.0}
    - {prefix: ankle_yaw, mode: position, kp: 300.0, kv: 5.0}
    - {prefix: torso_yaw, mode: position, kp: 1000.0, kv: 30.0}
    - {prefix: j_arm, mode: position, kp: 300.0, kv: 10.0}
    - {prefix: j_wheel, mode: velocity, kv: 10.0}

# Series-elastic transmissions (report eq. 13-14), matched by the longest joint-name
# prefix, every figure reflected to the joint side. stiffness K_t [N m/rad] and damping
# D_t [N m s/rad] of the passive element (the torque-sensing element in series with the
# gearbox); motor_inertia B_m [kg m^2] and motor_damping D_m [N m s/rad].
# NO PUBLIC PER-JOINT FIGURE WAS FOUND for CENTAURO (the report, the public description
# and FACTS.md give none): these are STATED ASSUMPTIONS of the right order for IIT's
# torque-sensed actuators, chosen so that the gravity sag tau_g / K_t is of the order of
# 0.01 rad at home on the legs. Replace them with identified values when available.
transmission:
  source: "assumed (no public per-joint figure); see robots/centauro/README.md"
  joints:
    - {prefix: hip_yaw, stiffness: 5000.0, damping: 5.0, motor_inertia: 0.5, motor_damping: 5.0}
    - {prefix: hip_pitch, stiffness: 10000.0, damping: 10.0, motor_inertia: 0.8, motor_damping: 8.0}
    - {prefix: knee_pitch, stiffness: 10000.0, damping: 10.0, motor_inertia: 0.8, motor_damping: 8.0}
    - {prefix: ankle_pitch, stiffness: 5000.0, damping: 5.0, motor_inertia: 0.5, motor_damping: 5.0}
    - {prefix: ankle_yaw, stiffness: 2000.0, damping: 2.0, motor_inertia: 0.1, motor_damping: 1.0}
    - {prefix: j_wheel, stiffness: 2000.0, damping: 2.0, motor_inertia: 0.1, motor_damping: 1.0}
    - {prefix: torso_yaw, stiffness: 5000.0, damping: 5.0, motor_inertia: 0.5, motor_damping: 5.0}
    - {prefix: j_arm, stiffness: 3000.0, damping: 3.0, motor_inertia: 0.2, motor_damping: 2.0}

# Kinematic tree and inertials (figures from the public CENTAURO description; the
# seeding script is extract_figures.py). Links without mass are frames only.
links:
  - {name: base_link}
  - {name: pelvis, mass: 26.584529, com: [-0.0016320207, 0.0026534004000000003, 0.079167428], inertia: [0.39195477, 0.024781258999999996, 0.017108606999999998, 1.0000708999999999, 0.0052627106000000005, 1.0679988999999999]}
  - {name: imu_link}
  - {name: torso_2, mass: 12.553731, com: [-0.019497794, 0.0045317835, 0.13768283], inertia: [0.063643392, 8.939e-05, -0.00086873, 0.02680235, -4.657e-05, 0.04743015]}
  - {name: arm1_1, mass: 1.9628675, com: [-0.0074457212, 0.03410796, 0.00010978102], inertia: [0.0053547717, 0.00036428926, 1.5089568e-05, 0.0033923328, 5.5692312e-05, 0.0068921413]}
  - {name: arm1_2, mass: 1.8595811, com: [0.058142302, 5.7450803e-05, -0.077477683], inertia: [0.013776643, 3.7788675e-05, 0.0037690171, 0.015677464, -9.4893549e-06, 0.0046317657]}
  - {name: arm1_3, mass: 1.6678109, com: [0.014625194, 0.0008172672, -0.028333545], inertia: [0.0064480435, -0.00015639093, 0.0012205359, 0.0073372077, 8.9941532e-05, 0.0036738448]}
  - {name: arm1_4, mass: 1.3157289, com: [-0.0076833067, -0.040302205, -0.043492779], inertia: [0.004330394, -0.00011737391, -0.00041923199, 0.0038539919, -0.00079573038, 0.0017594689]}
  - {name: arm1_5, mass: 1.4908547, com: [-0.00011079615, 0.011590836, -0.07816026], inertia: [0.0085692128, 1.7856252e-05, 1.9379365e-05, 0.0077454159, -0.00032860094, 0.0027441921]}
  - {name: arm1_6, mass: 1.1263612, com: [-4.6502396e-06, -0.038014094, -0.069926878], inertia: [0.0051871784, 2.724437e-05, 2.2833496e-06, 0.0048037789, -0.00072165653, 0.0012771388]}
  - {name: arm1_7, mass: 0.27966428, com: [0.0, 0.0, 0.03127057], inertia: [0.00014415192, 9.8651826e-08, 0.0, 0.0001441701, 0.0, 6.0500616e-05]}
  - {name: ft_arm1, mass: 0.37827821, com: [8.2161929e-05, 0.0026334189, -0.016465877], inertia: [0.00023321716, 2.3681435e-06, -1.8039102e-06, 0.00020626291, 3.158829e-05, 0.00027399881]}
  - {name: arm2_1, mass: 1.9628675, com: [-0.0074457212, -0.03410796, 0.00010978102], inertia: [0.0053547717, -0.00036428926, 1.5089568e-05, 0.0033923328, -5.5692312e-05, 0.0068921413]}
  - {name: arm2_2, mass: 1.8595811, com: [0.058142302, -5.7450803e-05, -0.077477683], inertia: [0.013776643, -3.7788675e-05, 0.0037690171, 0.015677464, 9.4893549e-06, 0.0046317657]}
  - {name: arm2_3, mass: 1.6678109, com: [0.014625194, -0.0008172672, -0.028333545], inertia: [0.0064480435, 0.00015639093, 0.0012205359, 0.0073372077, -8.9941532e-05, 0.0036738448]}
  - {name: arm2_4, mass: 1.3157289, com: [-0.0076833067, 0.040302205, -0.043492779], inertia: [0.004330394, 0.00011737391, -0.00041923199, 0.0038539919, 0.00079573038, 0.0017594689]}
  - {name: arm2_5, mass: 1.4908547, com: [-0.00011079615, -0.011590836, -0.07816026], inertia: [0.0085692128, -1.7856252e-05, 1.9379365e-05, 0.0077454159, 0.00032860094, 0.0027441921]}
  - {name: arm2_6, mass: 1.1263612, com: [-4.6502396e-06, 0.038014094, -0.069926878], inertia: [0.0051871784, -2.724437e-05, 2.2833496e-06, 0.0048037789, 0.00072165653, 0.0012771388]}
  - {name: arm2_7, mass: 0.27966428, com: [0.0, -0.0, 0.03127057], inertia: [0.00014415192, -9.8651826e-08, 0.0, 0.0001441701, 0.0, 6.0500616e-05]}
  - {name: ft_arm2, mass: 0.37827821, com: [8.2161929e-05, -0.0026334189, -0.016465877], inertia: [0.00023321716, -2.3681435e-06, -1.8039102e-06, 0.00020626291, -3.158829e-05, 0.00027399881]}
  - {name: ball1, mass: 1.27, com: [-1.0072498e-05, 3.7590658e-05, 0.019772332], inertia: [0.0023061092, 2.9181758e-07, -2.1246683999999997e-07, 0.0023053155000000002, 7.9290978e-07, 0.0030675615999999997]}
  - {name: ball1_tip}
  - {name: arm1_8, mass: 0.0, com: [0.0, 0.0, 0.0], inertia: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
  - {name: ball2, mass: 1.27, com: [-1.0072498e-05, 3.7590658e-05, 0.019772332], inertia: [0.0023061092, 2.9181758e-07, -2.1246683999999997e-07, 0.0023053155000000002, 7.9290978e-07, 0.0030675615999999997]}
  - {name: ball2_tip}
  - {name: arm2_8, mass: 0.0, com: [0.0, 0.0, 0.0], inertia: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
  - {name: neck_1, mass: 0.33878686, com: [0.0, 0.0, 0.0], inertia: [0.0003718568, -9.42983e-05, -2.80644e-05, 0.0001886879, -1.54534e-05, 0.0005023443]}
  - {name: velodyne_motor, mass: 0.33878686, com: [0.0, 0.0, 0.0], inertia: [0.0003718568, -9.42983e-05, -2.80644e-05, 0.0001886879, -1.54534e-05, 0.0005023443]}
  - {name: d435_head_motor, mass: 0.33878686, com: [0.0, 0.0, 0.0], inertia: [0.0003718568, -9.42983e-05, -2.80644e-05, 0.0001886879, -1.54534e-05, 0.0005023443]}
  - {name: D435_head_camera_bottom_screw_frame}
  - {name: D435_head_camera_link, mass: 0.564, com: [0.0, 0.0, 0.0], inertia: [0.003881243, 0.0, 0.0, 0.00049894, 0.0, 0.003879257]}
  - {name: D435_head_camera_depth_frame}
  - {name: D435_head_camera_depth_optical_frame}
  - {name: D435_head_camera_left_ir_frame}
  - {name: D435_head_camera_left_ir_optical_frame}
  - {name: D435_head_camera_right_ir_frame}
  - {name: D435_head_camera_right_ir_optical_frame}
  - {name: D435_head_camera_color_frame}
  - {name: D435_head_camera_color_optical_frame}
  - {name: D435_head_camera_accel_frame}
  - {name: D435_head_camera_accel_optical_frame}
  - {name: D435_head_camera_gyro_frame}
  - {name: D435_head_camera_gyro_optical_frame}
  - {name: velodyne_calib_base_link, mass: 0.83, com: [0.0, 0.0, 0.03585], inertia: [0.000908059425, 0.0, 0.0, 0.000908059425, 0.0, 0.0011049624]}
  - {name: velodyne_calib, mass: 0.01, com: [0.0, 0.0, 0.0], inertia: [1.0e-07, 0.0, 0.0, 1.0e-07, 0.0, 1.0e-07]}
  - {name: D435i_camera_bottom_screw_frame}
  - {name: D435i_camera_link, mass: 0.564, com: [0.0, 0.0, 0.0], inertia: [0.003881243, 0.0, 0.0, 0.00049894, 0.0, 0.003879257]}
  - {name: D435i_camera_depth_frame}
  - {name: D435i_camera_depth_optical_frame}
  - {name: D435i_camera_left_ir_frame}
  - {name: D435i_camera_left_ir_optical_frame}
  - {name: D435i_camera_right_ir_frame}
  - {name: D435i_camera_right_ir_optical_frame}
  - {name: D435i_camera_color_frame}
  - {name: D435i_camera_color_optical_frame}
  - {name: D435i_camera_accel_frame}
  - {name: D435i_camera_accel_optical_frame}
  - {name: D435i_camera_gyro_frame}
  - {name: D435i_camera_gyro_optical_frame}
  - {name: T265_camera_pose_frame, mass: 0.068024, com: [0.0, 0.0, 0.0], inertia: [3.9782e-06, 0.0, 3.4641e-08, 6.5045e-05, 0.0, 6.7499e-05]}
  - {name: T265_camera_link}
  - {name: T265_camera_fisheye1_rgb_frame}
  - {name: T265_camera_fisheye2_rgb_frame}
  - {name: T265_camera_fisheye1_optical_frame}
  - {name: T265_camera_fisheye2_optical_frame}
  - {name: T265_camera_accel_frame}
  - {name: T265_camera_accel_optical_frame}
  - {name: T265_camera_gyro_frame}
  - {name: T265_camera_gyro_optical_frame}
  - {name: hip1_1, mass: 2.3349153, com: [0.0003595855, 0.033338818000000006, -0.059190309], inertia: [0.0068405374, 1.8572633e-05, -4.8325972e-05, 0.0026261815, 0.0001564273, 0.0066933354]}
  - {name: hip2_1, mass: 3.4572118, com: [-4.6285952e-06, -0.2214019, 0.03316685], inertia: [0.050469853, -7.784938699999999e-06, -9.220580999999999e-06, 0.008181596999999999, 0.0059796848, 0.048213808999999996]}
  - {name: knee_1, mass: 2.1199315, com: [0.00012063381, 0.14620674, 0.029740711000000003], inertia: [0.018426402999999997, 2.8226635999999997e-05, -2.9204348e-05, 0.0047685615, -0.002640771, 0.017793722]}
  - {name: ankle1_1, mass: 1.4023368, com: [0.00012360094, -0.06274712, -0.0049068453], inertia: [0.0049928829, 5.762355699999999e-06, 1.9606394e-05, 0.0017621464, 0.00045315091, 0.0048706328]}
  - {name: ankle2_1, mass: 1.7656714, com: [0.0018496706, -0.00051322371, -0.06730924], inertia: [0.0073976286, 9.7557687e-07, -0.0002295255, 0.0054434358, 3.6337754e-05, 0.0043055053]}
  - {name: wheel_1, mass: 1.11164, com: [0.0, 0.0, -0.0031155904], inertia: [0.0028174054, 0.0, -0.0, 0.0028175648, -0.0, 0.0041817161999999995]}
  - {name: contact_1}
  - {name: hip1_2, mass: 2.3349153, com: [0.0003595855, -0.033338818000000006, -0.059190309], inertia: [0.0068405374, -1.8572633e-05, -4.8325972e-05, 0.0026261815, -0.0001564273, 0.0066933354]}
  - {name: hip2_2, mass: 3.4572118, com: [-4.6285952e-06, -0.2214019, -0.03316685], inertia: [0.050469853, -7.784938699999999e-06, 9.220580999999999e-06, 0.008181596999999999, -0.0059796848, 0.048213808999999996]}
  - {name: knee_2, mass: 2.1199315, com: [0.00012063381, 0.14620674, -0.029740711000000003], inertia: [0.018426402999999997, 2.8226635999999997e-05, 2.9204348e-05, 0.0047685615, 0.002640771, 0.017793722]}
  - {name: ankle1_2, mass: 1.4023368, com: [0.00012360094, -0.06274712, 0.0049068453], inertia: [0.0049928829, 5.762355699999999e-06, -1.9606394e-05, 0.0017621464, -0.00045315091, 0.0048706328]}
  - {name: ankle2_2, mass: 1.7656714, com: [0.0018496706, 0.00051322371, -0.06730924], inertia: [0.0073976286, -9.7557687e-07, -0.0002295255, 0.0054434358, -3.6337754e-05, 0.0043055053]}
  - {name: wheel_2, mass: 1.11164, com: [0.0, 0.0, 0.0031155904], inertia: [0.0028174054, 0.0, 0.0, 0.0028175648, 0.0, 0.0041817161999999995]}
  - {name: contact_2}
  - {name: hip1_3, mass: 2.3349153, com: [0.0003595855, 0.033338818000000006, -0.059190309], inertia: [0.0068405374, 1.8572633e-05, -4.8325972e-05, 0.0026261815, 0.0001564273, 0.0066933354]}
  - {name: hip2_3, mass: 3.4572118, com: [-4.6285952e-06, -0.2214019, 0.03316685], inertia: [0.050469853, -7.784938699999999e-06, -9.220580999999999e-06, 0.008181596999999999, 0.0059796848, 0.048213808999999996]}
  - {name: knee_3, mass: 2.1199315, com: [0.00012063381, 0.14620674, 0.029740711000000003], inertia: [0.018426402999999997, 2.8226635999999997e-05, -2.9204348e-05, 0.0047685615, -0.002640771, 0.017793722]}
  - {name: ankle1_3, mass: 1.4023368, com: [0.00012360094, -0.06274712, -0.0049068453], inertia: [0.0049928829, 5.762355699999999e-06, 1.9606394e-05, 0.0017621464, 0.00045315091, 0.0048706328]}
  - {name: ankle2_3, mass: 1.7656714, com: [0.0018496706, -0.00051322371, -0.06730924], inertia: [0.0073976286, 9.7557687e-07, -0.0002295255, 0.0054434358, 3.6337754e-05, 0.0043055053]}
  - {name: wheel_3, mass: 1.11164, com: [0.0, 0.0, -0.0031155904], inertia: [0.0028174054, 0.0, -0.0, 0.0028175648, -0.0, 0.0041817161999999995]}
  - {name: contact_3}
  - {name: hip1_4, mass: 2.3349153, com: [0.0003595855, -0.033338818000000006, -0.059190309], inertia: [0.0068405374, -1.8572633e-05, -4.8325972e-05, 0.0026261815, -0.0001564273, 0.0066933354]}
  - {name: hip2_4, mass: 3.4572118, com: [-4.6285952e-06, -0.2214019, -0.03316685], inertia: [0.050469853, -7.784938699999999e-06, 9.220580999999999e-06, 0.008181596999999999, -0.0059796848, 0.048213808999999996]}
  - {name: knee_4, mass: 2.1199315, com: [0.00012063381, 0.14620674, -0.029740711000000003], inertia: [0.018426402999999997, 2.8226635999999997e-05, 2.9204348e-05, 0.0047685615, 0.002640771, 0.017793722]}
  - {name: ankle1_4, mass: 1.4023368, com: [0.00012360094, -0.06274712, 0.0049068453], inertia: [0.0049928829, 5.762355699999999e-06, -1.9606394e-05, 0.0017621464, -0.00045315091, 0.0048706328]}
  - {name: ankle2_4, mass: 1.7656714, com: [0.0018496706, 0.00051322371, -0.06730924], inertia: [0.0073976286, -9.7557687e-07, -0.0002295255, 0.0054434358, -3.6337754e-05, 0.0043055053]}
  - {name: wheel_4, mass: 1.11164, com: [0.0, 0.0, 0.0031155904], inertia: [0.0028174054, 0.0, 0.0, 0.0028175648, 0.0, 0.0041817161999999995]}
  - {name: contact_4}
joints:
  - {name: imu_joint, type: fixed, parent: pelvis, child: imu_link, xyz: [0.248316, 0.0, 0.015], rpy: [0.0, 0.0, 0.0]}
  - {name: base_joint, type: fixed, parent: pelvis, child: base_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: torso_yaw, type: revolute, parent: pelvis, child: torso_2, xyz: [0.2, 0.0, 0.256], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.618, upper: 2.618, effort: 147.0, velocity: 5.7}
  - {name: j_arm1_1, type: revolute, parent: torso_2, child: arm1_1, xyz: [0.0457475, 0.169137, 0.116626], rpy: [0.174533, 0.0, -0.5235988], axis: [0.0, 1.0, 0.0], lower: -3.312, upper: 1.615, effort: 147.0, velocity: 3.86}
  - {name: j_arm1_2, type: revolute, parent: arm1_1, child: arm1_2, xyz: [-0.09015, 0.062, 0.0], rpy: [-0.1745327, 0.0, 0.0], axis: [1.0, 0.0, 0.0], lower: 0.02, upper: 3.431, effort: 147.0, velocity: 3.86}
  - {name: j_arm1_3, type: revolute, parent: arm1_2, child: arm1_3, xyz: [0.09015, 0.0, -0.21815], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.552, upper: 2.566, effort: 147.0, velocity: 6.06}
  - {name: j_arm1_4, type: revolute, parent: arm1_3, child: arm1_4, xyz: [0.045, 0.05515, -0.074], rpy: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], lower: -2.465, upper: 0.28, effort: 147.0, velocity: 6.06}
  - {name: j_arm1_5, type: revolute, parent: arm1_4, child: arm1_5, xyz: [-0.015, -0.05515, -0.095], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.569, upper: 2.562, effort: 55.0, velocity: 11.72}
  - {name: j_arm1_6, type: revolute, parent: arm1_5, child: arm1_6, xyz: [0.0, 0.049, -0.156], rpy: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], lower: -1.529, upper: 1.509, effort: 55.0, velocity: 11.72}
  - {name: j_arm1_7, type: revolute, parent: arm1_6, child: arm1_7, xyz: [0.0, -0.049, -0.174], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.565, upper: 2.569, effort: 28.32, velocity: 20.35}
  - {name: j_ft_1, type: fixed, parent: arm1_7, child: ft_arm1, xyz: [0.0, 0.0, -0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: j_arm2_1, type: revolute, parent: torso_2, child: arm2_1, xyz: [0.0457475, -0.169137, 0.116626], rpy: [-0.174533, 0.0, 0.5235988], axis: [0.0, 1.0, 0.0], lower: -3.3458, upper: 1.6012, effort: 147.0, velocity: 3.86}
  - {name: j_arm2_2, type: revolute, parent: arm2_1, child: arm2_2, xyz: [-0.09015, -0.062, 0.0], rpy: [0.1745327, 0.0, 0.0], axis: [1.0, 0.0, 0.0], lower: -3.4258, upper: -0.0138, effort: 147.0, velocity: 3.86}
  - {name: j_arm2_3, type: revolute, parent: arm2_2, child: arm2_3, xyz: [0.09015, 0.0, -0.21815], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.5614, upper: 2.5606, effort: 147.0, velocity: 6.06}
  - {name: j_arm2_4, type: revolute, parent: arm2_3, child: arm2_4, xyz: [0.045, -0.05515, -0.074], rpy: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], lower: -2.4794, upper: 0.2886, effort: 147.0, velocity: 6.06}
  - {name: j_arm2_5, type: revolute, parent: arm2_4, child: arm2_5, xyz: [-0.015, 0.05515, -0.095], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.5394, upper: 2.5546, effort: 55.0, velocity: 11.72}
  - {name: j_arm2_6, type: revolute, parent: arm2_5, child: arm2_6, xyz: [0.0, -0.049, -0.156], rpy: [0.0, 0.0, 0.0], axis: [0.0, 1.0, 0.0], lower: -1.5154, upper: 1.5156, effort: 55.0, velocity: 11.72}
  - {name: j_arm2_7, type: revolute, parent: arm2_6, child: arm2_7, xyz: [0.0, 0.049, -0.174], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.5554, upper: 2.5686, effort: 28.32, velocity: 20.35}
  - {name: j_ft_2, type: fixed, parent: arm2_7, child: ft_arm2, xyz: [0.0, 0.0, -0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: j_arm1_8, type: fixed, parent: arm1_7, child: ball1, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: j_ball1_tip, type: fixed, parent: ball1, child: ball1_tip, xyz: [0.0, 0.0, -0.07], rpy: [0.0, 0.0, 0.0]}
  - {name: j_ball1_fixed, type: fixed, parent: ball1, child: arm1_8, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: j_arm2_8, type: fixed, parent: arm2_7, child: ball2, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: j_ball2_tip, type: fixed, parent: ball2, child: ball2_tip, xyz: [0.0, 0.0, -0.07], rpy: [0.0, 0.0, 0.0]}
  - {name: j_ball2_fixed, type: fixed, parent: ball2, child: arm2_8, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: neck_base, type: fixed, parent: torso_2, child: neck_1, xyz: [0.0030637045, 0.0061607221, 0.158], rpy: [0.0, 0.0, 0.0]}
  - {name: velodyne_joint, type: fixed, parent: neck_1, child: velodyne_motor, xyz: [0.0822724, 0.0, 0.242], rpy: [0.0, 0.0, 0.0]}
  - {name: d435_head_joint, type: fixed, parent: neck_1, child: d435_head_motor, xyz: [0.06, 0.0, 0.1375], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_joint, type: fixed, parent: d435_head_motor, child: D435_head_camera_bottom_screw_frame, xyz: [0.03015, 0.0, -0.0125], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_link_joint, type: fixed, parent: D435_head_camera_bottom_screw_frame, child: D435_head_camera_link, xyz: [0.0, 0.0175, 0.0125], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_depth_joint, type: fixed, parent: D435_head_camera_link, child: D435_head_camera_depth_frame, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_depth_optical_joint, type: fixed, parent: D435_head_camera_depth_frame, child: D435_head_camera_depth_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435_head_camera_left_ir_joint, type: fixed, parent: D435_head_camera_depth_frame, child: D435_head_camera_left_ir_frame, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_left_ir_optical_joint, type: fixed, parent: D435_head_camera_left_ir_frame, child: D435_head_camera_left_ir_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435_head_camera_right_ir_joint, type: fixed, parent: D435_head_camera_depth_frame, child: D435_head_camera_right_ir_frame, xyz: [0.0, -0.05, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_right_ir_optical_joint, type: fixed, parent: D435_head_camera_right_ir_frame, child: D435_head_camera_right_ir_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435_head_camera_color_joint, type: fixed, parent: D435_head_camera_depth_frame, child: D435_head_camera_color_frame, xyz: [0.0, 0.015, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_color_optical_joint, type: fixed, parent: D435_head_camera_color_frame, child: D435_head_camera_color_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435_head_camera_accel_joint, type: fixed, parent: D435_head_camera_link, child: D435_head_camera_accel_frame, xyz: [-0.00174, 0.00552, 0.0176], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_accel_optical_joint, type: fixed, parent: D435_head_camera_accel_frame, child: D435_head_camera_accel_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435_head_camera_gyro_joint, type: fixed, parent: D435_head_camera_link, child: D435_head_camera_gyro_frame, xyz: [-0.00174, 0.00552, 0.0176], rpy: [0.0, 0.0, 0.0]}
  - {name: D435_head_camera_gyro_optical_joint, type: fixed, parent: D435_head_camera_gyro_frame, child: D435_head_camera_gyro_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: velodyne_calib_base_mount_joint, type: fixed, parent: velodyne_motor, child: velodyne_calib_base_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: velodyne_calib_base_scan_joint, type: fixed, parent: velodyne_calib_base_link, child: velodyne_calib, xyz: [0.0, 0.0, 0.0377], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_joint, type: fixed, parent: pelvis, child: D435i_camera_bottom_screw_frame, xyz: [0.27187, 0.0, 0.0215997], rpy: [0.0, 0.5251508, 0.0]}
  - {name: D435i_camera_link_joint, type: fixed, parent: D435i_camera_bottom_screw_frame, child: D435i_camera_link, xyz: [0.0, 0.0175, 0.0125], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_depth_joint, type: fixed, parent: D435i_camera_link, child: D435i_camera_depth_frame, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_depth_optical_joint, type: fixed, parent: D435i_camera_depth_frame, child: D435i_camera_depth_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435i_camera_left_ir_joint, type: fixed, parent: D435i_camera_depth_frame, child: D435i_camera_left_ir_frame, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_left_ir_optical_joint, type: fixed, parent: D435i_camera_left_ir_frame, child: D435i_camera_left_ir_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435i_camera_right_ir_joint, type: fixed, parent: D435i_camera_depth_frame, child: D435i_camera_right_ir_frame, xyz: [0.0, -0.05, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_right_ir_optical_joint, type: fixed, parent: D435i_camera_right_ir_frame, child: D435i_camera_right_ir_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435i_camera_color_joint, type: fixed, parent: D435i_camera_depth_frame, child: D435i_camera_color_frame, xyz: [0.0, 0.015, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_color_optical_joint, type: fixed, parent: D435i_camera_color_frame, child: D435i_camera_color_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435i_camera_accel_joint, type: fixed, parent: D435i_camera_link, child: D435i_camera_accel_frame, xyz: [-0.00174, 0.00552, 0.0176], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_accel_optical_joint, type: fixed, parent: D435i_camera_accel_frame, child: D435i_camera_accel_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: D435i_camera_gyro_joint, type: fixed, parent: D435i_camera_link, child: D435i_camera_gyro_frame, xyz: [-0.00174, 0.00552, 0.0176], rpy: [0.0, 0.0, 0.0]}
  - {name: D435i_camera_gyro_optical_joint, type: fixed, parent: D435i_camera_gyro_frame, child: D435i_camera_gyro_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: T265_camera_pose_joint, type: fixed, parent: pelvis, child: T265_camera_pose_frame, xyz: [0.29245, 0.00775, 0.063], rpy: [0.0, 0.0, 0.0]}
  - {name: T265_camera_link_joint, type: fixed, parent: T265_camera_pose_frame, child: T265_camera_link, xyz: [0.0, 0.0, 0.0], rpy: [1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: T265_camera_fisheye1_rgb_joint, type: fixed, parent: T265_camera_link, child: T265_camera_fisheye1_rgb_frame, xyz: [-0.0411, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 1.5707963267948966]}
  - {name: T265_camera_fisheye2_rgb_joint, type: fixed, parent: T265_camera_link, child: T265_camera_fisheye2_rgb_frame, xyz: [0.0229, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 1.5707963267948966]}
  - {name: T265_camera_fisheye1_optical_joint, type: fixed, parent: T265_camera_fisheye1_rgb_frame, child: T265_camera_fisheye1_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: T265_camera_fisheye2_optical_joint, type: fixed, parent: T265_camera_fisheye2_rgb_frame, child: T265_camera_fisheye2_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [-1.5707963267948966, 0.0, -1.5707963267948966]}
  - {name: T265_camera_accel_joint, type: fixed, parent: T265_camera_link, child: T265_camera_accel_frame, xyz: [-0.0311, 0.0, 0.00655], rpy: [0.0, 3.141592653589793, 0.0]}
  - {name: T265_camera_accel_optical_joint, type: fixed, parent: T265_camera_accel_frame, child: T265_camera_accel_optical_frame, xyz: [-0.0311, 0.0, 0.00655], rpy: [0.0, 3.141592653589793, 0.0]}
  - {name: T265_camera_gyro_joint, type: fixed, parent: T265_camera_link, child: T265_camera_gyro_frame, xyz: [-0.0311, 0.0, 0.00655], rpy: [0.0, 3.141592653589793, 0.0]}
  - {name: T265_camera_gyro_optical_joint, type: fixed, parent: T265_camera_gyro_frame, child: T265_camera_gyro_optical_frame, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  - {name: contact_joint_1, type: fixed, parent: ankle2_1, child: contact_1, xyz: [0.0, 0.0, -0.176], rpy: [0.0, 0.0, 0.0]}
  - {name: hip_yaw_1, type: revolute, parent: pelvis, child: hip1_1, xyz: [0.25, 0.125, -0.056600000000000004], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.03, upper: 2.51, effort: 304.0, velocity: 8.8}
  - {name: hip_pitch_1, type: revolute, parent: hip1_1, child: hip2_1, xyz: [0.0, 0.1146, -0.0625], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.0226, upper: 2.02748, effort: 304.0, velocity: 8.8}
  - {name: knee_pitch_1, type: revolute, parent: hip2_1, child: knee_1, xyz: [0.0, -0.3, 0.1182], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.4056, upper: 2.3994, effort: 304.0, velocity: 8.8}
  - {name: ankle_pitch_1, type: revolute, parent: knee_1, child: ankle1_1, xyz: [0.0, 0.2, 0.10015], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.4056, upper: 2.3184, effort: 147.0, velocity: 8.1}
  - {name: ankle_yaw_1, type: revolute, parent: ankle1_1, child: ankle2_1, xyz: [0.0, -0.139, -0.00085], rpy: [-1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.5626, upper: 2.5384, effort: 35.0, velocity: 20.0}
  - {name: j_wheel_1, type: continuous, parent: ankle2_1, child: wheel_1, xyz: [0.0, -0.0, -0.09834999999999999], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], effort: 35.0, velocity: 20.0}
  - {name: contact_joint_2, type: fixed, parent: ankle2_2, child: contact_2, xyz: [0.0, 0.0, -0.176], rpy: [0.0, 0.0, 0.0]}
  - {name: hip_yaw_2, type: revolute, parent: pelvis, child: hip1_2, xyz: [0.25, -0.125, -0.056600000000000004], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.51, upper: 2.03, effort: 304.0, velocity: 8.8}
  - {name: hip_pitch_2, type: revolute, parent: hip1_2, child: hip2_2, xyz: [0.0, -0.1146, -0.0625], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.0156, upper: 2.0354, effort: 304.0, velocity: 8.8}
  - {name: knee_pitch_2, type: revolute, parent: hip2_2, child: knee_2, xyz: [0.0, -0.3, -0.1182], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.4006, upper: 2.4034, effort: 304.0, velocity: 8.8}
  - {name: ankle_pitch_2, type: revolute, parent: knee_2, child: ankle1_2, xyz: [0.0, 0.2, -0.10015], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.3266, upper: 2.3914, effort: 147.0, velocity: 8.1}
  - {name: ankle_yaw_2, type: revolute, parent: ankle1_2, child: ankle2_2, xyz: [0.0, -0.139, 0.00085], rpy: [-1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.5546, upper: 2.5484, effort: 35.0, velocity: 20.0}
  - {name: j_wheel_2, type: continuous, parent: ankle2_2, child: wheel_2, xyz: [0.0, 0.0, -0.09834999999999999], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, 1.0], effort: 35.0, velocity: 20.0}
  - {name: contact_joint_3, type: fixed, parent: ankle2_3, child: contact_3, xyz: [0.0, 0.0, -0.176], rpy: [0.0, 0.0, 0.0]}
  - {name: hip_yaw_3, type: revolute, parent: pelvis, child: hip1_3, xyz: [-0.25, 0.125, -0.056600000000000004], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.51, upper: 2.03, effort: 304.0, velocity: 8.8}
  - {name: hip_pitch_3, type: revolute, parent: hip1_3, child: hip2_3, xyz: [0.0, 0.1146, -0.0625], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.0126, upper: 2.0384, effort: 304.0, velocity: 8.8}
  - {name: knee_pitch_3, type: revolute, parent: hip2_3, child: knee_3, xyz: [0.0, -0.3, 0.1182], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.4056, upper: 2.4064, effort: 304.0, velocity: 8.8}
  - {name: ankle_pitch_3, type: revolute, parent: knee_3, child: ankle1_3, xyz: [0.0, 0.2, 0.10015], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.4696, upper: 2.4464, effort: 147.0, velocity: 8.1}
  - {name: ankle_yaw_3, type: revolute, parent: ankle1_3, child: ankle2_3, xyz: [0.0, -0.139, -0.00085], rpy: [-1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.5606, upper: 2.5454, effort: 35.0, velocity: 20.0}
  - {name: j_wheel_3, type: continuous, parent: ankle2_3, child: wheel_3, xyz: [0.0, -0.0, -0.09834999999999999], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], effort: 35.0, velocity: 20.0}
  - {name: contact_joint_4, type: fixed, parent: ankle2_4, child: contact_4, xyz: [0.0, 0.0, -0.176], rpy: [0.0, 0.0, 0.0]}
  - {name: hip_yaw_4, type: revolute, parent: pelvis, child: hip1_4, xyz: [-0.25, -0.125, -0.056600000000000004], rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.03, upper: 2.51, effort: 304.0, velocity: 8.8}
  - {name: hip_pitch_4, type: revolute, parent: hip1_4, child: hip2_4, xyz: [0.0, -0.1146, -0.0625], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.0326, upper: 2.0524, effort: 304.0, velocity: 8.8}
  - {name: knee_pitch_4, type: revolute, parent: hip2_4, child: knee_4, xyz: [0.0, -0.3, -0.1182], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.4176, upper: 2.3884, effort: 304.0, velocity: 8.8}
  - {name: ankle_pitch_4, type: revolute, parent: knee_4, child: ankle1_4, xyz: [0.0, 0.2, -0.10015], rpy: [3.14159265359, 0.0, 0.0], axis: [0.0, 0.0, 1.0], lower: -2.3426, upper: 2.3934, effort: 147.0, velocity: 8.1}
  - {name: ankle_yaw_4, type: revolute, parent: ankle1_4, child: ankle2_4, xyz: [0.0, -0.139, 0.00085], rpy: [-1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, -1.0], lower: -2.6046, upper: 2.5514, effort: 35.0, velocity: 20.0}
  - {name: j_wheel_4, type: continuous, parent: ankle2_4, child: wheel_4, xyz: [0.0, 0.0, -0.09834999999999999], rpy: [1.57079632679, 0.0, 0.0], axis: [0.0, 0.0, 1.0], effort: 35.0, velocity: 20.0}

# Home posture (SRDF "home"); joints not listed are 0. The base height is computed
# so that the four contact points lie on z = 0.
home:
  ankle_pitch_1: -0.301666
  ankle_pitch_2: 0.301666
  ankle_pitch_3: 0.301667
  ankle_pitch_4: -0.301667
  ankle_yaw_1: 0.746874
  ankle_yaw_2: -0.746874
  ankle_yaw_3: -0.746874
  ankle_yaw_4: 0.746874
  hip_pitch_1: -1.25409
  hip_pitch_2: 1.25409
  hip_pitch_3: 1.25409
  hip_pitch_4: -1.25409
  hip_yaw_1: -0.746874
  hip_yaw_2: 0.746874
  hip_yaw_3: 0.746874
  hip_yaw_4: -0.746874
  j_arm1_1: 0.520149
  j_arm1_2: 0.320865
  j_arm1_3: 0.274669
  j_arm1_4: -2.23604
  j_arm1_5: 0.0500815
  j_arm1_6: -0.781461
  j_arm1_7: -0.0567608
  j_arm2_1: 0.520149
  j_arm2_2: -0.320865
  j_arm2_3: -0.274669
  j_arm2_4: -2.23604
  j_arm2_5: -0.0500815
  j_arm2_6: -0.781461
  j_arm2_7: 0.0567608
  knee_pitch_1: -1.55576
  knee_pitch_2: 1.55576
  knee_pitch_3: 1.55576
  knee_pitch_4: -1.55576
  torso_yaw: 3.56617e-13

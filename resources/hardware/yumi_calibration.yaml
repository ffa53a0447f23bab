# Wrist calibration of the YuMi cell: the FT sensor frame in the TCP frame
# (the URDF's values until measured) and the tool below each sensor with the
# sensor's offsets. Estimate the tool from static poses with
# hardware::estimateToolCalibration (README, "Hardware").
right:
  sensor_in_tcp:
    translation_m: [0.0, 0.0, -0.129]
    rpy_deg: [0.0, 0.0, 0.0]
  tool:
    mass_kg: 0.25
    com_m: [0.0, 0.0, 0.05]
    force_bias_N: [0.0, 0.0, 0.0]
    torque_bias_Nm: [0.0, 0.0, 0.0]
left:
  sensor_in_tcp:
    translation_m: [0.0, 0.0, -0.129]
    rpy_deg: [0.0, 0.0, 0.0]
  tool:
    mass_kg: 0.25
    com_m: [0.0, 0.0, 0.05]
    force_bias_N: [0.0, 0.0, 0.0]
    torque_bias_Nm: [0.0, 0.0, 0.0]

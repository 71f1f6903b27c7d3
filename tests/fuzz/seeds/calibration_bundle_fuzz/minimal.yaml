format: org-calibration/1
camera:
  model: pinhole-equidistant
  width: 64
  height: 48
  fx: 50
  fy: 50.5
  cx: 31.5
  cy: 23.5
  distortion: [0.01, 0, 0, 0]
T_base_camera:
  rotation: [0, 0, 1, -1, 0, 0, 0, -1, 0]
  translation: [0.1, 0, 0.3]
ground:
  normal: [0, -1, 0]
  distance: 0.3

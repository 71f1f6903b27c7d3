# Calibration bundle for the public ORG dataset's rig (Xue et al., IJCV 2023),
# from the values published in the authors' repository. UNVERIFIED: see provenance.
format: org-calibration/1
camera:
  model: pinhole-radtan
  width: 1920
  height: 1080
  fx: 1415.310125
  fy: 1416.20251
  cx: 986.476961
  cy: 543.153105
  distortion: [0, 0, 0, 0, 0]
T_base_camera:
  # R_base_camera = F * (Rx(-1.513175) Ry(-0.058063) Rz(-1.591760))^T with
  # F = diag(1, -1, -1): the authors' robot frame is x forward, y right, z down
  # (their rotation maps robot x -> camera z, y -> camera x, z -> camera y);
  # ours is x forward, y left, z up. Check: camera z (optical axis) = (0.998,
  # -0.024, -0.057) in the base frame (forward, 3.3 deg down); camera y (down
  # in the image) = base -z.
  rotation: [-0.020926813, -0.058791214, 0.998050931, -0.998095458, -0.056714143, -0.024268551, 0.058030381, -0.996657965, -0.057492397]
  # Their offset (-89.661, 5.842, 0) mm in their robot frame, mapped by F, plus
  # the camera height d = 0.16 m of their ground plane.
  translation: [-0.089661, -0.005842, 0.16]
ground:
  normal: [0.016683, -0.999557, 0.024651]
  distance: 0.16
provenance:
  source: "authors' repository xuefeng-cvr/IndoorObstacleDiscovery-RG (K, ground n and d, robot-to-camera rotation and offset), as summarised in shared/spec/reference_notes.md"
  status: "UNVERIFIED: not checked against ORG images here"
  notes:
    - "distance 0.16 m is the published ground plane's d; the paper's text states a 60 cm camera height. The two disagree."
    - "the ground normal implied by T_base_camera (base up in the camera frame = (0.058, -0.997, -0.057)) differs from the published normal by 5.3 deg; the detector uses ground.normal/distance for the homography and T_base_camera for footprints."
    - "no lens distortion was published; distortion is set to zero."
  written_by: "org detect helper (issue 4), 2026-12-13"

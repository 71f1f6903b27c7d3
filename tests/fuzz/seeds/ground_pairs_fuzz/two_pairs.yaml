format: org-ground-pairs/1
sequence: root
image_a: root/image/train/01_Hall/001/01_Hall_001_0000001_image.png
image_b: root/image/train/01_Hall/001/01_Hall_001_0000009_image.png
pose_a: [0, 0, 0, 0, 0, 0, 1]
pose_b: [0.8, 0.01, 0, 0, 0, 0.0499792, 0.9987503]
pairs:
  - [100.5, 300.25, 98, 310]
  - [400, 350, 390.5, 362]

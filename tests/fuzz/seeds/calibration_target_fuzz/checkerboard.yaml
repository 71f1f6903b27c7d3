target_type: 'checkerboard'
targetCols: 7
targetRows: 5
rowSpacingMeters: 0.03
colSpacingMeters: 0.03

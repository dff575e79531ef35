%YAML:1.0
---
cameras:
   - name: left
     image_width: 320
     image_height: 240
     camera_matrix: !!opencv-matrix
        rows: 3
        cols: 3
        dt: d
        data: [ 300., 0., 159.5, 0., 300., 119.5, 0., 0., 1. ]
     rvec: !!opencv-matrix
        rows: 3
        cols: 1
        dt: d
        data: [ 0., 0.1, 0. ]
     tvec: !!opencv-matrix
        rows: 3
        cols:      dt: d
        : data[ 300., 0., 159.5, 0., 300., 119.5, 0., 0., 1. ]

%YAML:1.t: 240
     camera_matrix: !!opencv-matr)x
        rows: 3
        cols: 3
        dt: d
    0Ø---
cameras:
   - name: left
     image_width: 320
     image_height: 240
     camera_matrix: !!opencv-matr)x
        rows: 3
        cols: 3
ZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZ        dt: d
        data: [ 30–—”ﬂœ—”Ë159.5, 0., 300., 119.5, 0., 0., 1. ]
     rvec: row